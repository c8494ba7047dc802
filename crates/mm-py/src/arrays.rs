//! NumPy arguments: float64 inputs of any memory order, and `out=` arrays written in place.
//!
//! # The fast path
//! A contiguous, aligned float64 array (what `np.zeros`, `np.array(..., float)` and most
//! NumPy results are) is read and written in place through the unsafe slice accessors of
//! the `numpy` crate, after a cheap type/shape check and without registering a borrow in
//! NumPy's borrow tracker: that registration is a dictionary update per array and was most
//! of the per-call cost of the bindings (`benches/README.md`, "RNEA from Python"). It is
//! sound because every function here holds the GIL for its whole duration and calls no
//! Python code between taking a slice and dropping it, so no other code can touch the
//! array meanwhile; and because the callers drop every input slice before they write the
//! result into `out` (so `out` may even be one of the inputs). Anything else (strided
//! views, other dtypes, lists, read-only `out`) goes through the safe, checked path.
#![allow(unsafe_code)]

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyBool, PyFloat, PyInt, PyList, PyTuple};

/// A 1-D float64 input: a view of a contiguous array (no copy), or a copy of anything else
/// that NumPy converts (a list, a strided view, another dtype).
#[derive(Debug)]
pub enum VecIn<'a> {
    /// The data of a contiguous aligned float64 array.
    Borrowed(&'a [f64]),
    /// Converted copy.
    Owned(Vec<f64>),
}

impl VecIn<'_> {
    /// The values.
    pub fn slice(&self) -> &[f64] {
        match self {
            VecIn::Borrowed(a) => a,
            VecIn::Owned(v) => v,
        }
    }
}

/// The data of `a` if it is contiguous and aligned (see the module docs for why reading
/// it without a registered borrow is sound).
fn contiguous<'a>(a: &'a Bound<'_, PyArray1<f64>>) -> Option<&'a [f64]> {
    // SAFETY: the GIL is held for the lifetime of the slice (it borrows `a`, which borrows
    // the caller's argument), no Python code runs while it exists, and the callers write
    // `out` only after dropping their input slices: nothing aliases it mutably.
    unsafe { a.as_slice() }.ok()
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Reads the 1-D float64 argument `name`.
///
/// # Errors
/// `ValueError` if the value is not convertible to a 1-D float64 array.
pub fn vec_in<'a>(name: &str, obj: &'a Bound<'_, PyAny>) -> PyResult<VecIn<'a>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if let Some(s) = contiguous(a) {
            return Ok(VecIn::Borrowed(s));
        }
        let r = a
            .try_readonly()
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        return Ok(VecIn::Owned(r.as_array().to_vec()));
    }
    let arr = real_array(name, obj)?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 1 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected a 1-D array, got shape {}",
            shape_text(&shape)
        )));
    }
    let a = arr.cast::<PyArray1<f64>>()?;
    Ok(VecIn::Owned(a.readonly().as_array().to_vec()))
}

/// `obj` as a float64 NumPy array, refusing what NumPy would coerce silently: booleans,
/// complex numbers (their imaginary part would be dropped), strings (`"0.1"` would be
/// parsed) and objects.
///
/// # Errors
/// `TypeError` naming `name` and what it got; `ValueError` for what NumPy cannot make an
/// array of (ragged lists).
fn real_array<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| PyValueError::new_err(format!("{name}: not an array of numbers ({e})")))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let what = match kind.as_str() {
        "f" | "i" | "u" => return arr.call_method1("astype", ("float64",)),
        "b" => "booleans (True/False are not numbers here)".to_string(),
        "c" => "complex numbers (pass the real part explicitly)".to_string(),
        "U" | "S" => "strings (pass numbers, not text)".to_string(),
        _ => format!("values of dtype {}", dtype.str()?),
    };
    Err(PyTypeError::new_err(format!(
        "{name}: expected real numbers, got {what}"
    )))
}

/// Whether `item` is a real number: a float or int (NumPy's included, through
/// `numbers.Real`), never a bool, complex or str.
fn is_real_number(item: &Bound<'_, PyAny>) -> PyResult<bool> {
    if item.is_instance_of::<PyBool>() {
        return Ok(false);
    }
    if item.is_instance_of::<PyFloat>() || item.is_instance_of::<PyInt>() {
        return Ok(true);
    }
    let real = item.py().import("numbers")?.getattr("Real")?;
    item.is_instance(&real)
}

/// Reads `N` finite numbers (`name` for messages): a float64 array, a tuple or list of
/// numbers, or anything NumPy converts to a 1-D array.
///
/// # Errors
/// `ValueError` for another length, a NaN/inf entry or an unconvertible value.
pub fn fixed<const N: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    let mut out = [0.0; N];
    let len = if let Ok(t) = obj.cast::<PyTuple>() {
        Some(t.len())
    } else if let Ok(l) = obj.cast::<PyList>() {
        Some(l.len())
    } else {
        None
    };
    match len {
        Some(n) if n == N => {
            for (i, o) in out.iter_mut().enumerate() {
                let item = obj.get_item(i)?;
                if !is_real_number(&item)? {
                    return Err(PyTypeError::new_err(format!(
                        "{name}[{i}]: expected a real number, got {}",
                        item.get_type().name()?
                    )));
                }
                *o = item.extract()?;
            }
        }
        Some(n) => {
            return Err(PyValueError::new_err(format!(
                "{name}: expected length {N}, got {n}"
            )))
        }
        None => {
            let v = vec_in(name, obj)?;
            let s = v.slice();
            if s.len() != N {
                return Err(PyValueError::new_err(format!(
                    "{name}: expected length {N}, got {}",
                    s.len()
                )));
            }
            out.copy_from_slice(s);
        }
    }
    if let Some(i) = out.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{name}[{i}] is not finite")));
    }
    Ok(out)
}

/// Checks that the array `out` has shape `shape`.
fn check_out(name: &str, got: &[usize], shape: &[usize]) -> PyResult<()> {
    if got != shape {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {}, got {}",
            shape_text(shape),
            shape_text(got)
        )));
    }
    Ok(())
}

/// Whether NumPy lets `a` be written (the `WRITEABLE` flag).
fn writeable(a: &Bound<'_, PyAny>) -> bool {
    // SAFETY: `a` is a NumPy array (the callers cast it) and the GIL is held; this reads
    // its flags field.
    unsafe {
        (*numpy::npyffi::_PyArray_GET_ITEM_DATA(a.as_ptr().cast())).flags
            & numpy::npyffi::NPY_ARRAY_WRITEABLE
            != 0
    }
}

/// Writes `values` into the 1-D `out` array (any stride) or returns a new array.
///
/// # Errors
/// `ValueError` if `out` is not a float64 array of length `values.len()` or is read-only.
pub fn vec_out<'py>(
    py: Python<'py>,
    values: &[f64],
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    match out {
        None => Ok(PyArray1::from_slice(py, values).into_any()),
        Some(o) => {
            let a = o
                .cast::<PyArray1<f64>>()
                .map_err(|_| PyValueError::new_err("out: expected a 1-D float64 numpy array"))?;
            if a.len() == values.len() && writeable(o) {
                // SAFETY: as `contiguous` (module docs); the callers hold no input slice any
                // more, so this is the only reference to `out`'s data.
                if let Ok(w) = unsafe { a.as_slice_mut() } {
                    w.copy_from_slice(values);
                    return Ok(o.clone());
                }
            }
            check_out("out", a.shape(), &[values.len()])?;
            let mut w = a
                .try_readwrite()
                .map_err(|e| PyValueError::new_err(format!("out: not writeable ({e})")))?;
            w.as_array_mut()
                .iter_mut()
                .zip(values)
                .for_each(|(d, s)| *d = *s);
            Ok(o.clone())
        }
    }
}

/// Writes the `rows × cols` matrix `get(r, c)` into the 2-D `out` (C or F order, any
/// stride) or returns a new C-order array.
///
/// # Errors
/// `ValueError` if `out` is not a float64 array of shape `(rows, cols)` or is read-only.
pub fn mat_out<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    get: impl Fn(usize, usize) -> f64,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let target = match out {
        None => PyArray2::<f64>::zeros(py, [rows, cols], false),
        Some(o) => {
            let a = o
                .cast::<PyArray2<f64>>()
                .map_err(|_| PyValueError::new_err("out: expected a 2-D float64 numpy array"))?;
            check_out("out", a.shape(), &[rows, cols])?;
            a.clone()
        }
    };
    if writeable(target.as_any()) {
        let c_order = target.is_c_contiguous();
        // SAFETY: as in `vec_out` (a new array is referenced by nothing else at all).
        if let Ok(w) = unsafe { target.as_slice_mut() } {
            for r in 0..rows {
                for c in 0..cols {
                    w[if c_order { r * cols + c } else { c * rows + r }] = get(r, c);
                }
            }
            return Ok(target.into_any());
        }
    }
    {
        let mut w = target
            .try_readwrite()
            .map_err(|e| PyValueError::new_err(format!("out: not writeable ({e})")))?;
        let mut v = w.as_array_mut();
        for r in 0..rows {
            for c in 0..cols {
                v[[r, c]] = get(r, c);
            }
        }
    }
    Ok(target.into_any())
}
