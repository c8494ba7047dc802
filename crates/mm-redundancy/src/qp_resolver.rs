//! Position-level resolver as a QP on the redundancy parameters (thesis Listing 5.1, §7.1
//! weighted multi-objective), solved with clarabel.
//!
//! Listing 5.1 solves Eq. 4.7 with `quadprog` on purpose, so that the objective can be
//! changed; this resolver keeps that property with composable, weighted objectives
//! ([`RhoObjective`]) and extra linear constraints ([`RhoConstraint`]).
//!
//! # Variables
//! * Planar: `x = [ρ]` (m). The band `ρ_lo ≤ ρ ≤ ρ_hi` is a box.
//! * Spatial: `x = r = (r_x, r_y)` (m), the horizontal vector from the arm base A to the EE
//!   in W (`ρ1 = |r|`, `ρ3 = atan2(r_y, r_x)`); θ is fixed per call by the
//!   [`HeadingPolicy`], as in the analytic resolver. `|r| ≤ ρ_hi` is a second-order cone;
//!   the non-convex `|r| ≥ ρ_lo` is replaced by its tangent half-plane `û·r ≥ ρ_lo` at the
//!   direction `û` of the unconstrained reach `r̄ = p_WE,xy − p̄_WA` (exact whenever the
//!   solution lies on that ray, in particular for the thesis' objective). Terms in ρ1 are
//!   likewise written `(û·r − t)²`.
//!
//! # Objectives
//! Any set of [`RhoObjective`] trait objects (the open contract of
//! [`crate::rho_objective`]): each adds its weighted convex quadratic model per call; the
//! thesis' terms are [`BaseMotion`], [`ManipulabilityOptimum`],
//! [`crate::rho_objective::ReachCentring`], [`crate::rho_objective::PanCentring`],
//! [`crate::rho_objective::Quadratic`] and the measure of Eq. 4.3 itself,
//! [`crate::rho_objective::ManipulabilityMeasure`] (one sequential-QP step per call).
//! With only [`BaseMotion`] the QP is Eq. 4.7 (errata) and its solution is the analytic one
//! (`tests/position.rs` checks 1e-6 agreement on random inputs).
//!
//! # Solvers
//! * Planar: the QP has one variable, so its KKT solution is exact and closed-form:
//!   `ρ* = clamp(−c / h, [L, U])` with `[L, U]` the band intersected with the user
//!   constraints (infeasible if `L > U`). No iterative solver, no allocation per call.
//! * Spatial: clarabel (one allocation per call, clarabel's timers, see
//!   [`crate::qp::DenseQp`]).
//!
//! # Velocities and accelerations
//! * Planar, ρ on a band edge (that edge's constraint active): the exact edge jets,
//!   `ρ̇ = e'(y) ẏ`, `ρ̈ = e''(y) ẏ² + e'(y) ÿ`, as the analytic resolver; on a user
//!   constraint (a constant bound): `ρ̇ = ρ̈ = 0`.
//! * Otherwise (planar interior, spatial): backward differences over `dt` of the planned
//!   base (zero at the first call and after `reset`; the acceleration is zero at the first
//!   step after the active set changed, where the difference would straddle a kink). For
//!   the thesis' objective alone the interior planned base is the last planned one, so its
//!   velocity and acceleration are zero as in the analytic resolver.
//!
//! The arm takes the rest of the EE velocity/acceleration, so `base + arm = EE` holds
//! exactly. Construction allocates. Time per call: benches/README.md.
#![allow(non_snake_case)]

use crate::analytic::{ee_reference, spatial_split, Band, BaseReference, HeadingPolicy};
use crate::qp::DenseQp;
use crate::rho_objective::{BaseMotion, RhoGeometry, RhoModel, RhoObjective, RhoQpContext};
use clarabel::solver::SupportedConeT::{NonnegativeConeT, SecondOrderConeT};
use mm_core::validate::check_finite;
use mm_core::{
    Measurement, MmError, RedundancyResolver, Reference, Split, SplitFlags, TaskReference,
};
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::{Matrix2, Vector2, Vector3};

#[cfg(doc)]
use crate::rho_objective::ManipulabilityOptimum;

/// A linear constraint `lo ≤ aᵀ x ≤ hi` on the QP variables (planar: `a[1]` must be 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RhoConstraint {
    /// Row `a`.
    pub a: Vector2<f64>,
    /// Lower bound (finite; use a large negative number for "none").
    pub lo: f64,
    /// Upper bound (finite, ≥ lo).
    pub hi: f64,
}

fn validate(
    model: RhoModel,
    objectives: &[Box<dyn RhoObjective>],
    constraints: &[RhoConstraint],
) -> Result<(), MmError> {
    for o in objectives {
        o.validate(model)?;
    }
    for c in constraints {
        check_finite("constraint", &[c.a.x, c.a.y, c.lo, c.hi])?;
        if c.lo > c.hi {
            return Err(MmError::InvalidParameter {
                name: "constraint lo",
                value: c.lo,
                reason: "must be ≤ hi",
            });
        }
        if model == RhoModel::Planar && c.a.y != 0.0 {
            return Err(MmError::InvalidParameter {
                name: "constraint a[1]",
                value: c.a.y,
                reason: "the planar model has one variable: a[1] must be 0",
            });
        }
    }
    if objectives.is_empty() {
        return Err(MmError::InvalidParameter {
            name: "objectives",
            value: 0.0,
            reason: "at least one objective",
        });
    }
    Ok(())
}

/// Sums the objectives' quadratic models and checks the sum (finite, symmetric PSD; planar:
/// nothing outside the one variable).
fn assemble(
    objectives: &[Box<dyn RhoObjective>],
    ctx: &RhoQpContext<'_>,
) -> Result<(Matrix2<f64>, Vector2<f64>), MmError> {
    let mut h = Matrix2::zeros();
    let mut c = Vector2::zeros();
    for o in objectives {
        o.add_terms(ctx, &mut h, &mut c)?;
    }
    check_finite("objective H", h.as_slice())?;
    check_finite("objective c", c.as_slice())?;
    let asym = (h[(0, 1)] - h[(1, 0)]).abs();
    let scale = h[(0, 0)].abs() + h[(1, 1)].abs();
    if asym > 1e-12 * scale.max(1.0) {
        return Err(MmError::InvalidParameter {
            name: "objective H",
            value: asym,
            reason: "the objectives' Hessian must be symmetric",
        });
    }
    if ctx.model() == RhoModel::Planar {
        let unused = h[(0, 1)].abs() + h[(1, 0)].abs() + h[(1, 1)].abs() + c[1].abs();
        if unused != 0.0 {
            return Err(MmError::InvalidParameter {
                name: "objective terms",
                value: unused,
                reason: "the planar model has one variable: H[0][1], H[1][1], c[1] must be 0",
            });
        }
    }
    if h[(0, 0)] < 0.0 || h[(1, 1)] < 0.0 || h.determinant() < -1e-12 * scale * scale {
        return Err(MmError::InvalidParameter {
            name: "objective H",
            value: h.determinant(),
            reason: "the objectives' Hessian must be positive semidefinite",
        });
    }
    Ok((h, c))
}

/// Backward-difference state of a planned base (for velocities/accelerations).
#[derive(Debug, Clone, Copy, Default)]
struct History {
    base: Option<Vector3<f64>>,
    vel: Vector3<f64>,
}

impl History {
    /// Records a planned base whose velocity and acceleration are known exactly.
    fn set(&mut self, base: Vector3<f64>, vel: Vector3<f64>) {
        self.base = Some(base);
        self.vel = vel;
    }

    fn step(&mut self, base: Vector3<f64>, dt: f64) -> (Vector3<f64>, Vector3<f64>) {
        let (v, a) = match self.base {
            Some(b) if dt > 0.0 => {
                let v = (base - b) / dt;
                (v, (v - self.vel) / dt)
            }
            _ => (Vector3::zeros(), Vector3::zeros()),
        };
        self.base = Some(base);
        self.vel = v;
        (v, a)
    }
}

/// QP resolver for the planar model (variable ρ).
#[derive(Debug)]
pub struct PlanarQpResolver {
    map: PlanarRhoMap,
    base_reference: BaseReference,
    band: Band,
    objectives: Vec<Box<dyn RhoObjective>>,
    constraints: Vec<RhoConstraint>,
    /// Which constraint was active at the previous call (for the difference rule).
    active: Active,
    hist: History,
}

impl PlanarQpResolver {
    /// Builds the QP (allocates) minimising the sum of `objectives` (each validated with
    /// [`RhoModel::Planar`]) subject to the band and `constraints` (`a[1]` must be 0).
    ///
    /// # Errors
    /// An objective's [`RhoObjective::validate`] error (negative weight, non-PSD or
    /// two-variable `Quadratic`, `PanCentring`), `lo > hi` or `a[1] ≠ 0` in a constraint, no
    /// objective, or a clarabel setup error.
    pub fn new(
        map: PlanarRhoMap,
        base_reference: BaseReference,
        band: Band,
        objectives: Vec<Box<dyn RhoObjective>>,
        constraints: &[RhoConstraint],
    ) -> Result<Self, MmError> {
        validate(RhoModel::Planar, &objectives, constraints)?;
        Ok(Self {
            map,
            base_reference,
            band,
            objectives,
            constraints: constraints.to_vec(),
            active: Active::None,
            hist: History::default(),
        })
    }

    /// The thesis' objective alone: minimal base motion in the manipulability band.
    ///
    /// # Errors
    /// As [`PlanarQpResolver::new`].
    pub fn thesis(map: PlanarRhoMap, base_reference: BaseReference) -> Result<Self, MmError> {
        Self::new(
            map,
            base_reference,
            Band::Manipulability,
            vec![Box::new(BaseMotion { weight: 1.0 })],
            &[],
        )
    }
}

impl RedundancyResolver for PlanarQpResolver {
    /// # Errors
    /// As the analytic resolver; [`MmError::Solver`] if the QP is infeasible (user
    /// constraints incompatible with the band) or clarabel fails.
    fn resolve(
        &mut self,
        _t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let r = ee_reference(reference)?;
        let (x, y) = (r.p.x, r.p.y);
        let jets = match self.band {
            Band::Manipulability => self.map.manipulability_band_jet(y)?,
            Band::WorkspaceLimits => self.map.rho_bounds_jet(y)?,
        };
        let band = [jets[0].value, jets[1].value];
        let limits = self.map.rho_bounds(y)?;
        check_finite("base_pose", measurement.base_pose.as_slice())?;
        let xb_bar = match (self.base_reference, self.hist.base) {
            (BaseReference::LastPlanned, Some(b)) => b.x,
            _ => measurement.base_pose.x,
        };
        let d = self.map.model().d();
        let ctx = RhoQpContext {
            geometry: RhoGeometry::Planar(&self.map),
            p_ee: Vector3::new(x, y, 0.0),
            x_bar: Vector2::new(x - d - xb_bar, 0.0),
            u: Vector2::new(1.0, 0.0),
            theta: 0.0,
            height: y - self.map.model().h(),
            band,
            limits,
            rho_opt: self.map.rho_opt(y)?,
        };
        let (h, cv) = assemble(&self.objectives, &ctx)?;
        let (p, c) = (h[(0, 0)], cv[0]);
        if p <= 0.0 {
            return Err(MmError::InvalidParameter {
                name: "objective curvature",
                value: p,
                reason: "the weighted objective must be strictly convex in ρ",
            });
        }
        // The feasible interval: the band, then each user constraint lo ≤ a ρ ≤ hi.
        let (mut lo, mut hi) = ((band[0], Active::BandLow), (band[1], Active::BandHigh));
        for con in &self.constraints {
            let a = con.a.x;
            if a != 0.0 {
                let (l, u) = if a > 0.0 {
                    (con.lo / a, con.hi / a)
                } else {
                    (con.hi / a, con.lo / a)
                };
                if l > lo.0 {
                    lo = (l, Active::User);
                }
                if u < hi.0 {
                    hi = (u, Active::User);
                }
            } else if con.lo > 0.0 || con.hi < 0.0 {
                return Err(MmError::Solver("QP infeasible: a constraint 0 ∈ [lo, hi] fails"));
            }
        }
        if lo.0 > hi.0 {
            return Err(MmError::Solver(
                "QP infeasible: the constraints leave no ρ in the band",
            ));
        }
        let free = -c / p;
        let (rho, active) = if free < lo.0 {
            lo
        } else if free > hi.0 {
            hi
        } else {
            (free, Active::None)
        };
        let x_b = self.map.base_of_rho(x, rho)?;
        let (rho_d, rho_dd) = match active {
            Active::BandLow | Active::BandHigh => {
                let e = jets[usize::from(active == Active::BandHigh)];
                (e.d1 * r.v.y, e.d2 * r.v.y * r.v.y + e.d1 * r.a.y)
            }
            Active::User => (0.0, 0.0),
            Active::None => (f64::NAN, f64::NAN),
        };
        let (vb, ab) = if active == Active::None {
            let (v, a) = self.hist.step(Vector3::new(x_b, 0.0, 0.0), dt);
            (v, if self.active == Active::None { a } else { Vector3::zeros() })
        } else {
            let vb = Vector3::new(r.v.x - rho_d, 0.0, 0.0);
            self.hist.set(Vector3::new(x_b, 0.0, 0.0), vb);
            (vb, Vector3::new(r.a.x - rho_dd, 0.0, 0.0))
        };
        self.active = active;
        let p_AE = self.map.arm_target(&Vector2::new(x, y), rho)?;
        let mut rec = self.map.rho_record(rho, y)?;
        rec.band = band;
        *split = Split {
            arm: TaskReference {
                p: Vector3::new(p_AE.x, p_AE.y, 0.0),
                v: Vector3::new(r.v.x - vb.x, r.v.y, 0.0),
                a: Vector3::new(r.a.x - ab.x, r.a.y, 0.0),
            },
            base: TaskReference {
                p: Vector3::new(x_b, 0.0, 0.0),
                v: vb,
                a: ab,
            },
            rho: rec,
            flags: SplitFlags::default(),
        };
        Ok(())
    }

    fn reset(&mut self) {
        self.hist = History::default();
        self.active = Active::None;
    }
}

/// Which constraint of the planar QP is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Active {
    /// None: the unconstrained minimiser lies inside the feasible interval.
    None,
    /// The lower band edge.
    BandLow,
    /// The upper band edge.
    BandHigh,
    /// A user constraint.
    User,
}

/// QP resolver for the spatial model (variables r = horizontal reach vector in W).
#[derive(Debug)]
pub struct SpatialQpResolver {
    map: SpatialRhoMap,
    base_reference: BaseReference,
    heading: HeadingPolicy,
    band: Band,
    objectives: Vec<Box<dyn RhoObjective>>,
    constraints: Vec<RhoConstraint>,
    qp: DenseQp,
    hist: History,
}

impl SpatialQpResolver {
    /// Builds the QP (allocates) minimising the sum of `objectives` (each validated with
    /// [`RhoModel::Spatial`]) subject to `|r| ≤ ρ_hi`, the tangent half-plane of `|r| ≥ ρ_lo`
    /// and `constraints`.
    ///
    /// # Errors
    /// As [`PlanarQpResolver::new`]; a non-finite fixed heading.
    pub fn new(
        map: SpatialRhoMap,
        base_reference: BaseReference,
        heading: HeadingPolicy,
        band: Band,
        objectives: Vec<Box<dyn RhoObjective>>,
        constraints: &[RhoConstraint],
    ) -> Result<Self, MmError> {
        validate(RhoModel::Spatial, &objectives, constraints)?;
        if let HeadingPolicy::Fixed(th) = heading {
            check_finite("heading", &[th])?;
        }
        let qp = DenseQp::new(
            2,
            &[
                SecondOrderConeT(3),
                NonnegativeConeT(1 + 2 * constraints.len()),
            ],
        )?;
        Ok(Self {
            map,
            base_reference,
            heading,
            band,
            objectives,
            constraints: constraints.to_vec(),
            qp,
            hist: History::default(),
        })
    }

    /// The thesis' objective alone: minimal base motion in the manipulability band.
    ///
    /// # Errors
    /// As [`SpatialQpResolver::new`].
    pub fn thesis(
        map: SpatialRhoMap,
        base_reference: BaseReference,
        heading: HeadingPolicy,
    ) -> Result<Self, MmError> {
        Self::new(
            map,
            base_reference,
            heading,
            Band::Manipulability,
            vec![Box::new(BaseMotion { weight: 1.0 })],
            &[],
        )
    }
}

impl RedundancyResolver for SpatialQpResolver {
    /// # Errors
    /// As [`PlanarQpResolver::resolve`].
    fn resolve(
        &mut self,
        _t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let r = ee_reference(reference)?;
        let z = r.p.z;
        let band = match self.band {
            Band::Manipulability => self.map.manipulability_band(z)?,
            Band::WorkspaceLimits => self.map.rho1_bounds(z)?,
        };
        let limits = self.map.rho1_bounds(z)?;
        check_finite("base_pose", measurement.base_pose.as_slice())?;
        let mut bb = match (self.base_reference, self.hist.base) {
            (BaseReference::LastPlanned, Some(b)) => b,
            _ => measurement.base_pose,
        };
        if let HeadingPolicy::Fixed(th) = self.heading {
            bb.z = th;
        }
        let theta = bb.z;
        let d = self.map.model().d();
        let pa_bar = Vector2::new(bb.x + d * theta.cos(), bb.y + d * theta.sin());
        let rbar = Vector2::new(r.p.x, r.p.y) - pa_bar;
        let u = if rbar.norm() > 1e-9 {
            rbar / rbar.norm()
        } else {
            Vector2::new(theta.cos(), theta.sin())
        };
        let ctx = RhoQpContext {
            geometry: RhoGeometry::Spatial(&self.map),
            p_ee: r.p,
            x_bar: rbar,
            u,
            theta,
            height: z - self.map.model().l1(),
            band,
            limits,
            rho_opt: self.map.rho1_opt(z)?,
        };
        let (P, c) = assemble(&self.objectives, &ctx)?;
        self.qp.set_p(0, 0, P[(0, 0)]);
        self.qp.set_p(0, 1, P[(0, 1)]);
        self.qp.set_p(1, 1, P[(1, 1)]);
        self.qp.set_c(0, c.x);
        self.qp.set_c(1, c.y);
        // SOC: (ρ_hi, r_x, r_y) ∈ K_soc.
        self.qp.set_b(0, band[1]);
        self.qp.set_a(1, 0, -1.0);
        self.qp.set_b(1, 0.0);
        self.qp.set_a(2, 1, -1.0);
        self.qp.set_b(2, 0.0);
        // Tangent half-plane of the inner circle: −û·r ≤ −ρ_lo.
        self.qp.set_a(3, 0, -u.x);
        self.qp.set_a(3, 1, -u.y);
        self.qp.set_b(3, -band[0]);
        for (k, con) in self.constraints.iter().enumerate() {
            let row = 4 + 2 * k;
            self.qp.set_a(row, 0, con.a.x);
            self.qp.set_a(row, 1, con.a.y);
            self.qp.set_b(row, con.hi);
            self.qp.set_a(row + 1, 0, -con.a.x);
            self.qp.set_a(row + 1, 1, -con.a.y);
            self.qp.set_b(row + 1, -con.lo);
        }
        self.qp.solve()?;
        let sol = self.qp.solution();
        let mut rv = Vector2::new(sol[0], sol[1]);
        let n = rv.norm();
        // The polish of DenseQp skips an active cone; the interior-point answer then lies up
        // to ~1e-6 inside the circle: snap it radially onto the circle |r| = ρ_hi.
        if n > band[1] - 1e-6 {
            rv *= band[1] / n;
        }
        // Base from r, then backward differences for the derivatives.
        let pa = Vector2::new(r.p.x, r.p.y) - rv;
        let base = Vector3::new(pa.x - d * theta.cos(), pa.y - d * theta.sin(), theta);
        let (vb, ab) = self.hist.step(base, dt);
        let rv_d = Vector2::new(r.v.x - vb.x, r.v.y - vb.y);
        let rv_dd = Vector2::new(r.a.x - ab.x, r.a.y - ab.y);
        spatial_split(&self.map, &r, theta, [rv, rv_d, rv_dd], band, split)?;
        split.base.v.z = vb.z;
        split.base.a.z = ab.z;
        Ok(())
    }

    fn reset(&mut self) {
        self.hist = History::default();
    }
}
