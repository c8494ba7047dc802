//! `summary.json`: the key numbers of a run.

use super::Trace;
use serde::Serialize;

/// Key numbers of one run (all SI units; see `docs/scenarios.md` for the definitions).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub name: String,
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

impl Summary {
    /// Computes the summary of `trace`.
    pub fn of(name: &str, trace: &Trace) -> Self {
        let n = trace.len();
        let dt = trace.dt;
        let c = |s: &str| trace.col(s);
        let (c_err, c_contact, c_depth, c_rho) = (c("ee_err"), c("contact"), c("depth"), c("rho"));
        let c_ref_depth = c("ref_depth");
        let (c_lo, c_hi, c_bx, c_by) = (c("rho_lo"), c("rho_hi"), c("base_x"), c("base_y"));
        let (c_ee, c_ft, c_fd) = (c("ee_x"), c("f_true_x"), c("f_d_x"));
        let mut s = Summary {
            name: name.to_string(),
            duration_s: n as f64 * dt,
            steps: n,
            wall_time_s: trace.wall_time_s,
            realtime_factor: if trace.wall_time_s > 0.0 {
                n as f64 * dt / trace.wall_time_s
            } else {
                f64::INFINITY
            },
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
            saturated_steps_position: trace.saturation.position,
            saturated_steps_velocity: trace.saturation.velocity,
            saturated_steps_effort: trace.saturation.effort,
        };
        let (mut free_n, mut free_sq) = (0usize, 0.0);
        let (mut fc_n, mut fc_sq) = (0usize, 0.0);
        let v3 = |r: &[f64], i: usize| mm_core::na::Vector3::new(r[i], r[i + 1], r[i + 2]);
        for k in 0..n {
            let r = trace.row(k);
            if r.iter().any(|x| !x.is_finite()) {
                s.nan_steps += 1;
                continue;
            }
            if r[c_contact] > 0.5 {
                s.contact_time_s += dt;
            } else if r[c_ref_depth] <= 0.0 {
                free_n += 1;
                free_sq += r[c_err] * r[c_err];
                s.ee_max_error_free_m = s.ee_max_error_free_m.max(r[c_err]);
            }
            let fd = v3(r, c_fd);
            if fd.norm() > 0.0 {
                fc_n += 1;
                fc_sq += (fd - v3(r, c_ft)).norm_squared();
            }
            s.max_penetration_m = s.max_penetration_m.max(r[c_depth]);
            s.rho_min_seen = s.rho_min_seen.min(r[c_rho]);
            s.rho_max_seen = s.rho_max_seen.max(r[c_rho]);
            if r[c_rho] < r[c_lo] - 1e-3 || r[c_rho] > r[c_hi] + 1e-3 {
                s.rho_violations += 1;
            }
            if k > 0 {
                let p = trace.row(k - 1);
                s.base_travel_m += (r[c_bx] - p[c_bx]).hypot(r[c_by] - p[c_by]);
            }
            if k >= 3 {
                // Third backward difference of the EE position.
                let p = |j: usize| v3(trace.row(k - j), c_ee);
                let jerk = (p(0) - 3.0 * p(1) + 3.0 * p(2) - p(3)) / (dt * dt * dt);
                s.ee_peak_jerk_m_s3 = s.ee_peak_jerk_m_s3.max(jerk.norm());
            }
        }
        if free_n > 0 {
            s.ee_rms_error_free_m = (free_sq / free_n as f64).sqrt();
        }
        if fc_n > 0 {
            s.force_rms_error_contact_n = (fc_sq / fc_n as f64).sqrt();
        }
        if n > 0 {
            s.force_final_n = v3(trace.row(n - 1), c_ft).norm();
        }
        if !s.rho_min_seen.is_finite() {
            s.rho_min_seen = 0.0;
            s.rho_max_seen = 0.0;
        }
        s
    }

    /// The summary as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
