//! `[plant]`: what the controller drives, on every model ([`ModelVisitor`]).
//!
//! Both plants enforce the model's joint limits (the URDF `<limit>` elements; the planar
//! model has none) unless `enforce_limits = false`; each key below overrides the model's
//! value per coordinate. Saturations are counted in `summary.json`.

use super::model::{ModelCtx, ModelVisitor};
use super::BuildCtx;
use crate::integrator::Method;
use crate::plant::{DynamicPlant, JointLimits, Plant, ServoParams, ServoPlant};
use crate::scenario::ScenarioError;
use mm_core::na::DVector;
use mm_core::{BaseCoordinates, CommandKind, Dynamics, Kinematics, MmError, SplitKinematics};
use serde::Deserialize;

const KEY: &str = "plant";

/// A scalar for every coordinate or one value per coordinate.
#[derive(Debug, Clone, PartialEq, Deserialize)]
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

/// The plant.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum PlantConfig {
    /// Rigid-body dynamics with contact, Eq. (5.1) (torque commands); planar3: Eq. 3.7-3.11,
    /// spatial6: `models/spatial6.urdf`, URDF robots: the tree.
    Dynamic {
        /// Gravity magnitude, m/s² (planar: along −y, spatial: along −z; default 9.81).
        #[serde(default = "default_gravity")]
        gravity: f64,
        /// Enforce the joint limits (default true).
        #[serde(default = "yes")]
        enforce_limits: bool,
        /// Lower position limits per coordinate (default: the model's).
        #[serde(default)]
        q_min: Option<Vec<f64>>,
        /// Upper position limits per coordinate (default: the model's).
        #[serde(default)]
        q_max: Option<Vec<f64>>,
        /// Velocity limits per coordinate (default: the model's).
        #[serde(default)]
        v_max: Option<Vec<f64>>,
        /// Effort limits per coordinate, N·m or N (default: the model's).
        #[serde(default)]
        effort_max: Option<Vec<f64>>,
    },
    /// Kinematic servo plant (position/velocity commands, thesis §6, Fig. 6.2).
    Servo {
        /// Velocity limits per coordinate (default: the UR10/Ridgeback limits for spatial6
        /// and the built-in layout, the URDF's for other robots, none for planar3).
        #[serde(default)]
        v_max: Option<Vec<f64>>,
        /// Acceleration limits per coordinate (default as `v_max`; none for other URDFs).
        #[serde(default)]
        a_max: Option<Vec<f64>>,
        /// First-order lag time constant T, s, scalar or per coordinate (default 0.02).
        #[serde(default = "default_lag")]
        time_constant: PerCoordinate,
        /// Position-error gain k_p, 1/s, scalar or per coordinate (default 0).
        #[serde(default = "zero")]
        position_gain: PerCoordinate,
        /// Enforce the position limits (default true).
        #[serde(default = "yes")]
        enforce_limits: bool,
        /// Lower position limits per coordinate (default: the model's).
        #[serde(default)]
        q_min: Option<Vec<f64>>,
        /// Upper position limits per coordinate (default: the model's).
        #[serde(default)]
        q_max: Option<Vec<f64>>,
    },
}

fn default_gravity() -> f64 {
    9.81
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

impl Default for PlantConfig {
    fn default() -> Self {
        PlantConfig::Dynamic {
            gravity: default_gravity(),
            enforce_limits: true,
            q_min: None,
            q_max: None,
            v_max: None,
            effort_max: None,
        }
    }
}

/// Default servo limits of the spatial model: UR10 joint speeds 2.16, 2.16, 3.15 rad/s and
/// Ridgeback 1.1, 1.1 m/s, 2.0 rad/s; accelerations 4 rad/s² for the arm (the UR10
/// datasheet states none) and 2.5 m/s², 1.0 rad/s² for the base.
const SPATIAL_V_MAX: [f64; 6] = [2.16, 2.16, 3.15, 1.1, 1.1, 2.0];
const SPATIAL_A_MAX: [f64; 6] = [4.0, 4.0, 4.0, 2.5, 2.5, 1.0];
/// The same in the built-in 9-DoF order [x, y, θ, q1 … q6].
const RIDGEBACK_V_MAX: [f64; 9] = [1.1, 1.1, 2.0, 2.16, 2.16, 3.15, 3.2, 3.2, 3.2];
const RIDGEBACK_A_MAX: [f64; 9] = [2.5, 2.5, 1.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0];

/// A built plant with the limits the inverse-kinematics controller defaults to.
pub struct BuiltPlant {
    /// The plant.
    pub plant: Box<dyn Plant>,
    /// Velocity limits per coordinate (inf: none).
    pub v_max: Vec<f64>,
    /// Acceleration limits per coordinate (inf: none).
    pub a_max: Vec<f64>,
}

impl std::fmt::Debug for BuiltPlant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuiltPlant")
            .field("nv", &self.plant.nv())
            .field("v_max", &self.v_max)
            .finish_non_exhaustive()
    }
}

impl PlantConfig {
    /// The command the plant takes.
    pub fn command_kind(&self) -> CommandKind {
        match self {
            PlantConfig::Dynamic { .. } => CommandKind::Torque,
            PlantConfig::Servo { .. } => CommandKind::Position,
        }
    }

    /// Gravity magnitude, m/s² (the servo plant has none; 9.81 for the models' dynamics).
    pub fn gravity(&self) -> f64 {
        match self {
            PlantConfig::Dynamic { gravity, .. } => *gravity,
            PlantConfig::Servo { .. } => default_gravity(),
        }
    }

    /// Builds the plant at rest at `initial.q`, physics step at most `physics_dt`.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key.
    pub fn build(
        &self,
        ctx: &BuildCtx<'_>,
        method: Method,
        physics_dt: f64,
    ) -> Result<BuiltPlant, ScenarioError> {
        let n = ctx.model.nv();
        let model = ctx.model.limits();
        let pick =
            |key: &str, given: &Option<Vec<f64>>, default: &[f64], enforce: bool, none: f64| {
                match given {
                    Some(v) => {
                        ctx.per_coordinate(&format!("{KEY}.{key}"), v)?;
                        Ok(v.clone())
                    }
                    None if enforce => Ok(default.to_vec()),
                    None => Ok(vec![none; n]),
                }
            };
        let positive = |key: &str, v: &[f64]| match v.iter().position(|x| x.is_nan() || *x <= 0.0) {
            Some(i) => Err(ctx.invalid(&format!("{KEY}.{key}[{i}]"), "must be > 0")),
            None => Ok(()),
        };
        let err = ctx.block(KEY);
        match self {
            PlantConfig::Dynamic {
                gravity,
                enforce_limits,
                q_min,
                q_max,
                v_max,
                effort_max,
            } => {
                if !(gravity.is_finite() && *gravity >= 0.0) {
                    return Err(ctx.invalid("plant.gravity", "must be finite and >= 0"));
                }
                if let ModelCtx::Tree { tree, .. } = ctx.model {
                    // Rigid-body dynamics need mass on every movable joint (named if not).
                    mm_dynamics::check_model(tree)
                        .map_err(|e| ctx.invalid("robot.file", e.to_string()))?;
                }
                let e = *enforce_limits;
                let inf = f64::INFINITY;
                let limits = JointLimits {
                    q_lo: DVector::from_vec(pick("q_min", q_min, &model.q_lo, e, -inf)?),
                    q_hi: DVector::from_vec(pick("q_max", q_max, &model.q_hi, e, inf)?),
                    v_max: DVector::from_vec(pick("v_max", v_max, &model.v_max, e, inf)?),
                    effort: DVector::from_vec(pick(
                        "effort_max",
                        effort_max,
                        &model.effort,
                        e,
                        inf,
                    )?),
                };
                positive("v_max", limits.v_max.as_slice())?;
                positive("effort_max", limits.effort.as_slice())?;
                let v = limits.v_max.as_slice().to_vec();
                let plant = ctx
                    .model
                    .visit(Dynamic {
                        ctx,
                        method,
                        physics_dt,
                        limits,
                    })
                    .map_err(err)?;
                Ok(BuiltPlant {
                    plant,
                    v_max: v,
                    a_max: vec![inf; n],
                })
            }
            PlantConfig::Servo {
                v_max,
                a_max,
                time_constant,
                position_gain,
                enforce_limits,
                q_min,
                q_max,
            } => {
                let builtin = self.builtin_servo_limits(ctx.model);
                let inf = f64::INFINITY;
                let (dv, da): (Vec<f64>, Vec<f64>) = match builtin {
                    Some((v, a)) => (v.to_vec(), a.to_vec()),
                    None => (model.v_max.clone(), vec![inf; n]),
                };
                let v = pick("v_max", v_max, &dv, true, inf)?;
                let a = pick("a_max", a_max, &da, true, inf)?;
                positive("v_max", &v)?;
                positive("a_max", &a)?;
                let e = *enforce_limits;
                let params = ServoParams {
                    v_max: DVector::from_column_slice(&v),
                    a_max: DVector::from_column_slice(&a),
                    time_constant: DVector::from_vec(
                        time_constant.values(ctx, "plant.time_constant")?,
                    ),
                    position_gain: DVector::from_vec(
                        position_gain.values(ctx, "plant.position_gain")?,
                    ),
                    q_lo: DVector::from_vec(pick("q_min", q_min, &model.q_lo, e, -inf)?),
                    q_hi: DVector::from_vec(pick("q_max", q_max, &model.q_hi, e, inf)?),
                };
                let plant = ctx
                    .model
                    .visit(Servo {
                        ctx,
                        physics_dt,
                        params,
                    })
                    .map_err(err)?;
                Ok(BuiltPlant {
                    plant,
                    v_max: v,
                    a_max: a,
                })
            }
        }
    }

    /// The UR10/Ridgeback servo limits for spatial6 and for the built-in 9-DoF layout.
    fn builtin_servo_limits(&self, model: &ModelCtx) -> Option<(&'static [f64], &'static [f64])> {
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
}

struct Dynamic<'a> {
    ctx: &'a BuildCtx<'a>,
    method: Method,
    physics_dt: f64,
    limits: JointLimits,
}

impl ModelVisitor for Dynamic<'_> {
    type Output = Result<Box<dyn Plant>, MmError>;
    fn visit<K, D>(self, kin: K, dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + 'static,
        D: Dynamics + 'static,
    {
        let plant = DynamicPlant::new(
            kin,
            dynamics()?,
            self.ctx.env.clone(),
            self.method,
            self.physics_dt,
            &self.ctx.scenario.initial.q,
        )?
        .with_limits(self.limits)?;
        Ok(Box::new(plant))
    }
}

struct Servo<'a> {
    ctx: &'a BuildCtx<'a>,
    physics_dt: f64,
    params: ServoParams,
}

impl ModelVisitor for Servo<'_> {
    type Output = Result<Box<dyn Plant>, MmError>;
    fn visit<K, D>(self, kin: K, _dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + 'static,
        D: Dynamics + 'static,
    {
        Ok(Box::new(ServoPlant::new(
            kin,
            self.ctx.env.clone(),
            self.params,
            self.physics_dt,
            &self.ctx.scenario.initial.q,
        )?))
    }
}
