//! A force law written outside `mm`, against the public `mm-core` traits only.
//!
//! [`IntegralForceLaw`] integrates the force error, `ṗ_f = K_I (f_d − f)` per axis of W
//! (explicit Euler per control period), with a symmetric offset limit. It is a plain
//! integral law — the thesis' Eq. (4.10) with `K_P = 0` — written here only to show that
//! a user-defined [`ForceLaw`] plugs into [`mm_core::Controller`] unchanged.

use mm_core::na::Vector3;
use mm_core::validate::{check_finite, check_positive};
use mm_core::{ForceLaw, MmError};

/// `ṗ_f = K_I (f_d − f)`, `|p_f,i| ≤ limit` (see the crate docs).
#[derive(Debug, Clone)]
pub struct IntegralForceLaw {
    k_i: f64,
    limit: f64,
    p_f: Vector3<f64>,
}

impl IntegralForceLaw {
    /// Integral gain `k_i` (m/(N·s), `> 0`) and offset limit `limit` (m, `> 0`).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] unless both are finite and `> 0`.
    pub fn new(k_i: f64, limit: f64) -> Result<Self, MmError> {
        check_positive("k_i", k_i)?;
        check_positive("limit", limit)?;
        Ok(Self {
            k_i,
            limit,
            p_f: Vector3::zeros(),
        })
    }

    /// The current offset p_f, m, in W.
    pub fn offset(&self) -> &Vector3<f64> {
        &self.p_f
    }
}

impl ForceLaw for IntegralForceLaw {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        check_positive("dt", dt)?;
        check_finite("f_desired", f_desired.as_slice())?;
        check_finite("f_measured", f_measured.as_slice())?;
        for i in 0..3 {
            let next = self.p_f[i] + self.k_i * (f_desired[i] - f_measured[i]) * dt;
            self.p_f[i] = next.clamp(-self.limit, self.limit);
        }
        *p_f = self.p_f;
        Ok(())
    }

    fn reset(&mut self) {
        self.p_f = Vector3::zeros();
    }
}
