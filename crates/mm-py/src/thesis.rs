//! `mm.PlanarModel` and `mm.SpatialModel`: the thesis' closed-form models (§3.1, §3.2) with
//! their ρ maps (Eq. 3.4-3.6, 3.16-3.19, 4.6; errata fixed) and rigid-body dynamics.
//!
//! Both are built from keyword arguments through the scenario parser of `mm-sim`: the
//! geometry and inertial keys are those of the `[planar]` / `[spatial]` tables, `rho_min`,
//! `delta`, `margin` those of `[controller.resolver]` and `gravity` that of `[plant]`, so
//! a model made here is exactly the model of a scenario with the same tables, and a bad
//! value fails with the message `mm-sim` prints for it (the dotted key named).
#![allow(non_snake_case)]

use crate::arrays::{fixed, mat_out, vec_in, vec_out};
use crate::model::value_error;
use crate::scenario::{scenario_error, to_toml_named, Scenario};
use mm_dynamics::{PlanarDynamics, TreeDynamics};
use mm_kinematics::{Elbow, PlanarRhoMap, SpatialRhoMap};
use mm_sim::blocks::ModelCtx;
use mm_sim::mm_core::na::{DMatrix, DVector, Isometry3, Vector2, Vector3, Vector6};
use mm_sim::mm_core::{Dynamics, Kinematics, MmError};
use mm_sim::models::SPATIAL6_PERM;
use mm_sim::scenario::ModelName;
use mm_sim::sweep::Override;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict, PyTuple};
use std::path::PathBuf;

/// The keys of `[controller.resolver]` that set the ρ limits of the map.
const RHO_KEYS: [&str; 3] = ["rho_min", "delta", "margin"];

/// The model context of a validated scenario (what `Simulation::build` builds first).
pub(crate) fn model_ctx(sc: &Scenario) -> PyResult<ModelCtx> {
    let loaded = &sc.loaded;
    let s = &loaded.scenario;
    let file = loaded.file();
    let limits = s
        .controller
        .resolver
        .declared()
        .rho_limits(s.model == ModelName::Planar3)
        .map_err(|error| {
            scenario_error(mm_sim::scenario::ScenarioError::Model {
                file: file.clone(),
                key: "controller.resolver".into(),
                error,
            })
        })?;
    ModelCtx::build(s, &file, loaded.dir(), limits, s.plant.declared().gravity)
        .map_err(scenario_error)
}

/// The overrides of a model's keyword arguments: `rho_min`, `delta`, `margin` under
/// `controller.resolver`, `gravity` under `plant`, the others under `table`.
fn model_overrides(table: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<Override>> {
    let mut o = Vec::new();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            if v.is_none() {
                continue;
            }
            let k: String = k.extract()?;
            let key = if RHO_KEYS.contains(&k.as_str()) {
                format!("controller.resolver.{k}")
            } else if k == "gravity" {
                // The default plant (`dynamic`), named: a `[plant]` table needs its kind.
                o.push(Override::new(
                    "plant.kind",
                    toml::Value::String("dynamic".into()),
                ));
                "plant.gravity".to_string()
            } else {
                format!("{table}.{k}")
            };
            let value = to_toml_named(&key, &v)?;
            o.push(Override::new(key, value));
        }
    }
    Ok(o)
}

/// The scenario a model's keyword arguments stand for (`model`, `nq` zeros as `initial.q`).
fn model_scenario(
    model: &str,
    nq: usize,
    table: &str,
    path: Option<PathBuf>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let overrides = model_overrides(table, kwargs)?;
    crate::blocks::kwargs_scenario(path, model, vec![0.0; nq], 0.01, overrides)
}

fn elbow_of(name: &str) -> PyResult<Elbow> {
    match name {
        "up" => Ok(Elbow::Up),
        "down" => Ok(Elbow::Down),
        _ => Err(PyValueError::new_err(format!(
            "elbow: expected \"up\" or \"down\", got {name:?}"
        ))),
    }
}

fn jets(j: [mm_kinematics::rho::EdgeJet; 2]) -> [(f64, f64, f64); 2] {
    j.map(|e| (e.value, e.d1, e.d2))
}

/// The kinematics and dynamics of a thesis model.
#[derive(Debug)]
enum Kin {
    Planar(mm_kinematics::PlanarModel, Box<PlanarDynamics>),
    Spatial(
        mm_kinematics::SpatialModel,
        Result<Box<TreeDynamics>, MmError>,
    ),
}

/// What the two model classes share: FK, Jacobian, J̇v and the dynamics, with buffers.
#[pyclass(module = "mm", subclass)]
#[derive(Debug)]
pub struct ThesisModel {
    kin: Kin,
    scenario: Scenario,
    x_we: Isometry3<f64>,
    j: DMatrix<f64>,
    dj: Vector6<f64>,
    m: DMatrix<f64>,
    c: DVector<f64>,
    scratch: DVector<f64>,
}

impl ThesisModel {
    fn new(kin: Kin, scenario: Scenario) -> Self {
        let n = match &kin {
            Kin::Planar(..) => 3,
            Kin::Spatial(..) => 6,
        };
        Self {
            kin,
            scenario,
            x_we: Isometry3::identity(),
            j: DMatrix::zeros(6, n),
            dj: Vector6::zeros(),
            m: DMatrix::zeros(n, n),
            c: DVector::zeros(n),
            scratch: DVector::zeros(n),
        }
    }

    fn kinematics(&mut self) -> &mut dyn Kinematics {
        match &mut self.kin {
            Kin::Planar(m, _) => m,
            Kin::Spatial(m, _) => m,
        }
    }

    fn dynamics(&mut self) -> PyResult<&mut dyn Dynamics> {
        match &mut self.kin {
            Kin::Planar(_, d) => Ok(&mut **d),
            Kin::Spatial(_, Ok(d)) => Ok(&mut **d),
            Kin::Spatial(_, Err(e)) => Err(value_error(*e)),
        }
    }
}

#[pymethods]
impl ThesisModel {
    /// Number of position coordinates.
    #[getter]
    fn nq(&self) -> usize {
        self.c.len()
    }

    /// Number of velocity coordinates.
    #[getter]
    fn nv(&self) -> usize {
        self.c.len()
    }

    /// The scenario the keyword arguments stand for (its `text` shows every table).
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// End-effector pose at `q`: `(p_WE (3,) m, R_WE (3, 3))` in W (Eq. 3.3 / 3.15).
    fn ee_pose<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        {
            let q = vec_in("q", q)?;
            let mut x = self.x_we;
            self.kinematics()
                .ee_pose(q.slice(), &mut x)
                .map_err(value_error)?;
            self.x_we = x;
        }
        let x = self.x_we;
        let p = vec_out(py, x.translation.vector.as_slice(), None)?;
        let r = x.rotation.to_rotation_matrix();
        let r = mat_out(py, 3, 3, |i, k| r[(i, k)], None)?;
        PyTuple::new(py, [p, r])
    }

    /// End-effector position `p_WE` (3,), m, in W.
    #[pyo3(signature = (q, out = None))]
    fn ee_position<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let p = {
            let q = vec_in("q", q)?;
            self.kinematics()
                .ee_position(q.slice())
                .map_err(value_error)?
        };
        vec_out(py, p.as_slice(), out)
    }

    /// End-effector Jacobian `J_WE(q)` (6, nv): rows 0-2 the linear velocity of the EE, rows
    /// 3-5 its angular velocity, in W (Eq. 3.2 / 3.14 with the base columns).
    #[pyo3(signature = (q, out = None))]
    fn ee_jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        {
            let q = vec_in("q", q)?;
            let mut j = std::mem::take(&mut self.j);
            let r = self.kinematics().ee_jacobian(q.slice(), &mut j);
            self.j = j;
            r.map_err(value_error)?;
        }
        let j = &self.j;
        mat_out(py, 6, j.ncols(), |r, c| j[(r, c)], out)
    }

    /// `J̇_WE(q, v) v` (6,): the EE's classical linear (m/s²) and angular (rad/s²)
    /// acceleration at q̈ = 0, in W.
    #[pyo3(signature = (q, v, out = None))]
    fn ee_jdot_v<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        {
            let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
            let mut dj = self.dj;
            self.kinematics()
                .ee_jdot_v(q.slice(), v.slice(), &mut dj)
                .map_err(value_error)?;
            self.dj = dj;
        }
        vec_out(py, self.dj.as_slice(), out)
    }

    /// Joint-space mass matrix M(q) (nv, nv) (planar: Eq. 3.7-3.11 in closed form;
    /// spatial: the tree of `models/spatial6.urdf` in the thesis' coordinate order).
    #[pyo3(signature = (q, out = None))]
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        {
            let q = vec_in("q", q)?;
            let mut m = std::mem::take(&mut self.m);
            let r = self
                .dynamics()
                .and_then(|d| d.mass_matrix(q.slice(), &mut m).map_err(value_error));
            self.m = m;
            r?;
        }
        let m = &self.m;
        mat_out(py, m.nrows(), m.ncols(), |r, c| m[(r, c)], out)
    }

    /// Coriolis and centrifugal vector `C(q, v) v` (nv,).
    #[pyo3(signature = (q, v, out = None))]
    fn coriolis<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        {
            let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
            let mut c = std::mem::take(&mut self.c);
            let r = self.dynamics().and_then(|d| {
                d.coriolis(q.slice(), v.slice(), &mut c)
                    .map_err(value_error)
            });
            self.c = c;
            r?;
        }
        vec_out(py, self.c.as_slice(), out)
    }

    /// Gravity vector `G(q)` (nv,), with the model's gravity (`gravity`, m/s²).
    #[pyo3(signature = (q, out = None))]
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        {
            let q = vec_in("q", q)?;
            let mut c = std::mem::take(&mut self.c);
            let r = self
                .dynamics()
                .and_then(|d| d.gravity(q.slice(), &mut c).map_err(value_error));
            self.c = c;
            r?;
        }
        vec_out(py, self.c.as_slice(), out)
    }

    /// Nonlinear effects `C(q, v) v + G(q)` (nv,).
    #[pyo3(signature = (q, v, out = None))]
    fn nonlinear_effects<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        {
            let (q, v) = (vec_in("q", q)?, vec_in("v", v)?);
            let (mut c, mut s) = (
                std::mem::take(&mut self.c),
                std::mem::take(&mut self.scratch),
            );
            let r = self.dynamics().and_then(|d| {
                d.nonlinear_effects(q.slice(), v.slice(), &mut c, &mut s)
                    .map_err(value_error)
            });
            (self.c, self.scratch) = (c, s);
            r?;
        }
        vec_out(py, self.c.as_slice(), out)
    }
}

/// The thesis' planar 3-DoF mobile manipulator (§3.1), `q = [q1, q2, x_b]`, in the x-y plane
/// of W, with its ρ map.
#[pyclass(module = "mm", extends = ThesisModel)]
#[derive(Debug)]
pub struct PlanarModel {
    map: PlanarRhoMap,
}

#[pymethods]
impl PlanarModel {
    /// Keyword arguments: the `[planar]` keys `l1`, `l2` (m, default 3.5), `d`, `h` (m,
    /// default 0), `m0` (kg, default 10), `m1`, `m2` (default 5), `c1`, `c2`, `i1`, `i2`; the
    /// ρ limits `rho_min` (m, default 1), `delta` (m, default 1.5), `margin` (m, default
    /// 0.01); `gravity` (m/s², default 9.81, along −y). `path` names the scenario in
    /// error messages (default `scenario.toml`).
    #[new]
    #[pyo3(signature = (*, path = None, **kwargs))]
    fn new(
        path: Option<PathBuf>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let sc = model_scenario("planar3", 3, "planar", path, kwargs)?;
        match model_ctx(&sc)? {
            ModelCtx::Planar {
                model,
                dynamics,
                map,
            } => Ok(PyClassInitializer::from(ThesisModel::new(
                Kin::Planar(model, Box::new(dynamics)),
                sc,
            ))
            .add_subclass(PlanarModel { map })),
            _ => Err(PyTypeError::new_err("not a planar model")),
        }
    }

    /// Link lengths `(l1, l2)`, m.
    #[getter]
    fn lengths(&self) -> (f64, f64) {
        let m = self.map.model();
        (m.l1(), m.l2())
    }

    /// Offset `d` of the arm base from the base position along x (m) and its height `h` (m).
    #[getter]
    fn offset(&self) -> (f64, f64) {
        let m = self.map.model();
        (m.d(), m.h())
    }

    /// The ρ limits `(rho_min, margin, delta)`, m.
    #[getter]
    fn rho_limits(&self) -> (f64, f64, f64) {
        let l = self.map.limits();
        (l.rho_min(), l.margin(), l.delta())
    }

    /// Manipulability-optimal distance arm base → EE, `d_opt = sqrt(l1² + l2²)`, m (Eq. 4.5).
    #[getter]
    fn d_opt(&self) -> f64 {
        self.map.model().d_opt()
    }

    /// Eq. (3.1): the EE in the arm frame, `p_AE = (x, y)` (m).
    fn arm_fk(&self, q1: f64, q2: f64) -> PyResult<(f64, f64)> {
        let p = self.map.model().arm_fk(q1, q2).map_err(value_error)?;
        Ok((p.x, p.y))
    }

    /// Eq. (4.5): manipulability `l1 l2 |sin q2|`, m².
    fn manipulability(&self, q2: f64) -> PyResult<f64> {
        self.map.model().manipulability(q2).map_err(value_error)
    }

    /// Eq. (3.4): `((x_WE, y_WE), ρ)` of `q`, ρ = x_WE − (x_b + d) (m).
    fn rho_of_q(&self, q: &Bound<'_, PyAny>) -> PyResult<((f64, f64), f64)> {
        let q = fixed::<3>("q", q)?;
        let (p, rho) = self.map.rho_of_q(&q).map_err(value_error)?;
        Ok(((p.x, p.y), rho))
    }

    /// Eq. (3.4) from a known EE position: ρ = x_WE − (x_b + d), m.
    fn rho_of_ee(&self, x_we: f64, x_b: f64) -> PyResult<f64> {
        self.map.rho_of_ee(x_we, x_b).map_err(value_error)
    }

    /// Eq. (3.5): the base position `x_b = x_WE − ρ − d`, m.
    fn base_of_rho(&self, x_we: f64, rho: f64) -> PyResult<f64> {
        self.map.base_of_rho(x_we, rho).map_err(value_error)
    }

    /// The arm target `p_AE = (ρ, y_WE − h)` (m, arm frame) of `p_WE = (x, y)` and ρ.
    fn arm_target(&self, p_we: &Bound<'_, PyAny>, rho: f64) -> PyResult<(f64, f64)> {
        let p = fixed::<2>("p_WE", p_we)?;
        let a = self
            .map
            .arm_target(&Vector2::new(p[0], p[1]), rho)
            .map_err(value_error)?;
        Ok((a.x, a.y))
    }

    /// The configuration `[q1, q2, x_b]` that puts the EE at `p_WE = (x, y)` with reach ρ on
    /// the elbow branch `"up"` (q2 ≤ 0, the thesis' posture) or `"down"`.
    #[pyo3(signature = (p_we, rho, elbow = "up"))]
    fn q_of_rho(&self, p_we: &Bound<'_, PyAny>, rho: f64, elbow: &str) -> PyResult<[f64; 3]> {
        let p = fixed::<2>("p_WE", p_we)?;
        self.map
            .q_of_rho(&Vector2::new(p[0], p[1]), rho, elbow_of(elbow)?)
            .map_err(value_error)
    }

    /// Eq. (3.6), errata fixed: `(ρ_lo, ρ_hi)` (m) at EE height `y` (m, in W).
    fn rho_bounds(&self, y: f64) -> PyResult<[f64; 2]> {
        self.map.rho_bounds(y).map_err(value_error)
    }

    /// Eq. (4.6): the manipulability-optimal ρ at height `y` (m), or `None` above `d_opt`.
    fn rho_opt(&self, y: f64) -> PyResult<Option<f64>> {
        self.map.rho_opt(y).map_err(value_error)
    }

    /// Eq. (4.6), errata fixed: the manipulability band `(lo, hi)` (m) at height `y`.
    fn manipulability_band(&self, y: f64) -> PyResult<[f64; 2]> {
        self.map.manipulability_band(y).map_err(value_error)
    }

    /// `rho_bounds` with the first two derivatives of each edge with respect to the height:
    /// `((lo, dlo/dy, d²lo/dy²), (hi, …))`.
    fn rho_bounds_jet(&self, y: f64) -> PyResult<[(f64, f64, f64); 2]> {
        self.map.rho_bounds_jet(y).map(jets).map_err(value_error)
    }

    /// `manipulability_band` with the first two height derivatives of each edge.
    fn manipulability_band_jet(&self, y: f64) -> PyResult<[(f64, f64, f64); 2]> {
        self.map
            .manipulability_band_jet(y)
            .map(jets)
            .map_err(value_error)
    }

    fn __repr__(slf: PyRef<'_, Self>) -> String {
        let m = slf.map.model();
        format!(
            "PlanarModel(l1={}, l2={}, d={}, h={})",
            m.l1(),
            m.l2(),
            m.d(),
            m.h()
        )
    }
}

/// The thesis' spatial 6-DoF model (§3.2: UR10 joints 1-3 on an omnidirectional base),
/// `q = [q1, q2, q3, x_b, y_b, θ]`, with its ρ maps.
#[pyclass(module = "mm", extends = ThesisModel)]
#[derive(Debug)]
pub struct SpatialModel {
    map: SpatialRhoMap,
}

#[pymethods]
impl SpatialModel {
    /// Keyword arguments: the `[spatial]` keys `l1` (shoulder height, m, default 0.7803),
    /// `l2` (0.612), `l3` (0.5723), `d` (mount offset, 0.27); the ρ1 limits `rho_min` (m,
    /// default 0.3), `delta` (0.2), `margin` (0.01); `gravity` (m/s², default 9.81, along
    /// −z). The dynamics exist with the default geometry only (`models/spatial6.urdf`).
    #[new]
    #[pyo3(signature = (*, path = None, **kwargs))]
    fn new(
        path: Option<PathBuf>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyClassInitializer<Self>> {
        let sc = model_scenario("spatial6", 6, "spatial", path, kwargs)?;
        match model_ctx(&sc)? {
            ModelCtx::Spatial {
                model,
                map,
                tree,
                gravity_W,
            } => {
                let dynamics = match tree {
                    Some(t) => TreeDynamics::new(t, gravity_W)
                        .and_then(|d| d.with_permutation(&SPATIAL6_PERM))
                        .map(Box::new),
                    None => Err(MmError::Unsupported(
                        "spatial6 has rigid-body dynamics only with the default geometry (models/spatial6.urdf)",
                    )),
                };
                Ok(
                    PyClassInitializer::from(ThesisModel::new(Kin::Spatial(model, dynamics), sc))
                        .add_subclass(SpatialModel { map }),
                )
            }
            _ => Err(PyTypeError::new_err("not a spatial model")),
        }
    }

    /// `(l1, l2, l3)`: shoulder height, upper-arm and forearm lengths, m.
    #[getter]
    fn lengths(&self) -> (f64, f64, f64) {
        let m = self.map.model();
        (m.l1(), m.l2(), m.l3())
    }

    /// Mount offset `d` along the base's x axis, m.
    #[getter]
    fn offset(&self) -> f64 {
        self.map.model().d()
    }

    /// The ρ1 limits `(rho_min, margin, delta)`, m.
    #[getter]
    fn rho_limits(&self) -> (f64, f64, f64) {
        let l = self.map.limits();
        (l.rho_min(), l.margin(), l.delta())
    }

    /// Manipulability-optimal distance shoulder → EE, `sqrt(l2² + l3²)`, m.
    #[getter]
    fn d_opt(&self) -> f64 {
        self.map.model().d_opt()
    }

    /// The arm base position `p_WA` (3,) in W of the base pose `(x_b, y_b, θ)` (m, m, rad).
    fn arm_base(&self, x_b: f64, y_b: f64, theta: f64) -> PyResult<[f64; 3]> {
        let p = self
            .map
            .model()
            .arm_base_W(x_b, y_b, theta)
            .map_err(value_error)?;
        Ok([p.x, p.y, p.z])
    }

    /// Eq. (3.16): `(p_WE (3,), [ρ1, ρ2, ρ3])` of `q` (m, rad, rad).
    fn rho_of_q(&self, q: &Bound<'_, PyAny>) -> PyResult<([f64; 3], [f64; 3])> {
        let q = fixed::<6>("q", q)?;
        let (p, rho) = self.map.rho_of_q(&q).map_err(value_error)?;
        Ok(([p.x, p.y, p.z], rho))
    }

    /// Eq. (3.16) from a known EE position `p_WE` and base pose `(x_b, y_b, θ)`.
    fn rho_of_ee(&self, p_we: &Bound<'_, PyAny>, base: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
        let p = Vector3::from(fixed::<3>("p_WE", p_we)?);
        let b = Vector3::from(fixed::<3>("base", base)?);
        self.map.rho_of_ee(&p, &b).map_err(value_error)
    }

    /// Eq. (3.19): the base pose `(x_b, y_b, θ)` that puts the arm base at horizontal
    /// distance ρ1 from `p_WE` in the direction ρ2 + θ.
    fn base_of_rho(
        &self,
        p_we: &Bound<'_, PyAny>,
        rho1: f64,
        rho2: f64,
        theta: f64,
    ) -> PyResult<[f64; 3]> {
        let p = Vector3::from(fixed::<3>("p_WE", p_we)?);
        let b = self
            .map
            .base_of_rho(&p, rho1, rho2, theta)
            .map_err(value_error)?;
        Ok([b.x, b.y, b.z])
    }

    /// The arm target `p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z_WE)` (m, arm frame).
    fn arm_target(&self, p_we: &Bound<'_, PyAny>, rho1: f64, rho2: f64) -> PyResult<[f64; 3]> {
        let p = Vector3::from(fixed::<3>("p_WE", p_we)?);
        let a = self.map.arm_target(&p, rho1, rho2).map_err(value_error)?;
        Ok([a.x, a.y, a.z])
    }

    /// The configuration `q` for `p_WE`, ρ1, ρ2, heading θ and elbow branch `"up"`/`"down"`.
    #[pyo3(signature = (p_we, rho1, rho2, theta, elbow = "up"))]
    fn q_of_rho(
        &self,
        p_we: &Bound<'_, PyAny>,
        rho1: f64,
        rho2: f64,
        theta: f64,
        elbow: &str,
    ) -> PyResult<[f64; 6]> {
        let p = Vector3::from(fixed::<3>("p_WE", p_we)?);
        self.map
            .q_of_rho(&p, rho1, rho2, theta, elbow_of(elbow)?)
            .map_err(value_error)
    }

    /// Eq. (3.17), errata fixed: `(ρ1_lo, ρ1_hi)` (m) at EE height `z` (m, in W).
    fn rho_bounds(&self, z: f64) -> PyResult<[f64; 2]> {
        self.map.rho1_bounds(z).map_err(value_error)
    }

    /// Eq. (4.6): the manipulability-optimal ρ1 at height `z`, or `None`.
    fn rho_opt(&self, z: f64) -> PyResult<Option<f64>> {
        self.map.rho1_opt(z).map_err(value_error)
    }

    /// Eq. (4.6), errata fixed: the manipulability band on ρ1 at height `z`, m.
    fn manipulability_band(&self, z: f64) -> PyResult<[f64; 2]> {
        self.map.manipulability_band(z).map_err(value_error)
    }

    /// `rho_bounds` with the first two height derivatives of each edge.
    fn rho_bounds_jet(&self, z: f64) -> PyResult<[(f64, f64, f64); 2]> {
        self.map.rho1_bounds_jet(z).map(jets).map_err(value_error)
    }

    /// `manipulability_band` with the first two height derivatives of each edge.
    fn manipulability_band_jet(&self, z: f64) -> PyResult<[(f64, f64, f64); 2]> {
        self.map
            .manipulability_band_jet(z)
            .map(jets)
            .map_err(value_error)
    }

    fn __repr__(slf: PyRef<'_, Self>) -> String {
        let m = slf.map.model();
        format!(
            "SpatialModel(l1={}, l2={}, l3={}, d={})",
            m.l1(),
            m.l2(),
            m.l3(),
            m.d()
        )
    }
}
