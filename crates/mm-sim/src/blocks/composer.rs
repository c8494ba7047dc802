//! `[controller.composer]`: joining the split with the force offset (thesis Eq. 4.13-4.15,
//! §7.1).

use super::BuildCtx;
use crate::scenario::ScenarioError;
use mm_core::Composer;
use mm_force::{ParallelComposition, PreResolutionComposer};
use serde::Deserialize;

const KEY: &str = "controller.composer";

/// Composers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ComposerConfig {
    /// Parallel composition with both ρ limits (Eq. 4.13-4.15): the arm absorbs p_f.
    #[default]
    Parallel,
    /// The offset shifts the reference before the resolver (§7.1), so the resolver
    /// distributes it (the base takes it where the arm is at its band edge).
    PreResolution,
}

impl ComposerConfig {
    /// Builds the composer on the model's arm geometry.
    ///
    /// # Errors
    /// [`ScenarioError::Model`] naming `controller.composer`.
    pub fn build(&self, ctx: &BuildCtx<'_>) -> Result<Box<dyn Composer>, ScenarioError> {
        let err = ctx.block(KEY);
        Ok(match self {
            ComposerConfig::Parallel => {
                Box::new(ParallelComposition::new(ctx.model.geometry()).map_err(err)?)
            }
            ComposerConfig::PreResolution => Box::new(PreResolutionComposer::new().map_err(err)?),
        })
    }
}
