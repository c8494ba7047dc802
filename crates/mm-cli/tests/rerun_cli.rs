//! `mm-sim run … --rerun`: with the cargo feature `rerun`, every run folder gets a non-empty
//! `recording.rrd` and the other outputs stay the same bytes; without the feature, the flag
//! is a clear error (exit code 2, one line naming the feature) and nothing is run.
//! `scripts/test_rerun.sh` runs this file with `--features rerun`; the recording's content
//! is checked against `trajectory.csv` by `tests/rerun/test_rrd.py` (Rerun's Python SDK).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mm_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args(args)
        .output()
        .expect("mm-sim runs")
}

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mm_sim_rerun_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of a shipped scenario shortened to `d` s, in `dir`.
fn short_copy(name: &str, dir: &Path, d: f64) -> PathBuf {
    let text = std::fs::read_to_string(scenarios().join(format!("{name}.toml"))).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("duration = ") {
            out.push_str(&format!("duration = {d}\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, out).unwrap();
    p
}

#[cfg(feature = "rerun")]
#[test]
fn rerun_flag_adds_a_nonempty_recording_and_leaves_the_csv_unchanged() {
    for (name, d) in [
        ("ridgeback_ur10_wall_dynamic", 0.5),
        ("fig5_13_wall_block", 1.0),
    ] {
        let dir = tmp(name);
        let file = short_copy(name, &dir, d);
        let (with, without) = (dir.join("with"), dir.join("without"));
        let f = file.to_str().unwrap();
        let out = mm_sim(&["run", f, "--out", with.to_str().unwrap(), "--rerun"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let out = mm_sim(&["run", f, "--out", without.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let rrd = with.join(name).join("recording.rrd");
        let bytes = std::fs::read(&rrd).unwrap_or_else(|e| panic!("{}: {e}", rrd.display()));
        // Far more than a header: every step's end-effector, force and time series.
        let steps = (d / if name.starts_with("ridgeback") {
            0.002
        } else {
            0.01
        }) as usize;
        assert!(
            bytes.len() > 20 * steps,
            "{}: {} bytes",
            rrd.display(),
            bytes.len()
        );
        // Rerun's file magic: the bytes `RRF` and the format version.
        assert_eq!(&bytes[..3], b"RRF", "{}", rrd.display());
        assert!(!without.join(name).join("recording.rrd").exists());
        let csv = |root: &Path| std::fs::read(root.join(name).join("trajectory.csv")).unwrap();
        assert_eq!(
            csv(&with),
            csv(&without),
            "{name}: trajectory.csv differs with --rerun"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[cfg(not(feature = "rerun"))]
#[test]
fn rerun_flag_without_the_feature_is_one_line_naming_the_feature_and_runs_nothing() {
    let dir = tmp("no_feature");
    let file = short_copy("fig5_13_wall_block", &dir, 0.1);
    let out_dir = dir.join("out");
    let out = mm_sim(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--rerun",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    assert!(
        err.contains("--rerun") && err.contains("--features rerun"),
        "{err}"
    );
    assert!(!out_dir.join("fig5_13_wall_block").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
