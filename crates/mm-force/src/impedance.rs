//! Impedance as a target modifier — thesis Eq. (2.22)-(2.23).
//!
//! Eq. (2.23) states the desired behaviour `f = K_M (p̈_d − p̈_c) + K_D (ṗ_d − ṗ_c)
//! + K_P (p_d − p_c)` between the reference p_d and the commanded (compliant) position
//! p_c. Instead of the modified inverse-dynamics law (2.22), this block produces the
//! offset `p_f = p_c − p_d` of that mass-spring-damper, driven by the measured force:
//!
//! ```text
//! K_M p̈_f + K_D ṗ_f + K_P p_f = −f          (per axis of W)
//! ```
//!
//! so that composing `p_d + p_f` and tracking it reproduces Eq. (2.23). Pushing on the
//! environment (`f > 0`) makes the end-effector yield (`p_f < 0`); the static compliance
//! is `p_f = −f / K_P`. As the thesis notes, impedance control does not regulate the force
//! to a desired value: `f_desired` is ignored. Discretisation: exact under a zero-order
//! hold of `f` (as [`crate::Admittance`]).
//!
//! Steady state against a wall of stiffness `k_s` with reference penetration δ
//! ([`SpringSteadyState`], derivation in [`crate::steady_state`]): the two springs in
//! series, `p_f,ss = −k_s δ / (K_P + k_s)`, `f_ss = k_s K_P δ / (K_P + k_s)`.
//!
//! Real-time safe: yes.

use crate::second_order::SecondOrder;
use crate::steady_state::{self, SpringSteadyState, SteadyState};
use crate::util::{
    check_axes_finite, check_axes_limit, check_axes_non_negative, check_axes_positive, check_dt,
};
use mm_core::{ForceLaw, MmError};
use nalgebra::Vector3;

/// Parameters of an [`Impedance`], per axis of W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpedanceParams {
    /// Desired inertia K_M, kg, `> 0`.
    pub k_m: Vector3<f64>,
    /// Desired damping K_D, N·s/m, `>= 0`.
    pub k_d: Vector3<f64>,
    /// Desired stiffness K_P, N/m, `> 0`.
    pub k_p: Vector3<f64>,
    /// Offset limit, m, `> 0` (`+inf`: none).
    pub limit: Vector3<f64>,
}

impl ImpedanceParams {
    /// The same gains on all axes.
    pub fn uniform(k_m: f64, k_d: f64, k_p: f64, limit: f64) -> Self {
        Self {
            k_m: Vector3::repeat(k_m),
            k_d: Vector3::repeat(k_d),
            k_p: Vector3::repeat(k_p),
            limit: Vector3::repeat(limit),
        }
    }
}

/// Eq. (2.23) mass-spring-damper between reference and commanded position.
#[derive(Debug, Clone)]
pub struct Impedance {
    params: ImpedanceParams,
    core: SecondOrder,
    input: Vector3<f64>,
}

impl Impedance {
    /// Validates the gains.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for `K_M <= 0`, `K_P <= 0`, negative `K_D`, NaN/inf
    /// gains or a limit `<= 0`.
    pub fn new(params: ImpedanceParams) -> Result<Self, MmError> {
        check_axes_positive("k_m", &params.k_m)?;
        check_axes_non_negative("k_d", &params.k_d)?;
        check_axes_positive("k_p", &params.k_p)?;
        check_axes_limit("limit", &params.limit)?;
        Ok(Self {
            params,
            core: SecondOrder::new(params.k_m, params.k_d, params.k_p, params.limit),
            input: Vector3::zeros(),
        })
    }

    /// The gains.
    pub fn params(&self) -> &ImpedanceParams {
        &self.params
    }

    /// Offset velocity ṗ_f, m/s, in W.
    pub fn velocity(&self) -> &Vector3<f64> {
        &self.core.v
    }
}

impl ForceLaw for Impedance {
    /// Advances the impedance by `dt` with the measured force held over the step;
    /// `f_desired` is checked for finiteness but otherwise unused (Eq. 2.23).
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
        self.input = -f_measured;
        self.core.step(dt, &self.input);
        *p_f = self.core.x;
        Ok(())
    }

    /// Zeroes offset and velocity.
    fn reset(&mut self) {
        self.core.reset();
    }
}

impl SpringSteadyState for Impedance {
    /// Static stiffness `K_P`, drive 0: `(K_P + k_s) p_f = −k_s δ` per axis; `f_desired`
    /// is checked but unused (independent of `dt`: the discretisation is exact).
    fn spring_steady_state(
        &self,
        dt: f64,
        k_s: &Vector3<f64>,
        delta: &Vector3<f64>,
        f_desired: &Vector3<f64>,
    ) -> Result<SteadyState, MmError> {
        steady_state::check_inputs(dt, k_s, delta, f_desired)?;
        let p = &self.params;
        steady_state::solve(&p.k_p, k_s, &Vector3::zeros(), delta, &p.limit)
    }
}
