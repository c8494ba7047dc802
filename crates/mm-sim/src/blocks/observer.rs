//! `[controller.observer]`: the contact observers of `mm_force` (thesis Eq. 4.11, §7.1).

use super::{v3, BuildCtx};
use crate::scenario::{Axes, ScenarioError};
use mm_core::na::Vector3;
use mm_core::ContactObserver;
use mm_force::{
    BiasEstimation, ContactDirection, ContactGate, LowPass, PositionErrorCondition, RobustObserver,
    RobustObserverParams, ThresholdObserver, ThresholdObserverParams,
};
use serde::Deserialize;

const KEY: &str = "controller.observer";

/// Contact observers.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ObserverConfig {
    /// No force control: no contact is ever reported; the measured force is passed on for
    /// the `Jᵀ f` feed-forward.
    None {},
    /// Eq. (4.11) with a per-axis threshold on |f|.
    Threshold {
        /// Desired contact force per axis while in contact, N (signed: the direction the
        /// EE pushes). The thesis never states it; the shipped scenarios use 10 N.
        f_desired: Axes,
        /// Per-axis threshold on |f|, N (default 0: the thesis' ideal `f > 0`).
        #[serde(default = "zero_axes")]
        threshold: Axes,
        /// Eq. (4.11)'s second condition: an axis may be in contact only while the EE
        /// position error |p_d,i − p_WE,i| exceeds this, m (scalar or per axis; default
        /// none: the force condition alone).
        #[serde(default)]
        position_error: Option<Axes>,
    },
    /// Hysteresis, debounce, bias estimation and low-pass (robust to a drifting sensor).
    Robust {
        /// Desired contact force per axis while in contact, N (signed).
        f_desired: Axes,
        /// Contact-on threshold, N (default 3).
        #[serde(default = "default_on")]
        on_threshold: f64,
        /// Contact-off threshold, N (default 1.5).
        #[serde(default = "default_off")]
        off_threshold: f64,
        /// Debounce time, s (default 0.05).
        #[serde(default = "default_debounce")]
        debounce: f64,
        /// Low-pass cut-off, Hz (default 5).
        #[serde(default = "default_cutoff")]
        cutoff_hz: f64,
        /// Bias-tracking time constant in free space, s (default 2).
        #[serde(default = "default_bias_tc")]
        bias_time_constant: f64,
    },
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

impl ObserverConfig {
    /// Builds the observer.
    ///
    /// # Errors
    /// [`ScenarioError::Model`] naming `controller.observer` for rejected parameters.
    pub fn build(&self, ctx: &BuildCtx<'_>) -> Result<Box<dyn ContactObserver>, ScenarioError> {
        let err = ctx.block(KEY);
        Ok(match *self {
            ObserverConfig::None {} => Box::new(mm_core::NoForceControl),
            ObserverConfig::Threshold {
                f_desired,
                threshold,
                position_error,
            } => {
                let o = ThresholdObserver::new(ThresholdObserverParams {
                    f_desired: v3(f_desired.vector()),
                    threshold: v3(threshold.vector()),
                })
                .map_err(&err)?;
                Box::new(match position_error {
                    Some(e) => o
                        .with_position_error(PositionErrorCondition::PerAxis(v3(e.vector())))
                        .map_err(&err)?,
                    None => o,
                })
            }
            ObserverConfig::Robust {
                f_desired,
                on_threshold,
                off_threshold,
                debounce,
                cutoff_hz,
                bias_time_constant,
            } => {
                let fd = v3(f_desired.vector());
                let dir = |x: f64| {
                    if x > 0.0 {
                        ContactDirection::Positive
                    } else if x < 0.0 {
                        ContactDirection::Negative
                    } else {
                        ContactDirection::Either
                    }
                };
                Box::new(ContactGate(
                    RobustObserver::new(RobustObserverParams {
                        direction: [dir(fd.x), dir(fd.y), dir(fd.z)],
                        on_threshold: Vector3::repeat(on_threshold),
                        off_threshold: Vector3::repeat(off_threshold),
                        debounce_on: debounce,
                        debounce_off: debounce,
                        f_desired: fd,
                        bias: BiasEstimation {
                            initial_samples: 10,
                            time_constant: Some(bias_time_constant),
                        },
                        low_pass: LowPass::CutoffHz(cutoff_hz),
                        max_consecutive_invalid: 5,
                    })
                    .map_err(err)?,
                ))
            }
        })
    }
}

impl Default for ObserverConfig {
    fn default() -> Self {
        ObserverConfig::None {}
    }
}
