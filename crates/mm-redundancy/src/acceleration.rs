//! Acceleration-level resolution (thesis Eq. 2.11-2.13).
//!
//! `q̈ = J_W⁺ (ẍ − J̇ q̇) + (I − J_W⁺ J)(k0 ∇w − K_D q̇)`.
//! Eq. 2.12 asks for a null-space acceleration q̈_0; Eq. 2.13 gives `∇w − K_D q̇`, which is
//! not in the null space by itself, so it is projected with `N_W` (as the text around
//! Eq. 2.12 requires). With a square, regular J this reduces to Eq. 2.11.
//!
//! Real-time safe: yes.
#![allow(non_snake_case)]

use crate::objectives::{check_gain, ObjectiveSet};
use crate::task::{task_vector, PinvWorkspace, TaskRows};
use crate::velocity::AccelerationResolver;
use mm_core::validate::{check_len, check_vec};
use mm_core::{Kinematics, MmError};
use nalgebra::Vector6;

/// Acceleration-level null-space resolver (Eq. 2.12-2.13) on any [`Kinematics`] model.
#[derive(Debug)]
pub struct ProjectedAcceleration<K> {
    model: K,
    ws: PinvWorkspace,
    objectives: ObjectiveSet,
    k0: f64,
    kd: f64,
    grad: Vec<f64>,
}

impl<K: Kinematics + 'static> ProjectedAcceleration<K> {
    /// Weights/damping as in [`crate::WeightedPseudoInverse::new`]; gradient gain `k0 ≥ 0`
    /// and null-space velocity damping `K_D ≥ 0` (1/s; Eq. 2.13 asks `K_D > 0` to
    /// stabilise self-motion).
    ///
    /// # Errors
    /// Invalid weights, damping or gains.
    pub fn new(
        model: K,
        task: TaskRows,
        weights: &[f64],
        damping: f64,
        objectives: ObjectiveSet,
        k0: f64,
        kd: f64,
    ) -> Result<Self, MmError> {
        check_gain("k0", k0)?;
        check_gain("K_D", kd)?;
        let nv = model.nv();
        Ok(Self {
            ws: PinvWorkspace::new(nv, task, weights, damping)?,
            model,
            objectives,
            k0,
            kd,
            grad: vec![0.0; nv],
        })
    }
}

impl<K: Kinematics + 'static> AccelerationResolver for ProjectedAcceleration<K> {
    fn nv(&self) -> usize {
        self.ws.nv()
    }
    fn task_dim(&self) -> usize {
        self.ws.task().dim()
    }
    fn solve(
        &mut self,
        q: &[f64],
        v: &[f64],
        task_acceleration: &[f64],
        a_out: &mut [f64],
    ) -> Result<(), MmError> {
        let task = *self.ws.task();
        let mut rhs = task_vector("task_acceleration", task_acceleration, task.dim())?;
        let nv = self.ws.nv();
        check_vec("v", v, nv)?;
        check_len("a_out", a_out.len(), nv)?;
        self.ws.load(&mut self.model, q)?;
        let mut djv = Vector6::zeros();
        self.model.ee_jdot_v(q, v, &mut djv)?;
        for (i, &r) in task.rows().iter().enumerate() {
            rhs[i] -= djv[r];
        }
        self.objectives
            .evaluate(&mut self.model, &task, q, &mut self.grad)?;
        for (g, vi) in self.grad.iter_mut().zip(v) {
            *g = self.k0 * *g - self.kd * vi;
        }
        self.ws.project_null(&mut self.grad);
        self.ws.apply_pinv(&rhs, a_out);
        for (o, g) in a_out.iter_mut().zip(self.grad.iter()) {
            *o += g;
        }
        Ok(())
    }
}
