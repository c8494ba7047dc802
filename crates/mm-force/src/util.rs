//! Input checks shared by the blocks of this crate (allocation-free).

use mm_core::validate::{check_finite, check_non_negative, check_positive};
use mm_core::MmError;
use nalgebra::Vector3;

/// Errors unless every entry of `v` is finite and `>= 0`.
pub(crate) fn check_axes_non_negative(name: &'static str, v: &Vector3<f64>) -> Result<(), MmError> {
    for x in v.iter() {
        check_non_negative(name, *x)?;
    }
    Ok(())
}

/// Errors unless every entry of `v` is finite and `> 0`.
pub(crate) fn check_axes_positive(name: &'static str, v: &Vector3<f64>) -> Result<(), MmError> {
    for x in v.iter() {
        check_positive(name, *x)?;
    }
    Ok(())
}

/// Errors unless every entry of `v` is `> 0`; `+inf` is allowed (no limit).
pub(crate) fn check_axes_limit(name: &'static str, v: &Vector3<f64>) -> Result<(), MmError> {
    for x in v.iter() {
        if x.is_nan() || *x <= 0.0 {
            return Err(MmError::InvalidParameter {
                name,
                value: *x,
                reason: "must be > 0 (+inf for no limit)",
            });
        }
    }
    Ok(())
}

/// Errors unless every entry of `v` is finite.
pub(crate) fn check_axes_finite(name: &'static str, v: &Vector3<f64>) -> Result<(), MmError> {
    check_finite(name, v.as_slice())
}

/// Errors unless the control period `dt` (s) is finite and `> 0`.
pub(crate) fn check_dt(dt: f64) -> Result<(), MmError> {
    check_positive("dt", dt)
}
