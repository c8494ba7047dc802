//! Experiment E1 (thesis §6.1.1, Fig. 6.3) on the spatial model: a sinusoid larger than the
//! arm's band, so that the base must take over at the arm's limit. The thesis observed a
//! jump and oscillation of the end-effector at the handover.
//!
//! What is measured: the arm target p_AE and the base target (x_b, y_b) of each resolver go
//! through first-order position servos (arm τ_a = 0.03 s, base τ_b = 0.2 s: the base responds
//! more slowly, as on the real robot), sampled at the UR10's 125 Hz (dt = 0.008 s) and
//! discretised exactly. The end-effector is reconstructed from the servo outputs by the
//! model's FK relation `p_WE = p_WB + d (cos θ, sin θ) + R_z(θ) p_AE` (θ = 0 here), and
//! its jerk is the third backward difference over dt. With equal servos the split would
//! not matter; with different ones, every kink in the split shows up at the end-effector.
#![allow(non_snake_case)]

use mm_core::{Measurement, RedundancyResolver, Reference, Split, TaskReference};
use mm_kinematics::{RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::{Band, BaseReference, HeadingPolicy, SmoothHandover, SpatialAnalyticResolver};
use nalgebra::Vector3;

const DT: f64 = 0.008;
const T_END: f64 = 20.0;
const TAU_ARM: f64 = 0.03;
const TAU_BASE: f64 = 0.2;

fn map() -> SpatialRhoMap {
    SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap()
}

/// E1 reference: EE at shoulder height, reach oscillating ±0.5 m around ρ_opt (band ±0.2 m)
/// with a lateral sinusoid, period 10 s; it starts at rest (cosines) so that the servos,
/// started on target, have no start-up transient.
fn e1(t: f64) -> TaskReference {
    let m = SpatialModel::default();
    let rho_opt = map().rho1_opt(m.l1()).unwrap().unwrap();
    let w = 2.0 * std::f64::consts::PI / 10.0;
    let (a, b) = (0.5, 0.2);
    TaskReference {
        p: Vector3::new(
            m.d() + rho_opt - a * (w * t).cos(),
            -b * (2.0 * w * t).cos(),
            m.l1(),
        ),
        v: Vector3::new(
            a * w * (w * t).sin(),
            2.0 * b * w * (2.0 * w * t).sin(),
            0.0,
        ),
        a: Vector3::new(
            a * w * w * (w * t).cos(),
            4.0 * b * w * w * (2.0 * w * t).cos(),
            0.0,
        ),
    }
}

struct Run {
    peak_jerk: f64,
    peak_error: f64,
    base_travel: f64,
}

fn run(resolver: &mut dyn RedundancyResolver) -> Run {
    let d = SpatialModel::default().d();
    let meas = Measurement::zeros(6, 6);
    let mut split = Split::default();
    let (ka, kb) = (1.0 - (-DT / TAU_ARM).exp(), 1.0 - (-DT / TAU_BASE).exp());
    let mut arm = None::<Vector3<f64>>;
    let mut base = None::<Vector3<f64>>;
    let mut hist: Vec<Vector3<f64>> = Vec::new();
    let (mut peak_jerk, mut peak_error, mut travel) = (0.0f64, 0.0f64, 0.0);
    let mut last_base_target = None::<Vector3<f64>>;
    let n = (T_END / DT) as usize;
    for k in 0..n {
        let t = k as f64 * DT;
        let r = e1(t);
        resolver
            .resolve(t, DT, &Reference::EndEffector(r), &meas, &mut split)
            .unwrap();
        assert!(split.rho.value[0] >= split.rho.band[0] - 1e-9);
        assert!(split.rho.value[0] <= split.rho.band[1] + 1e-9);
        let (a, b) = match (arm, base) {
            (Some(a), Some(b)) => (a + (split.arm.p - a) * ka, b + (split.base.p - b) * kb),
            _ => (split.arm.p, split.base.p), // servos start on target
        };
        arm = Some(a);
        base = Some(b);
        if let Some(lb) = last_base_target {
            travel += (split.base.p - lb).norm();
        }
        last_base_target = Some(split.base.p);
        let p = Vector3::new(b.x + d, b.y, 0.0) + a;
        peak_error = peak_error.max((p - r.p).norm());
        hist.push(p);
        if hist.len() >= 4 {
            let m = hist.len();
            let j =
                (hist[m - 1] - hist[m - 2] * 3.0 + hist[m - 3] * 3.0 - hist[m - 4]) / DT.powi(3);
            peak_jerk = peak_jerk.max(j.norm());
        }
    }
    Run {
        peak_jerk,
        peak_error,
        base_travel: travel,
    }
}

#[test]
fn smooth_handover_cuts_peak_end_effector_jerk_tenfold_on_e1() {
    let mut hard = SpatialAnalyticResolver::new(
        map(),
        BaseReference::LastPlanned,
        HeadingPolicy::Fixed(0.0),
        Band::Manipulability,
    )
    .unwrap();
    let mut smooth = SmoothHandover::new(
        map(),
        HeadingPolicy::Fixed(0.0),
        Band::Manipulability,
        0.1,
        0.05,
    )
    .unwrap();
    let h = run(&mut hard);
    let s = run(&mut smooth);
    println!(
        "E1 peak EE jerk: switching split {:.1} m/s³, smooth handover {:.1} m/s³ (ratio {:.1}); \
         peak EE error {:.4} m vs {:.4} m; base travel {:.3} m vs {:.3} m",
        h.peak_jerk,
        s.peak_jerk,
        h.peak_jerk / s.peak_jerk,
        h.peak_error,
        s.peak_error,
        h.base_travel,
        s.base_travel
    );
    // The trajectory really forces handovers: the base travels.
    assert!(h.base_travel > 1.0 && s.base_travel > 1.0);
    assert!(
        h.peak_jerk >= 10.0 * s.peak_jerk,
        "hard {} vs smooth {}",
        h.peak_jerk,
        s.peak_jerk
    );
}

#[test]
fn planar_smooth_handover_has_no_base_velocity_jumps_and_reconstructs_the_target() {
    use mm_kinematics::analytic_ik::planar_arm_ik;
    use mm_kinematics::{Elbow, PlanarModel, PlanarRhoMap};
    use mm_redundancy::{PlanarAnalyticResolver, PlanarSmoothHandover};
    let pmap = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let mut hard =
        PlanarAnalyticResolver::new(pmap, BaseReference::LastPlanned, Band::Manipulability);
    let mut smooth = PlanarSmoothHandover::new(pmap, Band::Manipulability, 0.5, 0.1).unwrap();
    let dt = 0.01;
    let meas = Measurement::zeros(3, 3);
    let mut worst = [0.0f64; 2];
    for (i, r) in [&mut hard as &mut dyn RedundancyResolver, &mut smooth]
        .into_iter()
        .enumerate()
    {
        let mut split = Split::default();
        let mut last_v = None::<f64>;
        for k in 0..3000 {
            let t = k as f64 * dt;
            let reference = TaskReference {
                p: Vector3::new(4.95 - 3.0 * (0.5 * t).cos(), 1.0, 0.0),
                v: Vector3::new(1.5 * (0.5 * t).sin(), 0.0, 0.0),
                a: Vector3::new(0.75 * (0.5 * t).cos(), 0.0, 0.0),
            };
            r.resolve(t, dt, &Reference::EndEffector(reference), &meas, &mut split)
                .unwrap();
            let m = PlanarModel::default();
            let qa = planar_arm_ik(&m, &split.arm.p.xy(), Elbow::Up).unwrap();
            let fk = m.fk(&[qa.x, qa.y, split.base.p.x]).unwrap();
            assert!((fk - reference.p.xy()).norm() < 1e-9);
            assert!(
                split.rho.value[0] >= split.rho.band[0] - 1e-12
                    && split.rho.value[0] <= split.rho.band[1] + 1e-12
            );
            assert!((split.arm.v.x + split.base.v.x - reference.v.x).abs() < 1e-12);
            if let Some(v) = last_v {
                worst[i] = worst[i].max((split.base.v.x - v).abs());
            }
            last_v = Some(split.base.v.x);
        }
    }
    println!(
        "planar: largest base-velocity step hard {:.4} m/s, smooth {:.4} m/s",
        worst[0], worst[1]
    );
    assert!(worst[0] > 0.5, "the trajectory must force handovers");
    assert!(worst[0] >= 10.0 * worst[1]);
}
