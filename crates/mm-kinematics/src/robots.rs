//! Built-in URDF robots (the files in `crates/mm-kinematics/models/`, compiled in with
//! `include_str!` and loaded by the same parser as user files).
//!
//! * [`ur10()`]: the fixed-base UR10 (6 DoF, EE frame `tool0`), published kinematics and
//!   inertials (standard DH d = 0.1273, a2 = −0.612, a3 = −0.5723, d4 = 0.163941,
//!   d5 = 0.1157, d6 = 0.0922 m as published by Universal Robots; the values are in
//!   `models/ur10.urdf`).
//! * [`ridgeback_ur10()`]: the UR10 on a Ridgeback omnidirectional base (9 DoF,
//!   `q = [x_b, y_b, θ, q1 … q6]`), arm base at (0.27, 0.01, 0.653) m in the base frame,
//!   base mass 135 kg (documented default), EE frame `tool0`.

use crate::tree::Model;

/// URDF text of the fixed-base UR10.
pub const UR10_URDF: &str = include_str!("../models/ur10.urdf");

/// URDF text of the UR10 on the Ridgeback base.
pub const RIDGEBACK_UR10_URDF: &str = include_str!("../models/ridgeback_ur10.urdf");

/// The fixed-base UR10: 6 revolute joints, default EE `tool0`.
///
/// Never panics: the built-in text is valid (checked by this crate's tests).
pub fn ur10() -> Model {
    Model::from_urdf_str(UR10_URDF, "models/ur10.urdf").expect("built-in ur10.urdf is valid")
}

/// The 9-DoF UR10 on a Ridgeback base: prismatic x, prismatic y, continuous yaw, then the
/// UR10; default EE `tool0`.
///
/// Never panics: the built-in text is valid (checked by this crate's tests).
pub fn ridgeback_ur10() -> Model {
    Model::from_urdf_str(RIDGEBACK_UR10_URDF, "models/ridgeback_ur10.urdf")
        .expect("built-in ridgeback_ur10.urdf is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_robots_load_with_documented_sizes_and_ee() {
        let m = ur10();
        assert_eq!((m.nq(), m.nv()), (6, 6));
        assert_eq!(m.frame(m.default_ee().unwrap()).name(), "tool0");
        let m = ridgeback_ur10();
        assert_eq!((m.nq(), m.nv()), (9, 9));
        let names: Vec<&str> = m.joint_names().collect();
        assert_eq!(
            names,
            [
                "base_x_joint",
                "base_y_joint",
                "base_theta_joint",
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint"
            ]
        );
        assert_eq!(m.frame(m.default_ee().unwrap()).name(), "tool0");
        // base 135 kg + arm (4 + 7.778 + 12.93 + 3.87 + 1.96 + 1.96 + 0.202)
        assert!((m.total_mass() - (135.0 + 32.7)).abs() <= 1e-9);
    }
}
