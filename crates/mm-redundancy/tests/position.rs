//! Laws of the position-level resolvers (analytic, QP, smooth handover, bypass).
#![allow(non_snake_case)]

use mm_core::{Measurement, MmError, RedundancyResolver, Reference, Split, TaskReference};
use mm_kinematics::analytic_ik::{planar_arm_ik, spatial_arm_ik};
use mm_kinematics::{Elbow, PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::{
    Band, BaseMotion, BaseReference, Bypass, HeadingPolicy, ManipulabilityOptimum, PanCentring,
    PlanarAnalyticResolver, PlanarQpResolver, Quadratic, ReachCentring, RhoConstraint,
    SmoothHandover, SpatialAnalyticResolver, SpatialQpResolver,
};
use nalgebra::{Matrix2, Vector2, Vector3};
use proptest::prelude::*;

fn planar_map() -> PlanarRhoMap {
    PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap()
}

fn spatial_map() -> SpatialRhoMap {
    SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap()
}

fn meas(base: Vector3<f64>) -> Measurement {
    let mut m = Measurement::zeros(6, 6);
    m.base_pose = base;
    m
}

fn ee(p: Vector3<f64>, v: Vector3<f64>, a: Vector3<f64>) -> Reference {
    Reference::EndEffector(TaskReference { p, v, a })
}

/// FK of the planar configuration rebuilt from the split (arm IK of p_AE, base x_b).
fn planar_fk_of_split(split: &Split) -> Vector2<f64> {
    let model = PlanarModel::default();
    let qa = planar_arm_ik(
        &model,
        &Vector2::new(split.arm.p.x, split.arm.p.y),
        Elbow::Up,
    )
    .unwrap();
    model.fk(&[qa.x, qa.y, split.base.p.x]).unwrap()
}

/// FK of the spatial configuration rebuilt from the split.
fn spatial_fk_of_split(split: &Split) -> Vector3<f64> {
    let model = SpatialModel::default();
    let qa = spatial_arm_ik(&model, &split.arm.p, Elbow::Up).unwrap();
    let b = split.base.p;
    model.fk(&[qa.x, qa.y, qa.z, b.x, b.y, b.z]).unwrap()
}

/// Spatial EE velocity from the split: ṗ_WB + R_z(θ) v_AE (θ̇ = 0 in these resolvers).
fn spatial_ee_velocity(split: &Split, v: Vector3<f64>) -> Vector3<f64> {
    let th = split.base.p.z;
    let (s, c) = th.sin_cos();
    let va = v;
    Vector3::new(
        split.base.v.x + c * va.x - s * va.y,
        split.base.v.y + s * va.x + c * va.y,
        va.z,
    )
}

fn planar_target() -> impl Strategy<Value = (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64)> {
    (
        -10.0..10.0f64,
        -4.0..4.0f64,
        proptest::collection::vec(-1.0..1.0f64, 4),
        -10.0..10.0f64,
    )
        .prop_map(|(x, y, d, xb)| {
            (
                Vector3::new(x, y, 0.0),
                Vector3::new(d[0], d[1], 0.0),
                Vector3::new(d[2], d[3], 0.0),
                xb,
            )
        })
}

fn spatial_target(
) -> impl Strategy<Value = (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    (
        proptest::collection::vec(-3.0..3.0f64, 2),
        0.3..1.3f64,
        proptest::collection::vec(-1.0..1.0f64, 6),
        proptest::collection::vec(-3.0..3.0f64, 3),
    )
        .prop_map(|(xy, z, d, b)| {
            (
                Vector3::new(xy[0], xy[1], z),
                Vector3::new(d[0], d[1], d[2]),
                Vector3::new(d[3], d[4], d[5]),
                Vector3::new(b[0], b[1], b[2]),
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn planar_analytic_split_reconstructs_target_and_keeps_rho_in_band(
        (p, v, a, xb) in planar_target(),
    ) {
        let mut r = PlanarAnalyticResolver::new(planar_map(), BaseReference::Measured, Band::Manipulability);
        let mut split = Split::default();
        r.resolve(0.0, 0.01, &ee(p, v, a), &meas(Vector3::new(xb, 0.0, 0.0)), &mut split).unwrap();
        let fk = planar_fk_of_split(&split);
        prop_assert!((fk - p.xy()).norm() < 1e-9, "{fk} vs {p}");
        let rho = split.rho.value[0];
        prop_assert!(rho >= split.rho.band[0] - 1e-12 && rho <= split.rho.band[1] + 1e-12);
        prop_assert!(split.rho.band[0] >= split.rho.limits[0] - 1e-12);
        prop_assert!(split.rho.band[1] <= split.rho.limits[1] + 1e-12);
        // arm + base velocity/acceleration = EE reference.
        prop_assert!((split.arm.v.x + split.base.v.x - v.x).abs() < 1e-12);
        prop_assert!((split.arm.v.y - v.y).abs() < 1e-12);
        prop_assert!((split.arm.a.x + split.base.a.x - a.x).abs() < 1e-12);
        // Eq. 4.7 (errata): ρ* = clamp(x − d − x̄_b, band).
        let expected = (p.x - xb).clamp(split.rho.band[0], split.rho.band[1]);
        prop_assert!((rho - expected).abs() < 1e-12);
    }

    #[test]
    fn spatial_analytic_split_reconstructs_target_and_velocity(
        (p, v, a, b) in spatial_target(),
        heading in prop_oneof![Just(HeadingPolicy::Free), Just(HeadingPolicy::Fixed(0.0))],
    ) {
        let mut r = SpatialAnalyticResolver::new(spatial_map(), BaseReference::Measured, heading, Band::Manipulability).unwrap();
        let mut split = Split::default();
        r.resolve(0.0, 0.01, &ee(p, v, a), &meas(b), &mut split).unwrap();
        let fk = spatial_fk_of_split(&split);
        prop_assert!((fk - p).norm() < 1e-9, "{fk} vs {p}");
        let rho1 = split.rho.value[0];
        prop_assert!(rho1 >= split.rho.band[0] - 1e-12 && rho1 <= split.rho.band[1] + 1e-12);
        prop_assert!((spatial_ee_velocity(&split, split.arm.v) - v).norm() < 1e-12);
        let acc = spatial_ee_velocity(&Split { base: mm_core::TaskReference { v: split.base.a, ..split.base }, ..split }, split.arm.a);
        prop_assert!((acc - a).norm() < 1e-12);
        if heading == HeadingPolicy::Fixed(0.0) {
            prop_assert_eq!(split.base.p.z, 0.0);
        } else {
            prop_assert_eq!(split.base.p.z, b.z);
        }
    }

    #[test]
    fn planar_qp_agrees_with_analytic_on_the_thesis_objective((p, v, a, xb) in planar_target()) {
        let mut an = PlanarAnalyticResolver::new(planar_map(), BaseReference::Measured, Band::Manipulability);
        let mut qp = PlanarQpResolver::thesis(planar_map(), BaseReference::Measured).unwrap();
        let (mut s1, mut s2) = (Split::default(), Split::default());
        let m = meas(Vector3::new(xb, 0.0, 0.0));
        an.resolve(0.0, 0.01, &ee(p, v, a), &m, &mut s1).unwrap();
        qp.resolve(0.0, 0.01, &ee(p, v, a), &m, &mut s2).unwrap();
        prop_assert!((s1.rho.value[0] - s2.rho.value[0]).abs() < 1e-6);
        prop_assert!((s1.base.p - s2.base.p).norm() < 1e-6);
        prop_assert!((planar_fk_of_split(&s2) - p.xy()).norm() < 1e-9);
    }

    #[test]
    fn spatial_qp_agrees_with_analytic_on_the_thesis_objective(
        (p, v, a, b) in spatial_target(),
    ) {
        let mut an = SpatialAnalyticResolver::new(spatial_map(), BaseReference::Measured, HeadingPolicy::Free, Band::Manipulability).unwrap();
        let mut qp = SpatialQpResolver::thesis(spatial_map(), BaseReference::Measured, HeadingPolicy::Free).unwrap();
        let (mut s1, mut s2) = (Split::default(), Split::default());
        an.resolve(0.0, 0.01, &ee(p, v, a), &meas(b), &mut s1).unwrap();
        qp.resolve(0.0, 0.01, &ee(p, v, a), &meas(b), &mut s2).unwrap();
        prop_assert!((s1.rho.value[0] - s2.rho.value[0]).abs() < 1e-6, "{:?} vs {:?}", s1.rho, s2.rho);
        prop_assert!((s1.base.p - s2.base.p).norm() < 1e-6);
        prop_assert!((spatial_fk_of_split(&s2) - p).norm() < 1e-9);
    }

    #[test]
    fn smooth_handover_is_continuous_in_the_target(
        (p, v, a, b) in spatial_target(),
        dp in proptest::collection::vec(-1.0..1.0f64, 6),
    ) {
        let mut base = SmoothHandover::new(spatial_map(), HeadingPolicy::Fixed(0.0), Band::Manipulability, 0.1, 0.05).unwrap();
        let m = meas(b);
        let mut s0 = Split::default();
        // Start from a state inside the band: one warm-up call places the arm base.
        let mut an = SpatialAnalyticResolver::new(spatial_map(), BaseReference::Measured, HeadingPolicy::Fixed(0.0), Band::Manipulability).unwrap();
        an.resolve(0.0, 0.01, &ee(p, v, a), &m, &mut s0).unwrap();
        let m = meas(s0.base.p);
        let eps = 1e-6;
        let dpv = Vector3::new(dp[0], dp[1], 0.0) * eps;
        let dvv = Vector3::new(dp[3], dp[4], dp[5]) * eps;
        let mut r1 = base.clone();
        let mut r2 = base.clone();
        let (mut s1, mut s2) = (Split::default(), Split::default());
        r1.resolve(0.0, 0.01, &ee(p, v, a), &m, &mut s1).unwrap();
        r2.resolve(0.0, 0.01, &ee(p + dpv, v + dvv, a), &m, &mut s2).unwrap();
        // Lipschitz: the split moves by O(Δtarget) in position and velocity.
        let lip = 1e3;
        prop_assert!((s1.base.p - s2.base.p).norm() <= lip * eps);
        prop_assert!((s1.arm.p - s2.arm.p).norm() <= lip * eps);
        prop_assert!((s1.base.v - s2.base.v).norm() <= lip * eps, "{} vs {}", s1.base.v, s2.base.v);
        prop_assert!((s1.arm.v - s2.arm.v).norm() <= lip * eps);
        // And it reconstructs the target with ρ1 in the band.
        prop_assert!((spatial_fk_of_split(&s1) - p).norm() < 1e-9);
        prop_assert!(s1.rho.value[0] >= s1.rho.band[0] - 1e-12 && s1.rho.value[0] <= s1.rho.band[1] + 1e-12);
        prop_assert!((spatial_ee_velocity(&s1, s1.arm.v) - v).norm() < 1e-12);
        base.reset();
    }

    #[test]
    fn unreachable_heights_give_a_clear_error_never_nan(
        y in prop_oneof![7.5..100.0f64, -100.0..-7.5f64], x in -10.0..10.0f64,
    ) {
        let mut r = PlanarAnalyticResolver::new(planar_map(), BaseReference::Measured, Band::Manipulability);
        let mut split = Split::default();
        let res = r.resolve(0.0, 0.01, &ee(Vector3::new(x, y, 0.0), Vector3::zeros(), Vector3::zeros()), &meas(Vector3::zeros()), &mut split);
        let ok = matches!(res, Err(MmError::Unreachable { distance }) if distance > 0.0 && distance.is_finite());
        prop_assert!(ok, "{:?}", res);
        let mut s = SpatialAnalyticResolver::new(spatial_map(), BaseReference::Measured, HeadingPolicy::Free, Band::Manipulability).unwrap();
        let res = s.resolve(0.0, 0.01, &ee(Vector3::new(x, 0.0, y), Vector3::zeros(), Vector3::zeros()), &meas(Vector3::zeros()), &mut split);
        let ok = matches!(res, Err(MmError::Unreachable { .. }));
        prop_assert!(ok, "{:?}", res);
        prop_assert!(split.arm.p.iter().all(|c| c.is_finite()));
    }
}

#[test]
fn analytic_split_velocity_equals_time_derivative_of_split_position() {
    // With a measured (fixed) base reference the split is a function of the reference alone;
    // its chain-rule velocity must match central differences along a trajectory, both inside
    // the band and with an active edge.
    let mut r = SpatialAnalyticResolver::new(
        spatial_map(),
        BaseReference::Measured,
        HeadingPolicy::Fixed(0.3),
        Band::Manipulability,
    )
    .unwrap();
    let m = meas(Vector3::new(0.1, -0.2, 0.3));
    let traj = |t: f64| {
        let p = Vector3::new(
            0.9 + 0.5 * t.sin(),
            0.2 + 0.4 * (0.7 * t).cos(),
            0.9 + 0.2 * (1.3 * t).sin(),
        );
        let v = Vector3::new(
            0.5 * t.cos(),
            -0.28 * (0.7 * t).sin(),
            0.26 * (1.3 * t).cos(),
        );
        let a = Vector3::new(
            -0.5 * t.sin(),
            -0.196 * (0.7 * t).cos(),
            -0.338 * (1.3 * t).sin(),
        );
        (p, v, a)
    };
    let h = 1e-5;
    let mut clamped = 0;
    for k in 0..200 {
        let t = 0.05 * k as f64;
        let (p, v, a) = traj(t);
        let (pp, vp, ap) = traj(t + h);
        let (pm, vm, am) = traj(t - h);
        let (mut s, mut sp, mut sm) = (Split::default(), Split::default(), Split::default());
        r.resolve(t, 0.01, &ee(p, v, a), &m, &mut s).unwrap();
        r.resolve(t, 0.01, &ee(pp, vp, ap), &m, &mut sp).unwrap();
        r.resolve(t, 0.01, &ee(pm, vm, am), &m, &mut sm).unwrap();
        let fd = |x: Vector3<f64>, y: Vector3<f64>| (x - y) / (2.0 * h);
        let regime = |s: &Split| {
            if (s.rho.value[0] - s.rho.band[0]).abs() < 1e-12 {
                1
            } else if (s.rho.value[0] - s.rho.band[1]).abs() < 1e-12 {
                2
            } else {
                0
            }
        };
        if regime(&sp) != regime(&s) || regime(&sm) != regime(&s) {
            continue; // a regime switch inside the stencil: no derivative there
        }
        if regime(&s) != 0 {
            clamped += 1;
        }
        assert!(
            (fd(sp.base.p, sm.base.p) - s.base.v).norm() < 1e-5,
            "t={t}: {} vs {}",
            fd(sp.base.p, sm.base.p),
            s.base.v
        );
        assert!((fd(sp.arm.p, sm.arm.p) - s.arm.v).norm() < 1e-5, "t={t}");
        assert!((fd(sp.base.v, sm.base.v) - s.base.a).norm() < 1e-3, "t={t}");
    }
    assert!(
        clamped > 10,
        "the trajectory must exercise the band edges ({clamped})"
    );
}

#[test]
fn last_planned_base_moves_only_when_the_arm_reaches_the_band() {
    // Thesis behaviour (Fig. 5.10, E1): the arm moves first, the base takes over at the limit.
    let mut r = PlanarAnalyticResolver::new(
        planar_map(),
        BaseReference::LastPlanned,
        Band::Manipulability,
    );
    let m = meas(Vector3::zeros());
    let mut split = Split::default();
    let band = planar_map().manipulability_band(0.0).unwrap();
    let mut x = 4.9497; // ρ_opt at y = 0: sqrt(3.5² + 3.5²)
    let mut base_moved_inside = false;
    for _ in 0..400 {
        x += 0.01;
        r.resolve(
            0.0,
            0.01,
            &ee(
                Vector3::new(x, 0.0, 0.0),
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::zeros(),
            ),
            &m,
            &mut split,
        )
        .unwrap();
        if split.rho.value[0] < band[1] - 1e-9 && split.base.p.x.abs() > 1e-12 {
            base_moved_inside = true;
        }
    }
    assert!(!base_moved_inside);
    assert!((split.rho.value[0] - band[1]).abs() < 1e-12);
    assert!((split.base.p.x - (x - band[1])).abs() < 1e-9);
}

#[test]
fn qp_objectives_compose_and_constraints_hold() {
    // Heavy manipulability weight pulls ρ to ρ_opt; a linear constraint caps ρ.
    let y = 1.0;
    let opt = planar_map().rho_opt(y).unwrap().unwrap();
    let mut qp = PlanarQpResolver::new(
        planar_map(),
        BaseReference::Measured,
        Band::WorkspaceLimits,
        vec![
            Box::new(BaseMotion { weight: 1e-6 }),
            Box::new(ManipulabilityOptimum { weight: 1.0 }),
        ],
        &[],
    )
    .unwrap();
    let mut s = Split::default();
    qp.resolve(
        0.0,
        0.01,
        &ee(
            Vector3::new(2.0, y, 0.0),
            Vector3::zeros(),
            Vector3::zeros(),
        ),
        &meas(Vector3::zeros()),
        &mut s,
    )
    .unwrap();
    assert!(
        (s.rho.value[0] - opt).abs() < 1e-4,
        "{} vs {opt}",
        s.rho.value[0]
    );
    let mut capped = PlanarQpResolver::new(
        planar_map(),
        BaseReference::Measured,
        Band::WorkspaceLimits,
        vec![Box::new(ManipulabilityOptimum { weight: 1.0 })],
        &[RhoConstraint {
            a: Vector2::new(1.0, 0.0),
            lo: -100.0,
            hi: 3.0,
        }],
    )
    .unwrap();
    capped
        .resolve(
            0.0,
            0.01,
            &ee(
                Vector3::new(2.0, y, 0.0),
                Vector3::zeros(),
                Vector3::zeros(),
            ),
            &meas(Vector3::zeros()),
            &mut s,
        )
        .unwrap();
    assert!((s.rho.value[0] - 3.0).abs() < 1e-6);
    // Equal weights on two quadratic targets: the minimiser is their mean (inside limits).
    let mut mean = PlanarQpResolver::new(
        planar_map(),
        BaseReference::Measured,
        Band::WorkspaceLimits,
        vec![
            Box::new(Quadratic {
                weight: 1.0,
                h: Matrix2::new(2.0, 0.0, 0.0, 0.0),
                c: Vector2::new(-2.0 * 2.0, 0.0),
            }),
            Box::new(Quadratic {
                weight: 1.0,
                h: Matrix2::new(2.0, 0.0, 0.0, 0.0),
                c: Vector2::new(-2.0 * 4.0, 0.0),
            }),
        ],
        &[],
    )
    .unwrap();
    mean.resolve(
        0.0,
        0.01,
        &ee(
            Vector3::new(2.0, y, 0.0),
            Vector3::zeros(),
            Vector3::zeros(),
        ),
        &meas(Vector3::zeros()),
        &mut s,
    )
    .unwrap();
    assert!((s.rho.value[0] - 3.0).abs() < 1e-6);
    // Spatial: reach centring moves ρ1 to the middle of the workspace limits.
    let z = 0.9;
    let lim = spatial_map().rho1_bounds(z).unwrap();
    let mut sq = SpatialQpResolver::new(
        spatial_map(),
        BaseReference::Measured,
        HeadingPolicy::Fixed(0.0),
        Band::WorkspaceLimits,
        vec![
            Box::new(ReachCentring { weight: 1.0 }),
            Box::new(BaseMotion { weight: 1e-8 }),
        ],
        &[],
    )
    .unwrap();
    sq.resolve(
        0.0,
        0.01,
        &ee(
            Vector3::new(1.5, 0.5, z),
            Vector3::zeros(),
            Vector3::zeros(),
        ),
        &meas(Vector3::zeros()),
        &mut s,
    )
    .unwrap();
    assert!((s.rho.value[0] - 0.5 * (lim[0] + lim[1])).abs() < 1e-5);
    assert!(PlanarQpResolver::new(
        planar_map(),
        BaseReference::Measured,
        Band::Manipulability,
        vec![Box::new(BaseMotion { weight: -1.0 })],
        &[]
    )
    .is_err());
    assert!(PlanarQpResolver::new(
        planar_map(),
        BaseReference::Measured,
        Band::Manipulability,
        Vec::new(),
        &[]
    )
    .is_err());
}

#[test]
fn bypass_passes_separate_references_and_rejects_end_effector_ones() {
    let arm = TaskReference {
        p: Vector3::new(0.8, 0.1, 0.9),
        v: Vector3::new(0.1, 0.0, 0.0),
        a: Vector3::zeros(),
    };
    let base = TaskReference::at_rest(Vector3::new(1.0, 2.0, 0.5));
    let mut b = Bypass;
    let mut s = Split::default();
    b.resolve(
        0.0,
        0.01,
        &Reference::Separate { arm, base },
        &meas(Vector3::zeros()),
        &mut s,
    )
    .unwrap();
    assert_eq!(s.arm, arm);
    assert_eq!(s.base, base);
    assert!(matches!(
        b.resolve(
            0.0,
            0.01,
            &ee(Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
            &meas(Vector3::zeros()),
            &mut s
        ),
        Err(MmError::Unsupported(_))
    ));
    let mut nan = arm;
    nan.p.x = f64::NAN;
    assert!(b
        .resolve(
            0.0,
            0.01,
            &Reference::Separate { arm: nan, base },
            &meas(Vector3::zeros()),
            &mut s
        )
        .is_err());
    // And the EE resolvers reject separate references.
    let mut an =
        PlanarAnalyticResolver::new(planar_map(), BaseReference::Measured, Band::Manipulability);
    assert!(matches!(
        an.resolve(
            0.0,
            0.01,
            &Reference::Separate { arm, base },
            &meas(Vector3::zeros()),
            &mut s
        ),
        Err(MmError::Unsupported(_))
    ));
}

#[test]
fn qp_and_analytic_agree_along_a_trajectory_with_last_planned_base() {
    // The stateful case: both remember their last planned base; the QP must follow the same
    // base path as the closed form (Eq. 4.7 errata) through many handovers.
    let mut an = SpatialAnalyticResolver::new(
        spatial_map(),
        BaseReference::LastPlanned,
        HeadingPolicy::Free,
        Band::Manipulability,
    )
    .unwrap();
    let mut qp = SpatialQpResolver::thesis(
        spatial_map(),
        BaseReference::LastPlanned,
        HeadingPolicy::Free,
    )
    .unwrap();
    let mut pan = PlanarAnalyticResolver::new(
        planar_map(),
        BaseReference::LastPlanned,
        Band::Manipulability,
    );
    let mut pqp = PlanarQpResolver::thesis(planar_map(), BaseReference::LastPlanned).unwrap();
    let m = meas(Vector3::new(0.0, 0.0, 0.4));
    let (mut s1, mut s2) = (Split::default(), Split::default());
    for k in 0..1000 {
        let t = 0.01 * k as f64;
        let p = Vector3::new(
            1.0 + 0.8 * (0.7 * t).sin(),
            0.6 * (0.4 * t).sin(),
            0.8 + 0.2 * t.cos(),
        );
        an.resolve(
            t,
            0.01,
            &ee(p, Vector3::zeros(), Vector3::zeros()),
            &m,
            &mut s1,
        )
        .unwrap();
        qp.resolve(
            t,
            0.01,
            &ee(p, Vector3::zeros(), Vector3::zeros()),
            &m,
            &mut s2,
        )
        .unwrap();
        assert!(
            (s1.base.p - s2.base.p).norm() < 1e-6,
            "t={t}: {} vs {} {:?} {:?}",
            s1.base.p,
            s2.base.p,
            s1.rho,
            s2.rho
        );
        let pp = Vector3::new(
            5.0 + 3.0 * (0.7 * t).sin(),
            1.0 + 2.0 * (0.3 * t).cos(),
            0.0,
        );
        pan.resolve(
            t,
            0.01,
            &ee(pp, Vector3::zeros(), Vector3::zeros()),
            &m,
            &mut s1,
        )
        .unwrap();
        pqp.resolve(
            t,
            0.01,
            &ee(pp, Vector3::zeros(), Vector3::zeros()),
            &m,
            &mut s2,
        )
        .unwrap();
        assert!(
            (s1.base.p - s2.base.p).norm() < 1e-6,
            "planar t={t}: {} vs {} rho {:?} {:?}",
            s1.base.p,
            s2.base.p,
            s1.rho,
            s2.rho
        );
    }
}

#[test]
fn smooth_handover_keeps_the_base_still_deep_inside_the_band() {
    // Far (> w) from the band's edges the smooth resolver is the thesis' resolver: the base
    // does not move and the arm takes the whole EE motion.
    let map = spatial_map();
    let z = 0.9;
    let band = map.manipulability_band(z).unwrap();
    let mid = 0.5 * (band[0] + band[1]);
    let w = 0.05;
    let mut r = SmoothHandover::new(
        map,
        HeadingPolicy::Fixed(0.0),
        Band::Manipulability,
        w,
        0.05,
    )
    .unwrap();
    let d = SpatialModel::default().d();
    let mut s = Split::default();
    for k in 0..300 {
        let t = 0.01 * k as f64;
        // Radial excursion ±(half band − 2w) around the middle, plus tangential motion.
        let amp = 0.5 * (band[1] - band[0]) - 2.0 * w;
        let p = Vector3::new(d + mid + amp * t.sin(), 0.3 * t.sin(), z);
        let v = Vector3::new(amp * t.cos(), 0.3 * t.cos(), 0.0);
        r.resolve(
            t,
            0.01,
            &ee(p, v, Vector3::zeros()),
            &meas(Vector3::zeros()),
            &mut s,
        )
        .unwrap();
        assert!(
            s.base.p.norm() < 1e-12 && s.base.v.norm() < 1e-12,
            "t={t}: base {}",
            s.base.p
        );
    }
}

/// Pan centring: with base motion `w_b |r − r̄|²` and `w_p (n̂·r)²` and no active bound the
/// QP optimum is the closed form `r = r̄ − w_p/(w_b + w_p) (n̂·r̄) n̂`; a dominant weight turns
/// ρ2 (= q1) onto the centre; the planar resolver rejects the objective.
#[test]
fn pan_centring_moves_rho2_to_the_closed_form_optimum_and_onto_the_centre() {
    let map = spatial_map();
    let z = 0.9;
    let lim = map.rho1_bounds(z).unwrap();
    let d = map.model().d();
    let mid = 0.5 * (lim[0] + lim[1]);
    for (theta, center, angle, w_p) in [(0.0, 0.0, 0.6, 3.0), (0.4, -0.2, 0.9, 1.5)] {
        let base = Vector3::new(0.2, -0.1, theta);
        let pa_bar = Vector2::new(base.x + d * f64::cos(theta), base.y + d * f64::sin(theta));
        let dir = theta + angle;
        let rbar = Vector2::new(dir.cos(), dir.sin()) * mid;
        let p = Vector3::new(pa_bar.x + rbar.x, pa_bar.y + rbar.y, z);
        let n = Vector2::new(-(theta + center).sin(), (theta + center).cos());
        let expected = rbar - n * (w_p / (1.0 + w_p) * n.dot(&rbar));
        assert!(expected.norm() > lim[0] + 0.05 && expected.norm() < lim[1] - 0.05);
        let mut sq = SpatialQpResolver::new(
            map,
            BaseReference::Measured,
            HeadingPolicy::Fixed(theta),
            Band::WorkspaceLimits,
            vec![
                Box::new(BaseMotion { weight: 1.0 }),
                Box::new(PanCentring {
                    weight: w_p,
                    center,
                }),
            ],
            &[],
        )
        .unwrap();
        let mut s = Split::default();
        let r = ee(p, Vector3::zeros(), Vector3::zeros());
        sq.resolve(0.0, 0.01, &r, &meas(base), &mut s).unwrap();
        let [rho1, rho2, rho3] = s.rho.value;
        let got = Vector2::new(rho3.cos(), rho3.sin()) * rho1;
        assert!((got - expected).norm() < 1e-5, "{got} vs {expected}");
        assert!((rho2 - (rho3 - theta)).abs() < 1e-12);
        // The split still reproduces the EE target.
        assert!((spatial_fk_of_split(&s) - p).norm() < 1e-9);
        // Dominant pan weight: ρ2 on the centre.
        let mut strong = SpatialQpResolver::new(
            map,
            BaseReference::Measured,
            HeadingPolicy::Fixed(theta),
            Band::WorkspaceLimits,
            vec![
                Box::new(BaseMotion { weight: 1e-4 }),
                Box::new(PanCentring {
                    weight: 1e3,
                    center,
                }),
            ],
            &[],
        )
        .unwrap();
        strong.resolve(0.0, 0.01, &r, &meas(base), &mut s).unwrap();
        assert!((s.rho.value[1] - center).abs() < 1e-3, "{}", s.rho.value[1]);
    }
    let planar = PlanarQpResolver::new(
        planar_map(),
        BaseReference::Measured,
        Band::Manipulability,
        vec![
            Box::new(BaseMotion { weight: 1.0 }),
            Box::new(PanCentring {
                weight: 1.0,
                center: 0.0,
            }),
        ],
        &[],
    );
    assert!(matches!(planar, Err(MmError::InvalidParameter { .. })));
    let nan_centre = SpatialQpResolver::new(
        map,
        BaseReference::Measured,
        HeadingPolicy::Fixed(0.0),
        Band::WorkspaceLimits,
        vec![Box::new(PanCentring {
            weight: 1.0,
            center: f64::NAN,
        })],
        &[],
    );
    assert!(nan_centre.is_err());
}
