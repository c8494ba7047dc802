//! Analytical derivatives of the inverse dynamics `τ = RNEA(q, v, a)` on a URDF tree:
//! `∂τ/∂q`, `∂τ/∂v` and `∂τ/∂a = M(q)` in one O(n) + O(Σ depth) pass, after Carpentier &
//! Mansard 2018 ("Analytical derivatives of rigid body dynamics algorithms", RSS), here
//! derived and written for the 1-DoF joints of [`mm_kinematics::tree::Model`].
//!
//! `τ` is the left side of the plant `M(q) q̈ + C(q, v) v + G(q) = τ` (thesis Eq. 2.17
//! without contact); every matrix is nv × nv, row = component of τ, column = coordinate
//! differentiated (`(∂τ/∂q)_{jk} = ∂τ_j/∂q_k`), in the coordinate order of the model.
//!
//! **Frame.** All spatial quantities are expressed in the axes of the world W about one
//! reference point `o` (the origin at `q` of the first body with non-zero inertia, as in
//! [`crate::crba()`]): world-frame motion subspaces `S_k`, velocities `v_i`,
//! accelerations `a_i` (with the free fall as root acceleration `a_0 = (0, −g_W)`), body
//! inertias `I_i` and forces `f_i = I_i a_i + v_i ×* I_i v_i`, with `τ_j = S_jᵀ F_j`,
//! `F_j = Σ_{i ∈ subtree(j)} f_i`.
//!
//! **Derivatives.** Moving `q_k` moves the subtree of body k rigidly about joint k, so the
//! world quantities of the subtree rotate (or translate) with it, except the velocity
//! `v_λ` and acceleration `a_λ` of k's parent λ, which stay. With
//! `ψ_k = v_λ × S_k` (= `Ṡ_k`) and `φ_k = a_λ × S_k + v_λ × ψ_k`:
//!
//! ```text
//! ∂v_i/∂q_k = S_k × v_i + ψ_k                 ∂v_i/∂v_k = S_k
//! ∂a_i/∂q_k = S_k × a_i + φ_k + ψ_k × v_i     ∂a_i/∂v_k = 2 ψ_k + S_k × v_i
//! ∂f_i/∂q_k = S_k ×* f_i + I_i φ_k + B_i ψ_k  ∂f_i/∂v_k = 2 I_i ψ_k + B_i S_k
//! ```
//!
//! for every body i in the subtree of k, where `B_i x = I_i (x × v_i) + x ×* h_i +
//! v_i ×* I_i x` (`h_i = I_i v_i`, the momentum) is the derivative of the force with
//! respect to a velocity change that the acceleration sees twice. Written out in 3×3
//! blocks (`I_i` = mass `m`, first moment `c`, rotational inertia `A` about `o`;
//! `v_i = (ω, u)`, `h_i = (n, l)`), `B_i = [[B¹¹, 0], [−2 [l]×, 0]]` with
//! `B¹¹ = [ω]× A − A [ω]× − (u cᵀ + c uᵀ) + 2 (u·c) 1 − [n]×`: only the angular part of
//! `x` enters, and the composites `Bc_j = Σ_{i ∈ subtree(j)} B_i` add blockwise like the
//! composite inertias `Ic_j`. Because the pairing `S_jᵀ F_j` is invariant under the rigid
//! motion, for a body j in the subtree of k (k an ancestor of j or j itself)
//!
//! ```text
//! ∂τ_j/∂q_k = (Ic_j S_j)ᵀ φ_k + (Bc_jᵀ S_j)ᵀ ψ_k     ∂τ_j/∂v_k = 2 (Ic_j S_j)ᵀ ψ_k + (Bc_jᵀ S_j)ᵀ S_k
//! ```
//!
//! and for a strict ancestor j of k
//!
//! ```text
//! ∂τ_j/∂q_k = S_jᵀ (S_k ×* F_k + Ic_k φ_k + Bc_k ψ_k)  ∂τ_j/∂v_k = S_jᵀ (2 Ic_k ψ_k + Bc_k S_k)
//! ```
//!
//! Bodies on different branches do not influence each other (zero entries). The mass
//! matrix comes with it: `M_jk = (Ic_j S_j)ᵀ S_k` for k an ancestor of j or j.
//!
//! **Cost.** One FK pass, one inertia placement and one 3×3 `B¹¹` per massive body, then
//! five 6-vector dot products per (body, ancestor) pair: O(n) + O(Σ depth), like the CRBA.
//!
//! Real-time safe: yes (no allocation after [`DerivativesData::new`]).
#![allow(non_snake_case)]

use crate::crba::{world_subspace, InertiaKind, PointInertia};
use crate::data::DynamicsData;
use crate::rnea::check_qva;
use mm_core::MmError;
use mm_kinematics::algebra::{Force, Motion, Transform};
use mm_kinematics::tree::{fk, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Buffers of [`rnea_derivatives()`] and [`crate::aba_derivatives()`] for one [`Model`]
/// (Model/Data split: made once, then no allocation per call).
///
/// Holds a [`DynamicsData`] (whose free-fall acceleration `g_W` the derivatives use, and
/// whose buffers the forward dynamics of [`crate::aba_derivatives()`] runs in), the
/// per-body world-frame quantities of the derivative pass, and one buffer per result:
/// τ, `∂τ/∂q`, `∂τ/∂v`, `∂τ/∂a = M`, q̈, `∂q̈/∂q`, `∂q̈/∂v`, `∂q̈/∂τ = M⁻¹` (all nv × nv
/// matrices, row = output component, column = input coordinate).
#[derive(Debug, Clone)]
pub struct DerivativesData {
    /// Gravity, constant per-body data and the sweeps of the forward dynamics.
    pub(crate) dynamics: DynamicsData,
    /// World motion subspaces `S_k` about `o`.
    S_W: Vec<Motion>,
    /// `ψ_k = v_λ × S_k`.
    psi: Vec<Motion>,
    /// `φ_k = a_λ × S_k + v_λ × ψ_k`.
    phi: Vec<Motion>,
    /// World velocities `v_i` about `o`.
    vel: Vec<Motion>,
    /// World accelerations `a_i` about `o` (free fall included).
    acc: Vec<Motion>,
    /// Composite inertias `Ic_i` (body inertias in the forward pass).
    Ic: Vec<PointInertia>,
    /// Composite forces `F_i` (body forces in the forward pass).
    F: Vec<Force>,
    /// Composite `B¹¹` blocks.
    B11: Vec<Matrix3<f64>>,
    /// Composite linear momenta `l` (the `−2 [l]×` block of `B`).
    L: Vec<Vector3<f64>>,
    pub(crate) tau: DVector<f64>,
    pub(crate) dtau_dq: DMatrix<f64>,
    pub(crate) dtau_dv: DMatrix<f64>,
    pub(crate) M: DMatrix<f64>,
    pub(crate) qdd: DVector<f64>,
    pub(crate) dqdd_dq: DMatrix<f64>,
    pub(crate) dqdd_dv: DMatrix<f64>,
    pub(crate) minv: DMatrix<f64>,
    /// The `LᵀDL` factor of M (ABA derivatives).
    pub(crate) ltdl: DMatrix<f64>,
}

impl DerivativesData {
    /// Buffers for `model` with gravity [`crate::DEFAULT_GRAVITY_W`].
    pub fn new(model: &Model) -> Self {
        let (n, nv) = (model.nbodies(), model.nv());
        let z = || DMatrix::zeros(nv, nv);
        Self {
            dynamics: DynamicsData::new(model),
            S_W: vec![Motion::zero(); n],
            psi: vec![Motion::zero(); n],
            phi: vec![Motion::zero(); n],
            vel: vec![Motion::zero(); n],
            acc: vec![Motion::zero(); n],
            Ic: vec![PointInertia::zero(); n],
            F: vec![Force::zero(); n],
            B11: vec![Matrix3::zeros(); n],
            L: vec![Vector3::zeros(); n],
            tau: DVector::zeros(nv),
            dtau_dq: z(),
            dtau_dv: z(),
            M: z(),
            qdd: DVector::zeros(nv),
            dqdd_dq: z(),
            dqdd_dv: z(),
            minv: z(),
            ltdl: z(),
        }
    }

    /// Buffers for `model` with free-fall acceleration `gravity_W` (m/s², in W).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if an entry of `gravity_W` is NaN/inf.
    pub fn with_gravity(model: &Model, gravity_W: Vector3<f64>) -> Result<Self, MmError> {
        let mut d = Self::new(model);
        d.set_gravity(gravity_W)?;
        Ok(d)
    }

    /// Sets the free-fall acceleration `g_W` (m/s², in W).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if an entry is NaN/inf (the old value is kept).
    pub fn set_gravity(&mut self, gravity_W: Vector3<f64>) -> Result<(), MmError> {
        self.dynamics.set_gravity(gravity_W)
    }

    /// The free-fall acceleration `g_W` in W, m/s².
    pub fn gravity_w(&self) -> &Vector3<f64> {
        self.dynamics.gravity_w()
    }

    /// Number of velocity coordinates nv (the size of every result).
    pub fn nv(&self) -> usize {
        self.dynamics.nv()
    }

    /// τ = RNEA(q, v, a) at the point of the last derivative call (len nv; N·m, N); after
    /// [`crate::aba_derivatives()`] it is the `τ` given there (up to rounding).
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// `∂τ/∂q` (nv × nv; N·m/rad, N/m, …) of the last derivative call.
    pub fn dtau_dq(&self) -> &DMatrix<f64> {
        &self.dtau_dq
    }

    /// `∂τ/∂v` (nv × nv; N·m·s/rad, …) of the last derivative call.
    pub fn dtau_dv(&self) -> &DMatrix<f64> {
        &self.dtau_dv
    }

    /// `∂τ/∂a = M(q)` (nv × nv, both triangles) of the last derivative call.
    pub fn dtau_da(&self) -> &DMatrix<f64> {
        &self.M
    }

    /// q̈ = ABA(q, v, τ) of the last [`crate::aba_derivatives()`] (len nv; rad/s², m/s²).
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }

    /// `∂q̈/∂q = −M⁻¹ ∂τ/∂q` at `(q, v, q̈)` of the last [`crate::aba_derivatives()`]
    /// (nv × nv; 1/s², …).
    pub fn dqdd_dq(&self) -> &DMatrix<f64> {
        &self.dqdd_dq
    }

    /// `∂q̈/∂v = −M⁻¹ ∂τ/∂v` of the last [`crate::aba_derivatives()`] (nv × nv; 1/s, …).
    pub fn dqdd_dv(&self) -> &DMatrix<f64> {
        &self.dqdd_dv
    }

    /// `∂q̈/∂τ = M(q)⁻¹` (nv × nv, symmetric, both triangles) of the last
    /// [`crate::aba_derivatives()`].
    pub fn dqdd_dtau(&self) -> &DMatrix<f64> {
        &self.minv
    }
}

/// Derivatives of the inverse dynamics `τ = M(q) a + C(q, v) v + G(q)` (thesis Eq. 2.17
/// without contact; gravity `data.gravity_w()`): fills [`DerivativesData::tau`],
/// [`DerivativesData::dtau_dq`], [`DerivativesData::dtau_dv`] and
/// [`DerivativesData::dtau_da`] (= M). The ABA results of `data` are left as they are.
///
/// * `q` — configuration, len `model.nq()` (rad, m); `v`, `a` — velocity and
///   acceleration, len `model.nv()`.
///
/// See the [module docs](self) for the algorithm.
///
/// # Errors
/// [`MmError::DimensionMismatch`] on a wrong length or a `data` made for another model;
/// [`MmError::NonFinite`] if an input is NaN/inf.
pub fn rnea_derivatives(
    model: &Model,
    data: &mut DerivativesData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<(), MmError> {
    check_qva(model, &data.dynamics, q, v, Some(a))?;
    derivative_pass(model, data, q, v, a)
}

/// The forward and backward sweeps of the module docs at `(q, v, a)` (inputs checked).
///
/// # Errors
/// As [`fk`] on a bad `q` (never after the checks).
pub(crate) fn derivative_pass(
    model: &Model,
    data: &mut DerivativesData,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<(), MmError> {
    let DerivativesData {
        dynamics,
        S_W,
        psi,
        phi,
        vel,
        acc,
        Ic,
        F,
        B11,
        L,
        tau,
        dtau_dq,
        dtau_dv,
        M,
        ..
    } = data;
    let gravity = dynamics.gravity_W;
    let w = &mut dynamics.w;
    let X_WB: &[Transform] = fk(model, &mut w.kin, q)?;
    let n = X_WB.len();
    let nv = M.nrows();
    let Some(o) = X_WB.get(w.crba_ref).map(|x| x.translation) else {
        return Ok(()); // no bodies: every result is empty
    };
    let a0 = Motion::new(Vector3::zeros(), -gravity);
    let (S, parent, idx_v) = (&w.S[..n], &w.parent[..n], &w.idx_v[..n]);
    let (inertia_B, inertia_kind) = (&w.inertia_B[..n], &w.inertia_kind[..n]);

    // Root → leaves: world subspaces, ψ, φ, velocities, accelerations, body inertias,
    // forces and B blocks.
    for i in 0..n {
        let X = &X_WB[i];
        let r = X.translation - o;
        let s = world_subspace(&S[i], &X.rotation, &r);
        let p = parent[i];
        let (vp, ap) = if p == usize::MAX {
            (Motion::zero(), a0)
        } else {
            (vel[p], acc[p])
        };
        let iv = idx_v[i];
        let ps = vp.cross_motion(&s);
        let ph = ap.cross_motion(&s) + vp.cross_motion(&ps);
        let vi = vp + s * v[iv];
        let ai = ap + s * a[iv] + ps * v[iv];
        S_W[i] = s;
        psi[i] = ps;
        phi[i] = ph;
        vel[i] = vi;
        acc[i] = ai;
        let inertia = match inertia_kind[i] {
            InertiaKind::Empty => None,
            InertiaKind::Diagonal => {
                Some(PointInertia::placed(&inertia_B[i], true, &X.rotation, &r))
            }
            InertiaKind::Full => Some(PointInertia::placed(&inertia_B[i], false, &X.rotation, &r)),
        };
        match inertia {
            None => {
                Ic[i] = PointInertia::zero();
                F[i] = Force::zero();
                B11[i] = Matrix3::zeros();
                L[i] = Vector3::zeros();
            }
            Some(I) => {
                let h = I.act_motion(&vi);
                F[i] = I.act_motion(&ai) + vi.cross_force(&h);
                B11[i] = b11(&I, &vi, &h);
                L[i] = h.linear;
                Ic[i] = I;
            }
        }
    }

    // Leaves → root: composites, τ, and the (body, ancestor) entries.
    if !w.chain {
        dtau_dq.fill(0.0);
        dtau_dv.fill(0.0);
        M.fill(0.0);
    }
    let (Dq, Dv, Ms) = (
        dtau_dq.as_mut_slice(),
        dtau_dv.as_mut_slice(),
        M.as_mut_slice(),
    );
    for j in (0..n).rev() {
        let sj = S_W[j];
        let Fj = F[j];
        let Icj = Ic[j];
        let (Bj, Lj) = (B11[j], L[j]);
        let jv = idx_v[j];
        tau[jv] = sj.dot(&Fj);
        // Row vectors of j: ρ = Ic_j S_j, β = (Bc_jᵀ S_j) (angular part; linear is 0).
        let rho = Icj.act_motion(&sj);
        let beta = Bj.tr_mul(&sj.angular) + (Lj * 2.0).cross(&sj.linear);
        // Column vectors of j (for its strict ancestors).
        let (pj, hj) = (psi[j], phi[j]);
        let gq = sj.cross_force(&Fj) + Icj.act_motion(&hj) + b_mul(&Bj, &Lj, &pj.angular);
        let gv = Icj.act_motion(&pj) * 2.0 + b_mul(&Bj, &Lj, &sj.angular);
        let jj = jv * nv + jv;
        Dq[jj] = motion_dot(&hj, &rho) + beta.dot(&pj.angular);
        Dv[jj] = 2.0 * motion_dot(&pj, &rho) + beta.dot(&sj.angular);
        Ms[jj] = motion_dot(&sj, &rho);
        let mut k = parent[j];
        while k != usize::MAX {
            let kv = idx_v[k];
            let (sk, pk, hk) = (&S_W[k], &psi[k], &phi[k]);
            // Column-major: (row, col) at col · nv + row.
            let jk = kv * nv + jv; // (j, k)
            let kj = jv * nv + kv; // (k, j)
            Dq[jk] = motion_dot(hk, &rho) + beta.dot(&pk.angular);
            Dv[jk] = 2.0 * motion_dot(pk, &rho) + beta.dot(&sk.angular);
            let m = motion_dot(sk, &rho);
            Ms[jk] = m;
            Ms[kj] = m;
            Dq[kj] = motion_dot(sk, &gq);
            Dv[kj] = motion_dot(sk, &gv);
            k = parent[k];
        }
        let p = parent[j];
        if p != usize::MAX {
            Ic[p].add(&Icj);
            F[p] += Fj;
            B11[p] += Bj;
            L[p] += Lj;
        }
    }
    Ok(())
}

/// `m · f` (motion-force pairing).
#[inline(always)]
fn motion_dot(m: &Motion, f: &Force) -> f64 {
    m.dot(f)
}

/// `B x` for `B = [[B¹¹, 0], [−2 [l]×, 0]]` and a motion whose angular part is `x_ang`.
#[inline(always)]
fn b_mul(B11: &Matrix3<f64>, l: &Vector3<f64>, x_ang: &Vector3<f64>) -> Force {
    Force::new(B11 * x_ang, (l * -2.0).cross(x_ang))
}

/// The `B¹¹` block of a body with inertia `I` about `o`, velocity `v = (ω, u)` and
/// momentum `h = I v = (n, l)`:
/// `[ω]× A − A [ω]× − (u cᵀ + c uᵀ) + 2 (u·c) 1 − [n]×` (`A` the rotational inertia
/// about `o`, `c` the first moment). `[ω]× A − A [ω]× = P + Pᵀ` with `P = [ω]× A`
/// (`A` symmetric).
#[inline(always)]
fn b11(I: &PointInertia, v: &Motion, h: &Force) -> Matrix3<f64> {
    let A = &I.I_o;
    let (w, u, c, n) = (&v.angular, &v.linear, &I.h, &h.angular);
    // Columns of P = [ω]× A: ω × (column k of A).
    let p0 = w.cross(&Vector3::new(A.xx, A.xy, A.xz));
    let p1 = w.cross(&Vector3::new(A.xy, A.yy, A.yz));
    let p2 = w.cross(&Vector3::new(A.xz, A.yz, A.zz));
    let d = 2.0 * u.dot(c);
    let s = |r: usize, k: usize, pr: &Vector3<f64>, pk: &Vector3<f64>| {
        // (P + Pᵀ)_{rk} − (u cᵀ + c uᵀ)_{rk}; P_{rk} = pk[r].
        pk[r] + pr[k] - (u[r] * c[k] + c[r] * u[k])
    };
    let (s00, s11, s22) = (
        s(0, 0, &p0, &p0) + d,
        s(1, 1, &p1, &p1) + d,
        s(2, 2, &p2, &p2) + d,
    );
    let (s01, s02, s12) = (s(0, 1, &p0, &p1), s(0, 2, &p0, &p2), s(1, 2, &p1, &p2));
    Matrix3::new(
        s00,
        s01 + n.z,
        s02 - n.y,
        s01 - n.z,
        s11,
        s12 + n.x,
        s02 + n.y,
        s12 - n.x,
        s22,
    )
}
