//! Hybrid position/force selection — thesis Eq. (2.24).
//!
//! A compliance selection vector `S` (per axis of W; `true` = force-controlled,
//! `S_i = 1` in the thesis) decides which axes the inner force law acts on. On position
//! axes the inner law sees a zero force error (`f_d,i = f_i = 0`, so its integrators do
//! not wind up) and the output is `p_f,i = 0`: the motion controller tracks the position
//! reference there (the Ψ terms of Eq. 2.24), while the force axes follow the inner law
//! (the Γ terms). Only the translational part of the thesis' 6-vector is used.
//!
//! Steady state against a wall ([`SpringSteadyState`], see [`crate::steady_state`]): the
//! inner law's on the force axes; `p_f = 0` and `f_ss = k_s δ` on the position axes.
//!
//! Real-time safe: yes if the inner law is.

use crate::steady_state::{self, SpringSteadyState, SteadyState};
use mm_core::{ForceLaw, MmError};
use nalgebra::Vector3;

/// Selection-vector wrapper around an inner [`ForceLaw`].
#[derive(Debug, Clone)]
pub struct Hybrid<L: ForceLaw> {
    selection: [bool; 3],
    inner: L,
    f_d: Vector3<f64>,
    f: Vector3<f64>,
}

impl<L: ForceLaw> Hybrid<L> {
    /// Wraps `inner` with the selection vector `selection` (`true`: force-controlled).
    ///
    /// # Errors
    /// None at present (the inner law validated its own gains); returns `Result` for a
    /// uniform constructor signature.
    pub fn new(selection: [bool; 3], inner: L) -> Result<Self, MmError> {
        Ok(Self {
            selection,
            inner,
            f_d: Vector3::zeros(),
            f: Vector3::zeros(),
        })
    }

    /// The selection vector S.
    pub fn selection(&self) -> [bool; 3] {
        self.selection
    }

    /// The inner force law.
    pub fn inner(&self) -> &L {
        &self.inner
    }
}

impl<L: ForceLaw> ForceLaw for Hybrid<L> {
    /// Runs the inner law on the force axes and zeroes the position axes.
    ///
    /// # Errors
    /// Whatever the inner law returns (NaN/inf forces on any axis, `dt <= 0`).
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        mm_core::validate::check_finite("f_desired", f_desired.as_slice())?;
        mm_core::validate::check_finite("f_measured", f_measured.as_slice())?;
        for i in 0..3 {
            let s = if self.selection[i] { 1.0 } else { 0.0 };
            self.f_d[i] = s * f_desired[i];
            self.f[i] = s * f_measured[i];
        }
        let mut out = *p_f;
        self.inner.update(dt, &self.f_d, &self.f, &mut out)?;
        for i in 0..3 {
            p_f[i] = if self.selection[i] { out[i] } else { 0.0 };
        }
        Ok(())
    }

    /// Resets the inner law.
    fn reset(&mut self) {
        self.inner.reset();
    }
}

impl<L: ForceLaw + SpringSteadyState> SpringSteadyState for Hybrid<L> {
    /// The inner law's steady state on the force axes (it sees no wall and no desired
    /// force on the position axes); `p_f = 0`, `f = k_s δ` on the position axes.
    fn spring_steady_state(
        &self,
        dt: f64,
        k_s: &Vector3<f64>,
        delta: &Vector3<f64>,
        f_desired: &Vector3<f64>,
    ) -> Result<SteadyState, MmError> {
        steady_state::check_inputs(dt, k_s, delta, f_desired)?;
        let mut k_inner = *k_s;
        let mut f_inner = *f_desired;
        for i in 0..3 {
            if !self.selection[i] {
                k_inner[i] = 0.0;
                f_inner[i] = 0.0;
            }
        }
        let mut out = self
            .inner
            .spring_steady_state(dt, &k_inner, delta, &f_inner)?;
        for i in 0..3 {
            if !self.selection[i] {
                out.p_f[i] = 0.0;
                out.f[i] = k_s[i] * delta[i];
                out.saturated[i] = false;
            }
        }
        Ok(out)
    }
}
