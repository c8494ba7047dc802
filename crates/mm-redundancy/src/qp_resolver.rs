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

use crate::analytic::{
    ee_reference, spatial_split, AnalyticRhoMap, Band, BaseReference, HeadingPolicy,
};
use crate::qp::DenseQp;
use crate::rho_objective::{BaseMotion, RhoGeometry, RhoModel, RhoObjective, RhoQpContext};
use clarabel::solver::SupportedConeT::{NonnegativeConeT, SecondOrderConeT};
use mm_core::validate::check_finite;
use mm_core::{
    Measurement, MmError, RedundancyResolver, Reference, Split, SplitFlags, TaskReference,
};
use mm_kinematics::rho::EdgeJet;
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

/// Backward-difference state of a planned base (for velocities/accelerations): the last
/// planned base pose `(x_b, y_b, θ)` (W) and its velocity.
#[derive(Debug, Clone, Copy, Default)]
pub struct BaseHistory {
    base: Option<Vector3<f64>>,
    vel: Vector3<f64>,
}

impl BaseHistory {
    /// Records a planned base whose velocity and acceleration are known exactly.
    pub fn set(&mut self, base: Vector3<f64>, vel: Vector3<f64>) {
        self.base = Some(base);
        self.vel = vel;
    }

    /// Records the planned base `base` at `dt` (s) after the previous one and returns its
    /// backward-difference velocity and acceleration (zero at the first call).
    pub fn step(&mut self, base: Vector3<f64>, dt: f64) -> (Vector3<f64>, Vector3<f64>) {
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

/// The parts of a resolver call that are the same for every model.
#[derive(Debug)]
pub struct QpCall<'a> {
    /// The objectives (validated at construction).
    pub objectives: &'a [Box<dyn RhoObjective>],
    /// The user constraints (validated at construction).
    pub constraints: &'a [RhoConstraint],
    /// The backward-difference state of the planned base.
    pub hist: &'a mut BaseHistory,
    /// The control period, s.
    pub dt: f64,
}

/// A model's ρ map as the QP resolver solves on it: the variables, the band and the solver
/// of the module docs (planar: ρ, exact closed form; spatial: the reach vector r, clarabel).
/// [`QpResolver`] is generic over it.
pub trait QpRhoMap: AnalyticRhoMap {
    /// The model the objectives are validated for.
    const MODEL: RhoModel;
    /// The band data of one call ([`QpRhoMap::prepare`]).
    type Prepared: Copy + std::fmt::Debug;
    /// The solver state (planar: the active constraint of the previous call; spatial: the
    /// dense QP).
    type Solver: std::fmt::Debug + Send;

    /// Builds the solver for `constraints` (allocates).
    ///
    /// # Errors
    /// The solver's construction error.
    fn solver(constraints: &[RhoConstraint]) -> Result<Self::Solver, MmError>;

    /// Forgets the solver's memory of previous calls.
    fn reset(solver: &mut Self::Solver);

    /// The band (and workspace limits) at the EE reference `r`.
    ///
    /// # Errors
    /// [`MmError::Unreachable`] if the target height is outside the arm's reach.
    fn prepare(&self, band: Band, r: &TaskReference) -> Result<Self::Prepared, MmError>;

    /// Solves one call for the EE reference `r` and the reference base pose `base_bar`
    /// (`(x̄_b, ȳ_b, θ)`, W) and writes the split.
    ///
    /// # Errors
    /// [`MmError::Solver`] for an infeasible QP; the objectives' and the map's errors.
    fn solve(
        &self,
        solver: &mut Self::Solver,
        prep: &Self::Prepared,
        q: QpCall<'_>,
        r: &TaskReference,
        base_bar: Vector3<f64>,
        split: &mut Split,
    ) -> Result<(), MmError>;
}

/// QP resolver (Listing 5.1 with composable objectives), generic over the model's ρ map:
/// [`PlanarQpResolver`] (variable ρ) and [`SpatialQpResolver`] (variables r = horizontal
/// reach vector in W).
#[derive(Debug)]
pub struct QpResolver<M: QpRhoMap> {
    map: M,
    base_reference: BaseReference,
    heading: HeadingPolicy,
    band: Band,
    objectives: Vec<Box<dyn RhoObjective>>,
    constraints: Vec<RhoConstraint>,
    solver: M::Solver,
    hist: BaseHistory,
}

/// [`QpResolver`] on the planar model.
pub type PlanarQpResolver = QpResolver<PlanarRhoMap>;

/// [`QpResolver`] on the spatial model.
pub type SpatialQpResolver = QpResolver<SpatialRhoMap>;

impl<M: QpRhoMap> QpResolver<M> {
    fn with(
        map: M,
        base_reference: BaseReference,
        heading: HeadingPolicy,
        band: Band,
        objectives: Vec<Box<dyn RhoObjective>>,
        constraints: &[RhoConstraint],
    ) -> Result<Self, MmError> {
        validate(M::MODEL, &objectives, constraints)?;
        if let HeadingPolicy::Fixed(th) = heading {
            check_finite("heading", &[th])?;
        }
        Ok(Self {
            map,
            base_reference,
            heading,
            band,
            objectives,
            constraints: constraints.to_vec(),
            solver: M::solver(constraints)?,
            hist: BaseHistory::default(),
        })
    }

    /// The ρ map.
    pub fn map(&self) -> &M {
        &self.map
    }
}

impl QpResolver<PlanarRhoMap> {
    /// Builds the QP (allocates) minimising the sum of `objectives` (each validated with
    /// [`RhoModel::Planar`]) subject to the band and `constraints` (`a[1]` must be 0); each
    /// call solves it exactly in closed form (see the module docs).
    ///
    /// # Errors
    /// An objective's [`RhoObjective::validate`] error (negative weight, non-PSD or
    /// two-variable `Quadratic`, `PanCentring`), `lo > hi` or `a[1] ≠ 0` in a constraint, no
    /// objective.
    pub fn new(
        map: PlanarRhoMap,
        base_reference: BaseReference,
        band: Band,
        objectives: Vec<Box<dyn RhoObjective>>,
        constraints: &[RhoConstraint],
    ) -> Result<Self, MmError> {
        // The planar model has no heading coordinate.
        Self::with(
            map,
            base_reference,
            HeadingPolicy::Free,
            band,
            objectives,
            constraints,
        )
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

impl QpResolver<SpatialRhoMap> {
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
        Self::with(map, base_reference, heading, band, objectives, constraints)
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

impl<M: QpRhoMap> RedundancyResolver for QpResolver<M> {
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
        let prep = self.map.prepare(self.band, &r)?;
        check_finite("base_pose", measurement.base_pose.as_slice())?;
        let mut base_bar = match (self.base_reference, self.hist.base) {
            (BaseReference::LastPlanned, Some(b)) => b,
            _ => measurement.base_pose,
        };
        if let HeadingPolicy::Fixed(th) = self.heading {
            base_bar.z = th;
        }
        let call = QpCall {
            objectives: &self.objectives,
            constraints: &self.constraints,
            hist: &mut self.hist,
            dt,
        };
        self.map
            .solve(&mut self.solver, &prep, call, &r, base_bar, split)
    }

    fn reset(&mut self) {
        self.hist = BaseHistory::default();
        M::reset(&mut self.solver);
    }
}

/// The planar band of one call: the edges with their jets, and the workspace limits.
#[derive(Debug, Clone, Copy)]
pub struct PlanarPrepared {
    jets: [EdgeJet; 2],
    limits: [f64; 2],
}

impl QpRhoMap for PlanarRhoMap {
    const MODEL: RhoModel = RhoModel::Planar;
    type Prepared = PlanarPrepared;
    type Solver = Active;

    fn solver(_constraints: &[RhoConstraint]) -> Result<Active, MmError> {
        Ok(Active::None)
    }

    fn reset(solver: &mut Active) {
        *solver = Active::None;
    }

    fn prepare(&self, band: Band, r: &TaskReference) -> Result<PlanarPrepared, MmError> {
        let y = r.p.y;
        Ok(PlanarPrepared {
            jets: self.band_jet(band, y)?,
            limits: self.rho_bounds(y)?,
        })
    }

    fn solve(
        &self,
        prev: &mut Active,
        prep: &PlanarPrepared,
        q: QpCall<'_>,
        r: &TaskReference,
        base_bar: Vector3<f64>,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let dt = q.dt;
        let (x, y) = (r.p.x, r.p.y);
        let PlanarPrepared { jets, limits } = *prep;
        let band = [jets[0].value, jets[1].value];
        let xb_bar = base_bar.x;
        let d = self.model().d();
        let ctx = RhoQpContext {
            geometry: RhoGeometry::Planar(self),
            p_ee: Vector3::new(x, y, 0.0),
            x_bar: Vector2::new(x - d - xb_bar, 0.0),
            u: Vector2::new(1.0, 0.0),
            theta: 0.0,
            height: y - self.model().h(),
            band,
            limits,
            rho_opt: self.rho_opt(y)?,
        };
        let (h, cv) = assemble(q.objectives, &ctx)?;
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
        for con in q.constraints {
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
                return Err(MmError::Solver(
                    "QP infeasible: a constraint 0 ∈ [lo, hi] fails",
                ));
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
        let x_b = self.base_of_rho(x, rho)?;
        let (rho_d, rho_dd) = match active {
            Active::BandLow | Active::BandHigh => {
                let e = jets[usize::from(active == Active::BandHigh)];
                (e.d1 * r.v.y, e.d2 * r.v.y * r.v.y + e.d1 * r.a.y)
            }
            Active::User => (0.0, 0.0),
            Active::None => (f64::NAN, f64::NAN),
        };
        let (vb, ab) = if active == Active::None {
            let (v, a) = q.hist.step(Vector3::new(x_b, 0.0, 0.0), dt);
            (
                v,
                if *prev == Active::None {
                    a
                } else {
                    Vector3::zeros()
                },
            )
        } else {
            let vb = Vector3::new(r.v.x - rho_d, 0.0, 0.0);
            q.hist.set(Vector3::new(x_b, 0.0, 0.0), vb);
            (vb, Vector3::new(r.a.x - rho_dd, 0.0, 0.0))
        };
        *prev = active;
        let p_AE = self.arm_target(&Vector2::new(x, y), rho)?;
        let mut rec = self.rho_record(rho, y)?;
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
}

/// Which constraint of the planar QP is active (its solver state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Active {
    /// None: the unconstrained minimiser lies inside the feasible interval.
    None,
    /// The lower band edge.
    BandLow,
    /// The upper band edge.
    BandHigh,
    /// A user constraint.
    User,
}

/// The spatial band of one call: the band and the workspace limits of ρ1.
#[derive(Debug, Clone, Copy)]
pub struct SpatialPrepared {
    band: [f64; 2],
    limits: [f64; 2],
}

impl QpRhoMap for SpatialRhoMap {
    const MODEL: RhoModel = RhoModel::Spatial;
    type Prepared = SpatialPrepared;
    type Solver = DenseQp;

    fn solver(constraints: &[RhoConstraint]) -> Result<DenseQp, MmError> {
        DenseQp::new(
            2,
            &[
                SecondOrderConeT(3),
                NonnegativeConeT(1 + 2 * constraints.len()),
            ],
        )
    }

    fn reset(_solver: &mut DenseQp) {}

    fn prepare(&self, band: Band, r: &TaskReference) -> Result<SpatialPrepared, MmError> {
        let z = r.p.z;
        let b = AnalyticRhoMap::band(self, band, z)?;
        Ok(SpatialPrepared {
            band: b,
            limits: self.rho1_bounds(z)?,
        })
    }

    fn solve(
        &self,
        qp: &mut DenseQp,
        prep: &SpatialPrepared,
        q: QpCall<'_>,
        r: &TaskReference,
        base_bar: Vector3<f64>,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let dt = q.dt;
        let z = r.p.z;
        let SpatialPrepared { band, limits } = *prep;
        let bb = base_bar;
        let theta = bb.z;
        let d = self.model().d();
        let pa_bar = Vector2::new(bb.x + d * theta.cos(), bb.y + d * theta.sin());
        let rbar = Vector2::new(r.p.x, r.p.y) - pa_bar;
        let u = if rbar.norm() > 1e-9 {
            rbar / rbar.norm()
        } else {
            Vector2::new(theta.cos(), theta.sin())
        };
        let ctx = RhoQpContext {
            geometry: RhoGeometry::Spatial(self),
            p_ee: r.p,
            x_bar: rbar,
            u,
            theta,
            height: z - self.model().l1(),
            band,
            limits,
            rho_opt: self.rho1_opt(z)?,
        };
        let (P, c) = assemble(q.objectives, &ctx)?;
        qp.set_p(0, 0, P[(0, 0)]);
        qp.set_p(0, 1, P[(0, 1)]);
        qp.set_p(1, 1, P[(1, 1)]);
        qp.set_c(0, c.x);
        qp.set_c(1, c.y);
        // SOC: (ρ_hi, r_x, r_y) ∈ K_soc.
        qp.set_b(0, band[1]);
        qp.set_a(1, 0, -1.0);
        qp.set_b(1, 0.0);
        qp.set_a(2, 1, -1.0);
        qp.set_b(2, 0.0);
        // Tangent half-plane of the inner circle: −û·r ≤ −ρ_lo.
        qp.set_a(3, 0, -u.x);
        qp.set_a(3, 1, -u.y);
        qp.set_b(3, -band[0]);
        for (k, con) in q.constraints.iter().enumerate() {
            let row = 4 + 2 * k;
            qp.set_a(row, 0, con.a.x);
            qp.set_a(row, 1, con.a.y);
            qp.set_b(row, con.hi);
            qp.set_a(row + 1, 0, -con.a.x);
            qp.set_a(row + 1, 1, -con.a.y);
            qp.set_b(row + 1, -con.lo);
        }
        qp.solve()?;
        let sol = qp.solution();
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
        let (vb, ab) = q.hist.step(base, dt);
        let rv_d = Vector2::new(r.v.x - vb.x, r.v.y - vb.y);
        let rv_dd = Vector2::new(r.a.x - ab.x, r.a.y - ab.y);
        spatial_split(self, r, theta, [rv, rv_d, rv_dd], band, split)?;
        split.base.v.z = vb.z;
        split.base.a.z = ab.z;
        Ok(())
    }
}
