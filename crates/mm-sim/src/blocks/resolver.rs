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
#![allow(non_snake_case)]

use super::model::ModelCtx;
use super::BuildCtx;
use crate::scenario::{ScenarioError, TrajectoryConfig};
use mm_core::na::{Matrix2, Vector2, Vector3};
use mm_core::{Kinematics, MmError, RedundancyResolver};
use mm_kinematics::RhoLimits;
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

/// The table key of this block.
const KEY: &str = "controller.resolver";

/// How the spatial resolvers choose the base heading θ (`heading` key).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum HeadingConfig {
    /// θ fixed at this angle, rad (`heading = 0.0` is the thesis' Definition 6).
    Angle(f64),
    /// `"initial"`: θ fixed at its initial value (default); `"free"`: minimal base motion
    /// keeps the current heading.
    Named(HeadingName),
}

/// Named heading policies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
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
#[derive(Debug, Clone, PartialEq, Deserialize)]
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

/// Redundancy resolvers (see the module docs for the kinds).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ResolverConfig {
    /// The thesis' analytic resolver, Eq. (4.7) (errata fixed).
    Analytic {
        /// Keep ρ in the manipulability band (true, the thesis' choice) or only in the
        /// workspace limits (false; Fig. 5.10 "without").
        #[serde(default = "yes")]
        band: bool,
        /// Measure base motion from the measured base (true) or the last planned one (false).
        #[serde(default)]
        measured_base: bool,
        /// ρ_min, m (planar default 1, spatial 0.3).
        #[serde(default)]
        rho_min: Option<f64>,
        /// Manipulability half-band Δ, m (planar default 1.5, spatial 0.2).
        #[serde(default)]
        delta: Option<f64>,
        /// Distance of ρ_max inside the workspace boundary, m (default 0.01).
        #[serde(default)]
        margin: Option<f64>,
        /// Spatial models: the base heading (default `"initial"`).
        #[serde(default)]
        heading: HeadingConfig,
    },
    /// Smooth base/arm handover (beyond the thesis, §7.1).
    Smooth {
        /// Keep ρ1 in the manipulability band (default true).
        #[serde(default = "yes")]
        band: bool,
        /// Handover zone inside each band edge, m (default 0.05).
        #[serde(default = "default_width")]
        width: f64,
        /// Speed scale of the outward/inward blend, m/s (default 0.01).
        #[serde(default = "default_v_eps")]
        v_eps: f64,
        /// ρ_min, m.
        #[serde(default)]
        rho_min: Option<f64>,
        /// Manipulability half-band Δ, m.
        #[serde(default)]
        delta: Option<f64>,
        /// Distance of ρ_max inside the workspace boundary, m.
        #[serde(default)]
        margin: Option<f64>,
        /// Spatial models: the base heading (default `"initial"`).
        #[serde(default)]
        heading: HeadingConfig,
    },
    /// Listing 5.1: the resolution as a QP on ρ with weighted objectives and constraints.
    Qp {
        /// Keep ρ in the manipulability band (default true).
        #[serde(default = "yes")]
        band: bool,
        /// Measure base motion from the measured base (default false: last planned).
        #[serde(default)]
        measured_base: bool,
        /// The weighted objective terms (default: `[{ kind = "base_motion" }]`, Listing 5.1).
        #[serde(default = "default_rho_objectives")]
        objectives: Vec<RhoObjectiveConfig>,
        /// Extra linear constraints (default none).
        #[serde(default)]
        constraints: Vec<RhoConstraintConfig>,
        /// ρ_min, m.
        #[serde(default)]
        rho_min: Option<f64>,
        /// Manipulability half-band Δ, m.
        #[serde(default)]
        delta: Option<f64>,
        /// Distance of ρ_max inside the workspace boundary, m.
        #[serde(default)]
        margin: Option<f64>,
        /// Spatial models: the base heading (default `"initial"`).
        #[serde(default)]
        heading: HeadingConfig,
    },
    /// Weighted pseudo-inverse / damped least squares (Eq. 2.5-2.6) + CLIK.
    WeightedPinv {
        /// CLIK gain K, 1/s (default 10).
        #[serde(default = "default_clik")]
        gain: f64,
        /// Joint weights W per coordinate (default all 1).
        #[serde(default)]
        weights: Option<Vec<f64>>,
        /// Damping λ of the least squares (default 0: the exact weighted pseudo-inverse).
        #[serde(default)]
        damping: f64,
    },
    /// Projected gradient (Eq. 2.7-2.9) + CLIK.
    ProjectedGradient {
        /// CLIK gain, 1/s (default 10).
        #[serde(default = "default_clik")]
        gain: f64,
        /// Joint weights (default all 1).
        #[serde(default)]
        weights: Option<Vec<f64>>,
        /// Damping (default 0).
        #[serde(default)]
        damping: f64,
        /// Secondary objectives (default: manipulability).
        #[serde(default = "default_joint_objectives")]
        objectives: Vec<JointObjectiveConfig>,
        /// Gradient gain k0 ≥ 0 (default 1).
        #[serde(default = "one")]
        k0: f64,
    },
    /// Reduced gradient (Eq. 2.10, sign fixed) + CLIK.
    ReducedGradient {
        /// CLIK gain, 1/s (default 10).
        #[serde(default = "default_clik")]
        gain: f64,
        /// The "arm" coordinates forming the non-singular task minor (default: the arm's
        /// first joints, one per task row).
        #[serde(default)]
        arm: Option<Vec<usize>>,
        /// Secondary objectives (default: manipulability).
        #[serde(default = "default_joint_objectives")]
        objectives: Vec<JointObjectiveConfig>,
        /// Gradient gain k0 ≥ 0 (default 1).
        #[serde(default = "one")]
        k0: f64,
    },
    /// Acceleration-level null-space resolution (Eq. 2.11-2.13) + second-order CLIK.
    Acceleration {
        /// CLIK stiffness K_P, 1/s² (default 100).
        #[serde(default = "default_acc_kp")]
        k_p: f64,
        /// CLIK damping K_D, 1/s (default 20).
        #[serde(default = "default_acc_kd")]
        k_d: f64,
        /// Joint weights (default all 1).
        #[serde(default)]
        weights: Option<Vec<f64>>,
        /// Damping of the least squares (default 0).
        #[serde(default)]
        damping: f64,
        /// Secondary objectives (default: manipulability).
        #[serde(default = "default_joint_objectives")]
        objectives: Vec<JointObjectiveConfig>,
        /// Gradient gain k0 ≥ 0 (default 1).
        #[serde(default = "one")]
        k0: f64,
        /// Null-space velocity damping K_D of Eq. 2.13, 1/s (default 1).
        #[serde(default = "one")]
        null_damping: f64,
    },
    /// Velocity-level QP with joint limits + CLIK.
    VelocityQp {
        /// CLIK gain, 1/s (default 10).
        #[serde(default = "default_clik")]
        gain: f64,
        /// `"clarabel"` (default) or `"active_set"` (allocation-free).
        #[serde(default)]
        backend: BackendName,
        /// Task weight (default 1e4).
        #[serde(default = "default_task_weight")]
        task_weight: f64,
        /// Joint regularisation weights (default all 1).
        #[serde(default)]
        joint_weights: Option<Vec<f64>>,
        /// Joint velocity limits, rad/s or m/s (default: the model's, else 10).
        #[serde(default)]
        velocity_limits: Option<Vec<f64>>,
        /// Joint acceleration limits, rad/s² or m/s² (default 100).
        #[serde(default)]
        acceleration_limits: Option<Vec<f64>>,
        /// Gradient gain k0 ≥ 0 on the objectives (default 0).
        #[serde(default)]
        k0: f64,
        /// Secondary objectives (default none).
        #[serde(default)]
        objectives: Vec<JointObjectiveConfig>,
    },
    /// Resolver bypass (§4.4): arm and base references given separately.
    Bypass {
        /// The base pose reference (x_b, y_b, θ as the trajectory's x, y, z; m, m, rad).
        base: TrajectoryConfig,
    },
}

/// QP backends (`backend` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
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

impl ResolverConfig {
    /// The ρ limits of the resolver's keys `rho_min`, `delta`, `margin`, with the model's
    /// defaults (planar: Listing 5.1's; spatial: [`RhoLimits::spatial_default`]). The
    /// joint-space resolvers and the bypass use the defaults (their ρ is only recorded).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] from [`RhoLimits::new`].
    pub fn rho_limits(&self, planar: bool) -> Result<RhoLimits, MmError> {
        let d = if planar {
            RhoLimits::thesis_planar()
        } else {
            RhoLimits::spatial_default()
        };
        let (rho_min, delta, margin) = match *self {
            ResolverConfig::Analytic {
                rho_min,
                delta,
                margin,
                ..
            }
            | ResolverConfig::Smooth {
                rho_min,
                delta,
                margin,
                ..
            }
            | ResolverConfig::Qp {
                rho_min,
                delta,
                margin,
                ..
            } => (rho_min, delta, margin),
            _ => (None, None, None),
        };
        RhoLimits::new(
            rho_min.unwrap_or(d.rho_min()),
            margin.unwrap_or(d.margin()),
            delta.unwrap_or(d.delta()),
        )
    }

    /// The base trajectory of a bypass (`None` for the resolvers that split an EE reference).
    pub fn bypass_base(&self) -> Option<&TrajectoryConfig> {
        match self {
            ResolverConfig::Bypass { base } => Some(base),
            _ => None,
        }
    }

    /// Builds the resolver.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key that was wrong.
    pub fn build(&self, ctx: &BuildCtx<'_>) -> Result<Box<dyn RedundancyResolver>, ScenarioError> {
        let err = ctx.block(KEY);
        let heading_of = |h: HeadingConfig| match h {
            HeadingConfig::Angle(a) => HeadingPolicy::Fixed(a),
            HeadingConfig::Named(HeadingName::Initial) => {
                HeadingPolicy::Fixed(ctx.model.heading_of(&ctx.scenario.initial.q))
            }
            HeadingConfig::Named(HeadingName::Free) => HeadingPolicy::Free,
        };
        if let Some(k) = self.heading() {
            if let HeadingConfig::Angle(a) = k {
                if !a.is_finite() {
                    return Err(ctx.invalid(&format!("{KEY}.heading"), "must be finite"));
                }
            }
            if matches!(ctx.model, ModelCtx::Planar { .. })
                && k != HeadingConfig::Named(HeadingName::Initial)
            {
                return Err(
                    ctx.invalid(&format!("{KEY}.heading"), "the planar model has no heading")
                );
            }
        }
        Ok(match self {
            ResolverConfig::Analytic {
                band,
                measured_base,
                heading,
                ..
            } => match ctx.model {
                ModelCtx::Planar { map, .. } => Box::new(PlanarAnalyticResolver::new(
                    *map,
                    base_ref_of(*measured_base),
                    band_of(*band),
                )),
                ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => Box::new(
                    SpatialAnalyticResolver::new(
                        *map,
                        base_ref_of(*measured_base),
                        heading_of(*heading),
                        band_of(*band),
                    )
                    .map_err(err)?,
                ),
            },
            ResolverConfig::Smooth {
                band,
                width,
                v_eps,
                heading,
                ..
            } => match ctx.model {
                ModelCtx::Planar { map, .. } => Box::new(
                    PlanarSmoothHandover::new(*map, band_of(*band), *width, *v_eps).map_err(err)?,
                ),
                ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => Box::new(
                    SmoothHandover::new(*map, heading_of(*heading), band_of(*band), *width, *v_eps)
                        .map_err(err)?,
                ),
            },
            ResolverConfig::Qp {
                band,
                measured_base,
                objectives,
                constraints,
                heading,
                ..
            } => {
                if objectives.is_empty() {
                    return Err(
                        ctx.invalid(&format!("{KEY}.objectives"), "needs at least one objective")
                    );
                }
                let objs: Vec<Box<dyn RhoObjective>> =
                    objectives.iter().map(|o| o.build()).collect();
                let cons: Vec<RhoConstraint> = constraints
                    .iter()
                    .map(|c| RhoConstraint {
                        a: Vector2::new(c.a[0], c.a[1]),
                        lo: c.lo,
                        hi: c.hi,
                    })
                    .collect();
                match ctx.model {
                    ModelCtx::Planar { map, .. } => Box::new(
                        PlanarQpResolver::new(
                            *map,
                            base_ref_of(*measured_base),
                            band_of(*band),
                            objs,
                            &cons,
                        )
                        .map_err(err)?,
                    ),
                    ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => Box::new(
                        SpatialQpResolver::new(
                            *map,
                            base_ref_of(*measured_base),
                            heading_of(*heading),
                            band_of(*band),
                            objs,
                            &cons,
                        )
                        .map_err(err)?,
                    ),
                }
            }
            ResolverConfig::Bypass { .. } => Box::new(Bypass),
            _ => match ctx.model {
                ModelCtx::Planar { model, map, .. } => {
                    self.joint_space(ctx, *model, *map, &[0, 1], &[0, 1])?
                }
                ModelCtx::Spatial { model, map, .. } => {
                    self.joint_space(ctx, *model, *map, &[0, 1, 2], &[0, 1, 2])?
                }
                ModelCtx::Tree { kin, map, .. } => {
                    let split = TreeSplit::new((**kin).clone(), *map).map_err(ctx.block(KEY))?;
                    // The arm's first three joints form the reduced-gradient minor.
                    let base = ctx.model.base().as_array();
                    let arm: Vec<usize> = (0..ctx.model.nv())
                        .filter(|i| !base.contains(&Some(*i)))
                        .take(3)
                        .collect();
                    self.joint_space(ctx, (**kin).clone(), split, &[0, 1, 2], &arm)?
                }
            },
        })
    }

    fn heading(&self) -> Option<HeadingConfig> {
        match *self {
            ResolverConfig::Analytic { heading, .. }
            | ResolverConfig::Smooth { heading, .. }
            | ResolverConfig::Qp { heading, .. } => Some(heading),
            _ => None,
        }
    }

    /// A joint-space resolver on the world-frame model `kin` with the split map `split`;
    /// `rows`: the EE position rows of the task, `arm`: the default reduced-gradient minor.
    fn joint_space<K, M>(
        &self,
        ctx: &BuildCtx<'_>,
        kin: K,
        split: M,
        rows: &[usize],
        arm: &[usize],
    ) -> Result<Box<dyn RedundancyResolver>, ScenarioError>
    where
        K: Kinematics + Clone + std::fmt::Debug + 'static,
        M: ConfigurationSplit + 'static,
    {
        let err = ctx.block(KEY);
        let n = kin.nv();
        let task = TaskRows::new(rows).map_err(&err)?;
        let ones = vec![1.0; n];
        let per =
            |key: &str, v: &Option<Vec<f64>>, default: &[f64]| -> Result<Vec<f64>, ScenarioError> {
                match v {
                    Some(v) => {
                        ctx.per_coordinate(&format!("{KEY}.{key}"), v)?;
                        Ok(v.clone())
                    }
                    None => Ok(default.to_vec()),
                }
            };
        fn wrap<R, M>(r: R, split: M, gain: f64) -> Result<Box<dyn RedundancyResolver>, MmError>
        where
            R: mm_redundancy::VelocityResolver + 'static,
            M: ConfigurationSplit + 'static,
        {
            Ok(Box::new(IntegratingResolver::new(r, split, gain)?))
        }
        match self {
            ResolverConfig::WeightedPinv {
                gain,
                weights,
                damping,
            } => {
                let w = per("weights", weights, &ones)?;
                let r = WeightedPseudoInverse::new(kin, task, &w, *damping).map_err(&err)?;
                wrap(r, split, *gain).map_err(&err)
            }
            ResolverConfig::ProjectedGradient {
                gain,
                weights,
                damping,
                objectives,
                k0,
            } => {
                let w = per("weights", weights, &ones)?;
                let set = joint_objectives(ctx, &kin, objectives)?;
                let r = ProjectedGradient::new(kin, task, &w, *damping, set, *k0).map_err(&err)?;
                wrap(r, split, *gain).map_err(&err)
            }
            ResolverConfig::ReducedGradient {
                gain,
                arm: arm_cfg,
                objectives,
                k0,
            } => {
                let a = arm_cfg.clone().unwrap_or_else(|| arm.to_vec());
                if let Some(i) = a.iter().position(|&j| j >= n) {
                    return Err(ctx.invalid(
                        &format!("{KEY}.arm[{i}]"),
                        format!("coordinate {} out of range (nv = {n})", a[i]),
                    ));
                }
                let set = joint_objectives(ctx, &kin, objectives)?;
                let r = ReducedGradient::new(kin, task, &a, set, *k0).map_err(&err)?;
                wrap(r, split, *gain).map_err(&err)
            }
            ResolverConfig::VelocityQp {
                gain,
                backend,
                task_weight,
                joint_weights,
                velocity_limits,
                acceleration_limits,
                k0,
                objectives,
            } => {
                let lim = ctx.model.limits();
                let v_default: Vec<f64> = lim
                    .v_max
                    .iter()
                    .map(|v| if v.is_finite() { *v } else { 10.0 })
                    .collect();
                let cfg = VelocityQpConfig {
                    task_weight: *task_weight,
                    joint_weights: per("joint_weights", joint_weights, &ones)?,
                    velocity_limits: per("velocity_limits", velocity_limits, &v_default)?,
                    acceleration_limits: per(
                        "acceleration_limits",
                        acceleration_limits,
                        &vec![100.0; n],
                    )?,
                    dt: ctx.scenario.control_dt,
                    k0: *k0,
                    backend: match backend {
                        BackendName::Clarabel => QpBackend::Clarabel,
                        BackendName::ActiveSet => QpBackend::ActiveSet,
                    },
                };
                let set = joint_objectives(ctx, &kin, objectives)?;
                let r = VelocityQp::new(kin, task, cfg, set).map_err(&err)?;
                wrap(r, split, *gain).map_err(&err)
            }
            ResolverConfig::Acceleration {
                k_p,
                k_d,
                weights,
                damping,
                objectives,
                k0,
                null_damping,
            } => {
                let w = per("weights", weights, &ones)?;
                let set = joint_objectives(ctx, &kin, objectives)?;
                let r =
                    ProjectedAcceleration::new(kin, task, &w, *damping, set, *k0, *null_damping)
                        .map_err(&err)?;
                Ok(Box::new(
                    IntegratingAccelerationResolver::new(r, split, *k_p, *k_d).map_err(&err)?,
                ))
            }
            _ => Err(ctx.invalid(&format!("{KEY}.kind"), "not a joint-space resolver")),
        }
    }
}

/// The objective set of a joint-space resolver on `kin`.
fn joint_objectives<K>(
    ctx: &BuildCtx<'_>,
    kin: &K,
    objectives: &[JointObjectiveConfig],
) -> Result<ObjectiveSet, ScenarioError>
where
    K: Kinematics + Clone + std::fmt::Debug + 'static,
{
    let n = kin.nv();
    let mut set = ObjectiveSet::new(n);
    for (i, o) in objectives.iter().enumerate() {
        let key = format!("{KEY}.objectives[{i}]");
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
