//! Composite-rigid-body algorithm for the joint-space mass matrix M(q)
//! (Featherstone 2008, Table 6.2), exploiting the tree: only the entries of a body and
//! its ancestors are computed, all others are zero.
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::data::DynamicsData;
use mm_core::MmError;
use mm_kinematics::algebra::{Force, Inertia, Motion, Transform};
use mm_kinematics::tree::Model;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A rigid-body inertia stored about the frame origin — mass `m`, first moment `h = m c`
/// and rotational inertia `I_O` about the origin — so that composite inertias add
/// entrywise (no division by the mass, massless bodies need no special case).
/// Private to the CRBA; conversions use [`Inertia`] of `mm_kinematics::algebra`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OriginInertia {
    m: f64,
    h: Vector3<f64>,
    I_O: Matrix3<f64>,
}

impl OriginInertia {
    pub(crate) fn zero() -> Self {
        Self {
            m: 0.0,
            h: Vector3::zeros(),
            I_O: Matrix3::zeros(),
        }
    }

    pub(crate) fn from_inertia(i: &Inertia) -> Self {
        Self {
            m: i.mass,
            h: i.com * i.mass,
            I_O: i.rot_inertia_origin(),
        }
    }

    /// The momentum `[I_O ω + h × v; m v − h × ω]` of a motion `(ω, v)`.
    #[inline(always)]
    fn act_motion(&self, x: &Motion) -> Force {
        Force::new(
            self.I_O * x.angular + self.h.cross(&x.linear),
            x.linear * self.m - self.h.cross(&x.angular),
        )
    }

    /// `self += X* I X⁻¹` for `I` given in the child frame B and `X = X_PB`:
    /// `h_P = R h + m p`, `I_O,P = R I_O Rᵀ − (p (Rh)ᵀ + (Rh) pᵀ) + 2 (Rh·p) 1 − m (p pᵀ − |p|² 1)`.
    #[inline(always)]
    fn add_from_child(&mut self, X: &Transform, child: &OriginInertia) {
        let R = &X.rotation;
        let p = &X.translation;
        let rh = R * child.h;
        let I_rot = R * child.I_O * R.transpose();
        let cross_terms = p * rh.transpose() + rh * p.transpose();
        let pp = p * p.transpose();
        let diag = 2.0 * rh.dot(p) + child.m * p.dot(p);
        self.m += child.m;
        self.h += rh + p * child.m;
        self.I_O += I_rot - cross_terms - pp * child.m + Matrix3::from_diagonal_element(diag);
    }
}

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
        data.Ic[i] = data.I_origin[i];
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
            let child = data.Ic[i];
            data.Ic[p].add_from_child(&data.X_PB[i], &child);
        }
    }
}
