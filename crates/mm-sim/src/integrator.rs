//! Fixed-step integrators for second-order systems `q̈ = a(t, q, q̇)`.
//!
//! * [`Method::Rk4`]: classical 4th-order Runge-Kutta on the state `(q, v)`, global error
//!   O(h⁴);
//! * [`Method::SemiImplicitEuler`]: `v ← v + h a(t, q, v)`, then `q ← q + h v` (the new
//!   velocity) — symplectic, first order, one acceleration evaluation per step.
//!
//! `q` and `v` must have the same length (every model of this project has `nq = nv`).
//! Real-time safe: yes ([`Integrator::step`] allocates nothing; all stage buffers are
//! made in [`Integrator::new`]).

use mm_core::na::DVector;
use mm_core::validate::{check_finite, check_len, check_positive};
use mm_core::MmError;

/// A second-order system: writes the acceleration `a` (len n) at `(t, q, v)`.
pub trait SecondOrderSystem {
    /// `a = q̈(t, q, v)`.
    ///
    /// # Errors
    /// Whatever the model reports (e.g. a singular mass matrix).
    fn acceleration(&mut self, t: f64, q: &[f64], v: &[f64], a: &mut [f64]) -> Result<(), MmError>;
}

/// Integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Classical Runge-Kutta, 4th order (default).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler, 1st order.
    SemiImplicitEuler,
}

/// Stage buffers for one system size.
#[derive(Debug, Clone)]
pub struct Integrator {
    method: Method,
    n: usize,
    /// Ten blocks of n: the stage derivatives `kq[0..4]`, `kv[0..4]`, then the stage
    /// state `q_tmp`, `v_tmp`.
    buf: Vec<f64>,
}

impl Integrator {
    /// An integrator for systems with `n` coordinates.
    pub fn new(method: Method, n: usize) -> Self {
        Self {
            method,
            n,
            buf: vec![0.0; 10 * n],
        }
    }

    /// The scheme.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Advances `(q, v)` from `t` by `h` s in place. Real-time safe.
    ///
    /// # Errors
    /// `DimensionMismatch` for wrong lengths, `InvalidParameter` for `h ≤ 0`, the
    /// system's error, or `NonFinite` if the new state is not finite (the state is then
    /// left unchanged).
    pub fn step<S: SecondOrderSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        q: &mut DVector<f64>,
        v: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        let n = self.n;
        check_len("q", q.len(), n)?;
        check_len("v", v.len(), n)?;
        check_positive("h", h)?;
        let (q, v) = (q.as_mut_slice(), v.as_mut_slice());
        let (k, tmp) = self.buf.split_at_mut(8 * n);
        let (kq, kv) = k.split_at_mut(4 * n);
        let (q_tmp, v_tmp) = tmp.split_at_mut(n);
        match self.method {
            Method::SemiImplicitEuler => {
                let a = &mut kv[..n];
                sys.acceleration(t, q, v, a)?;
                for i in 0..n {
                    v_tmp[i] = v[i] + h * a[i];
                    q_tmp[i] = q[i] + h * v_tmp[i];
                }
            }
            Method::Rk4 => match n {
                // Constant sizes for the shipped models (unrolled loops, no bounds checks).
                3 => rk4_stages(sys, t, h, q, v, kq, kv, q_tmp, v_tmp, 3)?,
                6 => rk4_stages(sys, t, h, q, v, kq, kv, q_tmp, v_tmp, 6)?,
                9 => rk4_stages(sys, t, h, q, v, kq, kv, q_tmp, v_tmp, 9)?,
                _ => rk4_stages(sys, t, h, q, v, kq, kv, q_tmp, v_tmp, n)?,
            },
        }
        check_finite("q (integrated)", q_tmp)?;
        check_finite("v (integrated)", v_tmp)?;
        q.copy_from_slice(q_tmp);
        v.copy_from_slice(v_tmp);
        Ok(())
    }
}

/// The four RK4 stages and the combination into `(q_tmp, v_tmp)`; `kq`, `kv` hold 4 n
/// entries each. Inlined per size so that a constant `n` unrolls the loops.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn rk4_stages<S: SecondOrderSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    h: f64,
    q: &[f64],
    v: &[f64],
    kq: &mut [f64],
    kv: &mut [f64],
    q_tmp: &mut [f64],
    v_tmp: &mut [f64],
    n: usize,
) -> Result<(), MmError> {
    let (q, v, q_tmp, v_tmp) = (&q[..n], &v[..n], &mut q_tmp[..n], &mut v_tmp[..n]);
    let (kq, kv) = (&mut kq[..4 * n], &mut kv[..4 * n]);
    // Stage 1 at (q, v); stages 2-4 at (q, v) + c_s (kq, kv) of the previous one.
    kq[..n].copy_from_slice(v);
    sys.acceleration(t, q, v, &mut kv[..n])?;
    let c = [0.5 * h, 0.5 * h, h];
    for (s, &cs) in c.iter().enumerate() {
        for i in 0..n {
            q_tmp[i] = q[i] + cs * kq[s * n + i];
            v_tmp[i] = v[i] + cs * kv[s * n + i];
        }
        kq[(s + 1) * n..(s + 2) * n].copy_from_slice(v_tmp);
        sys.acceleration(t + cs, q_tmp, v_tmp, &mut kv[(s + 1) * n..(s + 2) * n])?;
    }
    let h6 = h / 6.0;
    for i in 0..n {
        let dq = kq[i] + 2.0 * kq[n + i] + 2.0 * kq[2 * n + i] + kq[3 * n + i];
        let dv = kv[i] + 2.0 * kv[n + i] + 2.0 * kv[2 * n + i] + kv[3 * n + i];
        q_tmp[i] = q[i] + h6 * dq;
        v_tmp[i] = v[i] + h6 * dv;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit-frequency harmonic oscillators q̈ = −ω² q, one per coordinate.
    struct Oscillator {
        omega: f64,
    }

    impl SecondOrderSystem for Oscillator {
        fn acceleration(
            &mut self,
            _t: f64,
            q: &[f64],
            _v: &[f64],
            a: &mut [f64],
        ) -> Result<(), MmError> {
            for i in 0..q.len() {
                a[i] = -self.omega * self.omega * q[i];
            }
            Ok(())
        }
    }

    fn error_after(method: Method, h: f64, t_end: f64) -> f64 {
        let mut sys = Oscillator { omega: 2.0 };
        let mut integ = Integrator::new(method, 1);
        let mut q = DVector::from_element(1, 1.0);
        let mut v = DVector::zeros(1);
        let n = (t_end / h).round() as usize;
        for k in 0..n {
            integ
                .step(&mut sys, k as f64 * h, h, &mut q, &mut v)
                .unwrap();
        }
        (q[0] - (2.0 * t_end).cos()).abs()
    }

    #[test]
    fn rk4_matches_the_closed_form_oscillator_with_fourth_order_convergence() {
        let e1 = error_after(Method::Rk4, 0.02, 5.0);
        let e2 = error_after(Method::Rk4, 0.01, 5.0);
        assert!(e1 < 1e-5, "error {e1}");
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.2, "observed order {order}");
    }

    #[test]
    fn semi_implicit_euler_converges_at_first_order_and_keeps_energy_bounded() {
        let e1 = error_after(Method::SemiImplicitEuler, 0.002, 5.0);
        let e2 = error_after(Method::SemiImplicitEuler, 0.001, 5.0);
        let order = (e1 / e2).log2();
        assert!((order - 1.0).abs() < 0.25, "observed order {order}");
        // Symplectic: after 100 000 steps the energy still oscillates within O(h).
        let mut sys = Oscillator { omega: 1.0 };
        let mut integ = Integrator::new(Method::SemiImplicitEuler, 1);
        let mut q = DVector::from_element(1, 1.0);
        let mut v = DVector::zeros(1);
        let h = 0.01;
        for k in 0..100_000 {
            integ
                .step(&mut sys, k as f64 * h, h, &mut q, &mut v)
                .unwrap();
            let energy = 0.5 * (q[0] * q[0] + v[0] * v[0]);
            assert!((energy - 0.5).abs() < 0.01, "energy {energy}");
        }
    }

    #[test]
    fn wrong_sizes_bad_steps_and_blow_ups_are_errors_that_leave_the_state() {
        let mut sys = Oscillator { omega: 1.0 };
        let mut integ = Integrator::new(Method::Rk4, 2);
        let mut q = DVector::from_element(2, 1.0);
        let mut v = DVector::zeros(2);
        let mut short = DVector::zeros(1);
        assert!(integ.step(&mut sys, 0.0, 0.01, &mut short, &mut v).is_err());
        assert!(integ.step(&mut sys, 0.0, 0.0, &mut q, &mut v).is_err());
        let mut huge = Oscillator { omega: 1e200 };
        let before = q.clone();
        assert!(matches!(
            integ.step(&mut huge, 0.0, 0.01, &mut q, &mut v),
            Err(MmError::NonFinite { .. })
        ));
        assert_eq!(q, before);
    }
}
