//! The cancel path of the run loop: a set flag stops a run within
//! `CANCEL_CHECK_STEPS` control steps, keeps the steps run, and says so in its error and
//! summary; a cancelled sweep runs no further variant.

use mm_sim::registry::Registry;
use mm_sim::run::{Simulation, CANCEL_CHECK_STEPS};
use mm_sim::scenario::{self, ScenarioError};
use mm_sim::sweep::{self, Axis, Sweep};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

fn fig5_14() -> (std::path::PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5_14_kd001.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    (path, text)
}

#[test]
fn a_set_flag_stops_the_run_at_its_next_check_and_keeps_the_steps_run() {
    let loaded = scenario::load(&fig5_14().0).unwrap();
    let mut sim = Simulation::build(&loaded).unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    sim.set_cancel(flag.clone());
    // Set the flag from the progress hook after 2000 steps.
    let setter = flag.clone();
    let run = {
        let mut progress = |k: usize| {
            if k == 2000 {
                setter.store(true, Ordering::Relaxed);
            }
        };
        let mut rec = mm_sim::trace::Recorder::keep_all(sim.layout().with_layout(sim.steps()));
        let res = sim.run_with(&mut rec, &mut progress);
        (res, rec.into_trace())
    };
    let (res, trace) = run;
    let failure = res.unwrap_err();
    let stop = 2000_usize.div_ceil(CANCEL_CHECK_STEPS) * CANCEL_CHECK_STEPS;
    assert_eq!(trace.len(), stop, "stops at the first check after the flag");
    match failure.error {
        ScenarioError::Cancelled { t, .. } => {
            assert!(
                (t - stop as f64 * sim.control_dt()).abs() < 1e-12,
                "t = {t}"
            );
        }
        e => panic!("expected Cancelled, got {e}"),
    }
    assert!(failure.error.to_string().contains("run cancelled at t = "));
}

#[test]
fn a_partial_run_has_the_cancelled_status_and_an_unset_flag_changes_nothing() {
    let loaded = scenario::load(&fig5_14().0).unwrap();
    let flag = Arc::new(AtomicBool::new(true));
    let run = sweep::run_trace_partial(&loaded, Some(flag), &mut |_| {}).unwrap();
    assert_eq!(run.trace.len(), 0);
    assert_eq!(run.summary.status, "cancelled");
    assert!(matches!(run.error, Some(ScenarioError::Cancelled { .. })));
    // With a flag never set: the same trace as a run without one.
    let free =
        sweep::run_trace_partial(&loaded, Some(Arc::new(AtomicBool::new(false))), &mut |_| {})
            .unwrap();
    let (summary, trace) = sweep::run_trace(&loaded, &mut |_| {}).unwrap();
    assert!(free.error.is_none());
    assert_eq!(free.trace.len(), trace.len());
    for k in (0..trace.len()).step_by(97) {
        assert_eq!(free.trace.row(k), trace.row(k));
    }
    assert_eq!(free.summary.force_final_n, summary.force_final_n);
    assert_eq!(
        free.summary.ee_rms_error_free_m,
        summary.ee_rms_error_free_m
    );
}

#[test]
fn a_cancelled_sweep_runs_no_variant() {
    let (path, text) = fig5_14();
    let axes = [Axis {
        key: "controller.force_law.k_i".into(),
        values: vec![toml::Value::Float(0.01), toml::Value::Float(0.02)],
    }];
    let plan = sweep::grid(&axes, None).unwrap();
    let registry = Registry::builtin();
    let flag = Arc::new(AtomicBool::new(true));
    let job = Sweep {
        cancel: Some(&flag),
        ..Sweep::new(&path, &text, &axes, &registry)
    };
    let records = job.run_finished(&plan, &|| {});
    assert_eq!(records, vec![None, None]);
    // Unset, the same sweep gives every record, as run_all does.
    flag.store(false, Ordering::Relaxed);
    let records: Vec<Vec<String>> = job
        .run_finished(&plan, &|| {})
        .into_iter()
        .flatten()
        .collect();
    assert_eq!(records, job.run_all(&plan, &|| {}));
}
