//! # mm-dynamics
//!
//! Rigid-body dynamics of the mobile manipulators of `mm`, without symbolic algebra:
//!
//! * [`planar`]: the thesis' closed-form dynamics of the planar 3-DoF model (Eq. 3.7-3.11,
//!   errata fixed), the reference every generic algorithm is checked against.
//! * On a URDF kinematic tree [`mm_kinematics::tree::Model`], with every buffer in a
//!   [`DynamicsData`] (Model/Data split, no allocation per call after construction):
//!   [`rnea()`] inverse dynamics (optionally with contact wrenches), [`gravity()`] G(q),
//!   [`coriolis_vector()`] C(q, v) v, [`coriolis_matrix()`] C(q, v) with `Ṁ − 2C` skew,
//!   [`crba()`] M(q), [`aba()`] forward dynamics, [`forward_dynamics_crba()`] forward
//!   dynamics by CRBA + tree LᵀDL, [`kinetic_energy()`], [`potential_energy()`].
//!   Each result has its own buffer in the data ([`DynamicsData::tau`], [`DynamicsData::g`],
//!   [`DynamicsData::cv`], [`DynamicsData::m`], [`DynamicsData::qdd`], [`DynamicsData::c`]),
//!   and each algorithm has an `_into` form ([`rnea_into()`], [`crba_into()`], …) that
//!   writes into a buffer of the caller.
//! * Analytical derivatives (Carpentier & Mansard 2018) in a [`DerivativesData`]:
//!   [`rnea_derivatives()`] (`∂τ/∂q`, `∂τ/∂v`, `∂τ/∂a = M`) and [`aba_derivatives()`]
//!   (`∂q̈/∂q`, `∂q̈/∂v`, `∂q̈/∂τ = M⁻¹`).
//! * [`check_model()`]: the construction-time check that every joint moves some mass, with
//!   a [`DynamicsModelError`] naming the joint and link.
//! * [`TreeDynamics`]: a tree as a [`mm_core::Dynamics`], optionally in the thesis'
//!   coordinate order.
//!
//! The crate re-exports the crates of its API ([`mm_core`], [`mm_kinematics`],
//! [`nalgebra`]) and has a [`prelude`], so a program needs no other dependency:
//!
//! ```
//! use mm_dynamics::prelude::*;
//!
//! let model = robots::ur10();
//! let mut data = DynamicsData::new(&model);
//! let q = [0.1, -1.2, 1.0, 0.3, 0.5, 0.0];
//! let (v, a) = ([0.3; 6], [0.0; 6]);
//! let tau: &DVector<f64> = rnea(&model, &mut data, &q, &v, &a)?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//!
//! // Into a buffer of the caller: no allocation, and `data.tau()` is left alone.
//! let mut m = DMatrix::zeros(6, 6);
//! crba_into(&model, &mut data, &q, &mut m)?;
//! assert!(m[(0, 0)] > 0.0);
//! # Ok::<(), MmError>(())
//! ```
//!
//! Conventions: SI units; the plant obeys `M q̈ + C(q, q̇) q̇ + G = τ − Jᵀ f` (thesis
//! Eq. 2.17) where `f` is the force the robot exerts on the environment; spatial vectors
//! are [angular; linear] as in [`mm_kinematics::algebra`]; gravity is the free-fall
//! acceleration `g_W` in the world frame.

pub use mm_core;
pub use mm_kinematics;
pub use nalgebra;

pub mod aba;
pub mod aba_derivatives;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod energy;
pub mod forward;
pub mod gravity;
pub mod planar;
pub mod rnea;
pub mod rnea_derivatives;
pub mod tree_dynamics;
pub mod validate;

pub use aba::{aba, aba_into, aba_with_wrenches, aba_with_wrenches_into};
pub use aba_derivatives::aba_derivatives;
pub use coriolis::{coriolis_matrix, coriolis_matrix_into, coriolis_vector, coriolis_vector_into};
pub use crba::{crba, crba_into};
pub use data::{DynamicsData, DEFAULT_GRAVITY_W};
pub use energy::{kinetic_energy, potential_energy};
pub use forward::{forward_dynamics_crba, forward_dynamics_crba_into};
pub use gravity::{gravity, gravity_into};
pub use planar::{PlanarDynamics, STANDARD_GRAVITY};
pub use rnea::{rnea, rnea_into, rnea_with_wrenches, rnea_with_wrenches_into, FrameWrench};
pub use rnea_derivatives::{rnea_derivatives, DerivativesData};
pub use tree_dynamics::TreeDynamics;
pub use validate::{check_model, DynamicsModelError};

/// Everything a program needs to run the dynamics of a built-in or URDF robot with
/// `use mm_dynamics::prelude::*;`: the algorithms and their `_into` forms, [`DynamicsData`],
/// [`TreeDynamics`], [`PlanarDynamics`], the model check, the [`Dynamics`](mm_core::Dynamics)
/// trait and its workspace, [`MmError`](mm_core::MmError), the tree model types, the
/// built-in robots ([`robots`](mm_kinematics::robots)) and the planar model's parameters,
/// and nalgebra's `Vector3`, `DVector`, `DMatrix`.
pub mod prelude {
    pub use crate::{
        aba, aba_derivatives, aba_into, aba_with_wrenches, aba_with_wrenches_into, check_model,
        coriolis_matrix, coriolis_matrix_into, coriolis_vector, coriolis_vector_into, crba,
        crba_into, forward_dynamics_crba, forward_dynamics_crba_into, gravity, gravity_into,
        kinetic_energy, potential_energy, rnea, rnea_derivatives, rnea_into, rnea_with_wrenches,
        rnea_with_wrenches_into, DerivativesData, DynamicsData, DynamicsModelError, FrameWrench,
        PlanarDynamics, TreeDynamics, DEFAULT_GRAVITY_W, STANDARD_GRAVITY,
    };
    pub use mm_core::{Dynamics, DynamicsWorkspace, MmError};
    pub use mm_kinematics::robots;
    pub use mm_kinematics::tree::{FrameId, Model};
    pub use mm_kinematics::{PlanarInertials, PlanarModel};
    pub use nalgebra::{DMatrix, DVector, Vector3};
}
