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
//! Backends ([`QpBackend`]): clarabel (interior point; one allocation per call, its timers,
//! see [`crate::qp::DenseQp`]) or our own allocation-free [`crate::active_set::BoxQp`]
//! (the constraints are bounds only), which the tests check against clarabel.
#![allow(non_snake_case)]

use crate::active_set::BoxQp;
use crate::objectives::{check_gain, ObjectiveSet};
use crate::qp::DenseQp;
use crate::task::{task_vector, TaskRows};
use crate::velocity::VelocityResolver;
use mm_core::validate::{check_finite, check_len, check_positive};
use mm_core::{Kinematics, MmError};
use nalgebra::DMatrix;

/// Which solver a [`VelocityQp`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum QpBackend {
    /// clarabel 0.11 (interior point); allocates once per call.
    #[default]
    Clarabel,
    /// The crate's dense primal active-set box-QP solver; allocation-free, warm-started.
    ActiveSet,
}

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
    /// The solver.
    pub backend: QpBackend,
}

// Built once per resolver; the size difference does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
enum Backend {
    Clarabel(DenseQp),
    ActiveSet {
        qp: BoxQp,
        h: Vec<f64>,
        c: Vec<f64>,
        lo: Vec<f64>,
        hi: Vec<f64>,
    },
}

impl Backend {
    fn set_h(&mut self, n: usize, i: usize, j: usize, v: f64) {
        match self {
            Backend::Clarabel(qp) => qp.set_p(i, j, v),
            Backend::ActiveSet { h, .. } => {
                h[i * n + j] = v;
                h[j * n + i] = v;
            }
        }
    }
    fn set_c(&mut self, i: usize, v: f64) {
        match self {
            Backend::Clarabel(qp) => qp.set_c(i, v),
            Backend::ActiveSet { c, .. } => c[i] = v,
        }
    }
    fn set_box(&mut self, n: usize, i: usize, lo_i: f64, hi_i: f64) {
        match self {
            Backend::Clarabel(qp) => {
                qp.set_b(i, hi_i);
                qp.set_b(n + i, -lo_i);
            }
            Backend::ActiveSet { lo, hi, .. } => {
                lo[i] = lo_i;
                hi[i] = hi_i;
            }
        }
    }
    fn box_of(&self, n: usize, i: usize) -> (f64, f64) {
        match self {
            Backend::Clarabel(qp) => (-qp.b(n + i), qp.b(i)),
            Backend::ActiveSet { lo, hi, .. } => (lo[i], hi[i]),
        }
    }
    fn solve(&mut self, out: &mut [f64]) -> Result<(), MmError> {
        match self {
            Backend::Clarabel(qp) => {
                qp.solve()?;
                out.copy_from_slice(qp.solution());
                Ok(())
            }
            Backend::ActiveSet { qp, h, c, lo, hi } => qp.solve(h, c, lo, hi, out),
        }
    }
}

/// Velocity-level QP resolver on any [`Kinematics`] model.
#[derive(Debug)]
pub struct VelocityQp<K> {
    model: K,
    task: TaskRows,
    cfg: VelocityQpConfig,
    objectives: ObjectiveSet,
    solver: Backend,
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
        let solver = match cfg.backend {
            QpBackend::Clarabel => {
                let mut qp = DenseQp::new(
                    nv,
                    &[clarabel::solver::SupportedConeT::NonnegativeConeT(2 * nv)],
                )?;
                // A = [I; −I] never changes.
                for c in 0..nv {
                    qp.set_a(c, c, 1.0);
                    qp.set_a(nv + c, c, -1.0);
                }
                Backend::Clarabel(qp)
            }
            QpBackend::ActiveSet => Backend::ActiveSet {
                qp: BoxQp::new(nv),
                h: vec![0.0; nv * nv],
                c: vec![0.0; nv],
                lo: vec![0.0; nv],
                hi: vec![0.0; nv],
            },
        };
        Ok(Self {
            model,
            task,
            cfg,
            objectives,
            solver,
            j_we: DMatrix::zeros(6, nv),
            grad: vec![0.0; nv],
            prev: vec![0.0; nv],
        })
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
                self.solver.set_h(nv, i, j, s);
            }
            let jt_x: f64 = rows
                .iter()
                .enumerate()
                .map(|(k, &r)| self.j_we[(r, j)] * xd[k])
                .sum();
            self.solver
                .set_c(j, -wt * jt_x - self.cfg.k0 * self.grad[j]);
            let vmax = self.cfg.velocity_limits[j];
            let da = self.cfg.acceleration_limits[j] * self.cfg.dt;
            let hi = vmax.min(self.prev[j] + da);
            let lo = (-vmax).max(self.prev[j] - da).min(hi);
            self.solver.set_box(nv, j, lo, hi);
        }
        self.solver.solve(v_out)?;
        for (j, v) in v_out.iter_mut().enumerate() {
            // Interior-point solutions sit within the tolerance of a bound; clip exactly.
            let (lo, hi) = self.solver.box_of(nv, j);
            *v = v.clamp(lo, hi);
        }
        self.prev.copy_from_slice(v_out);
        Ok(())
    }
    fn reset(&mut self) {
        self.prev.fill(0.0);
        if let Backend::ActiveSet { qp, .. } = &mut self.solver {
            qp.reset();
        }
    }
}
