//! Shared pieces of the `mm` examples: the thesis' planar controller assembled from the
//! reference blocks, and a closed-loop runner on the simulator's rigid-body plant.
//!
//! Run the examples with `cargo run --example NAME` (`thesis_planar`, `custom_resolver`,
//! `custom_force_law`, `qp_9dof`).

use mm_core::motion::{IdGains, InverseDynamicsController};
use mm_core::na::Vector3;
use mm_core::{
    CommandKind, Composer, ContactObserver, Controller, ControllerInput, ControllerOutput,
    ForceLaw, Measurement, MmError, MotionController, RedundancyResolver, Reference, TaskReference,
};
use mm_dynamics::planar::PlanarDynamics;
use mm_dynamics::TreeDynamics;
use mm_force::{
    ArmGeometry, ParallelComposition, PiDecay, PiDecayParams, ThresholdObserver,
    ThresholdObserverParams,
};
use mm_kinematics::{
    MobileTree, PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap,
};
use mm_redundancy::{
    Band, BaseReference, HeadingPolicy, PlanarAnalyticResolver, SpatialAnalyticResolver,
};
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant};

/// The thesis' planar controller (Fig. 4.6 with the §5 parameters): analytic resolver with
/// the manipulability band, threshold observer, PI force law with integral decay, parallel
/// composition, task-space inverse dynamics with K_P = 1200, K_D = 70.
pub type ThesisPlanarController = Controller<
    PlanarAnalyticResolver,
    ThresholdObserver,
    PiDecay,
    ParallelComposition,
    InverseDynamicsController<PlanarModel, PlanarDynamics>,
>;

/// Builds [`ThesisPlanarController`]; `f_desired` (N, in W) is the force to exert in
/// contact and `(k_p, k_i, k_d)` the force-law gains of Eq. (4.10)-(4.12).
///
/// # Errors
/// Invalid gains.
pub fn thesis_planar_controller(
    f_desired: Vector3<f64>,
    k_p: f64,
    k_i: f64,
    k_d: f64,
) -> Result<ThesisPlanarController, MmError> {
    let model = PlanarModel::default();
    let map = PlanarRhoMap::new(model, RhoLimits::thesis_planar())?;
    let resolver =
        PlanarAnalyticResolver::new(map, BaseReference::LastPlanned, Band::Manipulability);
    let observer = ThresholdObserver::new(ThresholdObserverParams {
        f_desired,
        threshold: Vector3::repeat(0.5),
    })?;
    let law = PiDecay::new(PiDecayParams::uniform(k_p, k_i, k_d, 2.0))?;
    let composer = ParallelComposition::new(ArmGeometry::Planar(map))?;
    let motion =
        InverseDynamicsController::new(model, PlanarDynamics::default(), IdGains::default(), 1e-3)?;
    Ok(Controller::new(resolver, observer, law, composer, motion))
}

/// The thesis' architecture on the spatial model (§3.2): spatial analytic resolver with
/// θ fixed at 0 (Def. 6), threshold observer, PI law with decay, parallel composition on
/// ρ1, task-space inverse dynamics with the spatial6 tree's dynamics in the thesis order.
pub type ThesisSpatialController<K> = Controller<
    SpatialAnalyticResolver,
    ThresholdObserver,
    PiDecay,
    ParallelComposition,
    InverseDynamicsController<K, TreeDynamics>,
>;

fn spatial_blocks(
    f_desired: Vector3<f64>,
) -> Result<
    (
        SpatialAnalyticResolver,
        ThresholdObserver,
        PiDecay,
        ParallelComposition,
    ),
    MmError,
> {
    let map = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default())?;
    let resolver = SpatialAnalyticResolver::new(
        map,
        BaseReference::LastPlanned,
        HeadingPolicy::Fixed(0.0),
        Band::Manipulability,
    )?;
    let observer = ThresholdObserver::new(ThresholdObserverParams {
        f_desired,
        threshold: Vector3::repeat(0.5),
    })?;
    let law = PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.01, 0.3))?;
    let composer = ParallelComposition::new(ArmGeometry::Spatial(map))?;
    Ok((resolver, observer, law, composer))
}

/// [`ThesisSpatialController`] on the thesis' spatial 6-DoF model
/// (`q = [q1, q2, q3, x_b, y_b, θ]`).
///
/// # Errors
/// Invalid parameters (none with the defaults).
pub fn thesis_spatial_controller(
    f_desired: Vector3<f64>,
) -> Result<ThesisSpatialController<SpatialModel>, MmError> {
    let (r, o, f, c) = spatial_blocks(f_desired)?;
    let tree = mm_kinematics::tree::Model::from_urdf_str(
        mm_kinematics::spatial::SPATIAL6_URDF,
        "models/spatial6.urdf",
    )
    .map_err(|_| MmError::Unsupported("built-in spatial6.urdf failed to load"))?;
    let dynamics = TreeDynamics::new(tree, Vector3::new(0.0, 0.0, -9.81))?
        .with_permutation(&[3, 4, 5, 0, 1, 2])?;
    let motion = InverseDynamicsController::new(
        SpatialModel::default(),
        dynamics,
        IdGains::default(),
        1e-3,
    )?;
    Ok(Controller::new(r, o, f, c, motion))
}

/// [`ThesisSpatialController`] driving the full 9-DoF UR10 on a Ridgeback
/// (`q = [x_b, y_b, θ, q1 … q6]`): the spatial model's resolver and composer, and the
/// whole-body task `[tool pose in the arm frame; base pose]` of [`MobileTree`].
///
/// # Errors
/// Invalid parameters (none with the defaults).
pub fn thesis_9dof_controller(
    f_desired: Vector3<f64>,
) -> Result<ThesisSpatialController<MobileTree>, MmError> {
    let (r, o, f, c) = spatial_blocks(f_desired)?;
    let dynamics = TreeDynamics::new(
        mm_kinematics::robots::ridgeback_ur10(),
        Vector3::new(0.0, 0.0, -9.81),
    )?;
    let motion = InverseDynamicsController::new(
        MobileTree::ridgeback_ur10_spatial_convention()?,
        dynamics,
        IdGains::default(),
        1e-3,
    )?;
    Ok(Controller::new(r, o, f, c, motion))
}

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
