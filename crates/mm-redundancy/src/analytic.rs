//! The thesis' position-level resolver (§4.1, Eq. 4.5-4.7, Listing 5.1), solved in closed
//! form, for the planar and the spatial model.
//!
//! **Eq. 4.7, sign typo in the thesis** (docs/thesis.md, "Corrected equations"): the
//! objective is `(x_WE − ρ − d − x̄_b)²`, the base motion away from the "current" base
//! position x̄_b (Listing 5.1's `H = 2, f = 2 qb − 2 xp` gives exactly this); its
//! minimiser over the band is
//!
//! ```text
//! ρ* = clamp(x_WE − d − x̄_b, [ρ_lo, ρ_hi])
//! ```
//! with `[ρ_lo, ρ_hi]` the manipulability band `[ρ_opt − Δ, ρ_opt + Δ] ∩ [ρ_min, ρ_max]`
//! (Eq. 4.5-4.6, **Eq. 4.6 drops a square in the thesis**; computed by
//! [`mm_kinematics::rho`], which owns those formulas) or, with
//! [`Band::WorkspaceLimits`], the hard limits of Eq. 3.6 / 3.17 alone (the thesis' Fig. 5.10
//! "without the manipulability band").
//!
//! Spatial model: with the heading θ fixed by the [`HeadingPolicy`], the base motion
//! `‖p_WB − p̄_WB‖²` equals the motion of the arm base A, so the minimiser keeps A on the
//! ray from the EE through the current arm base `p̄_WA = p̄_WB + d (cos θ, sin θ)`:
//! `ρ3 = atan2(r̄)`, `ρ1 = clamp(|r̄|, band(z))` with `r̄ = p_WE,xy − p̄_WA` (the nearest point
//! of the admissible annulus), `ρ2 = ρ3 − θ`.
//!
//! # Velocities and accelerations of the split (chain rule)
//! x̄_b is held constant during a call. Inside the band the base stands still and the arm
//! takes the whole EE velocity/acceleration. At an active edge `ρ = b(h)` of the band (h the
//! EE height), `ρ̇ = b′(h) ḣ`, `ρ̈ = b″(h) ḣ² + b′(h) ḧ`; spatially also
//! `ρ̇3 = (r̄ × ṗ)/|r̄|²` and its derivative. The edge derivatives `b′, b″` are exact: the
//! band jets of `mm_kinematics::rho` (`manipulability_band_jet`, `rho_bounds_jet`), the one
//! owner of those formulas (where the active piece of an edge switches, the derivatives of
//! the piece the value selects). Base and arm references are then formed so that
//! `base + R_WB · arm = EE` holds exactly for positions, velocities and accelerations.
//!
//! Real-time safe: yes (no allocation).
#![allow(non_snake_case)]

use mm_core::validate::check_finite;
use mm_core::{
    Measurement, MmError, RedundancyResolver, Reference, Split, SplitFlags, TaskReference,
};
use mm_kinematics::rho::{values, wrap_angle, EdgeJet};
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::{Vector2, Vector3};

/// Which base position x̄_b the base-motion objective of Eq. 4.7 measures from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum BaseReference {
    /// The measured base pose of the latest [`Measurement`] (`base_pose`).
    Measured,
    /// The base pose this resolver planned at its previous call (the measured one at the
    /// first call and after `reset`). Gives the thesis' "arm first, base at the limit".
    #[default]
    LastPlanned,
}

/// How the spatial resolvers choose the base heading θ (thesis Def. 6 fixes θ = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum HeadingPolicy {
    /// θ is this constant (rad); `Fixed(0.0)` is the thesis' Definition 6.
    Fixed(f64),
    /// θ is left free; minimal base motion then keeps the current heading (measured or last
    /// planned, per [`BaseReference`]).
    Free,
}

/// Which interval ρ (ρ1) is confined to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Band {
    /// The manipulability band of Eq. 4.6 inside the limits (the thesis' choice).
    #[default]
    Manipulability,
    /// Only the workspace limits of Eq. 3.6 / 3.17.
    WorkspaceLimits,
}

pub(crate) fn ee_reference(reference: &Reference) -> Result<TaskReference, MmError> {
    match reference {
        Reference::EndEffector(r) => {
            r.check_finite()?;
            Ok(*r)
        }
        Reference::Separate { .. } => Err(MmError::Unsupported(
            "this resolver needs an end-effector reference; use Bypass for separate arm/base references",
        )),
        _ => Err(MmError::Unsupported(
            "this resolver needs an end-effector reference",
        )),
    }
}

/// A model's ρ map as the position-level resolvers see it (thesis §4.1): the EE height the
/// band depends on, the band with its height derivatives, and Eq. 4.7's closed-form
/// minimiser. Implemented for the planar ([`PlanarRhoMap`]: the band is an interval of the
/// signed reach ρ = x_WE − x_WA on the x axis) and the spatial ([`SpatialRhoMap`]: an annulus
/// of the horizontal reach vector) model; [`AnalyticResolver`] is generic over it.
pub trait AnalyticRhoMap: Clone + std::fmt::Debug + Send + 'static {
    /// The EE height of the position `p_WE` (W) the band depends on: y (planar), z
    /// (spatial), m.
    fn height(p: &Vector3<f64>) -> f64;

    /// The interval ρ (ρ1) is confined to at height `h`, with the first two height
    /// derivatives of each edge ([`Band`]: the manipulability band or the workspace limits).
    ///
    /// # Errors
    /// [`MmError::Unreachable`] if no admissible ρ exists at this height.
    fn band_jet(&self, band: Band, h: f64) -> Result<[EdgeJet; 2], MmError>;

    /// The values of [`AnalyticRhoMap::band_jet`]'s edges (computed without the
    /// derivatives).
    ///
    /// # Errors
    /// As [`AnalyticRhoMap::band_jet`].
    fn band(&self, band: Band, h: f64) -> Result<[f64; 2], MmError>;

    /// Writes the split of Eq. 4.7's minimiser for the EE reference `r` (W), the reference
    /// base pose `base_bar = (x̄_b, ȳ_b, θ)` (W; the planar model reads x̄_b only) and the
    /// band's edge jets `jets`; returns the planned base pose `(x_b, y_b, θ)`.
    ///
    /// # Errors
    /// The map's errors (a target out of the arm's reach).
    fn minimal_base_motion_split(
        &self,
        r: &TaskReference,
        base_bar: Vector3<f64>,
        jets: [EdgeJet; 2],
        split: &mut Split,
    ) -> Result<Vector3<f64>, MmError>;
}

/// Thesis resolver (Eq. 4.7, errata, minimal base motion in the band), generic over the
/// model's ρ map: [`PlanarAnalyticResolver`] for `q = [q1, q2, x_b]`,
/// [`SpatialAnalyticResolver`] for `q = [q1, q2, q3, x_b, y_b, θ]`.
///
/// Split: planar `arm.p = p_AE = (ρ, y − h, 0)` (arm frame), `base.p = (x_b, 0, 0)` (W),
/// `rho.value = [ρ, 0, 0]`; spatial `arm.p = p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z)` (arm frame,
/// axes of the base), `base.p = (x_b, y_b, θ)` (W), `rho.value = [ρ1, ρ2, ρ3]`.
#[derive(Debug, Clone)]
pub struct AnalyticResolver<M> {
    map: M,
    base_reference: BaseReference,
    heading: HeadingPolicy,
    band: Band,
    last_base: Option<Vector3<f64>>,
}

/// [`AnalyticResolver`] on the planar model (thesis §3.1, Listing 5.1).
pub type PlanarAnalyticResolver = AnalyticResolver<PlanarRhoMap>;

/// [`AnalyticResolver`] on the spatial model (thesis §3.2, Def. 6 with a heading policy).
pub type SpatialAnalyticResolver = AnalyticResolver<SpatialRhoMap>;

impl AnalyticResolver<PlanarRhoMap> {
    /// A resolver on `map` (model + ρ limits).
    pub fn new(map: PlanarRhoMap, base_reference: BaseReference, band: Band) -> Self {
        Self {
            map,
            base_reference,
            // The planar model has no heading coordinate.
            heading: HeadingPolicy::Free,
            band,
            last_base: None,
        }
    }
}

impl AnalyticResolver<SpatialRhoMap> {
    /// A resolver on `map` (model + ρ1 limits).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for a non-finite fixed heading.
    pub fn new(
        map: SpatialRhoMap,
        base_reference: BaseReference,
        heading: HeadingPolicy,
        band: Band,
    ) -> Result<Self, MmError> {
        if let HeadingPolicy::Fixed(th) = heading {
            if !th.is_finite() {
                return Err(MmError::InvalidParameter {
                    name: "heading",
                    value: th,
                    reason: "must be finite",
                });
            }
        }
        Ok(Self {
            map,
            base_reference,
            heading,
            band,
            last_base: None,
        })
    }
}

impl<M: AnalyticRhoMap> AnalyticResolver<M> {
    /// The ρ map.
    pub fn map(&self) -> &M {
        &self.map
    }

    /// The interval ρ (ρ1) is confined to at EE height `h` (m: y planar, z spatial).
    ///
    /// # Errors
    /// [`MmError::Unreachable`] if no admissible ρ exists at this height.
    pub fn interval(&self, h: f64) -> Result<[f64; 2], MmError> {
        self.interval_jet(h).map(values)
    }

    /// [`interval`](Self::interval) with the first two height derivatives of each edge.
    ///
    /// # Errors
    /// As [`interval`](Self::interval).
    pub fn interval_jet(&self, h: f64) -> Result<[EdgeJet; 2], MmError> {
        self.map.band_jet(self.band, h)
    }

    /// The reference base pose `(x̄_b, ȳ_b, θ)` for this call (θ per the heading policy).
    fn base_bar(&self, measurement: &Measurement) -> Result<Vector3<f64>, MmError> {
        check_finite("base_pose", measurement.base_pose.as_slice())?;
        let mut b = match (self.base_reference, self.last_base) {
            (BaseReference::LastPlanned, Some(b)) => b,
            _ => measurement.base_pose,
        };
        if let HeadingPolicy::Fixed(th) = self.heading {
            b.z = th;
        }
        Ok(b)
    }
}

impl<M: AnalyticRhoMap> RedundancyResolver for AnalyticResolver<M> {
    /// # Errors
    /// [`MmError::Unsupported`] for a separate reference; [`MmError::NonFinite`];
    /// [`MmError::Unreachable`] if the target height is outside the arm's reach (no split
    /// is written).
    fn resolve(
        &mut self,
        _t: f64,
        _dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let r = ee_reference(reference)?;
        let jets = self.interval_jet(M::height(&r.p))?;
        let base_bar = self.base_bar(measurement)?;
        let base = self
            .map
            .minimal_base_motion_split(&r, base_bar, jets, split)?;
        self.last_base = Some(base);
        Ok(())
    }

    fn reset(&mut self) {
        self.last_base = None;
    }
}

impl AnalyticRhoMap for PlanarRhoMap {
    fn height(p: &Vector3<f64>) -> f64 {
        p.y
    }

    fn band_jet(&self, band: Band, h: f64) -> Result<[EdgeJet; 2], MmError> {
        match band {
            Band::Manipulability => self.manipulability_band_jet(h),
            Band::WorkspaceLimits => self.rho_bounds_jet(h),
        }
    }

    fn band(&self, band: Band, h: f64) -> Result<[f64; 2], MmError> {
        match band {
            Band::Manipulability => self.manipulability_band(h),
            Band::WorkspaceLimits => self.rho_bounds(h),
        }
    }

    fn minimal_base_motion_split(
        &self,
        r: &TaskReference,
        base_bar: Vector3<f64>,
        jets: [EdgeJet; 2],
        split: &mut Split,
    ) -> Result<Vector3<f64>, MmError> {
        let (x, y) = (r.p.x, r.p.y);
        let band = values(jets);
        let d = self.model().d();
        let free = x - d - base_bar.x;
        let (rho, rho_d, rho_dd) = if free < band[0] || free > band[1] {
            let EdgeJet { value: b, d1, d2 } = jets[usize::from(free > band[1])];
            (b, d1 * r.v.y, d2 * r.v.y * r.v.y + d1 * r.a.y)
        } else {
            (free, r.v.x, r.a.x)
        };
        let p_AE = self.arm_target(&Vector2::new(x, y), rho)?;
        let x_b = self.base_of_rho(x, rho)?;
        let mut rho_rec = self.rho_record(rho, y)?;
        rho_rec.band = band;
        *split = Split {
            arm: TaskReference {
                p: Vector3::new(p_AE.x, p_AE.y, 0.0),
                v: Vector3::new(rho_d, r.v.y, 0.0),
                a: Vector3::new(rho_dd, r.a.y, 0.0),
            },
            base: TaskReference {
                p: Vector3::new(x_b, 0.0, 0.0),
                v: Vector3::new(r.v.x - rho_d, 0.0, 0.0),
                a: Vector3::new(r.a.x - rho_dd, 0.0, 0.0),
            },
            rho: rho_rec,
            flags: SplitFlags::default(),
        };
        Ok(Vector3::new(x_b, 0.0, 0.0))
    }
}

impl AnalyticRhoMap for SpatialRhoMap {
    fn height(p: &Vector3<f64>) -> f64 {
        p.z
    }

    fn band_jet(&self, band: Band, h: f64) -> Result<[EdgeJet; 2], MmError> {
        match band {
            Band::Manipulability => self.manipulability_band_jet(h),
            Band::WorkspaceLimits => self.rho1_bounds_jet(h),
        }
    }

    fn band(&self, band: Band, h: f64) -> Result<[f64; 2], MmError> {
        match band {
            Band::Manipulability => self.manipulability_band(h),
            Band::WorkspaceLimits => self.rho1_bounds(h),
        }
    }

    fn minimal_base_motion_split(
        &self,
        r: &TaskReference,
        bb: Vector3<f64>,
        jets: [EdgeJet; 2],
        split: &mut Split,
    ) -> Result<Vector3<f64>, MmError> {
        let band = values(jets);
        let theta = bb.z;
        let d = self.model().d();
        let pa_bar = Vector2::new(bb.x + d * theta.cos(), bb.y + d * theta.sin());
        let p = Vector2::new(r.p.x, r.p.y);
        let pv = Vector2::new(r.v.x, r.v.y);
        let pa = Vector2::new(r.a.x, r.a.y);
        let mut rbar = p - pa_bar;
        let degenerate = rbar.norm() < 1e-9;
        if degenerate {
            // EE (almost) exactly above the arm base: every direction is optimal; take the
            // heading, and hold the direction still (ρ̇3 = 0) instead of dividing by ~0.
            rbar = Vector2::new(theta.cos(), theta.sin()) * 1e-9;
        }
        let n = rbar.norm();
        let (rv, rv_d, rv_dd) = if n < band[0] || n > band[1] {
            let EdgeJet { value: b, d1, d2 } = jets[usize::from(n > band[1])];
            let u = rbar / n;
            let w = Vector2::new(-u.y, u.x);
            let r1d = d1 * r.v.z;
            let r1dd = d2 * r.v.z * r.v.z + d1 * r.a.z;
            // ρ3 of r̄ (arm base held): ρ̇3 = (r̄ × ṗ)/|r̄|², ρ̈3 = (r̄ × p̈)/|r̄|² − 2 ρ̇3 (r̄·ṗ)/|r̄|².
            let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
            let (w3, w3d) = if degenerate {
                (0.0, 0.0)
            } else {
                let w3 = cross(rbar, pv) / (n * n);
                (
                    w3,
                    cross(rbar, pa) / (n * n) - 2.0 * w3 * rbar.dot(&pv) / (n * n),
                )
            };
            let rv = u * b;
            let rv_d = u * r1d + w * (b * w3);
            let rv_dd = u * (r1dd - b * w3 * w3) + w * (2.0 * r1d * w3 + b * w3d);
            (rv, rv_d, rv_dd)
        } else {
            (rbar, pv, pa)
        };
        spatial_split(self, r, theta, [rv, rv_d, rv_dd], band, split)?;
        Ok(split.base.p)
    }
}

/// Writes the spatial split for EE reference `r`, heading θ, arm-base-to-EE horizontal
/// vector `reach = [r, ṙ, r̈]` (W), and ρ1 record at height z.
pub(crate) fn spatial_split(
    map: &SpatialRhoMap,
    r: &TaskReference,
    theta: f64,
    reach: [Vector2<f64>; 3],
    band: [f64; 2],
    split: &mut Split,
) -> Result<(), MmError> {
    let [rv, rv_d, rv_dd] = reach;
    let rho1 = rv.norm();
    let rho3 = rv.y.atan2(rv.x);
    let rho2 = wrap_angle(rho3 - theta);
    let p_AE = map.arm_target(&r.p, rho1, rho2)?;
    let base = map.base_of_rho(&r.p, rho1, rho2, theta)?;
    let (s, c) = theta.sin_cos();
    // arm velocity in the arm frame: R_WBᵀ ṙ (θ constant within a call).
    let rot_t = |w: Vector2<f64>| Vector2::new(c * w.x + s * w.y, -s * w.x + c * w.y);
    let va = rot_t(rv_d);
    let aa = rot_t(rv_dd);
    let mut rec = map.rho_record(rho1, rho2, theta, r.p.z)?;
    rec.band = band;
    *split = Split {
        arm: TaskReference {
            p: p_AE,
            v: Vector3::new(va.x, va.y, r.v.z),
            a: Vector3::new(aa.x, aa.y, r.a.z),
        },
        base: TaskReference {
            p: base,
            v: Vector3::new(r.v.x - rv_d.x, r.v.y - rv_d.y, 0.0),
            a: Vector3::new(r.a.x - rv_dd.x, r.a.y - rv_dd.y, 0.0),
        },
        rho: rec,
        flags: SplitFlags::default(),
    };
    Ok(())
}
