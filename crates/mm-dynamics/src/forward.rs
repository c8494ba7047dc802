//! Forward dynamics by CRBA and a tree-sparse `LᵀDL` factorisation of M
//! (Featherstone 2008, §6.5, Tables 6.3-6.4), in place in `data`'s mass-matrix buffer.
//!
//! `M = Lᵀ D L` with `L` unit lower triangular and `L_kj ≠ 0` only if body j is an ancestor
//! of body k: no fill-in, O(Σ depth²) work, no allocation. A non-positive pivot means M is
//! singular (or not positive definite) and is reported as [`MmError::Singular`].
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::crba::composite;
use crate::data::DynamicsData;
use crate::rnea::{check_qva, pass};
use mm_core::validate::check_vec;
use mm_core::MmError;
use mm_kinematics::tree::Model;
use nalgebra::DVector;

/// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, v) v − G(q))` (thesis Eq. 2.17 without contact,
/// solved as in thesis Fig. 5.3) by [`crate::crba()`] and an in-place tree `LᵀDL`
/// factorisation. Returns `data.qdd()`; afterwards `data.mass_matrix()` holds the factor
/// (D on the diagonal, L below it), not M.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad inputs;
/// [`MmError::Singular`] if a pivot of M is ≤ 1e-12 × its diagonal entry (M singular).
pub fn forward_dynamics_crba<'d>(
    model: &Model,
    data: &'d mut DynamicsData,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'d DVector<f64>, MmError> {
    check_qva(model, data, q, v, None)?;
    check_vec("tau", tau, data.nv)?;
    let g = data.gravity_W;
    pass(model, data, q, Some(v), None, &g, false);
    for k in 0..data.nv {
        data.qdd[k] = tau[k] - data.tau[k];
    }
    composite(model, data, q)?;
    factor_ltdl(model, data)?;
    solve_ltdl(model, data);
    Ok(&data.qdd)
}

/// Factorises `data.M = Lᵀ D L` in place (Featherstone Table 6.3), bodies in reverse order.
fn factor_ltdl(model: &Model, data: &mut DynamicsData) -> Result<(), MmError> {
    let bodies = model.bodies();
    for (k, b) in bodies.iter().enumerate() {
        data.D[k] = data.M[(b.idx_v(), b.idx_v())];
    }
    for k in (0..bodies.len()).rev() {
        let kv = bodies[k].idx_v();
        let d = data.M[(kv, kv)];
        if !d.is_finite() || d <= 1e-12 * data.D[k] {
            return Err(MmError::Singular {
                what: "forward dynamics: mass matrix pivot",
                measure: d,
            });
        }
        let mut i = data.parent[k];
        while i != usize::MAX {
            let iv = bodies[i].idx_v();
            let a = data.M[(kv, iv)] / d;
            let mut j = i;
            while j != usize::MAX {
                let jv = bodies[j].idx_v();
                let mkj = data.M[(kv, jv)];
                data.M[(iv, jv)] -= a * mkj;
                j = data.parent[j];
            }
            data.M[(kv, iv)] = a;
            i = data.parent[i];
        }
    }
    Ok(())
}

/// Solves `Lᵀ D L x = b` in place in `data.qdd` (Featherstone Table 6.4).
fn solve_ltdl(model: &Model, data: &mut DynamicsData) {
    let bodies = model.bodies();
    let n = bodies.len();
    // Lᵀ y = b: leaves first.
    for k in (0..n).rev() {
        let kv = bodies[k].idx_v();
        let bk = data.qdd[kv];
        let mut j = data.parent[k];
        while j != usize::MAX {
            let jv = bodies[j].idx_v();
            data.qdd[jv] -= data.M[(kv, jv)] * bk;
            j = data.parent[j];
        }
    }
    // D z = y.
    for k in 0..n {
        let kv = bodies[k].idx_v();
        data.qdd[kv] /= data.M[(kv, kv)];
    }
    // L x = z: root first.
    for k in 0..n {
        let kv = bodies[k].idx_v();
        let mut s = data.qdd[kv];
        let mut j = data.parent[k];
        while j != usize::MAX {
            let jv = bodies[j].idx_v();
            s -= data.M[(kv, jv)] * data.qdd[jv];
            j = data.parent[j];
        }
        data.qdd[kv] = s;
    }
}
