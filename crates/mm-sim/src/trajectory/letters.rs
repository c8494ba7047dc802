//! The letters "DSL" of Fig. 5.10, written as pen strokes of lines and arcs.
//!
//! Geometry (letter height `H`, in the writing plane spanned by `right` and `up`,
//! lower-left corner of the "D" at `origin`):
//! * D: the stem from (0, 0) up to (0, H), then a half circle of radius H/2 around
//!   (0, H/2) back to (0, 0) (clockwise);
//! * a pen move to the S (the arm simply moves; the simulator has no pen lift);
//! * S: two half-circle-and-a-quarter arcs of radius H/4 stacked at x_S + H/4, the upper
//!   one from its right point counter-clockwise over the top to the middle, the lower
//!   one from the middle clockwise around to its left point;
//! * a pen move to the top of the L, then the L: the stem down and the foot to the right
//!   (width H/2).
//!
//! Letters are H/2 wide and H/4 apart, so "DSL" spans 2 H by H. Every stroke is
//! traversed rest-to-rest with minimum-jerk timing ([`super::Path`]). The thesis'
//! figure has no recoverable axis numbers in the text; the shipped scenarios use
//! H = 2 m, which suits the planar model's reach of 7 m (thesis §5).

use super::path::{Path, Segment};
use mm_core::na::Vector3;
use mm_core::validate::{check_finite, check_positive};
use mm_core::MmError;
use std::f64::consts::{FRAC_PI_2, PI};

/// The path that writes "DSL" with letter height `height` (m), starting at the lower
/// left corner `origin` (m, in W), in the plane of the unit vectors `right` and `up`,
/// with nominal speed `speed` (m/s; see [`Path::with_speed`]).
///
/// # Errors
/// `InvalidParameter` for a non-positive height or speed or non-orthonormal axes.
pub fn dsl(
    origin: Vector3<f64>,
    right: Vector3<f64>,
    up: Vector3<f64>,
    height: f64,
    speed: f64,
) -> Result<Path, MmError> {
    check_finite("dsl.origin", origin.as_slice())?;
    check_positive("dsl.height", height)?;
    let h = height;
    let at = |x: f64, y: f64| origin + right * x + up * y;
    let arc = |cx: f64, cy: f64, r: f64, t0: f64, t1: f64| Segment::Arc {
        center: at(cx, cy),
        radius: r,
        e1: right,
        e2: up,
        theta0: t0,
        theta1: t1,
    };
    let line = |a: Vector3<f64>, b: Vector3<f64>| Segment::Line { from: a, to: b };
    let gap = h / 4.0;
    let x_s = h / 2.0 + gap;
    let x_l = x_s + h / 2.0 + gap;
    let r = h / 4.0;
    let s_start = at(x_s + 2.0 * r, 0.75 * h);
    let s_end = at(x_s, 0.25 * h);
    let segments = vec![
        // D
        line(at(0.0, 0.0), at(0.0, h)),
        arc(0.0, h / 2.0, h / 2.0, FRAC_PI_2, -FRAC_PI_2),
        // to S
        line(at(0.0, 0.0), s_start),
        // S
        arc(x_s + r, 0.75 * h, r, 0.0, 1.5 * PI),
        arc(x_s + r, 0.25 * h, r, FRAC_PI_2, -PI),
        // to L
        line(s_end, at(x_l, h)),
        // L
        line(at(x_l, h), at(x_l, 0.0)),
        line(at(x_l, 0.0), at(x_l + h / 2.0, 0.0)),
    ];
    Path::with_speed(segments, speed, 0.2)
}

#[cfg(test)]
mod tests {
    use super::super::testing::{check_continuity, check_derivatives};
    use super::super::Trajectory;
    use super::*;
    use crate::test_util::assert_close;

    #[test]
    fn dsl_starts_and_ends_where_the_letters_do_and_spans_two_heights() {
        let o = Vector3::new(6.0, 1.0, 0.0);
        let p = dsl(o, Vector3::x(), Vector3::y(), 2.0, 0.5).unwrap();
        assert_eq!(p.segments().len(), 8);
        let start = p.sample(0.0).unwrap().p;
        let end = p.sample(p.duration().unwrap()).unwrap().p;
        assert_close!(start, o, epsilon = 1e-12);
        assert_close!(end, o + Vector3::new(4.0, 0.0, 0.0), epsilon = 1e-12);
        // The whole path stays in the box [0, 2H] × [0, H] around the origin.
        let n = 2000;
        let d = p.duration().unwrap();
        for k in 0..=n {
            let q = p.sample(d * k as f64 / n as f64).unwrap().p - o;
            assert!(
                q.x > -1e-9 && q.x < 4.0 + 1e-9 && q.y > -1e-9 && q.y < 2.0 + 1e-9,
                "{q:?}"
            );
            assert_eq!(q.z, 0.0);
        }
    }

    #[test]
    fn dsl_reference_is_c2_continuous_with_consistent_derivatives() {
        let p = dsl(
            Vector3::new(6.0, 1.0, 0.0),
            Vector3::x(),
            Vector3::y(),
            2.0,
            0.5,
        )
        .unwrap();
        let d = p.duration().unwrap();
        check_derivatives(&p, 0.0, d, 1500, 1e-5);
        check_continuity(&p, p.join_times(), 1e-6);
    }

    #[test]
    fn dsl_rejects_bad_sizes() {
        assert!(dsl(Vector3::zeros(), Vector3::x(), Vector3::y(), 0.0, 1.0).is_err());
        assert!(dsl(Vector3::zeros(), Vector3::x(), Vector3::y(), 1.0, -1.0).is_err());
        assert!(dsl(Vector3::zeros(), Vector3::x(), Vector3::x(), 1.0, 1.0).is_err());
    }
}
