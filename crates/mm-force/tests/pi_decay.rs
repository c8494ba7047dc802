//! Laws of the PI force law with integral decay (Eq. 4.10, 4.12, leaky form).
mod common;

use common::{rel, run_quasi_static, spring_force, K_S};
use mm_core::{ForceLaw, MmError};
use mm_force::{PiDecay, PiDecayParams};
use nalgebra::Vector3;
use proptest::prelude::*;

const DT: f64 = 0.01;

#[test]
fn pi_without_decay_converges_to_desired_force_against_spring() {
    for &(k_p, k_i, delta) in &[
        (0.0005, 0.01, 0.0),
        (0.0, 0.02, -0.01),
        (0.0003, 0.005, 0.004),
    ] {
        let mut law = PiDecay::new(PiDecayParams::uniform(k_p, k_i, 0.0, f64::INFINITY)).unwrap();
        let (f, _) = run_quasi_static(&mut law, K_S, 0.0, delta, 10.0, DT, 20_000);
        assert!((f - 10.0).abs() < 1e-9, "k_p={k_p} k_i={k_i}: f = {f}");
    }
}

#[test]
fn leaky_integrator_steady_state_error_matches_closed_form() {
    // (K_P, K_I, K_d, δ = p_ref − wall, f_d)
    let cases = [
        (0.0005, 0.01, 0.01, 0.0, 10.0),
        (0.0002, 0.05, 0.1, -0.005, 10.0),
        (0.0, 0.01, 0.1, 0.002, 20.0),
        (0.0004, 0.01, 0.01, -0.002, 15.0),
    ];
    let wall = 0.3;
    for &(k_p, k_i, k_d, delta, f_d) in &cases {
        let mut law = PiDecay::new(PiDecayParams::uniform(k_p, k_i, k_d, f64::INFINITY)).unwrap();
        let (f, p_f) = run_quasi_static(&mut law, K_S, wall, wall + delta, f_d, DT, 50_000);
        let predicted =
            PiDecay::steady_state_force_error(K_S, k_p, k_i, k_d, DT, f_d, delta).unwrap();
        let measured = f_d - f;
        eprintln!(
            "K_P={k_p} K_I={k_i} K_d={k_d} δ={delta} f_d={f_d}: Δf_ss measured {measured:.12} predicted {predicted:.12} (rel {:.1e})",
            rel(measured, predicted)
        );
        assert!(
            rel(measured, predicted) < 1e-6,
            "case {:?}: measured Δf_ss = {measured}, predicted {predicted}",
            (k_p, k_i, k_d, delta, f_d)
        );
        // the offset is G Δf_ss and the integrator Δf dt / K_d
        let g = k_p + k_i * DT / k_d;
        assert!(rel(p_f, g * predicted) < 1e-6);
        assert!(rel(law.integral().x, predicted * DT / k_d) < 1e-6);
        assert!(predicted > 0.0 && f > 0.0, "the case must stay in contact");
    }
}

#[test]
fn integral_remainder_decays_to_zero_in_free_space_with_decay() {
    let mut law = PiDecay::new(PiDecayParams::uniform(0.0, 0.01, 0.1, f64::INFINITY)).unwrap();
    let mut p_f = Vector3::zeros();
    for _ in 0..100 {
        law.update(
            DT,
            &Vector3::new(10.0, 0.0, 0.0),
            &Vector3::zeros(),
            &mut p_f,
        )
        .unwrap();
    }
    let i0 = law.integral().x;
    assert!(i0 > 0.0);
    // leaving contact: f_d = f = 0 → I_k = (1 − K_d)^k I_0 exactly
    for k in 1..=50 {
        law.update(DT, &Vector3::zeros(), &Vector3::zeros(), &mut p_f)
            .unwrap();
        let expected = i0 * 0.9_f64.powi(k);
        assert!(rel(law.integral().x, expected) < 1e-12);
    }
    // without decay the remainder stays
    let mut keep = PiDecay::new(PiDecayParams::uniform(0.0, 0.01, 0.0, f64::INFINITY)).unwrap();
    for _ in 0..100 {
        keep.update(
            DT,
            &Vector3::new(10.0, 0.0, 0.0),
            &Vector3::zeros(),
            &mut p_f,
        )
        .unwrap();
    }
    let i_keep = keep.integral().x;
    for _ in 0..50 {
        keep.update(DT, &Vector3::zeros(), &Vector3::zeros(), &mut p_f)
            .unwrap();
    }
    assert_eq!(keep.integral().x, i_keep);
    assert!(rel(p_f.x, 0.01 * i_keep) < 1e-12);
}

#[test]
fn anti_windup_bounds_offset_and_stops_integrating() {
    let limit = 0.02;
    let mut law = PiDecay::new(PiDecayParams::uniform(0.0, 0.01, 0.0, limit)).unwrap();
    let mut p_f = Vector3::zeros();
    let fd = Vector3::new(10.0, -10.0, 0.0);
    let mut i_at_clamp = None;
    for _ in 0..10_000 {
        law.update(DT, &fd, &Vector3::zeros(), &mut p_f).unwrap();
        assert!(p_f.x.abs() <= limit && p_f.y.abs() <= limit);
        if law.saturated()[0] && i_at_clamp.is_none() {
            i_at_clamp = Some(*law.integral());
        }
    }
    let i_at_clamp = i_at_clamp.expect("must saturate");
    // the integrator stopped exactly where the output reaches the limit: I = limit / K_I
    assert!(rel(law.integral().x, limit / 0.01) < 1e-12);
    assert!(rel(law.integral().y, -limit / 0.01) < 1e-12);
    assert_eq!(law.integral().x, i_at_clamp.x);
    assert_eq!(p_f.x, limit);
    assert_eq!(p_f.y, -limit);
    // reversing the error leaves the limit at once (no wound-up integrator to unwind)
    law.update(
        DT,
        &Vector3::new(-10.0, 10.0, 0.0),
        &Vector3::zeros(),
        &mut p_f,
    )
    .unwrap();
    assert!(p_f.x < limit && p_f.y > -limit);
}

#[test]
fn reset_zeroes_the_integrator() {
    let mut law = PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.0, 1.0)).unwrap();
    let mut p_f = Vector3::zeros();
    law.update(DT, &Vector3::repeat(5.0), &Vector3::zeros(), &mut p_f)
        .unwrap();
    assert!(law.integral().norm() > 0.0);
    law.reset();
    assert_eq!(*law.integral(), Vector3::zeros());
    law.update(DT, &Vector3::zeros(), &Vector3::zeros(), &mut p_f)
        .unwrap();
    assert_eq!(p_f, Vector3::zeros());
}

#[test]
fn invalid_gains_are_rejected() {
    let ok = PiDecayParams::uniform(0.001, 0.01, 0.01, 0.1);
    for bad in [
        PiDecayParams {
            k_p: Vector3::new(-1e-3, 0.0, 0.0),
            ..ok
        },
        PiDecayParams {
            k_i: Vector3::new(0.0, -0.01, 0.0),
            ..ok
        },
        PiDecayParams {
            k_d: Vector3::new(0.0, 0.0, -0.1),
            ..ok
        },
        PiDecayParams {
            k_d: Vector3::repeat(1.5),
            ..ok
        },
        PiDecayParams {
            k_p: Vector3::new(f64::NAN, 0.0, 0.0),
            ..ok
        },
        PiDecayParams {
            limit: Vector3::new(0.0, 1.0, 1.0),
            ..ok
        },
        PiDecayParams {
            limit: Vector3::new(f64::NAN, 1.0, 1.0),
            ..ok
        },
    ] {
        assert!(
            matches!(PiDecay::new(bad), Err(MmError::InvalidParameter { .. })),
            "{bad:?}"
        );
    }
    assert!(PiDecay::new(ok).is_ok());
}

#[test]
fn nan_force_is_an_error_and_leaves_state_unchanged() {
    let mut law = PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.01, 0.1)).unwrap();
    let mut p_f = Vector3::zeros();
    law.update(DT, &Vector3::repeat(3.0), &Vector3::zeros(), &mut p_f)
        .unwrap();
    let (i0, p0) = (*law.integral(), p_f);
    let nan = Vector3::new(0.0, f64::NAN, 0.0);
    assert!(matches!(
        law.update(DT, &Vector3::repeat(3.0), &nan, &mut p_f),
        Err(MmError::NonFinite {
            what: "f_measured",
            index: 1
        })
    ));
    assert!(law.update(DT, &nan, &Vector3::zeros(), &mut p_f).is_err());
    assert!(law
        .update(0.0, &Vector3::zeros(), &Vector3::zeros(), &mut p_f)
        .is_err());
    assert!(law
        .update(f64::NAN, &Vector3::zeros(), &Vector3::zeros(), &mut p_f)
        .is_err());
    assert_eq!((*law.integral(), p_f), (i0, p0));
    assert!(p_f.iter().all(|x| x.is_finite()));
}

proptest! {
    #[test]
    fn steady_state_formula_holds_for_random_stable_gains(
        k_p in 0.0..0.0005f64,
        k_i in 0.001..0.02f64,
        k_d in 0.01..0.5f64,
        delta in -0.005..0.005f64,
        f_d in 5.0..30.0f64,
    ) {
        let predicted = PiDecay::steady_state_force_error(K_S, k_p, k_i, k_d, DT, f_d, delta).unwrap();
        let g = k_p + k_i * DT / k_d;
        // only cases whose fixed point is in contact
        prop_assume!(delta + g * predicted > 1e-5);
        let mut law = PiDecay::new(PiDecayParams::uniform(k_p, k_i, k_d, f64::INFINITY)).unwrap();
        let (f, _) = run_quasi_static(&mut law, K_S, 0.0, delta, f_d, DT, 20_000);
        prop_assert!(rel(f_d - f, predicted) < 1e-6, "measured {} predicted {}", f_d - f, predicted);
        prop_assert!(spring_force(K_S, 0.0, delta + g * predicted) > 0.0);
    }
}
