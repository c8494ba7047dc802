//! Parallel composition of the motion split with the force offset — thesis Eq. (4.13)-(4.15).
//!
//! Eq. (4.13): the offset p_f (m, in W) is added to the arm's target. Where the arm would
//! leave `[ρ_min, ρ_max(new height)]`, Eq. (4.14) (lower limit: the arm is pushed back) and
//! Eq. (4.15) (upper limit: the arm is pulled forward) saturate the arm at the limit and
//! move the base by the excess. The thesis implemented only Eq. (4.14); both limits are
//! applied here, and ρ_max is recomputed for the height **after** adding p_f. In every
//! case arm + base reconstruct the target plus p_f exactly.
//!
//! * **Planar** (`p_AE = (ρ, y − h, ·)`, base `(x_b, 0, 0)`, arm axes parallel to W):
//!   `p'_AE = p_AE + (p_f,x, p_f,y, 0)`, `ρ' = p'_AE,x`; if `ρ' ∉ [ρ_lo, ρ_hi]` at the new
//!   height, `p'_AE,x = clamp(ρ')` and `x_b += ρ' − clamp(ρ')`. `p_f,z` is ignored (the
//!   planar model moves in the x-y plane of W).
//! * **Spatial** (`p_AE = (ρ1 cos ρ2, ρ1 sin ρ2, z)`, base `(x_b, y_b, θ)`): p_f is rotated
//!   into the arm frame, `p'_AE = p_AE + R_WB(θ)ᵀ p_f`; `ρ1' = |p'_AE,xy|`,
//!   `ρ2' = atan2(p'_AE,y, p'_AE,x)` (the previous ρ2 if ρ1' = 0). The saturation acts on ρ1
//!   along the direction ρ2: `p'_AE,xy = clamp(ρ1') (cos ρ2', sin ρ2')`, and the base moves in
//!   W along `ρ3' = ρ2' + θ`: `(x_b, y_b) += (ρ1' − clamp(ρ1')) (cos ρ3', sin ρ3')`. θ is kept.
//!
//! Output: the composed split with `rho.value` = the arm's new ρ (`[ρ, 0, 0]` planar,
//! `[ρ1, ρ2, ρ3]` spatial, angles wrapped to (−π, π]), `rho.limits`/`rho.band` for the new
//! height, `flags.saturated` set iff a limit was hit. Velocities and accelerations are
//! copied from the split (the force laws output a position offset only).
//!
//! If the new height has no admissible ρ at all (p_f pushes the target above/below the
//! arm's reach), the vertical part of p_f is dropped, the composition is done at the
//! split's height and `flags.best_effort` is set; if the split's own height is infeasible,
//! the error is returned.
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::geometry::ArmGeometry;
use crate::util::check_axes_finite;
use mm_core::{Composer, MmError, Reference, Split};
use mm_kinematics::rho::wrap_angle;
use nalgebra::Vector3;

/// Eq. (4.13)-(4.15) with both ρ limits, planar or spatial.
#[derive(Debug, Clone)]
pub struct ParallelComposition {
    geometry: ArmGeometry,
}

impl ParallelComposition {
    /// A composer for `geometry` (whose ρ limits were validated by `mm_kinematics`).
    ///
    /// # Errors
    /// None at present; `Result` for a uniform constructor signature.
    pub fn new(geometry: ArmGeometry) -> Result<Self, MmError> {
        Ok(Self { geometry })
    }

    /// The geometry.
    pub fn geometry(&self) -> &ArmGeometry {
        &self.geometry
    }

    /// Bounds at the height of `target`, or — if that height is infeasible — the target
    /// with the height of `fallback` and its bounds, flagged best effort.
    fn bounds_or_fallback(
        &self,
        target: &mut Vector3<f64>,
        fallback: &Vector3<f64>,
        best_effort: &mut bool,
    ) -> Result<[f64; 2], MmError> {
        match self.geometry.bounds(target) {
            Ok(b) => Ok(b),
            Err(MmError::Unreachable { .. }) => {
                match self.geometry {
                    ArmGeometry::Planar(_) => target.y = fallback.y,
                    ArmGeometry::Spatial(_) => target.z = fallback.z,
                }
                *best_effort = true;
                self.geometry.bounds(target)
            }
            Err(e) => Err(e),
        }
    }
}

impl Composer for ParallelComposition {
    /// The parallel composition leaves the reference unchanged (`out = reference`).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `p_f` is NaN/inf.
    fn before_resolution(
        &mut self,
        reference: &Reference,
        p_f: &Vector3<f64>,
        out: &mut Reference,
    ) -> Result<(), MmError> {
        check_axes_finite("p_f", p_f)?;
        *out = *reference;
        Ok(())
    }

    /// Eq. (4.13)-(4.15), see the module doc.
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `p_f` or the split's positions are NaN/inf;
    /// [`MmError::Unreachable`] if the split's own height admits no ρ. `out` is unchanged
    /// on error.
    fn after_resolution(
        &mut self,
        split: &Split,
        p_f: &Vector3<f64>,
        out: &mut Split,
    ) -> Result<(), MmError> {
        check_axes_finite("p_f", p_f)?;
        split.arm.check_finite()?;
        split.base.check_finite()?;
        let p_AE = split.arm.p;
        let mut best_effort = split.flags.best_effort;
        let mut arm = split.arm;
        let mut base = split.base;
        let (rho_value, limits, saturated) = match self.geometry {
            ArmGeometry::Planar(_) => {
                let mut target = Vector3::new(p_AE.x + p_f.x, p_AE.y + p_f.y, p_AE.z);
                let [lo, hi] = self.bounds_or_fallback(&mut target, &p_AE, &mut best_effort)?;
                let rho = target.x;
                let rho_sat = rho.clamp(lo, hi);
                target.x = rho_sat;
                arm.p = target;
                base.p.x += rho - rho_sat;
                ([rho_sat, 0.0, 0.0], [lo, hi], rho != rho_sat)
            }
            ArmGeometry::Spatial(_) => {
                let theta = split.base.p.z;
                let (st, ct) = theta.sin_cos();
                // R_WB(θ)ᵀ p_f: the offset in the arm frame
                let mut target = Vector3::new(
                    p_AE.x + ct * p_f.x + st * p_f.y,
                    p_AE.y - st * p_f.x + ct * p_f.y,
                    p_AE.z + p_f.z,
                );
                let [lo, hi] = self.bounds_or_fallback(&mut target, &p_AE, &mut best_effort)?;
                let rho1 = target.x.hypot(target.y);
                let rho2 = if rho1 > 0.0 {
                    target.y.atan2(target.x)
                } else {
                    split.rho.value[1]
                };
                let rho1_sat = rho1.clamp(lo, hi);
                let (s2, c2) = rho2.sin_cos();
                let excess = rho1 - rho1_sat;
                if excess != 0.0 {
                    target.x = rho1_sat * c2;
                    target.y = rho1_sat * s2;
                    let (s3, c3) = (rho2 + theta).sin_cos();
                    base.p.x += excess * c3;
                    base.p.y += excess * s3;
                }
                arm.p = target;
                (
                    [rho1_sat, wrap_angle(rho2), wrap_angle(rho2 + theta)],
                    [lo, hi],
                    excess != 0.0,
                )
            }
        };
        let band = self.geometry.band(&arm.p)?;
        *out = *split;
        out.arm = arm;
        out.base = base;
        out.rho.value = rho_value;
        out.rho.limits = limits;
        out.rho.band = band;
        out.flags.saturated = saturated;
        out.flags.best_effort = best_effort;
        Ok(())
    }
    /// Stateless (the composition depends only on its inputs): nothing to forget.
    fn reset(&mut self) {}
}
