//! A block of the caller's own plugs into a scenario run through
//! `Simulation::controller_mut` (how the Python bindings run force laws and resolvers
//! written in Python): the loop resets it, calls it once per control step with the
//! scenario's period, records what it returns, and stops with its error.

use mm_sim::mm_core::na::Vector3;
use mm_sim::mm_core::{ForceLaw, Measurement, MmError, RedundancyResolver, Reference, Split};
use mm_sim::mm_force::{PiDecay, PiDecayParams};
use mm_sim::run::Simulation;
use mm_sim::scenario::{self, LoadedScenario};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The first 3 s of the Fig. 5.14 scenario (contact with the wall, PI law with decay).
fn fig5_14() -> LoadedScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5_14_kd001.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace("duration = 30.0", "duration = 3.0");
    LoadedScenario {
        path: PathBuf::from("fig5_14_short.toml"),
        scenario: scenario::parse("fig5_14_short.toml", &text).unwrap(),
        source: Some(text),
        registry: mm_sim::registry::Registry::builtin(),
    }
}

/// Calls of a [`Recording`] law: (dt, f_desired, f_measured), and resets.
#[derive(Debug, Default)]
struct Log {
    calls: Vec<(f64, Vector3<f64>, Vector3<f64>)>,
    resets: usize,
}

/// A force law that logs its calls and delegates to `inner`.
struct Recording<F> {
    inner: F,
    log: Arc<Mutex<Log>>,
}

impl<F: ForceLaw> ForceLaw for Recording<F> {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        self.log
            .lock()
            .unwrap()
            .calls
            .push((dt, *f_desired, *f_measured));
        self.inner.update(dt, f_desired, f_measured, p_f)
    }
    fn reset(&mut self) {
        self.log.lock().unwrap().resets += 1;
        self.inner.reset();
    }
}

#[test]
fn a_user_force_law_equal_to_the_configured_one_gives_the_identical_trace() {
    let loaded = fig5_14();
    let reference = Simulation::build(&loaded)
        .unwrap()
        .run(&mut |_| {})
        .unwrap();
    let mut sim = Simulation::build(&loaded).unwrap();
    let log = Arc::new(Mutex::new(Log::default()));
    // The scenario's law: k_p = 0, k_i = 0.01, k_d = 0.01, no limit.
    let law = PiDecay::new(PiDecayParams::uniform(0.0, 0.01, 0.01, f64::INFINITY)).unwrap();
    sim.controller_mut().force_law = Box::new(Recording {
        inner: law,
        log: log.clone(),
    });
    let trace = sim.run(&mut |_| {}).unwrap();
    assert_eq!(trace.len(), reference.len());
    for k in 0..trace.len() {
        assert_eq!(trace.row(k), reference.row(k), "row {k}");
    }
    let log = log.lock().unwrap();
    assert_eq!(
        log.resets, 1,
        "the loop resets the block once before the first step"
    );
    assert_eq!(log.calls.len(), sim.steps(), "one call per control step");
    assert!(log.calls.iter().all(|c| c.0 == sim.control_dt()));
    // The law saw the measured force of each row.
    let fy = trace.series("f_meas_y");
    for (k, c) in log.calls.iter().enumerate() {
        assert_eq!(c.2.y, fy[k], "step {k}");
    }
    assert!(fy.iter().any(|f| *f > 1.0), "the run reaches the wall");
}

/// A law that pushes a constant offset; the trace records it as `p_f`.
struct Constant(Vector3<f64>);

impl ForceLaw for Constant {
    fn update(
        &mut self,
        _dt: f64,
        _f_desired: &Vector3<f64>,
        _f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        *p_f = self.0;
        Ok(())
    }
    fn reset(&mut self) {}
}

#[test]
fn a_user_force_law_changes_the_run_and_its_offset_is_recorded() {
    let loaded = fig5_14();
    let max_force = |law: Box<dyn ForceLaw + Send>| {
        let mut sim = Simulation::build(&loaded).unwrap();
        sim.controller_mut().force_law = law;
        let t = sim.run(&mut |_| {}).unwrap();
        let max = t
            .series("f_true_y")
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        (max, t.series("p_f_y"))
    };
    let (free, _) = max_force(Box::new(mm_sim::mm_core::NoForceControl));
    let (held, p_f) = max_force(Box::new(Constant(Vector3::new(0.0, -0.05, 0.0))));
    assert!(p_f.iter().all(|p| *p == -0.05));
    // The reference goes into the wall (k_s = 1000 N/m); held 5 cm back, the EE presses
    // k_s · 5 cm = 50 N less (quasi-static, up to the tracking error).
    assert!((free - held - 50.0).abs() < 2.5, "{free} vs {held}");
}

/// A law that fails at its `n`-th call.
struct FailsAt(usize);

impl ForceLaw for FailsAt {
    fn update(
        &mut self,
        _dt: f64,
        _f_desired: &Vector3<f64>,
        _f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        if self.0 == 0 {
            return Err(MmError::Unsupported("the user law gave up"));
        }
        self.0 -= 1;
        *p_f = Vector3::zeros();
        Ok(())
    }
    fn reset(&mut self) {}
}

#[test]
fn an_error_of_a_user_block_stops_the_run_at_its_step() {
    let mut sim = Simulation::build(&fig5_14()).unwrap();
    sim.controller_mut().force_law = Box::new(FailsAt(150));
    let err = sim.run(&mut |_| {}).unwrap_err();
    let e = err.to_string();
    assert!(e.contains("run at t = 1.500 s: controller:"), "{e}");
    assert!(e.contains("the user law gave up"), "{e}");
    // A run-time failure has its own error variant: the time, the stage, the block's error.
    match err {
        scenario::ScenarioError::Run {
            t, stage, error, ..
        } => {
            assert!((t - 1.5).abs() < 1e-12);
            assert_eq!(stage, scenario::RunStage::Controller);
            assert_eq!(error, MmError::Unsupported("the user law gave up"));
        }
        other => panic!("{other:?}"),
    }
}

/// A resolver that counts its calls and delegates to the scenario's own.
struct Counting {
    inner: Box<dyn RedundancyResolver + Send>,
    calls: Arc<Mutex<usize>>,
}

impl RedundancyResolver for Counting {
    fn resolve(
        &mut self,
        t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        *self.calls.lock().unwrap() += 1;
        self.inner.resolve(t, dt, reference, measurement, split)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[test]
fn a_user_resolver_replaces_the_configured_one() {
    let loaded = fig5_14();
    let reference = Simulation::build(&loaded)
        .unwrap()
        .run(&mut |_| {})
        .unwrap();
    let mut sim = Simulation::build(&loaded).unwrap();
    let inner = Simulation::build(&loaded)
        .unwrap()
        .into_controller()
        .resolver;
    let calls = Arc::new(Mutex::new(0));
    sim.controller_mut().resolver = Box::new(Counting {
        inner,
        calls: calls.clone(),
    });
    let trace = sim.run(&mut |_| {}).unwrap();
    assert_eq!(*calls.lock().unwrap(), sim.steps());
    for k in 0..trace.len() {
        assert_eq!(trace.row(k), reference.row(k), "row {k}");
    }
}

#[test]
fn the_accessors_describe_the_loop() {
    let sim = Simulation::build(&fig5_14()).unwrap();
    assert_eq!((sim.nq(), sim.nv()), (3, 3));
    assert_eq!(sim.command_kind(), mm_sim::mm_core::CommandKind::Torque);
    let base = sim.base_coordinates();
    assert_eq!((base.x, base.y, base.theta), (Some(2), None, None));
    assert!(!sim.observer_uses_position_error());
}

#[test]
fn a_loop_of_its_own_over_begin_and_step_gives_the_trace_of_run() {
    let loaded = fig5_14();
    let reference = Simulation::build(&loaded)
        .unwrap()
        .run(&mut |_| {})
        .unwrap();
    let mut sim = Simulation::build(&loaded).unwrap();
    let mut rec = mm_sim::output::stream::Recorder::keep_all(mm_sim::output::Trace::new(
        sim.nq(),
        sim.nv(),
        sim.steps(),
    ));
    let mut buffers = sim.begin();
    for k in 0..sim.steps() {
        sim.step(k, &mut buffers, &mut rec).unwrap();
        // The caller sees the step's measurement and output (e.g. to stop early).
        assert!(buffers.measurement().force.iter().all(|f| f.is_finite()));
    }
    let trace = rec.into_trace();
    assert_eq!(trace.len(), reference.len());
    for k in 0..trace.len() {
        assert_eq!(trace.row(k), reference.row(k), "row {k}");
    }
}
