//! The closed-form steady states of `SpringSteadyState` against a simulated one-sided
//! spring wall on each axis (x: wall met along +x, y: wall met along −y, z: free), in the
//! quasi-static loop (the end-effector sits at `p_ref + p_f`, the force of the previous
//! command is measured), to 1e-9 relative.
mod common;

use common::rel;
use mm_core::{ForceLaw, MmError};
use mm_force::{
    Admittance, AdmittanceParams, Hybrid, Impedance, ImpedanceParams, PiDecay, PiDecayParams,
    SpringSteadyState, SteadyState,
};
use nalgebra::Vector3;

const K_WALL: f64 = 1000.0;

/// Wall positions: x wall at 0.3 (pushed along +x), y wall at −0.2 (pushed along −y).
const WALL: [f64; 2] = [0.3, -0.2];

/// The one-sided spring (independent of the linear model of the closed form).
fn wall_force(p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        K_WALL * (p.x - WALL[0]).max(0.0),
        -K_WALL * (WALL[1] - p.y).max(0.0),
        0.0,
    )
}

fn k_s() -> Vector3<f64> {
    Vector3::new(K_WALL, K_WALL, 0.0)
}

/// δ = p_ref − wall on the axes with a wall; the free z axis has δ irrelevant (k_s = 0).
fn delta(p_ref: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(p_ref.x - WALL[0], p_ref.y - WALL[1], 0.0)
}

fn run<L: ForceLaw>(
    law: &mut L,
    p_ref: &Vector3<f64>,
    f_d: &Vector3<f64>,
    dt: f64,
    steps: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let mut p_f = Vector3::zeros();
    for _ in 0..steps {
        let f = wall_force(&(p_ref + p_f));
        law.update(dt, f_d, &f, &mut p_f).unwrap();
    }
    (p_f, wall_force(&(p_ref + p_f)))
}

fn assert_matches(name: &str, run: (Vector3<f64>, Vector3<f64>), ss: &SteadyState) {
    let (p_f, f) = run;
    for i in 0..3 {
        let close = |a: f64, b: f64| rel(a, b) < 1e-9 || (a - b).abs() < 1e-15;
        assert!(
            close(p_f[i], ss.p_f[i]),
            "{name} axis {i}: p_f {} vs closed form {}",
            p_f[i],
            ss.p_f[i]
        );
        assert!(
            close(f[i], ss.f[i]),
            "{name} axis {i}: f {} vs closed form {}",
            f[i],
            ss.f[i]
        );
    }
}

#[test]
fn admittance_steady_state_is_the_desired_force_without_spring_and_the_closed_form_with() {
    let dt = 0.01;
    // reference 5 mm in front of the x wall, 2 mm into the y wall
    let p_ref = Vector3::new(0.295, -0.202, 0.0);
    let f_d = Vector3::new(12.0, -8.0, 0.0);
    let law = Admittance::new(AdmittanceParams::uniform(1.0, 100.0, 0.0, f64::INFINITY)).unwrap();
    let ss = law
        .spring_steady_state(dt, &k_s(), &delta(&p_ref), &f_d)
        .unwrap();
    assert!((ss.f - f_d).norm() < 1e-12, "K_S = 0 regulates to f_d");
    assert_matches(
        "admittance",
        run(&mut law.clone(), &p_ref, &f_d, dt, 5000),
        &ss,
    );

    let law = Admittance::new(AdmittanceParams::uniform(1.0, 100.0, 200.0, f64::INFINITY)).unwrap();
    let ss = law
        .spring_steady_state(dt, &k_s(), &delta(&p_ref), &f_d)
        .unwrap();
    // f_ss = k_s (K_S δ + f_d) / (K_S + k_s) by hand on x.
    let fx = K_WALL * (200.0 * -0.005 + 12.0) / 1200.0;
    assert!(rel(ss.f.x, fx) < 1e-12);
    assert_matches(
        "admittance K_S",
        run(&mut law.clone(), &p_ref, &f_d, dt, 5000),
        &ss,
    );
}

#[test]
fn admittance_steady_state_holds_at_the_limit() {
    let dt = 0.01;
    let p_ref = Vector3::new(0.29, -0.19, 0.0); // 1 cm in front of both walls
    let f_d = Vector3::new(20.0, -20.0, 0.0);
    // Reaching 20 N needs p_f = 3 cm; the limit is 2 cm.
    let law = Admittance::new(AdmittanceParams::uniform(1.0, 100.0, 0.0, 0.02)).unwrap();
    let ss = law
        .spring_steady_state(dt, &k_s(), &delta(&p_ref), &f_d)
        .unwrap();
    assert_eq!(ss.saturated, [true, true, false]);
    assert!((ss.f.x - 10.0).abs() < 1e-9);
    assert_matches(
        "saturated",
        run(&mut law.clone(), &p_ref, &f_d, dt, 5000),
        &ss,
    );
    // A free axis with a desired force and no limit has no steady state.
    let free = Admittance::new(AdmittanceParams::uniform(1.0, 100.0, 0.0, f64::INFINITY)).unwrap();
    assert!(matches!(
        free.spring_steady_state(dt, &k_s(), &delta(&p_ref), &Vector3::new(0.0, 0.0, 1.0)),
        Err(MmError::Unsupported(_))
    ));
}

#[test]
fn impedance_steady_state_is_the_series_spring_and_ignores_the_desired_force() {
    let dt = 0.001;
    let p_ref = Vector3::new(0.31, -0.205, 0.0); // 1 cm and 5 mm into the walls
    let law = Impedance::new(ImpedanceParams::uniform(1.0, 80.0, 500.0, f64::INFINITY)).unwrap();
    let ss = law
        .spring_steady_state(dt, &k_s(), &delta(&p_ref), &Vector3::new(50.0, 0.0, 0.0))
        .unwrap();
    let series = K_WALL * 500.0 / (K_WALL + 500.0);
    assert!(rel(ss.f.x, series * 0.01) < 1e-12);
    assert!(rel(ss.f.y, -series * 0.005) < 1e-12);
    assert_matches(
        "impedance",
        run(&mut law.clone(), &p_ref, &Vector3::zeros(), dt, 20_000),
        &ss,
    );
}

#[test]
fn pi_decay_steady_state_matches_the_loop_and_its_one_axis_formula() {
    let dt = 0.01;
    let p_ref = Vector3::new(0.298, -0.199, 0.0);
    let f_d = Vector3::new(10.0, -15.0, 0.0);
    for (k_p, k_i, k_d) in [
        (0.0005, 0.01, 0.01),
        (0.0002, 0.05, 0.0),
        (0.0004, 0.0, 0.0),
    ] {
        let law = PiDecay::new(PiDecayParams::uniform(k_p, k_i, k_d, f64::INFINITY)).unwrap();
        let ss = law
            .spring_steady_state(dt, &k_s(), &delta(&p_ref), &f_d)
            .unwrap();
        if let Some(df) =
            PiDecay::steady_state_force_error(K_WALL, k_p, k_i, k_d, dt, f_d.x, p_ref.x - WALL[0])
        {
            assert!(rel(f_d.x - ss.f.x, df) < 1e-12);
        } else {
            // K_d = 0 with an integral: the force error vanishes.
            assert!(k_i == 0.0 || (ss.f - f_d).norm() < 1e-12);
        }
        assert_matches(
            "pi decay",
            run(&mut law.clone(), &p_ref, &f_d, dt, 50_000),
            &ss,
        );
    }
}

#[test]
fn hybrid_steady_state_is_the_inner_law_on_force_axes_and_the_wall_on_position_axes() {
    let dt = 0.01;
    let p_ref = Vector3::new(0.295, -0.203, 0.0);
    let f_d = Vector3::new(12.0, -8.0, 0.0);
    let inner = Admittance::new(AdmittanceParams::uniform(1.0, 100.0, 0.0, f64::INFINITY)).unwrap();
    let law = Hybrid::new([true, false, false], inner).unwrap();
    let ss = law
        .spring_steady_state(dt, &k_s(), &delta(&p_ref), &f_d)
        .unwrap();
    assert!(rel(ss.f.x, 12.0) < 1e-12);
    // y is position-controlled: the reference's own penetration sets the force.
    assert_eq!(ss.p_f.y, 0.0);
    assert!(rel(ss.f.y, -3.0) < 1e-12);
    assert_matches("hybrid", run(&mut law.clone(), &p_ref, &f_d, dt, 5000), &ss);
}

#[test]
fn steady_state_inputs_are_validated() {
    let law = Impedance::new(ImpedanceParams::uniform(1.0, 80.0, 500.0, 0.1)).unwrap();
    let z = Vector3::zeros();
    assert!(law.spring_steady_state(0.0, &k_s(), &z, &z).is_err());
    assert!(law
        .spring_steady_state(0.01, &Vector3::new(-1.0, 0.0, 0.0), &z, &z)
        .is_err());
    assert!(law
        .spring_steady_state(0.01, &k_s(), &Vector3::new(f64::NAN, 0.0, 0.0), &z)
        .is_err());
    let boxed: Box<dyn SpringSteadyState> = Box::new(law.clone());
    assert_eq!(
        boxed.spring_steady_state(0.01, &k_s(), &z, &z).unwrap(),
        law.spring_steady_state(0.01, &k_s(), &z, &z).unwrap()
    );
}
