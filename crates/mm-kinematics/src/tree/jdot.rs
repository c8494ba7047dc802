//! `J̇_WF(q, v) v`: the classical acceleration of a frame origin when q̈ = 0 — the
//! `J̇(q, q̇) q̇` term of the acceleration-level inverse kinematics, thesis Eq. (2.11).
//!
//! Recursion in world-aligned spatial coordinates (Featherstone's [angular; linear], linear
//! part at the world origin): with the world motion subspace `S_k` of body k (revolute:
//! `(a, p_WB × a)`, prismatic: `(0, a)`, `a` the world axis),
//! `v_k = v_parent + S_k v_k`, `a_k = a_parent + (v_k × S_k) v_k` (Ṡ_k = v_k × S_k).
//! At the frame origin p = p_WF, with ω, α the angular parts and `v_O`, `a_O` the linear parts:
//! `ṗ = v_O + ω × p`, and the **classical** (not spatial) acceleration is
//! `p̈ = a_O + α × p + ω × ṗ` (the spatial linear acceleration at p plus `ω × ṗ`).
//! Output `[p̈; α]` (rows as in `J_WF`: [linear; angular], in W).
//! Real-time safe: yes (no allocation after [`Data::new`]).
//!
//! Generic over the scalar `T:` [`Real`] of `q`, `v` and the [`Data`] (`f64` by default,
//! `f32`, dual numbers); the model's placements and axes are `f64` parameters.
#![allow(non_snake_case)]

use crate::algebra::Motion;
use crate::scalar::{check_vec, Real};
use crate::tree::data::Data;
use crate::tree::fk::{check_data, check_frame, fk_unchecked, frame_pose};
use crate::tree::jacobian::world_motion_subspace;
use crate::tree::model::{FrameId, Model, NO_PARENT};
use mm_core::MmError;
use nalgebra::Vector6;

/// Runs FK at `q` and returns `J̇_WF(q, v) v` of `frame` (6: [linear; angular], world
/// coordinates, m/s² and rad/s²). `q` has length `nq`, `v` length `nv`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// `MmError::DimensionMismatch`/`NonFinite` for bad `q` or `v`; `InvalidParameter` for a
/// frame of another model.
pub fn frame_jdot_v<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    frame: FrameId,
) -> Result<&'d Vector6<T>, MmError> {
    check_vec("q", q, model.nq)?;
    check_vec("v", v, model.nv)?;
    check_data(model, data)?;
    check_frame(model, frame)?;
    fk_unchecked(model, data, q);
    jdot_v_from_placements(model, data, v, frame)
}

/// `J̇_WF(q, v) v` from the body placements of the last FK call in `data` (no new FK; the
/// caller guarantees that FK ran at the `q` of interest, e.g. through
/// [`crate::tree::frame_jacobian`]).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// `MmError::DimensionMismatch`/`NonFinite` for a bad `v`; `InvalidParameter` for a frame of
/// another model.
pub fn frame_jdot_v_at_last_fk<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    v: &[T],
    frame: FrameId,
) -> Result<&'d Vector6<T>, MmError> {
    check_vec("v", v, model.nv)?;
    check_data(model, data)?;
    check_frame(model, frame)?;
    jdot_v_from_placements(model, data, v, frame)
}

fn jdot_v_from_placements<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    v: &[T],
    frame: FrameId,
) -> Result<&'d Vector6<T>, MmError> {
    let Some(b) = model.frames[frame.0].body else {
        data.dJ_v = Vector6::zeros();
        return Ok(&data.dJ_v);
    };
    for i in 0..=b {
        let body = &model.kin[i];
        let S = world_motion_subspace(&data.X_WB[i], body);
        let qd = v[body.idx_v as usize];
        let (vp, ap) = if body.parent == NO_PARENT {
            (Motion::zero(), Motion::zero())
        } else {
            let p = body.parent as usize;
            (data.v_W[p], data.a_W[p])
        };
        let vi = vp + S * qd;
        data.a_W[i] = ap + vi.cross_motion(&S) * qd;
        data.v_W[i] = vi;
    }
    let p = frame_pose(model, data, frame)?.translation;
    let (vb, ab) = (&data.v_W[b], &data.a_W[b]);
    let w = vb.angular;
    let pd = vb.linear + w.cross(&p);
    let alpha = ab.angular;
    let pdd = ab.linear + alpha.cross(&p) + w.cross(&pd);
    data.dJ_v = Vector6::new(pdd.x, pdd.y, pdd.z, alpha.x, alpha.y, alpha.z);
    Ok(&data.dJ_v)
}
