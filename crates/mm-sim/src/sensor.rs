//! A wrist force-sensor model: Gaussian noise, constant bias, bounded drift, a sample
//! rate and a transport delay, all reproducible from a seed.
//!
//! Each sample (taken every `1 / rate_hz` s, held in between) is
//!
//! ```text
//! f_meas,k = f_true(t_k) + bias + drift_k + noise_k,   noise_k ~ N(0, noise_std² I)
//! drift_k  = reflect(drift_{k−1} + drift_rate · √T_s · N(0, I), ±drift_bound)
//! ```
//!
//! a random walk reflected at `±drift_bound` per axis (the real robot's sensor drifted
//! within about ±1 N, thesis §6.1.2). The output is the sample taken `delay_s` earlier
//! (rounded to whole samples; a preallocated ring buffer) and is zero until the first
//! delayed sample arrives. All quantities are f_WE in W, N.
//!
//! Real-time safe: yes ([`ForceSensor::measure`] does not allocate).

use crate::rng::Rng;
use mm_core::na::Vector3;
use mm_core::validate::{check_finite, check_non_negative, check_positive};
use mm_core::MmError;

/// Parameters of [`ForceSensor`]. `Default` is an ideal sensor (no noise, bias, drift or
/// delay, sampled at every call).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceSensorParams {
    /// Standard deviation of the white noise per axis, N.
    pub noise_std: f64,
    /// Constant bias, N, in W.
    pub bias: Vector3<f64>,
    /// Random-walk intensity of the drift, N/√s (std of the increment over 1 s).
    pub drift_rate: f64,
    /// Bound of the drift per axis, N (the walk is reflected at ±bound).
    pub drift_bound: f64,
    /// Sample rate, Hz; `None` samples at every call of [`ForceSensor::measure`].
    pub rate_hz: Option<f64>,
    /// Transport delay, s (rounded to whole sample periods).
    pub delay_s: f64,
}

impl ForceSensorParams {
    /// Errors on a negative or non-finite parameter, a non-positive rate, or a drift
    /// intensity without a bound.
    pub fn validate(&self) -> Result<(), MmError> {
        check_non_negative("sensor.noise_std", self.noise_std)?;
        check_finite("sensor.bias", self.bias.as_slice())?;
        check_non_negative("sensor.drift_rate", self.drift_rate)?;
        check_non_negative("sensor.drift_bound", self.drift_bound)?;
        check_non_negative("sensor.delay_s", self.delay_s)?;
        if let Some(r) = self.rate_hz {
            check_positive("sensor.rate_hz", r)?;
        }
        if self.drift_rate > 0.0 && self.drift_bound == 0.0 {
            return Err(MmError::InvalidParameter {
                name: "sensor.drift_bound",
                value: 0.0,
                reason: "must be > 0 when drift_rate > 0",
            });
        }
        Ok(())
    }
}

/// The sensor model; see the module documentation.
#[derive(Debug, Clone)]
pub struct ForceSensor {
    params: ForceSensorParams,
    period: f64,
    rng: Rng,
    drift: Vector3<f64>,
    ring: Vec<Vector3<f64>>,
    head: usize,
    next_sample_t: Option<f64>,
    output: Vector3<f64>,
}

impl ForceSensor {
    /// A sensor called every `call_dt` s (the control period), seeded with `seed`.
    ///
    /// # Errors
    /// As [`ForceSensorParams::validate`]; `InvalidParameter` if `call_dt ≤ 0`.
    pub fn new(params: ForceSensorParams, call_dt: f64, seed: u64) -> Result<Self, MmError> {
        params.validate()?;
        check_positive("control_dt", call_dt)?;
        let period = params.rate_hz.map_or(call_dt, |r| 1.0 / r);
        let delay = (params.delay_s / period).round();
        if delay > 1e6 {
            return Err(MmError::InvalidParameter {
                name: "sensor.delay_s",
                value: params.delay_s,
                reason: "longer than 1e6 sample periods",
            });
        }
        let delay_samples = delay as usize;
        Ok(Self {
            params,
            period,
            rng: Rng::seed_from_u64(seed),
            drift: Vector3::zeros(),
            ring: vec![Vector3::zeros(); delay_samples + 1],
            head: 0,
            next_sample_t: None,
            output: Vector3::zeros(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &ForceSensorParams {
        &self.params
    }

    /// Sample period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Delay in whole samples.
    pub fn delay_samples(&self) -> usize {
        self.ring.len() - 1
    }

    /// The current drift, N.
    pub fn drift(&self) -> Vector3<f64> {
        self.drift
    }

    /// Measures the true force `f_true` (N, in W) at time `t` (s; non-decreasing
    /// between calls) and returns the sensor output. Real-time safe.
    ///
    /// # Errors
    /// `NonFinite` if `t` or `f_true` is NaN/inf.
    pub fn measure(&mut self, t: f64, f_true: &Vector3<f64>) -> Result<Vector3<f64>, MmError> {
        check_finite("t", &[t])?;
        check_finite("f_true", f_true.as_slice())?;
        let due = match self.next_sample_t {
            None => true,
            Some(next) => t >= next - 1e-6 * self.period,
        };
        if due {
            let sample = self.sample(f_true);
            self.head = (self.head + 1) % self.ring.len();
            self.ring[self.head] = sample;
            // Oldest entry: the sample taken `delay_samples` samples ago.
            self.output = self.ring[(self.head + 1) % self.ring.len()];
            let mut next = self.next_sample_t.unwrap_or(t) + self.period;
            while next <= t {
                next += self.period;
            }
            self.next_sample_t = Some(next);
        }
        Ok(self.output)
    }

    fn sample(&mut self, f_true: &Vector3<f64>) -> Vector3<f64> {
        let p = &self.params;
        let step = p.drift_rate * self.period.sqrt();
        let b = p.drift_bound;
        let mut out = *f_true + p.bias;
        for i in 0..3 {
            if step > 0.0 {
                let mut d = self.drift[i] + step * self.rng.gaussian();
                // Reflect into [−b, b] (a step can exceed 2b only for huge intensities).
                for _ in 0..8 {
                    if d > b {
                        d = 2.0 * b - d;
                    } else if d < -b {
                        d = -2.0 * b - d;
                    } else {
                        break;
                    }
                }
                self.drift[i] = d.clamp(-b, b);
            }
            out[i] += self.drift[i];
            if p.noise_std > 0.0 {
                out[i] += p.noise_std * self.rng.gaussian();
            }
        }
        out
    }

    /// Restarts from the seed's state: zero drift, empty delay line.
    pub fn reset(&mut self, seed: u64) {
        self.rng = Rng::seed_from_u64(seed);
        self.drift = Vector3::zeros();
        self.ring.iter_mut().for_each(|s| *s = Vector3::zeros());
        self.head = 0;
        self.next_sample_t = None;
        self.output = Vector3::zeros();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::assert_close;

    const DT: f64 = 0.01;

    #[test]
    fn ideal_sensor_returns_the_true_force() {
        let mut s = ForceSensor::new(ForceSensorParams::default(), DT, 1).unwrap();
        for k in 0..10 {
            let f = Vector3::new(k as f64, -1.0, 0.5);
            assert_eq!(s.measure(k as f64 * DT, &f).unwrap(), f);
        }
    }

    #[test]
    fn bias_shifts_and_noise_has_the_requested_std() {
        let p = ForceSensorParams {
            noise_std: 0.3,
            bias: Vector3::new(1.0, -2.0, 0.0),
            ..Default::default()
        };
        let mut s = ForceSensor::new(p, DT, 5).unwrap();
        let n = 50_000;
        let (mut m, mut m2) = (Vector3::zeros(), Vector3::zeros());
        for k in 0..n {
            let y = s
                .measure(k as f64 * DT, &Vector3::new(3.0, 3.0, 3.0))
                .unwrap();
            m += y;
            m2 += y.component_mul(&y);
        }
        m /= n as f64;
        m2 /= n as f64;
        assert_close!(m, Vector3::new(4.0, 1.0, 3.0), epsilon = 0.01);
        for i in 0..3 {
            let sd = (m2[i] - m[i] * m[i]).sqrt();
            assert!((sd - 0.3).abs() < 0.01, "axis {i}: std {sd}");
        }
    }

    #[test]
    fn drift_stays_within_its_bound_and_wanders_across_it() {
        let p = ForceSensorParams {
            drift_rate: 1.0,
            drift_bound: 1.0,
            ..Default::default()
        };
        let mut s = ForceSensor::new(p, DT, 9).unwrap();
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for k in 0..100_000 {
            let y = s.measure(k as f64 * DT, &Vector3::zeros()).unwrap();
            for i in 0..3 {
                assert!(y[i].abs() <= 1.0, "drift {} out of bound", y[i]);
            }
            lo = lo.min(y.x);
            hi = hi.max(y.x);
        }
        // Over 1000 s a 1 N/√s walk visits most of [−1, 1].
        assert!(lo < -0.8 && hi > 0.8, "range [{lo}, {hi}]");
    }

    #[test]
    fn delay_shifts_a_step_by_whole_samples() {
        let p = ForceSensorParams {
            delay_s: 0.03,
            ..Default::default()
        };
        let mut s = ForceSensor::new(p, DT, 0).unwrap();
        assert_eq!(s.delay_samples(), 3);
        let step = |k: usize| if k >= 5 { 10.0 } else { 1.0 };
        for k in 0..12 {
            let y = s
                .measure(k as f64 * DT, &Vector3::new(step(k), 0.0, 0.0))
                .unwrap();
            let expected = if k < 3 { 0.0 } else { step(k - 3) };
            assert_eq!(y.x, expected, "k = {k}");
        }
    }

    #[test]
    fn slow_rate_holds_each_sample_between_updates() {
        let p = ForceSensorParams {
            rate_hz: Some(25.0), // every 4 control steps of 0.01 s
            ..Default::default()
        };
        let mut s = ForceSensor::new(p, DT, 0).unwrap();
        for k in 0..16 {
            let y = s
                .measure(k as f64 * DT, &Vector3::new(k as f64, 0.0, 0.0))
                .unwrap();
            assert_eq!(y.x, (k - k % 4) as f64, "k = {k}");
        }
    }

    #[test]
    fn same_seed_reproduces_the_noise_and_reset_restarts_it() {
        let p = ForceSensorParams {
            noise_std: 1.0,
            drift_rate: 0.5,
            drift_bound: 1.0,
            ..Default::default()
        };
        let run = |s: &mut ForceSensor| -> Vec<f64> {
            (0..100)
                .map(|k| s.measure(k as f64 * DT, &Vector3::zeros()).unwrap().y)
                .collect()
        };
        let mut a = ForceSensor::new(p, DT, 3).unwrap();
        let mut b = ForceSensor::new(p, DT, 3).unwrap();
        let mut c = ForceSensor::new(p, DT, 4).unwrap();
        let ra = run(&mut a);
        assert_eq!(ra, run(&mut b));
        assert_ne!(ra, run(&mut c));
        a.reset(3);
        assert_eq!(ra, run(&mut a));
    }

    #[test]
    fn invalid_parameters_and_inputs_are_errors() {
        let bad = [
            ForceSensorParams {
                noise_std: -1.0,
                ..Default::default()
            },
            ForceSensorParams {
                rate_hz: Some(0.0),
                ..Default::default()
            },
            ForceSensorParams {
                delay_s: f64::NAN,
                ..Default::default()
            },
            ForceSensorParams {
                drift_rate: 1.0,
                ..Default::default()
            },
            ForceSensorParams {
                bias: Vector3::new(0.0, f64::INFINITY, 0.0),
                ..Default::default()
            },
        ];
        for p in bad {
            assert!(ForceSensor::new(p, DT, 0).is_err(), "{p:?}");
        }
        assert!(ForceSensor::new(ForceSensorParams::default(), 0.0, 0).is_err());
        let long = ForceSensorParams {
            delay_s: 1e9,
            ..Default::default()
        };
        assert!(ForceSensor::new(long, DT, 0).is_err());
        let mut s = ForceSensor::new(ForceSensorParams::default(), DT, 0).unwrap();
        assert!(s.measure(0.0, &Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(s.measure(f64::INFINITY, &Vector3::zeros()).is_err());
    }
}
