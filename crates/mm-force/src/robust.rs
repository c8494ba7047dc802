//! A contact observer robust to poor force sensing (thesis §4.3 remark on Eq. 4.11,
//! §6.1.2 drifting sensor, §7.1 future work).
//!
//! Per sample, in this order:
//! 1. **Invalid readings.** A sample with a NaN/inf entry is replaced by the last valid
//!    sample (zero before the first one) — *hold last value* — and counted
//!    ([`RobustObserver::rejected_samples`], [`RobustObserver::last_sample_rejected`]).
//!    After more than `max_consecutive_invalid` invalid samples in a row `observe` returns
//!    [`MmError::NonFinite`] and leaves its state and output unchanged. NaN never reaches
//!    the output.
//! 2. **Bias zeroing.** The first `bias.initial_samples` samples are averaged into the
//!    sensor offset estimate `b` (no contact is declared and the output force is zero
//!    meanwhile). Afterwards, if `bias.time_constant = Some(τ_b)`, a slow first-order
//!    estimator `b ← b + (1 − e^{−dt/τ_b}) (f_raw − b)` tracks drift; it is **frozen**
//!    while any axis is in contact or its contact measure exceeds its off threshold.
//! 3. **Low-pass.** `y ← y + α (f_raw − b − y)`, `α = 1 − e^{−dt/τ}`: the exact
//!    (zero-order-hold) discretisation of `τ ẏ + y = u`, so a step reaches `1 − e^{−1}`
//!    of its height after exactly τ. `τ` is given directly or as `1 / (2π f_c)`.
//! 4. **Contact decision with hysteresis and debounce**, per axis of W, on the contact
//!    measure `s_i` of the filtered force (`y_i`, `−y_i` or `|y_i|` depending on the
//!    axis' [`ContactDirection`]): contact switches on once `s_i > on_i` has held for
//!    `debounce_on` seconds and off once `s_i < off_i` has held for `debounce_off`
//!    seconds (`on_i > off_i`). "Held for T" means: the condition became true at sample
//!    k0 and is still true at a sample k with `Σ_{k0<j≤k} dt_j ≥ T` (so a debounce of
//!    `n·dt` declares contact exactly `n` samples, i.e. T seconds, after the crossing;
//!    T = 0 declares it on the crossing sample).
//! 5. Output: `in_contact`, `f_filtered = y`, `f_desired,i = f_desired,i` on axes in
//!    contact, else 0 (Eq. 4.11).
//!
//! Real-time safe: yes.

use crate::util::{check_axes_finite, check_axes_non_negative, check_dt};
use mm_core::validate::{check_finite, check_non_negative, check_positive};
use mm_core::{ContactObserver, ContactState, MmError};
use nalgebra::Vector3;

/// Slack (s) in the debounce comparison, so that `n` samples of `dt` count as `n·dt`
/// despite rounding.
const DEBOUNCE_SLACK: f64 = 1e-9;

/// Which sign of the force on one axis of W indicates contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactDirection {
    /// The axis never reports contact.
    Disabled,
    /// Contact when the EE pushes along +axis (`s = f_i`).
    Positive,
    /// Contact when the EE pushes along −axis (`s = −f_i`).
    Negative,
    /// Contact in either direction (`s = |f_i|`).
    Either,
}

impl ContactDirection {
    fn measure(self, f: f64) -> f64 {
        match self {
            ContactDirection::Disabled => f64::NEG_INFINITY,
            ContactDirection::Positive => f,
            ContactDirection::Negative => -f,
            ContactDirection::Either => f.abs(),
        }
    }
}

/// First-order low-pass filter setting.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum LowPass {
    /// No filtering (`y = f_raw − b`).
    None,
    /// Time constant τ, s, `> 0`.
    TimeConstant(f64),
    /// Cut-off (−3 dB) frequency f_c, Hz, `> 0`; τ = 1 / (2π f_c).
    CutoffHz(f64),
}

impl LowPass {
    /// The time constant τ (s); 0 for [`LowPass::None`].
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] unless τ or f_c is finite and `> 0`.
    pub fn time_constant(self) -> Result<f64, MmError> {
        match self {
            LowPass::None => Ok(0.0),
            LowPass::TimeConstant(tau) => {
                check_positive("low_pass.time_constant", tau)?;
                Ok(tau)
            }
            LowPass::CutoffHz(fc) => {
                check_positive("low_pass.cutoff_hz", fc)?;
                Ok(1.0 / (2.0 * std::f64::consts::PI * fc))
            }
        }
    }
}

/// Sensor-offset estimation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasEstimation {
    /// Number of initial samples averaged into the offset estimate (0: start from zero).
    pub initial_samples: usize,
    /// Time constant τ_b (s, `> 0`) of the slow drift estimator; `None`: the estimate is
    /// frozen after the initial samples.
    pub time_constant: Option<f64>,
}

impl BiasEstimation {
    /// No bias removal.
    pub const NONE: Self = Self {
        initial_samples: 0,
        time_constant: None,
    };
}

/// Parameters of a [`RobustObserver`]. Forces in N, in W; times in s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustObserverParams {
    /// Per-axis contact direction.
    pub direction: [ContactDirection; 3],
    /// Threshold (N, `> off`) on the contact measure that switches contact on.
    pub on_threshold: Vector3<f64>,
    /// Threshold (N, `>= 0`) below which contact switches off.
    pub off_threshold: Vector3<f64>,
    /// Time (s, `>= 0`) the on-condition must hold before contact is declared.
    pub debounce_on: f64,
    /// Time (s, `>= 0`) the off-condition must hold before contact is released.
    pub debounce_off: f64,
    /// Desired contact force per axis while in contact, N (Eq. 4.11).
    pub f_desired: Vector3<f64>,
    /// Offset estimation.
    pub bias: BiasEstimation,
    /// Low-pass filter.
    pub low_pass: LowPass,
    /// Invalid (NaN/inf) samples tolerated in a row (held at the last valid value) before
    /// `observe` errors.
    pub max_consecutive_invalid: usize,
}

/// Contact observer with hysteresis, debounce, bias zeroing, low-pass filtering and a
/// hold-last-value policy for invalid samples (see the module doc).
#[derive(Debug, Clone)]
pub struct RobustObserver {
    params: RobustObserverParams,
    tau: f64,
    bias_tau: Option<f64>,
    // state
    bias: Vector3<f64>,
    bias_sum: Vector3<f64>,
    samples_seen: usize,
    filtered: Vector3<f64>,
    in_contact: [bool; 3],
    pending: [bool; 3],
    pending_time: [f64; 3],
    last_valid: Vector3<f64>,
    rejected: usize,
    consecutive_invalid: usize,
    last_rejected: bool,
}

impl RobustObserver {
    /// Validates the parameters.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for negative/non-finite thresholds or debounce times,
    /// `on_threshold <= off_threshold` on an enabled axis, a non-positive filter or bias
    /// time constant; [`MmError::NonFinite`] for a NaN/inf `f_desired`.
    pub fn new(params: RobustObserverParams) -> Result<Self, MmError> {
        check_axes_non_negative("on_threshold", &params.on_threshold)?;
        check_axes_non_negative("off_threshold", &params.off_threshold)?;
        for i in 0..3 {
            if params.direction[i] != ContactDirection::Disabled
                && params.on_threshold[i] <= params.off_threshold[i]
            {
                return Err(MmError::InvalidParameter {
                    name: "on_threshold",
                    value: params.on_threshold[i],
                    reason: "must be > off_threshold (hysteresis)",
                });
            }
        }
        check_non_negative("debounce_on", params.debounce_on)?;
        check_non_negative("debounce_off", params.debounce_off)?;
        check_axes_finite("f_desired", &params.f_desired)?;
        let tau = params.low_pass.time_constant()?;
        if let Some(tb) = params.bias.time_constant {
            check_positive("bias.time_constant", tb)?;
        }
        Ok(Self {
            params,
            tau,
            bias_tau: params.bias.time_constant,
            bias: Vector3::zeros(),
            bias_sum: Vector3::zeros(),
            samples_seen: 0,
            filtered: Vector3::zeros(),
            in_contact: [false; 3],
            pending: [false; 3],
            pending_time: [0.0; 3],
            last_valid: Vector3::zeros(),
            rejected: 0,
            consecutive_invalid: 0,
            last_rejected: false,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &RobustObserverParams {
        &self.params
    }

    /// The low-pass time constant τ, s (0: no filter).
    pub fn time_constant(&self) -> f64 {
        self.tau
    }

    /// Current sensor-offset estimate b, N, in W.
    pub fn bias(&self) -> &Vector3<f64> {
        &self.bias
    }

    /// `true` until the initial bias samples have been collected.
    pub fn calibrating(&self) -> bool {
        self.samples_seen < self.params.bias.initial_samples
    }

    /// Invalid samples replaced since construction or the last reset.
    pub fn rejected_samples(&self) -> usize {
        self.rejected
    }

    /// Whether the last processed sample was invalid (and replaced).
    pub fn last_sample_rejected(&self) -> bool {
        self.last_rejected
    }

    fn write(&self, contact: &mut ContactState) {
        for i in 0..3 {
            contact.in_contact[i] = self.in_contact[i];
            contact.f_desired[i] = if self.in_contact[i] {
                self.params.f_desired[i]
            } else {
                0.0
            };
        }
        contact.f_filtered = self.filtered;
    }
}

impl ContactObserver for RobustObserver {
    /// Processes one sample (see the module doc for the steps).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for `dt <= 0`; [`MmError::NonFinite`] for a NaN/inf
    /// `t`, or once more than `max_consecutive_invalid` invalid samples came in a row.
    /// On error the state and `contact` are unchanged.
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        f_measured: &Vector3<f64>,
        contact: &mut ContactState,
    ) -> Result<(), MmError> {
        check_finite("t", &[t])?;
        check_dt(dt)?;
        // 1. invalid samples: hold the last valid value
        let raw = match check_axes_finite("f_measured", f_measured) {
            Ok(()) => {
                self.consecutive_invalid = 0;
                self.last_rejected = false;
                self.last_valid = *f_measured;
                *f_measured
            }
            Err(e) => {
                if self.consecutive_invalid >= self.params.max_consecutive_invalid {
                    return Err(e);
                }
                self.consecutive_invalid += 1;
                self.rejected += 1;
                self.last_rejected = true;
                self.last_valid
            }
        };
        // 2a. initial bias samples
        if self.samples_seen < self.params.bias.initial_samples {
            self.bias_sum += raw;
            self.samples_seen += 1;
            if self.samples_seen == self.params.bias.initial_samples {
                self.bias = self.bias_sum / self.samples_seen as f64;
            }
            self.write(contact);
            return Ok(());
        }
        // 3. low-pass of the unbiased force
        let alpha = if self.tau > 0.0 {
            -(-dt / self.tau).exp_m1()
        } else {
            1.0
        };
        self.filtered += (raw - self.bias - self.filtered) * alpha;
        // 4. hysteresis + debounce per axis
        let mut freeze_bias = false;
        for i in 0..3 {
            let s = self.params.direction[i].measure(self.filtered[i]);
            let (cond, wait) = if self.in_contact[i] {
                (s < self.params.off_threshold[i], self.params.debounce_off)
            } else {
                (s > self.params.on_threshold[i], self.params.debounce_on)
            };
            if cond {
                if self.pending[i] {
                    self.pending_time[i] += dt;
                } else {
                    self.pending[i] = true;
                    self.pending_time[i] = 0.0;
                }
                if self.pending_time[i] + DEBOUNCE_SLACK >= wait {
                    self.in_contact[i] = !self.in_contact[i];
                    self.pending[i] = false;
                    self.pending_time[i] = 0.0;
                }
            } else {
                self.pending[i] = false;
                self.pending_time[i] = 0.0;
            }
            if self.in_contact[i] || s > self.params.off_threshold[i] {
                freeze_bias = true;
            }
        }
        // 2b. slow drift estimator, frozen near contact
        if let Some(tb) = self.bias_tau {
            if !freeze_bias {
                let beta = -(-dt / tb).exp_m1();
                self.bias += (raw - self.bias) * beta;
            }
        }
        self.write(contact);
        Ok(())
    }

    /// Forgets the bias estimate, filter, contact flags and invalid-sample counters.
    fn reset(&mut self) {
        self.bias = Vector3::zeros();
        self.bias_sum = Vector3::zeros();
        self.samples_seen = 0;
        self.filtered = Vector3::zeros();
        self.in_contact = [false; 3];
        self.pending = [false; 3];
        self.pending_time = [0.0; 3];
        self.last_valid = Vector3::zeros();
        self.rejected = 0;
        self.consecutive_invalid = 0;
        self.last_rejected = false;
    }
}
