//! Weighted velocity-level QP with joint velocity and acceleration limits (clarabel).
//!
//! ```text
//! q̇* = argmin  ½ w_t ‖J q̇ − ẋ‖² + ½ q̇ᵀ W q̇ − k0 ∇w(q)ᵀ q̇
//!       s.t.   max(−q̇_max, q̇_prev − q̈_max dt) ≤ q̇ ≤ min(q̇_max, q̇_prev + q̈_max dt)
//! ```
//! The task enters as a weighted soft term, so the QP is always feasible; when no bound
//! is active and `k0 = 0` the solution is exactly the damped weighted pseudo-inverse
//! `W⁻¹ Jᵀ (J W⁻¹ Jᵀ + I/w_t)⁻¹ ẋ` (set the first-order conditions to zero), which the
//! tests use as the oracle. `q̇_prev` is the previous solution (zero after `reset`), so the
//! acceleration limit bounds the change between consecutive calls `dt` apart.
//!
//! Allocation: one per call (clarabel's timers, see [`crate::qp::DenseQp`]).
#![allow(non_snake_case)]

use crate::objectives::{check_gain, ObjectiveSet};
use crate::qp::DenseQp;
use crate::task::{task_vector, TaskRows};
use crate::velocity::VelocityResolver;
use mm_core::validate::{check_finite, check_len, check_positive};
use mm_core::{Kinematics, MmError};
use nalgebra::DMatrix;

/// Limits and weights of a [`VelocityQp`].
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityQpConfig {
    /// Task weight `w_t > 0` (the larger, the closer `J q̇` is to `ẋ`).
    pub task_weight: f64,
    /// Joint regularisation weights `W` (diagonal, len nv, each > 0).
    pub joint_weights: Vec<f64>,
    /// Joint velocity limits `q̇_max` (len nv, each > 0, finite; rad/s or m/s).
    pub velocity_limits: Vec<f64>,
    /// Joint acceleration limits `q̈_max` (len nv, each > 0, finite; rad/s², m/s²).
    pub acceleration_limits: Vec<f64>,
    /// Period between calls, s (> 0), used with the acceleration limits.
    pub dt: f64,
    /// Gain `k0 ≥ 0` on the objectives' gradient.
    pub k0: f64,
}

/// Velocity-level QP resolver on any [`Kinematics`] model.
#[derive(Debug)]
pub struct VelocityQp<K> {
    model: K,
    task: TaskRows,
    cfg: VelocityQpConfig,
    objectives: ObjectiveSet,
    qp: DenseQp,
    j_we: DMatrix<f64>,
    grad: Vec<f64>,
    prev: Vec<f64>,
}

impl<K: Kinematics + 'static> VelocityQp<K> {
    /// Builds the QP (this allocates: clarabel's setup).
    ///
    /// # Errors
    /// Wrong lengths, non-positive weights or limits, non-positive `dt`, negative `k0`.
    pub fn new(
        model: K,
        task: TaskRows,
        cfg: VelocityQpConfig,
        objectives: ObjectiveSet,
    ) -> Result<Self, MmError> {
        let nv = model.nv();
        check_positive("task_weight", cfg.task_weight)?;
        check_positive("dt", cfg.dt)?;
        check_gain("k0", cfg.k0)?;
        for (name, v) in [
            ("joint_weights", &cfg.joint_weights),
            ("velocity_limits", &cfg.velocity_limits),
            ("acceleration_limits", &cfg.acceleration_limits),
        ] {
            check_len(name, v.len(), nv)?;
            for &x in v.iter() {
                check_positive(name, x)?;
            }
        }
        let qp = DenseQp::new(
            nv,
            &[clarabel::solver::SupportedConeT::NonnegativeConeT(2 * nv)],
        )?;
        let mut s = Self {
            model,
            task,
            cfg,
            objectives,
            qp,
            j_we: DMatrix::zeros(6, nv),
            grad: vec![0.0; nv],
            prev: vec![0.0; nv],
        };
        // A = [I; −I] never changes.
        for c in 0..nv {
            s.qp.set_a(c, c, 1.0);
            s.qp.set_a(nv + c, c, -1.0);
        }
        Ok(s)
    }

    /// The configuration.
    pub fn config(&self) -> &VelocityQpConfig {
        &self.cfg
    }
}

impl<K: Kinematics + 'static> VelocityResolver for VelocityQp<K> {
    fn nv(&self) -> usize {
        self.prev.len()
    }
    fn task_dim(&self) -> usize {
        self.task.dim()
    }
    fn solve(
        &mut self,
        q: &[f64],
        task_velocity: &[f64],
        v_out: &mut [f64],
    ) -> Result<(), MmError> {
        let nv = self.prev.len();
        let m = self.task.dim();
        let xd = task_vector("task_velocity", task_velocity, m)?;
        check_len("v_out", v_out.len(), nv)?;
        self.model.ee_jacobian(q, &mut self.j_we)?;
        check_finite("J_WE", self.j_we.as_slice())?;
        let task = self.task;
        if !self.objectives.is_empty() {
            self.objectives
                .evaluate(&mut self.model, &task, q, &mut self.grad)?;
        }
        let rows = self.task.rows();
        let wt = self.cfg.task_weight;
        for j in 0..nv {
            for i in 0..=j {
                let mut s: f64 = rows
                    .iter()
                    .map(|&r| self.j_we[(r, i)] * self.j_we[(r, j)])
                    .sum();
                s *= wt;
                if i == j {
                    s += self.cfg.joint_weights[j];
                }
                self.qp.set_p(i, j, s);
            }
            let jt_x: f64 = rows
                .iter()
                .enumerate()
                .map(|(k, &r)| self.j_we[(r, j)] * xd[k])
                .sum();
            self.qp.set_c(j, -wt * jt_x - self.cfg.k0 * self.grad[j]);
            let vmax = self.cfg.velocity_limits[j];
            let da = self.cfg.acceleration_limits[j] * self.cfg.dt;
            let hi = vmax.min(self.prev[j] + da);
            let lo = (-vmax).max(self.prev[j] - da).min(hi);
            self.qp.set_b(j, hi);
            self.qp.set_b(nv + j, -lo);
        }
        self.qp.solve()?;
        for j in 0..nv {
            // Interior-point solutions sit within the tolerance of a bound; clip exactly.
            let hi = self.qp.b(j);
            let lo = -self.qp.b(nv + j);
            v_out[j] = self.qp.solution()[j].clamp(lo, hi);
        }
        self.prev.copy_from_slice(v_out);
        Ok(())
    }
    fn reset(&mut self) {
        self.prev.fill(0.0);
    }
}
