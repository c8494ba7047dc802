//! Forward dynamics by CRBA and a tree-sparse `LᵀDL` factorisation of M
//! (Featherstone 2008, §6.5, Tables 6.3-6.4), in place in a factor buffer of `data` (the
//! mass matrix of [`crate::crba()`], `data.m()`, is not touched).
//!
//! `M = Lᵀ D L` with `L` unit lower triangular and `L_kj ≠ 0` only if body j is an ancestor
//! of body k: no fill-in, O(Σ depth²) work, no allocation. A non-positive pivot means M is
//! singular (or not positive definite) and is reported as [`MmError::Singular`].
//!
//! Real-time safe: yes.
//!
//! Generic over the scalar `T:` [`Real`] of the state and of the [`DynamicsData`] (`f64` by
//! default, `f32`, dual numbers; the pivot test uses the real part).
#![allow(non_snake_case)]

use crate::crba::composite;
use crate::data::{check_out_vec, DynamicsData, Sweeps};
use crate::rnea::{check_qva, pass};
use mm_core::MmError;
use mm_kinematics::scalar::{check_vec, Real};
use mm_kinematics::tree::Model;
use nalgebra::{DMatrix, DVector};

/// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, v) v − G(q))` (thesis Eq. 2.17 without contact,
/// solved as in thesis Fig. 5.3) by the CRBA and an in-place tree `LᵀDL` factorisation.
/// Returns `data.qdd()`; the other result buffers of `data` (among them `data.m()`) are
/// left as they are.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad inputs;
/// [`MmError::Singular`] if a pivot of M is ≤ 1e-12 × its diagonal entry (M singular;
/// [`crate::check_model()`] names joints that move no mass).
pub fn forward_dynamics_crba<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
) -> Result<&'d DVector<T>, MmError> {
    check_qva(model, data, q, v, None)?;
    check_vec("tau", tau, data.nv)?;
    let g = data.gravity_W;
    solve(
        model,
        &mut data.w,
        &mut data.ltdl,
        q,
        v,
        tau,
        &g,
        data.qdd.as_mut_slice(),
    )?;
    Ok(&data.qdd)
}

/// [`forward_dynamics_crba()`] writing q̈ into the caller's `out` (len nv) instead of
/// `data.qdd()`, which is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`forward_dynamics_crba()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if
/// `out.len() ≠ nv`.
pub fn forward_dynamics_crba_into<T: Real>(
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
    solve(
        model,
        &mut data.w,
        &mut data.ltdl,
        q,
        v,
        tau,
        &g,
        out.as_mut_slice(),
    )
}

/// `x = M⁻¹ (τ − RNEA(q, v, 0))` with the factor of M in `L` (inputs checked).
#[allow(clippy::too_many_arguments)]
#[inline]
fn solve<T: Real>(
    model: &Model,
    w: &mut Sweeps<T>,
    L: &mut DMatrix<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    gravity: &nalgebra::Vector3<f64>,
    x: &mut [T],
) -> Result<(), MmError> {
    pass(model, w, q, Some(v), None, gravity, false, x);
    for (x, t) in x.iter_mut().zip(tau) {
        *x = *t - *x;
    }
    composite(model, w, q, L)?;
    factor_ltdl(model, w, L)?;
    solve_ltdl(model, w, L, x);
    Ok(())
}

/// Factorises `M = Lᵀ D L` in place in `M` (Featherstone Table 6.3), bodies in reverse
/// order; `w.D` keeps the diagonal of M for the pivot test. `M` is read and written as its
/// column-major slice (entry (r, c) at `c·nv + r`): one bounds check per access.
pub(crate) fn factor_ltdl<T: Real>(
    model: &Model,
    w: &mut Sweeps<T>,
    M: &mut DMatrix<T>,
) -> Result<(), MmError> {
    let n = model.bodies().len();
    let nv = M.nrows();
    let (idx_v, parent, D) = (&w.idx_v[..n], &w.parent[..n], &mut w.D[..n]);
    let m = M.as_mut_slice();
    for k in 0..n {
        let kv = idx_v[k];
        D[k] = m[kv * nv + kv];
    }
    for k in (0..n).rev() {
        let kv = idx_v[k];
        let d = m[kv * nv + kv];
        if !d.is_finite() || d <= T::of_f64(1e-12) * D[k] {
            return Err(MmError::Singular {
                what: "forward dynamics: mass matrix pivot",
                measure: d.value_f64(),
            });
        }
        let mut i = parent[k];
        while i != usize::MAX {
            let iv = idx_v[i];
            let a = m[iv * nv + kv] / d;
            let mut j = i;
            while j != usize::MAX {
                let jv = idx_v[j];
                let mkj = m[jv * nv + kv];
                m[jv * nv + iv] -= a * mkj;
                j = parent[j];
            }
            m[iv * nv + kv] = a;
            i = parent[i];
        }
    }
    Ok(())
}

/// Solves `Lᵀ D L x = b` in place in `x` (Featherstone Table 6.4), the factor in `L`
/// (as [`factor_ltdl`] left it, read as its column-major slice).
pub(crate) fn solve_ltdl<T: Real>(model: &Model, w: &Sweeps<T>, L: &DMatrix<T>, x: &mut [T]) {
    let n = model.bodies().len();
    let nv = L.nrows();
    let (idx_v, parent) = (&w.idx_v[..n], &w.parent[..n]);
    let l = L.as_slice();
    // Lᵀ y = b: leaves first.
    for k in (0..n).rev() {
        let kv = idx_v[k];
        let bk = x[kv];
        let mut j = parent[k];
        while j != usize::MAX {
            let jv = idx_v[j];
            x[jv] -= l[jv * nv + kv] * bk;
            j = parent[j];
        }
    }
    // D z = y.
    for k in 0..n {
        let kv = idx_v[k];
        x[kv] /= l[kv * nv + kv];
    }
    // L x = z: root first.
    for k in 0..n {
        let kv = idx_v[k];
        let mut s = x[kv];
        let mut j = parent[k];
        while j != usize::MAX {
            let jv = idx_v[j];
            s -= l[jv * nv + kv] * x[jv];
            j = parent[j];
        }
        x[kv] = s;
    }
}
