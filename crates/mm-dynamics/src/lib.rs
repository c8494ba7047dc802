//! # mm-dynamics
//!
//! Rigid-body dynamics of the mobile manipulators of `mm`, without symbolic algebra:
//!
//! * [`planar`]: the thesis' closed-form dynamics of the planar 3-DoF model (Eq. 3.7-3.11,
//!   errata fixed), the reference every generic algorithm is checked against.
//!
//! Conventions (THESIS-NOTES): SI units; the plant obeys `M q̈ + C(q, q̇) q̇ + G = τ − Jᵀ f`
//! (thesis Eq. 2.17) where `f` is the force the robot exerts on the environment.

pub mod planar;

pub use planar::{PlanarDynamics, PlanarParameters, STANDARD_GRAVITY};
