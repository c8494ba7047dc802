//! `[controller.observer]`: the contact observers of `mm_force` (thesis Eq. 4.11, §7.1).
//! One [`BlockKind`] per `kind`, registered in [`register`].

use super::force_law::NoKeys;
use super::{v3, BuildCtx};
use crate::config::{limits, Axes};
use crate::error::ScenarioError;
use crate::registry::{BlockConfig, BlockKind, Built, ObserverDeclared, ObserverFamily, Registry};
use mm_core::na::Vector3;
use mm_force::{
    BiasEstimation, ContactDirection, ContactGate, LowPass, PositionErrorCondition, RobustObserver,
    RobustObserverParams, ThresholdObserver, ThresholdObserverParams,
};
use serde::Deserialize;

/// An observer table of a scenario: any registered kind.
pub type ObserverConfig = BlockConfig<ObserverFamily>;

/// Registers the shipped observers.
pub fn register(r: &mut Registry) {
    r.add::<NoObserver>()
        .add::<ThresholdKind>()
        .add::<RobustKind>();
}

impl Default for ObserverConfig {
    /// `kind = "none"`.
    fn default() -> Self {
        BlockConfig::new::<NoObserver>(NoKeys {})
    }
}

/// `kind = "none"`: no force control: no contact is ever reported; the measured force is
/// passed on for the `Jᵀ f` feed-forward.
#[derive(Debug, Clone, Copy)]
pub struct NoObserver;

impl BlockKind for NoObserver {
    type Family = ObserverFamily;
    const KIND: &'static str = "none";
    const DESCRIPTION: &'static str = "No force control: no contact is ever reported; the measured force is passed on for the Jᵀ f feed-forward.";
    type Config = NoKeys;
    fn build(
        _: &NoKeys,
        _: &BuildCtx<'_>,
        _: &str,
    ) -> Result<Built<ObserverFamily>, ScenarioError> {
        Ok(Built::new(mm_core::NoForceControl))
    }
}

/// Keys of `kind = "threshold"`: Eq. (4.11): `f_d,i = f_desired,i` while `|f_i| > threshold_i`
/// (and, with `position_error`, while the EE position error `|p_d,i − p_WE,i|` exceeds it: both
/// conditions of Eq. 4.11).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ThresholdConfig {
    /// Desired contact force per axis while in contact, N (signed: the direction the
    /// EE pushes). The thesis never states it; the shipped scenarios use 10 N.
    pub f_desired: Axes,
    /// Per-axis threshold on |f|, N (default 0: the thesis' ideal `f > 0`).
    #[serde(default = "zero_axes")]
    pub threshold: Axes,
    /// Eq. (4.11)'s second condition: an axis may be in contact only while the EE
    /// position error |p_d,i − p_WE,i| exceeds this, m (scalar or per axis; default
    /// none: the force condition alone).
    #[serde(default)]
    pub position_error: Option<Axes>,
}

/// `kind = "threshold"` ([`ThresholdConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct ThresholdKind;

impl BlockKind for ThresholdKind {
    type Family = ObserverFamily;
    const KIND: &'static str = "threshold";
    type Config = ThresholdConfig;
    fn declare(c: &ThresholdConfig) -> ObserverDeclared {
        ObserverDeclared {
            uses_position_error: c.position_error.is_some(),
        }
    }
    fn build(
        c: &ThresholdConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ObserverFamily>, ScenarioError> {
        check_f_desired(ctx, key, c.f_desired)?;
        let err = ctx.block(key);
        let o = ThresholdObserver::new(ThresholdObserverParams {
            f_desired: v3(c.f_desired.vector()),
            threshold: v3(c.threshold.vector()),
        })
        .map_err(&err)?;
        Ok(Built::new(match c.position_error {
            Some(e) => o
                .with_position_error(PositionErrorCondition::PerAxis(v3(e.vector())))
                .map_err(&err)?,
            None => o,
        }))
    }
}

/// Keys of `kind = "robust"`: hysteresis, debounce, bias zeroing (10 initial samples, then
/// tracked in free space), low-pass; the force passed on is zero on axes not in contact, so a
/// drifting free-space reading moves nothing.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobustConfig {
    /// Desired contact force per axis while in contact, N (signed).
    pub f_desired: Axes,
    /// Contact-on threshold, N (default 3).
    #[serde(default = "default_on")]
    pub on_threshold: f64,
    /// Contact-off threshold, N (default 1.5).
    #[serde(default = "default_off")]
    pub off_threshold: f64,
    /// Debounce time, s (default 0.05).
    #[serde(default = "default_debounce")]
    pub debounce: f64,
    /// Low-pass cut-off, Hz (default 5).
    #[serde(default = "default_cutoff")]
    pub cutoff_hz: f64,
    /// Bias-tracking time constant in free space, s (default 2).
    #[serde(default = "default_bias_tc")]
    pub bias_time_constant: f64,
}

/// `kind = "robust"` ([`RobustConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct RobustKind;

impl BlockKind for RobustKind {
    type Family = ObserverFamily;
    const KIND: &'static str = "robust";
    type Config = RobustConfig;
    fn build(
        c: &RobustConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ObserverFamily>, ScenarioError> {
        check_f_desired(ctx, key, c.f_desired)?;
        let fd = v3(c.f_desired.vector());
        let dir = |x: f64| {
            if x > 0.0 {
                ContactDirection::Positive
            } else if x < 0.0 {
                ContactDirection::Negative
            } else {
                ContactDirection::Either
            }
        };
        let o = RobustObserver::new(RobustObserverParams {
            direction: [dir(fd.x), dir(fd.y), dir(fd.z)],
            on_threshold: Vector3::repeat(c.on_threshold),
            off_threshold: Vector3::repeat(c.off_threshold),
            debounce_on: c.debounce,
            debounce_off: c.debounce,
            f_desired: fd,
            bias: BiasEstimation {
                initial_samples: 10,
                time_constant: Some(c.bias_time_constant),
            },
            low_pass: LowPass::CutoffHz(c.cutoff_hz),
            max_consecutive_invalid: 5,
        })
        .map_err(ctx.block(key))?;
        Ok(Built::new(ContactGate(o)))
    }
}

/// The desired force's magnitude bound (`f_desired[j]`, N).
fn check_f_desired(ctx: &BuildCtx<'_>, key: &str, f: Axes) -> Result<(), ScenarioError> {
    for (j, v) in f.vector().iter().enumerate() {
        if v.abs() > limits::MAX_FORCE {
            return Err(ctx.invalid(
                &format!("{key}.f_desired[{j}]"),
                format!(
                    "|{}| exceeds the limit {}",
                    crate::fmt_num(*v),
                    crate::fmt_num(limits::MAX_FORCE)
                ),
            ));
        }
    }
    Ok(())
}

fn zero_axes() -> Axes {
    Axes::All(0.0)
}
fn default_on() -> f64 {
    3.0
}
fn default_off() -> f64 {
    1.5
}
fn default_debounce() -> f64 {
    0.05
}
fn default_cutoff() -> f64 {
    5.0
}
fn default_bias_tc() -> f64 {
    2.0
}
