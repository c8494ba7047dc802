//! Criterion bench of `aba` on the planar tree, UR10, Ridgeback + UR10 and serial chains,
//! and of `Dynamics::forward_dynamics` of the closed-form planar model.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mm_core::{Dynamics, DynamicsWorkspace};
use mm_dynamics::{aba, forward_dynamics_crba, DynamicsData, PlanarDynamics};
use std::hint::black_box;

mod common;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("aba");
    for (name, model) in common::models() {
        let mut d = DynamicsData::new(&model);
        let (q, v, a) = common::state(model.nv());
        group.bench_function(BenchmarkId::new("aba", &name), |b| {
            b.iter(|| {
                aba(&model, &mut d, black_box(&q), black_box(&v), black_box(&a)).unwrap();
            })
        });
        group.bench_function(BenchmarkId::new("forward_dynamics_crba", &name), |b| {
            b.iter(|| {
                forward_dynamics_crba(&model, &mut d, black_box(&q), black_box(&v), black_box(&a))
                    .unwrap();
            })
        });
    }
    // The closed form, two configurations alternating so that every call misses the
    // trigonometric cache (as the stages of an integrator do).
    let mut planar = PlanarDynamics::default();
    let mut ws = DynamicsWorkspace::new(3);
    let qs = [[0.3, -1.2, 0.5], [0.31, -1.19, 0.5]];
    let (v, tau) = ([0.4, -0.9, 0.2], [30.0, -10.0, 5.0]);
    let mut qdd = [0.0; 3];
    let mut k = 0;
    group.bench_function("planar_closed_form_forward_dynamics", |b| {
        b.iter(|| {
            k ^= 1;
            planar
                .forward_dynamics(
                    black_box(&qs[k]),
                    black_box(&v),
                    black_box(&tau),
                    &mut qdd,
                    &mut ws,
                )
                .unwrap();
            black_box(qdd);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
