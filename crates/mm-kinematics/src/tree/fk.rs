//! Forward kinematics: the world placement of every body, then of any frame.
//!
//! `X_WB[i] = X_WB[parent(i)] · X_PJ[i] · X_J(q[idx_q(i)])` (root parent: identity).
//! Real-time safe: yes (no allocation after [`Data::new`]).
//!
//! Generic over the scalar `T:` [`Real`] of `q` and of the [`Data`] (`f64` by default,
//! `f32`, dual numbers); the model's placements and axes are `f64` parameters.
#![allow(non_snake_case)]

use crate::algebra::Transform;
use crate::scalar::{check_vec, Real};
use crate::tree::data::Data;
use crate::tree::model::{joint_placement_from, FrameId, Model, StatePlacement, NO_PARENT};
use mm_core::MmError;

/// Computes the world placement of every body for configuration `q` (len `nq`) and
/// stores it in `data` (see [`Data::body_placements`]).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// `MmError::DimensionMismatch` if `q.len() != nq`; `MmError::NonFinite` on NaN/inf.
pub fn fk<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
) -> Result<&'d [Transform<T>], MmError> {
    check_vec("q", q, model.nq)?;
    check_data(model, data)?;
    fk_unchecked(model, data, q);
    Ok(&data.X_WB)
}

/// [`fk`] without the input checks (`q` must have length `nq`).
#[inline]
pub(crate) fn fk_unchecked<T: Real>(model: &Model, data: &mut Data<T>, q: &[T]) {
    fk_placements(model, &mut data.X_WB, q);
}

/// The FK loop, writing the body placements into `X_WB` (len `nbodies`).
#[inline]
pub(crate) fn fk_placements<T: Real>(model: &Model, X_WB: &mut [Transform<T>], q: &[T]) {
    let kin = &model.kin[..];
    let X_WB = &mut X_WB[..kin.len()];
    for (i, k) in kin.iter().enumerate() {
        // X_WJ = X_WP · X_PJ (fixed part), then X_WB = X_WJ · X_J(q) (joint part).
        let X_WJ = if k.parent == NO_PARENT {
            k.X_PJ.cast::<T>()
        } else {
            let X_WP = &X_WB[k.parent as usize];
            if k.rot_identity {
                Transform::new(
                    X_WP.rotation,
                    X_WP.act_point(&k.X_PJ.translation.map(T::of_f64)),
                )
            } else {
                X_WP.compose(&k.X_PJ.cast::<T>())
            }
        };
        X_WB[i] = joint_placement_from(
            &StatePlacement(&X_WJ),
            &k.joint,
            k.axis_kind,
            q[k.idx_q as usize],
        );
    }
}

/// World pose `X_WF` of frame `frame`, from the body placements of the last [`fk`] call.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// `MmError::InvalidParameter` if `frame` is not a frame of `model`.
#[inline]
pub fn frame_pose<T: Real>(
    model: &Model,
    data: &Data<T>,
    frame: FrameId,
) -> Result<Transform<T>, MmError> {
    let f = model.frames.get(frame.0).ok_or(MmError::InvalidParameter {
        name: "frame",
        value: frame.0 as f64,
        reason: "not a frame of this model",
    })?;
    Ok(match f.body {
        None => f.X_BF.cast::<T>(),
        Some(b) => data.X_WB[b].compose(&f.X_BF.cast::<T>()),
    })
}

/// [`fk`] followed by [`frame_pose`]: the world pose `X_WF` of `frame` at `q`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`fk`] and [`frame_pose`].
pub fn fk_frame<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    q: &[T],
    frame: FrameId,
) -> Result<Transform<T>, MmError> {
    check_frame(model, frame)?;
    fk(model, data, q)?;
    frame_pose(model, data, frame)
}

/// Errors unless `frame` belongs to `model`.
#[inline]
pub(crate) fn check_frame(model: &Model, frame: FrameId) -> Result<(), MmError> {
    if frame.0 < model.frames.len() {
        Ok(())
    } else {
        Err(MmError::InvalidParameter {
            name: "frame",
            value: frame.0 as f64,
            reason: "not a frame of this model",
        })
    }
}

/// Errors unless `data` was made for a model of `model`'s size.
#[inline]
pub(crate) fn check_data<T>(model: &Model, data: &Data<T>) -> Result<(), MmError> {
    mm_core::validate::check_len("data (bodies)", data.X_WB.len(), model.bodies.len())?;
    mm_core::validate::check_len("data (nv)", data.J.ncols(), model.nv)
}
