//! Closed-loop cost: one simulated second (every control step: reference, sensor, the whole
//! controller, physics, recording) of shipped scenarios. Real-time factor = 1 s / time.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use mm_sim::run::Simulation;
use mm_sim::scenario;

fn one_second(c: &mut Criterion) {
    // The shipped scenarios live at the workspace root.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for name in [
        "fig5_10_dsl_band",
        "fig5_11_ellipse",
        "fig5_12_ellipse_walls",
        "e1_smooth",
        "e2_robust_observer",
    ] {
        let mut loaded = scenario::load(&dir.join(format!("{name}.toml"))).unwrap();
        loaded.scenario.duration = 1.0;
        c.bench_function(&format!("closed_loop_1s/{name}"), |b| {
            b.iter_batched(
                || Simulation::build(&loaded).unwrap(),
                |mut sim| sim.run(&mut |_| {}).unwrap(),
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group!(benches, one_second);
criterion_main!(benches);
