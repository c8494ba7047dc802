//! The crate's own `my-mm-sim` binary (`mm_cli::main_with` with its registry) checks, runs
//! and sweeps a scenario file naming the crate's force law and resolver. Law checked: the
//! steady wall force equals the force law's closed form `k_w (K_S d0 + f_d) / (K_S + k_w)`
//! to 1e-9, in `run`'s summary and in every row of a sweep over K_S.

use std::path::{Path, PathBuf};
use std::process::Command;

const K_W: f64 = 1000.0; // N/m, the wall
const D0: f64 = 0.005; // m, the reference's penetration
const F_D: f64 = 10.0; // N

fn closed_form(k_s: f64) -> f64 {
    K_W * (k_s * D0 + F_D) / (k_s + K_W)
}

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/leaky_wall.toml")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mm-plugin-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn my_mm_sim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_my-mm-sim"))
        .args(args)
        .output()
        .expect("my-mm-sim runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_accepts_the_users_kinds_and_names_their_bad_keys() {
    let s = scenario();
    let (code, out, err) = my_mm_sim(&["check", s.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("leaky_wall.toml: ok"), "{out}");
    // The user's configuration type rejects an unknown key, with the file's line.
    let bad = out_dir("bad").with_extension("toml");
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("k_s = 500.0", "k_ss = 500.0");
    std::fs::write(&bad, &text).unwrap();
    let (code, _, err) = my_mm_sim(&["check", bad.to_str().unwrap()]);
    let line = text.lines().position(|l| l.starts_with("k_ss")).unwrap() + 1;
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!(":{line}:")) && err.contains("unknown field `k_ss`"),
        "{err}"
    );
    // The user's law rejects its gain through the block's own check.
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace("k_i = 0.05", "k_i = -1.0");
    std::fs::write(&bad, text).unwrap();
    let (code, _, err) = my_mm_sim(&["check", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("controller.force_law") && err.contains("k_i"),
        "{err}"
    );
    std::fs::remove_file(bad).unwrap();
}

#[test]
fn run_reaches_the_closed_form_force_of_the_users_law() {
    let out = out_dir("run");
    let s = scenario();
    let (code, stdout, err) = my_mm_sim(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-replay",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("leaky_wall"), "{stdout}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("leaky_wall/summary.json")).unwrap(),
    )
    .unwrap();
    let f = summary["force_final_n"].as_f64().unwrap();
    let expected = closed_form(500.0);
    assert!((f - expected).abs() / expected < 1e-9, "{f} vs {expected}");
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn sweep_over_the_users_key_gives_the_closed_form_in_every_row() {
    let out = out_dir("sweep");
    let s = scenario();
    let (code, stdout, err) = my_mm_sim(&[
        "sweep",
        s.to_str().unwrap(),
        "--vary",
        "controller.force_law.k_s=0,250,1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("3 runs, 0 failed"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (k, f, e) = (
        col("controller.force_law.k_s"),
        col("force_final_n"),
        col("error"),
    );
    let mut rows = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[e], "", "{line}");
        let k_s: f64 = cells[k].parse().unwrap();
        let force: f64 = cells[f].parse().unwrap();
        let expected = closed_form(k_s);
        assert!(
            (force - expected).abs() / expected < 1e-9,
            "K_S = {k_s}: {force} vs {expected}"
        );
        rows += 1;
    }
    assert_eq!(rows, 3);
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn the_shipped_tool_does_not_know_the_users_kinds_but_this_one_lists_them() {
    // The same binary's error for an unknown kind lists the user's kinds with the shipped.
    let bad = out_dir("unknown").with_extension("toml");
    let text = std::fs::read_to_string(scenario())
        .unwrap()
        .replace("\"leaky_integral\"", "\"leaky_integrl\"");
    std::fs::write(&bad, &text).unwrap();
    let (code, _, err) = my_mm_sim(&["check", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`pi_decay`") && err.contains("`leaky_integral`"),
        "{err}"
    );
    assert!(err.contains("did you mean `leaky_integral`?"), "{err}");
    std::fs::remove_file(bad).unwrap();
}

#[test]
fn schema_describes_the_users_kinds_with_their_keys() {
    let (code, out, err) = my_mm_sim(&["schema"]);
    assert_eq!(code, 0, "{err}");
    let schema: serde_json::Value = serde_json::from_str(&out).unwrap();
    let defs = &schema["$defs"];
    let laws = defs["controller.force_law"]["properties"]["kind"]["enum"]
        .as_array()
        .unwrap();
    assert!(laws.iter().any(|k| k == "leaky_integral"), "{laws:?}");
    assert!(laws.iter().any(|k| k == "pi_decay"), "{laws:?}");
    let resolvers = defs["controller.resolver"]["properties"]["kind"]["enum"]
        .as_array()
        .unwrap();
    assert!(resolvers.iter().any(|k| k == "reach_band"), "{resolvers:?}");
    // The user's keys and their docs are in the kind's branch.
    let text = out.as_str();
    assert!(text.contains("Integral gain, m/(N·s)."), "k_i's doc");
    assert!(
        text.contains("Lower reach limit ρ_min, m."),
        "rho_min's doc"
    );
}

#[test]
fn the_programs_own_subcommand_runs_beside_the_shipped_ones() {
    let (code, out, err) = my_mm_sim(&["kinds", "controller.force_law"]);
    assert_eq!(code, 0, "{err}");
    let kinds: Vec<&str> = out.lines().collect();
    assert!(
        kinds.contains(&"leaky_integral") && kinds.contains(&"pi_decay"),
        "{out}"
    );
    let (code, _, err) = my_mm_sim(&["kinds", "controller.nothing"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("controller.nothing: no block table"), "{err}");
    let (_, help, _) = my_mm_sim(&["--help"]);
    assert!(help.contains("kinds") && help.contains("sweep"), "{help}");
}
