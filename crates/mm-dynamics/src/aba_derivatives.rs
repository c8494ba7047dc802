//! Analytical derivatives of the forward dynamics `q̈ = ABA(q, v, τ)` on a URDF tree.
//!
//! Differentiating the identity `RNEA(q, v, ABA(q, v, τ)) = τ` (Carpentier & Mansard 2018,
//! §IV):
//!
//! ```text
//! ∂q̈/∂q = −M⁻¹ ∂τ/∂q,   ∂q̈/∂v = −M⁻¹ ∂τ/∂v,   ∂q̈/∂τ = M⁻¹,
//! ```
//!
//! the RNEA derivatives ([`crate::rnea_derivatives()`]) taken at `(q, v, q̈)`. The steps:
//! q̈ by the articulated-body algorithm ([`crate::aba()`]), one derivative pass (which also
//! gives M), the tree-sparse `LᵀDL` factorisation of M ([`crate::forward_dynamics_crba()`]'s,
//! no fill-in), nv solves with it for `M⁻¹` (O(nv · Σ depth)), and the two dense products
//! `−M⁻¹ ∂τ/∂q`, `−M⁻¹ ∂τ/∂v` (O(nv³), column-major axpy loops that skip the zero
//! entries of `∂τ/∂x` between branches).
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::aba::sweeps;
use crate::forward::{factor_ltdl, solve_ltdl};
use crate::rnea::check_qva;
use crate::rnea_derivatives::{derivative_pass, DerivativesData};
use mm_core::validate::check_vec;
use mm_core::MmError;
use mm_kinematics::tree::Model;

/// Derivatives of the forward dynamics `q̈ = M⁻¹ (τ − C(q, v) v − G(q))` (thesis Eq. 2.17
/// without contact; gravity `data.gravity_w()`): fills [`DerivativesData::qdd`],
/// [`DerivativesData::dqdd_dq`], [`DerivativesData::dqdd_dv`] and
/// [`DerivativesData::dqdd_dtau`] (= M⁻¹), and — as the RNEA derivatives at `(q, v, q̈)` —
/// [`DerivativesData::tau`], [`DerivativesData::dtau_dq`], [`DerivativesData::dtau_dv`],
/// [`DerivativesData::dtau_da`] (= M).
///
/// * `q` — configuration, len `model.nq()` (rad, m); `v` — velocity, len nv; `tau` —
///   generalised forces, len nv (N·m, N).
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad inputs;
/// [`MmError::Singular`] if a joint has (numerically) no articulated inertia or M has a
/// non-positive pivot ([`crate::check_model()`] names joints that move no mass).
pub fn aba_derivatives(
    model: &Model,
    data: &mut DerivativesData,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<(), MmError> {
    check_qva(model, &data.dynamics, q, v, None)?;
    check_vec("tau", tau, data.dynamics.nv)?;
    let g = data.dynamics.gravity_W;
    sweeps(
        model,
        &mut data.dynamics.w,
        q,
        v,
        tau,
        &g,
        false,
        data.qdd.as_mut_slice(),
    )?;
    // The RNEA pass needs q̈ as `a` while it writes the other buffers of `data`.
    let qdd = std::mem::take(&mut data.qdd);
    let pass = derivative_pass(model, data, q, v, qdd.as_slice());
    data.qdd = qdd;
    pass?;
    let DerivativesData {
        dynamics,
        dtau_dq,
        dtau_dv,
        M,
        dqdd_dq,
        dqdd_dv,
        minv,
        ltdl,
        ..
    } = data;
    let nv = M.nrows();
    ltdl.copy_from(M);
    factor_ltdl(model, &mut dynamics.w, ltdl)?;
    minv.fill(0.0);
    for k in 0..nv {
        minv[(k, k)] = 1.0;
    }
    for col in minv.as_mut_slice().chunks_exact_mut(nv.max(1)) {
        solve_ltdl(model, &dynamics.w, ltdl, col);
    }
    neg_mul(
        minv.as_slice(),
        dtau_dq.as_slice(),
        dqdd_dq.as_mut_slice(),
        nv,
    );
    neg_mul(
        minv.as_slice(),
        dtau_dv.as_slice(),
        dqdd_dv.as_mut_slice(),
        nv,
    );
    Ok(())
}

/// `out = −A B` for column-major `n × n` matrices given as slices (no allocation).
fn neg_mul(a: &[f64], b: &[f64], out: &mut [f64], n: usize) {
    if n == 0 {
        return;
    }
    for (oc, bc) in out.chunks_exact_mut(n).zip(b.chunks_exact(n)) {
        oc.fill(0.0);
        for (ak, &bkc) in a.chunks_exact(n).zip(bc) {
            if bkc != 0.0 {
                for (o, &x) in oc.iter_mut().zip(ak) {
                    *o -= x * bkc;
                }
            }
        }
    }
}
