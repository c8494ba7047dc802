//! The thesis' contact observer, Eq. (4.11), with a per-axis force threshold and, as an
//! option, its position-error condition.
//!
//! Eq. (4.11) sets the desired force to `f_desired` when "(p_ee − p_c) ≠ 0 **and** f > 0"
//! (p_ee the desired, p_c the current end-effector position in W) and to 0 otherwise,
//! assuming an ideal sensor. Here:
//! * the "f > 0" test is `|f_i| > threshold_i` per axis of W, which is what the thesis asks
//!   for in practice ("it has to be adapted to … measurement uncertainties");
//! * the position condition is off by default ([`PositionErrorCondition::None`]: contact
//!   on the force alone). With [`ThresholdObserver::with_position_error`] contact
//!   additionally requires the position error `e = p_ee − p_c`, supplied each step through
//!   [`ContactObserver::set_position_error`], to exceed a threshold — per axis
//!   (`|e_i| > e_threshold_i`) or on its norm (`|e| > e_threshold`, the literal "≠ 0" of a
//!   vector with a tolerance).
//!
//! No filtering, no hysteresis, no bias removal: see [`crate::RobustObserver`] for those.
//!
//! Real-time safe: yes.

use crate::util::{check_axes_finite, check_axes_non_negative, check_dt};
use mm_core::validate::{check_finite, check_non_negative};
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

/// The position-error condition "(p_ee − p_c) ≠ 0" of Eq. (4.11), with thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum PositionErrorCondition {
    /// Not used: contact on the force condition alone (the default).
    #[default]
    None,
    /// Axis `i` may be in contact only while `|e_i| > threshold_i` (m, per axis of W,
    /// each `>= 0`).
    PerAxis(Vector3<f64>),
    /// Every axis may be in contact only while the Euclidean norm `|e| > threshold` (m,
    /// `>= 0`).
    Norm(f64),
}

/// Eq. (4.11): `f_d,i = f_desired,i` when `|f_i| > threshold_i` (and, if enabled, the
/// position-error condition holds), else 0, per axis of W.
#[derive(Debug, Clone)]
pub struct ThresholdObserver {
    params: ThresholdObserverParams,
    position: PositionErrorCondition,
    /// The position error supplied for the next observe (m, in W), if any.
    position_error: Option<Vector3<f64>>,
}

impl ThresholdObserver {
    /// Validates the parameters; the position-error condition is off.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `f_desired` is NaN/inf; [`MmError::InvalidParameter`] if
    /// a threshold is negative or not finite.
    pub fn new(params: ThresholdObserverParams) -> Result<Self, MmError> {
        check_axes_finite("f_desired", &params.f_desired)?;
        check_axes_non_negative("threshold", &params.threshold)?;
        Ok(Self {
            params,
            position: PositionErrorCondition::None,
            position_error: None,
        })
    }

    /// Enables (or, with [`PositionErrorCondition::None`], disables) the position-error
    /// condition of Eq. (4.11). While enabled, [`ContactObserver::set_position_error`]
    /// must be called before every [`ContactObserver::observe`].
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] if a position threshold is negative or not finite.
    pub fn with_position_error(
        mut self,
        condition: PositionErrorCondition,
    ) -> Result<Self, MmError> {
        match condition {
            PositionErrorCondition::None => {}
            PositionErrorCondition::PerAxis(th) => {
                check_axes_non_negative("position_error_threshold", &th)?
            }
            PositionErrorCondition::Norm(th) => check_non_negative("position_error_threshold", th)?,
        }
        self.position = condition;
        self.position_error = None;
        Ok(self)
    }

    /// The parameters.
    pub fn params(&self) -> &ThresholdObserverParams {
        &self.params
    }

    /// The position-error condition in use.
    pub fn position_condition(&self) -> PositionErrorCondition {
        self.position
    }

    /// Per axis: whether the position-error condition admits contact for the error `e`.
    fn position_allows(&self, e: &Vector3<f64>) -> [bool; 3] {
        match self.position {
            PositionErrorCondition::None => [true; 3],
            PositionErrorCondition::PerAxis(th) => {
                [e.x.abs() > th.x, e.y.abs() > th.y, e.z.abs() > th.z]
            }
            PositionErrorCondition::Norm(th) => [e.norm() > th; 3],
        }
    }
}

impl ContactObserver for ThresholdObserver {
    /// Writes `contact.in_contact[i]` = (`|f_i| > threshold_i` and the position condition),
    /// `contact.f_filtered = f` and `contact.f_desired` per Eq. (4.11). The supplied
    /// position error is consumed.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf force sample, time or position error,
    /// [`MmError::InvalidParameter`] for `dt <= 0`, [`MmError::Unsupported`] if the
    /// position condition is enabled and no position error was supplied since the last
    /// observe; `contact` is left unchanged then (NaN is never propagated).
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
        let allowed = match (self.position, self.position_error) {
            (PositionErrorCondition::None, _) => [true; 3],
            (_, None) => {
                return Err(MmError::Unsupported(
                    "threshold observer with the Eq. (4.11) position condition: \
                     set_position_error must be called before every observe",
                ))
            }
            (_, Some(e)) => {
                check_axes_finite("position_error", &e)?;
                self.position_allows(&e)
            }
        };
        self.position_error = None;
        for i in 0..3 {
            let on = f_measured[i].abs() > self.params.threshold[i] && allowed[i];
            contact.in_contact[i] = on;
            contact.f_desired[i] = if on { self.params.f_desired[i] } else { 0.0 };
        }
        contact.f_filtered = *f_measured;
        Ok(())
    }

    /// Stores `e = p_ee − p_c` (m, in W) for the next observe (checked there).
    fn set_position_error(&mut self, e_we: &Vector3<f64>) {
        self.position_error = Some(*e_we);
    }

    /// Forgets a supplied position error (the parameters stay).
    fn reset(&mut self) {
        self.position_error = None;
    }
}
