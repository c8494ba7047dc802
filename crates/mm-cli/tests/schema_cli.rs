//! `mm-sim schema` prints the scenario schema of its registry; `docs/scenario.schema.json`
//! is that output for the shipped kinds and the block tables of `docs/scenarios.md` are
//! rendered from it (regenerate both with `cargo run -p mm-cli --example regenerate`), and
//! every shipped scenario
//! names it in a `#:schema` first line, which TOML editors (Taplo / Even Better TOML) read
//! for completion and validation.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn schema_output() -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .arg("schema")
        .output()
        .expect("mm-sim runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_committed_schema_is_the_output_of_mm_sim_schema() {
    let printed = schema_output();
    let committed = std::fs::read_to_string(root().join("docs/scenario.schema.json")).unwrap();
    assert!(
        printed == committed,
        "docs/scenario.schema.json is stale: run `cargo run -p mm-cli --example regenerate`"
    );
    let v: serde_json::Value = serde_json::from_str(&printed).unwrap();
    assert_eq!(
        v["$schema"],
        "https://json-schema.org/draft/2020-12/schema",
        "{}",
        &printed[..200]
    );
}

fn toml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            toml_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml") {
            out.push(p);
        }
    }
}

#[test]
fn every_shipped_scenario_names_the_schema_in_its_first_line() {
    let mut files = Vec::new();
    toml_files(&root().join("scenarios"), &mut files);
    assert!(files.len() >= 30);
    let schema = std::fs::canonicalize(root().join("docs/scenario.schema.json")).unwrap();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let first = text.lines().next().unwrap_or("");
        let rel = first
            .strip_prefix("#:schema ")
            .unwrap_or_else(|| panic!("{}: first line `{first}`", f.display()));
        let target = std::fs::canonicalize(f.parent().unwrap().join(rel.trim()))
            .unwrap_or_else(|e| panic!("{}: {rel}: {e}", f.display()));
        assert_eq!(target, schema, "{}", f.display());
    }
}

#[test]
fn the_block_tables_of_the_scenario_docs_are_rendered_from_the_schema() {
    let path = root().join("docs/scenarios.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let schema = mm_sim::registry::Registry::builtin().scenario_schema();
    let rendered =
        mm_cli::render::with_tables(&doc, &schema, &mm_cli::render::shipped_default).unwrap();
    assert!(
        rendered == doc,
        "docs/scenarios.md's block tables are stale: run `cargo run -p mm-cli --example regenerate`"
    );
    for key in mm_sim::registry::Registry::FAMILY_KEYS {
        assert!(
            doc.contains(&mm_cli::render::begin_marker(key)),
            "docs/scenarios.md has no generated table of [{key}]"
        );
    }
}

#[test]
fn the_python_block_overloads_are_rendered_from_the_schema() {
    let path = root().join("crates/mm-py/python/mm/blocks.py");
    let text = std::fs::read_to_string(&path).unwrap();
    let schema = mm_sim::registry::Registry::builtin().scenario_schema();
    let rendered = mm_cli::render::with_python_overloads(&text, &schema).unwrap();
    assert!(
        rendered == text,
        "crates/mm-py/python/mm/blocks.py's overloads are stale: run `cargo run -p mm-cli --example regenerate`"
    );
    for key in mm_sim::registry::Registry::FAMILY_KEYS {
        assert!(
            text.contains(&mm_cli::render::python_begin_marker(key)),
            "blocks.py has no generated overloads of [{key}]"
        );
    }
}
