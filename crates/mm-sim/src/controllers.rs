//! Ready-made controllers with the thesis' blocks and parameters (Fig. 4.6, §5), for the
//! planar model, the spatial model and the 9-DoF UR10 on a Ridgeback. Used by
//! `mm-sim bench` (`control_step_ns`), the examples and the benchmarks.
//!
//! Each is a [`Controller`] with concrete block types (no boxing), so its `update` is
//! allocation-free.

use mm_core::motion::{IdGains, InverseDynamicsController};
use mm_core::na::Vector3;
use mm_core::{Controller, MmError};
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
    let dynamics = TreeDynamics::new(tree, mm_dynamics::DEFAULT_GRAVITY_W)?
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
        mm_dynamics::DEFAULT_GRAVITY_W,
    )?;
    let motion = InverseDynamicsController::new(
        MobileTree::ridgeback_ur10_spatial_convention()?,
        dynamics,
        IdGains::default(),
        1e-3,
    )?;
    Ok(Controller::new(r, o, f, c, motion))
}

/// Median nanoseconds per [`Controller::update`] of the thesis controller of a built-in
/// model (`planar3`, `spatial6`, `ridgeback_ur10`) over `n` random states, timed like
/// `mm-sim bench` (chunks of 100 calls, median per call after a warm-up). `None` for
/// models without a ready-made controller (URDF files, the fixed-base `ur10`).
///
/// States: joint positions within ±0.1 rad (m) of a nominal pose, velocities in [−1, 1],
/// a force sample in [−5, 5] N per axis (so the observer switches contact), the EE
/// reference at a fixed reachable point with a velocity of 0.1 m/s.
///
/// # Errors
/// `n = 0`, or a block error (none for the shipped models).
pub fn control_step_ns(model: &str, n: usize) -> Result<Option<f64>, MmError> {
    let f_d = Vector3::new(10.0, 0.0, 0.0);
    match model {
        "planar3" => {
            let mut c = thesis_planar_controller(f_d, 0.001, 0.01, 0.01)?;
            time_updates(&mut c, &[0.5, 1.2, 3.0], Vector3::new(8.0, 2.0, 0.0), n).map(Some)
        }
        "spatial6" => {
            let mut c = thesis_spatial_controller(f_d)?;
            let q = [0.0, 0.3, 0.8, 0.5, 0.2, 0.0];
            time_updates(&mut c, &q, Vector3::new(1.6, 0.3, 1.0), n).map(Some)
        }
        "ridgeback_ur10" => {
            let mut c = thesis_9dof_controller(f_d)?;
            let q = [0.3, 0.0, 0.0, 0.0, -1.0, 1.4, -1.9, -1.57, 0.0];
            time_updates(&mut c, &q, Vector3::new(1.6, 0.3, 1.0), n).map(Some)
        }
        _ => Ok(None),
    }
}

fn time_updates<R, O, F, C, M>(
    ctrl: &mut Controller<R, O, F, C, M>,
    q0: &[f64],
    target: Vector3<f64>,
    n: usize,
) -> Result<f64, MmError>
where
    R: mm_core::RedundancyResolver,
    O: mm_core::ContactObserver,
    F: mm_core::ForceLaw,
    C: mm_core::Composer,
    M: mm_core::MotionController,
{
    use mm_core::{CommandKind, ControllerInput, ControllerOutput, Measurement, Reference};
    if n == 0 {
        return Err(MmError::InvalidParameter {
            name: "n",
            value: 0.0,
            reason: "need at least one state",
        });
    }
    let nv = q0.len();
    let mut rng = crate::rng::Rng::seed_from_u64(0x6d6d_5f63_7472);
    let mut states = Vec::with_capacity(n);
    for _ in 0..n {
        let mut m = Measurement::zeros(nv, nv);
        for i in 0..nv {
            m.joints.q[i] = q0[i] + rng.uniform(-0.1, 0.1);
            m.joints.v[i] = rng.uniform(-1.0, 1.0);
        }
        m.force = Vector3::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), 0.0);
        states.push(m);
    }
    let reference = Reference::EndEffector(mm_core::TaskReference {
        p: target,
        v: Vector3::new(0.1, 0.0, 0.0),
        a: Vector3::zeros(),
    });
    let mut out = ControllerOutput::new(CommandKind::Torque, nv, nv);
    let dt = 0.001;
    let mut step = |k: usize| -> Result<(), MmError> {
        let input = ControllerInput {
            reference: &reference,
            measurement: &states[k % n],
        };
        ctrl.update(k as f64 * dt, dt, &input, &mut out)
    };
    for k in 0..n.min(1000) {
        step(k)?;
    }
    const CHUNK: usize = 100;
    let chunks = n.div_ceil(CHUNK);
    let mut per_call = Vec::with_capacity(chunks);
    for c in 0..chunks {
        let t0 = std::time::Instant::now();
        for k in c * CHUNK..(c + 1) * CHUNK {
            step(k)?;
        }
        per_call.push(t0.elapsed().as_nanos() as f64 / CHUNK as f64);
    }
    per_call.sort_by(f64::total_cmp);
    Ok(per_call[per_call.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_step_is_timed_for_the_thesis_models_and_none_otherwise() {
        for m in ["planar3", "spatial6", "ridgeback_ur10"] {
            let t = control_step_ns(m, 200).unwrap().unwrap();
            assert!(t.is_finite() && t > 0.0, "{m}: {t}");
        }
        assert_eq!(control_step_ns("ur10", 200).unwrap(), None);
        assert!(control_step_ns("planar3", 0).is_err());
    }
}
