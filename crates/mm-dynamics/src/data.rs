//! [`DynamicsData`]: every buffer the tree algorithms need, made once from a [`Model`].
//!
//! The Model/Data split: the kinematic tree
//! [`mm_kinematics::tree::Model`] is immutable; a `DynamicsData` made by
//! [`DynamicsData::new`] holds the per-body spatial quantities, one buffer per joint-space
//! result (τ, G, C v, M, q̈, C) and the free-fall acceleration. The algorithms
//! ([`crate::rnea()`], [`crate::crba()`], [`crate::aba()`], …) write into it and return a
//! reference to their result; their `_into` forms ([`crate::rnea_into()`], …) write the
//! result into a caller's buffer instead. After construction none of them allocates.
//!
//! **Holding several results.** An algorithm borrows the data mutably, so the reference it
//! returns ends the moment the next algorithm runs. Every result has its own buffer,
//! though, and stays readable through the accessors ([`DynamicsData::tau`],
//! [`DynamicsData::g`], [`DynamicsData::cv`], [`DynamicsData::m`], [`DynamicsData::qdd`],
//! [`DynamicsData::c`]) until the same algorithm runs again:
//!
//! ```
//! use mm_dynamics::prelude::*;
//! let model = robots::ur10();
//! let mut data = DynamicsData::new(&model);
//! let (q, v, a) = ([0.1, -1.2, 1.0, 0.3, 0.5, 0.0], [0.2; 6], [0.0; 6]);
//! rnea(&model, &mut data, &q, &v, &a)?;
//! gravity(&model, &mut data, &q)?;
//! coriolis_vector(&model, &mut data, &q, &v)?;
//! let (tau, g, cv) = (data.tau(), data.g(), data.cv());
//! // At zero acceleration, τ = C v + G (three buffers, none overwritten by the others).
//! assert!((tau - (g + cv)).amax() < 1e-9);
//! # Ok::<(), MmError>(())
//! ```
//!
//! **Gravity** is given at construction ([`DynamicsData::with_gravity`]; default
//! [`DEFAULT_GRAVITY_W`] = (0, 0, −9.81) m/s², URDF convention z up) and can be changed with
//! [`DynamicsData::set_gravity`]. It is the acceleration of free fall `g_W` in the world
//! frame W; the planar model uses (0, −9.81, 0).
//!
//! **Scalar.** `DynamicsData<T = f64>` and every tree algorithm are generic over the scalar
//! `T:` [`Real`] of the state (`f64` by default, `f32`, forward-mode dual numbers such as
//! `num_dual::Dual64`; see [`mm_kinematics::scalar`]). The model's parameters (placements,
//! axes, inertias) and the free-fall acceleration stay `f64`; the data holds the per-body
//! constants converted to `T` once, at construction. [`DynamicsData::new`] makes `f64`
//! buffers; [`DynamicsData::for_model`] those of any scalar:
//!
//! ```
//! use mm_dynamics::prelude::*;
//! use mm_dynamics::mm_kinematics::num_dual::Dual64;
//!
//! let model = robots::ur10();
//! let mut data = DynamicsData::<Dual64>::for_model(&model);
//! // ∂τ/∂q_1 by one forward-mode pass: seed q_1 with a unit derivative.
//! let q: Vec<Dual64> = [0.1, -1.2, 1.0, 0.3, 0.5, 0.0]
//!     .iter()
//!     .enumerate()
//!     .map(|(k, &x)| Dual64::new(x, if k == 1 { 1.0 } else { 0.0 }))
//!     .collect();
//! let v = vec![Dual64::from(0.2); 6];
//! let a = vec![Dual64::from(0.0); 6];
//! let tau = rnea(&model, &mut data, &q, &v, &a)?;
//! let dtau_dq1: Vec<f64> = tau.iter().map(|t| t.eps).collect();
//! assert!(dtau_dq1.iter().any(|d| d.abs() > 1.0));
//! # Ok::<(), MmError>(())
//! ```
#![allow(non_snake_case)]

use crate::crba::{InertiaKind, PointInertia};
use mm_core::validate::{check_finite, check_len};
use mm_core::MmError;
use mm_kinematics::algebra::{Force, Inertia, Motion, Transform};
use mm_kinematics::scalar::{check_vec, Real};
use mm_kinematics::tree::{Joint, Model};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

/// Default gravity of URDF models: free-fall acceleration in W, m/s² (z up).
pub const DEFAULT_GRAVITY_W: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// The motion subspace of a 1-DoF joint in its body frame, with a fast path when the axis
/// is a coordinate axis (the common case in URDF files).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Subspace<T = f64> {
    /// Revolute about `sign · e_k` (`k` ∈ {0, 1, 2}).
    RevoluteAxis(usize, T),
    /// Prismatic along `sign · e_k`.
    PrismaticAxis(usize, T),
    /// Any other joint: the 6-vector `S = [angular; linear]`.
    General(Motion<T>),
}

impl Subspace<f64> {
    /// The subspace of `joint` (an axis-aligned fast path when the axis is ±e_k).
    pub(crate) fn of(joint: &Joint) -> Self {
        let axis = joint.axis();
        let aligned =
            (0..3).find(|&k| (0..3).all(|j| j == k || axis[j] == 0.0) && axis[k].abs() == 1.0);
        match (joint, aligned) {
            (Joint::Revolute { .. }, Some(k)) => Subspace::RevoluteAxis(k, axis[k]),
            (Joint::Prismatic { .. }, Some(k)) => Subspace::PrismaticAxis(k, axis[k]),
            _ => Subspace::General(joint.motion_subspace()),
        }
    }

    /// The same subspace in the scalar `T`.
    pub(crate) fn cast<T: Real>(&self) -> Subspace<T> {
        match *self {
            Subspace::RevoluteAxis(k, s) => Subspace::RevoluteAxis(k, T::of_f64(s)),
            Subspace::PrismaticAxis(k, s) => Subspace::PrismaticAxis(k, T::of_f64(s)),
            Subspace::General(m) => Subspace::General(m.cast()),
        }
    }
}

impl<T: Real> Subspace<T> {
    /// `S · f` (the joint component of a force).
    #[inline(always)]
    pub(crate) fn dot_force(&self, f: &Force<T>) -> T {
        match *self {
            Subspace::RevoluteAxis(k, s) => s * f.angular[k],
            Subspace::PrismaticAxis(k, s) => s * f.linear[k],
            Subspace::General(m) => m.dot(f),
        }
    }

    /// `S · x` for a 6-vector in [angular; linear] order.
    #[inline(always)]
    pub(crate) fn dot6(&self, x: &Vector6<T>) -> T {
        match *self {
            Subspace::RevoluteAxis(k, s) => s * x[k],
            Subspace::PrismaticAxis(k, s) => s * x[3 + k],
            Subspace::General(m) => m.to_vector6().dot(x),
        }
    }

    /// `S · qd` as a motion.
    #[inline(always)]
    pub(crate) fn motion(&self, qd: T) -> Motion<T> {
        let mut m = Motion::zero();
        self.add_to(&mut m, qd);
        m
    }

    /// `m += S · qd`.
    #[inline(always)]
    pub(crate) fn add_to(&self, m: &mut Motion<T>, qd: T) {
        match *self {
            Subspace::RevoluteAxis(k, s) => m.angular[k] += s * qd,
            Subspace::PrismaticAxis(k, s) => m.linear[k] += s * qd,
            Subspace::General(s) => {
                m.angular += s.angular * qd;
                m.linear += s.linear * qd;
            }
        }
    }

    /// `v × (S · qd)`, the velocity-product acceleration of the joint; for a unit axis
    /// `e_k` only the two non-zero components of each cross product are formed.
    #[inline(always)]
    pub(crate) fn cross_from(&self, v: &Motion<T>, qd: T) -> Motion<T> {
        match *self {
            // (ω, u) × (w e_k, 0) = (ω × w e_k, u × w e_k)
            Subspace::RevoluteAxis(k, s) => {
                let w = s * qd;
                Motion::new(cross_unit(&v.angular, k, w), cross_unit(&v.linear, k, w))
            }
            // (ω, u) × (0, w e_k) = (0, ω × w e_k)
            Subspace::PrismaticAxis(k, s) => {
                Motion::new(Vector3::zeros(), cross_unit(&v.angular, k, s * qd))
            }
            Subspace::General(_) => v.cross_motion(&self.motion(qd)),
        }
    }

    /// `A S` for a 6×6 matrix `A` (a column pick for axis-aligned joints).
    #[inline(always)]
    pub(crate) fn mat_mul(&self, a: &Matrix6<T>) -> Vector6<T> {
        match *self {
            Subspace::RevoluteAxis(k, s) => a.column(k) * s,
            Subspace::PrismaticAxis(k, s) => a.column(3 + k) * s,
            Subspace::General(m) => a * m.to_vector6(),
        }
    }
}

/// `a × (w e_k)` for the unit vector `e_k` of axis `k`.
#[inline(always)]
fn cross_unit<T: Real>(a: &Vector3<T>, k: usize, w: T) -> Vector3<T> {
    let z = T::zero();
    match k {
        0 => Vector3::new(z, a.z * w, -a.y * w),
        1 => Vector3::new(-a.z * w, z, a.x * w),
        _ => Vector3::new(a.y * w, -a.x * w, z),
    }
}

/// The per-body buffers of the sweeps (everything of a [`DynamicsData`] but its joint-space
/// results), a separate struct so that an algorithm can sweep through it while writing its
/// result into a result buffer of the same `DynamicsData` or into a caller's buffer.
#[derive(Debug, Clone)]
pub(crate) struct Sweeps<T = f64> {
    /// Motion subspace per body (constant, from the model).
    pub(crate) S: Vec<Subspace<T>>,
    /// Parent of each body (`usize::MAX` = world), copied for tight loops.
    pub(crate) parent: Vec<usize>,
    /// `X_PB(q)`: body placement in its parent (or in W).
    pub(crate) X_PB: Vec<Transform<T>>,
    /// `X_WB(q)`: body placement in W (only algorithms that need it fill it).
    pub(crate) X_WB: Vec<Transform<T>>,
    /// Spatial velocity of each body.
    pub(crate) vel: Vec<Motion<T>>,
    /// Spatial acceleration of each body (including −g at the root in RNEA/ABA).
    pub(crate) acc: Vec<Motion<T>>,
    /// Body forces (RNEA), articulated bias forces (ABA).
    pub(crate) force: Vec<Force<T>>,
    /// External wrenches on each body, in its frame (environment on robot).
    pub(crate) f_ext: Vec<Force<T>>,
    /// Body inertias in the body frames (constant, copied from the model for tight loops).
    pub(crate) inertia_B: Vec<Inertia<T>>,
    /// How each body inertia enters the CRBA (zero / diagonal / full; constant).
    pub(crate) inertia_kind: Vec<InertiaKind>,
    /// Body inertias as 6×6 matrices (constant, from the model).
    pub(crate) I6_body: Vec<Matrix6<T>>,
    /// Composite rigid-body inertias (CRBA), world axes, about the CRBA reference point (`crba_ref`).
    pub(crate) Ic: Vec<PointInertia<T>>,
    /// Motion subspaces in world axes about the CRBA reference point.
    pub(crate) S_W: Vec<Motion<T>>,
    /// The body whose origin is the reference point of the CRBA: the first body with
    /// non-zero inertia (0 if there is none).
    pub(crate) crba_ref: usize,
    /// Velocity index of each body, copied for tight loops.
    pub(crate) idx_v: Vec<usize>,
    /// The bodies form one serial chain (body i's parent is i − 1): every entry of M is a
    /// (body, ancestor) entry, so the CRBA need not zero M first.
    pub(crate) chain: bool,
    /// Workspace of the forward kinematics (`mm_kinematics::tree::fk`; CRBA).
    pub(crate) kin: mm_kinematics::tree::Data<T>,
    /// 6×6 articulated inertias (ABA), world-frame composite inertias (Coriolis matrix).
    pub(crate) inertia6: Vec<Matrix6<T>>,
    /// Velocity-product accelerations `c_i` (ABA).
    pub(crate) c: Vec<Motion<T>>,
    /// `U_i = IA_i S_i` (ABA); world-frame `S_i` (Coriolis matrix).
    pub(crate) U: Vec<Vector6<T>>,
    /// `D_i = S_iᵀ U_i` (ABA).
    pub(crate) D: Vec<T>,
    /// `u_i = τ_i − S_iᵀ p_i` (ABA).
    pub(crate) u: Vec<T>,
    /// World-frame `Ṡ_i` (Coriolis matrix).
    pub(crate) dS: Vec<Vector6<T>>,
    /// World-frame composite Coriolis matrices `B_i` (Coriolis matrix).
    pub(crate) B: Vec<Matrix6<T>>,
}

impl<T: Real> Sweeps<T> {
    fn new(model: &Model) -> Self {
        let n = model.nbodies();
        let bodies = model.bodies();
        Self {
            S: bodies
                .iter()
                .map(|b| Subspace::of(b.joint()).cast())
                .collect(),
            parent: bodies
                .iter()
                .map(|b| b.parent().unwrap_or(usize::MAX))
                .collect(),
            X_PB: vec![Transform::identity(); n],
            X_WB: vec![Transform::identity(); n],
            vel: vec![Motion::zero(); n],
            acc: vec![Motion::zero(); n],
            force: vec![Force::zero(); n],
            f_ext: vec![Force::zero(); n],
            inertia_B: bodies.iter().map(|b| b.inertia().cast()).collect(),
            inertia_kind: bodies
                .iter()
                .map(|b| InertiaKind::of(b.inertia()))
                .collect(),
            I6_body: bodies
                .iter()
                .map(|b| b.inertia().to_matrix().map(T::of_f64))
                .collect(),
            Ic: vec![PointInertia::zero(); n],
            S_W: vec![Motion::zero(); n],
            crba_ref: bodies
                .iter()
                .position(|b| InertiaKind::of(b.inertia()) != InertiaKind::Empty)
                .unwrap_or(0),
            idx_v: bodies.iter().map(|b| b.idx_v()).collect(),
            chain: bodies
                .iter()
                .enumerate()
                .all(|(i, b)| b.parent() == i.checked_sub(1)),
            kin: mm_kinematics::tree::Data::for_model(model),
            inertia6: vec![Matrix6::zeros(); n],
            c: vec![Motion::zero(); n],
            U: vec![Vector6::zeros(); n],
            D: vec![T::zero(); n],
            u: vec![T::zero(); n],
            dS: vec![Vector6::zeros(); n],
            B: vec![Matrix6::zeros(); n],
        }
    }

    /// Computes `X_PB(q)` for every body.
    #[inline]
    pub(crate) fn placements(&mut self, model: &Model, q: &[T]) {
        for (x, b) in self.X_PB.iter_mut().zip(model.bodies()) {
            *x = b.parent_placement(q[b.idx_q()]);
        }
    }

    /// Computes `X_WB(q)` from `X_PB` (call [`placements`](Self::placements) first).
    #[inline]
    pub(crate) fn world_placements(&mut self) {
        for i in 0..self.X_PB.len() {
            let p = self.parent[i];
            self.X_WB[i] = if p == usize::MAX {
                self.X_PB[i]
            } else {
                self.X_WB[p].compose(&self.X_PB[i])
            };
        }
    }
}

/// Buffers of the tree dynamics algorithms for one [`Model`]; see the [module docs](self).
///
/// Per body (arrays of length `model.nbodies()`): placements, spatial velocities and
/// accelerations, body forces, composite and articulated inertias. Joint space: one result
/// buffer per quantity — τ ([`tau`](Self::tau)), G ([`g`](Self::g)), C v
/// ([`cv`](Self::cv)), M ([`m`](Self::m)), q̈ ([`qdd`](Self::qdd)), C ([`c`](Self::c)) —
/// so that results of different algorithms can be read together.
///
/// `T` is the scalar of the state and of every result (`f64` by default; `f32`, dual
/// numbers: see the [module docs](self)); gravity and the model's parameters are `f64`.
#[derive(Debug, Clone)]
pub struct DynamicsData<T = f64> {
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    pub(crate) gravity_W: Vector3<f64>,
    /// The per-body buffers of the sweeps.
    pub(crate) w: Sweeps<T>,
    /// τ of [`crate::rnea()`] / [`crate::rnea_with_wrenches()`].
    pub(crate) tau: DVector<T>,
    /// G(q) of [`crate::gravity()`].
    pub(crate) g: DVector<T>,
    /// C(q, v) v of [`crate::coriolis_vector()`].
    pub(crate) cv: DVector<T>,
    /// M(q) of [`crate::crba()`].
    pub(crate) M: DMatrix<T>,
    /// q̈ of [`crate::aba()`] / [`crate::forward_dynamics_crba()`].
    pub(crate) qdd: DVector<T>,
    /// C(q, v) of [`crate::coriolis_matrix()`].
    pub(crate) C: DMatrix<T>,
    /// The `LᵀDL` factor of M of [`crate::forward_dynamics_crba()`] (its own buffer, so that
    /// [`m`](Self::m) keeps the last result of [`crate::crba()`]).
    pub(crate) ltdl: DMatrix<T>,
}

impl DynamicsData<f64> {
    /// `f64` buffers for `model` with gravity [`DEFAULT_GRAVITY_W`] (for another scalar:
    /// [`DynamicsData::for_model`]).
    ///
    /// Every model is accepted: inverse dynamics, M, C and G exist for any tree. Forward
    /// dynamics needs an invertible M; [`crate::check_model()`] tells (by joint and link
    /// name) whether some joint moves no mass, in which case M is singular at every `q`.
    pub fn new(model: &Model) -> Self {
        Self::for_model(model)
    }

    /// `f64` buffers for `model` with free-fall acceleration `gravity_W` (m/s², in W; for
    /// another scalar: [`DynamicsData::for_model`] and [`DynamicsData::set_gravity`]).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if an entry of `gravity_W` is NaN/inf.
    pub fn with_gravity(model: &Model, gravity_W: Vector3<f64>) -> Result<Self, MmError> {
        let mut d = Self::new(model);
        d.set_gravity(gravity_W)?;
        Ok(d)
    }
}

impl<T: Real> DynamicsData<T> {
    /// Buffers for `model` in the scalar `T` with gravity [`DEFAULT_GRAVITY_W`], e.g.
    /// `DynamicsData::<f32>::for_model(&model)` ([`DynamicsData::new`] is the `f64` form).
    pub fn for_model(model: &Model) -> Self {
        let nv = model.nv();
        Self {
            nq: model.nq(),
            nv,
            gravity_W: DEFAULT_GRAVITY_W,
            w: Sweeps::new(model),
            tau: DVector::zeros(nv),
            g: DVector::zeros(nv),
            cv: DVector::zeros(nv),
            M: DMatrix::zeros(nv, nv),
            qdd: DVector::zeros(nv),
            C: DMatrix::zeros(nv, nv),
            ltdl: DMatrix::zeros(nv, nv),
        }
    }

    /// Sets the free-fall acceleration `g_W` (m/s², in W).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if an entry is NaN/inf (the old value is kept).
    pub fn set_gravity(&mut self, gravity_W: Vector3<f64>) -> Result<(), MmError> {
        check_finite("gravity", gravity_W.as_slice())?;
        self.gravity_W = gravity_W;
        Ok(())
    }

    /// The free-fall acceleration `g_W` in W, m/s² (not the joint-space gravity vector G(q),
    /// which is [`g`](Self::g)).
    pub fn gravity_w(&self) -> &Vector3<f64> {
        &self.gravity_W
    }

    /// Number of velocity coordinates nv (the length of every joint-space result).
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// The last τ of [`crate::rnea()`] or [`crate::rnea_with_wrenches()`] (len nv; N·m, N).
    pub fn tau(&self) -> &DVector<T> {
        &self.tau
    }

    /// The last gravity vector G(q) of [`crate::gravity()`] (len nv; N·m, N).
    pub fn g(&self) -> &DVector<T> {
        &self.g
    }

    /// The last Coriolis and centrifugal vector C(q, v) v of [`crate::coriolis_vector()`]
    /// (len nv; N·m, N).
    pub fn cv(&self) -> &DVector<T> {
        &self.cv
    }

    /// The last mass matrix M(q) of [`crate::crba()`] (nv × nv; kg·m², kg·m, kg).
    pub fn m(&self) -> &DMatrix<T> {
        &self.M
    }

    /// The last joint accelerations of [`crate::aba()`], [`crate::aba_with_wrenches()`] or
    /// [`crate::forward_dynamics_crba()`] (len nv; rad/s², m/s²).
    pub fn qdd(&self) -> &DVector<T> {
        &self.qdd
    }

    /// The last Coriolis matrix C(q, v) of [`crate::coriolis_matrix()`] (nv × nv).
    pub fn c(&self) -> &DMatrix<T> {
        &self.C
    }

    /// Errors unless `data` was made for a model of this size.
    pub(crate) fn check_sizes(&self, model: &Model) -> Result<(), MmError> {
        check_len("data.nbodies", self.w.S.len(), model.nbodies())?;
        check_len("data.nv", self.nv, model.nv())?;
        check_len("data.nq", self.nq, model.nq())
    }

    /// Checks `q` (len nq) and the data/model sizes.
    pub(crate) fn check_q(&self, model: &Model, q: &[T]) -> Result<(), MmError> {
        self.check_sizes(model)?;
        check_vec("q", q, self.nq)
    }
}

/// Errors unless the caller's vector `out` has length `n`.
pub(crate) fn check_out_vec<T>(out: &DVector<T>, n: usize) -> Result<(), MmError> {
    check_len("out", out.len(), n)
}

/// Errors unless the caller's matrix `out` is `n × n`.
pub(crate) fn check_out_mat<T>(out: &DMatrix<T>, n: usize) -> Result<(), MmError> {
    check_len("out.rows", out.nrows(), n)?;
    check_len("out.cols", out.ncols(), n)
}
