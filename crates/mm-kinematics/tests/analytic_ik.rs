//! Laws of the closed-form IK: IK∘FK is the identity on both elbow branches (planar and
//! spatial), FK∘IK reproduces reachable targets, unreachable targets report the distance to
//! the workspace boundary, singular and non-finite targets are errors.
#![allow(non_snake_case)]

use mm_core::MmError;
use mm_kinematics::analytic_ik::{
    planar_arm_ik, planar_ik, spatial_arm_ik, spatial_ik, two_link_ik, Elbow,
};
use mm_kinematics::planar::PlanarModel;
use mm_kinematics::rho::wrap_angle;
use mm_kinematics::spatial::SpatialModel;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn planar_model() -> impl Strategy<Value = PlanarModel> {
    (0.3..5.0f64, 0.3..5.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_map(|(l1, l2, d, h)| PlanarModel::new(l1, l2, d, h).unwrap())
}

fn spatial_model() -> impl Strategy<Value = SpatialModel> {
    (0.0..1.5f64, 0.2..1.5f64, 0.2..1.5f64, -0.5..0.5f64)
        .prop_map(|(l1, l2, l3, d)| SpatialModel::new(l1, l2, l3, d).unwrap())
}

/// An elbow angle away from the singular postures, on the given branch.
fn elbow_angle() -> impl Strategy<Value = (Elbow, f64)> {
    (
        prop_oneof![Just(Elbow::Up), Just(Elbow::Down)],
        0.05..(PI - 0.05),
    )
        .prop_map(|(e, a)| (e, e.sign() * a))
}

fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_angle(a - b).abs()
}

proptest! {
    #[test]
    fn planar_ik_inverts_fk_on_both_elbow_branches(
        m in planar_model(), q1 in -PI..PI, (elbow, q2) in elbow_angle(), x_b in -5.0..5.0f64
    ) {
        prop_assert_eq!(Elbow::of(q2), elbow);
        let q = [q1, q2, x_b];
        let p = m.fk(&q).unwrap();
        let sol = planar_ik(&m, &p, x_b, elbow).unwrap();
        prop_assert!(angle_diff(sol[0], q1) < 1e-8, "q1 {} vs {}", sol[0], q1);
        prop_assert!(angle_diff(sol[1], q2) < 1e-8, "q2 {} vs {}", sol[1], q2);
        prop_assert_eq!(sol[2], x_b);
    }

    #[test]
    fn planar_fk_of_ik_reproduces_reachable_targets_on_both_branches(
        m in planar_model(), t in 0.0..1.0f64, phi in -PI..PI
    ) {
        let r = m.inner_reach() + 1e-6 + t * (m.reach() - m.inner_reach() - 2e-6);
        let target = Vector2::new(r * phi.cos(), r * phi.sin());
        for elbow in [Elbow::Up, Elbow::Down] {
            let qa = planar_arm_ik(&m, &target, elbow).unwrap();
            let p = m.arm_fk(qa.x, qa.y).unwrap();
            prop_assert!((p - target).norm() < 1e-9 * (1.0 + m.reach()));
            prop_assert!(elbow.sign() * qa.y >= 0.0);
        }
    }

    #[test]
    fn planar_target_beyond_outer_reach_reports_its_distance(
        m in planar_model(), excess in 1e-6..3.0f64, phi in -PI..PI
    ) {
        let r = m.reach() + excess;
        let target = Vector2::new(r * phi.cos(), r * phi.sin());
        match planar_arm_ik(&m, &target, Elbow::Up) {
            Err(MmError::Unreachable { distance }) => prop_assert!((distance - excess).abs() < 1e-9),
            other => prop_assert!(false, "expected Unreachable, got {:?}", other),
        }
    }

    #[test]
    fn planar_target_inside_inner_reach_reports_its_distance(
        l1 in 0.5..3.0f64, ratio in 0.1..0.8f64, t in 0.05..0.95f64, phi in -PI..PI
    ) {
        let l2 = ratio * l1;
        let inner = l1 - l2;
        let r = t * inner;
        let target = Vector2::new(r * phi.cos(), r * phi.sin());
        match two_link_ik(l1, l2, &target, Elbow::Down) {
            Err(MmError::Unreachable { distance }) => prop_assert!((distance - (inner - r)).abs() < 1e-12),
            other => prop_assert!(false, "expected Unreachable, got {:?}", other),
        }
    }

    #[test]
    fn spatial_ik_inverts_fk_on_both_elbow_branches(
        m in spatial_model(), q1 in -PI..PI, q2 in -1.5..1.5f64, (elbow, q3) in elbow_angle(),
        base in proptest::array::uniform3(-3.0..3.0f64)
    ) {
        // Only front-facing configurations (positive horizontal reach) are IK outputs.
        let reach = m.l2() * q2.cos() + m.l3() * (q2 + q3).cos();
        prop_assume!(reach > 1e-3);
        let q = [q1, q2, q3, base[0], base[1], base[2]];
        let p = m.fk(&q).unwrap();
        let sol = spatial_ik(&m, &p, &Vector3::from(base), elbow).unwrap();
        for i in 0..3 {
            prop_assert!(angle_diff(sol[i], q[i]) < 1e-7, "q{} {} vs {}", i + 1, sol[i], q[i]);
        }
        prop_assert_eq!(&sol[3..], &q[3..]);
        let back = m.fk(&sol).unwrap();
        prop_assert!((back - p).norm() < 1e-9);
    }

    #[test]
    fn spatial_target_outside_the_shell_reports_distance_from_the_shoulder(
        m in spatial_model(), excess in 1e-6..2.0f64, az in -PI..PI, el in -1.4..1.4f64
    ) {
        let s = m.reach() + excess;
        let p_AE = Vector3::new(s * el.cos() * az.cos(), s * el.cos() * az.sin(), m.l1() + s * el.sin());
        match spatial_arm_ik(&m, &p_AE, Elbow::Up) {
            Err(MmError::Unreachable { distance }) => prop_assert!((distance - excess).abs() < 1e-9),
            other => prop_assert!(false, "expected Unreachable, got {:?}", other),
        }
    }
}

#[test]
fn elbow_up_puts_the_elbow_above_the_shoulder_to_target_line() {
    let m = PlanarModel::new(1.0, 1.0, 0.0, 0.0).unwrap();
    let target = Vector2::new(1.5, 0.0);
    let up = planar_arm_ik(&m, &target, Elbow::Up).unwrap();
    let down = planar_arm_ik(&m, &target, Elbow::Down).unwrap();
    assert!(up.y < 0.0 && down.y > 0.0);
    // Elbow position = l1 (cos q1, sin q1).
    assert!(up.x.sin() > 0.0);
    assert!(down.x.sin() < 0.0);
}

#[test]
fn stretched_and_folded_boundary_targets_are_reachable() {
    let m = PlanarModel::new(2.0, 1.0, 0.0, 0.0).unwrap();
    let stretched = m.arm_fk(0.4, 0.0).unwrap();
    let q = planar_arm_ik(&m, &stretched, Elbow::Up).unwrap();
    assert!((q.x - 0.4).abs() < 1e-7 && q.y.abs() < 1e-7);
    let folded = m.arm_fk(0.4, PI).unwrap();
    let q = planar_arm_ik(&m, &folded, Elbow::Down).unwrap();
    assert!((m.arm_fk(q.x, q.y).unwrap() - folded).norm() < 1e-9);
}

#[test]
fn target_on_the_shoulder_is_singular() {
    assert!(matches!(
        two_link_ik(1.0, 1.0, &Vector2::zeros(), Elbow::Up),
        Err(MmError::Singular { .. })
    ));
    let m = SpatialModel::default();
    // Straight above the shoulder, at a reachable distance.
    let p_AE = Vector3::new(0.0, 0.0, m.l1() + 1.0);
    assert!(matches!(
        spatial_arm_ik(&m, &p_AE, Elbow::Up),
        Err(MmError::Singular { .. })
    ));
    // On the axis but out of reach: reported as unreachable.
    let far = Vector3::new(0.0, 0.0, m.l1() + m.reach() + 0.5);
    match spatial_arm_ik(&m, &far, Elbow::Up) {
        Err(MmError::Unreachable { distance }) => assert!((distance - 0.5).abs() < 1e-12),
        other => panic!("expected Unreachable, got {other:?}"),
    }
}

#[test]
fn non_finite_targets_and_bad_links_are_errors() {
    let m = PlanarModel::default();
    assert!(matches!(
        planar_arm_ik(&m, &Vector2::new(f64::NAN, 1.0), Elbow::Up),
        Err(MmError::NonFinite { .. })
    ));
    assert!(matches!(
        planar_ik(&m, &Vector2::new(1.0, 1.0), f64::INFINITY, Elbow::Up),
        Err(MmError::NonFinite { .. })
    ));
    assert!(matches!(
        two_link_ik(-1.0, 1.0, &Vector2::new(1.0, 0.0), Elbow::Up),
        Err(MmError::InvalidParameter { .. })
    ));
    let s = SpatialModel::default();
    assert!(spatial_arm_ik(&s, &Vector3::new(0.5, f64::NAN, 0.5), Elbow::Up).is_err());
    assert!(spatial_ik(
        &s,
        &Vector3::new(0.5, 0.1, 0.5),
        &Vector3::new(0.0, 0.0, f64::NAN),
        Elbow::Up
    )
    .is_err());
}

#[test]
fn spatial_target_inside_the_inner_shell_reports_its_distance() {
    // UR10: l2 − l3 = 0.0397 m; a target 0.02 m in front of the shoulder is too close.
    let m = SpatialModel::default();
    let p_AE = Vector3::new(0.02 * 0.6, 0.02 * 0.8, m.l1());
    match spatial_arm_ik(&m, &p_AE, Elbow::Down) {
        Err(MmError::Unreachable { distance }) => {
            assert!((distance - (m.inner_reach() - 0.02)).abs() < 1e-12)
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
}
