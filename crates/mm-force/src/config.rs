//! Force laws that a scenario file can name (feature `config`): a law whose construction
//! needs nothing but its own parameters implements [`ConfiguredForceLaw`] — its `kind` name
//! and one configuration type that is the single source of its keys, defaults, units and
//! docs — and `mm-sim` registers it as a block kind of `[controller.force_law]` with one
//! line (`registry.add::<mm_sim::blocks::force_law::ForceLawOf<MyLaw>>()`).

use mm_core::{ForceLaw, MmError};

/// A force law built from its configuration alone (see the module docs).
pub trait ConfiguredForceLaw: ForceLaw + Sized {
    /// The `kind = "…"` name in `[controller.force_law]`.
    const KIND: &'static str;
    /// The law's keys: `Deserialize` with `#[serde(deny_unknown_fields)]` and
    /// `schemars::JsonSchema` (its doc comments are the docs of the kind and its keys).
    type Config: serde::de::DeserializeOwned
        + serde::Serialize
        + schemars::JsonSchema
        + Clone
        + PartialEq
        + std::fmt::Debug
        + Send
        + Sync
        + 'static;

    /// The law of `config`.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] naming the parameter out of range.
    fn from_config(config: &Self::Config) -> Result<Self, MmError>;
}
