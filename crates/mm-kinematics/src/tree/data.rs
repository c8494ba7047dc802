//! [`Data`]: every buffer the tree algorithms need, allocated once from a [`Model`].
#![allow(non_snake_case)]

use crate::algebra::{Motion, Transform};
use crate::scalar::Real;
use crate::tree::model::Model;
use nalgebra::{DMatrix, DVector};

/// Workspace of the kinematic algorithms of one [`Model`] (allocated in [`Data::new`] or
/// [`Data::for_model`], never resized afterwards), in the scalar `T` of the state (`f64`
/// by default; `f32` or a dual number, see [`crate::scalar`]). The model's parameters stay
/// `f64`.
///
/// After [`crate::tree::fk()`] the body placements `X_WB[i]` are valid for the `q` passed.
/// [`crate::tree::solve_ik`] runs on a `Data<f64>` only.
#[derive(Debug, Clone)]
pub struct Data<T = f64> {
    /// World placement `X_WB` of each body frame (len `nbodies`), valid after `fk`.
    pub(crate) X_WB: Vec<Transform<T>>,
    /// World-aligned spatial velocity of each body, [angular; linear] with the linear part
    /// at the world origin (len `nbodies`), valid after `frame_jdot_v`.
    pub(crate) v_W: Vec<Motion<T>>,
    /// World-aligned spatial acceleration bias (a = 0) of each body (len `nbodies`).
    pub(crate) a_W: Vec<Motion<T>>,
    /// Frame Jacobian buffer, 6 × nv ([linear; angular] rows, world-aligned).
    pub(crate) J: DMatrix<T>,
    /// `J̇ v` of the last `frame_jdot_v` call, [linear; angular].
    pub(crate) dJ_v: nalgebra::Vector6<T>,
    /// IK scratch: a configuration (len nq).
    pub(crate) q_ik: DVector<f64>,
    /// IK scratch: a step (len nv).
    pub(crate) dq_ik: DVector<f64>,
}

impl Data<f64> {
    /// Allocates the `f64` buffers for `model` (for another scalar: [`Data::for_model`]).
    pub fn new(model: &Model) -> Self {
        Self::for_model(model)
    }
}

impl<T: Real> Data<T> {
    /// Allocates the buffers for `model` in the scalar `T`, e.g.
    /// `Data::<f32>::for_model(&model)` ([`Data::new`] is the `f64` form).
    pub fn for_model(model: &Model) -> Self {
        let n = model.nbodies();
        Self {
            X_WB: vec![Transform::identity(); n],
            v_W: vec![Motion::zero(); n],
            a_W: vec![Motion::zero(); n],
            J: DMatrix::zeros(6, model.nv()),
            dJ_v: nalgebra::Vector6::zeros(),
            q_ik: DVector::zeros(model.nq()),
            dq_ik: DVector::zeros(model.nv()),
        }
    }

    /// World placements `X_WB` of all bodies (valid after [`crate::tree::fk()`]).
    pub fn body_placements(&self) -> &[Transform<T>] {
        &self.X_WB
    }

    /// World placement `X_WB` of body `i` (valid after [`crate::tree::fk()`]).
    pub fn body_placement(&self, i: usize) -> &Transform<T> {
        &self.X_WB[i]
    }

    /// The Jacobian of the last `frame_jacobian` call (6 × nv).
    pub fn jacobian(&self) -> &DMatrix<T> {
        &self.J
    }
}
