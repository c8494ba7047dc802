//! The two small traits of the joint-space resolvers (thesis §2.1.2, velocity and
//! acceleration level).
//!
//! Both write into a caller-owned buffer and are object-safe. Implementations:
//! [`crate::WeightedPseudoInverse`] (Eq. 2.5-2.6, damped least squares),
//! [`crate::ProjectedGradient`] (Eq. 2.7-2.9), [`crate::ReducedGradient`] (Eq. 2.10),
//! [`crate::VelocityQp`] (weighted QP with joint velocity/acceleration limits) and
//! [`crate::ProjectedAcceleration`] (Eq. 2.11-2.13).

use mm_core::MmError;

/// Maps a task velocity to a joint velocity: `J(q) q̇ = ẋ` plus a choice in the null space.
pub trait VelocityResolver {
    /// Number of joint velocity coordinates (len of `v_out`).
    fn nv(&self) -> usize;
    /// Task dimension m (len of `task_velocity`).
    fn task_dim(&self) -> usize;
    /// Writes the joint velocity q̇ (len nv; rad/s, m/s) that realises `task_velocity`
    /// (len m; the selected rows of the EE twist in W, m/s, rad/s) at configuration `q`.
    fn solve(&mut self, q: &[f64], task_velocity: &[f64], v_out: &mut [f64])
        -> Result<(), MmError>;
    /// Forgets internal state (e.g. the last solution used for acceleration limits).
    fn reset(&mut self) {}
}

/// Maps a task acceleration to a joint acceleration: `J q̈ + J̇ q̇ = ẍ` plus a null-space choice.
pub trait AccelerationResolver {
    /// Number of joint velocity coordinates (len of `a_out`).
    fn nv(&self) -> usize;
    /// Task dimension m.
    fn task_dim(&self) -> usize;
    /// Writes q̈ (len nv) for the task acceleration `task_acceleration` (len m, in W) at
    /// the state (`q`, `v`).
    fn solve(
        &mut self,
        q: &[f64],
        v: &[f64],
        task_acceleration: &[f64],
        a_out: &mut [f64],
    ) -> Result<(), MmError>;
}
