//! The thesis models' FK, Jacobians, J̇q̇, IK and ρ maps allocate nothing.
#![allow(non_snake_case)]

use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{ArmTask, Kinematics, SplitKinematics};
use mm_kinematics::analytic_ik::{planar_ik, spatial_ik, Elbow};
use mm_kinematics::planar::PlanarModel;
use mm_kinematics::rho::{PlanarRhoMap, RhoLimits, SpatialRhoMap};
use mm_kinematics::spatial::SpatialModel;
use nalgebra::{DMatrix, Isometry3, Vector2, Vector3, Vector6};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn assert_no_alloc(name: &str, mut f: impl FnMut()) {
    f(); // warm-up
    let n = count_allocations(&mut f);
    assert_eq!(n, 0, "{name} allocated {n} times");
}

#[test]
fn planar_model_fk_jacobian_jdot_ik_and_rho_maps_allocate_nothing() {
    let mut m = PlanarModel::default();
    let map = PlanarRhoMap::new(m, RhoLimits::thesis_planar()).unwrap();
    let q = [0.3, -1.1, 2.0];
    let v = [0.5, -0.2, 0.1];
    let mut x = Isometry3::identity();
    let mut j = DMatrix::zeros(6, 3);
    let mut dj = Vector6::zeros();
    let p = Vector2::new(8.0, 1.0);
    assert_no_alloc("planar ee_pose", || m.ee_pose(&q, &mut x).unwrap());
    assert_no_alloc("planar ee_jacobian", || m.ee_jacobian(&q, &mut j).unwrap());
    assert_no_alloc("planar ee_jdot_v", || m.ee_jdot_v(&q, &v, &mut dj).unwrap());
    let mut task = ArmTask::zeros(3);
    assert_no_alloc("planar arm_task", || m.arm_task(&q, &v, &mut task).unwrap());
    assert_no_alloc("planar fk/jacobian_xy", || {
        std::hint::black_box((m.fk(&q).unwrap(), m.jacobian_xy(&q).unwrap()));
    });
    assert_no_alloc("planar ik", || {
        std::hint::black_box(planar_ik(&m, &p, 2.0, Elbow::Up).unwrap());
    });
    assert_no_alloc("planar rho maps", || {
        std::hint::black_box(map.rho_of_q(&q).unwrap());
        std::hint::black_box(map.q_of_rho(&p, 4.0, Elbow::Up).unwrap());
        std::hint::black_box(map.rho_record(4.0, p.y).unwrap());
        std::hint::black_box(map.manipulability_band_jet(p.y).unwrap());
    });
    assert_no_alloc("planar errors", || {
        std::hint::black_box(map.rho_bounds(9.0).unwrap_err());
        std::hint::black_box(planar_ik(&m, &Vector2::new(100.0, 0.0), 0.0, Elbow::Up).unwrap_err());
    });
}

#[test]
fn spatial_model_fk_jacobian_jdot_ik_and_rho_maps_allocate_nothing() {
    let mut m = SpatialModel::default();
    let map = SpatialRhoMap::new(m, RhoLimits::spatial_default()).unwrap();
    let q = [0.3, 0.4, -0.9, 1.0, -1.0, 0.2];
    let v = [0.5, -0.2, 0.1, 0.3, 0.2, -0.4];
    let mut x = Isometry3::identity();
    let mut j = DMatrix::zeros(6, 6);
    let mut dj = Vector6::zeros();
    let p = Vector3::new(1.5, 0.5, 0.9);
    let base = Vector3::new(0.5, 0.2, 0.1);
    assert_no_alloc("spatial ee_pose", || m.ee_pose(&q, &mut x).unwrap());
    assert_no_alloc("spatial ee_jacobian", || m.ee_jacobian(&q, &mut j).unwrap());
    assert_no_alloc("spatial ee_jdot_v", || {
        m.ee_jdot_v(&q, &v, &mut dj).unwrap()
    });
    let mut task = ArmTask::zeros(6);
    assert_no_alloc("spatial arm_task", || {
        m.arm_task(&q, &v, &mut task).unwrap()
    });
    assert_no_alloc("spatial ik", || {
        std::hint::black_box(spatial_ik(&m, &p, &base, Elbow::Up).unwrap());
    });
    assert_no_alloc("spatial rho maps", || {
        std::hint::black_box(map.rho_of_q(&q).unwrap());
        std::hint::black_box(map.q_of_rho(&p, 0.8, 0.1, 0.2, Elbow::Up).unwrap());
        std::hint::black_box(map.rho_record(0.8, 0.1, 0.2, p.z).unwrap());
        std::hint::black_box(map.rho1_bounds_jet(p.z).unwrap());
    });
}
