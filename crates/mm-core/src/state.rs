//! State, reference and command types passed between the blocks of the controller.
//!
//! Joint-space quantities are `DVector<f64>` allocated once at construction; all
//! task-space quantities are fixed-size (`Vector3`), so copying them never allocates.

use crate::validate::{check_finite, check_vec};
use crate::MmError;
use nalgebra::{DVector, Vector3};

/// Joint positions and velocities of a model (`q` len `nq`, `v` len `nv`).
#[derive(Debug, Clone, PartialEq)]
pub struct JointState {
    /// Configuration q (rad for revolute joints, m for prismatic ones).
    pub q: DVector<f64>,
    /// Velocity v = q̇ (rad/s, m/s).
    pub v: DVector<f64>,
}

impl JointState {
    /// Zero state of a model with `nq` position and `nv` velocity coordinates.
    pub fn zeros(nq: usize, nv: usize) -> Self {
        Self {
            q: DVector::zeros(nq),
            v: DVector::zeros(nv),
        }
    }

    /// Errors unless `q` has length `nq`, `v` length `nv` and both are finite.
    pub fn check(&self, nq: usize, nv: usize) -> Result<(), MmError> {
        check_vec("q", self.q.as_slice(), nq)?;
        check_vec("v", self.v.as_slice(), nv)
    }
}

/// A position reference with its first two time derivatives, in one frame.
///
/// Used for the end-effector (`p` = p_WE in m, in W, or p_AE in the arm frame) and for the
/// mobile base, where `p = (x_b, y_b, θ)` in (m, m, rad) in W.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskReference {
    /// Position (m) or base pose (m, m, rad).
    pub p: Vector3<f64>,
    /// First derivative (m/s, rad/s).
    pub v: Vector3<f64>,
    /// Second derivative (m/s², rad/s²).
    pub a: Vector3<f64>,
}

impl TaskReference {
    /// A reference at rest at `p`.
    pub fn at_rest(p: Vector3<f64>) -> Self {
        Self {
            p,
            v: Vector3::zeros(),
            a: Vector3::zeros(),
        }
    }

    /// Errors if any entry is NaN/inf.
    pub fn check_finite(&self) -> Result<(), MmError> {
        check_finite("reference.p", self.p.as_slice())?;
        check_finite("reference.v", self.v.as_slice())?;
        check_finite("reference.a", self.a.as_slice())
    }
}

/// What the controller is asked to track.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Reference {
    /// An end-effector reference in the world frame (p_WE and derivatives); the
    /// redundancy resolver splits it between base and arm.
    EndEffector(TaskReference),
    /// Separate arm and base references (thesis §4.4, resolver bypass): `arm` is p_AE in
    /// the arm frame, `base` is `(x_b, y_b, θ)` in W.
    Separate {
        /// Arm end-effector reference in the arm frame.
        arm: TaskReference,
        /// Base pose reference in W.
        base: TaskReference,
    },
}

/// The redundancy parameters of a split and the range they were chosen in.
///
/// Spatial model (Eq. 3.16): `ρ1` is the horizontal distance arm base A → EE, `ρ2` the
/// direction of the EE relative to the base heading (`q1` of the arm), `ρ3 = ρ2 + θ` the
/// same direction in W; planar model (Eq. 3.4): `value = [ρ, 0, 0]`. `limits` and `band` are
/// evaluated at the EE height of the split (they shrink with it) and satisfy
/// `limits[0] ≤ band[0] ≤ band[1] ≤ limits[1]`; a resolver that does not use a band writes
/// the interval it constrained ρ1 to (e.g. the limits) in `band`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rho {
    /// `[ρ1, ρ2, ρ3]` (m, rad, rad); the planar model uses only `ρ1` = ρ of Eq. (3.4).
    pub value: [f64; 3],
    /// Hard bounds `[ρ_min, ρ_max(height)]` on ρ1, m (Eq. 3.6 / 3.17, errata fixed).
    pub limits: [f64; 2],
    /// Preferred band `[ρ_opt − Δ, ρ_opt + Δ] ∩ limits` on ρ1, m (Eq. 4.6).
    pub band: [f64; 2],
}

/// Conditions a block met while producing a split (all false unless a block sets them:
/// resolvers set `best_effort`, and `saturated` where they document a limiter that acted;
/// composers set `saturated`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SplitFlags {
    /// The target was outside the workspace; the split is a documented best effort
    /// (the closest reachable point).
    pub best_effort: bool,
    /// A composer saturated the arm at a ρ limit and moved the base by the excess.
    pub saturated: bool,
}

/// The redundancy resolution's output: how the end-effector task is split between the
/// arm and the base.
///
/// Invariant (what every [`crate::RedundancyResolver`] guarantees, see its contract): the
/// base pose and the arm target compose to the EE reference, `p_WE = p_WA(base) + R_WA(θ)
/// p_AE`, and the `v`/`a` fields are the time derivatives of `p` (arm: of the arm-frame
/// coordinates), so the composition holds for velocities and accelerations too. Planar
/// convention: `arm = (x_AE, y_AE, 0)`, `base = (x_b, 0, 0)`, `p_WA = (x_b + d, h)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Split {
    /// End-effector reference relative to the arm base, in the arm frame (p_AE), m, with
    /// its time derivatives (m/s, m/s²).
    pub arm: TaskReference,
    /// Base pose reference `(x_b, y_b, θ)` in W (m, m, rad), with its time derivatives.
    pub base: TaskReference,
    /// Redundancy parameters of this split.
    pub rho: Rho,
    /// Conditions met while producing it.
    pub flags: SplitFlags,
}

/// Output of a contact observer (thesis Eq. 4.11 and beyond).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactState {
    /// Per-axis contact flag (x, y, z of W).
    pub in_contact: [bool; 3],
    /// The measured force after bias removal and filtering, f_WE in W, N.
    pub f_filtered: Vector3<f64>,
    /// The desired contact force f_d for this step, in W, N (zero on axes not in contact).
    pub f_desired: Vector3<f64>,
}

/// What a motion controller commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum CommandKind {
    /// Joint torques/forces `tau` (inverse-dynamics controllers).
    Torque,
    /// Joint position and velocity set-points `q` and `v` (inverse-kinematics controllers).
    Position,
}

/// A motion controller's output, preallocated for one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorCommand {
    /// Which fields are meaningful.
    pub kind: CommandKind,
    /// Generalised forces, len nv (N·m, N).
    pub tau: DVector<f64>,
    /// Position set-points, len nq (rad, m).
    pub q: DVector<f64>,
    /// Velocity set-points, len nv (rad/s, m/s).
    pub v: DVector<f64>,
}

impl ActuatorCommand {
    /// A zero command of the given kind for a model with `nq`, `nv` coordinates.
    pub fn zeros(kind: CommandKind, nq: usize, nv: usize) -> Self {
        Self {
            kind,
            tau: DVector::zeros(nv),
            q: DVector::zeros(nq),
            v: DVector::zeros(nv),
        }
    }
}

/// One sample of what the robot measures: joint state, base pose and wrist force.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Joint positions and velocities.
    pub joints: JointState,
    /// Measured base pose `(x_b, y_b, θ)` in W (m, m, rad); zero for fixed-base models.
    pub base_pose: Vector3<f64>,
    /// Measured force f_WE the end-effector exerts on the environment, in W, N.
    pub force: Vector3<f64>,
}

impl Measurement {
    /// A zero measurement for a model with `nq`, `nv` coordinates.
    pub fn zeros(nq: usize, nv: usize) -> Self {
        Self {
            joints: JointState::zeros(nq, nv),
            base_pose: Vector3::zeros(),
            force: Vector3::zeros(),
        }
    }

    /// Errors on a wrong length or any NaN/inf entry.
    pub fn check(&self, nq: usize, nv: usize) -> Result<(), MmError> {
        self.joints.check(nq, nv)?;
        check_finite("base_pose", self.base_pose.as_slice())?;
        check_finite("force", self.force.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_state_check_rejects_wrong_length_and_nan() {
        let mut s = JointState::zeros(3, 3);
        assert!(s.check(3, 3).is_ok());
        assert!(matches!(
            s.check(4, 3),
            Err(MmError::DimensionMismatch { what: "q", .. })
        ));
        s.v[1] = f64::NAN;
        assert_eq!(
            s.check(3, 3),
            Err(MmError::NonFinite {
                what: "v",
                index: 1
            })
        );
    }

    #[test]
    fn measurement_check_rejects_non_finite_force() {
        let mut m = Measurement::zeros(2, 2);
        assert!(m.check(2, 2).is_ok());
        m.force.z = f64::INFINITY;
        assert_eq!(
            m.check(2, 2),
            Err(MmError::NonFinite {
                what: "force",
                index: 2
            })
        );
    }

    #[test]
    fn reference_at_rest_has_zero_derivatives_and_checks_finite() {
        let mut r = TaskReference::at_rest(Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(r.v, Vector3::zeros());
        assert!(r.check_finite().is_ok());
        r.a.x = f64::NAN;
        assert!(r.check_finite().is_err());
    }
}
