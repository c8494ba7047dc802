//! The whole `mm-sim` tool, with this crate's block kinds registered.
fn main() -> std::process::ExitCode {
    mm_cli::main_with(mm_downstream_plugin::registry())
}
