//! The frame Jacobian against central differences of forward kinematics.
#![allow(non_snake_case)]

use mm_core::MmError;
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::{arb_model, check_all_frames_jacobian_fd};
use mm_kinematics::tree::{fk_frame, frame_jacobian, Data, FrameId, Model};
use nalgebra::Vector3;
use proptest::prelude::*;

/// The frame Jacobian of every frame against the central difference of FK
/// (`mm_kinematics::testing::check_all_frames_jacobian_fd`).
fn check_all_frames(m: &Model, q: &[f64]) -> Result<(), TestCaseError> {
    let e = check_all_frames_jacobian_fd(m, q, 1e-6).unwrap();
    prop_assert!(e < 1e-6, "|J - fd| = {e:e}");
    Ok(())
}

#[test]
fn jacobian_equals_central_difference_of_fk_on_ur10_and_ridgeback() {
    let q6 = [0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    check_all_frames(&ur10(), &q6).unwrap();
    let q9 = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    check_all_frames(&ridgeback_ur10(), &q9).unwrap();
}

#[test]
fn ridgeback_base_columns_are_unit_translations_and_yaw() {
    let m = ridgeback_ur10();
    let mut d = Data::new(&m);
    let q = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let ee = m.default_ee().unwrap();
    let J = frame_jacobian(&m, &mut d, &q, ee).unwrap().clone();
    let p = fk_frame(&m, &mut d, &q, ee).unwrap().translation;
    let cols = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        // yaw about z through (x_b, y_b): ż × (p − p_B)
        [-(p.y - q[1]), p.x - q[0], 0.0, 0.0, 0.0, 1.0],
    ];
    for (k, c) in cols.iter().enumerate() {
        for r in 0..6 {
            assert!((J[(r, k)] - c[r]).abs() < 1e-12, "J[{r},{k}]");
        }
    }
}

#[test]
fn frame_on_the_root_has_a_zero_jacobian_and_bad_inputs_are_errors() {
    let m = ridgeback_ur10();
    let mut d = Data::new(&m);
    let root = m.frame_id("odom").unwrap();
    let J = frame_jacobian(&m, &mut d, &[0.2; 9], root).unwrap();
    assert_eq!(J.amax(), 0.0);
    assert!(matches!(
        frame_jacobian(&m, &mut d, &[0.2; 8], root),
        Err(MmError::DimensionMismatch { what: "q", .. })
    ));
    let mut q = [0.2; 9];
    q[8] = f64::NAN;
    assert!(matches!(
        frame_jacobian(&m, &mut d, &q, root),
        Err(MmError::NonFinite {
            what: "q",
            index: 8
        })
    ));
    assert!(frame_jacobian(&m, &mut d, &[0.2; 9], FrameId(10_000)).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn jacobian_equals_central_difference_of_fk_on_random_trees(
        m in arb_model(10),
        seed in proptest::collection::vec(-2.0..2.0f64, 10),
    ) {
        let q = &seed[..m.nq()];
        check_all_frames(&m, q)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Column k of J_WF is body k's motion subspace S_k moved to the world (X_WB · S_k),
    /// read at the frame origin, rows reordered to [linear; angular].
    #[test]
    fn jacobian_columns_are_motion_subspaces_moved_to_the_frame_origin(
        m in arb_model(10),
        qs in proptest::collection::vec(-2.0..2.0f64, 10),
    ) {
        let q = &qs[..m.nq()];
        let mut d = Data::new(&m);
        for f in 0..m.frames().len() {
            let J = frame_jacobian(&m, &mut d, q, FrameId(f)).unwrap().clone();
            let p = mm_kinematics::tree::frame_pose(&m, &d, FrameId(f)).unwrap().translation;
            let body = m.frames()[f].body();
            for (k, b) in m.bodies().iter().enumerate() {
                let on_path = body.is_some_and(|fb| m.is_ancestor(k, fb));
                let s = d.body_placement(k).act_motion(&b.joint().motion_subspace());
                let (lin, ang) = if on_path {
                    (s.linear_at(&p), s.angular)
                } else {
                    (Vector3::zeros(), Vector3::zeros())
                };
                for r in 0..3 {
                    prop_assert!((J[(r, b.idx_v())] - lin[r]).abs() < 1e-12);
                    prop_assert!((J[(r + 3, b.idx_v())] - ang[r]).abs() < 1e-12);
                }
            }
        }
    }
}
