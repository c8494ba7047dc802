//! Writes every rendering of the scenario schema that the repository commits, for the
//! shipped block kinds: `docs/scenario.schema.json` (`mm-sim schema`), the block-kind
//! tables of `docs/scenarios.md` and the keyword overloads of the Python classes of
//! `mm.blocks` (`crates/mm-py/python/mm/blocks.py`). Run it after adding or changing a kind:
//!
//! ```sh
//! cargo run -p mm-cli --example regenerate
//! ```
//!
//! `crates/mm-cli/tests/schema_cli.rs` fails when a committed rendering is stale.

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let registry = mm_sim::registry::Registry::builtin();
    let run = || -> Result<(), String> {
        let schema_path = root.join("docs/scenario.schema.json");
        let text = mm_cli::schema::schema_text(&registry).map_err(|e| e.to_string())?;
        std::fs::write(&schema_path, text)
            .map_err(|e| format!("{}: {e}", schema_path.display()))?;
        let doc_path = root.join("docs/scenarios.md");
        let doc = std::fs::read_to_string(&doc_path)
            .map_err(|e| format!("{}: {e}", doc_path.display()))?;
        let new = mm_cli::render::with_tables(
            &doc,
            &registry.scenario_schema(),
            &mm_cli::render::shipped_default,
        )
        .map_err(|e| format!("{}: {e}", doc_path.display()))?;
        std::fs::write(&doc_path, new).map_err(|e| format!("{}: {e}", doc_path.display()))?;
        let py_path = root.join("crates/mm-py/python/mm/blocks.py");
        let py =
            std::fs::read_to_string(&py_path).map_err(|e| format!("{}: {e}", py_path.display()))?;
        let new = mm_cli::render::with_python_overloads(&py, &registry.scenario_schema())
            .map_err(|e| format!("{}: {e}", py_path.display()))?;
        std::fs::write(&py_path, new).map_err(|e| format!("{}: {e}", py_path.display()))?;
        println!(
            "wrote docs/scenario.schema.json, docs/scenarios.md, crates/mm-py/python/mm/blocks.py"
        );
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("regenerate: {e}");
            ExitCode::from(2)
        }
    }
}
