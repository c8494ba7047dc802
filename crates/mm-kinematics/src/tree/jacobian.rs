//! The frame Jacobian `J_WF` (6 × nv), world-aligned, at the frame origin: the `J(q)` of
//! the differential kinematics `v = J(q) q̇` (thesis Eq. 2.1) and of the `Jᵀ f` terms of
//! Eq. (2.17)/(2.18).
//!
//! Rows 0-2: linear velocity ṗ_WF of the frame origin; rows 3-5: angular velocity ω_WF;
//! both in world coordinates (exactly `J_WE` of `mm-sim inspect`). Column `idx_v(k)` of an
//! ancestor body k with world axis `a = R_WB[k] · axis`:
//! revolute `[a × (p_WF − p_WB[k]); a]`, prismatic `[a; 0]`; other columns are zero.
//! Real-time safe: yes (no allocation after [`Data::new`]).
//!
//! Generic over the scalar `T:` [`Real`] of `q` and the [`Data`] (`f64` by default, `f32`,
//! dual numbers: a dual `q` seeded along `δ` gives `∂J/∂q · δ` in the `eps` parts); the
//! model's placements and axes are `f64` parameters.
#![allow(non_snake_case)]

use crate::scalar::{check_vec, Real};
use crate::tree::data::Data;
use crate::tree::fk::{check_data, check_frame, fk_unchecked, frame_pose};
use crate::tree::model::{AxisKind, FrameId, Joint, Model, NO_PARENT};
use mm_core::MmError;
use nalgebra::{DMatrix, Vector3};

/// Runs FK at `q` (len `nq`) and computes the Jacobian of `frame` into `data`
/// (see [`Data::jacobian`]). Also leaves the FK results in `data`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// `MmError::DimensionMismatch`/`NonFinite` for a bad `q`; `InvalidParameter` for a frame
/// of another model.
pub fn frame_jacobian<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    frame: FrameId,
) -> Result<&'d DMatrix<T>, MmError> {
    check_vec("q", q, model.nq)?;
    check_data(model, data)?;
    check_frame(model, frame)?;
    fk_unchecked(model, data, q);
    jacobian_from_placements(model, data, frame);
    Ok(&data.J)
}

/// The Jacobian of `frame` from the body placements of the last FK call (no new FK).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// `InvalidParameter` for a frame of another model; `DimensionMismatch` for a `data` of
/// another model.
pub fn frame_jacobian_at_last_fk<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    frame: FrameId,
) -> Result<&'d DMatrix<T>, MmError> {
    check_data(model, data)?;
    check_frame(model, frame)?;
    jacobian_from_placements(model, data, frame);
    Ok(&data.J)
}

/// World axis of body `i`'s joint, from its placement (`axis`: the `f64` body-frame axis).
#[inline(always)]
pub(crate) fn world_axis<T: Real>(
    r: &nalgebra::Matrix3<T>,
    kind: AxisKind,
    axis: &Vector3<f64>,
) -> Vector3<T> {
    match kind {
        AxisKind::X(s) => r.column(0) * T::of_f64(s as f64),
        AxisKind::Y(s) => r.column(1) * T::of_f64(s as f64),
        AxisKind::Z(s) => r.column(2) * T::of_f64(s as f64),
        AxisKind::General => r * axis.map(T::of_f64),
    }
}

/// The world motion subspace of body `body` placed at `X` (Featherstone's [angular; linear],
/// linear part at the world origin): revolute `(a, p_WB × a)`, prismatic `(0, a)`, `a` the
/// world axis.
#[inline(always)]
pub(crate) fn world_motion_subspace<T: Real>(
    X: &crate::algebra::Transform<T>,
    body: &crate::tree::model::KinJoint,
) -> crate::algebra::Motion<T> {
    let a = world_axis(&X.rotation, body.axis_kind, body.joint.axis());
    match body.joint {
        Joint::Revolute { .. } => crate::algebra::Motion::new(a, X.translation.cross(&a)),
        Joint::Prismatic { .. } => crate::algebra::Motion::new(Vector3::zeros(), a),
    }
}

pub(crate) fn jacobian_from_placements<T: Real>(model: &Model, data: &mut Data<T>, frame: FrameId) {
    let p_WF = frame_pose(model, data, frame)
        .expect("frame checked by the caller")
        .translation;
    // Column-major 6 × nv: column k is J[6k .. 6k + 6].
    let J = data.J.as_mut_slice();
    J.fill(T::zero());
    let X_WB = &data.X_WB[..];
    let mut k = model.frames[frame.0].body.map_or(NO_PARENT, |b| b as u32);
    while k != NO_PARENT {
        let i = k as usize;
        let body = &model.kin[i];
        let X = &X_WB[i];
        let a = world_axis(&X.rotation, body.axis_kind, body.joint.axis());
        let c = body.idx_v as usize * 6;
        let col: &mut [T; 6] = (&mut J[c..c + 6]).try_into().expect("6 rows");
        match body.joint {
            Joint::Revolute { .. } => {
                let lin = a.cross(&(p_WF - X.translation));
                *col = [lin.x, lin.y, lin.z, a.x, a.y, a.z];
            }
            Joint::Prismatic { .. } => {
                col[0] = a.x;
                col[1] = a.y;
                col[2] = a.z;
            }
        }
        k = body.parent;
    }
}
