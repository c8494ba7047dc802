//! The names most programs need, in one glob import, including [`mm_core::prelude`]: a
//! program that depends only on `mm-kinematics` can write
//!
//! ```
//! use mm_kinematics::prelude::*;
//!
//! let model = robots::ur10();
//! let ee = model.frame_id("tool0")?;
//! let mut data = Data::new(&model);
//! let q = [0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
//! let x_we: Transform = fk_frame(&model, &mut data, &q, ee)?;
//! let j_we: DMatrix<f64> = frame_jacobian(&model, &mut data, &q, ee)?.clone();
//! assert_eq!(j_we.shape(), (6, 6));
//!
//! // The same frame through the `Kinematics` trait of mm-core.
//! let mut kin = TreeKinematics::new(model, ee)?;
//! let mut pose = Isometry3::identity();
//! kin.ee_pose(&q, &mut pose)?;
//! assert!((pose.translation.vector - x_we.translation).norm() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Contents: the thesis' models ([`PlanarModel`], [`SpatialModel`], [`PlanarInertials`])
//! and their redundancy maps ([`PlanarRhoMap`], [`SpatialRhoMap`], [`RhoLimits`],
//! [`Elbow`]); URDF trees ([`Model`], [`Data`], [`FrameId`], [`JointId`],
//! [`TreeKinematics`], [`MobileTree`], [`ModelError`], [`UrdfError`]); the tree algorithms
//! ([`fk()`], [`fk_frame`], [`frame_pose`], [`frame_jacobian`], [`frame_jdot_v`],
//! [`solve_ik`] with [`IkTarget`], [`IkOptions`], [`IkSolution`], [`IkError`]); the
//! rigid transform [`Transform`]; the built-in robots module [`robots`]; and everything of
//! [`mm_core::prelude`] (traits, state types, `MmError`, `Controller`, nalgebra types).

pub use crate::algebra::Transform;
pub use crate::analytic_ik::Elbow;
pub use crate::mobile_tree::MobileTree;
pub use crate::planar::{PlanarInertials, PlanarModel};
pub use crate::rho::{PlanarRhoMap, RhoLimits, SpatialRhoMap};
pub use crate::robots;
pub use crate::spatial::SpatialModel;
pub use crate::tree::{
    fk, fk_frame, frame_acceleration_derivatives, frame_jacobian, frame_jdot_v, frame_pose,
    solve_ik, Data, FrameDerivativesData, FrameId, IkError, IkOptions, IkSolution, IkTarget,
    JointId, Model, ModelError, TreeKinematics, UrdfError,
};
pub use mm_core::prelude::*;
