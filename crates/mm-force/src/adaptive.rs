//! An integral force law whose gain adapts to the contact stiffness it estimates online —
//! the "parameter adaptation" the thesis names as a more advanced force control method
//! (§4.1) — so that the force settles alike on soft and stiff surfaces.
//!
//! Per axis i of W, while the axis is in contact (`f_d,i ≠ 0`):
//!
//! ```text
//!  stiffness estimate  k̂_i = Σ λ^j Δf_i Δp_i(−L) / Σ λ^j Δp_i(−L)²,  clamped to [k_min, k_max]
//!  integral law        p_f,i ← p_f,i + (rate / k̂_i) (f_d,i − f_i) dt
//! ```
//!
//! `Δf_i` is the change of the measured force over the last control step and `Δp_i(−L)` the
//! change of the law's own offset `lag` seconds earlier (L = round(lag / dt) steps: the time
//! the motion controller takes to carry an offset into the end-effector's position; the
//! default 0.07 s is K_D/K_P + one period for the thesis' gains K_P = 1200, K_D = 70). With
//! a surface of stiffness k, `f = k (d0 + p_f)` at rest, so the force error obeys
//! `ė = −rate (k / k̂) e`: with a correct estimate it decays at `rate` (1/s) whatever the
//! stiffness, where a fixed integral gain K_I gives the rate `K_I k` (100× apart between a
//! 300 N/m and a 30,000 N/m wall). Until the estimate has data it is `k_initial`; it is
//! updated only while the offset moves and the force error exceeds 0.1 % of |f_d| (settled,
//! there is nothing to learn), with the forgetting factor `forgetting` per update. The law
//! reads nothing but its inputs (f_d, f, dt) and its own offsets; off contact (`f_d,i = 0`)
//! the axis holds its offset and learns nothing.
//!
//! Real-time safe: yes (fixed-size state, no allocation in `update`).

use crate::util::check_dt;
use mm_core::validate::check_finite;
use mm_core::{ForceLaw, MmError};
use nalgebra::Vector3;

/// Offsets kept for the lag compensation: `lag` is at most `(HISTORY − 2)` control periods.
const HISTORY: usize = 64;

/// Parameters of [`AdaptiveIntegral`] (also the keys of `kind = "adaptive_integral"` in a
/// scenario's `[controller.force_law]`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "config",
    derive(serde::Deserialize, serde::Serialize, schemars::JsonSchema),
    serde(deny_unknown_fields)
)]
pub struct AdaptiveIntegralParams {
    /// Desired decay rate of the force error, 1/s (> 0; default 1: settled to 2 % in ≈ 4 s).
    #[cfg_attr(feature = "config", serde(default = "default_rate"))]
    pub rate: f64,
    /// Stiffness estimate before any data, N/m (> 0; default 1e4).
    #[cfg_attr(feature = "config", serde(default = "default_k_initial"))]
    pub k_initial: f64,
    /// Lower bound of the estimate, N/m (> 0; default 10).
    #[cfg_attr(feature = "config", serde(default = "default_k_min"))]
    pub k_min: f64,
    /// Upper bound of the estimate, N/m (≥ k_min; default 1e6).
    #[cfg_attr(feature = "config", serde(default = "default_k_max"))]
    pub k_max: f64,
    /// Delay from an offset to the end-effector's motion compensated by the estimator, s
    /// (≥ 0; default 0.07; at most 62 control periods).
    #[cfg_attr(feature = "config", serde(default = "default_lag"))]
    pub lag: f64,
    /// Forgetting factor of the estimator per update, in (0, 1] (default 0.98).
    #[cfg_attr(feature = "config", serde(default = "default_forgetting"))]
    pub forgetting: f64,
    /// |p_f| limit per axis, m (> 0; default none).
    #[cfg_attr(feature = "config", serde(default))]
    pub limit: Option<f64>,
}

fn default_rate() -> f64 {
    1.0
}
fn default_k_initial() -> f64 {
    1e4
}
fn default_k_min() -> f64 {
    10.0
}
fn default_k_max() -> f64 {
    1e6
}
fn default_lag() -> f64 {
    0.07
}
fn default_forgetting() -> f64 {
    0.98
}

impl Default for AdaptiveIntegralParams {
    fn default() -> Self {
        Self {
            rate: default_rate(),
            k_initial: default_k_initial(),
            k_min: default_k_min(),
            k_max: default_k_max(),
            lag: default_lag(),
            forgetting: default_forgetting(),
            limit: None,
        }
    }
}

/// The adaptive integral force law (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveIntegral {
    params: AdaptiveIntegralParams,
    p_f: Vector3<f64>,
    k_hat: Vector3<f64>,
    s_xy: Vector3<f64>,
    s_xx: Vector3<f64>,
    f_prev: Vector3<f64>,
    in_contact: [bool; 3],
    /// Offsets of the last `HISTORY` steps (ring buffer, newest at `head`).
    history: [Vector3<f64>; HISTORY],
    head: usize,
}

impl AdaptiveIntegral {
    /// The law with `params`.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] naming the parameter out of range.
    pub fn new(params: AdaptiveIntegralParams) -> Result<Self, MmError> {
        let p = &params;
        let bad =
            |name: &'static str, value: f64, reason: &'static str| MmError::InvalidParameter {
                name,
                value,
                reason,
            };
        let positive = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(name, v, "must be finite and > 0"))
            }
        };
        positive("rate", p.rate)?;
        positive("k_initial", p.k_initial)?;
        positive("k_min", p.k_min)?;
        positive("k_max", p.k_max)?;
        if p.k_max < p.k_min {
            return Err(bad("k_max", p.k_max, "must be >= k_min"));
        }
        if !(p.lag.is_finite() && p.lag >= 0.0) {
            return Err(bad("lag", p.lag, "must be finite and >= 0"));
        }
        if !(p.forgetting > 0.0 && p.forgetting <= 1.0) {
            return Err(bad("forgetting", p.forgetting, "must be in (0, 1]"));
        }
        if let Some(l) = p.limit {
            positive("limit", l)?;
        }
        let k0 = p.k_initial.clamp(p.k_min, p.k_max);
        Ok(Self {
            params,
            p_f: Vector3::zeros(),
            k_hat: Vector3::repeat(k0),
            s_xy: Vector3::zeros(),
            s_xx: Vector3::zeros(),
            f_prev: Vector3::zeros(),
            in_contact: [false; 3],
            history: [Vector3::zeros(); HISTORY],
            head: 0,
        })
    }

    /// The current stiffness estimate per axis of W, N/m.
    pub fn stiffness_estimate(&self) -> Vector3<f64> {
        self.k_hat
    }

    /// The parameters.
    pub fn params(&self) -> &AdaptiveIntegralParams {
        &self.params
    }

    /// The offset `back` steps ago (0: the newest).
    fn offset_ago(&self, back: usize) -> Vector3<f64> {
        self.history[(self.head + HISTORY - back % HISTORY) % HISTORY]
    }
}

impl ForceLaw for AdaptiveIntegral {
    /// # Errors
    /// [`MmError::InvalidParameter`] for `dt ≤ 0`, [`MmError::NonFinite`] for a NaN/inf force
    /// (the state is then unchanged).
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        check_dt(dt)?;
        check_finite("f_desired", f_desired.as_slice())?;
        check_finite("f_measured", f_measured.as_slice())?;
        let p = self.params;
        let lag_steps = ((p.lag / dt).round() as usize).min(HISTORY - 2);
        let (recent, before) = (self.offset_ago(lag_steps), self.offset_ago(lag_steps + 1));
        for i in 0..3 {
            if f_desired[i] == 0.0 {
                self.in_contact[i] = false;
                continue;
            }
            let error = f_desired[i] - f_measured[i];
            if self.in_contact[i] {
                let d_f = f_measured[i] - self.f_prev[i];
                let d_p = recent[i] - before[i];
                if d_p != 0.0 && error.abs() > 1e-3 * f_desired[i].abs() {
                    self.s_xy[i] = p.forgetting * self.s_xy[i] + d_f * d_p;
                    self.s_xx[i] = p.forgetting * self.s_xx[i] + d_p * d_p;
                    let k = self.s_xy[i] / self.s_xx[i];
                    if k.is_finite() {
                        self.k_hat[i] = k.clamp(p.k_min, p.k_max);
                    }
                }
            }
            self.in_contact[i] = true;
            let mut next = self.p_f[i] + p.rate / self.k_hat[i] * error * dt;
            if let Some(l) = p.limit {
                next = next.clamp(-l, l);
            }
            self.p_f[i] = next;
        }
        self.f_prev = *f_measured;
        self.head = (self.head + 1) % HISTORY;
        self.history[self.head] = self.p_f;
        *p_f = self.p_f;
        Ok(())
    }

    fn reset(&mut self) {
        let params = self.params;
        // `new` accepted these parameters, so it accepts them again.
        if let Ok(fresh) = Self::new(params) {
            *self = fresh;
        }
    }
}

#[cfg(feature = "config")]
impl crate::ConfiguredForceLaw for AdaptiveIntegral {
    const KIND: &'static str = "adaptive_integral";
    type Config = AdaptiveIntegralParams;
    fn from_config(config: &AdaptiveIntegralParams) -> Result<Self, MmError> {
        Self::new(*config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall `f = k (d0 + p_f)` reached `delay` steps after the offset.
    fn settle(k: f64, law: &mut AdaptiveIntegral, delay: usize, steps: usize) -> Vec<f64> {
        let (dt, d0, f_d) = (0.01, 1e-4, Vector3::new(10.0, 0.0, 0.0));
        let mut offsets = vec![0.0; delay + 1];
        let mut f = Vector3::new(k * d0, 0.0, 0.0);
        let mut p_f = Vector3::zeros();
        let mut forces = Vec::with_capacity(steps);
        for _ in 0..steps {
            law.update(dt, &f_d, &f, &mut p_f).unwrap();
            offsets.push(p_f.x);
            let seen = offsets[offsets.len() - 1 - delay];
            f.x = k * (d0 + seen);
            forces.push(f.x);
        }
        forces
    }

    #[test]
    fn the_estimate_converges_to_the_wall_stiffness_and_the_force_to_f_d() {
        for k in [300.0, 3000.0, 30_000.0] {
            let mut law = AdaptiveIntegral::new(AdaptiveIntegralParams {
                lag: 0.07,
                ..Default::default()
            })
            .unwrap();
            let forces = settle(k, &mut law, 7, 2000);
            let est = law.stiffness_estimate().x;
            assert!((est - k).abs() / k < 1e-6, "k = {k}: estimate {est}");
            assert!((forces.last().unwrap() - 10.0).abs() < 1e-6, "k = {k}");
            // Axes without contact learn nothing and keep no offset.
            assert_eq!(law.stiffness_estimate().y, 1e4);
        }
    }

    #[test]
    fn bad_parameters_and_inputs_are_errors() {
        let d = AdaptiveIntegralParams::default();
        for p in [
            AdaptiveIntegralParams { rate: 0.0, ..d },
            AdaptiveIntegralParams { k_min: -1.0, ..d },
            AdaptiveIntegralParams { k_max: 1.0, ..d },
            AdaptiveIntegralParams {
                forgetting: 1.5,
                ..d
            },
            AdaptiveIntegralParams { lag: f64::NAN, ..d },
            AdaptiveIntegralParams {
                limit: Some(0.0),
                ..d
            },
        ] {
            assert!(AdaptiveIntegral::new(p).is_err(), "{p:?}");
        }
        let mut law = AdaptiveIntegral::new(d).unwrap();
        let mut p_f = Vector3::zeros();
        let f_d = Vector3::new(1.0, 0.0, 0.0);
        assert!(law.update(0.0, &f_d, &Vector3::zeros(), &mut p_f).is_err());
        let nan = Vector3::new(f64::NAN, 0.0, 0.0);
        let before = law.clone();
        assert!(law.update(0.01, &f_d, &nan, &mut p_f).is_err());
        assert_eq!(law, before);
    }
}
