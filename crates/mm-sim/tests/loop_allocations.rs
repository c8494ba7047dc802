//! The closed loop allocates nothing per control step: a run of N and of 4N steps make the
//! same number of heap allocations (all of them at construction, including the trace
//! buffer for every step), for each kind of plant and controller.

use mm_core::testing::count_allocations;
use mm_sim::run::Simulation;
use mm_sim::scenario;

#[global_allocator]
static ALLOC: mm_core::testing::CountingAlloc = mm_core::testing::CountingAlloc;

fn allocations_of_run(name: &str, duration: f64) -> usize {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    let mut loaded = scenario::load(&path).unwrap();
    loaded.scenario.duration = duration;
    let mut sim = Simulation::build(&loaded).unwrap();
    count_allocations(|| sim.run(&mut |_| {}).unwrap())
}

#[test]
fn control_steps_allocate_nothing() {
    // Dynamic plant + inverse dynamics with walls and force control; servo plant + inverse
    // kinematics with the noisy drifting sensor and the robust observer; smooth handover.
    for name in [
        "fig5_12_ellipse_walls",
        "fig5_13_wall_block",
        "e2_robust_observer",
        "e1_smooth",
    ] {
        let short = allocations_of_run(name, 1.0);
        let long = allocations_of_run(name, 4.0);
        assert_eq!(
            short, long,
            "{name}: {short} allocations for 1 s, {long} for 4 s"
        );
    }
}
