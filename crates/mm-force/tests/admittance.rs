//! Laws of the admittance (Eq. 2.29), impedance (Eq. 2.22-2.23) and hybrid (Eq. 2.24)
//! force laws.
mod common;

use common::{rel, run_quasi_static, K_S};
use mm_core::{ForceLaw, MmError};
use mm_force::{
    Admittance, AdmittanceParams, Hybrid, Impedance, ImpedanceParams, PiDecay, PiDecayParams,
};
use nalgebra::Vector3;

#[test]
fn admittance_step_response_matches_mass_damper_closed_form() {
    // K_A p̈ + K_V ṗ = F from rest: p(t) = F/K_V (t − τ(1 − e^{−t/τ})), τ = K_A/K_V
    let (k_a, k_v, big_f) = (2.0, 50.0, 8.0);
    let tau = k_a / k_v;
    for &dt in &[0.01, 0.002, 0.05] {
        let mut law =
            Admittance::new(AdmittanceParams::uniform(k_a, k_v, 0.0, f64::INFINITY)).unwrap();
        let mut p_f = Vector3::zeros();
        let fd = Vector3::new(big_f, -big_f, 0.5 * big_f);
        for k in 1..=300 {
            law.update(dt, &fd, &Vector3::zeros(), &mut p_f).unwrap();
            let t = k as f64 * dt;
            let p = big_f / k_v * (t - tau * (1.0 - (-t / tau).exp()));
            let v = big_f / k_v * (1.0 - (-t / tau).exp());
            assert!(rel(p_f.x, p) < 1e-9, "dt {dt} k {k}: {} vs {p}", p_f.x);
            assert!(rel(p_f.y, -p) < 1e-9);
            assert!(rel(p_f.z, 0.5 * p) < 1e-9);
            assert!(rel(law.velocity().x, v) < 1e-9);
        }
    }
}

#[test]
fn admittance_with_spring_settles_at_force_over_stiffness_and_is_linear() {
    let mut law =
        Admittance::new(AdmittanceParams::uniform(1.0, 20.0, 400.0, f64::INFINITY)).unwrap();
    let mut p_f = Vector3::zeros();
    for _ in 0..5000 {
        law.update(
            0.01,
            &Vector3::new(4.0, 0.0, -2.0),
            &Vector3::new(0.0, 0.0, 2.0),
            &mut p_f,
        )
        .unwrap();
    }
    assert!(rel(p_f.x, 4.0 / 400.0) < 1e-9);
    assert!(rel(p_f.z, -4.0 / 400.0) < 1e-9);
    assert_eq!(p_f.y, 0.0);
}

#[test]
fn admittance_regulates_force_against_spring() {
    // the mass-damper integrates the force error: it drives Δf to zero
    let mut law =
        Admittance::new(AdmittanceParams::uniform(0.5, 400.0, 0.0, f64::INFINITY)).unwrap();
    let (f, _) = run_quasi_static(&mut law, K_S, 0.1, 0.095, 12.0, 0.01, 20_000);
    assert!((f - 12.0).abs() < 1e-6, "f = {f}");
}

#[test]
fn admittance_limit_clamps_offset() {
    let mut law = Admittance::new(AdmittanceParams::uniform(1.0, 10.0, 0.0, 0.01)).unwrap();
    let mut p_f = Vector3::zeros();
    for _ in 0..1000 {
        law.update(0.01, &Vector3::repeat(10.0), &Vector3::zeros(), &mut p_f)
            .unwrap();
        assert!(p_f.amax() <= 0.01);
    }
    assert_eq!(p_f.x, 0.01);
    assert_eq!(law.saturated(), [true; 3]);
    assert_eq!(law.velocity().x, 0.0);
}

#[test]
fn impedance_static_compliance_is_force_over_stiffness() {
    let mut law =
        Impedance::new(ImpedanceParams::uniform(2.0, 60.0, 500.0, f64::INFINITY)).unwrap();
    let mut p_f = Vector3::zeros();
    let f = Vector3::new(10.0, -5.0, 0.0);
    for _ in 0..5000 {
        // f_desired is ignored by an impedance
        law.update(0.01, &Vector3::repeat(99.0), &f, &mut p_f)
            .unwrap();
    }
    assert!(rel(p_f.x, -10.0 / 500.0) < 1e-9);
    assert!(rel(p_f.y, 5.0 / 500.0) < 1e-9);
    assert_eq!(p_f.z, 0.0);
}

#[test]
fn impedance_step_response_matches_underdamped_closed_form() {
    // K_M ë + K_D ė + K_P e = −F: e(t) = −F/K_P (1 − e^{−ζω t}(cos ω_d t + ζω/ω_d sin ω_d t))
    let (m, c, k, big_f, dt): (f64, f64, f64, f64, f64) = (1.5, 6.0, 600.0, 9.0, 0.005);
    let w = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let mut law = Impedance::new(ImpedanceParams::uniform(m, c, k, f64::INFINITY)).unwrap();
    let mut p_f = Vector3::zeros();
    for i in 1..=400 {
        law.update(
            dt,
            &Vector3::zeros(),
            &Vector3::new(big_f, 0.0, 0.0),
            &mut p_f,
        )
        .unwrap();
        let t = i as f64 * dt;
        let e = -big_f / k
            * (1.0 - (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin()));
        assert!(
            (p_f.x - e).abs() < 1e-12 + 1e-9 * e.abs(),
            "t {t}: {} vs {e}",
            p_f.x
        );
    }
}

#[test]
fn impedance_against_spring_settles_at_series_stiffness() {
    // EE at p_ref + p_f, wall at 0, reference 1 cm inside: f = k_s (δ + p_f), p_f = −f/K_P
    // ⇒ f = δ k_s K_P / (k_s + K_P)
    let k_p = 1500.0;
    let mut law = Impedance::new(ImpedanceParams::uniform(1.0, 80.0, k_p, f64::INFINITY)).unwrap();
    let (f, _) = run_quasi_static(&mut law, K_S, 0.0, 0.01, 0.0, 0.01, 5000);
    assert!(rel(f, 0.01 * K_S * k_p / (K_S + k_p)) < 1e-9, "f = {f}");
}

#[test]
fn hybrid_position_axes_get_zero_offset_and_force_axes_follow_inner_law() {
    let params = PiDecayParams::uniform(0.001, 0.01, 0.0, f64::INFINITY);
    let mut hybrid = Hybrid::new([true, false, true], PiDecay::new(params).unwrap()).unwrap();
    let mut plain = PiDecay::new(params).unwrap();
    let fd = Vector3::new(10.0, 10.0, -4.0);
    let f = Vector3::new(2.0, -3.0, 1.0);
    let (mut ph, mut pp) = (Vector3::zeros(), Vector3::zeros());
    for _ in 0..50 {
        hybrid.update(0.01, &fd, &f, &mut ph).unwrap();
        plain.update(0.01, &fd, &f, &mut pp).unwrap();
        assert_eq!(ph.y, 0.0);
        assert_eq!(ph.x, pp.x);
        assert_eq!(ph.z, pp.z);
    }
    // no wind-up on the position axis
    assert_eq!(hybrid.inner().integral().y, 0.0);
    hybrid.reset();
    assert_eq!(*hybrid.inner().integral(), Vector3::zeros());
}

#[test]
fn second_order_laws_reject_invalid_gains_and_nan() {
    let ok = AdmittanceParams::uniform(1.0, 10.0, 0.0, 1.0);
    for bad in [
        AdmittanceParams {
            k_a: Vector3::new(0.0, 1.0, 1.0),
            ..ok
        },
        AdmittanceParams {
            k_v: Vector3::new(1.0, -1.0, 1.0),
            ..ok
        },
        AdmittanceParams {
            k_s: Vector3::new(1.0, 1.0, -5.0),
            ..ok
        },
        AdmittanceParams {
            k_v: Vector3::new(f64::INFINITY, 1.0, 1.0),
            ..ok
        },
        AdmittanceParams {
            limit: Vector3::new(-1.0, 1.0, 1.0),
            ..ok
        },
    ] {
        assert!(matches!(
            Admittance::new(bad),
            Err(MmError::InvalidParameter { .. })
        ));
    }
    let oki = ImpedanceParams::uniform(1.0, 10.0, 100.0, 1.0);
    for bad in [
        ImpedanceParams {
            k_m: Vector3::new(-1.0, 1.0, 1.0),
            ..oki
        },
        ImpedanceParams {
            k_d: Vector3::new(1.0, -1.0, 1.0),
            ..oki
        },
        ImpedanceParams {
            k_p: Vector3::new(1.0, 1.0, 0.0),
            ..oki
        },
        ImpedanceParams {
            k_p: Vector3::new(f64::NAN, 1.0, 1.0),
            ..oki
        },
    ] {
        assert!(matches!(
            Impedance::new(bad),
            Err(MmError::InvalidParameter { .. })
        ));
    }
    let mut a = Admittance::new(ok).unwrap();
    let mut i = Impedance::new(oki).unwrap();
    let mut h = Hybrid::new([true; 3], Admittance::new(ok).unwrap()).unwrap();
    let mut p_f = Vector3::new(0.1, 0.2, 0.3);
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(a.update(0.01, &nan, &Vector3::zeros(), &mut p_f).is_err());
    assert!(a.update(0.01, &Vector3::zeros(), &nan, &mut p_f).is_err());
    assert!(a
        .update(-0.01, &Vector3::zeros(), &Vector3::zeros(), &mut p_f)
        .is_err());
    assert!(i.update(0.01, &Vector3::zeros(), &nan, &mut p_f).is_err());
    assert!(h.update(0.01, &Vector3::zeros(), &nan, &mut p_f).is_err());
    assert_eq!(p_f, Vector3::new(0.1, 0.2, 0.3));
}
