//! [`MobileTree`]: a URDF kinematic tree seen as a mobile manipulator, i.e. the split task
//! `[arm end-effector in the arm frame; base pose]` of [`mm_core::task`].
//!
//! The base is written in the URDF as joints (prismatic x, prismatic y, continuous yaw);
//! the arm frame A is a link fixed to the base (e.g. `arm_base_link`, the arm's mount).
//! With `X_WA` depending only on the base coordinates:
//! ```text
//!   p_AE = R_WAᵀ (p_WE − p_WA) − p_MO,     R_AE = R_WAᵀ R_WE   (p_MO: optional origin offset)
//!   J_AE[:, arm] = blockdiag(R_WAᵀ, R_WAᵀ) · J_WE[:, arm],   J_AE[:, base] = 0
//!   J̇_AE v = blockdiag(R_WAᵀ, R_WAᵀ) · J̇_WE(q, v_arm) v_arm   (v_arm: v with base entries 0)
//! ```
//! (the last line holds because with the base at rest A is an inertial frame at that instant).
//! Real-time safe: yes (no allocation in `arm_task` after construction).
#![allow(non_snake_case)]

use crate::tree::fk::frame_pose;
use crate::tree::jacobian::frame_jacobian;
use crate::tree::jdot::frame_jdot_v_at_last_fk;
use crate::tree::{FrameId, Model, ModelError, TreeKinematics};
use mm_core::validate::check_vec;
use mm_core::{ArmTask, ArmTaskKind, BaseCoordinates, Kinematics, MmError, SplitKinematics};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};
use std::sync::Arc;

/// A URDF tree with an end-effector frame, an arm-mount frame and base coordinates.
#[derive(Debug, Clone)]
pub struct MobileTree {
    /// The whole tree with its end-effector (the world-frame `Kinematics`).
    kin: TreeKinematics,
    mount: FrameId,
    base: BaseCoordinates,
    kind: ArmTaskKind,
    v_arm: DVector<f64>,
    /// Origin of the reported arm frame relative to the mount, in mount axes (see
    /// [`MobileTree::with_arm_origin`]).
    origin_offset: Vector3<f64>,
}

impl MobileTree {
    /// Builds the split-task view of `model` (a `Model`, moved into a new [`Arc`], or a
    /// shared `Arc<Model>`: the model is immutable, so views share one copy).
    ///
    /// * `ee`, `mount`: link names of the end-effector and of the arm frame A;
    /// * `base`: indices of x_b, y_b, θ in `q`/`v`;
    /// * `kind`: the arm task rows ([`ArmTaskKind::Pose`] for a 6-joint arm).
    ///
    /// # Errors
    /// [`ModelError::UnknownFrame`] for an unknown link name;
    /// [`ModelError::MountMovesWithArm`] for a mount frame that moves with a non-base joint;
    /// [`ModelError::Invalid`] for base indices out of range or repeated and for a task
    /// that is not square (arm rows + base coordinates ≠ nv).
    pub fn new(
        model: impl Into<Arc<Model>>,
        ee: &str,
        mount: &str,
        base: BaseCoordinates,
        kind: ArmTaskKind,
    ) -> Result<Self, ModelError> {
        let model: Arc<Model> = model.into();
        let ee = model.frame_id(ee)?;
        let mount_id = model.frame_id(mount)?;
        let nv = model.nv();
        let idx: Vec<usize> = base.as_array().into_iter().flatten().collect();
        for (k, &i) in idx.iter().enumerate() {
            if i >= nv || idx[..k].contains(&i) {
                return Err(MmError::InvalidParameter {
                    name: "base coordinate index",
                    value: i as f64,
                    reason: "must be < nv and distinct",
                }
                .into());
            }
        }
        if kind.dim() + idx.len() != nv {
            return Err(MmError::DimensionMismatch {
                what: "arm task rows + base coordinates vs nv",
                expected: nv,
                got: kind.dim() + idx.len(),
            }
            .into());
        }
        // The mount may move only with base joints.
        let mut body = model.frame(mount_id).body();
        while let Some(b) = body {
            if !idx.contains(&model.body(b).idx_v()) {
                return Err(ModelError::MountMovesWithArm {
                    file: model.source().to_string(),
                    mount: mount.to_string(),
                    joint: model.body(b).joint_name().to_string(),
                });
            }
            body = model.body(b).parent();
        }
        let kin = TreeKinematics::new(model, ee)?;
        Ok(Self {
            v_arm: DVector::zeros(nv),
            origin_offset: Vector3::zeros(),
            kin,
            mount: mount_id,
            base,
            kind,
        })
    }

    /// The base coordinates of the movable joints named `x`, `y`, `theta` (any may be
    /// `None`).
    ///
    /// # Errors
    /// [`ModelError::UnknownJoint`] (with close candidates) if a name is not a movable
    /// joint of `model`.
    pub fn base_coordinates_of(
        model: &Model,
        x: Option<&str>,
        y: Option<&str>,
        theta: Option<&str>,
    ) -> Result<BaseCoordinates, ModelError> {
        let find = |name: Option<&str>| -> Result<Option<usize>, ModelError> {
            name.map(|n| model.joint_id(n).map(|j| model.joint_body(j).idx_v()))
                .transpose()
        };
        Ok(BaseCoordinates {
            x: find(x)?,
            y: find(y)?,
            theta: find(theta)?,
        })
    }

    /// The built-in 9-DoF UR10 on a Ridgeback (`robots::ridgeback_ur10`): EE `tool0`, arm
    /// frame `arm_base_link`, base `q[0..3] = (x_b, y_b, θ)`, full-pose arm task.
    pub fn ridgeback_ur10() -> Result<Self, MmError> {
        Ok(Self::new(
            crate::robots::ridgeback_ur10(),
            "tool0",
            "arm_base_link",
            BaseCoordinates {
                x: Some(0),
                y: Some(1),
                theta: Some(2),
            },
            ArmTaskKind::Pose,
        )?)
    }

    /// Reports p_AE relative to a point `p_MO` (m, in the mount frame's axes) instead of the
    /// mount origin: `p_AE = R_WAᵀ (p_WE − p_WA) − p_MO`. Jacobians are unchanged.
    ///
    /// Use it to match another model's arm-frame convention, e.g. the thesis' spatial model,
    /// whose arm frame lies on the ground below the mount and ignores the lateral offset:
    /// for the built-in Ridgeback + UR10 that is `p_MO = (0, −0.01, −0.653)`
    /// (see [`MobileTree::ridgeback_ur10_spatial_convention`]).
    pub fn with_arm_origin(mut self, p_MO: Vector3<f64>) -> Self {
        self.origin_offset = p_MO;
        self
    }

    /// [`MobileTree::ridgeback_ur10`] reporting p_AE in the arm frame of the thesis'
    /// spatial model ([`crate::SpatialModel`]: origin on the ground below the mount, on the
    /// base's x axis), so the spatial resolvers' splits drive the 9-DoF robot directly.
    pub fn ridgeback_ur10_spatial_convention() -> Result<Self, MmError> {
        Ok(Self::ridgeback_ur10()?.with_arm_origin(Vector3::new(0.0, -0.01, -0.653)))
    }

    /// The underlying model.
    pub fn model(&self) -> &Model {
        self.kin.model()
    }

    /// The shared model (clone the `Arc` to build another view of the same tree).
    pub fn shared_model(&self) -> &Arc<Model> {
        self.kin.shared_model()
    }

    /// The end-effector frame.
    pub fn ee(&self) -> FrameId {
        self.kin.ee()
    }

    /// The arm frame A.
    pub fn mount(&self) -> FrameId {
        self.mount
    }
}

/// The end-effector kinematics of the whole tree (world frame), as for
/// [`crate::tree::TreeKinematics`].
impl Kinematics for MobileTree {
    fn nq(&self) -> usize {
        self.kin.nq()
    }
    fn nv(&self) -> usize {
        self.kin.nv()
    }
    fn ee_pose(&mut self, q: &[f64], x_we: &mut Isometry3<f64>) -> Result<(), MmError> {
        self.kin.ee_pose(q, x_we)
    }
    fn ee_jacobian(&mut self, q: &[f64], j_we: &mut DMatrix<f64>) -> Result<(), MmError> {
        self.kin.ee_jacobian(q, j_we)
    }
    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], dj_v: &mut Vector6<f64>) -> Result<(), MmError> {
        self.kin.ee_jdot_v(q, v, dj_v)
    }
}

impl SplitKinematics for MobileTree {
    fn nq(&self) -> usize {
        self.kin.nq()
    }
    fn nv(&self) -> usize {
        self.kin.nv()
    }
    fn base_coordinates(&self) -> BaseCoordinates {
        self.base
    }
    fn arm_task_kind(&self) -> ArmTaskKind {
        self.kind
    }
    fn arm_task(&mut self, q: &[f64], v: &[f64], out: &mut ArmTask) -> Result<(), MmError> {
        let ee = self.kin.ee();
        let (model, data) = self.kin.parts_mut();
        let nv = model.nv();
        check_vec("v", v, nv)?;
        if out.J_AE.ncols() != nv || out.J_WE_lin.ncols() != nv {
            return Err(MmError::DimensionMismatch {
                what: "ArmTask buffers (columns)",
                expected: nv,
                got: out.J_AE.ncols(),
            });
        }
        let J = frame_jacobian(model, data, q, ee)?;
        for j in 0..nv {
            for r in 0..3 {
                out.J_WE_lin[(r, j)] = J[(r, j)];
            }
        }
        let X_WE = frame_pose(model, data, ee)?;
        let X_WA = frame_pose(model, data, self.mount)?;
        let Rt = X_WA.rotation.transpose();
        out.p_AE = Rt * (X_WE.translation - X_WA.translation) - self.origin_offset;
        out.R_AE = Rt * X_WE.rotation;
        let J = data.jacobian();
        let base = self.base.as_array();
        for j in 0..nv {
            let is_base = base.contains(&Some(j));
            let lin = Vector3::new(J[(0, j)], J[(1, j)], J[(2, j)]);
            let ang = Vector3::new(J[(3, j)], J[(4, j)], J[(5, j)]);
            let (l, a) = if is_base {
                (Vector3::zeros(), Vector3::zeros())
            } else {
                (Rt * lin, Rt * ang)
            };
            for r in 0..3 {
                out.J_AE[(r, j)] = l[r];
                out.J_AE[(r + 3, j)] = a[r];
            }
        }
        self.v_arm.copy_from_slice(v);
        for i in base.into_iter().flatten() {
            self.v_arm[i] = 0.0;
        }
        // FK already ran at q (frame_jacobian above).
        let dj = frame_jdot_v_at_last_fk(model, data, self.v_arm.as_slice(), ee)?;
        let l = Rt * Vector3::new(dj[0], dj[1], dj[2]);
        let a = Rt * Vector3::new(dj[3], dj[4], dj[5]);
        out.dJ_v_AE = Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z);
        Ok(())
    }
}
