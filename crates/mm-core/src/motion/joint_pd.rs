//! Joint-space PD motion controller on inverse dynamics (thesis §2.2.2-2.2.3, Eq. 2.18-2.20).
//!
//! Joint-space control in two steps (§2.2.2): the split's task targets are first turned
//! into joint targets, then each joint is regulated by the outer loop of Eq. (2.20) on the
//! inverse-dynamics law (2.18):
//!
//! ```text
//!   q_d:  solve  x_task(q_d) = x_d            (Newton on the square split task, warm-started)
//!   q̇_d = J_task(q_d)⁻¹ ẋ_d
//!   q̈_d = J_task(q_d)⁻¹ (ẍ_d − J̇_task(q_d, q̇_d) q̇_d)
//!   α   = q̈_d + K_P (q_d − q) + K_D (q̇_d − q̇)               Eq. (2.20), K_P, K_D diagonal
//!   τ   = M(q) α + C(q, q̇) q̇ + G(q) + J_WEᵀ f                Eq. (2.18)
//! ```
//!
//! with the split task `x = [p_AE (arm frame); base pose]` of [`crate::task`]. The thesis
//! writes Eq. (2.20) with `q` the desired and `q_c` the actual position; here `q_d` is the
//! desired and `q` the measured one (same law). The base heading error is wrapped to
//! (−π, π]. With exact model terms the joint errors obey `ë + K_D ė + K_P e = 0`
//! independently per coordinate; in particular `G(q)` is compensated, so a set-point is
//! reached with zero steady-state error.
//!
//! Joint targets: Newton iterations `q_d ← q_d + J_task(q_d)⁻¹ (x_d − x_task(q_d))` start
//! from the previous target (the measured `q` after construction/[`reset`]), which keeps
//! the arm on the same inverse-kinematics branch; near singular configurations the step is
//! damped least squares. If the iterations do not reach the tolerance (an unreachable arm
//! target), the last iterate is used and [`JointPdController::target_status`] reports it.
//! Pose tasks hold the orientation found at the first update (or the one set with
//! [`JointPdController::set_orientation_target`]).
//!
//! Real-time safe: yes (no allocation in `update` after `new`).
//!
//! [`reset`]: crate::MotionController::reset
#![allow(non_snake_case)]

use super::task_system::TaskSystem;
use super::wrap_angle;
use crate::linalg::{mat_t_vec_add, mat_vec, rotation_log};
use crate::state::{ActuatorCommand, CommandKind, Measurement, Split};
use crate::task::{ArmTask, ArmTaskKind, SplitKinematics};
use crate::traits::{Dynamics, MotionController};
use crate::validate::{check_finite, check_len, check_non_negative, check_positive};
use crate::MmError;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Diagonal gains of Eq. (2.20), one per velocity coordinate: `kp` in 1/s², `kd` in 1/s
/// (acceleration gains: they multiply joint errors inside the inverse dynamics).
#[derive(Debug, Clone, PartialEq)]
pub struct JointPdGains {
    /// Stiffness gains K_P = diag(kp), 1/s², each finite and `>= 0` (length nv).
    pub kp: DVector<f64>,
    /// Damping gains K_D = diag(kd), 1/s, each finite and `>= 0` (length nv).
    pub kd: DVector<f64>,
}

impl JointPdGains {
    /// The same gains on all `nv` coordinates.
    pub fn uniform(nv: usize, kp: f64, kd: f64) -> Self {
        Self {
            kp: DVector::from_element(nv, kp),
            kd: DVector::from_element(nv, kd),
        }
    }

    /// Critically damped gains `K_P = ω²`, `K_D = 2ω` for the natural frequency `omega`
    /// (rad/s) on all `nv` coordinates.
    pub fn critically_damped(nv: usize, omega: f64) -> Self {
        Self::uniform(nv, omega * omega, 2.0 * omega)
    }

    fn check(&self, nv: usize) -> Result<(), MmError> {
        check_len("gains.kp", self.kp.len(), nv)?;
        check_len("gains.kd", self.kd.len(), nv)?;
        for &k in self.kp.iter() {
            check_non_negative("gains.kp", k)?;
        }
        for &k in self.kd.iter() {
            check_non_negative("gains.kd", k)?;
        }
        Ok(())
    }
}

/// How the joint targets of the last update were found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointTargetStatus {
    /// Newton steps taken for q_d in the last update.
    pub iterations: usize,
    /// Largest absolute split-task residual at the final q_d (m for positions, rad for
    /// angles).
    pub residual: f64,
    /// Whether the residual met the tolerance.
    pub converged: bool,
    /// Whether any solve of the last update used damped least squares (near-singular arm).
    pub singular: bool,
}

/// Joint-space PD controller of Eq. (2.20) on inverse dynamics (2.18), over a split-task
/// model `K` and a dynamics model `D` in the same coordinate order (see the module docs).
#[derive(Debug)]
pub struct JointPdController<K, D> {
    kin: K,
    dynamics: D,
    gains: JointPdGains,
    max_iterations: usize,
    tolerance: f64,
    sys: TaskSystem,
    /// Arm task at the measured state (J_WE for the feed-forward, first held orientation).
    task_meas: ArmTask,
    /// Arm task at the joint target.
    task_d: ArmTask,
    orientation_target: Option<Matrix3<f64>>,
    held_orientation: Option<Matrix3<f64>>,
    q_d: DVector<f64>,
    v_d: DVector<f64>,
    a_d: DVector<f64>,
    /// The target of the last successful update (warm start), valid iff `has_target`.
    q_prev: DVector<f64>,
    has_target: bool,
    zeros: DVector<f64>,
    alpha: DVector<f64>,
    m: DMatrix<f64>,
    c: DVector<f64>,
    g: DVector<f64>,
    status: JointTargetStatus,
}

impl<K: SplitKinematics, D: Dynamics> JointPdController<K, D> {
    /// Default cap on the Newton steps per update for q_d.
    pub const DEFAULT_MAX_ITERATIONS: usize = 20;
    /// Default tolerance on the split-task residual of q_d (m, rad).
    pub const DEFAULT_TOLERANCE: f64 = 1e-12;

    /// Builds the controller with gains per velocity coordinate; `damping` (λ > 0) is used
    /// for damped least squares near singular arm configurations. The joint-target solver
    /// starts with [`Self::DEFAULT_MAX_ITERATIONS`] and [`Self::DEFAULT_TOLERANCE`].
    ///
    /// # Errors
    /// Gains of the wrong length, negative or NaN/inf; `K` and `D` disagree on `nv`;
    /// `nq ≠ nv` ([`MmError::Unsupported`]: the Newton update adds velocities to
    /// positions); the split task is not square; `damping <= 0`.
    pub fn new(kin: K, dynamics: D, gains: JointPdGains, damping: f64) -> Result<Self, MmError> {
        let nv = kin.nv();
        if kin.nq() != nv {
            return Err(MmError::Unsupported(
                "joint PD controller needs nq == nv (one position per velocity)",
            ));
        }
        check_len("dynamics nv vs kinematics nv", dynamics.nv(), nv)?;
        gains.check(nv)?;
        let sys = TaskSystem::new(kin.arm_task_kind(), kin.base_coordinates(), nv, damping)?;
        Ok(Self {
            kin,
            dynamics,
            gains,
            max_iterations: Self::DEFAULT_MAX_ITERATIONS,
            tolerance: Self::DEFAULT_TOLERANCE,
            sys,
            task_meas: ArmTask::zeros(nv),
            task_d: ArmTask::zeros(nv),
            orientation_target: None,
            held_orientation: None,
            q_d: DVector::zeros(nv),
            v_d: DVector::zeros(nv),
            a_d: DVector::zeros(nv),
            q_prev: DVector::zeros(nv),
            has_target: false,
            zeros: DVector::zeros(nv),
            alpha: DVector::zeros(nv),
            m: DMatrix::zeros(nv, nv),
            c: DVector::zeros(nv),
            g: DVector::zeros(nv),
            status: JointTargetStatus::default(),
        })
    }

    /// Sets the joint-target solver: at most `max_iterations` Newton steps per update
    /// (`0`: q_d keeps its previous value on the arm, i.e. no solve) until the largest
    /// split-task residual is `<= tolerance` (m, rad).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] unless `tolerance` is finite and `> 0`.
    pub fn set_target_solver(
        &mut self,
        max_iterations: usize,
        tolerance: f64,
    ) -> Result<(), MmError> {
        check_positive("tolerance", tolerance)?;
        self.max_iterations = max_iterations;
        self.tolerance = tolerance;
        Ok(())
    }

    /// Sets a fixed desired end-effector orientation in the arm frame (Pose tasks only).
    pub fn set_orientation_target(&mut self, r_ae: Option<Matrix3<f64>>) {
        self.orientation_target = r_ae;
    }

    /// The gains in use.
    pub fn gains(&self) -> &JointPdGains {
        &self.gains
    }

    /// How the joint targets of the last update were found.
    pub fn target_status(&self) -> JointTargetStatus {
        self.status
    }

    /// Joint position target q_d of the last update (nq; rad, m).
    pub fn target_position(&self) -> &DVector<f64> {
        &self.q_d
    }

    /// Joint velocity target q̇_d of the last update (nv; rad/s, m/s).
    pub fn target_velocity(&self) -> &DVector<f64> {
        &self.v_d
    }

    /// Joint acceleration target q̈_d of the last update (nv; rad/s², m/s²).
    pub fn target_acceleration(&self) -> &DVector<f64> {
        &self.a_d
    }

    /// The commanded joint acceleration α of Eq. (2.20) of the last update (nv).
    pub fn last_alpha(&self) -> &DVector<f64> {
        &self.alpha
    }

    /// The split-task model.
    pub fn kinematics(&mut self) -> &mut K {
        &mut self.kin
    }

    /// The dynamics model.
    pub fn dynamics(&mut self) -> &mut D {
        &mut self.dynamics
    }

    /// Number of arm position rows of the task (2 planar, else 3).
    fn npos(&self) -> usize {
        if self.sys.kind == ArmTaskKind::PlanarPosition {
            2
        } else {
            3
        }
    }

    /// Writes the split-task residual `x_d − x_task(q_d)` into `sys.rhs` (task at q_d in
    /// `task_d`) and returns its largest absolute entry.
    fn residual(&mut self, split: &Split, r_d: &Matrix3<f64>) -> f64 {
        let npos = self.npos();
        let mut worst: f64 = 0.0;
        for r in 0..npos {
            let e = split.arm.p[r] - self.task_d.p_AE[r];
            self.sys.rhs[r] = e;
            worst = worst.max(e.abs());
        }
        let mut row = npos;
        if self.sys.kind == ArmTaskKind::Pose {
            let e_r = rotation_log(&(r_d * self.task_d.R_AE.transpose()));
            for k in 0..3 {
                self.sys.rhs[3 + k] = e_r[k];
                worst = worst.max(e_r[k].abs());
            }
            row = 6;
        }
        for (k, idx) in self.sys.base.as_array().into_iter().enumerate() {
            if let Some(idx) = idx {
                let mut e = split.base.p[k] - self.q_d[idx];
                if k == 2 {
                    e = wrap_angle(e);
                }
                self.sys.rhs[row] = e;
                worst = worst.max(e.abs());
                row += 1;
            }
        }
        worst
    }

    /// Task-rate right-hand side: arm rows `arm`, orientation rows `rot` (Pose), base
    /// rows `base`.
    fn rate_rhs(&mut self, arm: &Vector3<f64>, rot: &Vector3<f64>, base: &Vector3<f64>) {
        let npos = self.npos();
        for r in 0..npos {
            self.sys.rhs[r] = arm[r];
        }
        let mut row = npos;
        if self.sys.kind == ArmTaskKind::Pose {
            for k in 0..3 {
                self.sys.rhs[3 + k] = rot[k];
            }
            row = 6;
        }
        for (k, idx) in self.sys.base.as_array().into_iter().enumerate() {
            if idx.is_some() {
                self.sys.rhs[row] = base[k];
                row += 1;
            }
        }
    }
}

impl<K: SplitKinematics, D: Dynamics> MotionController for JointPdController<K, D> {
    /// One step of Eq. (2.20) on (2.18), see the module docs.
    ///
    /// # Errors
    /// Wrong lengths or NaN/inf in the measurement, split, `f_contact` or `command.tau`
    /// size; model errors; a non-finite torque. On error the warm start of the next
    /// update is the last successful target.
    fn update(
        &mut self,
        _t: f64,
        _dt: f64,
        split: &Split,
        meas: &Measurement,
        f_contact: &Vector3<f64>,
        command: &mut ActuatorCommand,
    ) -> Result<(), MmError> {
        let nv = self.kin.nv();
        meas.check(nv, nv)?;
        split.arm.check_finite()?;
        split.base.check_finite()?;
        check_finite("f_contact", f_contact.as_slice())?;
        check_len("command.tau", command.tau.len(), nv)?;
        let q = meas.joints.q.as_slice();
        let v = meas.joints.v.as_slice();
        self.kin.arm_task(q, v, &mut self.task_meas)?;
        let r_d = *self
            .orientation_target
            .as_ref()
            .or(self.held_orientation.as_ref())
            .unwrap_or(&self.task_meas.R_AE);

        // q_d by Newton steps from the previous target (or the measurement).
        if self.has_target {
            self.q_d.copy_from(&self.q_prev);
        } else {
            self.q_d.copy_from_slice(q);
        }
        let mut singular = false;
        let mut iterations = 0;
        let residual = loop {
            self.kin
                .arm_task(self.q_d.as_slice(), self.zeros.as_slice(), &mut self.task_d)?;
            let res = self.residual(split, &r_d);
            if res <= self.tolerance || iterations == self.max_iterations {
                break res;
            }
            self.sys.assemble(&self.task_d);
            singular |= self.sys.solve()?.singular;
            self.q_d += &self.sys.sol;
            iterations += 1;
        };
        check_finite("q_d", self.q_d.as_slice())?;

        // q̇_d = J_task⁻¹ ẋ_d (the held orientation has zero angular velocity).
        self.sys.assemble(&self.task_d);
        self.rate_rhs(&split.arm.v, &Vector3::zeros(), &split.base.v);
        singular |= self.sys.solve()?.singular;
        self.v_d.copy_from(&self.sys.sol);
        // q̈_d = J_task⁻¹ (ẍ_d − J̇_task q̇_d); the base rows have J̇ = 0.
        self.kin
            .arm_task(self.q_d.as_slice(), self.v_d.as_slice(), &mut self.task_d)?;
        self.sys.assemble(&self.task_d);
        let dj = self.task_d.dJ_v_AE;
        let arm_a = split.arm.a - dj.fixed_rows::<3>(0);
        let rot_a = -dj.fixed_rows::<3>(3);
        self.rate_rhs(&arm_a, &rot_a, &split.base.a);
        singular |= self.sys.solve()?.singular;
        self.a_d.copy_from(&self.sys.sol);

        // Eq. (2.20), heading error wrapped.
        let theta = self.sys.base.theta;
        for i in 0..nv {
            let mut e = self.q_d[i] - q[i];
            if Some(i) == theta {
                e = wrap_angle(e);
            }
            self.alpha[i] =
                self.a_d[i] + self.gains.kp[i] * e + self.gains.kd[i] * (self.v_d[i] - v[i]);
        }
        // Eq. (2.18): τ = M α + C q̇ + G + J_WEᵀ f (self.g is scratch).
        self.dynamics.mass_matrix(q, &mut self.m)?;
        self.dynamics
            .nonlinear_effects(q, v, &mut self.c, &mut self.g)?;
        let tau = command.tau.as_mut_slice();
        mat_vec(&self.m, self.alpha.as_slice(), tau);
        for i in 0..nv {
            tau[i] += self.c[i];
        }
        mat_t_vec_add(&self.task_meas.J_WE_lin, f_contact.as_slice(), tau);
        command.kind = CommandKind::Torque;
        check_finite("tau", tau)?;

        self.held_orientation.get_or_insert(r_d);
        self.q_prev.copy_from(&self.q_d);
        self.has_target = true;
        self.status = JointTargetStatus {
            iterations,
            residual,
            converged: residual <= self.tolerance,
            singular,
        };
        Ok(())
    }

    /// Forgets the warm start, the held orientation and the status.
    fn reset(&mut self) {
        self.has_target = false;
        self.held_orientation = None;
        self.status = JointTargetStatus::default();
    }
}
