//! Parameter studies on one scenario: dotted-key overrides of the scenario text, the
//! cartesian grid of varied values and seeds, one run per variant, and the `sweep.csv`
//! table (the engine of `mm-sim sweep` and of the Python `mm.sweep`).
//!
//! An override sets one key of the scenario's TOML value by its dotted path
//! (`controller.force_law.k_i`, `walls.0.stiffness` for the first `[[walls]]` table); the
//! result is parsed and validated by [`scenario::parse`] exactly like a file, so an override
//! is checked by the same schema and ranges and fails with the same kind of message.
//! Missing tables on the path are created (a default that the file leaves out can be
//! varied); a key the schema does not know is rejected by the parser.
//!
//! Each run is a pure function of the scenario file, its overrides and its seed: the same
//! variant gives the same [`Summary`], bit for bit, in whatever thread, process or machine it
//! runs. The `sweep.csv` table leaves out the two wall-clock fields of the summary
//! (`wall_time_s`, `realtime_factor`), which are measurements of the machine, so that the
//! table is a pure function of its inputs too.

use crate::output::summary::Summary;
use crate::output::OutputOptions;
use crate::registry::Registry;
use crate::scenario::{self, error::from_toml, LoadedScenario, ScenarioError};
use crate::trace::Trace;
use mm_core::CommandKind;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use toml::{Table, Value};

/// One override: the value `value` at the dotted key `key` of the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted key, e.g. `controller.force_law.k_i`; a numeric segment indexes an array
    /// (`walls.0.stiffness`).
    pub key: String,
    /// The new value (any TOML value: number, string, boolean, array, table).
    pub value: Value,
}

impl Override {
    /// The override `key = value`.
    pub fn new(key: impl Into<String>, value: Value) -> Self {
        Self {
            key: key.into(),
            value,
        }
    }
}

/// Parses a value given on the command line: a TOML literal (`0.02`, `3`, `true`,
/// `"pi_decay"`, `[1.0, 2.0]`), else the text itself as a string (`pi_decay`).
pub fn parse_value(text: &str) -> Value {
    let text = text.trim();
    let doc = format!("v = {text}");
    match doc.parse::<Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// A value as one cell of `sweep.csv`: strings as they are, floats in the shortest form
/// that reads back to the same double (`0.02`, `1e-7`, `inf`, `NaN`), other values as
/// TOML.
pub fn cell(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        Value::Float(x) => format!("{x:?}"),
        Value::Integer(i) => i.to_string(),
        Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// `file`'s scenario `text` with `overrides` applied, as TOML text (keys in their original
/// order).
///
/// # Errors
/// [`ScenarioError::Parse`] if `text` is no TOML; [`ScenarioError::Invalid`] naming the
/// override's key if a segment of its path is not a table or an array, an array index is
/// out of range, or the key is empty.
pub fn apply_overrides(
    file: &str,
    text: &str,
    overrides: &[Override],
) -> Result<String, ScenarioError> {
    let mut root: Table = text.parse().map_err(|e| from_toml(file, text, &e))?;
    for o in overrides {
        set(&mut root, &o.key, o.value.clone()).map_err(|message| ScenarioError::Invalid {
            file: file.to_string(),
            key: o.key.clone(),
            message,
        })?;
    }
    toml::to_string(&root).map_err(|e| ScenarioError::Invalid {
        file: file.to_string(),
        key: "overrides".to_string(),
        message: format!("cannot write the overridden scenario: {e}"),
    })
}

/// Sets `value` at the dotted `key` of `root`.
fn set(root: &mut Table, key: &str, value: Value) -> Result<(), String> {
    let segments: Vec<&str> = key.split('.').collect();
    if segments.iter().any(|s| s.trim().is_empty()) {
        return Err("an override key needs non-empty dotted segments".to_string());
    }
    let (last, path) = segments.split_last().ok_or("empty override key")?;
    let mut here = Slot::Table(root);
    for (depth, seg) in path.iter().enumerate() {
        let at = segments[..=depth].join(".");
        here = match here {
            Slot::Table(t) => {
                let entry = t
                    .entry(seg.to_string())
                    .or_insert_with(|| Value::Table(Table::new()));
                Slot::of(entry, &at)?
            }
            Slot::Array(a) => {
                let i = index(seg, a.len(), &at)?;
                Slot::of(&mut a[i], &at)?
            }
        };
    }
    match here {
        Slot::Table(t) => {
            t.insert(last.to_string(), value);
        }
        Slot::Array(a) => {
            let i = index(last, a.len(), key)?;
            a[i] = value;
        }
    }
    Ok(())
}

/// A container on an override's path.
enum Slot<'a> {
    Table(&'a mut Table),
    Array(&'a mut Vec<Value>),
}

impl<'a> Slot<'a> {
    fn of(v: &'a mut Value, at: &str) -> Result<Self, String> {
        match v {
            Value::Table(t) => Ok(Slot::Table(t)),
            Value::Array(a) => Ok(Slot::Array(a)),
            other => Err(format!(
                "`{at}` is a {}, not a table or an array",
                other.type_str()
            )),
        }
    }
}

fn index(seg: &str, len: usize, at: &str) -> Result<usize, String> {
    let i: usize = seg
        .parse()
        .map_err(|_| format!("`{at}` is an array: `{seg}` is no index"))?;
    if i < len {
        Ok(i)
    } else {
        Err(format!("`{at}`: index {i} out of range (length {len})"))
    }
}

/// The scenario of `path` (whose text is `text`) with `overrides` applied, parsed and
/// validated as [`scenario::load`] does. Relative paths inside the scenario are resolved
/// from `path`'s folder. Without overrides the text is parsed as it is (errors with the
/// file's own line numbers); with overrides a schema error names the key it is at.
///
/// # Errors
/// As [`apply_overrides`] and [`scenario::parse_with`] (the block kinds of `registry`).
pub fn load_with_overrides(
    registry: &Registry,
    path: &Path,
    text: &str,
    overrides: &[Override],
) -> Result<LoadedScenario, ScenarioError> {
    let file = path.display().to_string();
    let (scenario, source) = if overrides.is_empty() {
        (
            scenario::parse_with(registry, &file, text)?,
            text.to_string(),
        )
    } else {
        // Errors of the file itself keep the file's line numbers.
        text.parse::<Table>()
            .map_err(|e| from_toml(&file, text, &e))?;
        let edited = apply_overrides(&file, text, overrides)?;
        let s = scenario::parse_with(registry, &file, &edited).map_err(|e| match e {
            ScenarioError::Parse { line, message, .. } => ScenarioError::Invalid {
                file: file.clone(),
                key: key_at_line(&edited, line),
                message,
            },
            e => e,
        })?;
        (s, edited)
    };
    if scenario.name.is_none() {
        let stem = path
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        scenario::limits::check_name(&stem).map_err(|m| ScenarioError::Invalid {
            file: file.clone(),
            key: "name".to_string(),
            message: format!("the file stem `{stem}` is no valid name ({m}): set `name`"),
        })?;
    }
    Ok(LoadedScenario {
        path: path.to_path_buf(),
        scenario,
        source: Some(source),
        registry: registry.clone(),
    })
}

/// The dotted key defined on 1-based `line` of TOML text written by [`apply_overrides`]
/// (header `[a.b]` / `[[a]]` above it, then the key before `=`); the header itself if the
/// line is one.
fn key_at_line(text: &str, line: usize) -> String {
    let mut header = String::new();
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if let Some(h) = l.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
            let n = counts.entry(h.to_string()).or_insert(0);
            header = format!("{h}.{n}");
            *n += 1;
        } else if let Some(h) = l.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            header = h.to_string();
        } else if i + 1 == line {
            let key = l.split('=').next().unwrap_or("").trim();
            return if header.is_empty() {
                key.to_string()
            } else {
                format!("{header}.{key}")
            };
        }
        if i + 1 == line {
            return header;
        }
    }
    header
}

/// The label of the command columns of a trace (`tau0..` for torque, `v_cmd0..` for
/// velocity commands), as in `trajectory.csv`.
pub fn command_label(loaded: &LoadedScenario) -> &'static str {
    match loaded.scenario.plant.declared().command {
        CommandKind::Torque => "tau",
        CommandKind::Position => "v_cmd",
        _ => "u",
    }
}

/// Builds and runs `loaded` keeping only its summary (`progress(k)` every 1000 control
/// steps): the rows stream through a [`crate::output::summary::SummaryAccumulator`] in
/// blocks, so memory is constant whatever the duration — what a sweep variant runs.
/// Bit-identical to [`Summary::of`] of the whole trace but for the wall time.
///
/// # Errors
/// Build or run errors of the scenario.
pub fn run_summary(
    loaded: &LoadedScenario,
    progress: &mut dyn FnMut(usize),
) -> Result<Summary, ScenarioError> {
    run_summary_cancellable(loaded, None, progress)
}

/// [`run_summary`] stopped by `cancel` ([`crate::run::Simulation::set_cancel`]).
///
/// # Errors
/// As [`run_summary`]; [`ScenarioError::Cancelled`] once `cancel` is set.
pub fn run_summary_cancellable(
    loaded: &LoadedScenario,
    cancel: Option<Arc<AtomicBool>>,
    progress: &mut dyn FnMut(usize),
) -> Result<Summary, ScenarioError> {
    let mut sim = crate::run::Simulation::build(loaded)?;
    if let Some(c) = cancel {
        sim.set_cancel(c);
    }
    let layout = sim.layout();
    let mut acc = crate::output::summary::SummaryAccumulator::new(&sim.name, &layout, layout.dt);
    let stats = {
        let mut rec = crate::trace::Recorder::streaming(&layout, &mut acc);
        sim.run_with(&mut rec, progress).map_err(|f| f.error)?
    };
    Ok(acc.finish(stats.wall_time_s, stats.saturation))
}

/// Runs a loaded scenario keeping every step in memory (for callers that want the trace;
/// a sweep variant needs only [`run_summary`]).
///
/// # Errors
/// As [`crate::run::Simulation::build`] and [`crate::run::Simulation::run`].
pub fn run_trace(
    loaded: &LoadedScenario,
    progress: &mut dyn FnMut(usize),
) -> Result<(Summary, Trace), ScenarioError> {
    let mut sim = crate::run::Simulation::build(loaded)?;
    let trace = sim.run(progress)?;
    Ok((Summary::of(&sim.name, &trace), trace))
}

/// A run kept in memory that may have stopped early ([`run_trace_partial`]).
#[derive(Debug, Clone)]
pub struct PartialRun {
    /// The summary of the steps run (`status` `"failed"` or `"cancelled"` with the error
    /// and its time when the run stopped early).
    pub summary: Summary,
    /// Every step run.
    pub trace: Trace,
    /// Why the run stopped early (`None`: it finished).
    pub error: Option<ScenarioError>,
}

/// Runs a loaded scenario keeping every step in memory, stopped by `cancel`
/// ([`crate::run::Simulation::set_cancel`]): a run that fails or is cancelled returns the
/// steps it ran.
///
/// # Errors
/// Only build errors ([`crate::run::Simulation::build`]); run-time errors are the result's
/// `error`.
pub fn run_trace_partial(
    loaded: &LoadedScenario,
    cancel: Option<Arc<AtomicBool>>,
    progress: &mut dyn FnMut(usize),
) -> Result<PartialRun, ScenarioError> {
    let mut sim = crate::run::Simulation::build(loaded)?;
    if let Some(c) = cancel {
        sim.set_cancel(c);
    }
    let mut trace = Trace::new(sim.nq(), sim.nv(), sim.steps());
    trace.dt = sim.control_dt();
    let mut rec = crate::trace::Recorder::keep_all(trace);
    let res = sim.run_with(&mut rec, progress);
    let mut trace = rec.into_trace();
    let (stats, error) = match res {
        Ok(stats) => (stats, None),
        Err(f) => (f.stats, Some((f.t, f.error))),
    };
    trace.wall_time_s = stats.wall_time_s;
    trace.saturation = stats.saturation;
    let mut summary = Summary::of(&sim.name, &trace);
    if let Some((t, e)) = &error {
        summary = summary.failed(*t, &e.to_string());
        if matches!(e, ScenarioError::Cancelled { .. }) {
            summary.status = "cancelled".into();
        }
    }
    Ok(PartialRun {
        summary,
        trace,
        error: error.map(|(_, e)| e),
    })
}

/// One axis of a sweep: a dotted key and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted key.
    pub key: String,
    /// Values, in sweep order.
    pub values: Vec<Value>,
}

/// Parses `KEY=V1,V2,...` (each value as [`parse_value`]; commas inside `[...]`, `{...}`
/// or quotes do not split).
///
/// # Errors
/// A message if `=` is missing, the key is empty or no value is given.
pub fn parse_axis(arg: &str) -> Result<Axis, String> {
    let (key, values) = arg
        .split_once('=')
        .ok_or_else(|| format!("--vary {arg:?}: expected KEY=V1,V2,..."))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(format!("--vary {arg:?}: empty key"));
    }
    let mut out = Vec::new();
    let (mut depth, mut quote, mut start) = (0i32, None::<char>, 0usize);
    for (i, c) in values.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(&values[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&values[start..]);
    if out.iter().any(|v| v.trim().is_empty()) {
        return Err(format!("--vary {key}: an empty value in {values:?}"));
    }
    Ok(Axis {
        key: key.to_string(),
        values: out.into_iter().map(parse_value).collect(),
    })
}

/// Parses `--seeds`: `A..B` (A to B−1), `A..=B` (A to B) or `S1,S2,...`.
///
/// # Errors
/// A message for a non-integer or an empty range.
pub fn parse_seeds(arg: &str) -> Result<Vec<u64>, String> {
    let num = |s: &str| {
        s.trim()
            .parse::<u64>()
            .map_err(|_| format!("--seeds: {s:?} is not a non-negative integer"))
    };
    let seeds: Vec<u64> = if let Some((a, b)) = arg.split_once("..=") {
        (num(a)?..=num(b)?).collect()
    } else if let Some((a, b)) = arg.split_once("..") {
        (num(a)?..num(b)?).collect()
    } else {
        arg.split(',').map(num).collect::<Result<_, _>>()?
    };
    if seeds.is_empty() {
        return Err(format!("--seeds {arg}: no seed"));
    }
    Ok(seeds)
}

/// One run of a sweep: the value of every axis (in axis order) and the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// Row number in `sweep.csv`, from 0.
    pub index: usize,
    /// `values[i]` for `axes[i]`.
    pub values: Vec<Value>,
    /// The seed override (`None`: the scenario's own `seed`).
    pub seed: Option<u64>,
}

impl Variant {
    /// The overrides of this variant (`seed` last).
    pub fn overrides(&self, axes: &[Axis]) -> Vec<Override> {
        let mut o: Vec<Override> = axes
            .iter()
            .zip(&self.values)
            .map(|(a, v)| Override::new(a.key.clone(), v.clone()))
            .collect();
        if let Some(s) = self.seed {
            o.push(Override::new("seed", Value::Integer(s as i64)));
        }
        o
    }
}

/// Largest number of runs of one sweep.
pub const MAX_VARIANTS: usize = 1_000_000;

/// The cartesian product of the axes and the seeds, the first axis varying slowest and
/// the seed fastest.
///
/// # Errors
/// A message if an axis has no value, a key is varied twice (or `seed` is varied and
/// seeds are given), a seed does not fit an `i64`, or the product has more than
/// [`MAX_VARIANTS`] runs.
pub fn grid(axes: &[Axis], seeds: Option<&[u64]>) -> Result<Vec<Variant>, String> {
    if let Some(a) = axes.iter().find(|a| a.values.is_empty()) {
        return Err(format!("--vary {}: no value", a.key));
    }
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.key == a.key) {
            return Err(format!("--vary {}: the key is varied twice", a.key));
        }
        if a.key == "seed" && seeds.is_some() {
            return Err("--vary seed and --seeds: give the seeds once".to_string());
        }
    }
    if let Some(s) = seeds.into_iter().flatten().find(|s| **s > i64::MAX as u64) {
        return Err(format!("--seeds: {s} is larger than {}", i64::MAX));
    }
    let seed_list: Vec<Option<u64>> = match seeds {
        Some(s) if !s.is_empty() => s.iter().copied().map(Some).collect(),
        _ => vec![None],
    };
    let total = axes
        .iter()
        .try_fold(seed_list.len(), |n, a| n.checked_mul(a.values.len()))
        .filter(|n| *n <= MAX_VARIANTS)
        .ok_or_else(|| format!("the sweep has more than {MAX_VARIANTS} runs"))?;
    Ok((0..total)
        .map(|index| {
            let mut rest = index / seed_list.len();
            let seed = seed_list[index % seed_list.len()];
            let mut values = vec![Value::Boolean(false); axes.len()];
            for (i, a) in axes.iter().enumerate().rev() {
                values[i] = a.values[rest % a.values.len()].clone();
                rest /= a.values.len();
            }
            Variant {
                index,
                values,
                seed,
            }
        })
        .collect())
}

/// Summary fields that `sweep.csv` leaves out (wall-clock measurements, not results).
pub const TIMING_FIELDS: [&str; 2] = ["wall_time_s", "realtime_factor"];

/// The result columns of `sweep.csv`: every [`Summary`] field but [`TIMING_FIELDS`], in
/// the summary's order.
pub fn summary_columns() -> Vec<String> {
    let empty = Summary::of("", &Trace::new(0, 0, 0));
    summary_cells(&empty).into_iter().map(|(k, _)| k).collect()
}

/// `(field, cell)` of every [`Summary`] field but [`TIMING_FIELDS`].
fn summary_cells(s: &Summary) -> Vec<(String, String)> {
    match Table::try_from(s) {
        Ok(t) => t
            .into_iter()
            .filter(|(k, _)| !TIMING_FIELDS.contains(&k.as_str()))
            .map(|(k, v)| (k, cell(&v)))
            .collect(),
        Err(_) => Vec::new(),
    }
}

/// The header of `sweep.csv`: `index`, the axes' keys, `seed`, `error`, then
/// [`summary_columns`].
pub fn csv_header(keys: &[String]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(keys.iter().cloned());
    h.push("seed".to_string());
    h.push("error".to_string());
    h.extend(summary_columns());
    h
}

/// One sweep: the scenario file `path` (text `text`), the varied `axes`, the block kinds
/// (`registry`), and where the runs go.
#[derive(Debug, Clone, Copy)]
pub struct Sweep<'a> {
    /// The scenario file (relative paths inside it are resolved from its folder).
    pub path: &'a Path,
    /// Its text.
    pub text: &'a str,
    /// The varied keys.
    pub axes: &'a [Axis],
    /// The block kinds the scenario and its variants may name.
    pub registry: &'a Registry,
    /// With `Some(dir)`, each run's own folder is written to `dir/runs/INDEX/NAME/` as
    /// `mm-sim run` writes it.
    pub keep: Option<&'a Path>,
    /// What a kept run folder holds (default: the replay page, no recording).
    pub opts: OutputOptions,
    /// Stops the sweep when set: a variant not started is not run, a running one stops
    /// within [`crate::run::CANCEL_CHECK_STEPS`] control steps (default: none).
    pub cancel: Option<&'a Arc<AtomicBool>>,
}

impl<'a> Sweep<'a> {
    /// A sweep of `path` (text `text`) over `axes` with the kinds of `registry`, keeping no
    /// run folder.
    pub fn new(path: &'a Path, text: &'a str, axes: &'a [Axis], registry: &'a Registry) -> Self {
        Self {
            path,
            text,
            axes,
            registry,
            keep: None,
            opts: OutputOptions::default(),
            cancel: None,
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }

    /// The seed and summary of one variant's run.
    fn outcome(&self, variant: &Variant) -> Result<(u64, Summary), ScenarioError> {
        let overrides = variant.overrides(self.axes);
        let l = load_with_overrides(self.registry, self.path, self.text, &overrides)?;
        if self.cancelled() {
            return Err(ScenarioError::Cancelled {
                file: l.file(),
                t: 0.0,
            });
        }
        let seed = l.scenario.seed;
        let cancel = self.cancel.cloned();
        let summary = match self.keep {
            Some(dir) => {
                let out = dir.join("runs").join(format!("{:04}", variant.index));
                crate::output::run_to_dir_cancellable(&l, &out, &self.opts, cancel, &mut |_| {})?
            }
            None => run_summary_cancellable(&l, cancel, &mut |_| {})?,
        };
        Ok((seed, summary))
    }

    /// Runs one variant and returns its `sweep.csv` record (see [`csv_header`]): the varied
    /// values, the seed used, an empty error and the summary; or, if the variant fails, the
    /// error message (one line, as `mm-sim run` prints it) and empty summary cells.
    pub fn record(&self, variant: &Variant) -> Vec<String> {
        self.record_of(variant, self.outcome(variant))
    }

    fn record_of(
        &self,
        variant: &Variant,
        outcome: Result<(u64, Summary), ScenarioError>,
    ) -> Vec<String> {
        let mut rec = vec![variant.index.to_string()];
        rec.extend(variant.values.iter().map(cell));
        let ncols = summary_columns().len();
        match outcome {
            Ok((seed, summary)) => {
                rec.push(seed.to_string());
                rec.push(String::new());
                rec.extend(summary_cells(&summary).into_iter().map(|(_, c)| c));
            }
            Err(e) => {
                rec.push(variant.seed.map_or_else(String::new, |s| s.to_string()));
                rec.push(e.to_string().replace('\n', " "));
                rec.extend(std::iter::repeat_n(String::new(), ncols));
            }
        }
        rec
    }

    /// Runs every variant in parallel (rayon: one run per core) and returns the records in
    /// variant order; `done()` is called after each run.
    pub fn run_all(&self, variants: &[Variant], done: &(dyn Fn() + Sync)) -> Vec<Vec<String>> {
        variants
            .par_iter()
            .map(|v| {
                let r = self.record(v);
                done();
                r
            })
            .collect()
    }

    /// As [`Sweep::run_all`], for a sweep that may be cancelled: `None` for each variant
    /// that [`Sweep::cancel`] stopped or kept from starting.
    pub fn run_finished(
        &self,
        variants: &[Variant],
        done: &(dyn Fn() + Sync),
    ) -> Vec<Option<Vec<String>>> {
        variants
            .par_iter()
            .map(|v| {
                let outcome = self.outcome(v);
                if matches!(outcome, Err(ScenarioError::Cancelled { .. })) {
                    return None;
                }
                let r = self.record_of(v, outcome);
                done();
                Some(r)
            })
            .collect()
    }
}

/// `sweep.csv` as text: `header`, then the records (RFC 4180 quoting where needed).
///
/// # Errors
/// A message if the CSV writer fails.
pub fn csv_text(header: &[String], records: &[Vec<String>]) -> Result<String, String> {
    let mut w = csv::WriterBuilder::new()
        .flexible(false)
        .from_writer(Vec::new());
    w.write_record(header).map_err(|e| e.to_string())?;
    for r in records {
        w.write_record(r).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// The scenario file `path` read as text (size-limited as [`scenario::load`] reads it).
///
/// # Errors
/// [`ScenarioError::Io`] if unreadable.
pub fn read_scenario(path: &Path) -> Result<String, ScenarioError> {
    scenario::limits::read_text(path, scenario::limits::MAX_SCENARIO_BYTES).map_err(|message| {
        ScenarioError::Io {
            file: path.display().to_string(),
            message,
        }
    })
}

/// Where the records of a sweep go: `out/sweep.csv`.
pub fn csv_path(out: &Path) -> PathBuf {
    out.join("sweep.csv")
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
name = "t"
duration = 1.0

[controller.force_law]
kind = "pi_decay"
k_i = 0.01

[[walls]]
stiffness = 100.0

[[walls]]
stiffness = 200.0
"#;

    fn get<'a>(t: &'a Table, key: &str) -> &'a Value {
        let mut v: &Value = &t[key.split('.').next().unwrap()];
        for seg in key.split('.').skip(1) {
            v = match v {
                Value::Table(t) => &t[seg],
                Value::Array(a) => &a[seg.parse::<usize>().unwrap()],
                _ => panic!("{key}"),
            };
        }
        v
    }

    #[test]
    fn override_replaces_nested_key_array_entry_and_creates_missing_tables() {
        let o = [
            Override::new("controller.force_law.k_i", Value::Float(0.02)),
            Override::new("walls.1.stiffness", Value::Float(5e3)),
            Override::new("sensor.noise_std", Value::Float(0.1)),
        ];
        let t: Table = apply_overrides("f", TEXT, &o).unwrap().parse().unwrap();
        assert_eq!(get(&t, "controller.force_law.k_i"), &Value::Float(0.02));
        assert_eq!(
            get(&t, "controller.force_law.kind"),
            &Value::String("pi_decay".into())
        );
        assert_eq!(get(&t, "walls.0.stiffness"), &Value::Float(100.0));
        assert_eq!(get(&t, "walls.1.stiffness"), &Value::Float(5e3));
        assert_eq!(get(&t, "sensor.noise_std"), &Value::Float(0.1));
        assert_eq!(get(&t, "duration"), &Value::Float(1.0));
    }

    #[test]
    fn override_through_a_scalar_or_past_an_array_end_names_the_key() {
        let e = apply_overrides("f", TEXT, &[Override::new("duration.x", Value::Float(1.0))])
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "f: duration.x: `duration` is a float, not a table or an array"
        );
        let e = apply_overrides("f", TEXT, &[Override::new("walls.2.stiffness", 1.into())])
            .unwrap_err();
        assert!(
            e.to_string().contains("index 2 out of range (length 2)"),
            "{e}"
        );
        let e = apply_overrides("f", TEXT, &[Override::new("a..b", 1.into())]).unwrap_err();
        assert!(e.to_string().contains("non-empty"), "{e}");
    }

    #[test]
    fn command_line_values_are_toml_literals_else_strings() {
        assert_eq!(parse_value("0.02"), Value::Float(0.02));
        assert_eq!(parse_value("3"), Value::Integer(3));
        assert_eq!(parse_value("true"), Value::Boolean(true));
        assert_eq!(parse_value("pi_decay"), Value::String("pi_decay".into()));
        assert_eq!(parse_value("\"a b\""), Value::String("a b".into()));
        assert_eq!(
            parse_value("[1.0, 2.0]"),
            Value::Array(vec![Value::Float(1.0), Value::Float(2.0)])
        );
    }

    #[test]
    fn float_cells_read_back_to_the_same_double() {
        for x in [0.1, 1e-7, 1.0 / 3.0, 12345.678e200, -0.0, 5e-324] {
            let c = cell(&Value::Float(x));
            assert_eq!(c.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{c}");
        }
    }

    #[test]
    fn axis_splits_on_top_level_commas_only() {
        let a = parse_axis("initial.q=[0.1,0.2],[0.3,0.4]").unwrap();
        assert_eq!(a.key, "initial.q");
        assert_eq!(a.values.len(), 2);
        let a = parse_axis("k=\"a,b\",c").unwrap();
        assert_eq!(
            a.values,
            vec![Value::String("a,b".into()), Value::String("c".into())]
        );
        assert!(parse_axis("k").is_err());
        assert!(parse_axis("=1").is_err());
        assert!(parse_axis("k=1,,2").is_err());
    }

    #[test]
    fn seeds_ranges_are_half_open_or_inclusive() {
        assert_eq!(parse_seeds("3..6").unwrap(), vec![3, 4, 5]);
        assert_eq!(parse_seeds("3..=5").unwrap(), vec![3, 4, 5]);
        assert_eq!(parse_seeds("7,1").unwrap(), vec![7, 1]);
        assert!(parse_seeds("5..5").is_err());
        assert!(parse_seeds("-1..3").is_err());
    }

    #[test]
    fn grid_is_the_cartesian_product_first_axis_slowest_seed_fastest() {
        let axes = [
            Axis {
                key: "a".into(),
                values: vec![1.into(), 2.into()],
            },
            Axis {
                key: "b".into(),
                values: vec![10.into(), 20.into(), 30.into()],
            },
        ];
        let g = grid(&axes, Some(&[7, 8])).unwrap();
        assert_eq!(g.len(), 12);
        assert_eq!(g[0].values, vec![Value::from(1), Value::from(10)]);
        assert_eq!(g[1].seed, Some(8));
        assert_eq!(g[2].values, vec![Value::from(1), Value::from(20)]);
        assert_eq!(g[11].values, vec![Value::from(2), Value::from(30)]);
        let o = g[11].overrides(&axes);
        assert_eq!(o.last().unwrap(), &Override::new("seed", 8.into()));
        // Every combination exactly once.
        let mut seen: Vec<String> = g.iter().map(|v| format!("{v:?}")).collect();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), 12);
        assert_eq!(grid(&[], None).unwrap().len(), 1);
        assert!(grid(&[axes[0].clone(), axes[0].clone()], None).is_err());
        let seed_axis = Axis {
            key: "seed".into(),
            values: vec![1.into()],
        };
        assert!(grid(std::slice::from_ref(&seed_axis), Some(&[1])).is_err());
        assert!(grid(&[seed_axis], None).is_ok());
    }

    #[test]
    fn key_at_line_follows_headers_and_array_tables() {
        let t = "a = 1\n[x.y]\nk = 2\n[[w]]\ns = 1\n[[w]]\ns = 2\n";
        assert_eq!(key_at_line(t, 1), "a");
        assert_eq!(key_at_line(t, 3), "x.y.k");
        assert_eq!(key_at_line(t, 7), "w.1.s");
        assert_eq!(key_at_line(t, 4), "w.0");
    }

    #[test]
    fn csv_header_has_every_summary_field_but_the_timing_ones() {
        let h = csv_header(&["k".into()]);
        assert_eq!(&h[..4], &["index", "k", "seed", "error"]);
        for f in [
            "name",
            "steps",
            "ee_rms_error_free_m",
            "saturated_steps_effort",
        ] {
            assert!(h.iter().any(|c| c == f), "{f} missing from {h:?}");
        }
        for f in TIMING_FIELDS {
            assert!(!h.iter().any(|c| c == f));
        }
    }
}
