//! The adaptive integral force law (`kind = "adaptive_integral"`, `mm_force::adaptive`) on a
//! soft (300 N/m) and a stiff (30,000 N/m) wall (`scenarios/blocks/adaptive_*_wall.toml`).
//! Laws checked: its stiffness estimate ends within 10 % of the wall's (the law never reads
//! the wall), and the force settles (from first contact until |f − f_d| stays below 2 % of
//! f_d = 10 N) within 1.5× the same time on both walls, without overshoot — where the
//! fixed-gain integral law tuned for the stiff wall settles ≥ 5× slower on the soft one (or
//! not within the run), and tuned for the soft wall overshoots on the stiff one by > 50 %.

use mm_sim::blocks::force_law::ForceLawOf;
use mm_sim::mm_core::na::Vector3;
use mm_sim::mm_core::{ForceLaw, MmError};
use mm_sim::mm_force::AdaptiveIntegral;
use mm_sim::output::Trace;
use mm_sim::run::Simulation;
use mm_sim::scenario::{self, LoadedScenario};
use std::path::Path;
use std::sync::{Arc, Mutex};

const F_D: f64 = 10.0;

fn load(name: &str, edit: &dyn Fn(String) -> String) -> LoadedScenario {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/blocks/{name}.toml"));
    let text = edit(std::fs::read_to_string(&path).unwrap());
    LoadedScenario {
        path: path.clone(),
        scenario: scenario::parse(&path.display().to_string(), &text).unwrap(),
        source: Some(text),
        registry: mm_sim::registry::Registry::builtin(),
    }
}

/// Settling time, s: from the first step in contact until the last step with
/// |f − f_d| ≥ 2 % of f_d (`None`: still outside the band at the end, or never in contact).
fn settling_time(trace: &Trace) -> Option<f64> {
    let (t, f, c) = (
        trace.series("t"),
        trace.series("f_true_x"),
        trace.series("contact"),
    );
    let first = c.iter().position(|x| *x != 0.0)?;
    let last = f
        .iter()
        .rposition(|x| x.is_nan() || (x - F_D).abs() >= 0.02 * F_D)?;
    if last + 1 >= f.len() {
        return None;
    }
    Some(t[last + 1] - t[first])
}

/// The scenario's own law, shared so that its estimate can be read after the run.
struct Shared(Arc<Mutex<AdaptiveIntegral>>);

impl ForceLaw for Shared {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        self.0
            .lock()
            .unwrap()
            .update(dt, f_desired, f_measured, p_f)
    }
    fn reset(&mut self) {
        self.0.lock().unwrap().reset();
    }
}

/// (settling time, final stiffness estimate along x, final force) of the adaptive law.
fn adaptive(name: &str) -> (Option<f64>, f64, f64) {
    let loaded = load(name, &|t| t);
    let params = *loaded
        .scenario
        .controller
        .force_law
        .config::<ForceLawOf<AdaptiveIntegral>>()
        .expect("the scenario names adaptive_integral");
    let law = Arc::new(Mutex::new(AdaptiveIntegral::new(params).unwrap()));
    let mut sim = Simulation::build(&loaded).unwrap();
    sim.controller_mut().force_law = Box::new(Shared(law.clone()));
    let trace = sim.run(&mut |_| {}).unwrap();
    let f = *trace.series("f_true_x").last().unwrap();
    let k = law.lock().unwrap().stiffness_estimate().x;
    (settling_time(&trace), k, f)
}

#[test]
fn adaptive_integral_estimates_the_stiffness_and_settles_alike_on_soft_and_stiff_walls() {
    let (t_soft, k_soft, f_soft) = adaptive("adaptive_soft_wall");
    let (t_stiff, k_stiff, f_stiff) = adaptive("adaptive_stiff_wall");
    assert!((k_soft - 300.0).abs() / 300.0 < 0.1, "soft: k̂ = {k_soft}");
    assert!(
        (k_stiff - 30_000.0).abs() / 30_000.0 < 0.1,
        "stiff: k̂ = {k_stiff}"
    );
    assert!((f_soft - F_D).abs() < 1e-6 * F_D, "{f_soft}");
    assert!((f_stiff - F_D).abs() < 1e-6 * F_D, "{f_stiff}");
    let (a, b) = (
        t_soft.expect("soft settles"),
        t_stiff.expect("stiff settles"),
    );
    eprintln!("settling: soft {a:.2} s, stiff {b:.2} s; k̂: {k_soft:.1}, {k_stiff:.1} N/m");
    assert!(
        a.max(b) / a.min(b) <= 1.5,
        "settling {a} s (soft) vs {b} s (stiff)"
    );
}

/// The same loop with `pi_decay` (K_P = 0) and a fixed K_I: (settling time, peak force).
fn fixed_gain(name: &str, k_i: f64) -> (Option<f64>, f64) {
    let pi = |t: String| {
        let a = t.find("[controller.force_law]").unwrap();
        let b = t.find("[controller.motion]").unwrap();
        format!(
            "{}[controller.force_law]\nkind = \"pi_decay\"\nk_p = 0.0\nk_i = {k_i}\n\n{}",
            &t[..a],
            &t[b..]
        )
    };
    let mut sim = Simulation::build(&load(name, &pi)).unwrap();
    let trace = sim.run(&mut |_| {}).unwrap();
    let peak = trace.series("f_true_x").into_iter().fold(0.0, f64::max);
    (settling_time(&trace), peak)
}

#[test]
fn a_fixed_integral_gain_tuned_for_one_wall_fails_on_the_other() {
    // Tuned for the stiff wall (the adaptive law's rate there, 1/s): on the soft wall the
    // rate is 100× lower, and the force has not settled after the run (t_s ≈ 390 s).
    let (stiff, _) = fixed_gain("adaptive_stiff_wall", 1.0 / 30_000.0);
    let (soft, _) = fixed_gain("adaptive_soft_wall", 1.0 / 30_000.0);
    let stiff = stiff.expect("tuned for the stiff wall, it settles there");
    assert!(
        soft.is_none_or(|soft| soft >= 5.0 * stiff),
        "{soft:?} s vs {stiff} s"
    );
    // Tuned for the soft wall: on the stiff wall the gain is 100× too high and the force
    // overshoots by more than half of f_d, where the adaptive law stays within 2 %.
    let (_, peak_stiff) = fixed_gain("adaptive_stiff_wall", 1.0 / 300.0);
    assert!(peak_stiff > 1.5 * F_D, "peak {peak_stiff} N");
    for name in ["adaptive_soft_wall", "adaptive_stiff_wall"] {
        let trace = Simulation::build(&load(name, &|t| t))
            .unwrap()
            .run(&mut |_| {})
            .unwrap();
        let peak = trace.series("f_true_x").into_iter().fold(0.0, f64::max);
        assert!(peak < 1.02 * F_D, "{name}: adaptive peak {peak} N");
    }
}
