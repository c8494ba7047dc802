//! Damped-least-squares IK: round trips through FK, unreachable targets, bad input.
#![allow(non_snake_case)]

use mm_core::MmError;
use mm_kinematics::algebra::Transform;
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::{check_ik_round_trip, RoundTripTarget};
use mm_kinematics::tree::{fk_frame, solve_ik, Data, IkError, IkOptions, IkTarget, Model};
use nalgebra::Vector3;
use proptest::prelude::*;

/// IK from `q_true + offset` reaches the default EE's pose (or position) at `q_true`
/// (`mm_kinematics::testing::check_ik_round_trip`).
fn round_trip(m: &Model, q_true: &[f64], offset: &[f64], pose: bool) -> Result<(), TestCaseError> {
    let ee = m.default_ee().unwrap();
    let kind = if pose {
        RoundTripTarget::Pose
    } else {
        RoundTripTarget::Position
    };
    let r = check_ik_round_trip(m, ee, kind, q_true, offset, &IkOptions::default())
        .map_err(|e| TestCaseError::fail(format!("{e}")))?;
    prop_assert!(r.position_error < 1e-9, "{:?}", r);
    if pose {
        prop_assert!(r.orientation_error < 1e-9, "{:?}", r);
    }
    Ok(())
}

/// Smallest singular value of the EE Jacobian at `q` (m/rad for the linear rows).
fn min_singular_value(m: &Model, q: &[f64]) -> f64 {
    let mut d = Data::new(m);
    let ee = m.default_ee().unwrap();
    let j = mm_kinematics::tree::frame_jacobian(m, &mut d, q, ee)
        .unwrap()
        .clone();
    j.singular_values().min()
}

#[test]
fn ik_round_trip_recovers_a_ur10_pose_and_a_ridgeback_position() {
    round_trip(
        &ur10(),
        &[0.3, -1.2, 0.8, 0.1, -0.5, 2.0],
        &[0.2, -0.1, 0.15, -0.2, 0.1, 0.2],
        true,
    )
    .unwrap();
    round_trip(
        &ridgeback_ur10(),
        &[1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0],
        &[0.3, 0.2, -0.3, 0.2, -0.1, 0.15, -0.2, 0.1, 0.2],
        false,
    )
    .unwrap();
    round_trip(
        &ridgeback_ur10(),
        &[1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0],
        &[0.3, 0.2, -0.3, 0.2, -0.1, 0.15, -0.2, 0.1, 0.2],
        true,
    )
    .unwrap();
}

#[test]
fn unreachable_target_is_an_error_with_the_remaining_distance() {
    let m = ur10();
    let mut d = Data::new(&m);
    let ee = m.default_ee().unwrap();
    let mut q = [0.1, -1.0, 1.0, 0.0, 0.5, 0.0];
    // UR10 reach from the shoulder is ≈ 1.3 m; 4 m away is out of reach.
    let target = IkTarget::Position(Vector3::new(4.0, 0.0, 0.5));
    let err = solve_ik(&m, &mut d, ee, &target, &mut q, &IkOptions::default()).unwrap_err();
    let IkError::NotConverged { residual, .. } = err else {
        panic!("expected NotConverged, got {err}");
    };
    assert!(residual > 2.4 && residual < 3.0, "residual {residual}");
    // q is left at the best configuration found: its distance is the residual.
    let p = fk_frame(&m, &mut d, &q, ee).unwrap().translation;
    assert!(((Vector3::new(4.0, 0.0, 0.5) - p).norm() - residual).abs() < 1e-12);
    assert!(err.to_string().contains("did not converge"));
}

#[test]
fn ik_respects_joint_limits_when_asked() {
    let m = ur10();
    let mut d = Data::new(&m);
    let ee = m.default_ee().unwrap();
    let q_true = [0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let X = fk_frame(&m, &mut d, &q_true, ee).unwrap();
    let mut q = [0.2, -1.0, 0.9, 0.0, -0.4, 1.8];
    let opts = IkOptions {
        clamp_to_limits: true,
        ..IkOptions::default()
    };
    solve_ik(&m, &mut d, ee, &IkTarget::Pose(X), &mut q, &opts).unwrap();
    for (b, x) in m.bodies().iter().zip(q) {
        assert!(x >= b.limits().lower.unwrap() && x <= b.limits().upper.unwrap());
    }
}

#[test]
fn ik_rejects_bad_input() {
    let m = ur10();
    let mut d = Data::new(&m);
    let ee = m.default_ee().unwrap();
    let good = IkTarget::Position(Vector3::new(0.5, 0.2, 0.3));
    let mut q5 = [0.0; 5];
    assert!(matches!(
        solve_ik(&m, &mut d, ee, &good, &mut q5, &IkOptions::default()),
        Err(IkError::Input(MmError::DimensionMismatch { what: "q", .. }))
    ));
    let mut q = [0.0; 6];
    let nan = IkTarget::Position(Vector3::new(0.5, f64::NAN, 0.3));
    assert!(matches!(
        solve_ik(&m, &mut d, ee, &nan, &mut q, &IkOptions::default()),
        Err(IkError::Input(MmError::NonFinite {
            what: "target",
            index: 1
        }))
    ));
    let bad_pose = IkTarget::Pose(Transform::from_translation(Vector3::new(
        f64::INFINITY,
        0.0,
        0.0,
    )));
    assert!(solve_ik(&m, &mut d, ee, &bad_pose, &mut q, &IkOptions::default()).is_err());
    for opts in [
        IkOptions {
            damping: 0.0,
            ..IkOptions::default()
        },
        IkOptions {
            max_step: -1.0,
            ..IkOptions::default()
        },
        IkOptions {
            tolerance: f64::NAN,
            ..IkOptions::default()
        },
        IkOptions {
            max_iterations: 0,
            ..IkOptions::default()
        },
    ] {
        assert!(matches!(
            solve_ik(&m, &mut d, ee, &good, &mut q, &opts),
            Err(IkError::Input(MmError::InvalidParameter { .. }))
        ));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn ik_round_trip_from_nearby_guesses_on_ur10(
        q in proptest::collection::vec(-2.5..2.5f64, 6),
        dq in proptest::collection::vec(-0.2..0.2f64, 6),
    ) {
        // keep away from the wrist singularity (q5 = 0), the elbow singularity (q3 = 0) and
        // every other singular pose (e.g. the wrist centre near the shoulder axis), where a
        // local method from a guess 0.2 rad away may stall
        prop_assume!(q[4].sin().abs() > 0.2 && q[2].sin().abs() > 0.2);
        let m = ur10();
        prop_assume!((0..=4).all(|k| {
            let s = k as f64 / 4.0;
            let qs: Vec<f64> = q.iter().zip(&dq).map(|(a, b)| a + s * b).collect();
            min_singular_value(&m, &qs) > 0.1
        }));
        round_trip(&ur10(), &q, &dq, true)?;
    }
}
