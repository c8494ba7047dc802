//! Forward kinematics of URDF trees against independent oracles.
#![allow(non_snake_case)]

mod common;

use mm_core::MmError;
use mm_kinematics::algebra::{axis_angle_to_matrix, Transform};
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::assert_close;
use mm_kinematics::tree::{fk, fk_frame, frame_pose, Data, FrameId, Model};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

/// Standard-DH forward kinematics of the UR10 (published table, docs/thesis.md).
fn ur10_dh(q: &[f64]) -> Transform {
    let d = [0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922];
    let a = [0.0, -0.612, -0.5723, 0.0, 0.0, 0.0];
    let alpha = [
        std::f64::consts::FRAC_PI_2,
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        0.0,
    ];
    let mut x = Transform::identity();
    for i in 0..6 {
        let rz = axis_angle_to_matrix(&Vector3::z(), q[i]);
        let rx = axis_angle_to_matrix(&Vector3::x(), alpha[i]);
        // T = Rz(θ) Tz(d) Tx(a) Rx(α)
        let step = Transform::new(rz, Vector3::new(0.0, 0.0, d[i]))
            .compose(&Transform::new(rx, Vector3::new(a[i], 0.0, 0.0)));
        x = x.compose(&step);
    }
    x
}

fn tool0(m: &Model) -> FrameId {
    m.frame_id("tool0").unwrap()
}

#[test]
fn ur10_tool0_position_equals_published_dh_forward_kinematics() {
    let m = ur10();
    let mut d = Data::new(&m);
    let ee = tool0(&m);
    // base_link is the DH base rotated by π about z.
    let X_base_dh =
        Transform::from_rotation(axis_angle_to_matrix(&Vector3::z(), std::f64::consts::PI));
    let mut offset: Option<Matrix3<f64>> = None;
    let qs = [
        [0.0; 6],
        [0.3, -1.2, 0.8, 0.1, -0.5, 2.0],
        [-2.0, 0.4, -2.5, 1.3, 0.9, -0.7],
        [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
    ];
    for q in &qs {
        let X_WE = fk_frame(&m, &mut d, q, ee).unwrap();
        let X_dh = X_base_dh.compose(&ur10_dh(q));
        assert_close(&X_WE.translation, &X_dh.translation, 1e-9);
        // orientation differs from the DH flange frame by a constant rotation
        let c = X_dh.rotation.transpose() * X_WE.rotation;
        match offset {
            None => offset = Some(c),
            Some(c0) => assert_close(&c, &c0, 1e-9),
        }
    }
}

#[test]
fn ur10_zero_pose_reaches_the_published_horizontal_extension() {
    let m = ur10();
    let mut d = Data::new(&m);
    let X = fk_frame(&m, &mut d, &[0.0; 6], tool0(&m)).unwrap();
    assert_close(
        &X.translation,
        &Vector3::new(0.612 + 0.5723, 0.163941 + 0.0922, 0.1273 - 0.1157),
        1e-12,
    );
    // tool0's z axis points out of the flange (+y of the base at the zero pose)
    assert_close(&X.rotation.column(2).into_owned(), &Vector3::y(), 1e-12);
}

#[test]
fn ridgeback_ur10_equals_base_pose_times_mount_times_ur10() {
    let mb = ridgeback_ur10();
    let ma = ur10();
    let mut db = Data::new(&mb);
    let mut da = Data::new(&ma);
    let q = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let X_WE = fk_frame(&mb, &mut db, &q, tool0(&mb)).unwrap();
    let X_AE = fk_frame(&ma, &mut da, &q[3..], tool0(&ma)).unwrap();
    let X_WB = Transform::new(
        axis_angle_to_matrix(&Vector3::z(), q[2]),
        Vector3::new(q[0], q[1], 0.0),
    );
    let X_BA = Transform::from_translation(Vector3::new(0.27, 0.01, 0.653));
    let expect = X_WB.compose(&X_BA).compose(&X_AE);
    assert_close(&X_WE.translation, &expect.translation, 1e-12);
    assert_close(&X_WE.rotation, &expect.rotation, 1e-12);
    // the mount frame (merged by a fixed joint) is a frame too
    let arm_base = mb.frame_id("arm_base_link").unwrap();
    let X_WA = frame_pose(&mb, &db, arm_base).unwrap();
    assert_close(&X_WA.translation, &X_WB.compose(&X_BA).translation, 1e-12);
}

#[test]
fn fk_rejects_wrong_length_and_non_finite_q() {
    let m = ur10();
    let mut d = Data::new(&m);
    assert_eq!(
        fk(&m, &mut d, &[0.0; 5]).unwrap_err(),
        MmError::DimensionMismatch {
            what: "q",
            expected: 6,
            got: 5
        }
    );
    let mut q = [0.0; 6];
    q[3] = f64::NAN;
    assert_eq!(
        fk(&m, &mut d, &q).unwrap_err(),
        MmError::NonFinite {
            what: "q",
            index: 3
        }
    );
    q[3] = f64::INFINITY;
    assert!(fk(&m, &mut d, &q).is_err());
    assert!(frame_pose(&m, &d, FrameId(999)).is_err());
    // a Data made for another model is refused
    let other = ridgeback_ur10();
    let mut d_other = Data::new(&other);
    assert!(fk(&m, &mut d_other, &[0.0; 6]).is_err());
}

/// FK of a chain written as a URDF equals the product of the joint transforms written out
/// by hand (general axes, rpy origins, prismatic joints).
#[test]
fn fk_equals_product_of_origin_and_joint_transforms() {
    let urdf = r#"<robot name="chain">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.5"/><axis xyz="1 2 -2"/></joint>
      <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>
        <origin xyz="-0.4 0 0.7" rpy="1.0 0.1 -0.6"/><axis xyz="0 3 4"/></joint>
      <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
        <origin xyz="0 0.5 0" rpy="0 0 0"/><axis xyz="0 0 -1"/></joint>
    </robot>"#;
    let m = Model::from_urdf_str(urdf, "chain.urdf").unwrap();
    let mut d = Data::new(&m);
    let q = [0.7, 0.25, -1.3];
    let X = fk_frame(&m, &mut d, &q, m.frame_id("d").unwrap()).unwrap();
    let a1 = Vector3::new(1.0, 2.0, -2.0) / 3.0;
    let a2 = Vector3::new(0.0, 3.0, 4.0) / 5.0;
    let expect = Transform::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -0.2, 0.5])
        .compose(&Transform::from_rotation(axis_angle_to_matrix(&a1, q[0])))
        .compose(&Transform::from_xyz_rpy([-0.4, 0.0, 0.7], [1.0, 0.1, -0.6]))
        .compose(&Transform::from_translation(a2 * q[1]))
        .compose(&Transform::from_xyz_rpy([0.0, 0.5, 0.0], [0.0; 3]))
        .compose(&Transform::from_rotation(axis_angle_to_matrix(
            &-Vector3::z(),
            q[2],
        )));
    assert_close(&X.translation, &expect.translation, 1e-12);
    assert_close(&X.rotation, &expect.rotation, 1e-12);
}

proptest! {
    #[test]
    fn fk_rotations_stay_orthonormal(q in proptest::collection::vec(-6.0..6.0f64, 9)) {
        let m = ridgeback_ur10();
        let mut d = Data::new(&m);
        fk(&m, &mut d, &q).unwrap();
        for X in d.body_placements() {
            let e = (X.rotation.transpose() * X.rotation - Matrix3::identity()).norm();
            prop_assert!(e < 1e-12);
            prop_assert!((X.rotation.determinant() - 1.0).abs() < 1e-12);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Every link frame of a random tree equals the recursive product of URDF origins and
    /// joint motions computed straight from the XML.
    #[test]
    fn fk_of_every_link_equals_recursive_reference_on_random_trees(
        text in mm_kinematics::testing::arb_urdf(14),
        qs in proptest::collection::vec(-3.0..3.0f64, 14),
    ) {
        let m = Model::from_urdf_str(&text, "random.urdf").unwrap();
        let q = &qs[..m.nq()];
        let q_of = m.joint_names().map(String::from).zip(q.iter().copied()).collect();
        let expect = common::reference_fk(&text, &q_of);
        let mut d = Data::new(&m);
        fk(&m, &mut d, q).unwrap();
        prop_assert_eq!(expect.len(), m.frames().len());
        for (k, f) in m.frames().iter().enumerate() {
            let X = frame_pose(&m, &d, FrameId(k)).unwrap();
            let E = &expect[f.name()];
            prop_assert!(mm_kinematics::testing::max_abs_diff(&X.translation, &E.translation) < 1e-12);
            prop_assert!(mm_kinematics::testing::max_abs_diff(&X.rotation, &E.rotation) < 1e-12);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The per-body API that dynamics builds on agrees with FK:
    /// `X_WB[i] = X_WB[parent] · parent_placement(q_i)` and
    /// `parent_placement(q) = placement · joint.transform(q)`.
    #[test]
    fn body_parent_placement_composes_to_fk_on_random_trees(
        m in mm_kinematics::testing::arb_model(12),
        qs in proptest::collection::vec(-3.0..3.0f64, 12),
    ) {
        let q = &qs[..m.nq()];
        let mut d = Data::new(&m);
        fk(&m, &mut d, q).unwrap();
        for (i, b) in m.bodies().iter().enumerate() {
            let qi = q[b.idx_q()];
            let X_PB = b.parent_placement(qi);
            let by_joint = b.placement().compose(&b.joint().transform(qi));
            prop_assert!(mm_kinematics::testing::max_abs_diff(&X_PB.rotation, &by_joint.rotation) < 1e-14);
            prop_assert!(mm_kinematics::testing::max_abs_diff(&X_PB.translation, &by_joint.translation) < 1e-14);
            let X = match b.parent() {
                None => X_PB,
                Some(p) => d.body_placement(p).compose(&X_PB),
            };
            prop_assert!(mm_kinematics::testing::max_abs_diff(&X.rotation, &d.body_placement(i).rotation) < 1e-13);
            prop_assert!(mm_kinematics::testing::max_abs_diff(&X.translation, &d.body_placement(i).translation) < 1e-13);
        }
    }
}
