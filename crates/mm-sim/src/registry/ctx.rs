//! [`BuildCtx`]: what every block builder reads (the file for messages, the built model, the
//! walls, the plant's integration settings and, for blocks built after the plant, what it
//! provides).

use super::{Extensions, PlantProvided};
use crate::config::Initial;
use crate::environment::Environment;
use crate::error::ScenarioError;
use crate::integrator::Method;
use crate::models::ModelCtx;
use mm_core::MmError;
use mm_kinematics::PlanarRhoMap;
use std::path::Path;

/// What every block builder may read.
#[derive(Debug, Clone, Copy)]
pub struct BuildCtx<'a> {
    /// The scenario file, for messages.
    pub file: &'a str,
    /// The folder of the scenario file (relative paths are resolved from it).
    pub dir: &'a Path,
    /// The scenario's `[initial]` state (q, v).
    pub initial: &'a Initial,
    /// The control period `control_dt`, s.
    pub control_dt: f64,
    /// The scenario's registered tables ([`crate::registry::TableKind`]), for a block that
    /// reads its own table (`ctx.extensions.get::<T>()`).
    pub extensions: &'a Extensions,
    /// The registered keys of the scenario's `[robot]` table
    /// ([`crate::registry::Registry::add_robot_key`]; empty without `[robot]`), for a block
    /// that reads its own robot key (`ctx.robot_keys.get::<K>()`).
    pub robot_keys: &'a Extensions,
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

    /// The planar ρ map, or an error naming `key` for the other models.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] if the model is not planar.
    pub fn planar_map(&self, key: &str) -> Result<PlanarRhoMap, ScenarioError> {
        match self.model {
            ModelCtx::Planar { map, .. } => Ok(*map),
            _ => Err(self.invalid(key, "needs model = \"planar3\"")),
        }
    }
}
