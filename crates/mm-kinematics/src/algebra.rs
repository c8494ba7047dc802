//! A small spatial-algebra toolkit on static nalgebra types (Featherstone 2008, ch. 2).
//!
//! Everything here is fixed-size (`Matrix3`, `Vector3`, `Matrix6`): no operation allocates.
//!
//! # Conventions
//! * [`Transform`] `X_AB = (R_AB, p_AB)` is the placement of frame B in frame A: the
//!   columns of `R_AB` are B's axes in A, `p_AB` is B's origin in A (m). It maps point
//!   coordinates from B to A: `p_A = R_AB p_B + p_AB` ([`Transform::act_point`]).
//!   Composition: `X_AC = X_AB * X_BC`.
//! * Spatial vectors are ordered **[angular; linear]** (Featherstone):
//!   * [`Motion`] `m = (ω, v)`: angular velocity ω (rad/s) and the linear velocity `v` (m/s)
//!     of the body-fixed point that currently coincides with the origin of the frame the
//!     motion is expressed in.
//!   * [`Force`] `f = (n, f)`: moment `n` about that frame's origin (N·m) and force `f` (N).
//!
//!   Note that the project's Jacobians `J_WE` (see `mm_core::notation`) use the opposite,
//!   [linear; angular], row order; only the spatial types of this module are [angular; linear].
//! * With `X = X_AB`, a motion `m_B` expressed in B is expressed in A as `m_A = X · m_B`
//!   ([`Transform::act_motion`]): `ω_A = R ω_B`, `v_A = R v_B + p × (R ω_B)`.
//!   A force is expressed in A as `f_A = X* · f_B` ([`Transform::act_force`]):
//!   `f_A = R f_B`, `n_A = R n_B + p × (R f_B)`. The `inv_act_*` methods map from A to B.
//! * Cross products: `m1 × m2 = (ω1 × ω2, ω1 × v2 + v1 × ω2)` ([`Motion::cross_motion`]) and
//!   `m ×* f = (ω × n + v × f, ω × f)` ([`Motion::cross_force`]).
//! * [`Inertia`] stores mass `m` (kg), centre of mass `c` (m, in the frame it is expressed
//!   in) and the rotational inertia `I_c` about the COM (kg·m², same axes). Applied to a
//!   motion it gives the momentum `h = I m`: `h_lin = m (v − c × ω)`,
//!   `h_ang = I_c ω + c × h_lin`.
//!
//! # Scalar
//! [`Transform`], [`Motion`], [`Force`] and [`Inertia`] are generic over the scalar
//! `T:` [`Real`] (`f64`, `f32`, forward-mode dual numbers; see [`crate::scalar`]), with
//! `T = f64` by default, so `Transform` alone is `Transform<f64>`. Model parameters are
//! `f64`; `cast::<T>()` converts one into the scalar of an algorithm (free for `f64`).
//! The trigonometric helpers [`sin_cos`], [`sin_cos2`], [`rpy_to_matrix`] and [`log3`]
//! are `f64` only.

use crate::scalar::Real;
use nalgebra::{Matrix3, Matrix6, Rotation3, UnitQuaternion, Vector3, Vector6};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// The skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
#[inline]
pub fn skew<T: Real>(a: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -a.z, a.y, a.z, z, -a.x, -a.y, a.x, z)
}

/// [`sin_cos`] of two angles at once: `[(sin x0, cos x0), (sin x1, cos x1)]`, bit for bit
/// the values of two [`sin_cos`] calls. The two evaluations are written lane by lane so
/// that the compiler can run them in the two halves of one SIMD register (the planar
/// models need exactly two angles per evaluation).
#[inline]
#[allow(clippy::excessive_precision)] // fdlibm's constants, digit for digit
pub fn sin_cos2(x: [f64; 2]) -> [(f64, f64); 2] {
    if x.iter().any(|v| v.is_nan() || v.abs() >= 1e5) {
        return [sin_cos(x[0]), sin_cos(x[1])];
    }
    const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
    const PIO2_3: f64 = 2.022_266_248_711_166_455_8e-21;
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    const S: [f64; 6] = [
        -1.666_666_666_666_663_243_48e-1,
        8.333_333_333_322_489_461_24e-3,
        -1.984_126_982_985_794_931_34e-4,
        2.755_731_370_707_006_767_89e-6,
        -2.505_076_025_340_686_341_95e-8,
        1.589_690_995_211_550_102_21e-10,
    ];
    const C: [f64; 6] = [
        4.166_666_666_666_660_190_37e-2,
        -1.388_888_888_887_410_957_49e-3,
        2.480_158_728_947_672_941_78e-5,
        -2.755_731_435_139_066_330_35e-7,
        2.087_572_321_298_174_827_9e-9,
        -1.135_964_755_778_819_482_65e-11,
    ];
    // Lane by lane (array maps the compiler packs into SIMD registers), in the same order
    // as `sin_cos`: bit-for-bit equal results.
    let t = x.map(|x| x * INV_PIO2 + SHIFTER);
    let k = t.map(|t| t - SHIFTER);
    let r = [0, 1].map(|i| ((x[i] - k[i] * PIO2_1) - k[i] * PIO2_2) - k[i] * PIO2_3);
    let z = r.map(|r| r * r);
    let ps = z.map(|z| S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5]))));
    let s = [0, 1].map(|i| r[i] + r[i] * z[i] * (S[0] + z[i] * ps[i]));
    let pc = z.map(|z| C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    let hz = z.map(|z| 0.5 * z);
    let w = hz.map(|hz| 1.0 - hz);
    let c = [0, 1].map(|i| w[i] + (((1.0 - w[i]) - hz[i]) + z[i] * z[i] * pc[i]));
    [0, 1].map(|i| match t[i].to_bits() & 3 {
        0 => (s[i], c[i]),
        1 => (c[i], -s[i]),
        2 => (-s[i], -c[i]),
        _ => (-c[i], s[i]),
    })
}

/// The unit quaternion of the rotation `R_z(φ)` about z from `(cos φ, sin φ)` (which must
/// satisfy `c² + s² = 1` to rounding), by the half-angle formulas: one square root, no
/// trigonometric call. The scalar part is ≥ 0 (of the two quaternions `±q` of the rotation,
/// the one with `w ≥ 0`); the branch on the sign of `c` keeps full relative precision
/// near φ = 0 and φ = π.
#[inline]
pub fn rot_z_quaternion(c: f64, s: f64) -> UnitQuaternion<f64> {
    let (w, z) = if c >= 0.0 {
        let w = (0.5 * (1.0 + c)).sqrt();
        (w, s / (2.0 * w))
    } else {
        let z = (0.5 * (1.0 - c)).sqrt().copysign(s);
        (s / (2.0 * z), z)
    };
    UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, 0.0, 0.0, z))
}

/// `(sin x, cos x)` in one call, accurate to about 1 ulp (fdlibm's kernel polynomials on
/// `[-π/4, π/4]` after a three-part Cody-Waite reduction by π/2).
///
/// For `|x| ≥ 1e5` (and NaN/inf) it falls back to [`f64::sin_cos`]. About 1.4× faster than
/// `f64::sin_cos` here (which calls `sin` and `cos` separately; see benches/README.md);
/// FK uses it for every revolute joint.
#[inline]
#[allow(clippy::excessive_precision)] // fdlibm's constants, digit for digit
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= 1e5 {
        return x.sin_cos();
    }
    const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
    const PIO2_3: f64 = 2.022_266_248_711_166_455_8e-21;
    // Round to the nearest integer with the 1.5·2⁵² trick (no libm call); the low bits
    // of `t` are the quadrant.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let t = x * INV_PIO2 + SHIFTER;
    let quadrant = t.to_bits() & 3;
    let k = t - SHIFTER;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_9e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let ps = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    let s = r + r * z * (S1 + z * ps);
    let pc = C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c = w + (((1.0 - w) - hz) + z * z * pc);
    match quadrant {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Rotation matrix of URDF roll-pitch-yaw angles (rad): `R = Rz(yaw) · Ry(pitch) · Rx(roll)`
/// (fixed-axis X-Y-Z rotations, as the URDF specification defines `<origin rpy>`).
#[inline]
pub fn rpy_to_matrix(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation by `angle` (rad) about the unit vector `axis` (Rodrigues' formula), for any
/// scalar `T` ([`Real`]; for `f64` with the [`sin_cos`] kernel).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
#[inline]
pub fn axis_angle_to_matrix<T: Real>(axis: &Vector3<T>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.fast_sin_cos();
    rotation_from_sin_cos(axis, s, c)
}

/// Rodrigues' formula with precomputed `s = sin θ`, `c = cos θ` about the unit `axis`.
#[inline]
pub(crate) fn rotation_from_sin_cos<T: Real>(a: &Vector3<T>, s: T, c: T) -> Matrix3<T> {
    let t = T::one() - c;
    let (x, y, z) = (a.x, a.y, a.z);
    Matrix3::new(
        c + t * x * x,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        c + t * y * y,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        c + t * z * z,
    )
}

/// The logarithm of a rotation matrix: the rotation vector `θ u` (rad) with
/// `exp([θ u]×) = R`, `θ ∈ [0, π]`.
///
/// Accurate for all angles, including near 0 (first-order series) and near π
/// (axis taken from the diagonal of `R + Rᵀ`). `R` must be a rotation matrix.
pub fn log3(r: &Matrix3<f64>) -> Vector3<f64> {
    let w = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let sin = 0.5 * w.norm();
    let theta = sin.atan2(cos);
    if theta < 1e-6 {
        // θ/(2 sin θ) = 1/2 + θ²/12 + …
        return w * (0.5 + theta * theta / 12.0);
    }
    if std::f64::consts::PI - theta > 1e-4 {
        return w * (theta / (2.0 * sin));
    }
    // Near π: R + Rᵀ ≈ 2 u uᵀ (1 − cos θ) + 2 cos θ I. Take the largest diagonal entry.
    let one_minus_cos = 1.0 - cos;
    let d = Vector3::new(r[(0, 0)], r[(1, 1)], r[(2, 2)]);
    let k = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let mut u = Vector3::zeros();
    u[k] = ((d[k] - cos) / one_minus_cos).max(0.0).sqrt();
    for j in 0..3 {
        if j != k {
            u[j] = (r[(j, k)] + r[(k, j)]) / (2.0 * one_minus_cos * u[k]);
        }
    }
    u.normalize_mut();
    // Fix the sign with the antisymmetric part (meaningful while sin θ > 0).
    if u.dot(&w) < 0.0 {
        u = -u;
    }
    u * theta
}

/// A rigid transform `X_AB = (R_AB, p_AB)`: the placement of frame B in frame A.
///
/// See the [module docs](self) for the conventions. `T`: any [`Real`] (`f64` by default,
/// `f32`, dual numbers); a model's placements are `Transform<f64>` ([`Transform::cast`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform<T = f64> {
    /// Rotation `R_AB` (columns: B's axes in A).
    pub rotation: Matrix3<T>,
    /// Translation `p_AB`: B's origin in A, m.
    pub translation: Vector3<T>,
}

impl<T: Real> Default for Transform<T> {
    fn default() -> Self {
        Self::identity()
    }
}

impl<T: Real> Transform<T> {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// A transform from a rotation matrix and a translation (m). `rotation` must be a
    /// rotation matrix; it is not re-orthonormalised.
    #[inline]
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation (m).
    #[inline]
    pub fn from_translation(translation: Vector3<T>) -> Self {
        Self::new(Matrix3::identity(), translation)
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rotation: Matrix3<T>) -> Self {
        Self::new(rotation, Vector3::zeros())
    }

    /// The inverse `X_BA = X_AB⁻¹ = (Rᵀ, −Rᵀ p)`.
    #[inline]
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self::new(rt, -(rt * self.translation))
    }

    /// Composition `X_AC = X_AB * X_BC` (`self` = X_AB).
    #[inline]
    pub fn compose(&self, x_bc: &Transform<T>) -> Self {
        Self::new(
            self.rotation * x_bc.rotation,
            self.rotation * x_bc.translation + self.translation,
        )
    }

    /// `X_AB⁻¹ * X_AC = X_BC` without forming the inverse (`self` = X_AB).
    #[inline]
    pub fn inv_compose(&self, x_ac: &Transform<T>) -> Self {
        let rt = self.rotation.transpose();
        Self::new(
            rt * x_ac.rotation,
            rt * (x_ac.translation - self.translation),
        )
    }

    /// A point given in B, in A: `R p_B + p`.
    #[inline]
    pub fn act_point(&self, p_b: &Vector3<T>) -> Vector3<T> {
        self.rotation * p_b + self.translation
    }

    /// A point given in A, in B: `Rᵀ (p_A − p)`.
    #[inline]
    pub fn inv_act_point(&self, p_a: &Vector3<T>) -> Vector3<T> {
        self.rotation.tr_mul(&(p_a - self.translation))
    }

    /// A free vector (direction) given in B, in A: `R v_B`.
    #[inline]
    pub fn act_vector(&self, v_b: &Vector3<T>) -> Vector3<T> {
        self.rotation * v_b
    }

    /// A free vector given in A, in B: `Rᵀ v_A`.
    #[inline]
    pub fn inv_act_vector(&self, v_a: &Vector3<T>) -> Vector3<T> {
        self.rotation.tr_mul(v_a)
    }

    /// `X · m`: a motion expressed in B, expressed in A.
    #[inline]
    pub fn act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let w = self.rotation * m.angular;
        let v = self.rotation * m.linear + self.translation.cross(&w);
        Motion::new(w, v)
    }

    /// `X⁻¹ · m`: a motion expressed in A, expressed in B.
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let w = self.rotation.tr_mul(&m.angular);
        let v = self
            .rotation
            .tr_mul(&(m.linear - self.translation.cross(&m.angular)));
        Motion::new(w, v)
    }

    /// `X* · f`: a force expressed in B, expressed in A.
    #[inline]
    pub fn act_force(&self, f: &Force<T>) -> Force<T> {
        let lin = self.rotation * f.linear;
        let ang = self.rotation * f.angular + self.translation.cross(&lin);
        Force::new(ang, lin)
    }

    /// `X*⁻¹ · f = Xᵀ · f`: a force expressed in A, expressed in B.
    #[inline]
    pub fn inv_act_force(&self, f: &Force<T>) -> Force<T> {
        let lin = self.rotation.tr_mul(&f.linear);
        let ang = self
            .rotation
            .tr_mul(&(f.angular - self.translation.cross(&f.linear)));
        Force::new(ang, lin)
    }

    /// An inertia expressed in B, expressed in A (`X* I X⁻¹`): mass unchanged,
    /// `c_A = R c_B + p`, `I_c,A = R I_c,B Rᵀ`.
    #[inline]
    pub fn act_inertia(&self, inertia: &Inertia<T>) -> Inertia<T> {
        Inertia {
            mass: inertia.mass,
            com: self.act_point(&inertia.com),
            rot_inertia_com: self.rotation * inertia.rot_inertia_com * self.rotation.transpose(),
        }
    }

    /// An inertia expressed in A, expressed in B.
    #[inline]
    pub fn inv_act_inertia(&self, inertia: &Inertia<T>) -> Inertia<T> {
        Inertia {
            mass: inertia.mass,
            com: self.inv_act_point(&inertia.com),
            rot_inertia_com: self.rotation.transpose() * inertia.rot_inertia_com * self.rotation,
        }
    }

    /// The 6×6 matrix of `X ·` on [angular; linear] motion vectors:
    /// `[[R, 0], [[p]× R, R]]`.
    pub fn motion_matrix(&self) -> Matrix6<T> {
        let mut m = Matrix6::zeros();
        let px_r = skew(&self.translation) * self.rotation;
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&px_r);
        m
    }

    /// The 6×6 matrix of `X* ·` on [angular; linear] force vectors:
    /// `[[R, [p]× R], [0, R]]` (the inverse transpose of [`motion_matrix`](Self::motion_matrix)).
    pub fn force_matrix(&self) -> Matrix6<T> {
        let mut m = Matrix6::zeros();
        let px_r = skew(&self.translation) * self.rotation;
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&px_r);
        m
    }

    /// The same transform as an nalgebra `Isometry3` (rotation converted to a unit
    /// quaternion; allocation-free).
    pub fn to_isometry(&self) -> nalgebra::Isometry3<T> {
        let rot = Rotation3::from_matrix_unchecked(self.rotation);
        nalgebra::Isometry3::from_parts(
            self.translation.into(),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }

    /// The transform of an nalgebra `Isometry3`.
    pub fn from_isometry(iso: &nalgebra::Isometry3<T>) -> Self {
        Self::new(
            iso.rotation.to_rotation_matrix().into_inner(),
            iso.translation.vector,
        )
    }
}

impl Transform<f64> {
    /// The transform of a URDF `<origin xyz="…" rpy="…">` (m, rad; rpy as in
    /// [`rpy_to_matrix`]).
    #[inline]
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self::new(
            rpy_to_matrix(rpy[0], rpy[1], rpy[2]),
            Vector3::new(xyz[0], xyz[1], xyz[2]),
        )
    }

    /// The transform in the scalar `T` ([`Real::of_f64`] entrywise; the identity for
    /// `f64`, a constant for dual numbers).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    #[inline(always)]
    pub fn cast<T: Real>(&self) -> Transform<T> {
        Transform::new(
            self.rotation.map(T::of_f64),
            self.translation.map(T::of_f64),
        )
    }
}

impl<T: Real> Mul for Transform<T> {
    type Output = Transform<T>;
    /// [`Transform::compose`].
    #[inline]
    fn mul(self, rhs: Transform<T>) -> Transform<T> {
        self.compose(&rhs)
    }
}

impl<T: Real> Mul<&Transform<T>> for &Transform<T> {
    type Output = Transform<T>;
    /// [`Transform::compose`].
    #[inline]
    fn mul(self, rhs: &Transform<T>) -> Transform<T> {
        self.compose(rhs)
    }
}

/// A spatial motion vector `(ω, v)`, ordered [angular; linear]: angular velocity (rad/s)
/// and the linear velocity (m/s) of the body point at the origin of the frame it is
/// expressed in (or the corresponding accelerations, rad/s², m/s²). `T`: any [`Real`]
/// (`f64` by default, `f32`, dual numbers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion<T = f64> {
    /// Angular part ω.
    pub angular: Vector3<T>,
    /// Linear part v.
    pub linear: Vector3<T>,
}

impl<T: Real> Default for Motion<T> {
    /// The zero vector.
    fn default() -> Self {
        Self::zero()
    }
}

impl<T: Real> Motion<T> {
    /// A motion from its angular and linear parts.
    #[inline]
    pub fn new(angular: Vector3<T>, linear: Vector3<T>) -> Self {
        Self { angular, linear }
    }

    /// The zero motion.
    #[inline]
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// From a 6-vector `[ω; v]`.
    #[inline]
    pub fn from_vector6(x: &Vector6<T>) -> Self {
        Self::new(
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        )
    }

    /// As a 6-vector `[ω; v]`.
    #[inline]
    pub fn to_vector6(&self) -> Vector6<T> {
        let (w, v) = (&self.angular, &self.linear);
        Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z)
    }

    /// The motion cross product `self × m = (ω × ω_m, ω × v_m + v × ω_m)`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            self.angular.cross(&m.angular),
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        )
    }

    /// The force cross product `self ×* f = (ω × n + v × f, ω × f)`.
    #[inline]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            self.angular.cross(&f.linear),
        )
    }

    /// The power pairing `m · f = ω · n + v · f` (W when m is a velocity and f a force).
    #[inline]
    pub fn dot(&self, f: &Force<T>) -> T {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }

    /// Linear velocity of the body point at `r` (m, same coordinates as the motion's
    /// origin): `v + ω × r`.
    #[inline]
    pub fn linear_at(&self, r: &Vector3<T>) -> Vector3<T> {
        self.linear + self.angular.cross(r)
    }
}

/// A spatial force vector `(n, f)`, ordered [angular; linear]: the moment about the origin
/// of the frame it is expressed in (N·m) and the force (N) (or a momentum). `T`: any
/// [`Real`] (`f64` by default, `f32`, dual numbers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Force<T = f64> {
    /// Moment n about the frame origin.
    pub angular: Vector3<T>,
    /// Force f.
    pub linear: Vector3<T>,
}

impl<T: Real> Default for Force<T> {
    /// The zero vector.
    fn default() -> Self {
        Self::zero()
    }
}

impl<T: Real> Force<T> {
    /// A force from its moment and linear parts.
    #[inline]
    pub fn new(angular: Vector3<T>, linear: Vector3<T>) -> Self {
        Self { angular, linear }
    }

    /// The zero force.
    #[inline]
    pub fn zero() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// From a 6-vector `[n; f]`.
    #[inline]
    pub fn from_vector6(x: &Vector6<T>) -> Self {
        Self::new(
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        )
    }

    /// As a 6-vector `[n; f]`.
    #[inline]
    pub fn to_vector6(&self) -> Vector6<T> {
        let (n, f) = (&self.angular, &self.linear);
        Vector6::new(n.x, n.y, n.z, f.x, f.y, f.z)
    }
}

macro_rules! spatial_ops {
    ($t:ident) => {
        impl<T: Real> Add for $t<T> {
            type Output = $t<T>;
            #[inline]
            fn add(self, rhs: $t<T>) -> $t<T> {
                $t::new(self.angular + rhs.angular, self.linear + rhs.linear)
            }
        }
        impl<T: Real> Sub for $t<T> {
            type Output = $t<T>;
            #[inline]
            fn sub(self, rhs: $t<T>) -> $t<T> {
                $t::new(self.angular - rhs.angular, self.linear - rhs.linear)
            }
        }
        impl<T: Real> Neg for $t<T> {
            type Output = $t<T>;
            #[inline]
            fn neg(self) -> $t<T> {
                $t::new(-self.angular, -self.linear)
            }
        }
        impl<T: Real> AddAssign for $t<T> {
            #[inline]
            fn add_assign(&mut self, rhs: $t<T>) {
                self.angular += rhs.angular;
                self.linear += rhs.linear;
            }
        }
        impl<T: Real> SubAssign for $t<T> {
            #[inline]
            fn sub_assign(&mut self, rhs: $t<T>) {
                self.angular -= rhs.angular;
                self.linear -= rhs.linear;
            }
        }
        impl<T: Real> Mul<T> for $t<T> {
            type Output = $t<T>;
            #[inline]
            fn mul(self, s: T) -> $t<T> {
                $t::new(self.angular * s, self.linear * s)
            }
        }
    };
}
spatial_ops!(Motion);
spatial_ops!(Force);

/// A spatial (rigid-body) inertia: mass, centre of mass and rotational inertia about the
/// centre of mass, all expressed in one frame F. `T`: any [`Real`] (`f64` by default, `f32`,
/// dual numbers); a model's inertias are `Inertia<f64>` ([`Inertia::cast`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia<T = f64> {
    /// Mass m, kg (≥ 0).
    pub mass: T,
    /// Centre of mass c in F, m.
    pub com: Vector3<T>,
    /// Rotational inertia about the COM, axes of F, kg·m² (symmetric).
    pub rot_inertia_com: Matrix3<T>,
}

impl<T: Real> Default for Inertia<T> {
    fn default() -> Self {
        Self::zero()
    }
}

impl<T: Real> Inertia<T> {
    /// The inertia of nothing (mass 0).
    #[inline]
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            com: Vector3::zeros(),
            rot_inertia_com: Matrix3::zeros(),
        }
    }

    /// An inertia from mass (kg), COM (m) and rotational inertia about the COM (kg·m²).
    /// No validation (the URDF loader validates).
    #[inline]
    pub fn new(mass: T, com: Vector3<T>, rot_inertia_com: Matrix3<T>) -> Self {
        Self {
            mass,
            com,
            rot_inertia_com,
        }
    }

    /// The momentum `h = I m` of a body moving with `m`:
    /// `h_lin = mass (v − c × ω)`, `h_ang = I_c ω + c × h_lin`.
    #[inline]
    pub fn act_motion(&self, m: &Motion<T>) -> Force<T> {
        let lin = (m.linear - self.com.cross(&m.angular)) * self.mass;
        let ang = self.rot_inertia_com * m.angular + self.com.cross(&lin);
        Force::new(ang, lin)
    }

    /// Rotational inertia about the frame origin, `I_c + m ([c]×)ᵀ [c]×` (parallel axes).
    #[inline]
    pub fn rot_inertia_origin(&self) -> Matrix3<T> {
        let c = &self.com;
        let cc = c.dot(c);
        self.rot_inertia_com + (Matrix3::identity() * cc - c * c.transpose()) * self.mass
    }

    /// Kinetic energy `½ mᵀ I m` (J) of a body moving with `m`.
    #[inline]
    pub fn kinetic_energy(&self, m: &Motion<T>) -> T {
        T::of_f64(0.5) * m.dot(&self.act_motion(m))
    }

    /// The 6×6 matrix on [angular; linear] motion vectors:
    /// `[[I_c + m [c]× [c]×ᵀ, m [c]×], [m [c]×ᵀ, m 1]]`.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let cx = skew(&self.com);
        let mcx = cx * self.mass;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&self.rot_inertia_origin());
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&mcx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&mcx.transpose());
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        out
    }
}

impl Inertia<f64> {
    /// The inertia in the scalar `T` ([`Real::of_f64`] entrywise; the identity for `f64`).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    #[inline(always)]
    pub fn cast<T: Real>(&self) -> Inertia<T> {
        Inertia::new(
            T::of_f64(self.mass),
            self.com.map(T::of_f64),
            self.rot_inertia_com.map(T::of_f64),
        )
    }
}

impl Motion<f64> {
    /// The motion in the scalar `T` ([`Real::of_f64`] entrywise; the identity for `f64`).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    #[inline(always)]
    pub fn cast<T: Real>(&self) -> Motion<T> {
        Motion::new(self.angular.map(T::of_f64), self.linear.map(T::of_f64))
    }
}

impl<T: Real> Add for Inertia<T> {
    type Output = Inertia<T>;
    /// The inertia of two bodies rigidly joined (both expressed in the same frame): masses
    /// add, COMs average by mass, rotational inertias move to the joint COM (parallel axes).
    fn add(self, rhs: Inertia<T>) -> Inertia<T> {
        let mass = self.mass + rhs.mass;
        if mass <= T::zero() {
            // Two massless bodies: keep any rotational inertia they carry, COM at the mean.
            return Inertia::new(
                T::zero(),
                (self.com + rhs.com) * T::of_f64(0.5),
                self.rot_inertia_com + rhs.rot_inertia_com,
            );
        }
        let com = (self.com * self.mass + rhs.com * rhs.mass) / mass;
        let shift = |i: &Inertia<T>| {
            let d = i.com - com;
            (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * i.mass
        };
        let rot = self.rot_inertia_com + shift(&self) + rhs.rot_inertia_com + shift(&rhs);
        Inertia::new(mass, com, rot)
    }
}

impl<T: Real> AddAssign for Inertia<T> {
    fn add_assign(&mut self, rhs: Inertia<T>) {
        *self = *self + rhs;
    }
}

impl<T: Real> Mul<&Motion<T>> for &Inertia<T> {
    type Output = Force<T>;
    /// [`Inertia::act_motion`].
    #[inline]
    fn mul(self, m: &Motion<T>) -> Force<T> {
        self.act_motion(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::assert_close;

    fn sample() -> Transform {
        Transform::from_xyz_rpy([0.3, -0.2, 1.1], [0.4, -1.1, 2.3])
    }

    #[test]
    fn sin_cos2_equals_two_sin_cos_calls_bit_for_bit() {
        let pi = std::f64::consts::PI;
        let mut xs: Vec<f64> = (-3000..=3000).map(|k| k as f64 * 0.00731).collect();
        xs.extend([
            0.0,
            -0.0,
            pi,
            -pi,
            0.25 * pi,
            1e5,
            -2e5,
            f64::NAN,
            f64::INFINITY,
            1e-310,
        ]);
        for (i, &a) in xs.iter().enumerate() {
            let b = xs[(i * 7919 + 13) % xs.len()];
            let [p, q] = sin_cos2([a, b]);
            let (pa, qb) = (sin_cos(a), sin_cos(b));
            for (got, want) in [(p.0, pa.0), (p.1, pa.1), (q.0, qb.0), (q.1, qb.1)] {
                assert!(got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()));
            }
        }
    }

    #[test]
    fn rot_z_quaternion_is_the_rotation_about_z_with_nonnegative_scalar_part() {
        let pi = std::f64::consts::PI;
        let mut angles: Vec<f64> = (-400..=400).map(|k| k as f64 * 0.0157).collect();
        angles.extend([0.0, -0.0, pi, -pi, 0.5 * pi, -0.5 * pi, 1e-300, pi - 1e-12]);
        for phi in angles {
            let (s, c) = sin_cos(phi);
            let q = rot_z_quaternion(c, s);
            let expected = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi);
            assert!(q.angle_to(&expected) < 1e-14, "phi {phi}");
            assert!(q.w >= 0.0, "phi {phi}");
            assert!((q.into_inner().norm() - 1.0).abs() < 4e-16, "phi {phi}");
            assert_eq!((q.i, q.j), (0.0, 0.0));
        }
    }

    #[test]
    fn motion_and_force_matrices_match_the_vector_actions() {
        let x = sample();
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.7, 0.2, 0.9), Vector3::new(3.0, 1.0, -2.0));
        assert_close(
            &(x.motion_matrix() * m.to_vector6()),
            &x.act_motion(&m).to_vector6(),
            1e-12,
        );
        assert_close(
            &(x.force_matrix() * f.to_vector6()),
            &x.act_force(&f).to_vector6(),
            1e-12,
        );
        // power is frame-invariant
        assert!((x.act_motion(&m).dot(&x.act_force(&f)) - m.dot(&f)).abs() <= 1e-12);
    }

    #[test]
    fn inverse_actions_undo_the_actions() {
        let x = sample();
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.7, 0.2, 0.9), Vector3::new(3.0, 1.0, -2.0));
        assert_close(
            &x.inv_act_motion(&x.act_motion(&m)).to_vector6(),
            &m.to_vector6(),
            1e-12,
        );
        assert_close(
            &x.inv_act_force(&x.act_force(&f)).to_vector6(),
            &f.to_vector6(),
            1e-12,
        );
        let p = Vector3::new(0.5, 0.6, -0.7);
        assert_close(&x.inv_act_point(&x.act_point(&p)), &p, 1e-12);
        let id = x.compose(&x.inverse());
        assert_close(&id.rotation, &Matrix3::identity(), 1e-12);
        assert_close(&id.translation, &Vector3::zeros(), 1e-12);
        let y = Transform::from_xyz_rpy([1.0, 2.0, 3.0], [0.1, 0.2, 0.3]);
        let xy = x * y;
        let back = x.inv_compose(&xy);
        assert_close(&back.rotation, &y.rotation, 1e-12);
        assert_close(&back.translation, &y.translation, 1e-12);
    }

    #[test]
    fn inertia_matrix_times_motion_equals_act_motion_and_transforms_covariantly() {
        let i = Inertia::new(
            2.5,
            Vector3::new(0.1, -0.2, 0.3),
            Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.4, -0.03, 0.02, -0.03, 0.5),
        );
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        assert_close(
            &(i.to_matrix() * m.to_vector6()),
            &i.act_motion(&m).to_vector6(),
            1e-12,
        );
        // X*(I m) = (X I) (X m)
        let x = sample();
        let lhs = x.act_force(&i.act_motion(&m));
        let rhs = x.act_inertia(&i).act_motion(&x.act_motion(&m));
        assert_close(&lhs.to_vector6(), &rhs.to_vector6(), 1e-12);
        let back = x.inv_act_inertia(&x.act_inertia(&i));
        assert_close(&back.com, &i.com, 1e-12);
        assert_close(&back.rot_inertia_com, &i.rot_inertia_com, 1e-12);
    }

    #[test]
    fn inertia_sum_equals_sum_of_spatial_matrices() {
        let a = Inertia::new(
            1.5,
            Vector3::new(0.1, 0.0, 0.3),
            Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.25)),
        );
        let b = Inertia::new(
            0.7,
            Vector3::new(-0.4, 0.2, 0.0),
            Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.2, 0.0, 0.0, 0.0, 0.4),
        );
        assert_close(
            &(a + b).to_matrix(),
            &(a.to_matrix() + b.to_matrix()),
            1e-12,
        );
    }

    #[test]
    fn cross_products_are_the_derivative_of_the_transform_action() {
        // d/dt (X(t) m) with Ẋ = X [v]× gives X (v × m); check m × m = 0 and duality.
        let v = Motion::new(Vector3::new(0.3, -0.1, 0.2), Vector3::new(0.5, 0.4, -0.6));
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.7, 0.2, 0.9), Vector3::new(3.0, 1.0, -2.0));
        assert_close(&v.cross_motion(&v).to_vector6(), &Vector6::zeros(), 1e-15);
        // (v × m) · f = −m · (v ×* f)
        assert!((v.cross_motion(&m).dot(&f) - -m.dot(&v.cross_force(&f))).abs() <= 1e-12);
        // finite difference of exp: X(h) = (exp(h [ω]×), h v) acting on m
        let h = 1e-6;
        let xh = Transform::new(
            axis_angle_to_matrix(&v.angular.normalize(), h * v.angular.norm()),
            v.linear * h,
        );
        let fd = (xh.act_motion(&m) - m) * (1.0 / h);
        assert_close(&fd.to_vector6(), &v.cross_motion(&m).to_vector6(), 1e-5);
    }

    #[test]
    fn log3_inverts_axis_angle_including_near_zero_and_pi() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for &theta in &[
            0.0,
            1e-9,
            1e-4,
            0.5,
            2.0,
            3.1,
            std::f64::consts::PI - 1e-6,
            std::f64::consts::PI,
        ] {
            let r = axis_angle_to_matrix(&axis, theta);
            let w = log3(&r);
            let back = if w.norm() > 0.0 {
                axis_angle_to_matrix(&w.normalize(), w.norm())
            } else {
                Matrix3::identity()
            };
            assert_close(&back, &r, 1e-9);
            assert!((w.norm() - theta).abs() <= 1e-9);
        }
    }

    #[test]
    fn fast_sin_cos_matches_std_to_an_ulp_scale() {
        let mut x = -2.0e5;
        let mut worst = 0.0_f64;
        while x < 2.0e5 {
            for y in [x, x * 1e-3, x * 1e-5, x * 1e-9] {
                let (s, c) = sin_cos(y);
                let (s0, c0) = y.sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
            x += 0.637_137_17;
        }
        assert!(worst < 4e-16, "worst error {worst:e}");
        for y in [
            0.0,
            -0.0,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            1e300,
        ] {
            let (s, c) = sin_cos(y);
            assert!((s - y.sin()).abs() < 4e-16 && (c - y.cos()).abs() < 4e-16);
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
    }

    #[test]
    fn rpy_is_z_then_y_then_x_fixed_axes() {
        let (r, p, y) = (0.2, -0.4, 1.3);
        let ex = axis_angle_to_matrix(&Vector3::x(), r);
        let ey = axis_angle_to_matrix(&Vector3::y(), p);
        let ez = axis_angle_to_matrix(&Vector3::z(), y);
        assert_close(&rpy_to_matrix(r, p, y), &(ez * ey * ex), 1e-14);
    }

    #[test]
    fn isometry_round_trip_preserves_the_transform() {
        let x = sample();
        let back = Transform::from_isometry(&x.to_isometry());
        assert_close(&back.rotation, &x.rotation, 1e-12);
        assert_close(&back.translation, &x.translation, 1e-12);
    }
}
