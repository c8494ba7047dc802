//! `[controller.motion]`: the motion controllers of `mm_core::motion` (thesis §4.2, §6),
//! on every model through [`ModelVisitor`]. One [`BlockKind`] per `kind`, registered in
//! [`register`].

use super::model::ModelVisitor;
use super::plant::PerCoordinate;
use super::BuildCtx;
use crate::error::ScenarioError;
use crate::registry::{BlockConfig, BlockKind, Built, MotionDeclared, MotionFamily, Registry};
use mm_core::motion::{
    IdGains, IkLimits, InverseDynamicsController, InverseKinematicsController, JointPdController,
    JointPdGains,
};
use mm_core::na::DVector;
use mm_core::{CommandKind, Dynamics, Kinematics, MmError, MotionController, SplitKinematics};
use serde::Deserialize;

/// A motion-controller table of a scenario: any registered kind.
pub type MotionConfig = BlockConfig<MotionFamily>;

/// Registers the shipped motion controllers.
pub fn register(r: &mut Registry) {
    r.add::<InverseDynamicsKind>()
        .add::<JointPdKind>()
        .add::<InverseKinematicsKind>();
}

/// Keys of `kind = "inverse_dynamics"`: task-space inverse dynamics, Eq. (4.8), (2.11), (4.2)
/// on the split task (torque commands); the thesis' gains.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InverseDynamicsConfig {
    /// K_P of the arm rows, 1/s² (default 1200, thesis §5).
    #[serde(default = "default_kp")]
    #[schemars(extend("exclusiveMinimum" = 0))]
    pub k_p: f64,
    /// K_D of the arm rows, 1/s (default 70).
    #[serde(default = "default_kd")]
    #[schemars(range(min = 0))]
    pub k_d: f64,
    /// K_P of the base rows, 1/s² (default `k_p`).
    #[serde(default)]
    pub base_k_p: Option<f64>,
    /// K_D of the base rows, 1/s (default `k_d`).
    #[serde(default)]
    pub base_k_d: Option<f64>,
    /// Damping of the least-squares fallback near singularities (default 1e-3).
    #[serde(default = "default_damping")]
    pub damping: f64,
}

impl Default for InverseDynamicsConfig {
    /// The thesis' gains (§5).
    fn default() -> Self {
        Self {
            k_p: default_kp(),
            k_d: default_kd(),
            base_k_p: None,
            base_k_d: None,
            damping: default_damping(),
        }
    }
}

/// Keys of `kind = "joint_pd"`: the joint-space PD law of Eq. (2.20),
/// `α = q̈_d + K_P (q_d − q) + K_D (q̇_d − q̇)`, with the torque of Eq. (2.18)
/// `τ = M α + C + G + Jᵀ f`; the joint targets solve the split task by Newton steps from the
/// previous target.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointPdConfig {
    /// K_P per coordinate (or one for all), 1/s² (default 400).
    #[serde(default = "default_pd_kp")]
    pub k_p: PerCoordinate,
    /// K_D per coordinate (or one for all), 1/s (default 40: critically damped).
    #[serde(default = "default_pd_kd")]
    pub k_d: PerCoordinate,
    /// Damping of the least-squares fallback of the target solve (default 1e-3).
    #[serde(default = "default_damping")]
    pub damping: f64,
}

/// Keys of `kind = "inverse_kinematics"`: closed-loop IK with velocity/acceleration limits
/// (thesis §6, Fig. 6.2): position/velocity commands for the servo plant.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InverseKinematicsConfig {
    /// Task-error gain, 1/s (default 10).
    #[serde(default = "default_ik_gain")]
    pub gain: f64,
    /// Velocity limits per coordinate (default: the plant's).
    #[serde(default)]
    pub v_max: Option<Vec<f64>>,
    /// Acceleration limits per coordinate (default: the plant's).
    #[serde(default)]
    pub a_max: Option<Vec<f64>>,
    /// Damping of the least-squares fallback (default 1e-3).
    #[serde(default = "default_damping")]
    pub damping: f64,
}

fn positive(ctx: &BuildCtx<'_>, key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ctx.invalid(
            key,
            format!("must be finite and > 0, got {}", crate::fmt_num(v)),
        ))
    }
}

fn non_negative(ctx: &BuildCtx<'_>, key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ctx.invalid(
            key,
            format!("must be finite and >= 0, got {}", crate::fmt_num(v)),
        ))
    }
}

/// `kind = "inverse_dynamics"` ([`InverseDynamicsConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct InverseDynamicsKind;

impl BlockKind for InverseDynamicsKind {
    type Family = MotionFamily;
    const KIND: &'static str = "inverse_dynamics";
    type Config = InverseDynamicsConfig;
    fn declare(_: &InverseDynamicsConfig) -> MotionDeclared {
        MotionDeclared::new(CommandKind::Torque)
    }
    fn build(
        c: &InverseDynamicsConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<MotionFamily>, ScenarioError> {
        positive(ctx, &format!("{key}.k_p"), c.k_p)?;
        non_negative(ctx, &format!("{key}.k_d"), c.k_d)?;
        let gains = IdGains {
            arm_kp: c.k_p,
            arm_kd: c.k_d,
            base_kp: c.base_k_p.unwrap_or(c.k_p),
            base_kd: c.base_k_d.unwrap_or(c.k_d),
        };
        positive(ctx, &format!("{key}.base_k_p"), gains.base_kp)?;
        non_negative(ctx, &format!("{key}.base_k_d"), gains.base_kd)?;
        non_negative(ctx, &format!("{key}.damping"), c.damping)?;
        let m = ctx
            .model
            .visit(Build(Motion::InverseDynamics(gains, c.damping)))
            .map_err(ctx.block(key))?;
        Ok(Built::boxed(m))
    }
}

/// `kind = "joint_pd"` ([`JointPdConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct JointPdKind;

impl BlockKind for JointPdKind {
    type Family = MotionFamily;
    const KIND: &'static str = "joint_pd";
    type Config = JointPdConfig;
    fn declare(_: &JointPdConfig) -> MotionDeclared {
        MotionDeclared::new(CommandKind::Torque)
    }
    fn build(
        c: &JointPdConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<MotionFamily>, ScenarioError> {
        let mut gains = [Vec::new(), Vec::new()];
        for (g, (name, cfg)) in gains.iter_mut().zip([("k_p", &c.k_p), ("k_d", &c.k_d)]) {
            let v = cfg.values(ctx, &format!("{key}.{name}"))?;
            if let Some(i) = v.iter().position(|x| *x < 0.0) {
                return Err(ctx.invalid(&format!("{key}.{name}[{i}]"), "must be >= 0"));
            }
            *g = v;
        }
        non_negative(ctx, &format!("{key}.damping"), c.damping)?;
        let [kp, kd] = gains;
        let gains = JointPdGains {
            kp: DVector::from_vec(kp),
            kd: DVector::from_vec(kd),
        };
        let m = ctx
            .model
            .visit(Build(Motion::JointPd(gains, c.damping)))
            .map_err(ctx.block(key))?;
        Ok(Built::boxed(m))
    }
}

/// `kind = "inverse_kinematics"` ([`InverseKinematicsConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct InverseKinematicsKind;

impl BlockKind for InverseKinematicsKind {
    type Family = MotionFamily;
    const KIND: &'static str = "inverse_kinematics";
    type Config = InverseKinematicsConfig;
    fn declare(_: &InverseKinematicsConfig) -> MotionDeclared {
        MotionDeclared::new(CommandKind::Position)
    }
    fn build(
        c: &InverseKinematicsConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<MotionFamily>, ScenarioError> {
        non_negative(ctx, &format!("{key}.gain"), c.gain)?;
        non_negative(ctx, &format!("{key}.damping"), c.damping)?;
        for (name, v) in [("v_max", &c.v_max), ("a_max", &c.a_max)] {
            if let Some(v) = v {
                ctx.per_coordinate(&format!("{key}.{name}"), v)?;
                if let Some(i) = v.iter().position(|x| *x <= 0.0) {
                    return Err(ctx.invalid(&format!("{key}.{name}[{i}]"), "must be > 0"));
                }
            }
        }
        let plant = ctx.plant(key)?;
        let limits = IkLimits {
            v_max: DVector::from_column_slice(c.v_max.as_deref().unwrap_or(&plant.v_max)),
            a_max: DVector::from_column_slice(c.a_max.as_deref().unwrap_or(&plant.a_max)),
        };
        let m = ctx
            .model
            .visit(Build(Motion::InverseKinematics(c.gain, limits, c.damping)))
            .map_err(ctx.block(key))?;
        Ok(Built::boxed(m))
    }
}

fn default_kp() -> f64 {
    1200.0
}
fn default_kd() -> f64 {
    70.0
}
fn default_pd_kp() -> PerCoordinate {
    PerCoordinate::All(400.0)
}
fn default_pd_kd() -> PerCoordinate {
    PerCoordinate::All(40.0)
}
fn default_damping() -> f64 {
    1e-3
}
fn default_ik_gain() -> f64 {
    10.0
}

/// The checked parameters of one shipped motion controller.
enum Motion {
    InverseDynamics(IdGains, f64),
    JointPd(JointPdGains, f64),
    InverseKinematics(f64, IkLimits, f64),
}

/// The generic construction of the shipped motion controllers on the scenario's model.
struct Build(Motion);

impl ModelVisitor for Build {
    type Output = Result<Box<dyn MotionController + Send>, MmError>;

    fn visit<K, D>(self, kin: K, dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + Send + 'static,
        D: Dynamics + Send + 'static,
    {
        Ok(match self.0 {
            Motion::InverseDynamics(gains, damping) => Box::new(InverseDynamicsController::new(
                kin,
                dynamics()?,
                gains,
                damping,
            )?),
            Motion::JointPd(gains, damping) => {
                Box::new(JointPdController::new(kin, dynamics()?, gains, damping)?)
            }
            Motion::InverseKinematics(gain, limits, damping) => Box::new(
                InverseKinematicsController::new(kin, gain, limits, damping)?,
            ),
        })
    }
}
