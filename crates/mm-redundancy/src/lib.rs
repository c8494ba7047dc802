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
//!   velocity/acceleration limits; clarabel or the allocation-free active-set backend);
//!   any of them becomes a
//!   [`mm_core::RedundancyResolver`] through [`IntegratingResolver`] (closed-loop IK) or,
//!   at acceleration level, [`IntegratingAccelerationResolver`], on the planar and spatial
//!   models and on URDF mobile manipulators ([`TreeSplit`], e.g. the 9-DoF Ridgeback + UR10).
//! * Position-level resolvers on the redundancy parameters ρ (thesis §4.1), implementing
//!   [`mm_core::RedundancyResolver`], each one type generic over the model's ρ map (a trait
//!   the planar and the spatial map implement): [`AnalyticResolver`] (Eq. 4.5-4.7 in closed
//!   form, errata fixed; [`AnalyticRhoMap`]), [`QpResolver`] (Listing 5.1 as a QP with an
//!   open set of objectives, the trait [`RhoObjective`]: the thesis' terms of Eq. 4.2-4.7
//!   and user-defined ones; [`QpRhoMap`]: exact closed form on the planar model, clarabel on
//!   the spatial one), [`Handover`] (C¹ base/arm handover, beyond the thesis;
//!   [`HandoverRhoMap`]), with the aliases [`PlanarAnalyticResolver`] /
//!   [`SpatialAnalyticResolver`], [`PlanarQpResolver`] / [`SpatialQpResolver`],
//!   [`PlanarSmoothHandover`] / [`SmoothHandover`]; and [`Bypass`] (§4.4).
//! * Small dense QP machinery: [`qp::DenseQp`] on clarabel and the allocation-free
//!   active-set box-QP solver [`active_set::BoxQp`].
//!
//! Real-time safety: every resolver except the clarabel-based ones (the spatial QP
//! resolver and the velocity QP with the clarabel backend) allocates nothing per call
//! after construction (`tests/allocations.rs` proves it); those allocate once per call.
//! The planar QP resolver solves its one-variable QP in closed form.
//! Times per call: `benches/README.md`.
//!
//! [`prelude`] gathers the traits and types most users need; [`mm_core`], [`mm_kinematics`]
//! and [`nalgebra`] are re-exported.

/// The core crate (traits, state types, errors), re-exported so that users of this crate
/// need no separate dependency with a matching version.
pub use mm_core;
/// The kinematics crate (models, ρ maps, URDF trees), re-exported.
pub use mm_kinematics;
/// The linear-algebra crate of the public API (`Vector3`, `Matrix2`, …), re-exported.
pub use nalgebra;

pub mod acceleration;
pub mod active_set;
pub mod analytic;
pub mod bypass;
pub mod integrating;
pub mod linalg;
pub mod objectives;
pub mod projected_gradient;
pub mod pseudo_inverse;
pub mod qp;
pub mod qp_resolver;
pub mod reduced_gradient;
pub mod rho_objective;
pub mod smooth;
pub mod task;
pub mod velocity;
pub mod velocity_qp;

pub use acceleration::ProjectedAcceleration;
pub use analytic::{
    AnalyticResolver, AnalyticRhoMap, Band, BaseReference, HeadingPolicy, PlanarAnalyticResolver,
    SpatialAnalyticResolver,
};
pub use bypass::Bypass;
pub use integrating::{
    ConfigurationSplit, IntegratingAccelerationResolver, IntegratingResolver, TreeSplit,
};
pub use objectives::{JointRange, Manipulability, Objective, ObjectiveSet, ObstacleClearance};
pub use projected_gradient::ProjectedGradient;
pub use pseudo_inverse::WeightedPseudoInverse;
pub use qp_resolver::{
    BaseHistory, PlanarQpResolver, QpCall, QpResolver, QpRhoMap, RhoConstraint, SpatialQpResolver,
};
pub use reduced_gradient::ReducedGradient;
pub use rho_objective::{
    BaseMotion, ManipulabilityMeasure, ManipulabilityOptimum, PanCentring, Quadratic,
    ReachCentring, RhoGeometry, RhoModel, RhoObjective, RhoQpContext,
};
pub use smooth::{Handover, HandoverRhoMap, PlanarSmoothHandover, SmoothHandover};
pub use task::{PinvWorkspace, TaskRows};
pub use velocity::{AccelerationResolver, VelocityResolver};
pub use velocity_qp::{QpBackend, VelocityQp, VelocityQpConfig};

/// The traits and types most users need: `use mm_redundancy::prelude::*;`.
pub mod prelude {
    pub use crate::{
        AccelerationResolver, AnalyticResolver, AnalyticRhoMap, Band, BaseMotion, BaseReference,
        Bypass, ConfigurationSplit, HeadingPolicy, IntegratingAccelerationResolver,
        IntegratingResolver, JointRange, Manipulability, ManipulabilityMeasure,
        ManipulabilityOptimum, Objective, ObjectiveSet, ObstacleClearance, PanCentring,
        PlanarAnalyticResolver, PlanarQpResolver, PlanarSmoothHandover, ProjectedAcceleration,
        ProjectedGradient, QpBackend, Quadratic, ReachCentring, ReducedGradient, RhoConstraint,
        RhoGeometry, RhoModel, RhoObjective, RhoQpContext, SmoothHandover, SpatialAnalyticResolver,
        SpatialQpResolver, TaskRows, TreeSplit, VelocityQp, VelocityQpConfig, VelocityResolver,
        WeightedPseudoInverse,
    };
    pub use mm_core::{MmError, RedundancyResolver, Reference, Split, TaskReference};
}
