//! The thesis' planar controller (Fig. 4.6, §5 parameters) in a few lines, tracking a
//! circle in free space and then pushing against a wall.
//!
//! `cargo run --example thesis_planar`

use mm_core::na::Vector3;
use mm_core::TaskReference;
use mm_examples::{run_planar, thesis_planar_controller};
use mm_sim::environment::{Environment, Wall};

fn circle(t: f64) -> TaskReference {
    let (w, r, c) = (0.5, 0.5, Vector3::new(8.0, 2.0, 0.0));
    let (s, co) = (w * t).sin_cos();
    TaskReference {
        p: c + Vector3::new(r * co, r * s, 0.0),
        v: Vector3::new(-r * w * s, r * w * co, 0.0),
        a: Vector3::new(-r * w * w * co, -r * w * w * s, 0.0),
    }
}

fn main() -> Result<(), mm_core::MmError> {
    // Free space: f_desired is irrelevant without contact.
    let mut ctrl = thesis_planar_controller(Vector3::zeros(), 0.001, 0.01, 0.01)?;
    let stats = run_planar(&mut ctrl, Environment::new(vec![]), circle, 12.0, 0.01)?;
    println!(
        "free-space circle: EE RMS error {:.3e} m, max after 1 s {:.3e} m",
        stats.ee_rms_error, stats.ee_max_error_after_1s
    );

    // A wall at x = 8.3 m entered along +x, and a 10 N force target along +x.
    let wall = Wall::axis_aligned(0, 8.3, true)?;
    let mut ctrl = thesis_planar_controller(Vector3::new(10.0, 0.0, 0.0), 0.0, 0.01, 0.0)?;
    let still = |_t: f64| TaskReference::at_rest(Vector3::new(8.35, 2.0, 0.0));
    let stats = run_planar(&mut ctrl, Environment::new(vec![wall]), still, 20.0, 0.01)?;
    println!(
        "against the wall: final contact force {:.3} N (target 10 N), base at {:.3} m, ρ = {:.3} m",
        stats.final_force, stats.final_base_x, stats.final_rho
    );
    Ok(())
}
