//! `[controller.composer]`: joining the split with the force offset (thesis Eq. 4.13-4.15,
//! §7.1). One [`BlockKind`] per `kind`, registered in [`register`].

use super::force_law::NoKeys;
use super::BuildCtx;
use crate::error::ScenarioError;
use crate::registry::{BlockConfig, BlockKind, Built, ComposerDeclared, ComposerFamily, Registry};
use mm_force::{ParallelComposition, PreResolutionComposer};

/// A composer table of a scenario: any registered kind.
pub type ComposerConfig = BlockConfig<ComposerFamily>;

/// Registers the shipped composers.
pub fn register(r: &mut Registry) {
    r.add::<ParallelKind>().add::<PreResolutionKind>();
}

impl Default for ComposerConfig {
    /// `kind = "parallel"`.
    fn default() -> Self {
        BlockConfig::new::<ParallelKind>(NoKeys {})
    }
}

/// `kind = "parallel"`: parallel composition with both ρ limits (Eq. 4.13-4.15): the arm
/// absorbs p_f.
#[derive(Debug, Clone, Copy)]
pub struct ParallelKind;

impl BlockKind for ParallelKind {
    type Family = ComposerFamily;
    const KIND: &'static str = "parallel";
    const DESCRIPTION: &'static str =
        "Eq. 4.13-4.15: the arm absorbs p_f, with both ρ limits (the thesis implemented only the lower one).";
    type Config = NoKeys;
    fn declare(_: &NoKeys) -> ComposerDeclared {
        ComposerDeclared {
            passes_arm_target: true,
        }
    }
    fn build(
        _: &NoKeys,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ComposerFamily>, ScenarioError> {
        let c = ParallelComposition::new(ctx.model.geometry()).map_err(ctx.block(key))?;
        Ok(Built::new(c))
    }
}

/// `kind = "pre_resolution"`: the offset shifts the reference before the resolver (§7.1),
/// so the resolver distributes it (the base takes it where the arm is at its band edge).
#[derive(Debug, Clone, Copy)]
pub struct PreResolutionKind;

impl BlockKind for PreResolutionKind {
    type Family = ComposerFamily;
    const KIND: &'static str = "pre_resolution";
    const DESCRIPTION: &'static str = "§7.1: p_f shifts the EE reference before the resolver, which distributes it between arm and base (the base takes it where the arm is at its band edge).";
    type Config = NoKeys;
    fn build(
        _: &NoKeys,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ComposerFamily>, ScenarioError> {
        let c = PreResolutionComposer::new().map_err(ctx.block(key))?;
        Ok(Built::new(c))
    }
}
