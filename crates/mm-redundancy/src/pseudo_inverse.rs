//! Weighted pseudo-inverse and damped least squares (thesis Eq. 2.5-2.6).
//!
//! `q̇ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ² I)⁻¹ ẋ`: with `λ = 0` the weighted pseudo-inverse of Eq. 2.5
//! (`W = I`: the right pseudo-inverse of Eq. 2.6, the minimum-norm solution); with `λ > 0`
//! damped least squares, which stays bounded at singular configurations at the price of a
//! task error `O(λ²)`.
//!
//! Real-time safe: yes (no allocation per call after `new`).
#![allow(non_snake_case)]

use crate::task::{task_vector, PinvWorkspace, TaskRows};
use crate::velocity::VelocityResolver;
use mm_core::validate::check_len;
use mm_core::{Kinematics, MmError};
use nalgebra::DMatrix;

/// Weighted (optionally damped) pseudo-inverse resolver on the task rows of J_WE of any
/// [`Kinematics`] model.
#[derive(Debug, Clone)]
pub struct WeightedPseudoInverse<K> {
    model: K,
    ws: PinvWorkspace,
}

impl<K: Kinematics> WeightedPseudoInverse<K> {
    /// A resolver for `model` and `task`, joint weights `weights` (len nv, > 0: W's
    /// diagonal; a heavier joint moves less) and damping `λ ≥ 0` (m/s per rad/s units of
    /// J; 0 = exact Eq. 2.5).
    ///
    /// # Errors
    /// See [`PinvWorkspace::new`].
    pub fn new(model: K, task: TaskRows, weights: &[f64], damping: f64) -> Result<Self, MmError> {
        let ws = PinvWorkspace::new(model.nv(), task, weights, damping)?;
        Ok(Self { model, ws })
    }

    /// The unweighted, undamped right pseudo-inverse `J⁺ = Jᵀ (J Jᵀ)⁻¹` (Eq. 2.6).
    ///
    /// # Errors
    /// See [`PinvWorkspace::new`].
    pub fn pseudo_inverse(model: K, task: TaskRows) -> Result<Self, MmError> {
        let w = vec![1.0; model.nv()];
        Self::new(model, task, &w, 0.0)
    }

    /// The model.
    pub fn model_mut(&mut self) -> &mut K {
        &mut self.model
    }

    /// The workspace (J at the last `q`, its factor), e.g. to apply `N_W`.
    pub fn workspace(&self) -> &PinvWorkspace {
        &self.ws
    }

    /// Writes the null-space projector `N_W = I − J_W⁺ J` at `q` into `n` (nv × nv).
    ///
    /// # Errors
    /// Model errors, a singular `J W⁻¹ Jᵀ` (λ = 0), or a wrongly sized `n`.
    pub fn null_space_projector(&mut self, q: &[f64], n: &mut DMatrix<f64>) -> Result<(), MmError> {
        self.ws.load(&mut self.model, q)?;
        self.ws.projector(n)
    }
}

impl<K: Kinematics> VelocityResolver for WeightedPseudoInverse<K> {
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
        self.ws.apply_pinv(&xd, v_out);
        Ok(())
    }
}
