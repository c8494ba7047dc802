//! # mm-sim
//!
//! The closed-loop simulator of `mm` and the thesis' scenarios as TOML files. The `mm-sim`
//! command-line tool (`run`, `scenarios`, `check`, `models`, `inspect`, `bench`, `sweep`,
//! `replay`) is the crate `mm-cli`, which builds on this library (and so this library has no
//! command-line dependencies).
//!
//! Simulator building blocks:
//! * [`environment`]: compliant walls (soft contact, Eq. 3.12); [`sensor`]: a force sensor
//!   with noise, bias, bounded drift, sample rate and delay, seeded by [`rng`];
//! * [`trajectory`]: C² end-effector references (min-jerk paths, "DSL", flattened ellipse,
//!   sinusoid, circle, CSV waypoints);
//! * [`integrator`] and [`plant`]: the rigid-body plant of Eq. 5.1 (RK4 / semi-implicit
//!   Euler, physics substeps) and a kinematic servo plant;
//! * [`scenario`]: the TOML schema (`docs/scenarios.md`); [`registry`]: the open registry of
//!   block kinds (a user's own force law or resolver named in scenario files, registered
//!   exactly as the shipped kinds of [`blocks`]); [`run`]: the closed loop;
//!   [`output`]: trace, `trajectory.csv`, `summary.json`, SVG plots, `replay.html`;
//! * [`controllers`]: ready-made thesis controllers for the planar, spatial and 9-DoF models;
//!   [`latency`]: the real-time latency benchmark of their control steps;
//! * [`sweep`]: dotted-key overrides, parameter grids and the `sweep.csv` table of
//!   `mm-sim sweep`.

pub use mm_core;
pub use mm_dynamics;
pub use mm_force;
pub use mm_kinematics;
pub use mm_redundancy;
pub use nalgebra;
pub use schemars;

/// The simulator's main types in one `use mm_sim::prelude::*;`.
pub mod prelude {
    pub use crate::environment::{Environment, Wall};
    pub use crate::output::run_to_dir;
    pub use crate::output::summary::Summary;
    pub use crate::output::Trace;
    pub use crate::plant::{DynamicPlant, JointLimits, Plant, ServoParams, ServoPlant};
    pub use crate::run::Simulation;
    pub use crate::scenario::{load, parse, LoadedScenario, Scenario, ScenarioError};
    pub use crate::trajectory::Trajectory;
    pub use mm_core::prelude::*;
}

pub mod blocks;
pub mod config;
pub mod controllers;
pub mod environment;
pub mod error;
pub mod integrator;
pub mod latency;
pub mod models;
pub mod output;
pub mod plant;
pub mod registry;
pub mod rng;
pub mod run;
pub mod scenario;
pub mod sensor;
pub mod sweep;
pub mod trace;
pub mod trajectory;

pub use mm_core::fmt_num;

#[cfg(test)]
pub(crate) mod test_util {
    //! Closeness assertions for scalars and vectors (nalgebra uses another `approx`).
    use mm_core::na::Vector3;

    /// Distance between two values of the same kind.
    pub trait Dist {
        /// Largest absolute difference.
        fn dist(&self, other: &Self) -> f64;
    }
    impl Dist for f64 {
        fn dist(&self, other: &Self) -> f64 {
            (self - other).abs()
        }
    }
    impl Dist for Vector3<f64> {
        fn dist(&self, other: &Self) -> f64 {
            (self - other).amax()
        }
    }

    /// Asserts `|a − b| ≤ tol` (max norm for vectors).
    macro_rules! assert_close {
        ($a:expr, $b:expr, epsilon = $tol:expr) => {{
            let (a, b) = ($a, $b);
            let d = $crate::test_util::Dist::dist(&a, &b);
            assert!(
                d <= $tol,
                "{:?} != {:?} (distance {d:e} > {:e})",
                a,
                b,
                $tol
            );
        }};
    }
    pub(crate) use assert_close;
}
