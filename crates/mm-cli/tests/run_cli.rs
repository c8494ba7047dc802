//! `mm-sim run|scenarios|check`: outputs of a run, the shipped list, validation and the
//! error contract (exit code 2, one line on stderr naming file and line or key).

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
    let d = std::env::temp_dir().join(format!("mm_sim_run_cli_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn err_line(args: &[&str]) -> String {
    let out = mm_sim(args);
    assert_eq!(out.status.code(), Some(2), "mm-sim {args:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err:?}");
    err.trim_end().to_string()
}

/// A shortened copy of a shipped scenario (duration `d` s) in `dir`.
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

#[test]
fn scenarios_lists_every_shipped_file_with_its_description() {
    let out = mm_sim(&["scenarios"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    // Every `*.toml` of the folder and its subfolders.
    let n_files = mm_sim::scenario::files_in(&scenarios()).unwrap().len();
    assert!(n_files > 14, "{n_files}");
    assert_eq!(text.lines().count(), n_files);
    for name in [
        "fig5_10_dsl_band",
        "fig5_13_wall_block",
        "e1_smooth",
        "e2_robust_observer",
    ] {
        let line = text
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{name} missing"));
        assert!(line.len() > name.len() + 10, "{line}");
    }
}

#[test]
fn check_accepts_every_shipped_scenario() {
    let out = mm_sim(&["check", scenarios().to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .all(|l| l.ends_with(": ok")));
}

#[test]
fn run_of_a_folder_writes_csv_summary_and_plots_for_each_scenario() {
    let dir = tmp("folder");
    let input = dir.join("in");
    std::fs::create_dir_all(&input).unwrap();
    short_copy("fig5_13_wall_block", &input, 2.0);
    short_copy("e1_smooth", &input, 2.0);
    let out_dir = dir.join("out");
    let out = mm_sim(&[
        "run",
        input.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["fig5_13_wall_block", "e1_smooth"] {
        let d = out_dir.join(name);
        for f in [
            "trajectory.csv",
            "summary.json",
            "path.svg",
            "arm_base.svg",
            "rho.svg",
            "force.svg",
            "error.svg",
        ] {
            assert!(d.join(f).is_file(), "{name}/{f}");
        }
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        for key in [
            "name",
            "duration_s",
            "steps",
            "wall_time_s",
            "realtime_factor",
            "ee_rms_error_free_m",
            "ee_max_error_free_m",
            "contact_time_s",
            "force_final_n",
            "force_rms_error_contact_n",
            "max_penetration_m",
            "rho_min_seen",
            "rho_max_seen",
            "rho_violations",
            "base_travel_m",
            "ee_peak_jerk_m_s3",
            "nan_steps",
        ] {
            assert!(s.get(key).is_some(), "{name}: summary lacks {key}");
        }
        assert_eq!(s["name"], name);
        let steps = s["steps"].as_u64().unwrap() as usize;
        let csv = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
        assert_eq!(csv.lines().count(), steps + 1, "header + one row per step");
        let header = csv.lines().next().unwrap();
        for col in [
            "t", "q0", "ee_x", "ref_x", "base_x", "rho", "band_lo", "f_meas_x", "f_true_x", "p_f_x",
        ] {
            assert!(
                header.split(',').any(|c| c == col),
                "{name}: no column {col}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scenarios_exit_2_with_file_and_line_or_key() {
    let dir = tmp("bad");
    let good = std::fs::read_to_string(scenarios().join("fig5_13_wall_block.toml")).unwrap();
    let unknown = dir.join("unknown.toml");
    std::fs::write(
        &unknown,
        good.replace("speed = 0.5", "speed = 0.5\nsped = 1.0"),
    )
    .unwrap();
    let line = err_line(&["check", unknown.to_str().unwrap()]);
    let expected_line = good
        .lines()
        .position(|l| l.starts_with("speed = 0.5"))
        .unwrap()
        + 2;
    assert!(
        line.contains(&format!("unknown.toml:{expected_line}:1")),
        "{line}"
    );
    assert!(line.contains("sped"), "{line}");
    let range = dir.join("range.toml");
    std::fs::write(
        &range,
        good.replace("control_dt = 0.01", "control_dt = -0.01"),
    )
    .unwrap();
    let line = err_line(&[
        "run",
        range.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        line.contains("range.toml") && line.contains("control_dt"),
        "{line}"
    );
    let q = dir.join("q.toml");
    std::fs::write(
        &q,
        good.replace(
            "q = [1.201350250348, -1.570796326795, 3.472307430931]",
            "q = [0.1, 0.2]",
        ),
    )
    .unwrap();
    let line = err_line(&["check", q.to_str().unwrap()]);
    assert!(line.contains("initial.q"), "{line}");
    let line = err_line(&["run", dir.join("missing.toml").to_str().unwrap()]);
    assert!(line.contains("missing.toml"), "{line}");
    let _ = std::fs::remove_dir_all(&dir);
}
