//! `mm-sim inspect` / `mm-sim bench` on hostile input (`docs/inspect.md`, "Limits and
//! errors"): devices, FIFOs and huge trees are refused before any work, `--n` is bounded,
//! every error is exit 2 with one line that begins with the model argument and names the
//! joint where one is at fault, numbers in short form; and the latency harness runs.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn mm_sim(args: &[&str]) -> (Output, Duration) {
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args(args)
        .output()
        .expect("mm-sim runs");
    (out, t0.elapsed())
}

/// A failing command: exit 2, nothing on stdout, one line on stderr that begins with
/// `mm-sim: MODEL:` (`args[1]` is the model; a URDF error goes on with the line number),
/// within `limit`; returns the line.
fn err_line_within(args: &[&str], limit: Duration) -> String {
    let (out, took) = mm_sim(args);
    assert_eq!(out.status.code(), Some(2), "mm-sim {args:?} exit code");
    assert!(out.stdout.is_empty(), "mm-sim {args:?} printed on stdout");
    assert!(took < limit, "mm-sim {args:?} took {took:?}");
    let err = String::from_utf8(out.stderr).unwrap();
    let line = err.trim_end().to_string();
    assert_eq!(line.lines().count(), 1, "one line on stderr: {err:?}");
    assert!(
        line.starts_with(&format!("mm-sim: {}:", args[1])),
        "the line begins with the model: {line}"
    );
    line
}

fn err_line(args: &[&str]) -> String {
    err_line_within(args, Duration::from_secs(60))
}

fn ok_json(args: &[&str]) -> Value {
    let (out, _) = mm_sim(args);
    assert!(
        out.status.success(),
        "mm-sim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mm_sim_limits_{}_{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

/// A serial chain of `n` revolute joints.
fn chain(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/></joint>\n",
            i - 1
        );
    }
    s + "</robot>\n"
}

/// One revolute joint about `axis` moving a link of mass `mass`.
fn one_joint(axis: &str, mass: &str) -> String {
    format!(
        r#"<robot name="one">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="{mass}"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="{axis}"/></joint>
</robot>
"#
    )
}

#[test]
fn devices_are_refused_at_once() {
    for dev in ["/dev/urandom", "/dev/zero"] {
        if std::path::Path::new(dev).exists() {
            for cmd in ["inspect", "bench"] {
                let e = err_line_within(&[cmd, dev], Duration::from_secs(5));
                assert!(e.contains("not a regular file"), "{e}");
            }
        }
    }
}

#[test]
fn a_fifo_is_refused_without_blocking() {
    let p = std::env::temp_dir().join(format!("mm_sim_limits_{}_fifo.urdf", std::process::id()));
    let _ = std::fs::remove_file(&p);
    let made = Command::new("mkfifo").arg(&p).status();
    assert!(made.is_ok_and(|s| s.success()));
    let e = err_line_within(&["inspect", p.to_str().unwrap()], Duration::from_secs(5));
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::remove_file(p).unwrap();
}

#[test]
fn a_5000_joint_chain_is_refused_by_the_tree_bound_naming_the_file() {
    let p = temp_file("chain5000.urdf", &chain(5000));
    let path = p.to_str().unwrap();
    let e = err_line_within(&["inspect", path], Duration::from_secs(10));
    assert!(
        e.contains("5000 movable joints, more than the limit of 1000"),
        "{e}"
    );
    std::fs::remove_file(p).unwrap();
}

#[test]
fn a_huge_mass_is_refused_naming_the_file_and_link_in_short_form() {
    let p = temp_file("heavy.urdf", &one_joint("0 0 1", "1e308"));
    let path = p.to_str().unwrap();
    let e = err_line(&["inspect", path]);
    assert!(
        e.contains("<link name=\"arm\">") && e.contains("mass = 1e308 exceeds the limit of 1e6 kg"),
        "{e}"
    );
    assert!(e.len() < 300, "short: {e}");
    std::fs::remove_file(p).unwrap();
}

#[test]
fn a_huge_axis_gives_the_jacobian_of_the_unit_axis() {
    let huge = temp_file("huge_axis.urdf", &one_joint("1e308 1e308 0", "1"));
    let unit = temp_file("unit_axis.urdf", &one_joint("1 1 0", "1"));
    let a = ok_json(&["inspect", huge.to_str().unwrap(), "--q", "0.4"]);
    let b = ok_json(&["inspect", unit.to_str().unwrap(), "--q", "0.4"]);
    for f in ["J_WE", "p_WE", "M", "G"] {
        assert_eq!(a[f], b[f], "{f}");
    }
    std::fs::remove_file(huge).unwrap();
    std::fs::remove_file(unit).unwrap();
}

#[test]
fn a_mass_matrix_singular_at_q_names_the_joint() {
    // j2 turns about z a link and a z-slider whose masses lie on its axis and that have no
    // inertia about z: M's row of j2 is zero at every q, though links beyond j2 have mass.
    let text = r#"<robot name="sing">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0"/></inertial></link>
  <link name="l3"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/></joint>
</robot>
"#;
    let p = temp_file("singular.urdf", text);
    let e = err_line(&["inspect", p.to_str().unwrap()]);
    assert!(
        e.contains("singular") && e.contains("joint `j2`") && e.contains("coordinate 1"),
        "{e}"
    );
    std::fs::remove_file(p).unwrap();
}

#[test]
fn an_input_whose_result_would_overflow_is_rejected_by_its_argument() {
    // Before the magnitude bound this failed later as "tau: the result is not finite".
    let e = err_line(&["inspect", "planar3", "--a", "1e308,1e308,1e308"]);
    assert!(
        e.contains("--a: entry 0 (1e308) exceeds the magnitude bound 1e12"),
        "{e}"
    );
}

#[test]
fn argument_errors_begin_with_the_model() {
    let e = err_line(&["inspect", "ur10", "--q", "1,2"]);
    assert!(e.contains("--q") && e.contains("expected 6"), "{e}");
    let e = err_line(&["inspect", "ur10", "--gravity", "0,nan,0"]);
    assert!(e.contains("--gravity"), "{e}");
    let e = err_line(&["inspect", "ur10", "--ee", "hand"]);
    assert!(e.contains("--ee") && e.contains("hand"), "{e}");
}

#[test]
fn bench_n_is_bounded_with_a_clear_error_before_any_allocation() {
    for n in ["0", "10000001", "1000000000", "18446744073709551615"] {
        let e = err_line_within(&["bench", "ur10", "--n", n], Duration::from_secs(5));
        assert!(
            e.contains(&format!("--n: {n} is outside the limits 1 ..= 10000000")),
            "{e}"
        );
    }
    for n in ["0", "20000000"] {
        let e = err_line_within(
            &["bench", "planar3", "--latency", "--n", n],
            Duration::from_secs(5),
        );
        assert!(e.contains("--n"), "{e}");
    }
    // Beyond u64: clap's usage error, exit 2 as well.
    let (out, _) = mm_sim(&["bench", "ur10", "--n", "18446744073709551616"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn latency_harness_runs_on_a_tiny_n_for_each_thesis_controller() {
    for model in ["planar3", "spatial6", "ridgeback_ur10"] {
        let r = ok_json(&["bench", model, "--latency", "--n", "300"]);
        assert_eq!(r["model"], model);
        assert_eq!(r["steps"], 300);
        for part in ["step", "floor"] {
            let p: Vec<u64> = ["p50_ns", "p99_ns", "p99_9_ns", "p99_99_ns", "max_ns"]
                .iter()
                .map(|k| r[part][k].as_u64().unwrap_or_else(|| panic!("{part}.{k}")))
                .collect();
            assert!(p.windows(2).all(|w| w[0] <= w[1]), "{part}: {p:?}");
            assert!(p[0] > 0 || part == "floor", "{part}: {p:?}");
        }
    }
    let e = err_line(&["bench", "ur10", "--latency", "--n", "10"]);
    assert!(e.contains("--latency") && e.contains("planar3"), "{e}");
}
