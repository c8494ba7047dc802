//! Every block kind is selectable, documented and shipped: the kinds listed in
//! `docs/scenarios.md`, the kinds the scenario parser accepts and the kinds the shipped
//! scenarios use are the same sets; and every shipped scenario builds and runs.

use mm_sim::registry::Registry;
use mm_sim::run::Simulation;
use mm_sim::scenario;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// (heading in docs/scenarios.md, dotted table, default kind when the table is absent).
const BLOCKS: [(&str, &str, Option<&str>); 6] = [
    ("## `[plant]`", "plant", Some("dynamic")),
    ("### `[controller.resolver]`", "controller.resolver", None),
    (
        "### `[controller.observer]`",
        "controller.observer",
        Some("none"),
    ),
    (
        "### `[controller.force_law]`",
        "controller.force_law",
        Some("none"),
    ),
    (
        "### `[controller.composer]`",
        "controller.composer",
        Some("parallel"),
    ),
    ("### `[controller.motion]`", "controller.motion", None),
];

/// The kinds of the first table after `heading`: rows whose first cell is `` `"kind"` ``.
fn documented(doc: &str, heading: &str) -> BTreeSet<String> {
    let start = doc
        .find(heading)
        .unwrap_or_else(|| panic!("{heading} missing in docs/scenarios.md"));
    let mut kinds = BTreeSet::new();
    let mut in_table = false;
    for line in doc[start..].lines().skip(1) {
        if line.starts_with('#') {
            break;
        }
        if line.starts_with('|') {
            in_table = true;
            if let Some(rest) = line.strip_prefix("| `\"") {
                kinds.insert(rest.split('"').next().unwrap().to_string());
            }
        } else if in_table {
            break;
        }
    }
    kinds
}

const MINIMAL: &str = r#"
description = "kinds"
model = "planar3"
duration = 1.0
[initial]
q = [1.2, -1.5, 3.4]
[trajectory]
kind = "circle"
center = [8.0, 2.0, 0.0]
radius = 0.5
period = 10.0
[controller.resolver]
kind = "analytic"
[controller.motion]
kind = "inverse_dynamics"
"#;

/// The kinds the parser accepts in `table`, from its message for an unknown kind (which
/// must list exactly the kinds of the registry the parse used).
fn accepted(table: &str) -> BTreeSet<String> {
    let text = if MINIMAL.contains(&format!("[{table}]\nkind")) {
        MINIMAL.replace(
            &format!("[{table}]\nkind = \""),
            &format!("[{table}]\nkind = \"no_such_kind\"\nx = \""),
        )
    } else {
        format!("{MINIMAL}\n[{table}]\nkind = \"no_such_kind\"\n")
    };
    let e = scenario::parse("kinds.toml", &text)
        .unwrap_err()
        .to_string();
    // "unknown kind `no_such_kind`, expected one of `a`, `b`, …[; did you mean `a`?]"
    let list = e
        .split("unknown kind `no_such_kind`, expected one of ")
        .nth(1)
        .unwrap_or_else(|| panic!("{table}: {e}"));
    let list = list
        .split(';')
        .next()
        .unwrap()
        .split(" (key `")
        .next()
        .unwrap();
    let parsed: BTreeSet<String> = list
        .split('`')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, k)| k.to_string())
        .collect();
    let registered: BTreeSet<String> = Registry::builtin()
        .kinds_of(table)
        .unwrap()
        .into_iter()
        .map(str::to_string)
        .collect();
    assert_eq!(
        parsed, registered,
        "{table}: the message lists the registry's kinds"
    );
    parsed
}

fn kind_at<'a>(v: &'a toml::Value, dotted: &str) -> Option<&'a toml::Value> {
    dotted.split('.').try_fold(v, |v, k| v.get(k))
}

/// The kinds the shipped scenarios use in `table` (the inner law of a hybrid counts).
fn shipped(table: &str, default: Option<&str>) -> BTreeSet<String> {
    let mut kinds = BTreeSet::new();
    for f in scenario::files_in(&root().join("scenarios")).unwrap() {
        let v: toml::Value = toml::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        let t = kind_at(&v, table);
        match t.and_then(|t| t.get("kind")).and_then(|k| k.as_str()) {
            Some(k) => {
                kinds.insert(k.to_string());
            }
            None => {
                kinds.extend(default.map(str::to_string));
            }
        }
        if let Some(inner) = t
            .and_then(|t| t.get("inner"))
            .and_then(|i| i.get("kind"))
            .and_then(|k| k.as_str())
        {
            kinds.insert(inner.to_string());
        }
    }
    kinds
}

#[test]
fn documented_accepted_and_shipped_block_kinds_are_the_same_sets() {
    let doc = std::fs::read_to_string(root().join("docs/scenarios.md")).unwrap();
    for (heading, table, default) in BLOCKS {
        let d = documented(&doc, heading);
        let a = accepted(table);
        let s = shipped(table, default);
        assert!(d.len() >= 2, "{table}: {d:?}");
        assert_eq!(d, a, "{table}: documented vs accepted by the parser");
        assert_eq!(d, s, "{table}: documented vs used by a shipped scenario");
    }
}

#[test]
fn every_model_has_a_shipped_scenario() {
    let mut models = BTreeSet::new();
    for f in scenario::files_in(&root().join("scenarios")).unwrap() {
        let v: toml::Value = toml::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        models.insert(v["model"].as_str().unwrap().to_string());
    }
    let expected: BTreeSet<String> = ["planar3", "spatial6", "ridgeback_ur10", "urdf"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(models, expected);
}

#[test]
fn every_shipped_scenario_builds_and_runs_briefly_with_finite_output() {
    let files = scenario::files_in(&root().join("scenarios")).unwrap();
    assert!(files.len() >= 29, "{}", files.len());
    for f in files {
        let mut loaded = scenario::load(&f).unwrap_or_else(|e| panic!("{e}"));
        let dt = loaded.scenario.control_dt;
        loaded.scenario.duration = loaded.scenario.duration.min(25.0 * dt);
        let mut sim = Simulation::build(&loaded).unwrap_or_else(|e| panic!("{e}"));
        let trace = sim.run(&mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
        let s = mm_sim::output::summary::Summary::of("brief", &trace);
        assert_eq!(s.nan_steps, 0, "{}", f.display());
        assert!(s.ee_max_error_free_m.is_finite(), "{}", f.display());
        assert!(trace.len() >= 25, "{}", f.display());
    }
}

#[test]
fn the_readme_scenario_snippet_is_a_valid_scenario() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme.find("```toml\n").expect("a toml snippet") + 8;
    let len = readme[start..].find("```").unwrap();
    let s =
        scenario::parse("README.md", &readme[start..start + len]).unwrap_or_else(|e| panic!("{e}"));
    let loaded = scenario::LoadedScenario {
        path: root().join("README.md"),
        scenario: s,
        source: None,
        registry: Registry::builtin(),
    };
    Simulation::build(&loaded).unwrap_or_else(|e| panic!("{e}"));
}
