//! The `mm-sim` command-line tool with the shipped block kinds (see the `mm_cli` crate docs,
//! `mm-sim --help`, and `docs/inspect.md` for the JSON contract of `inspect` and `bench`).
//!
//! JSON goes to stdout only; errors are one line on stderr and exit code 2.

fn main() -> std::process::ExitCode {
    mm_cli::main()
}
