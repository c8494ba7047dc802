//! Criterion bench of `aba` on the planar tree, UR10, Ridgeback + UR10 and serial chains.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mm_dynamics::{aba, forward_dynamics_crba, DynamicsData};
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
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
