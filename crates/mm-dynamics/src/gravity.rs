//! Gravity vector `G(q) = RNEA(q, 0, 0)` (thesis Eq. 2.17, Eq. 3.11 for the planar model),
//! with a sweep that skips every velocity term.
//!
//! Real-time safe: yes. Generic over the scalar `T:` [`Real`] of `q` and the
//! [`DynamicsData`] (`f64` by default, `f32`, dual numbers); parameters and gravity `f64`.
#![allow(non_snake_case)]

use crate::data::{check_out_vec, DynamicsData};
use crate::rnea::pass;
use mm_core::MmError;
use mm_kinematics::scalar::Real;
use mm_kinematics::tree::Model;
use nalgebra::DVector;

/// Gravity vector `G(q)` for the free-fall acceleration `data.gravity_w()`: the joint forces
/// that hold the robot still at `q` (len nv; N·m, N). Equal to `∂V/∂q` of
/// [`crate::potential_energy()`].
///
/// Returns `data.g()`; the other result buffers of `data` are left as they are.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q`.
pub fn gravity<'d, T: Real>(
    model: &Model,
    data: &'d mut DynamicsData<T>,
    q: &[T],
) -> Result<&'d DVector<T>, MmError> {
    data.check_q(model, q)?;
    let g = data.gravity_W;
    pass(
        model,
        &mut data.w,
        q,
        None,
        None,
        &g,
        false,
        data.g.as_mut_slice(),
    );
    Ok(&data.g)
}

/// [`gravity()`] writing G(q) into the caller's `out` (len nv) instead of `data.g()`,
/// which is left as it is.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// As [`gravity()`]; [`MmError::DimensionMismatch`] (`what = "out"`) if `out.len() ≠ nv`.
pub fn gravity_into<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    out: &mut DVector<T>,
) -> Result<(), MmError> {
    data.check_q(model, q)?;
    check_out_vec(out, data.nv)?;
    let g = data.gravity_W;
    pass(
        model,
        &mut data.w,
        q,
        None,
        None,
        &g,
        false,
        out.as_mut_slice(),
    );
    Ok(())
}
