//! Smooth base/arm handover (beyond the thesis; §7.1 asks for "smooth transitions between
//! the base and arm movements", §6.1.1 / E1 shows the jump and oscillation the hard clamp
//! of Eq. 4.7 causes when the arm reaches its limit and the base takes over).
//!
//! Spatial model, θ fixed by the [`HeadingPolicy`]. The resolver keeps the planned arm base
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
use mm_kinematics::SpatialRhoMap;
use nalgebra::Vector2;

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
        let w = self.width.min(0.5 * (band[1] - band[0])).max(1e-9);
        let (sh, dsh) = smootherstep((rho1 - (band[1] - w)) / w);
        let (sl, dsl) = smootherstep(((band[0] + w) - rho1) / w);
        let sigma = (u / self.v_eps).tanh();
        let dsigma = (1.0 - sigma * sigma) / self.v_eps;
        let s = 0.5 * (1.0 + sigma) * sh + 0.5 * (1.0 - sigma) * sl;
        let ds_drho = 0.5 * (1.0 + sigma) * dsh / w - 0.5 * (1.0 - sigma) * dsl / w;
        let ds_du = 0.5 * dsigma * (sh - sl);
        (s, ds_drho, ds_du)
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
