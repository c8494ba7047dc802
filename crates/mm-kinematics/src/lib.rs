//! # mm-kinematics
//!
//! Kinematic models of mobile manipulators, allocation-free after construction
//! (Model/Data split): the thesis' closed-form models and any URDF kinematic tree, with a
//! mobile base written as URDF joints. Conventions: SI units, `J_WE` 6 × nv with the linear
//! rows first, both halves in world coordinates (see `mm_core::notation`).
//!
//! * [`scalar`]: the scalar trait [`Real`] of the generic algorithms (`f64`, `f32`,
//!   forward-mode dual numbers of [`num_dual`] with the default feature `dual`); model
//!   parameters stay `f64`.
//! * [`algebra`]: spatial algebra (transforms, [angular; linear] motion/force vectors,
//!   spatial inertia) on static nalgebra types.
//! * [`tree`]: kinematic trees from URDF (`Model`, `Data`, FK, frame Jacobian, J̇v, the
//!   frame velocity/acceleration derivatives `∂(J v)/∂q`, `∂(J a + J̇ v)/∂(q, v)`, IK).
//! * [`robots`]: built-in URDF robots (UR10, UR10 on a Ridgeback base).
//! * [`planar`]: the thesis' planar 3-DoF model (§3.1.1), `q = [q1, q2, x_b]`.
//! * [`spatial`]: the thesis' spatial 6-DoF model (§3.2.1), `q = [q1, q2, q3, x_b, y_b, θ]`.
//! * [`analytic_ik`]: closed-form IK of the thesis' arms (elbow branches, workspace errors).
//! * [`mobile_tree`]: a URDF tree as a mobile manipulator (the split task of `mm_core::task`).
//! * [`rho`]: redundancy-parameter maps, bounds and the manipulability band (errata fixed).
//! * [`prelude`]: one glob import with the above and [`mm_core::prelude`].
//! * `testing` (feature `testing`): random URDF trees, configuration strategies and the
//!   Jacobian / J̇v / IK consistency checks users property-test their models with.

pub mod algebra;
pub mod analytic_ik;
pub mod mobile_tree;
pub mod planar;
pub mod prelude;
pub mod rho;
pub mod robots;
pub mod scalar;
pub mod spatial;
pub mod tree;

/// The shared vocabulary crate (traits, state types, `MmError`), re-exported so that a
/// program depending only on `mm-kinematics` can name it.
pub use mm_core;
/// The linear-algebra crate of every public signature (the same version as `mm_core`'s).
pub use nalgebra;
/// The dual-number crate of the generic algorithms' forward-mode instantiations
/// (feature `dual`, on by default): `num_dual::Dual64` is a [`scalar::Real`].
#[cfg(feature = "dual")]
pub use num_dual;
pub use scalar::Real;

pub use analytic_ik::Elbow;
pub use mobile_tree::MobileTree;
pub use planar::{PlanarInertials, PlanarModel};
pub use rho::{PlanarRhoMap, RhoLimits, SpatialRhoMap};
pub use spatial::SpatialModel;

#[cfg(any(test, feature = "testing"))]
pub mod testing;
