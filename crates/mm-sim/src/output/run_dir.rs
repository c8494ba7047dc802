//! [`run_to_dir`]: a run's folder (`trajectory.csv`, `summary.json`, plots, `scenario.toml`,
//! `replay.html`, optionally `recording.rrd`), the outputs fanned out from the loop's
//! [`Recorder`](crate::trace::Recorder) by the [`StreamOutput`] sink.

use super::replay::{self, ReplayMeta, ReplayRecorder};
use super::result_dir::ResultDir;
use super::stream::StreamOutput;
use crate::run::Simulation;
use crate::scenario::{LoadedScenario, ScenarioError};
use crate::trace::Recorder;

/// What a run folder holds besides `trajectory.csv`, `summary.json`, `scenario.toml` and
/// the SVG plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputOptions {
    /// Write `replay.html` ([`crate::output::replay`]; default on).
    pub replay: bool,
    /// Write `recording.rrd`, a Rerun recording of the run (default off; needs the cargo
    /// feature `rerun`: without it [`run_to_dir_with`] fails before running, with
    /// [`RERUN_FEATURE_MISSING`]).
    pub rerun: bool,
}

impl Default for OutputOptions {
    fn default() -> Self {
        Self {
            replay: true,
            rerun: false,
        }
    }
}

/// The message of a `--rerun` / [`OutputOptions::rerun`] request to a build without the
/// cargo feature `rerun`.
pub const RERUN_FEATURE_MISSING: &str = "recording.rrd needs the cargo feature `rerun`, which this mm-sim was built without: rebuild with `cargo build --profile rerun-build -p mm-sim --features rerun` (binary in target/rerun-build; see docs/rerun.md)";

/// [`run_to_dir_with`] with the default [`OutputOptions`] (the replay page included).
///
/// # Errors
/// As [`run_to_dir_with`].
pub fn run_to_dir(
    loaded: &LoadedScenario,
    out: &std::path::Path,
    progress: &mut dyn FnMut(usize),
) -> Result<crate::output::summary::Summary, ScenarioError> {
    run_to_dir_with(loaded, out, &OutputOptions::default(), progress)
}

/// Runs a loaded scenario and writes `OUT/NAME/`: `trajectory.csv`, `summary.json`, the
/// SVG plots, `scenario.toml` (the source the run was built from, when it is known and
/// parses to `loaded.scenario`; with `robot.urdf`, a copy of the URDF, for
/// `model = "urdf"`), with `opts.replay` `replay.html` and with `opts.rerun`
/// `recording.rrd` ([`crate::output::rrd`], feature `rerun`). The trajectory is streamed to
/// disk (constant memory) into a staging folder that is renamed into place when complete
/// ([`crate::output::result_dir`]). A run that fails midway keeps what it simulated: the
/// CSV up to the failure, `summary.json` with `"status": "failed"`, the error and the
/// failure time, and the page (and recording) of the steps simulated.
///
/// # Errors
/// Build or run errors of the scenario (after the partial result is written); output
/// errors as [`ScenarioError::Io`]; `opts.rerun` without the feature `rerun`.
pub fn run_to_dir_with(
    loaded: &LoadedScenario,
    out: &std::path::Path,
    opts: &OutputOptions,
    progress: &mut dyn FnMut(usize),
) -> Result<crate::output::summary::Summary, ScenarioError> {
    run_to_dir_cancellable(loaded, out, opts, None, progress)
}

/// [`run_to_dir_with`] stopped by `cancel` ([`Simulation::set_cancel`]): a cancelled run's
/// folder is written like a failed one's, with `"status": "cancelled"`.
///
/// # Errors
/// As [`run_to_dir_with`]; [`ScenarioError::Cancelled`] once `cancel` is set.
pub fn run_to_dir_cancellable(
    loaded: &LoadedScenario,
    out: &std::path::Path,
    opts: &OutputOptions,
    cancel: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    progress: &mut dyn FnMut(usize),
) -> Result<crate::output::summary::Summary, ScenarioError> {
    let target = loaded.file();
    let io = |message: String| ScenarioError::Io {
        file: target.clone(),
        message,
    };
    if opts.rerun && !cfg!(feature = "rerun") {
        return Err(io(RERUN_FEATURE_MISSING.to_string()));
    }
    let mut sim = Simulation::build(loaded)?;
    if let Some(c) = cancel {
        sim.set_cancel(c);
    }
    let label = sim.command_label();
    let staging = ResultDir::begin(out, &sim.name).map_err(io)?;
    let dir = staging.path().to_path_buf();
    // The source only if it is what runs (not a scenario changed in code after loading).
    let source = loaded.source.as_ref().filter(|text| {
        crate::scenario::parse_with(&loaded.registry, &target, text)
            .is_ok_and(|s| s == loaded.scenario)
    });
    if let Some(text) = source {
        let p = dir.join(replay::SCENARIO_FILE);
        std::fs::write(&p, text).map_err(|e| io(format!("{}: {e}", p.display())))?;
        if let (crate::scenario::ModelName::Urdf, Some(f)) = (
            loaded.scenario.model,
            loaded.scenario.robot.as_ref().and_then(|r| r.file.as_ref()),
        ) {
            let p = dir.join(replay::URDF_FILE);
            std::fs::copy(loaded.dir().join(f), &p)
                .map_err(|e| io(format!("{}: {e}", p.display())))?;
        }
    }
    let layout = sim.layout();
    let mut sink = StreamOutput::create(&dir, &layout, label, &sim.name).map_err(io)?;
    if opts.replay {
        let columns = layout.columns(label);
        sink.replay = Some(
            ReplayRecorder::new(sim.model(), &columns, sim.control_dt(), sim.steps())
                .map_err(io)?,
        );
    }
    #[cfg(feature = "rerun")]
    if opts.rerun {
        let scene = crate::output::rrd::RrdScene::of(loaded, &sim).map_err(io)?;
        let path = dir.join(crate::output::rrd::FILE_NAME);
        sink.rrd = Some(crate::output::rrd::RrdWriter::create(&path, &layout, scene).map_err(io)?);
    }
    let res = {
        let mut rec = Recorder::streaming(&layout, &mut sink);
        sim.run_with(&mut rec, progress)
    };
    sink.finish_csv().map_err(io)?;
    #[cfg(feature = "rerun")]
    if let Some(rrd) = sink.rrd.take() {
        rrd.finish().map_err(io)?;
    }
    let (summary, failure) = match res {
        Ok(stats) => (
            sink.summary.finish(stats.wall_time_s, stats.saturation),
            None,
        ),
        Err(f) => {
            let mut summary = sink
                .summary
                .finish(f.stats.wall_time_s, f.stats.saturation)
                .failed(f.t, &f.error.to_string());
            if matches!(f.error, ScenarioError::Cancelled { .. }) {
                summary.status = "cancelled".into();
            }
            (summary, Some(f.error))
        }
    };
    let summary_json = summary.to_json();
    std::fs::write(dir.join("summary.json"), summary_json.clone() + "\n")
        .map_err(|e| io(e.to_string()))?;
    crate::output::plots::write_plots(&dir, &sim.name, sink.plot.trace(), sim.environment())
        .map_err(io)?;
    if let Some(rec) = sink.replay.as_mut() {
        let meta = ReplayMeta::new(&sim.name, &loaded.scenario, &summary_json).map_err(io)?;
        replay::write_page(&dir, &meta, rec).map_err(io)?;
    }
    staging.commit().map_err(io)?;
    match failure {
        None => Ok(summary),
        Some(e) => Err(e),
    }
}
