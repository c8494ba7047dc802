//! FK, Jacobian, J̇q̇, IK and ρ-map timings of the thesis' closed-form planar and spatial
//! models (through the `mm_core::Kinematics` trait, as controllers call them).
#![allow(non_snake_case)]

use criterion::{criterion_group, criterion_main, Criterion};
use mm_core::Kinematics;
use mm_kinematics::analytic_ik::{planar_ik, spatial_ik, Elbow};
use mm_kinematics::planar::PlanarModel;
use mm_kinematics::rho::{PlanarRhoMap, RhoLimits, SpatialRhoMap};
use mm_kinematics::spatial::SpatialModel;
use nalgebra::{DMatrix, Isometry3, Vector2, Vector3, Vector6};
use std::hint::black_box;

fn planar(c: &mut Criterion) {
    let mut m = PlanarModel::default();
    let map = PlanarRhoMap::new(m, RhoLimits::thesis_planar()).unwrap();
    let q = [0.3, -1.1, 2.0];
    let v = [0.5, -0.2, 0.1];
    let mut x = Isometry3::identity();
    let mut j = DMatrix::zeros(6, 3);
    let mut dj = Vector6::zeros();
    let p = Vector2::new(8.0, 1.0);
    let mut g = c.benchmark_group("planar");
    g.bench_function("fk", |b| {
        b.iter(|| m.ee_pose(black_box(&q), &mut x).unwrap())
    });
    g.bench_function("jacobian", |b| {
        b.iter(|| m.ee_jacobian(black_box(&q), &mut j).unwrap())
    });
    g.bench_function("jdot_v", |b| {
        b.iter(|| m.ee_jdot_v(black_box(&q), black_box(&v), &mut dj).unwrap())
    });
    g.bench_function("ik", |b| {
        b.iter(|| planar_ik(&m, black_box(&p), 2.0, Elbow::Up).unwrap())
    });
    g.bench_function("q_of_rho", |b| {
        b.iter(|| map.q_of_rho(black_box(&p), 4.0, Elbow::Up).unwrap())
    });
    g.bench_function("rho_record", |b| {
        b.iter(|| map.rho_record(black_box(4.0), black_box(1.0)).unwrap())
    });
    g.finish();
}

fn spatial(c: &mut Criterion) {
    let mut m = SpatialModel::default();
    let map = SpatialRhoMap::new(m, RhoLimits::spatial_default()).unwrap();
    let q = [0.3, 0.4, -0.9, 1.0, -1.0, 0.2];
    let v = [0.5, -0.2, 0.1, 0.3, 0.2, -0.4];
    let mut x = Isometry3::identity();
    let mut j = DMatrix::zeros(6, 6);
    let mut dj = Vector6::zeros();
    let p = Vector3::new(1.5, 0.5, 0.9);
    let base = Vector3::new(0.5, 0.2, 0.1);
    let mut g = c.benchmark_group("spatial");
    g.bench_function("fk", |b| {
        b.iter(|| m.ee_pose(black_box(&q), &mut x).unwrap())
    });
    g.bench_function("jacobian", |b| {
        b.iter(|| m.ee_jacobian(black_box(&q), &mut j).unwrap())
    });
    g.bench_function("jdot_v", |b| {
        b.iter(|| m.ee_jdot_v(black_box(&q), black_box(&v), &mut dj).unwrap())
    });
    g.bench_function("ik", |b| {
        b.iter(|| spatial_ik(&m, black_box(&p), &base, Elbow::Up).unwrap())
    });
    g.bench_function("q_of_rho", |b| {
        b.iter(|| {
            map.q_of_rho(black_box(&p), 0.8, 0.1, 0.2, Elbow::Up)
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, planar, spatial);
criterion_main!(benches);
