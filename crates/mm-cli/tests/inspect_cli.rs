//! The `mm-sim models|inspect|bench` binary against its contract
//! (`docs/inspect.md`): JSON fields and shapes, the planar model against the
//! thesis' closed forms (Eq. 3.1-3.3, 3.7-3.11, written out here independently), and the
//! error behaviour (exit code 2, one line on stderr naming what is wrong).
#![allow(non_snake_case)]

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn mm_sim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mm-sim"))
        .args(args)
        .output()
        .expect("mm-sim runs")
}

fn ok_json(args: &[&str]) -> Value {
    let out = mm_sim(args);
    assert!(
        out.status.success(),
        "mm-sim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Runs a command that must fail: exit code 2, exactly one line on stderr, nothing on
/// stdout; returns the line.
fn err_line(args: &[&str]) -> String {
    let out = mm_sim(args);
    assert_eq!(out.status.code(), Some(2), "mm-sim {args:?} exit code");
    assert!(out.stdout.is_empty(), "mm-sim {args:?} printed on stdout");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "one line on stderr: {err:?}"
    );
    err.trim_end().to_string()
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(vec_of).collect()
}

fn csv(x: &[f64]) -> String {
    x.iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * (1.0 + w.abs()),
            "{what}[{i}]: {g} vs closed form {w}"
        );
    }
}

/// A file in the temp dir with `text`, unique per test.
fn temp_urdf(name: &str, text: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mm_sim_inspect_cli_{}_{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

const FIELDS: [&str; 18] = [
    "model", "nq", "nv", "joints", "ee", "q", "v", "a", "tau_in", "p_WE", "R_WE", "J_WE", "dJ_v",
    "M", "C", "G", "tau", "qdd",
];

fn assert_shapes(r: &Value, nv: usize) {
    let obj = r.as_object().unwrap();
    let keys: Vec<&str> = obj.keys().map(|k| k.as_str()).collect();
    for f in FIELDS {
        assert!(keys.contains(&f), "field {f} missing");
    }
    assert_eq!(keys.len(), FIELDS.len(), "no other fields: {keys:?}");
    assert_eq!(r["nq"].as_u64().unwrap() as usize, nv);
    assert_eq!(r["nv"].as_u64().unwrap() as usize, nv);
    assert_eq!(r["joints"].as_array().unwrap().len(), nv);
    for f in ["q", "v", "a", "tau_in", "C", "G", "tau", "qdd"] {
        assert_eq!(vec_of(&r[f]).len(), nv, "{f}");
    }
    assert_eq!(vec_of(&r["p_WE"]).len(), 3);
    assert_eq!(vec_of(&r["dJ_v"]).len(), 6);
    let R = mat_of(&r["R_WE"]);
    assert!(R.len() == 3 && R.iter().all(|row| row.len() == 3));
    let J = mat_of(&r["J_WE"]);
    assert!(J.len() == 6 && J.iter().all(|row| row.len() == nv));
    let M = mat_of(&r["M"]);
    assert!(M.len() == nv && M.iter().all(|row| row.len() == nv));
}

#[test]
fn inspect_prints_every_contract_field_with_the_documented_shapes() {
    for (model, nv) in [
        ("planar3", 3),
        ("spatial6", 6),
        ("ur10", 6),
        ("ridgeback_ur10", 9),
    ] {
        let r = ok_json(&["inspect", model]);
        assert_shapes(&r, nv);
        assert_eq!(r["model"], model);
    }
    let r = ok_json(&["inspect", "ur10"]);
    assert_eq!(r["ee"], "tool0");
    assert_eq!(r["joints"][0], "shoulder_pan_joint");
}

#[test]
fn models_lists_each_built_in_on_one_line() {
    let out = mm_sim(&["models"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let names: Vec<&str> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(names, ["planar3", "spatial6", "ur10", "ridgeback_ur10"]);
    let planar = text.lines().next().unwrap();
    assert!(
        planar.contains("[q1, q2, x_b]") && planar.contains("-y"),
        "{planar}"
    );
}

// ---- planar3 against the thesis' closed forms -------------------------------------------

/// Thesis simulation parameters (PlanarModel / PlanarInertials defaults): l1 = l2 = 3.5 m,
/// m0 = 10 kg, m1 = m2 = 5 kg, COMs at mid-link, uniform-rod inertias m l² / 12, g = 9.81.
struct Planar {
    l1: f64,
    l2: f64,
    m0: f64,
    m1: f64,
    m2: f64,
    c1: f64,
    c2: f64,
    i1: f64,
    i2: f64,
    g: f64,
}

const P: Planar = Planar {
    l1: 3.5,
    l2: 3.5,
    m0: 10.0,
    m1: 5.0,
    m2: 5.0,
    c1: 1.75,
    c2: 1.75,
    i1: 5.0 * 3.5 * 3.5 / 12.0,
    i2: 5.0 * 3.5 * 3.5 / 12.0,
    g: 9.81,
};

impl Planar {
    /// Eq. (3.1)/(3.3): EE position in W (d = h = 0).
    fn p(&self, q: &[f64]) -> [f64; 3] {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        [
            q[2] + self.l1 * c1 + self.l2 * c12,
            self.l1 * s1 + self.l2 * s12,
            0.0,
        ]
    }
    /// Eq. (3.2) with the base column and the angular rows (ω = (q̇1 + q̇2) z).
    fn J(&self, q: &[f64]) -> [[f64; 3]; 6] {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        [
            [-self.l1 * s1 - self.l2 * s12, -self.l2 * s12, 1.0],
            [self.l1 * c1 + self.l2 * c12, self.l2 * c12, 0.0],
            [0.0; 3],
            [0.0; 3],
            [0.0; 3],
            [1.0, 1.0, 0.0],
        ]
    }
    /// d/dt(J) v: the EE acceleration at q̈ = 0.
    fn dJ_v(&self, q: &[f64], v: &[f64]) -> [f64; 6] {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let w12 = v[0] + v[1];
        [
            -self.l1 * c1 * v[0] * v[0] - self.l2 * c12 * w12 * w12,
            -self.l1 * s1 * v[0] * v[0] - self.l2 * s12 * w12 * w12,
            0.0,
            0.0,
            0.0,
            0.0,
        ]
    }
    /// Eq. (3.7)-(3.11), corrections of docs/thesis.md (M23 label typo) applied.
    fn M(&self, q: &[f64]) -> [[f64; 3]; 3] {
        let Planar {
            l1,
            m0,
            m1,
            m2,
            c1,
            c2,
            i1,
            i2,
            ..
        } = *self;
        let cq2 = q[1].cos();
        let s1 = q[0].sin();
        let s12 = (q[0] + q[1]).sin();
        let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cq2);
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * cq2);
        let m22 = i2 + m2 * c2 * c2;
        let m13 = -(m1 * c1 + m2 * l1) * s1 - m2 * c2 * s12;
        let m23 = -m2 * c2 * s12;
        let m33 = m0 + m1 + m2;
        [[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]]
    }
    fn C(&self, q: &[f64], v: &[f64]) -> [f64; 3] {
        let Planar {
            l1, m1, m2, c1, c2, ..
        } = *self;
        let s2 = q[1].sin();
        let c12 = (q[0] + q[1]).cos();
        [
            -m2 * l1 * c2 * s2 * (2.0 * v[0] * v[1] + v[1] * v[1]),
            m2 * l1 * c2 * s2 * v[0] * v[0],
            -(m1 * c1 + m2 * l1) * q[0].cos() * v[0] * v[0] - m2 * c2 * c12 * (v[0] + v[1]).powi(2),
        ]
    }
    fn G(&self, q: &[f64]) -> [f64; 3] {
        let Planar {
            l1,
            m1,
            m2,
            c1,
            c2,
            g,
            ..
        } = *self;
        let c12 = (q[0] + q[1]).cos();
        [
            g * ((m1 * c1 + m2 * l1) * q[0].cos() + m2 * c2 * c12),
            g * m2 * c2 * c12,
            0.0,
        ]
    }
}

fn matvec(m: &[[f64; 3]; 3], x: &[f64]) -> [f64; 3] {
    let mut y = [0.0; 3];
    for r in 0..3 {
        y[r] = (0..3).map(|c| m[r][c] * x[c]).sum();
    }
    y
}

/// (q, v, a, tau_in) of the planar model.
type State3 = ([f64; 3], [f64; 3], [f64; 3], [f64; 3]);

#[test]
fn planar3_inspect_equals_the_thesis_closed_forms() {
    let states: [State3; 4] = [
        ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]),
        (
            [0.3, -0.5, 1.0],
            [0.1, 0.2, 0.3],
            [1.0, -1.0, 0.5],
            [10.0, -5.0, 2.0],
        ),
        (
            [2.1, 1.3, -4.0],
            [-1.5, 0.7, 2.0],
            [0.0, 3.0, -1.0],
            [-100.0, 40.0, 0.0],
        ),
        (
            [-2.8, -2.9, 0.25],
            [2.0, -2.0, -0.5],
            [-0.3, 0.2, 0.1],
            [0.0, 0.0, 50.0],
        ),
    ];
    for (q, v, a, tau_in) in states {
        let r = ok_json(&[
            "inspect",
            "planar3",
            &format!("--q={}", csv(&q)),
            &format!("--v={}", csv(&v)),
            &format!("--a={}", csv(&a)),
            &format!("--tau={}", csv(&tau_in)),
        ]);
        assert_eq!(
            r["joints"],
            serde_json::json!(["shoulder_joint", "elbow_joint", "base_x_joint"])
        );
        assert_eq!(vec_of(&r["q"]), q);
        assert_eq!(vec_of(&r["tau_in"]), tau_in);
        let tol = 1e-12;
        assert_close(&vec_of(&r["p_WE"]), &P.p(&q), tol, "p_WE");
        let (s, c) = (q[0] + q[1]).sin_cos();
        let R = [c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0];
        let R_got: Vec<f64> = mat_of(&r["R_WE"]).concat();
        assert_close(&R_got, &R, tol, "R_WE = Rz(q1 + q2)");
        assert_close(&mat_of(&r["J_WE"]).concat(), &P.J(&q).concat(), tol, "J_WE");
        assert_close(&vec_of(&r["dJ_v"]), &P.dJ_v(&q, &v), tol, "dJ_v");
        let M = P.M(&q);
        assert_close(
            &mat_of(&r["M"]).concat(),
            &M.concat(),
            tol,
            "M (Eq. 3.7-3.11)",
        );
        let C = P.C(&q, &v);
        let G = P.G(&q);
        assert_close(&vec_of(&r["C"]), &C, tol, "C (Eq. 3.7-3.11)");
        assert_close(&vec_of(&r["G"]), &G, tol, "G (Eq. 3.7-3.11)");
        let Ma = matvec(&M, &a);
        let tau: Vec<f64> = (0..3).map(|i| Ma[i] + C[i] + G[i]).collect();
        assert_close(&vec_of(&r["tau"]), &tau, tol, "tau = M a + C + G");
        // qdd solves M qdd = tau_in − C − G.
        let qdd = vec_of(&r["qdd"]);
        let Mq = matvec(&M, &qdd);
        let rhs: Vec<f64> = (0..3).map(|i| tau_in[i] - C[i] - G[i]).collect();
        assert_close(&Mq, &rhs, 1e-10, "M qdd = tau_in - C - G");
    }
}

#[test]
fn gravity_flag_replaces_the_model_gravity_and_g_is_linear_in_it() {
    let q = "--q=0.4,-1.1,0.9,0.2,0.6,-0.3";
    let g0 = vec_of(&ok_json(&["inspect", "ur10", q])["G"]);
    let g1 = vec_of(&ok_json(&["inspect", "ur10", q, "--gravity", "0,0,-9.81"])["G"]);
    assert_eq!(g0, g1, "URDF default gravity is 0,0,-9.81");
    let g2 = vec_of(&ok_json(&["inspect", "ur10", q, "--gravity", "0,0,-19.62"])["G"]);
    assert_close(
        &g2,
        &g0.iter().map(|x| 2.0 * x).collect::<Vec<_>>(),
        1e-12,
        "G(2g)",
    );
    let none = vec_of(&ok_json(&["inspect", "ur10", q, "--gravity", "0,0,0"])["G"]);
    assert!(none.iter().all(|x| x.abs() < 1e-12), "{none:?}");
    // planar3 defaults to gravity along −y: G3 (the base) is zero, G1 is not.
    let gp = vec_of(&ok_json(&["inspect", "planar3"])["G"]);
    assert!(gp[0] > 0.0 && gp[2] == 0.0, "{gp:?}");
}

#[test]
fn negative_numbers_are_accepted_after_a_space() {
    let r = ok_json(&[
        "inspect",
        "planar3",
        "--q",
        "-0.5,-1,-2",
        "--gravity",
        "0,-9.81,0",
    ]);
    assert_eq!(vec_of(&r["q"]), [-0.5, -1.0, -2.0]);
}

const CHAIN: &str = r#"<?xml version="1.0"?>
<robot name="chain">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/><mass value="2"/>
      <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.15"/></inertial>
  </link>
  <link name="l2">
    <inertial><mass value="1"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="fix" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.1 0 0"/>
  </joint>
</robot>
"#;

#[test]
fn urdf_default_ee_is_the_unique_leaf_and_any_link_can_be_the_ee() {
    let p = temp_urdf("chain.urdf", CHAIN);
    let path = p.to_str().unwrap();
    let r = ok_json(&["inspect", path, "--q=0.5,0.25"]);
    assert_shapes(&r, 2);
    assert_eq!(r["ee"], "tip");
    assert_eq!(r["joints"], serde_json::json!(["j1", "j2"]));
    // tip = Rz(q1) (q2 + 0.1, 0, 0) + (0, 0, 0.4)
    let (s, c) = 0.5f64.sin_cos();
    assert_close(
        &vec_of(&r["p_WE"]),
        &[0.35 * c, 0.35 * s, 0.4],
        1e-12,
        "p_WE of tip",
    );
    let r = ok_json(&["inspect", path, "--ee", "base"]);
    assert_eq!(r["ee"], "base");
    assert!(
        mat_of(&r["J_WE"]).concat().iter().all(|x| *x == 0.0),
        "root link does not move"
    );
    std::fs::remove_file(p).ok();
}

// ---- errors ------------------------------------------------------------------------------

#[test]
fn wrong_length_is_exit_2_naming_the_argument() {
    let e = err_line(&["inspect", "planar3", "--q", "1,2"]);
    assert!(e.contains("--q") && e.contains("expected 3"), "{e}");
    let e = err_line(&["inspect", "ur10", "--tau", "1,2,3"]);
    assert!(e.contains("--tau") && e.contains("expected 6"), "{e}");
}

#[test]
fn nan_and_inf_inputs_are_exit_2_naming_the_argument() {
    let e = err_line(&["inspect", "planar3", "--v", "0,NaN,0"]);
    assert!(e.contains("--v") && e.contains("not finite"), "{e}");
    let e = err_line(&["inspect", "planar3", "--a", "inf,0,0"]);
    assert!(e.contains("--a") && e.contains("not finite"), "{e}");
    let e = err_line(&["inspect", "planar3", "--gravity", "0,-inf,0"]);
    assert!(e.contains("--gravity"), "{e}");
    let e = err_line(&["inspect", "planar3", "--q", "0,abc,0"]);
    assert!(e.contains("--q") && e.contains("not a number"), "{e}");
}

#[test]
fn missing_file_is_exit_2_naming_the_file() {
    let e = err_line(&["inspect", "/nonexistent/dir/robot.urdf"]);
    assert!(
        e.contains("/nonexistent/dir/robot.urdf") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn broken_urdf_is_exit_2_naming_the_file_and_line() {
    // Line 4: a joint whose child link does not exist.
    let text = "<?xml version=\"1.0\"?>\n<robot name=\"broken\">\n  <link name=\"a\"/>\n  \
                <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"zzz\"/></joint>\n\
                </robot>\n";
    let p = temp_urdf("broken.urdf", text);
    let e = err_line(&["inspect", p.to_str().unwrap()]);
    assert!(
        e.contains(&format!("{}:4", p.display())),
        "file and line: {e}"
    );
    assert!(e.contains("zzz"), "{e}");
    // Not even XML: line 3.
    let p2 = temp_urdf(
        "notxml.urdf",
        "<robot name=\"x\">\n<link name=\"a\">\n</robot>\n",
    );
    let e = err_line(&["inspect", p2.to_str().unwrap()]);
    assert!(
        e.contains(&format!("{}:3", p2.display())),
        "file and line: {e}"
    );
    std::fs::remove_file(p).ok();
    std::fs::remove_file(p2).ok();
}

#[test]
fn unknown_model_is_exit_2_naming_it() {
    let e = err_line(&["inspect", "planar4"]);
    assert!(e.contains("unknown model") && e.contains("planar4"), "{e}");
    let e = err_line(&["bench", "planar4"]);
    assert!(e.contains("planar4"), "{e}");
}

#[test]
fn several_leaves_without_ee_is_exit_2_and_unknown_ee_names_the_link() {
    let text = CHAIN.replace(
        "</robot>",
        "  <link name=\"side\"/>\n  <joint name=\"s\" type=\"fixed\"><parent link=\"base\"/><child link=\"side\"/></joint>\n</robot>",
    );
    let p = temp_urdf("two_leaves.urdf", &text);
    let path = p.to_str().unwrap();
    let e = err_line(&["inspect", path]);
    assert!(e.contains("--ee") && e.contains("leaf"), "{e}");
    assert_eq!(ok_json(&["inspect", path, "--ee", "side"])["ee"], "side");
    let e = err_line(&["inspect", path, "--ee", "hand"]);
    assert!(e.contains("--ee") && e.contains("hand"), "{e}");
    std::fs::remove_file(p).ok();
}

#[test]
fn joint_moving_no_mass_is_an_exit_2_error_naming_joint_and_link() {
    // A prismatic joint moving a massless link: M has a zero row at every q.
    let text = r#"<robot name="massless">
  <link name="a"/><link name="b"/>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let p = temp_urdf("massless.urdf", text);
    let e = err_line(&["inspect", p.to_str().unwrap()]);
    assert!(
        e.contains("'slide'") && e.contains("'b'") && e.contains("moves no mass"),
        "{e}"
    );
    std::fs::remove_file(p).ok();
}

#[test]
fn usage_errors_exit_2() {
    let out = mm_sim(&["inspect", "planar3", "--no-such-flag"]);
    assert_eq!(out.status.code(), Some(2));
    let out = mm_sim(&["inspect"]);
    assert_eq!(out.status.code(), Some(2));
    let out = mm_sim(&["bench", "planar3", "--n", "-3"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn bench_prints_every_key_with_positive_times() {
    let out = mm_sim(&["bench", "planar3", "--n", "1000"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let r: Value = serde_json::from_str(&text).unwrap();
    let keys = [
        "model",
        "nv",
        "fk_ns",
        "jacobian_ns",
        "rnea_ns",
        "crba_ns",
        "aba_ns",
        "rnea_derivatives_ns",
        "aba_derivatives_ns",
        "control_step_ns",
    ];
    assert_eq!(r.as_object().unwrap().len(), keys.len(), "{text}");
    // All keys, in the documented order.
    let pos: Vec<usize> = keys
        .iter()
        .map(|k| {
            text.find(&format!("\"{k}\":"))
                .unwrap_or_else(|| panic!("{k} missing"))
        })
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{text}");
    assert_eq!(r["model"], "planar3");
    assert_eq!(r["nv"], 3);
    for k in [
        "fk_ns",
        "jacobian_ns",
        "rnea_ns",
        "crba_ns",
        "aba_ns",
        "rnea_derivatives_ns",
        "aba_derivatives_ns",
    ] {
        let t = r[k].as_f64().unwrap();
        assert!(t > 0.0 && t.is_finite(), "{k} = {t}");
    }
    // The thesis controller is timed on the built-in planar model.
    let c = r["control_step_ns"].as_f64().unwrap();
    assert!(c > 0.0 && c.is_finite(), "control_step_ns = {c}");
    let e = err_line(&["bench", "ur10", "--n", "0"]);
    assert!(e.contains("--n"), "{e}");
}

#[test]
fn planar3_other_links_keep_the_thesis_coordinate_order() {
    // link2 (moved by the elbow joint) has its origin on the elbow: (x_b + l1 cos q1,
    // l1 sin q1, 0); its Jacobian columns are in the order [q1, q2, x_b] like the default EE's.
    let (q1, q2, xb) = (0.7, -0.4, 1.5);
    let r = ok_json(&[
        "inspect",
        "planar3",
        "--ee",
        "link2",
        &format!("--q={q1},{q2},{xb}"),
    ]);
    assert_eq!(r["ee"], "link2");
    let (s1, c1) = f64::sin_cos(q1);
    assert_close(
        &vec_of(&r["p_WE"]),
        &[xb + P.l1 * c1, P.l1 * s1, 0.0],
        1e-12,
        "elbow",
    );
    let J = mat_of(&r["J_WE"]);
    assert_close(&J[0], &[-P.l1 * s1, 0.0, 1.0], 1e-12, "J row x");
    assert_close(&J[1], &[P.l1 * c1, 0.0, 0.0], 1e-12, "J row y");
    // link2 turns with the elbow joint (its origin sits on the elbow axis).
    assert_close(&J[5], &[1.0, 1.0, 0.0], 1e-12, "J row ω_z");
}

// ---- a branched URDF against finite differences and the laws of dynamics ------------------

/// Two branches; revolute about a non-unit, non-aligned axis, continuous, prismatic, fixed
/// joints with rpy origins, inertials with rpy origins; `hand` is one of two leaves.
const BRANCHED: &str = r#"<?xml version="1.0"?>
<robot name="branched">
  <link name="root"/>
  <link name="a"><inertial><origin xyz="0.1 0.0 0.2" rpy="0.3 -0.2 0.5"/><mass value="2.0"/>
    <inertia ixx="0.12" ixy="0.01" ixz="-0.02" iyy="0.10" iyz="0.015" izz="0.08"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.0 0.15 0.0" rpy="1.0 0.4 -0.7"/><mass value="1.2"/>
    <inertia ixx="0.05" ixy="0.0" ixz="0.004" iyy="0.06" iyz="0.0" izz="0.04"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.2 0 0"/><mass value="0.8"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="hand"><inertial><origin xyz="0 0 0.05" rpy="0.2 0.1 0"/><mass value="0.5"/>
    <inertia ixx="0.004" ixy="0.0005" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial></link>
  <link name="side"><inertial><mass value="0.7"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="ja" type="revolute"><parent link="root"/><child link="a"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0.3 -0.5 2.0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="jb" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.4 0.1 0" rpy="-0.5 0.3 0.2"/><axis xyz="1 0 0"/></joint>
  <joint name="jc" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0 0.3 0.1" rpy="0 0.6 0"/><axis xyz="0.6 0.8 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="jh" type="fixed"><parent link="c"/><child link="hand"/>
    <origin xyz="0.25 0 0" rpy="0.4 -0.3 1.2"/></joint>
  <joint name="js" type="revolute"><parent link="a"/><child link="side"/>
    <origin xyz="-0.2 0 0.1"/><axis xyz="0 -1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
"#;

fn branched(path: &str, q: &[f64], v: &[f64], extra: &[&str]) -> Value {
    let (qs, vs) = (format!("--q={}", csv(q)), format!("--v={}", csv(v)));
    let mut args = vec!["inspect", path, "--ee", "hand", qs.as_str(), vs.as_str()];
    args.extend_from_slice(extra);
    ok_json(&args)
}

#[test]
fn branched_urdf_jacobian_and_jdot_v_equal_finite_differences() {
    let p = temp_urdf("branched_fd.urdf", BRANCHED);
    let path = p.to_str().unwrap();
    let q = [0.4, -1.1, 0.3, 0.8];
    let v = [0.7, -0.4, 0.5, 1.1];
    let r = branched(path, &q, &v, &[]);
    assert_eq!(r["joints"], serde_json::json!(["ja", "jb", "jc", "js"]));
    let J = mat_of(&r["J_WE"]);
    let h = 1e-6;
    for i in 0..4 {
        let (mut qp, mut qm) = (q, q);
        qp[i] += h;
        qm[i] -= h;
        let (rp, rm) = (branched(path, &qp, &v, &[]), branched(path, &qm, &v, &[]));
        let (pp, pm) = (vec_of(&rp["p_WE"]), vec_of(&rm["p_WE"]));
        for k in 0..3 {
            let fd = (pp[k] - pm[k]) / (2.0 * h);
            assert!(
                (J[k][i] - fd).abs() < 1e-7,
                "J[{k}][{i}] {} vs fd {fd}",
                J[k][i]
            );
        }
        // [ω]× = Ṙ Rᵀ, Ṙ by central differences.
        let (Rp, Rm, R) = (mat_of(&rp["R_WE"]), mat_of(&rm["R_WE"]), mat_of(&r["R_WE"]));
        let W = |a: usize, b: usize| -> f64 {
            (0..3)
                .map(|c| (Rp[a][c] - Rm[a][c]) / (2.0 * h) * R[b][c])
                .sum()
        };
        let w = [W(2, 1), W(0, 2), W(1, 0)];
        for k in 0..3 {
            assert!(
                (J[3 + k][i] - w[k]).abs() < 1e-7,
                "Jω[{k}][{i}] {} vs fd {}",
                J[3 + k][i],
                w[k]
            );
        }
    }
    // J̇ v = d/dt (J v) along q + t v.
    let qp: Vec<f64> = (0..4).map(|i| q[i] + h * v[i]).collect();
    let qm: Vec<f64> = (0..4).map(|i| q[i] - h * v[i]).collect();
    let (Jp, Jm) = (
        mat_of(&branched(path, &qp, &v, &[])["J_WE"]),
        mat_of(&branched(path, &qm, &v, &[])["J_WE"]),
    );
    let dJ_v = vec_of(&r["dJ_v"]);
    for k in 0..6 {
        let fd: f64 = (0..4)
            .map(|i| (Jp[k][i] - Jm[k][i]) / (2.0 * h) * v[i])
            .sum();
        assert!(
            (dJ_v[k] - fd).abs() < 1e-6,
            "dJ_v[{k}] {} vs fd {fd}",
            dJ_v[k]
        );
    }
    std::fs::remove_file(p).ok();
}

#[test]
fn branched_urdf_dynamics_obey_the_equation_of_motion() {
    let p = temp_urdf("branched_dyn.urdf", BRANCHED);
    let path = p.to_str().unwrap();
    let q = [-0.6, 2.0, -0.2, 0.9];
    let v = [1.2, 0.3, -0.8, 0.4];
    let a = [0.5, -1.5, 2.0, -0.3];
    let tau_in = [3.0, -1.0, 4.0, 0.5];
    let (as_, ts) = (
        format!("--a={}", csv(&a)),
        format!("--tau={}", csv(&tau_in)),
    );
    let r = branched(path, &q, &v, &[as_.as_str(), ts.as_str()]);
    let M = mat_of(&r["M"]);
    let (C, G, tau, qdd) = (
        vec_of(&r["C"]),
        vec_of(&r["G"]),
        vec_of(&r["tau"]),
        vec_of(&r["qdd"]),
    );
    for i in 0..4 {
        assert!(M[i][i] > 0.0);
        for j in 0..4 {
            assert!((M[i][j] - M[j][i]).abs() < 1e-14, "M symmetric");
        }
        let Ma: f64 = (0..4).map(|j| M[i][j] * a[j]).sum();
        assert!(
            (tau[i] - (Ma + C[i] + G[i])).abs() < 1e-10,
            "tau = M a + C + G"
        );
        let Mq: f64 = (0..4).map(|j| M[i][j] * qdd[j]).sum();
        assert!(
            (Mq + C[i] + G[i] - tau_in[i]).abs() < 1e-10,
            "M qdd + C + G = tau_in"
        );
    }
    // C(q, v) v is quadratic in v; G is linear in the gravity vector and C does not see it.
    let v2: Vec<f64> = v.iter().map(|x| 2.0 * x).collect();
    let r2 = branched(path, &q, &v2, &["--gravity", "0,0,9.81"]);
    let (C2, G2) = (vec_of(&r2["C"]), vec_of(&r2["G"]));
    for i in 0..4 {
        assert!(
            (C2[i] - 4.0 * C[i]).abs() < 1e-10 * (1.0 + C[i].abs()),
            "C(2v) = 4 C(v)"
        );
        assert!(
            (G2[i] + G[i]).abs() < 1e-12 * (1.0 + G[i].abs()),
            "G(-g) = -G(g)"
        );
    }
    std::fs::remove_file(p).ok();
}
