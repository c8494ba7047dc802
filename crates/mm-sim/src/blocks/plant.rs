//! `[plant]`: what the controller drives, on every model ([`ModelVisitor`]).
//!
//! Both plants enforce the model's joint limits (the URDF `<limit>` elements; the planar
//! model has none) unless `enforce_limits = false`; each key below overrides the model's
//! value per coordinate. Saturations are counted in `summary.json`. One [`BlockKind`] per
//! `kind`, registered in [`register`].

use super::model::{ModelCtx, ModelVisitor};
use super::BuildCtx;
use crate::error::ScenarioError;
use crate::plant::{DynamicPlant, JointLimits, Plant, ServoParams, ServoPlant};
use crate::registry::{
    BlockConfig, BlockKind, Built, PlantDeclared, PlantFamily, PlantProvided, Registry,
};
use mm_core::na::DVector;
use mm_core::{BaseCoordinates, CommandKind, Dynamics, Kinematics, MmError, SplitKinematics};
use serde::Deserialize;

/// A scalar for every coordinate or one value per coordinate.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum PerCoordinate {
    /// The same value on every coordinate.
    All(f64),
    /// One value per coordinate (len nv).
    Each(Vec<f64>),
}

impl PerCoordinate {
    /// As `n` values (a list must have length `n`).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `key`.
    pub fn values(&self, ctx: &BuildCtx<'_>, key: &str) -> Result<Vec<f64>, ScenarioError> {
        match self {
            PerCoordinate::All(v) => {
                let v = vec![*v; ctx.model.nv()];
                ctx.per_coordinate(key, &v)?;
                Ok(v)
            }
            PerCoordinate::Each(v) => {
                ctx.per_coordinate(key, v)?;
                Ok(v.clone())
            }
        }
    }
}

/// A plant table of a scenario: any registered kind.
pub type PlantConfig = BlockConfig<PlantFamily>;

/// Registers the shipped plants.
pub fn register(r: &mut Registry) {
    r.add::<DynamicKind>().add::<ServoKind>();
}

impl Default for PlantConfig {
    /// `kind = "dynamic"` with its defaults.
    fn default() -> Self {
        BlockConfig::new::<DynamicKind>(DynamicConfig::default())
    }
}

/// Keys of `kind = "dynamic"`: rigid-body dynamics with contact,
/// `M q̈ + C + G = τ − J_WEᵀ f` (thesis Eq. 2.17 / 5.1), gravity along −y (planar) or −z;
/// planar3: Eq. 3.7-3.11 with `[planar]`; spatial6: `models/spatial6.urdf`; URDF robots: the
/// tree. Needs a torque controller (`inverse_dynamics`, `joint_pd`).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DynamicConfig {
    /// Gravity magnitude, m/s² (planar: along −y, spatial: along −z; default 9.81).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Enforce the joint limits (default true).
    #[serde(default = "yes")]
    pub enforce_limits: bool,
    /// Lower position limits per coordinate (default: the model's).
    #[serde(default)]
    pub q_min: Option<Vec<f64>>,
    /// Upper position limits per coordinate (default: the model's).
    #[serde(default)]
    pub q_max: Option<Vec<f64>>,
    /// Velocity limits per coordinate (default: the model's).
    #[serde(default)]
    pub v_max: Option<Vec<f64>>,
    /// Effort limits per coordinate, N·m or N (default: the model's).
    #[serde(default)]
    pub effort_max: Option<Vec<f64>>,
}

impl Default for DynamicConfig {
    fn default() -> Self {
        Self {
            gravity: default_gravity(),
            enforce_limits: true,
            q_min: None,
            q_max: None,
            v_max: None,
            effort_max: None,
        }
    }
}

/// Keys of `kind = "servo"`: kinematic servo plant of position-controlled joints and a
/// velocity-commanded base (thesis §6, Fig. 6.2): each coordinate follows
/// `v_ref = v_cmd + k_p (q_cmd − q)` through a first-order lag with velocity and acceleration
/// limits. Needs `inverse_kinematics`.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ServoConfig {
    /// Velocity limits per coordinate (default: the UR10/Ridgeback limits for spatial6
    /// and the built-in layout, the URDF's for other robots, none for planar3).
    #[serde(default)]
    pub v_max: Option<Vec<f64>>,
    /// Acceleration limits per coordinate (default as `v_max`; none for other URDFs).
    #[serde(default)]
    pub a_max: Option<Vec<f64>>,
    /// First-order lag time constant T, s, scalar or per coordinate (default 0.02).
    #[serde(default = "default_lag")]
    pub time_constant: PerCoordinate,
    /// Position-error gain k_p, 1/s, scalar or per coordinate (default 0).
    #[serde(default = "zero")]
    pub position_gain: PerCoordinate,
    /// Enforce the position limits (default true).
    #[serde(default = "yes")]
    pub enforce_limits: bool,
    /// Lower position limits per coordinate (default: the model's).
    #[serde(default)]
    pub q_min: Option<Vec<f64>>,
    /// Upper position limits per coordinate (default: the model's).
    #[serde(default)]
    pub q_max: Option<Vec<f64>>,
}

fn default_gravity() -> f64 {
    mm_dynamics::STANDARD_GRAVITY
}
fn default_lag() -> PerCoordinate {
    PerCoordinate::All(0.02)
}
fn zero() -> PerCoordinate {
    PerCoordinate::All(0.0)
}
fn yes() -> bool {
    true
}

/// Default servo limits of the spatial model: UR10 joint speeds 2.16, 2.16, 3.15 rad/s and
/// Ridgeback 1.1, 1.1 m/s, 2.0 rad/s; accelerations 4 rad/s² for the arm (the UR10
/// datasheet states none) and 2.5 m/s², 1.0 rad/s² for the base.
const SPATIAL_V_MAX: [f64; 6] = [2.16, 2.16, 3.15, 1.1, 1.1, 2.0];
const SPATIAL_A_MAX: [f64; 6] = [4.0, 4.0, 4.0, 2.5, 2.5, 1.0];
/// The same in the built-in 9-DoF order [x, y, θ, q1 … q6].
const RIDGEBACK_V_MAX: [f64; 9] = [1.1, 1.1, 2.0, 2.16, 2.16, 3.15, 3.2, 3.2, 3.2];
const RIDGEBACK_A_MAX: [f64; 9] = [2.5, 2.5, 1.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0];

/// The per-coordinate limit `given` (checked), else `default` where limits are enforced,
/// else `none` on every coordinate.
fn pick(
    ctx: &BuildCtx<'_>,
    key: &str,
    given: &Option<Vec<f64>>,
    default: &[f64],
    enforce: bool,
    none: f64,
) -> Result<Vec<f64>, ScenarioError> {
    match given {
        Some(v) => {
            ctx.per_coordinate(key, v)?;
            Ok(v.clone())
        }
        None if enforce => Ok(default.to_vec()),
        None => Ok(vec![none; ctx.model.nv()]),
    }
}

fn positive(ctx: &BuildCtx<'_>, key: &str, v: &[f64]) -> Result<(), ScenarioError> {
    match v.iter().position(|x| x.is_nan() || *x <= 0.0) {
        Some(i) => Err(ctx.invalid(&format!("{key}[{i}]"), "must be > 0")),
        None => Ok(()),
    }
}

/// `kind = "dynamic"` ([`DynamicConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct DynamicKind;

impl BlockKind for DynamicKind {
    type Family = PlantFamily;
    const KIND: &'static str = "dynamic";
    type Config = DynamicConfig;
    fn declare(c: &DynamicConfig) -> PlantDeclared {
        PlantDeclared::new(CommandKind::Torque, c.gravity)
    }
    fn build(
        c: &DynamicConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<PlantFamily>, ScenarioError> {
        let k = |name: &str| format!("{key}.{name}");
        // The gravity is checked with the scenario (`scenario::validate`): the model's
        // dynamics take it before any block is built.
        if let ModelCtx::Tree { tree, .. } = ctx.model {
            // Rigid-body dynamics need mass on every movable joint (named if not).
            mm_dynamics::check_model(tree).map_err(|e| ctx.invalid("robot.file", e.to_string()))?;
        }
        let model = ctx.model.limits();
        let e = c.enforce_limits;
        let inf = f64::INFINITY;
        let limits = JointLimits {
            q_lo: DVector::from_vec(pick(ctx, &k("q_min"), &c.q_min, &model.q_lo, e, -inf)?),
            q_hi: DVector::from_vec(pick(ctx, &k("q_max"), &c.q_max, &model.q_hi, e, inf)?),
            v_max: DVector::from_vec(pick(ctx, &k("v_max"), &c.v_max, &model.v_max, e, inf)?),
            effort: DVector::from_vec(pick(
                ctx,
                &k("effort_max"),
                &c.effort_max,
                &model.effort,
                e,
                inf,
            )?),
        };
        positive(ctx, &k("v_max"), limits.v_max.as_slice())?;
        positive(ctx, &k("effort_max"), limits.effort.as_slice())?;
        let v = limits.v_max.as_slice().to_vec();
        let plant = ctx
            .model
            .visit(Dynamic { ctx, limits })
            .map_err(ctx.block(key))?;
        Ok(Built {
            block: plant,
            provided: PlantProvided {
                v_max: v,
                a_max: vec![inf; ctx.model.nv()],
            },
        })
    }
}

/// `kind = "servo"` ([`ServoConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct ServoKind;

impl BlockKind for ServoKind {
    type Family = PlantFamily;
    const KIND: &'static str = "servo";
    type Config = ServoConfig;
    fn declare(_: &ServoConfig) -> PlantDeclared {
        // The servo plant has no dynamics; the models' dynamics keep standard gravity.
        PlantDeclared::new(CommandKind::Position, default_gravity())
    }
    fn build(
        c: &ServoConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<PlantFamily>, ScenarioError> {
        let k = |name: &str| format!("{key}.{name}");
        let model = ctx.model.limits();
        let n = ctx.model.nv();
        let inf = f64::INFINITY;
        let (dv, da): (Vec<f64>, Vec<f64>) = match builtin_servo_limits(ctx.model) {
            Some((v, a)) => (v.to_vec(), a.to_vec()),
            None => (model.v_max.clone(), vec![inf; n]),
        };
        let v = pick(ctx, &k("v_max"), &c.v_max, &dv, true, inf)?;
        let a = pick(ctx, &k("a_max"), &c.a_max, &da, true, inf)?;
        positive(ctx, &k("v_max"), &v)?;
        positive(ctx, &k("a_max"), &a)?;
        let e = c.enforce_limits;
        let params = ServoParams {
            v_max: DVector::from_column_slice(&v),
            a_max: DVector::from_column_slice(&a),
            time_constant: DVector::from_vec(c.time_constant.values(ctx, &k("time_constant"))?),
            position_gain: DVector::from_vec(c.position_gain.values(ctx, &k("position_gain"))?),
            q_lo: DVector::from_vec(pick(ctx, &k("q_min"), &c.q_min, &model.q_lo, e, -inf)?),
            q_hi: DVector::from_vec(pick(ctx, &k("q_max"), &c.q_max, &model.q_hi, e, inf)?),
        };
        let plant = ctx
            .model
            .visit(Servo { ctx, params })
            .map_err(ctx.block(key))?;
        Ok(Built {
            block: plant,
            provided: PlantProvided { v_max: v, a_max: a },
        })
    }
}

/// The UR10/Ridgeback servo limits for spatial6 and for the built-in 9-DoF layout.
fn builtin_servo_limits(model: &ModelCtx) -> Option<(&'static [f64], &'static [f64])> {
    match model {
        ModelCtx::Spatial { .. } => Some((&SPATIAL_V_MAX, &SPATIAL_A_MAX)),
        ModelCtx::Tree { tree, .. }
            if tree.nv() == 9
                && model.base()
                    == (BaseCoordinates {
                        x: Some(0),
                        y: Some(1),
                        theta: Some(2),
                    }) =>
        {
            Some((&RIDGEBACK_V_MAX, &RIDGEBACK_A_MAX))
        }
        _ => None,
    }
}

struct Dynamic<'a> {
    ctx: &'a BuildCtx<'a>,
    limits: JointLimits,
}

impl ModelVisitor for Dynamic<'_> {
    type Output = Result<Box<dyn Plant + Send>, MmError>;
    fn visit<K, D>(self, kin: K, dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + Send + 'static,
        D: Dynamics + Send + 'static,
    {
        let plant = DynamicPlant::new(
            kin,
            dynamics()?,
            self.ctx.env.clone(),
            self.ctx.method,
            self.ctx.physics_dt,
            &self.ctx.initial.q,
        )?
        .with_limits(self.limits)?;
        Ok(Box::new(plant))
    }
}

struct Servo<'a> {
    ctx: &'a BuildCtx<'a>,
    params: ServoParams,
}

impl ModelVisitor for Servo<'_> {
    type Output = Result<Box<dyn Plant + Send>, MmError>;
    fn visit<K, D>(self, kin: K, _dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + Send + 'static,
        D: Dynamics + Send + 'static,
    {
        Ok(Box::new(ServoPlant::new(
            kin,
            self.ctx.env.clone(),
            self.params,
            self.ctx.physics_dt,
            &self.ctx.initial.q,
        )?))
    }
}
