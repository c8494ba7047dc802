//! Criterion bench of `rnea_derivatives` and `aba_derivatives` on the planar tree, UR10,
//! Ridgeback + UR10 and serial chains of 6…60 joints.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mm_dynamics::{aba_derivatives, rnea_derivatives, DerivativesData};
use std::hint::black_box;

mod common;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("derivatives");
    for (name, model) in common::models() {
        let mut d = DerivativesData::new(&model);
        let (q, v, a) = common::state(model.nv());
        group.bench_function(BenchmarkId::new("rnea_derivatives", &name), |b| {
            b.iter(|| {
                rnea_derivatives(&model, &mut d, black_box(&q), black_box(&v), black_box(&a))
                    .unwrap();
            })
        });
        group.bench_function(BenchmarkId::new("aba_derivatives", &name), |b| {
            b.iter(|| {
                aba_derivatives(&model, &mut d, black_box(&q), black_box(&v), black_box(&a))
                    .unwrap();
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
