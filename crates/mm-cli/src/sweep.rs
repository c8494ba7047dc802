//! `mm-sim sweep FILE --vary KEY=V1,V2,... [--vary ...] [--seeds A..B] --out DIR
//! [--keep-runs]`: runs the cartesian product of the varied values (and seeds) of one
//! scenario on all cores (rayon) with a progress bar on stderr, and writes `DIR/sweep.csv`
//! (one row per run: index, varied values, seed, error, every summary field but the
//! wall-clock ones; see [`mm_sim::sweep`]). A failing variant is a row with its error; the
//! command then still writes the table and fails (exit code 2) only if every run failed.
//! `--keep-runs` also writes each run's folder, `DIR/runs/INDEX/NAME/`, as `mm-sim run` does
//! (`--no-replay` leaves out their `replay.html`).

use super::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use mm_sim::registry::Registry;
use mm_sim::sweep;
use std::path::PathBuf;

/// Arguments of `mm-sim sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The scenario file.
    pub file: PathBuf,
    /// `KEY=V1,V2,...`: a dotted scenario key (`controller.force_law.k_i`,
    /// `walls.0.stiffness`) and its values (TOML literals; bare words are strings).
    /// Repeat for more axes; the runs are the cartesian product.
    #[arg(
        long = "vary",
        value_name = "KEY=V1,V2,...",
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// Seeds of every variant: `A..B` (A to B-1), `A..=B` or `S1,S2,...` (default: the
    /// scenario's `seed`).
    #[arg(long, value_name = "A..B")]
    pub seeds: Option<String>,
    /// Output folder (`sweep.csv`, and `runs/` with `--keep-runs`).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Also write each run's own folder (trajectory.csv, summary.json, plots, replay.html).
    #[arg(long)]
    pub keep_runs: bool,
    /// With `--keep-runs`: do not write `replay.html` into the kept run folders.
    #[arg(long)]
    pub no_replay: bool,
}

/// Runs `mm-sim sweep`.
///
/// # Errors
/// Bad arguments, an unreadable or invalid scenario file (checked before anything runs),
/// an unwritable output folder, or every run failing.
pub fn run(args: &SweepArgs, registry: &Registry) -> Result<(), CliError> {
    let err = |e: String| CliError::new(e);
    let axes: Vec<sweep::Axis> = args
        .vary
        .iter()
        .map(|a| sweep::parse_axis(a))
        .collect::<Result<_, _>>()
        .map_err(err)?;
    let seeds = args
        .seeds
        .as_deref()
        .map(sweep::parse_seeds)
        .transpose()
        .map_err(err)?;
    let variants = sweep::grid(&axes, seeds.as_deref()).map_err(err)?;
    let text = sweep::read_scenario(&args.file).map_err(|e| CliError::new(e.to_string()))?;
    // The file itself must be valid: a typo there is no failing variant but a bad input.
    sweep::load_with_overrides(registry, &args.file, &text, &[])
        .map_err(|e| CliError::new(e.to_string()))?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::new(format!("{}: {e}", args.out.display())))?;
    let bar = ProgressBar::new(variants.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let job = sweep::Sweep {
        keep: args.keep_runs.then_some(args.out.as_path()),
        opts: mm_sim::output::OutputOptions {
            replay: !args.no_replay,
            ..Default::default()
        },
        ..sweep::Sweep::new(&args.file, &text, &axes, registry)
    };
    let records = job.run_all(&variants, &|| bar.inc(1));
    bar.finish_and_clear();
    let keys: Vec<String> = axes.iter().map(|a| a.key.clone()).collect();
    let header = sweep::csv_header(&keys);
    let csv = sweep::csv_text(&header, &records).map_err(err)?;
    let path = sweep::csv_path(&args.out);
    std::fs::write(&path, csv).map_err(|e| CliError::new(format!("{}: {e}", path.display())))?;
    let error_col = keys.len() + 2;
    let failed: Vec<&Vec<String>> = records
        .iter()
        .filter(|r| !r[error_col].is_empty())
        .collect();
    println!(
        "{}: {} runs, {} failed -> {}",
        args.file.display(),
        records.len(),
        failed.len(),
        path.display()
    );
    match failed.first() {
        Some(first) if failed.len() == records.len() => Err(CliError::new(format!(
            "every run failed; the first: {}",
            first[error_col]
        ))),
        _ => Ok(()),
    }
}
