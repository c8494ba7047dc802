//! Composite-rigid-body algorithm for the joint-space mass matrix M(q)
//! (Featherstone 2008, Table 6.2), exploiting the tree: only the entries of a body and
//! its ancestors are computed, all others are zero.
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::data::DynamicsData;
use mm_core::MmError;
use mm_kinematics::tree::Model;
use nalgebra::DMatrix;

/// Mass matrix `M(q)` (nv × nv, symmetric positive definite; thesis Eq. 2.17), returned as
/// `data.mass_matrix()`; both triangles are filled.
///
/// Cost: O(Σ_i depth(i)) spatial transforms, i.e. O(n d) for n bodies of depth ≤ d.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q`.
pub fn crba<'d>(
    model: &Model,
    data: &'d mut DynamicsData,
    q: &[f64],
) -> Result<&'d DMatrix<f64>, MmError> {
    data.check_q(model, q)?;
    composite(model, data, q);
    Ok(&data.M)
}

/// The CRBA sweeps into `data.M` (inputs already checked).
#[inline]
pub(crate) fn composite(model: &Model, data: &mut DynamicsData, q: &[f64]) {
    let bodies = model.bodies();
    for (i, b) in bodies.iter().enumerate() {
        data.X_PB[i] = b.parent_placement(q[b.idx_q()]);
        data.Ic[i] = *b.inertia();
    }
    data.M.fill(0.0);
    for i in (0..bodies.len()).rev() {
        let Si = data.S[i];
        let iv = bodies[i].idx_v();
        let mut F = data.Ic[i].act_motion(&Si.motion(1.0));
        data.M[(iv, iv)] = Si.dot_force(&F);
        let mut j = i;
        while data.parent[j] != usize::MAX {
            F = data.X_PB[j].act_force(&F);
            j = data.parent[j];
            let jv = bodies[j].idx_v();
            let m = data.S[j].dot_force(&F);
            data.M[(iv, jv)] = m;
            data.M[(jv, iv)] = m;
        }
        let p = data.parent[i];
        if p != usize::MAX {
            let moved = data.X_PB[i].act_inertia(&data.Ic[i]);
            data.Ic[p] += moved;
        }
    }
}
