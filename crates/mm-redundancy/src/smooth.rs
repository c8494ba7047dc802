//! Smooth base/arm handover (beyond the thesis; §7.1 asks for "smooth transitions between
//! the base and arm movements", §6.1.1 / E1 shows the jump and oscillation the hard clamp
//! of Eq. 4.7 causes when the arm reaches its limit and the base takes over).
//!
//! Spatial model ([`SmoothHandover`]), θ fixed by the [`HeadingPolicy`]; the planar model
//! ([`PlanarSmoothHandover`]) is the same law in one dimension (`û = +x`, `u = ẋ_WE`,
//! `ρ = x_WE − x_WA`). The resolver keeps the planned arm base
//! `p_WA` (horizontal, W) as its state and moves it with the **radial** part of the EE
//! velocity, weighted by a smooth share `s ∈ [0, 1]`:
//!
//! ```text
//! r = p_WE,xy − p_WA,   ρ1 = |r|,   û = r/ρ1,   u = û · ṗ_WE,xy      (radial EE speed)
//! ṗ_WA = s(ρ1, u) u û,        ρ̇1 = (1 − s) u
//! s = ½(1 + σ) S((ρ1 − (ρ_hi − w))/w) + ½(1 − σ) S(((ρ_lo + w) − ρ1)/w),  σ = tanh(u/v_ε)
//! ```
//! `S(x) = 6x⁵ − 15x⁴ + 10x³` (clamped to [0, 1]) is the C² "smootherstep": deep inside the
//! band (more than `w` from its edges) the base stands still exactly as with the thesis'
//! resolver; within `w` of the edge the arm moves towards, the base takes over gradually and
//! has taken all of the radial motion at the edge (ρ̇1 = 0 there), so ρ1 never leaves the
//! band. σ blends the outward (upper edge) and inward (lower edge) cases smoothly, so `s u`
//! is a smooth function of (ρ1, u): the split is C¹ in time (C² for a C² reference) instead of
//! having velocity jumps at the handover. Tangential EE motion is taken by the arm (ρ3
//! turns), as in the analytic resolver.
//!
//! The arm base is integrated with explicit Euler over `dt` (`dt > 0` required); positions are
//! then recomputed from it, so `FK(split) = target` holds exactly, and the split velocity and
//! acceleration are the law's own (`p̈_WA` by the chain rule), with `base + arm = EE` exactly.
//! A safety projection keeps ρ1 in the band if the band itself moves (EE height changes)
//! faster than the law follows; `flags.saturated` reports when it acted.
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::analytic::{ee_reference, spatial_split, AnalyticRhoMap, Band, HeadingPolicy};
use mm_core::validate::{check_finite, check_positive};
use mm_core::{Measurement, MmError, RedundancyResolver, Reference, Split};
use mm_core::{SplitFlags, TaskReference};
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::{Vector2, Vector3};

/// Smootherstep `S(x)` clamped to [0, 1] and its derivative.
fn smootherstep(x: f64) -> (f64, f64) {
    if x <= 0.0 {
        (0.0, 0.0)
    } else if x >= 1.0 {
        (1.0, 0.0)
    } else {
        let x2 = x * x;
        (
            x2 * x * (x * (6.0 * x - 15.0) + 10.0),
            30.0 * x2 * (1.0 - x) * (1.0 - x),
        )
    }
}

/// The handover share `s(ρ, u)` of the module docs with its partial derivatives
/// `(s, ∂s/∂ρ, ∂s/∂u)`, for zone width `width` (m) and blend speed `v_eps` (m/s).
pub fn share(width: f64, v_eps: f64, rho: f64, u: f64, band: [f64; 2]) -> (f64, f64, f64) {
    let w = width.min(0.5 * (band[1] - band[0])).max(1e-9);
    let (sh, dsh) = smootherstep((rho - (band[1] - w)) / w);
    let (sl, dsl) = smootherstep(((band[0] + w) - rho) / w);
    let sigma = (u / v_eps).tanh();
    let dsigma = (1.0 - sigma * sigma) / v_eps;
    let s = 0.5 * (1.0 + sigma) * sh + 0.5 * (1.0 - sigma) * sl;
    let ds_drho = 0.5 * (1.0 + sigma) * dsh / w - 0.5 * (1.0 - sigma) * dsl / w;
    let ds_du = 0.5 * dsigma * (sh - sl);
    (s, ds_drho, ds_du)
}

/// A model's ρ map as the smooth handover sees it: the law of the module docs runs on the
/// horizontal plane, with the planar model its restriction to the x axis (`û = +x`,
/// `ρ = x_WE − x_WA` signed). Implemented for [`SpatialRhoMap`] and [`PlanarRhoMap`];
/// [`Handover`] is generic over it.
pub trait HandoverRhoMap: AnalyticRhoMap {
    /// The horizontal part of a W vector the law moves in: `(x, y)` spatial, `(x, 0)`
    /// planar.
    fn horizontal(v: &Vector3<f64>) -> Vector2<f64>;

    /// The arm base `p_WA` (horizontal, W) and heading θ of the measured base pose
    /// `(x, y, θ)` with the heading policy.
    fn arm_base(&self, base_pose: &Vector3<f64>, heading: HeadingPolicy) -> (Vector2<f64>, f64);

    /// Whether the direction û turns with the reach vector (spatial) or is fixed (planar:
    /// `+x`, so `û̇ = 0`).
    const TURNS: bool;

    /// The reach ρ and direction û of the arm base `pa` to the EE `p` (horizontal, W), and
    /// the arm base; the spatial map moves a degenerate one (|p − pa| < 1e-9) onto the
    /// inner edge along the heading θ.
    fn radial(
        pa: Vector2<f64>,
        p: Vector2<f64>,
        theta: f64,
        band: [f64; 2],
    ) -> (Vector2<f64>, Vector2<f64>, f64, Vector2<f64>);

    /// `rv` projected onto the band (`true` if it moved).
    fn project(rv: Vector2<f64>, band: [f64; 2]) -> (Vector2<f64>, bool);

    /// Writes the split for the EE reference `r`, heading θ, arm-base-to-EE vector `rv` and
    /// the arm base's velocity and acceleration `va`, `aa` (horizontal, W).
    ///
    /// # Errors
    /// The map's errors.
    #[allow(clippy::too_many_arguments)]
    fn write_split(
        &self,
        r: &TaskReference,
        theta: f64,
        rv: Vector2<f64>,
        va: Vector2<f64>,
        aa: Vector2<f64>,
        band: [f64; 2],
        split: &mut Split,
    ) -> Result<(), MmError>;
}

/// The smooth-handover resolver of the module docs, generic over the model's ρ map:
/// [`SmoothHandover`] (spatial) and [`PlanarSmoothHandover`]. State: the planned arm base
/// `p_WA` and the heading.
#[derive(Debug, Clone)]
pub struct Handover<M> {
    map: M,
    heading: HeadingPolicy,
    band: Band,
    width: f64,
    v_eps: f64,
    state: Option<(Vector2<f64>, f64)>,
}

/// [`Handover`] on the spatial model, θ fixed by the [`HeadingPolicy`].
pub type SmoothHandover = Handover<SpatialRhoMap>;

/// [`Handover`] on the planar model `q = [q1, q2, x_b]` (the same law in one dimension).
/// Split as [`crate::PlanarAnalyticResolver`].
pub type PlanarSmoothHandover = Handover<PlanarRhoMap>;

impl Handover<SpatialRhoMap> {
    /// A resolver on `map`; `width` (m, > 0) is the handover zone `w` inside each edge of the
    /// band (clipped to half the band), `v_eps` (m/s, > 0) the speed scale of the
    /// outward/inward blend σ.
    ///
    /// # Errors
    /// Non-positive `width` or `v_eps`, non-finite fixed heading.
    pub fn new(
        map: SpatialRhoMap,
        heading: HeadingPolicy,
        band: Band,
        width: f64,
        v_eps: f64,
    ) -> Result<Self, MmError> {
        if let HeadingPolicy::Fixed(th) = heading {
            check_finite("heading", &[th])?;
        }
        Handover::with(map, heading, band, width, v_eps)
    }
}

impl Handover<PlanarRhoMap> {
    /// A resolver on `map`; `width` (m, > 0) and `v_eps` (m/s, > 0) as in
    /// [`SmoothHandover::new`].
    ///
    /// # Errors
    /// Non-positive `width` or `v_eps`.
    pub fn new(map: PlanarRhoMap, band: Band, width: f64, v_eps: f64) -> Result<Self, MmError> {
        Handover::with(map, HeadingPolicy::Fixed(0.0), band, width, v_eps)
    }
}

impl<M: HandoverRhoMap> Handover<M> {
    fn with(
        map: M,
        heading: HeadingPolicy,
        band: Band,
        width: f64,
        v_eps: f64,
    ) -> Result<Self, MmError> {
        check_positive("width", width)?;
        check_positive("v_eps", v_eps)?;
        Ok(Self {
            map,
            heading,
            band,
            width,
            v_eps,
            state: None,
        })
    }

    /// The share `s` of the radial EE speed `u` (m/s) the base takes at reach `rho` (m)
    /// in `band`, with `∂s/∂ρ` and `∂s/∂u`.
    pub fn share(&self, rho: f64, u: f64, band: [f64; 2]) -> (f64, f64, f64) {
        share(self.width, self.v_eps, rho, u, band)
    }
}

impl<M: HandoverRhoMap> RedundancyResolver for Handover<M> {
    /// The first call (and the first after `reset`) starts from the measured base pose.
    ///
    /// # Errors
    /// [`MmError::Unsupported`] for a separate reference; [`MmError::InvalidParameter`] for
    /// `dt ≤ 0`; [`MmError::NonFinite`]; [`MmError::Unreachable`] for an unreachable height.
    fn resolve(
        &mut self,
        _t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        check_positive("dt", dt)?;
        let r = ee_reference(reference)?;
        check_finite("base_pose", measurement.base_pose.as_slice())?;
        let band = AnalyticRhoMap::band(&self.map, self.band, M::height(&r.p))?;
        let (pa, theta) = match self.state {
            Some(s) => s,
            None => self.map.arm_base(&measurement.base_pose, self.heading),
        };
        let p = M::horizontal(&r.p);
        let pv = M::horizontal(&r.v);
        let pacc = M::horizontal(&r.a);
        let (pa, _, rho, u_hat) = M::radial(pa, p, theta, band);
        let u = u_hat.dot(&pv);
        let (s, ds_drho, ds_du) = self.share(rho, u, band);
        let va = u_hat * (s * u);
        // Chain rule for p̈_WA = d/dt (s u û).
        let rdot = pv - va;
        let uhat_dot = if M::TURNS {
            (rdot - u_hat * u_hat.dot(&rdot)) / rho
        } else {
            Vector2::zeros()
        };
        let u_dot = u_hat.dot(&pacc) + pv.dot(&uhat_dot);
        let s_dot = ds_drho * (1.0 - s) * u + ds_du * u_dot;
        let aa = u_hat * (s_dot * u + s * u_dot) + uhat_dot * (s * u);
        // Advance the arm base, then recompute the split from positions.
        let pa = pa + va * dt;
        let (rv, saturated) = M::project(p - pa, band);
        self.state = Some((if saturated { p - rv } else { pa }, theta));
        self.map.write_split(&r, theta, rv, va, aa, band, split)?;
        split.flags.saturated = saturated;
        Ok(())
    }

    fn reset(&mut self) {
        self.state = None;
    }
}

impl HandoverRhoMap for SpatialRhoMap {
    fn horizontal(v: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(v.x, v.y)
    }

    fn arm_base(&self, b: &Vector3<f64>, heading: HeadingPolicy) -> (Vector2<f64>, f64) {
        let d = self.model().d();
        let th = match heading {
            HeadingPolicy::Fixed(th) => th,
            HeadingPolicy::Free => b.z,
        };
        (Vector2::new(b.x + d * th.cos(), b.y + d * th.sin()), th)
    }

    const TURNS: bool = true;

    fn radial(
        pa: Vector2<f64>,
        p: Vector2<f64>,
        theta: f64,
        band: [f64; 2],
    ) -> (Vector2<f64>, Vector2<f64>, f64, Vector2<f64>) {
        let rv = p - pa;
        let rho1 = rv.norm();
        if rho1 < 1e-9 {
            let rv = Vector2::new(theta.cos(), theta.sin()) * band[0];
            return (p - rv, rv, band[0], rv / band[0]);
        }
        (pa, rv, rho1, rv / rho1)
    }

    fn project(mut rv: Vector2<f64>, band: [f64; 2]) -> (Vector2<f64>, bool) {
        let n = rv.norm();
        if n > band[1] || n < band[0] {
            let target = n.clamp(band[0], band[1]);
            rv *= target / n.max(1e-12);
            return (rv, true);
        }
        (rv, false)
    }

    fn write_split(
        &self,
        r: &TaskReference,
        theta: f64,
        rv: Vector2<f64>,
        va: Vector2<f64>,
        aa: Vector2<f64>,
        band: [f64; 2],
        split: &mut Split,
    ) -> Result<(), MmError> {
        let pv = Self::horizontal(&r.v);
        let pacc = Self::horizontal(&r.a);
        spatial_split(self, r, theta, [rv, pv - va, pacc - aa], band, split)
    }
}

impl HandoverRhoMap for PlanarRhoMap {
    fn horizontal(v: &Vector3<f64>) -> Vector2<f64> {
        Vector2::new(v.x, 0.0)
    }

    fn arm_base(&self, b: &Vector3<f64>, _heading: HeadingPolicy) -> (Vector2<f64>, f64) {
        (Vector2::new(b.x + self.model().d(), 0.0), 0.0)
    }

    const TURNS: bool = false;

    fn radial(
        pa: Vector2<f64>,
        p: Vector2<f64>,
        _theta: f64,
        _band: [f64; 2],
    ) -> (Vector2<f64>, Vector2<f64>, f64, Vector2<f64>) {
        let rho = p.x - pa.x;
        (pa, Vector2::new(rho, 0.0), rho, Vector2::new(1.0, 0.0))
    }

    fn project(rv: Vector2<f64>, band: [f64; 2]) -> (Vector2<f64>, bool) {
        let saturated = rv.x < band[0] || rv.x > band[1];
        (Vector2::new(rv.x.clamp(band[0], band[1]), 0.0), saturated)
    }

    fn write_split(
        &self,
        r: &TaskReference,
        _theta: f64,
        rv: Vector2<f64>,
        va: Vector2<f64>,
        aa: Vector2<f64>,
        band: [f64; 2],
        split: &mut Split,
    ) -> Result<(), MmError> {
        let (x, y) = (r.p.x, r.p.y);
        let rho = rv.x;
        let p_AE = self.arm_target(&Vector2::new(x, y), rho)?;
        let x_b = self.base_of_rho(x, rho)?;
        let mut rec = self.rho_record(rho, y)?;
        rec.band = band;
        *split = Split {
            arm: TaskReference {
                p: Vector3::new(p_AE.x, p_AE.y, 0.0),
                v: Vector3::new(r.v.x - va.x, r.v.y, 0.0),
                a: Vector3::new(r.a.x - aa.x, r.a.y, 0.0),
            },
            base: TaskReference {
                p: Vector3::new(x_b, 0.0, 0.0),
                v: Vector3::new(va.x, 0.0, 0.0),
                a: Vector3::new(aa.x, 0.0, 0.0),
            },
            rho: rec,
            flags: SplitFlags::default(),
        };
        Ok(())
    }
}
