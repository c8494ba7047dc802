//! `mm-sim schema`: prints the JSON Schema (draft 2020-12) of a scenario file for the
//! running registry — the shipped block kinds, and a program's own with
//! [`crate::main_with`]. TOML editors read it (Taplo / Even Better TOML: a
//! `#:schema PATH` first line, as the shipped scenarios carry); `docs/scenario.schema.json`
//! is this output for the shipped kinds.

use super::CliError;
use mm_sim::registry::Registry;

/// Arguments of `mm-sim schema`.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {}

/// The schema as the committed file holds it: pretty JSON and a final newline.
///
/// # Errors
/// A message if the JSON cannot be written.
pub fn schema_text(registry: &Registry) -> Result<String, CliError> {
    let mut text = serde_json::to_string_pretty(&registry.scenario_schema())
        .map_err(|e| CliError::new(format!("cannot write the schema: {e}")))?;
    text.push('\n');
    Ok(text)
}

/// Runs `mm-sim schema`.
///
/// # Errors
/// As [`schema_text`].
pub fn run(_: &SchemaArgs, registry: &Registry) -> Result<(), CliError> {
    print!("{}", schema_text(registry)?);
    Ok(())
}
