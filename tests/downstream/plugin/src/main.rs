//! The whole `mm-sim` tool, with this crate's block kinds and its `kinds` subcommand.
fn main() -> std::process::ExitCode {
    mm_cli::main_with_subcommands(
        mm_downstream_plugin::registry(),
        vec![mm_downstream_plugin::kinds_command()],
    )
}
