//! A user's own block kinds for `mm`: a force law (`leaky_integral`) and a resolver
//! (`reach_band`), registered into a registry with the shipped kinds ([`registry`]); the
//! binary `my-mm-sim` is the whole `mm-sim` tool for scenario files that name them.

use mm_sim::blocks::{BuildCtx, ModelCtx};
use mm_sim::mm_core::na::Vector3;
use mm_sim::mm_core::{ForceLaw, Measurement, MmError, RedundancyResolver, Reference, Split};
use mm_sim::mm_redundancy::{Band, BaseReference, PlanarAnalyticResolver};
use mm_sim::registry::{
    BlockKind, Built, ForceLawFamily, Registry, ResolverDeclared, ResolverFamily,
};
use mm_sim::scenario::ScenarioError;
use serde::Deserialize;

/// `my-mm-sim kinds TABLE`: the registered kinds of a block table, one per line (a
/// subcommand of the program's own beside the shipped ones).
pub fn kinds_command() -> mm_cli::Subcommand {
    mm_cli::Subcommand {
        command: mm_cli::clap::Command::new("kinds")
            .about("List the registered kinds of a block table (e.g. controller.force_law)")
            .arg(mm_cli::clap::Arg::new("table").required(true)),
        run: |args, registry| {
            let table = args
                .get_one::<String>("table")
                .map(String::as_str)
                .unwrap_or_default();
            let kinds = registry.kinds_of(table).ok_or_else(|| {
                mm_cli::CliError::new(format!("{table}: no block table of that name"))
            })?;
            for k in kinds {
                println!("{k}");
            }
            Ok(())
        },
    }
}

/// The shipped kinds and this crate's two.
pub fn registry() -> Registry {
    let mut r = Registry::builtin();
    r.add::<LeakyIntegralKind>().add::<ReachBandKind>();
    r
}

/// `ṗ_f = k_i (f_d − f − K_S p_f)` per axis of W, integrated per control step (explicit
/// Euler): at rest `K_S p_f = f_d − f`, so against a wall of stiffness k_w whose surface
/// the reference penetrates by d0 the steady force is `k_w (K_S d0 + f_d) / (K_S + k_w)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LeakyIntegral {
    k_i: f64,
    k_s: f64,
    p_f: Vector3<f64>,
}

impl LeakyIntegral {
    /// The law with integral gain `k_i` (m/(N·s), > 0) and virtual spring `k_s` (N/m, ≥ 0).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] naming the gain out of range.
    pub fn new(k_i: f64, k_s: f64) -> Result<Self, MmError> {
        if !(k_i.is_finite() && k_i > 0.0) {
            return Err(MmError::InvalidParameter {
                name: "k_i",
                value: k_i,
                reason: "must be finite and > 0",
            });
        }
        if !(k_s.is_finite() && k_s >= 0.0) {
            return Err(MmError::InvalidParameter {
                name: "k_s",
                value: k_s,
                reason: "must be finite and >= 0",
            });
        }
        Ok(Self {
            k_i,
            k_s,
            p_f: Vector3::zeros(),
        })
    }
}

impl ForceLaw for LeakyIntegral {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        self.p_f += (f_desired - f_measured - self.p_f * self.k_s) * (self.k_i * dt);
        *p_f = self.p_f;
        Ok(())
    }
    fn reset(&mut self) {
        self.p_f = Vector3::zeros();
    }
}

/// The keys of `kind = "leaky_integral"`.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LeakyIntegralConfig {
    /// Integral gain, m/(N·s).
    pub k_i: f64,
    /// Virtual spring K_S, N/m (default 0: a pure integrator, steady force f_d).
    #[serde(default)]
    pub k_s: f64,
}

/// `kind = "leaky_integral"` in `[controller.force_law]`.
#[derive(Debug, Clone, Copy)]
pub struct LeakyIntegralKind;

impl BlockKind for LeakyIntegralKind {
    type Family = ForceLawFamily;
    const KIND: &'static str = "leaky_integral";
    type Config = LeakyIntegralConfig;
    fn build(
        c: &LeakyIntegralConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ForceLawFamily>, ScenarioError> {
        let law = LeakyIntegral::new(c.k_i, c.k_s).map_err(ctx.block(key))?;
        Ok(Built::new(law))
    }
}

/// The thesis' planar split (Eq. 4.7) with a reach band of the user's choosing: ρ stays in
/// `[rho_min, rho_max]` (m) and the base moves only when the reference leaves it.
#[derive(Debug)]
pub struct ReachBand {
    inner: PlanarAnalyticResolver,
}

impl RedundancyResolver for ReachBand {
    fn resolve(
        &mut self,
        t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        self.inner.resolve(t, dt, reference, measurement, split)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

/// The keys of `kind = "reach_band"`.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReachBandConfig {
    /// Lower reach limit ρ_min, m.
    pub rho_min: f64,
    /// Half-width Δ of the band about the manipulability optimum, m.
    pub delta: f64,
}

/// `kind = "reach_band"` in `[controller.resolver]` (planar model only).
#[derive(Debug, Clone, Copy)]
pub struct ReachBandKind;

impl BlockKind for ReachBandKind {
    type Family = ResolverFamily;
    const KIND: &'static str = "reach_band";
    type Config = ReachBandConfig;
    fn declare(c: &ReachBandConfig) -> ResolverDeclared {
        // The model's ρ map is built with these limits.
        ResolverDeclared::rho(Some(c.rho_min), Some(c.delta), None)
    }
    fn build(
        _: &ReachBandConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ResolverFamily>, ScenarioError> {
        let ModelCtx::Planar { map, .. } = ctx.model else {
            return Err(ctx.invalid(&format!("{key}.kind"), "needs model = \"planar3\""));
        };
        Ok(Built::new(ReachBand {
            inner: PlanarAnalyticResolver::new(
                *map,
                BaseReference::LastPlanned,
                Band::Manipulability,
            ),
        }))
    }
}
