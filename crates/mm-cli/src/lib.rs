//! # mm-cli
//!
//! The `mm-sim` command-line tool (`run`, `scenarios`, `check`, `sweep`, `replay`, `schema`,
//! `models`, `inspect`, `bench`; `mm-sim --help`), and the same tool for a program's own
//! block kinds:
//!
//! ```no_run
//! fn main() -> std::process::ExitCode {
//!     let mut registry = mm_sim::registry::Registry::builtin();
//!     // registry.add::<MyForceLawKind>();   // the program's own kinds
//!     mm_cli::main_with(registry)
//! }
//! ```
//!
//! Every subcommand that reads scenario files (`run`, `scenarios`, `check`, `sweep`,
//! `replay`) parses them with that registry, `schema` describes its kinds, so the program's kinds are named in scenario
//! files, run, checked, swept and replayed exactly like the shipped ones. The simulator
//! library `mm-sim` stays free of command-line dependencies (clap, indicatif).
//!
//! The subcommands are one module each, sharing the model loader ([`subject`]) and the
//! argument parsers ([`args`]). Adding a subcommand: a variant of [`Command`] with its
//! `clap::Args` struct, a module with a `run(&Args) -> Result<(), CliError>`, and one arm
//! in [`dispatch`].

pub use clap;
pub use mm_sim;

pub mod args;
pub mod bench;
pub mod inspect;
pub mod inspect_derivatives;
pub mod models;
pub mod render;
pub mod replay;
pub mod run_scenarios;
pub mod schema;
pub mod subject;
pub mod sweep;

use clap::Parser;
use mm_sim::registry::Registry;
use std::fmt;
use std::process::ExitCode;

/// Exit code of every error (bad argument, file, model, singular input); clap's usage
/// errors use the same code.
pub const EXIT_ERROR: u8 = 2;

/// `mm-sim`: simulator and inspection tool of the `mm` mobile-manipulator library.
#[derive(Debug, Parser)]
#[command(name = "mm-sim", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// List the built-in models, one line each.
    Models,
    /// Print one JSON object with the kinematics and dynamics of a model at one state.
    Inspect(inspect::InspectArgs),
    /// Print one JSON object with the median time per call of each algorithm.
    Bench(bench::BenchArgs),
    /// Run a scenario file, or every scenario of a folder in parallel; write OUT/NAME/.
    Run(run_scenarios::RunArgs),
    /// List the shipped scenarios (or those of a folder) with a one-line description.
    Scenarios(run_scenarios::ScenariosArgs),
    /// Validate scenario files (parse and build every block) without running them.
    Check(run_scenarios::CheckArgs),
    /// Run a scenario over a grid of overridden keys and seeds in parallel; write sweep.csv.
    Sweep(sweep::SweepArgs),
    /// Rebuild `replay.html` of a run folder (OUT/NAME) from its files.
    Replay(replay::ReplayArgs),
    /// Print the JSON Schema of a scenario file (the registered block kinds included).
    Schema(schema::SchemaArgs),
}

/// An error of a subcommand: printed as one line on stderr, exit code 2.
#[derive(Debug, Clone, PartialEq)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CliError {}

impl CliError {
    /// An error with the message `msg`.
    pub fn new(msg: impl Into<String>) -> Self {
        CliError(msg.into())
    }

    /// The error prefixed with `model: ` (the `MODEL` argument of `inspect`/`bench`: a
    /// built-in name or a URDF file), unless the message already begins with it.
    pub fn in_model(self, model: &str) -> Self {
        if self.0.starts_with(&format!("{model}: ")) {
            self
        } else {
            CliError(format!("{model}: {}", self.0))
        }
    }
}

/// Runs one parsed command; scenario files may name the kinds of `registry`.
pub fn dispatch(cli: &Cli, registry: &Registry) -> Result<(), CliError> {
    match &cli.command {
        Command::Models => models::run(),
        Command::Inspect(a) => inspect::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Run(a) => run_scenarios::run(a, registry),
        Command::Scenarios(a) => run_scenarios::list(a, registry),
        Command::Check(a) => run_scenarios::check(a, registry),
        Command::Sweep(a) => sweep::run(a, registry),
        Command::Replay(a) => replay::run(a, registry),
        Command::Schema(a) => schema::run(a, registry),
    }
}

/// The `mm-sim` tool with the shipped block kinds ([`main_with`] of
/// [`Registry::builtin`]).
pub fn main() -> ExitCode {
    main_with(Registry::builtin())
}

/// The `mm-sim` tool whose scenario files may name the kinds of `registry`: parses the
/// command line (clap exits with code 2 on usage errors), runs the command and turns an
/// error into one line on stderr and exit code 2.
pub fn main_with(registry: Registry) -> ExitCode {
    main_with_subcommands(registry, Vec::new())
}

/// A subcommand a program adds to the tool (e.g. `node` of a robot bridge): its clap
/// command (name, arguments, help) and what it does with the parsed arguments and the
/// program's registry.
#[derive(Debug, Clone)]
pub struct Subcommand {
    /// The clap command; its name must differ from the shipped subcommands'.
    pub command: clap::Command,
    /// Runs it.
    pub run: fn(&clap::ArgMatches, &Registry) -> Result<(), CliError>,
}

/// [`main_with`] with the program's own `subcommands` beside the shipped ones (listed by
/// `--help`, parsed by clap, errors reported like the shipped subcommands').
pub fn main_with_subcommands(registry: Registry, subcommands: Vec<Subcommand>) -> ExitCode {
    use clap::{CommandFactory, FromArgMatches};
    let mut command = Cli::command();
    for s in &subcommands {
        command = command.subcommand(s.command.clone());
    }
    let matches = command.get_matches();
    let own = matches.subcommand().and_then(|(name, sub)| {
        subcommands
            .iter()
            .find(|s| s.command.get_name() == name)
            .map(|s| (s.run, sub))
    });
    let result = match own {
        Some((run, sub)) => run(sub, &registry),
        None => match Cli::from_arg_matches(&matches) {
            Ok(cli) => dispatch(&cli, &registry),
            Err(e) => e.exit(),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, whatever the message holds.
            let line = e.0.replace('\n', " ");
            eprintln!("mm-sim: {line}");
            ExitCode::from(EXIT_ERROR)
        }
    }
}

/// Writes `value` as one line of JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> Result<(), CliError> {
    let text = serde_json::to_string(value)
        .map_err(|e| CliError::new(format!("cannot write the JSON output: {e}")))?;
    println!("{text}");
    Ok(())
}
