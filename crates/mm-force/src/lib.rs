//! # mm-force
//!
//! Position-based force control of the thesis (§2.3, §4.3): the force the end-effector
//! exerts on the environment is regulated by shifting its position target.
//!
//! ```text
//!  measured f ─► ContactObserver ─► f_d ─► ForceLaw ─► p_f ─► Composer ─► Split
//!                (threshold.rs,           (pi_decay.rs,       (parallel.rs,
//!                 robust.rs)               admittance.rs,      pre_resolution.rs)
//!                                          impedance.rs,
//!                                          hybrid.rs)
//! ```
//!
//! Conventions (the whole project): `f` = f_WE, the force the end-effector exerts **on the
//! environment**, in W, N (positive along the penetration direction); `p_f` is an
//! end-effector position offset in W, m; `Δf = f_d − f` (Eq. 4.9). A positive force error
//! (too little force) moves the end-effector further into the surface.
//!
//! Every block has a validated `new`, a `reset` and an allocation-free update
//! (real-time safe: yes, proven by `tests/allocations.rs`). Bad input (NaN/inf, wrong
//! parameters, non-positive `dt`) is an [`MmError`](mm_core::MmError), never a panic and
//! never a silent NaN.

//! The crate re-exports [`mm_core`] (the block traits and signal types) and [`nalgebra`],
//! so a user crate can depend on `mm-force` alone; [`prelude`] brings the blocks, their
//! parameters and the traits they implement into scope with one `use`.

pub use mm_core;
pub use nalgebra;

pub mod adaptive;
pub mod admittance;
#[cfg(feature = "config")]
pub mod config;
pub mod gate;
pub mod geometry;
pub mod hybrid;
pub mod impedance;
pub mod parallel;
pub mod pi_decay;
pub mod pre_resolution;
pub mod robust;
mod second_order;
pub mod steady_state;
pub mod threshold;
mod util;

pub use adaptive::{AdaptiveIntegral, AdaptiveIntegralParams};
pub use admittance::{Admittance, AdmittanceParams};
#[cfg(feature = "config")]
pub use config::ConfiguredForceLaw;
pub use gate::ContactGate;
pub use geometry::ArmGeometry;
pub use hybrid::Hybrid;
pub use impedance::{Impedance, ImpedanceParams};
pub use parallel::ParallelComposition;
pub use pi_decay::{PiDecay, PiDecayParams};
pub use pre_resolution::PreResolutionComposer;
pub use robust::{BiasEstimation, ContactDirection, LowPass, RobustObserver, RobustObserverParams};
pub use steady_state::{SpringSteadyState, SteadyState};
pub use threshold::{PositionErrorCondition, ThresholdObserver, ThresholdObserverParams};

/// The force-control blocks, their parameters and the traits they implement:
/// `use mm_force::prelude::*;`.
///
/// ```
/// use mm_force::prelude::*;
/// let mut law = Admittance::new(AdmittanceParams::uniform(1.0, 100.0, 0.0, 0.05))?;
/// let mut p_f = Vector3::zeros();
/// // Too little force along x: the offset moves the end-effector further along +x.
/// law.update(0.01, &Vector3::new(10.0, 0.0, 0.0), &Vector3::zeros(), &mut p_f)?;
/// assert!(p_f.x > 0.0 && p_f.y == 0.0);
/// # Ok::<(), MmError>(())
/// ```
pub mod prelude {
    pub use crate::{
        Admittance, AdmittanceParams, ArmGeometry, BiasEstimation, ContactDirection, ContactGate,
        Hybrid, Impedance, ImpedanceParams, LowPass, ParallelComposition, PiDecay, PiDecayParams,
        PositionErrorCondition, PreResolutionComposer, RobustObserver, RobustObserverParams,
        SpringSteadyState, SteadyState, ThresholdObserver, ThresholdObserverParams,
    };
    pub use mm_core::{
        Composer, ContactObserver, ContactState, ForceLaw, MmError, Reference, Split, TaskReference,
    };
    pub use nalgebra::Vector3;
}
