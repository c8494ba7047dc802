//! Paths made of line and arc segments, each traversed rest-to-rest with a
//! minimum-jerk timing: position, velocity and acceleration are continuous everywhere,
//! and velocity and acceleration are zero at every join.

use super::timing::min_jerk;
use super::{check_time, Trajectory};
use mm_core::na::Vector3;
use mm_core::validate::{check_finite, check_positive};
use mm_core::{MmError, TaskReference};
use mm_kinematics::algebra::sin_cos;

/// One geometric piece of a [`Path`], parametrised by σ ∈ [0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// A straight line from `from` to `to` (m, in W).
    Line {
        /// Start point.
        from: Vector3<f64>,
        /// End point.
        to: Vector3<f64>,
    },
    /// A circular arc `center + radius (cos θ e1 + sin θ e2)` for θ from `theta0` to
    /// `theta1` (rad; θ1 < θ0 runs clockwise in the (e1, e2) plane).
    Arc {
        /// Centre, m, in W.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
        /// First in-plane unit axis.
        e1: Vector3<f64>,
        /// Second in-plane unit axis (orthogonal to `e1`).
        e2: Vector3<f64>,
        /// Start angle, rad.
        theta0: f64,
        /// End angle, rad.
        theta1: f64,
    },
}

impl Segment {
    /// `(P(σ), dP/dσ, d²P/dσ²)`.
    pub fn eval(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match *self {
            Segment::Line { from, to } => (from + (to - from) * sigma, to - from, Vector3::zeros()),
            Segment::Arc {
                center,
                radius,
                e1,
                e2,
                theta0,
                theta1,
            } => {
                let dth = theta1 - theta0;
                let (s, c) = sin_cos(theta0 + dth * sigma);
                let radial = e1 * c + e2 * s;
                let tangent = e2 * c - e1 * s;
                (
                    center + radial * radius,
                    tangent * (radius * dth),
                    -radial * (radius * dth * dth),
                )
            }
        }
    }

    /// Length, m.
    pub fn length(&self) -> f64 {
        match *self {
            Segment::Line { from, to } => (to - from).norm(),
            Segment::Arc {
                radius,
                theta0,
                theta1,
                ..
            } => radius * (theta1 - theta0).abs(),
        }
    }

    /// Start point.
    pub fn start(&self) -> Vector3<f64> {
        self.eval(0.0).0
    }

    /// End point.
    pub fn end(&self) -> Vector3<f64> {
        self.eval(1.0).0
    }

    fn validate(&self) -> Result<(), MmError> {
        match *self {
            Segment::Line { from, to } => {
                check_finite("segment.from", from.as_slice())?;
                check_finite("segment.to", to.as_slice())
            }
            Segment::Arc {
                center,
                radius,
                e1,
                e2,
                theta0,
                theta1,
            } => {
                check_finite("arc.center", center.as_slice())?;
                check_positive("arc.radius", radius)?;
                check_finite("arc.theta", &[theta0, theta1])?;
                let ortho = (e1.norm() - 1.0).abs() < 1e-9
                    && (e2.norm() - 1.0).abs() < 1e-9
                    && e1.dot(&e2).abs() < 1e-9;
                if ortho {
                    Ok(())
                } else {
                    Err(MmError::InvalidParameter {
                        name: "arc.e1/e2",
                        value: e1.dot(&e2),
                        reason: "must be orthonormal",
                    })
                }
            }
        }
    }
}

/// A sequence of segments, each traversed in its own duration with a minimum-jerk
/// profile (zero velocity and acceleration at every join).
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    segments: Vec<Segment>,
    /// Start time of each segment, s (len = segments + 1; last = total duration).
    starts: Vec<f64>,
}

impl Path {
    /// A path of `segments` with the given `durations` (s, > 0 each).
    ///
    /// # Errors
    /// `DimensionMismatch` if the lengths differ or there are no segments,
    /// `InvalidParameter` for a non-positive duration, a bad arc, or segments that do not
    /// join (end of one ≠ start of the next by more than 1 µm).
    pub fn new(segments: Vec<Segment>, durations: &[f64]) -> Result<Self, MmError> {
        mm_core::validate::check_len("path.durations", durations.len(), segments.len())?;
        if segments.is_empty() {
            return Err(MmError::DimensionMismatch {
                what: "path.segments",
                expected: 1,
                got: 0,
            });
        }
        let mut starts = Vec::with_capacity(segments.len() + 1);
        let mut t = 0.0;
        starts.push(t);
        for (i, (s, &d)) in segments.iter().zip(durations).enumerate() {
            s.validate()?;
            check_positive("path.duration", d)?;
            if i > 0 {
                let gap = (segments[i - 1].end() - s.start()).norm();
                if gap > 1e-6 {
                    return Err(MmError::InvalidParameter {
                        name: "path.segments",
                        value: gap,
                        reason: "consecutive segments must join (gap in m)",
                    });
                }
            }
            t += d;
            starts.push(t);
        }
        Ok(Self { segments, starts })
    }

    /// A path whose segment durations follow from a nominal speed: each segment takes
    /// `max(length / speed, min_duration)` s. (A minimum-jerk segment peaks at 1.875×
    /// its average speed.)
    ///
    /// # Errors
    /// As [`Path::new`]; `InvalidParameter` if `speed ≤ 0` or `min_duration ≤ 0`.
    pub fn with_speed(
        segments: Vec<Segment>,
        speed: f64,
        min_duration: f64,
    ) -> Result<Self, MmError> {
        check_positive("path.speed", speed)?;
        check_positive("path.min_duration", min_duration)?;
        let durations: Vec<f64> = segments
            .iter()
            .map(|s| (s.length() / speed).max(min_duration))
            .collect();
        Self::new(segments, &durations)
    }

    /// Straight lines through `points` (m, in W), stopping at each, timed by `speed`
    /// (m/s) as in [`Path::with_speed`].
    ///
    /// # Errors
    /// `DimensionMismatch` for fewer than two points; as [`Path::with_speed`].
    pub fn polyline(
        points: &[Vector3<f64>],
        speed: f64,
        min_duration: f64,
    ) -> Result<Self, MmError> {
        if points.len() < 2 {
            return Err(MmError::DimensionMismatch {
                what: "polyline.points",
                expected: 2,
                got: points.len(),
            });
        }
        let segs = points
            .windows(2)
            .map(|w| Segment::Line {
                from: w[0],
                to: w[1],
            })
            .collect();
        Self::with_speed(segs, speed, min_duration)
    }

    /// Straight lines through `points` reached at `times` (s, strictly increasing,
    /// `times[0]` is the start and must be 0).
    ///
    /// # Errors
    /// `DimensionMismatch` if the lengths differ or fewer than two points;
    /// `InvalidParameter` if the times do not start at 0 or do not increase.
    pub fn timed_polyline(points: &[Vector3<f64>], times: &[f64]) -> Result<Self, MmError> {
        mm_core::validate::check_len("polyline.times", times.len(), points.len())?;
        if points.len() < 2 {
            return Err(MmError::DimensionMismatch {
                what: "polyline.points",
                expected: 2,
                got: points.len(),
            });
        }
        check_finite("polyline.times", times)?;
        if times[0] != 0.0 {
            return Err(MmError::InvalidParameter {
                name: "polyline.times[0]",
                value: times[0],
                reason: "must be 0",
            });
        }
        let segs = points
            .windows(2)
            .map(|w| Segment::Line {
                from: w[0],
                to: w[1],
            })
            .collect();
        let durations: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        Self::new(segs, &durations)
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Times (s) at which segments start, followed by the end time.
    pub fn join_times(&self) -> &[f64] {
        &self.starts
    }
}

impl Trajectory for Path {
    fn sample(&self, t: f64) -> Result<TaskReference, MmError> {
        check_time(t)?;
        let n = self.segments.len();
        // Index of the segment containing t (the last one after the end).
        let i = match self.starts[1..n].binary_search_by(|s| s.total_cmp(&t)) {
            Ok(k) => k + 1,
            Err(k) => k,
        };
        let t0 = self.starts[i];
        let d = self.starts[i + 1] - t0;
        let (s, ds, dds) = min_jerk(t - t0, d);
        let (p, dp, ddp) = self.segments[i].eval(s);
        Ok(TaskReference {
            p,
            v: dp * ds,
            a: ddp * (ds * ds) + dp * dds,
        })
    }

    fn duration(&self) -> Option<f64> {
        self.starts.last().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{check_continuity, check_derivatives};
    use super::*;
    use crate::test_util::assert_close;

    fn square() -> Path {
        let pts = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.5),
        ];
        Path::polyline(&pts, 0.5, 0.1).unwrap()
    }

    #[test]
    fn polyline_passes_its_waypoints_at_rest_and_holds_the_end() {
        let p = square();
        assert_eq!(p.join_times(), &[0.0, 2.0, 4.0, 4.0 + 1.25f64.sqrt() / 0.5]);
        let r = p.sample(2.0).unwrap();
        assert_close!(r.p, Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-12);
        assert_close!(r.v.norm(), 0.0, epsilon = 1e-12);
        let end = p.sample(100.0).unwrap();
        assert_eq!(end, TaskReference::at_rest(Vector3::new(0.0, 1.0, 0.5)));
        assert_eq!(
            p.sample(-1.0).unwrap(),
            TaskReference::at_rest(Vector3::zeros())
        );
    }

    #[test]
    fn polyline_velocity_and_acceleration_are_derivatives_and_continuous() {
        let p = square();
        check_derivatives(&p, 0.01, 6.2, 400, 1e-5);
        check_continuity(&p, p.join_times(), 1e-6);
    }

    #[test]
    fn arc_stays_on_its_circle_and_derivatives_match_finite_differences() {
        let c = Vector3::new(1.0, 2.0, 0.0);
        let arc = Segment::Arc {
            center: c,
            radius: 0.5,
            e1: Vector3::x(),
            e2: Vector3::y(),
            theta0: 0.5,
            theta1: -2.0,
        };
        let p = Path::new(vec![arc], &[3.0]).unwrap();
        for k in 0..=30 {
            let r = p.sample(0.1 * k as f64).unwrap();
            assert_close!((r.p - c).norm(), 0.5, epsilon = 1e-12);
        }
        check_derivatives(&p, 0.0, 3.0, 200, 1e-5);
    }

    #[test]
    fn timed_polyline_reaches_each_point_at_its_time() {
        let pts = [
            Vector3::zeros(),
            Vector3::new(0.0, 2.0, 0.0),
            Vector3::new(3.0, 2.0, 0.0),
        ];
        let p = Path::timed_polyline(&pts, &[0.0, 1.0, 4.0]).unwrap();
        assert_close!(p.sample(1.0).unwrap().p, pts[1], epsilon = 1e-12);
        assert_close!(p.sample(4.0).unwrap().p, pts[2], epsilon = 1e-12);
        assert_eq!(p.duration(), Some(4.0));
    }

    #[test]
    fn bad_paths_are_rejected() {
        let a = Vector3::zeros();
        let b = Vector3::x();
        assert!(Path::polyline(&[a], 1.0, 0.1).is_err());
        assert!(Path::polyline(&[a, b], 0.0, 0.1).is_err());
        assert!(Path::timed_polyline(&[a, b], &[0.0, 0.0]).is_err());
        assert!(Path::timed_polyline(&[a, b], &[1.0, 2.0]).is_err());
        let gap = vec![
            Segment::Line { from: a, to: b },
            Segment::Line { from: a, to: b },
        ];
        assert!(Path::new(gap, &[1.0, 1.0]).is_err());
        assert!(Path::new(vec![], &[]).is_err());
        assert!(square().sample(f64::NAN).is_err());
    }
}
