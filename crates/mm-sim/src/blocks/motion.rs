//! `[controller.motion]`: the motion controllers of `mm_core::motion` (thesis §4.2, §6),
//! on every model through [`ModelVisitor`].

use super::model::ModelVisitor;
use super::BuildCtx;
use crate::scenario::ScenarioError;
use mm_core::motion::{
    IdGains, IkLimits, InverseDynamicsController, InverseKinematicsController, JointPdController,
    JointPdGains,
};
use mm_core::na::DVector;
use mm_core::{CommandKind, Dynamics, Kinematics, MmError, MotionController, SplitKinematics};
use serde::Deserialize;

const KEY: &str = "controller.motion";

/// Motion controllers.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum MotionConfig {
    /// Task-space inverse dynamics, Eq. (4.8), (2.11), (4.2) (torque commands).
    InverseDynamics {
        /// K_P of the arm rows, 1/s² (default 1200, thesis §5).
        #[serde(default = "default_kp")]
        k_p: f64,
        /// K_D of the arm rows, 1/s (default 70).
        #[serde(default = "default_kd")]
        k_d: f64,
        /// K_P of the base rows, 1/s² (default `k_p`).
        #[serde(default)]
        base_k_p: Option<f64>,
        /// K_D of the base rows, 1/s (default `k_d`).
        #[serde(default)]
        base_k_d: Option<f64>,
        /// Damping of the least-squares fallback near singularities (default 1e-3).
        #[serde(default = "default_damping")]
        damping: f64,
    },
    /// Joint-space PD law, Eq. (2.20) `α = q̈_d + K_P (q_d − q) + K_D (q̇_d − q̇)` with the
    /// inverse-dynamics torque of Eq. (2.18); the joint targets solve the split task.
    JointPd {
        /// K_P per coordinate (or one for all), 1/s² (default 400).
        #[serde(default = "default_pd_kp")]
        k_p: crate::scenario::PerCoordinate,
        /// K_D per coordinate (or one for all), 1/s (default 40: critically damped).
        #[serde(default = "default_pd_kd")]
        k_d: crate::scenario::PerCoordinate,
        /// Damping of the least-squares fallback of the target solve (default 1e-3).
        #[serde(default = "default_damping")]
        damping: f64,
    },
    /// Closed-loop inverse kinematics (thesis §6, Fig. 6.2): position/velocity commands.
    InverseKinematics {
        /// Task-error gain, 1/s (default 10).
        #[serde(default = "default_ik_gain")]
        gain: f64,
        /// Velocity limits per coordinate (default: the plant's).
        #[serde(default)]
        v_max: Option<Vec<f64>>,
        /// Acceleration limits per coordinate (default: the plant's).
        #[serde(default)]
        a_max: Option<Vec<f64>>,
        /// Damping of the least-squares fallback (default 1e-3).
        #[serde(default = "default_damping")]
        damping: f64,
    },
}

fn default_kp() -> f64 {
    1200.0
}
fn default_kd() -> f64 {
    70.0
}
fn default_pd_kp() -> crate::scenario::PerCoordinate {
    crate::scenario::PerCoordinate::All(400.0)
}
fn default_pd_kd() -> crate::scenario::PerCoordinate {
    crate::scenario::PerCoordinate::All(40.0)
}
fn default_damping() -> f64 {
    1e-3
}
fn default_ik_gain() -> f64 {
    10.0
}

impl MotionConfig {
    /// The command the controller produces (the plant must take it).
    pub fn command_kind(&self) -> CommandKind {
        match self {
            MotionConfig::InverseDynamics { .. } | MotionConfig::JointPd { .. } => {
                CommandKind::Torque
            }
            MotionConfig::InverseKinematics { .. } => CommandKind::Position,
        }
    }

    /// Checks the gains (named by their keys).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key.
    pub fn validate(&self, ctx: &BuildCtx<'_>) -> Result<(), ScenarioError> {
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ctx.invalid(
                    &format!("{KEY}.{key}"),
                    format!("must be finite and > 0, got {}", crate::fmt_num(v)),
                ))
            }
        };
        let non_negative = |key: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(ctx.invalid(
                    &format!("{KEY}.{key}"),
                    format!("must be finite and >= 0, got {}", crate::fmt_num(v)),
                ))
            }
        };
        match self {
            MotionConfig::InverseDynamics {
                k_p,
                k_d,
                base_k_p,
                base_k_d,
                damping,
            } => {
                positive("k_p", *k_p)?;
                non_negative("k_d", *k_d)?;
                positive("base_k_p", base_k_p.unwrap_or(*k_p))?;
                non_negative("base_k_d", base_k_d.unwrap_or(*k_d))?;
                non_negative("damping", *damping)
            }
            MotionConfig::JointPd { k_p, k_d, damping } => {
                for (key, g) in [("k_p", k_p), ("k_d", k_d)] {
                    let v = g.values(ctx, &format!("{KEY}.{key}"))?;
                    if let Some(i) = v.iter().position(|x| *x < 0.0) {
                        return Err(ctx.invalid(&format!("{KEY}.{key}[{i}]"), "must be >= 0"));
                    }
                }
                non_negative("damping", *damping)
            }
            MotionConfig::InverseKinematics {
                gain,
                v_max,
                a_max,
                damping,
            } => {
                non_negative("gain", *gain)?;
                non_negative("damping", *damping)?;
                for (key, v) in [("v_max", v_max), ("a_max", a_max)] {
                    if let Some(v) = v {
                        ctx.per_coordinate(&format!("{KEY}.{key}"), v)?;
                        if let Some(i) = v.iter().position(|x| *x <= 0.0) {
                            return Err(ctx.invalid(&format!("{KEY}.{key}[{i}]"), "must be > 0"));
                        }
                    }
                }
                Ok(())
            }
        }
    }

    /// Builds the controller on the scenario's model; `plant_v_max`, `plant_a_max` are the
    /// plant's limits (the inverse-kinematics defaults).
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key.
    pub fn build(
        &self,
        ctx: &BuildCtx<'_>,
        plant_v_max: &[f64],
        plant_a_max: &[f64],
    ) -> Result<Box<dyn MotionController>, ScenarioError> {
        self.validate(ctx)?;
        let err = ctx.block(KEY);
        let pd_gains = match self {
            MotionConfig::JointPd { k_p, k_d, .. } => Some(JointPdGains {
                kp: DVector::from_vec(k_p.values(ctx, "controller.motion.k_p")?),
                kd: DVector::from_vec(k_d.values(ctx, "controller.motion.k_d")?),
            }),
            _ => None,
        };
        ctx.model
            .visit(Build {
                cfg: self,
                plant_v_max,
                plant_a_max,
                pd_gains,
            })
            .map_err(err)
    }
}

/// The generic construction of [`MotionConfig::build`].
struct Build<'a> {
    cfg: &'a MotionConfig,
    plant_v_max: &'a [f64],
    plant_a_max: &'a [f64],
    pd_gains: Option<JointPdGains>,
}

impl ModelVisitor for Build<'_> {
    type Output = Result<Box<dyn MotionController>, MmError>;

    fn visit<K, D>(self, kin: K, dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + 'static,
        D: Dynamics + 'static,
    {
        Ok(match self.cfg {
            MotionConfig::InverseDynamics {
                k_p,
                k_d,
                base_k_p,
                base_k_d,
                damping,
            } => {
                let gains = IdGains {
                    arm_kp: *k_p,
                    arm_kd: *k_d,
                    base_kp: base_k_p.unwrap_or(*k_p),
                    base_kd: base_k_d.unwrap_or(*k_d),
                };
                Box::new(InverseDynamicsController::new(
                    kin,
                    dynamics()?,
                    gains,
                    *damping,
                )?)
            }
            MotionConfig::JointPd { damping, .. } => {
                let gains = self
                    .pd_gains
                    .ok_or(MmError::Unsupported("joint_pd gains missing"))?;
                Box::new(JointPdController::new(kin, dynamics()?, gains, *damping)?)
            }
            MotionConfig::InverseKinematics {
                gain,
                v_max,
                a_max,
                damping,
            } => {
                let limits = IkLimits {
                    v_max: DVector::from_column_slice(v_max.as_deref().unwrap_or(self.plant_v_max)),
                    a_max: DVector::from_column_slice(a_max.as_deref().unwrap_or(self.plant_a_max)),
                };
                Box::new(InverseKinematicsController::new(
                    kin, *gain, limits, *damping,
                )?)
            }
        })
    }
}
