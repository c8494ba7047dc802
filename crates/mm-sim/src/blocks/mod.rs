//! The blocks of a scenario: one configuration type per block of the thesis' Fig. 4.6 (and
//! the plant), each in the file of the block it builds, each with its own `build`.
//!
//! | file | table | builds |
//! |---|---|---|
//! | [`model`] | `model`, `[planar]`, `[spatial]`, `[robot]` → [`ModelCtx`] | the kinematic and dynamic models, ρ maps |
//! | [`resolver`] | `[controller.resolver]` | `Box<dyn RedundancyResolver + Send>` |
//! | [`observer`] | `[controller.observer]` | `Box<dyn ContactObserver + Send>` |
//! | [`force_law`] | `[controller.force_law]` | `Box<dyn ForceLaw + Send>` |
//! | [`composer`] | `[controller.composer]` | `Box<dyn Composer + Send>` |
//! | [`motion`] | `[controller.motion]` | `Box<dyn MotionController + Send>` |
//! | [`plant`] | `[plant]` | `Box<dyn Plant + Send>` |
//!
//! # Why this shape
//! A block kind is one [`BlockKind`](crate::registry::BlockKind) (its configuration type
//! with serde defaults and `deny_unknown_fields`, and its build) and one registration line
//! in its file's `register`; [`register`] gathers the files. A user's crate registers its
//! kinds the same way into its own [`Registry`]. Every build receives the same read-only
//! [`BuildCtx`] (file name for errors, the scenario, the model context, the walls), so no
//! builder reaches into another. Blocks that need the concrete model types (motion
//! controllers and plants are generic over `Kinematics + SplitKinematics` and `Dynamics`,
//! so that the per-step calls are static) get them through one generic visitor,
//! [`ModelVisitor`], instead of a match per model in every builder. The boxing happens once
//! per block at build time; the control step then makes one virtual call per block, which
//! costs nothing measurable next to the block's own work (`benches/README.md` of this
//! crate).

pub mod composer;
pub mod force_law;
pub mod model;
pub mod motion;
pub mod observer;
pub mod plant;
pub mod resolver;

pub use model::{ModelCtx, ModelVisitor};

use crate::environment::Environment;
use crate::integrator::Method;
use crate::registry::{PlantProvided, Registry};
use crate::scenario::{Scenario, ScenarioError};
use mm_core::MmError;
use std::path::Path;

/// What every block builder may read.
#[derive(Debug, Clone, Copy)]
pub struct BuildCtx<'a> {
    /// The scenario file, for messages.
    pub file: &'a str,
    /// The folder of the scenario file (relative paths are resolved from it).
    pub dir: &'a Path,
    /// The parsed scenario.
    pub scenario: &'a Scenario,
    /// The model and its maps.
    pub model: &'a ModelCtx,
    /// The walls.
    pub env: &'a Environment,
    /// Integration scheme of a dynamic plant (`integrator`).
    pub method: Method,
    /// Largest physics step of a plant, s (`physics_dt`, default `control_dt / 10`).
    pub physics_dt: f64,
    /// What the built plant provides (set once the plant is built: for the motion
    /// controller, which the build builds after it).
    pub plant: Option<&'a PlantProvided>,
}

impl BuildCtx<'_> {
    /// What the plant provides, for a block built after it.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `key` when no plant has been built yet.
    pub fn plant(&self, key: &str) -> Result<&PlantProvided, ScenarioError> {
        self.plant
            .ok_or_else(|| self.invalid(key, "needs the plant's limits, but no plant is built yet"))
    }

    /// A [`ScenarioError::Invalid`] for the dotted `key`.
    pub fn invalid(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            message: message.into(),
        }
    }

    /// Maps a block's [`MmError`] to a [`ScenarioError::Model`] naming the table `key` whose
    /// values the block rejected.
    pub fn block(&self, key: &str) -> impl Fn(MmError) -> ScenarioError {
        let file = self.file.to_string();
        let key = key.to_string();
        move |error| ScenarioError::Model {
            file: file.clone(),
            key: key.clone(),
            error,
        }
    }

    /// Checks that `v` has `n` entries (one per velocity coordinate of the model).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `key`.
    pub fn per_coordinate(&self, key: &str, v: &[f64]) -> Result<(), ScenarioError> {
        let n = self.model.nv();
        if v.len() != n {
            return Err(self.invalid(
                key,
                format!("needs {n} values (one per coordinate), got {}", v.len()),
            ));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.invalid(&format!("{key}[{i}]"), "must be finite"));
        }
        Ok(())
    }
}

/// Registers every shipped block kind (the same calls a user's crate makes for its own).
pub fn register(r: &mut Registry) {
    resolver::register(r);
    observer::register(r);
    force_law::register(r);
    composer::register(r);
    motion::register(r);
    plant::register(r);
}

/// A scalar (all axes) or a per-axis 3-vector, as in the scenario files.
pub(crate) fn v3(a: [f64; 3]) -> mm_core::na::Vector3<f64> {
    mm_core::na::Vector3::new(a[0], a[1], a[2])
}
