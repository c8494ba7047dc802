//! Every update of this crate is allocation-free after construction (and a warm-up call).
use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{Composer, ContactObserver, ContactState, ForceLaw, Reference, Split, TaskReference};
use mm_force::*;
use nalgebra::Vector3;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn assert_law_allocates_nothing(law: &mut dyn ForceLaw) {
    let mut p_f = Vector3::zeros();
    let fd = Vector3::new(10.0, 0.0, -3.0);
    law.update(0.01, &fd, &Vector3::new(2.0, 1.0, 0.0), &mut p_f)
        .unwrap();
    let n = count_allocations(|| {
        for k in 0..100 {
            // dt changes too: the exact discretisation is recomputed without allocating
            let dt = if k % 2 == 0 { 0.01 } else { 0.005 };
            law.update(dt, &fd, &Vector3::new(k as f64 * 0.1, 1.0, 0.0), &mut p_f)
                .unwrap();
        }
        // error paths allocate nothing either
        let _ = law.update(0.01, &fd, &Vector3::new(f64::NAN, 0.0, 0.0), &mut p_f);
    });
    assert_eq!(n, 0);
}

fn assert_observer_allocates_nothing(obs: &mut dyn ContactObserver) {
    let mut c = ContactState::default();
    obs.observe(0.0, 0.01, &Vector3::new(1.0, 2.0, 3.0), &mut c)
        .unwrap();
    let n = count_allocations(|| {
        for k in 0..100 {
            let f = if k % 7 == 0 {
                Vector3::new(f64::NAN, 0.0, 0.0)
            } else {
                Vector3::new(k as f64 * 0.2, 0.0, -1.0)
            };
            let _ = obs.observe(k as f64 * 0.01, 0.01, &f, &mut c);
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn counting_allocator_is_installed() {
    assert!(count_allocations(|| vec![1.0f64; 16]) > 0);
}

#[test]
fn force_laws_allocate_nothing_per_update() {
    assert_law_allocates_nothing(
        &mut PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.01, 0.05)).unwrap(),
    );
    assert_law_allocates_nothing(
        &mut Admittance::new(AdmittanceParams::uniform(1.0, 20.0, 5.0, 0.05)).unwrap(),
    );
    assert_law_allocates_nothing(
        &mut Impedance::new(ImpedanceParams::uniform(1.0, 20.0, 500.0, 0.05)).unwrap(),
    );
    assert_law_allocates_nothing(
        &mut AdaptiveIntegral::new(AdaptiveIntegralParams::default()).unwrap(),
    );
    assert_law_allocates_nothing(
        &mut Hybrid::new(
            [true, false, true],
            PiDecay::new(PiDecayParams::uniform(0.001, 0.01, 0.0, 0.05)).unwrap(),
        )
        .unwrap(),
    );
}

#[test]
fn contact_observers_allocate_nothing_per_sample() {
    assert_observer_allocates_nothing(
        &mut ThresholdObserver::new(ThresholdObserverParams {
            f_desired: Vector3::repeat(10.0),
            threshold: Vector3::repeat(1.0),
        })
        .unwrap(),
    );
    assert_observer_allocates_nothing(
        &mut RobustObserver::new(RobustObserverParams {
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
        .unwrap(),
    );
}

#[test]
fn parallel_composition_allocates_nothing() {
    use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
    let planar = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let spatial =
        SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let mut split = Split::default();
    split.arm.p = Vector3::new(0.5, 0.1, 0.9);
    split.base.p = Vector3::new(1.0, 2.0, 0.3);
    for geometry in [ArmGeometry::Planar(planar), ArmGeometry::Spatial(spatial)] {
        let mut c = ParallelComposition::new(geometry).unwrap();
        let mut out = split;
        let r = Reference::EndEffector(TaskReference::at_rest(Vector3::new(1.0, 2.0, 0.5)));
        let mut r_out = r;
        c.after_resolution(&split, &Vector3::new(0.01, 0.0, 0.0), &mut out)
            .unwrap();
        let n = count_allocations(|| {
            for k in 0..100 {
                // offsets inside and outside the limits (both saturation branches)
                let p_f = Vector3::new((k as f64 - 50.0) * 0.02, 0.01, -0.01);
                c.after_resolution(&split, &p_f, &mut out).unwrap();
                c.before_resolution(&r, &p_f, &mut r_out).unwrap();
            }
        });
        assert_eq!(n, 0);
    }
}

#[test]
fn pre_resolution_composer_allocates_nothing() {
    let mut c = PreResolutionComposer::new().unwrap();
    let r = Reference::EndEffector(TaskReference::at_rest(Vector3::new(1.0, 2.0, 0.5)));
    let mut out = r;
    let split = Split::default();
    let mut s_out = split;
    let p_f = Vector3::new(0.01, 0.0, -0.01);
    c.before_resolution(&r, &p_f, &mut out).unwrap();
    let n = count_allocations(|| {
        for _ in 0..100 {
            c.before_resolution(&r, &p_f, &mut out).unwrap();
            c.after_resolution(&split, &p_f, &mut s_out).unwrap();
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn threshold_observer_with_position_condition_allocates_nothing() {
    let mut obs = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::repeat(10.0),
        threshold: Vector3::repeat(1.0),
    })
    .unwrap()
    .with_position_error(PositionErrorCondition::Norm(0.01))
    .unwrap();
    let mut c = ContactState::default();
    obs.set_position_error(&Vector3::new(0.1, 0.0, 0.0));
    obs.observe(0.0, 0.01, &Vector3::new(2.0, 0.0, 0.0), &mut c)
        .unwrap();
    let n = count_allocations(|| {
        for k in 0..100 {
            if k % 5 != 0 {
                obs.set_position_error(&Vector3::new(0.001 * k as f64, 0.0, 0.0));
            }
            // every fifth sample misses the position error: the error path
            let _ = obs.observe(k as f64 * 0.01, 0.01, &Vector3::new(2.0, 0.0, 0.0), &mut c);
        }
    });
    assert_eq!(n, 0);
}
