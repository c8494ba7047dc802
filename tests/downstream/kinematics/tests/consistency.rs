//! Jacobian, J̇v and IK consistency of mm-kinematics, property-tested from outside the
//! workspace with the public helpers of its `testing` feature: the UR10, the Ridgeback +
//! UR10, the thesis models and random URDF trees.

use mm_downstream_kinematics::{min_singular_value, position_manipulability, tree_kinematics};
use mm_kinematics::prelude::*;
use mm_kinematics::testing::{
    arb_configuration, arb_model_state, arb_velocity, check_all_frames_jacobian_fd,
    check_all_frames_jdot_v_fd, check_ik_round_trip, check_jacobian_fd, check_jdot_v_fd,
    RoundTripTarget,
};
use proptest::prelude::*;

const H: f64 = 1e-6;

fn ur10_kin() -> TreeKinematics {
    TreeKinematics::with_ee_name(robots::ur10(), "tool0").unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn ur10_jacobian_equals_central_difference_of_fk(q in arb_configuration(&robots::ur10())) {
        let e = check_jacobian_fd(&mut ur10_kin(), &q, H).unwrap();
        prop_assert!(e < 1e-7, "|J - fd| = {:e}", e);
    }

    #[test]
    fn ur10_jdot_v_equals_central_difference_of_j_along_v(
        (q, v) in (arb_configuration(&robots::ur10()), arb_velocity(&robots::ur10(), 2.0))
    ) {
        let e = check_jdot_v_fd(&mut ur10_kin(), &q, &v, H).unwrap();
        prop_assert!(e < 1e-5, "|J̇v - fd| = {:e}", e);
    }

    #[test]
    fn ur10_ik_from_a_perturbed_start_reaches_the_fk_pose(
        q in arb_configuration(&robots::ur10()),
        offset in proptest::collection::vec(-0.1..0.1f64, 6),
    ) {
        let m = robots::ur10();
        let ee = m.frame_id("tool0").unwrap();
        // A local method needs a well-conditioned Jacobian between start and target.
        let start: Vec<f64> = q.iter().zip(&offset).map(|(a, b)| a + b).collect();
        prop_assume!(min_singular_value(&m, ee, &q, 6).unwrap() > 0.1);
        prop_assume!(min_singular_value(&m, ee, &start, 6).unwrap() > 0.1);
        let r = check_ik_round_trip(&m, ee, RoundTripTarget::Pose, &q, &offset, &IkOptions::default())
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(r.position_error < 1e-9 && r.orientation_error < 1e-9, "{:?}", r);
    }

    #[test]
    fn random_tree_jacobians_and_jdot_v_match_finite_differences((m, q, v) in arb_model_state(10)) {
        let ej = check_all_frames_jacobian_fd(&m, &q, H).unwrap();
        prop_assert!(ej < 1e-6, "|J - fd| = {:e}", ej);
        let ea = check_all_frames_jdot_v_fd(&m, &q, &v, H).unwrap();
        prop_assert!(ea < 1e-4, "|J̇v - fd| = {:e}", ea);
    }

    #[test]
    fn random_tree_ik_reaches_the_fk_position_of_a_well_conditioned_frame(
        (m, q, _v) in arb_model_state(10),
        offset in proptest::collection::vec(-0.05..0.05f64, 10),
    ) {
        let offset = &offset[..m.nq()];
        let start: Vec<f64> = q.iter().zip(offset).map(|(a, b)| a + b).collect();
        let conditioned = |f: FrameId| {
            min_singular_value(&m, f, &q, 3).unwrap() > 0.1
                && min_singular_value(&m, f, &start, 3).unwrap() > 0.1
        };
        let frame = (0..m.frames().len()).map(FrameId).find(|&f| conditioned(f));
        prop_assume!(frame.is_some());
        let frame = frame.unwrap();
        let r = check_ik_round_trip(&m, frame, RoundTripTarget::Position, &q, offset, &IkOptions::default())
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(r.position_error < 1e-9, "{:?}", r);
    }
}

#[test]
fn mobile_and_thesis_models_pass_the_same_checks() {
    let q9 = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let v9 = [0.4, -0.3, 1.2, 0.5, -1.0, 1.5, 0.7, -2.0, 1.1];
    let mut mobile = MobileTree::ridgeback_ur10().unwrap();
    assert!(check_jacobian_fd(&mut mobile, &q9, H).unwrap() < 1e-7);
    assert!(check_jdot_v_fd(&mut mobile, &q9, &v9, H).unwrap() < 1e-5);
    assert!(check_all_frames_jacobian_fd(&robots::ridgeback_ur10(), &q9, H).unwrap() < 1e-7);
    let mut planar = PlanarModel::default();
    assert!(check_jacobian_fd(&mut planar, &[0.4, -0.9, 1.3], H).unwrap() < 1e-6);
    let mut spatial = SpatialModel::default();
    let q6 = [0.3, -0.8, 1.1, 0.5, -0.2, 0.7];
    assert!(check_jacobian_fd(&mut spatial, &q6, H).unwrap() < 1e-7);
}

#[test]
fn the_downstream_library_works_on_the_public_types() {
    // sqrt(det(J_p J_pᵀ)) is the product of the singular values of J_p.
    let mut k = ur10_kin();
    let q = [0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let w = position_manipulability(&mut k, &q).unwrap();
    let mut j = DMatrix::zeros(6, 6);
    k.ee_jacobian(&q, &mut j).unwrap();
    let product: f64 = j.rows(0, 3).into_owned().singular_values().iter().product();
    assert!(
        w > 1e-3 && (w - product).abs() < 1e-12 * (1.0 + w),
        "{w} vs {product}"
    );
    let m = robots::ur10();
    let sigma = min_singular_value(&m, m.frame_id("tool0").unwrap(), &q, 3).unwrap();
    assert!((sigma - j.rows(0, 3).into_owned().singular_values().min()).abs() < 1e-12);
    let e = tree_kinematics(robots::UR10_URDF, "tool").unwrap_err();
    assert!(e.contains("`tool0`"), "{e}");
    assert_eq!(tree_kinematics(robots::UR10_URDF, "tool0").unwrap().nv(), 6);
    let err: mm_downstream_kinematics::CoreError = MmError::Unsupported("x");
    assert_eq!(err, MmError::Unsupported("x"));
}
