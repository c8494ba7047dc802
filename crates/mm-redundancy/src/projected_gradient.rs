//! Null-space projected gradient (thesis Eq. 2.7-2.9).
//!
//! `q̇ = J_W⁺ ẋ + (I − J_W⁺ J) k0 ∇w(q)`, with `w = Σ c_i w_i` an [`ObjectiveSet`]
//! (manipulability, joint range, obstacle clearance, …) that is ascended in the null
//! space without disturbing the task (`J (I − J_W⁺ J) = 0` for λ = 0).
//! The thesis writes W = I (Eq. 2.7); the weighted form uses the same `J_W⁺` in both terms
//! so that the projector stays exact.
//!
//! Real-time safe: yes, provided the objectives are (all objectives of this crate are).
#![allow(non_snake_case)]

use crate::objectives::{check_gain, ObjectiveSet};
use crate::task::{task_vector, PinvWorkspace, TaskRows};
use crate::velocity::VelocityResolver;
use mm_core::validate::check_len;
use mm_core::{Kinematics, MmError};

/// Projected-gradient resolver (Eq. 2.9) on any [`Kinematics`] model.
#[derive(Debug)]
pub struct ProjectedGradient<K> {
    model: K,
    ws: PinvWorkspace,
    objectives: ObjectiveSet,
    k0: f64,
    grad: Vec<f64>,
    last_value: f64,
}

impl<K: Kinematics + 'static> ProjectedGradient<K> {
    /// `model`, `task`, weights/damping as in [`crate::WeightedPseudoInverse::new`], the
    /// objectives and the step gain `k0 ≥ 0` (Eq. 2.8).
    ///
    /// # Errors
    /// Invalid weights, damping or gain.
    pub fn new(
        model: K,
        task: TaskRows,
        weights: &[f64],
        damping: f64,
        objectives: ObjectiveSet,
        k0: f64,
    ) -> Result<Self, MmError> {
        check_gain("k0", k0)?;
        let nv = model.nv();
        let ws = PinvWorkspace::new(nv, task, weights, damping)?;
        Ok(Self {
            model,
            ws,
            objectives,
            k0,
            grad: vec![0.0; nv],
            last_value: 0.0,
        })
    }

    /// The objective value `w(q)` at the last `solve`.
    pub fn last_objective(&self) -> f64 {
        self.last_value
    }

    /// The model.
    pub fn model_mut(&mut self) -> &mut K {
        &mut self.model
    }
}

impl<K: Kinematics + 'static> VelocityResolver for ProjectedGradient<K> {
    fn nv(&self) -> usize {
        self.ws.nv()
    }
    fn task_dim(&self) -> usize {
        self.ws.task().dim()
    }
    fn solve(
        &mut self,
        q: &[f64],
        task_velocity: &[f64],
        v_out: &mut [f64],
    ) -> Result<(), MmError> {
        let xd = task_vector("task_velocity", task_velocity, self.ws.task().dim())?;
        check_len("v_out", v_out.len(), self.ws.nv())?;
        self.ws.load(&mut self.model, q)?;
        let task = *self.ws.task();
        self.last_value = self
            .objectives
            .evaluate(&mut self.model, &task, q, &mut self.grad)?;
        for g in self.grad.iter_mut() {
            *g *= self.k0;
        }
        // evaluate() may have changed nothing in ws; project the gradient.
        self.ws.project_null(&mut self.grad);
        self.ws.apply_pinv(&xd, v_out);
        for (o, g) in v_out.iter_mut().zip(self.grad.iter()) {
            *o += g;
        }
        Ok(())
    }
}
