//! Scenarios from Python: loading, dotted-key overrides, runs, and the sweep engine
//! (`mm_sim::sweep`) that `mm.sweep` drives on any executor.

use crate::model::value_error;
use mm_sim::registry::Registry;
use mm_sim::sweep::{self, Axis, Override, Variant};
use numpy::{PyArray2, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use toml::{Table, Value};

create_exception!(
    mm,
    ScenarioError,
    PyValueError,
    "A scenario error, with the message `mm-sim` prints (file, line:column or dotted key)."
);

/// A scenario error as `mm.ScenarioError` with the message `mm-sim` prints.
pub(crate) fn scenario_error(e: mm_sim::scenario::ScenarioError) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// Deepest nesting of dicts and lists in a value passed into a scenario (a scenario file's
/// own tables nest at most 4 deep; the bound stops a self-containing dict or list, and
/// values nested thousands deep, before they exhaust the stack).
pub const MAX_DEPTH: usize = 32;

/// A Python value as a TOML value (bool, int, float, str, list/tuple, dict); errors name
/// the value's place as `[key][0]…` under the caller's name.
///
/// # Errors
/// `TypeError` for a type TOML has no value for (complex, None, objects), a key that is
/// not a string, or nesting deeper than [`MAX_DEPTH`] (a dict or list containing itself).
pub fn to_toml(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    to_toml_at(obj, &mut String::new(), 0)
}

/// [`to_toml`] of the value of the key `name` (errors say `name: …` with the place inside).
pub fn to_toml_named(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    to_toml_at(obj, &mut name.to_string(), 0)
}

fn place(path: &str) -> String {
    if path.is_empty() {
        String::new()
    } else {
        format!("{path}: ")
    }
}

fn to_toml_at(obj: &Bound<'_, PyAny>, path: &mut String, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(PyTypeError::new_err(format!(
            "{}nested more than {MAX_DEPTH} levels deep (a dict or list that contains itself?)",
            place(path)
        )));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj.extract().map(Value::Integer).map_err(|_| {
            PyTypeError::new_err(format!(
                "{}the integer {} does not fit in 64 bits",
                place(path),
                obj.str().map(|s| s.to_string()).unwrap_or_default()
            ))
        });
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = Table::new();
        for (k, v) in d.iter() {
            let k: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{}scenario keys must be strings, got {}",
                    place(path),
                    k.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?;
            let len = path.len();
            if path.is_empty() {
                path.push_str(&k);
            } else {
                path.push('.');
                path.push_str(&k);
            }
            let value = to_toml_at(&v, path, depth + 1);
            path.truncate(len);
            t.insert(k, value?);
        }
        return Ok(Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = obj.extract()?;
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let len = path.len();
            path.push_str(&format!("[{i}]"));
            let value = to_toml_at(item, path, depth + 1);
            path.truncate(len);
            out.push(value?);
        }
        return Ok(Value::Array(out));
    }
    // NumPy scalars and arrays: through their Python equivalents (a complex one then fails
    // below, naming its type, instead of losing its imaginary part).
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_toml_at(&plain, path, depth + 1);
        }
    }
    Err(PyTypeError::new_err(format!(
        "{}cannot put a {} into a scenario (bool, int, float, str, list, dict)",
        place(path),
        obj.get_type().name()?
    )))
}

/// A TOML value as a Python object.
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(x) => x.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let items: Vec<Bound<'py, PyAny>> =
                a.iter().map(|x| to_py(py, x)).collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn overrides_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Override>> {
    let Some(obj) = obj else {
        return Ok(Vec::new());
    };
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| PyTypeError::new_err("overrides: expected a dict {dotted.key: value}"))?;
    d.iter()
        .map(|(k, v)| {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("overrides: keys must be strings"))?;
            let value = to_toml_named(&key, &v)?;
            Ok(Override::new(key, value))
        })
        .collect()
}

/// A scenario: its file (relative paths inside are resolved from its folder), its text
/// and the overrides applied to it; validated when made (parsed and every block built, as
/// `mm-sim check` does).
#[pyclass(module = "mm", frozen)]
#[derive(Debug, Clone)]
pub struct Scenario {
    path: PathBuf,
    /// Text with the overrides applied.
    text: String,
    pub(crate) loaded: mm_sim::scenario::LoadedScenario,
}

impl Scenario {
    /// The scenario of `path` with text `base` and `overrides`, validated (parsed and every
    /// block built).
    pub(crate) fn make(path: PathBuf, base: &str, overrides: &[Override]) -> PyResult<Self> {
        let registry = Registry::builtin();
        let loaded = sweep::load_with_overrides(&registry, &path, base, overrides)
            .map_err(scenario_error)?;
        // Build every block once, as `mm-sim check` does: parameter errors show here.
        mm_sim::run::Simulation::build(&loaded).map_err(scenario_error)?;
        let text = if overrides.is_empty() {
            base.to_string()
        } else {
            sweep::apply_overrides(&path.display().to_string(), base, overrides)
                .map_err(scenario_error)?
        };
        Ok(Self { path, text, loaded })
    }

    /// A copy with `overrides` applied.
    pub(crate) fn overridden(&self, overrides: &[Override]) -> PyResult<Self> {
        Scenario::make(self.path.clone(), &self.text, overrides)
    }
}

/// Loads the scenario file `path`, with `overrides` ({dotted.key: value}) applied.
#[pyfunction]
#[pyo3(signature = (path, overrides = None))]
pub fn load_scenario(path: PathBuf, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<Scenario> {
    let text = sweep::read_scenario(&path).map_err(scenario_error)?;
    Scenario::make(path, &text, &overrides_of(overrides)?)
}

/// A scenario from a dict with the keys of a scenario file; `path` names it in messages
/// and is the folder relative paths are resolved from (default `./scenario.toml`).
#[pyfunction]
#[pyo3(signature = (table, path = None, overrides = None))]
pub fn scenario_from_dict(
    table: &Bound<'_, PyDict>,
    path: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let Value::Table(t) = to_toml(table.as_any())? else {
        return Err(PyTypeError::new_err("expected a dict"));
    };
    let text = toml::to_string(&t).map_err(value_error)?;
    let path = path.unwrap_or_else(|| PathBuf::from("scenario.toml"));
    Scenario::make(path, &text, &overrides_of(overrides)?)
}

/// A scenario from TOML text; `path` as in [`scenario_from_dict`].
#[pyfunction]
#[pyo3(signature = (text, path = None, overrides = None))]
pub fn scenario_from_toml(
    text: &str,
    path: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let path = path.unwrap_or_else(|| PathBuf::from("scenario.toml"));
    Scenario::make(path, text, &overrides_of(overrides)?)
}

#[pymethods]
impl Scenario {
    /// Pickling and `copy.deepcopy`: rebuilt from its text (overrides applied) and path
    /// (`scenario_from_toml(text, path)`, validated again; relative files are resolved from
    /// the path's folder where it is unpickled).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, PathBuf))> {
        let ctor = py.import("mm._mm")?.getattr("scenario_from_toml")?;
        Ok((ctor, (self.text.clone(), self.path.clone())))
    }

    /// The scenario's name (`name`, else the file stem).
    #[getter]
    fn name(&self) -> String {
        self.loaded.name()
    }

    /// The file path (for messages and relative paths).
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The TOML text, overrides applied.
    #[getter]
    fn text(&self) -> &str {
        &self.text
    }

    /// Simulated time, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.loaded.scenario.duration
    }

    /// Control period, s.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.loaded.scenario.control_dt
    }

    /// Seed of the sensor noise.
    #[getter]
    fn seed(&self) -> u64 {
        self.loaded.scenario.seed
    }

    /// The scenario as a dict (the TOML value).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t: Table = self.text.parse().map_err(value_error)?;
        to_py(py, &Value::Table(t))
    }

    /// A copy with more overrides ({dotted.key: value}) applied.
    fn with_overrides(&self, overrides: &Bound<'_, PyAny>) -> PyResult<Scenario> {
        Scenario::make(
            self.path.clone(),
            &self.text,
            &overrides_of(Some(overrides))?,
        )
    }

    /// Runs the closed loop; returns `(columns, data, summary)`: the `trajectory.csv`
    /// column names, a (ncolumns, nsteps) float64 array (row i = column i) and the
    /// `summary.json` fields as a dict. `progress(step, steps)` is called every 1000
    /// control steps (an exception in it stops nothing and is raised at the end).
    ///
    /// The blocks may be replaced: an `mm.blocks` spec (or a dict with `kind`) replaces the
    /// table (as an override), a Python object with `update` (force law) or `resolve`
    /// (resolver) is called from the Rust loop at every control step, with the GIL held.
    ///
    /// `keep`: `"trace"` (default) keeps every step; `"summary"` keeps only the summary
    /// (memory independent of the duration; `columns` and `data` are then empty).
    #[pyo3(signature = (progress = None, *, keep = "trace", resolver = None, observer = None, force_law = None, composer = None, motion = None))]
    #[allow(clippy::too_many_arguments)]
    fn run_raw<'py>(
        &self,
        py: Python<'py>,
        progress: Option<Py<PyAny>>,
        keep: &str,
        resolver: Option<&Bound<'py, PyAny>>,
        observer: Option<&Bound<'py, PyAny>>,
        force_law: Option<&Bound<'py, PyAny>>,
        composer: Option<&Bound<'py, PyAny>>,
        motion: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let (overrides, py_blocks) = crate::blocks::BlockArgs {
            resolver,
            observer,
            force_law,
            composer,
            motion,
        }
        .split()?;
        let edited;
        let sc = if overrides.is_empty() {
            self
        } else {
            edited = self.overridden(&overrides)?;
            &edited
        };
        let summary_only = match keep {
            "trace" => false,
            "summary" => true,
            other => {
                return Err(PyValueError::new_err(format!(
                    "keep: expected \"trace\" or \"summary\", got {other:?}"
                )))
            }
        };
        let loaded = &sc.loaded;
        let steps = (loaded.scenario.duration / loaded.scenario.control_dt).round() as usize;
        if summary_only && py_blocks.is_empty() {
            return run_summary_only(py, loaded, progress, steps);
        }
        let (summary, trace) = if py_blocks.is_empty() {
            let (result, cb_err, interrupt) = with_hooks(py, &progress, steps, |cancel, cb| {
                sweep::run_trace_partial(loaded, Some(cancel), cb)
            });
            let run = result.map_err(scenario_error)?;
            if let Some(e) = interrupt {
                // Ctrl-C (or another signal's exception): raised with what was run.
                let raw = result_tuple(py, loaded, &run.summary, &run.trace)?;
                let partial = py.import("mm")?.getattr("_run_result")?.call1(raw)?;
                e.value(py).setattr("partial", partial)?;
                return Err(e);
            }
            if let Some(e) = cb_err {
                return Err(e);
            }
            if let Some(e) = run.error {
                return Err(scenario_error(e));
            }
            (run.summary, run.trace)
        } else {
            crate::blocks::run_with_python(py, sc, &py_blocks, progress.as_ref(), steps)?
        };
        if summary_only {
            // With Python blocks the run keeps its trace; only the summary is returned.
            return summary_tuple(py, &summary);
        }
        result_tuple(py, loaded, &summary, &trace)
    }

    /// Runs the closed loop; returns an `mm.RunResult` (`trajectory`: column name →
    /// float64 array over the control steps, names as in `trajectory.csv`; `summary`: the
    /// `summary.json` fields). `progress(step, steps)` is called every 1000 control steps;
    /// the blocks may be replaced as in `run_raw`; `keep="summary"` returns the summary only
    /// (an empty `trajectory`), in memory independent of the duration.
    #[pyo3(signature = (progress = None, *, keep = "trace", resolver = None, observer = None, force_law = None, composer = None, motion = None))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &self,
        py: Python<'py>,
        progress: Option<Py<PyAny>>,
        keep: &str,
        resolver: Option<&Bound<'py, PyAny>>,
        observer: Option<&Bound<'py, PyAny>>,
        force_law: Option<&Bound<'py, PyAny>>,
        composer: Option<&Bound<'py, PyAny>>,
        motion: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let raw = self.run_raw(
            py, progress, keep, resolver, observer, force_law, composer, motion,
        )?;
        py.import("mm")?.getattr("_run_result")?.call1(raw)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, path={:?})",
            self.loaded.name(),
            self.path
        )
    }
}

/// How often a run or a sweep lets Python handle its signals (Ctrl-C), wall time.
const SIGNAL_CHECK: Duration = Duration::from_millis(10);

/// Runs `run` without the GIL with a progress hook that calls `progress(k, steps)` (every
/// 1000 control steps) and lets Python handle its signals every [`SIGNAL_CHECK`]: an
/// exception there (Ctrl-C's `KeyboardInterrupt`) sets the cancel flag handed to `run`.
/// Returns `run`'s result, the progress callback's first exception and the signal's.
fn with_hooks<T: Send>(
    py: Python<'_>,
    progress: &Option<Py<PyAny>>,
    steps: usize,
    run: impl FnOnce(Arc<AtomicBool>, &mut dyn FnMut(usize)) -> T + Send,
) -> (T, Option<PyErr>, Option<PyErr>) {
    let mut cb_err: Option<PyErr> = None;
    let mut interrupt: Option<PyErr> = None;
    let cancel = Arc::new(AtomicBool::new(false));
    let result = py.detach(|| {
        let mut last_check = Instant::now();
        let mut cb = |k: usize| {
            if let (Some(p), None) = (progress, &cb_err) {
                if let Err(e) = Python::attach(|py| p.call1(py, (k, steps)).map(drop)) {
                    cb_err = Some(e);
                }
            }
            if interrupt.is_none() && last_check.elapsed() >= SIGNAL_CHECK {
                last_check = Instant::now();
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    interrupt = Some(e);
                    cancel.store(true, Ordering::Relaxed);
                }
            }
        };
        run(cancel.clone(), &mut cb)
    });
    (result, cb_err, interrupt)
}

/// `run(keep="summary")` with Rust blocks only: the summary accumulated online
/// (`mm_sim::sweep::run_summary_cancellable`), Ctrl-C and `progress` as in a full run.
fn run_summary_only<'py>(
    py: Python<'py>,
    loaded: &mm_sim::scenario::LoadedScenario,
    progress: Option<Py<PyAny>>,
    steps: usize,
) -> PyResult<Bound<'py, PyTuple>> {
    let (result, cb_err, interrupt) = with_hooks(py, &progress, steps, |cancel, cb| {
        sweep::run_summary_cancellable(loaded, Some(cancel), cb)
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    if let Some(e) = cb_err {
        return Err(e);
    }
    let summary = result.map_err(scenario_error)?;
    summary_tuple(py, &summary)
}

/// `([], empty array, summary)`: a run kept as its summary only.
fn summary_tuple<'py>(
    py: Python<'py>,
    summary: &mm_sim::output::summary::Summary,
) -> PyResult<Bound<'py, PyTuple>> {
    let table = Table::try_from(summary).map_err(value_error)?;
    let summary = to_py(py, &Value::Table(table))?;
    let columns: Vec<String> = Vec::new();
    PyTuple::new(
        py,
        [
            PyList::new(py, columns)?.into_any(),
            PyArray2::<f64>::zeros(py, [0, 0], false).into_any(),
            summary,
        ],
    )
}

/// `(columns, data, summary)` of a run: the columns of `trajectory.csv`, a float64 array of
/// one row per column, the `summary.json` fields as a dict.
fn result_tuple<'py>(
    py: Python<'py>,
    loaded: &mm_sim::scenario::LoadedScenario,
    summary: &mm_sim::output::summary::Summary,
    trace: &mm_sim::output::Trace,
) -> PyResult<Bound<'py, PyTuple>> {
    let columns = trace.columns(sweep::command_label(loaded));
    let (n, m) = (trace.len(), columns.len());
    let data = PyArray2::<f64>::zeros(py, [m, n], false);
    {
        let mut w = data.readwrite();
        let mut a = w.as_array_mut();
        for k in 0..n {
            for (c, x) in trace.row(k)[..m].iter().enumerate() {
                a[[c, k]] = *x;
            }
        }
    }
    let table = Table::try_from(summary).map_err(value_error)?;
    let summary = to_py(py, &Value::Table(table))?;
    PyTuple::new(
        py,
        [
            PyList::new(py, columns)?.into_any(),
            data.into_any(),
            summary,
        ],
    )
}

fn axes_of(keys: Vec<String>, values: &[Bound<'_, PyAny>]) -> PyResult<Vec<Axis>> {
    if keys.len() != values.len() {
        return Err(PyValueError::new_err("grid: one value list per key"));
    }
    keys.into_iter()
        .zip(values)
        .map(|(key, v)| {
            let Value::Array(values) = to_toml_named(&format!("grid[{key:?}]"), v)? else {
                return Err(PyValueError::new_err(format!(
                    "grid[{key:?}]: expected a list of values"
                )));
            };
            Ok(Axis { key, values })
        })
        .collect()
}

/// The runs of a sweep: `[(index, values, seed)]`, the cartesian product of the value
/// lists (first key slowest, seed fastest) as `mm-sim sweep` orders them.
#[pyfunction]
#[pyo3(signature = (keys, values, seeds = None))]
pub fn sweep_plan<'py>(
    py: Python<'py>,
    keys: Vec<String>,
    values: Vec<Bound<'py, PyAny>>,
    seeds: Option<Vec<u64>>,
) -> PyResult<Vec<Bound<'py, PyTuple>>> {
    let axes = axes_of(keys, &values)?;
    let plan = sweep::grid(&axes, seeds.as_deref()).map_err(PyValueError::new_err)?;
    plan.iter()
        .map(|v| {
            let vals: Vec<Bound<'py, PyAny>> = v
                .values
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<_>>()?;
            PyTuple::new(
                py,
                [
                    v.index.into_pyobject(py)?.into_any(),
                    PyList::new(py, vals)?.into_any(),
                    v.seed.into_pyobject(py)?.into_any(),
                ],
            )
        })
        .collect()
}

fn variant_of(index: usize, values: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<Variant> {
    let Value::Array(values) = to_toml_named("values", values)? else {
        return Err(PyValueError::new_err("values: expected a list"));
    };
    Ok(Variant {
        index,
        values,
        seed,
    })
}

fn axes_keys(keys: &[String], n: usize) -> Vec<Axis> {
    keys.iter()
        .take(n)
        .map(|k| Axis {
            key: k.clone(),
            values: Vec::new(),
        })
        .collect()
}

/// One run of a sweep: its `sweep.csv` record (list of str, see `sweep_header`), a pure
/// function of `(path, text, keys, values, seed)`. `keep` writes the run's folder under
/// `keep/runs/INDEX/`.
#[pyfunction]
#[pyo3(signature = (path, text, keys, index, values, seed = None, keep = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_record(
    py: Python<'_>,
    path: PathBuf,
    text: String,
    keys: Vec<String>,
    index: usize,
    values: &Bound<'_, PyAny>,
    seed: Option<u64>,
    keep: Option<PathBuf>,
) -> PyResult<Vec<String>> {
    let variant = variant_of(index, values, seed)?;
    let axes = axes_keys(&keys, variant.values.len());
    let registry = Registry::builtin();
    let job = sweep::Sweep {
        keep: keep.as_deref(),
        ..sweep::Sweep::new(&path, &text, &axes, &registry)
    };
    Ok(py.detach(|| job.record(&variant)))
}

/// All runs of a sweep on the cores of this machine (rayon), in plan order; `progress()`
/// is called after each run.
#[pyfunction]
#[pyo3(signature = (path, text, keys, plan, keep = None, progress = None))]
pub fn sweep_local(
    py: Python<'_>,
    path: PathBuf,
    text: String,
    keys: Vec<String>,
    plan: Vec<(usize, Bound<'_, PyAny>, Option<u64>)>,
    keep: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Vec<Vec<String>>> {
    let variants: Vec<Variant> = plan
        .iter()
        .map(|(i, v, s)| variant_of(*i, v, *s))
        .collect::<PyResult<_>>()?;
    let axes = axes_keys(&keys, keys.len());
    let done = || {
        if let Some(p) = &progress {
            Python::attach(|py| {
                if let Err(e) = p.call0(py) {
                    e.write_unraisable(py, None);
                }
            });
        }
    };
    let registry = Registry::builtin();
    let cancel = Arc::new(AtomicBool::new(false));
    let job = sweep::Sweep {
        keep: keep.as_deref(),
        cancel: Some(&cancel),
        ..sweep::Sweep::new(&path, &text, &axes, &registry)
    };
    let pool = sweep_pool()?;
    // The runs go to this process's pool on a helper thread; this (the calling, usually the
    // main) thread lets Python handle signals every SIGNAL_CHECK meanwhile: Ctrl-C cancels.
    let (records, interrupt) = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = std::sync::mpsc::channel();
            let job = &job;
            let variants = &variants;
            let done = &done;
            let pool = &pool;
            scope.spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    pool.install(|| job.run_finished(variants, done))
                }));
                let _ = tx.send(r);
            });
            let mut interrupt: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(SIGNAL_CHECK) {
                    Ok(r) => return (r, interrupt),
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if interrupt.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                interrupt = Some(e);
                                cancel.store(true, Ordering::Relaxed);
                            }
                        }
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return (Err(Box::new("the sweep thread stopped") as _), interrupt)
                    }
                }
            }
        })
    });
    let records = records.map_err(|_| {
        PyRuntimeError::new_err(
            "mm.sweep: a run stopped with an internal error (a bug: please report it)",
        )
    })?;
    if let Some(e) = interrupt {
        let finished: Vec<Vec<String>> = records.into_iter().flatten().collect();
        e.value(py).setattr("partial_records", finished)?;
        return Err(e);
    }
    records
        .into_iter()
        .map(|r| r.ok_or_else(|| PyRuntimeError::new_err("mm.sweep: a run was cancelled")))
        .collect()
}

/// The thread pool of this process's sweeps, made on first use in each process: a child
/// started by `fork` inherits the parent's pool object but none of its threads, so a pool
/// (rayon's global one included) used across `fork` would wait forever. The inherited one
/// is forgotten, not dropped (its threads do not exist here).
fn sweep_pool() -> PyResult<Arc<rayon::ThreadPool>> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((owner, pool)) = slot.as_ref() {
        if *owner == pid {
            return Ok(pool.clone());
        }
    }
    if let Some(inherited) = slot.take() {
        std::mem::forget(inherited);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("mm-sweep-{i}"))
        .build()
        .map(Arc::new)
        .map_err(|e| PyRuntimeError::new_err(format!("mm.sweep: cannot start its threads: {e}")))?;
    *slot = Some((pid, pool.clone()));
    Ok(pool)
}

/// The `sweep.csv` header for the varied `keys`.
#[pyfunction]
pub fn sweep_header(keys: Vec<String>) -> Vec<String> {
    sweep::csv_header(&keys)
}

/// `sweep.csv` text of `header` and `records`, exactly as `mm-sim sweep` writes it.
#[pyfunction]
pub fn sweep_csv(header: Vec<String>, records: Vec<Vec<String>>) -> PyResult<String> {
    sweep::csv_text(&header, &records).map_err(PyValueError::new_err)
}

/// Applies `overrides` to scenario `text` (named `file` in errors); returns TOML text.
#[pyfunction]
pub fn apply_overrides(file: &str, text: &str, overrides: &Bound<'_, PyAny>) -> PyResult<String> {
    sweep::apply_overrides(file, text, &overrides_of(Some(overrides))?).map_err(scenario_error)
}
