//! Laws of the parallel composition, Eq. (4.13)-(4.15) with both ρ limits.
use mm_core::{Composer, MmError, Reference, Split, TaskReference};
use mm_force::{ArmGeometry, ParallelComposition};
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;

/// Planar thesis model: l1 = l2 = 3.5 m, h = 0, ρ_min = 1 m, margin 0.01 m.
fn planar() -> ParallelComposition {
    let map = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    ParallelComposition::new(ArmGeometry::Planar(map)).unwrap()
}

/// Closed-form planar bounds at height y (Eq. 3.6 errata): [1, sqrt(6.99² − y²)].
fn planar_bounds(y: f64) -> [f64; 2] {
    [1.0, (6.99f64 * 6.99 - y * y).sqrt()]
}

fn spatial() -> (ParallelComposition, SpatialModel) {
    let model = SpatialModel::default();
    let map = SpatialRhoMap::new(model, RhoLimits::spatial_default()).unwrap();
    (
        ParallelComposition::new(ArmGeometry::Spatial(map)).unwrap(),
        model,
    )
}

/// Closed-form spatial ρ1 bounds at height z (Eq. 3.17 errata, height from the shoulder):
/// [0.3, sqrt((l2 + l3 − 0.01)² − (z − l1)²)].
fn spatial_bounds(model: &SpatialModel, z: f64) -> [f64; 2] {
    let r = model.l2() + model.l3() - 0.01;
    let dz = z - model.l1();
    [0.3, (r * r - dz * dz).sqrt()]
}

fn planar_split(rho: f64, y: f64, x_b: f64) -> Split {
    let mut s = Split {
        arm: TaskReference::at_rest(Vector3::new(rho, y, 0.0)),
        base: TaskReference::at_rest(Vector3::new(x_b, 0.0, 0.0)),
        ..Default::default()
    };
    s.rho.value = [rho, 0.0, 0.0];
    s
}

fn spatial_split(rho1: f64, rho2: f64, z: f64, base: Vector3<f64>) -> Split {
    let mut s = Split {
        arm: TaskReference::at_rest(Vector3::new(rho1 * rho2.cos(), rho1 * rho2.sin(), z)),
        base: TaskReference::at_rest(base),
        ..Default::default()
    };
    s.rho.value = [rho1, rho2, rho2 + base.z];
    s
}

/// Horizontal EE position in W up to the (constant) mount offset: base + R_WB(θ) p_AE.
fn spatial_ee_xy(s: &Split) -> [f64; 2] {
    let (st, ct) = s.base.p.z.sin_cos();
    [
        s.base.p.x + ct * s.arm.p.x - st * s.arm.p.y,
        s.base.p.y + st * s.arm.p.x + ct * s.arm.p.y,
    ]
}

#[test]
fn offset_inside_limits_goes_to_the_arm_only_eq_4_13() {
    let mut c = planar();
    let s = planar_split(4.0, 1.0, 2.0);
    let mut out = Split::default();
    c.after_resolution(&s, &Vector3::new(0.3, -0.2, 0.0), &mut out)
        .unwrap();
    assert!((out.arm.p - Vector3::new(4.3, 0.8, 0.0)).amax() < 1e-15);
    assert_eq!(out.base.p, s.base.p);
    assert!(!out.flags.saturated);
    assert_eq!(out.rho.value[0], out.arm.p.x);
    assert!((out.rho.limits[1] - planar_bounds(0.8)[1]).abs() < 1e-12);
}

#[test]
fn arm_pushed_below_rho_min_saturates_and_base_retreats_eq_4_14() {
    let mut c = planar();
    let s = planar_split(1.2, 0.5, 3.0);
    let mut out = Split::default();
    c.after_resolution(&s, &Vector3::new(-0.5, 0.0, 0.0), &mut out)
        .unwrap();
    assert_eq!(out.arm.p.x, 1.0);
    assert!((out.base.p.x - (3.0 - 0.3)).abs() < 1e-12);
    assert!(out.flags.saturated);
}

#[test]
fn arm_pulled_beyond_rho_max_of_the_new_height_moves_base_eq_4_15() {
    let mut c = planar();
    // at y = 3 ρ_max = 6.313; after p_f the height is 3.5, where ρ_max = 6.0505
    let s = planar_split(6.0, 3.0, 0.0);
    let mut out = Split::default();
    c.after_resolution(&s, &Vector3::new(0.5, 0.5, 0.0), &mut out)
        .unwrap();
    let hi = planar_bounds(3.5)[1];
    assert!((out.arm.p.x - hi).abs() < 1e-12);
    assert!((out.arm.p.y - 3.5).abs() < 1e-15);
    assert!((out.base.p.x - (6.5 - hi)).abs() < 1e-12);
    assert!(out.flags.saturated);
    assert_eq!(out.rho.limits, [1.0, out.arm.p.x]);
}

#[test]
fn infeasible_new_height_drops_vertical_offset_as_best_effort() {
    let mut c = planar();
    let s = planar_split(1.5, 6.5, 0.0);
    let mut out = Split::default();
    c.after_resolution(&s, &Vector3::new(0.1, 0.6, 0.0), &mut out)
        .unwrap();
    assert!(out.flags.best_effort);
    assert_eq!(out.arm.p.y, 6.5);
    assert!((out.arm.p.x - 1.6).abs() < 1e-12);
    // a split whose own height is infeasible is an error, out unchanged
    let bad = planar_split(1.5, 7.5, 0.0);
    let before = out;
    assert!(matches!(
        c.after_resolution(&bad, &Vector3::new(0.0, 0.1, 0.0), &mut out),
        Err(MmError::Unreachable { .. })
    ));
    assert!(c
        .after_resolution(&s, &Vector3::new(f64::NAN, 0.0, 0.0), &mut out)
        .is_err());
    let mut nan_split = s;
    nan_split.base.p.x = f64::INFINITY;
    assert!(c
        .after_resolution(&nan_split, &Vector3::zeros(), &mut out)
        .is_err());
    assert_eq!(out, before);
}

#[test]
fn parallel_composition_leaves_reference_unchanged_before_resolution() {
    let mut c = planar();
    let r = Reference::EndEffector(TaskReference::at_rest(Vector3::new(5.0, 1.0, 0.0)));
    let mut out = Reference::EndEffector(TaskReference::default());
    c.before_resolution(&r, &Vector3::new(0.1, 0.2, 0.0), &mut out)
        .unwrap();
    assert_eq!(out, r);
    assert!(c
        .before_resolution(&r, &Vector3::new(f64::NAN, 0.0, 0.0), &mut out)
        .is_err());
}

#[test]
fn spatial_saturation_acts_along_rho2_and_base_moves_along_rho3() {
    let (mut c, model) = spatial();
    let theta = 0.6;
    let s = spatial_split(0.35, 0.4, model.l1(), Vector3::new(1.0, 2.0, theta));
    // push the EE back towards the arm base by 0.2 m along the arm's direction in W
    let u = Vector3::new((0.4f64 + theta).cos(), (0.4f64 + theta).sin(), 0.0);
    let mut out = Split::default();
    c.after_resolution(&s, &(-0.2 * u), &mut out).unwrap();
    assert!(out.flags.saturated);
    assert!((out.rho.value[0] - 0.3).abs() < 1e-12);
    assert!((out.rho.value[1] - 0.4).abs() < 1e-12);
    assert!((out.rho.value[2] - (0.4 + theta)).abs() < 1e-12);
    // base retreats by 0.15 m along ρ3
    let db = out.base.p - s.base.p;
    assert!((db - (-0.15) * u).amax() < 1e-12);
    assert_eq!(out.base.p.z, theta);
}

proptest! {
    #[test]
    fn planar_composition_conserves_target_and_respects_both_limits(
        rho in 0.5..7.0f64,
        y in -4.0..4.0f64,
        x_b in -10.0..10.0f64,
        dx in -2.0..2.0f64,
        dy in -1.0..1.0f64,
    ) {
        let mut c = planar();
        let s = planar_split(rho, y, x_b);
        let mut out = Split::default();
        let p_f = Vector3::new(dx, dy, 0.0);
        c.after_resolution(&s, &p_f, &mut out).unwrap();
        // arm + base reconstruct target + p_f
        let before = s.arm.p.x + s.base.p.x;
        let after = out.arm.p.x + out.base.p.x;
        prop_assert!((after - (before + dx)).abs() < 1e-12);
        prop_assert!((out.arm.p.y - (y + dy)).abs() < 1e-12);
        prop_assert_eq!((out.base.p.y, out.base.p.z), (0.0, 0.0));
        // both limits, at the new height
        let [lo, hi] = planar_bounds(y + dy);
        prop_assert!(out.arm.p.x >= lo - 1e-12 && out.arm.p.x <= hi + 1e-12);
        let wanted = rho + dx;
        prop_assert!((out.rho.limits[0] - lo).abs() < 1e-12 && (out.rho.limits[1] - hi).abs() < 1e-12);
        prop_assert_eq!(out.flags.saturated, wanted < out.rho.limits[0] || wanted > out.rho.limits[1]);
        if !out.flags.saturated {
            prop_assert_eq!(out.base.p, s.base.p);
            prop_assert!((out.arm.p.x - wanted).abs() < 1e-15);
        } else if wanted < lo {
            prop_assert!((out.arm.p.x - lo).abs() < 1e-12);  // Eq. 4.14
        } else {
            prop_assert!((out.arm.p.x - hi).abs() < 1e-12);  // Eq. 4.15
        }
    }

    #[test]
    fn spatial_composition_conserves_target_and_respects_both_limits(
        rho1 in 0.0..1.3f64,
        rho2 in -PI..PI,
        theta in -PI..PI,
        dz_shoulder in -0.8..0.8f64,
        bx in -5.0..5.0f64,
        by in -5.0..5.0f64,
        fx in -0.6..0.6f64,
        fy in -0.6..0.6f64,
        fz in -0.2..0.2f64,
    ) {
        let (mut c, model) = spatial();
        let z = model.l1() + dz_shoulder;
        let s = spatial_split(rho1, rho2, z, Vector3::new(bx, by, theta));
        let p_f = Vector3::new(fx, fy, fz);
        let mut out = Split::default();
        c.after_resolution(&s, &p_f, &mut out).unwrap();
        let (e0, e1) = (spatial_ee_xy(&s), spatial_ee_xy(&out));
        prop_assert!((e1[0] - e0[0] - fx).abs() < 1e-12);
        prop_assert!((e1[1] - e0[1] - fy).abs() < 1e-12);
        prop_assert!((out.arm.p.z - (z + fz)).abs() < 1e-12);
        prop_assert_eq!(out.base.p.z, theta);
        let [lo, hi] = spatial_bounds(&model, z + fz);
        let r1 = out.arm.p.x.hypot(out.arm.p.y);
        prop_assert!(r1 >= lo - 1e-12 && r1 <= hi + 1e-12, "ρ1 = {} not in [{}, {}]", r1, lo, hi);
        prop_assert!((out.rho.value[0] - r1).abs() < 1e-12);
        prop_assert!((out.rho.limits[0] - lo).abs() < 1e-12 && (out.rho.limits[1] - hi).abs() < 1e-12);
        let (st, ct) = theta.sin_cos();
        let wanted = (s.arm.p.x + ct * fx + st * fy).hypot(s.arm.p.y - st * fx + ct * fy);
        prop_assert_eq!(out.flags.saturated, wanted < out.rho.limits[0] || wanted > out.rho.limits[1]);
        // the base moves only when saturated, and then along ρ3 (parallel to R_WB p_AE)
        let db = Vector3::new(out.base.p.x - bx, out.base.p.y - by, 0.0);
        if out.flags.saturated {
            let (s3, c3) = out.rho.value[2].sin_cos();
            let cross = db.x * s3 - db.y * c3;
            prop_assert!(cross.abs() < 1e-12);
        } else {
            prop_assert_eq!(db.norm(), 0.0);
        }
    }
}
