//! Analytical derivatives of a frame's velocity and classical acceleration: `∂(J v)/∂q`,
//! `∂(J a + J̇ v)/∂q`, `∂(J̇ v)/∂v` — what the linearisation of a task-space controller
//! (thesis Eq. 2.11 / 4.8: `α = J⁻¹ (ẍ_d + K_D ė + K_P e − J̇ q̇)`) needs of the kinematics.
//!
//! # Quantities
//! For a frame F on body k, at `(q, v, a)`, world-aligned at the frame origin `p = p_WF`
//! (rows [linear; angular], as [`crate::tree::frame_jacobian`]):
//!
//! ```text
//! ν(q, v)    = [ṗ; ω] = J(q) v                                     Eq. (2.1)
//! α(q, v, a) = [p̈; ω̇] = J(q) a + J̇(q, v) v     (classical acceleration of the origin)
//! ```
//!
//! [`frame_acceleration_derivatives`] computes `ν`, `α`, `J`, `∂ν/∂q`, `∂α/∂q`, `∂α/∂v`
//! (`∂ν/∂v = ∂α/∂a = J`). Special cases a caller reads off directly:
//! `∂(J w)/∂q` is `∂ν/∂q` at `v = w`; `∂(J̇ v)/∂q` and `∂(J̇ v)/∂v` are `∂α/∂q`, `∂α/∂v`
//! at `a = 0`.
//!
//! # Method (Lie-bracket form, Featherstone's [angular; linear] spatial vectors in W)
//! With the world motion subspace `S_i` of body i (revolute `(u, p_i × u)`, prismatic
//! `(0, u)`, `u` the world axis), the body velocities and accelerations of the
//! forward recursion (as in [`crate::tree::frame_jdot_v`])
//!
//! ```text
//! V_i = V_λ(i) + S_i v_i,     A_i = A_λ(i) + S_i a_i + Ṡ_i v_i,     Ṡ_i = V_i × S_i,
//! ```
//!
//! and a body k with ancestor-or-self i, moving `q_i` rigidly moves the subtree of i, so
//! `∂S_j/∂q_i = S_i × S_j` for every strict descendant j of i. Summed along the path:
//!
//! ```text
//! ∂V_k/∂q_i = S_i × (V_k − V_i)
//! ∂A_k/∂q_i = S_i × (A_k − A_i) + Ṡ_i × (V_k − V_i)        (Jacobi identity)
//! ∂A_k/∂v_i = 2 Ṡ_i + S_i × V_k
//! ```
//!
//! and zero for joints that are not ancestors of k. The frame quantities follow from
//! `ṗ = v_O + ω × p`, `p̈ = a_O + ω̇ × p + ω × ṗ` (`v_O`, `a_O`: the linear parts at the world
//! origin) by the product rule with `∂p/∂q_i = J_i` (linear rows). One pass over the path
//! of k: O(depth) per column, O(depth²) per call; no allocation after
//! [`FrameDerivativesData::new`].
//!
//! Checked against forward-mode dual numbers through the generic [`crate::tree::fk()`],
//! [`crate::tree::frame_jacobian`] and [`crate::tree::frame_jdot_v`] and against central
//! differences (`tests/frame_derivatives.rs`).
//!
//! Generic over the scalar `T:` [`Real`] of the state (`f64`, `f32`, dual numbers); the
//! model's parameters stay `f64`.
#![allow(non_snake_case)]

use crate::algebra::Motion;
use crate::scalar::{check_vec, Real};
use crate::tree::data::Data;
use crate::tree::fk::{check_data, check_frame, fk_unchecked, frame_pose};
use crate::tree::jacobian::{jacobian_from_placements, world_motion_subspace};
use crate::tree::model::{FrameId, Model, NO_PARENT};
use mm_core::MmError;
use nalgebra::{DMatrix, Vector3, Vector6};

/// Buffers and results of [`frame_acceleration_derivatives`] for one [`Model`]: allocated
/// once, never resized.
#[derive(Debug, Clone)]
pub struct FrameDerivativesData<T = f64> {
    nbodies: usize,
    /// World motion subspace `S_i` of each body.
    S: Vec<Motion<T>>,
    /// `Ṡ_i = V_i × S_i`.
    Sd: Vec<Motion<T>>,
    /// Body spatial velocities `V_i` (world, at the origin).
    V: Vec<Motion<T>>,
    /// Body spatial accelerations `A_i` (world, at the origin).
    A: Vec<Motion<T>>,
    nu: Vector6<T>,
    alpha: Vector6<T>,
    dnu_dq: DMatrix<T>,
    dalpha_dq: DMatrix<T>,
    dalpha_dv: DMatrix<T>,
}

impl FrameDerivativesData<f64> {
    /// The `f64` buffers for `model` (for another scalar: [`FrameDerivativesData::for_model`]).
    pub fn new(model: &Model) -> Self {
        Self::for_model(model)
    }
}

impl<T: Real> FrameDerivativesData<T> {
    /// The buffers for `model` in the scalar `T`.
    pub fn for_model(model: &Model) -> Self {
        let (n, nv) = (model.nbodies(), model.nv());
        Self {
            nbodies: n,
            S: vec![Motion::zero(); n],
            Sd: vec![Motion::zero(); n],
            V: vec![Motion::zero(); n],
            A: vec![Motion::zero(); n],
            nu: Vector6::zeros(),
            alpha: Vector6::zeros(),
            dnu_dq: DMatrix::zeros(6, nv),
            dalpha_dq: DMatrix::zeros(6, nv),
            dalpha_dv: DMatrix::zeros(6, nv),
        }
    }

    /// `ν = [ṗ; ω] = J v` of the frame (m/s, rad/s; world).
    pub fn velocity(&self) -> &Vector6<T> {
        &self.nu
    }

    /// `α = [p̈; ω̇] = J a + J̇ v`: the classical acceleration of the frame origin and the
    /// angular acceleration (m/s², rad/s²; world). With `a = 0` it is `J̇ v`.
    pub fn acceleration(&self) -> &Vector6<T> {
        &self.alpha
    }

    /// `∂ν/∂q` (6 × nv, rows [linear; angular]). At `v = w` it is `∂(J w)/∂q`.
    pub fn dvelocity_dq(&self) -> &DMatrix<T> {
        &self.dnu_dq
    }

    /// `∂α/∂q` (6 × nv). At `a = 0` it is `∂(J̇ v)/∂q`.
    pub fn dacceleration_dq(&self) -> &DMatrix<T> {
        &self.dalpha_dq
    }

    /// `∂α/∂v` (6 × nv) = `∂(J̇ v)/∂v` (it does not depend on `a`).
    pub fn dacceleration_dv(&self) -> &DMatrix<T> {
        &self.dalpha_dv
    }
}

/// Runs FK at `q`, the frame Jacobian (into `data`, see [`Data::jacobian`]; it is
/// `∂ν/∂v = ∂α/∂a`) and the derivatives of the frame's velocity and classical acceleration
/// at `(q, v, a)` into `out` (module docs). `q` has length `nq`, `v` and `a` length `nv`
/// (rad or m, per second, per second squared). A frame on the root gives zeros.
///
/// Real-time safe: yes (no allocation after [`Data::new`] and
/// [`FrameDerivativesData::new`]).
///
/// # Errors
/// `MmError::DimensionMismatch`/`NonFinite` for bad `q`, `v`, `a`; `DimensionMismatch` for a
/// `data` or `out` of another model; `InvalidParameter` for a frame of another model.
pub fn frame_acceleration_derivatives<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    out: &mut FrameDerivativesData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    frame: FrameId,
) -> Result<(), MmError> {
    check_vec("q", q, model.nq)?;
    check_vec("v", v, model.nv)?;
    check_vec("a", a, model.nv)?;
    check_data(model, data)?;
    check_frame(model, frame)?;
    mm_core::validate::check_len(
        "frame derivatives data (bodies)",
        out.nbodies,
        model.nbodies(),
    )?;
    mm_core::validate::check_len("frame derivatives data (nv)", out.dnu_dq.ncols(), model.nv)?;
    fk_unchecked(model, data, q);
    jacobian_from_placements(model, data, frame);
    out.dnu_dq.fill(T::zero());
    out.dalpha_dq.fill(T::zero());
    out.dalpha_dv.fill(T::zero());
    let Some(k) = model.frames[frame.0].body else {
        out.nu = Vector6::zeros();
        out.alpha = Vector6::zeros();
        return Ok(());
    };
    // Forward pass over the bodies up to k (parents precede children).
    for i in 0..=k {
        let body = &model.kin[i];
        let S = world_motion_subspace(&data.X_WB[i], body);
        let iv = body.idx_v as usize;
        let (Vp, Ap) = if body.parent == NO_PARENT {
            (Motion::zero(), Motion::zero())
        } else {
            let p = body.parent as usize;
            (out.V[p], out.A[p])
        };
        let Vi = Vp + S * v[iv];
        let Sd = Vi.cross_motion(&S);
        out.A[i] = Ap + S * a[iv] + Sd * v[iv];
        out.V[i] = Vi;
        out.S[i] = S;
        out.Sd[i] = Sd;
    }
    let p = frame_pose(model, data, frame)?.translation;
    let (Vk, Ak) = (out.V[k], out.A[k]);
    let (w, wd) = (Vk.angular, Ak.angular);
    let pd = Vk.linear + w.cross(&p);
    let pdd = Ak.linear + wd.cross(&p) + w.cross(&pd);
    out.nu = Vector6::new(pd.x, pd.y, pd.z, w.x, w.y, w.z);
    out.alpha = Vector6::new(pdd.x, pdd.y, pdd.z, wd.x, wd.y, wd.z);
    let two = T::of_f64(2.0);
    let mut i = k as u32;
    while i != NO_PARENT {
        let b = i as usize;
        let col = model.kin[b].idx_v as usize;
        let (S, Sd, Vi, Ai) = (out.S[b], out.Sd[b], out.V[b], out.A[b]);
        // ∂p/∂q_i: the linear rows of the Jacobian column.
        let dp = S.linear + S.angular.cross(&p);
        let dV = S.cross_motion(&(Vk - Vi));
        let dA = S.cross_motion(&(Ak - Ai)) + Sd.cross_motion(&(Vk - Vi));
        let dpd_dq = dV.linear + dV.angular.cross(&p) + w.cross(&dp);
        let dpdd_dq = dA.linear
            + dA.angular.cross(&p)
            + wd.cross(&dp)
            + dV.angular.cross(&pd)
            + w.cross(&dpd_dq);
        // ∂/∂v_i: ∂V_k/∂v_i = S_i, ∂ṗ/∂v_i = dp.
        let dAv = Sd * two + S.cross_motion(&Vk);
        let dpdd_dv = dAv.linear + dAv.angular.cross(&p) + S.angular.cross(&pd) + w.cross(&dp);
        set_col(&mut out.dnu_dq, col, &dpd_dq, &dV.angular);
        set_col(&mut out.dalpha_dq, col, &dpdd_dq, &dA.angular);
        set_col(&mut out.dalpha_dv, col, &dpdd_dv, &dAv.angular);
        i = model.kin[b].parent;
    }
    Ok(())
}

#[inline(always)]
fn set_col<T: Real>(m: &mut DMatrix<T>, c: usize, lin: &Vector3<T>, ang: &Vector3<T>) {
    let col = &mut m.as_mut_slice()[6 * c..6 * c + 6];
    col[..3].copy_from_slice(lin.as_slice());
    col[3..].copy_from_slice(ang.as_slice());
}
