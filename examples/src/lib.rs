//! Shared pieces of the `mm` examples: a closed-loop runner on the simulator's rigid-body
//! plant, and (re-exported from `mm_sim::controllers`) the thesis' controllers assembled
//! from the reference blocks.
//!
//! Run the examples with `cargo run --example NAME` (`thesis_planar`, `custom_resolver`,
//! `custom_force_law`, `custom_rho_objective`, `qp_9dof`, `linearise_planar`).
//! [`linearise`] holds the closed-loop linearisation behind `linearise_planar`.

/// The README's Rust snippets, compiled and run as doctests.
#[doc = include_str!("../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod linearise;

use mm_core::na::Vector3;
use mm_core::{
    CommandKind, Composer, ContactObserver, Controller, ControllerInput, ControllerOutput,
    ForceLaw, Measurement, MmError, MotionController, RedundancyResolver, Reference, TaskReference,
};
use mm_dynamics::planar::PlanarDynamics;
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits};
pub use mm_sim::controllers::{
    thesis_9dof_controller, thesis_planar_controller, thesis_spatial_controller,
    ThesisPlanarController, ThesisSpatialController,
};
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant};

/// What [`run_planar`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStats {
    /// RMS end-effector position error over the run, m.
    pub ee_rms_error: f64,
    /// Largest end-effector position error after the first second, m.
    pub ee_max_error_after_1s: f64,
    /// Contact force |f_WE| at the end, N.
    pub final_force: f64,
    /// Final base position x_b, m.
    pub final_base_x: f64,
    /// Final arm reach ρ of the split, m.
    pub final_rho: f64,
}

/// Runs a controller in closed loop with the planar rigid-body plant (`mm_sim`'s RK4
/// plant of Eq. 5.1) in `env`, starting on the reference at rest, at control period `dt`
/// for `duration` s.
///
/// # Errors
/// Any block's error.
pub fn run_planar<R, O, F, C, M>(
    ctrl: &mut Controller<R, O, F, C, M>,
    env: Environment,
    reference: impl Fn(f64) -> TaskReference,
    duration: f64,
    dt: f64,
) -> Result<RunStats, MmError>
where
    R: RedundancyResolver,
    O: ContactObserver,
    F: ForceLaw,
    C: Composer,
    M: MotionController,
{
    let model = PlanarModel::default();
    let map = PlanarRhoMap::new(model, RhoLimits::thesis_planar())?;
    // Start on the reference with the arm at the manipulability optimum.
    let r0 = reference(0.0);
    let band = map.manipulability_band(r0.p.y)?;
    let rho0 = 0.5 * (band[0] + band[1]);
    let q0 = map.q_of_rho(
        &mm_core::na::Vector2::new(r0.p.x, r0.p.y),
        rho0,
        mm_kinematics::Elbow::Up,
    )?;
    let mut plant = DynamicPlant::new(
        model,
        PlanarDynamics::default(),
        env,
        Method::Rk4,
        dt / 10.0,
        q0.as_slice(),
    )?;
    let mut meas = Measurement::zeros(3, 3);
    let mut out = ControllerOutput::new(CommandKind::Torque, 3, 3);
    let steps = (duration / dt).round() as usize;
    let (mut sum2, mut max_err) = (0.0, 0.0f64);
    for k in 0..steps {
        let t = k as f64 * dt;
        let s = plant.state();
        meas.joints.q.copy_from(&s.q);
        meas.joints.v.copy_from(&s.v);
        meas.base_pose = Vector3::new(s.q[2], 0.0, 0.0);
        meas.force = plant.contact().f_WE;
        let r = reference(t);
        let reference = Reference::EndEffector(r);
        let input = ControllerInput {
            reference: &reference,
            measurement: &meas,
        };
        ctrl.update(t, dt, &input, &mut out)?;
        plant.step(t, dt, &out.command)?;
        let e = (plant.ee().0 - r.p).norm();
        sum2 += e * e;
        if t > 1.0 {
            max_err = max_err.max(e);
        }
    }
    Ok(RunStats {
        ee_rms_error: (sum2 / steps as f64).sqrt(),
        ee_max_error_after_1s: max_err,
        final_force: plant.contact().f_WE.norm(),
        final_base_x: plant.state().q[2],
        final_rho: out.split.rho.value[0],
    })
}
