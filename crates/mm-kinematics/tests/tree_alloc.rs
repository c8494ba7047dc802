//! FK, frame Jacobian, J̇v, the frame acceleration derivatives, IK and the `Kinematics` adapter allocate nothing after
//! construction (counting global allocator).
#![allow(non_snake_case)]

use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::Kinematics;
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::tree::{
    fk, fk_frame, frame_acceleration_derivatives, frame_jacobian, frame_jdot_v, solve_ik, Data,
    FrameDerivativesData, IkOptions, IkTarget, TreeKinematics,
};
use nalgebra::{DMatrix, Isometry3, Vector6};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn counting_allocator_is_installed() {
    assert_eq!(count_allocations(|| Vec::<u8>::with_capacity(8)), 1);
}

#[test]
fn fk_jacobian_and_jdot_v_allocate_nothing() {
    for m in [ur10(), ridgeback_ur10()] {
        let mut d = Data::new(&m);
        let ee = m.default_ee().unwrap();
        let q: Vec<f64> = (0..m.nq()).map(|k| 0.1 * k as f64 - 0.3).collect();
        let v: Vec<f64> = (0..m.nv()).map(|k| 0.2 - 0.05 * k as f64).collect();
        // warm-up
        fk(&m, &mut d, &q).unwrap();
        frame_jacobian(&m, &mut d, &q, ee).unwrap();
        frame_jdot_v(&m, &mut d, &q, &v, ee).unwrap();
        assert_eq!(count_allocations(|| fk(&m, &mut d, &q).map(|x| x.len())), 0);
        assert_eq!(
            count_allocations(|| fk_frame(&m, &mut d, &q, ee).is_ok()),
            0
        );
        assert_eq!(
            count_allocations(|| frame_jacobian(&m, &mut d, &q, ee).map(|j| j[(0, 0)])),
            0
        );
        assert_eq!(
            count_allocations(|| frame_jdot_v(&m, &mut d, &q, &v, ee).map(|a| a[0])),
            0
        );
        let mut out = FrameDerivativesData::new(&m);
        frame_acceleration_derivatives(&m, &mut d, &mut out, &q, &v, &v, ee).unwrap();
        assert_eq!(
            count_allocations(|| {
                frame_acceleration_derivatives(&m, &mut d, &mut out, &q, &v, &v, ee).is_ok()
            }),
            0
        );
        // errors allocate nothing either
        assert_eq!(count_allocations(|| fk(&m, &mut d, &q[1..]).is_err()), 0);
    }
}

#[test]
fn ik_iterations_allocate_nothing() {
    let m = ridgeback_ur10();
    let mut d = Data::new(&m);
    let ee = m.default_ee().unwrap();
    let q_true = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let X = fk_frame(&m, &mut d, &q_true, ee).unwrap();
    let opts = IkOptions::default();
    let mut q = [1.3, -0.5, 0.7, 0.5, -1.0, 0.6, 0.3, -0.3, 1.8];
    solve_ik(&m, &mut d, ee, &IkTarget::Pose(X), &mut q.clone(), &opts).unwrap();
    let n = count_allocations(|| solve_ik(&m, &mut d, ee, &IkTarget::Pose(X), &mut q, &opts));
    assert_eq!(n, 0);
    // an unreachable target (many iterations, then an error) allocates nothing
    let far = IkTarget::Position(nalgebra::Vector3::new(0.0, 0.0, 9.0));
    let mut q2 = q_true;
    let n = count_allocations(|| solve_ik(&m, &mut d, ee, &far, &mut q2, &opts).is_err());
    assert_eq!(n, 0);
}

#[test]
fn tree_kinematics_methods_allocate_nothing() {
    let mut k = TreeKinematics::with_default_ee(ridgeback_ur10()).unwrap();
    let q = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let v = [0.4, -0.3, 1.2, 0.5, -1.0, 1.5, 0.7, -2.0, 1.1];
    let mut x = Isometry3::identity();
    let mut j = DMatrix::zeros(6, 9);
    let mut a = Vector6::zeros();
    k.ee_pose(&q, &mut x).unwrap();
    k.ee_jacobian(&q, &mut j).unwrap();
    k.ee_jdot_v(&q, &v, &mut a).unwrap();
    assert_eq!(count_allocations(|| k.ee_pose(&q, &mut x)), 0);
    assert_eq!(count_allocations(|| k.ee_jacobian(&q, &mut j)), 0);
    assert_eq!(count_allocations(|| k.ee_jdot_v(&q, &v, &mut a)), 0);
}

#[test]
fn option_lookups_by_name_allocate_nothing() {
    let m = ridgeback_ur10();
    assert_eq!(count_allocations(|| m.find_frame("tool0").is_some()), 0);
    assert_eq!(
        count_allocations(|| m.find_frame("no_such_link").is_none()),
        0
    );
    assert_eq!(
        count_allocations(|| m.find_joint("elbow_joint").is_some()),
        0
    );
    assert_eq!(
        count_allocations(|| m.find_joint("no_such_joint").is_none()),
        0
    );
    // The found lookups of the Result forms allocate nothing either (only a miss builds
    // the error with its names).
    assert_eq!(count_allocations(|| m.frame_id("tool0").is_ok()), 0);
    assert_eq!(count_allocations(|| m.joint_id("elbow_joint").is_ok()), 0);
}

#[test]
fn views_sharing_one_model_allocate_nothing_per_call() {
    let shared = std::sync::Arc::new(ridgeback_ur10());
    let ee = shared.frame_id("tool0").unwrap();
    let mut a = TreeKinematics::new(std::sync::Arc::clone(&shared), ee).unwrap();
    let mut b = a.clone();
    let q = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let mut j = DMatrix::zeros(6, 9);
    a.ee_jacobian(&q, &mut j).unwrap();
    b.ee_jacobian(&q, &mut j).unwrap();
    assert_eq!(count_allocations(|| a.ee_jacobian(&q, &mut j)), 0);
    assert_eq!(count_allocations(|| b.ee_jacobian(&q, &mut j)), 0);
}
