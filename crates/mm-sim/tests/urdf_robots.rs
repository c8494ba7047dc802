//! Scenarios on URDF mobile manipulators: the built-in 9-DoF UR10 + Ridgeback and the same
//! robot loaded from its URDF file (`model = "urdf"`), shortened for the test profile.

use mm_sim::output::summary::Summary;
use mm_sim::run::Simulation;
use mm_sim::scenario;
use std::path::{Path, PathBuf};

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"))
}

/// Writes `text` as `name.toml` in a fresh folder under the target dir and runs it.
fn run_text(name: &str, text: &str) -> Summary {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("urdf_robots_{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let loaded = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::build(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let trace = sim.run(&mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let s = Summary::of(name, &trace);
    assert_eq!(s.nan_steps, 0, "{name}");
    s
}

fn shortened(name: &str, duration: f64) -> String {
    let text = std::fs::read_to_string(shipped(name)).unwrap();
    text.lines()
        .map(|l| {
            if l.starts_with("duration") {
                format!("duration = {duration}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn nine_dof_whole_body_inverse_kinematics_tracks_the_e1_sinusoid() {
    // The base moves from the start (the reference leaves the arm's band); the tool
    // follows within a millimetre RMS (0.39 mm measured over the full 40 s).
    let s = run_text("e1_9dof", &shortened("e1_ridgeback_ur10", 6.0));
    assert!(
        s.ee_rms_error_free_m < 1e-3,
        "RMS {}",
        s.ee_rms_error_free_m
    );
    assert_eq!(s.rho_violations, 0);
}

#[test]
fn urdf_model_from_a_file_equals_the_built_in_robot() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../mm-kinematics/models/ridgeback_ur10.urdf")
        .canonicalize()
        .unwrap();
    let text = shortened("e1_ridgeback_ur10", 2.0);
    let built_in = run_text("e1_builtin", &text);
    let from_file = text.replace(
        "model = \"ridgeback_ur10\"",
        &format!(
            "model = \"urdf\"\n[robot]\nfile = {:?}",
            urdf.display().to_string()
        ),
    );
    // `[robot]` must come after the top-level keys: move it to the end.
    let (top, robot) = from_file.split_once("[robot]").unwrap();
    let (robot_lines, rest) = robot.split_once('\n').unwrap();
    let (file_line, rest) = rest.split_once('\n').unwrap();
    let reordered = format!("{top}{rest}\n[robot]{robot_lines}\n{file_line}\n");
    let urdf_run = run_text("e1_urdf", &reordered);
    assert_eq!(built_in.steps, urdf_run.steps);
    assert!((built_in.ee_rms_error_free_m - urdf_run.ee_rms_error_free_m).abs() < 1e-12);
    assert!((built_in.base_travel_m - urdf_run.base_travel_m).abs() < 1e-12);
}

#[test]
fn nine_dof_rigid_body_plant_pushes_the_desired_force_on_a_wall() {
    // The tool reaches the wall at x = 1.35 m after ~2 s; the PI law (pure integral)
    // then settles the contact force at f_d = 10 N.
    let text = shortened("ridgeback_ur10_wall_dynamic", 6.0);
    let s = run_text("wall_9dof", &text);
    assert!(
        (s.force_final_n - 10.0).abs() < 0.05,
        "final force {}",
        s.force_final_n
    );
    assert!(
        s.ee_rms_error_free_m < 1e-3,
        "free RMS {}",
        s.ee_rms_error_free_m
    );
}

#[test]
fn urdf_scenarios_report_bad_robot_tables() {
    let text = shortened("e1_ridgeback_ur10", 1.0)
        .replace("model = \"ridgeback_ur10\"", "model = \"urdf\"");
    let e = scenario::parse("x.toml", &text).unwrap_err().to_string();
    assert!(e.contains("robot"), "{e}");
    let text = shortened("e1_ridgeback_ur10", 1.0) + "\n[robot]\nee = \"no_such_link\"\n";
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("urdf_robots_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let loaded = scenario::load(&path).unwrap();
    let e = Simulation::build(&loaded).unwrap_err().to_string();
    assert!(e.contains("robot") && e.contains("bad.toml"), "{e}");
}
