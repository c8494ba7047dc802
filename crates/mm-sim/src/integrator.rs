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
    kq: [DVector<f64>; 4],
    kv: [DVector<f64>; 4],
    q_tmp: DVector<f64>,
    v_tmp: DVector<f64>,
}

impl Integrator {
    /// An integrator for systems with `n` coordinates.
    pub fn new(method: Method, n: usize) -> Self {
        let z = || DVector::zeros(n);
        Self {
            method,
            n,
            kq: [z(), z(), z(), z()],
            kv: [z(), z(), z(), z()],
            q_tmp: z(),
            v_tmp: z(),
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
        check_len("q", q.len(), self.n)?;
        check_len("v", v.len(), self.n)?;
        check_positive("h", h)?;
        match self.method {
            Method::SemiImplicitEuler => {
                let a = &mut self.kv[0];
                sys.acceleration(t, q.as_slice(), v.as_slice(), a.as_mut_slice())?;
                for i in 0..self.n {
                    self.v_tmp[i] = v[i] + h * a[i];
                    self.q_tmp[i] = q[i] + h * self.v_tmp[i];
                }
            }
            Method::Rk4 => {
                // Stage 1 at (q, v).
                self.kq[0].copy_from(v);
                sys.acceleration(t, q.as_slice(), v.as_slice(), self.kv[0].as_mut_slice())?;
                let c = [0.5 * h, 0.5 * h, h];
                for s in 0..3 {
                    let (kq, kv) = (self.kq[s].as_slice(), self.kv[s].as_slice());
                    let (q_tmp, v_tmp) = (self.q_tmp.as_mut_slice(), self.v_tmp.as_mut_slice());
                    let cs = c[s];
                    for (qt, (&qi, &kqi)) in q_tmp.iter_mut().zip(q.as_slice().iter().zip(kq)) {
                        *qt = qi + cs * kqi;
                    }
                    for (vt, (&vi, &kvi)) in v_tmp.iter_mut().zip(v.as_slice().iter().zip(kv)) {
                        *vt = vi + cs * kvi;
                    }
                    let ts = t + c[s];
                    self.kq[s + 1].copy_from(&self.v_tmp);
                    sys.acceleration(
                        ts,
                        self.q_tmp.as_slice(),
                        self.v_tmp.as_slice(),
                        self.kv[s + 1].as_mut_slice(),
                    )?;
                }
                let h6 = h / 6.0;
                let [kq0, kq1, kq2, kq3] = self.kq.each_ref().map(|k| k.as_slice());
                let [kv0, kv1, kv2, kv3] = self.kv.each_ref().map(|k| k.as_slice());
                let n = self.n;
                let (q, v) = (&q.as_slice()[..n], &v.as_slice()[..n]);
                let (q_tmp, v_tmp) = (
                    &mut self.q_tmp.as_mut_slice()[..n],
                    &mut self.v_tmp.as_mut_slice()[..n],
                );
                let (kq0, kq1, kq2, kq3) = (&kq0[..n], &kq1[..n], &kq2[..n], &kq3[..n]);
                let (kv0, kv1, kv2, kv3) = (&kv0[..n], &kv1[..n], &kv2[..n], &kv3[..n]);
                for i in 0..n {
                    q_tmp[i] = q[i] + h6 * (kq0[i] + 2.0 * kq1[i] + 2.0 * kq2[i] + kq3[i]);
                    v_tmp[i] = v[i] + h6 * (kv0[i] + 2.0 * kv1[i] + 2.0 * kv2[i] + kv3[i]);
                }
            }
        }
        check_finite("q (integrated)", self.q_tmp.as_slice())?;
        check_finite("v (integrated)", self.v_tmp.as_slice())?;
        q.copy_from(&self.q_tmp);
        v.copy_from(&self.v_tmp);
        Ok(())
    }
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
