//! Shared test helpers: an ideal spring environment and a quasi-static force loop.
#![allow(dead_code)]

use mm_core::ForceLaw;
use nalgebra::Vector3;

/// Contact stiffness of the thesis' environment, N/m (Eq. 3.12 with k_d = 0).
pub const K_S: f64 = 1000.0;

/// Force the EE exerts on a wall at `wall` (penetration along +x): `k_s max(0, p − wall)`.
pub fn spring_force(k_s: f64, wall: f64, p: f64) -> f64 {
    k_s * (p - wall).max(0.0)
}

/// Quasi-static loop on the x axis: the EE sits exactly at `p_ref + p_f`; each step the
/// force of the previous command is measured and the law updated. Returns the last
/// measured force and offset.
pub fn run_quasi_static<L: ForceLaw>(
    law: &mut L,
    k_s: f64,
    wall: f64,
    p_ref: f64,
    f_d: f64,
    dt: f64,
    steps: usize,
) -> (f64, f64) {
    let mut p_f = Vector3::zeros();
    let fd = Vector3::new(f_d, 0.0, 0.0);
    for _ in 0..steps {
        let f = Vector3::new(spring_force(k_s, wall, p_ref + p_f.x), 0.0, 0.0);
        law.update(dt, &fd, &f, &mut p_f).unwrap();
    }
    (spring_force(k_s, wall, p_ref + p_f.x), p_f.x)
}

/// Relative error |a − b| / max(|b|, tiny).
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}
