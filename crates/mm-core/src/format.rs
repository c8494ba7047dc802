//! Numbers in messages: [`fmt_num`].

/// A number for an error message in short form: plain decimal for `1e-4 ≤ |v| < 1e6` and
/// for 0 (`0.25`, `-1200`), else scientific with the fewest digits that round-trip
/// (`1e308`, `-5e-324`, `1.5e-7`); NaN and ±inf as `NaN`, `inf`, `-inf`.
///
/// Rust's `{}` prints `1e308` as 309 digits; every message that shows a user's number
/// goes through this function instead. Allocates (a `String`): not for real-time code.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 || (v.is_finite() && (1e-4..1e6).contains(&v.abs())) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::fmt_num;

    #[test]
    fn huge_and_tiny_numbers_are_short_and_round_trip() {
        assert_eq!(fmt_num(1e308), "1e308");
        assert_eq!(fmt_num(-1e308), "-1e308");
        assert_eq!(fmt_num(5e-324), "5e-324");
        assert_eq!(fmt_num(1.5e-7), "1.5e-7");
        assert_eq!(fmt_num(f64::MAX), format!("{:e}", f64::MAX));
        for v in [1e308, 5e-324, 1.5e-7, 123456789.125, -3.3e21] {
            assert_eq!(fmt_num(v).parse::<f64>().unwrap(), v);
            assert!(fmt_num(v).len() <= 24, "{}", fmt_num(v));
        }
    }

    #[test]
    fn ordinary_numbers_are_plain() {
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_num(-1200.0), "-1200");
        assert_eq!(fmt_num(0.25), "0.25");
        assert_eq!(fmt_num(1e-4), "0.0001");
        assert_eq!(fmt_num(999999.0), "999999");
        assert_eq!(fmt_num(1e6), "1e6");
    }

    #[test]
    fn non_finite_values_are_named() {
        assert_eq!(fmt_num(f64::NAN), "NaN");
        assert_eq!(fmt_num(f64::INFINITY), "inf");
        assert_eq!(fmt_num(f64::NEG_INFINITY), "-inf");
    }
}
