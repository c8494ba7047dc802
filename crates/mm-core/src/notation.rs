//! Frame-explicit notation, defined once for the whole project.
//!
//! Every spatial quantity is named `<kind>_<frame of expression><point or body>`,
//! in the style of Drake's monogram notation:
//!
//! | name    | meaning                                                              | size  |
//! |---------|----------------------------------------------------------------------|-------|
//! | `p_WE`  | position of the end-effector origin E, expressed in the world W, m     | 3     |
//! | `p_AE`  | position of E relative to the arm base A, in the arm frame, m         | 3     |
//! | `p_WB`  | position of the mobile base origin B in W, m                           | 3     |
//! | `p_WA`  | position of the arm base A in W, m                                     | 3     |
//! | `R_WE`  | orientation of E in W (columns: E's axes in W)                         | 3×3   |
//! | `R_WB`  | orientation of the base in W (a rotation by θ about z_W)               | 3×3   |
//! | `X_WE`  | pose (rigid transform) of E in W: `p_W = X_WE · p_E`                   | SE(3) |
//! | `J_WE`  | Jacobian of E: rows 0-2 ṗ_WE, rows 3-5 ω_WE, both in W               | 6×nv  |
//! | `dJ_v`  | `J̇_WE(q, v) v`: E's classical acceleration when `a = 0`, in W           | 6     |
//! | `f_WE`  | force E exerts on the environment, in W, N                             | 3     |
//!
//! Joint-space symbols: `q` configuration (len `nq`), `v` = q̇ (len `nv`),
//! `a` = q̈, `tau` generalised forces (N·m for revolute, N for prismatic joints).
//!
//! The base pose of a mobile base is written `(x_b, y_b, θ)`: position of B in W, m,
//! and heading θ about z_W, rad. In the planar model (thesis §3.1) the robot moves
//! in the vertical x-y plane of W; its base has only `x_b`.
//!
//! Redundancy parameters (thesis §3.2): `ρ1` horizontal distance from the arm base to
//! E, m; `ρ2` direction of that distance relative to the base heading, rad;
//! `ρ3 = ρ2 + θ` the same direction in W, rad. The planar model has one `ρ`.

/// The frames the project refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Frame {
    /// W: the inertial world frame; z up in the spatial model, y up in the planar model.
    World,
    /// B: the mobile base frame, origin at the base reference point, x forward.
    Base,
    /// A: the arm base frame (the arm's mounting point on the base), axes parallel to B.
    Arm,
    /// E: the end-effector (tool) frame.
    EndEffector,
}

impl Frame {
    /// The one-letter symbol used in names such as `p_WE`.
    pub const fn symbol(self) -> char {
        match self {
            Frame::World => 'W',
            Frame::Base => 'B',
            Frame::Arm => 'A',
            Frame::EndEffector => 'E',
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Frame;

    #[test]
    fn frame_symbols_are_distinct_letters() {
        let s: Vec<char> = [Frame::World, Frame::Base, Frame::Arm, Frame::EndEffector]
            .iter()
            .map(|f| f.symbol())
            .collect();
        assert_eq!(s, vec!['W', 'B', 'A', 'E']);
    }
}
