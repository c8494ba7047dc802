//! Articulated-body algorithm: forward dynamics `q̈ = M⁻¹ (τ − C v − G − Σ J_kᵀ f_k)`
//! in O(n) (Featherstone 2008, Table 7.1), body frames.
//!
//! Articulated inertias are 6×6 matrices in [angular; linear] order; moving one to the
//! parent frame uses 3×3 blocks instead of two 6×6 products.
//!
//! Real-time safe: yes.
//!
//! Generic over the scalar `T:` [`Real`] of `q`, `v`, `τ` and of the [`DynamicsData`]
//! (`f64` by default, `f32`, dual numbers: a dual state seeded along `δ` gives the
//! directional derivative of q̈; the singularity test uses the real part); the model's
//! parameters, gravity and the wrenches are `f64`.
#![allow(non_snake_case)]

use crate::data::{check_out_vec, DynamicsData, Sweeps};
use crate::rnea::{check_qva, load_wrenches, FrameWrench};
use mm_core::MmError;
use mm_kinematics::algebra::{skew, Force, Motion, Transform};
use mm_kinematics::scalar::{check_vec, Real};
use mm_kinematics::tree::Model;
use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};
use std::cmp::Ordering;

/// Forward dynamics `q̈` of the plant `M q̈ + C v + G = τ` (thesis Eq. 2.17 without
/// contact) with gravity `data.gravity_w()`. Returns `data.qdd()` (len nv; rad/s², m/s²);
/// the other result buffers of `data` are left as they are.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad inputs;
/// [`MmError::Singular`] if a joint has (numerically) no articulated inertia
/// (e.g. a massless, inertia-free leaf; [`crate::check_model()`] names such joints), never a
/// NaN.
pub fn aba<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
) -> Result<&'d DVector<T>, MmError> {
    check_qva(model, data, q, v, None)?;
    check_vec("tau", tau, data.nv)?;
    let g = data.gravity_W;
    sweeps(
        model,
        &mut data.w,
        q,
        v,
        tau,
        &g,
        false,
        data.qdd.as_mut_slice(),
    )?;
    Ok(&data.qdd)
}

/// [`aba()`] writing q̈ into the caller's `out` (len nv) instead of `data.qdd()`, which is
/// left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`aba()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if `out.len() ≠ nv`.
pub fn aba_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    out: &mut DVector<T>,
) -> Result<(), MmError> {
    check_qva(model, data, q, v, None)?;
    check_vec("tau", tau, data.nv)?;
    check_out_vec(out, data.nv)?;
    let g = data.gravity_W;
    sweeps(model, &mut data.w, q, v, tau, &g, false, out.as_mut_slice())
}

/// Forward dynamics with contact: `M q̈ + C v + G = τ − Σ_k J_kᵀ [f_k; n_k]`
/// (thesis Eq. 2.17 / 5.1), the `wrenches` being what the robot exerts on the environment.
/// Returns `data.qdd()`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`aba()`], plus bad wrenches as in [`crate::rnea_with_wrenches()`].
pub fn aba_with_wrenches<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    wrenches: &[FrameWrench],
) -> Result<&'d DVector<T>, MmError> {
    check_qva(model, data, q, v, None)?;
    check_vec("tau", tau, data.nv)?;
    load_wrenches(model, &mut data.w, q, wrenches)?;
    let g = data.gravity_W;
    sweeps(
        model,
        &mut data.w,
        q,
        v,
        tau,
        &g,
        true,
        data.qdd.as_mut_slice(),
    )?;
    Ok(&data.qdd)
}

/// [`aba_with_wrenches()`] writing q̈ into the caller's `out` (len nv) instead of
/// `data.qdd()`, which is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`aba_with_wrenches()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if
/// `out.len() ≠ nv`.
pub fn aba_with_wrenches_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    wrenches: &[FrameWrench],
    out: &mut DVector<T>,
) -> Result<(), MmError> {
    check_qva(model, data, q, v, None)?;
    check_vec("tau", tau, data.nv)?;
    check_out_vec(out, data.nv)?;
    load_wrenches(model, &mut data.w, q, wrenches)?;
    let g = data.gravity_W;
    sweeps(model, &mut data.w, q, v, tau, &g, true, out.as_mut_slice())
}

/// `target += X* Ia X⁻¹` for `X = X_PB`: an articulated inertia `Ia` given in B, added to
/// one expressed in P.
///
/// With `Ia = [[A, B], [Bᵀ, C]]` and `R, P = [p]×` of `X`: rotate each block
/// (`A' = R A Rᵀ`, …), then shift: `A'' = A' + P B'ᵀ − B' P − P C' P`, `B'' = B' + P C'`,
/// `C'' = C'` — ten 3×3 products instead of two 6×6 ones.
#[inline]
pub(crate) fn add_act_articulated<T: Real>(
    X: &Transform<T>,
    ia: &Matrix6<T>,
    target: &mut Matrix6<T>,
) {
    let R = &X.rotation;
    let A: Matrix3<T> = ia.fixed_view::<3, 3>(0, 0).into_owned();
    let B: Matrix3<T> = ia.fixed_view::<3, 3>(0, 3).into_owned();
    let C: Matrix3<T> = ia.fixed_view::<3, 3>(3, 3).into_owned();
    let Rt = R.transpose();
    let A1 = R * A * Rt;
    let B1 = R * B * Rt;
    let C1 = R * C * Rt;
    let P = skew(&X.translation);
    let PC = P * C1;
    let B2 = B1 + PC;
    let PBt = P * B1.transpose();
    let A2 = A1 + PBt + PBt.transpose() - PC * P;
    let mut t = target.fixed_view_mut::<3, 3>(0, 0);
    t += A2;
    let mut t = target.fixed_view_mut::<3, 3>(0, 3);
    t += B2;
    let mut t = target.fixed_view_mut::<3, 3>(3, 0);
    t += B2.transpose();
    let mut t = target.fixed_view_mut::<3, 3>(3, 3);
    t += C1;
}

/// `X* Ia X⁻¹` as a new matrix (see [`add_act_articulated`]).
#[cfg(test)]
pub(crate) fn act_articulated(X: &Transform, ia: &Matrix6<f64>) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    add_act_articulated(X, ia, &mut out);
    out
}

#[inline(always)]
fn motion6<T: Real>(m: &Motion<T>) -> Vector6<T> {
    m.to_vector6()
}

/// The three ABA sweeps, q̈ into `qdd_out` (inputs and its length checked; `gravity` the
/// free-fall acceleration; `external`: include `data.f_ext`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweeps<T: Real>(
    model: &Model,
    data: &mut Sweeps<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    gravity: &Vector3<f64>,
    external: bool,
    qdd_out: &mut [T],
) -> Result<(), MmError> {
    let bodies = model.bodies();
    let n = bodies.len();
    // 1: velocities, velocity-product accelerations, bias forces (root → leaves).
    for (i, b) in bodies.iter().enumerate() {
        let X = b.parent_placement(q[b.idx_q()]);
        data.X_PB[i] = X;
        let S = data.S[i];
        let qd = v[b.idx_v()];
        let p = data.parent[i];
        let mut vi = if p == usize::MAX {
            Motion::zero()
        } else {
            X.inv_act_motion(&data.vel[p])
        };
        S.add_to(&mut vi, qd);
        data.vel[i] = vi;
        data.c[i] = S.cross_from(&vi, qd);
        let inertia = &data.inertia_B[i];
        data.inertia6[i] = data.I6_body[i];
        let h = inertia.act_motion(&vi);
        let mut pa = vi.cross_force(&h);
        if external {
            pa -= data.f_ext[i];
        }
        data.force[i] = pa;
    }
    // 2: articulated inertias and bias forces (leaves → root).
    for i in (0..n).rev() {
        let S = data.S[i];
        let (U, D, scale) = {
            let ia = &data.inertia6[i];
            let U = S.mat_mul(ia);
            let scale: T = (0..6).fold(T::zero(), |acc, k| acc + ia[(k, k)].abs());
            (U, S.dot6(&U), scale)
        };
        // Not greater (or incomparable: a NaN D) is singular.
        if D.partial_cmp(&(T::of_f64(1e-12) * scale)) != Some(Ordering::Greater) {
            return Err(MmError::Singular {
                what: "aba: joint without articulated inertia",
                measure: D.value_f64(),
            });
        }
        let u = tau[bodies[i].idx_v()] - S.dot_force(&data.force[i]);
        data.U[i] = U;
        data.D[i] = D;
        data.u[i] = u;
        let p = data.parent[i];
        if p != usize::MAX {
            let Dinv = T::one() / D;
            let (lo, hi) = data.inertia6.split_at_mut(i);
            let ia = &mut hi[0];
            ia.ger(-Dinv, &U, &U, T::one());
            let pa6 = data.force[i].to_vector6() + *ia * motion6(&data.c[i]) + U * (u * Dinv);
            let X = &data.X_PB[i];
            add_act_articulated(X, ia, &mut lo[p]);
            let fp = X.act_force(&Force::from_vector6(&pa6));
            data.force[p] += fp;
        }
    }
    // 3: accelerations (root → leaves), starting from −g at the root.
    let a0 = Motion::new(Vector3::zeros(), -gravity.map(T::of_f64));
    for (i, b) in bodies.iter().enumerate() {
        let p = data.parent[i];
        let a_p = if p == usize::MAX { a0 } else { data.acc[p] };
        let mut ai = data.X_PB[i].inv_act_motion(&a_p) + data.c[i];
        let qdd = (data.u[i] - data.U[i].dot(&motion6(&ai))) / data.D[i];
        data.S[i].add_to(&mut ai, qdd);
        data.acc[i] = ai;
        qdd_out[b.idx_v()] = qdd;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_articulated_transform_equals_dense_force_matrix_product() {
        let X = Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.0, 2.0]);
        let mut ia = Matrix6::from_fn(|r, c| ((r * 7 + c * 3) % 5) as f64 * 0.1);
        ia = ia * ia.transpose() + Matrix6::identity();
        let F = X.force_matrix();
        let dense = F * ia * F.transpose();
        assert!((act_articulated(&X, &ia) - dense).amax() < 1e-12);
    }
}
