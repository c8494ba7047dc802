//! Closed-form steady states of the force laws against a compliant wall.
//!
//! Model, per axis `i` of W: a quasi-static loop in which the end-effector is exactly at
//! its commanded position `p_ref + p_f` (what an inverse-dynamics controller reaches at
//! rest), `p_ref` the constant motion reference, and a linear spring environment
//! (thesis Eq. 3.12 with `k_d = 0`)
//!
//! ```text
//! f_i = k_s,i (δ_i + p_f,i),        δ = p_ref − p_wall  (m, signed)
//! ```
//!
//! where `δ_i` is how far the reference itself penetrates the wall along axis `i`
//! (negative: the reference stays in front of a wall met along +i) and `k_s,i = 0` means
//! no wall on that axis. Each law's fixed point is the solution of one linear equation per
//! axis,
//!
//! ```text
//! (s_i + k_s,i) p_f,i = u_i − k_s,i δ_i,      p_f,ss = clamp(p_f,i, ±limit_i),
//! f_ss,i = k_s,i (δ_i + p_f,ss,i)
//! ```
//!
//! with the law's static stiffness `s` (N/m) and drive `u` (N):
//!
//! | law | `s` | `u` | in words |
//! |---|---|---|---|
//! | [`crate::Admittance`] (Eq. 2.29) | `K_S` | `f_d` | `K_S = 0`: `f_ss = f_d` exactly |
//! | [`crate::Impedance`] (Eq. 2.23) | `K_P` | `0` | springs in series: `f_ss = k_s K_P δ / (K_P + k_s)` |
//! | [`crate::PiDecay`] (Eq. 4.12) | `1 / G`, `G = K_P + K_I dt / K_d`; `0` if `K_d = 0` | `f_d` | `K_d = 0`: `f_ss = f_d` |
//! | [`crate::Hybrid`] (Eq. 2.24) | inner law on force axes | inner | position axes: `p_f = 0`, `f_ss = k_s δ` |
//!
//! The anti-windup limits hold the output at `±limit` when the unconstrained fixed point
//! lies beyond it (the loop is monotone, so the clamped value is the fixed point). If
//! `s + k_s = 0` (no spring and no law stiffness) the offset runs to `±limit` in the
//! direction of `u` (stays 0 if `u = 0`), and there is no steady state for an infinite
//! limit.
//!
//! Validity: the formula is the fixed point of the linear (two-sided) spring; for a
//! one-sided wall it holds while the contact persists at the fixed point, i.e. `f_ss,i`
//! has the sign of the penetration direction (or is 0), and the loop must be stable
//! (gains small enough for the control period). Which sample the force is measured at does
//! not change the fixed point.

use crate::util::{check_axes_finite, check_axes_non_negative, check_dt};
use mm_core::MmError;
use nalgebra::Vector3;

/// The fixed point of a force law against a compliant wall (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// Steady offset p_f,ss, m, in W.
    pub p_f: Vector3<f64>,
    /// Steady contact force f_ss the end-effector exerts, N, in W.
    pub f: Vector3<f64>,
    /// Per axis: whether the offset is held at its limit.
    pub saturated: [bool; 3],
}

/// A force law with a closed-form steady state against a compliant wall.
pub trait SpringSteadyState {
    /// The fixed point of the quasi-static loop of the module docs for the control period
    /// `dt` (s; only laws discretised per sample depend on it), wall stiffness `k_s`
    /// (N/m per axis of W, `>= 0`, 0 = no wall), reference penetration `delta` (m, per
    /// axis) and desired force `f_desired` (N, in W).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for `dt <= 0` or a negative/NaN stiffness,
    /// [`MmError::NonFinite`] for NaN/inf `delta` or `f_desired`,
    /// [`MmError::Unsupported`] if an axis has no steady state (no stiffness at all, a
    /// non-zero drive and no limit).
    fn spring_steady_state(
        &self,
        dt: f64,
        k_s: &Vector3<f64>,
        delta: &Vector3<f64>,
        f_desired: &Vector3<f64>,
    ) -> Result<SteadyState, MmError>;
}

/// Checks the common inputs of [`SpringSteadyState::spring_steady_state`].
pub(crate) fn check_inputs(
    dt: f64,
    k_s: &Vector3<f64>,
    delta: &Vector3<f64>,
    f_desired: &Vector3<f64>,
) -> Result<(), MmError> {
    check_dt(dt)?;
    check_axes_non_negative("k_s", k_s)?;
    check_axes_finite("delta", delta)?;
    check_axes_finite("f_desired", f_desired)
}

/// One axis: `(s + k_s) p = u − k_s δ`, clamped to `±limit`; returns `(p_f, f, saturated)`.
/// Inputs are validated (`s, k_s >= 0`, `limit > 0`, finite `u`, `δ`).
pub(crate) fn solve_axis(
    s: f64,
    k_s: f64,
    u: f64,
    delta: f64,
    limit: f64,
) -> Result<(f64, f64, bool), MmError> {
    let rhs = u - k_s * delta;
    let stiffness = s + k_s;
    let p = if stiffness > 0.0 {
        rhs / stiffness
    } else if rhs == 0.0 {
        0.0
    } else if limit.is_finite() {
        // The unconstrained offset is ±inf.
        f64::INFINITY.copysign(rhs)
    } else {
        return Err(MmError::Unsupported(
            "no steady state: no stiffness on an axis with a non-zero force drive and no limit",
        ));
    };
    let p_ss = p.clamp(-limit, limit);
    Ok((p_ss, k_s * (delta + p_ss), p_ss != p))
}

/// Applies [`solve_axis`] per axis with per-axis stiffness `s`, drive `u` and `limit`.
pub(crate) fn solve(
    s: &Vector3<f64>,
    k_s: &Vector3<f64>,
    u: &Vector3<f64>,
    delta: &Vector3<f64>,
    limit: &Vector3<f64>,
) -> Result<SteadyState, MmError> {
    let mut out = SteadyState {
        p_f: Vector3::zeros(),
        f: Vector3::zeros(),
        saturated: [false; 3],
    };
    for i in 0..3 {
        let (p, f, sat) = solve_axis(s[i], k_s[i], u[i], delta[i], limit[i])?;
        out.p_f[i] = p;
        out.f[i] = f;
        out.saturated[i] = sat;
    }
    Ok(out)
}

impl<T: SpringSteadyState + ?Sized> SpringSteadyState for Box<T> {
    fn spring_steady_state(
        &self,
        dt: f64,
        k_s: &Vector3<f64>,
        delta: &Vector3<f64>,
        f_desired: &Vector3<f64>,
    ) -> Result<SteadyState, MmError> {
        (**self).spring_steady_state(dt, k_s, delta, f_desired)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_solution_satisfies_its_equation_and_clamps() {
        let (p, f, sat) = solve_axis(200.0, 1000.0, 12.0, 0.01, 1.0).unwrap();
        assert!(((200.0 + 1000.0) * p - (12.0 - 10.0)).abs() < 1e-12);
        assert!((f - 1000.0 * (0.01 + p)).abs() < 1e-12);
        assert!(!sat);
        let (p, _, sat) = solve_axis(0.0, 1000.0, 12.0, -0.5, 0.1).unwrap();
        assert_eq!((p, sat), (0.1, true));
        // No stiffness: the drive runs the offset to its limit, or has no steady state.
        assert_eq!(
            solve_axis(0.0, 0.0, -3.0, 0.0, 0.2).unwrap(),
            (-0.2, 0.0, true)
        );
        assert_eq!(
            solve_axis(0.0, 0.0, 0.0, 0.0, 0.2).unwrap(),
            (0.0, 0.0, false)
        );
        assert!(solve_axis(0.0, 0.0, 1.0, 0.0, f64::INFINITY).is_err());
    }
}
