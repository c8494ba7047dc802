//! The names most programs need, in one glob import:
//!
//! ```
//! use mm_core::prelude::*;
//!
//! let state = JointState::zeros(3, 3);
//! let p: Vector3<f64> = Vector3::new(1.0, 0.5, 0.0);
//! let target = TaskReference::at_rest(p);
//! assert!(target.check_finite().is_ok());
//! let _reference = Reference::EndEffector(target);
//! assert_eq!(state.q, DVector::<f64>::zeros(3));
//! ```
//!
//! Contents: the block traits ([`Kinematics`], [`Dynamics`], [`RedundancyResolver`],
//! [`ContactObserver`], [`ForceLaw`], [`Composer`], [`MotionController`],
//! [`SplitKinematics`]), the state, reference and command types, [`MmError`], the
//! [`Controller`] pipeline with [`NoForceControl`], and the nalgebra types of the public
//! signatures (`Vector3`, `Vector6`, `Matrix3`, `Matrix6`, `Isometry3`, `UnitQuaternion`,
//! `Translation3`, `Rotation3`, `DVector`, `DMatrix`). The whole of nalgebra is
//! [`crate::nalgebra`].

pub use crate::error::MmError;
pub use crate::pipeline::{Controller, ControllerInput, ControllerOutput, NoForceControl};
pub use crate::state::{
    ActuatorCommand, CommandKind, ContactState, JointState, Measurement, Reference, Rho, Split,
    SplitFlags, TaskReference,
};
pub use crate::task::{ArmTask, ArmTaskKind, BaseCoordinates, SplitKinematics};
pub use crate::traits::{
    Composer, ContactObserver, Dynamics, DynamicsWorkspace, ForceLaw, Kinematics, MotionController,
    RedundancyResolver,
};
pub use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion,
    Vector3, Vector6,
};
