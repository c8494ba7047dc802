//! # mm-redundancy
//!
//! Redundancy resolution for mobile manipulators (thesis §2.1.2 and §4.1).
//!
//! * Joint-space resolvers on the whole-body Jacobian of any [`mm_core::Kinematics`]
//!   model, behind the small traits [`VelocityResolver`] / [`AccelerationResolver`]:
//!   [`WeightedPseudoInverse`] (Eq. 2.5-2.6, damped least squares),
//!   [`ProjectedGradient`] (Eq. 2.7-2.9) with the [`objectives`] manipulability, joint
//!   range and obstacle clearance, [`ReducedGradient`] (Eq. 2.10),
//!   [`ProjectedAcceleration`] (Eq. 2.11-2.13) and [`VelocityQp`] (weighted QP with joint
//!   velocity/acceleration limits, clarabel).
//! * Small dense QP machinery on clarabel: [`qp::DenseQp`].
//!
//! Real-time safety: every resolver except the QP-based ones allocates nothing per call
//! after construction (`tests/allocations.rs` proves it).

pub mod acceleration;
pub mod linalg;
pub mod objectives;
pub mod projected_gradient;
pub mod pseudo_inverse;
pub mod qp;
pub mod reduced_gradient;
pub mod task;
pub mod velocity;
pub mod velocity_qp;

pub use acceleration::ProjectedAcceleration;
pub use objectives::{JointRange, Manipulability, Objective, ObjectiveSet, ObstacleClearance};
pub use projected_gradient::ProjectedGradient;
pub use pseudo_inverse::WeightedPseudoInverse;
pub use reduced_gradient::ReducedGradient;
pub use task::{PinvWorkspace, TaskRows};
pub use velocity::{AccelerationResolver, VelocityResolver};
pub use velocity_qp::VelocityQp;
