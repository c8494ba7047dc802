//! Laws of the planar 3-DoF model (thesis §3.1.1): Jacobian and J̇q̇ against finite
//! differences of the FK, the q = 0 pose, the planar embedding, manipulability (Eq. 4.5)
//! and input validation.
#![allow(non_snake_case)]

use mm_core::{ArmTask, ArmTaskKind, Kinematics, MmError, SplitKinematics};
use mm_kinematics::planar::{PlanarInertials, PlanarModel};
use nalgebra::{DMatrix, Isometry3, Vector3, Vector6};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn model_strategy() -> impl Strategy<Value = PlanarModel> {
    (0.3..5.0f64, 0.3..5.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_map(|(l1, l2, d, h)| PlanarModel::new(l1, l2, d, h).unwrap())
}

fn q_strategy() -> impl Strategy<Value = [f64; 3]> {
    (-PI..PI, -PI..PI, -10.0..10.0f64).prop_map(|(a, b, c)| [a, b, c])
}

fn v_strategy() -> impl Strategy<Value = [f64; 3]> {
    (-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64).prop_map(|(a, b, c)| [a, b, c])
}

fn pose(m: &mut PlanarModel, q: &[f64; 3]) -> Isometry3<f64> {
    let mut x = Isometry3::identity();
    m.ee_pose(q, &mut x).unwrap();
    x
}

fn jac(m: &mut PlanarModel, q: &[f64; 3]) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, 3);
    m.ee_jacobian(q, &mut j).unwrap();
    j
}

fn step(q: &[f64; 3], dir: &[f64; 3], h: f64) -> [f64; 3] {
    [q[0] + h * dir[0], q[1] + h * dir[1], q[2] + h * dir[2]]
}

/// Central difference of the pose along `dir`: (linear velocity, angular velocity).
fn pose_rate(m: &mut PlanarModel, q: &[f64; 3], dir: &[f64; 3]) -> Vector6<f64> {
    let h = 1e-6;
    let xp = pose(m, &step(q, dir, h));
    let xm = pose(m, &step(q, dir, -h));
    let lin = (xp.translation.vector - xm.translation.vector) / (2.0 * h);
    let ang = (xp.rotation * xm.rotation.inverse()).scaled_axis() / (2.0 * h);
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

proptest! {
    #[test]
    fn jacobian_equals_central_difference_of_fk(mut m in model_strategy(), q in q_strategy()) {
        let j = jac(&mut m, &q);
        for c in 0..3 {
            let mut e = [0.0; 3];
            e[c] = 1.0;
            let fd = pose_rate(&mut m, &q, &e);
            for r in 0..6 {
                prop_assert!((j[(r, c)] - fd[r]).abs() < 1e-7 * (1.0 + m.reach()),
                    "J[{},{}] = {} vs fd {}", r, c, j[(r, c)], fd[r]);
            }
        }
    }

    #[test]
    fn jdot_v_equals_directional_difference_of_jacobian_times_v(
        mut m in model_strategy(), q in q_strategy(), v in v_strategy()
    ) {
        let h = 1e-6;
        let jp = jac(&mut m, &step(&q, &v, h));
        let jm = jac(&mut m, &step(&q, &v, -h));
        let vv = nalgebra::DVector::from_column_slice(&v);
        let fd = (jp * &vv - jm * &vv) / (2.0 * h);
        let mut djv = Vector6::zeros();
        m.ee_jdot_v(&q, &v, &mut djv).unwrap();
        for r in 0..6 {
            prop_assert!((djv[r] - fd[r]).abs() < 1e-6 * (1.0 + m.reach()), "row {}: {} vs {}", r, djv[r], fd[r]);
        }
        let xy = m.jdot_v_xy(&q, &v).unwrap();
        prop_assert_eq!((xy.x, xy.y), (djv[0], djv[1]));
    }

    #[test]
    fn end_effector_stays_in_the_vertical_xy_plane_and_rotates_about_z(
        mut m in model_strategy(), q in q_strategy()
    ) {
        let x = pose(&mut m, &q);
        prop_assert_eq!(x.translation.z, 0.0);
        let expected = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[0] + q[1]);
        prop_assert!(x.rotation.angle_to(&expected) < 1e-12);
        let j = jac(&mut m, &q);
        for c in 0..3 {
            prop_assert_eq!(j[(2, c)], 0.0);
            prop_assert_eq!(j[(3, c)], 0.0);
            prop_assert_eq!(j[(4, c)], 0.0);
        }
        prop_assert_eq!((j[(5, 0)], j[(5, 1)], j[(5, 2)]), (1.0, 1.0, 0.0));
        prop_assert_eq!((j[(0, 2)], j[(1, 2)]), (1.0, 0.0));
    }

    #[test]
    fn world_fk_is_arm_base_plus_arm_fk(m in model_strategy(), q in q_strategy()) {
        let p = m.fk(&q).unwrap();
        let expected = m.arm_base_W(q[2]).unwrap() + m.arm_fk(q[0], q[1]).unwrap();
        prop_assert!((p - expected).norm() < 1e-12);
        let ja = m.arm_jacobian(q[0], q[1]).unwrap();
        let jw = m.jacobian_xy(&q).unwrap();
        prop_assert_eq!(jw.fixed_view::<2, 2>(0, 0).into_owned(), ja);
    }

    #[test]
    fn manipulability_equals_abs_det_of_arm_jacobian(m in model_strategy(), q in q_strategy()) {
        let w = m.manipulability(q[1]).unwrap();
        let det = m.arm_jacobian(q[0], q[1]).unwrap().determinant().abs();
        prop_assert!((w - det).abs() < 1e-12 * (1.0 + m.l1() * m.l2()));
    }

    #[test]
    fn manipulability_optimum_is_at_q2_plus_minus_90_degrees(m in model_strategy(), q2 in -PI..PI) {
        let best = m.manipulability(FRAC_PI_2).unwrap();
        prop_assert!((best - m.l1() * m.l2()).abs() < 1e-12);
        prop_assert!((m.manipulability(-FRAC_PI_2).unwrap() - best).abs() < 1e-12);
        prop_assert!(m.manipulability(q2).unwrap() <= best + 1e-12);
        // At q2 = ±90° the shoulder-EE distance is d_opt (Eq. 4.5 and the text after it).
        prop_assert!((m.arm_fk(0.3, FRAC_PI_2).unwrap().norm() - m.d_opt()).abs() < 1e-12);
    }
}

fn arm_task(m: &mut PlanarModel, q: &[f64; 3], v: &[f64; 3]) -> ArmTask {
    let mut t = ArmTask::zeros(3);
    m.arm_task(q, v, &mut t).unwrap();
    t
}

proptest! {
    #[test]
    fn split_task_position_plus_arm_base_is_the_world_fk(
        mut m in model_strategy(), q in q_strategy(), v in v_strategy()
    ) {
        let t = arm_task(&mut m, &q, &v);
        let p_WA = m.arm_base_W(q[2]).unwrap();
        let p_WE = m.fk(&q).unwrap();
        prop_assert!((t.p_AE.xy() + p_WA - p_WE).norm() < 1e-12);
        prop_assert_eq!(t.p_AE.z, 0.0);
        let R = pose(&mut m, &q).rotation.to_rotation_matrix();
        prop_assert!((t.R_AE - R.matrix()).norm() < 1e-12);
        // J_WE_lin = rows 0-2 of J_WE.
        let j = jac(&mut m, &q);
        prop_assert_eq!(t.J_WE_lin.clone(), j.rows(0, 3).into_owned());
        prop_assert_eq!(m.base_coordinates().x, Some(2));
        prop_assert_eq!(m.arm_task_kind(), ArmTaskKind::PlanarPosition);
    }

    #[test]
    fn split_task_jacobian_and_jdot_v_equal_central_differences(
        mut m in model_strategy(), q in q_strategy(), v in v_strategy()
    ) {
        let h = 1e-6;
        let t = arm_task(&mut m, &q, &v);
        let tp = arm_task(&mut m, &step(&q, &v, h), &v);
        let tm = arm_task(&mut m, &step(&q, &v, -h), &v);
        let vv = nalgebra::DVector::from_column_slice(&v);
        // Along the motion: ṗ_AE = J_AE[0..3] v (the base moves, p_AE does not).
        let dp = (tp.p_AE - tm.p_AE) / (2.0 * h);
        let jv = &t.J_AE * &vv;
        prop_assert!((dp - jv.rows(0, 3)).norm() < 1e-6 * (1.0 + m.reach()));
        let dj = (&tp.J_AE * &vv - &tm.J_AE * &vv) / (2.0 * h);
        for r in 0..6 {
            prop_assert!((dj[r] - t.dJ_v_AE[r]).abs() < 1e-6 * (1.0 + m.reach()));
            prop_assert_eq!(t.J_AE[(r, 2)], 0.0);
        }
    }
}

#[test]
fn zero_pose_is_both_links_stretched_along_x_at_arm_base_height() {
    let mut m = PlanarModel::new(2.0, 1.5, 0.4, 0.7).unwrap();
    let x = pose(&mut m, &[0.0, 0.0, 1.0]);
    assert!((x.translation.vector - Vector3::new(1.0 + 0.4 + 3.5, 0.7, 0.0)).norm() < 1e-15);
    assert!(x.rotation.angle() < 1e-15);
}

#[test]
fn default_model_is_the_thesis_simulation() {
    let m = PlanarModel::default();
    assert_eq!((m.l1(), m.l2(), m.d(), m.h()), (3.5, 3.5, 0.0, 0.0));
    assert_eq!(m.reach(), 7.0);
    assert_eq!(m.inner_reach(), 0.0);
    let i = PlanarInertials::default();
    assert_eq!((i.m0, i.m1, i.m2, i.c1, i.c2), (10.0, 5.0, 5.0, 1.75, 1.75));
    assert!((i.i1 - 5.0 * 3.5 * 3.5 / 12.0).abs() < 1e-15);
}

#[test]
fn kinematics_rejects_wrong_lengths_non_finite_input_and_wrong_output_shape() {
    let mut m = PlanarModel::default();
    let mut x = Isometry3::identity();
    assert_eq!(
        m.ee_pose(&[0.0, 0.0], &mut x),
        Err(MmError::DimensionMismatch {
            what: "q",
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        m.ee_pose(&[0.0, f64::NAN, 0.0], &mut x),
        Err(MmError::NonFinite {
            what: "q",
            index: 1
        })
    );
    let mut j = DMatrix::zeros(6, 2);
    assert!(matches!(
        m.ee_jacobian(&[0.0; 3], &mut j),
        Err(MmError::DimensionMismatch {
            what: "j_we.ncols",
            ..
        })
    ));
    let mut dj = Vector6::zeros();
    assert_eq!(
        m.ee_jdot_v(&[0.0; 3], &[0.0, 0.0, f64::INFINITY], &mut dj),
        Err(MmError::NonFinite {
            what: "v",
            index: 2
        })
    );
    assert!(m.arm_fk(f64::NAN, 0.0).is_err());
    assert!(m.arm_jacobian(0.0, f64::INFINITY).is_err());
    assert!(m.arm_base_W(f64::NAN).is_err());
    assert!(m.manipulability(f64::NAN).is_err());
    assert!(m.fk(&[0.0, 0.0, f64::NAN]).is_err());
    assert_eq!((Kinematics::nq(&m), Kinematics::nv(&m)), (3, 3));
    assert_eq!((SplitKinematics::nq(&m), m.nq(), m.nv()), (3, 3, 3));
    let mut t = ArmTask::zeros(6);
    assert!(matches!(
        m.arm_task(&[0.0; 3], &[0.0; 3], &mut t),
        Err(MmError::DimensionMismatch {
            what: "out.J_AE.ncols",
            ..
        })
    ));
    let mut t = ArmTask::zeros(3);
    assert!(m.arm_task(&[0.0; 3], &[f64::NAN; 3], &mut t).is_err());
}
