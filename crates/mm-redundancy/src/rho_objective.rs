//! Objectives of the ρ-level QP resolvers ([`crate::PlanarQpResolver`],
//! [`crate::SpatialQpResolver`]): an open trait, [`RhoObjective`], and the thesis' terms as
//! implementations (Eq. 4.2-4.7, §7.1 weighted multi-objective).
//!
//! # The contract
//! Once per resolver call, every objective adds its **weighted convex quadratic model** in
//! the QP variables `x` to the sum `½ xᵀ H x + cᵀ x` the resolver minimises, reading what it
//! needs from a [`RhoQpContext`] (the EE target, the unconstrained reach, the band, …):
//! * Planar model: one variable, `x = (ρ, ·)` (m). Only `H[(0, 0)]` and `c[0]` exist; an
//!   objective that writes another entry makes the resolver fail with
//!   [`MmError::InvalidParameter`] (nothing is silently dropped).
//! * Spatial model: `x = r = (r_x, r_y)` (m), the horizontal vector from the arm base A to
//!   the EE in W (`ρ1 = |r|`, `ρ3 = atan2(r_y, r_x)`; θ fixed per call). Terms in ρ1 are
//!   written along the direction `û` of the unconstrained reach, `ρ1 ≈ û·r` (exact on that
//!   ray), as [`RhoQpContext::add_rho1_target`] does.
//!
//! The sum must be symmetric positive semidefinite (the resolver checks it and errors
//! otherwise); the planar resolver further needs it strictly convex. A non-convex objective
//! adds a local convex model, one sequential-QP step per call (see
//! [`ManipulabilityMeasure`]). [`RhoObjective::validate`] is called once by the resolver
//! constructors with the model kind, so parameters that a model cannot honour are rejected
//! before the first call.
//!
//! Allocation: none per call (objectives write into the caller's fixed-size `H`, `c`).
#![allow(non_snake_case)]

use mm_core::validate::{check_finite, check_non_negative};
use mm_core::MmError;
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::{Matrix2, Vector2, Vector3};

/// Which model a ρ-level QP is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RhoModel {
    /// The planar model (thesis §3.1): one variable ρ.
    Planar,
    /// The spatial model (thesis §3.2): the horizontal reach vector r.
    Spatial,
}

/// The geometry of one call: the ρ map of the model.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum RhoGeometry<'a> {
    /// Planar ρ map (Eq. 3.4-3.6).
    Planar(&'a PlanarRhoMap),
    /// Spatial ρ map (Eq. 3.16-3.19).
    Spatial(&'a SpatialRhoMap),
}

/// What an objective may read for one resolver call (all in W unless stated).
#[derive(Debug, Clone, Copy)]
pub struct RhoQpContext<'a> {
    /// The model's ρ map (link lengths, limits).
    pub geometry: RhoGeometry<'a>,
    /// Desired EE position p_WE (m; planar: `(x, y, 0)`).
    pub p_ee: Vector3<f64>,
    /// The QP variables at the reference base `x̄_b` (measured or last planned, see
    /// [`crate::BaseReference`]), i.e. the solution without base motion: planar
    /// `(ρ̄, 0)` with `ρ̄ = x_ee − d − x̄_b` (Eq. 3.4), spatial `r̄ = p_WE,xy − p̄_WA` (m).
    pub x_bar: Vector2<f64>,
    /// Unit direction of ρ1 in the variables: planar `(1, 0)`, spatial `û = r̄/|r̄|`
    /// (the heading direction when `r̄ = 0`).
    pub u: Vector2<f64>,
    /// Base heading θ of this call (rad; planar 0).
    pub theta: f64,
    /// EE height above the shoulder (m): planar `y − h`, spatial `z − l1`.
    pub height: f64,
    /// The band the resolver constrains ρ1 to (m; [`crate::Band`]).
    pub band: [f64; 2],
    /// The workspace limits `[ρ_lo, ρ_hi]` of ρ1 at this height (m; Eq. 3.6 / 3.17).
    pub limits: [f64; 2],
    /// ρ1_opt of Eq. 4.6 (errata), `None` if `|height| ≥ d_opt` (m).
    pub rho_opt: Option<f64>,
}

impl RhoQpContext<'_> {
    /// The model kind.
    pub fn model(&self) -> RhoModel {
        match self.geometry {
            RhoGeometry::Planar(_) => RhoModel::Planar,
            RhoGeometry::Spatial(_) => RhoModel::Spatial,
        }
    }

    /// ρ1 of the unconstrained reach, `û·x̄` (m).
    pub fn rho1_bar(&self) -> f64 {
        self.u.dot(&self.x_bar)
    }

    /// Adds `weight (ρ1 − target)²` with `ρ1 = û·x`: `H += 2w ûûᵀ`, `c −= 2w t û`.
    pub fn add_rho1_target(
        &self,
        weight: f64,
        target: f64,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) {
        *h += self.u * self.u.transpose() * (2.0 * weight);
        *c -= self.u * (2.0 * weight * target);
    }

    /// Adds `weight ‖x − target‖²` over the model's variables (planar: `(x_0 − t_0)²`).
    pub fn add_distance(
        &self,
        weight: f64,
        target: &Vector2<f64>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) {
        match self.model() {
            RhoModel::Spatial => {
                *h += Matrix2::identity() * (2.0 * weight);
                *c -= target * (2.0 * weight);
            }
            RhoModel::Planar => {
                h[(0, 0)] += 2.0 * weight;
                c[0] -= 2.0 * weight * target[0];
            }
        }
    }
}

/// One term of the ρ-level QP objective (see the [module docs](self) for the contract).
///
/// Object-safe: the resolvers hold `Vec<Box<dyn RhoObjective>>`; `Send`, so that they can
/// move to another thread.
pub trait RhoObjective: std::fmt::Debug + Send {
    /// Checks the parameters for `model` (called once by the resolver constructors).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] (or [`MmError::NonFinite`]) for parameters the term
    /// cannot use on that model.
    fn validate(&self, model: RhoModel) -> Result<(), MmError>;

    /// Adds this term's weighted convex quadratic model `½ xᵀ H_k x + c_kᵀ x` to `h`, `c`
    /// (H_k symmetric PSD). Must not allocate.
    ///
    /// # Errors
    /// When the term cannot be evaluated for this call (e.g. a singular linearisation point).
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError>;
}

fn check_weight(weight: f64) -> Result<(), MmError> {
    check_non_negative("weight", weight)
}

/// `w ‖p_WB − p̄_WB‖²`: base motion away from the reference base x̄_b (Eq. 4.2, and Eq. 4.7
/// with its sign erratum fixed: `(x_ee − ρ − d − x̄_b)²`). With θ fixed per call the base
/// moves exactly as the arm base, so this is `w ‖x − x̄‖²` in the QP variables. With only this
/// term the QP resolvers reproduce the analytic ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseMotion {
    /// Weight (1/m², ≥ 0).
    pub weight: f64,
}

impl RhoObjective for BaseMotion {
    fn validate(&self, _model: RhoModel) -> Result<(), MmError> {
        check_weight(self.weight)
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        ctx.add_distance(self.weight, &ctx.x_bar, h, c);
        Ok(())
    }
}

/// `w (ρ1 − ρ_opt)²`: distance to the manipulability optimum of Eq. 4.5-4.6 (errata: the
/// square of d_opt); where ρ_opt does not exist (`|height| ≥ d_opt`), ρ_min (Listing 5.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManipulabilityOptimum {
    /// Weight (1/m², ≥ 0).
    pub weight: f64,
}

impl RhoObjective for ManipulabilityOptimum {
    fn validate(&self, _model: RhoModel) -> Result<(), MmError> {
        check_weight(self.weight)
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        let rho_min = match ctx.geometry {
            RhoGeometry::Planar(m) => m.limits().rho_min(),
            RhoGeometry::Spatial(m) => m.limits().rho_min(),
        };
        ctx.add_rho1_target(self.weight, ctx.rho_opt.unwrap_or(rho_min), h, c);
        Ok(())
    }
}

/// `w (ρ1 − (ρ_lo + ρ_hi)/2)²`: centring of the reach in its workspace limits (Eq. 3.6 /
/// 3.17). ρ1 fixes the elbow angle at a given height, so this is the joint-range centring
/// of the elbow within its reachable range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachCentring {
    /// Weight (1/m², ≥ 0).
    pub weight: f64,
}

impl RhoObjective for ReachCentring {
    fn validate(&self, _model: RhoModel) -> Result<(), MmError> {
        check_weight(self.weight)
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        let mid = 0.5 * (ctx.limits[0] + ctx.limits[1]);
        ctx.add_rho1_target(self.weight, mid, h, c);
        Ok(())
    }
}

/// Spatial model only: joint-range centring of the arm's first (pan) joint, `q1 = ρ2`
/// (Eq. 3.16-3.17), about `center` (rad; e.g. the middle of the joint's range). With θ fixed
/// per call, ρ2 is the direction of r relative to the heading, and the term is the convex
/// `w (n̂ · r)² = w ρ1² sin²(ρ2 − center)`, `n̂` the horizontal normal of the direction
/// `θ + center`: the squared lateral distance of the EE from the ray along which q1 is
/// centred (for |ρ2 − center| ≪ 1, `w ρ1² (ρ2 − center)²`). Rejected on the planar model
/// (it has no ρ2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanCentring {
    /// Weight (1/m², ≥ 0).
    pub weight: f64,
    /// Centre of the pan joint's range, rad (relative to the base heading).
    pub center: f64,
}

impl RhoObjective for PanCentring {
    fn validate(&self, model: RhoModel) -> Result<(), MmError> {
        check_weight(self.weight)?;
        check_finite("center", &[self.center])?;
        if model != RhoModel::Spatial {
            return Err(MmError::InvalidParameter {
                name: "PanCentring",
                value: self.weight,
                reason: "needs the spatial model (the planar model has no ρ2)",
            });
        }
        Ok(())
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        _c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        let (s, co) = (ctx.theta + self.center).sin_cos();
        let n = Vector2::new(-s, co);
        *h += n * n.transpose() * (2.0 * self.weight);
        Ok(())
    }
}

/// `w (½ xᵀ H x + cᵀ x)` in the QP variables, H symmetric PSD. On the planar model only
/// `H[(0, 0)]` and `c[0]` exist: [`RhoObjective::validate`] rejects non-zero other entries
/// instead of ignoring them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadratic {
    /// Weight (≥ 0).
    pub weight: f64,
    /// Symmetric PSD Hessian (1/m² times the weight's unit).
    pub h: Matrix2<f64>,
    /// Linear term (1/m).
    pub c: Vector2<f64>,
}

impl RhoObjective for Quadratic {
    fn validate(&self, model: RhoModel) -> Result<(), MmError> {
        check_weight(self.weight)?;
        let h = &self.h;
        check_finite("H", h.as_slice())?;
        check_finite("c", self.c.as_slice())?;
        if (h[(0, 1)] - h[(1, 0)]).abs() > 1e-12 || h[(0, 0)] < 0.0 || h[(1, 1)] < 0.0 {
            return Err(MmError::InvalidParameter {
                name: "H",
                value: h[(0, 1)] - h[(1, 0)],
                reason: "must be symmetric positive semidefinite",
            });
        }
        if h.determinant() < -1e-12 {
            return Err(MmError::InvalidParameter {
                name: "H",
                value: h.determinant(),
                reason: "must be symmetric positive semidefinite",
            });
        }
        if model == RhoModel::Planar {
            let unused = h[(0, 1)].abs() + h[(1, 1)].abs() + self.c[1].abs();
            if unused != 0.0 {
                return Err(MmError::InvalidParameter {
                    name: "Quadratic",
                    value: unused,
                    reason: "the planar model has one variable: H[0][1], H[1][1], c[1] must be 0",
                });
            }
        }
        Ok(())
    }
    fn add_terms(
        &self,
        _ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        *h += self.h * self.weight;
        *c += self.c * self.weight;
        Ok(())
    }
}

/// Maximise the manipulability measure itself (Eq. 4.3, as `g2 = −w` in the sum of Eq.
/// 4.4), written as a function of the reach ρ1 at the target's height `η` (m above the
/// shoulder):
/// * planar 2-link arm (Eq. 4.5): `w(ρ) = l1 l2 |sin q2| = sqrt(a² − (D² − s)²/4)` with
///   `a = l1 l2`, `s = l1² + l2²`, `D² = ρ² + η²` (law of cosines), m²;
/// * spatial arm (pan + vertical 2-link, `|det J_arm|`): `w(ρ1) = ρ1 · l2 l3 |sin q3|`, the
///   same root with `a = l2 l3`, `s = l2² + l3²` times the pan lever ρ1, m³. Its maximum lies
///   beyond ρ1_opt (the lever grows with ρ1), unlike [`ManipulabilityOptimum`].
///
/// `w` is not concave everywhere, so each call adds a **local convex quadratic model**
/// (one sequential-QP step) at the linearisation point `ρ_c = clamp(ρ̄1, band)`, ρ̄1 the
/// unconstrained reach of the reference base:
/// `weight · (−w'(ρ_c) (ρ1 − ρ_c) + ½ κ (ρ1 − ρ_c)²)`, `κ = max(−w''(ρ_c), 0) ≥ 0`, with
/// `ρ1 = û·x` as for the other terms. Where w is locally convex (κ = 0) the model is linear
/// and the other terms (e.g. a small [`BaseMotion`]) must supply the curvature. With
/// [`crate::BaseReference::LastPlanned`] (or a base that follows the plan) ρ̄1 is the last
/// planned reach, so successive calls iterate Newton steps and settle where
/// `weight · w'(ρ) = 0` inside the band — the maximiser of the measure.
///
/// # Errors (per call)
/// [`MmError::Singular`] if `w(ρ_c) = 0` (ρ_c on the workspace boundary, possible only with
/// a zero margin in the ρ limits): the slope is infinite there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManipulabilityMeasure {
    /// Weight (1/m² planar, 1/m³ spatial times the unit of the other terms; ≥ 0).
    pub weight: f64,
}

impl ManipulabilityMeasure {
    /// `(w, dw/dρ1, d²w/dρ1²)` at reach `rho` (m) and height `height` (m above the shoulder)
    /// for the model of `geometry` (see the type docs for the closed forms).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf; [`MmError::Singular`] where `w = 0` (the workspace
    /// boundary, where the derivatives are infinite) or outside the workspace.
    pub fn jet(geometry: RhoGeometry<'_>, rho: f64, height: f64) -> Result<[f64; 3], MmError> {
        check_finite("rho, height", &[rho, height])?;
        let (l1, l2, lever) = match geometry {
            RhoGeometry::Planar(m) => (m.model().l1(), m.model().l2(), false),
            RhoGeometry::Spatial(m) => (m.model().l2(), m.model().l3(), true),
        };
        let a = l1 * l2;
        let s = l1 * l1 + l2 * l2;
        let e = rho * rho + height * height - s;
        // g = w² = a² − e²/4, g' = −e ρ, g'' = −(2ρ² + e).
        let g = a * a - 0.25 * e * e;
        if g <= 1e-14 * a * a {
            return Err(MmError::Singular {
                what: "manipulability measure (reach on the workspace boundary)",
                measure: g,
            });
        }
        let w = g.sqrt();
        let g1 = -e * rho;
        let g2 = -(2.0 * rho * rho + e);
        let w1 = g1 / (2.0 * w);
        let w2 = g2 / (2.0 * w) - g1 * g1 / (4.0 * w * w * w);
        Ok(if lever {
            [rho * w, w + rho * w1, 2.0 * w1 + rho * w2]
        } else {
            [w, w1, w2]
        })
    }
}

impl RhoObjective for ManipulabilityMeasure {
    fn validate(&self, _model: RhoModel) -> Result<(), MmError> {
        check_weight(self.weight)
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        let rho_c = ctx.rho1_bar().clamp(ctx.band[0], ctx.band[1]);
        let [_, w1, w2] = Self::jet(ctx.geometry, rho_c, ctx.height)?;
        let kappa = (-w2).max(0.0);
        // weight (½ κ ρ1² − (w' + κ ρ_c) ρ1) + const, ρ1 = û·x.
        *h += ctx.u * ctx.u.transpose() * (self.weight * kappa);
        *c -= ctx.u * (self.weight * (w1 + kappa * rho_c));
        Ok(())
    }
}
