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
pub mod motion;
pub mod observer;
pub mod plant;
pub mod resolver;

/// The model keys and the built model (moved to [`crate::models::robot`]; this path stays).
pub use crate::models::robot as model;
pub use crate::models::{ModelCtx, ModelVisitor};
pub use crate::registry::BuildCtx;

use crate::registry::Registry;

impl Registry {
    /// The shipped kinds of every family ([`register`]).
    pub fn builtin() -> Self {
        let mut r = Self::empty();
        register(&mut r);
        r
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
