//! `[controller.force_law]`: the force laws of `mm_force` (thesis §2.3, §4.3), per axis of W.
//! One [`BlockKind`] per `kind`, registered in [`register`].

use super::{v3, BuildCtx};
use crate::config::Axes;
use crate::error::ScenarioError;
use crate::registry::{BlockConfig, BlockKind, Built, ForceLawFamily, Registry};
use mm_core::na::Vector3;
use mm_force::{
    Admittance, AdmittanceParams, Hybrid, Impedance, ImpedanceParams, PiDecay, PiDecayParams,
};
use serde::Deserialize;

/// A force-law table of a scenario: any registered kind.
pub type ForceLawConfig = BlockConfig<ForceLawFamily>;

/// Registers the shipped force laws.
pub fn register(r: &mut Registry) {
    r.add::<NoForceLaw>()
        .add::<PiDecayKind>()
        .add::<AdmittanceKind>()
        .add::<ImpedanceKind>()
        .add::<HybridKind>()
        .add::<ForceLawOf<mm_force::AdaptiveIntegral>>();
}

impl Default for ForceLawConfig {
    /// `kind = "none"`.
    fn default() -> Self {
        BlockConfig::new::<NoForceLaw>(NoKeys {})
    }
}

/// A kind without keys.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub struct NoKeys {}

fn zero_axes() -> Axes {
    Axes::All(0.0)
}

fn limit_of(limit: Option<Axes>) -> Vector3<f64> {
    limit.map_or(Vector3::repeat(f64::INFINITY), |l| v3(l.vector()))
}

/// The block kind of a [`mm_force::ConfiguredForceLaw`]: its `KIND`, its `Config`, built by
/// its `from_config` (an error names `controller.force_law`, or the nested key).
#[derive(Debug, Clone, Copy)]
pub struct ForceLawOf<L>(std::marker::PhantomData<fn() -> L>);

impl<L: mm_force::ConfiguredForceLaw + Send + 'static> BlockKind for ForceLawOf<L> {
    type Family = ForceLawFamily;
    const KIND: &'static str = L::KIND;
    type Config = L::Config;
    fn build(
        c: &L::Config,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        Ok(Built::new(L::from_config(c).map_err(ctx.block(key))?))
    }
}

/// `kind = "none"`: no force law, p_f = 0.
#[derive(Debug, Clone, Copy)]
pub struct NoForceLaw;

impl BlockKind for NoForceLaw {
    type Family = ForceLawFamily;
    const KIND: &'static str = "none";
    const DESCRIPTION: &'static str = "No force law: p_f = 0.";
    type Config = NoKeys;
    fn build(
        _: &NoKeys,
        _: &BuildCtx<'_>,
        _: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        Ok(Built::new(mm_core::NoForceControl))
    }
}

/// Keys of `kind = "pi_decay"`: PI with integral decay, Eq. (4.10)/(4.12) as a leaky
/// integrator: `I_k = I_{k−1} + Δf dt − K_d I_{k−1}`, `p_f = K_P Δf + K_I I_k`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PiDecayConfig {
    /// K_P, m/N.
    pub k_p: Axes,
    /// K_I, m/(N·s).
    pub k_i: Axes,
    /// Decay K_d per control step, in [0, 1] (default 0).
    #[serde(default = "zero_axes")]
    pub k_d: Axes,
    /// |p_f| limit per axis, m (default none).
    #[serde(default)]
    pub limit: Option<Axes>,
}

/// `kind = "pi_decay"` ([`PiDecayConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct PiDecayKind;

impl BlockKind for PiDecayKind {
    type Family = ForceLawFamily;
    const KIND: &'static str = "pi_decay";
    type Config = PiDecayConfig;
    fn build(
        c: &PiDecayConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        let law = PiDecay::new(PiDecayParams {
            k_p: v3(c.k_p.vector()),
            k_i: v3(c.k_i.vector()),
            k_d: v3(c.k_d.vector()),
            limit: limit_of(c.limit),
        })
        .map_err(ctx.block(key))?;
        Ok(Built::new(law))
    }
}

/// Keys of `kind = "admittance"`: Eq. (2.29) `K_A p̈_f + K_V ṗ_f + K_S p_f = Δf`, exact
/// zero-order-hold discretisation; against a wall of stiffness k_s with the reference d0
/// inside it, the steady force is f_d (`K_S = 0`) or `k_s (K_S d0 + f_d) / (K_S + k_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AdmittanceConfig {
    /// Virtual mass K_A, N·s²/m (> 0).
    pub k_a: Axes,
    /// Virtual damping K_V, N·s/m (≥ 0).
    pub k_v: Axes,
    /// Virtual spring K_S, N/m (≥ 0; default 0: Eq. 2.29 exactly).
    #[serde(default = "zero_axes")]
    pub k_s: Axes,
    /// |p_f| limit per axis, m (default none).
    #[serde(default)]
    pub limit: Option<Axes>,
}

/// `kind = "admittance"` ([`AdmittanceConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct AdmittanceKind;

impl BlockKind for AdmittanceKind {
    type Family = ForceLawFamily;
    const KIND: &'static str = "admittance";
    type Config = AdmittanceConfig;
    fn build(
        c: &AdmittanceConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        let law = Admittance::new(AdmittanceParams {
            k_a: v3(c.k_a.vector()),
            k_v: v3(c.k_v.vector()),
            k_s: v3(c.k_s.vector()),
            limit: limit_of(c.limit),
        })
        .map_err(ctx.block(key))?;
        Ok(Built::new(law))
    }
}

/// Keys of `kind = "impedance"`: Eq. (2.22)-(2.23) `K_M p̈_f + K_D ṗ_f + K_P p_f = −f`; the
/// steady force against a wall of stiffness k_s is `k_s K_P d0 / (K_P + k_s)`; f_d is not
/// used.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceConfig {
    /// Desired inertia K_M, kg (> 0).
    pub k_m: Axes,
    /// Desired damping K_D, N·s/m (≥ 0).
    pub k_d: Axes,
    /// Desired stiffness K_P, N/m (> 0).
    pub k_p: Axes,
    /// |p_f| limit per axis, m (default none).
    #[serde(default)]
    pub limit: Option<Axes>,
}

/// `kind = "impedance"` ([`ImpedanceConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct ImpedanceKind;

impl BlockKind for ImpedanceKind {
    type Family = ForceLawFamily;
    const KIND: &'static str = "impedance";
    type Config = ImpedanceConfig;
    fn build(
        c: &ImpedanceConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        let law = Impedance::new(ImpedanceParams {
            k_m: v3(c.k_m.vector()),
            k_d: v3(c.k_d.vector()),
            k_p: v3(c.k_p.vector()),
            limit: limit_of(c.limit),
        })
        .map_err(ctx.block(key))?;
        Ok(Built::new(law))
    }
}

/// Keys of `kind = "hybrid"`: hybrid position/force selection, Eq. (2.24): the inner law
/// acts on the axes with `selection = true`; the others are position-controlled (p_f = 0).
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HybridConfig {
    /// Force-controlled axes of W (true: force-controlled).
    pub selection: [bool; 3],
    /// The inner force law (an inline table with its own `kind`: any registered force law
    /// but another hybrid).
    pub inner: ForceLawConfig,
}

/// `kind = "hybrid"` ([`HybridConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct HybridKind;

impl BlockKind for HybridKind {
    type Family = ForceLawFamily;
    const KIND: &'static str = "hybrid";
    type Config = HybridConfig;
    fn build(
        c: &HybridConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        if c.inner.kind() == Self::KIND {
            return Err(ctx.invalid(
                &format!("{key}.inner.kind"),
                "a hybrid law cannot wrap another hybrid law",
            ));
        }
        let inner = c.inner.build(ctx, &format!("{key}.inner"))?.block;
        let law = Hybrid::new(c.selection, inner).map_err(ctx.block(key))?;
        Ok(Built::new(law))
    }
}
