//! Redundancy-parameter maps of the thesis' models (§3.1.1, §3.2.1) and their bounds (Eq.
//! 3.6, 3.17, 4.6), with the corrections of docs/thesis.md ("Corrected equations" and
//! "Redundancy resolution") fixed.
//!
//! # Planar model ([`PlanarRhoMap`])
//! * Eq. (3.4): `ρ = x_WE − (x_b + d)`, the horizontal reach of the arm (the thesis writes it
//!   for d = 0).
//! * Eq. (3.5): `x_b = x_WE − ρ − d`; the arm target is then `p_AE = (ρ, y_WE − h)`.
//! * Eq. (3.6), **typo in the thesis** (`0 > ρ < …`, height from the floor): we use
//!   `ρ_min ≤ ρ ≤ sqrt((l1 + l2 − margin)² − (y − h)²)`, the height measured from the arm
//!   base and the outer circle shrunk by a margin (the thesis asks for a limit "slightly
//!   smaller than the actual workspace" to avoid the boundary singularity). For unequal links
//!   the inner circle also bounds ρ from below: `ρ ≥ sqrt((|l1 − l2| + margin)² − (y − h)²)`.
//!
//! # Spatial model ([`SpatialRhoMap`])
//! * Eq. (3.16): `ρ1 = |p_WE − p_WA|` horizontally, `ρ3 = atan2(y_WE − y_a, x_WE − x_a)`,
//!   `ρ2 = ρ3 − θ` (wrapped to (−π, π], Eq. 3.17).
//! * Eq. (3.17), **typo as in 3.6**: `ρ_min ≤ ρ1 ≤ sqrt((l2 + l3 − margin)² − (z − l1)²)` —
//!   the height is measured from the **shoulder** (l1 = shoulder height above the ground),
//!   not from the floor.
//! * Eq. (3.18), **typo in the thesis**: what it gives is the arm base in W (Eq. 3.19),
//!   `p_WA = (x_WE − ρ1 cos ρ3, y_WE − ρ1 sin ρ3, 0)`, then `p_WB = p_WA − d (cos θ, sin θ)`.
//!   The EE in the arm frame is `p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z_WE)` (A lies on the ground
//!   plane, see [`crate::spatial`]); `q1 = ρ2` and (q2, q3) follow from the 2-link IK in the
//!   vertical plane.
//! * Definition 6 of the thesis fixes θ = 0 (ρ3 = ρ2); here θ stays an input — θ = 0 is one
//!   resolver policy.
//!
//! # Manipulability band (Eq. 4.5-4.6)
//! `d_opt = sqrt(l1² + l2²)` (planar; `sqrt(l2² + l3²)` spatial) is the distance shoulder → EE
//! at which the elbow is at ±90°. Eq. (4.6), **typo in the thesis** (it drops the square of
//! d_opt): `ρ_opt(y) = sqrt(d_opt² − (y − h)²)`; the band is
//! `[ρ_opt − Δ, ρ_opt + Δ] ∩ [ρ_lo, ρ_hi]` where `[ρ_lo, ρ_hi]` are the bounds above; if
//! `|y − h| ≥ d_opt` the band is `[ρ_min, ρ_min + Δ] ∩ [ρ_lo, ρ_hi]` (text and Listing 5.1
//! agree). If the intersection is empty (possible only for Δ smaller than the gap), the band
//! collapses to the bound nearest to it.
//!
//! The `*_jet` methods return the same bounds and band edges with their first two
//! derivatives with respect to the EE height ([`EdgeJet`]), for resolvers that hold ρ at an
//! edge and need its velocity and acceleration (chain rule through the height).
//!
//! Real-time safe: yes (no allocation).
#![allow(non_snake_case)]

use crate::analytic_ik::{spatial_vertical_ik, two_link_ik, Elbow};
use crate::planar::PlanarModel;
use crate::spatial::SpatialModel;
use mm_core::validate::{check_finite, check_non_negative, check_positive};
use mm_core::{MmError, Rho};
use nalgebra::{Vector2, Vector3};

/// Wraps an angle to (−π, π] (re-exported from `mm_core::motion`, its one definition).
pub use mm_core::motion::wrap_angle;

/// Limits of the horizontal-reach redundancy parameter (ρ of the planar model, ρ1 of the
/// spatial one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RhoLimits {
    rho_min: f64,
    margin: f64,
    delta: f64,
}

impl Default for RhoLimits {
    /// [`RhoLimits::thesis_planar`].
    fn default() -> Self {
        Self::thesis_planar()
    }
}

impl RhoLimits {
    /// Validated limits: `rho_min` (m, > 0) the lower bound ρ_min; `margin` (m, ≥ 0) how far
    /// the upper bound stays inside the outer workspace circle (and the lower bound outside
    /// the inner one); `delta` (m, ≥ 0) the half-width Δ of the manipulability band (Eq. 4.6).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] if a value is out of range or not finite.
    pub fn new(rho_min: f64, margin: f64, delta: f64) -> Result<Self, MmError> {
        check_positive("rho_min", rho_min)?;
        check_non_negative("margin", margin)?;
        check_non_negative("delta", delta)?;
        Ok(Self {
            rho_min,
            margin,
            delta,
        })
    }

    /// The thesis simulation (Listing 5.1): ρ_min = 1 m (`lb = 1`), Δ = 1.5 m (`offset`), and
    /// our margin 0.01 m (the listing uses none; the text asks for one). Fits the planar model
    /// with l1 = l2 = 3.5 m.
    pub fn thesis_planar() -> Self {
        Self {
            rho_min: 1.0,
            margin: 0.01,
            delta: 1.5,
        }
    }

    /// Our defaults for the spatial UR10 model (the thesis states none for its experiments):
    /// ρ_min = 0.3 m, margin 0.01 m, Δ = 0.2 m.
    pub fn spatial_default() -> Self {
        Self {
            rho_min: 0.3,
            margin: 0.01,
            delta: 0.2,
        }
    }

    /// Lower bound ρ_min, m.
    pub fn rho_min(&self) -> f64 {
        self.rho_min
    }
    /// Margin inside the workspace boundary, m.
    pub fn margin(&self) -> f64 {
        self.margin
    }
    /// Half-width Δ of the manipulability band, m.
    pub fn delta(&self) -> f64 {
        self.delta
    }
}

/// The reach geometry of a 2-link arm around its shoulder with limits: shared by both maps.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ReachBounds {
    outer: f64,
    inner: f64,
    d_opt: f64,
    limits: RhoLimits,
}

impl ReachBounds {
    fn new(outer: f64, inner: f64, d_opt: f64, limits: RhoLimits) -> Result<Self, MmError> {
        if limits.rho_min >= outer - limits.margin {
            return Err(MmError::InvalidParameter {
                name: "rho_min",
                value: limits.rho_min,
                reason: "must be < arm reach − margin",
            });
        }
        if inner + limits.margin >= outer - limits.margin {
            return Err(MmError::InvalidParameter {
                name: "margin",
                value: limits.margin,
                reason: "must be < the shorter link length",
            });
        }
        Ok(Self {
            outer,
            inner,
            d_opt,
            limits,
        })
    }

    /// `[ρ_lo, ρ_hi]` at height `dz` above the shoulder, with height derivatives.
    fn bounds_jet(&self, dz: f64) -> Result<[EdgeJet; 2], MmError> {
        check_finite("height", &[dz])?;
        let r_out = self.outer - self.limits.margin;
        let r_in = self.inner + self.limits.margin;
        let mut lo = EdgeJet::constant(self.limits.rho_min);
        if r_in * r_in - dz * dz > 0.0 {
            let inner = EdgeJet::circle(r_in, dz);
            if inner.value > lo.value {
                lo = inner;
            }
        }
        // |(ρ_lo, dz)| > r_out, compared squared (no hypot on the reachable path).
        if lo.value * lo.value + dz * dz > r_out * r_out {
            return Err(MmError::Unreachable {
                distance: lo.value.hypot(dz) - r_out,
            });
        }
        let hi = EdgeJet::circle(r_out, dz);
        Ok([lo, if hi.value >= lo.value { hi } else { lo }])
    }

    fn rho_opt_jet(&self, dz: f64) -> Result<Option<EdgeJet>, MmError> {
        check_finite("height", &[dz])?;
        Ok(if dz.abs() < self.d_opt {
            Some(EdgeJet::circle(self.d_opt, dz))
        } else {
            None
        })
    }

    fn band_jet(&self, dz: f64) -> Result<[EdgeJet; 2], MmError> {
        let bounds = self.bounds_jet(dz)?;
        self.band_jet_in(dz, bounds)
    }

    /// `(bounds, band)` at `dz` with one evaluation of the bounds.
    fn bounds_and_band(&self, dz: f64) -> Result<([f64; 2], [f64; 2]), MmError> {
        let bounds = self.bounds_jet(dz)?;
        Ok((values(bounds), values(self.band_jet_in(dz, bounds)?)))
    }

    /// The band of Eq. (4.6) inside the given bounds `[lo, hi]` (those of `dz`).
    fn band_jet_in(&self, dz: f64, [lo, hi]: [EdgeJet; 2]) -> Result<[EdgeJet; 2], MmError> {
        let delta = self.limits.delta;
        let (a, b) = match self.rho_opt_jet(dz)? {
            Some(opt) => (opt.shifted(-delta), opt.shifted(delta)),
            None => (
                EdgeJet::constant(self.limits.rho_min),
                EdgeJet::constant(self.limits.rho_min + delta),
            ),
        };
        let a = if a.value >= lo.value { a } else { lo };
        let b = if b.value <= hi.value { b } else { hi };
        Ok(if a.value <= b.value {
            [a, b]
        } else if b.value < lo.value {
            [lo, lo]
        } else {
            [hi, hi]
        })
    }

    fn bounds(&self, dz: f64) -> Result<[f64; 2], MmError> {
        self.bounds_jet(dz).map(values)
    }

    fn rho_opt(&self, dz: f64) -> Result<Option<f64>, MmError> {
        Ok(self.rho_opt_jet(dz)?.map(|j| j.value))
    }

    fn band(&self, dz: f64) -> Result<[f64; 2], MmError> {
        self.band_jet(dz).map(values)
    }
}

/// The values `[lo, hi]` (m) of an interval's two edges.
pub fn values(edges: [EdgeJet; 2]) -> [f64; 2] {
    [edges[0].value, edges[1].value]
}

/// An edge of a ρ interval (a bound or a band edge, m) as a function of the EE height h,
/// with its first two derivatives: `value` (m), `d1 = dρ/dh` (1), `d2 = d²ρ/dh²` (1/m).
///
/// Each edge is piecewise either a constant (ρ_min, ρ_min + Δ) or a circle
/// `sqrt(R² − (h − h0)²) (± Δ)`, whose derivatives are `−(h − h0)/s` and `−R²/s³`
/// (`s` = the square root). Where the active piece switches (e.g. ρ_opt − Δ meets ρ_min) the
/// derivatives are those of the piece the value comparison selects; the band also jumps at
/// `|h − h0| = d_opt` (Eq. 4.6 and Listing 5.1 switch to `[ρ_min, ρ_min + Δ]` there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeJet {
    /// The edge, m.
    pub value: f64,
    /// First derivative with respect to the height, dimensionless.
    pub d1: f64,
    /// Second derivative with respect to the height, 1/m.
    pub d2: f64,
}

impl EdgeJet {
    fn constant(value: f64) -> Self {
        Self {
            value,
            d1: 0.0,
            d2: 0.0,
        }
    }

    /// `sqrt(r² − dz²)` and its derivatives; callers guarantee `|dz| < r`.
    fn circle(r: f64, dz: f64) -> Self {
        let s = (r * r - dz * dz).max(0.0).sqrt();
        Self {
            value: s,
            d1: -dz / s,
            d2: -r * r / (s * s * s),
        }
    }

    fn shifted(self, by: f64) -> Self {
        Self {
            value: self.value + by,
            ..self
        }
    }
}

/// ρ map and bounds of the planar model (Eq. 3.4-3.6, 4.6; errata fixed, see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarRhoMap {
    model: PlanarModel,
    reach: ReachBounds,
}

impl PlanarRhoMap {
    /// The map of `model` with `limits`.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] if `rho_min ≥ l1 + l2 − margin` (no height would be
    /// feasible) or `2·margin ≥ 2·min(l1, l2)` (the margin closes the workspace annulus).
    pub fn new(model: PlanarModel, limits: RhoLimits) -> Result<Self, MmError> {
        let reach = ReachBounds::new(model.reach(), model.inner_reach(), model.d_opt(), limits)?;
        Ok(Self { model, reach })
    }

    /// The model.
    pub fn model(&self) -> &PlanarModel {
        &self.model
    }

    /// The limits.
    pub fn limits(&self) -> &RhoLimits {
        &self.reach.limits
    }

    /// Eq. (3.4): the EE position `p_WE = (x, y)` (m) and `ρ = x_WE − (x_b + d)` (m) of a
    /// configuration `q = [q1, q2, x_b]`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `q` contains NaN/inf.
    pub fn rho_of_q(&self, q: &[f64; 3]) -> Result<(Vector2<f64>, f64), MmError> {
        let p = self.model.fk(q)?;
        Ok((p, self.rho_of_ee(p.x, q[2])?))
    }

    /// Eq. (3.4) for a known EE position: `ρ = x_WE − (x_b + d)` (m) from `x_WE` and the
    /// base position `x_b` (m), without forward kinematics.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn rho_of_ee(&self, x_WE: f64, x_b: f64) -> Result<f64, MmError> {
        check_finite("x_WE, x_b", &[x_WE, x_b])?;
        Ok(x_WE - (x_b + self.model.d()))
    }

    /// Eq. (3.5), errata (d included): the base position `x_b = x_WE − ρ − d` (m).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf input.
    pub fn base_of_rho(&self, x_WE: f64, rho: f64) -> Result<f64, MmError> {
        check_finite("x_WE, rho", &[x_WE, rho])?;
        Ok(x_WE - rho - self.model.d())
    }

    /// The arm target `p_AE = (ρ, y_WE − h)` (m, arm frame) of an EE position `p_WE` and ρ.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf input.
    pub fn arm_target(&self, p_WE: &Vector2<f64>, rho: f64) -> Result<Vector2<f64>, MmError> {
        check_finite("p_WE", p_WE.as_slice())?;
        check_finite("rho", &[rho])?;
        Ok(Vector2::new(rho, p_WE.y - self.model.h()))
    }

    /// The full configuration `q = [q1, q2, x_b]` that puts the EE at `p_WE` (m, in W) with
    /// reach ρ (m) on the given elbow branch: Eq. (3.5) for the base, the 2-link IK for the
    /// arm. ρ is not clamped to the bounds; a ρ outside the workspace at this height gives
    /// [`MmError::Unreachable`].
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf, else as [`two_link_ik`].
    pub fn q_of_rho(
        &self,
        p_WE: &Vector2<f64>,
        rho: f64,
        elbow: Elbow,
    ) -> Result<[f64; 3], MmError> {
        let p_AE = self.arm_target(p_WE, rho)?;
        let x_b = self.base_of_rho(p_WE.x, rho)?;
        let qa = two_link_ik(self.model.l1(), self.model.l2(), &p_AE, elbow)?;
        Ok([qa.x, qa.y, x_b])
    }

    /// Eq. (3.6), errata fixed: `[ρ_lo, ρ_hi]` (m) at EE height `y` (m, in W).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf; [`MmError::Unreachable`] if no admissible ρ exists
    /// at this height, with `distance = hypot(ρ_lo, y − h) − (l1 + l2 − margin)` (m): how far
    /// the nearest admissible point `(ρ_lo, y)` lies outside the usable workspace.
    pub fn rho_bounds(&self, y: f64) -> Result<[f64; 2], MmError> {
        self.reach.bounds(y - self.model.h())
    }

    /// Eq. (4.6), errata fixed: the manipulability-optimal reach `ρ_opt = sqrt(d_opt² − (y −
    /// h)²)` (m), or `None` when `|y − h| ≥ d_opt`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn rho_opt(&self, y: f64) -> Result<Option<f64>, MmError> {
        self.reach.rho_opt(y - self.model.h())
    }

    /// Eq. (4.6), errata fixed: the manipulability band (m) at EE height `y` (m), inside
    /// [`PlanarRhoMap::rho_bounds`].
    ///
    /// # Errors
    /// As [`PlanarRhoMap::rho_bounds`].
    pub fn manipulability_band(&self, y: f64) -> Result<[f64; 2], MmError> {
        self.reach.band(y - self.model.h())
    }

    /// [`PlanarRhoMap::rho_bounds`] with the first two derivatives of each bound with
    /// respect to the EE height `y` (for the velocity/acceleration of a ρ held at a bound).
    ///
    /// # Errors
    /// As [`PlanarRhoMap::rho_bounds`].
    pub fn rho_bounds_jet(&self, y: f64) -> Result<[EdgeJet; 2], MmError> {
        self.reach.bounds_jet(y - self.model.h())
    }

    /// [`PlanarRhoMap::manipulability_band`] with the first two derivatives of each edge
    /// with respect to the EE height `y`.
    ///
    /// # Errors
    /// As [`PlanarRhoMap::rho_bounds`].
    pub fn manipulability_band_jet(&self, y: f64) -> Result<[EdgeJet; 2], MmError> {
        self.reach.band_jet(y - self.model.h())
    }

    /// A [`Rho`] record for reach ρ at height `y`: `value = [ρ, 0, 0]`, the bounds and the
    /// band.
    ///
    /// # Errors
    /// As [`PlanarRhoMap::rho_bounds`]; [`MmError::NonFinite`] for a NaN/inf ρ.
    pub fn rho_record(&self, rho: f64, y: f64) -> Result<Rho, MmError> {
        check_finite("rho", &[rho])?;
        let (limits, band) = self.reach.bounds_and_band(y - self.model.h())?;
        Ok(Rho {
            value: [rho, 0.0, 0.0],
            limits,
            band,
        })
    }
}

/// ρ maps and bounds of the spatial model (Eq. 3.16-3.19, 4.6; errata fixed, see the
/// [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialRhoMap {
    model: SpatialModel,
    reach: ReachBounds,
}

impl SpatialRhoMap {
    /// The map of `model` with `limits` (on ρ1).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] if `rho_min ≥ l2 + l3 − margin` or the margin closes the
    /// workspace shell (`2·margin ≥ 2·min(l2, l3)`).
    pub fn new(model: SpatialModel, limits: RhoLimits) -> Result<Self, MmError> {
        let reach = ReachBounds::new(model.reach(), model.inner_reach(), model.d_opt(), limits)?;
        Ok(Self { model, reach })
    }

    /// The model.
    pub fn model(&self) -> &SpatialModel {
        &self.model
    }

    /// The limits (on ρ1).
    pub fn limits(&self) -> &RhoLimits {
        &self.reach.limits
    }

    /// Eq. (3.16): the EE position `p_WE` (m) and `[ρ1, ρ2, ρ3]` (m, rad, rad) of
    /// `q = [q1, q2, q3, x_b, y_b, θ]`. `ρ3 = atan2(…) ∈ (−π, π]`, `ρ2 = wrap(ρ3 − θ) ∈ (−π,
    /// π]`; when the EE is exactly above A (ρ1 = 0), `ρ3 = 0`.
    ///
    /// For a configuration reaching forward (`l2 cos q2 + l3 cos(q2+q3) > 0`), `ρ2 ≡ q1`
    /// (mod 2π) and ρ1 is the horizontal reach.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `q` contains NaN/inf.
    pub fn rho_of_q(&self, q: &[f64; 6]) -> Result<(Vector3<f64>, [f64; 3]), MmError> {
        let p = self.model.fk(q)?;
        Ok((p, self.rho_of_ee(&p, &Vector3::new(q[3], q[4], q[5]))?))
    }

    /// Eq. (3.16) for a known EE position: `[ρ1, ρ2, ρ3]` (m, rad, rad) from `p_WE` (m, W)
    /// and the base pose `(x_b, y_b, θ)` (m, m, rad), without forward kinematics.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn rho_of_ee(&self, p_WE: &Vector3<f64>, base: &Vector3<f64>) -> Result<[f64; 3], MmError> {
        check_finite("p_WE", p_WE.as_slice())?;
        let a = self.model.arm_base_W(base.x, base.y, base.z)?;
        let (dx, dy) = (p_WE.x - a.x, p_WE.y - a.y);
        let rho1 = dx.hypot(dy);
        let rho3 = dy.atan2(dx);
        let rho2 = wrap_angle(rho3 - base.z);
        Ok([rho1, rho2, rho3])
    }

    /// Eq. (3.19) (Eq. 3.18 is a typo for its first line): the base pose `(x_b, y_b, θ)` (m,
    /// m, rad) that puts the arm base at horizontal distance ρ1 (m) from the EE in the
    /// direction `ρ3 = ρ2 + θ`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn base_of_rho(
        &self,
        p_WE: &Vector3<f64>,
        rho1: f64,
        rho2: f64,
        theta: f64,
    ) -> Result<Vector3<f64>, MmError> {
        check_finite("p_WE", p_WE.as_slice())?;
        check_finite("rho1, rho2, theta", &[rho1, rho2, theta])?;
        let (s3, c3) = (rho2 + theta).sin_cos();
        let (st, ct) = theta.sin_cos();
        let x_a = p_WE.x - rho1 * c3;
        let y_a = p_WE.y - rho1 * s3;
        Ok(Vector3::new(
            x_a - self.model.d() * ct,
            y_a - self.model.d() * st,
            theta,
        ))
    }

    /// The arm target `p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z_WE)` (m, arm frame; the docs/thesis.md
    /// reading of Eq. 3.18).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn arm_target(
        &self,
        p_WE: &Vector3<f64>,
        rho1: f64,
        rho2: f64,
    ) -> Result<Vector3<f64>, MmError> {
        check_finite("p_WE", p_WE.as_slice())?;
        check_finite("rho1, rho2", &[rho1, rho2])?;
        let (s2, c2) = rho2.sin_cos();
        Ok(Vector3::new(rho1 * c2, rho1 * s2, p_WE.z))
    }

    /// The full configuration `q = [q1, q2, q3, x_b, y_b, θ]` for EE position `p_WE` (m, in
    /// W), redundancy parameters ρ1 (m), ρ2 (rad), base heading θ (rad) and elbow branch:
    /// base from Eq. (3.19), `q1 = ρ2`, (q2, q3) from the 2-link IK of (ρ1, z − l1). ρ1 is not
    /// clamped to the bounds.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf; [`MmError::Unreachable`] if (ρ1, z) is outside the
    /// arm's workspace (distance to the shell around the shoulder, m); [`MmError::Singular`]
    /// only for `ρ1 = 0` with `z = l1` and l2 = l3.
    pub fn q_of_rho(
        &self,
        p_WE: &Vector3<f64>,
        rho1: f64,
        rho2: f64,
        theta: f64,
        elbow: Elbow,
    ) -> Result<[f64; 6], MmError> {
        let b = self.base_of_rho(p_WE, rho1, rho2, theta)?;
        let q23 = spatial_vertical_ik(&self.model, rho1, p_WE.z, elbow)?;
        Ok([rho2, q23.x, q23.y, b.x, b.y, b.z])
    }

    /// Eq. (3.17), errata fixed: `[ρ1_lo, ρ1_hi]` (m) at EE height `z` (m, in W), the height
    /// measured from the shoulder (`z − l1`).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf; [`MmError::Unreachable`] as in
    /// [`PlanarRhoMap::rho_bounds`], around the shoulder.
    pub fn rho1_bounds(&self, z: f64) -> Result<[f64; 2], MmError> {
        self.reach.bounds(z - self.model.l1())
    }

    /// Eq. (4.6) for the vertical-plane arm: `ρ1_opt = sqrt(d_opt² − (z − l1)²)` (m) with
    /// `d_opt = sqrt(l2² + l3²)`, or `None` when `|z − l1| ≥ d_opt`.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf.
    pub fn rho1_opt(&self, z: f64) -> Result<Option<f64>, MmError> {
        self.reach.rho_opt(z - self.model.l1())
    }

    /// Eq. (4.6) for the vertical-plane arm: the manipulability band on ρ1 (m) at EE height
    /// `z` (m), inside [`SpatialRhoMap::rho1_bounds`].
    ///
    /// # Errors
    /// As [`SpatialRhoMap::rho1_bounds`].
    pub fn manipulability_band(&self, z: f64) -> Result<[f64; 2], MmError> {
        self.reach.band(z - self.model.l1())
    }

    /// [`SpatialRhoMap::rho1_bounds`] with the first two derivatives of each bound with
    /// respect to the EE height `z`.
    ///
    /// # Errors
    /// As [`SpatialRhoMap::rho1_bounds`].
    pub fn rho1_bounds_jet(&self, z: f64) -> Result<[EdgeJet; 2], MmError> {
        self.reach.bounds_jet(z - self.model.l1())
    }

    /// [`SpatialRhoMap::manipulability_band`] with the first two derivatives of each edge
    /// with respect to the EE height `z`.
    ///
    /// # Errors
    /// As [`SpatialRhoMap::rho1_bounds`].
    pub fn manipulability_band_jet(&self, z: f64) -> Result<[EdgeJet; 2], MmError> {
        self.reach.band_jet(z - self.model.l1())
    }

    /// A [`Rho`] record: `value = [ρ1, ρ2, ρ2 + θ]`, the ρ1 bounds and band at height `z`.
    ///
    /// # Errors
    /// As [`SpatialRhoMap::rho1_bounds`]; [`MmError::NonFinite`] for NaN/inf.
    pub fn rho_record(&self, rho1: f64, rho2: f64, theta: f64, z: f64) -> Result<Rho, MmError> {
        check_finite("rho1, rho2, theta", &[rho1, rho2, theta])?;
        let (limits, band) = self.reach.bounds_and_band(z - self.model.l1())?;
        Ok(Rho {
            value: [rho1, rho2, rho2 + theta],
            limits,
            band,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap_angle(0.25)) == 0.25);
    }

    #[test]
    fn limits_reject_invalid_values() {
        assert!(RhoLimits::new(0.0, 0.01, 1.0).is_err());
        assert!(RhoLimits::new(1.0, -0.01, 1.0).is_err());
        assert!(RhoLimits::new(1.0, 0.01, f64::NAN).is_err());
        let too_big = RhoLimits::new(7.0, 0.01, 1.0).unwrap();
        assert!(PlanarRhoMap::new(PlanarModel::default(), too_big).is_err());
    }

    #[test]
    fn thesis_band_at_floor_height_is_centred_on_d_opt() {
        let map = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
        let d_opt = 3.5 * 2f64.sqrt();
        let [a, b] = map.manipulability_band(0.0).unwrap();
        assert!((a - (d_opt - 1.5)).abs() < 1e-12 && (b - (d_opt + 1.5)).abs() < 1e-12);
    }
}
