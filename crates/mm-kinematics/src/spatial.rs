//! The thesis' spatial 6-DoF mobile manipulator (§3.2.1): the first three joints of a UR10
//! on an omnidirectional base.
//!
//! # Coordinates and frames
//! * `q = [q1, q2, q3, x_b, y_b, θ]` (arm first, then base, as the thesis' `q = [q_a, q_b]`):
//!   shoulder pan q1 (rad, about z, from the base heading), shoulder lift q2 (rad, elevation
//!   of the upper arm above the horizontal), elbow q3 (rad, of the forearm relative to the
//!   upper arm, positive = further up), base position `(x_b, y_b)` (m) and heading θ (rad)
//!   in W. z_W is up, the ground plane is z_W = 0; gravity along −z_W.
//! * The base frame B is at `(x_b, y_b, 0)`, rotated by θ about z_W.
//! * The arm base frame A has the axes of B and its origin on the ground plane below the
//!   arm's mounting point, `p_WA = (x_b + d cos θ, y_b + d sin θ, 0)` (Eq. 3.15's x_a, y_a).
//!   With this choice the arm FK is Eq. (3.13) verbatim: the shoulder is at height `l1`
//!   above A.
//! * E is the end of link 3 (the wrist centre of the UR10; the wrist joints are fixed and
//!   not modelled, as in the thesis). Its x axis points along the forearm, its y axis is
//!   horizontal: `R_WE = R_z(θ + q1) · R_{−y}(q2 + q3)` (the joint axes of q2 and q3 are the
//!   −y axis of the shoulder frame, so that positive angles lift the arm).
//!
//! # q = 0 pose
//! The arm stretched horizontally forward along the base heading at the shoulder height:
//! `p_AE = (l2 + l3, 0, l1)`, `R_WE = R_z(θ)`.
//!
//! # Parameters (defaults: UR10 on a Clearpath Ridgeback, docs/thesis.md)
//! * `l1 = 0.1273 + 0.653 = 0.7803` m: the UR10's shoulder height above its base flange
//!   (DH d1) plus the height of the arm mount on the Ridgeback; i.e. the shoulder height above
//!   the ground.
//! * `l2 = 0.612` m (upper arm, DH |a2|), `l3 = 0.5723` m (forearm, DH |a3|).
//! * `d = 0.27` m: the mount offset along the base x axis (the thesis writes it along the
//!   heading, the same direction). The mount's lateral offset (0.01 m) and the UR10's lateral
//!   shoulder/elbow offsets (0.220941 − 0.1719 m) are ignored, as in the thesis.
//!
//! Relation to the UR10's own joint angles in the common URDF form (docs/thesis.md; at zero the
//! arm points along +x of its base, shoulder-lift and elbow axes along +y):
//! `q1 = shoulder_pan`, `q2 = −shoulder_lift`, `q3 = −elbow` (up to the ignored offsets).
//!
//! # Equations
//! * Eq. (3.13): `p_AE = (r cos q1, r sin q1, l1 + l2 sin q2 + l3 sin(q2+q3))` with the
//!   horizontal reach `r = l2 cos q2 + l3 cos(q2+q3)`.
//! * Eq. (3.14): the 3 × 3 arm Jacobian ∂p_AE/∂(q1, q2, q3).
//! * Eq. (3.15): `p_WE = p_WA + R_z(θ) p_AE`.
//!
//! Appendix A, Table A.2 prints α = 0 in every row, `a1 = l1` and an extra fixed 90° row;
//! read literally as a DH table it does not produce Eq. (3.13) (the shoulder-lift axis must
//! be horizontal, i.e. a twist of 90° after the pan joint, and l1 is a vertical offset `d1`).
//! We follow Eq. (3.13), which Appendix A.0.2 also gives as its result; its signs fix the
//! conventions above (positive q2, q3 raise the EE).
//!
//! Real-time safe: yes — fixed-size vectors and matrices only.
#![allow(non_snake_case)]

use crate::algebra::sin_cos;
use mm_core::validate::{check_finite, check_len, check_positive, check_vec};
use mm_core::{ArmTask, ArmTaskKind, BaseCoordinates, Kinematics, MmError, SplitKinematics};
use nalgebra::{
    DMatrix, Isometry3, Matrix3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6,
};

/// The same robot as a URDF tree (`models/spatial6.urdf`): base-first coordinates
/// `q_tree = [x_b, y_b, θ, q1, q2, q3]`, EE link `ee_link`, published UR10 and Ridgeback
/// inertials (see the file's header comment).
pub const SPATIAL6_URDF: &str = include_str!("../models/spatial6.urdf");

/// UR10 shoulder height above its base flange (standard DH d1), m.
pub const UR10_D1: f64 = 0.1273;
/// UR10 upper-arm length (standard DH |a2|), m.
pub const UR10_A2: f64 = 0.612;
/// UR10 forearm length (standard DH |a3|), m.
pub const UR10_A3: f64 = 0.5723;
/// Height of the arm mount above the ground on the Ridgeback, m (docs/thesis.md).
pub const RIDGEBACK_MOUNT_HEIGHT: f64 = 0.653;
/// Offset of the arm mount along the Ridgeback's x axis, m (docs/thesis.md).
pub const RIDGEBACK_MOUNT_X: f64 = 0.27;

/// Geometry of the spatial 6-DoF mobile manipulator (thesis §3.2.1, Fig. 3.6-3.7,
/// Table A.2). Immutable and validated; see the [module docs](self) for frames, defaults
/// and the q = 0 pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialModel {
    l1: f64,
    l2: f64,
    l3: f64,
    d: f64,
}

impl Default for SpatialModel {
    /// The UR10 on the Ridgeback: l1 = 0.1273 + 0.653 m, l2 = 0.612 m, l3 = 0.5723 m,
    /// d = 0.27 m.
    fn default() -> Self {
        Self {
            l1: UR10_D1 + RIDGEBACK_MOUNT_HEIGHT,
            l2: UR10_A2,
            l3: UR10_A3,
            d: RIDGEBACK_MOUNT_X,
        }
    }
}

fn check_finite_param(name: &'static str, value: f64) -> Result<(), MmError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MmError::InvalidParameter {
            name,
            value,
            reason: "must be finite",
        })
    }
}

impl SpatialModel {
    /// Number of coordinates (`nq = nv = 6`).
    pub const N: usize = 6;

    /// Number of position coordinates, 6 (inherent, so that calls are unambiguous when both
    /// [`Kinematics`] and [`SplitKinematics`] are in scope).
    pub fn nq(&self) -> usize {
        Self::N
    }

    /// Number of velocity coordinates, 6.
    pub fn nv(&self) -> usize {
        Self::N
    }

    /// A spatial model with shoulder height `l1` above the ground (m), upper arm `l2` (m),
    /// forearm `l3` (m) and mount offset `d` along the base x axis (m).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] unless `l1` is finite, `l2`, `l3` finite and > 0 and `d`
    /// finite (`l1` may be ≤ 0: a shoulder at or below the ground plane is geometry, not an
    /// error).
    pub fn new(l1: f64, l2: f64, l3: f64, d: f64) -> Result<Self, MmError> {
        check_finite_param("l1", l1)?;
        check_positive("l2", l2)?;
        check_positive("l3", l3)?;
        check_finite_param("d", d)?;
        Ok(Self { l1, l2, l3, d })
    }

    /// Shoulder height above the ground plane (and above A), m.
    pub fn l1(&self) -> f64 {
        self.l1
    }
    /// Upper-arm length, m.
    pub fn l2(&self) -> f64 {
        self.l2
    }
    /// Forearm length, m.
    pub fn l3(&self) -> f64 {
        self.l3
    }
    /// Mount offset along the base x axis, m.
    pub fn d(&self) -> f64 {
        self.d
    }
    /// Outer reach around the shoulder, `l2 + l3` (m).
    pub fn reach(&self) -> f64 {
        self.l2 + self.l3
    }
    /// Inner reach around the shoulder, `|l2 − l3|` (m).
    pub fn inner_reach(&self) -> f64 {
        (self.l2 - self.l3).abs()
    }
    /// Manipulability-optimal distance shoulder → EE, `sqrt(l2² + l3²)` (m): the elbow at
    /// ±90° (Eq. 4.5 applied to the vertical-plane 2-link arm).
    pub fn d_opt(&self) -> f64 {
        self.l2.hypot(self.l3)
    }

    /// Eq. (3.13): EE position in the arm frame A, m.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf angle.
    pub fn arm_fk(&self, q1: f64, q2: f64, q3: f64) -> Result<Vector3<f64>, MmError> {
        check_finite("q_arm", &[q1, q2, q3])?;
        Ok(self.arm_fk_unchecked(q1, q2, q3))
    }

    /// Eq. (3.14): the 3 × 3 arm Jacobian `∂p_AE/∂(q1, q2, q3)` (m/rad).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf angle.
    pub fn arm_jacobian(&self, q1: f64, q2: f64, q3: f64) -> Result<Matrix3<f64>, MmError> {
        check_finite("q_arm", &[q1, q2, q3])?;
        let (s1, c1) = sin_cos(q1);
        let (s2, c2) = sin_cos(q2);
        let (s23, c23) = sin_cos(q2 + q3);
        let r = self.l2 * c2 + self.l3 * c23;
        let zr = self.l2 * s2 + self.l3 * s23;
        Ok(Matrix3::new(
            -r * s1,
            -zr * c1,
            -self.l3 * s23 * c1,
            r * c1,
            -zr * s1,
            -self.l3 * s23 * s1,
            0.0,
            r,
            self.l3 * c23,
        ))
    }

    /// Manipulability of the arm, `|det J_arm| = l2 l3 |sin q3| |l2 cos q2 + l3 cos(q2+q3)|`
    /// (m³): zero at the elbow singularities (stretched/folded) and on the shoulder axis.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf angle.
    pub fn arm_manipulability(&self, q2: f64, q3: f64) -> Result<f64, MmError> {
        check_finite("q_arm", &[q2, q3])?;
        let r = self.l2 * q2.cos() + self.l3 * (q2 + q3).cos();
        Ok(self.l2 * self.l3 * q3.sin().abs() * r.abs())
    }

    /// Position of the arm base A in W, `(x_b + d cos θ, y_b + d sin θ, 0)` (m; Eq. 3.15).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf input.
    pub fn arm_base_W(&self, x_b: f64, y_b: f64, theta: f64) -> Result<Vector3<f64>, MmError> {
        check_finite("base_pose", &[x_b, y_b, theta])?;
        let (s, c) = sin_cos(theta);
        Ok(Vector3::new(x_b + self.d * c, y_b + self.d * s, 0.0))
    }

    /// Eq. (3.15): EE position in W (m).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` is NaN/inf.
    pub fn fk(&self, q: &[f64; 6]) -> Result<Vector3<f64>, MmError> {
        check_finite("q", q)?;
        Ok(self.fk_unchecked(q))
    }

    /// `J_WE` (6 × 6): rows 0-2 `∂p_WE/∂q`, rows 3-5 the angular velocity map, both in W.
    /// Columns in the order of `q`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` is NaN/inf.
    pub fn jacobian_W(&self, q: &[f64; 6]) -> Result<Matrix6<f64>, MmError> {
        check_finite("q", q)?;
        Ok(self.jacobian_unchecked(q))
    }

    /// `J̇_WE(q, v) v` (6): the EE's classical linear (m/s²) and angular (rad/s²)
    /// acceleration in W when q̈ = 0.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` or `v` is NaN/inf.
    pub fn jdot_v_W(&self, q: &[f64; 6], v: &[f64; 6]) -> Result<Vector6<f64>, MmError> {
        check_finite("q", q)?;
        check_finite("v", v)?;
        Ok(self.jdot_v_unchecked(q, v))
    }

    /// Orientation `R_WE = R_z(θ + q1) R_{−y}(q2 + q3)`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` is NaN/inf.
    pub fn ee_rotation(&self, q: &[f64; 6]) -> Result<UnitQuaternion<f64>, MmError> {
        check_finite("q", q)?;
        Ok(Self::rotation_unchecked(q))
    }

    pub(crate) fn arm_fk_unchecked(&self, q1: f64, q2: f64, q3: f64) -> Vector3<f64> {
        let (s1, c1) = sin_cos(q1);
        let (s2, c2) = sin_cos(q2);
        let (s23, c23) = sin_cos(q2 + q3);
        let r = self.l2 * c2 + self.l3 * c23;
        Vector3::new(r * c1, r * s1, self.l1 + self.l2 * s2 + self.l3 * s23)
    }

    pub(crate) fn fk_unchecked(&self, q: &[f64; 6]) -> Vector3<f64> {
        self.fk_at(&SpatialTrig::of(q), q)
    }

    /// Eq. (3.15) from the trigonometric terms of `q` (`q[3]`, `q[4]` give the base position).
    fn fk_at(&self, t: &SpatialTrig, q: &[f64; 6]) -> Vector3<f64> {
        let (st, ct, sp, cp, s2, c2, s23, c23) = t.parts();
        let r = self.l2 * c2 + self.l3 * c23;
        Vector3::new(
            q[3] + self.d * ct + r * cp,
            q[4] + self.d * st + r * sp,
            self.l1 + self.l2 * s2 + self.l3 * s23,
        )
    }

    fn rotation_unchecked(q: &[f64; 6]) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[5] + q[0])
            * UnitQuaternion::from_axis_angle(&-Vector3::y_axis(), q[1] + q[2])
    }

    fn jacobian_unchecked(&self, q: &[f64; 6]) -> Matrix6<f64> {
        self.jacobian_at(&SpatialTrig::of(q))
    }

    fn jacobian_at(&self, t: &SpatialTrig) -> Matrix6<f64> {
        let (st, ct, sp, cp, s2, c2, s23, c23) = t.parts();
        let r = self.l2 * c2 + self.l3 * c23;
        let zr = self.l2 * s2 + self.l3 * s23;
        let mut j = Matrix6::zeros();
        // q1: rotation of the horizontal reach about z.
        j[(0, 0)] = -r * sp;
        j[(1, 0)] = r * cp;
        j[(5, 0)] = 1.0;
        // q2: dr/dq2 = −zr, dz/dq2 = r; axis −y' = (sin ψ, −cos ψ, 0).
        j[(0, 1)] = -zr * cp;
        j[(1, 1)] = -zr * sp;
        j[(2, 1)] = r;
        j[(3, 1)] = sp;
        j[(4, 1)] = -cp;
        // q3.
        j[(0, 2)] = -self.l3 * s23 * cp;
        j[(1, 2)] = -self.l3 * s23 * sp;
        j[(2, 2)] = self.l3 * c23;
        j[(3, 2)] = sp;
        j[(4, 2)] = -cp;
        // x_b, y_b.
        j[(0, 3)] = 1.0;
        j[(1, 4)] = 1.0;
        // θ: rotates the mount offset and the reach about z.
        j[(0, 5)] = -self.d * st - r * sp;
        j[(1, 5)] = self.d * ct + r * cp;
        j[(5, 5)] = 1.0;
        j
    }

    fn jdot_v_unchecked(&self, q: &[f64; 6], v: &[f64; 6]) -> Vector6<f64> {
        self.jdot_v_at(&SpatialTrig::of(q), v)
    }

    fn jdot_v_at(&self, t: &SpatialTrig, v: &[f64; 6]) -> Vector6<f64> {
        let (st, ct, sp, cp, s2, c2, s23, c23) = t.parts();
        let r = self.l2 * c2 + self.l3 * c23;
        let w2 = v[1];
        let w23 = v[1] + v[2];
        let wpsi = v[5] + v[0];
        let wt = v[5];
        // Horizontal reach r and height z of the vertical-plane 2-link arm.
        let r_dot = -self.l2 * s2 * w2 - self.l3 * s23 * w23;
        let r_ddot = -self.l2 * c2 * w2 * w2 - self.l3 * c23 * w23 * w23;
        let z_ddot = -self.l2 * s2 * w2 * w2 - self.l3 * s23 * w23 * w23;
        // p = p_b + d u(θ) + r u(ψ) + z e_z, u(α) = (cos α, sin α, 0), u⊥ = (−sin α, cos α, 0):
        // p̈|_{q̈=0} = −d θ̇² u(θ) + (r̈ − r ψ̇²) u(ψ) + 2 ṙ ψ̇ u⊥(ψ) + z̈ e_z.
        let a_u = r_ddot - r * wpsi * wpsi;
        let a_perp = 2.0 * r_dot * wpsi;
        let ax = -self.d * wt * wt * ct + a_u * cp - a_perp * sp;
        let ay = -self.d * wt * wt * st + a_u * sp + a_perp * cp;
        // ω = ψ̇ e_z + (q̇2 + q̇3) n(ψ), n = (sin ψ, −cos ψ, 0): ω̇|_{q̈=0} = (q̇2+q̇3) ψ̇ u(ψ).
        let k = w23 * wpsi;
        Vector6::new(ax, ay, z_ddot, k * cp, k * sp, 0.0)
    }
}

/// `sin`/`cos` of the heading θ = q[5], of ψ = θ + q1, of q2 and of q2 + q3 (rad): every
/// trigonometric term of Eq. (3.15) and its derivatives.
#[derive(Debug, Clone, Copy)]
struct SpatialTrig {
    st: f64,
    ct: f64,
    sp: f64,
    cp: f64,
    s2: f64,
    c2: f64,
    s23: f64,
    c23: f64,
}

impl SpatialTrig {
    fn of(q: &[f64; 6]) -> Self {
        let (st, ct) = sin_cos(q[5]);
        let (sp, cp) = sin_cos(q[5] + q[0]);
        let (s2, c2) = sin_cos(q[1]);
        let (s23, c23) = sin_cos(q[1] + q[2]);
        Self {
            st,
            ct,
            sp,
            cp,
            s2,
            c2,
            s23,
            c23,
        }
    }

    /// `(sin θ, cos θ, sin ψ, cos ψ, sin q2, cos q2, sin(q2 + q3), cos(q2 + q3))`.
    fn parts(&self) -> (f64, f64, f64, f64, f64, f64, f64, f64) {
        let t = self;
        (t.st, t.ct, t.sp, t.cp, t.s2, t.c2, t.s23, t.c23)
    }

    /// The same arm angles with another heading `theta` (rad): the arm terms are reused.
    fn with_heading(&self, theta: f64, q1: f64) -> Self {
        let (st, ct) = sin_cos(theta);
        let (sp, cp) = sin_cos(theta + q1);
        Self {
            st,
            ct,
            sp,
            cp,
            ..*self
        }
    }
}

fn as_array6<'a>(what: &'static str, x: &'a [f64]) -> Result<&'a [f64; 6], MmError> {
    check_vec(what, x, 6)?;
    x.try_into().map_err(|_| MmError::DimensionMismatch {
        what,
        expected: 6,
        got: x.len(),
    })
}

impl Kinematics for SpatialModel {
    fn nq(&self) -> usize {
        Self::N
    }

    fn nv(&self) -> usize {
        Self::N
    }

    /// `X_WE`: position Eq. (3.15), orientation `R_z(θ + q1) R_{−y}(q2 + q3)`.
    fn ee_pose(&mut self, q: &[f64], x_we: &mut Isometry3<f64>) -> Result<(), MmError> {
        let q = as_array6("q", q)?;
        let p = self.fk_unchecked(q);
        *x_we = Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z),
            Self::rotation_unchecked(q),
        );
        Ok(())
    }

    /// `J_WE` (6 × 6), see [`SpatialModel::jacobian_W`].
    fn ee_jacobian(&mut self, q: &[f64], j_we: &mut DMatrix<f64>) -> Result<(), MmError> {
        let q = as_array6("q", q)?;
        check_len("j_we.nrows", j_we.nrows(), 6)?;
        check_len("j_we.ncols", j_we.ncols(), 6)?;
        j_we.copy_from(&self.jacobian_unchecked(q));
        Ok(())
    }

    /// `J̇_WE v`, see [`SpatialModel::jdot_v_W`].
    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], dj_v: &mut Vector6<f64>) -> Result<(), MmError> {
        let q = as_array6("q", q)?;
        let v = as_array6("v", v)?;
        *dj_v = self.jdot_v_unchecked(q, v);
        Ok(())
    }
}

/// The split task of the spatial model (thesis §4.2): `p_AE` = Eq. (3.13) in the arm frame A
/// (axes of the base, origin on the ground below the mount), base coordinates `(x_b, y_b, θ)`
/// at indices 3, 4, 5.
///
/// Filled per call: `p_AE`; `R_AE = R_z(q1) R_{−y}(q2 + q3)`; `J_AE` (6 × 6): Eq. (3.14) in
/// rows 0-2 and the angular velocity of E relative to A in rows 3-5, both in A, base columns
/// zero; `dJ_v_AE`: E's acceleration relative to A, in A, when q̈ = 0; `J_WE_lin`: rows 0-2
/// of [`SpatialModel::jacobian_W`]. Real-time safe: yes.
impl SplitKinematics for SpatialModel {
    fn nq(&self) -> usize {
        Self::N
    }

    fn nv(&self) -> usize {
        Self::N
    }

    fn base_coordinates(&self) -> BaseCoordinates {
        BaseCoordinates {
            x: Some(3),
            y: Some(4),
            theta: Some(5),
        }
    }

    fn arm_task_kind(&self) -> ArmTaskKind {
        ArmTaskKind::Position
    }

    fn arm_task(&mut self, q: &[f64], v: &[f64], out: &mut ArmTask) -> Result<(), MmError> {
        let q = as_array6("q", q)?;
        let v = as_array6("v", v)?;
        check_len("out.J_AE.nrows", out.J_AE.nrows(), 6)?;
        check_len("out.J_AE.ncols", out.J_AE.ncols(), 6)?;
        check_len("out.J_WE_lin.nrows", out.J_WE_lin.nrows(), 3)?;
        check_len("out.J_WE_lin.ncols", out.J_WE_lin.ncols(), 6)?;
        // The arm alone: the base at the origin of W with θ = 0 and at rest, seen from A
        // (W and A then differ by the constant offset (d, 0, 0)).
        let q_arm = [q[0], q[1], q[2], -self.d, 0.0, 0.0];
        let v_arm = [v[0], v[1], v[2], 0.0, 0.0, 0.0];
        // One set of trigonometric terms for the arm (θ = 0), the world terms reuse them.
        let t_arm = SpatialTrig::of(&q_arm);
        let t_world = t_arm.with_heading(q[5], q[0]);
        out.p_AE = self.fk_at(&t_arm, &q_arm);
        // R_z(q1) R_{−y}(q2 + q3) from the same sines and cosines.
        let SpatialTrig {
            sp, cp, s23, c23, ..
        } = t_arm;
        out.R_AE = Matrix3::new(
            cp * c23,
            -sp,
            -cp * s23,
            sp * c23,
            cp,
            -sp * s23,
            s23,
            0.0,
            c23,
        );
        let ja = self.jacobian_at(&t_arm);
        out.J_AE.fill(0.0);
        for r in 0..6 {
            for c in 0..3 {
                out.J_AE[(r, c)] = ja[(r, c)];
            }
        }
        out.dJ_v_AE = self.jdot_v_at(&t_arm, &v_arm);
        let jw = self.jacobian_at(&t_world);
        for r in 0..3 {
            for c in 0..6 {
                out.J_WE_lin[(r, c)] = jw[(r, c)];
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_task_shares_one_set_of_sines_and_equals_the_separate_evaluations() {
        let mut m = SpatialModel::default();
        let mut task = ArmTask::zeros(6);
        for q in [
            [0.3, -0.7, 1.1, 0.5, -0.2, 0.9],
            [-2.9, 1.3, -0.4, 10.0, 3.0, -3.1],
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ] {
            let v = [0.2, -0.4, 0.6, 0.1, -0.3, 0.5];
            SplitKinematics::arm_task(&mut m, &q, &v, &mut task).unwrap();
            let q_arm = [q[0], q[1], q[2], -m.d(), 0.0, 0.0];
            let v_arm = [v[0], v[1], v[2], 0.0, 0.0, 0.0];
            assert_eq!(task.p_AE, m.fk_unchecked(&q_arm));
            assert_eq!(task.dJ_v_AE, m.jdot_v_unchecked(&q_arm, &v_arm));
            let ja = m.jacobian_unchecked(&q_arm);
            let jw = m.jacobian_unchecked(&q);
            for r in 0..6 {
                for c in 0..6 {
                    let arm = if c < 3 { ja[(r, c)] } else { 0.0 };
                    assert_eq!(task.J_AE[(r, c)], arm);
                    if r < 3 {
                        assert_eq!(task.J_WE_lin[(r, c)], jw[(r, c)]);
                    }
                }
            }
            // R_AE in closed form = the quaternion product R_z(q1) R_{−y}(q2 + q3).
            let r_q = *SpatialModel::rotation_unchecked(&q_arm)
                .to_rotation_matrix()
                .matrix();
            assert!((task.R_AE - r_q).amax() < 1e-15, "{}", task.R_AE - r_q);
        }
    }

    #[test]
    fn default_is_the_ur10_on_the_ridgeback() {
        let m = SpatialModel::default();
        assert!((m.l1() - 0.7803).abs() < 1e-15);
        assert_eq!((m.l2(), m.l3(), m.d()), (0.612, 0.5723, 0.27));
    }

    #[test]
    fn zero_pose_is_stretched_forward_at_shoulder_height() {
        let m = SpatialModel::default();
        let p = m.fk(&[0.0; 6]).unwrap();
        assert!((p - Vector3::new(0.27 + 0.612 + 0.5723, 0.0, 0.7803)).norm() < 1e-15);
    }

    #[test]
    fn constructor_rejects_bad_parameters() {
        assert!(SpatialModel::new(0.7, 0.0, 0.5, 0.2).is_err());
        assert!(SpatialModel::new(f64::NAN, 0.6, 0.5, 0.2).is_err());
        assert!(SpatialModel::new(0.7, 0.6, 0.5, f64::INFINITY).is_err());
    }
}
