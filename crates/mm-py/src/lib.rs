//! # mm-py
//!
//! The native part (`mm._mm`) of the Python package `mm`: URDF and built-in models, the
//! kinematics and dynamics algorithms on NumPy float64 arrays ([`model`]), and scenarios,
//! overrides and sweeps ([`scenario`]). The pure-Python part (`python/mm/`) adds the
//! result types and `mm.sweep` on any `concurrent.futures.Executor` or Dask client.
//!
//! The thesis models and the controller pipeline ([`thesis`], [`blocks`]): `mm.PlanarModel`,
//! `mm.SpatialModel` (FK, Jacobian, ρ maps, dynamics) and `mm.Controller`, composed of the
//! scenario blocks given by keyword arguments and of force laws and resolvers written in
//! Python, stepped from Python or run in a scenario.
//!
//! Errors of the Rust library become `ValueError` with the same message (scenario errors:
//! `mm.ScenarioError`, a `ValueError`).

pub mod arrays;
pub mod blocks;
pub mod model;
pub mod scenario;
pub mod thesis;

use pyo3::prelude::*;

/// The native module `mm._mm`.
#[pymodule]
fn _mm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_class::<model::Data>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<thesis::ThesisModel>()?;
    m.add_class::<thesis::PlanarModel>()?;
    m.add_class::<thesis::SpatialModel>()?;
    m.add_class::<blocks::Controller>()?;
    m.add_class::<blocks::PySplit>()?;
    m.add_class::<blocks::PyReference>()?;
    m.add_class::<blocks::PyMeasurement>()?;
    m.add_function(wrap_pyfunction!(blocks::block_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(blocks::block_fields, m)?)?;
    m.add(
        "ScenarioError",
        m.py().get_type::<scenario::ScenarioError>(),
    )?;
    m.add_function(wrap_pyfunction!(model::fk, m)?)?;
    m.add_function(wrap_pyfunction!(model::frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(model::frame_jdot_v, m)?)?;
    m.add_function(wrap_pyfunction!(model::rnea, m)?)?;
    m.add_function(wrap_pyfunction!(model::nonlinear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(model::crba, m)?)?;
    m.add_function(wrap_pyfunction!(model::aba, m)?)?;
    m.add_function(wrap_pyfunction!(model::gravity, m)?)?;
    m.add_function(wrap_pyfunction!(model::coriolis_vector, m)?)?;
    m.add_function(wrap_pyfunction!(model::coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenario_from_dict, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scenario_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::apply_overrides, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep_record, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep_local, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep_header, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep_csv, m)?)?;
    Ok(())
}
