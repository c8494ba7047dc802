//! The thesis' contact observer, Eq. (4.11), with a per-axis force threshold.
//!
//! Eq. (4.11) switches the desired force between `f_desired` (in contact) and 0 (free
//! space) on the condition "position error ≠ 0 and f > 0", assuming an ideal sensor. The
//! [`ContactObserver`] trait only receives the force, so the position condition is not
//! used; the "f > 0" test becomes `|f_i| > threshold_i` per axis of W, which is what the
//! thesis asks for in practice ("it has to be adapted to … measurement uncertainties").
//! No filtering, no hysteresis, no bias removal: see [`crate::RobustObserver`] for those.
//!
//! Real-time safe: yes.

use crate::util::{check_axes_finite, check_axes_non_negative, check_dt};
use mm_core::validate::check_finite;
use mm_core::{ContactObserver, ContactState, MmError};
use nalgebra::Vector3;

/// Parameters of a [`ThresholdObserver`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdObserverParams {
    /// Desired contact force per axis of W while that axis is in contact, N
    /// (`f_desired` of Eq. 4.11; the sign is the direction the EE should push).
    pub f_desired: Vector3<f64>,
    /// Per-axis threshold on `|f_i|`, N, `>= 0`.
    pub threshold: Vector3<f64>,
}

/// Eq. (4.11): `f_d,i = f_desired,i` when `|f_i| > threshold_i`, else 0, per axis of W.
#[derive(Debug, Clone)]
pub struct ThresholdObserver {
    params: ThresholdObserverParams,
}

impl ThresholdObserver {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `f_desired` is NaN/inf; [`MmError::InvalidParameter`] if
    /// a threshold is negative or not finite.
    pub fn new(params: ThresholdObserverParams) -> Result<Self, MmError> {
        check_axes_finite("f_desired", &params.f_desired)?;
        check_axes_non_negative("threshold", &params.threshold)?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &ThresholdObserverParams {
        &self.params
    }
}

impl ContactObserver for ThresholdObserver {
    /// Writes `contact.in_contact[i] = |f_i| > threshold_i`, `contact.f_filtered = f` and
    /// `contact.f_desired` per Eq. (4.11).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf force sample or time, [`MmError::InvalidParameter`]
    /// for `dt <= 0`; `contact` is left unchanged then (NaN is never propagated).
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        f_measured: &Vector3<f64>,
        contact: &mut ContactState,
    ) -> Result<(), MmError> {
        check_finite("t", &[t])?;
        check_dt(dt)?;
        check_axes_finite("f_measured", f_measured)?;
        for i in 0..3 {
            let on = f_measured[i].abs() > self.params.threshold[i];
            contact.in_contact[i] = on;
            contact.f_desired[i] = if on { self.params.f_desired[i] } else { 0.0 };
        }
        contact.f_filtered = *f_measured;
        Ok(())
    }

    /// Stateless: nothing to forget.
    fn reset(&mut self) {}
}
