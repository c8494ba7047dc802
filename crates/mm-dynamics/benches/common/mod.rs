//! Models shared by the benches.
#![allow(dead_code)]

use mm_kinematics::tree::Model;

/// A serial chain of `n` revolute joints (axes cycling z, y, x, offsets 0.2 m) with
/// rotated inertials, as a URDF model.
pub fn chain(n: usize) -> Model {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>\n");
    for k in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{k}\"><inertial><origin xyz=\"0.05 0.01 0.1\" rpy=\"0.1 0.2 0.3\"/><mass value=\"{}\"/>\
             <inertia ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.04\"/></inertial></link>\n",
            1.0 + 0.1 * k as f64
        ));
        let axis = ["0 0 1", "0 1 0", "1 0 0"][k % 3];
        s.push_str(&format!(
            "<joint name=\"j{k}\" type=\"continuous\"><parent link=\"l{}\"/><child link=\"l{k}\"/>\
             <origin xyz=\"0 0.05 0.2\"/><axis xyz=\"{axis}\"/></joint>\n",
            k - 1
        ));
    }
    s.push_str("</robot>");
    Model::from_urdf_str(&s, "chain.urdf").expect("valid chain")
}

/// The thesis' planar model as a URDF tree (`[x_b, q1, q2]`, default inertials).
pub fn planar3() -> Model {
    let p = mm_kinematics::PlanarInertials::default();
    let urdf = format!(
        r#"<robot name="planar3"><link name="world"/>
  <link name="base"><inertial><mass value="{}"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="link1"><inertial><origin xyz="{} 0 0"/><mass value="{}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial></link>
  <link name="link2"><inertial><origin xyz="{} 0 0"/><mass value="{}"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial></link>
  <joint name="x_b" type="prismatic"><parent link="world"/><child link="base"/><axis xyz="1 0 0"/><limit lower="-100" upper="100" effort="1" velocity="1"/></joint>
  <joint name="q1" type="continuous"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/></joint>
  <joint name="q2" type="continuous"><parent link="link1"/><child link="link2"/><origin xyz="3.5 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"#,
        p.m0, p.c1, p.m1, p.i1, p.i1, p.c2, p.m2, p.i2, p.i2
    );
    Model::from_urdf_str(&urdf, "planar3.urdf").expect("valid planar3")
}

/// The benchmark models: name and model.
pub fn models() -> Vec<(String, Model)> {
    let mut v = vec![
        ("planar3".to_string(), planar3()),
        ("ur10".to_string(), mm_kinematics::robots::ur10()),
        (
            "ridgeback_ur10".to_string(),
            mm_kinematics::robots::ridgeback_ur10(),
        ),
    ];
    for n in [6, 12, 24, 48, 60] {
        v.push((format!("chain{n}"), chain(n)));
    }
    v
}

/// A fixed, non-trivial state for `n` coordinates.
pub fn state(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|i| 0.3 + 0.17 * i as f64).collect();
    let v = (0..n).map(|i| 0.5 - 0.09 * i as f64).collect();
    let a = (0..n).map(|i| -0.4 + 0.05 * i as f64).collect();
    (q, v, a)
}
