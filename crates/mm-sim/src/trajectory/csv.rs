//! Waypoints read from a CSV file.
//!
//! Format: a header row and one waypoint per row, comma separated. Columns `x,y,z`
//! (m, in W; the path is then timed by a nominal speed) or `t,x,y,z` (the waypoint is
//! reached at time `t`, s, starting at 0). Straight lines join the waypoints, each
//! traversed rest-to-rest with minimum-jerk timing ([`Path`]).

use super::path::Path;
use mm_core::na::Vector3;

/// Errors of [`waypoints_from_csv`], with the 1-based line of the offending row.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaypointError {
    /// The file could not be read or parsed as CSV.
    #[error("{0}")]
    Csv(String),
    /// The header is not `x,y,z` or `t,x,y,z`.
    #[error("line 1: header must be `x,y,z` or `t,x,y,z`, got `{0}`")]
    Header(String),
    /// A field is not a finite number.
    #[error("line {line}: `{field}` is not a finite number")]
    Number {
        /// 1-based line number.
        line: u64,
        /// The offending field.
        field: String,
    },
    /// The waypoints do not form a valid path (too few, times not increasing, …).
    #[error("{0}")]
    Path(mm_core::MmError),
}

/// Parses CSV text (see the module documentation) into a [`Path`]; `speed` (m/s) and
/// `min_duration` (s) time the segments when there is no `t` column.
///
/// # Errors
/// [`WaypointError`] naming the line of a bad row.
pub fn waypoints_from_csv(
    text: &str,
    speed: f64,
    min_duration: f64,
) -> Result<Path, WaypointError> {
    let mut rdr = ::csv::ReaderBuilder::new()
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| WaypointError::Csv(e.to_string()))?
        .iter()
        .map(|s| s.to_ascii_lowercase())
        .collect();
    let timed = match header
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["x", "y", "z"] => false,
        ["t", "x", "y", "z"] => true,
        _ => return Err(WaypointError::Header(header.join(","))),
    };
    let mut points = Vec::new();
    let mut times = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| WaypointError::Csv(e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let mut vals = [0.0; 4];
        for (i, field) in rec.iter().enumerate().take(4) {
            vals[i] = field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| WaypointError::Number {
                    line,
                    field: field.to_string(),
                })?;
        }
        if timed {
            times.push(vals[0]);
            points.push(Vector3::new(vals[1], vals[2], vals[3]));
        } else {
            points.push(Vector3::new(vals[0], vals[1], vals[2]));
        }
    }
    if timed {
        Path::timed_polyline(&points, &times).map_err(WaypointError::Path)
    } else {
        Path::polyline(&points, speed, min_duration).map_err(WaypointError::Path)
    }
}

#[cfg(test)]
mod tests {
    use super::super::Trajectory;
    use super::*;
    use crate::test_util::assert_close;

    #[test]
    fn timed_waypoints_are_reached_at_their_times() {
        let p = waypoints_from_csv("t,x,y,z\n0,1,2,0\n2, 3,2,0\n5,3,4,1\n", 1.0, 0.1).unwrap();
        assert_eq!(p.duration(), Some(5.0));
        assert_close!(
            p.sample(2.0).unwrap().p,
            Vector3::new(3.0, 2.0, 0.0),
            epsilon = 1e-12
        );
    }

    #[test]
    fn untimed_waypoints_use_the_nominal_speed() {
        let p = waypoints_from_csv("x,y,z\n0,0,0\n2,0,0\n", 0.5, 0.1).unwrap();
        assert_eq!(p.duration(), Some(4.0));
    }

    #[test]
    fn bad_rows_name_their_line() {
        let e = waypoints_from_csv("x,y,z\n0,0,0\n1,nan,0\n", 1.0, 0.1).unwrap_err();
        assert_eq!(e.to_string(), "line 3: `nan` is not a finite number");
        assert!(matches!(
            waypoints_from_csv("a,b\n1,2\n", 1.0, 0.1),
            Err(WaypointError::Header(_))
        ));
        assert!(matches!(
            waypoints_from_csv("x,y,z\n0,0,0\n", 1.0, 0.1),
            Err(WaypointError::Path(_))
        ));
        assert!(matches!(
            waypoints_from_csv("t,x,y,z\n0,0,0,0\n1,1,0\n", 1.0, 0.1),
            Err(WaypointError::Csv(_))
        ));
    }
}
