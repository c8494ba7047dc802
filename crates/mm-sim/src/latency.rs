//! Real-time latency of the thesis controllers (`mm-sim bench MODEL --latency`): the
//! distribution of the wall-clock time of consecutive control steps, beside the machine's
//! own floor.
//!
//! # What one step is
//! One [`Controller::update`] of the ready-made thesis controller of
//! [`crate::controllers`] (redundancy resolution, contact observer, force law, parallel
//! composition, task-space inverse dynamics) followed by one [`Plant::step`] of the
//! rigid-body plant of the same model (one RK4 step of [`CONTROL_DT`] = 10 ms, free space),
//! closed in a loop: the measurement is the plant's state, the reference a circle of radius
//! 5 cm at 0.5 rad/s through the initial end-effector position, and the measured force a
//! seeded pseudo-random sample in [−5, 5] N per horizontal axis, so that the threshold
//! observer switches in and out of contact and the force law runs both branches. The loop
//! is the allocation-free path: every buffer (including the sample array) is allocated
//! before the first timed step (`tests/allocations.rs` counts it).
//!
//! # Iteration counts
//! Nothing in this step iterates a data-dependent number of times: the analytic resolvers
//! are closed forms (thesis §4.3), the observer, force law and composition are fixed
//! formulas, the inverse-dynamics controller solves fixed-size linear systems (CRBA and a
//! tree-sparse `LᵀDL` for the trees, the closed form for the planar model), and the plant
//! takes one RK4 step. The only data-dependent branch is the argument reduction of the
//! sines and cosines (bounded). Elsewhere in the library iteration counts do depend on the
//! data (bounded, but not in this benchmark): the tree inverse kinematics
//! (`mm_kinematics::tree::solve_ik`, at most `IkOptions::max_iterations`), the joint-PD
//! controller's Newton joint targets (at most 20 by default), the active-set QP of the
//! QP resolvers (at most `4 n + 10` iterations), and the plant's physics substeps
//! (`control_dt / physics_dt`, fixed per scenario).
//!
//! # The floor
//! Beside the control step the same number of repetitions of a constant-work loop (a
//! dependent chain of integer multiply-adds, no memory traffic) is timed, its length chosen
//! so that its median equals the control step's median. Its percentiles are what the
//! machine itself adds (interrupts, preemption, frequency changes): the control step's tail
//! `p99.99 − p50` is to be compared with the floor's.

use crate::controllers::{
    thesis_9dof_controller, thesis_planar_controller, thesis_spatial_controller,
};
use crate::environment::Environment;
use crate::integrator::Method;
use crate::plant::{DynamicPlant, Plant};
use mm_core::na::Vector3;
use mm_core::{
    CommandKind, Controller, ControllerInput, ControllerOutput, Measurement, MmError, Reference,
    TaskReference,
};
use mm_dynamics::planar::PlanarDynamics;
use mm_dynamics::TreeDynamics;
use mm_kinematics::{MobileTree, PlanarModel, SpatialModel};
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use std::time::Instant;

/// Control period of the benchmark loop, s (the thesis' planar period, §5.1).
pub const CONTROL_DT: f64 = 0.01;
/// Largest number of timed steps (the samples take 8 bytes each: 80 MB at the limit).
pub const MAX_LATENCY_STEPS: usize = 10_000_000;
/// Untimed steps before the timed ones (caches, branch predictors, page faults).
pub const WARM_UP_STEPS: usize = 1000;
/// The models with a latency benchmark.
pub const LATENCY_MODELS: [&str; 3] = ["planar3", "spatial6", "ridgeback_ur10"];

/// Percentiles of one timed loop, ns per step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50_ns: u64,
    /// 99th percentile.
    pub p99_ns: u64,
    /// 99.9th percentile.
    pub p99_9_ns: u64,
    /// 99.99th percentile.
    pub p99_99_ns: u64,
    /// Largest step.
    pub max_ns: u64,
}

impl Percentiles {
    /// The percentiles of `samples` (sorted in place; nearest-rank definition: the
    /// p-quantile is the `⌈p n⌉`-th smallest sample).
    ///
    /// # Errors
    /// No samples.
    pub fn of(samples: &mut [u64]) -> Result<Self, MmError> {
        if samples.is_empty() {
            return Err(MmError::InvalidParameter {
                name: "steps",
                value: 0.0,
                reason: "need at least one timed step",
            });
        }
        samples.sort_unstable();
        let n = samples.len();
        let at = |p: f64| samples[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        Ok(Self {
            p50_ns: at(0.5),
            p99_ns: at(0.99),
            p99_9_ns: at(0.999),
            p99_99_ns: at(0.9999),
            max_ns: samples[n - 1],
        })
    }

    /// The tail `p99.99 − p50`, ns.
    pub fn tail_ns(&self) -> u64 {
        self.p99_99_ns.saturating_sub(self.p50_ns)
    }
}

/// The JSON object printed by `mm-sim bench MODEL --latency`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LatencyReport {
    /// The model (`planar3`, `spatial6` or `ridgeback_ur10`).
    pub model: String,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// Timed steps.
    pub steps: usize,
    /// Control period, s.
    pub control_dt: f64,
    /// Percentiles of the control step (controller update + plant step).
    pub step: Percentiles,
    /// Percentiles of the constant-work loop with the same median.
    pub floor: Percentiles,
    /// Multiply-adds per floor repetition (chosen to match the medians).
    pub floor_work: u64,
}

/// Times `steps` consecutive control steps of the thesis controller of `model` (see the
/// [module docs](self)) and as many repetitions of the constant-work floor loop.
///
/// # Errors
/// An unknown model, `steps` outside `1..=`[`MAX_LATENCY_STEPS`], or a block error (none
/// for the shipped models).
pub fn latency(model: &str, steps: usize) -> Result<LatencyReport, MmError> {
    if steps == 0 || steps > MAX_LATENCY_STEPS {
        return Err(MmError::InvalidParameter {
            name: "steps",
            value: steps as f64,
            reason: "must be in 1..=1e7",
        });
    }
    let f_d = Vector3::new(10.0, 0.0, 0.0);
    let g = mm_dynamics::DEFAULT_GRAVITY_W;
    let mut samples = vec![0u64; steps];
    let nv = match model {
        "planar3" => {
            let mut c = thesis_planar_controller(f_d, 0.001, 0.01, 0.01)?;
            let q0 = [0.5, 1.2, 3.0];
            let plant = DynamicPlant::new(
                PlanarModel::default(),
                PlanarDynamics::default(),
                Environment::new(Vec::new()),
                Method::Rk4,
                CONTROL_DT,
                &q0,
            )?;
            time_loop(&mut c, plant, [Some(2), None, None], &mut samples)?
        }
        "spatial6" => {
            let mut c = thesis_spatial_controller(f_d)?;
            let tree = mm_kinematics::tree::Model::from_urdf_str(
                mm_kinematics::spatial::SPATIAL6_URDF,
                "models/spatial6.urdf",
            )
            .map_err(|_| MmError::Unsupported("built-in spatial6.urdf failed to load"))?;
            let dynamics = TreeDynamics::new(tree, g)?.with_permutation(&[3, 4, 5, 0, 1, 2])?;
            let q0 = [0.0, 0.3, 0.8, 0.5, 0.2, 0.0];
            let plant = DynamicPlant::new(
                SpatialModel::default(),
                dynamics,
                Environment::new(Vec::new()),
                Method::Rk4,
                CONTROL_DT,
                &q0,
            )?;
            time_loop(&mut c, plant, [Some(3), Some(4), Some(5)], &mut samples)?
        }
        "ridgeback_ur10" => {
            let mut c = thesis_9dof_controller(f_d)?;
            let dynamics = TreeDynamics::new(mm_kinematics::robots::ridgeback_ur10(), g)?;
            let q0 = [0.0, 0.0, 0.0, 0.0, -1.0, 1.4, -1.97, -FRAC_PI_2, 0.0];
            let plant = DynamicPlant::new(
                MobileTree::ridgeback_ur10_spatial_convention()?,
                dynamics,
                Environment::new(Vec::new()),
                Method::Rk4,
                CONTROL_DT,
                &q0,
            )?;
            time_loop(&mut c, plant, [Some(0), Some(1), Some(2)], &mut samples)?
        }
        _ => {
            return Err(MmError::Unsupported(
                "--latency: only planar3, spatial6 and ridgeback_ur10 have a thesis controller",
            ))
        }
    };
    let step = Percentiles::of(&mut samples)?;
    let floor_work = calibrate_floor(step.p50_ns);
    for s in samples.iter_mut() {
        let t0 = Instant::now();
        black_box(constant_work(black_box(floor_work)));
        *s = t0.elapsed().as_nanos() as u64;
    }
    let floor = Percentiles::of(&mut samples)?;
    Ok(LatencyReport {
        model: model.to_string(),
        nv,
        steps,
        control_dt: CONTROL_DT,
        step,
        floor,
        floor_work,
    })
}

/// `n` dependent multiply-adds (an LCG): constant work, no memory access.
#[inline(never)]
fn constant_work(n: u64) -> u64 {
    let mut x = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..n {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
    }
    x
}

/// Median ns of 2001 timed repetitions of [`constant_work`]`(n)`.
fn median_of_work(n: u64) -> u64 {
    let mut t = [0u64; 2001];
    for s in t.iter_mut() {
        let t0 = Instant::now();
        black_box(constant_work(black_box(n)));
        *s = t0.elapsed().as_nanos() as u64;
    }
    t.sort_unstable();
    t[t.len() / 2]
}

/// The work `n` whose median time is `target_ns` (two refinements of a linear estimate).
fn calibrate_floor(target_ns: u64) -> u64 {
    let mut n = 1024u64;
    for _ in 0..3 {
        let t = median_of_work(n).max(1);
        n = ((n as f64) * target_ns as f64 / t as f64)
            .round()
            .clamp(1.0, 1e9) as u64;
    }
    n
}

/// Runs [`WARM_UP_STEPS`] + `samples.len()` closed-loop steps, writing the time of each
/// timed step (ns) into `samples`; returns `nv`. Allocation-free after the first lines.
fn time_loop<R, O, F, C, M, P>(
    ctrl: &mut Controller<R, O, F, C, M>,
    mut plant: P,
    base_idx: [Option<usize>; 3],
    samples: &mut [u64],
) -> Result<usize, MmError>
where
    R: mm_core::RedundancyResolver,
    O: mm_core::ContactObserver,
    F: mm_core::ForceLaw,
    C: mm_core::Composer,
    M: mm_core::MotionController,
    P: Plant,
{
    let (nq, nv) = (plant.nq(), plant.nv());
    let mut meas = Measurement::zeros(nq, nv);
    let mut out = ControllerOutput::new(CommandKind::Torque, nq, nv);
    let (radius, omega) = (0.05, 0.5);
    let center = plant.ee().0 - Vector3::new(radius, 0.0, 0.0);
    let mut rng = 0x6d6d_6c61_7465_6e63_u64;
    let dt = CONTROL_DT;
    let mut step =
        |k: usize, ctrl: &mut Controller<R, O, F, C, M>, plant: &mut P| -> Result<(), MmError> {
            let t = k as f64 * dt;
            let (s, c) = (omega * t).sin_cos();
            let reference = Reference::EndEffector(TaskReference {
                p: center + radius * Vector3::new(c, s, 0.0),
                v: radius * omega * Vector3::new(-s, c, 0.0),
                a: -radius * omega * omega * Vector3::new(c, s, 0.0),
            });
            let state = plant.state();
            meas.joints.q.copy_from(&state.q);
            meas.joints.v.copy_from(&state.v);
            for (j, idx) in base_idx.iter().enumerate() {
                meas.base_pose[j] = idx.map_or(0.0, |i| state.q[i]);
            }
            for j in 0..2 {
                // xorshift64: a reproducible force sample in [−5, 5] N.
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                meas.force[j] = (rng >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0;
            }
            let input = ControllerInput {
                reference: &reference,
                measurement: &meas,
            };
            ctrl.update(t, dt, &input, &mut out)?;
            plant.step(t, dt, &out.command)
        };
    for k in 0..WARM_UP_STEPS {
        step(k, ctrl, &mut plant)?;
    }
    for (k, s) in samples.iter_mut().enumerate() {
        let t0 = Instant::now();
        step(WARM_UP_STEPS + k, ctrl, &mut plant)?;
        *s = t0.elapsed().as_nanos() as u64;
    }
    Ok(nv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_of_one_to_ten_thousand() {
        let mut s: Vec<u64> = (1..=10_000).rev().collect();
        let p = Percentiles::of(&mut s).unwrap();
        assert_eq!(
            (p.p50_ns, p.p99_ns, p.p99_9_ns, p.p99_99_ns, p.max_ns),
            (5000, 9900, 9990, 9999, 10_000)
        );
        assert_eq!(p.tail_ns(), 4999);
        let mut one = [7u64];
        let p = Percentiles::of(&mut one).unwrap();
        assert_eq!((p.p50_ns, p.p99_99_ns, p.max_ns), (7, 7, 7));
        assert!(Percentiles::of(&mut []).is_err());
    }

    #[test]
    fn constant_work_is_deterministic_and_depends_on_its_length() {
        assert_eq!(constant_work(0), 0x9e37_79b9_7f4a_7c15);
        assert_eq!(constant_work(10), constant_work(10));
        assert_ne!(constant_work(10), constant_work(11));
    }

    #[test]
    fn every_model_runs_a_short_loop_and_bad_counts_are_refused() {
        for m in LATENCY_MODELS {
            let r = latency(m, 200).unwrap();
            assert_eq!(r.steps, 200);
            let s = r.step;
            assert!(
                s.p50_ns > 0 && s.p50_ns <= s.p99_ns && s.p99_ns <= s.max_ns,
                "{m}: {s:?}"
            );
            assert!(r.floor.p50_ns <= r.floor.max_ns && r.floor_work >= 1);
        }
        assert!(latency("planar3", 0).is_err());
        assert!(latency("planar3", MAX_LATENCY_STEPS + 1).is_err());
        assert!(latency("ur10", 10).is_err());
    }
}
