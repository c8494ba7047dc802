//! Resolver bypass (thesis §4.4 and §7.1): arm and base references given separately are
//! passed straight through, so that the arm and the base can be driven independently.
//!
//! An end-effector reference is an error ([`MmError::Unsupported`]): the bypass has no
//! model with which it could split it. `rho` of the split is left at its default (zero):
//! no redundancy parameter was chosen.
//!
//! Real-time safe: yes.

use mm_core::{Measurement, MmError, RedundancyResolver, Reference, Rho, Split, SplitFlags};

/// Passes [`Reference::Separate`] through unchanged.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Bypass;

impl RedundancyResolver for Bypass {
    /// # Errors
    /// [`MmError::Unsupported`] for an end-effector reference; [`MmError::NonFinite`] for a
    /// NaN/inf entry (the split is not written then).
    fn resolve(
        &mut self,
        _t: f64,
        _dt: f64,
        reference: &Reference,
        _measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        match reference {
            Reference::Separate { arm, base } => {
                arm.check_finite()?;
                base.check_finite()?;
                *split = Split {
                    arm: *arm,
                    base: *base,
                    rho: Rho::default(),
                    flags: SplitFlags::default(),
                };
                Ok(())
            }
            Reference::EndEffector(_) => Err(MmError::Unsupported(
                "Bypass passes separate arm/base references through; an end-effector reference needs a resolver",
            )),
            _ => Err(MmError::Unsupported(
                "Bypass passes separate arm/base references through only",
            )),
        }
    }

    fn reset(&mut self) {}
}
