//! The `mm-sim` command-line tool: `mm-sim models`, `mm-sim inspect`, `mm-sim bench`
//! (see `mm-sim --help` and `docs/inspect.md` for the JSON contract).
//!
//! JSON goes to stdout only; errors are one line on stderr and exit code 2.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
