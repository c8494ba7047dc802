//! A sweep variant keeps only its summary: the rows stream through the summary accumulator
//! in fixed blocks, so its memory does not grow with the duration (16 variants × 5e6 steps
//! on 2 workers: measured in `crates/mm-sim/benches/README.md`). Laws checked: the
//! summary-only run's summary equals the summary of the whole trace in every field but the
//! wall time; its heap allocations are the same for a run 4× as long.

use mm_core::testing::{count_allocations, CountingAlloc};
use mm_sim::output::summary::Summary;
use mm_sim::scenario::{self, LoadedScenario};
use mm_sim::sweep::run_summary;
use std::path::Path;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn scenario(name: &str, duration: f64) -> LoadedScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"));
    let mut l = scenario::load(&path).unwrap();
    l.scenario.duration = duration;
    l
}

fn without_wall_time(mut s: Summary) -> Summary {
    s.wall_time_s = 0.0;
    s.realtime_factor = 0.0;
    s
}

#[test]
fn the_summary_only_run_equals_the_summary_of_the_whole_trace() {
    for (name, d) in [
        ("fig5_14_kd01", 12.0),
        ("fig5_12_ellipse_walls", 20.0),
        ("e1_ridgeback_ur10", 2.0),
    ] {
        let l = scenario(name, d);
        let streamed = run_summary(&l, &mut |_| {}).unwrap();
        let (whole, trace) = mm_sim::sweep::run_trace(&l, &mut |_| {}).unwrap();
        assert_eq!(trace.len(), streamed.steps, "{name}");
        assert_eq!(
            without_wall_time(streamed),
            without_wall_time(whole),
            "{name}"
        );
    }
}

#[test]
fn a_summary_only_run_allocates_the_same_for_a_run_four_times_as_long() {
    let short = scenario("fig5_14_kd01", 30.0);
    let long = scenario("fig5_14_kd01", 120.0);
    // Warm up once-per-process allocations (lazy statics).
    run_summary(&short, &mut |_| {}).unwrap();
    let n_short = count_allocations(|| run_summary(&short, &mut |_| {}).unwrap());
    let n_long = count_allocations(|| run_summary(&long, &mut |_| {}).unwrap());
    assert_eq!(n_short, n_long, "allocations grow with the duration");
}
