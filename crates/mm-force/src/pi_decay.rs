//! PI force law with integral decay — thesis Eq. (4.9), (4.10), (4.12).
//!
//! Per axis of W, with `Δf_k = f_d − f_k` (Eq. 4.9):
//!
//! ```text
//! I_k   = I_{k−1} + Δf_k·dt − K_d·I_{k−1}          (leaky integrator)
//! p_f,k = K_P·Δf_k + K_I·I_k                        (Eq. 4.10 with the decay of Eq. 4.12)
//! ```
//!
//! Eq. (4.12) of the thesis subtracts `K_d ∫_0^{t−1} Δf` from p_f; read literally that
//! only rescales K_I. We implement the decay inside the integrator
//! (a leaky integrator), which is the only reading under which the integral remainder
//! decays back to zero as in the thesis' Fig. 5.14. `K_d` is a per-sample factor (no
//! unit, in `[0, 1]`), so its effect depends on `dt`.
//!
//! **Anti-windup**: `|p_f,i| ≤ limit_i`. When the unclamped output exceeds the limit and
//! the force error pushes it further out (`Δf_i` has the sign of `p_f,i`, since
//! `K_I >= 0`), the integrator stops accumulating: it integrates only up to the value at
//! which the output reaches the limit (or, if the decayed value already puts the output
//! past the limit, it only decays: `I_k = (1 − K_d) I_{k−1}`); the output is clamped.
//!
//! # Steady state against a spring (the force error the decay leaves by design)
//!
//! Take one axis, an ideal spring environment `f = k_s·max(0, p − w)` (wall at `w`,
//! stiffness `k_s > 0`), and a quasi-static loop in which the end-effector is exactly at
//! its commanded position `p = p_ref + p_f`, where `p_ref` is the (constant) motion
//! reference. Let `δ = p_ref − w` be how far the reference itself penetrates the wall
//! (negative: the reference stays in front of it). In contact, `f = k_s (δ + p_f)`.
//! At a fixed point of the law with `K_d > 0`:
//!
//! ```text
//! I   = (1 − K_d) I + Δf·dt          ⇒  I = Δf·dt / K_d
//! p_f = K_P Δf + K_I I = G·Δf,          G = K_P + K_I·dt / K_d
//! Δf  = f_d − f = f_d − k_s (δ + G·Δf)
//!     ⇒  Δf_ss = (f_d − k_s·δ) / (1 + k_s·G)
//!        f_ss  = f_d − Δf_ss,  p_f,ss = G·Δf_ss
//! ```
//!
//! valid while the fixed point is in contact (`δ + p_f,ss > 0`, i.e. `f_ss > 0`), within
//! the limit (`|p_f,ss| ≤ limit`) and the loop is stable (small `k_s K_P`, `k_s K_I dt`).
//! With `K_d = 0` the only fixed point has `Δf = 0`: the PI law converges to `f_d`. Which
//! sample the force is measured at (before or after the command) does not change the
//! fixed point. See [`PiDecay::steady_state_force_error`] (one axis) and the
//! [`SpringSteadyState`] implementation (all axes, with the limits; static stiffness
//! `1 / G`, see [`crate::steady_state`]).
//!
//! Real-time safe: yes.

use crate::steady_state::{self, SpringSteadyState, SteadyState};
use crate::util::{check_axes_finite, check_axes_limit, check_axes_non_negative, check_dt};
use mm_core::{ForceLaw, MmError};
use nalgebra::Vector3;

/// Parameters of a [`PiDecay`] law, per axis of W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiDecayParams {
    /// Proportional gain K_P, m/N, `>= 0`.
    pub k_p: Vector3<f64>,
    /// Integral gain K_I, m/(N·s), `>= 0`.
    pub k_i: Vector3<f64>,
    /// Integral decay K_d per sample, no unit, in `[0, 1]`.
    pub k_d: Vector3<f64>,
    /// Offset limit, m, `> 0` (`+inf`: no limit).
    pub limit: Vector3<f64>,
}

impl PiDecayParams {
    /// The same gains on all three axes.
    pub fn uniform(k_p: f64, k_i: f64, k_d: f64, limit: f64) -> Self {
        Self {
            k_p: Vector3::repeat(k_p),
            k_i: Vector3::repeat(k_i),
            k_d: Vector3::repeat(k_d),
            limit: Vector3::repeat(limit),
        }
    }
}

/// PI force law with leaky integrator and anti-windup (Eq. 4.10, 4.12 in leaky form).
#[derive(Debug, Clone)]
pub struct PiDecay {
    params: PiDecayParams,
    integral: Vector3<f64>,
    saturated: [bool; 3],
}

impl PiDecay {
    /// Validates the gains.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for a negative or non-finite gain, `K_d > 1`, or a
    /// limit `<= 0`/NaN.
    pub fn new(params: PiDecayParams) -> Result<Self, MmError> {
        check_axes_non_negative("k_p", &params.k_p)?;
        check_axes_non_negative("k_i", &params.k_i)?;
        check_axes_non_negative("k_d", &params.k_d)?;
        for kd in params.k_d.iter() {
            if *kd > 1.0 {
                return Err(MmError::InvalidParameter {
                    name: "k_d",
                    value: *kd,
                    reason: "must be in [0, 1] (per-sample decay)",
                });
            }
        }
        check_axes_limit("limit", &params.limit)?;
        Ok(Self {
            params,
            integral: Vector3::zeros(),
            saturated: [false; 3],
        })
    }

    /// The gains.
    pub fn params(&self) -> &PiDecayParams {
        &self.params
    }

    /// The integrator state I_k, N·s, per axis.
    pub fn integral(&self) -> &Vector3<f64> {
        &self.integral
    }

    /// Per axis: whether the last output was clamped at the limit.
    pub fn saturated(&self) -> [bool; 3] {
        self.saturated
    }

    /// Closed-form steady-state force error `Δf_ss = (f_d − k_s δ) / (1 + k_s G)`,
    /// `G = K_P + K_I dt / K_d`, of one axis against a spring of stiffness `k_s` (N/m)
    /// with reference penetration `delta` = δ (m), in the quasi-static loop derived in the
    /// module doc. Returns `None` when `K_d = 0` (the error then converges to 0), or
    /// when the inputs are not finite or `k_s`, `dt` are not positive.
    pub fn steady_state_force_error(
        k_s: f64,
        k_p: f64,
        k_i: f64,
        k_d: f64,
        dt: f64,
        f_d: f64,
        delta: f64,
    ) -> Option<f64> {
        let finite = [k_s, k_p, k_i, k_d, dt, f_d, delta]
            .iter()
            .all(|x| x.is_finite());
        if !finite || k_d <= 0.0 || k_s <= 0.0 || dt <= 0.0 {
            return None;
        }
        let g = k_p + k_i * dt / k_d;
        Some((f_d - k_s * delta) / (1.0 + k_s * g))
    }
}

impl ForceLaw for PiDecay {
    /// One step of Eq. (4.12) (leaky form) on each axis.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for `dt <= 0`; [`MmError::NonFinite`] for NaN/inf
    /// forces. State and `p_f` are unchanged on error.
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        check_dt(dt)?;
        check_axes_finite("f_desired", f_desired)?;
        check_axes_finite("f_measured", f_measured)?;
        let PiDecayParams {
            k_p,
            k_i,
            k_d,
            limit,
        } = self.params;
        for i in 0..3 {
            let df = f_desired[i] - f_measured[i];
            let decayed = self.integral[i] - k_d[i] * self.integral[i];
            let candidate = decayed + df * dt;
            let p = k_p[i] * df + k_i[i] * candidate;
            let winding = p.abs() > limit[i] && df * p > 0.0;
            self.integral[i] = if winding {
                // integrate only up to the value at which the output reaches the limit
                let at_limit = (limit[i].copysign(p) - k_p[i] * df) / k_i[i];
                let (lo, hi) = if decayed <= candidate {
                    (decayed, candidate)
                } else {
                    (candidate, decayed)
                };
                if at_limit.is_finite() && at_limit >= lo && at_limit <= hi {
                    at_limit
                } else {
                    decayed
                }
            } else {
                candidate
            };
            self.saturated[i] = p.abs() > limit[i];
            let p = k_p[i] * df + k_i[i] * self.integral[i];
            p_f[i] = p.clamp(-limit[i], limit[i]);
        }
        Ok(())
    }

    /// Zeroes the integrator.
    fn reset(&mut self) {
        self.integral = Vector3::zeros();
        self.saturated = [false; 3];
    }
}

impl SpringSteadyState for PiDecay {
    /// Static stiffness `1 / G`, `G = K_P + K_I dt / K_d` (`K_I dt / K_d = 0` for
    /// `K_I = 0`, `+inf` for `K_I > 0 = K_d`: the integral drives Δf to 0), drive `f_d`.
    fn spring_steady_state(
        &self,
        dt: f64,
        k_s: &Vector3<f64>,
        delta: &Vector3<f64>,
        f_desired: &Vector3<f64>,
    ) -> Result<SteadyState, MmError> {
        steady_state::check_inputs(dt, k_s, delta, f_desired)?;
        let p = &self.params;
        let mut s = Vector3::zeros();
        for i in 0..3 {
            let integral_gain = if p.k_i[i] == 0.0 {
                0.0
            } else if p.k_d[i] == 0.0 {
                f64::INFINITY
            } else {
                p.k_i[i] * dt / p.k_d[i]
            };
            // 1 / G, with 1 / 0 = +inf (no force law: the offset stays 0).
            s[i] = 1.0 / (p.k_p[i] + integral_gain);
        }
        steady_state::solve(&s, k_s, f_desired, delta, &p.limit)
    }
}
