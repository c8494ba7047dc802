//! The controller pipeline of the thesis' Fig. 4.6 from Python: `mm.Controller` composed of
//! blocks given by keyword arguments (the scenario tables of `mm-sim`, parsed and built by
//! the same code, so the same errors), stepped from Python with NumPy arrays; the signal
//! types `mm.Split`, `mm.Reference`, `mm.Measurement`; and force laws and redundancy
//! resolvers written in Python, wrapped in Rust types that implement the `mm_core` traits
//! and call back into Python (with the GIL held) from inside the Rust pipeline.
//!
//! # Python blocks
//! * force law: an object with `update(dt, f_desired, f_measured) -> p_f` (s; N, N in W;
//!   returns 3 numbers, m in W) and `reset()`; the `mm_core::ForceLaw` trait with the output
//!   returned instead of written;
//! * resolver: an object with `resolve(t, dt, reference, measurement) -> mm.Split` (s, s,
//!   `mm.Reference`, `mm.Measurement`) and `reset()`; the `mm_core::RedundancyResolver`
//!   trait.
//!
//! An exception raised in a callback stops the step (or the run) and is re-raised unchanged
//! (a note names the step) instead of an `mm` error; a wrong return value raises
//! `TypeError`/`ValueError` naming the method. Each call builds a few Python objects (the
//! arguments), so a Python block allocates per step, unlike the Rust blocks; its per-step
//! cost is measured in `crates/mm-py/benches/README.md`.
#![allow(non_snake_case)]

use crate::arrays::{fixed, vec_in, vec_out};
use crate::model::value_error;
use crate::scenario::{scenario_error, to_toml_named, Scenario};
use mm_sim::mm_core::na::{DVector, Vector3};
use mm_sim::mm_core::{
    BaseCoordinates, CommandKind, ControllerInput, ControllerOutput, ForceLaw, Measurement,
    MmError, RedundancyResolver, Reference, Rho, Split, SplitFlags, TaskReference,
};
use mm_sim::run::{BoxedController, Simulation};
use mm_sim::sweep::Override;
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict, PyString};
use pyo3::{PyTraverseError, PyVisit};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, PoisonError};
use toml::{Table, Value};

/// The error a Python block returns to the Rust pipeline when its callback raised; the
/// exception itself waits in the block's [`Pending`] slot and replaces this error.
const RAISED: MmError =
    MmError::External("a block written in Python raised an exception (re-raised by mm)");

/// Where a Python block leaves the exception of its callback for the caller to raise.
pub(crate) type Pending = Arc<Mutex<Option<PyErr>>>;

fn keep(pending: &Pending, e: PyErr) -> MmError {
    let mut slot = pending.lock().unwrap_or_else(|e| e.into_inner());
    if slot.is_none() {
        *slot = Some(e);
    }
    RAISED
}

/// The bound method `name` of the Python block `obj` for the argument `key`.
fn method(obj: &Bound<'_, PyAny>, name: &str, key: &str, needs: &str) -> PyResult<Py<PyAny>> {
    match obj.getattr(name) {
        Ok(m) if m.is_callable() => Ok(m.unbind()),
        _ => Err(PyTypeError::new_err(format!(
            "{key}: a block written in Python needs the methods {needs}; {} has no callable `{name}`",
            obj.get_type().name()?
        ))),
    }
}

/// The two methods of a Python block (`update`/`resolve` and `reset`), shared with the
/// `Controller` that owns the block so that Python's garbage collector can see and break a
/// cycle through them (`Controller.__traverse__`/`__clear__`); `None` once cleared.
pub(crate) type Methods = Arc<Mutex<Option<[Py<PyAny>; 2]>>>;

/// The error of a block whose methods the garbage collector cleared.
const CLEARED: MmError =
    MmError::External("a Python block of this controller was cleared by the garbage collector");

/// Method `i` of `slot` (a new reference, so that no lock is held while Python runs).
fn method_of(slot: &Methods, i: usize, py: Python<'_>) -> Result<Py<PyAny>, MmError> {
    let guard = slot.lock().unwrap_or_else(PoisonError::into_inner);
    guard.as_ref().map(|m| m[i].clone_ref(py)).ok_or(CLEARED)
}

/// A force law written in Python (see the module docs), as a `mm_core::ForceLaw`.
#[derive(Debug)]
pub(crate) struct PyForceLaw {
    methods: Methods,
    pending: Pending,
}

impl PyForceLaw {
    const NEEDS: &'static str = "update(dt, f_desired, f_measured) -> p_f and reset()";

    pub(crate) fn new(obj: &Bound<'_, PyAny>, pending: Pending) -> PyResult<Self> {
        let methods = [
            method(obj, "update", "force_law", Self::NEEDS)?,
            method(obj, "reset", "force_law", Self::NEEDS)?,
        ];
        Ok(Self {
            methods: Arc::new(Mutex::new(Some(methods))),
            pending,
        })
    }
}

impl ForceLaw for PyForceLaw {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        if self.pending.lock().map_or(true, |p| p.is_some()) {
            return Err(RAISED);
        }
        Python::attach(|py| {
            let fd = PyArray1::from_slice(py, f_desired.as_slice());
            let fm = PyArray1::from_slice(py, f_measured.as_slice());
            let update = method_of(&self.methods, 0, py)?;
            let r = update
                .call1(py, (dt, fd, fm))
                .map_err(|e| keep(&self.pending, e))?;
            let p = fixed::<3>("force_law.update: the returned p_f", r.bind(py))
                .map_err(|e| keep(&self.pending, e))?;
            *p_f = Vector3::from(p);
            Ok(())
        })
    }

    fn reset(&mut self) {
        Python::attach(|py| {
            if let Ok(reset) = method_of(&self.methods, 1, py) {
                if let Err(e) = reset.call0(py) {
                    keep(&self.pending, e);
                }
            }
        })
    }
}

/// A redundancy resolver written in Python (see the module docs), as a
/// `mm_core::RedundancyResolver`.
#[derive(Debug)]
pub(crate) struct PyResolver {
    methods: Methods,
    pending: Pending,
}

impl PyResolver {
    const NEEDS: &'static str = "resolve(t, dt, reference, measurement) -> mm.Split and reset()";

    pub(crate) fn new(obj: &Bound<'_, PyAny>, pending: Pending) -> PyResult<Self> {
        let methods = [
            method(obj, "resolve", "resolver", Self::NEEDS)?,
            method(obj, "reset", "resolver", Self::NEEDS)?,
        ];
        Ok(Self {
            methods: Arc::new(Mutex::new(Some(methods))),
            pending,
        })
    }
}

impl RedundancyResolver for PyResolver {
    fn resolve(
        &mut self,
        t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        if self.pending.lock().map_or(true, |p| p.is_some()) {
            return Err(RAISED);
        }
        Python::attach(|py| {
            let keep = |e| keep(&self.pending, e);
            let r = Py::new(py, PyReference::of(reference)?).map_err(keep)?;
            let m = Py::new(
                py,
                PyMeasurement {
                    inner: measurement.clone(),
                },
            )
            .map_err(keep)?;
            let resolve = method_of(&self.methods, 0, py)?;
            let out = resolve.call1(py, (t, dt, r, m)).map_err(keep)?;
            let out = out.bind(py);
            let s = out.cast::<PySplit>().map_err(|_| {
                keep(PyTypeError::new_err(format!(
                    "resolver.resolve must return an mm.Split, got {}",
                    out.get_type()
                        .name()
                        .map_or_else(|_| "?".to_string(), |n| n.to_string())
                )))
            })?;
            let s = s.borrow().inner;
            check_split(&s)
                .map_err(|e| keep(PyValueError::new_err(format!("resolver.resolve: {e}"))))?;
            *split = s;
            Ok(())
        })
    }

    fn reset(&mut self) {
        Python::attach(|py| {
            if let Ok(reset) = method_of(&self.methods, 1, py) {
                if let Err(e) = reset.call0(py) {
                    keep(&self.pending, e);
                }
            }
        })
    }
}

/// Errors unless every number of the split is finite.
fn check_split(s: &Split) -> Result<(), String> {
    let fields: [(&str, &[f64]); 9] = [
        ("arm_p", s.arm.p.as_slice()),
        ("arm_v", s.arm.v.as_slice()),
        ("arm_a", s.arm.a.as_slice()),
        ("base_p", s.base.p.as_slice()),
        ("base_v", s.base.v.as_slice()),
        ("base_a", s.base.a.as_slice()),
        ("rho", &s.rho.value),
        ("rho_limits", &s.rho.limits),
        ("rho_band", &s.rho.band),
    ];
    for (name, v) in fields {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(format!("split.{name}[{i}] is not finite"));
        }
    }
    Ok(())
}

fn arr<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn opt3(name: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    obj.map_or(Ok(Vector3::zeros()), |o| {
        fixed::<3>(name, o).map(Vector3::from)
    })
}

/// The redundancy resolution's output (thesis §4.1): the arm target relative to the arm
/// base, in the arm frame A (`arm_p`, m, with its derivatives `arm_v`, `arm_a`), the base
/// pose `(x_b, y_b, θ)` in W (`base_p`, m, m, rad, with `base_v`, `base_a`), the redundancy
/// parameters `rho = [ρ1, ρ2, ρ3]` (m, rad, rad; planar: `[ρ, 0, 0]`), the hard limits
/// `rho_limits` and preferred band `rho_band` on ρ1 (m), and the flags `best_effort`
/// (target outside the workspace) and `saturated`. A Python resolver returns one; every
/// field defaults to zero / false.
#[pyclass(module = "mm", name = "Split")]
#[derive(Debug, Clone)]
pub struct PySplit {
    pub(crate) inner: Split,
}

#[pymethods]
impl PySplit {
    #[new]
    #[pyo3(signature = (*, arm_p = None, arm_v = None, arm_a = None, base_p = None, base_v = None, base_a = None, rho = None, rho_limits = None, rho_band = None, best_effort = false, saturated = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm_p: Option<&Bound<'_, PyAny>>,
        arm_v: Option<&Bound<'_, PyAny>>,
        arm_a: Option<&Bound<'_, PyAny>>,
        base_p: Option<&Bound<'_, PyAny>>,
        base_v: Option<&Bound<'_, PyAny>>,
        base_a: Option<&Bound<'_, PyAny>>,
        rho: Option<&Bound<'_, PyAny>>,
        rho_limits: Option<&Bound<'_, PyAny>>,
        rho_band: Option<&Bound<'_, PyAny>>,
        best_effort: bool,
        saturated: bool,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: Split {
                arm: TaskReference {
                    p: opt3("arm_p", arm_p)?,
                    v: opt3("arm_v", arm_v)?,
                    a: opt3("arm_a", arm_a)?,
                },
                base: TaskReference {
                    p: opt3("base_p", base_p)?,
                    v: opt3("base_v", base_v)?,
                    a: opt3("base_a", base_a)?,
                },
                rho: Rho {
                    value: rho.map_or(Ok([0.0; 3]), |o| fixed::<3>("rho", o))?,
                    limits: rho_limits.map_or(Ok([0.0; 2]), |o| fixed::<2>("rho_limits", o))?,
                    band: rho_band.map_or(Ok([0.0; 2]), |o| fixed::<2>("rho_band", o))?,
                },
                flags: SplitFlags {
                    best_effort,
                    saturated,
                },
            },
        })
    }

    /// Arm target p_AE (3,), m, in the arm frame A.
    #[getter]
    fn arm_p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.arm.p.as_slice())
    }
    /// Its velocity (3,), m/s.
    #[getter]
    fn arm_v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.arm.v.as_slice())
    }
    /// Its acceleration (3,), m/s².
    #[getter]
    fn arm_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.arm.a.as_slice())
    }
    /// Base pose `(x_b, y_b, θ)` (3,) in W, m, m, rad.
    #[getter]
    fn base_p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.base.p.as_slice())
    }
    /// Its velocity (3,).
    #[getter]
    fn base_v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.base.v.as_slice())
    }
    /// Its acceleration (3,).
    #[getter]
    fn base_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.base.a.as_slice())
    }
    /// `[ρ1, ρ2, ρ3]` (3,), m, rad, rad.
    #[getter]
    fn rho<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.inner.rho.value)
    }
    /// Hard limits `[ρ_min, ρ_max]` on ρ1 (2,), m.
    #[getter]
    fn rho_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.inner.rho.limits)
    }
    /// Preferred band on ρ1 (2,), m.
    #[getter]
    fn rho_band<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.inner.rho.band)
    }
    /// The target was outside the workspace (the split is the closest reachable one).
    #[getter]
    fn best_effort(&self) -> bool {
        self.inner.flags.best_effort
    }
    /// A limiter acted (a composer saturated the arm, or the resolver's own limiter).
    #[getter]
    fn saturated(&self) -> bool {
        self.inner.flags.saturated
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Split(arm_p={:?}, base_p={:?}, rho={:?})",
            s.arm.p.as_slice(),
            s.base.p.as_slice(),
            s.rho.value
        )
    }
}

/// What the controller tracks: `kind = "end_effector"` (p_WE in W with its derivatives
/// `p`, `v`, `a`: m, m/s, m/s²) or `"separate"` (thesis §4.4: `p`, `v`, `a` the arm target
/// in the arm frame and `base_p`, `base_v`, `base_a` the base pose `(x_b, y_b, θ)` in W).
#[pyclass(module = "mm", name = "Reference", frozen)]
#[derive(Debug, Clone)]
pub struct PyReference {
    ee: TaskReference,
    base: Option<TaskReference>,
}

impl PyReference {
    /// The Python view of `r`.
    ///
    /// # Errors
    /// [`MmError::Unsupported`] for a kind of reference the bindings do not know.
    fn of(r: &Reference) -> Result<Self, MmError> {
        match r {
            Reference::EndEffector(ee) => Ok(Self {
                ee: *ee,
                base: None,
            }),
            Reference::Separate { arm, base } => Ok(Self {
                ee: *arm,
                base: Some(*base),
            }),
            _ => Err(MmError::Unsupported(
                "a kind of reference the Python bindings do not know",
            )),
        }
    }
}

/// The reference of `p, v, a` (and a base reference when `base_p` is given).
fn reference_of(
    p: &Bound<'_, PyAny>,
    v: Option<&Bound<'_, PyAny>>,
    a: Option<&Bound<'_, PyAny>>,
    base_p: Option<&Bound<'_, PyAny>>,
    base_v: Option<&Bound<'_, PyAny>>,
    base_a: Option<&Bound<'_, PyAny>>,
) -> PyResult<Reference> {
    let ee = TaskReference {
        p: Vector3::from(fixed::<3>("p", p)?),
        v: opt3("v", v)?,
        a: opt3("a", a)?,
    };
    Ok(match base_p {
        None => {
            if base_v.is_some() || base_a.is_some() {
                return Err(PyValueError::new_err(
                    "base_v, base_a: given without base_p",
                ));
            }
            Reference::EndEffector(ee)
        }
        Some(bp) => Reference::Separate {
            arm: ee,
            base: TaskReference {
                p: Vector3::from(fixed::<3>("base_p", bp)?),
                v: opt3("base_v", base_v)?,
                a: opt3("base_a", base_a)?,
            },
        },
    })
}

#[pymethods]
impl PyReference {
    /// An end-effector reference `p` (m, in W) with `v`, `a` (default 0); with `base_p` a
    /// separate reference (arm target in the arm frame, base pose in W).
    #[new]
    #[pyo3(signature = (p, v = None, a = None, *, base_p = None, base_v = None, base_a = None))]
    fn new(
        p: &Bound<'_, PyAny>,
        v: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
        base_p: Option<&Bound<'_, PyAny>>,
        base_v: Option<&Bound<'_, PyAny>>,
        base_a: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        PyReference::of(&reference_of(p, v, a, base_p, base_v, base_a)?).map_err(value_error)
    }

    /// `"end_effector"` or `"separate"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.base {
            None => "end_effector",
            Some(_) => "separate",
        }
    }
    /// Position (3,), m: p_WE in W, or the arm target in the arm frame.
    #[getter]
    fn p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ee.p.as_slice())
    }
    /// Velocity (3,), m/s.
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ee.v.as_slice())
    }
    /// Acceleration (3,), m/s².
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ee.a.as_slice())
    }
    /// Base pose reference `(x_b, y_b, θ)` (3,) in W, or `None` for an EE reference.
    #[getter]
    fn base_p<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.base.map(|b| arr(py, b.p.as_slice()))
    }
    /// Its velocity, or `None`.
    #[getter]
    fn base_v<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.base.map(|b| arr(py, b.v.as_slice()))
    }
    /// Its acceleration, or `None`.
    #[getter]
    fn base_a<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.base.map(|b| arr(py, b.a.as_slice()))
    }

    fn __repr__(&self) -> String {
        let (r, b) = (&self.ee, &self.base);
        match b {
            None => format!("Reference(p={:?})", r.p.as_slice()),
            Some(b) => format!(
                "Reference(p={:?}, base_p={:?})",
                r.p.as_slice(),
                b.p.as_slice()
            ),
        }
    }
}

/// One sample of what the robot measures: joint positions `q` (rad, m) and velocities `v`,
/// the base pose `base_pose = (x_b, y_b, θ)` in W (m, m, rad) and the wrist force `force`
/// (N, in W, the force the EE exerts).
#[pyclass(module = "mm", name = "Measurement", frozen)]
#[derive(Debug, Clone)]
pub struct PyMeasurement {
    inner: Measurement,
}

#[pymethods]
impl PyMeasurement {
    /// A measurement (`base_pose`, `force` default to zero).
    #[new]
    #[pyo3(signature = (q, v, base_pose = None, force = None))]
    fn new(
        q: &Bound<'_, PyAny>,
        v: &Bound<'_, PyAny>,
        base_pose: Option<&Bound<'_, PyAny>>,
        force: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
        let mut m = Measurement::zeros(q.slice().len(), v.slice().len());
        m.joints.q.copy_from_slice(q.slice());
        m.joints.v.copy_from_slice(v.slice());
        m.base_pose = opt3("base_pose", base_pose)?;
        m.force = opt3("force", force)?;
        m.check(m.joints.q.len(), m.joints.v.len())
            .map_err(value_error)?;
        Ok(Self { inner: m })
    }

    /// Joint positions (nq,), rad / m.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.joints.q.as_slice())
    }
    /// Joint velocities (nv,), rad/s / m/s.
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.joints.v.as_slice())
    }
    /// Base pose `(x_b, y_b, θ)` (3,) in W.
    #[getter]
    fn base_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.base_pose.as_slice())
    }
    /// Measured force f_WE (3,), N, in W.
    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.inner.force.as_slice())
    }
}

/// A block argument: a table for the scenario parser, or a Python implementation.
enum BlockArg<'py> {
    Table(Value),
    Python(Bound<'py, PyAny>),
}

/// Classifies the block argument `obj` for the table `key`; `python`: the method a Python
/// implementation of this block has (`None`: only tables are accepted).
fn block_arg<'py>(
    key: &str,
    obj: &Bound<'py, PyAny>,
    python: Option<&str>,
) -> PyResult<BlockArg<'py>> {
    if obj.is_instance_of::<PyDict>() {
        return Ok(BlockArg::Table(to_toml_named(key, obj)?));
    }
    if let Ok(t) = obj.getattr("table") {
        if t.is_instance_of::<PyDict>() {
            return Ok(BlockArg::Table(to_toml_named(key, &t)?));
        }
    }
    if let Some(m) = python {
        if obj.hasattr(m)? {
            return Ok(BlockArg::Python(obj.clone()));
        }
    }
    let name = key.rsplit('.').next().unwrap_or(key);
    Err(PyTypeError::new_err(match python {
        Some(m) => format!(
            "{name}: expected an mm.blocks spec (or a dict with `kind`) or a Python object with `{m}`, got {}",
            obj.get_type().name()?
        ),
        None => format!(
            "{name}: expected an mm.blocks spec (or a dict with `kind`), got {} (blocks written in Python: force_law and resolver)",
            obj.get_type().name()?
        ),
    }))
}

/// The Python blocks to plug into a pipeline.
#[derive(Default)]
pub(crate) struct PythonBlocks<'py> {
    force_law: Option<Bound<'py, PyAny>>,
    resolver: Option<Bound<'py, PyAny>>,
}

impl PythonBlocks<'_> {
    pub(crate) fn is_empty(&self) -> bool {
        self.force_law.is_none() && self.resolver.is_none()
    }

    /// Replaces the built blocks of `sim` by the Python ones; returns their method slots.
    pub(crate) fn plug(&self, sim: &mut Simulation, pending: &Pending) -> PyResult<Vec<Methods>> {
        let mut slots = Vec::new();
        if let Some(f) = &self.force_law {
            let law = PyForceLaw::new(f, pending.clone())?;
            slots.push(law.methods.clone());
            sim.controller_mut().force_law = Box::new(law);
        }
        if let Some(r) = &self.resolver {
            let resolver = PyResolver::new(r, pending.clone())?;
            slots.push(resolver.methods.clone());
            sim.controller_mut().resolver = Box::new(resolver);
        }
        Ok(slots)
    }
}

/// One block argument: its table key, the argument and the method of a Python
/// implementation of the block (`None`: only tables).
type Slot<'a, 'py> = (
    &'static str,
    Option<&'a Bound<'py, PyAny>>,
    Option<&'static str>,
);

/// The five block arguments of a controller.
pub(crate) struct BlockArgs<'a, 'py> {
    pub(crate) resolver: Option<&'a Bound<'py, PyAny>>,
    pub(crate) observer: Option<&'a Bound<'py, PyAny>>,
    pub(crate) force_law: Option<&'a Bound<'py, PyAny>>,
    pub(crate) composer: Option<&'a Bound<'py, PyAny>>,
    pub(crate) motion: Option<&'a Bound<'py, PyAny>>,
}

impl<'py> BlockArgs<'_, 'py> {
    /// The tables as overrides of `controller.*` and the Python blocks.
    pub(crate) fn split(&self) -> PyResult<(Vec<Override>, PythonBlocks<'py>)> {
        let mut overrides = Vec::new();
        let mut py = PythonBlocks::default();
        // (table, argument, the method of a Python implementation)
        let slots: [Slot<'_, 'py>; 5] = [
            ("controller.resolver", self.resolver, Some("resolve")),
            ("controller.observer", self.observer, None),
            ("controller.force_law", self.force_law, Some("update")),
            ("controller.composer", self.composer, None),
            ("controller.motion", self.motion, None),
        ];
        for (key, obj, python) in slots {
            let Some(obj) = obj else { continue };
            match block_arg(key, obj, python)? {
                BlockArg::Table(t) => overrides.push(Override::new(key, t)),
                BlockArg::Python(o) => {
                    if key == "controller.force_law" {
                        py.force_law = Some(o);
                    } else {
                        py.resolver = Some(o);
                    }
                }
            }
        }
        Ok((overrides, py))
    }
}

/// Number of coordinates of a built-in model (`None`: a URDF model, or no model).
fn coordinates_of(model: &str) -> Option<usize> {
    mm_sim::models::built_in(model)
        .filter(|b| b.scenario.is_some())
        .map(|b| b.nv)
}

/// A two-point polyline: the trajectory slot of a scenario whose controller is stepped from
/// Python (the reference then comes from the caller).
fn placeholder_trajectory() -> Value {
    let mut t = Table::new();
    t.insert("kind".into(), Value::String("polyline".into()));
    let pt = |x: f64| Value::Array(vec![Value::Float(x), Value::Float(0.0), Value::Float(0.0)]);
    t.insert("points".into(), Value::Array(vec![pt(0.0), pt(1.0)]));
    t.insert("speed".into(), Value::Float(1.0));
    Value::Table(t)
}

/// The scenario that keyword arguments stand for: `model` with `initial.q = q0`, control
/// period `control_dt` (s), placeholder resolver, motion controller and trajectory, then
/// `overrides` (the tables given) applied and everything parsed, validated and built as
/// `mm-sim` does (`path` names it in messages, default `scenario.toml`).
pub(crate) fn kwargs_scenario(
    path: Option<PathBuf>,
    model: &str,
    q0: Vec<f64>,
    control_dt: f64,
    overrides: Vec<Override>,
) -> PyResult<Scenario> {
    let mut t = Table::new();
    t.insert(
        "description".into(),
        Value::String("built from keyword arguments (mm Python package)".into()),
    );
    t.insert("model".into(), Value::String(model.into()));
    // One control period, so that a bad `control_dt` is reported under its own key.
    let duration = if control_dt.is_finite() && control_dt > 0.0 {
        control_dt
    } else {
        1.0
    };
    t.insert("duration".into(), Value::Float(duration));
    t.insert("control_dt".into(), Value::Float(control_dt));
    let mut initial = Table::new();
    initial.insert(
        "q".into(),
        Value::Array(q0.into_iter().map(Value::Float).collect()),
    );
    t.insert("initial".into(), Value::Table(initial));
    t.insert("trajectory".into(), placeholder_trajectory());
    let kind = |k: &str| {
        let mut b = Table::new();
        b.insert("kind".into(), Value::String(k.into()));
        Value::Table(b)
    };
    let mut c = Table::new();
    c.insert("resolver".into(), kind("analytic"));
    c.insert("motion".into(), kind("inverse_dynamics"));
    t.insert("controller".into(), Value::Table(c));
    let text = toml::to_string(&t).map_err(value_error)?;
    let path = path.unwrap_or_else(|| PathBuf::from("scenario.toml"));
    Scenario::make(path, &text, &overrides)
}

fn table_override(key: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Override>> {
    let Some(obj) = obj else { return Ok(None) };
    match block_arg(key, obj, None)? {
        BlockArg::Table(t) => Ok(Some(Override::new(key, t))),
        BlockArg::Python(_) => Err(PyTypeError::new_err(format!("{key}: expected a dict"))),
    }
}

fn kind_of(o: &Override) -> Option<&str> {
    match &o.value {
        Value::Table(t) => t.get("kind").and_then(Value::as_str),
        _ => None,
    }
}

/// The whole-body controller of the thesis' Fig. 4.6 (observer → force law → composer →
/// resolver → composer → motion controller), stepped from Python.
///
/// `Controller(model, *, resolver, motion, observer=None, force_law=None, composer=None,
/// plant=None, planar=None, spatial=None, robot=None, control_dt=0.01, q0=None, path=None)`:
/// `model` is a scenario's `model` (`"planar3"`, `"spatial6"`, `"ridgeback_ur10"`,
/// `"urdf"`); each block is an `mm.blocks` spec (or a dict with `kind`): its table in a
/// scenario file. `force_law` and `resolver` may also be Python objects (see
/// `mm.blocks.UserForceLaw`, `UserResolver`). `plant`, `planar`, `spatial`, `robot` are
/// those tables (`plant` sets the gravity of the dynamics and the inverse-kinematics
/// defaults; with `Motion("inverse_kinematics")` it defaults to the servo plant).
/// `control_dt` (s) is the `dt` passed to the blocks, `q0` the initial configuration (the
/// heading of `heading = "initial"`; default zeros, required for `"urdf"`), `path` names
/// the scenario in messages and resolves relative files (default `scenario.toml`).
///
/// The arguments are the scenario they stand for (`Controller.scenario.text`), parsed,
/// validated and built by `mm-sim`: a bad key or value raises `mm.ScenarioError` with the
/// message of `mm-sim` for that override (`FILE: controller.force_law.k_i: …`).
/// `Controller.from_scenario(scenario, ...)` builds the controller of a scenario, blocks
/// optionally replaced.
#[pyclass(module = "mm")]
pub struct Controller {
    scenario: Scenario,
    /// In a mutex only so that the class is `Sync` (every method takes `&mut self`, which
    /// PyO3 borrows exclusively: a second thread gets a `RuntimeError`, never a race).
    ctrl: Mutex<BoxedController>,
    dt: f64,
    kind: CommandKind,
    base: BaseCoordinates,
    meas: Measurement,
    out: ControllerOutput,
    pending: Pending,
    /// The method slots of its Python blocks (for the garbage collector).
    python: Vec<Methods>,
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Controller")
            .field("scenario", &self.scenario)
            .field("control_dt", &self.dt)
            .field("command_kind", &self.kind)
            .finish_non_exhaustive()
    }
}

impl Controller {
    fn build(scenario: Scenario, py_blocks: &PythonBlocks<'_>) -> PyResult<Self> {
        let mut sim = Simulation::build(&scenario.loaded).map_err(scenario_error)?;
        let pending: Pending = Arc::new(Mutex::new(None));
        let python = py_blocks.plug(&mut sim, &pending)?;
        let (nq, nv) = (sim.nq(), sim.nv());
        let kind = sim.command_kind();
        let base = sim.base_coordinates();
        let dt = sim.control_dt();
        let mut out = ControllerOutput::new(CommandKind::Torque, nq, nv);
        out.command = mm_sim::mm_core::ActuatorCommand::zeros(kind, nq, nv);
        Ok(Self {
            scenario,
            ctrl: Mutex::new(sim.into_controller()),
            dt,
            kind,
            base,
            meas: Measurement::zeros(nq, nv),
            out,
            pending,
            python,
        })
    }

    /// The pending exception of a Python block, if any.
    fn raised(&self) -> Option<PyErr> {
        self.pending
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
    }

    fn read_joints(&mut self, q: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = vec_in("q", q)?;
        let v = vec_in("v", v)?;
        let (q, v) = (q.slice(), v.slice());
        let m = &mut self.meas;
        if q.len() != m.joints.q.len() || v.len() != m.joints.v.len() {
            let (what, exp, got) = if q.len() != m.joints.q.len() {
                ("q", m.joints.q.len(), q.len())
            } else {
                ("v", m.joints.v.len(), v.len())
            };
            return Err(value_error(MmError::DimensionMismatch {
                what,
                expected: exp,
                got,
            }));
        }
        m.joints.q.copy_from_slice(q);
        m.joints.v.copy_from_slice(v);
        Ok(())
    }
}

#[pymethods]
impl Controller {
    /// Garbage-collector support: the Python blocks' methods (which may reference this
    /// controller, e.g. a block that keeps its controller) are visited...
    fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
        for slot in &self.python {
            // A slot in use by a call on this thread is skipped: visiting less keeps the
            // objects alive, never frees them early.
            if let Ok(guard) = slot.try_lock() {
                for m in guard.iter().flatten() {
                    visit.call(m)?;
                }
            }
        }
        Ok(())
    }

    /// ...and dropped to break such a cycle (a controller cleared this way reports it
    /// at its next step).
    fn __clear__(&mut self) {
        for slot in &self.python {
            slot.lock().unwrap_or_else(PoisonError::into_inner).take();
        }
    }

    #[new]
    #[pyo3(signature = (model, *, resolver, motion, observer = None, force_law = None, composer = None, plant = None, planar = None, spatial = None, robot = None, control_dt = 0.01, q0 = None, path = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &str,
        resolver: &Bound<'_, PyAny>,
        motion: &Bound<'_, PyAny>,
        observer: Option<&Bound<'_, PyAny>>,
        force_law: Option<&Bound<'_, PyAny>>,
        composer: Option<&Bound<'_, PyAny>>,
        plant: Option<&Bound<'_, PyAny>>,
        planar: Option<&Bound<'_, PyAny>>,
        spatial: Option<&Bound<'_, PyAny>>,
        robot: Option<&Bound<'_, PyAny>>,
        control_dt: f64,
        q0: Option<Vec<f64>>,
        path: Option<PathBuf>,
    ) -> PyResult<Self> {
        let q0 = match (q0, coordinates_of(model)) {
            (Some(q), _) => q,
            (None, Some(n)) => vec![0.0; n],
            (None, None) if model == "urdf" => {
                return Err(PyValueError::new_err(
                    "q0: needed for model = \"urdf\" (the initial configuration, one value per coordinate)",
                ))
            }
            (None, None) => Vec::new(),
        };
        let mut overrides = Vec::new();
        for (key, obj) in [("planar", planar), ("spatial", spatial), ("robot", robot)] {
            overrides.extend(table_override(key, obj)?);
        }
        let plant = table_override("plant", plant)?;
        let (mut blocks, py_blocks) = BlockArgs {
            resolver: Some(resolver),
            observer,
            force_law,
            composer,
            motion: Some(motion),
        }
        .split()?;
        let ik = blocks
            .iter()
            .any(|o| o.key == "controller.motion" && kind_of(o) == Some("inverse_kinematics"));
        match plant {
            Some(p) => overrides.push(p),
            // The inverse-kinematics controller commands positions: the servo plant's.
            None if ik => {
                let mut t = Table::new();
                t.insert("kind".into(), Value::String("servo".into()));
                overrides.push(Override::new("plant", Value::Table(t)));
            }
            None => {}
        }
        for o in &mut blocks {
            // The bypass's base trajectory is a closed-loop input; stepped from Python the
            // base reference is `step`'s `base_p`.
            if o.key == "controller.resolver" && kind_of(o) == Some("bypass") {
                if let Value::Table(t) = &mut o.value {
                    t.entry("base").or_insert_with(placeholder_trajectory);
                }
            }
        }
        overrides.extend(blocks);
        let sc = kwargs_scenario(path, model, q0, control_dt, overrides)?;
        Self::build(sc, &py_blocks)
    }

    /// Pickling and `copy.deepcopy` keep the configuration, not the state: the copy is a
    /// fresh controller of the same scenario (`Controller.from_scenario(scenario)`, as after
    /// `reset()`). A controller with Python blocks is not picklable (`TypeError`).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<crate::model::Reduced<'py, (Scenario,)>> {
        let c = slf.borrow();
        if !c.python.is_empty() {
            return Err(PyTypeError::new_err(
                "a Controller with Python blocks cannot be pickled (pickle the scenario and the blocks instead)",
            ));
        }
        let ctor = slf.get_type().getattr("from_scenario")?;
        Ok((ctor, (c.scenario.clone(),)))
    }

    /// The controller of a scenario (`mm.Scenario`), with any of its blocks replaced
    /// (a spec or dict: the table; a Python object: a Python block).
    #[staticmethod]
    #[pyo3(signature = (scenario, *, resolver = None, observer = None, force_law = None, composer = None, motion = None))]
    fn from_scenario(
        scenario: &Scenario,
        resolver: Option<&Bound<'_, PyAny>>,
        observer: Option<&Bound<'_, PyAny>>,
        force_law: Option<&Bound<'_, PyAny>>,
        composer: Option<&Bound<'_, PyAny>>,
        motion: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (overrides, py_blocks) = BlockArgs {
            resolver,
            observer,
            force_law,
            composer,
            motion,
        }
        .split()?;
        let sc = if overrides.is_empty() {
            scenario.clone()
        } else {
            scenario.overridden(&overrides)?
        };
        Self::build(sc, &py_blocks)
    }

    /// One control period at time `t` (s): joint state `q` (nq,), `v` (nv,), measured force
    /// `f` (3,) N in W, the reference `p` (3,) with `v_ref`, `a_ref` (default 0): p_WE in
    /// W, or with `base_p` (and `base_v`, `base_a`) the arm target in the arm frame and the
    /// base pose (thesis §4.4, for the bypass). The base pose of the measurement is `q` at
    /// the base coordinates. Returns the command: τ (nv,) for a torque controller, the
    /// velocity set-point (nv,) for inverse kinematics (its position set-point:
    /// `command_q`); `out=` writes it in place.
    #[pyo3(signature = (t, q, v, f, p, v_ref = None, a_ref = None, *, base_p = None, base_v = None, base_a = None, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        f: &Bound<'py, PyAny>,
        p: &Bound<'py, PyAny>,
        v_ref: Option<&Bound<'py, PyAny>>,
        a_ref: Option<&Bound<'py, PyAny>>,
        base_p: Option<&Bound<'py, PyAny>>,
        base_v: Option<&Bound<'py, PyAny>>,
        base_a: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !t.is_finite() {
            return Err(PyValueError::new_err("t is not finite"));
        }
        self.read_joints(q, v)?;
        self.meas.force = Vector3::from(fixed::<3>("f", f)?);
        for (j, idx) in self.base.as_array().into_iter().enumerate() {
            self.meas.base_pose[j] = idx.map_or(0.0, |i| self.meas.joints.q[i]);
        }
        self.meas
            .check(self.meas.joints.q.len(), self.meas.joints.v.len())
            .map_err(value_error)?;
        let reference = reference_of(p, v_ref, a_ref, base_p, base_v, base_a)?;
        let input = ControllerInput {
            reference: &reference,
            measurement: &self.meas,
        };
        let ctrl = self.ctrl.get_mut().unwrap_or_else(PoisonError::into_inner);
        let r = ctrl.update(t, self.dt, &input, &mut self.out);
        if let Some(e) = self.raised() {
            return Err(e);
        }
        r.map_err(value_error)?;
        let c = &self.out.command;
        let u: &DVector<f64> = if self.kind == CommandKind::Torque {
            &c.tau
        } else {
            &c.v
        };
        vec_out(py, u.as_slice(), out)
    }

    /// Resets every block (resolver, observer, force law, composer, motion controller; a
    /// Python block's `reset()` is called): the next step behaves as the first.
    fn reset(&mut self) -> PyResult<()> {
        self.ctrl
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .reset();
        match self.raised() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Supplies Eq. (4.11)'s position error `e = p_d − p_WE` (3,), m in W, to the observer
    /// for the next step (observers with `position_error`; the others ignore it).
    fn set_position_error(&mut self, e: &Bound<'_, PyAny>) -> PyResult<()> {
        let e = Vector3::from(fixed::<3>("e", e)?);
        self.ctrl
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .observer
            .set_position_error(&e);
        Ok(())
    }

    /// The scenario the controller was built from (`text`: every table).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// Control period `dt` passed to the blocks, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.dt
    }

    /// `"torque"` (τ) or `"position"` (q/v set-points).
    #[getter]
    fn command_kind(&self) -> &'static str {
        if self.kind == CommandKind::Torque {
            "torque"
        } else {
            "position"
        }
    }

    /// Number of position coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.meas.joints.q.len()
    }

    /// Number of velocity coordinates.
    #[getter]
    fn nv(&self) -> usize {
        self.meas.joints.v.len()
    }

    /// The torque command τ (nv,) of the last step (N·m, N).
    #[getter]
    fn command_tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.out.command.tau.as_slice())
    }

    /// The position set-point (nq,) of the last step (inverse kinematics).
    #[getter]
    fn command_q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.out.command.q.as_slice())
    }

    /// The velocity set-point (nv,) of the last step (inverse kinematics).
    #[getter]
    fn command_v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.out.command.v.as_slice())
    }

    /// The force law's offset p_f (3,) of the last step, m in W.
    #[getter]
    fn p_f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.out.p_f.as_slice())
    }

    /// The observer's desired force f_d (3,) of the last step, N in W.
    #[getter]
    fn f_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.out.contact.f_desired.as_slice())
    }

    /// The observer's filtered force (3,) of the last step, N in W.
    #[getter]
    fn f_filtered<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.out.contact.f_filtered.as_slice())
    }

    /// The observer's contact flags per axis of W.
    #[getter]
    fn in_contact(&self) -> [bool; 3] {
        self.out.contact.in_contact
    }

    /// The resolver's split of the last step, before composition.
    #[getter]
    fn split_resolved(&self) -> PySplit {
        PySplit {
            inner: self.out.split_resolved,
        }
    }

    /// The split the motion controller tracked in the last step (after composition).
    #[getter]
    fn split(&self) -> PySplit {
        PySplit {
            inner: self.out.split,
        }
    }

    /// The reference after `Composer.before_resolution` in the last step.
    #[getter]
    fn reference(&self) -> PyResult<PyReference> {
        PyReference::of(&self.out.reference).map_err(value_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(scenario={:?}, control_dt={}, command_kind={:?})",
            self.scenario.loaded.file(),
            self.dt,
            self.command_kind()
        )
    }
}

/// Runs `scenario` with the Python blocks plugged in, holding the GIL (each control step
/// calls back into Python). Returns the summary and trace, or the Python exception of a
/// block (with a note naming the step) or the scenario error.
pub(crate) fn run_with_python(
    py: Python<'_>,
    scenario: &Scenario,
    blocks: &PythonBlocks<'_>,
    progress: Option<&Py<PyAny>>,
    steps: usize,
) -> PyResult<(mm_sim::output::summary::Summary, mm_sim::output::Trace)> {
    let mut sim = Simulation::build(&scenario.loaded).map_err(scenario_error)?;
    let pending: Pending = Arc::new(Mutex::new(None));
    // The slots die with this call (no cycle can outlive it).
    let _slots = blocks.plug(&mut sim, &pending)?;
    let mut cb_err: Option<PyErr> = None;
    let result = {
        let mut cb = |k: usize| {
            if let (Some(p), None) = (progress, &cb_err) {
                if let Err(e) = p.call1(py, (k, steps)) {
                    cb_err = Some(e);
                }
            }
        };
        sim.run(&mut cb)
    };
    if let Some(e) = pending.lock().unwrap_or_else(|e| e.into_inner()).take() {
        if let Err(mm_sim::scenario::ScenarioError::Run { file, t, stage, .. }) = &result {
            let note = PyString::new(
                py,
                &format!("raised by a Python block, run at t = {t:.3} s ({stage}) of {file}"),
            );
            // `add_note` exists from Python 3.11 (the package's minimum).
            e.value(py).call_method1("add_note", (note,))?;
        }
        return Err(e);
    }
    if let Some(e) = cb_err {
        return Err(e);
    }
    let trace = result.map_err(scenario_error)?;
    Ok((
        mm_sim::output::summary::Summary::of(&sim.name, &trace),
        trace,
    ))
}

/// The kinds of a block table registered in the scenario parser's registry;
/// `mm.blocks.kinds`.
#[pyfunction]
pub fn block_kinds(key: &str) -> PyResult<Vec<String>> {
    mm_sim::registry::Registry::builtin()
        .kinds_of(key)
        .map(|k| k.into_iter().map(str::to_string).collect())
        .ok_or_else(|| PyValueError::new_err(format!("{key}: no block table of that name")))
}

/// The keys (besides `kind`) of a block table of kind `kind`, from the scenario schema of
/// the registry; `mm.blocks.fields`.
#[pyfunction]
pub fn block_fields(key: &str, kind: &str) -> PyResult<Vec<String>> {
    mm_sim::registry::Registry::builtin()
        .keys_of(key, kind)
        .ok_or_else(|| PyValueError::new_err(format!("{key}: no kind `{kind}`")))
}
