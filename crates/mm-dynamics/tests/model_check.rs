//! The construction-time model check: joints that move no mass are named, models whose
//! every joint moves mass pass, and the check agrees with the mass matrix itself.
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_core::MmError;
use mm_dynamics::*;
use mm_kinematics::testing::random_urdf;
use mm_kinematics::tree::Model;
use nalgebra::Vector3;
use proptest::prelude::*;
use std::sync::Arc;

/// A two-link arm `a -j1-> b -j2-> c` whose leaf link `c` has the given `<inertial>`
/// (empty string: none) and joint `j2` the given type.
fn two_links(j2_type: &str, leaf_inertial: &str) -> Model {
    let urdf = format!(
        r#"<robot name="r">
      <link name="a"/>
      <link name="b"><inertial><mass value="2"/><origin xyz="0.1 0 0"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="c">{leaf_inertial}</link>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="{j2_type}"><parent link="b"/><child link="c"/><origin xyz="0.5 0 0"/>
        <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#
    );
    Model::from_urdf_str(&urdf, "r.urdf").unwrap()
}

const POINT_MASS_ON_Y: &str = r#"<inertial><mass value="1"/><origin xyz="0 0.3 0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
const ROTOR_ONLY: &str = r#"<inertial><mass value="0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
const FULL: &str = r#"<inertial><mass value="0.5"/><origin xyz="0 0.3 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn no_mass(joint: &str, link: &str, what: &'static str) -> Result<(), DynamicsModelError> {
    Err(DynamicsModelError::NoMass {
        joint: joint.into(),
        link: link.into(),
        what,
    })
}

#[test]
fn built_in_robots_and_test_models_pass_the_check() {
    for (name, model) in models() {
        assert_eq!(check_model(&model), Ok(()), "{name}");
    }
    for (file, urdf) in [
        ("spatial6.urdf", mm_kinematics::spatial::SPATIAL6_URDF),
        ("planar3.urdf", mm_kinematics::planar::PLANAR3_URDF),
    ] {
        let model = Model::from_urdf_str(urdf, file).unwrap();
        assert_eq!(check_model(&model), Ok(()), "{file}");
    }
}

#[test]
fn joints_that_move_no_mass_are_named_with_their_link() {
    let revolute = "inertia about the joint axis";
    assert_eq!(
        check_model(&two_links("continuous", "")),
        no_mass("j2", "c", revolute)
    );
    // A point mass on the joint axis (y through the joint origin) has no inertia about it.
    assert_eq!(
        check_model(&two_links("continuous", POINT_MASS_ON_Y)),
        no_mass("j2", "c", revolute)
    );
    assert_eq!(
        check_model(&two_links("prismatic", "")),
        no_mass("j2", "c", "mass")
    );
    // Rotational inertia alone is no mass for a prismatic joint …
    assert_eq!(
        check_model(&two_links("prismatic", ROTOR_ONLY)),
        no_mass("j2", "c", "mass")
    );
    // … but is inertia for a revolute one; and a point mass is mass for a prismatic one.
    assert_eq!(check_model(&two_links("continuous", ROTOR_ONLY)), Ok(()));
    assert_eq!(
        check_model(&two_links("prismatic", POINT_MASS_ON_Y)),
        Ok(())
    );
    assert_eq!(check_model(&two_links("continuous", FULL)), Ok(()));
    let msg = check_model(&two_links("continuous", ""))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("'j2'") && msg.contains("'c'"), "{msg}");
}

#[test]
fn a_massless_joint_body_with_mass_beyond_it_passes() {
    // The mobile base pattern: massless intermediate bodies of the x/y/yaw joints carry the
    // massive base (ridgeback_ur10 is such a model; here the smallest case).
    let urdf = r#"<robot name="r">
      <link name="a"/><link name="mid"/>
      <link name="b"><inertial><mass value="2"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <joint name="x" type="prismatic"><parent link="a"/><child link="mid"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="yaw" type="continuous"><parent link="mid"/><child link="b"/><axis xyz="0 0 1"/></joint>
    </robot>"#;
    assert_eq!(
        check_model(&Model::from_urdf_str(urdf, "r.urdf").unwrap()),
        Ok(())
    );
}

#[test]
fn tree_dynamics_checks_the_model_with_named_or_copy_errors() {
    let bad = two_links("continuous", "");
    let g = Vector3::new(0.0, 0.0, -9.81);
    match TreeDynamics::checked(bad.clone(), g) {
        Err(DynamicsModelError::NoMass { joint, link, .. }) => {
            assert_eq!((joint.as_str(), link.as_str()), ("j2", "c"))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        TreeDynamics::new(bad, g),
        Err(MmError::Singular { measure, .. }) if measure == 0.0
    ));
    let good = two_links("continuous", FULL);
    assert!(matches!(
        TreeDynamics::checked(good.clone(), Vector3::new(f64::NAN, 0.0, 0.0)),
        Err(DynamicsModelError::Invalid(MmError::NonFinite { .. }))
    ));
    assert!(matches!(
        TreeDynamics::new(good, Vector3::new(0.0, f64::INFINITY, 0.0)),
        Err(MmError::NonFinite { .. })
    ));
}

#[test]
fn tree_dynamics_shares_an_arc_model_and_accepts_a_model_by_value() {
    let g = Vector3::new(0.0, 0.0, -9.81);
    let shared = Arc::new(mm_kinematics::robots::ur10());
    let a = TreeDynamics::new(Arc::clone(&shared), g).unwrap();
    let b = a.clone();
    assert!(Arc::ptr_eq(a.shared_model(), &shared));
    assert!(Arc::ptr_eq(b.shared_model(), &shared));
    let by_value = TreeDynamics::new(mm_kinematics::robots::ur10(), g).unwrap();
    assert_eq!(by_value.model().nv(), 6);
    assert!(!Arc::ptr_eq(by_value.shared_model(), &shared));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Oracle: the CRBA. A model passes iff M(q) has no (numerically) zero diagonal entry
    /// at a random q; for a named joint the whole M column is zero.
    #[test]
    fn random_trees_check_agrees_with_the_mass_matrix(seed in any::<u64>(), links in 2usize..14) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let mut d = DynamicsData::new(&model);
        let q = vec_seeded(seed, model.nq(), -3.0, 3.0);
        let m = crba(&model, &mut d, &q).unwrap().clone();
        let tol = 1e-12 * (1.0 + m.amax());
        let zero_diag: Vec<usize> = (0..model.nv()).filter(|&k| m[(k, k)] <= tol).collect();
        match check_model(&model) {
            Ok(()) => prop_assert!(zero_diag.is_empty(), "passed with zero M_kk at {zero_diag:?}"),
            Err(DynamicsModelError::NoMass { joint, .. }) => {
                let k = model.bodies().iter().position(|b| b.joint_name() == joint).unwrap();
                let kv = model.body(k).idx_v();
                prop_assert!(m.column(kv).amax() <= tol, "{joint}: column {}", m.column(kv));
            }
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

#[test]
fn random_trees_include_models_that_pass_and_models_that_fail_the_check() {
    // Keeps the property above from holding vacuously.
    let (mut pass, mut fail) = (0, 0);
    for seed in 0..64 {
        let model = Model::from_urdf_str(&random_urdf(seed, 8), "random.urdf").unwrap();
        match check_model(&model) {
            Ok(()) => pass += 1,
            Err(_) => fail += 1,
        }
    }
    assert!(pass > 0 && fail > 0, "pass {pass}, fail {fail}");
}
