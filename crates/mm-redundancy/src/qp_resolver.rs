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
//! With only [`RhoObjective::BaseMotion`] the QP is Eq. 4.7 (errata) and its solution is the
//! analytic one (`tests/qp_resolver.rs` checks 1e-6 agreement on random inputs).
//!
//! # Velocities and accelerations
//! Backward differences over `dt` of the planned base (zero at the first call and after
//! `reset`); the arm takes the rest of the EE velocity/acceleration, so `base + arm = EE`
//! holds exactly. (The QP has no closed-form sensitivity to differentiate.)
//!
//! Allocation: one allocation per call (clarabel's timers, see [`crate::qp::DenseQp`]);
//! construction allocates. Time per call: benches/README.md.
#![allow(non_snake_case)]

use crate::analytic::{ee_reference, spatial_split, Band, BaseReference, HeadingPolicy};
use crate::qp::DenseQp;
use clarabel::solver::SupportedConeT::{NonnegativeConeT, SecondOrderConeT};
use mm_core::validate::{check_finite, check_non_negative};
use mm_core::{
    Measurement, MmError, RedundancyResolver, Reference, Split, SplitFlags, TaskReference,
};
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::{Matrix2, Vector2, Vector3};

/// One weighted term of the QP objective (all weights ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RhoObjective {
    /// `w ‖p_WB − p̄_WB‖²`: base motion away from x̄_b (Eq. 4.2 / 4.7, errata).
    BaseMotion {
        /// Weight (1/m²).
        weight: f64,
    },
    /// `w (ρ1 − ρ_opt)²`: distance to the manipulability optimum (Eq. 4.5-4.6, errata);
    /// where ρ_opt does not exist (`|h| ≥ d_opt`), ρ_min (Listing 5.1).
    ManipulabilityOptimum {
        /// Weight (1/m²).
        weight: f64,
    },
    /// `w (ρ1 − (ρ_min + ρ_max)/2)²`: centring of the reach in its workspace limits
    /// (Eq. 3.6 / 3.17). ρ1 fixes the elbow angle at a given height, so this is the
    /// joint-range centring of the elbow within its reachable range.
    ReachCentring {
        /// Weight (1/m²).
        weight: f64,
    },
    /// Spatial model only: joint-range centring of the arm's first (pan) joint, `q1 = ρ2`
    /// (Eq. 3.16-3.17), about `center` (rad; e.g. the middle of the joint's range). With θ
    /// fixed per call, ρ2 is the direction of r relative to the heading, and the term is the
    /// convex `w (n̂ · r)² = w ρ1² sin²(ρ2 − center)`, `n̂` the horizontal normal of the
    /// direction `θ + center`: the squared lateral distance of the EE from the ray along
    /// which q1 is centred (for |ρ2 − center| ≪ 1, `w ρ1² (ρ2 − center)²`).
    /// [`PlanarQpResolver::new`] rejects it (the planar model has no ρ2).
    PanCentring {
        /// Weight (1/m²).
        weight: f64,
        /// Centre of the pan joint's range, rad (relative to the base heading).
        center: f64,
    },
    /// `w (½ xᵀ H x + cᵀ x)` in the QP variables (planar: only `H[0][0]`, `c[0]` are used).
    Quadratic {
        /// Weight (≥ 0).
        weight: f64,
        /// Symmetric PSD Hessian.
        h: Matrix2<f64>,
        /// Linear term.
        c: Vector2<f64>,
    },
}

/// A linear constraint `lo ≤ aᵀ x ≤ hi` on the QP variables (planar: `a[0]` only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RhoConstraint {
    /// Row `a`.
    pub a: Vector2<f64>,
    /// Lower bound (finite; use a large negative number for "none").
    pub lo: f64,
    /// Upper bound (finite, ≥ lo).
    pub hi: f64,
}

fn validate(objectives: &[RhoObjective], constraints: &[RhoConstraint]) -> Result<(), MmError> {
    for o in objectives {
        match o {
            RhoObjective::BaseMotion { weight }
            | RhoObjective::ManipulabilityOptimum { weight }
            | RhoObjective::ReachCentring { weight } => check_non_negative("weight", *weight)?,
            RhoObjective::PanCentring { weight, center } => {
                check_non_negative("weight", *weight)?;
                check_finite("center", &[*center])?;
            }
            RhoObjective::Quadratic { weight, h, c } => {
                check_non_negative("weight", *weight)?;
                check_finite("H", h.as_slice())?;
                check_finite("c", c.as_slice())?;
                if (h[(0, 1)] - h[(1, 0)]).abs() > 1e-12
                    || h[(0, 0)] < 0.0
                    || h.determinant() < -1e-12
                {
                    return Err(MmError::InvalidParameter {
                        name: "H",
                        value: h.determinant(),
                        reason: "must be symmetric positive semidefinite",
                    });
                }
            }
        }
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

/// Backward-difference state of a planned base (for velocities/accelerations).
#[derive(Debug, Clone, Copy, Default)]
struct History {
    base: Option<Vector3<f64>>,
    vel: Vector3<f64>,
}

impl History {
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
    objectives: Vec<RhoObjective>,
    constraints: Vec<RhoConstraint>,
    qp: DenseQp,
    hist: History,
}

impl PlanarQpResolver {
    /// Builds the QP (allocates).
    ///
    /// # Errors
    /// Negative weights, a non-PSD `H`, `lo > hi`, no objective, or a clarabel setup error.
    pub fn new(
        map: PlanarRhoMap,
        base_reference: BaseReference,
        band: Band,
        objectives: &[RhoObjective],
        constraints: &[RhoConstraint],
    ) -> Result<Self, MmError> {
        validate(objectives, constraints)?;
        if objectives
            .iter()
            .any(|o| matches!(o, RhoObjective::PanCentring { .. }))
        {
            return Err(MmError::InvalidParameter {
                name: "objectives",
                value: f64::NAN,
                reason: "PanCentring needs the spatial model (the planar model has no ρ2)",
            });
        }
        let qp = DenseQp::new(1, &[NonnegativeConeT(2 + 2 * constraints.len())])?;
        Ok(Self {
            map,
            base_reference,
            band,
            objectives: objectives.to_vec(),
            constraints: constraints.to_vec(),
            qp,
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
            &[RhoObjective::BaseMotion { weight: 1.0 }],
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
        let band = match self.band {
            Band::Manipulability => self.map.manipulability_band(y)?,
            Band::WorkspaceLimits => self.map.rho_bounds(y)?,
        };
        let limits = self.map.rho_bounds(y)?;
        check_finite("base_pose", measurement.base_pose.as_slice())?;
        let xb_bar = match (self.base_reference, self.hist.base) {
            (BaseReference::LastPlanned, Some(b)) => b.x,
            _ => measurement.base_pose.x,
        };
        let d = self.map.model().d();
        let opt = self.map.rho_opt(y)?.unwrap_or(self.map.limits().rho_min());
        let (mut p, mut c) = (0.0, 0.0);
        for o in &self.objectives {
            let (w, t) = match *o {
                RhoObjective::BaseMotion { weight } => (weight, x - d - xb_bar),
                RhoObjective::ManipulabilityOptimum { weight } => (weight, opt),
                RhoObjective::ReachCentring { weight } => (weight, 0.5 * (limits[0] + limits[1])),
                RhoObjective::Quadratic { weight, h, c: cc } => {
                    p += weight * h[(0, 0)];
                    c += weight * cc[0];
                    continue;
                }
                // Rejected by `new`.
                RhoObjective::PanCentring { .. } => continue,
            };
            p += 2.0 * w;
            c -= 2.0 * w * t;
        }
        if p <= 0.0 {
            return Err(MmError::InvalidParameter {
                name: "objective curvature",
                value: p,
                reason: "the weighted objective must be strictly convex in ρ",
            });
        }
        self.qp.set_p(0, 0, p);
        self.qp.set_c(0, c);
        self.qp.set_a(0, 0, 1.0);
        self.qp.set_b(0, band[1]);
        self.qp.set_a(1, 0, -1.0);
        self.qp.set_b(1, -band[0]);
        for (k, con) in self.constraints.iter().enumerate() {
            self.qp.set_a(2 + 2 * k, 0, con.a.x);
            self.qp.set_b(2 + 2 * k, con.hi);
            self.qp.set_a(3 + 2 * k, 0, -con.a.x);
            self.qp.set_b(3 + 2 * k, -con.lo);
        }
        self.qp.solve()?;
        let rho = self.qp.solution()[0].clamp(band[0], band[1]);
        let x_b = self.map.base_of_rho(x, rho)?;
        let (vb, ab) = self.hist.step(Vector3::new(x_b, 0.0, 0.0), dt);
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
    }
}

/// QP resolver for the spatial model (variables r = horizontal reach vector in W).
#[derive(Debug)]
pub struct SpatialQpResolver {
    map: SpatialRhoMap,
    base_reference: BaseReference,
    heading: HeadingPolicy,
    band: Band,
    objectives: Vec<RhoObjective>,
    constraints: Vec<RhoConstraint>,
    qp: DenseQp,
    hist: History,
}

impl SpatialQpResolver {
    /// Builds the QP (allocates).
    ///
    /// # Errors
    /// As [`PlanarQpResolver::new`]; a non-finite fixed heading.
    pub fn new(
        map: SpatialRhoMap,
        base_reference: BaseReference,
        heading: HeadingPolicy,
        band: Band,
        objectives: &[RhoObjective],
        constraints: &[RhoConstraint],
    ) -> Result<Self, MmError> {
        validate(objectives, constraints)?;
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
            objectives: objectives.to_vec(),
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
            &[RhoObjective::BaseMotion { weight: 1.0 }],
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
        let opt = self.map.rho1_opt(z)?.unwrap_or(self.map.limits().rho_min());
        let mut P = Matrix2::zeros();
        let mut c = Vector2::zeros();
        let uut = u * u.transpose();
        for o in &self.objectives {
            match *o {
                RhoObjective::BaseMotion { weight } => {
                    P += Matrix2::identity() * (2.0 * weight);
                    c -= rbar * (2.0 * weight);
                }
                RhoObjective::ManipulabilityOptimum { weight } => {
                    P += uut * (2.0 * weight);
                    c -= u * (2.0 * weight * opt);
                }
                RhoObjective::ReachCentring { weight } => {
                    P += uut * (2.0 * weight);
                    c -= u * (weight * (limits[0] + limits[1]));
                }
                RhoObjective::PanCentring { weight, center } => {
                    let (s, co) = (theta + center).sin_cos();
                    let n = Vector2::new(-s, co);
                    P += n * n.transpose() * (2.0 * weight);
                }
                RhoObjective::Quadratic { weight, h, c: cc } => {
                    P += h * weight;
                    c += cc * weight;
                }
            }
        }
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
