//! Kinetic and potential energy of a kinematic tree.
//!
//! Real-time safe: yes. Generic over the scalar `T:` [`Real`] of the state and the
//! [`DynamicsData`] (`f64` by default, `f32`, dual numbers); parameters and gravity `f64`.
#![allow(non_snake_case)]

use crate::data::DynamicsData;
use crate::rnea::check_qva;
use mm_core::MmError;
use mm_kinematics::algebra::Motion;
use mm_kinematics::scalar::Real;
use mm_kinematics::tree::Model;

/// Kinetic energy `T = ½ vᵀ M(q) v = Σ_i ½ v_iᵀ I_i v_i` (J), summed over the bodies'
/// spatial velocities `v_i` (body frames).
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q` or `v`.
pub fn kinetic_energy<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
    v: &[T],
) -> Result<T, MmError> {
    check_qva(model, data, q, v, None)?;
    let mut t = T::zero();
    for (i, b) in model.bodies().iter().enumerate() {
        let X = b.parent_placement(q[b.idx_q()]);
        let w = &mut data.w;
        let p = w.parent[i];
        let v_p = if p == usize::MAX {
            Motion::zero()
        } else {
            w.vel[p]
        };
        let mut vi = X.inv_act_motion(&v_p);
        w.S[i].add_to(&mut vi, v[b.idx_v()]);
        w.vel[i] = vi;
        t += w.inertia_B[i].kinetic_energy(&vi);
    }
    Ok(t)
}

/// Potential energy `V(q) = −Σ_i m_i g_Wᵀ c_W,i` (J) of the bodies in the gravity field
/// `data.gravity_w()`, with the COM positions `c_W,i` measured from the origin of W (the
/// world-fixed root link contributes a constant and is left out). `∂V/∂q = G(q)`.
///
/// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
/// the model's parameters stay `f64`.
///
/// # Errors
/// [`MmError::DimensionMismatch`] / [`MmError::NonFinite`] on bad `q`.
pub fn potential_energy<T: Real>(
    model: &Model,
    data: &mut DynamicsData<T>,
    q: &[T],
) -> Result<T, MmError> {
    data.check_q(model, q)?;
    data.w.placements(model, q);
    data.w.world_placements();
    let g = data.gravity_W.map(T::of_f64);
    let mut e = T::zero();
    for i in 0..model.nbodies() {
        let inertia = &data.w.inertia_B[i];
        let c_W = data.w.X_WB[i].act_point(&inertia.com);
        e -= inertia.mass * g.dot(&c_W);
    }
    Ok(e)
}
