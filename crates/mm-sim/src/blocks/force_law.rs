//! `[controller.force_law]`: the force laws of `mm_force` (thesis §2.3, §4.3), per axis of W.

use super::{v3, BuildCtx};
use crate::scenario::{Axes, ScenarioError};
use mm_core::na::Vector3;
use mm_core::ForceLaw;
use mm_force::{
    Admittance, AdmittanceParams, Hybrid, Impedance, ImpedanceParams, PiDecay, PiDecayParams,
};
use serde::Deserialize;

const KEY: &str = "controller.force_law";

/// Force laws.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ForceLawConfig {
    /// No force law: p_f = 0.
    #[default]
    None,
    /// PI with integral decay, Eq. (4.10)/(4.12) as a leaky integrator:
    /// `I_k = I_{k−1} + Δf dt − K_d I_{k−1}`, `p_f = K_P Δf + K_I I_k`.
    PiDecay {
        /// K_P, m/N.
        k_p: Axes,
        /// K_I, m/(N·s).
        k_i: Axes,
        /// Decay K_d per control step, in [0, 1] (default 0).
        #[serde(default = "zero_axes")]
        k_d: Axes,
        /// |p_f| limit per axis, m (default none).
        #[serde(default)]
        limit: Option<Axes>,
    },
    /// Admittance, Eq. (2.29): `K_A p̈_f + K_V ṗ_f + K_S p_f = Δf` (exact ZOH
    /// discretisation). Against a wall of stiffness k_s with `K_S = 0` the steady force is
    /// f_d; with `K_S > 0` it is `k_s (K_S d0 + f_d) / (K_S + k_s)` (d0: the reference's
    /// penetration).
    Admittance {
        /// Virtual mass K_A, N·s²/m (> 0).
        k_a: Axes,
        /// Virtual damping K_V, N·s/m (≥ 0).
        k_v: Axes,
        /// Virtual spring K_S, N/m (≥ 0; default 0: Eq. 2.29 exactly).
        #[serde(default = "zero_axes")]
        k_s: Axes,
        /// |p_f| limit per axis, m (default none).
        #[serde(default)]
        limit: Option<Axes>,
    },
    /// Impedance, Eq. (2.22)-(2.23): `K_M p̈_f + K_D ṗ_f + K_P p_f = −f`; the steady force
    /// against a wall of stiffness k_s is `k_s K_P d0 / (K_P + k_s)`; f_d is not used.
    Impedance {
        /// Desired inertia K_M, kg (> 0).
        k_m: Axes,
        /// Desired damping K_D, N·s/m (≥ 0).
        k_d: Axes,
        /// Desired stiffness K_P, N/m (> 0).
        k_p: Axes,
        /// |p_f| limit per axis, m (default none).
        #[serde(default)]
        limit: Option<Axes>,
    },
    /// Hybrid position/force selection, Eq. (2.24): the inner law acts on the axes with
    /// `selection = true`; the others are position-controlled (p_f = 0).
    Hybrid {
        /// Force-controlled axes of W.
        selection: [bool; 3],
        /// The inner force law (an inline table with its own `kind`).
        inner: Box<ForceLawConfig>,
    },
}

fn zero_axes() -> Axes {
    Axes::All(0.0)
}

fn limit_of(limit: Option<Axes>) -> Vector3<f64> {
    limit.map_or(Vector3::repeat(f64::INFINITY), |l| v3(l.vector()))
}

impl ForceLawConfig {
    /// Builds the force law.
    ///
    /// # Errors
    /// [`ScenarioError::Model`] naming the table (`controller.force_law`, or
    /// `controller.force_law.inner` for the inner law of a hybrid).
    pub fn build(&self, ctx: &BuildCtx<'_>) -> Result<Box<dyn ForceLaw>, ScenarioError> {
        self.build_at(ctx, KEY)
    }

    fn build_at(&self, ctx: &BuildCtx<'_>, key: &str) -> Result<Box<dyn ForceLaw>, ScenarioError> {
        let err = ctx.block(key);
        Ok(match self {
            ForceLawConfig::None => Box::new(mm_core::NoForceControl),
            ForceLawConfig::PiDecay {
                k_p,
                k_i,
                k_d,
                limit,
            } => Box::new(
                PiDecay::new(PiDecayParams {
                    k_p: v3(k_p.vector()),
                    k_i: v3(k_i.vector()),
                    k_d: v3(k_d.vector()),
                    limit: limit_of(*limit),
                })
                .map_err(err)?,
            ),
            ForceLawConfig::Admittance {
                k_a,
                k_v,
                k_s,
                limit,
            } => Box::new(
                Admittance::new(AdmittanceParams {
                    k_a: v3(k_a.vector()),
                    k_v: v3(k_v.vector()),
                    k_s: v3(k_s.vector()),
                    limit: limit_of(*limit),
                })
                .map_err(err)?,
            ),
            ForceLawConfig::Impedance {
                k_m,
                k_d,
                k_p,
                limit,
            } => Box::new(
                Impedance::new(ImpedanceParams {
                    k_m: v3(k_m.vector()),
                    k_d: v3(k_d.vector()),
                    k_p: v3(k_p.vector()),
                    limit: limit_of(*limit),
                })
                .map_err(err)?,
            ),
            ForceLawConfig::Hybrid { selection, inner } => {
                if matches!(**inner, ForceLawConfig::Hybrid { .. }) {
                    return Err(ctx.invalid(
                        &format!("{key}.inner.kind"),
                        "a hybrid law cannot wrap another hybrid law",
                    ));
                }
                let inner = inner.build_at(ctx, &format!("{key}.inner"))?;
                Box::new(Hybrid::new(*selection, inner).map_err(err)?)
            }
        })
    }
}
