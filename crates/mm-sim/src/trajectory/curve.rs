//! Curves traversed by a smoothly starting phase: circle, flattened ellipse, sinusoid.

use super::timing::PhaseTiming;
use super::{check_time, Trajectory};
use mm_core::na::Vector3;
use mm_core::validate::{check_finite, check_non_negative, check_positive};
use mm_core::{MmError, TaskReference};
use mm_kinematics::algebra::sin_cos;

/// A curve `P(φ)` in W parametrised by a phase φ (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Curve {
    /// `center + radius (cos φ e1 + sin φ e2)`.
    Circle {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
        /// First in-plane unit axis.
        e1: Vector3<f64>,
        /// Second in-plane unit axis.
        e2: Vector3<f64>,
    },
    /// The "ellipse with two flattened sides" of Fig. 5.11:
    /// `center + a cos φ e1 + b g(φ) e2` with `g(φ) = tanh(k sin φ) / tanh k`.
    ///
    /// `g` saturates near ±1 around φ = ±π/2, so the two sides crossing the `e2` axis
    /// become nearly straight segments parallel to `e1` (their straightness grows with
    /// the flatness `k`; `k → 0` gives the plain ellipse). The thesis gives no formula for
    /// its curve; this one is smooth (C^∞), so the reference has continuous acceleration.
    FlattenedEllipse {
        /// Centre, m.
        center: Vector3<f64>,
        /// Semi-axis along `e1`, m.
        a: f64,
        /// Semi-axis along `e2`, m (the flattened sides lie at ±b).
        b: f64,
        /// Flatness k (> 0, dimensionless; 3 gives visibly straight sides).
        flatness: f64,
        /// First in-plane unit axis.
        e1: Vector3<f64>,
        /// Second in-plane unit axis.
        e2: Vector3<f64>,
    },
    /// `origin + advance · φ + amplitude · sin φ`: a sine wave along `advance`
    /// (m/rad; wavelength = 2π |advance|) oscillating along `amplitude` (m).
    Sinusoid {
        /// Start point (φ = 0), m.
        origin: Vector3<f64>,
        /// Advance per radian of phase, m/rad.
        advance: Vector3<f64>,
        /// Amplitude vector, m.
        amplitude: Vector3<f64>,
    },
}

impl Curve {
    /// `(P(φ), dP/dφ, d²P/dφ²)`.
    pub fn eval(&self, phi: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        self.eval_with(phi, self.ellipse_norm())
    }

    /// `tanh k` of a flattened ellipse (the normalisation of `g`), 1 for the other curves:
    /// a constant of the curve, computed once by [`Periodic`].
    fn ellipse_norm(&self) -> f64 {
        match *self {
            Curve::FlattenedEllipse { flatness, .. } => flatness.tanh(),
            _ => 1.0,
        }
    }

    /// [`eval`](Self::eval) with the precomputed [`ellipse_norm`](Self::ellipse_norm).
    fn eval_with(&self, phi: f64, norm: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (s, c) = sin_cos(phi);
        match *self {
            Curve::Circle {
                center,
                radius,
                e1,
                e2,
            } => (
                center + (e1 * c + e2 * s) * radius,
                (e2 * c - e1 * s) * radius,
                -(e1 * c + e2 * s) * radius,
            ),
            Curve::FlattenedEllipse {
                center,
                a,
                b,
                flatness: k,
                e1,
                e2,
            } => {
                let th = (k * s).tanh();
                let sech2 = 1.0 - th * th;
                let g = th / norm;
                let dg = k * c * sech2 / norm;
                let ddg = -k * sech2 * (s + 2.0 * k * c * c * th) / norm;
                (
                    center + e1 * (a * c) + e2 * (b * g),
                    e1 * (-a * s) + e2 * (b * dg),
                    e1 * (-a * c) + e2 * (b * ddg),
                )
            }
            Curve::Sinusoid {
                origin,
                advance,
                amplitude,
            } => (
                origin + advance * phi + amplitude * s,
                advance + amplitude * c,
                -amplitude * s,
            ),
        }
    }

    fn validate(&self) -> Result<(), MmError> {
        let axes = |e1: &Vector3<f64>, e2: &Vector3<f64>| -> Result<(), MmError> {
            check_finite("curve.e1", e1.as_slice())?;
            check_finite("curve.e2", e2.as_slice())?;
            if (e1.norm() - 1.0).abs() < 1e-9
                && (e2.norm() - 1.0).abs() < 1e-9
                && e1.dot(e2).abs() < 1e-9
            {
                Ok(())
            } else {
                Err(MmError::InvalidParameter {
                    name: "curve.e1/e2",
                    value: e1.dot(e2),
                    reason: "must be orthonormal",
                })
            }
        };
        match self {
            Curve::Circle {
                center,
                radius,
                e1,
                e2,
            } => {
                check_finite("circle.center", center.as_slice())?;
                check_positive("circle.radius", *radius)?;
                axes(e1, e2)
            }
            Curve::FlattenedEllipse {
                center,
                a,
                b,
                flatness,
                e1,
                e2,
            } => {
                check_finite("ellipse.center", center.as_slice())?;
                check_positive("ellipse.a", *a)?;
                check_positive("ellipse.b", *b)?;
                check_positive("ellipse.flatness", *flatness)?;
                axes(e1, e2)
            }
            Curve::Sinusoid {
                origin,
                advance,
                amplitude,
            } => {
                check_finite("sinusoid.origin", origin.as_slice())?;
                check_finite("sinusoid.advance", advance.as_slice())?;
                check_finite("sinusoid.amplitude", amplitude.as_slice())
            }
        }
    }
}

/// A [`Curve`] traversed with a [`PhaseTiming`], for `duration` s (then at rest at the
/// phase reached, with zero velocity: the stop is abrupt, so give a duration only to cut
/// a run short; `None` runs forever).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodic {
    curve: Curve,
    timing: PhaseTiming,
    duration: Option<f64>,
    /// `curve.ellipse_norm()`, computed once.
    norm: f64,
}

impl Periodic {
    /// The curve traversed with `timing`.
    ///
    /// # Errors
    /// `InvalidParameter` / `NonFinite` for a bad curve, a non-finite phase rate, a
    /// negative ramp or a non-positive duration.
    pub fn new(curve: Curve, timing: PhaseTiming, duration: Option<f64>) -> Result<Self, MmError> {
        curve.validate()?;
        check_finite("timing", &[timing.phi0, timing.omega])?;
        check_non_negative("timing.ramp", timing.ramp)?;
        if let Some(d) = duration {
            check_positive("duration", d)?;
        }
        Ok(Self {
            curve,
            timing,
            duration,
            norm: curve.ellipse_norm(),
        })
    }

    /// The curve.
    pub fn curve(&self) -> &Curve {
        &self.curve
    }
}

impl Trajectory for Periodic {
    fn sample(&self, t: f64) -> Result<TaskReference, MmError> {
        check_time(t)?;
        if let Some(d) = self.duration {
            if t > d {
                let (phi, _, _) = self.timing.phase(d);
                return Ok(TaskReference::at_rest(
                    self.curve.eval_with(phi, self.norm).0,
                ));
            }
        }
        let (phi, w, dw) = self.timing.phase(t);
        let (p, dp, ddp) = self.curve.eval_with(phi, self.norm);
        Ok(TaskReference {
            p,
            v: dp * w,
            a: ddp * (w * w) + dp * dw,
        })
    }

    fn duration(&self) -> Option<f64> {
        self.duration
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::check_derivatives;
    use super::*;
    use crate::test_util::assert_close;

    fn timing() -> PhaseTiming {
        PhaseTiming {
            phi0: -std::f64::consts::FRAC_PI_2,
            omega: 0.8,
            ramp: 2.0,
        }
    }

    #[test]
    fn circle_keeps_its_radius_and_starts_at_rest() {
        let c = Vector3::new(10.0, 1.0, 0.0);
        let curve = Curve::Circle {
            center: c,
            radius: 1.5,
            e1: Vector3::x(),
            e2: Vector3::y(),
        };
        let traj = Periodic::new(curve, timing(), None).unwrap();
        let r0 = traj.sample(0.0).unwrap();
        assert_close!(r0.p, c + Vector3::new(0.0, -1.5, 0.0), epsilon = 1e-12);
        assert_eq!(r0.v, Vector3::zeros());
        for k in 0..50 {
            let r = traj.sample(0.3 * k as f64).unwrap();
            assert_close!((r.p - c).norm(), 1.5, epsilon = 1e-12);
        }
        check_derivatives(&traj, 0.0, 15.0, 300, 1e-5);
    }

    #[test]
    fn flattened_ellipse_has_straight_sides_and_smooth_derivatives() {
        let curve = Curve::FlattenedEllipse {
            center: Vector3::new(10.0, 1.5, 0.0),
            a: 1.0,
            b: 1.0,
            flatness: 3.0,
            e1: Vector3::x(),
            e2: Vector3::y(),
        };
        // Extremes on the e2 axis at ±b.
        let (top, _, _) = curve.eval(std::f64::consts::FRAC_PI_2);
        assert_close!(top, Vector3::new(10.0, 2.5, 0.0), epsilon = 1e-12);
        // Over the middle third of the bottom side (φ = −π/2 ± π/6), y stays within 1 % of b
        // of the side: nearly straight, unlike the plain ellipse (13 % there).
        for k in 0..=20 {
            let phi = -std::f64::consts::FRAC_PI_2
                + (k as f64 / 20.0 - 0.5) * std::f64::consts::FRAC_PI_3;
            let (p, _, _) = curve.eval(phi);
            assert!((p.y - 0.5).abs() < 0.01, "phi {phi}: y {}", p.y);
        }
        let traj = Periodic::new(curve, timing(), Some(30.0)).unwrap();
        check_derivatives(&traj, 0.0, 20.0, 400, 1e-5);
    }

    #[test]
    fn sinusoid_advances_one_wavelength_per_period() {
        let curve = Curve::Sinusoid {
            origin: Vector3::new(5.0, 1.0, 0.0),
            advance: Vector3::new(0.5, 0.0, 0.0),
            amplitude: Vector3::new(0.0, 0.6, 0.0),
        };
        let t = PhaseTiming {
            phi0: 0.0,
            omega: 1.0,
            ramp: 0.0,
        };
        let traj = Periodic::new(curve, t, None).unwrap();
        let p0 = traj.sample(0.0).unwrap().p;
        let p1 = traj.sample(std::f64::consts::TAU).unwrap().p;
        assert_close!(
            p1 - p0,
            Vector3::new(0.5 * std::f64::consts::TAU, 0.0, 0.0),
            epsilon = 1e-12
        );
        check_derivatives(&traj, 0.0, 12.0, 300, 1e-5);
    }

    #[test]
    fn bad_curves_are_rejected() {
        let bad_axes = Curve::Circle {
            center: Vector3::zeros(),
            radius: 1.0,
            e1: Vector3::x(),
            e2: Vector3::x(),
        };
        assert!(Periodic::new(bad_axes, timing(), None).is_err());
        let neg = Curve::FlattenedEllipse {
            center: Vector3::zeros(),
            a: 1.0,
            b: 1.0,
            flatness: 0.0,
            e1: Vector3::x(),
            e2: Vector3::y(),
        };
        assert!(Periodic::new(neg, timing(), None).is_err());
        let ok = Curve::Circle {
            center: Vector3::zeros(),
            radius: 1.0,
            e1: Vector3::x(),
            e2: Vector3::y(),
        };
        let bad_t = PhaseTiming {
            ramp: -1.0,
            ..timing()
        };
        assert!(Periodic::new(ok, bad_t, None).is_err());
        assert!(Periodic::new(ok, timing(), Some(0.0)).is_err());
    }
}
