//! Laws of the open ρ-level objective contract (`RhoObjective`) and of the Eq. 4.3 measure.
#![allow(non_snake_case)]

use mm_core::{Measurement, MmError, RedundancyResolver, Reference, Split, TaskReference};
use mm_kinematics::{Elbow, PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::{
    Band, BaseMotion, BaseReference, HeadingPolicy, ManipulabilityMeasure, PlanarQpResolver,
    Quadratic, RhoGeometry, RhoModel, RhoObjective, RhoQpContext, SpatialQpResolver,
};
use nalgebra::{Matrix2, Vector2, Vector3};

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

fn at_rest(p: Vector3<f64>) -> Reference {
    Reference::EndEffector(TaskReference::at_rest(p))
}

/// Brute-force argmax over `[lo, hi]` (step 1e-5) of `f`.
fn scan_argmax(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n = ((hi - lo) / 1e-5) as usize;
    let mut best = (f64::NEG_INFINITY, lo);
    for k in 0..=n {
        let rho = lo + (hi - lo) * k as f64 / n as f64;
        let w = f(rho);
        if w > best.0 {
            best = (w, rho);
        }
    }
    best.1
}

#[test]
fn measure_jet_equals_the_kinematic_manipulability_and_its_finite_differences() {
    let pm = planar_map();
    let model = *pm.model();
    let y = model.h() + 0.4;
    let [lo, hi] = pm.rho_bounds(y).unwrap();
    let sm = spatial_map();
    let z = sm.model().l1() + 0.3;
    let [slo, shi] = sm.rho1_bounds(z).unwrap();
    for k in 1..20 {
        let t = k as f64 / 20.0;
        // Planar: l1 l2 |sin q2| of the IK configuration (Eq. 4.5).
        let rho = lo + t * (hi - lo);
        let q = pm.q_of_rho(&Vector2::new(3.0, y), rho, Elbow::Up).unwrap();
        let [w, w1, w2] =
            ManipulabilityMeasure::jet(RhoGeometry::Planar(&pm), rho, y - model.h()).unwrap();
        assert!((w - model.manipulability(q[1]).unwrap()).abs() < 1e-12);
        let f = |r: f64| {
            ManipulabilityMeasure::jet(RhoGeometry::Planar(&pm), r, y - model.h()).unwrap()[0]
        };
        let e = 1e-5;
        assert!((w1 - (f(rho + e) - f(rho - e)) / (2.0 * e)).abs() < 1e-6);
        assert!((w2 - (f(rho + e) - 2.0 * w + f(rho - e)) / (e * e)).abs() < 1e-3);
        // Spatial: |det J_arm| of the IK configuration.
        let rho1 = slo + t * (shi - slo);
        let q = sm
            .q_of_rho(&Vector3::new(1.0, 2.0, z), rho1, 0.3, 0.1, Elbow::Up)
            .unwrap();
        let geo = RhoGeometry::Spatial(&sm);
        let h = z - sm.model().l1();
        let [w, w1, w2] = ManipulabilityMeasure::jet(geo, rho1, h).unwrap();
        let kin = sm.model().arm_manipulability(q[1], q[2]).unwrap();
        assert!((w - kin).abs() < 1e-12, "{w} vs {kin}");
        let f = |r: f64| ManipulabilityMeasure::jet(geo, r, h).unwrap()[0];
        assert!((w1 - (f(rho1 + e) - f(rho1 - e)) / (2.0 * e)).abs() < 1e-6);
        assert!((w2 - (f(rho1 + e) - 2.0 * w + f(rho1 - e)) / (e * e)).abs() < 1e-3);
    }
    // On the boundary of the workspace the slope is infinite: a clear error.
    let outer = model.reach();
    assert!(matches!(
        ManipulabilityMeasure::jet(RhoGeometry::Planar(&pm), outer, 0.0),
        Err(MmError::Singular { .. })
    ));
}

#[test]
fn planar_measure_objective_settles_at_the_brute_force_maximiser_of_eq_4_3() {
    let map = planar_map();
    let model = *map.model();
    let y = model.h() + 0.5;
    let limits = map.rho_bounds(y).unwrap();
    let best = scan_argmax(limits[0], limits[1], |rho| {
        let q = map.q_of_rho(&Vector2::new(0.0, y), rho, Elbow::Up).unwrap();
        model.manipulability(q[1]).unwrap()
    });
    for start in [limits[0] + 0.05, limits[1] - 0.05] {
        let mut qp = PlanarQpResolver::new(
            map,
            BaseReference::LastPlanned,
            Band::WorkspaceLimits,
            vec![
                Box::new(ManipulabilityMeasure { weight: 1.0 }),
                Box::new(BaseMotion { weight: 1e-2 }),
            ],
            &[],
        )
        .unwrap();
        let x = 4.0;
        let xb0 = x - model.d() - start;
        let mut s = Split::default();
        for _ in 0..40 {
            qp.resolve(
                0.0,
                0.01,
                &at_rest(Vector3::new(x, y, 0.0)),
                &meas(Vector3::new(xb0, 0.0, 0.0)),
                &mut s,
            )
            .unwrap();
        }
        let rho = s.rho.value[0];
        assert!((rho - best).abs() < 1e-4, "{rho} vs {best} (start {start})");
        // The split still puts the EE on the target: base + d + ρ = x.
        assert!((s.base.p.x + model.d() + rho - x).abs() < 1e-12);
    }
}

#[test]
fn spatial_measure_objective_settles_at_the_brute_force_maximiser_beyond_rho_opt() {
    let map = spatial_map();
    let m = *map.model();
    let z = m.l1() + 0.2;
    let limits = map.rho1_bounds(z).unwrap();
    let p = Vector3::new(1.0, 0.5, z);
    let best = scan_argmax(limits[0], limits[1], |rho1| {
        let q = map.q_of_rho(&p, rho1, 0.0, 0.0, Elbow::Up).unwrap();
        m.arm_manipulability(q[1], q[2]).unwrap()
    });
    let opt = map.rho1_opt(z).unwrap().unwrap();
    assert!(best > opt + 0.01, "the lever shifts the maximiser outward");
    let theta = 0.3;
    let mut qp = SpatialQpResolver::new(
        map,
        BaseReference::LastPlanned,
        HeadingPolicy::Fixed(theta),
        Band::WorkspaceLimits,
        vec![
            Box::new(ManipulabilityMeasure { weight: 1.0 }),
            Box::new(BaseMotion { weight: 1e-2 }),
        ],
        &[],
    )
    .unwrap();
    // Start with the arm base at reach ρ_lo + 0.05 along the heading direction.
    let start = limits[0] + 0.05;
    let (s_t, c_t) = f64::sin_cos(theta);
    let pa = Vector2::new(p.x, p.y) - Vector2::new(c_t, s_t) * start;
    let b0 = Vector3::new(pa.x - m.d() * c_t, pa.y - m.d() * s_t, theta);
    let mut s = Split::default();
    for _ in 0..60 {
        qp.resolve(0.0, 0.01, &at_rest(p), &meas(b0), &mut s)
            .unwrap();
    }
    let rho1 = s.rho.value[0];
    assert!((rho1 - best).abs() < 1e-4, "{rho1} vs {best}");
    // Purely radial: the direction of the reach stays that of the start.
    assert!((s.rho.value[2] - theta).abs() < 1e-6);
}

#[test]
fn planar_quadratic_with_entries_of_a_second_variable_is_rejected() {
    let with = |h: Matrix2<f64>, c: Vector2<f64>| {
        PlanarQpResolver::new(
            planar_map(),
            BaseReference::Measured,
            Band::Manipulability,
            vec![Box::new(Quadratic { weight: 1.0, h, c })],
            &[],
        )
    };
    assert!(with(Matrix2::new(2.0, 0.0, 0.0, 0.0), Vector2::new(-1.0, 0.0)).is_ok());
    for (h, c) in [
        (Matrix2::identity(), Vector2::zeros()),
        (Matrix2::new(2.0, 0.0, 0.0, 0.0), Vector2::new(0.0, 1.0)),
        (Matrix2::new(2.0, 0.5, 0.5, 0.0), Vector2::zeros()),
    ] {
        assert!(matches!(with(h, c), Err(MmError::InvalidParameter { .. })));
    }
    // The spatial model uses every entry.
    assert!(SpatialQpResolver::new(
        spatial_map(),
        BaseReference::Measured,
        HeadingPolicy::Free,
        Band::Manipulability,
        vec![Box::new(Quadratic {
            weight: 1.0,
            h: Matrix2::identity(),
            c: Vector2::zeros()
        })],
        &[],
    )
    .is_ok());
}

/// A user-defined term that writes the second variable (invalid on the planar model).
#[derive(Debug)]
struct Lateral;

impl RhoObjective for Lateral {
    fn validate(&self, _model: RhoModel) -> Result<(), MmError> {
        Ok(())
    }
    fn add_terms(
        &self,
        _ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        _c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        h[(1, 1)] += 1.0;
        Ok(())
    }
}

/// A user-defined target on ρ1 through the context helper.
#[derive(Debug)]
struct Target(f64);

impl RhoObjective for Target {
    fn validate(&self, _model: RhoModel) -> Result<(), MmError> {
        Ok(())
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        ctx.add_rho1_target(1.0, self.0, h, c);
        Ok(())
    }
}

#[test]
fn user_objectives_are_summed_and_planar_terms_outside_the_variable_are_errors() {
    let map = planar_map();
    let y = map.model().h() + 0.5;
    let band = map.rho_bounds(y).unwrap();
    let target = 0.3 * band[0] + 0.7 * band[1];
    let mut qp = PlanarQpResolver::new(
        map,
        BaseReference::Measured,
        Band::WorkspaceLimits,
        vec![Box::new(Target(target))],
        &[],
    )
    .unwrap();
    let mut s = Split::default();
    let r = at_rest(Vector3::new(2.0, y, 0.0));
    qp.resolve(0.0, 0.01, &r, &meas(Vector3::zeros()), &mut s)
        .unwrap();
    assert!((s.rho.value[0] - target).abs() < 1e-6);
    let mut bad = PlanarQpResolver::new(
        map,
        BaseReference::Measured,
        Band::WorkspaceLimits,
        vec![Box::new(Target(target)), Box::new(Lateral)],
        &[],
    )
    .unwrap();
    assert!(matches!(
        bad.resolve(0.0, 0.01, &r, &meas(Vector3::zeros()), &mut s),
        Err(MmError::InvalidParameter { .. })
    ));
}
