//! Smooth timing laws: the minimum-jerk profile and a phase with a smooth start.

/// The minimum-jerk (quintic) profile `s(u) = 10u³ − 15u⁴ + 6u⁵` on `u ∈ [0, 1]` and its
/// derivatives with respect to time for a motion of duration `duration` (s).
///
/// Returns `(s, ds/dt, d²s/dt²)`; `s` runs from 0 to 1 with zero velocity and
/// acceleration at both ends; `u` outside `[0, 1]` is clamped (rest).
pub fn min_jerk(t: f64, duration: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if t >= duration {
        return (1.0, 0.0, 0.0);
    }
    let u = t / duration;
    let u2 = u * u;
    let u3 = u2 * u;
    let s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
    let ds = 30.0 * u2 * (1.0 - 2.0 * u + u2) / duration;
    let dds = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (duration * duration);
    (s, ds, dds)
}

/// A phase φ(t) (rad) that starts at `phi0` at rest and whose rate rises smoothly to
/// `omega` (rad/s) over `ramp` s, with the quintic smooth step
/// `σ(u) = 6u⁵ − 15u⁴ + 10u³`: `φ̇ = ω σ(t / ramp)`. φ, φ̇ and φ̈ are continuous.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseTiming {
    /// Phase at t ≤ 0, rad.
    pub phi0: f64,
    /// Steady phase rate, rad/s.
    pub omega: f64,
    /// Duration of the smooth start, s (0: start at full rate).
    pub ramp: f64,
}

impl PhaseTiming {
    /// `(φ, φ̇, φ̈)` at time `t` (s).
    pub fn phase(&self, t: f64) -> (f64, f64, f64) {
        let w = self.omega;
        if t <= 0.0 {
            // Without a ramp the phase runs at full rate through t = 0.
            return if self.ramp > 0.0 {
                (self.phi0, 0.0, 0.0)
            } else {
                (self.phi0 + w * t, w, 0.0)
            };
        }
        if t < self.ramp {
            let r = self.ramp;
            let u = t / r;
            let u2 = u * u;
            let u3 = u2 * u;
            // ∫σ = u⁶ − 3u⁵ + 2.5u⁴
            let integral = u3 * u * (u2 - 3.0 * u + 2.5);
            let sigma = u3 * (6.0 * u2 - 15.0 * u + 10.0);
            let dsigma = 30.0 * u2 * (u2 - 2.0 * u + 1.0);
            (self.phi0 + w * r * integral, w * sigma, w * dsigma / r)
        } else {
            (self.phi0 + w * (0.5 * self.ramp + (t - self.ramp)), w, 0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::assert_close;

    #[test]
    fn min_jerk_runs_rest_to_rest_and_derivatives_match_finite_differences() {
        let d = 2.0;
        assert_eq!(min_jerk(0.0, d), (0.0, 0.0, 0.0));
        assert_eq!(min_jerk(d, d), (1.0, 0.0, 0.0));
        let (s, ds, _) = min_jerk(1.0, d);
        assert_close!(s, 0.5, epsilon = 1e-15);
        // Peak rate of a minimum-jerk profile: 15/8 / duration.
        assert_close!(ds, 1.875 / d, epsilon = 1e-12);
        let h = 1e-6;
        for k in 1..40 {
            let t = d * k as f64 / 40.0;
            let (_, ds, dds) = min_jerk(t, d);
            let fd_s = (min_jerk(t + h, d).0 - min_jerk(t - h, d).0) / (2.0 * h);
            let fd_ds = (min_jerk(t + h, d).1 - min_jerk(t - h, d).1) / (2.0 * h);
            assert_close!(ds, fd_s, epsilon = 1e-8);
            assert_close!(dds, fd_ds, epsilon = 1e-7);
        }
    }

    #[test]
    fn phase_rate_rises_smoothly_to_omega_and_matches_finite_differences() {
        let p = PhaseTiming {
            phi0: 0.3,
            omega: 2.0,
            ramp: 1.5,
        };
        assert_eq!(p.phase(-1.0), (0.3, 0.0, 0.0));
        let (_, w_end, a_end) = p.phase(1.5);
        assert_close!(w_end, 2.0, epsilon = 1e-12);
        assert_close!(a_end, 0.0, epsilon = 1e-12);
        // Continuity at the end of the ramp.
        let before = p.phase(1.5 - 1e-9);
        let after = p.phase(1.5 + 1e-9);
        assert_close!(before.0, after.0, epsilon = 1e-8);
        assert_close!(before.1, after.1, epsilon = 1e-7);
        assert_close!(before.2, after.2, epsilon = 1e-6);
        let h = 1e-6;
        for k in 1..60 {
            let t = 3.0 * k as f64 / 60.0;
            let (_, w, a) = p.phase(t);
            assert_close!(
                w,
                (p.phase(t + h).0 - p.phase(t - h).0) / (2.0 * h),
                epsilon = 1e-7
            );
            assert_close!(
                a,
                (p.phase(t + h).1 - p.phase(t - h).1) / (2.0 * h),
                epsilon = 1e-6
            );
        }
    }
}
