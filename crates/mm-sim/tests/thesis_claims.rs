//! The thesis' results as tests, on the shipped scenarios (each runs in well under 10 s in
//! the test profile).
#![allow(non_snake_case)]

use mm_sim::blocks::resolver::{SmoothConfig, SmoothKind};
use mm_sim::output::summary::Summary;
use mm_sim::output::Trace;
use mm_sim::run::Simulation;
use mm_sim::scenario;

fn run(name: &str) -> (Trace, Summary) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    let loaded = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::build(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let trace = sim.run(&mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let summary = Summary::of(name, &trace);
    assert_eq!(summary.nan_steps, 0, "{name}");
    (trace, summary)
}

fn at(trace: &Trace, col: &str, t: f64) -> f64 {
    let k = (t / trace.dt).round() as usize;
    trace.row(k)[trace.col(col)]
}

#[test]
fn free_space_tracking_error_is_far_below_a_millimetre() {
    // Measured (RK4, 1 ms physics, 10 ms control): RMS 7.7 µm / 9.0 µm / 6.5 µm, max
    // 46 µm / 100 µm / 25 µm. Bounds: RMS ≤ 20 µm, max ≤ 0.2 mm (goal was ≤ 1 mm RMS).
    for name in ["fig5_10_dsl_band", "fig5_10_dsl_noband", "fig5_11_ellipse"] {
        let (_, s) = run(name);
        assert!(
            s.ee_rms_error_free_m <= 2e-5,
            "{name}: RMS {}",
            s.ee_rms_error_free_m
        );
        assert!(
            s.ee_max_error_free_m <= 2e-4,
            "{name}: max {}",
            s.ee_max_error_free_m
        );
        assert_eq!(s.contact_time_s, 0.0);
    }
}

#[test]
fn manipulability_band_keeps_rho_in_the_band_and_moves_the_base_more() {
    let (band_trace, band) = run("fig5_10_dsl_band");
    let (_, noband) = run("fig5_10_dsl_noband");
    // Fig. 5.10: with the band the arm stays within ρ_opt ± Δ (up to 1.5 cm measured while
    // the base accelerates at a hard handover; bound 2 cm), so the base travels more.
    for k in 0..band_trace.len() {
        let r = band_trace.row(k);
        let rho = r[band_trace.col("rho")];
        assert!(
            rho >= r[band_trace.col("band_lo")] - 0.02
                && rho <= r[band_trace.col("band_hi")] + 0.02
        );
    }
    assert!(
        band.base_travel_m > noband.base_travel_m + 0.1,
        "{} vs {}",
        band.base_travel_m,
        noband.base_travel_m
    );
    assert!(noband.rho_max_seen > band.rho_max_seen);
}

#[test]
fn fig5_12_steady_contact_force_matches_the_leaky_integrator_prediction() {
    // On the flat lower side (middle at t = 6 s and 26 s) the reference penetrates the floor
    // y = 0.75 by a constant δ; the quasi-static fixed point of the PI law with decay
    // (mm_force::PiDecay::steady_state_force_error) predicts the force.
    let (trace, _) = run("fig5_12_ellipse_walls");
    for t in [6.0, 26.0] {
        let delta = 0.75 - at(&trace, "ref_y", t);
        let df = mm_force::PiDecay::steady_state_force_error(
            1000.0, 0.001, 0.01, 0.01, 0.01, 10.0, delta,
        )
        .expect("K_d > 0 has a fixed point");
        let predicted = 10.0 - df;
        let f = -at(&trace, "f_true_y", t);
        assert!(
            ((f - predicted) / predicted).abs() < 0.02,
            "t = {t}: f = {f}, predicted {predicted}"
        );
        // The decay leaves a force offset by design (thesis §5.2): f ≠ f_d.
        assert!((f - 10.0).abs() > 1.0);
    }
}

#[test]
fn fig5_13_arm_retracts_to_rho_min_base_stops_at_the_wall_and_force_reaches_f_d() {
    let (trace, s) = run("fig5_13_wall_block");
    let n = trace.len() - 1;
    let last = trace.row(n);
    let rho = last[trace.col("rho")];
    assert!((rho - 1.0).abs() < 1e-3, "final rho {rho}");
    // EE at the wall plus the penetration of f_d = 10 N (1 cm at 1000 N/m); base = EE − ρ_min.
    let base_x = last[trace.col("base_x")];
    assert!((base_x - (12.01 - 1.0)).abs() < 1e-3, "final base {base_x}");
    let base_before = trace.row(n - 200)[trace.col("base_x")];
    assert!(
        (base_x - base_before).abs() < 1e-4,
        "base still moving: {base_before} → {base_x}"
    );
    assert!(
        (s.force_final_n - 10.0).abs() < 0.1,
        "final force {}",
        s.force_final_n
    );
    assert!(s.rho_min_seen > 1.0 - 1e-3);
}

fn last_contact_end(trace: &Trace) -> usize {
    let c = trace.col("contact");
    (0..trace.len())
        .rev()
        .find(|&k| trace.row(k)[c] > 0.5)
        .expect("the run touches the wall")
        + 1
}

#[test]
fn fig5_14_integral_remainder_persists_without_decay_and_vanishes_with_it() {
    let (t0, _) = run("fig5_14_kd0");
    let pf0 = t0.series("p_f_y");
    let peak0 = pf0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let end0 = pf0.last().unwrap().abs();
    assert!(last_contact_end(&t0) + 300 < t0.len());
    // K_d = 0: the offset left at the last contact stays until the end.
    assert!(
        end0 > 0.1 * peak0 && end0 > 0.01,
        "remainder {end0} of peak {peak0}"
    );
    let (t1, _) = run("fig5_14_kd01");
    let pf1 = t1.series("p_f_y");
    let peak1 = pf1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let end1 = pf1.last().unwrap().abs();
    assert!(last_contact_end(&t1) + 300 < t1.len());
    assert!(end1 < 0.01 * peak1, "remainder {end1} of peak {peak1}");
    // Caption variant K_d = 0.01: decays too, ten times slower than K_d = 0.1.
    let (t2, _) = run("fig5_14_kd001");
    let pf2 = t2.series("p_f_y");
    let k_end = last_contact_end(&t2);
    let a = pf2[k_end].abs();
    let b = pf2[k_end + 100].abs();
    assert!(
        b < a && b > 0.2 * a,
        "K_d = 0.01 decays over 1 s from {a} to {b}"
    );
}

#[test]
fn e1_smooth_handover_has_at_least_ten_times_lower_peak_jerk_than_switching() {
    let (_, switching) = run("e1_switching");
    let (_, smooth) = run("e1_smooth");
    assert!(switching.base_travel_m > 3.0 && smooth.base_travel_m > 3.0);
    assert!(
        smooth.ee_peak_jerk_m_s3 * 10.0 <= switching.ee_peak_jerk_m_s3,
        "smooth {} vs switching {}",
        smooth.ee_peak_jerk_m_s3,
        switching.ee_peak_jerk_m_s3
    );
}

/// Largest free-space error at least `settle` s after any contact or reference penetration.
fn settled_free_error(trace: &Trace, settle: f64) -> f64 {
    let (c, rd, e) = (
        trace.col("contact"),
        trace.col("ref_depth"),
        trace.col("ee_err"),
    );
    let mut since = f64::INFINITY;
    let mut worst: f64 = 0.0;
    for k in 0..trace.len() {
        let r = trace.row(k);
        if r[c] > 0.5 || r[rd] > 0.0 {
            since = 0.0;
        } else {
            since += trace.dt;
        }
        if since >= settle {
            worst = worst.max(r[e]);
        }
    }
    worst
}

#[test]
fn e2_robust_observer_keeps_free_space_error_within_a_millimetre_the_thesis_observer_does_not() {
    let (thesis, st) = run("e2_thesis_observer");
    let (robust, sr) = run("e2_robust_observer");
    assert!(st.contact_time_s > 0.5 && sr.contact_time_s > 0.5);
    let e_thesis = settled_free_error(&thesis, 0.5);
    let e_robust = settled_free_error(&robust, 0.5);
    assert!(e_robust <= 1e-3, "robust observer: {e_robust}");
    assert!(e_thesis > 5e-3, "thesis observer: {e_thesis}");
}

#[test]
fn planar_smooth_handover_lowers_the_peak_jerk_of_the_dsl_split() {
    // Beyond the thesis (§7.1): the same DSL run with a C¹ handover zone of 0.5 m inside the
    // band edges instead of the hard clamp of Eq. 4.7.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/fig5_10_dsl_band.toml");
    let mut loaded = scenario::load(&path).unwrap();
    loaded.scenario.controller.resolver =
        scenario::ResolverConfig::new::<SmoothKind>(SmoothConfig {
            width: 0.5,
            rho_min: Some(1.0),
            delta: Some(1.5),
            ..SmoothConfig::default()
        });
    let mut sim = Simulation::build(&loaded).unwrap();
    let smooth = Summary::of("smooth", &sim.run(&mut |_| {}).unwrap());
    let (_, hard) = run("fig5_10_dsl_band");
    assert!(
        smooth.ee_rms_error_free_m < 1e-4,
        "{}",
        smooth.ee_rms_error_free_m
    );
    // Measured 8.5 m/s³ vs 31.7 m/s³ (the reference's own minimum-jerk strokes set the floor).
    assert!(
        smooth.ee_peak_jerk_m_s3 * 2.0 < hard.ee_peak_jerk_m_s3,
        "{} vs {}",
        smooth.ee_peak_jerk_m_s3,
        hard.ee_peak_jerk_m_s3
    );
}
