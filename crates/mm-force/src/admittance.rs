//! Admittance force law `K_A p̈_f + K_V ṗ_f + K_S p_f = Δf` — thesis Eq. (2.29)
//! (the thesis has `K_S = 0`; the spring term is optional here).
//!
//! Per axis of W, `Δf = f_d − f` (Eq. 2.28). Discretisation: **exact** under a
//! zero-order hold of Δf over each sample (matrix exponential of the 2nd-order system),
//! so a constant force error gives the continuous-time solution at every sample; for
//! `K_S = 0` and a step Δf = F from rest:
//! `p_f(t) = (F / K_V) (t − τ (1 − e^{−t/τ}))`, `τ = K_A / K_V`.
//!
//! Anti-windup: `|p_f,i| ≤ limit_i`; at the limit the outward velocity is zeroed.
//!
//! Steady state against a wall of stiffness `k_s` with reference penetration δ
//! ([`SpringSteadyState`], derivation in [`crate::steady_state`]):
//! `p_f,ss = (f_d − k_s δ) / (K_S + k_s)`, `f_ss = k_s (K_S δ + f_d) / (K_S + k_s)`, so with
//! `K_S = 0` the force reaches `f_d` exactly.
//!
//! Real-time safe: yes.

use crate::second_order::SecondOrder;
use crate::steady_state::{self, SpringSteadyState, SteadyState};
use crate::util::{
    check_axes_finite, check_axes_limit, check_axes_non_negative, check_axes_positive, check_dt,
};
use mm_core::{ForceLaw, MmError};
use nalgebra::Vector3;

/// Parameters of an [`Admittance`] law, per axis of W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdmittanceParams {
    /// Virtual mass K_A, N·s²/m, `> 0`.
    pub k_a: Vector3<f64>,
    /// Virtual damping K_V, N·s/m, `>= 0`.
    pub k_v: Vector3<f64>,
    /// Optional virtual spring K_S, N/m, `>= 0` (0: Eq. 2.29 exactly).
    pub k_s: Vector3<f64>,
    /// Offset limit, m, `> 0` (`+inf`: none).
    pub limit: Vector3<f64>,
}

impl AdmittanceParams {
    /// The same gains on all axes.
    pub fn uniform(k_a: f64, k_v: f64, k_s: f64, limit: f64) -> Self {
        Self {
            k_a: Vector3::repeat(k_a),
            k_v: Vector3::repeat(k_v),
            k_s: Vector3::repeat(k_s),
            limit: Vector3::repeat(limit),
        }
    }
}

/// Eq. (2.29) admittance, exact ZOH discretisation.
#[derive(Debug, Clone)]
pub struct Admittance {
    params: AdmittanceParams,
    core: SecondOrder,
    delta_f: Vector3<f64>,
}

impl Admittance {
    /// Validates the gains.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for `K_A <= 0`, negative `K_V`/`K_S`, NaN/inf gains
    /// or a limit `<= 0`.
    pub fn new(params: AdmittanceParams) -> Result<Self, MmError> {
        check_axes_positive("k_a", &params.k_a)?;
        check_axes_non_negative("k_v", &params.k_v)?;
        check_axes_non_negative("k_s", &params.k_s)?;
        check_axes_limit("limit", &params.limit)?;
        Ok(Self {
            params,
            core: SecondOrder::new(params.k_a, params.k_v, params.k_s, params.limit),
            delta_f: Vector3::zeros(),
        })
    }

    /// The gains.
    pub fn params(&self) -> &AdmittanceParams {
        &self.params
    }

    /// Offset velocity ṗ_f, m/s, in W.
    pub fn velocity(&self) -> &Vector3<f64> {
        &self.core.v
    }

    /// Per axis: whether the last output was clamped at the limit.
    pub fn saturated(&self) -> [bool; 3] {
        self.core.saturated
    }
}

impl ForceLaw for Admittance {
    /// Advances Eq. (2.29) by `dt` with Δf = f_d − f held constant over the step.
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
        self.delta_f = f_desired - f_measured;
        self.core.step(dt, &self.delta_f);
        *p_f = self.core.x;
        Ok(())
    }

    /// Zeroes offset and velocity.
    fn reset(&mut self) {
        self.core.reset();
    }
}

impl SpringSteadyState for Admittance {
    /// Static stiffness `K_S`, drive `f_d`: `(K_S + k_s) p_f = f_d − k_s δ` per axis
    /// (independent of `dt`: the discretisation is exact).
    fn spring_steady_state(
        &self,
        dt: f64,
        k_s: &Vector3<f64>,
        delta: &Vector3<f64>,
        f_desired: &Vector3<f64>,
    ) -> Result<SteadyState, MmError> {
        steady_state::check_inputs(dt, k_s, delta, f_desired)?;
        let p = &self.params;
        steady_state::solve(&p.k_s, k_s, f_desired, delta, &p.limit)
    }
}
