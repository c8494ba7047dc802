//! `J̇ v` against two independent oracles: the time derivative of `J(q + t v) v`, and the
//! second derivative of the frame position along `q(t) = q + t v` (classical acceleration).
#![allow(non_snake_case)]

use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::arb_model;
use mm_kinematics::tree::{fk_frame, frame_jdot_v, Data, FrameId, Model, TreeKinematics};
use nalgebra::Vector6;
use proptest::prelude::*;

fn along(q: &[f64], v: &[f64], t: f64) -> Vec<f64> {
    q.iter().zip(v).map(|(a, b)| a + t * b).collect()
}

/// (J(q + h v) − J(q − h v)) v / 2h (`mm_kinematics::testing::fd_jdot_v`).
fn fd_jdot_v(m: &Model, q: &[f64], v: &[f64], f: FrameId) -> Vector6<f64> {
    let mut kin = TreeKinematics::new(m.clone(), f).unwrap();
    mm_kinematics::testing::fd_jdot_v(&mut kin, q, v, 1e-6).unwrap()
}

/// Linear part: p(q + h v) − 2 p(q) + p(q − h v) over h²: the classical acceleration.
fn fd_second_derivative_of_position(
    m: &Model,
    q: &[f64],
    v: &[f64],
    f: FrameId,
) -> nalgebra::Vector3<f64> {
    let h = 1e-4;
    let mut d = Data::new(m);
    let p = |t: f64, d: &mut Data| fk_frame(m, d, &along(q, v, t), f).unwrap().translation;
    (p(h, &mut d) - p(0.0, &mut d) * 2.0 + p(-h, &mut d)) / (h * h)
}

fn check(m: &Model, q: &[f64], v: &[f64]) -> Result<(), TestCaseError> {
    let mut d = Data::new(m);
    for f in 0..m.frames().len() {
        let f = FrameId(f);
        let a = *frame_jdot_v(m, &mut d, q, v, f).unwrap();
        let fd = fd_jdot_v(m, q, v, f);
        let e = (a - fd).amax();
        prop_assert!(e < 1e-5 * (1.0 + fd.amax()), "frame {:?}: {a} vs {fd}", f);
        let acc = fd_second_derivative_of_position(m, q, v, f);
        let e2 = (a.fixed_rows::<3>(0) - acc).amax();
        prop_assert!(
            e2 < 1e-4 * (1.0 + acc.amax()),
            "frame {:?}: classical accel {} vs {acc}",
            f,
            a.fixed_rows::<3>(0)
        );
    }
    Ok(())
}

#[test]
fn jdot_v_equals_derivative_of_j_times_v_on_ur10_and_ridgeback() {
    check(
        &ur10(),
        &[0.3, -1.2, 0.8, 0.1, -0.5, 2.0],
        &[0.5, -1.0, 1.5, 0.7, -2.0, 1.1],
    )
    .unwrap();
    check(
        &ridgeback_ur10(),
        &[1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0],
        &[0.4, -0.3, 1.2, 0.5, -1.0, 1.5, 0.7, -2.0, 1.1],
    )
    .unwrap();
}

#[test]
fn jdot_v_of_a_spinning_base_is_the_centripetal_acceleration() {
    // Only the yaw joint moves: the EE moves on a circle about (x_b, y_b):
    // p̈ = −θ̇² (p − p_B) horizontally, α = 0.
    let m = ridgeback_ur10();
    let mut d = Data::new(&m);
    let q = [0.4, -0.2, 0.7, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let mut v = [0.0; 9];
    v[2] = 1.3;
    let ee = m.default_ee().unwrap();
    let a = *frame_jdot_v(&m, &mut d, &q, &v, ee).unwrap();
    let p = fk_frame(&m, &mut d, &q, ee).unwrap().translation;
    let w2 = 1.3 * 1.3;
    let expect = Vector6::new(-w2 * (p.x - q[0]), -w2 * (p.y - q[1]), 0.0, 0.0, 0.0, 0.0);
    assert!((a - expect).amax() < 1e-12, "{a} vs {expect}");
}

#[test]
fn jdot_v_is_zero_at_zero_velocity_and_rejects_bad_v() {
    let m = ur10();
    let mut d = Data::new(&m);
    let ee = m.default_ee().unwrap();
    let q = [0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    assert_eq!(
        frame_jdot_v(&m, &mut d, &q, &[0.0; 6], ee).unwrap().amax(),
        0.0
    );
    assert!(frame_jdot_v(&m, &mut d, &q, &[0.0; 5], ee).is_err());
    assert!(frame_jdot_v(
        &m,
        &mut d,
        &q,
        &[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0],
        ee
    )
    .is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn jdot_v_equals_derivative_of_j_times_v_on_random_trees(
        m in arb_model(10),
        q in proptest::collection::vec(-2.0..2.0f64, 10),
        v in proptest::collection::vec(-2.0..2.0f64, 10),
    ) {
        check(&m, &q[..m.nq()], &v[..m.nv()])?;
    }
}

#[test]
fn jdot_v_at_last_fk_equals_jdot_v_after_fk_at_the_same_q() {
    let model = mm_kinematics::robots::ridgeback_ur10();
    let mut data = mm_kinematics::tree::Data::new(&model);
    let ee = model.default_ee().unwrap();
    let q = [0.2, -0.1, 0.4, 0.3, -1.2, 1.1, -0.5, 0.7, 0.2];
    let v = [0.5, -0.3, 0.2, 0.4, -0.6, 0.3, 0.9, -0.2, 0.1];
    let full = *mm_kinematics::tree::frame_jdot_v(&model, &mut data, &q, &v, ee).unwrap();
    mm_kinematics::tree::fk(&model, &mut data, &q).unwrap();
    let reused = *mm_kinematics::tree::frame_jdot_v_at_last_fk(&model, &mut data, &v, ee).unwrap();
    assert_eq!(full, reused);
}
