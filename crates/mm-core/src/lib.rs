//! # mm-core
//!
//! The shared vocabulary of `mm`: frame notation ([`notation`]), state and reference
//! types ([`state`]), the error type ([`MmError`]) and the block traits of the
//! thesis' control architecture (Fig. 4.6) in [`traits`]:
//!
//! ```text
//!  reference (p_d, ṗ_d, p̈_d in world)
//!         │
//!         ▼
//!  RedundancyResolver ──► Split { arm target (arm frame), base target (world), ρ }
//!         │                                  ▲
//!         │   measured f ─► ContactObserver ─► ForceLaw ─► p_f
//!         ▼                                  │
//!       Composer (parallel composition: Split + p_f, respecting ρ limits)
//!         │
//!         ▼
//!  MotionController (inverse dynamics → τ | inverse kinematics → q_cmd)
//!         │  uses Kinematics + Dynamics
//!         ▼
//!  Plant + environment + sensors ──► measurement (q, q̇, f) back to the top
//! ```
//!
//! Conventions (the whole project): SI units (m, rad, s, kg, N, N·m); the force `f` is
//! the force the end-effector exerts **on the environment**; the plant obeys
//! `M q̈ + C + G = τ − Jᵀ f` (thesis Eq. 2.17).

pub mod error;
pub mod format;
pub mod linalg;
pub mod motion;
pub mod notation;
pub mod pipeline;
pub mod prelude;
pub mod state;
pub mod task;
pub mod traits;
pub mod validate;

#[cfg(feature = "testing")]
pub mod testing;

pub use error::MmError;
pub use format::fmt_num;
pub use nalgebra;
/// Short alias of [`nalgebra`] (the same crate).
pub use nalgebra as na;
pub use pipeline::{Controller, ControllerInput, ControllerOutput, NoForceControl};
pub use state::{
    ActuatorCommand, CommandKind, ContactState, JointState, Measurement, Reference, Rho, Split,
    SplitFlags, TaskReference,
};
pub use task::{ArmTask, ArmTaskKind, BaseCoordinates, SplitKinematics};
pub use traits::{
    Composer, ContactObserver, Dynamics, DynamicsWorkspace, ForceLaw, Kinematics, MotionController,
    RedundancyResolver,
};
