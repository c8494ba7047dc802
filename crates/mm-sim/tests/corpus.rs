//! The committed corpus of known-bad scenarios (`tests/corpus/*.toml`, one case a file,
//! named after it): each starts with `# expect: KEY` and must be rejected by `check`
//! (parse + build) with a one-line message naming the file and KEY — never a hang, a panic
//! or a run.

use mm_sim::run::Simulation;
use mm_sim::scenario;
use std::path::Path;

#[test]
fn every_corpus_case_is_rejected_naming_its_key() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let files = scenario::files_in(&dir).unwrap();
    assert!(files.len() >= 19, "{}", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let key = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: no `# expect:` line", f.display()))
            .trim()
            .to_string();
        let started = std::time::Instant::now();
        let msg = match scenario::load(&f) {
            Err(e) => e.to_string(),
            Ok(l) => match Simulation::build(&l) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("{}: accepted", f.display()),
            },
        };
        assert!(
            started.elapsed().as_secs_f64() < 5.0,
            "{}: slow",
            f.display()
        );
        assert!(msg.starts_with(&f.display().to_string()), "{msg}");
        assert!(
            msg.contains(&key),
            "{}: expected `{key}` in: {msg}",
            f.display()
        );
        assert_eq!(msg.lines().count(), 1, "{msg}");
    }
}
