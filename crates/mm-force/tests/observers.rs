//! Laws of the contact observers: Eq. (4.11), hysteresis, debounce, bias zeroing,
//! low-pass time constant, invalid-sample policy.
use mm_core::{ContactObserver, ContactState, MmError};
use mm_force::{
    BiasEstimation, ContactDirection, ContactGate, LowPass, PositionErrorCondition, RobustObserver,
    RobustObserverParams, ThresholdObserver, ThresholdObserverParams,
};
use nalgebra::Vector3;
use proptest::prelude::*;

const DT: f64 = 0.01;

fn robust_params() -> RobustObserverParams {
    RobustObserverParams {
        direction: [
            ContactDirection::Positive,
            ContactDirection::Either,
            ContactDirection::Disabled,
        ],
        on_threshold: Vector3::new(5.0, 5.0, 5.0),
        off_threshold: Vector3::new(2.0, 2.0, 2.0),
        debounce_on: 0.0,
        debounce_off: 0.0,
        f_desired: Vector3::new(10.0, -7.0, 3.0),
        bias: BiasEstimation::NONE,
        low_pass: LowPass::None,
        max_consecutive_invalid: 5,
    }
}

fn transitions(
    obs: &mut dyn ContactObserver,
    signal: impl Fn(f64) -> Vector3<f64>,
    n: usize,
) -> usize {
    let mut c = ContactState::default();
    let mut last = false;
    let mut count = 0;
    for k in 0..n {
        let t = k as f64 * DT;
        obs.observe(t, DT, &signal(t), &mut c).unwrap();
        if c.in_contact[0] != last {
            count += 1;
            last = c.in_contact[0];
        }
    }
    count
}

#[test]
fn threshold_observer_switches_desired_force_per_eq_4_11() {
    let mut obs = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::new(10.0, 0.0, -5.0),
        threshold: Vector3::new(1.0, 1.0, 0.5),
    })
    .unwrap();
    let mut c = ContactState::default();
    obs.observe(0.0, DT, &Vector3::new(1.5, 0.2, -0.6), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [true, false, true]);
    assert_eq!(c.f_desired, Vector3::new(10.0, 0.0, -5.0));
    assert_eq!(c.f_filtered, Vector3::new(1.5, 0.2, -0.6));
    obs.observe(DT, DT, &Vector3::new(0.9, 3.0, 0.4), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [false, true, false]);
    assert_eq!(c.f_desired, Vector3::zeros());
}

#[test]
fn hysteresis_prevents_chatter_around_threshold() {
    // a force oscillating ±1 N around the 5 N on-threshold, with ±0.5 N fast noise
    let signal = |t: f64| Vector3::new(5.0 + (2.0 * t).sin() + 0.5 * (97.0 * t).sin(), 0.0, 0.0);
    let mut naive = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::repeat(10.0),
        threshold: Vector3::repeat(5.0),
    })
    .unwrap();
    let mut robust = RobustObserver::new(robust_params()).unwrap();
    let n_naive = transitions(&mut naive, signal, 2000);
    let n_robust = transitions(&mut robust, signal, 2000);
    assert!(n_naive > 50, "the plain threshold chatters: {n_naive}");
    assert_eq!(
        n_robust, 1,
        "hysteresis: one switch on, never off (signal stays > 2 N)"
    );
}

#[test]
fn hysteresis_releases_below_off_threshold_only() {
    let mut obs = RobustObserver::new(robust_params()).unwrap();
    let mut c = ContactState::default();
    for (f, expect) in [
        (4.9, false),
        (5.1, true),
        (3.0, true),
        (2.1, true),
        (1.9, false),
        (4.0, false),
        (-6.0, false),
    ] {
        obs.observe(0.0, DT, &Vector3::new(f, 0.0, 0.0), &mut c)
            .unwrap();
        assert_eq!(c.in_contact[0], expect, "f = {f}");
        assert_eq!(c.f_desired.x, if expect { 10.0 } else { 0.0 });
    }
    // `Either` on y reacts to both signs, `Disabled` on z never
    obs.observe(0.0, DT, &Vector3::new(0.0, -6.0, 100.0), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [false, true, false]);
    assert_eq!(c.f_desired, Vector3::new(0.0, -7.0, 0.0));
}

#[test]
fn debounce_delays_contact_by_the_documented_time() {
    for &(debounce, n) in &[(0.0, 0usize), (0.05, 5), (0.1, 10), (0.123, 13)] {
        let mut obs = RobustObserver::new(RobustObserverParams {
            debounce_on: debounce,
            debounce_off: debounce,
            ..robust_params()
        })
        .unwrap();
        let mut c = ContactState::default();
        let k0 = 20; // force steps above the threshold at sample k0
        let mut k_on = None;
        for k in 0..200 {
            let f = if k >= k0 && k < 100 { 8.0 } else { 0.0 };
            obs.observe(k as f64 * DT, DT, &Vector3::new(f, 0.0, 0.0), &mut c)
                .unwrap();
            if c.in_contact[0] && k_on.is_none() {
                k_on = Some(k);
            }
            if k == 99 {
                assert!(c.in_contact[0]);
            }
            if k >= 100 && k < 100 + n {
                assert!(c.in_contact[0], "release is debounced too");
            }
            if k == 100 + n {
                assert!(!c.in_contact[0]);
            }
        }
        // contact declared ceil(debounce / dt) samples after the crossing
        assert_eq!(k_on, Some(k0 + n), "debounce {debounce}");
    }
}

#[test]
fn debounce_ignores_spikes_shorter_than_the_debounce_time() {
    let mut obs = RobustObserver::new(RobustObserverParams {
        debounce_on: 0.05,
        ..robust_params()
    })
    .unwrap();
    let mut c = ContactState::default();
    for k in 0..100 {
        // 4-sample spikes (0.04 s < 0.05 s) every 10 samples
        let f = if k % 10 < 4 { 20.0 } else { 0.0 };
        obs.observe(k as f64 * DT, DT, &Vector3::new(f, 0.0, 0.0), &mut c)
            .unwrap();
        assert!(!c.in_contact[0]);
    }
}

#[test]
fn bias_zeroing_removes_a_constant_offset() {
    let offset = Vector3::new(1.3, -0.8, 0.4);
    let mut obs = RobustObserver::new(RobustObserverParams {
        bias: BiasEstimation {
            initial_samples: 50,
            time_constant: None,
        },
        ..robust_params()
    })
    .unwrap();
    let mut c = ContactState::default();
    for k in 0..50 {
        obs.observe(k as f64 * DT, DT, &offset, &mut c).unwrap();
        assert!(!c.in_contact[0] && c.f_filtered == Vector3::zeros());
    }
    assert!(!obs.calibrating());
    assert!((obs.bias() - offset).amax() < 1e-12);
    // contact force 4 N on top of the offset: 5.3 N raw, still no contact (on at 5 N)
    obs.observe(0.5, DT, &(offset + Vector3::new(4.0, 0.0, 0.0)), &mut c)
        .unwrap();
    assert!((c.f_filtered - Vector3::new(4.0, 0.0, 0.0)).amax() < 1e-12);
    assert!(!c.in_contact[0]);
}

#[test]
fn slow_bias_estimator_tracks_drift_and_freezes_in_contact() {
    let tau_b = 2.0;
    let mut obs = RobustObserver::new(RobustObserverParams {
        bias: BiasEstimation {
            initial_samples: 10,
            time_constant: Some(tau_b),
        },
        ..robust_params()
    })
    .unwrap();
    let mut c = ContactState::default();
    let mut k = 0;
    for _ in 0..10 {
        obs.observe(k as f64 * DT, DT, &Vector3::zeros(), &mut c)
            .unwrap();
        k += 1;
    }
    // the sensor offset jumps to 1 N (drift): the estimate follows 1 − e^{−t/τ_b}
    for i in 1..=200 {
        obs.observe(k as f64 * DT, DT, &Vector3::new(1.0, 0.0, 0.0), &mut c)
            .unwrap();
        k += 1;
        let expected = 1.0 - (-(i as f64) * DT / tau_b).exp();
        assert!((obs.bias().x - expected).abs() < 1e-12);
    }
    // contact: the estimate is frozen while in contact
    let b = obs.bias().x;
    for _ in 0..300 {
        obs.observe(k as f64 * DT, DT, &Vector3::new(9.0, 0.0, 0.0), &mut c)
            .unwrap();
        k += 1;
        assert!(c.in_contact[0]);
        assert_eq!(obs.bias().x, b);
    }
}

#[test]
fn low_pass_has_the_configured_time_constant() {
    for lp in [
        LowPass::TimeConstant(0.2),
        LowPass::CutoffHz(1.0 / (2.0 * std::f64::consts::PI * 0.2)),
    ] {
        let mut obs = RobustObserver::new(RobustObserverParams {
            low_pass: lp,
            ..robust_params()
        })
        .unwrap();
        assert!((obs.time_constant() - 0.2).abs() < 1e-15);
        let mut c = ContactState::default();
        let step = Vector3::new(1.0, 2.0, -3.0);
        for k in 1..=100 {
            obs.observe(k as f64 * DT, DT, &step, &mut c).unwrap();
            let expected = 1.0 - (-(k as f64) * DT / 0.2).exp();
            assert!((c.f_filtered - step * expected).amax() < 1e-12);
            if k == 20 {
                // after exactly τ: 1 − 1/e of the step
                assert!((c.f_filtered.x - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn invalid_samples_are_held_never_propagated() {
    let mut obs = RobustObserver::new(RobustObserverParams {
        low_pass: LowPass::TimeConstant(0.05),
        ..robust_params()
    })
    .unwrap();
    let mut c = ContactState::default();
    for k in 0..30 {
        obs.observe(k as f64 * DT, DT, &Vector3::new(8.0, 0.0, 0.0), &mut c)
            .unwrap();
    }
    let bad = [
        Vector3::new(f64::NAN, 0.0, 0.0),
        Vector3::new(0.0, f64::INFINITY, 0.0),
        Vector3::new(0.0, 0.0, f64::NEG_INFINITY),
    ];
    for (i, b) in bad.iter().enumerate() {
        obs.observe(0.3 + i as f64 * DT, DT, b, &mut c).unwrap();
        assert!(obs.last_sample_rejected());
        assert!(c.f_filtered.iter().all(|x| x.is_finite()));
        assert!(c.f_desired.iter().all(|x| x.is_finite()));
        assert!(c.in_contact[0], "held value keeps the contact");
    }
    assert_eq!(obs.rejected_samples(), 3);
    obs.observe(0.4, DT, &Vector3::new(8.0, 0.0, 0.0), &mut c)
        .unwrap();
    assert!(!obs.last_sample_rejected());
    // too many in a row: error, output unchanged
    for _ in 0..5 {
        obs.observe(0.5, DT, &bad[0], &mut c).unwrap();
    }
    let before = c;
    assert!(matches!(
        obs.observe(0.6, DT, &bad[0], &mut c),
        Err(MmError::NonFinite {
            what: "f_measured",
            index: 0
        })
    ));
    assert_eq!(c, before);
    // the threshold observer errors at once
    let mut th = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::repeat(1.0),
        threshold: Vector3::repeat(1.0),
    })
    .unwrap();
    assert!(th.observe(0.0, DT, &bad[1], &mut c).is_err());
    assert_eq!(c, before);
}

#[test]
fn invalid_observer_parameters_are_rejected() {
    let ok = robust_params();
    let bads = [
        RobustObserverParams {
            on_threshold: Vector3::new(2.0, 5.0, 5.0),
            ..ok
        },
        RobustObserverParams {
            off_threshold: Vector3::new(-1.0, 2.0, 2.0),
            ..ok
        },
        RobustObserverParams {
            debounce_on: -0.1,
            ..ok
        },
        RobustObserverParams {
            debounce_off: f64::NAN,
            ..ok
        },
        RobustObserverParams {
            low_pass: LowPass::TimeConstant(0.0),
            ..ok
        },
        RobustObserverParams {
            low_pass: LowPass::CutoffHz(-3.0),
            ..ok
        },
        RobustObserverParams {
            bias: BiasEstimation {
                initial_samples: 0,
                time_constant: Some(-1.0),
            },
            ..ok
        },
    ];
    for b in bads {
        assert!(
            matches!(
                RobustObserver::new(b),
                Err(MmError::InvalidParameter { .. })
            ),
            "{b:?}"
        );
    }
    assert!(RobustObserver::new(RobustObserverParams {
        f_desired: Vector3::new(f64::NAN, 0.0, 0.0),
        ..ok
    })
    .is_err());
    assert!(ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::zeros(),
        threshold: Vector3::new(0.0, -1.0, 0.0)
    })
    .is_err());
    let mut obs = RobustObserver::new(ok).unwrap();
    let mut c = ContactState::default();
    assert!(obs.observe(0.0, 0.0, &Vector3::zeros(), &mut c).is_err());
    assert!(obs
        .observe(f64::NAN, DT, &Vector3::zeros(), &mut c)
        .is_err());
}

#[test]
fn reset_forgets_contact_bias_and_counters() {
    let mut obs = RobustObserver::new(RobustObserverParams {
        bias: BiasEstimation {
            initial_samples: 3,
            time_constant: Some(1.0),
        },
        ..robust_params()
    })
    .unwrap();
    let mut c = ContactState::default();
    for _ in 0..3 {
        obs.observe(0.0, DT, &Vector3::new(0.5, 0.0, 0.0), &mut c)
            .unwrap();
    }
    obs.observe(0.0, DT, &Vector3::new(9.0, 0.0, 0.0), &mut c)
        .unwrap();
    obs.observe(0.0, DT, &Vector3::new(f64::NAN, 0.0, 0.0), &mut c)
        .unwrap();
    assert!(c.in_contact[0] && obs.rejected_samples() == 1);
    obs.reset();
    assert!(obs.calibrating());
    assert_eq!(*obs.bias(), Vector3::zeros());
    assert_eq!(obs.rejected_samples(), 0);
}

proptest! {
    #[test]
    fn robust_output_is_finite_for_any_mix_of_valid_and_invalid_samples(
        samples in proptest::collection::vec(
            prop_oneof![
                (-50.0..50.0f64).prop_map(Some),
                Just(None),
            ], 1..200),
    ) {
        let mut obs = RobustObserver::new(RobustObserverParams {
            bias: BiasEstimation { initial_samples: 5, time_constant: Some(1.0) },
            low_pass: LowPass::CutoffHz(10.0),
            max_consecutive_invalid: usize::MAX,
            ..robust_params()
        }).unwrap();
        let mut c = ContactState::default();
        for (k, s) in samples.iter().enumerate() {
            let f = match s { Some(x) => Vector3::new(*x, -x, 0.5 * x), None => Vector3::new(f64::NAN, 1.0, f64::INFINITY) };
            obs.observe(k as f64 * DT, DT, &f, &mut c).unwrap();
            prop_assert!(c.f_filtered.iter().all(|x| x.is_finite()));
            prop_assert!(obs.bias().iter().all(|x| x.is_finite()));
            for i in 0..3 {
                prop_assert_eq!(c.f_desired[i], if c.in_contact[i] { robust_params().f_desired[i] } else { 0.0 });
            }
        }
    }
}

fn eq_4_11_observer() -> ThresholdObserver {
    ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::new(10.0, -4.0, 0.0),
        threshold: Vector3::repeat(1.0),
    })
    .unwrap()
}

#[test]
fn per_axis_position_condition_of_eq_4_11_needs_force_and_position_error() {
    let mut obs = eq_4_11_observer()
        .with_position_error(PositionErrorCondition::PerAxis(Vector3::repeat(0.01)))
        .unwrap();
    let mut c = ContactState::default();
    // (force above threshold, |e| above threshold) per axis: x both, y force only,
    // z position only.
    obs.set_position_error(&Vector3::new(0.02, 0.005, -0.3));
    obs.observe(0.0, DT, &Vector3::new(2.0, -2.0, 0.5), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [true, false, false]);
    assert_eq!(c.f_desired, Vector3::new(10.0, 0.0, 0.0));
    // Position error on y too (sign irrelevant): y switches on.
    obs.set_position_error(&Vector3::new(0.02, -0.05, -0.3));
    obs.observe(DT, DT, &Vector3::new(2.0, -2.0, 0.5), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [true, true, false]);
    assert_eq!(c.f_desired, Vector3::new(10.0, -4.0, 0.0));
    // Zero position error: free space whatever the force (an ideal-sensor drift).
    obs.set_position_error(&Vector3::zeros());
    obs.observe(2.0 * DT, DT, &Vector3::new(5.0, 5.0, 5.0), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [false; 3]);
    assert_eq!(c.f_desired, Vector3::zeros());
    assert_eq!(c.f_filtered, Vector3::repeat(5.0));
}

#[test]
fn norm_position_condition_gates_every_axis_on_the_error_norm() {
    let mut obs = eq_4_11_observer()
        .with_position_error(PositionErrorCondition::Norm(0.05))
        .unwrap();
    let mut c = ContactState::default();
    // |(0.03, 0.04, 0)| = 0.05: not above the threshold.
    obs.set_position_error(&Vector3::new(0.03, 0.04, 0.0));
    obs.observe(0.0, DT, &Vector3::new(2.0, 2.0, 0.0), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [false; 3]);
    // |(0.03, 0.041, 0)| > 0.05: every axis with enough force is in contact.
    obs.set_position_error(&Vector3::new(0.03, 0.041, 0.0));
    obs.observe(DT, DT, &Vector3::new(2.0, 2.0, 0.0), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [true, true, false]);
}

#[test]
fn position_condition_needs_a_fresh_finite_error_and_is_off_by_default() {
    let mut obs = eq_4_11_observer()
        .with_position_error(PositionErrorCondition::PerAxis(Vector3::repeat(0.01)))
        .unwrap();
    let mut c = ContactState::default();
    let before = c;
    // Never supplied.
    assert!(matches!(
        obs.observe(0.0, DT, &Vector3::new(2.0, 0.0, 0.0), &mut c),
        Err(MmError::Unsupported(_))
    ));
    assert_eq!(c, before);
    // Supplied once, consumed by one observe: the next one errors again.
    obs.set_position_error(&Vector3::new(0.1, 0.0, 0.0));
    obs.observe(0.0, DT, &Vector3::new(2.0, 0.0, 0.0), &mut c)
        .unwrap();
    assert!(c.in_contact[0]);
    assert!(obs
        .observe(DT, DT, &Vector3::new(2.0, 0.0, 0.0), &mut c)
        .is_err());
    // Reset forgets a supplied error.
    obs.set_position_error(&Vector3::new(0.1, 0.0, 0.0));
    obs.reset();
    assert!(obs
        .observe(DT, DT, &Vector3::new(2.0, 0.0, 0.0), &mut c)
        .is_err());
    // NaN error is an error, not a contact decision.
    obs.set_position_error(&Vector3::new(f64::NAN, 0.0, 0.0));
    assert!(matches!(
        obs.observe(DT, DT, &Vector3::new(2.0, 0.0, 0.0), &mut c),
        Err(MmError::NonFinite {
            what: "position_error",
            ..
        })
    ));
    // Invalid thresholds.
    assert!(eq_4_11_observer()
        .with_position_error(PositionErrorCondition::Norm(-1.0))
        .is_err());
    assert!(eq_4_11_observer()
        .with_position_error(PositionErrorCondition::PerAxis(Vector3::new(
            0.0,
            f64::NAN,
            0.0
        )))
        .is_err());
    // Default: the force alone decides; a supplied error changes nothing.
    let mut plain = eq_4_11_observer();
    assert_eq!(plain.position_condition(), PositionErrorCondition::None);
    let (mut a, mut b) = (ContactState::default(), ContactState::default());
    plain
        .observe(0.0, DT, &Vector3::new(2.0, 0.5, 0.0), &mut a)
        .unwrap();
    plain.set_position_error(&Vector3::zeros());
    plain
        .observe(0.0, DT, &Vector3::new(2.0, 0.5, 0.0), &mut b)
        .unwrap();
    assert_eq!(a, b);
    assert_eq!(a.in_contact, [true, false, false]);
}

#[test]
fn gate_and_box_forward_the_position_error() {
    let obs = eq_4_11_observer()
        .with_position_error(PositionErrorCondition::PerAxis(Vector3::repeat(0.01)))
        .unwrap();
    let mut boxed: Box<dyn ContactObserver> = Box::new(ContactGate(obs));
    let mut c = ContactState::default();
    boxed.set_position_error(&Vector3::new(0.1, 0.0, 0.0));
    boxed
        .observe(0.0, DT, &Vector3::new(2.0, 2.0, 0.0), &mut c)
        .unwrap();
    assert_eq!(c.in_contact, [true, false, false]);
    // The gate zeroed the force on y, which the position condition kept out of contact.
    assert_eq!(c.f_filtered, Vector3::new(2.0, 0.0, 0.0));
}
