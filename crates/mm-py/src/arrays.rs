//! NumPy arguments: float64 inputs of any memory order, and `out=` arrays written in place.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyAny;

/// A 1-D float64 input: a borrowed contiguous array (C or F order, no copy), or a copy of
/// anything else that NumPy converts (a list, a strided view, another dtype).
#[derive(Debug)]
pub enum VecIn<'py> {
    /// Borrowed contiguous float64 array.
    Borrowed(PyReadonlyArray1<'py, f64>),
    /// Converted copy.
    Owned(Vec<f64>),
}

impl VecIn<'_> {
    /// The values.
    pub fn slice(&self) -> &[f64] {
        match self {
            VecIn::Borrowed(a) => a.as_slice().unwrap_or(&[]),
            VecIn::Owned(v) => v,
        }
    }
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
pub fn vec_in<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<VecIn<'py>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        let r = a
            .try_readonly()
            .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
        if r.as_slice().is_ok() {
            return Ok(VecIn::Borrowed(r));
        }
        return Ok(VecIn::Owned(r.as_array().to_vec()));
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{name}: not a float64 array ({e})")))?;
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
    debug_assert_eq!(target.shape(), [rows, cols]);
    Ok(target.into_any())
}
