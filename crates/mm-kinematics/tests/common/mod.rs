//! An independent reading of URDF text for the tests: joints in file order and a
//! recursive reference FK straight from the XML (no `Model`).
#![allow(dead_code, non_snake_case)]

use mm_kinematics::algebra::{axis_angle_to_matrix, Transform};
use nalgebra::Vector3;
use std::collections::HashMap;

/// One URDF joint as written.
pub struct RawJoint {
    pub name: String,
    pub kind: String,
    pub parent: String,
    pub child: String,
    pub origin: Transform,
    pub axis: Vector3<f64>,
}

fn nums(s: Option<&str>, default: [f64; 3]) -> [f64; 3] {
    match s {
        None => default,
        Some(t) => {
            let v: Vec<f64> = t.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        }
    }
}

/// (root link, joints in file order).
pub fn raw_joints(text: &str) -> (String, Vec<RawJoint>) {
    let doc = roxmltree::Document::parse(text).unwrap();
    let robot = doc.root_element();
    let mut joints = Vec::new();
    for j in robot.children().filter(|c| c.has_tag_name("joint")) {
        let el = |t: &str| j.children().find(|c| c.has_tag_name(t));
        let origin = el("origin");
        let xyz = nums(origin.and_then(|o| o.attribute("xyz")), [0.0; 3]);
        let rpy = nums(origin.and_then(|o| o.attribute("rpy")), [0.0; 3]);
        let axis = nums(el("axis").and_then(|a| a.attribute("xyz")), [1.0, 0.0, 0.0]);
        joints.push(RawJoint {
            name: j.attribute("name").unwrap().into(),
            kind: j.attribute("type").unwrap().into(),
            parent: el("parent").unwrap().attribute("link").unwrap().into(),
            child: el("child").unwrap().attribute("link").unwrap().into(),
            origin: Transform::from_xyz_rpy(xyz, rpy),
            axis: Vector3::new(axis[0], axis[1], axis[2]),
        });
    }
    let links: Vec<String> = robot
        .children()
        .filter(|c| c.has_tag_name("link"))
        .map(|l| l.attribute("name").unwrap().to_string())
        .collect();
    let root = links
        .iter()
        .find(|l| joints.iter().all(|j| &j.child != *l))
        .unwrap()
        .clone();
    (root, joints)
}

/// Movable joint names, depth-first from the root, children in file order (recursive).
pub fn dfs_movable(root: &str, joints: &[RawJoint]) -> Vec<String> {
    fn go(link: &str, joints: &[RawJoint], out: &mut Vec<String>) {
        for j in joints.iter().filter(|j| j.parent == link) {
            if j.kind != "fixed" {
                out.push(j.name.clone());
            }
            go(&j.child, joints, out);
        }
    }
    let mut out = Vec::new();
    go(root, joints, &mut out);
    out
}

/// World pose of every link, with the joint positions given by name.
pub fn reference_fk(text: &str, q_of: &HashMap<String, f64>) -> HashMap<String, Transform> {
    let (root, joints) = raw_joints(text);
    let mut out = HashMap::new();
    fn go(
        link: &str,
        X: Transform,
        joints: &[RawJoint],
        q_of: &HashMap<String, f64>,
        out: &mut HashMap<String, Transform>,
    ) {
        out.insert(link.to_string(), X);
        for j in joints.iter().filter(|j| j.parent == link) {
            let q = q_of.get(&j.name).copied().unwrap_or(0.0);
            let a = j.axis.normalize();
            let motion = match j.kind.as_str() {
                "fixed" => Transform::identity(),
                "prismatic" => Transform::from_translation(a * q),
                _ => Transform::from_rotation(axis_angle_to_matrix(&a, q)),
            };
            go(&j.child, X * j.origin * motion, joints, q_of, out);
        }
    }
    go(&root, Transform::identity(), &joints, q_of, &mut out);
    out
}
