//! The Coriolis and centrifugal terms: the vector `C(q, v) v` and a Coriolis matrix
//! `C(q, v)` with `Ṁ − 2C` skew-symmetric.
//!
//! **Derivation of the matrix** (the factorisation Pinocchio's `computeCoriolisMatrix`
//! uses). In world coordinates `M = Σ_i J_iᵀ I_i J_i`, with `J_i` the 6 × nv body Jacobian of
//! body i (columns `S_k` of its ancestors k, world frame), `J̇_i` its columns
//! `Ṡ_k = v_k × S_k`, and `İ_i = v_i ×* I_i − I_i v_i ×`. Pick for each body
//! `B_i = ½ (v_i ×* I_i − I_i v_i × + (I_i v_i)×̄)`, where `h×̄` is the skew matrix with
//! `h×̄ w = w ×* h`. Then `B_i v_i = v_i ×* I_i v_i` and `B_i + B_iᵀ = İ_i`, so
//! `C = Σ_i J_iᵀ (I_i J̇_i + B_i J_i)` satisfies `C v = ` the velocity terms of RNEA and
//! `C + Cᵀ = Ṁ`, i.e. `Ṁ − 2C` is skew. Entrywise, with composite (subtree) sums
//! `Ic_j = Σ I_i`, `Bc_j = Σ B_i` over the subtree of j, for k an ancestor of (or equal to) j:
//! `C_kj = S_kᵀ (Ic_j Ṡ_j + Bc_j S_j)` and `C_jk = S_jᵀ (Ic_j Ṡ_k + Bc_j S_k)`; all
//! other entries are 0.
//!
//! Real-time safe: yes.
//!
//! Generic over the scalar `T:` [`Real`] of `q`, `v` and of the [`DynamicsData`] (`f64` by
//! default, `f32`, dual numbers); the model's parameters are `f64`.
#![allow(non_snake_case)]

use crate::data::{check_out_mat, check_out_vec, DynamicsData, Sweeps};
use crate::rnea::{check_qva, pass};
use mm_core::MmError;
use mm_kinematics::algebra::{skew, Force, Motion};
use mm_kinematics::scalar::Real;
use mm_kinematics::tree::Model;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

/// Coriolis and centrifugal vector `C(q, v) v = RNEA(q, v, 0) − G(q)` (thesis Eq. 2.17; the
/// `C(q, q̇)` of the thesis is this vector). Returns `data.cv()` (len nv; N·m, N); the other
/// result buffers of `data` are left as they are.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q` or `v`.
pub fn coriolis_vector<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
) -> Result<&'d DVector<T>, MmError> {
    check_qva(model, data, q, v, None)?;
    let cv = data.cv.as_mut_slice();
    pass(
        model,
        &mut data.w,
        q,
        Some(v),
        None,
        &Vector3::zeros(),
        false,
        cv,
    );
    Ok(&data.cv)
}

/// [`coriolis_vector()`] writing C(q, v) v into the caller's `out` (len nv) instead of
/// `data.cv()`, which is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`coriolis_vector()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if
/// `out.len() ≠ nv`.
pub fn coriolis_vector_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    out: &mut DVector<T>,
) -> Result<(), MmError> {
    check_qva(model, data, q, v, None)?;
    check_out_vec(out, data.nv)?;
    let zero = Vector3::zeros();
    pass(
        model,
        &mut data.w,
        q,
        Some(v),
        None,
        &zero,
        false,
        out.as_mut_slice(),
    );
    Ok(())
}

/// The 6×6 matrix of `w ↦ w × m` (motion cross product) for `m = (ω, u)`.
#[inline]
fn crm<T: Real>(m: &Motion<T>) -> Matrix6<T> {
    let w = skew(&m.angular);
    let u = skew(&m.linear);
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&u);
    x
}

/// The 6×6 matrix of `f ↦ m ×* f` for `m = (ω, u)`: `−crm(m)ᵀ`.
#[inline]
fn crf<T: Real>(m: &Motion<T>) -> Matrix6<T> {
    -crm(m).transpose()
}

/// The skew 6×6 matrix `h×̄` with `h×̄ w = w ×* h` for `h = (n, f)`:
/// `[[−[n]×, −[f]×], [−[f]×, 0]]`.
#[inline]
fn crf_bar<T: Real>(h: &Force<T>) -> Matrix6<T> {
    let n = skew(&h.angular);
    let f = skew(&h.linear);
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-n));
    x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-f));
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-f));
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&Matrix3::zeros());
    x
}

/// Coriolis matrix `C(q, v)` (nv × nv) with `C(q, v) v = ` [`coriolis_vector()`] and
/// `Ṁ(q, v) − 2 C(q, v)` skew-symmetric; see the [module docs](self) for the derivation.
/// Returns `data.c()`; the other result buffers of `data` are left as they are.
///
/// Cost: O(n d) 6×6 operations (n bodies, depth d).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q` or `v`.
pub fn coriolis_matrix<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
) -> Result<&'d DMatrix<T>, MmError> {
    check_qva(model, data, q, v, None)?;
    matrix(model, &mut data.w, q, v, &mut data.C);
    Ok(&data.C)
}

/// [`coriolis_matrix()`] writing C(q, v) into the caller's `out` (nv × nv) instead of
/// `data.c()`, which is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`coriolis_matrix()`]; [`MmError::DimensionMismatch`] (`what = "out.rows"` /
/// `"out.cols"`) unless `out` is nv × nv.
pub fn coriolis_matrix_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    out: &mut DMatrix<T>,
) -> Result<(), MmError> {
    check_qva(model, data, q, v, None)?;
    check_out_mat(out, data.nv)?;
    matrix(model, &mut data.w, q, v, out);
    Ok(())
}

/// The Coriolis-matrix sweeps into `C` (nv × nv; inputs checked).
fn matrix<T: Real>(model: &Model, data: &mut Sweeps<T>, q: &[T], v: &[T], C: &mut DMatrix<T>) {
    data.placements(model, q);
    data.world_placements();
    let bodies = model.bodies();
    let n = bodies.len();
    // World-frame S, body velocities, Ṡ, inertias and B (root → leaves).
    for (i, b) in bodies.iter().enumerate() {
        let X = data.X_WB[i];
        let S_W = X.act_motion(&data.S[i].motion(T::one()));
        let p = data.parent[i];
        let v_p = if p == usize::MAX {
            Motion::zero()
        } else {
            data.vel[p]
        };
        let v_i = v_p + S_W * v[b.idx_v()];
        data.vel[i] = v_i;
        data.U[i] = S_W.to_vector6();
        data.dS[i] = v_i.cross_motion(&S_W).to_vector6();
        let I_W = X.act_inertia(&data.inertia_B[i]);
        let I6 = I_W.to_matrix();
        let h = I_W.act_motion(&v_i);
        data.B[i] = (crf(&v_i) * I6 - I6 * crm(&v_i) + crf_bar(&h)) * T::of_f64(0.5);
        data.inertia6[i] = I6;
    }
    C.fill(T::zero());
    for j in (0..n).rev() {
        let jv = bodies[j].idx_v();
        let Ic = data.inertia6[j];
        let Bc = data.B[j];
        let Sj = data.U[j];
        let col: Vector6<T> = Ic * data.dS[j] + Bc * Sj;
        let IcSj: Vector6<T> = Ic * Sj;
        let BtSj: Vector6<T> = Bc.tr_mul(&Sj);
        C[(jv, jv)] = Sj.dot(&col);
        let mut k = data.parent[j];
        while k != usize::MAX {
            let kv = bodies[k].idx_v();
            C[(kv, jv)] = data.U[k].dot(&col);
            C[(jv, kv)] = IcSj.dot(&data.dS[k]) + BtSj.dot(&data.U[k]);
            k = data.parent[k];
        }
        let p = data.parent[j];
        if p != usize::MAX {
            data.inertia6[p] += Ic;
            data.B[p] += Bc;
        }
    }
}
