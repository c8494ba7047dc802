//! Laws of the split-task view of a URDF mobile manipulator.
#![allow(non_snake_case)]

use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{ArmTask, ArmTaskKind, BaseCoordinates, SplitKinematics};
use mm_kinematics::MobileTree;
use proptest::prelude::*;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn task(m: &mut MobileTree, q: &[f64], v: &[f64]) -> ArmTask {
    let mut t = ArmTask::zeros(m.nv());
    m.arm_task(q, v, &mut t).unwrap();
    t
}

/// Rotation vector of a rotation close to identity, from its skew-symmetric part
/// (accurate for small angles, unlike an acos of the trace).
fn rotvec(r: &mm_core::na::Matrix3<f64>) -> mm_core::na::Vector3<f64> {
    mm_core::na::Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn arm_task_is_independent_of_the_base_pose(q in proptest::collection::vec(-3.0..3.0f64, 9),
                                                 b in proptest::collection::vec(-3.0..3.0f64, 3)) {
        let mut m = MobileTree::ridgeback_ur10().unwrap();
        let v = vec![0.0; 9];
        let t0 = task(&mut m, &q, &v);
        let mut q2 = q.clone();
        q2[..3].copy_from_slice(&b);
        let t1 = task(&mut m, &q2, &v);
        prop_assert!((t0.p_AE - t1.p_AE).amax() < 1e-12);
        prop_assert!((t0.R_AE - t1.R_AE).amax() < 1e-12);
        prop_assert!((t0.J_AE - t1.J_AE).amax() < 1e-12);
    }

    #[test]
    fn arm_jacobian_equals_central_difference_of_arm_pose(q in proptest::collection::vec(-3.0..3.0f64, 9)) {
        let mut m = MobileTree::ridgeback_ur10().unwrap();
        let v = vec![0.0; 9];
        let t = task(&mut m, &q, &v);
        let h = 1e-6;
        for j in 0..9 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let tp = task(&mut m, &qp, &v);
            let tm = task(&mut m, &qm, &v);
            let dp = (tp.p_AE - tm.p_AE) / (2.0 * h);
            // angular: ω^A ≈ log(R(q+h) R(q−h)ᵀ) / 2h
            let dw = rotvec(&(tp.R_AE * tm.R_AE.transpose())) / (2.0 * h);
            for r in 0..3 {
                prop_assert!((dp[r] - t.J_AE[(r, j)]).abs() < 1e-7, "lin row {} col {}", r, j);
                prop_assert!((dw[r] - t.J_AE[(r + 3, j)]).abs() < 1e-7, "ang row {} col {}", r, j);
            }
        }
    }

    #[test]
    fn arm_jdot_v_equals_difference_of_jv_along_the_arm_motion(
        q in proptest::collection::vec(-3.0..3.0f64, 9),
        v in proptest::collection::vec(-1.5..1.5f64, 9)) {
        let mut m = MobileTree::ridgeback_ur10().unwrap();
        let t = task(&mut m, &q, &v);
        let mut va = v.clone();
        va[..3].fill(0.0);
        let h = 1e-6;
        let jv = |m: &mut MobileTree, s: f64| {
            let qs: Vec<f64> = q.iter().zip(&va).map(|(a, b)| a + s * b).collect();
            let ts = task(m, &qs, &v);
            &ts.J_AE * mm_core::na::DVector::from_row_slice(&va)
        };
        let d = (jv(&mut m, h) - jv(&mut m, -h)) / (2.0 * h);
        for r in 0..6 {
            prop_assert!((d[r] - t.dJ_v_AE[r]).abs() < 1e-6, "row {}: {} vs {}", r, d[r], t.dJ_v_AE[r]);
        }
    }
}

#[test]
fn arm_task_allocates_nothing() {
    let mut m = MobileTree::ridgeback_ur10().unwrap();
    let q = [0.1, -0.2, 0.3, 0.4, -1.0, 1.2, 0.2, 0.5, -0.3];
    let v = [0.2; 9];
    let mut t = ArmTask::zeros(9);
    m.arm_task(&q, &v, &mut t).unwrap();
    let n = count_allocations(|| m.arm_task(&q, &v, &mut t).unwrap());
    assert_eq!(n, 0);
}

#[test]
fn non_square_task_and_moving_mount_are_rejected() {
    let base = BaseCoordinates {
        x: Some(0),
        y: Some(1),
        theta: Some(2),
    };
    let model = mm_kinematics::robots::ridgeback_ur10();
    assert!(MobileTree::new(
        model.clone(),
        "tool0",
        "arm_base_link",
        base,
        ArmTaskKind::Position
    )
    .is_err());
    assert!(MobileTree::new(
        model.clone(),
        "tool0",
        "upper_arm_link",
        base,
        ArmTaskKind::Pose
    )
    .is_err());
    assert!(MobileTree::new(
        model,
        "no_such_link",
        "arm_base_link",
        base,
        ArmTaskKind::Pose
    )
    .is_err());
}

#[test]
fn whole_tree_kinematics_equal_tree_kinematics_of_the_same_ee() {
    use mm_core::na::{DMatrix, Isometry3, Vector6};
    use mm_core::Kinematics;
    let mut m = MobileTree::ridgeback_ur10().unwrap();
    let mut t = mm_kinematics::tree::TreeKinematics::with_ee_name(
        mm_kinematics::robots::ridgeback_ur10(),
        "tool0",
    )
    .unwrap();
    let q = [0.4, -0.3, 0.7, 0.1, -1.1, 1.3, -0.2, 0.9, 0.3];
    let v = [0.3; 9];
    let (mut x1, mut x2) = (Isometry3::identity(), Isometry3::identity());
    m.ee_pose(&q, &mut x1).unwrap();
    t.ee_pose(&q, &mut x2).unwrap();
    assert!((x1.to_homogeneous() - x2.to_homogeneous()).amax() < 1e-15);
    let (mut j1, mut j2) = (DMatrix::zeros(6, 9), DMatrix::zeros(6, 9));
    m.ee_jacobian(&q, &mut j1).unwrap();
    t.ee_jacobian(&q, &mut j2).unwrap();
    assert!((j1 - j2).amax() < 1e-15);
    let (mut a1, mut a2) = (Vector6::zeros(), Vector6::zeros());
    m.ee_jdot_v(&q, &v, &mut a1).unwrap();
    t.ee_jdot_v(&q, &v, &mut a2).unwrap();
    assert!((a1 - a2).amax() < 1e-15);
}

#[test]
fn base_coordinates_are_found_by_joint_name() {
    let model = mm_kinematics::robots::ridgeback_ur10();
    let b = MobileTree::base_coordinates_of(
        &model,
        Some("base_x_joint"),
        Some("base_y_joint"),
        Some("base_theta_joint"),
    )
    .unwrap();
    assert_eq!((b.x, b.y, b.theta), (Some(0), Some(1), Some(2)));
    assert!(MobileTree::base_coordinates_of(&model, Some("nope"), None, None).is_err());
}
