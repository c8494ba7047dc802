//! [`TreeKinematics`]: a URDF tree with one end-effector frame as an
//! [`mm_core::Kinematics`] implementation.
//! Real-time safe: yes (every method is allocation-free after construction).
#![allow(non_snake_case)]

use crate::tree::data::Data;
use crate::tree::error::ModelError;
use crate::tree::fk::{check_frame, fk_frame};
use crate::tree::jacobian::frame_jacobian;
use crate::tree::jdot::frame_jdot_v;
use crate::tree::model::{FrameId, Model};
use mm_core::validate::check_len;
use mm_core::{Kinematics, MmError};
use nalgebra::{DMatrix, Isometry3, Vector6};
use std::sync::Arc;

/// A kinematic tree, its workspace and the end-effector frame E.
///
/// The model is held in an [`Arc`]: it is immutable after loading, so several views (one
/// per end-effector, a [`crate::MobileTree`], a dynamics model) can share one copy, and
/// cloning a `TreeKinematics` copies only the pointer and the workspace. Constructors take
/// `impl Into<Arc<Model>>`: pass a `Model` (moved into a new `Arc`) or an `Arc<Model>`
/// (shared).
#[derive(Debug, Clone)]
pub struct TreeKinematics {
    model: Arc<Model>,
    data: Data,
    ee: FrameId,
}

impl TreeKinematics {
    /// Wraps `model` with end-effector frame `ee`.
    ///
    /// # Errors
    /// `MmError::InvalidParameter` if `ee` is not a frame of `model`.
    pub fn new(model: impl Into<Arc<Model>>, ee: FrameId) -> Result<Self, MmError> {
        let model = model.into();
        check_frame(&model, ee)?;
        let data = Data::new(&model);
        Ok(Self { model, data, ee })
    }

    /// Wraps `model` with its default end-effector ([`Model::default_ee`]: the unique leaf link).
    ///
    /// # Errors
    /// `MmError::Unsupported` if the model has no unique leaf link (name the frame with
    /// [`TreeKinematics::with_ee_name`]).
    pub fn with_default_ee(model: impl Into<Arc<Model>>) -> Result<Self, MmError> {
        let model = model.into();
        let ee = model.default_ee().ok_or(MmError::Unsupported(
            "the model has no unique leaf link: name the end-effector frame",
        ))?;
        Self::new(model, ee)
    }

    /// Wraps `model` with the end-effector frame of the link called `name`.
    ///
    /// # Errors
    /// [`ModelError::UnknownFrame`] (naming the link and close candidates) if there is no
    /// such link. It converts into [`MmError`] for callers returning that.
    pub fn with_ee_name(model: impl Into<Arc<Model>>, name: &str) -> Result<Self, ModelError> {
        let model = model.into();
        let ee = model.frame_id(name)?;
        Ok(Self::new(model, ee)?)
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The shared model (clone the `Arc` to build another view of the same tree).
    pub fn shared_model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The workspace (body placements of the last call).
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// The end-effector frame.
    pub fn ee(&self) -> FrameId {
        self.ee
    }

    /// The model and the mutable workspace, for algorithms built on this view.
    pub(crate) fn parts_mut(&mut self) -> (&Model, &mut Data) {
        (&self.model, &mut self.data)
    }
}

impl Kinematics for TreeKinematics {
    fn nq(&self) -> usize {
        self.model.nq()
    }

    fn nv(&self) -> usize {
        self.model.nv()
    }

    fn ee_pose(&mut self, q: &[f64], x_we: &mut Isometry3<f64>) -> Result<(), MmError> {
        let X_WE = fk_frame(&self.model, &mut self.data, q, self.ee)?;
        *x_we = X_WE.to_isometry();
        Ok(())
    }

    fn ee_jacobian(&mut self, q: &[f64], j_we: &mut DMatrix<f64>) -> Result<(), MmError> {
        check_len("j_we rows", j_we.nrows(), 6)?;
        check_len("j_we cols", j_we.ncols(), self.model.nv())?;
        let J = frame_jacobian(&self.model, &mut self.data, q, self.ee)?;
        j_we.copy_from(J);
        Ok(())
    }

    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], dj_v: &mut Vector6<f64>) -> Result<(), MmError> {
        *dj_v = *frame_jdot_v(&self.model, &mut self.data, q, v, self.ee)?;
        Ok(())
    }
}
