//! Packaging hygiene of the workspace: every dependency a crate declares is used by the code
//! that may use it (`[dependencies]` by `src/`, `[dev-dependencies]` by `src/`, `tests/`,
//! `benches/` and examples), path dependencies carry a version, and no manifest names a
//! placeholder repository.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() && p.file_name().is_some_and(|n| n != "target") {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

fn uses(code: &str, dep: &str) -> bool {
    let id = dep.replace('-', "_");
    code.contains(&format!("{id}::"))
        || code.contains(&format!("use {id}"))
        || code.contains(&format!("{id}!"))
}

fn crate_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.push(root().join("examples"));
    for e in std::fs::read_dir(root().join("tests/downstream"))
        .unwrap()
        .flatten()
    {
        if e.path().join("Cargo.toml").is_file() {
            dirs.push(e.path());
        }
    }
    dirs
}

#[test]
fn no_crate_declares_a_dependency_it_does_not_use() {
    let mut unused = Vec::new();
    for dir in crate_dirs() {
        let manifest: toml::Value =
            toml::from_str(&std::fs::read_to_string(dir.join("Cargo.toml")).unwrap()).unwrap();
        let name = manifest["package"]["name"].as_str().unwrap().to_string();
        let mut src = Vec::new();
        rust_files(&dir.join("src"), &mut src);
        // A binary-only or example crate keeps its sources beside the manifest.
        if dir.ends_with("examples") {
            rust_files(&dir, &mut src);
        }
        let mut all = src.clone();
        for sub in ["tests", "benches", "examples"] {
            rust_files(&dir.join(sub), &mut all);
        }
        let read = |files: &[PathBuf]| -> String {
            files
                .iter()
                .map(|f| std::fs::read_to_string(f).unwrap())
                .collect::<Vec<_>>()
                .join("\n")
        };
        let (src_code, all_code) = (read(&src), read(&all));
        for (table, code) in [("dependencies", &src_code), ("dev-dependencies", &all_code)] {
            let Some(deps) = manifest.get(table).and_then(|d| d.as_table()) else {
                continue;
            };
            for dep in deps.keys() {
                // A crate's dev-dependency on itself (to enable its test features).
                if *dep == name {
                    continue;
                }
                if !uses(code, dep) {
                    unused.push(format!("{name} [{table}] {dep}"));
                }
            }
        }
    }
    assert!(unused.is_empty(), "declared but unused: {unused:#?}");
}

#[test]
fn path_dependencies_carry_versions_and_no_placeholder_repository() {
    let text = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let ws: toml::Value = toml::from_str(&text).unwrap();
    for (name, dep) in ws["workspace"]["dependencies"].as_table().unwrap() {
        if dep.get("path").is_some() {
            assert!(
                dep.get("version").is_some(),
                "{name} has a path but no version"
            );
        }
    }
    for dir in crate_dirs() {
        let m = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        assert!(!m.contains("example.invalid"), "{}", dir.display());
    }
    assert!(!text.contains("example.invalid"));
}
