//! The six block families of a scenario (thesis Fig. 4.6 and the plant) and what their
//! kinds declare to, and provide for, the rest of the build — the typed answers
//! `Simulation::build` asks instead of matching on kinds.

use super::{Family, IntoBlock, Kinds, Registry};
use crate::config::TrajectoryConfig;
use mm_core::{
    CommandKind, Composer, ContactObserver, ForceLaw, MotionController, RedundancyResolver,
};

/// `[controller.resolver]`: redundancy resolvers (`dyn RedundancyResolver + Send`).
#[derive(Debug, Clone, Copy)]
pub struct ResolverFamily;

/// What a resolver's configuration declares.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct ResolverDeclared {
    /// ρ_min, m, of the ρ map the model is built with (`None`: the model's default,
    /// planar 1 m, spatial 0.3 m).
    pub rho_min: Option<f64>,
    /// Manipulability half-band Δ, m (`None`: planar 1.5 m, spatial 0.2 m).
    pub delta: Option<f64>,
    /// Distance of ρ_max inside the workspace boundary, m (`None`: 0.01 m).
    pub margin: Option<f64>,
    /// A resolver bypass (§4.4): the base's own reference; the top-level `[trajectory]` is
    /// then the arm target in the arm frame.
    pub bypass_base: Option<TrajectoryConfig>,
}

impl ResolverDeclared {
    /// A declaration with the ρ-map keys `rho_min`, `delta`, `margin`.
    pub fn rho(rho_min: Option<f64>, delta: Option<f64>, margin: Option<f64>) -> Self {
        Self {
            rho_min,
            delta,
            margin,
            bypass_base: None,
        }
    }

    /// A bypass with the base reference `base`.
    pub fn bypass(base: TrajectoryConfig) -> Self {
        Self {
            bypass_base: Some(base),
            ..Self::default()
        }
    }

    /// The ρ limits with the model's defaults (planar: Listing 5.1's; otherwise
    /// [`mm_kinematics::RhoLimits::spatial_default`]).
    ///
    /// # Errors
    /// [`mm_core::MmError::InvalidParameter`] from [`mm_kinematics::RhoLimits::new`].
    pub fn rho_limits(&self, planar: bool) -> Result<mm_kinematics::RhoLimits, mm_core::MmError> {
        let d = if planar {
            mm_kinematics::RhoLimits::thesis_planar()
        } else {
            mm_kinematics::RhoLimits::spatial_default()
        };
        mm_kinematics::RhoLimits::new(
            self.rho_min.unwrap_or(d.rho_min()),
            self.margin.unwrap_or(d.margin()),
            self.delta.unwrap_or(d.delta()),
        )
    }
}

impl Family for ResolverFamily {
    const KEY: &'static str = "controller.resolver";
    type Block = dyn RedundancyResolver + Send;
    type Declared = ResolverDeclared;
    type Provided = ();
    fn kinds(r: &Registry) -> &Kinds<Self> {
        &r.resolver
    }
    fn kinds_mut(r: &mut Registry) -> &mut Kinds<Self> {
        &mut r.resolver
    }
}

/// `[controller.observer]`: contact observers (`dyn ContactObserver + Send`).
#[derive(Debug, Clone, Copy)]
pub struct ObserverFamily;

/// What an observer's configuration declares.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct ObserverDeclared {
    /// The observer takes Eq. (4.11)'s position error `p_d − p_WE` (fed by the loop through
    /// `ContactObserver::set_position_error` before each update).
    pub uses_position_error: bool,
}

impl Family for ObserverFamily {
    const KEY: &'static str = "controller.observer";
    type Block = dyn ContactObserver + Send;
    type Declared = ObserverDeclared;
    type Provided = ();
    fn kinds(r: &Registry) -> &Kinds<Self> {
        &r.observer
    }
    fn kinds_mut(r: &mut Registry) -> &mut Kinds<Self> {
        &mut r.observer
    }
}

/// `[controller.force_law]`: force laws (`dyn ForceLaw + Send`).
#[derive(Debug, Clone, Copy)]
pub struct ForceLawFamily;

impl Family for ForceLawFamily {
    const KEY: &'static str = "controller.force_law";
    type Block = dyn ForceLaw + Send;
    type Declared = ();
    type Provided = ();
    fn kinds(r: &Registry) -> &Kinds<Self> {
        &r.force_law
    }
    fn kinds_mut(r: &mut Registry) -> &mut Kinds<Self> {
        &mut r.force_law
    }
}

/// `[controller.composer]`: composers (`dyn Composer + Send`).
#[derive(Debug, Clone, Copy)]
pub struct ComposerFamily;

/// What a composer's configuration declares.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[non_exhaustive]
pub struct ComposerDeclared {
    /// The composer hands the resolver's arm target to the motion controller as it is
    /// (plus the force offset), as a resolver bypass needs (default false).
    pub passes_arm_target: bool,
}

impl Family for ComposerFamily {
    const KEY: &'static str = "controller.composer";
    type Block = dyn Composer + Send;
    type Declared = ComposerDeclared;
    type Provided = ();
    fn kinds(r: &Registry) -> &Kinds<Self> {
        &r.composer
    }
    fn kinds_mut(r: &mut Registry) -> &mut Kinds<Self> {
        &mut r.composer
    }
}

/// `[controller.motion]`: motion controllers (`dyn MotionController + Send`). Their build
/// reads the plant's [`PlantProvided`] limits through [`crate::blocks::BuildCtx::plant`].
#[derive(Debug, Clone, Copy)]
pub struct MotionFamily;

/// What a motion controller's configuration declares.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct MotionDeclared {
    /// The command it produces (the plant must take it; default torques).
    pub command: CommandKind,
}

impl Default for MotionDeclared {
    fn default() -> Self {
        Self {
            command: CommandKind::Torque,
        }
    }
}

impl MotionDeclared {
    /// A controller commanding `command`.
    pub fn new(command: CommandKind) -> Self {
        Self { command }
    }
}

impl Family for MotionFamily {
    const KEY: &'static str = "controller.motion";
    type Block = dyn MotionController + Send;
    type Declared = MotionDeclared;
    type Provided = ();
    fn kinds(r: &Registry) -> &Kinds<Self> {
        &r.motion
    }
    fn kinds_mut(r: &mut Registry) -> &mut Kinds<Self> {
        &mut r.motion
    }
}

/// `[plant]`: what the controller drives (`dyn Plant + Send`).
#[derive(Debug, Clone, Copy)]
pub struct PlantFamily;

/// What a plant's configuration declares.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PlantDeclared {
    /// The command it takes (default torques).
    pub command: CommandKind,
    /// Gravity magnitude, m/s², of the model's dynamics (default
    /// [`mm_dynamics::STANDARD_GRAVITY`]).
    pub gravity: f64,
}

impl Default for PlantDeclared {
    fn default() -> Self {
        Self {
            command: CommandKind::Torque,
            gravity: mm_dynamics::STANDARD_GRAVITY,
        }
    }
}

impl PlantDeclared {
    /// A plant taking `command` under gravity `gravity` (m/s²).
    pub fn new(command: CommandKind, gravity: f64) -> Self {
        Self { command, gravity }
    }
}

/// What a built plant provides: the limits the inverse-kinematics controller defaults to.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantProvided {
    /// Velocity limits per coordinate (rad/s, m/s; inf: none).
    pub v_max: Vec<f64>,
    /// Acceleration limits per coordinate (rad/s², m/s²; inf: none).
    pub a_max: Vec<f64>,
}

impl Family for PlantFamily {
    const KEY: &'static str = "plant";
    type Block = dyn crate::plant::Plant + Send;
    type Declared = PlantDeclared;
    type Provided = PlantProvided;
    fn kinds(r: &Registry) -> &Kinds<Self> {
        &r.plant
    }
    fn kinds_mut(r: &mut Registry) -> &mut Kinds<Self> {
        &mut r.plant
    }
}

macro_rules! into_block {
    ($family:ty, $trait:path) => {
        impl<T: $trait + Send + 'static> IntoBlock<$family> for T {
            fn into_block(self) -> Box<<$family as Family>::Block> {
                Box::new(self)
            }
        }
    };
}

into_block!(ResolverFamily, RedundancyResolver);
into_block!(ObserverFamily, ContactObserver);
into_block!(ForceLawFamily, ForceLaw);
into_block!(ComposerFamily, Composer);
into_block!(MotionFamily, MotionController);
into_block!(PlantFamily, crate::plant::Plant);
