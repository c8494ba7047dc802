//! Time per call of every resolver (criterion). Numbers and machine: benches/README.md.
#![allow(non_snake_case)]

use criterion::{criterion_group, criterion_main, Criterion};
use mm_core::{Kinematics, Measurement, RedundancyResolver, Reference, Split, TaskReference};
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::velocity_qp::VelocityQpConfig;
use mm_redundancy::{
    AccelerationResolver, Band, BaseReference, Bypass, HeadingPolicy, IntegratingResolver,
    JointRange, Manipulability, ObjectiveSet, PlanarAnalyticResolver, PlanarQpResolver,
    ProjectedAcceleration, ProjectedGradient, ReducedGradient, SmoothHandover,
    SpatialAnalyticResolver, SpatialQpResolver, TaskRows, VelocityQp, VelocityResolver,
    WeightedPseudoInverse,
};
use nalgebra::Vector3;
use std::hint::black_box;

const Q6: [f64; 6] = [0.3, 0.4, 1.2, 0.1, -0.2, 0.5];

fn objectives(nv: usize, lo: &[f64], hi: &[f64]) -> ObjectiveSet {
    ObjectiveSet::new(nv)
        .with(1.0, Manipulability::new(nv))
        .unwrap()
        .with(0.5, JointRange::new(lo, hi).unwrap())
        .unwrap()
}

fn spatial_objectives() -> ObjectiveSet {
    let inf = f64::INFINITY;
    objectives(
        6,
        &[-3.0, -2.0, -3.0, -inf, -inf, -inf],
        &[3.0, 2.0, 3.0, inf, inf, inf],
    )
}

fn bench_velocity(c: &mut Criterion, name: &str, r: &mut dyn VelocityResolver, q: &[f64]) {
    let mut out = vec![0.0; r.nv()];
    let xd: Vec<f64> = (0..r.task_dim()).map(|i| 0.1 * (i as f64 + 1.0)).collect();
    c.bench_function(name, |b| {
        b.iter(|| r.solve(black_box(q), black_box(&xd), &mut out).unwrap())
    });
}

fn velocity_level(c: &mut Criterion) {
    let task = TaskRows::position();
    let m = SpatialModel::default;
    bench_velocity(
        c,
        "spatial6/weighted_pinv",
        &mut WeightedPseudoInverse::new(m(), task, &[1.0; 6], 0.0).unwrap(),
        &Q6,
    );
    bench_velocity(
        c,
        "spatial6/damped_least_squares",
        &mut WeightedPseudoInverse::new(m(), task, &[1.0; 6], 0.05).unwrap(),
        &Q6,
    );
    bench_velocity(
        c,
        "spatial6/projected_gradient",
        &mut ProjectedGradient::new(m(), task, &[1.0; 6], 0.0, spatial_objectives(), 1.0).unwrap(),
        &Q6,
    );
    bench_velocity(
        c,
        "spatial6/reduced_gradient",
        &mut ReducedGradient::new(m(), task, &[0, 1, 2], spatial_objectives(), 1.0).unwrap(),
        &Q6,
    );
    let cfg = VelocityQpConfig {
        task_weight: 1e4,
        joint_weights: vec![1.0; 6],
        velocity_limits: vec![1.0; 6],
        acceleration_limits: vec![10.0; 6],
        dt: 0.01,
        k0: 0.0,
        backend: mm_redundancy::QpBackend::Clarabel,
    };
    let mut cfg_as = cfg.clone();
    cfg_as.backend = mm_redundancy::QpBackend::ActiveSet;
    bench_velocity(
        c,
        "spatial6/velocity_qp_clarabel",
        &mut VelocityQp::new(m(), task, cfg, ObjectiveSet::new(6)).unwrap(),
        &Q6,
    );
    bench_velocity(
        c,
        "spatial6/velocity_qp_active_set",
        &mut VelocityQp::new(m(), task, cfg_as, ObjectiveSet::new(6)).unwrap(),
        &Q6,
    );
    let mut acc =
        ProjectedAcceleration::new(m(), task, &[1.0; 6], 0.0, spatial_objectives(), 1.0, 2.0)
            .unwrap();
    let mut out = [0.0; 6];
    let v = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1];
    c.bench_function("spatial6/projected_acceleration", |b| {
        b.iter(|| {
            acc.solve(black_box(&Q6), black_box(&v), &[0.1, 0.2, 0.3], &mut out)
                .unwrap()
        })
    });
    // The 9-DoF Ridgeback + UR10 tree.
    let model = mm_kinematics::robots::ridgeback_ur10();
    let ee = model.frame_id("tool0").unwrap();
    let tree = || mm_kinematics::tree::TreeKinematics::new(model.clone(), ee).unwrap();
    let nv = tree().nv();
    let q9: Vec<f64> = (0..nv)
        .map(|i| 0.3 * ((i as f64) * 1.7).sin() + 0.2)
        .collect();
    bench_velocity(
        c,
        "ridgeback_ur10/weighted_pinv_pose",
        &mut WeightedPseudoInverse::new(tree(), TaskRows::pose(), &vec![1.0; nv], 0.0).unwrap(),
        &q9,
    );
    let inf = f64::INFINITY;
    let mut lo = vec![-6.0; nv];
    let mut hi = vec![6.0; nv];
    for i in 0..3 {
        lo[i] = -inf;
        hi[i] = inf;
    }
    bench_velocity(
        c,
        "ridgeback_ur10/projected_gradient_position",
        &mut ProjectedGradient::new(
            tree(),
            task,
            &vec![1.0; nv],
            0.0,
            objectives(nv, &lo, &hi),
            1.0,
        )
        .unwrap(),
        &q9,
    );
}

fn bench_resolver(
    c: &mut Criterion,
    name: &str,
    r: &mut dyn RedundancyResolver,
    reference: &Reference,
) {
    let meas = Measurement::zeros(6, 6);
    let mut split = Split::default();
    let mut t = 0.0;
    c.bench_function(name, |b| {
        b.iter(|| {
            t += 0.01;
            r.resolve(t, 0.01, black_box(reference), &meas, &mut split)
                .unwrap()
        })
    });
}

fn position_level(c: &mut Criterion) {
    let pmap = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let smap = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let pref = Reference::EndEffector(TaskReference {
        p: Vector3::new(6.0, 1.0, 0.0),
        v: Vector3::new(0.5, 0.1, 0.0),
        a: Vector3::zeros(),
    });
    let sref = Reference::EndEffector(TaskReference {
        p: Vector3::new(1.3, 0.4, 0.9),
        v: Vector3::new(0.2, 0.1, 0.05),
        a: Vector3::zeros(),
    });
    bench_resolver(
        c,
        "planar/analytic",
        &mut PlanarAnalyticResolver::new(pmap, BaseReference::Measured, Band::Manipulability),
        &pref,
    );
    bench_resolver(
        c,
        "planar/qp_thesis",
        &mut PlanarQpResolver::thesis(pmap, BaseReference::Measured).unwrap(),
        &pref,
    );
    bench_resolver(
        c,
        "spatial/analytic",
        &mut SpatialAnalyticResolver::new(
            smap,
            BaseReference::Measured,
            HeadingPolicy::Free,
            Band::Manipulability,
        )
        .unwrap(),
        &sref,
    );
    bench_resolver(
        c,
        "spatial/qp_thesis",
        &mut SpatialQpResolver::thesis(smap, BaseReference::Measured, HeadingPolicy::Free).unwrap(),
        &sref,
    );
    bench_resolver(
        c,
        "spatial/smooth_handover",
        &mut SmoothHandover::new(
            smap,
            HeadingPolicy::Fixed(0.0),
            Band::Manipulability,
            0.1,
            0.05,
        )
        .unwrap(),
        &sref,
    );
    let sep = Reference::Separate {
        arm: TaskReference::at_rest(Vector3::new(0.8, 0.0, 0.9)),
        base: TaskReference::at_rest(Vector3::zeros()),
    };
    bench_resolver(c, "bypass", &mut Bypass, &sep);
    let pg = ProjectedGradient::new(
        SpatialModel::default(),
        TaskRows::position(),
        &[1.0; 6],
        0.0,
        spatial_objectives(),
        1.0,
    )
    .unwrap();
    let mut meas_q = Measurement::zeros(6, 6);
    meas_q.joints.q.copy_from_slice(&Q6);
    let mut integ = IntegratingResolver::new(pg, smap, 10.0).unwrap();
    let mut split = Split::default();
    integ
        .resolve(0.0, 0.01, &sref, &meas_q, &mut split)
        .unwrap();
    c.bench_function("spatial/integrating_projected_gradient", |b| {
        b.iter(|| {
            integ
                .resolve(0.0, 0.001, black_box(&sref), &meas_q, &mut split)
                .unwrap()
        })
    });
}

criterion_group!(benches, velocity_level, position_level);
criterion_main!(benches);
