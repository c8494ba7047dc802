//! Laws of the redundancy-parameter maps (Eq. 3.4-3.6, 3.16-3.19, 4.5-4.6, errata fixed):
//! round trips q → ρ → q and ρ → q → ρ, bounds that keep the arm inside its workspace,
//! the manipulability band and its optimum at q2 = ±90°, and errors.
#![allow(non_snake_case)]

use mm_core::MmError;
use mm_kinematics::analytic_ik::Elbow;
use mm_kinematics::planar::PlanarModel;
use mm_kinematics::rho::{wrap_angle, PlanarRhoMap, RhoLimits, SpatialRhoMap};
use mm_kinematics::spatial::SpatialModel;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn thesis_map() -> PlanarRhoMap {
    PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap()
}

fn planar_map() -> impl Strategy<Value = PlanarRhoMap> {
    (
        0.5..5.0f64,
        0.5..5.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        0.05..0.3f64,
        0.0..0.05f64,
        0.0..1.0f64,
    )
        .prop_map(|(l1, l2, d, h, rmin_frac, margin, delta)| {
            let m = PlanarModel::new(l1, l2, d, h).unwrap();
            PlanarRhoMap::new(
                m,
                RhoLimits::new(rmin_frac * m.reach(), margin, delta).unwrap(),
            )
            .unwrap()
        })
}

fn spatial_map() -> impl Strategy<Value = SpatialRhoMap> {
    (
        0.0..1.5f64,
        0.2..1.5f64,
        0.2..1.5f64,
        -0.5..0.5f64,
        0.05..0.3f64,
        0.0..0.02f64,
        0.0..0.3f64,
    )
        .prop_map(|(l1, l2, l3, d, rmin_frac, margin, delta)| {
            let m = SpatialModel::new(l1, l2, l3, d).unwrap();
            SpatialRhoMap::new(
                m,
                RhoLimits::new(rmin_frac * m.reach(), margin, delta).unwrap(),
            )
            .unwrap()
        })
}

fn elbow_angle() -> impl Strategy<Value = (Elbow, f64)> {
    (
        prop_oneof![Just(Elbow::Up), Just(Elbow::Down)],
        0.05..(PI - 0.05),
    )
        .prop_map(|(e, a)| (e, e.sign() * a))
}

proptest! {
    #[test]
    fn planar_rho_round_trip_q_to_rho_to_q(
        map in planar_map(), q1 in -PI..PI, (elbow, q2) in elbow_angle(), x_b in -5.0..5.0f64
    ) {
        let q = [q1, q2, x_b];
        let (p, rho) = map.rho_of_q(&q).unwrap();
        // Eq. (3.4): ρ is the arm's horizontal reach.
        prop_assert!((rho - map.model().arm_fk(q1, q2).unwrap().x).abs() < 1e-12);
        let back = map.q_of_rho(&p, rho, elbow).unwrap();
        prop_assert!(wrap_angle(back[0] - q1).abs() < 1e-7);
        prop_assert!(wrap_angle(back[1] - q2).abs() < 1e-7);
        prop_assert!((back[2] - x_b).abs() < 1e-12);
    }

    #[test]
    fn planar_rho_within_bounds_gives_a_configuration_that_reaches_the_target_with_that_rho(
        map in planar_map(), t_y in -1.0..1.0f64, t_rho in 0.0..1.0f64, x in -10.0..10.0f64, up in any::<bool>()
    ) {
        let m = *map.model();
        let y = m.h() + t_y * (m.reach() - map.limits().margin());
        let bounds = map.rho_bounds(y);
        prop_assume!(bounds.is_ok());
        let [lo, hi] = bounds.unwrap();
        prop_assert!(map.limits().rho_min() <= lo && lo <= hi);
        let rho = lo + t_rho * (hi - lo);
        let p = Vector2::new(x, y);
        let elbow = if up { Elbow::Up } else { Elbow::Down };
        let q = map.q_of_rho(&p, rho, elbow).unwrap();
        let (p_back, rho_back) = map.rho_of_q(&q).unwrap();
        prop_assert!((p_back - p).norm() < 1e-9);
        prop_assert!((rho_back - rho).abs() < 1e-9);
        // Eq. (3.5): the base sits at x − ρ − d.
        prop_assert!((q[2] - (x - rho - m.d())).abs() < 1e-12);
        // The margin keeps the arm off the stretched singularity.
        if map.limits().margin() > 1e-3 {
            prop_assert!(m.manipulability(q[1]).unwrap() > 0.0);
        }
    }

    #[test]
    fn planar_band_lies_within_the_bounds(map in planar_map(), t_y in -1.0..1.0f64) {
        let m = *map.model();
        let y = m.h() + t_y * m.reach();
        if let Ok([lo, hi]) = map.rho_bounds(y) {
            let [a, b] = map.manipulability_band(y).unwrap();
            prop_assert!(lo <= a && a <= b && b <= hi, "band [{}, {}] bounds [{}, {}]", a, b, lo, hi);
        } else {
            prop_assert!(map.manipulability_band(y).is_err());
        }
    }

    #[test]
    fn manipulability_optimum_rho_puts_the_elbow_at_plus_minus_90_degrees(
        map in planar_map(), t_y in -0.99..0.99f64, x in -10.0..10.0f64
    ) {
        let m = *map.model();
        let y = m.h() + t_y * m.d_opt();
        let rho = map.rho_opt(y).unwrap().unwrap();
        for elbow in [Elbow::Up, Elbow::Down] {
            let q = map.q_of_rho(&Vector2::new(x, y), rho, elbow).unwrap();
            prop_assert!((q[1].abs() - FRAC_PI_2).abs() < 1e-7, "q2 = {}", q[1]);
            prop_assert!((m.manipulability(q[1]).unwrap() - m.l1() * m.l2()).abs() < 1e-9);
        }
    }

    #[test]
    fn planar_unreachable_height_reports_distance_from_the_nearest_admissible_point(
        map in planar_map(), excess in 1e-6..3.0f64, sign in prop_oneof![Just(1.0), Just(-1.0)]
    ) {
        let m = *map.model();
        let r_out = m.reach() - map.limits().margin();
        let dy = sign * (r_out + excess);
        match map.rho_bounds(m.h() + dy) {
            Err(MmError::Unreachable { distance }) => {
                let expected = map.limits().rho_min().hypot(dy) - r_out;
                prop_assert!((distance - expected).abs() < 1e-9 && distance > 0.0);
            }
            other => prop_assert!(false, "expected Unreachable, got {:?}", other),
        }
    }

    #[test]
    fn spatial_rho_round_trip_q_to_rho_to_q(
        map in spatial_map(), q1 in -PI..PI, q2 in -1.5..1.5f64, (elbow, q3) in elbow_angle(),
        base in proptest::array::uniform3(-3.0..3.0f64)
    ) {
        let m = *map.model();
        prop_assume!(m.l2() * q2.cos() + m.l3() * (q2 + q3).cos() > 1e-3);
        let q = [q1, q2, q3, base[0], base[1], base[2]];
        let (p, [rho1, rho2, rho3]) = map.rho_of_q(&q).unwrap();
        prop_assert!(wrap_angle(rho2 - q1).abs() < 1e-9);
        prop_assert!(wrap_angle(rho3 - rho2 - base[2]).abs() < 1e-9);
        prop_assert!((-PI < rho2) && (rho2 <= PI));
        let back = map.q_of_rho(&p, rho1, rho2, base[2], elbow).unwrap();
        for i in 0..3 {
            prop_assert!(wrap_angle(back[i] - q[i]).abs() < 1e-7, "q{}: {} vs {}", i + 1, back[i], q[i]);
        }
        for i in 3..6 {
            prop_assert!((back[i] - q[i]).abs() < 1e-9, "base[{}]: {} vs {}", i - 3, back[i], q[i]);
        }
    }

    #[test]
    fn spatial_rho_within_bounds_gives_a_configuration_that_reaches_the_target(
        map in spatial_map(), t_z in -1.0..1.0f64, t_rho in 0.0..1.0f64,
        xy in proptest::array::uniform2(-5.0..5.0f64), rho2 in -PI..PI, theta in -PI..PI, up in any::<bool>()
    ) {
        let m = *map.model();
        let z = m.l1() + t_z * (m.reach() - map.limits().margin());
        let bounds = map.rho1_bounds(z);
        prop_assume!(bounds.is_ok());
        let [lo, hi] = bounds.unwrap();
        let [a, b] = map.manipulability_band(z).unwrap();
        prop_assert!(lo <= a && a <= b && b <= hi);
        let rho1 = lo + t_rho * (hi - lo);
        let p = Vector3::new(xy[0], xy[1], z);
        let elbow = if up { Elbow::Up } else { Elbow::Down };
        let q = map.q_of_rho(&p, rho1, rho2, theta, elbow).unwrap();
        prop_assert!((m.fk(&q).unwrap() - p).norm() < 1e-9);
        prop_assert_eq!(q[0], rho2);
        let (_, r) = map.rho_of_q(&q).unwrap();
        prop_assert!((r[0] - rho1).abs() < 1e-9);
        prop_assert!(wrap_angle(r[1] - rho2).abs() < 1e-9);
        // The arm target in the arm frame is what the arm FK reaches.
        let p_AE = map.arm_target(&p, rho1, rho2).unwrap();
        prop_assert!((m.arm_fk(q[0], q[1], q[2]).unwrap() - p_AE).norm() < 1e-9);
        // The base pose of Eq. (3.19) is the one in q.
        let b = map.base_of_rho(&p, rho1, rho2, theta).unwrap();
        prop_assert_eq!([b.x, b.y, b.z], [q[3], q[4], q[5]]);
        // ρ from the EE position and the base pose alone (no FK) inverts Eq. (3.19).
        let r2 = map.rho_of_ee(&p, &b).unwrap();
        prop_assert!((r2[0] - rho1).abs() < 1e-9);
        prop_assert!(wrap_angle(r2[1] - rho2).abs() < 1e-9);
        prop_assert!(wrap_angle(r2[2] - (rho2 + theta)).abs() < 1e-9);
    }
}

#[test]
fn planar_rho_of_ee_inverts_base_of_rho_and_rejects_nan() {
    let map = thesis_map();
    for (x, rho) in [(8.0, 5.5), (-3.0, 1.0), (12.25, 6.9)] {
        let x_b = map.base_of_rho(x, rho).unwrap();
        assert!((map.rho_of_ee(x, x_b).unwrap() - rho).abs() < 1e-12);
    }
    assert!(map.rho_of_ee(f64::NAN, 0.0).is_err());
    assert!(map.rho_of_ee(1.0, f64::INFINITY).is_err());
}

#[test]
fn thesis_bounds_match_listing_5_1_up_to_the_margin() {
    let map = thesis_map();
    for y in [0.0, 1.0, 3.0, -2.5, 6.0] {
        let [lo, hi] = map.rho_bounds(y).unwrap();
        assert_eq!(lo, 1.0);
        assert!((hi - ((7.0f64 - 0.01).powi(2) - y * y).sqrt()).abs() < 1e-12);
        assert!(hi < (49.0f64 - y * y).sqrt());
    }
}

#[test]
fn band_above_d_opt_is_rho_min_to_rho_min_plus_delta() {
    // Listing 5.1: if y ≥ d_opt the band is [lb, lb + offset].
    let map = thesis_map();
    let d_opt = 3.5 * 2f64.sqrt();
    assert_eq!(map.rho_opt(d_opt + 0.1).unwrap(), None);
    assert_eq!(map.manipulability_band(d_opt + 0.1).unwrap(), [1.0, 2.5]);
    // Just below d_opt the Eq. (4.6) band is clipped at ρ_min.
    let [a, b] = map.manipulability_band(d_opt - 1e-3).unwrap();
    let opt = (d_opt * d_opt - (d_opt - 1e-3f64).powi(2)).sqrt();
    assert_eq!(a, 1.0);
    assert!((b - (opt + 1.5)).abs() < 1e-12);
}

#[test]
fn unequal_links_bound_rho_from_below_by_the_inner_circle() {
    let m = PlanarModel::new(3.0, 1.0, 0.0, 0.0).unwrap();
    let map = PlanarRhoMap::new(m, RhoLimits::new(0.1, 0.01, 0.5).unwrap()).unwrap();
    let [lo, _] = map.rho_bounds(0.5).unwrap();
    assert!((lo - (2.01f64.powi(2) - 0.25).sqrt()).abs() < 1e-12);
    // Above the inner circle ρ_min binds again.
    assert_eq!(map.rho_bounds(2.5).unwrap()[0], 0.1);
    // A reach inside the inner circle is unreachable for the IK.
    assert!(matches!(
        map.q_of_rho(&Vector2::new(0.0, 0.0), 1.0, Elbow::Up),
        Err(MmError::Unreachable { .. })
    ));
}

#[test]
fn spatial_bounds_measure_the_height_from_the_shoulder() {
    let m = SpatialModel::default();
    let map = SpatialRhoMap::new(m, RhoLimits::spatial_default()).unwrap();
    let [lo, hi] = map.rho1_bounds(m.l1()).unwrap();
    assert_eq!(lo, 0.3);
    assert!((hi - (m.reach() - 0.01)).abs() < 1e-12);
    // On the floor (z = 0) the reach is limited by the shoulder height, not by z = 0.
    let [_, hi0] = map.rho1_bounds(0.0).unwrap();
    assert!((hi0 - ((m.reach() - 0.01).powi(2) - m.l1().powi(2)).sqrt()).abs() < 1e-12);
    assert!(matches!(
        map.rho1_bounds(m.l1() + m.reach()),
        Err(MmError::Unreachable { .. })
    ));
}

#[test]
fn theta_zero_policy_makes_rho3_equal_rho2() {
    // Definition 6 of the thesis: θ = 0 ⇒ ρ3 = ρ2.
    let map = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let p = Vector3::new(2.0, 1.0, 0.9);
    let q = map.q_of_rho(&p, 0.8, 0.6, 0.0, Elbow::Up).unwrap();
    let (_, r) = map.rho_of_q(&q).unwrap();
    assert!((r[2] - r[1]).abs() < 1e-12);
    let rec = map.rho_record(0.8, 0.6, 0.0, p.z).unwrap();
    assert_eq!(rec.value, [0.8, 0.6, 0.6]);
    assert_eq!(rec.limits, map.rho1_bounds(p.z).unwrap());
    assert_eq!(rec.band, map.manipulability_band(p.z).unwrap());
}

#[test]
fn maps_reject_non_finite_input_and_infeasible_limits() {
    let map = thesis_map();
    assert!(matches!(
        map.rho_bounds(f64::NAN),
        Err(MmError::NonFinite { .. })
    ));
    assert!(map
        .q_of_rho(&Vector2::new(1.0, f64::NAN), 2.0, Elbow::Up)
        .is_err());
    assert!(map.base_of_rho(1.0, f64::INFINITY).is_err());
    assert!(map.rho_of_q(&[0.0, f64::NAN, 0.0]).is_err());
    assert!(map.rho_record(f64::NAN, 0.0).is_err());
    let s = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    assert!(s
        .q_of_rho(&Vector3::new(1.0, 0.0, 0.5), 0.5, f64::NAN, 0.0, Elbow::Up)
        .is_err());
    // ρ_min = 1 m does not fit the UR10 (reach 1.18 m minus margin is fine, 1.2 is not).
    assert!(SpatialRhoMap::new(
        SpatialModel::default(),
        RhoLimits::new(1.2, 0.01, 0.2).unwrap()
    )
    .is_err());
    // A margin that closes the workspace annulus.
    let m = PlanarModel::new(3.0, 1.0, 0.0, 0.0).unwrap();
    assert!(PlanarRhoMap::new(m, RhoLimits::new(0.1, 1.0, 0.5).unwrap()).is_err());
}

/// Checks an edge jet against central differences of the edge values around `h`; returns
/// `false` (case skipped) when the active piece switches within the stencil.
fn jet_matches_differences(
    f: &dyn Fn(f64) -> Option<[mm_kinematics::rho::EdgeJet; 2]>,
    h: f64,
) -> Result<bool, TestCaseError> {
    let e = 1e-5;
    let (Some(jm), Some(j0), Some(jp)) = (f(h - e), f(h), f(h + e)) else {
        return Ok(false);
    };
    for k in 0..2 {
        // A switch of the active piece shows as a jump of d1 across the stencil.
        if (jp[k].d1 - jm[k].d1).abs() > 2.0 * e * j0[k].d2.abs() + 1e-6 {
            return Ok(false);
        }
        let d1 = (jp[k].value - jm[k].value) / (2.0 * e);
        let d2 = (jp[k].value - 2.0 * j0[k].value + jm[k].value) / (e * e);
        prop_assert!(
            (d1 - j0[k].d1).abs() < 1e-6 * (1.0 + j0[k].d2.abs()),
            "edge {} d1 {} vs {}",
            k,
            j0[k].d1,
            d1
        );
        prop_assert!(
            (d2 - j0[k].d2).abs() < 1e-3 * (1.0 + j0[k].d2.abs()),
            "edge {} d2 {} vs {}",
            k,
            j0[k].d2,
            d2
        );
    }
    Ok(true)
}

proptest! {
    #[test]
    fn bound_and_band_jets_are_the_height_derivatives_of_the_edges(
        map in planar_map(), smap in spatial_map(), t in -1.0..1.0f64
    ) {
        let m = *map.model();
        let y = m.h() + t * m.reach();
        let bounds = |y: f64| map.rho_bounds_jet(y).ok();
        let band = |y: f64| map.manipulability_band_jet(y).ok();
        jet_matches_differences(&bounds, y)?;
        jet_matches_differences(&band, y)?;
        if let Some(j) = bounds(y) {
            prop_assert_eq!([j[0].value, j[1].value], map.rho_bounds(y).unwrap());
            let b = band(y).unwrap();
            prop_assert_eq!([b[0].value, b[1].value], map.manipulability_band(y).unwrap());
        }
        let s = *smap.model();
        let z = s.l1() + t * s.reach();
        let bounds = |z: f64| smap.rho1_bounds_jet(z).ok();
        let band = |z: f64| smap.manipulability_band_jet(z).ok();
        jet_matches_differences(&bounds, z)?;
        jet_matches_differences(&band, z)?;
    }
}

#[test]
fn thesis_upper_bound_jet_is_the_circle_derivative() {
    // ρ_hi = sqrt(R² − y²), R = 6.99: dρ/dy = −y/ρ, d²ρ/dy² = −R²/ρ³.
    let map = thesis_map();
    let y = 2.0;
    let [lo, hi] = map.rho_bounds_jet(y).unwrap();
    let r = 6.99f64;
    let s = (r * r - y * y).sqrt();
    assert_eq!((lo.value, lo.d1, lo.d2), (1.0, 0.0, 0.0));
    assert!((hi.value - s).abs() < 1e-12);
    assert!((hi.d1 + y / s).abs() < 1e-12);
    assert!((hi.d2 + r * r / s.powi(3)).abs() < 1e-12);
}

#[test]
fn jet_check_runs_on_smooth_edges() {
    // Inside the smooth pieces the difference check above is not skipped.
    let map = thesis_map();
    let band = |y: f64| map.manipulability_band_jet(y).ok();
    let bounds = |y: f64| map.rho_bounds_jet(y).ok();
    assert!(jet_matches_differences(&band, 2.0).unwrap());
    assert!(jet_matches_differences(&bounds, -3.0).unwrap());
    let smap = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let band = |z: f64| smap.manipulability_band_jet(z).ok();
    assert!(jet_matches_differences(&band, 1.0).unwrap());
}
