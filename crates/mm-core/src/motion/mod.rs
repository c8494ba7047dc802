//! Motion controllers: track a [`crate::Split`] on any model that provides
//! [`crate::task::SplitKinematics`].
//!
//! * [`InverseDynamicsController`]: task-space inverse dynamics, thesis Eq. (4.8), (2.11),
//!   (4.2) — commands joint torques.
//! * [`InverseKinematicsController`]: closed-loop inverse kinematics with velocity and
//!   acceleration limits, the variant the thesis ran on the real robot (§6, Fig. 6.2) —
//!   commands joint positions and velocities.
//! * [`JointPdController`]: joint-space PD on inverse dynamics, thesis Eq. (2.20), (2.18):
//!   joint targets from the split by Newton steps on the split task — commands joint
//!   torques.
//!
//! All solve the square split-task system `J_task x = b` with
//! `J_task = [[J_A (arm rows)], [base unit rows]]`, falling back to damped least squares
//! near singular arm configurations (reported by `status()`).

mod inverse_dynamics;
mod inverse_kinematics;
mod joint_pd;
mod task_system;

pub use inverse_dynamics::{IdGains, InverseDynamicsController};
pub use inverse_kinematics::{IkLimits, InverseKinematicsController};
pub use joint_pd::{JointPdController, JointPdGains, JointTargetStatus};
pub use task_system::SolveStatus;

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    if a > -PI && a <= PI {
        // Already in range (the remainder below would return it unchanged).
        return a;
    }
    let mut r = a % (2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    } else if r <= -PI {
        r += 2.0 * PI;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::wrap_angle;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_angle(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
    }
}
