//! The split task of a mobile manipulator: `[arm end-effector in the arm frame; base pose]`.
//!
//! The thesis (§4.2, Eq. 4.8 with Eq. 2.11) tracks the redundancy resolution's output with
//! a task vector that makes the Jacobian square: the end-effector relative to the arm base
//! (expressed in the arm frame A, which moves with the base) stacked on the base pose
//! `(x_b, y_b, θ)` in W. Because p_AE depends only on the arm joints and the base pose *is*
//! the base coordinates, the task Jacobian is block diagonal `[[J_A, 0], [0, I]]`.
//!
//! [`SplitKinematics`] is what a model provides so that the generic motion controllers in
//! [`crate::motion`] can track a [`crate::Split`] on any mobile manipulator.

#![allow(non_snake_case)]

use crate::MmError;
use nalgebra::{DMatrix, Matrix3, Vector3, Vector6};

/// Indices of the base coordinates in `q` and `v` (`None`: the model has no such
/// coordinate, e.g. the planar model has only `x_b`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BaseCoordinates {
    /// Index of x_b (m).
    pub x: Option<usize>,
    /// Index of y_b (m).
    pub y: Option<usize>,
    /// Index of the heading θ (rad).
    pub theta: Option<usize>,
}

impl BaseCoordinates {
    /// `[x, y, θ]` as an array, for iteration.
    pub fn as_array(&self) -> [Option<usize>; 3] {
        [self.x, self.y, self.theta]
    }
}

/// Which part of the end-effector pose the arm task controls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ArmTaskKind {
    /// Position in the vertical x-y plane of the arm frame (planar arms): 2 rows.
    PlanarPosition,
    /// Position p_AE: 3 rows.
    Position,
    /// Position p_AE and orientation R_AE: 6 rows (linear first).
    Pose,
}

impl ArmTaskKind {
    /// Number of task rows.
    pub const fn dim(self) -> usize {
        match self {
            ArmTaskKind::PlanarPosition => 2,
            ArmTaskKind::Position => 3,
            ArmTaskKind::Pose => 6,
        }
    }
}

/// The arm part of the split task at one state, filled by [`SplitKinematics::arm_task`].
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTask {
    /// End-effector position relative to the arm base, in the arm frame A, m.
    pub p_AE: Vector3<f64>,
    /// End-effector orientation in the arm frame (used by [`ArmTaskKind::Pose`]).
    pub R_AE: Matrix3<f64>,
    /// Arm-frame Jacobian: rows 0-2 ṗ_AE, rows 3-5 ω of E relative to A, both in A
    /// (6 × nv; base columns are zero by construction).
    pub J_AE: DMatrix<f64>,
    /// `J̇_AE v` (6): the arm-frame acceleration of E when q̈ = 0.
    pub dJ_v_AE: Vector6<f64>,
    /// World linear Jacobian of the end-effector origin (3 × nv), for the `Jᵀ f`
    /// contact feed-forward of Eq. (4.2).
    pub J_WE_lin: DMatrix<f64>,
}

impl ArmTask {
    /// Buffers for a model with `nv` velocity coordinates.
    pub fn zeros(nv: usize) -> Self {
        Self {
            p_AE: Vector3::zeros(),
            R_AE: Matrix3::identity(),
            J_AE: DMatrix::zeros(6, nv),
            dJ_v_AE: Vector6::zeros(),
            J_WE_lin: DMatrix::zeros(3, nv),
        }
    }
}

/// Kinematics of the split task of a mobile manipulator (see the module docs).
pub trait SplitKinematics {
    /// Number of position coordinates.
    fn nq(&self) -> usize;
    /// Number of velocity coordinates.
    fn nv(&self) -> usize;
    /// Where the base coordinates are in `q`/`v`.
    fn base_coordinates(&self) -> BaseCoordinates;
    /// Which rows of the arm task the model supports natively (the motion controller uses
    /// this many rows; with the base rows the task is square).
    fn arm_task_kind(&self) -> ArmTaskKind;
    /// Fills `out` at state (q, v). `out` must come from [`ArmTask::zeros`]`(nv)`.
    fn arm_task(&mut self, q: &[f64], v: &[f64], out: &mut ArmTask) -> Result<(), MmError>;
}

impl<T: SplitKinematics + ?Sized> SplitKinematics for Box<T> {
    fn nq(&self) -> usize {
        (**self).nq()
    }
    fn nv(&self) -> usize {
        (**self).nv()
    }
    fn base_coordinates(&self) -> BaseCoordinates {
        (**self).base_coordinates()
    }
    fn arm_task_kind(&self) -> ArmTaskKind {
        (**self).arm_task_kind()
    }
    fn arm_task(&mut self, q: &[f64], v: &[f64], out: &mut ArmTask) -> Result<(), MmError> {
        (**self).arm_task(q, v, out)
    }
}
