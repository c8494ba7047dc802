//! The environment: compliant planar walls (soft-contact method, thesis §3.1.3).
#![allow(non_snake_case)]
//!
//! A wall is a half-space bounded by a plane through `point` (m, in W) with unit
//! `normal` pointing **into** the wall (the penetration direction). The end-effector
//! origin E at `p_WE` penetrates the wall by `depth = (p_WE − point) · normal` and the
//! wall reacts, Eq. (3.12):
//!
//! ```text
//! f_WE = (k_s · depth + k_d · depth_rate) · normal    while depth > 0, else 0
//! depth_rate = ṗ_WE · normal
//! ```
//!
//! `f_WE` is the force the end-effector exerts **on the wall** (project convention,
//! positive along the penetration direction); the wall pushes the robot with `−f_WE`.
//! The thesis writes `k_s = −1000 N/m`: the sign is a convention slip (docs/thesis.md),
//! the stiffness here is positive. Its default damping is `k_d = 0` and there is no
//! friction along the wall. With `k_d > 0` the magnitude is clamped at zero, so a
//! fast-retracting end-effector is never pulled into the wall (a wall cannot pull);
//! with `k_d = 0` this is exactly Eq. (3.12).
//!
//! Real-time safe: yes ([`Environment::contact`] does not allocate).

use mm_core::na::Vector3;
use mm_core::validate::{check_finite, check_non_negative};
use mm_core::MmError;

/// Default wall stiffness of the thesis, N/m (§3.1.3).
pub const DEFAULT_STIFFNESS: f64 = 1000.0;

/// One compliant planar wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    point: Vector3<f64>,
    normal: Vector3<f64>,
    k_s: f64,
    k_d: f64,
}

impl Wall {
    /// A wall through `point` (m, in W) whose penetration direction is `normal`
    /// (normalised here; any non-zero vector), stiffness `k_s` (N/m, > 0) and damping
    /// `k_d` (N·s/m, ≥ 0).
    ///
    /// # Errors
    /// `NonFinite` for NaN/inf input, `InvalidParameter` for a zero normal, `k_s ≤ 0`
    /// or `k_d < 0`.
    pub fn new(
        point: Vector3<f64>,
        normal: Vector3<f64>,
        k_s: f64,
        k_d: f64,
    ) -> Result<Self, MmError> {
        check_finite("wall.point", point.as_slice())?;
        check_finite("wall.normal", normal.as_slice())?;
        // Scale by the largest component first: |n| of e.g. (1e200, 1e200, 0) overflows.
        let scale = normal.amax();
        if scale < 1e-12 {
            return Err(MmError::InvalidParameter {
                name: "wall.normal",
                value: scale,
                reason: "must be a non-zero vector",
            });
        }
        let unit = (normal / scale).normalize();
        mm_core::validate::check_positive("wall.k_s", k_s)?;
        check_non_negative("wall.k_d", k_d)?;
        Ok(Self {
            point,
            normal: unit,
            k_s,
            k_d,
        })
    }

    /// A wall at `x = x0` (or `y`, `z` for `axis` 1, 2) entered from below
    /// (`normal = +e_axis`) or from above (`from_below = false`, `normal = −e_axis`),
    /// with the thesis' stiffness 1000 N/m and no damping.
    ///
    /// # Errors
    /// As [`Wall::new`]; `InvalidParameter` for `axis > 2`.
    pub fn axis_aligned(axis: usize, x0: f64, from_below: bool) -> Result<Self, MmError> {
        if axis > 2 {
            return Err(MmError::InvalidParameter {
                name: "wall.axis",
                value: axis as f64,
                reason: "must be 0 (x), 1 (y) or 2 (z)",
            });
        }
        let mut point = Vector3::zeros();
        point[axis] = x0;
        let mut normal = Vector3::zeros();
        normal[axis] = if from_below { 1.0 } else { -1.0 };
        Self::new(point, normal, DEFAULT_STIFFNESS, 0.0)
    }

    /// A point on the wall's surface, m, in W.
    pub fn point(&self) -> Vector3<f64> {
        self.point
    }

    /// Unit penetration direction, in W.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Stiffness k_s, N/m.
    pub fn stiffness(&self) -> f64 {
        self.k_s
    }

    /// Damping k_d, N·s/m.
    pub fn damping(&self) -> f64 {
        self.k_d
    }

    /// Signed penetration depth of `p_WE` (m); positive inside the wall.
    pub fn depth(&self, p_WE: &Vector3<f64>) -> f64 {
        (p_WE - self.point).dot(&self.normal)
    }

    /// The force f_WE (N, in W) the end-effector at `p_WE` with velocity `v_WE` (m/s)
    /// exerts on this wall, Eq. (3.12).
    #[allow(non_snake_case)]
    pub fn force(&self, p_WE: &Vector3<f64>, v_WE: &Vector3<f64>) -> Vector3<f64> {
        let depth = self.depth(p_WE);
        if depth <= 0.0 {
            return Vector3::zeros();
        }
        let magnitude = (self.k_s * depth + self.k_d * v_WE.dot(&self.normal)).max(0.0);
        self.normal * magnitude
    }
}

/// What the environment does to the end-effector at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactSample {
    /// Total force f_WE the end-effector exerts on all walls, N, in W.
    pub f_WE: Vector3<f64>,
    /// Largest penetration depth over all walls, m (0 when free).
    pub max_depth: f64,
    /// Number of walls penetrated.
    pub active: usize,
}

/// A set of walls; their forces add up.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Environment {
    walls: Vec<Wall>,
}

impl Environment {
    /// An environment made of `walls` (may be empty: free space).
    pub fn new(walls: Vec<Wall>) -> Self {
        Self { walls }
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The contact force and penetration of the end-effector at `p_WE` (m) moving with
    /// `v_WE` (m/s), both in W. Real-time safe.
    #[allow(non_snake_case)]
    pub fn contact(&self, p_WE: &Vector3<f64>, v_WE: &Vector3<f64>) -> ContactSample {
        let mut out = ContactSample::default();
        for w in &self.walls {
            let d = w.depth(p_WE);
            if d > 0.0 {
                out.active += 1;
                out.max_depth = out.max_depth.max(d);
                out.f_WE += w.force(p_WE, v_WE);
            }
        }
        out
    }
}

#[cfg(test)]
#[allow(non_snake_case)]
mod tests {
    use super::*;
    use crate::test_util::assert_close;

    #[test]
    fn no_force_outside_the_wall_and_spring_force_inside() {
        let w = Wall::axis_aligned(0, 12.0, true).unwrap();
        let v = Vector3::zeros();
        assert_eq!(
            w.force(&Vector3::new(11.99, 3.0, 0.0), &v),
            Vector3::zeros()
        );
        assert_eq!(w.force(&Vector3::new(12.0, 3.0, 0.0), &v), Vector3::zeros());
        let f = w.force(&Vector3::new(12.01, 3.0, 0.0), &v);
        // 1000 N/m · 0.01 m = 10 N along +x (the EE pushes the wall forward).
        assert_close!(f, Vector3::new(10.0, 0.0, 0.0), epsilon = 1e-9);
    }

    #[test]
    fn force_is_along_the_normal_for_any_orientation_and_linear_in_depth() {
        let n = Vector3::new(1.0, -2.0, 0.5);
        let w = Wall::new(Vector3::new(1.0, 1.0, 1.0), n, 500.0, 0.0).unwrap();
        let un = n.normalize();
        let p = Vector3::new(1.0, 1.0, 1.0) + un * 0.02 + Vector3::new(2.0, 1.0, 0.0);
        let p_on = p - un * w.depth(&p);
        let f = w.force(&p, &Vector3::zeros());
        assert_close!(f.cross(&un).norm(), 0.0, epsilon = 1e-12);
        assert_close!(f.dot(&un), 500.0 * w.depth(&p), epsilon = 1e-9);
        assert_close!(w.depth(&p_on), 0.0, epsilon = 1e-12);
        // Twice as deep: twice the force.
        let p2 = p_on + un * 2.0 * w.depth(&p);
        assert_close!(w.force(&p2, &Vector3::zeros()), 2.0 * f, epsilon = 1e-9);
    }

    #[test]
    fn damping_adds_along_penetration_rate_and_never_pulls() {
        let w = Wall::new(
            Vector3::new(0.0, 0.75, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
            1000.0,
            50.0,
        )
        .unwrap();
        // 1 cm below y = 0.75, moving further down at 0.1 m/s: 10 N + 5 N along −y.
        let p = Vector3::new(3.0, 0.74, 0.0);
        let f_in = w.force(&p, &Vector3::new(0.0, -0.1, 0.0));
        assert_close!(f_in, Vector3::new(0.0, -15.0, 0.0), epsilon = 1e-9);
        // Retracting at 1 m/s: spring 10 N minus damper 50 N clamps at zero.
        let f_out = w.force(&p, &Vector3::new(0.0, 1.0, 0.0));
        assert_eq!(f_out, Vector3::zeros());
    }

    #[test]
    fn forces_of_several_walls_add_and_depth_is_the_largest() {
        let env = Environment::new(vec![
            Wall::axis_aligned(0, 10.75, true).unwrap(),
            Wall::axis_aligned(1, 0.75, false).unwrap(),
        ]);
        let c = env.contact(&Vector3::new(10.77, 0.74, 0.0), &Vector3::zeros());
        assert_eq!(c.active, 2);
        assert_close!(c.max_depth, 0.02, epsilon = 1e-12);
        assert_close!(c.f_WE, Vector3::new(20.0, -10.0, 0.0), epsilon = 1e-9);
        let free = env.contact(&Vector3::new(10.0, 1.0, 0.0), &Vector3::zeros());
        assert_eq!(free, ContactSample::default());
    }

    #[test]
    fn invalid_walls_are_rejected() {
        let z = Vector3::zeros();
        let x = Vector3::x();
        assert!(matches!(
            Wall::new(z, z, 1000.0, 0.0),
            Err(MmError::InvalidParameter {
                name: "wall.normal",
                ..
            })
        ));
        assert!(Wall::new(z, x, 0.0, 0.0).is_err());
        assert!(Wall::new(z, x, 1000.0, -1.0).is_err());
        assert!(Wall::new(Vector3::new(f64::NAN, 0.0, 0.0), x, 1000.0, 0.0).is_err());
        assert!(Wall::axis_aligned(3, 0.0, true).is_err());
    }
}
