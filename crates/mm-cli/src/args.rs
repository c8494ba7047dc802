//! Parsers for the numeric command-line arguments (`--q 0.1,-0.2,0.3`, `--gravity 0,0,-9.81`).
//!
//! Every error names the argument, and for a bad entry its index, so that the one-line
//! message on stderr says exactly what to fix.

use super::CliError;
use mm_sim::config::limits::MAX_MAGNITUDE;
use nalgebra::Vector3;

/// Parses a comma-separated list of finite numbers for the flag `flag` (e.g. `"--q"`).
/// `None` (flag not given) gives `n` zeros. Spaces around entries are allowed; an empty
/// string is the empty list.
///
/// # Errors
/// A [`CliError`] naming the flag if an entry is not a number, is NaN or ±inf, exceeds
/// the magnitude bound of every input ([`MAX_MAGNITUDE`] = 1e12, as in scenario files:
/// beyond it a square or a product overflows downstream), or the list does not have length `n` (`what` names the expected length, e.g. `"nq"`).
pub fn parse_vector(
    flag: &str,
    text: Option<&str>,
    n: usize,
    what: &str,
) -> Result<Vec<f64>, CliError> {
    let Some(text) = text else {
        return Ok(vec![0.0; n]);
    };
    let values = parse_list(flag, text)?;
    if values.len() != n {
        return Err(CliError::new(format!(
            "{flag}: expected {n} comma-separated numbers ({what} = {n}), got {}",
            values.len()
        )));
    }
    Ok(values)
}

/// Parses `GX,GY,GZ` (m/s², the free-fall acceleration in the world frame).
///
/// # Errors
/// As [`parse_vector`] with length 3.
pub fn parse_gravity(text: &str) -> Result<Vector3<f64>, CliError> {
    let g = parse_vector("--gravity", Some(text), 3, "GX,GY,GZ")?;
    Ok(Vector3::new(g[0], g[1], g[2]))
}

fn parse_list(flag: &str, text: &str) -> Result<Vec<f64>, CliError> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    text.split(',')
        .enumerate()
        .map(|(i, s)| {
            let s = s.trim();
            let x: f64 = s
                .parse()
                .map_err(|_| CliError::new(format!("{flag}: entry {i} ({s:?}) is not a number")))?;
            if !x.is_finite() {
                Err(CliError::new(format!(
                    "{flag}: entry {i} ({s}) is not finite"
                )))
            } else if x.abs() > MAX_MAGNITUDE {
                Err(CliError::new(format!(
                    "{flag}: entry {i} ({s}) exceeds the magnitude bound {} of every input",
                    mm_sim::fmt_num(MAX_MAGNITUDE)
                )))
            } else {
                Ok(x)
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_flag_gives_zeros_of_the_requested_length() {
        assert_eq!(parse_vector("--q", None, 3, "nq").unwrap(), vec![0.0; 3]);
    }

    #[test]
    fn list_is_parsed_in_order_with_negative_numbers_and_spaces() {
        let v = parse_vector("--q", Some("-0.5, 1e-3,2"), 3, "nq").unwrap();
        assert_eq!(v, vec![-0.5, 1e-3, 2.0]);
    }

    #[test]
    fn wrong_length_nan_inf_and_garbage_name_the_flag() {
        let e = parse_vector("--v", Some("1,2"), 3, "nv").unwrap_err();
        assert!(e.0.starts_with("--v:") && e.0.contains("expected 3"), "{e}");
        let e = parse_vector("--q", Some("1,NaN,2"), 3, "nq").unwrap_err();
        assert!(e.0.contains("--q") && e.0.contains("entry 1") && e.0.contains("not finite"));
        let e = parse_vector("--a", Some("1,2,inf"), 3, "nv").unwrap_err();
        assert!(e.0.contains("entry 2") && e.0.contains("not finite"));
        let e = parse_vector("--tau", Some("1,x,2"), 3, "nv").unwrap_err();
        assert!(e.0.contains("--tau") && e.0.contains("not a number"));
    }

    #[test]
    fn entries_beyond_the_magnitude_bound_name_the_flag() {
        // Regression: `inspect planar3 --v 2.04e254,0,0` was accepted and failed later as
        // "dJ_v: the result is not finite" (the square of 2e254 overflows).
        let e = parse_vector("--v", Some("2.04e254,0,0"), 3, "nv").unwrap_err();
        assert!(
            e.0.starts_with("--v: entry 0") && e.0.contains("magnitude"),
            "{e}"
        );
        assert!(parse_vector("--q", Some("1e12,-1e12,0"), 3, "nq").is_ok());
        let e = parse_vector("--tau", Some("0,-1.000001e12,0"), 3, "nv").unwrap_err();
        assert!(e.0.contains("--tau: entry 1"), "{e}");
    }

    #[test]
    fn empty_list_is_length_zero() {
        assert!(parse_vector("--q", Some(""), 0, "nq").unwrap().is_empty());
        assert!(parse_vector("--q", Some(""), 1, "nq").is_err());
    }

    #[test]
    fn gravity_needs_three_finite_numbers() {
        assert_eq!(
            parse_gravity("0,-9.81,0").unwrap(),
            Vector3::new(0.0, -9.81, 0.0)
        );
        assert!(parse_gravity("0,0").is_err());
        assert!(parse_gravity("0,0,nan").is_err());
    }
}
