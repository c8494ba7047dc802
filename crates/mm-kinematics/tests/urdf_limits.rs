//! The URDF loader's documented limits (module docs of `tree::urdf`, "Limits"): only
//! regular files of at most 16 MiB are read, the tree size is bounded before any work,
//! masses, inertias and lengths are bounded, axes are normalised without overflow, and
//! every message names the file and the link or joint with numbers in short form.
#![allow(non_snake_case)]
// The loader's own error type is returned as is (the helpers mirror its signatures).
#![allow(clippy::result_large_err)]

use mm_kinematics::tree::urdf::{
    MAX_INERTIA, MAX_LENGTH, MAX_MASS, MAX_MOVABLE_JOINTS, MAX_URDF_BYTES,
};
use mm_kinematics::tree::{frame_jacobian, Data, Joint, Model, UrdfError, UrdfProblem};
use nalgebra::Vector3;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// One revolute joint with a unit-mass link; `{AXIS}`, `{MASS}`, `{IXX}`, `{XYZ}` replaced.
const ONE: &str = r#"<robot name="one">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="{MASS}"/>
      <inertia ixx="{IXX}" iyy="0.1" izz="0.1"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="{XYZ}"/>
    <axis xyz="{AXIS}"/>
  </joint>
</robot>
"#;

fn one(axis: &str, mass: &str, ixx: &str, xyz: &str) -> Result<Model, UrdfError> {
    let text = ONE
        .replace("{AXIS}", axis)
        .replace("{MASS}", mass)
        .replace("{IXX}", ixx)
        .replace("{XYZ}", xyz);
    Model::from_urdf_str(&text, "one.urdf")
}

/// A serial chain of `n` revolute joints (unit links 0.1 m apart).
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

fn temp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("mm_urdf_limits_{}_{name}", std::process::id()))
}

/// Asserts `f` returns within `limit` (the loader must refuse, not read forever).
fn quickly<T>(limit: Duration, f: impl FnOnce() -> T) -> T {
    let t0 = Instant::now();
    let r = f();
    assert!(t0.elapsed() < limit, "took {:?}", t0.elapsed());
    r
}

#[test]
fn devices_are_refused_before_reading() {
    for dev in ["/dev/urandom", "/dev/zero"] {
        if !std::path::Path::new(dev).exists() {
            continue;
        }
        let e = quickly(Duration::from_secs(2), || Model::from_urdf_file(dev)).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, UrdfError::Io { .. }), "{msg}");
        assert!(
            msg.starts_with(&format!("{dev}: ")) && msg.contains("not a regular file"),
            "{msg}"
        );
    }
}

#[test]
fn fifo_and_folder_are_refused_without_blocking() {
    let dir = temp_path("folder");
    std::fs::create_dir_all(&dir).unwrap();
    let e = Model::from_urdf_file(&dir).unwrap_err();
    assert!(
        e.to_string().contains("not a regular file (a folder)"),
        "{e}"
    );

    let fifo = temp_path("fifo.urdf");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo {}", fifo.display());
    // Opening a FIFO without a writer blocks forever: the loader must not open it.
    let e = quickly(Duration::from_secs(2), || Model::from_urdf_file(&fifo)).unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
    std::fs::remove_file(&fifo).unwrap();
    std::fs::remove_dir(&dir).unwrap();
}

#[test]
fn files_and_texts_above_16_mib_are_refused_by_size() {
    let p = temp_path("huge.urdf");
    let f = std::fs::File::create(&p).unwrap();
    f.set_len(MAX_URDF_BYTES + 1).unwrap(); // sparse: nothing is written
    drop(f);
    let e = quickly(Duration::from_secs(2), || Model::from_urdf_file(&p)).unwrap_err();
    assert!(
        matches!(e, UrdfError::TooLarge { bytes, .. } if bytes == MAX_URDF_BYTES + 1),
        "{e}"
    );
    assert!(e.to_string().contains("16 MiB"), "{e}");
    std::fs::remove_file(&p).unwrap();

    let text = " ".repeat(MAX_URDF_BYTES as usize + 1);
    let e = Model::from_urdf_str(&text, "big.urdf").unwrap_err();
    assert!(matches!(e, UrdfError::TooLarge { .. }), "{e}");
}

#[test]
fn non_utf8_file_is_a_clear_error() {
    let p = temp_path("latin1.urdf");
    std::fs::write(&p, b"<robot name=\"\xe9\"/>").unwrap();
    let e = Model::from_urdf_file(&p).unwrap_err();
    assert!(e.to_string().contains("not UTF-8"), "{e}");
    std::fs::remove_file(&p).unwrap();
}

#[test]
fn tree_size_is_bounded_before_any_link_is_built() {
    let m = Model::from_urdf_str(&chain(MAX_MOVABLE_JOINTS), "chain.urdf").unwrap();
    assert_eq!(m.nv(), MAX_MOVABLE_JOINTS);
    let e = Model::from_urdf_str(&chain(MAX_MOVABLE_JOINTS + 1), "chain.urdf").unwrap_err();
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::TreeTooLarge {
            what: "movable joints",
            count: MAX_MOVABLE_JOINTS + 1,
            limit: MAX_MOVABLE_JOINTS
        })
    );
    assert!(
        e.to_string()
            .starts_with("chain.urdf:1: <robot name=\"chain\">"),
        "{e}"
    );
    // The 5000-joint chain of the bug report: refused at once.
    let big = chain(5000);
    let e = quickly(Duration::from_secs(2), || {
        Model::from_urdf_str(&big, "c.urdf")
    })
    .unwrap_err();
    assert!(e.to_string().contains("5000 movable joints"), "{e}");
}

#[test]
fn huge_axis_is_normalised_without_overflow() {
    let m = one("1e308 1e308 0", "1", "0.1", "0 0 0").unwrap();
    let want = Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt();
    let Joint::Revolute { axis } = m.body(0).joint() else {
        panic!("revolute expected")
    };
    assert!((axis - want).norm() < 1e-15, "{axis}");
    // Its Jacobian column equals the one of the same direction written `1 1 0`.
    let r = one("1 1 0", "1", "0.1", "0 0 0").unwrap();
    let q = [0.3];
    let ee = m.default_ee().unwrap();
    let (mut da, mut db) = (Data::new(&m), Data::new(&r));
    let Ja = frame_jacobian(&m, &mut da, &q, ee).unwrap().clone();
    let Jb = frame_jacobian(&r, &mut db, &q, ee).unwrap().clone();
    assert!(Ja.iter().all(|x| x.is_finite()));
    assert!((&Ja - &Jb).norm() < 1e-15, "{Ja} vs {Jb}");
    // Tiny but non-zero components scale up as well; exact zero stays an error.
    let t = one("0 -5e-300 0", "1", "0.1", "0 0 0");
    assert!(t.is_err(), "below 1e-12 is a zero axis");
    let e = one("0 0 0", "1", "0.1", "0 0 0").unwrap_err();
    assert_eq!(e.problem(), Some(&UrdfProblem::ZeroAxis));
    let m = one("0 0 -1e300", "1", "0.1", "0 0 0").unwrap();
    assert_eq!(*m.body(0).joint().axis(), -Vector3::z());
}

#[test]
fn mass_inertia_and_length_above_the_limits_are_refused_naming_the_link() {
    assert!(one("0 0 1", &MAX_MASS.to_string(), "0.1", "0 0 0").is_ok());
    let e = one("0 0 1", "1e308", "0.1", "0 0 0").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with("one.urdf:") && msg.contains("<link name=\"arm\"> <inertial> <mass>"),
        "{msg}"
    );
    assert!(
        msg.contains("mass = 1e308 exceeds the limit of 1e6 kg"),
        "{msg}"
    );

    assert!(one("0 0 1", "1", &MAX_INERTIA.to_string(), "0 0 0").is_ok());
    let e = one("0 0 1", "1", "-1e7", "0 0 0").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("<link name=\"arm\"> <inertial> <inertia>"),
        "{msg}"
    );
    assert!(msg.contains("inertia ixx = -1e7 exceeds"), "{msg}");

    assert!(one("0 0 1", "1", "0.1", &format!("{MAX_LENGTH} 0 0")).is_ok());
    let e = one("0 0 1", "1", "0.1", "0 1e300 0").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("<joint name=\"shoulder\"> <origin>"), "{msg}");
    assert!(
        msg.contains("xyz component 1 = 1e300 exceeds the limit of 10000 m"),
        "{msg}"
    );
}

#[test]
fn numbers_in_messages_are_short() {
    let e = one("0 0 1", "-1e308", "0.1", "0 0 0").unwrap_err();
    assert!(e.to_string().contains("negative mass -1e308 kg"), "{e}");
    let long = "9".repeat(400) + "x";
    let e = one("0 0 1", &long, "0.1", "0 0 0").unwrap_err();
    let msg = e.to_string();
    assert!(msg.len() < 200, "{} characters: {msg}", msg.len());
    assert!(msg.contains('…'), "{msg}");
}

#[test]
fn lookup_errors_name_the_file() {
    let m = one("0 0 1", "1", "0.1", "0 0 0").unwrap();
    assert_eq!(m.source(), "one.urdf");
    let e = m.joint_id("elbow").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("one.urdf: no movable joint `elbow`"),
        "{e}"
    );
}
