//! Recursive Newton-Euler inverse dynamics (Featherstone 2008, Table 5.1), in body frames.
//!
//! ```text
//! τ = M(q) a + C(q, v) v + G(q) + Σ_k J_kᵀ f_k
//! ```
//! thesis Eq. (2.17)/(2.18), where `f_k` are wrenches the robot **exerts on the
//! environment** (the sign convention of the whole project: the environment pushes the robot with
//! `−f_k`, so holding the same motion takes `+J_kᵀ f_k` more torque). `J_k` is the
//! Jacobian of the point (and orientation) where `f_k` acts.
//!
//! Gravity is the free-fall acceleration `g_W` stored in the [`DynamicsData`]; it enters as
//! the fictitious root acceleration `a_0 = −g_W` (Featherstone §5.3).
//!
//! Real-time safe: yes (no allocation after [`DynamicsData::new`]).
//!
//! Generic over the scalar `T:` [`Real`] of `q`, `v`, `a` and of the [`DynamicsData`]
//! (`f64` by default, `f32`, dual numbers: a dual state seeded along `δ` gives the
//! directional derivative of τ); the model's parameters, gravity and the [`FrameWrench`]es
//! are `f64`.
#![allow(non_snake_case)]

use crate::data::{check_out_vec, DynamicsData, Sweeps};
use mm_core::validate::check_finite;
use mm_core::MmError;
use mm_kinematics::algebra::{Force, Motion};
use mm_kinematics::scalar::{check_vec, Real};
use mm_kinematics::tree::{FrameId, Model};
use nalgebra::{DVector, Vector3};

/// A wrench the robot exerts on the environment at the origin of a frame of the model.
///
/// `force_W` (N) and `torque_W` (N·m, about the frame origin) are expressed in the world
/// frame W. For the thesis' contact force, `force_W = f_WE`, `torque_W = 0`,
/// `frame` = the end-effector frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameWrench {
    /// Where the wrench acts (its origin is the point of application).
    pub frame: FrameId,
    /// Force exerted on the environment, in W, N.
    pub force_W: Vector3<f64>,
    /// Moment about the frame origin exerted on the environment, in W, N·m.
    pub torque_W: Vector3<f64>,
}

impl FrameWrench {
    /// A pure force `force_W` (N, in W) at the origin of `frame`.
    pub fn force(frame: FrameId, force_W: Vector3<f64>) -> Self {
        Self {
            frame,
            force_W,
            torque_W: Vector3::zeros(),
        }
    }
}

/// Checks `q`, `v`, `a` against the model and the data.
pub(crate) fn check_qva<T: Real>(
    model: &Model,
    data: &DynamicsData<T>,
    q: &[T],
    v: &[T],
    a: Option<&[T]>,
) -> Result<(), MmError> {
    data.check_q(model, q)?;
    check_vec("v", v, data.nv)?;
    if let Some(a) = a {
        check_vec("a", a, data.nv)?;
    }
    Ok(())
}

/// Inverse dynamics `τ = M(q) a + C(q, v) v + G(q)` (thesis Eq. 2.17 without contact).
///
/// * `q` — configuration, len `model.nq()` (rad, m); `v`, `a` — velocity and acceleration,
///   len `model.nv()`.
/// * Gravity: `data.gravity_w()`.
///
/// Returns `data.tau()` (len nv; N·m for revolute, N for prismatic joints); the other
/// result buffers of `data` are left as they are.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] on a wrong length or a `data` made for another model;
/// [`MmError::NonFinite`] if an input is NaN/inf.
pub fn rnea<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
) -> Result<&'d DVector<T>, MmError> {
    check_qva(model, data, q, v, Some(a))?;
    let g = data.gravity_W;
    pass(
        model,
        &mut data.w,
        q,
        Some(v),
        Some(a),
        &g,
        false,
        data.tau.as_mut_slice(),
    );
    Ok(&data.tau)
}

/// [`rnea()`] writing τ into the caller's `out` (len nv) instead of `data.tau()`, which
/// is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`rnea()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if `out.len() ≠ nv`.
pub fn rnea_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    out: &mut DVector<T>,
) -> Result<(), MmError> {
    check_qva(model, data, q, v, Some(a))?;
    check_out_vec(out, data.nv)?;
    let g = data.gravity_W;
    pass(
        model,
        &mut data.w,
        q,
        Some(v),
        Some(a),
        &g,
        false,
        out.as_mut_slice(),
    );
    Ok(())
}

/// [`rnea()`] with wrenches the robot exerts on its environment:
/// `τ = M a + C v + G + Σ_k J_kᵀ [f_k; n_k]` (thesis Eq. 2.18/4.2 feed-forward; `J_k` the
/// 6 × nv world Jacobian of frame `k`'s origin, linear rows first). Returns `data.tau()`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`rnea()`]; also [`MmError::DimensionMismatch`] (`what = "wrench.frame"`) for a frame
/// id that is not in the model and [`MmError::NonFinite`] for a NaN/inf wrench.
pub fn rnea_with_wrenches<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    wrenches: &[FrameWrench],
) -> Result<&'d DVector<T>, MmError> {
    check_qva(model, data, q, v, Some(a))?;
    load_wrenches(model, &mut data.w, q, wrenches)?;
    let g = data.gravity_W;
    pass(
        model,
        &mut data.w,
        q,
        Some(v),
        Some(a),
        &g,
        true,
        data.tau.as_mut_slice(),
    );
    Ok(&data.tau)
}

/// [`rnea_with_wrenches()`] writing τ into the caller's `out` (len nv) instead of
/// `data.tau()`, which is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`rnea_with_wrenches()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if
/// `out.len() ≠ nv`.
pub fn rnea_with_wrenches_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    wrenches: &[FrameWrench],
    out: &mut DVector<T>,
) -> Result<(), MmError> {
    check_qva(model, data, q, v, Some(a))?;
    check_out_vec(out, data.nv)?;
    load_wrenches(model, &mut data.w, q, wrenches)?;
    let g = data.gravity_W;
    pass(
        model,
        &mut data.w,
        q,
        Some(v),
        Some(a),
        &g,
        true,
        out.as_mut_slice(),
    );
    Ok(())
}

/// Validates `wrenches` and stores, per body, the wrench the environment exerts on the
/// robot (`−` what the robot exerts) in the body frame in `f_ext`. Fills `X_PB` and `X_WB`
/// for `q` (already checked).
pub(crate) fn load_wrenches<T: Real>(
    model: &Model,
    data: &mut Sweeps<T>,
    q: &[T],
    wrenches: &[FrameWrench],
) -> Result<(), MmError> {
    for w in wrenches {
        if w.frame.0 >= model.frames().len() {
            return Err(MmError::DimensionMismatch {
                what: "wrench.frame",
                expected: model.frames().len(),
                got: w.frame.0,
            });
        }
        check_finite("wrench.force_W", w.force_W.as_slice())?;
        check_finite("wrench.torque_W", w.torque_W.as_slice())?;
    }
    data.placements(model, q);
    data.world_placements();
    for f in data.f_ext.iter_mut() {
        *f = Force::zero();
    }
    for w in wrenches {
        let frame = model.frame(w.frame);
        let Some(b) = frame.body() else {
            continue; // a world-fixed frame: no joint feels it
        };
        let R_WB = &data.X_WB[b].rotation;
        let f_B = R_WB.tr_mul(&w.force_W.map(T::of_f64));
        let n_B = R_WB.tr_mul(&w.torque_W.map(T::of_f64))
            + frame.placement().translation.map(T::of_f64).cross(&f_B);
        data.f_ext[b] -= Force::new(n_B, f_B);
    }
    Ok(())
}

/// The two RNEA sweeps, the joint forces into `out` (len nv, checked by the caller).
/// `v = None` means zero velocity, `a = None` zero acceleration; `gravity` is the free-fall
/// acceleration to use; `external` includes `data.f_ext`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pass<T: Real>(
    model: &Model,
    data: &mut Sweeps<T>,
    q: &[T],
    v: Option<&[T]>,
    a: Option<&[T]>,
    gravity: &Vector3<f64>,
    external: bool,
    out: &mut [T],
) {
    let a0 = Motion::new(Vector3::zeros(), -gravity.map(T::of_f64));
    let bodies = model.bodies();
    for (i, b) in bodies.iter().enumerate() {
        let X = b.parent_placement(q[b.idx_q()]);
        data.X_PB[i] = X;
        let S = data.S[i];
        let iv = b.idx_v();
        let p = data.parent[i];
        let (v_p, a_p) = if p == usize::MAX {
            (Motion::zero(), a0)
        } else {
            (data.vel[p], data.acc[p])
        };
        let inertia = &data.inertia_B[i];
        match v {
            Some(v) => {
                let qd = v[iv];
                let mut vi = X.inv_act_motion(&v_p);
                S.add_to(&mut vi, qd);
                let mut ai = X.inv_act_motion(&a_p) + S.cross_from(&vi, qd);
                if let Some(a) = a {
                    S.add_to(&mut ai, a[iv]);
                }
                data.vel[i] = vi;
                data.acc[i] = ai;
                let h = inertia.act_motion(&vi);
                data.force[i] = inertia.act_motion(&ai) + vi.cross_force(&h);
            }
            None => {
                let mut ai = X.inv_act_motion(&a_p);
                if let Some(a) = a {
                    S.add_to(&mut ai, a[iv]);
                }
                data.acc[i] = ai;
                data.force[i] = inertia.act_motion(&ai);
            }
        }
        if external {
            data.force[i] -= data.f_ext[i];
        }
    }
    for i in (0..bodies.len()).rev() {
        let f = data.force[i];
        out[bodies[i].idx_v()] = data.S[i].dot_force(&f);
        let p = data.parent[i];
        if p != usize::MAX {
            let fp = data.X_PB[i].act_force(&f);
            data.force[p] += fp;
        }
    }
}
