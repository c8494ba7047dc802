//! The closed-form thesis models agree with the URDF-tree implementation of the same robots
//! (`models/planar3.urdf`, `models/spatial6.urdf`): FK, Jacobians (with the column
//! permutation between the thesis order and the tree's base-first order) and J̇q̇, to 1e-12;
//! and the URDF inertials are the documented defaults.
#![allow(non_snake_case)]

use mm_core::Kinematics;
use mm_kinematics::planar::{PlanarInertials, PlanarModel, PLANAR3_URDF};
use mm_kinematics::spatial::{SpatialModel, SPATIAL6_URDF};
use mm_kinematics::tree::{fk_frame, frame_jacobian, frame_jdot_v, Data, Model};
use nalgebra::{DMatrix, Isometry3, Vector3, Vector6};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Closed-form coordinate `i` is tree coordinate `perm[i]`.
const PLANAR_PERM: [usize; 3] = [1, 2, 0];
const SPATIAL_PERM: [usize; 6] = [3, 4, 5, 0, 1, 2];

fn to_tree<const N: usize>(x: &[f64; N], perm: &[usize; N]) -> [f64; N] {
    let mut t = [0.0; N];
    for i in 0..N {
        t[perm[i]] = x[i];
    }
    t
}

fn compare<const N: usize>(
    closed: &mut dyn Kinematics,
    tree: &Model,
    q: &[f64; N],
    v: &[f64; N],
    perm: &[usize; N],
) -> Result<(), TestCaseError> {
    let mut data = Data::new(tree);
    let ee = tree.default_ee().unwrap();
    let (qt, vt) = (to_tree(q, perm), to_tree(v, perm));

    let mut x = Isometry3::identity();
    closed.ee_pose(q, &mut x).unwrap();
    let xt = fk_frame(tree, &mut data, &qt, ee).unwrap();
    prop_assert!((x.translation.vector - xt.translation).norm() < 1e-12);
    let R = x.rotation.to_rotation_matrix();
    prop_assert!((R.matrix() - xt.rotation).norm() < 1e-12);

    let mut j = DMatrix::zeros(6, N);
    closed.ee_jacobian(q, &mut j).unwrap();
    let jt = frame_jacobian(tree, &mut data, &qt, ee).unwrap();
    for i in 0..N {
        for r in 0..6 {
            prop_assert!(
                (j[(r, i)] - jt[(r, perm[i])]).abs() < 1e-12,
                "J[{}, {}] = {} vs tree {}",
                r,
                i,
                j[(r, i)],
                jt[(r, perm[i])]
            );
        }
    }

    let mut dj = Vector6::zeros();
    closed.ee_jdot_v(q, v, &mut dj).unwrap();
    let djt = frame_jdot_v(tree, &mut data, &qt, &vt, ee).unwrap();
    prop_assert!((dj - djt).norm() < 1e-12, "J̇v {:?} vs tree {:?}", dj, djt);
    Ok(())
}

proptest! {
    #[test]
    fn planar_closed_form_equals_planar3_urdf_tree(
        q in (-PI..PI, -PI..PI, -10.0..10.0f64), v in proptest::array::uniform3(-2.0..2.0f64)
    ) {
        let tree = Model::from_urdf_str(PLANAR3_URDF, "planar3.urdf").unwrap();
        let mut m = PlanarModel::default();
        compare(&mut m, &tree, &[q.0, q.1, q.2], &v, &PLANAR_PERM)?;
    }

    #[test]
    fn spatial_closed_form_equals_spatial6_urdf_tree(
        arm in proptest::array::uniform3(-PI..PI),
        base in (-5.0..5.0f64, -5.0..5.0f64, -PI..PI),
        v in proptest::array::uniform6(-2.0..2.0f64)
    ) {
        let tree = Model::from_urdf_str(SPATIAL6_URDF, "spatial6.urdf").unwrap();
        let mut m = SpatialModel::default();
        let q = [arm[0], arm[1], arm[2], base.0, base.1, base.2];
        compare(&mut m, &tree, &q, &v, &SPATIAL_PERM)?;
    }
}

#[test]
fn urdf_coordinates_are_base_first_with_the_documented_joint_names() {
    let p = Model::from_urdf_str(PLANAR3_URDF, "planar3.urdf").unwrap();
    let names: Vec<&str> = p.joint_names().collect();
    assert_eq!(names, ["base_x_joint", "shoulder_joint", "elbow_joint"]);
    assert_eq!(p.frame(p.default_ee().unwrap()).name(), "ee_link");
    let s = Model::from_urdf_str(SPATIAL6_URDF, "spatial6.urdf").unwrap();
    let names: Vec<&str> = s.joint_names().collect();
    assert_eq!(
        names,
        [
            "base_x_joint",
            "base_y_joint",
            "base_theta_joint",
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint"
        ]
    );
    assert_eq!(s.frame(s.default_ee().unwrap()).name(), "ee_link");
}

#[test]
fn planar3_urdf_inertials_are_the_planar_inertials_defaults() {
    let tree = Model::from_urdf_str(PLANAR3_URDF, "planar3.urdf").unwrap();
    let d = PlanarInertials::default();
    let b = tree.bodies();
    assert_eq!(b.len(), 3);
    assert_eq!(b[0].inertia().mass, d.m0);
    assert_eq!(b[1].inertia().mass, d.m1);
    assert_eq!(b[2].inertia().mass, d.m2);
    assert!((b[1].inertia().com - Vector3::new(d.c1, 0.0, 0.0)).norm() < 1e-15);
    assert!((b[2].inertia().com - Vector3::new(d.c2, 0.0, 0.0)).norm() < 1e-15);
    assert!((b[1].inertia().rot_inertia_com[(2, 2)] - d.i1).abs() < 1e-12);
    assert!((b[2].inertia().rot_inertia_com[(2, 2)] - d.i2).abs() < 1e-12);
    assert!((tree.total_mass() - (d.m0 + d.m1 + d.m2)).abs() < 1e-12);
}

#[test]
fn spatial6_urdf_total_mass_is_base_plus_ur10() {
    let tree = Model::from_urdf_str(SPATIAL6_URDF, "spatial6.urdf").unwrap();
    let ur10 = 4.0 + 7.778 + 12.93 + 3.87 + 1.96 + 1.96 + 0.202;
    assert!((tree.total_mass() - (135.0 + ur10)).abs() < 1e-9);
}
