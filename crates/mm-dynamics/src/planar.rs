//! The thesis' closed-form dynamics of the planar 3-DoF mobile manipulator (§3.1.2).
//!
//! Coordinates `q = [q1, q2, x_b]` (thesis Eq. 3.11): two revolute arm joints (rad) and the
//! base position along x_W (m). The robot moves in the vertical x-y plane of W, gravity
//! acts along −y_W with magnitude `g` (default 9.81 m/s²).
//!
//! Lagrange's equations (Eq. 3.7, 3.8) with the potential energy Eq. (3.9) and the kinetic
//! energy Eq. (3.10) give Eq. (3.11):
//!
//! ```text
//! M(q) q̈ + C(q, q̇) q̇ + G(q) = τ − Jᵀ f
//! ```
//!
//! with, writing `a = m1 c1 + m2 l1`, `b = m2 c2`:
//!
//! ```text
//! M11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2)
//! M12 = I2 + m2 (c2² + l1 c2 cos q2)          M22 = I2 + m2 c2²
//! M13 = −a sin q1 − b sin(q1 + q2)            M23 = −b sin(q1 + q2)       M33 = m0 + m1 + m2
//! C1 = −m2 l1 c2 sin q2 (2 q̇1 q̇2 + q̇2²)      C2 = m2 l1 c2 sin q2 q̇1²
//! C3 = −a cos q1 q̇1² − b cos(q1 + q2) (q̇1 + q̇2)²
//! G1 = g (a cos q1 + b cos(q1 + q2))          G2 = g b cos(q1 + q2)       G3 = 0
//! ```
//!
//! **Errata followed**: the thesis labels the entry `M32` as
//! `M_xq1` a second time (it is `M_xq2 = M23`), and prints the COM velocity
//! `ẏ_m2 = −(l1 cos q1 + c2 cos(q1+q2)) q̇1 − …` with a sign slip; the correct
//! `ẏ_m2 = +(l1 cos q1 + c2 cos(q1+q2)) q̇1 + c2 cos(q1+q2) q̇2` is what the printed M, C and
//! G actually follow, and what this module uses.
//!
//! The lateral offset `d` and the height `h` of the arm base do not enter M, C or G (they
//! shift the COMs by constants); `h` enters only the potential energy.
//!
//! Real-time safe: yes — every method works on fixed-size 3-vectors and 3×3 matrices.
//! The [`Dynamics`] methods remember the sines and cosines of the last `q` they saw, so
//! `mass_matrix`, `coriolis` and `gravity` at the same `q` (one integrator stage, one control
//! step) evaluate them once; the results are bit-for-bit those of a fresh evaluation.
//!
//! **Scalar.** The inherent closed forms ([`PlanarDynamics::mass_matrix3`],
//! [`PlanarDynamics::coriolis3`], [`PlanarDynamics::coriolis_matrix3`],
//! [`PlanarDynamics::gravity3`], [`PlanarDynamics::inverse_dynamics3`],
//! [`PlanarDynamics::forward_dynamics3`] and the energies) are generic over the scalar
//! `T:` [`Real`] of the state (`f64`, `f32`, forward-mode dual numbers; see
//! [`mm_kinematics::scalar`]); the lengths, masses, inertias and `g` are `f64` parameters.
//! The [`Dynamics`] implementation is `f64`.
#![allow(non_snake_case)]

use mm_core::validate::{check_len, check_non_negative, check_vec};
use mm_core::{Dynamics, DynamicsWorkspace, MmError};
use mm_kinematics::scalar::Real;
use mm_kinematics::{PlanarInertials, PlanarModel};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::cmp::Ordering;

/// Standard gravity used by default, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The closed-form planar dynamics, Eq. (3.11) with the errata fixed; implements
/// [`mm_core::Dynamics`] with `nv = 3`, `q = [q1, q2, x_b]`.
///
/// Geometry from [`PlanarModel`] (l1; h only for the potential energy), mass properties from
/// [`PlanarInertials`] (the thesis gives none: defaults m0 = 10 kg, m1 = m2 = 5 kg,
/// c_i = l_i / 2, I_i = m_i l_i² / 12), gravity `g` (m/s², along −y_W; default 9.81).
#[derive(Debug, Clone, Copy)]
pub struct PlanarDynamics {
    model: PlanarModel,
    p: PlanarInertials,
    g: f64,
    /// The constant coefficients of M, C and G (derived from the fields above).
    k: Coeffs,
    /// Sines and cosines at the last `q` seen by a [`Dynamics`] method (a cache, not part of
    /// the model: ignored by `PartialEq`).
    trig: Option<([u64; 2], Trig<f64>)>,
}

/// The configuration-independent coefficients of Eq. (3.11): with `a = m1 c1 + m2 l1`,
/// `b = m2 c2` and `k = m2 l1 c2`, `M11 = m11 + 2 k cos q2`, `M12 = m22 + k cos q2`,
/// `M22 = m22`, `M13 = −a sin q1 − b sin q12`, `M23 = −b sin q12`, `M33 = m33`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coeffs<T = f64> {
    a: T,
    b: T,
    k: T,
    m11: T,
    m22: T,
    m33: T,
}

impl Coeffs<f64> {
    /// The coefficients in the scalar `T` (the identity for `f64`).
    #[inline(always)]
    fn cast<T: Real>(&self) -> Coeffs<T> {
        let c = T::of_f64;
        Coeffs {
            a: c(self.a),
            b: c(self.b),
            k: c(self.k),
            m11: c(self.m11),
            m22: c(self.m22),
            m33: c(self.m33),
        }
    }

    fn of(model: &PlanarModel, p: &PlanarInertials) -> Self {
        let l1 = model.l1();
        Self {
            a: p.m1 * p.c1 + p.m2 * l1,
            b: p.m2 * p.c2,
            k: p.m2 * l1 * p.c2,
            m11: p.i1 + p.i2 + p.m1 * p.c1 * p.c1 + p.m2 * (l1 * l1 + p.c2 * p.c2),
            m22: p.i2 + p.m2 * p.c2 * p.c2,
            m33: p.m0 + p.m1 + p.m2,
        }
    }
}

impl PartialEq for PlanarDynamics {
    /// Equal models: geometry, mass properties and gravity (the trigonometric cache is
    /// ignored).
    fn eq(&self, other: &Self) -> bool {
        self.model == other.model && self.p == other.p && self.g == other.g
    }
}

/// `sin`/`cos` of `q1`, `q2` and `q1 + q2` (rad), the only trigonometric terms of M, C, G;
/// those of `q1 + q2` by the angle-addition formulas (two `sin_cos` instead of three; they
/// agree with `(q1 + q2).sin_cos()` to a few ulp).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Trig<T> {
    s1: T,
    c1: T,
    s2: T,
    c2: T,
    s12: T,
    c12: T,
}

impl<T: Real> Trig<T> {
    fn of(q1: T, q2: T) -> Self {
        let [(s1, c1), (s2, c2)] = T::fast_sin_cos2([q1, q2]);
        let s12 = s1 * c2 + c1 * s2;
        let c12 = c1 * c2 - s1 * s2;
        Self {
            s1,
            c1,
            s2,
            c2,
            s12,
            c12,
        }
    }
}

impl Default for PlanarDynamics {
    /// [`PlanarModel::default`] (l1 = l2 = 3.5 m, d = h = 0), [`PlanarInertials::default`],
    /// g = [`STANDARD_GRAVITY`].
    fn default() -> Self {
        let (model, p) = (PlanarModel::default(), PlanarInertials::default());
        Self {
            model,
            p,
            g: STANDARD_GRAVITY,
            k: Coeffs::of(&model, &p),
            trig: None,
        }
    }
}

impl PlanarDynamics {
    /// The dynamics of `model` with mass properties `inertials` and gravity `g` (m/s²,
    /// along −y_W; 0 switches gravity off).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] if [`PlanarInertials::validate`] fails or `g` is not
    /// finite and ≥ 0.
    pub fn new(model: PlanarModel, inertials: PlanarInertials, g: f64) -> Result<Self, MmError> {
        inertials.validate()?;
        check_non_negative("g", g)?;
        Ok(Self {
            model,
            p: inertials,
            g,
            k: Coeffs::of(&model, &inertials),
            trig: None,
        })
    }

    /// The geometry.
    pub fn model(&self) -> &PlanarModel {
        &self.model
    }

    /// The mass properties.
    pub fn inertials(&self) -> &PlanarInertials {
        &self.p
    }

    /// Gravity magnitude along −y_W, m/s².
    pub fn g(&self) -> f64 {
        self.g
    }

    /// Mass matrix M(q), Eq. (3.11) (M23 as in the errata), kg·m² / kg·m / kg.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn mass_matrix3<T: Real>(&self, q: &Vector3<T>) -> Matrix3<T> {
        self.mass_matrix_at(&Trig::of(q[0], q[1]))
    }

    fn mass_matrix_at<T: Real>(&self, t: &Trig<T>) -> Matrix3<T> {
        let Coeffs {
            a,
            b,
            k,
            m11,
            m22,
            m33,
        } = self.k.cast::<T>();
        let m11 = m11 + T::of_f64(2.0) * k * t.c2;
        let m12 = m22 + k * t.c2;
        let m13 = -a * t.s1 - b * t.s12;
        let m23 = -b * t.s12;
        Matrix3::new(m11, m12, m13, m12, m22, m23, m13, m23, m33)
    }

    /// Partial derivatives `∂M/∂q_k` for k = 0, 1 (∂M/∂x_b = 0).
    fn mass_matrix_partials<T: Real>(&self, q: &Vector3<T>) -> [Matrix3<T>; 2] {
        let Coeffs { a, b, k, .. } = self.k.cast::<T>();
        let (c1q, c12, s2q) = (q[0].cos(), (q[0] + q[1]).cos(), q[1].sin());
        let k = k * s2q;
        let d13_1 = -a * c1q - b * c12;
        let d23 = -b * c12;
        let z = T::zero();
        let dq1 = Matrix3::new(z, z, d13_1, z, z, d23, d13_1, d23, z);
        let dq2 = Matrix3::new(T::of_f64(-2.0) * k, -k, d23, -k, z, d23, d23, d23, z);
        [dq1, dq2]
    }

    /// Coriolis and centrifugal vector C(q, q̇) q̇, Eq. (3.11), N·m / N.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn coriolis3<T: Real>(&self, q: &Vector3<T>, qd: &Vector3<T>) -> Vector3<T> {
        self.coriolis_at(&Trig::of(q[0], q[1]), qd)
    }

    fn coriolis_at<T: Real>(&self, t: &Trig<T>, qd: &Vector3<T>) -> Vector3<T> {
        let Coeffs { a, b, k, .. } = self.k.cast::<T>();
        let k = k * t.s2;
        let (w1, w2) = (qd[0], qd[1]);
        Vector3::new(
            -k * (T::of_f64(2.0) * w1 * w2 + w2 * w2),
            k * w1 * w1,
            -a * t.c1 * w1 * w1 - b * t.c12 * (w1 + w2) * (w1 + w2),
        )
    }

    /// Coriolis matrix C(q, q̇) from the Christoffel symbols of M,
    /// `C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k`;
    /// `C(q, q̇) q̇ =` [`coriolis3`](Self::coriolis3) and `Ṁ − 2C` is skew-symmetric.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn coriolis_matrix3<T: Real>(&self, q: &Vector3<T>, qd: &Vector3<T>) -> Matrix3<T> {
        let dm = self.mass_matrix_partials(q);
        // ∂M/∂q_k for k = 0..3 (the third is zero).
        let d = |k: usize, i: usize, j: usize| if k < 2 { dm[k][(i, j)] } else { T::zero() };
        let half = T::of_f64(0.5);
        Matrix3::from_fn(|i, j| {
            (0..3).fold(T::zero(), |acc, k| {
                acc + half * (d(k, i, j) + d(j, i, k) - d(i, j, k)) * qd[k]
            })
        })
    }

    /// Gravity vector G(q) = ∂E_pot/∂q, Eq. (3.11), N·m / N.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn gravity3<T: Real>(&self, q: &Vector3<T>) -> Vector3<T> {
        self.gravity_at(&Trig::of(q[0], q[1]))
    }

    fn gravity_at<T: Real>(&self, t: &Trig<T>) -> Vector3<T> {
        let Coeffs { a, b, .. } = self.k.cast::<T>();
        let g = T::of_f64(self.g);
        Vector3::new(g * (a * t.c1 + b * t.c12), g * b * t.c12, T::zero())
    }

    /// Kinetic energy ½ q̇ᵀ M(q) q̇, Eq. (3.10), J.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn kinetic_energy3<T: Real>(&self, q: &Vector3<T>, qd: &Vector3<T>) -> T {
        T::of_f64(0.5) * qd.dot(&(self.mass_matrix3(q) * qd))
    }

    /// Potential energy `g (m1 y_m1 + m2 y_m2)`, Eq. (3.9), with the heights measured from
    /// the floor (`y_m1 = h + c1 sin q1`, `y_m2 = h + l1 sin q1 + c2 sin(q1 + q2)`); the
    /// base does not contribute (it moves horizontally), J.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn potential_energy3<T: Real>(&self, q: &Vector3<T>) -> T {
        let p = &self.p;
        let c = T::of_f64;
        let h = c(self.model.h());
        let y1 = h + c(p.c1) * q[0].sin();
        let y2 = h + c(self.model.l1()) * q[0].sin() + c(p.c2) * (q[0] + q[1]).sin();
        c(self.g) * (c(p.m1) * y1 + c(p.m2) * y2)
    }

    /// Inverse dynamics `τ = M q̈ + C q̇ + G`, Eq. (3.11) without contact.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    pub fn inverse_dynamics3<T: Real>(
        &self,
        q: &Vector3<T>,
        qd: &Vector3<T>,
        qdd: &Vector3<T>,
    ) -> Vector3<T> {
        self.mass_matrix3(q) * qdd + self.coriolis3(q, qd) + self.gravity3(q)
    }

    /// Forward dynamics `q̈ = M⁻¹ (τ − C q̇ − G)`.
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    ///
    /// # Errors
    /// [`MmError::Singular`] if M is not positive definite (only possible with zero
    /// inertias, e.g. `I_i = c_i = 0`).
    pub fn forward_dynamics3<T: Real>(
        &self,
        q: &Vector3<T>,
        qd: &Vector3<T>,
        tau: &Vector3<T>,
    ) -> Result<Vector3<T>, MmError> {
        self.forward_dynamics_at(&Trig::of(q[0], q[1]), qd, tau)
    }

    fn forward_dynamics_at<T: Real>(
        &self,
        t: &Trig<T>,
        qd: &Vector3<T>,
        tau: &Vector3<T>,
    ) -> Result<Vector3<T>, MmError> {
        let m = self.mass_matrix_at(t);
        let rhs = tau - self.coriolis_at(t, qd) - self.gravity_at(t);
        solve_spd3(&m, &rhs)
    }
}

/// Solves `M x = b` for a symmetric positive definite 3 × 3 `M` (lower triangle read) by
/// eliminating the third coordinate first (for the planar model the base mass `M33`, a
/// constant) and solving the 2 × 2 Schur complement `S = M[0..2, 0..2] − m m ᵀ / M33`
/// (`m = M[0..2, 2]`) by its determinant: two divisions in all.
///
/// # Errors
/// [`MmError::Singular`] (measure: the failing pivot or determinant) unless `M33 > 0`,
/// `S11 > 0` and `det S > 1e-12 · S11 · S22` (M singular or indefinite), or if the
/// solution is not finite.
fn solve_spd3<T: Real>(m: &Matrix3<T>, b: &Vector3<T>) -> Result<Vector3<T>, MmError> {
    let singular = |measure: T| MmError::Singular {
        what: "planar forward dynamics: mass matrix pivot",
        measure: measure.value_f64(),
    };
    let (m11, m21, m31, m22, m32, m33) = (
        m[(0, 0)],
        m[(1, 0)],
        m[(2, 0)],
        m[(1, 1)],
        m[(2, 1)],
        m[(2, 2)],
    );
    // A pivot that is not greater than its bound (or is NaN: incomparable) is singular.
    let positive = |x: T, bound: T| x.partial_cmp(&bound) == Some(Ordering::Greater);
    let zero = T::zero();
    if !positive(m33, zero) {
        return Err(singular(m33));
    }
    let i33 = T::one() / m33;
    let (a, c) = (m31 * i33, m32 * i33);
    let (s11, s12, s22) = (m11 - m31 * a, m21 - m32 * a, m22 - m32 * c);
    let det = s11 * s22 - s12 * s12;
    if !positive(s11, zero) {
        return Err(singular(s11));
    }
    if !positive(det, T::of_f64(1e-12) * s11 * s22) {
        return Err(singular(det));
    }
    let (r1, r2) = (b[0] - a * b[2], b[1] - c * b[2]);
    let inv_det = T::one() / det;
    let x1 = (s22 * r1 - s12 * r2) * inv_det;
    let x2 = (s11 * r2 - s12 * r1) * inv_det;
    let x3 = b[2] * i33 - a * x1 - c * x2;
    let x = Vector3::new(x1, x2, x3);
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(singular(T::of_f64(f64::NAN)))
    }
}

/// Copies a checked slice of length 3 into a `Vector3`.
fn vec3(what: &'static str, x: &[f64]) -> Result<Vector3<f64>, MmError> {
    check_vec(what, x, 3)?;
    Ok(Vector3::new(x[0], x[1], x[2]))
}

impl PlanarDynamics {
    /// The trigonometric terms at `q` (checked, length 3), from the cache when `q1`, `q2`
    /// are bit-for-bit those of the previous call.
    fn trig_cached(&mut self, q: &Vector3<f64>) -> Trig<f64> {
        let key = [q[0].to_bits(), q[1].to_bits()];
        match self.trig {
            Some((k, t)) if k == key => t,
            _ => {
                let t = Trig::of(q[0], q[1]);
                self.trig = Some((key, t));
                t
            }
        }
    }
}

impl Dynamics for PlanarDynamics {
    fn nv(&self) -> usize {
        3
    }

    /// `m` must be 3 × 3 (else [`MmError::DimensionMismatch`]; it is never resized).
    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MmError> {
        let q = vec3("q", q)?;
        check_len("m.rows", m.nrows(), 3)?;
        check_len("m.cols", m.ncols(), 3)?;
        let t = self.trig_cached(&q);
        m.copy_from(&self.mass_matrix_at(&t));
        Ok(())
    }

    fn coriolis(&mut self, q: &[f64], v: &[f64], c: &mut DVector<f64>) -> Result<(), MmError> {
        let q = vec3("q", q)?;
        let v = vec3("v", v)?;
        check_len("c", c.len(), 3)?;
        let t = self.trig_cached(&q);
        c.copy_from(&self.coriolis_at(&t, &v));
        Ok(())
    }

    fn gravity(&mut self, q: &[f64], g: &mut DVector<f64>) -> Result<(), MmError> {
        let q = vec3("q", q)?;
        check_len("g", g.len(), 3)?;
        let t = self.trig_cached(&q);
        g.copy_from(&self.gravity_at(&t));
        Ok(())
    }

    /// `C v + G` from one evaluation of the trigonometric terms (`scratch` unused).
    fn nonlinear_effects(
        &mut self,
        q: &[f64],
        v: &[f64],
        n: &mut DVector<f64>,
        _scratch: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        let q = vec3("q", q)?;
        let v = vec3("v", v)?;
        check_len("n", n.len(), 3)?;
        let t = self.trig_cached(&q);
        n.copy_from(&(self.coriolis_at(&t, &v) + self.gravity_at(&t)));
        Ok(())
    }

    /// The closed form on the stack ([`PlanarDynamics::forward_dynamics3`] with the
    /// trigonometric cache; `ws` unused).
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        _ws: &mut DynamicsWorkspace,
    ) -> Result<(), MmError> {
        let q = vec3("q", q)?;
        let v = vec3("v", v)?;
        let tau = vec3("tau", tau)?;
        check_len("qdd", qdd.len(), 3)?;
        let t = self.trig_cached(&q);
        let a = self.forward_dynamics_at(&t, &v, &tau)?;
        qdd.copy_from_slice(a.as_slice());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_spd3_inverts_spd_matrices_and_rejects_singular_and_indefinite_ones() {
        // A Aᵀ + ε I is SPD; LU (nalgebra) is the independent oracle.
        let mut seed = 7_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
        };
        for _ in 0..200 {
            let a = Matrix3::from_fn(|_, _| next());
            let m = a * a.transpose() + Matrix3::identity() * 1e-3;
            let b = Vector3::new(next(), next(), next());
            let x = solve_spd3(&m, &b).unwrap();
            let oracle = m.lu().solve(&b).unwrap();
            let cond = m.norm() * m.try_inverse().unwrap().norm();
            assert!((x - oracle).amax() <= 1e-14 * cond * (1.0 + oracle.amax()));
            assert!((m * x - b).amax() <= 1e-12 * (1.0 + m.amax() * x.amax()));
        }
        let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let indefinite = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0);
        let nan = Matrix3::new(f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        for m in [singular, indefinite, nan, Matrix3::zeros()] {
            let r = solve_spd3(&m, &Vector3::new(1.0, 2.0, 3.0));
            assert!(matches!(r, Err(MmError::Singular { .. })), "{m} {r:?}");
        }
    }

    #[test]
    fn defaults_are_the_documented_ones() {
        let d = PlanarDynamics::default();
        let p = d.inertials();
        assert_eq!((d.model().l1(), d.model().l2()), (3.5, 3.5));
        assert_eq!((p.m0, p.m1, p.m2), (10.0, 5.0, 5.0));
        assert_eq!((p.c1, p.c2), (1.75, 1.75));
        assert!((p.i1 - 5.0 * 3.5 * 3.5 / 12.0).abs() < 1e-15);
        assert_eq!(d.g(), 9.81);
    }

    #[test]
    fn trait_methods_with_the_trig_cache_equal_fresh_evaluations_bit_for_bit() {
        let mut d = PlanarDynamics::default();
        let fresh = PlanarDynamics::default();
        let qs = [
            [0.3, -1.2, 0.5],
            [0.3, -1.2, 2.0],
            [-2.0, 0.7, 0.5],
            [0.3, -1.2, 0.5],
        ];
        let v = [0.4, -0.9, 0.2];
        let mut m = DMatrix::zeros(3, 3);
        let (mut c, mut g) = (DVector::zeros(3), DVector::zeros(3));
        for q in qs {
            let q3 = Vector3::from(q);
            let v3 = Vector3::from(v);
            d.mass_matrix(&q, &mut m).unwrap();
            d.coriolis(&q, &v, &mut c).unwrap();
            d.gravity(&q, &mut g).unwrap();
            assert_eq!(m.as_slice(), fresh.mass_matrix3(&q3).as_slice());
            assert_eq!(c.as_slice(), fresh.coriolis3(&q3, &v3).as_slice());
            assert_eq!(g.as_slice(), fresh.gravity3(&q3).as_slice());
        }
        assert_eq!(d, fresh);
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let p = PlanarInertials {
            m1: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            PlanarDynamics::new(PlanarModel::default(), p, 9.81),
            Err(MmError::InvalidParameter { name: "m1", .. })
        ));
        assert!(
            PlanarDynamics::new(PlanarModel::default(), PlanarInertials::default(), f64::NAN)
                .is_err()
        );
        assert!(
            PlanarDynamics::new(PlanarModel::default(), PlanarInertials::default(), -1.0).is_err()
        );
    }
}
