//! `mm-sim sweep`: each row equals a single `mm-sim run` of the hand-edited file, the
//! table does not depend on the number of threads, a failing variant is a row with its
//! error, and bad arguments follow the error contract (exit code 2, one line on stderr).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mm_sim(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mm-sim"));
    c.args(args);
    if let Some(n) = threads {
        c.env("RAYON_NUM_THREADS", n);
    }
    c.output().expect("mm-sim runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mm_sim_sweep_cli_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped Fig. 5.14 scenario shortened to 3 s, with `k_i` replaced by `k_i` (if given).
fn edited_copy(dir: &Path, file: &str, k_i: Option<&str>) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5_14_kd001.toml");
    let text = std::fs::read_to_string(src).unwrap();
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("duration = ") {
            out.push_str("duration = 3.0\n");
        } else if line.starts_with("k_i = ") && k_i.is_some() {
            out.push_str(&format!("k_i = {}\n", k_i.unwrap()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out.insert_str(0, "name = \"fig5_14_short\"\n");
    let p = dir.join(file);
    std::fs::write(&p, out).unwrap();
    p
}

fn read_csv(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let mut rows = vec![r.headers().unwrap().iter().map(String::from).collect()];
    rows.extend(
        r.records()
            .map(|rec| rec.unwrap().iter().map(String::from).collect()),
    );
    rows
}

#[test]
fn each_sweep_row_equals_a_run_of_the_hand_edited_file() {
    let dir = tmp("oracle");
    let base = edited_copy(&dir, "base.toml", None);
    let out = dir.join("sweep");
    let o = mm_sim(
        &[
            "sweep",
            base.to_str().unwrap(),
            "--vary",
            "controller.force_law.k_i=0.02,0.05",
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 3);
    let header = &rows[0];
    for (row, k_i) in rows[1..].iter().zip(["0.02", "0.05"]) {
        assert_eq!(row[1], k_i);
        assert_eq!(row[3], "", "error cell of {row:?}");
        let file = edited_copy(&dir, &format!("k_i_{k_i}.toml"), Some(k_i));
        let run_out = dir.join(format!("run_{k_i}"));
        let r = mm_sim(
            &[
                "run",
                file.to_str().unwrap(),
                "--out",
                run_out.to_str().unwrap(),
            ],
            None,
        );
        assert!(r.status.success());
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(run_out.join("fig5_14_short/summary.json")).unwrap(),
        )
        .unwrap();
        for (col, cell) in header.iter().zip(row).skip(4) {
            let want = &summary[col.as_str()];
            match want {
                serde_json::Value::String(s) => assert_eq!(cell, s),
                v => assert_eq!(
                    cell.parse::<f64>().unwrap().to_bits(),
                    v.as_f64().unwrap().to_bits(),
                    "{col}: {cell} vs {v}"
                ),
            }
        }
    }
}

#[test]
fn sweep_table_is_the_same_on_one_thread_and_on_all_cores_and_keeps_failures() {
    let dir = tmp("threads");
    let base = edited_copy(&dir, "base.toml", None);
    let args = |out: &Path| {
        vec![
            "sweep".to_string(),
            base.display().to_string(),
            "--vary".into(),
            "controller.force_law.k_d=0.0,0.1".into(),
            "--vary".into(),
            "controller.force_law.k_i=-1,0.01".into(),
            "--seeds".into(),
            "0..2".into(),
            "--out".into(),
            out.display().to_string(),
        ]
    };
    let (one, many) = (dir.join("one"), dir.join("many"));
    let a1: Vec<String> = args(&one);
    let a2: Vec<String> = args(&many);
    let o1 = mm_sim(
        &a1.iter().map(String::as_str).collect::<Vec<_>>(),
        Some("1"),
    );
    let o2 = mm_sim(&a2.iter().map(String::as_str).collect::<Vec<_>>(), None);
    assert!(o1.status.success() && o2.status.success());
    let t1 = std::fs::read_to_string(one.join("sweep.csv")).unwrap();
    let t2 = std::fs::read_to_string(many.join("sweep.csv")).unwrap();
    assert_eq!(t1, t2);
    let rows = read_csv(&one.join("sweep.csv"));
    assert_eq!(rows.len(), 1 + 2 * 2 * 2);
    for row in &rows[1..] {
        // k_i = -1 is out of range: that variant is a row with the validation error.
        if row[2] == "-1" {
            assert!(
                row[4].contains("controller.force_law") && row[4].contains("k_i = -1"),
                "{row:?}"
            );
            assert!(row[5..].iter().all(String::is_empty));
        } else {
            assert_eq!(row[4], "", "{row:?}");
            assert_eq!(row[5], "fig5_14_short");
        }
    }
    let seeds: Vec<&str> = rows[1..].iter().map(|r| r[3].as_str()).collect();
    assert_eq!(seeds, ["0", "1", "0", "1", "0", "1", "0", "1"]);
}

#[test]
fn bad_sweep_arguments_exit_2_with_one_line() {
    let dir = tmp("bad");
    let base = edited_copy(&dir, "base.toml", None);
    let b = base.to_str().unwrap();
    let out = dir.join("o");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["sweep", b, "--vary", "k_i", "--out", o], "KEY=V1"),
        (vec!["sweep", b, "--seeds", "3..1", "--out", o], "no seed"),
        (
            vec!["sweep", "/nonexistent.toml", "--out", o],
            "nonexistent",
        ),
        (
            vec!["sweep", b, "--vary", "duration.x=1", "--out", o],
            "every run failed",
        ),
    ] {
        let r = mm_sim(&args, None);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(r.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
        assert!(err.contains(needle), "{err}");
    }
}
