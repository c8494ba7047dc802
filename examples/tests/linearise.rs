//! Laws of the linearised planar closed loop (`mm_examples::linearise`): the Jacobians from
//! the analytical ABA/RNEA derivatives equal central differences of the simulator's step
//! map, `A^k δx` predicts the simulated deviation, the eigenvalues are the computed-torque
//! closed form where that is exact, the stability margin separates converging from
//! diverging simulations, and the Jacobians cost no allocation.

use mm_core::na::{DMatrix, Vector2, Vector3};
use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::TaskReference;
use mm_examples::linearise::*;
use mm_kinematics::Elbow;
use mm_sim::blocks::plant::DynamicKind;
use mm_sim::blocks::resolver::AnalyticKind;
use mm_sim::prelude::Simulation;
use mm_sim::scenario::{load, IntegratorName, LoadedScenario};
use std::path::PathBuf;

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn scenario(name: &str) -> LoadedScenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    load(&path).unwrap()
}

fn fig5_11() -> LoadedScenario {
    scenario("fig5_11_ellipse.toml")
}

fn with_gravity(mut l: LoadedScenario, g: f64) -> LoadedScenario {
    l.scenario
        .plant
        .config_mut::<DynamicKind>()
        .expect("fig5_11 has a dynamic plant")
        .gravity = g;
    l
}

/// The loop's state after `k` periods of the scenario.
fn point(cl: &mut ClosedLoop, k: usize) -> (LoopState, TaskReference, f64) {
    let cfg = *cl.config();
    let dt = cfg.control_dt;
    let xs = cl.run(&cfg.initial, 0.0, dt, k).unwrap();
    let t = k as f64 * dt;
    (xs[k], cl.reference(t).unwrap(), t)
}

/// An equilibrium: the EE at rest at (9, 2) m with ρ in the middle of the band, held by a
/// constant reference.
fn equilibrium(loaded: &LoadedScenario) -> (ClosedLoop, LoopState, TaskReference) {
    let p = Vector3::new(9.0, 2.0, 0.0);
    let cl = ClosedLoop::from_scenario(loaded)
        .unwrap()
        .with_trajectory(Box::new(Hold(p)));
    let map = cl.config().map;
    let band = map.manipulability_band(p.y).unwrap();
    let q = map
        .q_of_rho(
            &Vector2::new(p.x, p.y),
            0.5 * (band[0] + band[1]),
            Elbow::Up,
        )
        .unwrap();
    let x = LoopState {
        q: Vector3::from(q),
        v: Vector3::zeros(),
        xb_bar: q[2],
    };
    (cl, x, TaskReference::at_rest(p))
}

/// Central differences of the simulator's step map in the state and the input.
fn central_differences(
    cl: &mut ClosedLoop,
    x: &LoopState,
    r: &TaskReference,
    t: f64,
    dt: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let nx = cl.config().nx();
    let measured = cl.config().measured_base;
    let h = 1e-6;
    let mut a = DMatrix::zeros(nx, nx);
    for j in 0..nx {
        let mut e = vec![0.0; nx];
        e[j] = h;
        let xp = cl.step(t, dt, &x.plus(&e, measured), r).unwrap().to_vec(nx);
        e[j] = -h;
        let xm = cl.step(t, dt, &x.plus(&e, measured), r).unwrap().to_vec(nx);
        for i in 0..nx {
            a[(i, j)] = (xp[i] - xm[i]) / (2.0 * h);
        }
    }
    let mut b = DMatrix::zeros(nx, NU);
    for j in 0..NU {
        let mut du = [0.0; NU];
        du[j] = h;
        let xp = cl
            .step(t, dt, x, &reference_plus(r, &du))
            .unwrap()
            .to_vec(nx);
        du[j] = -h;
        let xm = cl
            .step(t, dt, x, &reference_plus(r, &du))
            .unwrap()
            .to_vec(nx);
        for i in 0..nx {
            b[(i, j)] = (xp[i] - xm[i]) / (2.0 * h);
        }
    }
    (a, b)
}

#[test]
fn the_closed_loop_is_the_simulators_run_bit_for_bit() {
    let loaded = fig5_11();
    let mut cl = ClosedLoop::from_scenario(&loaded).unwrap();
    let cfg = *cl.config();
    let steps = (loaded.scenario.duration / cfg.control_dt).round() as usize;
    let xs = cl
        .run(&cfg.initial, 0.0, cfg.control_dt, steps - 1)
        .unwrap();
    let trace = Simulation::build(&loaded)
        .unwrap()
        .run(&mut |_| {})
        .unwrap();
    assert_eq!(trace.len(), steps);
    for i in 0..3 {
        let q = trace.q(i);
        for (k, x) in xs.iter().enumerate() {
            assert_eq!(q[k].to_bits(), x.q[i].to_bits(), "q{i} at step {k}");
        }
    }
}

#[test]
fn a_from_derivatives_equals_central_differences_of_the_step_map() {
    let rk4 = fig5_11();
    let mut euler = fig5_11();
    euler.scenario.integrator = IntegratorName::SemiImplicitEuler;
    let mut measured = fig5_11();
    if let Some(r) = measured
        .scenario
        .controller
        .resolver
        .config_mut::<AnalyticKind>()
    {
        r.measured_base = true;
    }
    // (scenario, step, control period): inside the band at 16 s, on the upper band edge at
    // 10 s, three RK4 substeps per period, semi-implicit Euler, the measured-base resolver.
    let cases = [
        (&rk4, 1600, 0.01, SplitBranch::InBand),
        (&rk4, 1000, 0.01, SplitBranch::UpperEdge),
        (&rk4, 1600, 0.025, SplitBranch::InBand),
        (&euler, 1600, 0.01, SplitBranch::InBand),
        (&measured, 300, 0.01, SplitBranch::InBand),
    ];
    for (loaded, k, dt, branch) in cases {
        let mut cl = ClosedLoop::from_scenario(loaded).unwrap();
        let mut lin = Linearisation::new(cl.config()).unwrap();
        let (x, r, t) = point(&mut cl, k);
        let info = lin.jacobians(&x, &r, dt).unwrap();
        assert_eq!(info.branch, branch, "step {k}");
        let (fa, fb) = central_differences(&mut cl, &x, &r, t, dt);
        let a = lin.a();
        let err = (a - &fa).amax();
        assert!(
            err <= 1e-7 * a.amax(),
            "step {k}, dt {dt}: |A − FD| = {err:e}, |A| = {:e}",
            a.amax()
        );
        match lin.b(&info) {
            Some(b) => {
                let err = (b - &fb).amax();
                assert!(err <= 1e-7 * b.amax(), "B: {err:e} vs {:e}", b.amax());
            }
            None => assert_ne!(info.branch, SplitBranch::InBand),
        }
        assert_eq!(info.substeps, if dt > 0.02 { 3 } else { 1 });
    }
}

#[test]
fn a_k_dx_predicts_the_simulated_deviation() {
    // At an equilibrium A is the same at every step: A^k δx is the first-order response.
    let loaded = fig5_11();
    let (mut cl, x, _) = equilibrium(&loaded);
    let mut lin = Linearisation::new(cl.config()).unwrap();
    let dx = [1.0, -0.5, 0.3, 10.0, -5.0, 3.0, 0.7];
    let st = DeviationStudy::run(&mut cl, &mut lin, &x, &dx, 1e-7, 0.0, 0.01, 40).unwrap();
    assert!(
        st.max_rel_error_frozen() < 1e-6,
        "{:e}",
        st.max_rel_error_frozen()
    );
    // The planned base offset persists (eigenvalue 1) and the plant follows it.
    let last = &st.simulated[40];
    assert!((last[6] - 0.7).abs() < 1e-6 && (last[2] - 0.7).abs() < 1e-3);

    // Along the ellipse: the product of the Jacobians at the nominal states.
    let mut cl = ClosedLoop::from_scenario(&loaded).unwrap();
    let (x, _, t) = point(&mut cl, 1600);
    let st = DeviationStudy::run(&mut cl, &mut lin, &x, &dx, 1e-7, t, 0.01, 20).unwrap();
    assert!(
        st.max_rel_error_varying() < 1e-6,
        "{:e}",
        st.max_rel_error_varying()
    );
    // Frozen at t*, A^k drifts from the response as the point moves, but stays close.
    assert!(
        st.max_rel_error_frozen() < 0.05,
        "{:e}",
        st.max_rel_error_frozen()
    );
    assert!(st.max_rel_error_frozen() > st.max_rel_error_varying());
}

#[test]
fn eigenvalues_match_the_computed_torque_closed_form() {
    let g = IdGains::default();
    let dt = 0.01;
    // The closed form itself: s² + K_D s + K_P = 0; z are the eigenvalues of the 2 × 2 map.
    for s in continuous_poles(g.arm_kp, g.arm_kd) {
        assert!((s * s + s * g.arm_kd + g.arm_kp).norm() < 1e-9);
    }
    let ad = DMatrix::from_row_slice(
        2,
        2,
        &[
            1.0 - g.arm_kp * dt * dt / 2.0,
            dt - g.arm_kd * dt * dt / 2.0,
            -g.arm_kp * dt,
            1.0 - g.arm_kd * dt,
        ],
    );
    let z = zoh_poles(g.arm_kp, g.arm_kd, dt);
    assert!(spectrum_distance(&eigenvalues(&ad).unwrap(), &z) < 1e-12);

    // At rest without gravity the model terms vanish along the nominal motion: A is the
    // closed form entry by entry (per coordinate), the resolver adds an eigenvalue 1.
    let (_, x, r) = equilibrium(&with_gravity(fig5_11(), 0.0));
    let cl = ClosedLoop::from_scenario(&with_gravity(fig5_11(), 0.0)).unwrap();
    let mut lin = Linearisation::new(cl.config()).unwrap();
    lin.jacobians(&x, &r, dt).unwrap();
    let a = lin.a();
    for i in 0..3 {
        for j in 0..3 {
            let d = if i == j { 1.0 } else { 0.0 };
            for (bi, bj) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                let got = a[(3 * bi + i, 3 * bj + j)];
                assert!(
                    (got - ad[(bi, bj)] * d).abs() < 1e-12,
                    "A[{i},{j}] block {bi}{bj}"
                );
            }
        }
    }
    assert_eq!(a[(6, 6)], 1.0);
    let eig = eigenvalues(&tracking_block(a)).unwrap();
    let cf = closed_form_spectrum(&g, dt);
    assert!(
        spectrum_distance(&eig, &cf) < 1e-7,
        "{:e}",
        spectrum_distance(&eig, &cf)
    );

    // With gravity, and along the ellipse, the model terms move the eigenvalues a little.
    let (_, x, r) = equilibrium(&fig5_11());
    let mut lin =
        Linearisation::new(ClosedLoop::from_scenario(&fig5_11()).unwrap().config()).unwrap();
    lin.jacobians(&x, &r, dt).unwrap();
    let d_rest = spectrum_distance(&eigenvalues(&tracking_block(lin.a())).unwrap(), &cf);
    let mut cl = ClosedLoop::from_scenario(&fig5_11()).unwrap();
    let (x, r, _) = point(&mut cl, 1600);
    lin.jacobians(&x, &r, dt).unwrap();
    let d_moving = spectrum_distance(&eigenvalues(&tracking_block(lin.a())).unwrap(), &cf);
    assert!(d_rest > 1e-7 && d_rest < 2e-3, "{d_rest:e}");
    assert!(d_moving > 1e-7 && d_moving < 2e-3, "{d_moving:e}");
}

#[test]
fn the_stability_margin_separates_converging_from_diverging_simulations() {
    let g = IdGains::default();
    let radius = |lin: &mut Linearisation, x: &LoopState, r: &TaskReference, dt: f64| {
        lin.jacobians(x, r, dt)?;
        spectral_radius(&tracking_block(lin.a()))
    };
    // Where the closed form is exact, the bisected margin is 2/K_D.
    let nog = with_gravity(fig5_11(), 0.0);
    let (_, x, r) = equilibrium(&nog);
    let mut lin = Linearisation::new(ClosedLoop::from_scenario(&nog).unwrap().config()).unwrap();
    let dt_star = margin(|d| radius(&mut lin, &x, &r, d), 0.01, 0.04, 1e-10).unwrap();
    let cf = zoh_dt_margin(g.arm_kp, g.arm_kd);
    assert!((cf - 2.0 / 70.0).abs() < 1e-15);
    assert!((dt_star - cf).abs() < 1e-8, "{dt_star} vs {cf}");

    // On the ellipse: near the closed form, and the simulation agrees on either side.
    let loaded = fig5_11();
    let mut cl = ClosedLoop::from_scenario(&loaded).unwrap();
    let mut lin = Linearisation::new(cl.config()).unwrap();
    let (x, r, t) = point(&mut cl, 1600);
    let dt_star = margin(|d| radius(&mut lin, &x, &r, d), 0.01, 0.04, 1e-9).unwrap();
    assert!((dt_star / cf - 1.0).abs() < 0.01, "{dt_star}");
    let dx = [1.0, -0.5, 0.3, 10.0, -5.0, 3.0, 0.0];
    for (f, stable) in [(0.95, true), (1.05, false)] {
        let st = DeviationStudy::run(&mut cl, &mut lin, &x, &dx, 1e-7, t, f * dt_star, 60).unwrap();
        assert_eq!(
            st.growth() < 1.0,
            stable,
            "dt = {f} dt*: growth {}",
            st.growth()
        );
    }
    let s_star = margin(
        |s| {
            lin.set_gains(scaled_gains(&g, s))?;
            radius(&mut lin, &x, &r, 0.01)
        },
        1.0,
        4.0,
        1e-9,
    )
    .unwrap();
    let s_cf = zoh_gain_margin(g.arm_kp, g.arm_kd, 0.01);
    assert!((s_star / s_cf - 1.0).abs() < 0.01, "{s_star} vs {s_cf}");
    for (f, stable) in [(0.95, true), (1.05, false)] {
        let scaled = with_gain_scale(&loaded, f * s_star).unwrap();
        let mut cl2 = ClosedLoop::from_scenario(&scaled).unwrap();
        let mut lin2 = Linearisation::new(cl2.config()).unwrap();
        let st = DeviationStudy::run(&mut cl2, &mut lin2, &x, &dx, 1e-7, t, 0.01, 60).unwrap();
        assert_eq!(
            st.growth() < 1.0,
            stable,
            "s = {f} s*: growth {}",
            st.growth()
        );
    }
    // A bracket that does not bracket is an error.
    assert!(margin(|d| radius(&mut lin, &x, &r, d), 0.04, 0.08, 1e-9).is_err());
}

#[test]
fn jacobians_allocate_nothing_after_construction() {
    let mut cl = ClosedLoop::from_scenario(&fig5_11()).unwrap();
    let mut lin = Linearisation::new(cl.config()).unwrap();
    let (x, r, _) = point(&mut cl, 1600);
    lin.jacobians(&x, &r, 0.01).unwrap();
    let n = count_allocations(|| {
        lin.jacobians(&x, &r, 0.01).unwrap();
        lin.jacobians(&x, &r, 0.025).unwrap();
    });
    assert_eq!(n, 0);
}

#[test]
fn scenarios_and_points_outside_the_linearisation_are_rejected_with_the_reason() {
    let walls = ClosedLoop::from_scenario(&scenario("fig5_12_ellipse_walls.toml")).unwrap_err();
    assert!(walls.to_string().contains("walls"), "{walls}");
    let spatial = ClosedLoop::from_scenario(&scenario("blocks/spatial6_dynamic.toml")).unwrap_err();
    assert!(spatial.to_string().contains("planar3"), "{spatial}");
    assert!(with_gain_scale(&fig5_11(), 0.0).is_err());

    let mut cl = ClosedLoop::from_scenario(&fig5_11()).unwrap();
    let mut lin = Linearisation::new(cl.config()).unwrap();
    let (x, r, _) = point(&mut cl, 1000);
    assert!(lin.jacobians(&x, &r, 0.0).is_err());
    let mut bad = x;
    bad.v[1] = f64::NAN;
    assert!(lin.jacobians(&bad, &r, 0.01).is_err());
    // Stretched arm (q2 = 0): the controller would use damped least squares.
    let mut straight = x;
    straight.q[1] = 0.0;
    assert!(lin.jacobians(&straight, &r, 0.01).is_err());
    // On a band edge A exists, B does not.
    let info = lin.jacobians(&x, &r, 0.01).unwrap();
    assert_eq!(info.branch, SplitBranch::UpperEdge);
    assert!(lin.b(&info).is_none());
}
