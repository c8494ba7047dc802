//! Input checks shared by every block: lengths and finiteness.
//!
//! All checks are allocation-free and return the first offending index.

use crate::MmError;

/// Errors with [`MmError::DimensionMismatch`] unless `got == expected`.
#[inline]
pub fn check_len(what: &'static str, got: usize, expected: usize) -> Result<(), MmError> {
    if got == expected {
        Ok(())
    } else {
        Err(MmError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

/// Errors with [`MmError::NonFinite`] at the first NaN/inf entry of `x`.
#[inline]
pub fn check_finite(what: &'static str, x: &[f64]) -> Result<(), MmError> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(MmError::NonFinite { what, index }),
    }
}

/// [`check_len`] then [`check_finite`].
#[inline]
pub fn check_vec(what: &'static str, x: &[f64], expected: usize) -> Result<(), MmError> {
    check_len(what, x.len(), expected)?;
    check_finite(what, x)
}

/// Errors with [`MmError::InvalidParameter`] unless `value` is finite and `>= 0`.
#[inline]
pub fn check_non_negative(name: &'static str, value: f64) -> Result<(), MmError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(MmError::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// Errors with [`MmError::InvalidParameter`] unless `value` is finite and `> 0`.
#[inline]
pub fn check_positive(name: &'static str, value: f64) -> Result<(), MmError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MmError::InvalidParameter {
            name,
            value,
            reason: "must be finite and > 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrong_length_names_the_argument() {
        let e = check_vec("q", &[0.0, 1.0], 3).unwrap_err();
        assert_eq!(
            e,
            MmError::DimensionMismatch {
                what: "q",
                expected: 3,
                got: 2
            }
        );
        assert_eq!(e.to_string(), "q: expected length 3, got 2");
    }

    #[test]
    fn nan_and_inf_are_reported_at_their_index() {
        assert_eq!(
            check_finite("v", &[0.0, f64::NAN]).unwrap_err(),
            MmError::NonFinite {
                what: "v",
                index: 1
            }
        );
        assert!(check_finite("v", &[f64::NEG_INFINITY]).is_err());
        assert!(check_vec("v", &[1.0, 2.0], 2).is_ok());
    }

    #[test]
    fn gains_must_be_non_negative_and_finite() {
        assert!(check_non_negative("k", 0.0).is_ok());
        assert!(check_non_negative("k", -1e-9).is_err());
        assert!(check_non_negative("k", f64::NAN).is_err());
        assert!(check_positive("m", 0.0).is_err());
        assert!(check_positive("m", 2.0).is_ok());
    }
}
