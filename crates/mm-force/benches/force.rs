//! One update of every observer, force law and composer of mm-force.
use criterion::{criterion_group, criterion_main, Criterion};
use mm_core::{Composer, ContactObserver, ContactState, ForceLaw, Reference, Split, TaskReference};
use mm_force::*;
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench_law(c: &mut Criterion, name: &str, law: &mut dyn ForceLaw) {
    let fd = Vector3::new(10.0, 0.0, -5.0);
    let f = Vector3::new(8.0, 0.5, -4.0);
    let mut p_f = Vector3::zeros();
    c.bench_function(name, |b| {
        b.iter(|| {
            law.update(black_box(0.01), black_box(&fd), black_box(&f), &mut p_f)
                .unwrap();
            black_box(p_f)
        })
    });
}

fn laws(c: &mut Criterion) {
    bench_law(
        c,
        "pi_decay_update",
        &mut PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.01, 0.1)).unwrap(),
    );
    bench_law(
        c,
        "admittance_update",
        &mut Admittance::new(AdmittanceParams::uniform(1.0, 50.0, 0.0, 0.1)).unwrap(),
    );
    bench_law(
        c,
        "impedance_update",
        &mut Impedance::new(ImpedanceParams::uniform(1.0, 50.0, 500.0, 0.1)).unwrap(),
    );
    bench_law(
        c,
        "hybrid_pi_decay_update",
        &mut Hybrid::new(
            [true, false, true],
            PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.01, 0.1)).unwrap(),
        )
        .unwrap(),
    );
    // admittance with a dt that changes every call: includes the 3×3 matrix exponentials
    let mut adm = Admittance::new(AdmittanceParams::uniform(1.0, 50.0, 0.0, 0.1)).unwrap();
    let mut p_f = Vector3::zeros();
    let mut k = 0u64;
    c.bench_function("admittance_update_new_dt", |b| {
        b.iter(|| {
            k += 1;
            let dt = if k.is_multiple_of(2) { 0.01 } else { 0.005 };
            adm.update(dt, &Vector3::repeat(10.0), &Vector3::zeros(), &mut p_f)
                .unwrap();
            black_box(p_f)
        })
    });
}

fn observers(c: &mut Criterion) {
    let mut contact = ContactState::default();
    let mut th = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::repeat(10.0),
        threshold: Vector3::repeat(1.0),
    })
    .unwrap();
    let f = Vector3::new(6.0, 0.3, -2.0);
    c.bench_function("threshold_observer_observe", |b| {
        b.iter(|| {
            th.observe(0.0, 0.01, black_box(&f), &mut contact).unwrap();
            black_box(contact.in_contact)
        })
    });
    let mut robust = RobustObserver::new(RobustObserverParams {
        direction: [
            ContactDirection::Positive,
            ContactDirection::Either,
            ContactDirection::Negative,
        ],
        on_threshold: Vector3::repeat(5.0),
        off_threshold: Vector3::repeat(2.0),
        debounce_on: 0.03,
        debounce_off: 0.02,
        f_desired: Vector3::repeat(10.0),
        bias: BiasEstimation {
            initial_samples: 10,
            time_constant: Some(5.0),
        },
        low_pass: LowPass::CutoffHz(20.0),
        max_consecutive_invalid: 3,
    })
    .unwrap();
    for _ in 0..20 {
        robust
            .observe(0.0, 0.01, &Vector3::zeros(), &mut contact)
            .unwrap();
    }
    c.bench_function("robust_observer_observe", |b| {
        b.iter(|| {
            robust
                .observe(0.0, 0.01, black_box(&f), &mut contact)
                .unwrap();
            black_box(contact.in_contact)
        })
    });
}

fn composers(c: &mut Criterion) {
    let planar = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let spatial =
        SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let mut split = Split::default();
    split.arm.p = Vector3::new(1.2, 0.5, 0.9);
    split.base.p = Vector3::new(1.0, 2.0, 0.3);
    let mut out = split;
    for (name, geometry, p_f) in [
        (
            "parallel_planar_free",
            ArmGeometry::Planar(planar),
            Vector3::new(0.1, 0.05, 0.0),
        ),
        (
            "parallel_planar_saturated",
            ArmGeometry::Planar(planar),
            Vector3::new(-0.5, 0.05, 0.0),
        ),
        (
            "parallel_spatial_free",
            ArmGeometry::Spatial(spatial),
            Vector3::new(-0.1, 0.05, 0.02),
        ),
        (
            "parallel_spatial_saturated",
            ArmGeometry::Spatial(spatial),
            Vector3::new(0.5, 0.3, 0.02),
        ),
    ] {
        let mut comp = ParallelComposition::new(geometry).unwrap();
        let mut s = split;
        if let ArmGeometry::Spatial(_) = geometry {
            s.arm.p = Vector3::new(0.5, 0.2, 0.9);
        }
        c.bench_function(name, |b| {
            b.iter(|| {
                comp.after_resolution(black_box(&s), black_box(&p_f), &mut out)
                    .unwrap();
                black_box(out.arm.p)
            })
        });
    }
    let mut pre = PreResolutionComposer::new().unwrap();
    let r = Reference::EndEffector(TaskReference::at_rest(Vector3::new(5.0, 1.0, 0.0)));
    let mut r_out = r;
    c.bench_function("pre_resolution_before", |b| {
        b.iter(|| {
            pre.before_resolution(
                black_box(&r),
                black_box(&Vector3::new(0.1, 0.0, 0.0)),
                &mut r_out,
            )
            .unwrap();
            black_box(r_out)
        })
    });
}

criterion_group!(benches, laws, observers, composers);
criterion_main!(benches);
