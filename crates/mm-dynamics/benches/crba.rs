//! Criterion bench of `crba` on the planar tree, UR10, Ridgeback + UR10 and serial chains.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mm_dynamics::{coriolis_matrix, crba, DynamicsData};
use std::hint::black_box;

mod common;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("crba");
    for (name, model) in common::models() {
        let mut d = DynamicsData::new(&model);
        let (q, v, _) = common::state(model.nv());
        group.bench_function(BenchmarkId::new("crba", &name), |b| {
            b.iter(|| {
                crba(&model, &mut d, black_box(&q)).unwrap();
            })
        });
        group.bench_function(BenchmarkId::new("coriolis_matrix", &name), |b| {
            b.iter(|| {
                coriolis_matrix(&model, &mut d, black_box(&q), black_box(&v)).unwrap();
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
