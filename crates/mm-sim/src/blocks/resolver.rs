//! `[controller.resolver]`: every redundancy resolver of `mm_redundancy` (thesis §2.1.2,
//! §4.1, §4.4, Listing 5.1).
//!
//! * ρ-level (position) resolvers on the thesis' ρ maps: `analytic`, `smooth`, `qp`;
//! * joint-space resolvers, integrated to a split by closed-loop IK
//!   ([`IntegratingResolver`]): `weighted_pinv` (Eq. 2.5-2.6, damped least squares with
//!   `damping > 0`), `projected_gradient` (Eq. 2.7-2.9), `reduced_gradient` (Eq. 2.10),
//!   `acceleration` (Eq. 2.11-2.13), `velocity_qp` (weighted QP with joint velocity and
//!   acceleration limits; `backend = "clarabel" | "active_set"`);
//! * `bypass` (§4.4): the base follows its own trajectory (`base`), the top-level
//!   `[trajectory]` is the arm target in the arm frame.
//!
//! One [`BlockKind`] per `kind`, registered in [`register`].
#![allow(non_snake_case)]

use super::model::ModelCtx;
use super::BuildCtx;
use crate::config::TrajectoryConfig;
use crate::error::ScenarioError;
use crate::registry::{BlockConfig, BlockKind, Built, Registry, ResolverDeclared, ResolverFamily};
use mm_core::na::{Matrix2, Vector2, Vector3};
use mm_core::{Kinematics, MmError, RedundancyResolver};
use mm_redundancy::{
    Band, BaseMotion, BaseReference, Bypass, ConfigurationSplit, HeadingPolicy,
    IntegratingAccelerationResolver, IntegratingResolver, JointRange, Manipulability,
    ManipulabilityOptimum, ObjectiveSet, ObstacleClearance, PanCentring, PlanarAnalyticResolver,
    PlanarQpResolver, PlanarSmoothHandover, ProjectedAcceleration, ProjectedGradient, QpBackend,
    Quadratic, ReachCentring, ReducedGradient, RhoConstraint, RhoObjective, SmoothHandover,
    SpatialAnalyticResolver, SpatialQpResolver, TaskRows, TreeSplit, VelocityQp, VelocityQpConfig,
    WeightedPseudoInverse,
};
use serde::Deserialize;

/// How the spatial resolvers choose the base heading θ (`heading` key).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum HeadingConfig {
    /// θ fixed at this angle, rad (`heading = 0.0` is the thesis' Definition 6).
    Angle(f64),
    /// `"initial"`: θ fixed at its initial value (default); `"free"`: minimal base motion
    /// keeps the current heading.
    Named(HeadingName),
}

/// Named heading policies.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum HeadingName {
    /// θ fixed at its initial value.
    Initial,
    /// θ left free.
    Free,
}

impl Default for HeadingConfig {
    fn default() -> Self {
        HeadingConfig::Named(HeadingName::Initial)
    }
}

/// One term of the ρ-level QP objective (`objectives = [{ kind = …, weight = … }]`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum RhoObjectiveConfig {
    /// `w ‖p_WB − p̄_WB‖²`, minimal base motion (Eq. 4.2 / 4.7): the thesis' objective.
    BaseMotion {
        /// Weight, 1/m² (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
    /// `w (ρ1 − ρ_opt)²`: distance to the manipulability optimum (Eq. 4.5-4.6).
    ManipulabilityOptimum {
        /// Weight, 1/m² (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
    /// Maximise the manipulability measure of Eq. (4.3) itself as a function of the reach
    /// (a local convex model at each call: one sequential-QP step).
    ManipulabilityMeasure {
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
    /// `w (ρ1 − (ρ_min + ρ_max)/2)²`: centring of the reach (Eq. 3.6 / 3.17).
    ReachCentring {
        /// Weight, 1/m² (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
    /// Spatial only: joint-range centring of the pan joint q1 = ρ2 about `center` (rad).
    PanCentring {
        /// Weight, 1/m² (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Centre of the pan joint's range relative to the heading, rad (default 0).
        #[serde(default)]
        center: f64,
    },
    /// `w (½ xᵀ H x + cᵀ x)` in the QP variables (planar `x = [ρ]`: `h = [[h00, 0], [0, 0]]`).
    Quadratic {
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Symmetric PSD Hessian, row-major 2 × 2.
        h: [[f64; 2]; 2],
        /// Linear term.
        #[serde(default)]
        c: [f64; 2],
    },
}

impl RhoObjectiveConfig {
    fn build(&self) -> Box<dyn RhoObjective> {
        match *self {
            RhoObjectiveConfig::BaseMotion { weight } => Box::new(BaseMotion { weight }),
            RhoObjectiveConfig::ManipulabilityOptimum { weight } => {
                Box::new(ManipulabilityOptimum { weight })
            }
            RhoObjectiveConfig::ReachCentring { weight } => Box::new(ReachCentring { weight }),
            RhoObjectiveConfig::ManipulabilityMeasure { weight } => {
                Box::new(mm_redundancy::ManipulabilityMeasure { weight })
            }
            RhoObjectiveConfig::PanCentring { weight, center } => {
                Box::new(PanCentring { weight, center })
            }
            RhoObjectiveConfig::Quadratic { weight, h, c } => Box::new(Quadratic {
                weight,
                h: Matrix2::new(h[0][0], h[0][1], h[1][0], h[1][1]),
                c: Vector2::new(c[0], c[1]),
            }),
        }
    }
}

/// A linear constraint `lo ≤ aᵀ x ≤ hi` on the QP variables (planar `x = [ρ]`, m; spatial
/// `x = (r_x, r_y)`, the horizontal arm reach vector in W, m).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RhoConstraintConfig {
    /// Row a (planar: only `a[0]`).
    pub a: [f64; 2],
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// A secondary objective of the joint-space resolvers (to maximise; thesis §2.1.2).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum JointObjectiveConfig {
    /// Yoshikawa manipulability `sqrt(det(J Jᵀ))` of the task Jacobian.
    Manipulability {
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
    /// Joint-range centring `−1/(2n) Σ ((q_i − q̄_i)/(q_iM − q_im))²`.
    JointRange {
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Lower bounds per coordinate (rad, m; default: the model's limits).
        #[serde(default)]
        lower: Option<Vec<f64>>,
        /// Upper bounds per coordinate (default: the model's limits).
        #[serde(default)]
        upper: Option<Vec<f64>>,
    },
    /// Clearance `min_o ‖p_WE − o‖` of the end-effector from obstacle points.
    ObstacleClearance {
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Obstacle points in W, m.
        obstacles: Vec<[f64; 3]>,
    },
}

/// A resolver table of a scenario: any registered kind.
pub type ResolverConfig = BlockConfig<ResolverFamily>;

/// Registers the shipped resolvers.
pub fn register(r: &mut Registry) {
    r.add::<AnalyticKind>()
        .add::<SmoothKind>()
        .add::<QpKind>()
        .add::<WeightedPinvKind>()
        .add::<ProjectedGradientKind>()
        .add::<ReducedGradientKind>()
        .add::<AccelerationKind>()
        .add::<VelocityQpKind>()
        .add::<BypassKind>();
}

/// Keys of `kind = "analytic"`: the thesis' resolver, Eq. (4.7) with its sign typo fixed:
/// ρ = clamp(x_WE − d − x̄_b, band); `band = false` uses only the workspace limits (Fig. 5.10
/// "without"); `measured_base` measures base motion from the measured base instead of the
/// last planned one.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalyticConfig {
    /// Keep ρ in the manipulability band (true, the thesis' choice) or only in the
    /// workspace limits (false; Fig. 5.10 "without").
    #[serde(default = "yes")]
    pub band: bool,
    /// Measure base motion from the measured base (true) or the last planned one (false).
    #[serde(default)]
    pub measured_base: bool,
    /// ρ_min, m (planar default 1, spatial 0.3).
    #[serde(default)]
    pub rho_min: Option<f64>,
    /// Manipulability half-band Δ, m (planar default 1.5, spatial 0.2).
    #[serde(default)]
    pub delta: Option<f64>,
    /// Distance of ρ_max inside the workspace boundary, m (default 0.01).
    #[serde(default)]
    pub margin: Option<f64>,
    /// Spatial models: the base heading (default `"initial"`).
    #[serde(default)]
    pub heading: HeadingConfig,
}

impl Default for AnalyticConfig {
    /// The thesis' choice: the band, the last planned base, the model's ρ limits.
    fn default() -> Self {
        Self {
            band: true,
            measured_base: false,
            rho_min: None,
            delta: None,
            margin: None,
            heading: HeadingConfig::default(),
        }
    }
}

/// Keys of `kind = "smooth"`: smooth base/arm handover (beyond the thesis, §7.1): within
/// `width` of a band edge the base takes over gradually; `v_eps` is the speed scale of the
/// outward/inward blend.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SmoothConfig {
    /// Keep ρ1 in the manipulability band (default true).
    #[serde(default = "yes")]
    pub band: bool,
    /// Handover zone inside each band edge, m (default 0.05).
    #[serde(default = "default_width")]
    pub width: f64,
    /// Speed scale of the outward/inward blend, m/s (default 0.01).
    #[serde(default = "default_v_eps")]
    pub v_eps: f64,
    /// ρ_min, m.
    #[serde(default)]
    pub rho_min: Option<f64>,
    /// Manipulability half-band Δ, m.
    #[serde(default)]
    pub delta: Option<f64>,
    /// Distance of ρ_max inside the workspace boundary, m.
    #[serde(default)]
    pub margin: Option<f64>,
    /// Spatial models: the base heading (default `"initial"`).
    #[serde(default)]
    pub heading: HeadingConfig,
}

impl Default for SmoothConfig {
    /// The band, a 0.05 m zone, 0.01 m/s, the model's ρ limits.
    fn default() -> Self {
        Self {
            band: true,
            width: default_width(),
            v_eps: default_v_eps(),
            rho_min: None,
            delta: None,
            margin: None,
            heading: HeadingConfig::default(),
        }
    }
}

/// Keys of `kind = "qp"`: Listing 5.1, the split as a QP on ρ (planar) or the horizontal
/// reach vector r (spatial) with weighted objectives and constraints, solved exactly; with
/// only `base_motion` it equals `analytic`.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct QpConfig {
    /// Keep ρ in the manipulability band (default true).
    #[serde(default = "yes")]
    pub band: bool,
    /// Measure base motion from the measured base (default false: last planned).
    #[serde(default)]
    pub measured_base: bool,
    /// The weighted objective terms (default: `[{ kind = "base_motion" }]`, Listing 5.1).
    #[serde(default = "default_rho_objectives")]
    pub objectives: Vec<RhoObjectiveConfig>,
    /// Extra linear constraints (default none).
    #[serde(default)]
    pub constraints: Vec<RhoConstraintConfig>,
    /// ρ_min, m.
    #[serde(default)]
    pub rho_min: Option<f64>,
    /// Manipulability half-band Δ, m.
    #[serde(default)]
    pub delta: Option<f64>,
    /// Distance of ρ_max inside the workspace boundary, m.
    #[serde(default)]
    pub margin: Option<f64>,
    /// Spatial models: the base heading (default `"initial"`).
    #[serde(default)]
    pub heading: HeadingConfig,
}

/// Keys of `kind = "weighted_pinv"`: weighted pseudo-inverse, Eq. (2.5)-(2.6) (`damping > 0`:
/// damped least squares), integrated by closed-loop IK.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WeightedPinvConfig {
    /// CLIK gain K, 1/s (default 10).
    #[serde(default = "default_clik")]
    pub gain: f64,
    /// Joint weights W per coordinate (default all 1).
    #[serde(default)]
    pub weights: Option<Vec<f64>>,
    /// Damping λ of the least squares (default 0: the exact weighted pseudo-inverse).
    #[serde(default)]
    pub damping: f64,
}

/// Keys of `kind = "projected_gradient"`: gradient projection on the null space,
/// Eq. (2.7)-(2.9), integrated by closed-loop IK.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProjectedGradientConfig {
    /// CLIK gain, 1/s (default 10).
    #[serde(default = "default_clik")]
    pub gain: f64,
    /// Joint weights (default all 1).
    #[serde(default)]
    pub weights: Option<Vec<f64>>,
    /// Damping (default 0).
    #[serde(default)]
    pub damping: f64,
    /// Secondary objectives (default: manipulability).
    #[serde(default = "default_joint_objectives")]
    pub objectives: Vec<JointObjectiveConfig>,
    /// Gradient gain k0 ≥ 0 (default 1).
    #[serde(default = "one")]
    pub k0: f64,
}

/// Keys of `kind = "reduced_gradient"`: reduced gradient, Eq. (2.10) (its sign typo fixed),
/// integrated by closed-loop IK.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReducedGradientConfig {
    /// CLIK gain, 1/s (default 10).
    #[serde(default = "default_clik")]
    pub gain: f64,
    /// The "arm" coordinates forming the non-singular task minor (default: the arm's
    /// first joints, one per task row).
    #[serde(default)]
    pub arm: Option<Vec<usize>>,
    /// Secondary objectives (default: manipulability).
    #[serde(default = "default_joint_objectives")]
    pub objectives: Vec<JointObjectiveConfig>,
    /// Gradient gain k0 ≥ 0 (default 1).
    #[serde(default = "one")]
    pub k0: f64,
}

/// Keys of `kind = "acceleration"`: acceleration-level resolution, Eq. (2.11)-(2.13)
/// (null-space term projected), integrated by second-order closed-loop IK
/// `ẍ = p̈_d + k_d (ṗ_d − ṗ) + k_p (p_d − p)`; the split carries accelerations.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AccelerationConfig {
    /// CLIK stiffness K_P, 1/s² (default 100).
    #[serde(default = "default_acc_kp")]
    pub k_p: f64,
    /// CLIK damping K_D, 1/s (default 20).
    #[serde(default = "default_acc_kd")]
    pub k_d: f64,
    /// Joint weights (default all 1).
    #[serde(default)]
    pub weights: Option<Vec<f64>>,
    /// Damping of the least squares (default 0).
    #[serde(default)]
    pub damping: f64,
    /// Secondary objectives (default: manipulability).
    #[serde(default = "default_joint_objectives")]
    pub objectives: Vec<JointObjectiveConfig>,
    /// Gradient gain k0 ≥ 0 (default 1).
    #[serde(default = "one")]
    pub k0: f64,
    /// Null-space velocity damping K_D of Eq. 2.13, 1/s (default 1).
    #[serde(default = "one")]
    pub null_damping: f64,
}

/// Keys of `kind = "velocity_qp"`: velocity-level QP with joint velocity and acceleration
/// limits, integrated by closed-loop IK.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocityQpKeys {
    /// CLIK gain, 1/s (default 10).
    #[serde(default = "default_clik")]
    pub gain: f64,
    /// `"clarabel"` (default) or `"active_set"` (allocation-free).
    #[serde(default)]
    pub backend: BackendName,
    /// Task weight (default 1e4).
    #[serde(default = "default_task_weight")]
    pub task_weight: f64,
    /// Joint regularisation weights (default all 1).
    #[serde(default)]
    pub joint_weights: Option<Vec<f64>>,
    /// Joint velocity limits, rad/s or m/s (default: the model's, else 10).
    #[serde(default)]
    pub velocity_limits: Option<Vec<f64>>,
    /// Joint acceleration limits, rad/s² or m/s² (default 100).
    #[serde(default)]
    pub acceleration_limits: Option<Vec<f64>>,
    /// Gradient gain k0 ≥ 0 on the objectives (default 0).
    #[serde(default)]
    pub k0: f64,
    /// Secondary objectives (default none).
    #[serde(default)]
    pub objectives: Vec<JointObjectiveConfig>,
}

/// Keys of `kind = "bypass"`: resolver bypass (§4.4): the base follows `base`, the top-level
/// `[trajectory]` is the arm target p_AE in the arm frame; the EE reference recorded is their
/// composition `p_WA(base) + R_z(θ) p_AE`.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BypassConfig {
    /// The base pose reference (x_b, y_b, θ as the trajectory's x, y, z; m, m, rad).
    pub base: TrajectoryConfig,
}

/// QP backends (`backend` key).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum BackendName {
    /// clarabel (interior point; allocates per call).
    #[default]
    Clarabel,
    /// The allocation-free active-set box-QP solver.
    ActiveSet,
}

fn yes() -> bool {
    true
}
fn one() -> f64 {
    1.0
}
fn default_width() -> f64 {
    0.05
}
fn default_v_eps() -> f64 {
    0.01
}
fn default_clik() -> f64 {
    10.0
}
fn default_acc_kp() -> f64 {
    100.0
}
fn default_acc_kd() -> f64 {
    20.0
}
fn default_task_weight() -> f64 {
    1e4
}
fn default_rho_objectives() -> Vec<RhoObjectiveConfig> {
    vec![RhoObjectiveConfig::BaseMotion { weight: 1.0 }]
}
fn default_joint_objectives() -> Vec<JointObjectiveConfig> {
    vec![JointObjectiveConfig::Manipulability { weight: 1.0 }]
}

fn band_of(b: bool) -> Band {
    if b {
        Band::Manipulability
    } else {
        Band::WorkspaceLimits
    }
}

fn base_ref_of(measured: bool) -> BaseReference {
    if measured {
        BaseReference::Measured
    } else {
        BaseReference::LastPlanned
    }
}

/// A shipped resolver, boxed.
type BoxedResolver = Box<dyn RedundancyResolver + Send>;

/// The base heading policy of `h` (checked: finite, and only on models with a heading).
fn heading_of(
    ctx: &BuildCtx<'_>,
    key: &str,
    h: HeadingConfig,
) -> Result<HeadingPolicy, ScenarioError> {
    if let HeadingConfig::Angle(a) = h {
        if !a.is_finite() {
            return Err(ctx.invalid(&format!("{key}.heading"), "must be finite"));
        }
    }
    if matches!(ctx.model, ModelCtx::Planar { .. })
        && h != HeadingConfig::Named(HeadingName::Initial)
    {
        return Err(ctx.invalid(&format!("{key}.heading"), "the planar model has no heading"));
    }
    Ok(match h {
        HeadingConfig::Angle(a) => HeadingPolicy::Fixed(a),
        HeadingConfig::Named(HeadingName::Initial) => {
            HeadingPolicy::Fixed(ctx.model.heading_of(&ctx.initial.q))
        }
        HeadingConfig::Named(HeadingName::Free) => HeadingPolicy::Free,
    })
}

/// `kind = "analytic"` ([`AnalyticConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct AnalyticKind;

impl BlockKind for AnalyticKind {
    type Family = ResolverFamily;
    const KIND: &'static str = "analytic";
    type Config = AnalyticConfig;
    fn declare(c: &AnalyticConfig) -> ResolverDeclared {
        ResolverDeclared::rho(c.rho_min, c.delta, c.margin)
    }
    fn build(
        c: &AnalyticConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ResolverFamily>, ScenarioError> {
        let heading = heading_of(ctx, key, c.heading)?;
        let base = base_ref_of(c.measured_base);
        let band = band_of(c.band);
        Ok(Built::boxed(match ctx.model {
            ModelCtx::Planar { map, .. } => {
                Box::new(PlanarAnalyticResolver::new(*map, base, band)) as BoxedResolver
            }
            ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => Box::new(
                SpatialAnalyticResolver::new(*map, base, heading, band).map_err(ctx.block(key))?,
            ),
        }))
    }
}

/// `kind = "smooth"` ([`SmoothConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct SmoothKind;

impl BlockKind for SmoothKind {
    type Family = ResolverFamily;
    const KIND: &'static str = "smooth";
    type Config = SmoothConfig;
    fn declare(c: &SmoothConfig) -> ResolverDeclared {
        ResolverDeclared::rho(c.rho_min, c.delta, c.margin)
    }
    fn build(
        c: &SmoothConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ResolverFamily>, ScenarioError> {
        let heading = heading_of(ctx, key, c.heading)?;
        let err = ctx.block(key);
        let band = band_of(c.band);
        Ok(Built::boxed(match ctx.model {
            ModelCtx::Planar { map, .. } => {
                Box::new(PlanarSmoothHandover::new(*map, band, c.width, c.v_eps).map_err(err)?)
                    as BoxedResolver
            }
            ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => {
                Box::new(SmoothHandover::new(*map, heading, band, c.width, c.v_eps).map_err(err)?)
            }
        }))
    }
}

/// `kind = "qp"` ([`QpConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct QpKind;

impl BlockKind for QpKind {
    type Family = ResolverFamily;
    const KIND: &'static str = "qp";
    type Config = QpConfig;
    fn declare(c: &QpConfig) -> ResolverDeclared {
        ResolverDeclared::rho(c.rho_min, c.delta, c.margin)
    }
    fn build(
        c: &QpConfig,
        ctx: &BuildCtx<'_>,
        key: &str,
    ) -> Result<Built<ResolverFamily>, ScenarioError> {
        let heading = heading_of(ctx, key, c.heading)?;
        let err = ctx.block(key);
        if c.objectives.is_empty() {
            return Err(ctx.invalid(&format!("{key}.objectives"), "needs at least one objective"));
        }
        let objs: Vec<Box<dyn RhoObjective>> = c.objectives.iter().map(|o| o.build()).collect();
        let cons: Vec<RhoConstraint> = c
            .constraints
            .iter()
            .map(|c| RhoConstraint {
                a: Vector2::new(c.a[0], c.a[1]),
                lo: c.lo,
                hi: c.hi,
            })
            .collect();
        let base = base_ref_of(c.measured_base);
        let band = band_of(c.band);
        Ok(Built::boxed(match ctx.model {
            ModelCtx::Planar { map, .. } => {
                Box::new(PlanarQpResolver::new(*map, base, band, objs, &cons).map_err(err)?)
                    as BoxedResolver
            }
            ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => Box::new(
                SpatialQpResolver::new(*map, base, heading, band, objs, &cons).map_err(err)?,
            ),
        }))
    }
}

/// `kind = "bypass"` ([`BypassConfig`]).
#[derive(Debug, Clone, Copy)]
pub struct BypassKind;

impl BlockKind for BypassKind {
    type Family = ResolverFamily;
    const KIND: &'static str = "bypass";
    type Config = BypassConfig;
    fn declare(c: &BypassConfig) -> ResolverDeclared {
        ResolverDeclared::bypass(c.base.clone())
    }
    fn build(
        _: &BypassConfig,
        _: &BuildCtx<'_>,
        _: &str,
    ) -> Result<Built<ResolverFamily>, ScenarioError> {
        Ok(Built::new(Bypass))
    }
}

/// The joint-space kinds, for their common construction ([`joint_space`]).
#[derive(Clone, Copy)]
enum JointSpace<'a> {
    WeightedPinv(&'a WeightedPinvConfig),
    ProjectedGradient(&'a ProjectedGradientConfig),
    ReducedGradient(&'a ReducedGradientConfig),
    Acceleration(&'a AccelerationConfig),
    VelocityQp(&'a VelocityQpKeys),
}

macro_rules! joint_space_kind {
    ($(#[$doc:meta])* $kind:ident, $name:literal, $config:ty, $variant:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy)]
        pub struct $kind;

        impl BlockKind for $kind {
            type Family = ResolverFamily;
            const KIND: &'static str = $name;
            type Config = $config;
            fn build(
                c: &$config,
                ctx: &BuildCtx<'_>,
                key: &str,
            ) -> Result<Built<ResolverFamily>, ScenarioError> {
                Ok(Built::boxed(joint_space_on_model(ctx, key, JointSpace::$variant(c))?))
            }
        }
    };
}

joint_space_kind!(
    /// `kind = "weighted_pinv"` ([`WeightedPinvConfig`]).
    WeightedPinvKind, "weighted_pinv", WeightedPinvConfig, WeightedPinv
);
joint_space_kind!(
    /// `kind = "projected_gradient"` ([`ProjectedGradientConfig`]).
    ProjectedGradientKind, "projected_gradient", ProjectedGradientConfig, ProjectedGradient
);
joint_space_kind!(
    /// `kind = "reduced_gradient"` ([`ReducedGradientConfig`]).
    ReducedGradientKind, "reduced_gradient", ReducedGradientConfig, ReducedGradient
);
joint_space_kind!(
    /// `kind = "acceleration"` ([`AccelerationConfig`]).
    AccelerationKind, "acceleration", AccelerationConfig, Acceleration
);
joint_space_kind!(
    /// `kind = "velocity_qp"` ([`VelocityQpKeys`]).
    VelocityQpKind, "velocity_qp", VelocityQpKeys, VelocityQp
);

/// A joint-space resolver on the scenario's model, integrated to a split by CLIK.
fn joint_space_on_model(
    ctx: &BuildCtx<'_>,
    key: &str,
    which: JointSpace<'_>,
) -> Result<Box<dyn RedundancyResolver + Send>, ScenarioError> {
    match ctx.model {
        ModelCtx::Planar { model, map, .. } => {
            joint_space(ctx, key, which, *model, *map, &[0, 1], &[0, 1])
        }
        ModelCtx::Spatial { model, map, .. } => {
            joint_space(ctx, key, which, *model, *map, &[0, 1, 2], &[0, 1, 2])
        }
        ModelCtx::Tree { kin, map, .. } => {
            let split = TreeSplit::new((**kin).clone(), *map).map_err(ctx.block(key))?;
            // The arm's first three joints form the reduced-gradient minor.
            let base = ctx.model.base().as_array();
            let arm: Vec<usize> = (0..ctx.model.nv())
                .filter(|i| !base.contains(&Some(*i)))
                .take(3)
                .collect();
            joint_space(ctx, key, which, (**kin).clone(), split, &[0, 1, 2], &arm)
        }
    }
}

/// A joint-space resolver on the world-frame model `kin` with the split map `split`;
/// `rows`: the EE position rows of the task, `arm`: the default reduced-gradient minor.
fn joint_space<K, M>(
    ctx: &BuildCtx<'_>,
    key: &str,
    which: JointSpace<'_>,
    kin: K,
    split: M,
    rows: &[usize],
    arm: &[usize],
) -> Result<Box<dyn RedundancyResolver + Send>, ScenarioError>
where
    K: Kinematics + Clone + std::fmt::Debug + Send + 'static,
    M: ConfigurationSplit + Send + 'static,
{
    let err = ctx.block(key);
    let n = kin.nv();
    let task = TaskRows::new(rows).map_err(&err)?;
    let ones = vec![1.0; n];
    let per =
        |name: &str, v: &Option<Vec<f64>>, default: &[f64]| -> Result<Vec<f64>, ScenarioError> {
            match v {
                Some(v) => {
                    ctx.per_coordinate(&format!("{key}.{name}"), v)?;
                    Ok(v.clone())
                }
                None => Ok(default.to_vec()),
            }
        };
    fn wrap<R, M>(r: R, split: M, gain: f64) -> Result<Box<dyn RedundancyResolver + Send>, MmError>
    where
        R: mm_redundancy::VelocityResolver + Send + 'static,
        M: ConfigurationSplit + Send + 'static,
    {
        Ok(Box::new(IntegratingResolver::new(r, split, gain)?))
    }
    match which {
        JointSpace::WeightedPinv(c) => {
            let w = per("weights", &c.weights, &ones)?;
            let r = WeightedPseudoInverse::new(kin, task, &w, c.damping).map_err(&err)?;
            wrap(r, split, c.gain).map_err(&err)
        }
        JointSpace::ProjectedGradient(c) => {
            let w = per("weights", &c.weights, &ones)?;
            let set = joint_objectives(ctx, key, &kin, &c.objectives)?;
            let r = ProjectedGradient::new(kin, task, &w, c.damping, set, c.k0).map_err(&err)?;
            wrap(r, split, c.gain).map_err(&err)
        }
        JointSpace::ReducedGradient(c) => {
            let a = c.arm.clone().unwrap_or_else(|| arm.to_vec());
            if let Some(i) = a.iter().position(|&j| j >= n) {
                return Err(ctx.invalid(
                    &format!("{key}.arm[{i}]"),
                    format!("coordinate {} out of range (nv = {n})", a[i]),
                ));
            }
            let set = joint_objectives(ctx, key, &kin, &c.objectives)?;
            let r = ReducedGradient::new(kin, task, &a, set, c.k0).map_err(&err)?;
            wrap(r, split, c.gain).map_err(&err)
        }
        JointSpace::VelocityQp(c) => {
            let lim = ctx.model.limits();
            let v_default: Vec<f64> = lim
                .v_max
                .iter()
                .map(|v| if v.is_finite() { *v } else { 10.0 })
                .collect();
            let cfg = VelocityQpConfig {
                task_weight: c.task_weight,
                joint_weights: per("joint_weights", &c.joint_weights, &ones)?,
                velocity_limits: per("velocity_limits", &c.velocity_limits, &v_default)?,
                acceleration_limits: per(
                    "acceleration_limits",
                    &c.acceleration_limits,
                    &vec![100.0; n],
                )?,
                dt: ctx.control_dt,
                k0: c.k0,
                backend: match c.backend {
                    BackendName::Clarabel => QpBackend::Clarabel,
                    BackendName::ActiveSet => QpBackend::ActiveSet,
                },
            };
            let set = joint_objectives(ctx, key, &kin, &c.objectives)?;
            let r = VelocityQp::new(kin, task, cfg, set).map_err(&err)?;
            wrap(r, split, c.gain).map_err(&err)
        }
        JointSpace::Acceleration(c) => {
            let w = per("weights", &c.weights, &ones)?;
            let set = joint_objectives(ctx, key, &kin, &c.objectives)?;
            let r = ProjectedAcceleration::new(kin, task, &w, c.damping, set, c.k0, c.null_damping)
                .map_err(&err)?;
            Ok(Box::new(
                IntegratingAccelerationResolver::new(r, split, c.k_p, c.k_d).map_err(&err)?,
            ))
        }
    }
}

/// The objective set of a joint-space resolver on `kin`.
fn joint_objectives<K>(
    ctx: &BuildCtx<'_>,
    table: &str,
    kin: &K,
    objectives: &[JointObjectiveConfig],
) -> Result<ObjectiveSet, ScenarioError>
where
    K: Kinematics + Clone + std::fmt::Debug + Send + 'static,
{
    let n = kin.nv();
    let mut set = ObjectiveSet::new(n);
    for (i, o) in objectives.iter().enumerate() {
        let key = format!("{table}.objectives[{i}]");
        let err = ctx.block(&key);
        set = match o {
            JointObjectiveConfig::Manipulability { weight } => {
                set.with(*weight, Manipulability::new(n)).map_err(&err)?
            }
            JointObjectiveConfig::JointRange {
                weight,
                lower,
                upper,
            } => {
                let lim = ctx.model.limits();
                let lo = match lower {
                    Some(v) => {
                        ctx.per_coordinate(&format!("{key}.lower"), v)?;
                        v.clone()
                    }
                    None => lim.q_lo.clone(),
                };
                let hi = match upper {
                    Some(v) => {
                        ctx.per_coordinate(&format!("{key}.upper"), v)?;
                        v.clone()
                    }
                    None => lim.q_hi.clone(),
                };
                set.with(*weight, JointRange::new(&lo, &hi).map_err(&err)?)
                    .map_err(&err)?
            }
            JointObjectiveConfig::ObstacleClearance { weight, obstacles } => {
                let pts: Vec<Vector3<f64>> = obstacles.iter().map(|p| super::v3(*p)).collect();
                set.with(
                    *weight,
                    ObstacleClearance::new(kin.clone(), &pts).map_err(&err)?,
                )
                .map_err(&err)?
            }
        };
    }
    Ok(set)
}
