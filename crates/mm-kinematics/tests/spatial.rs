//! Laws of the spatial 6-DoF model (thesis §3.2.1): Jacobian and J̇q̇ against finite
//! differences of the FK, Eq. (3.15) as composition of Eq. (3.13), the q = 0 pose, the arm
//! Jacobian Eq. (3.14) and input validation.
#![allow(non_snake_case)]

use mm_core::{ArmTask, Kinematics, MmError, SplitKinematics};
use mm_kinematics::spatial::SpatialModel;
use nalgebra::{DMatrix, Isometry3, Rotation3, UnitQuaternion, Vector3, Vector6};
use proptest::prelude::*;
use std::f64::consts::PI;

fn model_strategy() -> impl Strategy<Value = SpatialModel> {
    (0.0..1.5f64, 0.2..1.5f64, 0.2..1.5f64, -0.5..0.5f64)
        .prop_map(|(l1, l2, l3, d)| SpatialModel::new(l1, l2, l3, d).unwrap())
}

fn q_strategy() -> impl Strategy<Value = [f64; 6]> {
    (
        proptest::array::uniform3(-PI..PI),
        proptest::array::uniform2(-5.0..5.0f64),
        -PI..PI,
    )
        .prop_map(|(a, b, t)| [a[0], a[1], a[2], b[0], b[1], t])
}

fn v_strategy() -> impl Strategy<Value = [f64; 6]> {
    proptest::array::uniform6(-2.0..2.0f64)
}

fn pose(m: &mut SpatialModel, q: &[f64; 6]) -> Isometry3<f64> {
    let mut x = Isometry3::identity();
    m.ee_pose(q, &mut x).unwrap();
    x
}

fn jac(m: &mut SpatialModel, q: &[f64; 6]) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, 6);
    m.ee_jacobian(q, &mut j).unwrap();
    j
}

fn step(q: &[f64; 6], dir: &[f64; 6], h: f64) -> [f64; 6] {
    std::array::from_fn(|i| q[i] + h * dir[i])
}

fn pose_rate(m: &mut SpatialModel, q: &[f64; 6], dir: &[f64; 6]) -> Vector6<f64> {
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
        for c in 0..6 {
            let mut e = [0.0; 6];
            e[c] = 1.0;
            let fd = pose_rate(&mut m, &q, &e);
            for r in 0..6 {
                prop_assert!((j[(r, c)] - fd[r]).abs() < 1e-7,
                    "J[{},{}] = {} vs fd {}", r, c, j[(r, c)], fd[r]);
            }
        }
        prop_assert_eq!(DMatrix::from_column_slice(6, 6, m.jacobian_W(&q).unwrap().as_slice()), j);
    }

    #[test]
    fn jdot_v_equals_directional_difference_of_jacobian_times_v(
        mut m in model_strategy(), q in q_strategy(), v in v_strategy()
    ) {
        let h = 1e-6;
        let vv = nalgebra::DVector::from_column_slice(&v);
        let fd = (jac(&mut m, &step(&q, &v, h)) * &vv - jac(&mut m, &step(&q, &v, -h)) * &vv) / (2.0 * h);
        let mut djv = Vector6::zeros();
        m.ee_jdot_v(&q, &v, &mut djv).unwrap();
        for r in 0..6 {
            prop_assert!((djv[r] - fd[r]).abs() < 1e-6, "row {}: {} vs {}", r, djv[r], fd[r]);
        }
        prop_assert_eq!(m.jdot_v_W(&q, &v).unwrap(), djv);
    }

    #[test]
    fn world_fk_is_arm_base_plus_rotated_arm_fk(m in model_strategy(), q in q_strategy()) {
        // Eq. (3.15) = p_WA + R_z(θ) · Eq. (3.13).
        let p = m.fk(&q).unwrap();
        let p_WA = m.arm_base_W(q[3], q[4], q[5]).unwrap();
        let R_WB = Rotation3::from_axis_angle(&Vector3::z_axis(), q[5]);
        let p_AE = m.arm_fk(q[0], q[1], q[2]).unwrap();
        prop_assert!((p - (p_WA + R_WB * p_AE)).norm() < 1e-12);
        // The arm block of J_WE is R_WB · Eq. (3.14).
        let ja = m.arm_jacobian(q[0], q[1], q[2]).unwrap();
        let jw = m.jacobian_W(&q).unwrap();
        let block = jw.fixed_view::<3, 3>(0, 0).into_owned();
        prop_assert!((block - R_WB.matrix() * ja).norm() < 1e-12);
    }

    #[test]
    fn arm_manipulability_equals_abs_det_of_arm_jacobian(m in model_strategy(), q in q_strategy()) {
        let w = m.arm_manipulability(q[1], q[2]).unwrap();
        let det = m.arm_jacobian(q[0], q[1], q[2]).unwrap().determinant().abs();
        prop_assert!((w - det).abs() < 1e-12);
    }

    #[test]
    fn ee_rotation_is_heading_times_pitch(m in model_strategy(), q in q_strategy()) {
        let r = m.ee_rotation(&q).unwrap().to_rotation_matrix();
        let x_E = r * Vector3::x();
        let psi = q[5] + q[0];
        let pitch = q[1] + q[2];
        // E's x axis points along the forearm: heading ψ, elevation q2 + q3.
        let expected = Vector3::new(pitch.cos() * psi.cos(), pitch.cos() * psi.sin(), pitch.sin());
        prop_assert!((x_E - expected).norm() < 1e-12);
        // E's y axis stays horizontal.
        prop_assert!((r * Vector3::y()).z.abs() < 1e-12);
    }
}

fn arm_task(m: &mut SpatialModel, q: &[f64; 6], v: &[f64; 6]) -> ArmTask {
    let mut t = ArmTask::zeros(6);
    m.arm_task(q, v, &mut t).unwrap();
    t
}

proptest! {
    #[test]
    fn split_task_arm_pose_composed_with_the_arm_base_is_the_world_pose(
        mut m in model_strategy(), q in q_strategy(), v in v_strategy()
    ) {
        let t = arm_task(&mut m, &q, &v);
        let R_WB = Rotation3::from_axis_angle(&Vector3::z_axis(), q[5]);
        let p_WA = m.arm_base_W(q[3], q[4], q[5]).unwrap();
        let x = pose(&mut m, &q);
        prop_assert!((p_WA + R_WB * t.p_AE - x.translation.vector).norm() < 1e-12);
        prop_assert!((R_WB.matrix() * t.R_AE - x.rotation.to_rotation_matrix().matrix()).norm() < 1e-12);
        prop_assert!((t.p_AE - m.arm_fk(q[0], q[1], q[2]).unwrap()).norm() < 1e-12);
        let j = jac(&mut m, &q);
        prop_assert_eq!(t.J_WE_lin.clone(), j.rows(0, 3).into_owned());
        let b = m.base_coordinates();
        prop_assert_eq!((b.x, b.y, b.theta), (Some(3), Some(4), Some(5)));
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
        let jv = &t.J_AE * &vv;
        let dp = (tp.p_AE - tm.p_AE) / (2.0 * h);
        prop_assert!((dp - jv.rows(0, 3)).norm() < 1e-6);
        // Angular velocity of E relative to A, in A: from R_AE(t ± h).
        // (Through a quaternion: Rotation3::angle uses acos, too inaccurate for tiny angles.)
        let Rp = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(tp.R_AE));
        let Rm = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(tm.R_AE));
        let w = (Rp * Rm.inverse()).scaled_axis() / (2.0 * h);
        prop_assert!((w - jv.rows(3, 3)).norm() < 1e-6);
        let dj = (&tp.J_AE * &vv - &tm.J_AE * &vv) / (2.0 * h);
        for r in 0..6 {
            prop_assert!((dj[r] - t.dJ_v_AE[r]).abs() < 1e-6, "row {}: {} vs {}", r, t.dJ_v_AE[r], dj[r]);
            for c in 3..6 {
                prop_assert_eq!(t.J_AE[(r, c)], 0.0);
            }
        }
    }
}

#[test]
fn zero_pose_is_stretched_forward_along_the_heading_at_shoulder_height() {
    let mut m = SpatialModel::default();
    let theta = 0.7;
    let x = pose(&mut m, &[0.0, 0.0, 0.0, 1.0, -2.0, theta]);
    let reach = m.d() + m.l2() + m.l3();
    let expected = Vector3::new(
        1.0 + reach * theta.cos(),
        -2.0 + reach * theta.sin(),
        m.l1(),
    );
    assert!((x.translation.vector - expected).norm() < 1e-14);
    assert!((x.rotation.angle() - theta).abs() < 1e-14);
}

#[test]
fn positive_shoulder_lift_raises_the_end_effector() {
    let m = SpatialModel::default();
    let p0 = m.fk(&[0.0; 6]).unwrap();
    let p1 = m.fk(&[0.0, 0.1, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let p2 = m.fk(&[0.0, 0.0, 0.1, 0.0, 0.0, 0.0]).unwrap();
    assert!(p1.z > p0.z && p2.z > p0.z);
}

#[test]
fn kinematics_rejects_wrong_lengths_non_finite_input_and_wrong_output_shape() {
    let mut m = SpatialModel::default();
    let mut x = Isometry3::identity();
    assert_eq!(
        m.ee_pose(&[0.0; 5], &mut x),
        Err(MmError::DimensionMismatch {
            what: "q",
            expected: 6,
            got: 5
        })
    );
    assert_eq!(
        m.ee_pose(&[0.0, 0.0, 0.0, 0.0, f64::NAN, 0.0], &mut x),
        Err(MmError::NonFinite {
            what: "q",
            index: 4
        })
    );
    let mut j = DMatrix::zeros(3, 6);
    assert!(matches!(
        m.ee_jacobian(&[0.0; 6], &mut j),
        Err(MmError::DimensionMismatch {
            what: "j_we.nrows",
            ..
        })
    ));
    let mut dj = Vector6::zeros();
    assert!(m.ee_jdot_v(&[0.0; 6], &[0.0; 7], &mut dj).is_err());
    assert!(m.arm_fk(0.0, f64::NAN, 0.0).is_err());
    assert!(m.arm_jacobian(f64::INFINITY, 0.0, 0.0).is_err());
    assert!(m.arm_base_W(0.0, 0.0, f64::NAN).is_err());
    assert!(m.jdot_v_W(&[0.0; 6], &[f64::NAN; 6]).is_err());
    assert_eq!((Kinematics::nq(&m), Kinematics::nv(&m)), (6, 6));
    assert_eq!((SplitKinematics::nv(&m), m.nq(), m.nv()), (6, 6, 6));
    let mut t = ArmTask::zeros(3);
    assert!(m.arm_task(&[0.0; 6], &[0.0; 6], &mut t).is_err());
    let mut t = ArmTask::zeros(6);
    assert!(m.arm_task(&[f64::NAN; 6], &[0.0; 6], &mut t).is_err());
}
