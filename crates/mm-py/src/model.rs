//! `mm.Model`, `mm.Data` and the kinematics and dynamics functions on them.
//!
//! Coordinates are the tree's order (depth-first from the root, children in file order;
//! `Model.joint_names`); for the built-in `ur10` and `ridgeback_ur10` this is the order of
//! `mm-sim inspect`. Spatial results are in the world frame W: positions in m, the frame
//! Jacobian `J_WF` 6 × nv with rows 0-2 the linear velocity of the frame origin and rows
//! 3-5 the angular velocity (thesis Eq. 2.1).
#![allow(non_snake_case)]

use crate::arrays::{mat_out, vec_in, vec_out};
use mm_dynamics::DynamicsData;
use mm_kinematics::tree::{self, FrameId, Model as TreeModel};
use nalgebra::{DVector, Vector3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyTuple};
use std::sync::Arc;

/// An error of the Rust library as a `ValueError` with the same message.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A kinematic tree with inertials, loaded from a URDF file or a built-in robot (immutable).
#[pyclass(module = "mm", frozen)]
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) inner: Arc<TreeModel>,
    /// The URDF text and its name for messages (what a pickle stores).
    source: Arc<(String, String)>,
}

impl Model {
    fn frame(&self, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
        if let Ok(i) = frame.extract::<usize>() {
            if i < self.inner.frames().len() {
                return Ok(FrameId(i));
            }
            return Err(PyValueError::new_err(format!(
                "frame: id {i} out of range ({} frames)",
                self.inner.frames().len()
            )));
        }
        let name: &str = frame.extract().map_err(|_| {
            PyValueError::new_err("frame: expected a frame id (int) or a link name")
        })?;
        self.inner.frame_id(name).map_err(value_error)
    }
}

#[pymethods]
impl Model {
    /// Loads a URDF file (`path`). Errors name the file and line.
    #[staticmethod]
    fn from_urdf(path: &str) -> PyResult<Self> {
        let (text, file) = TreeModel::read_urdf_file(path).map_err(value_error)?;
        Self::from_urdf_string(&text, &file)
    }

    /// Parses URDF text; `source` names it in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_urdf_string(text: &str, source: &str) -> PyResult<Self> {
        let m = TreeModel::from_urdf_str(text, source).map_err(value_error)?;
        Ok(Self {
            inner: Arc::new(m),
            source: Arc::new((text.to_string(), source.to_string())),
        })
    }

    /// Pickling and `copy.deepcopy`: the model is rebuilt from its URDF text
    /// (`Model.from_urdf_string(text, source)`), so the copy equals the original.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let m = slf.get();
        let ctor = slf.get_type().getattr("from_urdf_string")?;
        Ok((ctor, (m.source.0.clone(), m.source.1.clone())))
    }

    /// A built-in robot of `mm_sim::models` (`planar3`, `spatial6`, `ur10`,
    /// `ridgeback_ur10`), in tree order.
    #[staticmethod]
    fn built_in(name: &str) -> PyResult<Self> {
        let b = mm_sim::models::built_in(name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown built-in model `{name}` (built-ins: {})",
                mm_sim::models::names().join(", ")
            ))
        })?;
        Self::from_urdf_string(b.urdf, b.source)
    }

    /// The names of the built-in robots.
    #[staticmethod]
    fn built_ins() -> Vec<&'static str> {
        mm_sim::models::names()
    }

    /// The robot name (URDF `<robot name>`).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// Number of position coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    /// Number of velocity coordinates.
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv()
    }

    /// Movable joints' names in coordinate order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().map(str::to_string).collect()
    }

    /// Frame (link) names; a frame id is an index into this list.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner
            .frames()
            .iter()
            .map(|f| f.name().to_string())
            .collect()
    }

    /// The id of frame (link) `name`.
    fn frame_id(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_id(name).map(|f| f.0).map_err(value_error)
    }

    /// The id of joint `name` (the index of the body it moves).
    fn joint_id(&self, name: &str) -> PyResult<usize> {
        self.inner.joint_id(name).map(|j| j.0).map_err(value_error)
    }

    /// The velocity coordinate (column of the Jacobian, row of τ) of joint `name`.
    fn joint_index(&self, name: &str) -> PyResult<usize> {
        let id = self.inner.joint_id(name).map_err(value_error)?;
        Ok(self.inner.joint_body(id).idx_v())
    }

    /// The default end-effector frame id (the unique leaf link), or `None`.
    #[getter]
    fn default_ee(&self) -> Option<usize> {
        self.inner.default_ee().map(|f| f.0)
    }

    /// Total mass, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, nq={}, nv={})",
            self.inner.name(),
            self.inner.nq(),
            self.inner.nv()
        )
    }
}

/// What `__reduce__` returns: the callable and its arguments.
pub(crate) type Reduced<'py, A> = (Bound<'py, PyAny>, A);

/// Every buffer of the algorithms for one model (made once; calls do not allocate).
#[pyclass(module = "mm")]
#[derive(Debug)]
pub struct Data {
    model: Arc<TreeModel>,
    /// The model object it was made for (what a pickle stores with it).
    model_obj: Py<Model>,
    kin: tree::Data,
    dynamics: DynamicsData,
    zeros: Vec<f64>,
}

#[pymethods]
impl Data {
    /// Buffers for `model`; `gravity` is the free-fall acceleration in W, m/s²
    /// (default (0, 0, −9.81)).
    #[new]
    #[pyo3(signature = (model, gravity = None))]
    fn new(model: &Bound<'_, Model>, gravity: Option<[f64; 3]>) -> PyResult<Self> {
        let model_obj = model.clone().unbind();
        let m = &model.get().inner;
        let dynamics = match gravity {
            None => DynamicsData::new(m),
            Some(g) => DynamicsData::with_gravity(m, Vector3::from(g)).map_err(value_error)?,
        };
        Ok(Self {
            model: m.clone(),
            model_obj,
            kin: tree::Data::new(m),
            dynamics,
            zeros: vec![0.0; m.nv()],
        })
    }

    /// The free-fall acceleration in W, m/s².
    #[getter]
    fn gravity(&self) -> [f64; 3] {
        let g = self.dynamics.gravity_w();
        [g[0], g[1], g[2]]
    }

    /// Pickling and `copy.deepcopy`: fresh buffers for the same model object (pickled with
    /// it, so `(model, data)` stay a pair) and the same gravity.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, (Py<Model>, [f64; 3])>> {
        let d = slf.borrow();
        let g = d.dynamics.gravity_w();
        Ok((
            slf.get_type().into_any(),
            (d.model_obj.clone_ref(slf.py()), [g[0], g[1], g[2]]),
        ))
    }

    /// Sets the free-fall acceleration in W, m/s² (finite).
    #[setter]
    fn set_gravity(&mut self, g: [f64; 3]) -> PyResult<()> {
        self.dynamics
            .set_gravity(Vector3::from(g))
            .map_err(value_error)
    }
}

fn check_pair(model: &Model, data: &Data) -> PyResult<()> {
    if Arc::ptr_eq(&model.inner, &data.model) {
        Ok(())
    } else {
        Err(PyValueError::new_err(
            "data: made for another model (use mm.Data(model))",
        ))
    }
}

/// A `ValueError` for a result of `func` that is not finite (inputs whose products overflow
/// f64, e.g. v = 1e160), naming the entry and the input of largest magnitude.
fn finite_result(func: &str, result: &[f64], inputs: &[(&str, &[f64])]) -> PyResult<()> {
    let Some(i) = result.iter().position(|x| !x.is_finite()) else {
        return Ok(());
    };
    let largest = inputs
        .iter()
        .flat_map(|(n, s)| s.iter().enumerate().map(move |(j, x)| (*n, j, *x)))
        .max_by(|a, b| a.2.abs().total_cmp(&b.2.abs()));
    let culprit = largest.map_or(String::new(), |(n, j, x)| {
        format!(" (largest input: {n}[{j}] = {x:e})")
    });
    Err(PyValueError::new_err(format!(
        "{func}: the result is not finite at entry {i}: the inputs overflow double precision{culprit}"
    )))
}

fn dvec_out<'py>(
    py: Python<'py>,
    v: &DVector<f64>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    vec_out(py, v.as_slice(), out)
}

/// World pose of `frame` at `q`: `(p_WF, R_WF)`, p in m (3,), R (3, 3) with columns F's
/// axes in W. `out=(p, R)` writes into two arrays.
#[pyfunction]
#[pyo3(signature = (model, data, q, frame, out = None))]
pub fn fk<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
    out: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
) -> PyResult<Bound<'py, PyTuple>> {
    check_pair(model, data)?;
    let f = model.frame(frame)?;
    let x = {
        let q = vec_in("q", q)?;
        let r = tree::fk_frame(&model.inner, &mut data.kin, q.slice(), f).map_err(value_error)?;
        finite_result("fk", r.translation.as_slice(), &[("q", q.slice())])?;
        r
    };
    let (po, ro) = match &out {
        Some((p, r)) => (Some(p), Some(r)),
        None => (None, None),
    };
    let p = vec_out(py, x.translation.as_slice(), po)?;
    let r = mat_out(py, 3, 3, |i, j| x.rotation[(i, j)], ro)?;
    PyTuple::new(py, [p, r])
}

/// Frame Jacobian `J_WF(q)` (6 × nv): rows 0-2 ṗ_WF, rows 3-5 ω_WF, in W (Eq. 2.1).
#[pyfunction]
#[pyo3(signature = (model, data, q, frame, out = None))]
pub fn frame_jacobian<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let f = model.frame(frame)?;
    let j = {
        let q = vec_in("q", q)?;
        let r =
            tree::frame_jacobian(&model.inner, &mut data.kin, q.slice(), f).map_err(value_error)?;
        finite_result("frame_jacobian", r.as_slice(), &[("q", q.slice())])?;
        r
    };
    mat_out(py, 6, j.ncols(), |r, c| j[(r, c)], out)
}

/// `J̇_WF(q, v) v` (6,): the classical acceleration of the frame origin (m/s²) and the
/// angular acceleration (rad/s²) at q̈ = 0, in W (the `J̇ q̇` of Eq. 2.11).
#[pyfunction]
#[pyo3(signature = (model, data, q, v, frame, out = None))]
pub fn frame_jdot_v<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    frame: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let f = model.frame(frame)?;
    let a = {
        let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
        let r = tree::frame_jdot_v(&model.inner, &mut data.kin, q.slice(), v.slice(), f)
            .map_err(value_error)?;
        finite_result(
            "frame_jdot_v",
            r.as_slice(),
            &[("q", q.slice()), ("v", v.slice())],
        )?;
        r
    };
    vec_out(py, a.as_slice(), out)
}

/// Inverse dynamics (RNEA) `τ = M(q) a + C(q, v) v + G(q)` (Eq. 2.17 without contact),
/// N·m / N, (nv,).
#[pyfunction]
#[pyo3(signature = (model, data, q, v, a, out = None))]
pub fn rnea<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    // The input views end with this block, before the result is written into `out`.
    let tau = {
        let (q, v, a) = (vec_in("q", q)?, vec_in("v", v)?, vec_in("a", a)?);
        let r = mm_dynamics::rnea(
            &model.inner,
            &mut data.dynamics,
            q.slice(),
            v.slice(),
            a.slice(),
        )
        .map_err(value_error)?;
        finite_result(
            "rnea",
            r.as_slice(),
            &[("q", q.slice()), ("v", v.slice()), ("a", a.slice())],
        )?;
        r
    };
    dvec_out(py, tau, out)
}

/// Nonlinear effects `C(q, v) v + G(q)` = RNEA at a = 0, (nv,).
#[pyfunction]
#[pyo3(signature = (model, data, q, v, out = None))]
pub fn nonlinear_effects<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let d = &mut *data;
    let tau = {
        let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
        let r = mm_dynamics::rnea(
            &model.inner,
            &mut d.dynamics,
            q.slice(),
            v.slice(),
            &d.zeros,
        )
        .map_err(value_error)?;
        finite_result(
            "nonlinear_effects",
            r.as_slice(),
            &[("q", q.slice()), ("v", v.slice())],
        )?;
        r
    };
    dvec_out(py, tau, out)
}

/// Joint-space mass matrix `M(q)` (CRBA), nv × nv, symmetric positive definite.
#[pyfunction]
#[pyo3(signature = (model, data, q, out = None))]
pub fn crba<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let m = {
        let q = vec_in("q", q)?;
        let r =
            mm_dynamics::crba(&model.inner, &mut data.dynamics, q.slice()).map_err(value_error)?;
        finite_result("crba", r.as_slice(), &[("q", q.slice())])?;
        r
    };
    mat_out(py, m.nrows(), m.ncols(), |r, c| m[(r, c)], out)
}

/// Forward dynamics (ABA) `q̈ = M⁻¹ (τ − C(q, v) v − G(q))`, (nv,), rad/s² / m/s².
#[pyfunction]
#[pyo3(signature = (model, data, q, v, tau, out = None))]
pub fn aba<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let qdd = {
        let (q, v, tau) = (vec_in("q", q)?, vec_in("v", v)?, vec_in("tau", tau)?);
        let r = mm_dynamics::aba(
            &model.inner,
            &mut data.dynamics,
            q.slice(),
            v.slice(),
            tau.slice(),
        )
        .map_err(value_error)?;
        finite_result(
            "aba",
            r.as_slice(),
            &[("q", q.slice()), ("v", v.slice()), ("tau", tau.slice())],
        )?;
        r
    };
    dvec_out(py, qdd, out)
}

/// Gravity vector `G(q)` (generalised gravity forces), (nv,), N·m / N.
#[pyfunction]
#[pyo3(signature = (model, data, q, out = None))]
pub fn gravity<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let g = {
        let q = vec_in("q", q)?;
        let r = mm_dynamics::gravity(&model.inner, &mut data.dynamics, q.slice())
            .map_err(value_error)?;
        finite_result("gravity", r.as_slice(), &[("q", q.slice())])?;
        r
    };
    dvec_out(py, g, out)
}

/// Coriolis and centrifugal vector `C(q, v) v`, (nv,).
#[pyfunction]
#[pyo3(signature = (model, data, q, v, out = None))]
pub fn coriolis_vector<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let c = {
        let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
        let r =
            mm_dynamics::coriolis_vector(&model.inner, &mut data.dynamics, q.slice(), v.slice())
                .map_err(value_error)?;
        finite_result(
            "coriolis_vector",
            r.as_slice(),
            &[("q", q.slice()), ("v", v.slice())],
        )?;
        r
    };
    dvec_out(py, c, out)
}

/// Coriolis matrix `C(q, v)` (nv × nv) with `C(q, v) v` the Coriolis vector and
/// `Ṁ − 2C` skew-symmetric.
#[pyfunction]
#[pyo3(signature = (model, data, q, v, out = None))]
pub fn coriolis_matrix<'py>(
    py: Python<'py>,
    model: &Model,
    data: &mut Data,
    q: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    check_pair(model, data)?;
    let c = {
        let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
        let r =
            mm_dynamics::coriolis_matrix(&model.inner, &mut data.dynamics, q.slice(), v.slice())
                .map_err(value_error)?;
        finite_result(
            "coriolis_matrix",
            r.as_slice(),
            &[("q", q.slice()), ("v", v.slice())],
        )?;
        r
    };
    mat_out(py, c.nrows(), c.ncols(), |r, col| c[(r, col)], out)
}
