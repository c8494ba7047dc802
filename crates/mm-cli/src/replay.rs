//! `mm-sim replay DIR`: rebuilds `DIR/replay.html` of a run folder written by `mm-sim run`
//! (from its `scenario.toml`, `summary.json` and `trajectory.csv`; see
//! [`mm_sim::output::replay::rebuild`]) and prints the page's path.

use super::CliError;
use mm_sim::registry::Registry;
use std::path::PathBuf;

/// Arguments of `mm-sim replay`.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// A run folder (`OUT/NAME` of `mm-sim run`).
    pub dir: PathBuf,
}

/// Runs `mm-sim replay`.
///
/// # Errors
/// Not a run folder, or a missing or corrupt file (the message names it).
pub fn run(args: &ReplayArgs, registry: &Registry) -> Result<(), CliError> {
    let page = mm_sim::output::replay::rebuild(&args.dir, registry).map_err(CliError::new)?;
    println!("{}", page.display());
    Ok(())
}
