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
    // Fast path: a NaN or ±inf entry makes the sum NaN or ±inf, so a finite sum proves all
    // entries finite (a sum that overflows only sends us to the exact scan below). Four
    // independent partial sums keep long slices from waiting on one addition chain.
    let mut acc = [0.0_f64; 4];
    let mut chunks = x.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    let rest: f64 = chunks.remainder().iter().sum();
    if ((acc[0] + acc[1]) + (acc[2] + acc[3]) + rest).is_finite() {
        return Ok(());
    }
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
    fn first_non_finite_entry_is_found_at_every_position_and_overflowing_sums_pass() {
        for n in 0..12 {
            let ok: Vec<f64> = (0..n).map(|i| i as f64 - 3.5).collect();
            assert!(check_finite("x", &ok).is_ok());
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for i in 0..n {
                    let mut x = ok.clone();
                    x[i] = bad;
                    // A second bad entry later: the first one is reported.
                    if i + 2 < n {
                        x[i + 2] = f64::NAN;
                    }
                    assert_eq!(
                        check_finite("x", &x),
                        Err(MmError::NonFinite {
                            what: "x",
                            index: i
                        })
                    );
                }
            }
            // +inf and −inf together sum to NaN; still found.
            if n >= 2 {
                let mut x = ok.clone();
                x[n - 2] = f64::INFINITY;
                x[n - 1] = f64::NEG_INFINITY;
                assert!(check_finite("x", &x).is_err());
            }
        }
        // Finite entries whose sum overflows are finite.
        assert!(check_finite("x", &[f64::MAX; 9]).is_ok());
        assert!(check_finite("x", &[f64::MAX, f64::MAX, -f64::MAX]).is_ok());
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
