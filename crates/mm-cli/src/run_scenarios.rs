//! `mm-sim run FILE|DIR [--out DIR] [--no-replay] [--rerun]`: runs one scenario, or every
//! `*.toml` of a folder in parallel (rayon, one scenario per core), writing `OUT/NAME/` for
//! each (trajectory.csv, summary.json, scenario.toml, SVG plots, replay.html; with `--rerun`
//! also recording.rrd) and printing one summary line per scenario on stdout. A
//! progress bar (indicatif) on stderr follows the control steps of all runs.

use super::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use mm_sim::registry::Registry;
use mm_sim::scenario::{self, LoadedScenario};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Arguments of `mm-sim run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// A scenario file, or a folder whose `*.toml` files are all run.
    pub path: PathBuf,
    /// Output folder (one sub-folder per scenario).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Do not write `replay.html` (the replay page) into the run folders.
    #[arg(long)]
    pub no_replay: bool,
    /// Also write OUT/NAME/recording.rrd, a Rerun recording (needs a build with
    /// `--features rerun`; open it with `rerun recording.rrd`, see docs/rerun.md).
    #[arg(long)]
    pub rerun: bool,
}

impl RunArgs {
    /// The outputs the flags ask for.
    pub fn output_options(&self) -> mm_sim::output::OutputOptions {
        mm_sim::output::OutputOptions {
            replay: !self.no_replay,
            rerun: self.rerun,
        }
    }
}

/// The scenario files named by `path` (a file, or the `*.toml` of a folder).
///
/// # Errors
/// A missing path or a folder without scenarios.
pub fn scenario_files(path: &Path) -> Result<Vec<PathBuf>, CliError> {
    if path.is_dir() {
        let files = scenario::files_in(path).map_err(|e| CliError::new(e.to_string()))?;
        if files.is_empty() {
            return Err(CliError::new(format!(
                "{}: no *.toml scenario files",
                path.display()
            )));
        }
        Ok(files)
    } else if path.is_file() {
        Ok(vec![path.to_path_buf()])
    } else {
        Err(CliError::new(format!(
            "{}: no such file or folder",
            path.display()
        )))
    }
}

/// Loads every file (all must parse before anything runs).
///
/// # Errors
/// The first scenario error, one line naming file and line or key.
pub fn load_all(files: &[PathBuf], registry: &Registry) -> Result<Vec<LoadedScenario>, CliError> {
    files
        .iter()
        .map(|f| scenario::load_with(registry, f).map_err(|e| CliError::new(e.to_string())))
        .collect()
}

/// Runs `mm-sim run`: every scenario that loads is run (in parallel); every failure —
/// a file that does not load, a run that fails — is reported at the end.
///
/// Before anything runs: two scenarios that would write the same `OUT/NAME` are an error,
/// and `--out` must be writable.
///
/// # Errors
/// Bad input (exit code 2): the failures, one line each.
pub fn run(args: &RunArgs, registry: &Registry) -> Result<(), CliError> {
    if args.rerun && !cfg!(feature = "rerun") {
        return Err(CliError::new(format!(
            "--rerun: {}",
            mm_sim::output::RERUN_FEATURE_MISSING
        )));
    }
    let options = args.output_options();
    let files = scenario_files(&args.path)?;
    let mut failures: Vec<String> = Vec::new();
    let mut loaded = Vec::with_capacity(files.len());
    for f in &files {
        match scenario::load_with(registry, f) {
            Ok(l) => loaded.push(l),
            Err(e) => failures.push(e.to_string()),
        }
    }
    let mut names: std::collections::BTreeMap<String, String> = Default::default();
    for l in &loaded {
        if let Some(other) = names.insert(l.name(), l.file()) {
            return Err(CliError::new(format!(
                "{}: name `{}` is also the name of {}: both would write {}; give them distinct `name`s",
                l.file(),
                l.name(),
                other,
                args.out.join(l.name()).display()
            )));
        }
    }
    mm_sim::output::result_dir::check_writable(&args.out).map_err(CliError::new)?;
    let total: u64 = loaded
        .iter()
        .map(|l| (l.scenario.duration / l.scenario.control_dt).round() as u64)
        .sum();
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} steps {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results: Vec<Result<String, String>> = loaded
        .par_iter()
        .map(|l| {
            let mut last = 0usize;
            let summary = mm_sim::output::run_to_dir_with(l, &args.out, &options, &mut |k| {
                bar.inc((k - last) as u64);
                last = k;
            })
            .map_err(|e| e.to_string())?;
            bar.inc((summary.steps.saturating_sub(last)) as u64);
            Ok(format!(
                "{}: {} steps, realtime x{:.0}, free-space RMS error {:.3e} m, final force {:.3} N, rho [{:.3}, {:.3}] m -> {}",
                summary.name,
                summary.steps,
                summary.realtime_factor,
                summary.ee_rms_error_free_m,
                summary.force_final_n,
                summary.rho_min_seen,
                summary.rho_max_seen,
                args.out.join(&summary.name).display()
            ))
        })
        .collect();
    bar.finish_and_clear();
    for r in results {
        match r {
            Ok(line) => println!("{line}"),
            Err(e) => failures.push(e),
        }
    }
    match failures.len() {
        0 => Ok(()),
        1 => Err(CliError::new(failures.remove(0))),
        n => Err(CliError::new(format!(
            "{n} of {} scenarios failed:\n  {}",
            files.len(),
            failures.join("\n  ")
        ))),
    }
}

/// Arguments of `mm-sim scenarios`.
#[derive(Debug, clap::Args)]
pub struct ScenariosArgs {
    /// Folder to list (default: the scenarios shipped with mm-sim).
    pub dir: Option<PathBuf>,
}

/// The folder of the shipped scenarios.
pub fn shipped_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"))
}

/// `NAME  description` lines of the scenarios in `dir`.
///
/// # Errors
/// As [`load_all`].
pub fn scenario_lines(dir: &Path, registry: &Registry) -> Result<Vec<String>, CliError> {
    let loaded = load_all(&scenario_files(dir)?, registry)?;
    let width = loaded.iter().map(|l| l.name().len()).max().unwrap_or(0);
    Ok(loaded
        .iter()
        .map(|l| format!("{:width$}  {}", l.name(), l.scenario.description))
        .collect())
}

/// Runs `mm-sim scenarios`.
///
/// # Errors
/// As [`scenario_lines`].
pub fn list(args: &ScenariosArgs, registry: &Registry) -> Result<(), CliError> {
    let dir = args.dir.clone().unwrap_or_else(shipped_dir);
    for l in scenario_lines(&dir, registry)? {
        println!("{l}");
    }
    Ok(())
}

/// Arguments of `mm-sim check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// A scenario file, or a folder of them.
    pub path: PathBuf,
}

/// Runs `mm-sim check`: parses and builds every block of each scenario without running it.
///
/// # Errors
/// The first invalid scenario, one line naming file and line or key.
pub fn check(args: &CheckArgs, registry: &Registry) -> Result<(), CliError> {
    for l in load_all(&scenario_files(&args.path)?, registry)? {
        mm_sim::run::Simulation::build(&l).map_err(|e| CliError::new(e.to_string()))?;
        println!("{}: ok", l.file());
    }
    Ok(())
}
