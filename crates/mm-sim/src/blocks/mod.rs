//! The blocks of a scenario: one configuration type per block of the thesis' Fig. 4.6 (and
//! the plant), each in the file of the block it builds, each with its own `build`.
//!
//! | file | config type (`kind = …`) | builds |
//! |---|---|---|
//! | [`model`] | [`ModelCtx`] from `model`, `[planar]`, `[spatial]`, `[robot]` | the kinematic and dynamic models, ρ maps |
//! | [`resolver`] | [`ResolverConfig`](resolver::ResolverConfig) | `Box<dyn RedundancyResolver>` |
//! | [`observer`] | [`ObserverConfig`](observer::ObserverConfig) | `Box<dyn ContactObserver>` |
//! | [`force_law`] | [`ForceLawConfig`](force_law::ForceLawConfig) | `Box<dyn ForceLaw>` |
//! | [`composer`] | [`ComposerConfig`](composer::ComposerConfig) | `Box<dyn Composer>` |
//! | [`motion`] | [`MotionConfig`](motion::MotionConfig) | `Box<dyn MotionController>` |
//! | [`plant`] | [`PlantConfig`](plant::PlantConfig) | `Box<dyn Plant>` |
//!
//! # Why this shape
//! A new block kind is one enum variant (its keys, with serde defaults and
//! `deny_unknown_fields`) and one arm of that enum's `build`, in one file; nothing else
//! changes. Every `build` receives the same read-only [`BuildCtx`] (file name for errors,
//! the scenario, the model context, the walls), so no builder reaches into another. Blocks
//! that need the concrete model types (motion controllers and plants are generic over
//! `Kinematics + SplitKinematics` and `Dynamics`, so that the per-step calls are static)
//! get them through one generic visitor, [`ModelVisitor`], instead of a match per model in
//! every builder. The boxing happens once per block at build time; the control step then
//! makes one virtual call per block, which costs nothing measurable next to the block's own
//! work (`benches/README.md` of this crate).

pub mod composer;
pub mod force_law;
pub mod model;
pub mod motion;
pub mod observer;
pub mod plant;
pub mod resolver;

pub use model::{ModelCtx, ModelVisitor};

use crate::environment::Environment;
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
}

impl BuildCtx<'_> {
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

/// A scalar (all axes) or a per-axis 3-vector, as in the scenario files.
pub(crate) fn v3(a: [f64; 3]) -> mm_core::na::Vector3<f64> {
    mm_core::na::Vector3::new(a[0], a[1], a[2])
}
