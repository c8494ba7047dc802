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

use crate::analytic::{ee_reference, spatial_split, Band, HeadingPolicy};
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

/// Smooth-handover resolver for the spatial model.
#[derive(Debug, Clone)]
pub struct SmoothHandover {
    map: SpatialRhoMap,
    heading: HeadingPolicy,
    band: Band,
    width: f64,
    v_eps: f64,
    state: Option<(Vector2<f64>, f64)>,
}

impl SmoothHandover {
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
        check_positive("width", width)?;
        check_positive("v_eps", v_eps)?;
        if let HeadingPolicy::Fixed(th) = heading {
            check_finite("heading", &[th])?;
        }
        Ok(Self {
            map,
            heading,
            band,
            width,
            v_eps,
            state: None,
        })
    }

    /// The share `s` of the radial EE speed `u` (m/s) the base takes at reach `rho1` (m)
    /// in `band`, with `∂s/∂ρ1` and `∂s/∂u`.
    pub fn share(&self, rho1: f64, u: f64, band: [f64; 2]) -> (f64, f64, f64) {
        share(self.width, self.v_eps, rho1, u, band)
    }

    fn interval(&self, z: f64) -> Result<[f64; 2], MmError> {
        match self.band {
            Band::Manipulability => self.map.manipulability_band(z),
            Band::WorkspaceLimits => self.map.rho1_bounds(z),
        }
    }
}

impl RedundancyResolver for SmoothHandover {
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
        let band = self.interval(r.p.z)?;
        let d = self.map.model().d();
        let (mut pa, theta) = match self.state {
            Some(s) => s,
            None => {
                let b = measurement.base_pose;
                let th = match self.heading {
                    HeadingPolicy::Fixed(th) => th,
                    HeadingPolicy::Free => b.z,
                };
                (Vector2::new(b.x + d * th.cos(), b.y + d * th.sin()), th)
            }
        };
        let p = Vector2::new(r.p.x, r.p.y);
        let pv = Vector2::new(r.v.x, r.v.y);
        let pacc = Vector2::new(r.a.x, r.a.y);
        let mut rv = p - pa;
        let mut rho1 = rv.norm();
        if rho1 < 1e-9 {
            rv = Vector2::new(theta.cos(), theta.sin()) * band[0];
            pa = p - rv;
            rho1 = band[0];
        }
        let u_hat = rv / rho1;
        let u = u_hat.dot(&pv);
        let (s, ds_drho, ds_du) = self.share(rho1, u, band);
        let va = u_hat * (s * u);
        // Chain rule for p̈_WA = d/dt (s u û).
        let rdot = pv - va;
        let uhat_dot = (rdot - u_hat * u_hat.dot(&rdot)) / rho1;
        let u_dot = u_hat.dot(&pacc) + pv.dot(&uhat_dot);
        let s_dot = ds_drho * (1.0 - s) * u + ds_du * u_dot;
        let aa = u_hat * (s_dot * u + s * u_dot) + uhat_dot * (s * u);
        // Advance the arm base, then recompute the split from positions.
        pa += va * dt;
        let mut rv = p - pa;
        let n = rv.norm();
        let mut saturated = false;
        if n > band[1] || n < band[0] {
            let target = n.clamp(band[0], band[1]);
            rv *= target / n.max(1e-12);
            pa = p - rv;
            saturated = true;
        }
        self.state = Some((pa, theta));
        spatial_split(&self.map, &r, theta, [rv, pv - va, pacc - aa], band, split)?;
        split.flags.saturated = saturated;
        Ok(())
    }

    fn reset(&mut self) {
        self.state = None;
    }
}

/// Smooth-handover resolver for the planar model `q = [q1, q2, x_b]` (same law as
/// [`SmoothHandover`] in one dimension). Split as [`crate::PlanarAnalyticResolver`].
#[derive(Debug, Clone)]
pub struct PlanarSmoothHandover {
    map: PlanarRhoMap,
    band: Band,
    width: f64,
    v_eps: f64,
    /// Planned arm-base position x_WA (m).
    state: Option<f64>,
}

impl PlanarSmoothHandover {
    /// A resolver on `map`; `width` (m, > 0) and `v_eps` (m/s, > 0) as in
    /// [`SmoothHandover::new`].
    ///
    /// # Errors
    /// Non-positive `width` or `v_eps`.
    pub fn new(map: PlanarRhoMap, band: Band, width: f64, v_eps: f64) -> Result<Self, MmError> {
        check_positive("width", width)?;
        check_positive("v_eps", v_eps)?;
        Ok(Self {
            map,
            band,
            width,
            v_eps,
            state: None,
        })
    }
}

impl RedundancyResolver for PlanarSmoothHandover {
    /// The first call (and the first after `reset`) starts from the measured base position.
    ///
    /// # Errors
    /// As [`SmoothHandover::resolve`].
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
        let (x, y) = (r.p.x, r.p.y);
        let band = match self.band {
            Band::Manipulability => self.map.manipulability_band(y)?,
            Band::WorkspaceLimits => self.map.rho_bounds(y)?,
        };
        let d = self.map.model().d();
        let xa = self.state.unwrap_or(measurement.base_pose.x + d);
        let rho0 = x - xa;
        let u = r.v.x;
        let (s, ds_drho, ds_du) = share(self.width, self.v_eps, rho0, u, band);
        let va = s * u;
        let s_dot = ds_drho * (1.0 - s) * u + ds_du * r.a.x;
        let aa = s_dot * u + s * r.a.x;
        let mut xa = xa + va * dt;
        let mut rho = x - xa;
        let saturated = rho < band[0] || rho > band[1];
        if saturated {
            rho = rho.clamp(band[0], band[1]);
            xa = x - rho;
        }
        self.state = Some(xa);
        let p_AE = self.map.arm_target(&Vector2::new(x, y), rho)?;
        let x_b = self.map.base_of_rho(x, rho)?;
        let mut rec = self.map.rho_record(rho, y)?;
        rec.band = band;
        *split = Split {
            arm: TaskReference {
                p: Vector3::new(p_AE.x, p_AE.y, 0.0),
                v: Vector3::new(r.v.x - va, r.v.y, 0.0),
                a: Vector3::new(r.a.x - aa, r.a.y, 0.0),
            },
            base: TaskReference {
                p: Vector3::new(x_b, 0.0, 0.0),
                v: Vector3::new(va, 0.0, 0.0),
                a: Vector3::new(aa, 0.0, 0.0),
            },
            rho: rec,
            flags: SplitFlags {
                best_effort: false,
                saturated,
            },
        };
        Ok(())
    }

    fn reset(&mut self) {
        self.state = None;
    }
}
