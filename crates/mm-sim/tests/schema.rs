//! The JSON Schema of scenario files (`Registry::scenario_schema`, printed by
//! `mm-sim schema`), checked with an independent validator (the `jsonschema` crate): it
//! accepts every shipped scenario, and it rejects the schema-level cases of the known-bad
//! corpus (`tests/corpus/*.toml` with a `# schema: rejects` line: types, unknown keys,
//! unknown kinds, per-field ranges) at the same dotted key that `mm-sim check` names. The
//! corpus' file-system and cross-table cases stay `check`'s.

use mm_sim::registry::Registry;
use mm_sim::scenario;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn validator(registry: &Registry) -> jsonschema::Validator {
    jsonschema::validator_for(&registry.scenario_schema()).expect("a valid JSON Schema")
}

fn json_of(text: &str) -> serde_json::Value {
    let v: toml::Value = toml::from_str(text).unwrap();
    serde_json::to_value(v).unwrap()
}

/// The dotted keys (`walls[0].normal[0]`, `controller.force_law.bogus`) of the schema's
/// errors for `instance`.
fn error_keys(v: &jsonschema::Validator, instance: &serde_json::Value) -> Vec<String> {
    v.iter_errors(instance)
        .map(|e| {
            let mut key = String::new();
            for seg in e.instance_path().as_str().split('/').skip(1) {
                let seg = seg.replace("~1", "/").replace("~0", "~");
                if seg.parse::<usize>().is_ok() {
                    key.push_str(&format!("[{seg}]"));
                } else {
                    if !key.is_empty() {
                        key.push('.');
                    }
                    key.push_str(&seg);
                }
            }
            let push = |key: &str, name: &str| {
                if key.is_empty() {
                    name.to_string()
                } else {
                    format!("{key}.{name}")
                }
            };
            match e.kind() {
                jsonschema::error::ValidationErrorKind::AdditionalProperties { unexpected } => {
                    push(&key, &unexpected.join(","))
                }
                jsonschema::error::ValidationErrorKind::Required { property } => {
                    push(&key, property.as_str().unwrap_or("?"))
                }
                _ => key,
            }
        })
        .collect()
}

#[test]
fn the_schema_accepts_every_shipped_scenario() {
    let v = validator(&Registry::builtin());
    let files = scenario::files_in(&root().join("scenarios")).unwrap();
    assert!(files.len() >= 30, "{}", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let keys = error_keys(&v, &json_of(&text));
        assert!(keys.is_empty(), "{}: {keys:?}", f.display());
    }
}

#[test]
fn the_schema_rejects_the_schema_level_corpus_at_the_key_check_names() {
    let v = validator(&Registry::builtin());
    let dir = root().join("crates/mm-sim/tests/corpus");
    let mut schema_cases = 0;
    for f in scenario::files_in(&dir).unwrap() {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap()
            .trim()
            .to_string();
        let schema_level = text.lines().any(|l| l.trim() == "# schema: rejects");
        let check = scenario::load(&f)
            .map(|_| String::new())
            .unwrap_or_else(|e| e.to_string());
        let keys = error_keys(&v, &json_of(&text));
        if schema_level {
            schema_cases += 1;
            assert!(
                keys.iter()
                    .any(|k| k.contains(&expect) || expect.contains(k.as_str())),
                "{}: schema errors at {keys:?}, check expects `{expect}`",
                f.display()
            );
            // The same key as check (which may also stop at build time: then it is a range
            // the schema knows earlier).
            if !check.is_empty() {
                assert!(check.contains(&expect), "{}: {check}", f.display());
            }
        }
    }
    assert!(schema_cases >= 12, "{schema_cases}");
}

#[test]
fn unknown_kinds_and_mistyped_keys_inside_a_kind_are_named() {
    let v = validator(&Registry::builtin());
    let base =
        std::fs::read_to_string(root().join("scenarios/blocks/admittance_wall.toml")).unwrap();
    let unknown = base.replace("kind = \"admittance\"", "kind = \"admitance\"");
    assert_eq!(
        error_keys(&v, &json_of(&unknown)),
        ["controller.force_law.kind"]
    );
    let typed = base.replace("k_v = 100.0", "k_v = \"100\"");
    assert!(error_keys(&v, &json_of(&typed)).contains(&"controller.force_law.k_v".to_string()));
    let missing = base.replace("k_v = 100.0", "");
    assert!(error_keys(&v, &json_of(&missing)).contains(&"controller.force_law.k_v".to_string()));
    let extra = base.replace("k_v = 100.0", "k_v = 100.0\nk_w = 1.0");
    assert!(error_keys(&v, &json_of(&extra)).contains(&"controller.force_law.k_w".to_string()));
    // A nested kind (`hybrid.inner`) goes through the same rules.
    let nested = base.replace(
        "kind = \"admittance\"\nk_a = 1.0          # N·s²/m\nk_v = 100.0        # N·s/m\nk_s = 500.0        # N/m",
        "kind = \"hybrid\"\nselection = [true, false, false]\ninner = { kind = \"pi_decy\", k_p = 0.0, k_i = 0.01 }",
    );
    assert_eq!(
        error_keys(&v, &json_of(&nested)),
        ["controller.force_law.inner.kind"]
    );
    // Every number within ±1e12, as the parser's bound.
    let huge = base.replace("duration = 30.0", "duration = 1e13");
    assert_eq!(error_keys(&v, &json_of(&huge)), ["duration"]);
}

#[test]
fn the_schema_lists_exactly_the_kinds_of_its_registry() {
    let schema = Registry::builtin().scenario_schema();
    let text = schema.to_string();
    for key in Registry::FAMILY_KEYS {
        for kind in Registry::builtin().kinds_of(key).unwrap() {
            assert!(
                text.contains(&format!("{{\"const\":\"{kind}\"}}")),
                "{key}: {kind}"
            );
        }
    }
    assert!(!text.contains("leaky_integral"));
}
