//! Per-axis mass-spring-damper `m ẍ + c ẋ + k x = u`, discretised exactly under a
//! zero-order hold of `u` (shared by the admittance and impedance laws).
//!
//! With `A = [[0, 1], [−k/m, −c/m]]`, `B = [0, 1/m]ᵀ`, the matrix exponential
//! `exp([[A, B], [0, 0]]·dt) = [[Φ, Γ], [0, 1]]` gives `[x, ẋ]_{k+1} = Φ [x, ẋ]_k + Γ u_k`,
//! exact for piecewise-constant `u` whatever `dt` and the damping are. Φ and Γ are
//! recomputed (3×3 static exponential, no allocation) only when `dt` changes.

use nalgebra::{Matrix3, Vector3};

#[derive(Debug, Clone)]
pub(crate) struct SecondOrder {
    m: Vector3<f64>,
    c: Vector3<f64>,
    k: Vector3<f64>,
    limit: Vector3<f64>,
    pub(crate) x: Vector3<f64>,
    pub(crate) v: Vector3<f64>,
    dt: f64,
    // per axis: [Φ00, Φ01, Φ10, Φ11, Γ0, Γ1]
    coeff: [[f64; 6]; 3],
    pub(crate) saturated: [bool; 3],
}

impl SecondOrder {
    /// Parameters must already be validated: `m > 0`, `c, k >= 0`, `limit > 0`.
    pub(crate) fn new(
        m: Vector3<f64>,
        c: Vector3<f64>,
        k: Vector3<f64>,
        limit: Vector3<f64>,
    ) -> Self {
        Self {
            m,
            c,
            k,
            limit,
            x: Vector3::zeros(),
            v: Vector3::zeros(),
            dt: f64::NAN,
            coeff: [[0.0; 6]; 3],
            saturated: [false; 3],
        }
    }

    fn discretise(&mut self, dt: f64) {
        for i in 0..3 {
            let (m, c, k) = (self.m[i], self.c[i], self.k[i]);
            let a = Matrix3::new(0.0, 1.0, 0.0, -k / m, -c / m, 1.0 / m, 0.0, 0.0, 0.0) * dt;
            let e = a.exp();
            self.coeff[i] = [
                e[(0, 0)],
                e[(0, 1)],
                e[(1, 0)],
                e[(1, 1)],
                e[(0, 2)],
                e[(1, 2)],
            ];
        }
        self.dt = dt;
    }

    /// Advances by `dt` (validated `> 0`) with input `u` (validated finite).
    pub(crate) fn step(&mut self, dt: f64, u: &Vector3<f64>) {
        if dt != self.dt {
            self.discretise(dt);
        }
        for i in 0..3 {
            let [p00, p01, p10, p11, g0, g1] = self.coeff[i];
            let x = p00 * self.x[i] + p01 * self.v[i] + g0 * u[i];
            let v = p10 * self.x[i] + p11 * self.v[i] + g1 * u[i];
            let lim = self.limit[i];
            // Clamp at the limit; stop moving outward (no wind-up of the velocity).
            if x.abs() > lim {
                self.x[i] = x.clamp(-lim, lim);
                self.v[i] = if v * x > 0.0 { 0.0 } else { v };
                self.saturated[i] = true;
            } else {
                self.x[i] = x;
                self.v[i] = v;
                self.saturated[i] = false;
            }
        }
    }

    pub(crate) fn reset(&mut self) {
        self.x = Vector3::zeros();
        self.v = Vector3::zeros();
        self.saturated = [false; 3];
    }
}
