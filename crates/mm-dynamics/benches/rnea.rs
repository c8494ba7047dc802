//! Criterion bench of `rnea` on the planar tree, UR10, Ridgeback + UR10 and serial chains.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mm_dynamics::{gravity, rnea, DynamicsData};
use std::hint::black_box;

mod common;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("rnea");
    for (name, model) in common::models() {
        let mut d = DynamicsData::new(&model);
        let (q, v, a) = common::state(model.nv());
        group.bench_function(BenchmarkId::new("rnea", &name), |b| {
            b.iter(|| {
                rnea(&model, &mut d, black_box(&q), black_box(&v), black_box(&a)).unwrap();
            })
        });
        group.bench_function(BenchmarkId::new("gravity", &name), |b| {
            b.iter(|| {
                gravity(&model, &mut d, black_box(&q)).unwrap();
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
