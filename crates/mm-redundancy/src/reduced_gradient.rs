//! Reduced gradient (thesis Eq. 2.10, after the thesis' ref. 7).
//!
//! The joints are split into `m` "arm" joints `q_a`, whose task-Jacobian minor `J_a`
//! (m × m) must be non-singular, and the remaining "base" joints `q_b`:
//!
//! ```text
//! q̇_b = k0 ( ∇_b w − (J_a⁻¹ J_b)ᵀ ∇_a w )       (the reduced gradient of w)
//! q̇_a = J_a⁻¹ ( ẋ − J_b q̇_b )
//! ```
//! i.e. `q̇ = [J_a⁻¹; 0] ẋ + [−J_a⁻¹ J_b; I] [−(J_a⁻¹ J_b)ᵀ  I] k0 ∇w`.
//! **Thesis typo:** Eq. 2.10 prints the null-space basis as `[J_a⁻¹ J_b; I]`; only
//! `[−J_a⁻¹ J_b; I]` lies in the null space of `J = [J_a J_b]`, so we use the minus sign
//! (the tests check `J q̇ = ẋ`).
//!
//! Real-time safe: yes (stack LU of `J_a`, preallocated buffers).
#![allow(non_snake_case)]

use crate::linalg::{lu_in_place, lu_solve_in_place, Small, MAX_TASK};
use crate::objectives::{check_gain, ObjectiveSet};
use crate::task::{task_vector, TaskRows};
use crate::velocity::VelocityResolver;
use mm_core::validate::{check_finite, check_len};
use mm_core::{Kinematics, MmError};
use nalgebra::DMatrix;

/// Reduced-gradient resolver (Eq. 2.10, sign fixed) on any [`Kinematics`] model.
#[derive(Debug)]
pub struct ReducedGradient<K> {
    model: K,
    task: TaskRows,
    arm: [usize; MAX_TASK],
    base: Vec<usize>,
    objectives: ObjectiveSet,
    k0: f64,
    j_we: DMatrix<f64>,
    grad: Vec<f64>,
    /// J_a⁻¹ J_b, column b at [b*m .. b*m+m].
    ajb: Vec<f64>,
    qd_b: Vec<f64>,
}

impl<K: Kinematics + 'static> ReducedGradient<K> {
    /// `arm`: the m joint indices forming the non-singular minor J_a (m = task dim), e.g.
    /// `[0, 1]` (planar arm) or `[0, 1, 2]` (spatial arm); every other joint is a "base"
    /// joint driven by the reduced gradient with gain `k0 ≥ 0`.
    ///
    /// # Errors
    /// `arm` of the wrong length, out of range or repeated; negative gain.
    pub fn new(
        model: K,
        task: TaskRows,
        arm: &[usize],
        objectives: ObjectiveSet,
        k0: f64,
    ) -> Result<Self, MmError> {
        check_gain("k0", k0)?;
        let nv = model.nv();
        let m = task.dim();
        check_len("arm joints", arm.len(), m)?;
        let mut a = [0; MAX_TASK];
        for (i, &c) in arm.iter().enumerate() {
            if c >= nv || arm[..i].contains(&c) {
                return Err(MmError::InvalidParameter {
                    name: "arm joint",
                    value: c as f64,
                    reason: "distinct joint indices < nv",
                });
            }
            a[i] = c;
        }
        if nv <= m {
            return Err(MmError::InvalidParameter {
                name: "nv",
                value: nv as f64,
                reason: "reduced gradient needs more joints than task rows",
            });
        }
        let base: Vec<usize> = (0..nv).filter(|c| !arm.contains(c)).collect();
        let nb = base.len();
        Ok(Self {
            model,
            task,
            arm: a,
            base,
            objectives,
            k0,
            j_we: DMatrix::zeros(6, nv),
            grad: vec![0.0; nv],
            ajb: vec![0.0; m * nb],
            qd_b: vec![0.0; nb],
        })
    }

    #[inline]
    fn j(&self, i: usize, c: usize) -> f64 {
        self.j_we[(self.task.rows()[i], c)]
    }
}

impl<K: Kinematics + 'static> VelocityResolver for ReducedGradient<K> {
    fn nv(&self) -> usize {
        self.grad.len()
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
        let m = self.task.dim();
        let mut rhs = task_vector("task_velocity", task_velocity, m)?;
        check_len("v_out", v_out.len(), self.grad.len())?;
        self.model.ee_jacobian(q, &mut self.j_we)?;
        check_finite("J_WE", self.j_we.as_slice())?;
        let mut lu: Small = [[0.0; MAX_TASK]; MAX_TASK];
        for (i, row) in lu.iter_mut().enumerate().take(m) {
            for (k, v) in row.iter_mut().enumerate().take(m) {
                *v = self.j(i, self.arm[k]);
            }
        }
        let mut perm = [0; MAX_TASK];
        lu_in_place(&mut lu, m, &mut perm, "arm minor J_a (reduced gradient)")?;
        let task = self.task;
        self.objectives
            .evaluate(&mut self.model, &task, q, &mut self.grad)?;
        for b in 0..self.base.len() {
            let mut col = [0.0; MAX_TASK];
            for (i, ci) in col.iter_mut().enumerate().take(m) {
                *ci = self.j(i, self.base[b]);
            }
            lu_solve_in_place(&lu, &perm, m, &mut col);
            self.ajb[b * m..b * m + m].copy_from_slice(&col[..m]);
            let mut s = self.grad[self.base[b]];
            for i in 0..m {
                s -= col[i] * self.grad[self.arm[i]];
            }
            self.qd_b[b] = self.k0 * s;
        }
        for (i, r) in rhs.iter_mut().enumerate().take(m) {
            for (b, &c) in self.base.iter().enumerate() {
                *r -= self.j(i, c) * self.qd_b[b];
            }
        }
        lu_solve_in_place(&lu, &perm, m, &mut rhs);
        for (b, &c) in self.base.iter().enumerate() {
            v_out[c] = self.qd_b[b];
        }
        for i in 0..m {
            v_out[self.arm[i]] = rhs[i];
        }
        Ok(())
    }
}
