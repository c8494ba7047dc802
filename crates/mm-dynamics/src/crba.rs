//! Composite-rigid-body algorithm for the joint-space mass matrix M(q)
//! (Featherstone 2008, Table 6.2), in world-aligned coordinates as Pinocchio's
//! `crba(…, Convention::WORLD)`, exploiting the tree: only the entries of a body and its
//! ancestors are computed, all others are zero.
//!
//! **Frame.** Every spatial quantity is expressed in the axes of W about a reference point
//! `o` = the origin at `q` of the first body with non-zero inertia (for a mobile
//! manipulator: the base, behind its massless x/y/yaw intermediate bodies). Not the world
//! origin: a mobile base 1000 m away would otherwise carry terms of size m·|p|² ≈ 1e6 into
//! the inertias and lose digits of M to cancellation. Motion vectors are `[ω; v_o]`, force
//! vectors `[n_o; f]`.
//!
//! **Algorithm.**
//! 1. Forward kinematics ([`mm_kinematics::tree::fk()`]) gives `X_WB_i = (R_i, p_i)`.
//! 2. Each body inertia (mass `m`, COM `c_B`, `I_c,B` about the COM, in B) is expressed
//!    about `o`: `c = R_i c_B + (p_i − o)`, first moment `h = m c`,
//!    `I_o = R_i I_c,B R_iᵀ + m (|c|² 1 − c cᵀ)`. In this form composite inertias **add**
//!    without any transform: `Ic_parent += Ic_i`, leaves to root.
//! 3. The motion subspace of joint i in W about `o`: revolute `S_i = [a; r × a]`,
//!    prismatic `S_i = [0; a]` with `a` the world axis (`R_i` times the body-frame axis; a
//!    column of `R_i` for axis-aligned joints) and `r = p_i − o` the joint origin.
//! 4. `F_i = Ic_i S_i` (one spatial force), and `M_ij = S_jᵀ F_i` for `j = i` and every
//!    ancestor j of i: a 6-vector dot product per entry, no transform.
//!
//! Real-time safe: yes.
//!
//! Generic over the scalar `T:` [`Real`] of `q` and of the [`DynamicsData`] (`f64` by
//! default, `f32`, dual numbers: a dual `q` seeded along `δ` gives `∂M/∂q · δ`, with `δ = v`
//! the `Ṁ(q, v)` of the Coriolis matrix); the model's inertias are `f64` parameters.
#![allow(non_snake_case)]

use crate::data::{check_out_mat, DynamicsData, Subspace, Sweeps};
use mm_core::MmError;
use mm_kinematics::algebra::{Force, Inertia, Motion, Transform};
use mm_kinematics::scalar::Real;
use mm_kinematics::tree::{fk, Model};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A symmetric 3×3 matrix by its six independent entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sym3<T = f64> {
    pub(crate) xx: T,
    pub(crate) yy: T,
    pub(crate) zz: T,
    pub(crate) xy: T,
    pub(crate) xz: T,
    pub(crate) yz: T,
}

impl<T: Real> Sym3<T> {
    #[inline(always)]
    fn zero() -> Self {
        let z = T::zero();
        Self {
            xx: z,
            yy: z,
            zz: z,
            xy: z,
            xz: z,
            yz: z,
        }
    }

    /// `A w`.
    #[inline(always)]
    pub(crate) fn mul(&self, w: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.xx * w.x + self.xy * w.y + self.xz * w.z,
            self.xy * w.x + self.yy * w.y + self.yz * w.z,
            self.xz * w.x + self.yz * w.y + self.zz * w.z,
        )
    }

    /// `R A Rᵀ` for a symmetric `A` given as a full matrix (only the six independent
    /// entries of the result are formed); `diagonal`: `A` is diagonal (9 instead of 27
    /// products for `R A`).
    #[inline(always)]
    fn rotated(R: &Matrix3<T>, A: &Matrix3<T>, diagonal: bool) -> Self {
        let B = if diagonal {
            Matrix3::from_columns(&[
                R.column(0) * A[(0, 0)],
                R.column(1) * A[(1, 1)],
                R.column(2) * A[(2, 2)],
            ])
        } else {
            R * A
        };
        // B Rᵀ: entry (r, s) = row r of B · row s of R.
        let e = |r: usize, s: usize| {
            B[(r, 0)] * R[(s, 0)] + B[(r, 1)] * R[(s, 1)] + B[(r, 2)] * R[(s, 2)]
        };
        Self {
            xx: e(0, 0),
            yy: e(1, 1),
            zz: e(2, 2),
            xy: e(0, 1),
            xz: e(0, 2),
            yz: e(1, 2),
        }
    }
}

/// How a body inertia enters the CRBA (constant, classified in [`DynamicsData::new`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum InertiaKind {
    /// Exactly zero (a massless intermediate body): its world inertia is not formed.
    Empty,
    /// Rotational inertia about the COM diagonal in the body frame.
    Diagonal,
    /// Any other inertia.
    Full,
}

impl InertiaKind {
    pub(crate) fn of(i: &Inertia) -> Self {
        let I = &i.rot_inertia_com;
        let diagonal = I[(0, 1)] == 0.0
            && I[(0, 2)] == 0.0
            && I[(1, 2)] == 0.0
            && I[(1, 0)] == 0.0
            && I[(2, 0)] == 0.0
            && I[(2, 1)] == 0.0;
        if i.mass == 0.0 && diagonal && I.diagonal() == Vector3::zeros() {
            InertiaKind::Empty
        } else if diagonal {
            InertiaKind::Diagonal
        } else {
            InertiaKind::Full
        }
    }
}

/// A rigid-body inertia about a point `o` with world axes — mass `m`, first moment
/// `h = m (c − o)` and rotational inertia `I_o` about `o` — so that composite inertias add
/// entrywise (no division by the mass, massless bodies need no special case).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointInertia<T = f64> {
    pub(crate) m: T,
    pub(crate) h: Vector3<T>,
    pub(crate) I_o: Sym3<T>,
}

impl<T: Real> PointInertia<T> {
    /// The inertia of nothing.
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        Self {
            m: T::zero(),
            h: Vector3::zeros(),
            I_o: Sym3::zero(),
        }
    }

    /// The inertia `body` (given in frame B) of a body placed at `R_WB`, with B's origin at
    /// `r` from the reference point: `c = R c_B + r`, `h = m c`,
    /// `I_o = R I_c Rᵀ + m (|c|² 1 − c cᵀ)`.
    #[inline(always)]
    pub(crate) fn placed(
        body: &Inertia<T>,
        diagonal: bool,
        R: &Matrix3<T>,
        r: &Vector3<T>,
    ) -> Self {
        let m = body.mass;
        let c = R * body.com + r;
        let mut I_o = Sym3::rotated(R, &body.rot_inertia_com, diagonal);
        let (mx, my, mz) = (m * c.x, m * c.y, m * c.z);
        I_o.xx += my * c.y + mz * c.z;
        I_o.yy += mx * c.x + mz * c.z;
        I_o.zz += mx * c.x + my * c.y;
        I_o.xy -= mx * c.y;
        I_o.xz -= mx * c.z;
        I_o.yz -= my * c.z;
        Self {
            m,
            h: Vector3::new(mx, my, mz),
            I_o,
        }
    }

    /// `self += other` (both about the same point, same axes).
    #[inline(always)]
    pub(crate) fn add(&mut self, o: &PointInertia<T>) {
        self.m += o.m;
        self.h += o.h;
        self.I_o.xx += o.I_o.xx;
        self.I_o.yy += o.I_o.yy;
        self.I_o.zz += o.I_o.zz;
        self.I_o.xy += o.I_o.xy;
        self.I_o.xz += o.I_o.xz;
        self.I_o.yz += o.I_o.yz;
    }

    /// The momentum `[I_o ω + h × v; m v − h × ω]` of a motion `(ω, v)`.
    #[inline(always)]
    pub(crate) fn act_motion(&self, x: &Motion<T>) -> Force<T> {
        Force::new(
            self.I_o.mul(&x.angular) + self.h.cross(&x.linear),
            x.linear * self.m - self.h.cross(&x.angular),
        )
    }
}

/// The motion subspace of a joint with body-frame subspace `S` at the world placement
/// `X_WB`, in W axes about the point `o` with `r = p_WB − o`: `[R ω_S; R v_S + r × R ω_S]`.
#[inline(always)]
pub(crate) fn world_subspace<T: Real>(
    S: &Subspace<T>,
    R: &Matrix3<T>,
    r: &Vector3<T>,
) -> Motion<T> {
    match *S {
        Subspace::RevoluteAxis(k, s) => {
            let a = R.column(k) * s;
            Motion::new(a, r.cross(&a))
        }
        Subspace::PrismaticAxis(k, s) => Motion::new(Vector3::zeros(), R.column(k) * s),
        Subspace::General(m) => {
            let w = R * m.angular;
            Motion::new(w, R * m.linear + r.cross(&w))
        }
    }
}

/// Mass matrix `M(q)` (nv × nv, symmetric positive definite; thesis Eq. 2.17), returned as
/// `data.m()`; both triangles are filled. The other result buffers of `data` are left as
/// they are.
///
/// Cost: one FK pass and one inertia rotation per body, then one 6-vector dot product
/// per (body, ancestor) pair: O(n) transforms plus O(Σ_i depth(i)) dot products.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q`.
pub fn crba<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
) -> Result<&'d DMatrix<T>, MmError> {
    data.check_q(model, q)?;
    composite(model, &mut data.w, q, &mut data.M)?;
    Ok(&data.M)
}

/// [`crba()`] writing M(q) into the caller's `out` (nv × nv) instead of `data.m()`, which is
/// left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`crba()`]; [`MmError::DimensionMismatch`] (`what = "out.rows"` / `"out.cols"`) unless
/// `out` is nv × nv.
pub fn crba_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    out: &mut DMatrix<T>,
) -> Result<(), MmError> {
    data.check_q(model, q)?;
    check_out_mat(out, data.nv)?;
    composite(model, &mut data.w, q, out)
}

/// The CRBA sweeps into `M` (nv × nv; sizes of `data` and `M` already checked against
/// `model`).
///
/// # Errors
/// As [`fk`] on a bad `q` (never after [`DynamicsData::check_q`]).
#[inline]
pub(crate) fn composite<T: Real>(
    model: &Model,
    data: &mut Sweeps<T>,
    q: &[T],
    M: &mut DMatrix<T>,
) -> Result<(), MmError> {
    let Sweeps {
        kin,
        S,
        parent,
        inertia_B,
        inertia_kind,
        Ic,
        S_W,
        crba_ref,
        idx_v,
        chain,
        ..
    } = data;
    let X_WB: &[Transform<T>] = fk(model, kin, q)?;
    let n = X_WB.len();
    let nv = M.nrows();
    let o = match X_WB.get(*crba_ref) {
        Some(x) => x.translation,
        None => return Ok(()),
    };
    let (S, parent, inertia_B, inertia_kind) =
        (&S[..n], &parent[..n], &inertia_B[..n], &inertia_kind[..n]);
    let (Ic, S_W) = (&mut Ic[..n], &mut S_W[..n]);
    // Root → leaves: world subspaces and body inertias about o.
    for i in 0..n {
        let X = &X_WB[i];
        let r = X.translation - o;
        S_W[i] = world_subspace(&S[i], &X.rotation, &r);
        Ic[i] = match inertia_kind[i] {
            InertiaKind::Empty => PointInertia::zero(),
            InertiaKind::Diagonal => PointInertia::placed(&inertia_B[i], true, &X.rotation, &r),
            InertiaKind::Full => PointInertia::placed(&inertia_B[i], false, &X.rotation, &r),
        };
    }
    // Leaves → root: composites by addition, one force per body, dot products with the
    // ancestors' subspaces.
    if !*chain {
        M.fill(T::zero()); // entries of bodies on different branches
    }
    let Ms = M.as_mut_slice();
    let idx_v = &idx_v[..n];
    for i in (0..n).rev() {
        let F = Ic[i].act_motion(&S_W[i]);
        let iv = idx_v[i];
        Ms[iv * nv + iv] = S_W[i].dot(&F);
        let mut j = parent[i];
        while j != usize::MAX {
            let jv = idx_v[j];
            let m = S_W[j].dot(&F);
            Ms[iv * nv + jv] = m;
            Ms[jv * nv + iv] = m;
            j = parent[j];
        }
        let p = parent[i];
        if p != usize::MAX {
            let child = Ic[i];
            Ic[p].add(&child);
        }
    }
    Ok(())
}
