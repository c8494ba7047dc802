//! Kinematic trees loaded from URDF: the immutable [`Model`], its workspace [`Data`], and
//! one module per algorithm (all allocation-free after [`Data::new`]).
//!
//! ```text
//! let model = Model::from_urdf_file("robot.urdf")?;       // or crate::robots::ur10()
//! let mut data = Data::new(&model);
//! let ee = model.frame_id("tool0")?;                      // or model.default_ee()
//! fk(&model, &mut data, &q)?;                             // data.body_placements()
//! let X_WE = frame_pose(&model, &data, ee)?;              // pose of any link frame
//! let J_WE = frame_jacobian(&model, &mut data, &q, ee)?;  // 6 × nv, [linear; angular]
//! let dJ_v = frame_jdot_v(&model, &mut data, &q, &v, ee)?;
//! let mut d = FrameDerivativesData::new(&model);          // ∂(J v)/∂q, ∂(J a + J̇ v)/∂(q, v)
//! frame_acceleration_derivatives(&model, &mut data, &mut d, &q, &v, &a, ee)?;
//! solve_ik(&model, &mut data, ee, &IkTarget::Position(p), &mut q, &IkOptions::default())?;
//! ```
//! See [`model`] for the data layout (body order, frames, merged fixed joints).

pub mod data;
pub mod error;
pub mod fk;
pub mod frame_derivatives;
pub mod ik;
pub mod jacobian;
pub mod jdot;
pub mod kinematics;
pub mod model;
pub mod urdf;

pub use data::Data;
pub use error::ModelError;
pub use fk::{fk, fk_frame, frame_pose};
pub use frame_derivatives::{frame_acceleration_derivatives, FrameDerivativesData};
pub use ik::{solve_ik, IkError, IkOptions, IkSolution, IkTarget};
pub use jacobian::{frame_jacobian, frame_jacobian_at_last_fk};
pub use jdot::{frame_jdot_v, frame_jdot_v_at_last_fk};
pub use kinematics::TreeKinematics;
pub use model::{Body, Frame, FrameId, Joint, JointId, JointLimits, Model};
pub use urdf::{UrdfError, UrdfProblem};
