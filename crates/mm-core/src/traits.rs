//! The block traits of the thesis' control architecture (Fig. 4.6).
//!
//! Every trait is small, object-safe (`Box<dyn RedundancyResolver>` works) and writes
//! into caller-owned, preallocated outputs. Implementations document whether they are
//! real-time safe (no heap allocation per call after construction).

use crate::linalg::{cholesky_in_place, cholesky_solve_in_place};
use crate::state::{ActuatorCommand, ContactState, Measurement, Reference, Split};
use crate::validate::{check_len, check_vec};
use crate::MmError;
use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};

/// Forward kinematics of one end-effector frame E of a model.
///
/// Conventions: `q` has length [`nq`](Kinematics::nq), `v` length
/// [`nv`](Kinematics::nv); outputs are in the world frame W (see [`crate::notation`]).
pub trait Kinematics {
    /// Number of position coordinates.
    fn nq(&self) -> usize;
    /// Number of velocity coordinates.
    fn nv(&self) -> usize;
    /// Pose X_WE of the end-effector in W.
    fn ee_pose(&mut self, q: &[f64], x_we: &mut Isometry3<f64>) -> Result<(), MmError>;
    /// Position p_WE (m, in W) of the end-effector: the translation of
    /// [`ee_pose`](Kinematics::ee_pose), which the default calls; models override it when
    /// the orientation costs extra (e.g. a quaternion from angles).
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        let mut x_we = Isometry3::identity();
        self.ee_pose(q, &mut x_we)?;
        Ok(x_we.translation.vector)
    }
    /// Jacobian J_WE (6 × nv): rows 0-2 linear velocity of E's origin, rows 3-5 angular
    /// velocity, both in W. `j_we` must already be 6 × nv.
    fn ee_jacobian(&mut self, q: &[f64], j_we: &mut DMatrix<f64>) -> Result<(), MmError>;
    /// `J̇_WE(q, v) v`: E's classical linear and angular acceleration in W when q̈ = 0.
    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], dj_v: &mut Vector6<f64>) -> Result<(), MmError>;
}

/// Joint-space rigid-body dynamics `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` (thesis Eq. 2.17
/// without contact).
pub trait Dynamics {
    /// Number of velocity coordinates (size of M).
    fn nv(&self) -> usize;
    /// Joint-space mass matrix M(q) (nv × nv, symmetric positive definite).
    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MmError>;
    /// Coriolis and centrifugal vector C(q, v) v (nv).
    fn coriolis(&mut self, q: &[f64], v: &[f64], c: &mut DVector<f64>) -> Result<(), MmError>;
    /// Gravity vector G(q) (nv).
    fn gravity(&mut self, q: &[f64], g: &mut DVector<f64>) -> Result<(), MmError>;
    /// The nonlinear effects `C(q, v) v + G(q)` (nv) in one call; `scratch` (nv) is free
    /// working space. The default calls [`coriolis`](Dynamics::coriolis) and
    /// [`gravity`](Dynamics::gravity); models with a combined algorithm (one RNEA pass)
    /// override it.
    fn nonlinear_effects(
        &mut self,
        q: &[f64],
        v: &[f64],
        n: &mut DVector<f64>,
        scratch: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        self.coriolis(q, v, n)?;
        self.gravity(q, scratch)?;
        *n += &*scratch;
        Ok(())
    }
    /// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, v) v − G(q))` (thesis Eq. 2.17 without
    /// contact, solved as in its Fig. 5.3): writes `qdd` (nv, rad/s² or m/s²) for the
    /// generalised forces `tau` (nv, N·m or N). `ws` is working space made once by
    /// [`DynamicsWorkspace::new`]`(nv)`.
    ///
    /// The default builds M with [`mass_matrix`](Dynamics::mass_matrix) and `C v + G` with
    /// [`nonlinear_effects`](Dynamics::nonlinear_effects) and solves by a dense Cholesky
    /// factorisation; models with a cheaper algorithm (a closed form, a tree-sparse
    /// factorisation) override it. Real-time safe if the model's methods are.
    ///
    /// # Errors
    /// [`MmError::DimensionMismatch`] for wrong lengths (`tau`, `qdd`, a workspace of another
    /// size), [`MmError::NonFinite`] for NaN/inf in `tau`, the model's errors, and
    /// [`MmError::Singular`] if M is not positive definite.
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        ws: &mut DynamicsWorkspace,
    ) -> Result<(), MmError> {
        let n = self.nv();
        check_vec("tau", tau, n)?;
        check_len("qdd", qdd.len(), n)?;
        check_len("workspace nv", ws.nv(), n)?;
        self.mass_matrix(q, &mut ws.m)?;
        self.nonlinear_effects(q, v, &mut ws.rhs, &mut ws.scratch)?;
        for (r, &t) in ws.rhs.iter_mut().zip(tau) {
            *r = t - *r;
        }
        cholesky_in_place(&mut ws.m)?;
        cholesky_solve_in_place(&ws.m, &mut ws.rhs);
        qdd.copy_from_slice(ws.rhs.as_slice());
        Ok(())
    }
}

/// Working space of [`Dynamics::forward_dynamics`] for a model with `nv` velocity
/// coordinates: the mass matrix and two nv-vectors, allocated once.
#[derive(Debug, Clone)]
pub struct DynamicsWorkspace {
    m: DMatrix<f64>,
    rhs: DVector<f64>,
    scratch: DVector<f64>,
}

impl DynamicsWorkspace {
    /// Buffers for `nv` velocity coordinates.
    pub fn new(nv: usize) -> Self {
        Self {
            m: DMatrix::zeros(nv, nv),
            rhs: DVector::zeros(nv),
            scratch: DVector::zeros(nv),
        }
    }

    /// The number of velocity coordinates the buffers are made for.
    pub fn nv(&self) -> usize {
        self.rhs.len()
    }
}

/// Splits an end-effector reference between the mobile base and the arm (thesis §4.1).
///
/// # Contract
/// Each call of [`resolve`](RedundancyResolver::resolve) overwrites every field of the
/// [`Split`] (fields left from an earlier call are not meaningful to the blocks downstream):
/// * `arm`: the EE target **relative to the arm base, in the arm frame A** (p_AE, m) with its
///   first two time derivatives (of the arm-frame coordinates, m/s, m/s²);
/// * `base`: the base pose `(x_b, y_b, θ)` in W (m, m, rad) with its derivatives;
/// * consistency: base and arm together reproduce the EE reference, `FK(base, arm) = p_WE`
///   (to the resolver's documented accuracy, exactly for the thesis' resolvers), and the
///   velocities and accelerations are the time derivatives of that composition (so that
///   `base + arm = EE` also holds for ṗ and p̈; velocity-level schemes that have no
///   accelerations say so and write zeros);
/// * `rho`: the redundancy parameters of the split (`value`), the hard `limits` and the
///   preferred `band` they were chosen in (both on ρ1, at the current EE height; see
///   [`Rho`](crate::Rho));
/// * `flags`: set `best_effort` when the target was outside the workspace and the split is
///   the documented closest reachable one; `saturated` only where the resolver documents a
///   limiter of its own that acted (e.g. a rate limit on ρ), else false (composers set it
///   when they saturate the arm).
///
/// Planar convention (thesis §3.1, 3-DoF model `q = [q1, q2, x_b]`): the EE lives in the x-y
/// plane of W, `arm = (x_AE, y_AE, 0)`, `base = (x_b, 0, 0)`, `rho.value = [ρ, 0, 0]` with
/// `ρ = x_WE − (x_b + d)` (Eq. 3.4), and z components (and base y, θ) are zero in all three
/// derivatives.
///
/// [`reset`](RedundancyResolver::reset) must forget everything that depends on earlier
/// calls: the last planned base or ρ, backward-difference and filter states, integrated
/// configurations, hysteresis or handover phases and warm starts. The next call then
/// behaves as the first after construction (e.g. it starts from the measurement).
/// Parameters fixed at construction (maps, weights, gains) are kept.
pub trait RedundancyResolver {
    /// Computes the split for the reference at time `t` (s) with control period `dt` (s),
    /// given the latest measurement (see the trait docs for what it must fill in).
    fn resolve(
        &mut self,
        t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError>;
    /// Forgets all internal state (e.g. the last planned base position); see the trait docs.
    fn reset(&mut self);
}

/// Decides whether the end-effector is in contact and which force it should exert
/// (thesis Eq. 4.11).
pub trait ContactObserver {
    /// Processes one force sample `f_measured` (f_WE in W, N) taken at time `t` (s).
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        f_measured: &Vector3<f64>,
        contact: &mut ContactState,
    ) -> Result<(), MmError>;
    /// Supplies the end-effector position error `e = p_ee − p_c` (m, in W: desired minus
    /// current end-effector position) for the next [`observe`](ContactObserver::observe):
    /// the position condition of Eq. (4.11). The caller that knows both positions (e.g. a
    /// simulator or the robot driver) calls it before each control update; observers that
    /// decide on the force alone ignore it, which is the default.
    fn set_position_error(&mut self, e_we: &Vector3<f64>) {
        let _ = e_we;
    }
    /// Forgets all internal state (bias estimate, filter, contact flags).
    fn reset(&mut self);
}

/// Turns the force error into an end-effector position offset p_f (thesis §4.3).
pub trait ForceLaw {
    /// Advances the law by `dt` (s) with desired and measured force (N, in W) and writes
    /// the position offset `p_f` (m, in W).
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError>;
    /// Resets integrators and filters to zero.
    fn reset(&mut self);
}

/// Joins the motion task with the force law's offset (thesis Eq. 4.13-4.15).
pub trait Composer {
    /// Applied before the redundancy resolution: may move the end-effector reference by
    /// `p_f` (m, in W) so that the resolver distributes it (thesis §7.1). The parallel
    /// composition of the thesis leaves the reference unchanged here.
    fn before_resolution(
        &mut self,
        reference: &Reference,
        p_f: &Vector3<f64>,
        out: &mut Reference,
    ) -> Result<(), MmError>;
    /// Applied after the redundancy resolution: combines the split with `p_f`.
    fn after_resolution(
        &mut self,
        split: &Split,
        p_f: &Vector3<f64>,
        out: &mut Split,
    ) -> Result<(), MmError>;
    /// Forgets all internal state (e.g. a filtered offset, the last saturation).
    ///
    /// Required, like the `reset` of every other block, so that a stateful composer cannot
    /// silently keep state across [`crate::Controller::reset`]; stateless composers
    /// implement it as a no-op.
    fn reset(&mut self);
}

/// Turns a split (arm and base references) into actuator commands (thesis §4.2, §6).
pub trait MotionController {
    /// Computes the command for the split given the latest measurement; `f_contact` is
    /// the force (N, in W) used for the `Jᵀ f` feed-forward of Eq. (4.2).
    fn update(
        &mut self,
        t: f64,
        dt: f64,
        split: &Split,
        measurement: &Measurement,
        f_contact: &Vector3<f64>,
        command: &mut ActuatorCommand,
    ) -> Result<(), MmError>;
    /// Forgets internal state (filters, last command).
    fn reset(&mut self);
}

// `Box<dyn Trait>` blocks: every trait is implemented for boxes of itself, so the generic
// pipeline accepts both concrete and boxed blocks.
impl<T: Kinematics + ?Sized> Kinematics for Box<T> {
    fn nq(&self) -> usize {
        (**self).nq()
    }
    fn nv(&self) -> usize {
        (**self).nv()
    }
    fn ee_pose(&mut self, q: &[f64], x_we: &mut Isometry3<f64>) -> Result<(), MmError> {
        (**self).ee_pose(q, x_we)
    }
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        (**self).ee_position(q)
    }
    fn ee_jacobian(&mut self, q: &[f64], j_we: &mut DMatrix<f64>) -> Result<(), MmError> {
        (**self).ee_jacobian(q, j_we)
    }
    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], dj_v: &mut Vector6<f64>) -> Result<(), MmError> {
        (**self).ee_jdot_v(q, v, dj_v)
    }
}

impl<T: Dynamics + ?Sized> Dynamics for Box<T> {
    fn nv(&self) -> usize {
        (**self).nv()
    }
    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MmError> {
        (**self).mass_matrix(q, m)
    }
    fn coriolis(&mut self, q: &[f64], v: &[f64], c: &mut DVector<f64>) -> Result<(), MmError> {
        (**self).coriolis(q, v, c)
    }
    fn gravity(&mut self, q: &[f64], g: &mut DVector<f64>) -> Result<(), MmError> {
        (**self).gravity(q, g)
    }
    fn nonlinear_effects(
        &mut self,
        q: &[f64],
        v: &[f64],
        n: &mut DVector<f64>,
        scratch: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        (**self).nonlinear_effects(q, v, n, scratch)
    }
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        ws: &mut DynamicsWorkspace,
    ) -> Result<(), MmError> {
        (**self).forward_dynamics(q, v, tau, qdd, ws)
    }
}

impl<T: RedundancyResolver + ?Sized> RedundancyResolver for Box<T> {
    fn resolve(
        &mut self,
        t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        (**self).resolve(t, dt, reference, measurement, split)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<T: ContactObserver + ?Sized> ContactObserver for Box<T> {
    fn observe(
        &mut self,
        t: f64,
        dt: f64,
        f_measured: &Vector3<f64>,
        contact: &mut ContactState,
    ) -> Result<(), MmError> {
        (**self).observe(t, dt, f_measured, contact)
    }
    fn set_position_error(&mut self, e_we: &Vector3<f64>) {
        (**self).set_position_error(e_we)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<T: ForceLaw + ?Sized> ForceLaw for Box<T> {
    fn update(
        &mut self,
        dt: f64,
        f_desired: &Vector3<f64>,
        f_measured: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        (**self).update(dt, f_desired, f_measured, p_f)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<T: Composer + ?Sized> Composer for Box<T> {
    fn before_resolution(
        &mut self,
        reference: &Reference,
        p_f: &Vector3<f64>,
        out: &mut Reference,
    ) -> Result<(), MmError> {
        (**self).before_resolution(reference, p_f, out)
    }
    fn after_resolution(
        &mut self,
        split: &Split,
        p_f: &Vector3<f64>,
        out: &mut Split,
    ) -> Result<(), MmError> {
        (**self).after_resolution(split, p_f, out)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

impl<T: MotionController + ?Sized> MotionController for Box<T> {
    fn update(
        &mut self,
        t: f64,
        dt: f64,
        split: &Split,
        measurement: &Measurement,
        f_contact: &Vector3<f64>,
        command: &mut ActuatorCommand,
    ) -> Result<(), MmError> {
        (**self).update(t, dt, split, measurement, f_contact, command)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The traits must be usable as trait objects.
    #[allow(dead_code)]
    struct Objects {
        k: Box<dyn Kinematics>,
        d: Box<dyn Dynamics>,
        r: Box<dyn RedundancyResolver>,
        o: Box<dyn ContactObserver>,
        f: Box<dyn ForceLaw>,
        c: Box<dyn Composer>,
        m: Box<dyn MotionController>,
    }

    #[test]
    fn traits_are_object_safe() {
        // Compiles only if every trait is dyn-compatible.
        let size = std::mem::size_of::<Objects>();
        assert_eq!(size, 7 * 2 * std::mem::size_of::<usize>());
    }
}
