//! Force offset applied **before** the redundancy resolution (thesis §7.1, future work).
//!
//! Instead of composing p_f with the split (Eq. 4.13-4.15), the end-effector reference
//! itself is shifted, `p_WE,ref ← p_WE,ref + p_f`, and the resolver distributes the
//! shifted target between base and arm with its own objective and limits.
//! `after_resolution` copies the split unchanged.
//!
//! For a [`Reference::Separate`] (resolver bypass, §4.4) the offset goes to the arm
//! reference, rotated into the arm frame: `p_AE,ref ← p_AE,ref + R_WB(θ)ᵀ p_f` with
//! θ = `base.p.z` (arm-frame axes are parallel to the base frame; planar models have
//! θ = 0, so the offset is added unrotated). Velocities and accelerations are unchanged
//! (the force laws output a position offset only).
//!
//! Real-time safe: yes.

use crate::util::check_axes_finite;
use mm_core::{Composer, MmError, Reference, Split};
use nalgebra::Vector3;

/// Shifts the end-effector reference by p_f before the resolver.
#[derive(Debug, Clone, Copy, Default)]
pub struct PreResolutionComposer;

impl PreResolutionComposer {
    /// A new composer (it has no parameters).
    ///
    /// # Errors
    /// None; `Result` for a uniform constructor signature.
    pub fn new() -> Result<Self, MmError> {
        Ok(Self)
    }
}

impl Composer for PreResolutionComposer {
    /// `out = reference` shifted by `p_f` (m, in W).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] if `p_f` or the reference is NaN/inf; `out` is unchanged then.
    fn before_resolution(
        &mut self,
        reference: &Reference,
        p_f: &Vector3<f64>,
        out: &mut Reference,
    ) -> Result<(), MmError> {
        check_axes_finite("p_f", p_f)?;
        match reference {
            Reference::EndEffector(r) => {
                r.check_finite()?;
                let mut r = *r;
                r.p += p_f;
                *out = Reference::EndEffector(r);
            }
            Reference::Separate { arm, base } => {
                arm.check_finite()?;
                base.check_finite()?;
                let (s, c) = base.p.z.sin_cos();
                let mut arm = *arm;
                arm.p.x += c * p_f.x + s * p_f.y;
                arm.p.y += -s * p_f.x + c * p_f.y;
                arm.p.z += p_f.z;
                *out = Reference::Separate { arm, base: *base };
            }
            _ => {
                return Err(MmError::Unsupported(
                    "PreResolution shifts end-effector or separate arm/base references only",
                ))
            }
        }
        Ok(())
    }

    /// Copies `split` into `out` (the offset was already applied to the reference).
    fn after_resolution(
        &mut self,
        split: &Split,
        _p_f: &Vector3<f64>,
        out: &mut Split,
    ) -> Result<(), MmError> {
        *out = *split;
        Ok(())
    }
    /// Stateless: nothing to forget.
    fn reset(&mut self) {}
}
