//! [`Data`]: every buffer the tree algorithms need, allocated once from a [`Model`].
#![allow(non_snake_case)]

use crate::algebra::{Motion, Transform};
use crate::tree::model::Model;
use nalgebra::{DMatrix, DVector};

/// Workspace of the kinematic algorithms of one [`Model`] (allocated in [`Data::new`],
/// never resized afterwards).
///
/// After [`crate::tree::fk()`] the body placements `X_WB[i]` are valid for the `q` passed.
#[derive(Debug, Clone)]
pub struct Data {
    /// World placement `X_WB` of each body frame (len `nbodies`), valid after `fk`.
    pub(crate) X_WB: Vec<Transform>,
    /// World-aligned spatial velocity of each body, [angular; linear] with the linear part
    /// at the world origin (len `nbodies`), valid after `frame_jdot_v`.
    pub(crate) v_W: Vec<Motion>,
    /// World-aligned spatial acceleration bias (a = 0) of each body (len `nbodies`).
    pub(crate) a_W: Vec<Motion>,
    /// Frame Jacobian buffer, 6 × nv ([linear; angular] rows, world-aligned).
    pub(crate) J: DMatrix<f64>,
    /// `J̇ v` of the last `frame_jdot_v` call, [linear; angular].
    pub(crate) dJ_v: nalgebra::Vector6<f64>,
    /// IK scratch: a configuration (len nq).
    pub(crate) q_ik: DVector<f64>,
    /// IK scratch: a step (len nv).
    pub(crate) dq_ik: DVector<f64>,
}

impl Data {
    /// Allocates the buffers for `model`.
    pub fn new(model: &Model) -> Self {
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
    pub fn body_placements(&self) -> &[Transform] {
        &self.X_WB
    }

    /// World placement `X_WB` of body `i` (valid after [`crate::tree::fk()`]).
    pub fn body_placement(&self, i: usize) -> &Transform {
        &self.X_WB[i]
    }

    /// The Jacobian of the last `frame_jacobian` call (6 × nv).
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.J
    }
}
