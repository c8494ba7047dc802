//! The URDF loader: errors for each broken case, fixed-joint merging, inertial origins,
//! coordinate order.
#![allow(non_snake_case)]

mod common;

use mm_kinematics::algebra::{rpy_to_matrix, Inertia, Transform};
use mm_kinematics::testing::{assert_close, random_urdf};
use mm_kinematics::tree::{fk, frame_pose, Data, Joint, Model, UrdfError, UrdfProblem};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// A valid two-joint robot; tests break one piece of it at a time.
const GOOD: &str = r#"<?xml version="1.0"?>
<robot name="good">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="l2"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
"#;

fn broken(from: &str, to: &str) -> UrdfError {
    assert!(GOOD.contains(from), "test bug: {from:?} not in GOOD");
    let text = GOOD.replacen(from, to, 1);
    Model::from_urdf_str(&text, "broken.urdf").expect_err("should be rejected")
}

/// Asserts the message names the file, the line and the element.
fn assert_names(e: &UrdfError, line: u32, element: &str) {
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("broken.urdf:{line}:")), "{msg}");
    assert!(msg.contains(element), "{msg} does not name {element}");
    assert_eq!(e.line(), Some(line), "{msg}");
}

#[test]
fn good_urdf_loads_with_limits_axes_and_default_ee() {
    let m = Model::from_urdf_str(GOOD, "good.urdf").unwrap();
    assert_eq!((m.nq(), m.nv(), m.nbodies()), (2, 2, 2));
    assert_eq!(m.body(0).limits().lower, Some(-1.0));
    assert_eq!(m.body(0).limits().velocity, Some(2.0));
    assert_eq!(m.body(1).limits().upper, None);
    assert!(matches!(m.body(1).joint(), Joint::Prismatic { .. }));
    assert_eq!(m.frame(m.default_ee().unwrap()).name(), "l2");
    assert_eq!(m.root_name(), "base");
}

#[test]
fn xml_syntax_error_names_the_line_and_column() {
    let e = Model::from_urdf_str(
        "<robot name=\"x\">\n  <link name=\"a\">\n</robot>",
        "bad.urdf",
    )
    .unwrap_err();
    assert!(matches!(e, UrdfError::Xml { line: 3, .. }), "{e}");
    assert!(e.to_string().starts_with("bad.urdf:3:"), "{e}");
}

#[test]
fn missing_parent_or_child_is_an_error_naming_the_joint() {
    let e = broken("    <parent link=\"base\"/>\n", "");
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::MissingElement("parent".into()))
    );
    assert_names(&e, 12, "joint name=\"j1\"");
    let e = broken("    <child link=\"l2\"/>\n", "");
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::MissingElement("child".into()))
    );
    assert_names(&e, 19, "joint name=\"j2\"");
    let e = broken("<parent link=\"base\"/>", "<parent/>");
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::MissingAttribute("link".into()))
    );
    assert_names(&e, 13, "<joint name=\"j1\"> <parent>");
}

#[test]
fn unknown_link_is_an_error_naming_it() {
    let e = broken("<child link=\"l2\"/>", "<child link=\"nowhere\"/>");
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::UnknownLink("nowhere".into()))
    );
    assert_names(&e, 19, "joint name=\"j2\"");
    assert!(e.to_string().contains("nowhere"));
}

#[test]
fn cycle_is_an_error() {
    // l2 → base closes the loop base → l1 → l2 → base: no root left.
    let text = GOOD.replace(
        "</robot>",
        "  <joint name=\"j3\" type=\"fixed\"><parent link=\"l2\"/><child link=\"base\"/></joint>\n</robot>",
    );
    let e = Model::from_urdf_str(&text, "broken.urdf").unwrap_err();
    assert!(matches!(e.problem(), Some(UrdfProblem::Cycle(_))), "{e}");
    assert!(e.to_string().contains("cycle"), "{e}");
    // a detached loop beside a valid root
    let text = GOOD.replace(
        "</robot>",
        "  <link name=\"x\"/><link name=\"y\"/>\n  <joint name=\"jx\" type=\"fixed\"><parent link=\"x\"/><child link=\"y\"/></joint>\n  <joint name=\"jy\" type=\"fixed\"><parent link=\"y\"/><child link=\"x\"/></joint>\n</robot>",
    );
    let e = Model::from_urdf_str(&text, "broken.urdf").unwrap_err();
    assert!(matches!(e.problem(), Some(UrdfProblem::Cycle(_))), "{e}");
    // self loop
    let e = broken("<child link=\"l2\"/>", "<child link=\"l1\"/>");
    assert!(matches!(e.problem(), Some(UrdfProblem::Cycle(_))), "{e}");
}

#[test]
fn link_with_two_parents_is_an_error() {
    let e = broken(
        "<parent link=\"l1\"/>\n    <child link=\"l2\"/>",
        "<parent link=\"base\"/>\n    <child link=\"l1\"/>",
    );
    assert!(
        matches!(e.problem(), Some(UrdfProblem::TwoParents { .. })),
        "{e}"
    );
    assert_names(&e, 19, "joint name=\"j2\"");
}

#[test]
fn two_roots_is_an_error_naming_both() {
    let e = broken(
        "  <link name=\"l2\"/>\n",
        "  <link name=\"l2\"/>\n  <link name=\"stray\"/>\n",
    );
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::MultipleRoots("base".into(), "stray".into()))
    );
    assert_names(&e, 12, "link name=\"stray\"");
}

#[test]
fn unknown_and_unsupported_joint_types_are_clear_errors() {
    let e = broken("type=\"prismatic\"", "type=\"hinge\"");
    assert_eq!(
        e.problem(),
        Some(&UrdfProblem::UnknownJointType("hinge".into()))
    );
    assert_names(&e, 19, "joint name=\"j2\"");
    for t in ["floating", "planar"] {
        let e = broken("type=\"prismatic\"", &format!("type=\"{t}\""));
        assert!(
            matches!(e.problem(), Some(UrdfProblem::Unsupported(_))),
            "{e}"
        );
        assert!(
            e.to_string().contains("unsupported") && e.to_string().contains(t),
            "{e}"
        );
    }
    let e = broken(
        "    <axis xyz=\"1 0 0\"/>",
        "    <axis xyz=\"1 0 0\"/>\n    <mimic joint=\"j1\"/>",
    );
    assert!(
        matches!(e.problem(), Some(UrdfProblem::Unsupported(_))),
        "{e}"
    );
    assert_names(&e, 24, "<joint name=\"j2\"> <mimic>");
}

#[test]
fn negative_mass_is_an_error() {
    let e = broken("<mass value=\"1.0\"/>", "<mass value=\"-1.0\"/>");
    assert_eq!(e.problem(), Some(&UrdfProblem::NegativeMass(-1.0)));
    assert_names(&e, 7, "<link name=\"l1\"> <inertial> <mass>");
}

#[test]
fn negative_principal_moment_is_an_error() {
    let e = broken("ixx=\"0.01\"", "ixx=\"-0.01\"");
    assert!(
        matches!(e.problem(), Some(UrdfProblem::InvalidInertia(_))),
        "{e}"
    );
    assert!(e.to_string().contains("positive semi-definite"), "{e}");
    assert_names(&e, 8, "<link name=\"l1\"> <inertial> <inertia>");
}

#[test]
fn degenerate_and_triangle_violating_inertias_are_accepted_like_real_robot_files() {
    // Izz > Ixx + Iyy (CAD rounding) and a zero moment (thin rod) both load.
    assert!(Model::from_urdf_str(&GOOD.replace("izz=\"0.01\"", "izz=\"0.05\""), "t.urdf").is_ok());
    assert!(Model::from_urdf_str(&GOOD.replace("izz=\"0.01\"", "izz=\"0\""), "t.urdf").is_ok());
}

#[test]
fn non_finite_and_malformed_numbers_are_errors() {
    let e = broken("xyz=\"0 0 0.5\"", "xyz=\"0 nan 0.5\"");
    assert!(
        matches!(e.problem(), Some(UrdfProblem::BadNumber { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("not finite"), "{e}");
    assert_names(&e, 15, "<joint name=\"j1\"> <origin>");
    let e = broken("xyz=\"0 0 0.5\"", "xyz=\"0 0\"");
    assert!(e.to_string().contains("expected 3 numbers"), "{e}");
    let e = broken("rpy=\"0 0 0\"", "rpy=\"0 zero 0\"");
    assert!(
        e.to_string().contains("rpy") && e.to_string().contains("not a number"),
        "{e}"
    );
    let e = broken("<mass value=\"1.0\"/>", "<mass value=\"inf\"/>");
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = broken("lower=\"-1\"", "lower=\"2\"");
    assert!(
        matches!(e.problem(), Some(UrdfProblem::InvalidLimit(_))),
        "{e}"
    );
    assert_names(&e, 17, "<joint name=\"j1\"> <limit>");
}

#[test]
fn zero_axis_is_an_error_and_axes_are_normalised() {
    let e = broken("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 0 0\"/>");
    assert_eq!(e.problem(), Some(&UrdfProblem::ZeroAxis));
    assert_names(&e, 23, "<joint name=\"j2\"> <axis>");
    let text = GOOD.replacen("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 3 4\"/>", 1);
    let m = Model::from_urdf_str(&text, "x.urdf").unwrap();
    assert_close(
        m.body(1).joint().axis(),
        &Vector3::new(0.0, 0.6, 0.8),
        1e-15,
    );
    // default axis is x
    let text = GOOD.replacen("    <axis xyz=\"1 0 0\"/>\n", "", 1);
    let m = Model::from_urdf_str(&text, "x.urdf").unwrap();
    assert_eq!(*m.body(1).joint().axis(), Vector3::x());
}

#[test]
fn duplicate_names_and_missing_files_are_errors() {
    let e = broken("<link name=\"l2\"/>", "<link name=\"l1\"/>");
    assert!(
        matches!(e.problem(), Some(UrdfProblem::Duplicate { .. })),
        "{e}"
    );
    let e = broken("name=\"j2\"", "name=\"j1\"");
    assert!(
        matches!(e.problem(), Some(UrdfProblem::Duplicate { .. })),
        "{e}"
    );
    let e = Model::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/robot.urdf: cannot read"),
        "{e}"
    );
    let e = Model::from_urdf_str("<robut/>", "r.urdf").unwrap_err();
    assert_eq!(e.problem(), Some(&UrdfProblem::NotARobot));
}

#[test]
fn visual_collision_dynamics_gazebo_and_transmission_are_ignored() {
    let text = GOOD
        .replacen(
            "  <link name=\"l2\"/>",
            "  <link name=\"l2\"><visual><geometry><box size=\"1 1 1\"/></geometry></visual><collision><geometry><sphere radius=\"1\"/></geometry></collision></link>\n  <gazebo reference=\"l2\"><material>Gazebo/Red</material></gazebo>\n  <transmission name=\"t\"><type>x</type></transmission>",
            1,
        )
        .replacen("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"1 0 0\"/><dynamics damping=\"0.1\"/>", 1);
    let a = Model::from_urdf_str(&text, "x.urdf").unwrap();
    let b = Model::from_urdf_str(GOOD, "x.urdf").unwrap();
    assert_eq!(a.bodies(), b.bodies());
}

/// Children are numbered depth-first, in the order their joints appear in the file.
#[test]
fn coordinates_are_depth_first_with_children_in_file_order() {
    let text = r#"<robot name="tree">
      <link name="r"/><link name="a"/><link name="a1"/><link name="a2"/><link name="b"/>
      <link name="b1"/><link name="f"/>
      <joint name="jb" type="revolute"><parent link="r"/><child link="b"/></joint>
      <joint name="ja2" type="revolute"><parent link="a"/><child link="a2"/></joint>
      <joint name="jf" type="fixed"><parent link="r"/><child link="f"/></joint>
      <joint name="ja" type="revolute"><parent link="f"/><child link="a"/></joint>
      <joint name="jb1" type="revolute"><parent link="b"/><child link="b1"/></joint>
      <joint name="ja1" type="revolute"><parent link="a"/><child link="a1"/></joint>
    </robot>"#;
    let m = Model::from_urdf_str(text, "tree.urdf").unwrap();
    let names: Vec<&str> = m.joint_names().collect();
    assert_eq!(names, ["jb", "jb1", "ja", "ja2", "ja1"]);
    let parents: Vec<Option<usize>> = m.bodies().iter().map(|b| b.parent()).collect();
    assert_eq!(parents, [None, Some(0), None, Some(2), Some(2)]);
    // several leaves: no default end-effector
    assert_eq!(m.default_ee(), None);
}

const SPLIT: &str = r#"<robot name="split">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0.1 -0.05 0.2" rpy="0.3 0.2 -0.4"/>
      <mass value="2.0"/>
      <inertia ixx="0.05" ixy="0.004" ixz="-0.002" iyy="0.06" iyz="0.001" izz="0.03"/>
    </inertial>
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.0 0.02 0.15" rpy="-0.7 0.1 1.2"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.025" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <joint name="weld" type="fixed">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="0.05 0 0.4" rpy="0.5 -0.3 0.9"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="lower"/><child link="tip"/>
    <origin xyz="0 0.1 0.3" rpy="0.2 0 0"/><axis xyz="1 0 0"/>
  </joint>
</robot>"#;

fn inertial_matrix(xyz: [f64; 3], rpy: [f64; 3], m: f64, i: Matrix3<f64>) -> Matrix6<f64> {
    // spatial inertia about the inertial frame, moved by X* I X⁻¹ (matrix route)
    let x = Transform::from_xyz_rpy(xyz, rpy);
    x.force_matrix()
        * Inertia::new(m, Vector3::zeros(), i).to_matrix()
        * x.inverse().motion_matrix()
}

#[test]
fn fixed_joint_merging_adds_spatial_inertias_in_the_body_frame() {
    let m = Model::from_urdf_str(SPLIT, "split.urdf").unwrap();
    assert_eq!(m.nv(), 2);
    let upper = inertial_matrix(
        [0.1, -0.05, 0.2],
        [0.3, 0.2, -0.4],
        2.0,
        Matrix3::new(0.05, 0.004, -0.002, 0.004, 0.06, 0.001, -0.002, 0.001, 0.03),
    );
    let weld = Transform::from_xyz_rpy([0.05, 0.0, 0.4], [0.5, -0.3, 0.9]);
    let lower = weld.force_matrix()
        * inertial_matrix(
            [0.0, 0.02, 0.15],
            [-0.7, 0.1, 1.2],
            1.5,
            Matrix3::from_diagonal(&Vector3::new(0.02, 0.025, 0.01)),
        )
        * weld.inverse().motion_matrix();
    assert_close(&m.body(0).inertia().to_matrix(), &(upper + lower), 1e-12);
    assert!((m.body(0).inertia().mass - 3.5).abs() < 1e-15);
    // the merged link keeps its frame, and the next joint hangs off it
    let lower_frame = m.frame_id("lower").unwrap();
    assert_eq!(m.frame(lower_frame).body(), Some(0));
    assert_eq!(m.body(1).parent(), Some(0));
}

#[test]
fn split_link_and_merged_link_have_the_same_inertia_and_frames() {
    let split = Model::from_urdf_str(SPLIT, "split.urdf").unwrap();
    // Write the merged body as one link: its inertial from the merged (m, c, I_c).
    let I = split.body(0).inertia();
    let c = I.com;
    let t = I.rot_inertia_com;
    let merged_link = format!(
        r#"<link name="upper">
    <inertial>
      <origin xyz="{} {} {}" rpy="0 0 0"/>
      <mass value="{}"/>
      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>
    </inertial>
  </link>"#,
        c.x,
        c.y,
        c.z,
        I.mass,
        t[(0, 0)],
        t[(0, 1)],
        t[(0, 2)],
        t[(1, 1)],
        t[(1, 2)],
        t[(2, 2)]
    );
    let start = SPLIT.find("<link name=\"upper\">").unwrap();
    let end = SPLIT.find("<link name=\"tip\"/>").unwrap();
    let text = format!(
        "{}{}\n  <link name=\"lower\"/>\n  {}",
        &SPLIT[..start],
        merged_link,
        &SPLIT[end..]
    );
    let merged = Model::from_urdf_str(&text, "merged.urdf").unwrap();
    assert_close(&merged.body(0).inertia().to_matrix(), &I.to_matrix(), 1e-12);
    let (mut ds, mut dm) = (Data::new(&split), Data::new(&merged));
    let q = [0.7, -1.1];
    fk(&split, &mut ds, &q).unwrap();
    fk(&merged, &mut dm, &q).unwrap();
    for name in ["base", "upper", "lower", "tip"] {
        let a = frame_pose(&split, &ds, split.frame_id(name).unwrap()).unwrap();
        let b = frame_pose(&merged, &dm, merged.frame_id(name).unwrap()).unwrap();
        assert_close(&a.translation, &b.translation, 1e-14);
        assert_close(&a.rotation, &b.rotation, 1e-14);
    }
}

#[test]
fn inertial_origin_rpy_rotates_the_inertia_tensor() {
    let (r, p, y) = (0.4, -0.9, 2.1);
    let d = Matrix3::from_diagonal(&Vector3::new(0.03, 0.05, 0.07));
    let rot = rpy_to_matrix(r, p, y);
    let full = rot * d * rot.transpose();
    let link = |rpy: String, i: Matrix3<f64>| {
        format!(
            r#"<robot name="r"><link name="a"/><link name="b"><inertial><origin xyz="0.1 0.2 0.3" rpy="{rpy}"/><mass value="2"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>
            <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>"#,
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)]
        )
    };
    let a = Model::from_urdf_str(&link(format!("{r} {p} {y}"), d), "a.urdf").unwrap();
    let b = Model::from_urdf_str(&link("0 0 0".into(), full), "b.urdf").unwrap();
    assert_close(&a.body(0).inertia().rot_inertia_com, &full, 1e-15);
    assert_close(
        &a.body(0).inertia().to_matrix(),
        &b.body(0).inertia().to_matrix(),
        1e-15,
    );
    assert_close(&a.body(0).inertia().com, &Vector3::new(0.1, 0.2, 0.3), 0.0);
}

/// Turning every fixed joint of a random tree into a (zero-angle) continuous joint
/// must not change the spatial inertia of the whole robot in the world, nor any frame.
#[test]
fn merging_fixed_joints_of_random_trees_preserves_world_inertia_and_frames() {
    for seed in 0..60u64 {
        let text = random_urdf(seed, 2 + (seed as usize % 11));
        let unfixed = text.replace("type=\"fixed\"", "type=\"continuous\"");
        let a = Model::from_urdf_str(&text, "a.urdf").unwrap();
        let b = Model::from_urdf_str(&unfixed, "b.urdf").unwrap();
        let qa: Vec<f64> = (0..a.nq()).map(|k| 0.3 * k as f64 - 1.0).collect();
        let qb: Vec<f64> = b
            .joint_names()
            .map(|n| a.joint_names().position(|m| m == n).map_or(0.0, |k| qa[k]))
            .collect();
        let (mut da, mut db) = (Data::new(&a), Data::new(&b));
        fk(&a, &mut da, &qa).unwrap();
        fk(&b, &mut db, &qb).unwrap();
        let world = |m: &Model, d: &Data| {
            let mut s = m.root_inertia().to_matrix();
            for (i, body) in m.bodies().iter().enumerate() {
                let x = d.body_placement(i);
                s += x.force_matrix() * body.inertia().to_matrix() * x.inverse().motion_matrix();
            }
            s
        };
        assert_close(&world(&a, &da), &world(&b, &db), 1e-10);
        assert!((a.total_mass() - b.total_mass()).abs() < 1e-12);
        for f in a.frames() {
            let fa = frame_pose(&a, &da, a.frame_id(f.name()).unwrap()).unwrap();
            let fb = frame_pose(&b, &db, b.frame_id(f.name()).unwrap()).unwrap();
            assert_close(&fa.translation, &fb.translation, 1e-12);
            assert_close(&fa.rotation, &fb.rotation, 1e-12);
        }
    }
}

/// The coordinate order of random trees equals a recursive depth-first walk of the XML
/// (children in file order), and bodies are stored parents first.
#[test]
fn coordinate_order_of_random_trees_equals_recursive_depth_first_walk() {
    for seed in 0..200u64 {
        let text = random_urdf(seed, 1 + (seed as usize % 16));
        let m = Model::from_urdf_str(&text, "r.urdf").unwrap();
        let (root, joints) = common::raw_joints(&text);
        let names: Vec<String> = m.joint_names().map(String::from).collect();
        assert_eq!(names, common::dfs_movable(&root, &joints), "seed {seed}");
        assert_eq!(m.root_name(), root);
        for (i, b) in m.bodies().iter().enumerate() {
            assert!(b.parent().is_none_or(|p| p < i));
            assert_eq!((b.idx_q(), b.idx_v()), (i, i));
        }
    }
}
