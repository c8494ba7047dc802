//! The thesis' planar 3-DoF mobile manipulator (§3.1.1): a two-link arm on a base that
//! translates along x.
//!
//! # Coordinates and frames
//! * `q = [q1, q2, x_b]` (thesis Eq. 3.11 order): shoulder angle q1 (rad, from the x axis),
//!   elbow angle q2 (rad, relative to link 1), base position x_b along x_W (m).
//! * The robot moves in the **vertical x-y plane of W** (y up, z_W = 0 for every point,
//!   gravity along −y_W); every joint rotates about z_W. Embedded this way the model
//!   implements [`mm_core::Kinematics`] with 3-D poses and 6 × 3 Jacobians.
//! * The arm base A sits at `p_WA = (x_b + d, h, 0)`; its axes are parallel to W. The thesis
//!   uses `d = 0`, `h = 0` (Fig. 3.2, Table A.1).
//! * The end-effector E is the tip of link 2; its x axis points along link 2, so
//!   `R_WE = R_z(q1 + q2)`.
//!
//! # q = 0 pose
//! Both links stretched along +x_W at the height `h` of the arm base: `p_WE = (x_b + d + l1 + l2, h, 0)`.
//!
//! # Equations
//! * Eq. (3.1): `p_AE = (l1 cos q1 + l2 cos(q1+q2), l1 sin q1 + l2 sin(q1+q2))`.
//! * Eq. (3.3): `p_WE = p_WA + p_AE` (the thesis writes it for d = h = 0).
//! * Eq. (3.2): the 2 × 2 arm Jacobian ∂p_AE/∂(q1, q2); the world Jacobian adds the
//!   column `[1, 0]ᵀ` for x_b; angular velocity `ω_WE = (q̇1 + q̇2) z_W`.
//! * Eq. (4.5): manipulability `w = |det J| = l1 l2 |sin q2|`.
//!
//! Appendix A, Table A.1 (row 0: `a = d`, then `(q1, l1)`, `(q2, l2)`, all α = 0) is the
//! same chain: the arm base sits at the offset d along x from the base reference point.
//! The helpers [`PlanarModel::arm_fk`], [`PlanarModel::arm_jacobian`],
//! [`PlanarModel::arm_base_W`] and [`PlanarModel::manipulability`] validate their input and
//! therefore return `Result` (a NaN angle is an error, not a NaN output).
//!
//! Real-time safe: yes — every method works on fixed-size vectors and matrices and
//! allocates nothing.
//!
//! **Scalar.** The inherent formulas ([`PlanarModel::fk`], [`PlanarModel::jacobian_xy`],
//! [`PlanarModel::jdot_v_xy`], [`PlanarModel::arm_fk`], [`PlanarModel::arm_jacobian`],
//! [`PlanarModel::arm_base_W`], [`PlanarModel::manipulability`]) are generic over the
//! scalar `T:` [`Real`] of the state (`f64`, `f32`, forward-mode dual numbers; see
//! [`crate::scalar`]); the lengths `l1`, `l2`, `d`, `h` are `f64` parameters. The
//! [`Kinematics`] and [`SplitKinematics`] implementations are `f64`.
#![allow(non_snake_case)]

use crate::algebra::rot_z_quaternion;
use crate::scalar::Real;
use mm_core::validate::{check_len, check_positive, check_vec};
use mm_core::{ArmTask, ArmTaskKind, BaseCoordinates, Kinematics, MmError, SplitKinematics};
use nalgebra::{
    DMatrix, Isometry3, Matrix2, Matrix2x3, Matrix3, Translation3, Vector2, Vector3, Vector6,
};

/// The same robot as a URDF tree (`models/planar3.urdf`): base-first coordinates
/// `q_tree = [x_b, q1, q2]`, EE link `ee_link`, the masses of [`PlanarInertials::default`];
/// its dynamics need gravity `(0, −9.81, 0)` (the model moves in the vertical x-y plane).
pub const PLANAR3_URDF: &str = include_str!("../models/planar3.urdf");

/// Default link length l1 of the thesis simulation, m (Listing 5.1: reach `l = 7`, `l1 = l2`).
pub const DEFAULT_L1: f64 = 3.5;
/// Default link length l2 of the thesis simulation, m.
pub const DEFAULT_L2: f64 = 3.5;
/// Default base mass m0, kg (the thesis gives none; our documented choice).
pub const DEFAULT_M0: f64 = 10.0;
/// Default mass m1 of link 1, kg (our documented choice).
pub const DEFAULT_M1: f64 = 5.0;
/// Default mass m2 of link 2, kg (our documented choice).
pub const DEFAULT_M2: f64 = 5.0;
/// Default joint-1 → COM distance of link 1, m: `l1 / 2` (uniform rod).
pub const DEFAULT_C1: f64 = DEFAULT_L1 / 2.0;
/// Default joint-2 → COM distance of link 2, m: `l2 / 2` (uniform rod).
pub const DEFAULT_C2: f64 = DEFAULT_L2 / 2.0;
/// Default inertia of link 1 about its COM, about z, kg·m²: `m1 l1² / 12` (uniform rod).
pub const DEFAULT_I1: f64 = DEFAULT_M1 * DEFAULT_L1 * DEFAULT_L1 / 12.0;
/// Default inertia of link 2 about its COM, about z, kg·m²: `m2 l2² / 12` (uniform rod).
pub const DEFAULT_I2: f64 = DEFAULT_M2 * DEFAULT_L2 * DEFAULT_L2 / 12.0;

/// Mass properties of the planar model (thesis Fig. 3.4, Eq. 3.9-3.10), shared by the
/// closed-form dynamics and `models/planar3.urdf`.
///
/// The thesis gives no masses or inertias; [`PlanarInertials::default`] holds our documented
/// choice (the `DEFAULT_*` constants): a 10 kg base and two 5 kg uniform rods of 3.5 m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarInertials {
    /// Base mass, kg (translates with x_b only).
    pub m0: f64,
    /// Mass of link 1, kg.
    pub m1: f64,
    /// Mass of link 2, kg.
    pub m2: f64,
    /// Distance from joint 1 to the COM of link 1, along the link, m.
    pub c1: f64,
    /// Distance from joint 2 to the COM of link 2, along the link, m.
    pub c2: f64,
    /// Moment of inertia of link 1 about its COM, about z_W, kg·m².
    pub i1: f64,
    /// Moment of inertia of link 2 about its COM, about z_W, kg·m².
    pub i2: f64,
}

impl Default for PlanarInertials {
    /// m0 = 10 kg, m1 = m2 = 5 kg, c1 = c2 = 1.75 m, I1 = I2 = 5·3.5²/12 kg·m².
    fn default() -> Self {
        Self {
            m0: DEFAULT_M0,
            m1: DEFAULT_M1,
            m2: DEFAULT_M2,
            c1: DEFAULT_C1,
            c2: DEFAULT_C2,
            i1: DEFAULT_I1,
            i2: DEFAULT_I2,
        }
    }
}

impl PlanarInertials {
    /// Uniform rods of lengths `l1`, `l2` (m) and masses `m1`, `m2` (kg) on a base of mass
    /// `m0` (kg): `c_i = l_i / 2`, `I_i = m_i l_i² / 12`.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] unless every argument is finite and > 0.
    pub fn uniform_rods(m0: f64, m1: f64, m2: f64, l1: f64, l2: f64) -> Result<Self, MmError> {
        check_positive("l1", l1)?;
        check_positive("l2", l2)?;
        let s = Self {
            m0,
            m1,
            m2,
            c1: l1 / 2.0,
            c2: l2 / 2.0,
            i1: m1 * l1 * l1 / 12.0,
            i2: m2 * l2 * l2 / 12.0,
        };
        s.validate()?;
        Ok(s)
    }

    /// Errors unless the masses are finite and > 0 and the COM distances and inertias finite
    /// and ≥ 0.
    pub fn validate(&self) -> Result<(), MmError> {
        check_positive("m0", self.m0)?;
        check_positive("m1", self.m1)?;
        check_positive("m2", self.m2)?;
        mm_core::validate::check_non_negative("c1", self.c1)?;
        mm_core::validate::check_non_negative("c2", self.c2)?;
        mm_core::validate::check_non_negative("i1", self.i1)?;
        mm_core::validate::check_non_negative("i2", self.i2)
    }
}

/// Geometry of the planar 3-DoF mobile manipulator (thesis §3.1.1, Fig. 3.2, Table A.1).
///
/// Immutable and validated; `q = [q1, q2, x_b]`. See the [module docs](self) for frames and
/// the q = 0 pose.
///
/// The [`Kinematics`] and [`SplitKinematics`] methods remember the sines and cosines of the
/// last `(q1, q2)` they saw (a cache, ignored by `PartialEq`), so that e.g. `ee_pose` and
/// `ee_jacobian` at the same `q` evaluate them once; results are bit for bit those of a
/// fresh evaluation.
#[derive(Debug, Clone, Copy)]
pub struct PlanarModel {
    l1: f64,
    l2: f64,
    d: f64,
    h: f64,
    trig: Option<([u64; 2], ArmTrig)>,
}

impl PartialEq for PlanarModel {
    /// Equal geometry (the trigonometric cache is ignored).
    fn eq(&self, other: &Self) -> bool {
        (self.l1, self.l2, self.d, self.h) == (other.l1, other.l2, other.d, other.h)
    }
}

impl Default for PlanarModel {
    /// The thesis simulation: l1 = l2 = 3.5 m (reach 7, Listing 5.1), d = 0, h = 0.
    fn default() -> Self {
        Self {
            l1: DEFAULT_L1,
            l2: DEFAULT_L2,
            d: 0.0,
            h: 0.0,
            trig: None,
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

impl PlanarModel {
    /// Number of coordinates (`nq = nv = 3`).
    pub const N: usize = 3;

    /// Number of position coordinates, 3 (inherent, so that calls are unambiguous when both
    /// [`Kinematics`] and [`SplitKinematics`] are in scope).
    pub fn nq(&self) -> usize {
        Self::N
    }

    /// Number of velocity coordinates, 3.
    pub fn nv(&self) -> usize {
        Self::N
    }

    /// A planar model with link lengths `l1`, `l2` (m), arm-base offset `d` along x from the
    /// base reference point (m) and arm-base height `h` (m).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] unless `l1`, `l2` are finite and > 0 and `d`, `h` finite.
    pub fn new(l1: f64, l2: f64, d: f64, h: f64) -> Result<Self, MmError> {
        check_positive("l1", l1)?;
        check_positive("l2", l2)?;
        check_finite_param("d", d)?;
        check_finite_param("h", h)?;
        Ok(Self {
            l1,
            l2,
            d,
            h,
            trig: None,
        })
    }

    /// Length of link 1, m.
    pub fn l1(&self) -> f64 {
        self.l1
    }
    /// Length of link 2, m.
    pub fn l2(&self) -> f64 {
        self.l2
    }
    /// Offset of the arm base from the base reference point along x_W, m.
    pub fn d(&self) -> f64 {
        self.d
    }
    /// Height of the arm base (y_W), m.
    pub fn h(&self) -> f64 {
        self.h
    }
    /// Outer reach `l1 + l2`, m (workspace: the annulus `|l1 − l2| ≤ |p_AE| ≤ l1 + l2`).
    pub fn reach(&self) -> f64 {
        self.l1 + self.l2
    }
    /// Inner reach `|l1 − l2|`, m (0 when the links are equal).
    pub fn inner_reach(&self) -> f64 {
        (self.l1 - self.l2).abs()
    }
    /// Manipulability-optimal distance arm base → EE, `d_opt = sqrt(l1² + l2²)` (m), where
    /// `q2 = ±90°` (Eq. 4.5 and the text after it).
    pub fn d_opt(&self) -> f64 {
        self.l1.hypot(self.l2)
    }

    /// Eq. (3.1): EE position in the arm frame, `p_AE = (x, y)` in m.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `q1` or `q2` is NaN/inf.
    pub fn arm_fk<T: Real>(&self, q1: T, q2: T) -> Result<Vector2<T>, MmError> {
        T::check_finite("q_arm", &[q1, q2])?;
        Ok(self.arm_fk_unchecked(q1, q2))
    }

    /// Eq. (3.2): the 2 × 2 arm Jacobian `∂p_AE/∂(q1, q2)` (m/rad).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `q1` or `q2` is NaN/inf.
    pub fn arm_jacobian<T: Real>(&self, q1: T, q2: T) -> Result<Matrix2<T>, MmError> {
        T::check_finite("q_arm", &[q1, q2])?;
        Ok(self.arm_jacobian_unchecked(q1, q2))
    }

    /// Position of the arm base in the plane of W, `p_WA = (x_b + d, h)` (m).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `x_b` is NaN/inf.
    pub fn arm_base_W<T: Real>(&self, x_b: T) -> Result<Vector2<T>, MmError> {
        T::check_finite("x_b", &[x_b])?;
        Ok(Vector2::new(x_b + T::of_f64(self.d), T::of_f64(self.h)))
    }

    /// Eq. (4.5): manipulability `w = |det J_arm| = l1 l2 |sin q2|` (m²); maximal
    /// (`l1 l2`) at `q2 = ±90°`, zero at the stretched and folded singularities.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `q2` is NaN/inf.
    pub fn manipulability<T: Real>(&self, q2: T) -> Result<T, MmError> {
        T::check_finite("q2", &[q2])?;
        Ok(T::of_f64(self.l1 * self.l2) * q2.sin().abs())
    }

    /// Eq. (3.3): EE position in the vertical plane of W, `(x_WE, y_WE)` (m).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` is NaN/inf.
    pub fn fk<T: Real>(&self, q: &[T; 3]) -> Result<Vector2<T>, MmError> {
        T::check_finite("q", q)?;
        Ok(self.fk_unchecked(q))
    }

    /// The 2 × 3 planar world Jacobian `∂(x_WE, y_WE)/∂q` (Eq. 3.2 plus the base column
    /// `[1, 0]ᵀ`).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` is NaN/inf.
    pub fn jacobian_xy<T: Real>(&self, q: &[T; 3]) -> Result<Matrix2x3<T>, MmError> {
        T::check_finite("q", q)?;
        let ja = self.arm_jacobian_unchecked(q[0], q[1]);
        Ok(Matrix2x3::new(
            ja[(0, 0)],
            ja[(0, 1)],
            T::one(),
            ja[(1, 0)],
            ja[(1, 1)],
            T::zero(),
        ))
    }

    /// `J̇_xy(q, v) v` (m/s²): the EE's planar acceleration when q̈ = 0,
    /// `−l1 (cos q1, sin q1) q̇1² − l2 (cos q12, sin q12) (q̇1 + q̇2)²`.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if any entry of `q` or `v` is NaN/inf.
    pub fn jdot_v_xy<T: Real>(&self, q: &[T; 3], v: &[T; 3]) -> Result<Vector2<T>, MmError> {
        T::check_finite("q", q)?;
        T::check_finite("v", v)?;
        Ok(self.jdot_v_unchecked(q, v))
    }

    pub(crate) fn arm_fk_unchecked<T: Real>(&self, q1: T, q2: T) -> Vector2<T> {
        self.arm_fk_at(&ArmTrig::of(q1, q2))
    }

    fn arm_fk_at<T: Real>(&self, t: &ArmTrig<T>) -> Vector2<T> {
        let ArmTrig { s1, c1, s12, c12 } = *t;
        let (l1, l2) = (T::of_f64(self.l1), T::of_f64(self.l2));
        Vector2::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12)
    }

    pub(crate) fn arm_jacobian_unchecked<T: Real>(&self, q1: T, q2: T) -> Matrix2<T> {
        self.arm_jacobian_at(&ArmTrig::of(q1, q2))
    }

    fn arm_jacobian_at<T: Real>(&self, t: &ArmTrig<T>) -> Matrix2<T> {
        let ArmTrig { s1, c1, s12, c12 } = *t;
        let (l1, l2) = (T::of_f64(self.l1), T::of_f64(self.l2));
        Matrix2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12)
    }

    /// The trigonometric terms at `(q1, q2)`, from the cache when both are bit for bit
    /// those of the previous call.
    fn trig_cached(&mut self, q1: f64, q2: f64) -> ArmTrig {
        let key = [q1.to_bits(), q2.to_bits()];
        match self.trig {
            Some((k, t)) if k == key => t,
            _ => {
                let t = ArmTrig::of(q1, q2);
                self.trig = Some((key, t));
                t
            }
        }
    }

    pub(crate) fn fk_unchecked<T: Real>(&self, q: &[T; 3]) -> Vector2<T> {
        self.fk_at(&ArmTrig::of(q[0], q[1]), q[2])
    }

    fn fk_at<T: Real>(&self, t: &ArmTrig<T>, x_b: T) -> Vector2<T> {
        let p = self.arm_fk_at(t);
        Vector2::new(x_b + T::of_f64(self.d) + p.x, T::of_f64(self.h) + p.y)
    }

    fn jdot_v_unchecked<T: Real>(&self, q: &[T; 3], v: &[T; 3]) -> Vector2<T> {
        self.jdot_v_at(&ArmTrig::of(q[0], q[1]), v)
    }

    fn jdot_v_at<T: Real>(&self, t: &ArmTrig<T>, v: &[T; 3]) -> Vector2<T> {
        let ArmTrig { s1, c1, s12, c12 } = *t;
        let (l1, l2) = (T::of_f64(self.l1), T::of_f64(self.l2));
        let w1 = v[0] * v[0];
        let w12 = (v[0] + v[1]) * (v[0] + v[1]);
        Vector2::new(
            -l1 * c1 * w1 - l2 * c12 * w12,
            -l1 * s1 * w1 - l2 * s12 * w12,
        )
    }
}

/// `sin`/`cos` of `q1` and `q1 + q2` (rad): every trigonometric term of Eq. (3.1)-(3.3),
/// computed once per evaluation and shared by FK, Jacobian and `J̇ v`.
#[derive(Debug, Clone, Copy)]
struct ArmTrig<T = f64> {
    s1: T,
    c1: T,
    s12: T,
    c12: T,
}

impl<T: Real> ArmTrig<T> {
    fn of(q1: T, q2: T) -> Self {
        let [(s1, c1), (s12, c12)] = T::fast_sin_cos2([q1, q1 + q2]);
        Self { s1, c1, s12, c12 }
    }
}

fn as_array3<'a>(what: &'static str, x: &'a [f64]) -> Result<&'a [f64; 3], MmError> {
    check_vec(what, x, 3)?;
    x.try_into().map_err(|_| MmError::DimensionMismatch {
        what,
        expected: 3,
        got: x.len(),
    })
}

impl Kinematics for PlanarModel {
    fn nq(&self) -> usize {
        Self::N
    }

    fn nv(&self) -> usize {
        Self::N
    }

    /// `X_WE`: position `(x_WE, y_WE, 0)` (Eq. 3.3), orientation `R_z(q1 + q2)`.
    fn ee_pose(&mut self, q: &[f64], x_we: &mut Isometry3<f64>) -> Result<(), MmError> {
        let q = as_array3("q", q)?;
        let t = self.trig_cached(q[0], q[1]);
        let p = self.fk_at(&t, q[2]);
        *x_we = Isometry3::from_parts(
            Translation3::new(p.x, p.y, 0.0),
            rot_z_quaternion(t.c12, t.s12),
        );
        Ok(())
    }

    /// `(x_WE, y_WE, 0)` (Eq. 3.3) without the orientation.
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        let q = as_array3("q", q)?;
        let t = self.trig_cached(q[0], q[1]);
        let p = self.fk_at(&t, q[2]);
        Ok(Vector3::new(p.x, p.y, 0.0))
    }

    /// `J_WE` (6 × 3): rows 0-1 Eq. (3.2) with the base column `[1, 0]ᵀ`, row 2 (ż) zero,
    /// rows 3-4 (ω_x, ω_y) zero, row 5 (ω_z) `[1, 1, 0]`.
    fn ee_jacobian(&mut self, q: &[f64], j_we: &mut DMatrix<f64>) -> Result<(), MmError> {
        let q = as_array3("q", q)?;
        check_len("j_we.nrows", j_we.nrows(), 6)?;
        check_len("j_we.ncols", j_we.ncols(), 3)?;
        let t = self.trig_cached(q[0], q[1]);
        let ja = self.arm_jacobian_at(&t);
        j_we.fill(0.0);
        for r in 0..2 {
            for c in 0..2 {
                j_we[(r, c)] = ja[(r, c)];
            }
        }
        j_we[(0, 2)] = 1.0;
        j_we[(5, 0)] = 1.0;
        j_we[(5, 1)] = 1.0;
        Ok(())
    }

    /// `J̇_WE v`: linear part [`PlanarModel::jdot_v_xy`] (z = 0); angular part zero (the
    /// angular rows are constant).
    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], dj_v: &mut Vector6<f64>) -> Result<(), MmError> {
        let q = as_array3("q", q)?;
        let v = as_array3("v", v)?;
        let t = self.trig_cached(q[0], q[1]);
        let a = self.jdot_v_at(&t, v);
        *dj_v = Vector6::new(a.x, a.y, 0.0, 0.0, 0.0, 0.0);
        Ok(())
    }
}

/// The split task of the planar model (thesis §4.2): `p_AE = (Eq. 3.1, 0)` in the arm frame
/// (axes of W, origin at the arm base), the base coordinate `x_b` at index 2.
///
/// Filled per call: `p_AE`; `R_AE = R_z(q1 + q2)`; `J_AE` (6 × 3) with Eq. (3.2) in rows
/// 0-1, `[1, 1, 0]` in row 5 and a zero base column; `dJ_v_AE` (the arm's J̇q̇; the base only
/// translates, so it equals the world one); `J_WE_lin` rows 0-2 of [`Kinematics::ee_jacobian`].
/// Real-time safe: yes.
impl SplitKinematics for PlanarModel {
    fn nq(&self) -> usize {
        Self::N
    }

    fn nv(&self) -> usize {
        Self::N
    }

    fn base_coordinates(&self) -> BaseCoordinates {
        BaseCoordinates {
            x: Some(2),
            y: None,
            theta: None,
        }
    }

    fn arm_task_kind(&self) -> ArmTaskKind {
        ArmTaskKind::PlanarPosition
    }

    fn arm_task(&mut self, q: &[f64], v: &[f64], out: &mut ArmTask) -> Result<(), MmError> {
        let q = as_array3("q", q)?;
        let v = as_array3("v", v)?;
        check_len("out.J_AE.nrows", out.J_AE.nrows(), 6)?;
        check_len("out.J_AE.ncols", out.J_AE.ncols(), 3)?;
        check_len("out.J_WE_lin.nrows", out.J_WE_lin.nrows(), 3)?;
        check_len("out.J_WE_lin.ncols", out.J_WE_lin.ncols(), 3)?;
        let trig = self.trig_cached(q[0], q[1]);
        let p = self.arm_fk_at(&trig);
        let ja = self.arm_jacobian_at(&trig);
        let a = self.jdot_v_at(&trig, v);
        out.p_AE = Vector3::new(p.x, p.y, 0.0);
        // R_z(q1 + q2) from the sine and cosine already computed.
        out.R_AE = Matrix3::new(
            trig.c12, -trig.s12, 0.0, trig.s12, trig.c12, 0.0, 0.0, 0.0, 1.0,
        );
        out.J_AE.fill(0.0);
        out.J_WE_lin.fill(0.0);
        for r in 0..2 {
            for c in 0..2 {
                out.J_AE[(r, c)] = ja[(r, c)];
                out.J_WE_lin[(r, c)] = ja[(r, c)];
            }
        }
        out.J_AE[(5, 0)] = 1.0;
        out.J_AE[(5, 1)] = 1.0;
        out.J_WE_lin[(0, 2)] = 1.0;
        out.dJ_v_AE = Vector6::new(a.x, a.y, 0.0, 0.0, 0.0, 0.0);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trait_methods_with_the_trig_cache_equal_fresh_evaluations_bit_for_bit() {
        let mut m = PlanarModel::default();
        let qs = [
            [0.3, -1.2, 0.5],
            [0.3, -1.2, 2.0],
            [-2.0, 0.7, 0.5],
            [0.3, -1.2, 0.5],
        ];
        let v = [0.4, -0.9, 0.2];
        let (mut x, mut j, mut a) = (
            Isometry3::identity(),
            DMatrix::zeros(6, 3),
            Vector6::zeros(),
        );
        let mut task = ArmTask::zeros(3);
        for q in qs {
            let mut fresh = PlanarModel::default();
            let (mut xf, mut jf, mut af) = (
                Isometry3::identity(),
                DMatrix::zeros(6, 3),
                Vector6::zeros(),
            );
            let mut task_f = ArmTask::zeros(3);
            m.ee_pose(&q, &mut x).unwrap();
            m.ee_jacobian(&q, &mut j).unwrap();
            m.ee_jdot_v(&q, &v, &mut a).unwrap();
            SplitKinematics::arm_task(&mut m, &q, &v, &mut task).unwrap();
            fresh.ee_pose(&q, &mut xf).unwrap();
            Kinematics::ee_jacobian(&mut PlanarModel::default(), &q, &mut jf).unwrap();
            PlanarModel::default().ee_jdot_v(&q, &v, &mut af).unwrap();
            SplitKinematics::arm_task(&mut PlanarModel::default(), &q, &v, &mut task_f).unwrap();
            assert_eq!(x, xf);
            assert_eq!(j, jf);
            assert_eq!(a, af);
            assert_eq!(task.p_AE, task_f.p_AE);
            assert_eq!(task.J_AE, task_f.J_AE);
            assert_eq!(task.dJ_v_AE, task_f.dJ_v_AE);
            // The cached path also equals the inherent (uncached) formulas.
            let p = m.fk(&q).unwrap();
            assert_eq!((x.translation.x, x.translation.y), (p.x, p.y));
            // The position-only override is the pose's translation.
            assert_eq!(m.ee_position(&q).unwrap(), x.translation.vector);
            assert_eq!(
                PlanarModel::default().ee_position(&q).unwrap(),
                x.translation.vector
            );
        }
        assert_eq!(m, PlanarModel::default());
    }

    #[test]
    fn constructor_rejects_non_positive_and_non_finite_parameters() {
        assert!(PlanarModel::new(0.0, 1.0, 0.0, 0.0).is_err());
        assert!(PlanarModel::new(1.0, -1.0, 0.0, 0.0).is_err());
        assert!(PlanarModel::new(1.0, 1.0, f64::NAN, 0.0).is_err());
        assert!(PlanarModel::new(1.0, 1.0, 0.0, f64::INFINITY).is_err());
        assert!(PlanarModel::new(1.0, 2.0, -0.5, 0.3).is_ok());
    }

    #[test]
    fn default_inertials_are_uniform_rods_of_the_default_links() {
        let d = PlanarInertials::default();
        let r = PlanarInertials::uniform_rods(10.0, 5.0, 5.0, 3.5, 3.5).unwrap();
        assert_eq!(d, r);
        assert!(PlanarInertials::uniform_rods(10.0, 0.0, 5.0, 3.5, 3.5).is_err());
    }
}
