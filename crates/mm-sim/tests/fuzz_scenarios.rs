//! Fuzzing the scenario schema with structured bad input: every shipped scenario
//! (`scenarios/**/*.toml`), mutated one key at a time (deleted keys, NaN / ±inf / 1e308 /
//! −1 / 0 / 1e-300 numbers, wrong types, extra and missing array entries, unknown keys in
//! every table, huge strings, NUL bytes and odd names), fed to `scenario::parse`,
//! `Simulation::build` and a run of at most [`STEPS`] control steps.
//!
//! Laws: nothing panics; a rejection is one line that starts with the file and names the
//! key (the dotted key of a range error is the edited key, a table that holds it, or a
//! key the edited one is checked against; a syntax or schema error points at the edited
//! key's line or names the key); an accepted scenario runs to a trace of finite numbers, or
//! stops with a one-line error that names the run.

use mm_sim::run::Simulation;
use mm_sim::scenario::{self, LoadedScenario, ScenarioError};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use toml::{Table, Value};

/// Control steps run of an accepted scenario.
const STEPS: f64 = 20.0;

/// Keys checked against each other (a range error of one may name another).
const COUPLED: [&[&str]; 2] = [
    &["duration", "control_dt", "physics_dt", "sensor.rate_hz"],
    &[
        "plant.kind",
        "controller.motion.kind",
        "controller.composer.kind",
    ],
];

/// The shipped scenarios: (path, parsed table).
fn shipped() -> &'static [(PathBuf, Table)] {
    static S: OnceLock<Vec<(PathBuf, Table)>> = OnceLock::new();
    S.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let files = scenario::files_in(&dir).expect("scenarios folder");
        assert!(files.len() > 20, "{} scenarios", files.len());
        files
            .into_iter()
            .map(|p| {
                let text = std::fs::read_to_string(&p).unwrap();
                let t: Table = toml::from_str(&text).unwrap();
                (p, t)
            })
            .collect()
    })
}

/// One step of a path into a TOML document.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    At(usize),
}

type KeyPath = Vec<Seg>;

/// The dotted key of a path, as the scenario errors write it (`walls[0].normal`).
fn dotted(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::At(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// The last key of a path (the key whose line holds an edited array entry).
fn leaf_key(path: &[Seg]) -> Option<&str> {
    path.iter().rev().find_map(|s| match s {
        Seg::Key(k) => Some(k.as_str()),
        Seg::At(_) => None,
    })
}

/// Every value path (tables, arrays and leaves) of a document, parents first.
fn paths(v: &Value, prefix: &mut KeyPath, out: &mut Vec<KeyPath>) {
    out.push(prefix.clone());
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Seg::Key(k.clone()));
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Seg::At(i));
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut cur = v;
    for seg in path {
        cur = match (seg, cur) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Seg::At(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// What to do at the picked path.
#[derive(Debug, Clone)]
enum Edit {
    /// Remove the key or array entry.
    Delete,
    /// Replace by a number.
    Number(f64),
    /// Replace by a value of another type.
    Retype(Value),
    /// Append an entry to an array (a copy of its last entry, or 0).
    Append,
    /// Remove the last entry of an array.
    Shorten,
    /// Add an unknown key to a table (or, for a leaf, to the table that holds it).
    Unknown(String),
    /// Replace by a long string.
    Huge(usize),
    /// Set the top-level `name`.
    Name(String),
}

fn edit() -> impl Strategy<Value = Edit> {
    let number = prop_oneof![
        prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e308,
            -1e308,
            1e200,
            1e20,
            -1.0,
            0.0,
            -0.0,
            1e-300,
            5e-324,
            0.5,
            3.0,
        ]),
        any::<f64>(),
    ];
    let retype = prop_oneof![
        Just(Value::String("x".into())),
        Just(Value::String(String::new())),
        Just(Value::Boolean(true)),
        Just(Value::Integer(1)),
        Just(Value::Integer(-1)),
        Just(Value::Integer(i64::MAX)),
        Just(Value::Array(vec![])),
        Just(Value::Array(vec![Value::Float(1.0); 4])),
        Just(Value::Table(Table::new())),
    ];
    let name = prop_oneof![
        Just(String::new()),
        Just("a\0b".to_string()),
        Just("x".repeat(300)),
        Just("../escape".to_string()),
        Just("a/b".to_string()),
        Just(".hidden".to_string()),
        Just("ok_name-1.2".to_string()),
        "[ -~]{1,20}",
        "\\PC{1,10}",
    ];
    prop_oneof![
        3 => Just(Edit::Delete),
        6 => number.prop_map(Edit::Number),
        3 => retype.prop_map(Edit::Retype),
        2 => Just(Edit::Append),
        1 => Just(Edit::Shorten),
        2 => "[a-z_]{1,10}".prop_map(Edit::Unknown),
        1 => prop::sample::select(vec![300usize, 100_000]).prop_map(Edit::Huge),
        1 => name.prop_map(Edit::Name),
    ]
}

/// Applies `e` at `path` (the root for `Name`); returns the path it changed.
fn apply(doc: &mut Value, path: &KeyPath, e: &Edit) -> KeyPath {
    let parent_of = |p: &KeyPath| p[..p.len().saturating_sub(1)].to_vec();
    match e {
        Edit::Delete => {
            if let Some(last) = path.last() {
                if let Some(parent) = get_mut(doc, &parent_of(path)) {
                    match (last, parent) {
                        (Seg::Key(k), Value::Table(t)) => {
                            t.remove(k);
                        }
                        (Seg::At(i), Value::Array(a)) => {
                            a.remove(*i);
                        }
                        _ => {}
                    }
                }
            }
            path.clone()
        }
        Edit::Number(x) => {
            if let Some(v) = get_mut(doc, path) {
                *v = Value::Float(*x);
            }
            path.clone()
        }
        Edit::Retype(x) => {
            if let Some(v) = get_mut(doc, path) {
                *v = x.clone();
            }
            path.clone()
        }
        Edit::Append | Edit::Shorten => {
            if let Some(Value::Array(a)) = get_mut(doc, path) {
                if matches!(e, Edit::Append) {
                    let extra = a.last().cloned().unwrap_or(Value::Float(0.0));
                    a.push(extra);
                } else {
                    a.pop();
                }
            }
            path.clone()
        }
        Edit::Unknown(key) => {
            let mut table = path.clone();
            while !matches!(get_mut(doc, &table), Some(Value::Table(_))) && !table.is_empty() {
                table.pop();
            }
            if let Some(Value::Table(t)) = get_mut(doc, &table) {
                if !t.contains_key(key) {
                    t.insert(key.clone(), Value::Float(1.0));
                }
            }
            table.push(Seg::Key(key.clone()));
            table
        }
        Edit::Huge(n) => {
            if let Some(v) = get_mut(doc, path) {
                *v = Value::String("y".repeat(*n));
            }
            path.clone()
        }
        Edit::Name(name) => {
            if let Value::Table(t) = doc {
                t.insert("name".into(), Value::String(name.clone()));
            }
            vec![Seg::Key("name".into())]
        }
    }
}

/// Whether the dotted key `blamed` names the edit at `edited`: the same key, a table that
/// holds it, a key inside it, or a key it is checked against.
fn names_edit(blamed: &str, edited: &str) -> bool {
    let within = |a: &str, b: &str| {
        a == b || a.starts_with(&format!("{b}.")) || a.starts_with(&format!("{b}["))
    };
    within(blamed, edited)
        || within(edited, blamed)
        || COUPLED.iter().any(|g| {
            g.contains(&blamed) && g.iter().any(|k| within(edited, k) || within(k, edited))
        })
}

/// The rejection law for an error of parsing or building.
fn check_rejection(
    file: &str,
    text: &str,
    edited: &KeyPath,
    e: &ScenarioError,
) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert!(!msg.contains('\n'), "more than one line: {msg:?}");
    prop_assert!(msg.starts_with(&format!("{file}:")), "no file: {msg}");
    let key = dotted(edited);
    match e {
        ScenarioError::Parse { line, message, .. } => {
            let lines: Vec<&str> = text.lines().collect();
            prop_assert!(
                *line >= 1 && *line <= lines.len().max(1),
                "line {line} outside the file: {msg}"
            );
            let at = lines.get(line - 1).copied().unwrap_or("");
            let leaf = leaf_key(edited).unwrap_or("");
            let header = |l: &str| l.trim_start().starts_with('[');
            // The edited key's own line, a key named in the message, or the header of the
            // table the edited key is in (missing keys, wrong table contents).
            let ok = at.contains(leaf)
                || message.contains(&format!("`{leaf}`"))
                || (header(at)
                    && edited
                        .iter()
                        .any(|s| matches!(s, Seg::Key(k) if at.contains(k.as_str()))))
                || (header(at) && edited.is_empty());
            prop_assert!(ok, "`{key}` edited, but line {line} is {at:?}: {msg}");
        }
        ScenarioError::Invalid { key: blamed, .. } | ScenarioError::Model { key: blamed, .. } => {
            prop_assert!(
                names_edit(blamed, &key),
                "`{key}` edited, but the error names `{blamed}`: {msg}"
            );
        }
        ScenarioError::Io { .. } => {
            prop_assert!(
                key.ends_with("file"),
                "`{key}` edited, but a file error: {msg}"
            );
        }
        // A value that builds but makes the run fail should have been rejected by name.
        ScenarioError::Run { .. } => {
            prop_assert!(false, "`{key}` edited, but the run failed: {msg}");
        }
        // Nothing here sets a cancel flag.
        ScenarioError::Cancelled { .. } => {
            prop_assert!(false, "`{key}` edited, but the run was cancelled: {msg}");
        }
    }
    Ok(())
}

/// Shortens a parsed scenario to at most [`STEPS`] control steps.
fn shortened(path: &Path, mut s: scenario::Scenario) -> LoadedScenario {
    s.duration = s.duration.min(STEPS * s.control_dt);
    LoadedScenario {
        path: path.to_path_buf(),
        scenario: s,
        source: None,
        registry: mm_sim::registry::Registry::builtin(),
    }
}

/// The acceptance law: a short run gives a finite trace, or a one-line run-time error.
fn check_run(sim: &mut Simulation) -> Result<(), TestCaseError> {
    match sim.run(&mut |_| {}) {
        Ok(trace) => {
            prop_assert!(!trace.is_empty(), "no rows");
            for k in 0..trace.len() {
                let row = trace.row(k);
                if let Some(c) = row.iter().position(|x| !x.is_finite()) {
                    let name = trace.columns("u")[c].clone();
                    return Err(TestCaseError::fail(format!(
                        "row {k} column {name} = {}",
                        row[c]
                    )));
                }
            }
        }
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.contains('\n'), "more than one line: {msg:?}");
            prop_assert!(
                msg.contains(": run") || msg.contains(" at t = "),
                "a run error that names neither the run nor its time: {msg}"
            );
        }
    }
    Ok(())
}

/// Mutates shipped scenario `which` at path index `at` with `e`; checks every law.
fn fuzz_one(which: usize, at: usize, e: &Edit) -> Result<(), TestCaseError> {
    let (path, table) = &shipped()[which % shipped().len()];
    let mut doc = Value::Table(table.clone());
    let mut all = Vec::new();
    paths(&doc, &mut Vec::new(), &mut all);
    let target = all[at % all.len()].clone();
    let edited = apply(&mut doc, &target, e);
    let Ok(text) = toml::to_string(&doc) else {
        return Ok(()); // not expressible as TOML (e.g. a table inside an inline array)
    };
    let file = path.display().to_string();
    match scenario::parse(&file, &text) {
        Err(err) => check_rejection(&file, &text, &edited, &err),
        Ok(s) => match Simulation::build(&shortened(path, s)) {
            Err(err) => check_rejection(&file, &text, &edited, &err),
            Ok(mut sim) => check_run(&mut sim),
        },
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// Shipped scenarios mutated one key at a time are rejected with a message naming the
    /// key, or run to finite outputs.
    #[test]
    fn mutated_scenarios_are_rejected_by_key_or_run_finite(
        which in any::<usize>(),
        at in any::<usize>(),
        e in edit(),
    ) {
        fuzz_one(which, at, &e)?;
    }
}

#[test]
fn every_shipped_scenario_satisfies_the_acceptance_law() {
    for (path, table) in shipped() {
        let text = toml::to_string(table).unwrap();
        let file = path.display().to_string();
        let s = scenario::parse(&file, &text).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = Simulation::build(&shortened(path, s)).unwrap_or_else(|e| panic!("{e}"));
        check_run(&mut sim).unwrap_or_else(|e| panic!("{file}: {e}"));
    }
}
