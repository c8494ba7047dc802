//! `summary.json`: the key numbers of a run.

use super::Trace;
use serde::Serialize;

/// Key numbers of one run (all SI units; see `docs/scenarios.md` for the definitions).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub name: String,
    /// `"ok"`, `"failed"` for a run that stopped with an error, or `"cancelled"` for one
    /// stopped from outside (its cancel flag, e.g. Ctrl-C in Python); the numbers then cover
    /// the steps simulated before it.
    pub status: String,
    /// The error of a failed run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Simulated time at which a failed run stopped, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_at_s: Option<f64>,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Control steps.
    pub steps: usize,
    /// Wall-clock time of the loop, s.
    pub wall_time_s: f64,
    /// Simulated time / wall-clock time.
    pub realtime_factor: f64,
    /// RMS of |p_WE − p_ref| over the free-space steps, m: steps in which neither the
    /// end-effector nor its reference p_ref (the trajectory before any force offset)
    /// penetrates a wall.
    pub ee_rms_error_free_m: f64,
    /// Max of |p_WE − p_ref| over the free-space steps, m.
    pub ee_max_error_free_m: f64,
    /// Time with at least one wall penetrated, s.
    pub contact_time_s: f64,
    /// |f_WE| (true force) at the last step, N.
    pub force_final_n: f64,
    /// RMS of |f_d − f_WE| over the steps in which the observer reports contact
    /// (f_d ≠ 0), N (0 if never).
    pub force_rms_error_contact_n: f64,
    /// Largest penetration, m.
    pub max_penetration_m: f64,
    /// Smallest actual ρ (ρ1), m.
    pub rho_min_seen: f64,
    /// Largest actual ρ (ρ1), m.
    pub rho_max_seen: f64,
    /// Steps with the actual ρ more than 1 mm outside the hard limits [ρ_min, ρ_max].
    pub rho_violations: usize,
    /// Path length of the base origin in the plane, m.
    pub base_travel_m: f64,
    /// Largest |d³p_WE/dt³| by finite differences of the EE velocity at the control rate,
    /// m/s³.
    pub ee_peak_jerk_m_s3: f64,
    /// Rows with a non-finite entry.
    pub nan_steps: usize,
    /// Control steps in which the plant held a joint at a position limit.
    pub saturated_steps_position: u64,
    /// Control steps in which the plant clamped a joint velocity.
    pub saturated_steps_velocity: u64,
    /// Control steps in which the plant clamped a torque command to its effort limit.
    pub saturated_steps_effort: u64,
}

/// The column indices the summary reads (task-space columns of [`Trace::columns`]).
#[derive(Debug, Clone, Copy)]
struct Cols {
    err: usize,
    contact: usize,
    depth: usize,
    rho: usize,
    ref_depth: usize,
    lo: usize,
    hi: usize,
    bx: usize,
    by: usize,
    ee: usize,
    ft: usize,
    fd: usize,
}

/// The summary computed online, one row at a time, in constant memory: the same numbers,
/// bit for bit, as [`Summary::of`] on the whole trace (which uses it).
#[derive(Debug, Clone)]
pub struct SummaryAccumulator {
    cols: Cols,
    dt: f64,
    s: Summary,
    free_n: usize,
    free_sq: f64,
    fc_n: usize,
    fc_sq: f64,
    /// The last three EE positions (newest first) and the last base position.
    ee_hist: [mm_core::na::Vector3<f64>; 3],
    base_prev: (f64, f64),
    last_force: f64,
}

impl SummaryAccumulator {
    /// An empty summary of the run `name` whose rows have the layout of `layout` (a trace
    /// of the same model; only its column indices are read) at control period `dt`.
    pub fn new(name: &str, layout: &Trace, dt: f64) -> Self {
        let c = |s: &str| layout.col(s);
        Self {
            cols: Cols {
                err: c("ee_err"),
                contact: c("contact"),
                depth: c("depth"),
                rho: c("rho"),
                ref_depth: c("ref_depth"),
                lo: c("rho_lo"),
                hi: c("rho_hi"),
                bx: c("base_x"),
                by: c("base_y"),
                ee: c("ee_x"),
                ft: c("f_true_x"),
                fd: c("f_d_x"),
            },
            dt,
            s: Summary {
                name: name.to_string(),
                status: "ok".to_string(),
                error: None,
                failed_at_s: None,
                duration_s: 0.0,
                steps: 0,
                wall_time_s: 0.0,
                realtime_factor: 0.0,
                ee_rms_error_free_m: 0.0,
                ee_max_error_free_m: 0.0,
                contact_time_s: 0.0,
                force_final_n: 0.0,
                force_rms_error_contact_n: 0.0,
                max_penetration_m: 0.0,
                rho_min_seen: f64::INFINITY,
                rho_max_seen: f64::NEG_INFINITY,
                rho_violations: 0,
                base_travel_m: 0.0,
                ee_peak_jerk_m_s3: 0.0,
                nan_steps: 0,
                saturated_steps_position: 0,
                saturated_steps_velocity: 0,
                saturated_steps_effort: 0,
            },
            free_n: 0,
            free_sq: 0.0,
            fc_n: 0,
            fc_sq: 0.0,
            ee_hist: [mm_core::na::Vector3::zeros(); 3],
            base_prev: (0.0, 0.0),
            last_force: 0.0,
        }
    }

    /// Adds the next row (`r`: one row of the trace layout).
    pub fn add(&mut self, r: &[f64]) {
        let (c, dt) = (self.cols, self.dt);
        let k = self.s.steps;
        self.s.steps += 1;
        let v3 = |i: usize| mm_core::na::Vector3::new(r[i], r[i + 1], r[i + 2]);
        let ee = v3(c.ee);
        // The history is kept for every row, so the differences below see the same rows
        // as a pass over the whole trace.
        let base = (r[c.bx], r[c.by]);
        let (ee1, ee2, ee3) = (self.ee_hist[0], self.ee_hist[1], self.ee_hist[2]);
        let base_prev = self.base_prev;
        self.ee_hist = [ee, ee1, ee2];
        self.base_prev = base;
        self.last_force = v3(c.ft).norm();
        let s = &mut self.s;
        if r.iter().any(|x| !x.is_finite()) {
            s.nan_steps += 1;
            return;
        }
        if r[c.contact] > 0.5 {
            s.contact_time_s += dt;
        } else if r[c.ref_depth] <= 0.0 {
            self.free_n += 1;
            self.free_sq += r[c.err] * r[c.err];
            s.ee_max_error_free_m = s.ee_max_error_free_m.max(r[c.err]);
        }
        let fd = v3(c.fd);
        if fd.norm() > 0.0 {
            self.fc_n += 1;
            self.fc_sq += (fd - v3(c.ft)).norm_squared();
        }
        s.max_penetration_m = s.max_penetration_m.max(r[c.depth]);
        s.rho_min_seen = s.rho_min_seen.min(r[c.rho]);
        s.rho_max_seen = s.rho_max_seen.max(r[c.rho]);
        if r[c.rho] < r[c.lo] - 1e-3 || r[c.rho] > r[c.hi] + 1e-3 {
            s.rho_violations += 1;
        }
        if k > 0 {
            s.base_travel_m += (base.0 - base_prev.0).hypot(base.1 - base_prev.1);
        }
        if k >= 3 {
            // Third backward difference of the EE position.
            let jerk = (ee - 3.0 * ee1 + 3.0 * ee2 - ee3) / (dt * dt * dt);
            s.ee_peak_jerk_m_s3 = s.ee_peak_jerk_m_s3.max(jerk.norm());
        }
    }

    /// The summary of the rows added so far; `wall_time_s` is the loop's wall-clock time
    /// and `saturation` the plant's limit counts.
    pub fn finish(&self, wall_time_s: f64, saturation: crate::plant::Saturation) -> Summary {
        let mut s = self.s.clone();
        let n = s.steps;
        s.duration_s = n as f64 * self.dt;
        s.wall_time_s = wall_time_s;
        s.realtime_factor = if wall_time_s > 0.0 {
            n as f64 * self.dt / wall_time_s
        } else {
            f64::INFINITY
        };
        if self.free_n > 0 {
            s.ee_rms_error_free_m = (self.free_sq / self.free_n as f64).sqrt();
        }
        if self.fc_n > 0 {
            s.force_rms_error_contact_n = (self.fc_sq / self.fc_n as f64).sqrt();
        }
        if n > 0 {
            s.force_final_n = self.last_force;
        }
        if !s.rho_min_seen.is_finite() {
            s.rho_min_seen = 0.0;
            s.rho_max_seen = 0.0;
        }
        s.saturated_steps_position = saturation.position;
        s.saturated_steps_velocity = saturation.velocity;
        s.saturated_steps_effort = saturation.effort;
        s
    }
}

impl crate::trace::RowSink for SummaryAccumulator {
    /// Adds every row of `block` (a summary-only run: constant memory).
    fn rows(&mut self, block: &Trace) -> Result<(), String> {
        for k in 0..block.len() {
            self.add(block.row(k));
        }
        Ok(())
    }
}

impl Summary {
    /// Computes the summary of `trace` (a pass of [`SummaryAccumulator`] over its rows).
    pub fn of(name: &str, trace: &Trace) -> Self {
        let mut acc = SummaryAccumulator::new(name, trace, trace.dt);
        for k in 0..trace.len() {
            acc.add(trace.row(k));
        }
        acc.finish(trace.wall_time_s, trace.saturation)
    }

    /// Marks the summary as the one of a run that failed at `t` (s) with `error`.
    pub fn failed(mut self, t: f64, error: &str) -> Self {
        self.status = "failed".to_string();
        self.error = Some(error.to_string());
        self.failed_at_s = Some(t);
        self
    }

    /// The summary as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
