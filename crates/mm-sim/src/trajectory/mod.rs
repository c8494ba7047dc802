//! End-effector reference trajectories in the world frame W.
//!
//! Every trajectory implements [`Trajectory`]: `sample(t)` returns the position
//! `p_WE` (m), velocity (m/s) and acceleration (m/s²) of the reference, continuous in
//! all three (C² timing everywhere):
//!
//! * [`Path`]: lines and circular arcs, each timed with a minimum-jerk profile
//!   (rest-to-rest), e.g. a polyline through waypoints ([`Path::polyline`]), the
//!   letters "DSL" of Fig. 5.10 ([`letters::dsl`]) or waypoints from a CSV file
//!   ([`csv::waypoints_from_csv`]);
//! * [`Periodic`]: a closed or repeating [`Curve`] (circle, the flattened ellipse of
//!   Fig. 5.11, a sinusoid for Fig. 5.14 / Fig. 6.3) traversed with a phase whose rate
//!   ramps up smoothly from rest ([`PhaseTiming`]).
//!
//! Before `t = 0` a trajectory rests at its start, after its duration at its end.
//! Sampling is allocation-free.

pub mod csv;
pub mod curve;
pub mod letters;
pub mod path;
pub mod timing;

pub use curve::{Curve, Periodic};
pub use path::{Path, Segment};
pub use timing::{min_jerk, PhaseTiming};

use mm_core::{MmError, TaskReference};

/// A reference for the end-effector position p_WE in W, with its first two derivatives.
pub trait Trajectory: std::fmt::Debug + Send + Sync {
    /// The reference at time `t` (s).
    ///
    /// # Errors
    /// `NonFinite` if `t` is NaN/inf.
    fn sample(&self, t: f64) -> Result<TaskReference, MmError>;

    /// The time (s) after which the reference rests, or `None` if it never ends.
    fn duration(&self) -> Option<f64>;
}

pub(crate) fn check_time(t: f64) -> Result<(), MmError> {
    mm_core::validate::check_finite("t", &[t])
}

#[cfg(test)]
pub(crate) mod testing {
    //! Finite-difference checks shared by the trajectory tests (tests only).
    use super::Trajectory;

    /// Largest violation of v = dp/dt and a = dv/dt by central differences over
    /// `[t0, t1]`, relative to `scale`; and the largest jump of p, v, a across
    /// `joins` (times where segments meet).
    pub fn check_derivatives(traj: &dyn Trajectory, t0: f64, t1: f64, n: usize, tol: f64) {
        let h = 1e-6;
        for k in 0..=n {
            let t = t0 + (t1 - t0) * k as f64 / n as f64;
            let r = traj.sample(t).unwrap();
            let rp = traj.sample(t + h).unwrap();
            let rm = traj.sample(t - h).unwrap();
            let v_fd = (rp.p - rm.p) / (2.0 * h);
            let a_fd = (rp.v - rm.v) / (2.0 * h);
            let scale_v = 1.0 + r.v.norm();
            let scale_a = 1.0 + r.a.norm();
            assert!(
                (v_fd - r.v).norm() < tol * scale_v,
                "t = {t}: v = {:?}, FD {:?}",
                r.v,
                v_fd
            );
            assert!(
                (a_fd - r.a).norm() < tol * scale_a,
                "t = {t}: a = {:?}, FD {:?}",
                r.a,
                a_fd
            );
        }
    }

    /// Asserts p, v, a are continuous at each time in `joins`.
    pub fn check_continuity(traj: &dyn Trajectory, joins: &[f64], tol: f64) {
        let e = 1e-9;
        for &t in joins {
            let a = traj.sample(t - e).unwrap();
            let b = traj.sample(t + e).unwrap();
            assert!((a.p - b.p).norm() < tol, "p jumps at {t}");
            assert!((a.v - b.v).norm() < tol, "v jumps at {t}");
            assert!(
                (a.a - b.a).norm() < 1e3 * tol,
                "a jumps at {t}: {:?} vs {:?}",
                a.a,
                b.a
            );
        }
    }
}
