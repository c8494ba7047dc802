//! Linearises the closed loop of the planar thesis controller (Fig. 5.11's scenario: the
//! analytic resolver with the manipulability band, task-space inverse dynamics with
//! K_P = 1200, K_D = 70, the rigid-body plant at the 0.01 s step) about a point of its
//! trajectory, with the analytical ABA and RNEA derivatives
//! (`mm_examples::linearise`), and reports the eigenvalues, the spectral radius and the
//! stability margin, each checked against the simulator.
//!
//! `cargo run --release -p mm-examples --example linearise_planar [SCENARIO [T]]`
//! (default `scenarios/fig5_11_ellipse.toml` at T = 16 s).

use mm_core::na::Complex;
use mm_examples::linearise::{
    closed_form_spectrum, continuous_poles, ee_error, eigenvalues, margin, scaled_gains,
    spectral_radius, spectrum_distance, tracking_block, with_gain_scale, zoh_dt_margin,
    zoh_gain_margin, zoh_poles, ClosedLoop, DeviationStudy, Linearisation, LoopState,
};
use mm_sim::scenario::load;
use std::error::Error;
use std::path::PathBuf;

fn fmt_c(z: &Complex<f64>) -> String {
    if z.im.abs() < 5e-13 {
        format!("{:+.6}", z.re)
    } else {
        format!("{:+.6} {:+.6}i", z.re, z.im)
    }
}

/// Spectral radius of the tracking block of `lin`'s A at `(x, r)` for period `dt`.
fn radius_at(
    lin: &mut Linearisation,
    x: &LoopState,
    r: &mm_core::TaskReference,
    dt: f64,
) -> Result<f64, mm_core::MmError> {
    lin.jacobians(x, r, dt)?;
    spectral_radius(&tracking_block(lin.a()))
}

/// The smallest upper bracket `lo · 2^k` at which the radius is ≥ 1.
fn bracket(
    mut radius: impl FnMut(f64) -> Result<f64, mm_core::MmError>,
    lo: f64,
) -> Result<f64, Box<dyn Error>> {
    let mut hi = 2.0 * lo;
    for _ in 0..20 {
        if radius(hi)? >= 1.0 {
            return Ok(hi);
        }
        hi *= 2.0;
    }
    Err("no unstable bracket found".into())
}

/// Runs `n` periods from `x` and says how it ended: the EE error, or where it diverged.
fn long_run(
    cl: &mut ClosedLoop,
    model: &mm_kinematics::PlanarModel,
    x: &LoopState,
    t0: f64,
    dt: f64,
    n: usize,
) -> Result<String, Box<dyn Error>> {
    let mut s = *x;
    for k in 0..n {
        let t = t0 + k as f64 * dt;
        let r = cl.reference(t)?;
        match cl.step(t, dt, &s, &r) {
            Ok(next) => s = next,
            Err(e) => return Ok(format!("diverged: the plant failed at period {k} ({e})")),
        }
        let e = ee_error(model, &s, &cl.reference(t + dt)?)?;
        if e > 1.0 {
            return Ok(format!("diverged: EE error {e:.1} m at period {}", k + 1));
        }
    }
    let e = ee_error(model, &s, &cl.reference(t0 + n as f64 * dt)?)?;
    Ok(format!("converged: EE error {e:.2e} m"))
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios/fig5_11_ellipse.toml")
    });
    let t_star: f64 = match args.next() {
        Some(t) => t.parse().map_err(|e| format!("T = {t}: {e}"))?,
        None => 16.0,
    };
    let loaded = load(&path)?;
    let mut cl = ClosedLoop::from_scenario(&loaded)?;
    let cfg = *cl.config();
    let dt = cfg.control_dt;
    let g = cfg.gains;
    let mut lin = Linearisation::new(&cfg)?;
    let nx = cfg.nx();

    // The trajectory point: the scenario's loop run to t*.
    let k_star = (t_star / dt).round() as usize;
    let t_star = k_star as f64 * dt;
    let xs = cl.run(&cfg.initial, 0.0, dt, k_star)?;
    let x = xs[k_star];
    let r = cl.reference(t_star)?;
    let info = lin.jacobians(&x, &r, dt)?;
    let a = lin.a().clone();
    println!("{} at t = {t_star:.2} s (step {k_star})", loaded.name());
    println!(
        "  q = [{:.6}, {:.6}, {:.6}], q̇ = [{:.6}, {:.6}, {:.6}], x̄_b = {:.6} m",
        x.q[0], x.q[1], x.q[2], x.v[0], x.v[1], x.v[2], x.xb_bar
    );
    println!(
        "  reference p = ({:.4}, {:.4}) m, ṗ = ({:.4}, {:.4}) m/s; resolver {:?}, ρ = {:.4} m; \
         EE error {:.2e} m",
        r.p.x,
        r.p.y,
        r.v.x,
        r.v.y,
        info.branch,
        info.rho,
        ee_error(&cfg.model, &x, &r)?
    );
    println!(
        "  K_P = {}, K_D = {}, dt = {dt} s, {} {:?} substep(s)",
        g.arm_kp, g.arm_kd, info.substeps, cfg.method
    );

    // Eigenvalues.
    let eig = eigenvalues(&a)?;
    let track = tracking_block(&a);
    let eig_t = eigenvalues(&track)?;
    println!("\nA = ∂F/∂x ({nx} × {nx}, from the ABA/RNEA derivatives): eigenvalues");
    for l in &eig {
        println!("  {:<28} |λ| = {:.6}", fmt_c(l), l.norm());
    }
    let rho_t = eig_t[0].norm();
    println!(
        "  spectral radius: tracking block (q, q̇) {rho_t:.6}; whole loop {:.6}",
        eig[0].norm()
    );
    if nx == 7 {
        println!(
            "  resolver state x̄_b: eigenvalue A[6,6] = {} (the planned base position is {}, \
             a neutral self-motion of the redundant robot)",
            a[(6, 6)],
            if a[(6, 6)] == 1.0 { "kept" } else { "reset" }
        );
    }
    let s = continuous_poles(g.arm_kp, g.arm_kd);
    let z = zoh_poles(g.arm_kp, g.arm_kd, dt);
    println!("\nclosed form, ë + K_D ė + K_P e = 0 per task row:");
    println!(
        "  continuous poles s = {}, {} 1/s; e^(s dt) = {}, {}",
        fmt_c(&s[0]),
        fmt_c(&s[1]),
        fmt_c(&(s[0] * dt).exp()),
        fmt_c(&(s[1] * dt).exp())
    );
    println!(
        "  acceleration held over dt (ZOH): z = {}, {} (three task rows: each three times)",
        fmt_c(&z[0]),
        fmt_c(&z[1])
    );
    let cf = closed_form_spectrum(&g, dt);
    println!(
        "  linearised vs closed form: max |λ − z| = {:.2e}",
        spectrum_distance(&eig_t, &cf)
    );

    if let Some(b) = lin.b(&info) {
        println!("\nB = ∂F/∂u, u = [p_x, p_y, ṗ_x, ṗ_y, p̈_x, p̈_y] (rows as x):");
        for i in 0..nx {
            let row: Vec<String> = (0..6).map(|j| format!("{:+.3e}", b[(i, j)])).collect();
            println!("  {}", row.join(" "));
        }
    } else {
        println!("\nB: not on a band edge (see the module docs)");
    }

    // A^k δx against the simulated deviation.
    let dx: Vec<f64> = [1.0, -0.5, 0.3, 10.0, -5.0, 3.0, 0.7][..nx].to_vec();
    let steps = 20;
    let eps = 1e-7;
    let study = DeviationStudy::run(&mut cl, &mut lin, &x, &dx, eps, t_star, dt, steps)?;
    println!("\nperturbation δx = {eps:e} · {dx:?} at t*, simulated by the scenario's blocks:");
    println!("  k   |δx_k|/|δx_0|   rel. error of A_(k-1)…A_0 δx   of A^k δx (A frozen at t*)");
    for k in [1, 2, 5, 10, 20] {
        let n0 = study.simulated[0].iter().map(|v| v * v).sum::<f64>().sqrt();
        let nk = study.simulated[k].iter().map(|v| v * v).sum::<f64>().sqrt();
        println!(
            "  {k:<3} {:<15.3e} {:<30.2e} {:.2e}",
            nk / n0,
            study.rel_error_varying(k),
            study.rel_error_frozen(k)
        );
    }

    // Margins by bisection on the spectral radius of the tracking block.
    let hi = bracket(|d| radius_at(&mut lin, &x, &r, d), dt)?;
    let dt_star = margin(|d| radius_at(&mut lin, &x, &r, d), dt, hi, 1e-9)?;
    lin.jacobians(&x, &r, dt)?;
    let gain_radius = |lin: &mut Linearisation, sc: f64| -> Result<f64, mm_core::MmError> {
        lin.set_gains(scaled_gains(&g, sc))?;
        let rr = radius_at(lin, &x, &r, dt);
        lin.set_gains(g)?;
        rr
    };
    let shi = bracket(|sc| gain_radius(&mut lin, sc), 1.0)?;
    let s_star = margin(|sc| gain_radius(&mut lin, sc), 1.0, shi, 1e-9)?;
    println!("\nstability margin (spectral radius of the tracking block reaches 1):");
    println!(
        "  control step dt* = {dt_star:.6} s = {:.4} × {dt} s   (closed form 2/K_D = {:.6} s)",
        dt_star / dt,
        zoh_dt_margin(g.arm_kp, g.arm_kd)
    );
    println!(
        "  gain scale s* = {s_star:.6} (s·K_P, s·K_D at {dt} s) (closed form 2/(K_D dt) = {:.6})",
        zoh_gain_margin(g.arm_kp, g.arm_kd, dt)
    );

    // The simulation on both sides of the margins: a perturbation of the plant state only
    // (the resolver's neutral mode would keep an x̄_b component forever).
    let mut dx_plant = dx.clone();
    if nx == 7 {
        dx_plant[6] = 0.0;
    }
    let n = 60;
    println!(
        "\nsimulated on both sides (δx as above without its x̄_b part; rate = (|δx_60|/|δx_30|)^(1/30)):"
    );
    println!("  setting          ρ(A)       simulated rate   |δx_60|/|δx_0|   then 300 periods");
    for (label, ddt, sc) in [
        ("dt = 0.95 dt*", 0.95 * dt_star, 1.0),
        ("dt = 1.05 dt*", 1.05 * dt_star, 1.0),
        ("s = 0.95 s*", dt, 0.95 * s_star),
        ("s = 1.05 s*", dt, 1.05 * s_star),
    ] {
        let scaled = with_gain_scale(&loaded, sc)?;
        let mut cl2 = ClosedLoop::from_scenario(&scaled)?;
        let mut lin2 = Linearisation::new(cl2.config())?;
        let rho = radius_at(&mut lin2, &x, &r, ddt)?;
        let st = DeviationStudy::run(&mut cl2, &mut lin2, &x, &dx_plant, eps, t_star, ddt, n)?;
        let nrm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        let rate = (nrm(&st.simulated[n]) / nrm(&st.simulated[n / 2])).powf(1.0 / (n / 2) as f64);
        println!(
            "  {label:<16} {rho:<10.6} {rate:<16.6} {:<16.3e} {}",
            st.growth(),
            long_run(&mut cl2, &cfg.model, &x, t_star, ddt, 300)?
        );
    }
    Ok(())
}
