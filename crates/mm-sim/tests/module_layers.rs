//! The modules of `mm-sim` form layers: no module reaches, through `crate::` paths in its
//! code, a module that reaches it back. From the bottom: `error` and `config` (the value
//! types of scenario files), `models` (the built model), `registry` (the block contract and
//! its [`BuildCtx`](mm_sim::registry::BuildCtx)), `blocks` (the shipped kinds), `scenario`
//! (the file), `trace` (rows and the recorder), `run` (the loop), `output` (the sinks and a
//! run's folder), `sweep`. Comments, doc links and `#[cfg(test)]` modules are not code.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a source file belongs to (`lib` for `lib.rs`).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// The code of `text`: line comments removed, cut at the first `#[cfg(test)]`.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap();
    text.lines()
        .map(|l| match l.find("//") {
            // `"//"` inside a string literal would be cut too: harmless here (the rest of
            // such a line names no module path in this crate's sources).
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

fn first_ident(s: &str) -> Option<String> {
    let name: String = s
        .trim_start()
        .chars()
        .take_while(|&c| is_ident(c))
        .collect();
    (!name.is_empty()).then_some(name)
}

/// The top-level modules `code` names after `crate::` (also inside `crate::{a, b::c}`).
fn referenced(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        if i > 0 && is_ident(code[..i].chars().next_back().unwrap()) {
            continue; // `mm_crate::` and the like
        }
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // The entries at depth 0 of the group, each named by its first identifier.
            let mut depth = 0;
            let mut entry = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.extend(first_ident(&entry));
                        entry.clear();
                        continue;
                    }
                    _ => {}
                }
                entry.push(c);
            }
            out.extend(first_ident(&entry));
        } else {
            let name: String = rest.chars().take_while(|&c| is_ident(c)).collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
    }
    out
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(&src, f)).collect();
    for f in &files {
        let m = module_of(&src, f);
        if m == "lib" {
            continue; // the crate root declares and re-exports every module
        }
        let code = code_of(&std::fs::read_to_string(f).unwrap());
        let deps = g.entry(m.clone()).or_default();
        for r in referenced(&code) {
            if r != m && modules.contains(&r) {
                deps.insert(r);
            }
        }
    }
    g
}

/// A cycle through `start`, if any (depth-first search).
fn cycle_from(g: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    fn walk(
        g: &BTreeMap<String, BTreeSet<String>>,
        start: &str,
        at: &str,
        path: &mut Vec<String>,
        seen: &mut BTreeSet<String>,
    ) -> bool {
        for next in g.get(at).into_iter().flatten() {
            if next == start {
                path.push(next.clone());
                return true;
            }
            if seen.insert(next.clone()) {
                path.push(next.clone());
                if walk(g, start, next, path, seen) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start.to_string()];
    walk(g, start, start, &mut path, &mut BTreeSet::new()).then_some(path)
}

#[test]
fn no_module_of_the_simulator_reaches_itself_through_crate_paths() {
    let g = graph();
    // The scan sees the crate: the loop's module reads the trace, the outputs read the loop.
    assert!(g["run"].contains("trace"), "{g:?}");
    assert!(g["output"].contains("run"), "{g:?}");
    for m in g.keys() {
        if let Some(c) = cycle_from(&g, m) {
            panic!("import cycle: {}", c.join(" -> "));
        }
    }
}

#[test]
fn the_loop_imports_no_output_and_the_registry_no_shipped_block() {
    let g = graph();
    assert!(
        !g["run"].contains("output"),
        "run -> output: {:?}",
        g["run"]
    );
    assert!(
        !g["trace"].contains("output"),
        "trace -> output: {:?}",
        g["trace"]
    );
    for low in ["registry", "models", "config", "error"] {
        for high in ["blocks", "scenario", "run", "output", "sweep"] {
            assert!(!g[low].contains(high), "{low} -> {high}: {:?}", g[low]);
        }
    }
}

#[test]
fn the_scan_finds_names_in_groups_and_skips_comments() {
    let code = code_of(
        "use crate::{a::X, b, c::{d, e}};\n// crate::commented\nfn f() { crate::g::h(); }\n#[cfg(test)]\nmod t { use crate::z; }",
    );
    let names: Vec<String> = referenced(&code).into_iter().collect();
    assert_eq!(names, ["a", "b", "c", "g"]);
    let mut g = BTreeMap::new();
    g.insert("x".to_string(), BTreeSet::from(["y".to_string()]));
    g.insert("y".to_string(), BTreeSet::from(["x".to_string()]));
    assert_eq!(cycle_from(&g, "x").unwrap(), ["x", "y", "x"]);
}
