//! `TreeKinematics` implements `mm_core::Kinematics` consistently with the tree algorithms.
#![allow(non_snake_case)]

use mm_core::{Kinematics, MmError};
use mm_kinematics::algebra::Transform;
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::assert_close;
use mm_kinematics::tree::{fk_frame, frame_jacobian, frame_jdot_v, Data, Model, TreeKinematics};
use nalgebra::{DMatrix, Isometry3, Vector6};

#[test]
fn trait_methods_equal_the_tree_algorithms_for_the_ee_frame() {
    let m = ridgeback_ur10();
    let mut d = Data::new(&m);
    let ee = m.frame_id("tool0").unwrap();
    let mut k = TreeKinematics::with_default_ee(m.clone()).unwrap();
    assert_eq!((k.nq(), k.nv(), k.ee()), (9, 9, ee));
    let q = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let v = [0.4, -0.3, 1.2, 0.5, -1.0, 1.5, 0.7, -2.0, 1.1];
    let mut x = Isometry3::identity();
    k.ee_pose(&q, &mut x).unwrap();
    let X = fk_frame(&m, &mut d, &q, ee).unwrap();
    let back = Transform::from_isometry(&x);
    assert_close(&back.translation, &X.translation, 1e-14);
    assert_close(&back.rotation, &X.rotation, 1e-14);
    let mut j = DMatrix::zeros(6, 9);
    k.ee_jacobian(&q, &mut j).unwrap();
    assert_close(&j, frame_jacobian(&m, &mut d, &q, ee).unwrap(), 0.0);
    let mut a = Vector6::zeros();
    k.ee_jdot_v(&q, &v, &mut a).unwrap();
    assert_close(&a, frame_jdot_v(&m, &mut d, &q, &v, ee).unwrap(), 0.0);
    // as a trait object
    let mut boxed: Box<dyn Kinematics> = Box::new(k);
    assert_eq!(boxed.nv(), 9);
    assert!(boxed.ee_pose(&q, &mut x).is_ok());
}

#[test]
fn trait_rejects_wrong_buffer_sizes_and_ee_names() {
    let mut k = TreeKinematics::with_ee_name(ur10(), "wrist_2_link").unwrap();
    let mut j = DMatrix::zeros(6, 5);
    assert!(matches!(
        k.ee_jacobian(&[0.0; 6], &mut j),
        Err(MmError::DimensionMismatch {
            what: "j_we cols",
            ..
        })
    ));
    let mut a = Vector6::zeros();
    assert!(k.ee_jdot_v(&[0.0; 6], &[0.0; 7], &mut a).is_err());
    assert!(TreeKinematics::with_ee_name(ur10(), "no_such_link").is_err());
    let branchy = Model::from_urdf_str(
        r#"<robot name="y"><link name="r"/><link name="a"/><link name="b"/>
        <joint name="ja" type="revolute"><parent link="r"/><child link="a"/></joint>
        <joint name="jb" type="revolute"><parent link="r"/><child link="b"/></joint></robot>"#,
        "y.urdf",
    )
    .unwrap();
    assert!(matches!(
        TreeKinematics::with_default_ee(branchy),
        Err(MmError::Unsupported(_))
    ));
}
