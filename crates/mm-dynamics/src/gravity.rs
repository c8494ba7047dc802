//! Gravity vector `G(q) = RNEA(q, 0, 0)` (thesis Eq. 2.17, Eq. 3.11 for the planar model),
//! with a sweep that skips every velocity term.
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::data::DynamicsData;
use crate::rnea::pass;
use mm_core::MmError;
use mm_kinematics::tree::Model;
use nalgebra::DVector;

/// Gravity vector `G(q)` for the free-fall acceleration `data.gravity()`: the joint forces
/// that hold the robot still at `q` (len nv; N·m, N). Equal to `∂V/∂q` of
/// [`crate::potential_energy()`].
///
/// Returns `data.tau()`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q`.
pub fn gravity<'d>(
    model: &Model,
    data: &'d mut DynamicsData,
    q: &[f64],
) -> Result<&'d DVector<f64>, MmError> {
    data.check_q(model, q)?;
    let g = data.gravity_W;
    pass(model, data, q, None, None, &g, false);
    Ok(&data.tau)
}
