//! The shipped block scenarios (`scenarios/blocks/`) against their closed forms and against
//! the thesis' own blocks.

use mm_sim::output::summary::Summary;
use mm_sim::output::Trace;
use mm_sim::run::Simulation;
use mm_sim::scenario;

fn run(rel: &str) -> (Summary, Trace) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{rel}.toml"));
    let loaded = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::build(&loaded).unwrap_or_else(|e| panic!("{e}"));
    let trace = sim.run(&mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    (Summary::of(rel, &trace), trace)
}

/// The wall scenarios: k_s = 1000 N/m, reference 5 mm inside the wall, f_d = 10 N.
const K_S: f64 = 1000.0;
const D0: f64 = 0.005;
const F_D: f64 = 10.0;

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn admittance_steady_force_equals_ks_times_ks_d0_plus_fd_over_ks_plus_k_s() {
    // K_S p_f = f_d − f and f = k_s (d0 + p_f)  ⇒  f = k_s (K_S d0 + f_d) / (K_S + k_s).
    let (s, _) = run("blocks/admittance_wall");
    let k_spring = 500.0;
    let expected = K_S * (k_spring * D0 + F_D) / (k_spring + K_S);
    assert!(
        rel_err(s.force_final_n, expected) < 1e-9,
        "{} vs {expected}",
        s.force_final_n
    );
}

#[test]
fn impedance_steady_force_equals_ks_kp_d0_over_kp_plus_ks() {
    // K_P p_f = −f and f = k_s (d0 + p_f)  ⇒  f = k_s K_P d0 / (K_P + k_s).
    let (s, _) = run("blocks/impedance_wall");
    let k_p = 2000.0;
    let expected = K_S * k_p * D0 / (k_p + K_S);
    assert!(
        rel_err(s.force_final_n, expected) < 1e-9,
        "{} vs {expected}",
        s.force_final_n
    );
}

#[test]
fn hybrid_integral_law_on_the_force_axis_reaches_the_desired_force() {
    let (s, trace) = run("blocks/hybrid_wall");
    assert!(rel_err(s.force_final_n, F_D) < 1e-9, "{}", s.force_final_n);
    // The position axis y never gets an offset.
    let c = trace.col("p_f_y");
    assert!((0..trace.len()).all(|k| trace.row(k)[c] == 0.0));
}

#[test]
fn pre_resolution_lets_the_base_absorb_the_offset_where_parallel_composition_retracts_the_arm() {
    let (parallel, _) = run("fig5_13_wall_block");
    let (pre, _) = run("blocks/fig5_13_pre_resolution");
    // Parallel composition (Fig. 5.13): the arm retracts to ρ_min = 1 m.
    assert!(
        (parallel.rho_min_seen - 1.0).abs() < 1e-6,
        "{}",
        parallel.rho_min_seen
    );
    // Pre-resolution: the arm stays at its initial reach or longer, the base stops early.
    assert!(pre.rho_min_seen > 4.5, "{}", pre.rho_min_seen);
    assert!(
        pre.base_travel_m < 0.5 * parallel.base_travel_m,
        "{} vs {}",
        pre.base_travel_m,
        parallel.base_travel_m
    );
    // Both regulate the same 10 N.
    assert!(
        rel_err(pre.force_final_n, F_D) < 1e-9,
        "{}",
        pre.force_final_n
    );
}

#[test]
fn bypass_drives_base_and_arm_to_their_separate_targets() {
    let (s, trace) = run("blocks/bypass_planar");
    let last = trace.row(trace.len() - 1);
    let bx = last[trace.col("base_x")];
    assert!((bx - 5.472307430931).abs() < 1e-6, "{bx}");
    // The EE reaches the composed target p_WA + p_AE = (5.4723 + 4.0, 2.5).
    let (ex, ey) = (last[trace.col("ee_x")], last[trace.col("ee_y")]);
    assert!(
        (ex - 9.472307430931).abs() < 1e-6 && (ey - 2.5).abs() < 1e-6,
        "{ex} {ey}"
    );
    assert!(s.ee_rms_error_free_m < 1e-4, "{}", s.ee_rms_error_free_m);
}

#[test]
fn spatial6_dynamic_plant_tracks_the_e1_sinusoid_with_inverse_dynamics() {
    let (s, _) = run("blocks/spatial6_dynamic");
    assert_eq!(s.nan_steps, 0);
    assert!(s.ee_rms_error_free_m < 1e-5, "{}", s.ee_rms_error_free_m);
    assert!(s.base_travel_m > 3.0, "{}", s.base_travel_m);
}

#[test]
fn urdf_file_scenario_equals_the_built_in_robot() {
    let (file, _) = run("blocks/urdf_file");
    let (builtin, _) = run("e1_ridgeback_ur10");
    assert_eq!(file.ee_rms_error_free_m, builtin.ee_rms_error_free_m);
    assert_eq!(file.base_travel_m, builtin.base_travel_m);
}

#[test]
fn joint_space_resolvers_track_the_line_through_closed_loop_ik() {
    for name in [
        "weighted_pinv_line",
        "projected_gradient_line",
        "reduced_gradient_line",
        "velocity_qp_clarabel_line",
        "velocity_qp_active_set_line",
    ] {
        let (s, _) = run(&format!("blocks/{name}"));
        assert_eq!(s.nan_steps, 0, "{name}");
        // First-order CLIK lag at K = 10 1/s on a 0.5 m/s line: a few mm.
        assert!(
            s.ee_max_error_free_m < 0.02,
            "{name}: {}",
            s.ee_max_error_free_m
        );
        assert!(s.base_travel_m > 0.1, "{name}: {}", s.base_travel_m);
    }
}

#[test]
fn joint_pd_law_tracks_the_line_like_task_space_inverse_dynamics() {
    let (s, _) = run("blocks/joint_pd_line");
    assert_eq!(s.nan_steps, 0);
    assert!(s.ee_rms_error_free_m < 1e-4, "{}", s.ee_rms_error_free_m);
}

#[test]
fn acceleration_level_resolver_and_tree_dls_track_their_references() {
    let (a, _) = run("blocks/acceleration_line");
    assert!(a.ee_max_error_free_m < 0.02, "{}", a.ee_max_error_free_m);
    let (t, _) = run("blocks/e1_ridgeback_ur10_dls");
    assert_eq!(t.nan_steps, 0);
    assert!(t.ee_rms_error_free_m < 5e-3, "{}", t.ee_rms_error_free_m);
    assert!(t.base_travel_m > 3.0, "{}", t.base_travel_m);
}

#[test]
fn position_condition_of_eq_4_11_keeps_the_wall_contact_of_fig_5_13() {
    let (with, _) = run("blocks/fig5_13_position_condition");
    let (without, _) = run("fig5_13_wall_block");
    assert!(
        rel_err(with.force_final_n, F_D) < 1e-9,
        "{}",
        with.force_final_n
    );
    assert!((with.rho_min_seen - without.rho_min_seen).abs() < 1e-6);
}

#[test]
fn qp_resolver_with_the_manipulability_measure_keeps_the_arm_near_its_optimum() {
    // The planar measure l1 l2 |sin q2| peaks at q2 = ±90°, i.e. at ρ_opt(y) = sqrt(l1² + l2² − y²)
    // (h = 0): y ∈ [1, 3] on the DSL gives ρ_opt ∈ [3.6, 4.8] m.
    let (s, _) = run("blocks/fig5_10_qp_measure");
    assert!(
        s.rho_min_seen > 3.5 && s.rho_max_seen < 5.0,
        "{} {}",
        s.rho_min_seen,
        s.rho_max_seen
    );
    assert!(s.ee_rms_error_free_m < 1e-4);
}

#[test]
fn qp_resolver_runs_of_fig_5_10_and_5_13_equal_the_analytic_runs_to_1e_6() {
    for (analytic, qp) in [
        ("fig5_10_dsl_band", "blocks/fig5_10_qp"),
        ("fig5_13_wall_block", "blocks/fig5_13_qp"),
    ] {
        let (a, _) = run(analytic);
        let (q, _) = run(qp);
        for (what, x, y) in [
            ("rho_min", a.rho_min_seen, q.rho_min_seen),
            ("rho_max", a.rho_max_seen, q.rho_max_seen),
            ("ee_rms", a.ee_rms_error_free_m, q.ee_rms_error_free_m),
            ("ee_max", a.ee_max_error_free_m, q.ee_max_error_free_m),
            ("base_travel", a.base_travel_m, q.base_travel_m),
        ] {
            assert!((x - y).abs() <= 1e-6, "{qp} {what}: {x} vs {y}");
        }
    }
}
