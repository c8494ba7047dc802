//! The blocks together (observer → PI law → parallel composition) in a quasi-static
//! planar loop against the thesis' spring wall: the scenario of Fig. 5.13.
mod common;

use common::{spring_force, K_S};
use mm_core::{Composer, ContactObserver, ContactState, ForceLaw, Split, TaskReference};
use mm_force::{
    ArmGeometry, BiasEstimation, ContactDirection, LowPass, ParallelComposition, PiDecay,
    PiDecayParams, RobustObserver, RobustObserverParams,
};
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits};
use nalgebra::Vector3;

#[test]
fn blocked_trajectory_arm_retracts_to_rho_min_and_base_takes_over_fig_5_13() {
    // Wall at x = 12 (penetration along +x), reference moving from x = 10 to 13.5 at 1 m/s,
    // a fixed split ρ = 1.5 m (base = x_ref − ρ), thesis gains K_P = 0, K_I = 0.01, K_d = 0.
    let (wall, f_des, dt) = (12.0, 10.0, 0.01);
    let map = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    let mut composer = ParallelComposition::new(ArmGeometry::Planar(map)).unwrap();
    let mut law = PiDecay::new(PiDecayParams::uniform(0.0, 0.01, 0.0, f64::INFINITY)).unwrap();
    let mut observer = RobustObserver::new(RobustObserverParams {
        direction: [
            ContactDirection::Positive,
            ContactDirection::Disabled,
            ContactDirection::Disabled,
        ],
        on_threshold: Vector3::repeat(1.0),
        off_threshold: Vector3::repeat(0.5),
        debounce_on: 0.0,
        debounce_off: 0.0,
        f_desired: Vector3::new(f_des, 0.0, 0.0),
        bias: BiasEstimation::NONE,
        low_pass: LowPass::None,
        max_consecutive_invalid: 0,
    })
    .unwrap();
    let (rho, y) = (1.5, 1.0);
    let mut contact = ContactState::default();
    let mut p_f = Vector3::zeros();
    let mut out = Split::default();
    let mut ee = 10.0;
    let mut saturated_seen = false;
    for k in 0..2000 {
        let t = k as f64 * dt;
        let x_ref = (10.0 + t).min(13.5);
        let f = Vector3::new(spring_force(K_S, wall, ee), 0.0, 0.0);
        observer.observe(t, dt, &f, &mut contact).unwrap();
        law.update(dt, &contact.f_desired, &contact.f_filtered, &mut p_f)
            .unwrap();
        let split = Split {
            arm: TaskReference::at_rest(Vector3::new(rho, y, 0.0)),
            base: TaskReference::at_rest(Vector3::new(x_ref - rho, 0.0, 0.0)),
            ..Default::default()
        };
        composer.after_resolution(&split, &p_f, &mut out).unwrap();
        // quasi-static: the EE is where arm + base put it
        ee = out.base.p.x + out.arm.p.x;
        assert!(
            (ee - (x_ref + p_f.x)).abs() < 1e-9,
            "composition conserves the target"
        );
        assert!(out.arm.p.x >= 1.0 - 1e-12);
        saturated_seen |= out.flags.saturated;
    }
    // the force settles at f_d, the EE at the wall + f_d / k_s
    let f = spring_force(K_S, wall, ee);
    assert!((f - f_des).abs() < 1e-6, "f = {f}");
    assert!((ee - (wall + f_des / K_S)).abs() < 1e-9);
    // the arm sits at ρ_min and the base stopped where it carries the rest
    assert!(saturated_seen && out.flags.saturated);
    assert!((out.arm.p.x - 1.0).abs() < 1e-12);
    assert!((out.base.p.x - (wall + f_des / K_S - 1.0)).abs() < 1e-9);
}
