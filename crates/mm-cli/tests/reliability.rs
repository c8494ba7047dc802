//! Regression tests of the reliability contract (`docs/scenarios.md`, "Limits" and
//! "Outputs"): limits checked before work, exact schema, output that is never lost or
//! mixed. Each test names the failure it guards against.

use mm_sim::output::csv::write_csv;
use mm_sim::output::run_to_dir;
use mm_sim::run::Simulation;
use mm_sim::scenario;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn mm_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args(args)
        .output()
        .expect("mm-sim runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mm_sim_reliability_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BASE: &str = r#"
description = "reliability"
model = "planar3"
duration = 2.0
control_dt = 0.01
physics_dt = 0.01
[initial]
q = [1.201350250348, -1.570796326795, 3.472307430931]
[trajectory]
kind = "polyline"
points = [[8.0, 2.0, 0.0], [9.0, 2.0, 0.0]]
speed = 0.5
[controller.resolver]
kind = "analytic"
[controller.motion]
kind = "inverse_dynamics"
"#;

fn parse_err(text: &str) -> String {
    scenario::parse("x.toml", text).unwrap_err().to_string()
}

#[test]
fn limits_are_checked_before_work_starts() {
    for (edit, key) in [
        ("physics_dt = 0.01", "physics_dt = 1e-300"),
        ("physics_dt = 0.01", "physics_dt = 5e-324"),
        ("physics_dt = 0.01", "physics_dt = 1e-9"),
        ("duration = 2.0", "duration = 0.001"),
    ] {
        let e = parse_err(&BASE.replace(edit, key));
        let k = key.split(' ').next().unwrap();
        assert!(e.starts_with(&format!("x.toml: {k}: ")), "{key}: {e}");
    }
    let e = parse_err(&format!("{BASE}\n[sensor]\nrate_hz = 1e20\n"));
    assert!(e.contains("sensor.rate_hz"), "{e}");
    // Numbers in messages are short.
    let e = parse_err(&BASE.replace("duration = 2.0", "duration = 1e300"));
    assert!(e.contains("duration") && e.len() < 200, "{e}");
}

#[test]
fn fixed_length_arrays_and_unknown_keys_in_every_table_are_rejected() {
    let wall = "\n[[walls]]\npoint = [10.0, 0.0, 0.0, 1.0]\nnormal = [1.0, 0.0, 0.0]\n";
    assert!(parse_err(&format!("{BASE}{wall}")).contains("exactly 3"));
    let wall = "\n[[walls]]\npoint = [10.0, 0.0, 0.0]\nnormal = [1.0, 0.0]\n";
    assert!(parse_err(&format!("{BASE}{wall}")).contains("exactly 3"));
    let bias = "\n[sensor]\nbias = [0.0, 0.0, 0.0, 0.0]\n";
    assert!(parse_err(&format!("{BASE}{bias}")).contains("exactly 3"));
    for table in [
        "controller.composer",
        "controller.observer",
        "controller.force_law",
    ] {
        let kind = if table.ends_with("composer") {
            "parallel"
        } else {
            "none"
        };
        let e = parse_err(&format!(
            "{BASE}\n[{table}]\nkind = \"{kind}\"\nbogus = 1\n"
        ));
        assert!(e.contains("bogus"), "{table}: {e}");
    }
}

#[test]
fn names_are_validated_at_check_time() {
    let long = "n".repeat(300);
    // TOML strings: `\u0000` is a NUL byte.
    for bad in ["a\\u0000b", long.as_str(), ".hidden", "a/b", "a b"] {
        let text = format!("name = \"{bad}\"\n{BASE}");
        let e = parse_err(&text);
        assert!(e.contains("name"), "{bad:?}: {e}");
    }
}

#[test]
fn a_huge_wall_normal_is_rejected_by_key_and_normalised_without_overflow_by_the_library() {
    // The scenario file: rejected, naming the key (every number is bounded).
    let wall = "\n[[walls]]\npoint = [8.5, 0.0, 0.0]\nnormal = [1e200, 1e200, 0.0]\n";
    let e = parse_err(&format!("{BASE}{wall}"));
    assert!(
        e.contains("walls[0].normal[0]") && e.contains("1e200"),
        "{e}"
    );
    // The library: `Wall::new` scales before normalising (|n| of it overflows).
    let w = mm_sim::environment::Wall::new(
        mm_core::na::Vector3::new(8.5, 0.0, 0.0),
        mm_core::na::Vector3::new(1e200, 1e200, 0.0),
        1000.0,
        0.0,
    )
    .unwrap();
    let n = w.normal();
    assert!(
        (n.norm() - 1.0).abs() < 1e-15 && (n.x - n.y).abs() < 1e-15,
        "{n:?}"
    );
    // The EE 1 m inside along that normal is in contact.
    let p = mm_core::na::Vector3::new(8.5, 0.0, 0.0) + n;
    assert!((w.depth(&p) - 1.0).abs() < 1e-12);
}

#[test]
fn every_number_in_a_scenario_is_bounded_by_key() {
    for (edit, key) in [
        (
            "q = [1.201350250348, -1.570796326795, 3.472307430931]",
            "initial.q[2]",
        ),
        (
            "points = [[8.0, 2.0, 0.0], [9.0, 2.0, 0.0]]",
            "trajectory.points[1][0]",
        ),
    ] {
        let bad = match key {
            "initial.q[2]" => "q = [1.2, -1.5, 1e308]".to_string(),
            _ => "points = [[8.0, 2.0, 0.0], [1e300, 2.0, 0.0]]".to_string(),
        };
        let e = parse_err(&BASE.replace(edit, &bad));
        assert!(e.contains(key), "{key}: {e}");
    }
    let e = parse_err(&format!(
        "{BASE}\n[controller.force_law]\nkind = \"admittance\"\nk_a = 1.0\nk_v = 1.0\nk_s = 1e308\n"
    ));
    assert!(e.contains("controller.force_law.k_s"), "{e}");
}

#[test]
fn streamed_csv_is_byte_identical_to_the_in_memory_trace() {
    let dir = tmp("stream");
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/fig5_13_wall_block.toml");
    let mut loaded = scenario::load(&path).unwrap();
    loaded.scenario.name = Some("streamed".into());
    // More steps than a block, not a multiple of it.
    loaded.scenario.duration = 90.01;
    run_to_dir(&loaded, &dir, &mut |_| {}).unwrap();
    let mut sim = Simulation::build(&loaded).unwrap();
    let trace = sim.run(&mut |_| {}).unwrap();
    write_csv(&dir.join("in_memory.csv"), &trace, "tau").unwrap();
    let a = std::fs::read(dir.join("streamed/trajectory.csv")).unwrap();
    let b = std::fs::read(dir.join("in_memory.csv")).unwrap();
    assert_eq!(a.len(), b.len());
    assert!(a == b, "the streamed CSV differs from the in-memory one");
    // The online summary equals the one of the whole trace.
    let streamed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("streamed/summary.json")).unwrap())
            .unwrap();
    let whole = mm_sim::output::summary::Summary::of("streamed", &trace);
    assert_eq!(
        streamed["ee_rms_error_free_m"].as_f64().unwrap(),
        whole.ee_rms_error_free_m
    );
    assert_eq!(
        streamed["ee_peak_jerk_m_s3"].as_f64().unwrap(),
        whole.ee_peak_jerk_m_s3
    );
    assert_eq!(
        streamed["base_travel_m"].as_f64().unwrap(),
        whole.base_travel_m
    );
    assert_eq!(streamed["steps"].as_u64().unwrap() as usize, trace.len());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_that_fails_midway_keeps_what_it_simulated() {
    let dir = tmp("failed");
    // The line climbs out of the arm's reach (7 m) at about t = 5 s.
    let text = BASE.replace("duration = 2.0", "duration = 20.0").replace(
        "[[8.0, 2.0, 0.0], [9.0, 2.0, 0.0]]",
        "[[8.0, 2.0, 0.0], [8.0, 12.0, 0.0]]",
    );
    let f = dir.join("unreachable.toml");
    std::fs::write(&f, &text).unwrap();
    let out = mm_sim(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let res = dir.join("out/unreachable");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(res.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "failed");
    let t = s["failed_at_s"].as_f64().unwrap();
    assert!(t > 1.0 && t < 20.0, "{t}");
    assert!(s["error"].as_str().unwrap().contains("unreachable"), "{s}");
    let csv = std::fs::read_to_string(res.join("trajectory.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, s["steps"].as_u64().unwrap() as usize);
    assert!(
        (rows as f64 * 0.01 - t).abs() < 0.011,
        "{rows} rows, failed at {t}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_dir_runs_every_file_and_reports_every_failure() {
    let dir = tmp("many");
    std::fs::write(dir.join("good.toml"), BASE).unwrap();
    std::fs::write(
        dir.join("bad1.toml"),
        BASE.replace("duration = 2.0", "duration = -1"),
    )
    .unwrap();
    std::fs::write(dir.join("bad2.toml"), "description = 1").unwrap();
    let out_dir = dir.join("out");
    let out = mm_sim(&[
        "run",
        dir.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("2 of 3 scenarios failed"), "{err}");
    assert!(
        err.contains("bad1.toml") && err.contains("bad2.toml"),
        "{err}"
    );
    assert!(out_dir.join("good/summary.json").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_scenarios_with_one_output_folder_are_an_error_before_anything_runs() {
    let dir = tmp("collide");
    std::fs::write(dir.join("a.toml"), format!("name = \"same\"\n{BASE}")).unwrap();
    std::fs::write(dir.join("same.toml"), BASE).unwrap();
    let out_dir = dir.join("out");
    let out = mm_sim(&[
        "run",
        dir.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("same") && err.contains("distinct"), "{err}");
    assert!(!out_dir.join("same").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unwritable_out_is_found_before_the_simulation() {
    let dir = tmp("unwritable");
    let f = dir.join("s.toml");
    std::fs::write(&f, BASE.replace("duration = 2.0", "duration = 1000.0")).unwrap();
    // A regular file where the output folder should be.
    let blocker = dir.join("file");
    std::fs::write(&blocker, "x").unwrap();
    let t0 = std::time::Instant::now();
    let out = mm_sim(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        blocker.join("out").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("file"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_in_the_output_folder_is_not_followed() {
    let dir = tmp("symlink");
    let f = dir.join("s.toml");
    std::fs::write(&f, BASE).unwrap();
    let victim = dir.join("victim");
    std::fs::create_dir_all(&victim).unwrap();
    std::fs::write(victim.join("keep.txt"), "precious").unwrap();
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    std::os::unix::fs::symlink(&victim, out_dir.join("s")).unwrap();
    let out = mm_sim(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8(out.stderr)
        .unwrap()
        .contains("symbolic link"));
    assert_eq!(
        std::fs::read_to_string(victim.join("keep.txt")).unwrap(),
        "precious"
    );
    assert!(!victim.join("trajectory.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_concurrent_run_into_the_same_folder_fails_and_corrupts_nothing() {
    let dir = tmp("concurrent");
    let f = dir.join("c.toml");
    std::fs::write(&f, BASE.replace("duration = 2.0", "duration = 20000.0")).unwrap();
    let out_dir = dir.join("out");
    let mut first = Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args([
            "run",
            f.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the first run holds the lock (its staging folder exists).
    let t0 = std::time::Instant::now();
    while !std::fs::read_dir(&out_dir)
        .map(|rd| {
            rd.flatten()
                .any(|e| e.file_name().to_string_lossy().starts_with(".c.tmp-"))
        })
        .unwrap_or(false)
    {
        assert!(t0.elapsed().as_secs() < 30, "the first run never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = mm_sim(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let _ = first.kill();
    let _ = first.wait();
    assert_eq!(second.status.code(), Some(2));
    assert!(String::from_utf8(second.stderr)
        .unwrap()
        .contains("another run"));
    assert!(!out_dir.join("c").exists(), "no half-written result folder");
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn killing_a_run_leaves_the_previous_complete_result_or_none() {
    let dir = tmp("kill");
    let f = dir.join("k.toml");
    let out_dir = dir.join("out");
    // A complete previous result.
    std::fs::write(&f, BASE).unwrap();
    assert!(mm_sim(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap()
    ])
    .status
    .success());
    let previous = std::fs::read(out_dir.join("k/trajectory.csv")).unwrap();
    // Long reruns killed at several moments.
    std::fs::write(&f, BASE.replace("duration = 2.0", "duration = 3000.0")).unwrap();
    for delay_ms in [0u64, 30, 120, 400] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_mm-sim"))
            .args([
                "run",
                f.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
            ])
            .stderr(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let k = out_dir.join("k");
        if k.exists() {
            let now = std::fs::read(k.join("trajectory.csv")).unwrap();
            let summary = std::fs::read_to_string(k.join("summary.json")).unwrap();
            let complete_new = summary.contains("\"steps\": 300000");
            assert!(
                now == previous || complete_new,
                "a mixed result folder after {delay_ms} ms"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The message of building (or parsing) `text`.
fn build_err(text: &str) -> String {
    match scenario::parse("x.toml", text) {
        Err(e) => e.to_string(),
        Ok(s) => {
            let loaded = scenario::LoadedScenario {
                path: "x.toml".into(),
                scenario: s,
                source: None,
                registry: mm_sim::registry::Registry::builtin(),
            };
            Simulation::build(&loaded).unwrap_err().to_string()
        }
    }
}

#[test]
fn errors_name_the_users_key_and_print_short_numbers() {
    let cases = [
        (
            BASE.replace(
                "kind = \"inverse_dynamics\"",
                "kind = \"inverse_dynamics\"\nk_p = -1200",
            ),
            "controller.motion.k_p",
        ),
        (format!("{BASE}\n[planar]\nl2 = 1e308\n"), "planar.l2"),
        (
            format!("{BASE}\n[plant]\nkind = \"dynamic\"\ngravity = -9.81\n"),
            "plant.gravity",
        ),
        (
            format!("{BASE}\n[controller.observer]\nkind = \"threshold\"\nf_desired = 1e200\n"),
            "controller.observer.f_desired",
        ),
        (
            BASE.replace("speed = 0.5", "speed = -0.5"),
            "trajectory.speed",
        ),
    ];
    for (text, key) in cases {
        let e = build_err(&text);
        assert!(e.contains(key), "{key}: {e}");
        assert!(!e.contains("000000000000"), "long number: {e}");
    }
    let robot = BASE
        .replace("model = \"planar3\"", "model = \"ridgeback_ur10\"")
        .replace(
            "q = [1.201350250348, -1.570796326795, 3.472307430931]",
            "q = [0.0, 0.0, 0.0, 0.0, -1.0, 1.4, -1.97, -1.5708, 0.0]",
        );
    let e = build_err(&format!("{robot}\n[robot]\nee = \"nope\"\n"));
    assert!(
        e.contains("robot") && e.contains("nope") && !e.contains("NaN"),
        "{e}"
    );
}
