//! URDF inertial details change the dynamics exactly as physics says: fixed-joint merging
//! equals one unsplit body, and the `<inertial><origin rpy>` rotation of the tensor matters.
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_dynamics::*;
use mm_kinematics::tree::Model;
use nalgebra::{Matrix3, Vector3};

const HEAD: &str = r#"<robot name="r"><link name="a"/>"#;
const JOINTS: &str = r#"
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.4 0 0.1" rpy="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="c"/><child link="d"/><origin xyz="0 0 0.3"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#;
const TAIL: &str = r#"<link name="d"><inertial><mass value="0.7"/><origin xyz="0.05 0.02 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link></robot>"#;

fn link(name: &str, mass: f64, com: Vector3<f64>, rpy: [f64; 3], i: &Matrix3<f64>) -> String {
    format!(
        r#"<link name="{name}"><inertial><mass value="{mass}"/><origin xyz="{} {} {}" rpy="{} {} {}"/>
    <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>"#,
        com.x,
        com.y,
        com.z,
        rpy[0],
        rpy[1],
        rpy[2],
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    )
}

type Sample = (Vec<f64>, nalgebra::DMatrix<f64>, nalgebra::DVector<f64>);

fn dynamics_of(urdf: &str) -> (Model, Vec<Sample>) {
    let model = Model::from_urdf_str(urdf, "r.urdf").unwrap();
    let mut d = DynamicsData::new(&model);
    let mut out = Vec::new();
    for seed in 0..4 {
        let q = vec_seeded(seed, 3, -2.0, 2.0);
        let v = vec_seeded(seed + 9, 3, -2.0, 2.0);
        let a = vec_seeded(seed + 19, 3, -2.0, 2.0);
        let m = crba(&model, &mut d, &q).unwrap().clone();
        let tau = rnea(&model, &mut d, &q, &v, &a).unwrap().clone();
        out.push((q, m, tau));
    }
    (model, out)
}

fn body_b() -> String {
    link(
        "b",
        1.0,
        Vector3::new(0.2, 0.0, 0.0),
        [0.0; 3],
        &Matrix3::from_diagonal(&Vector3::new(0.01, 0.03, 0.03)),
    )
}

#[test]
fn fixed_joint_merging_equals_the_unsplit_body() {
    // Link c split into c (2 kg at (0, 0, 0.1)) and c2 (1 kg at (0.1, 0, 0) in c2, c2 fixed
    // at (0, 0.2, 0.15) in c): the merged body is computed here by hand (parallel axes).
    let (m1, com1, i1) = (
        2.0,
        Vector3::new(0.0, 0.0, 0.1),
        Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.01)),
    );
    let (m2, com2, i2) = (
        1.0,
        Vector3::new(0.1, 0.2, 0.15),
        Matrix3::from_diagonal(&Vector3::new(0.005, 0.004, 0.006)),
    );
    let split = format!(
        "{HEAD}{}{}{}<joint name=\"fix\" type=\"fixed\"><parent link=\"c\"/><child link=\"c2\"/><origin xyz=\"0 0.2 0.15\"/></joint>{JOINTS}{TAIL}",
        body_b(),
        link("c", m1, com1, [0.0; 3], &i1),
        link("c2", m2, Vector3::new(0.1, 0.0, 0.0), [0.0; 3], &i2),
    );
    let m = m1 + m2;
    let com = (com1 * m1 + com2 * m2) / m;
    let shift =
        |mass: f64, r: Vector3<f64>| (Matrix3::identity() * r.dot(&r) - r * r.transpose()) * mass;
    let i = i1 + shift(m1, com1 - com) + i2 + shift(m2, com2 - com);
    let merged = format!(
        "{HEAD}{}{}{JOINTS}{TAIL}",
        body_b(),
        link("c", m, com, [0.0; 3], &i)
    );
    let (ms, rs) = dynamics_of(&split);
    let (mm, rm) = dynamics_of(&merged);
    assert_eq!(ms.nv(), mm.nv());
    for ((_, m_s, t_s), (_, m_m, t_m)) in rs.iter().zip(&rm) {
        assert!(max_diff(m_s, m_m) < 1e-12, "M {:e}", max_diff(m_s, m_m));
        assert!(
            max_diff_v(t_s, t_m) < 1e-12,
            "tau {:e}",
            max_diff_v(t_s, t_m)
        );
    }
}

#[test]
fn inertial_origin_rotation_rotates_the_tensor() {
    let i_principal = Matrix3::from_diagonal(&Vector3::new(0.03, 0.05, 0.07));
    let rpy = [0.4, -0.3, 1.1];
    let R = mm_kinematics::algebra::rpy_to_matrix(rpy[0], rpy[1], rpy[2]);
    let com = Vector3::new(0.0, 0.1, 0.2);
    let rotated = format!(
        "{HEAD}{}{}{JOINTS}{TAIL}",
        body_b(),
        link("c", 2.0, com, rpy, &i_principal)
    );
    let explicit = format!(
        "{HEAD}{}{}{JOINTS}{TAIL}",
        body_b(),
        link("c", 2.0, com, [0.0; 3], &(R * i_principal * R.transpose()))
    );
    let ignored = format!(
        "{HEAD}{}{}{JOINTS}{TAIL}",
        body_b(),
        link("c", 2.0, com, [0.0; 3], &i_principal)
    );
    let (_, r_rot) = dynamics_of(&rotated);
    let (_, r_exp) = dynamics_of(&explicit);
    let (_, r_ign) = dynamics_of(&ignored);
    let mut differs = 0.0_f64;
    for ((a, b), c) in r_rot.iter().zip(&r_exp).zip(&r_ign) {
        assert!(max_diff(&a.1, &b.1) < 1e-12);
        assert!(max_diff_v(&a.2, &b.2) < 1e-12);
        differs = differs.max(max_diff(&a.1, &c.1));
    }
    assert!(
        differs > 1e-3,
        "ignoring rpy would not change M: {differs:e}"
    );
}
