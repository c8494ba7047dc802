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
//! * [`TreeDynamics`]: a tree as a [`mm_core::Dynamics`], optionally in the thesis'
//!   coordinate order.
//!
//! Conventions (THESIS-NOTES): SI units; the plant obeys `M q̈ + C(q, q̇) q̇ + G = τ − Jᵀ f`
//! (thesis Eq. 2.17) where `f` is the force the robot exerts on the environment; spatial
//! vectors are [angular; linear] as in [`mm_kinematics::algebra`]; gravity is the
//! free-fall acceleration `g_W` in the world frame.
//!
//! ```
//! use mm_dynamics::{crba, rnea, DynamicsData};
//! let model = mm_kinematics::robots::ur10();
//! let mut data = DynamicsData::new(&model);
//! let q = [0.1, -1.2, 1.0, 0.3, 0.5, 0.0];
//! let tau = rnea(&model, &mut data, &q, &[0.0; 6], &[0.0; 6]).unwrap().clone();
//! let m = crba(&model, &mut data, &q).unwrap();
//! assert!(m[(0, 0)] > 0.0 && tau.iter().all(|t| t.is_finite()));
//! ```

pub mod aba;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod energy;
pub mod forward;
pub mod gravity;
pub mod planar;
pub mod rnea;
pub mod tree_dynamics;

pub use aba::{aba, aba_with_wrenches};
pub use coriolis::{coriolis_matrix, coriolis_vector};
pub use crba::crba;
pub use data::{DynamicsData, DEFAULT_GRAVITY_W};
pub use energy::{kinetic_energy, potential_energy};
pub use forward::forward_dynamics_crba;
pub use gravity::gravity;
pub use planar::{PlanarDynamics, STANDARD_GRAVITY};
pub use rnea::{rnea, rnea_with_wrenches, FrameWrench};
pub use tree_dynamics::TreeDynamics;
