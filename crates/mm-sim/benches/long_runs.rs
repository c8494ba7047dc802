//! Long runs (`cargo bench -p mm-sim --bench long_runs`; not run in CI, only built):
//!
//! 1. 10⁶ steps of the 9-DoF UR10 + Ridgeback rigid-body plant in free motion without
//!    control (zero torque, gravity, RK4 at 2 ms): the relative drift of the total energy
//!    `½ vᵀ M v + U(q)`.
//! 2. 10⁶ closed-loop control steps of each shipped model (planar3, spatial6,
//!    ridgeback_ur10) through `mm-sim`'s streamed output into a temporary folder: no NaN,
//!    and the peak resident memory of the process (`VmHWM`) after each run.
//!
//! Results: `benches/README.md` of this crate.

use mm_core::na::Vector3;
use mm_core::{ActuatorCommand, CommandKind};
use mm_dynamics::{potential_energy, DynamicsData, TreeDynamics};
use mm_kinematics::MobileTree;
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant};
use std::time::Instant;

fn vm_hwm_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|x| x.parse().ok())
        })
        .unwrap_or(0)
}

fn free_motion(steps: usize) {
    let tree = mm_kinematics::robots::ridgeback_ur10();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let kin = MobileTree::ridgeback_ur10().expect("built-in robot");
    let dynamics = TreeDynamics::new(tree.clone(), g).expect("dynamics");
    let q0 = [
        0.0,
        0.0,
        0.0,
        0.0,
        -1.0,
        1.4,
        -1.97,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    let v0 = [0.1, -0.05, 0.2, 0.5, -0.3, 0.4, 0.6, -0.5, 0.8];
    let dt = 0.002;
    let mut plant = DynamicPlant::new(kin, dynamics, Environment::default(), Method::Rk4, dt, &q0)
        .expect("plant");
    plant.set_state(&q0, &v0).expect("state");
    let mut data = DynamicsData::with_gravity(&tree, g).expect("data");
    let mut energy = |p: &mut DynamicPlant<MobileTree, TreeDynamics>| {
        let q = p.state().q.clone();
        p.kinetic_energy().expect("T")
            + potential_energy(&tree, &mut data, q.as_slice()).expect("U")
    };
    let e0 = energy(&mut plant);
    let zero = ActuatorCommand::zeros(CommandKind::Torque, 9, 9);
    let started = Instant::now();
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        plant.step(k as f64 * dt, dt, &zero).expect("step");
        if k % 1000 == 999 {
            worst = worst.max(((energy(&mut plant) - e0) / e0.abs()).abs());
        }
    }
    let e1 = energy(&mut plant);
    println!(
        "free motion, 9-DoF, {steps} RK4 steps of {dt} s ({:.0} s simulated, {:.1} s wall): \
         energy {e0:.6} J -> {e1:.6} J, relative drift {:.2e} (worst {:.2e}), VmHWM {} kB",
        steps as f64 * dt,
        started.elapsed().as_secs_f64(),
        ((e1 - e0) / e0.abs()).abs(),
        worst,
        vm_hwm_kb()
    );
}

fn closed_loop(file: &str, steps: usize) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let mut loaded = mm_sim::scenario::load(&path).expect("scenario");
    loaded.scenario.duration = steps as f64 * loaded.scenario.control_dt;
    loaded.scenario.name = Some(format!("long_{}", file.trim_end_matches(".toml")));
    let out = std::env::temp_dir().join(format!("mm_long_runs_{}", std::process::id()));
    let started = Instant::now();
    let s = mm_sim::output::run_to_dir(&loaded, &out, &mut |_| {}).expect("run");
    println!(
        "{file}: {} steps, status {}, nan_steps {}, EE error RMS {:.3e} m, {:.1} s wall, VmHWM {} kB",
        s.steps,
        s.status,
        s.nan_steps,
        s.ee_rms_error_free_m,
        started.elapsed().as_secs_f64(),
        vm_hwm_kb()
    );
    let _ = std::fs::remove_dir_all(&out);
}

fn main() {
    // `cargo bench` passes `--bench`; a number argument sets the step count.
    let steps = std::env::args()
        .filter_map(|a| a.parse::<usize>().ok())
        .next()
        .unwrap_or(1_000_000);
    free_motion(steps);
    for f in [
        "fig5_11_ellipse.toml",
        "e1_smooth.toml",
        "e1_ridgeback_ur10.toml",
    ] {
        closed_loop(f, steps);
    }
}
