//! Task-space inverse-dynamics motion controller (thesis §2.2.3, §4.2).
//!
//! ```text
//!   a = ẍ_d + K_P (x_d − x) + K_D (ẋ_d − ẋ)          Eq. (4.8), per task row
//!   α = J_task⁻¹ (a − J̇_task q̇)                       Eq. (2.11)
//!   τ = M(q) α + C(q, q̇) q̇ + G(q) + J_WEᵀ f           Eq. (4.2) / (2.18)
//! ```
//! with the task `x = [p_AE (arm frame); base pose]` of [`crate::task`]. `f` is the force
//! the end-effector exerts on the environment (the project's sign convention, see the crate docs), so the
//! feed-forward adds `+J_WEᵀ f`. Near a singular arm configuration `α` is computed by
//! damped least squares and [`InverseDynamicsController::status`] reports it.
//!
//! Real-time safe: yes (no allocation in `update` after `new`).
#![allow(non_snake_case)]

use super::task_system::{SolveStatus, TaskSystem};
use super::wrap_angle;
use crate::linalg::{mat_t_vec_add, mat_vec, rotation_log};
use crate::state::{ActuatorCommand, CommandKind, Measurement, Split};
use crate::task::{ArmTask, ArmTaskKind, SplitKinematics};
use crate::traits::{Dynamics, MotionController};
use crate::validate::{check_finite, check_non_negative};
use crate::MmError;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// PD gains of Eq. (4.8) (1/s², 1/s), the same for every row of one task block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdGains {
    /// Stiffness gain K_P of the arm task rows, 1/s².
    pub arm_kp: f64,
    /// Damping gain K_D of the arm task rows, 1/s.
    pub arm_kd: f64,
    /// Stiffness gain K_P of the base rows, 1/s².
    pub base_kp: f64,
    /// Damping gain K_D of the base rows, 1/s.
    pub base_kd: f64,
}

impl Default for IdGains {
    /// The thesis' simulation gains K_P = 1200, K_D = 70 (§5) on every row.
    fn default() -> Self {
        Self {
            arm_kp: 1200.0,
            arm_kd: 70.0,
            base_kp: 1200.0,
            base_kd: 70.0,
        }
    }
}

impl IdGains {
    fn check(&self) -> Result<(), MmError> {
        check_non_negative("arm_kp", self.arm_kp)?;
        check_non_negative("arm_kd", self.arm_kd)?;
        check_non_negative("base_kp", self.base_kp)?;
        check_non_negative("base_kd", self.base_kd)
    }
}

/// Task-space inverse-dynamics controller over a split-task model `K` and a dynamics model
/// `D` (both in the same coordinate order).
#[derive(Debug)]
pub struct InverseDynamicsController<K, D> {
    kin: K,
    dynamics: D,
    gains: IdGains,
    sys: TaskSystem,
    task: ArmTask,
    /// Desired orientation R_AE for [`ArmTaskKind::Pose`] tasks (`None`: hold the
    /// orientation found at the first update after construction/reset).
    orientation_target: Option<Matrix3<f64>>,
    held_orientation: Option<Matrix3<f64>>,
    m: DMatrix<f64>,
    c: DVector<f64>,
    g: DVector<f64>,
    jv: DVector<f64>,
    status: SolveStatus,
}

impl<K: SplitKinematics, D: Dynamics> InverseDynamicsController<K, D> {
    /// Builds the controller; `damping` (λ > 0) is used for damped least squares near
    /// singular arm configurations.
    ///
    /// # Errors
    /// Negative/NaN gains; `K` and `D` disagree on `nv`; the split task is not square
    /// (arm task rows + base coordinates ≠ nv).
    pub fn new(kin: K, dynamics: D, gains: IdGains, damping: f64) -> Result<Self, MmError> {
        gains.check()?;
        let nv = kin.nv();
        if dynamics.nv() != nv {
            return Err(MmError::DimensionMismatch {
                what: "dynamics nv vs kinematics nv",
                expected: nv,
                got: dynamics.nv(),
            });
        }
        let sys = TaskSystem::new(kin.arm_task_kind(), kin.base_coordinates(), nv, damping)?;
        Ok(Self {
            kin,
            dynamics,
            gains,
            sys,
            task: ArmTask::zeros(nv),
            orientation_target: None,
            held_orientation: None,
            m: DMatrix::zeros(nv, nv),
            c: DVector::zeros(nv),
            g: DVector::zeros(nv),
            jv: DVector::zeros(6),
            status: SolveStatus::default(),
        })
    }

    /// Sets a fixed desired end-effector orientation in the arm frame (Pose tasks only).
    pub fn set_orientation_target(&mut self, r_ae: Option<Matrix3<f64>>) {
        self.orientation_target = r_ae;
    }

    /// How the last task system was solved (singularity flag).
    pub fn status(&self) -> SolveStatus {
        self.status
    }

    /// The gains in use.
    pub fn gains(&self) -> IdGains {
        self.gains
    }

    /// The split-task model.
    pub fn kinematics(&mut self) -> &mut K {
        &mut self.kin
    }

    /// The dynamics model.
    pub fn dynamics(&mut self) -> &mut D {
        &mut self.dynamics
    }

    /// The commanded joint acceleration α of the last update (nv).
    pub fn last_alpha(&self) -> &DVector<f64> {
        &self.sys.sol
    }
}

impl<K: SplitKinematics, D: Dynamics> MotionController for InverseDynamicsController<K, D> {
    fn update(
        &mut self,
        _t: f64,
        _dt: f64,
        split: &Split,
        meas: &Measurement,
        f_contact: &Vector3<f64>,
        command: &mut ActuatorCommand,
    ) -> Result<(), MmError> {
        let nq = self.kin.nq();
        let nv = self.kin.nv();
        meas.check(nq, nv)?;
        split.arm.check_finite()?;
        split.base.check_finite()?;
        check_finite("f_contact", f_contact.as_slice())?;
        if command.tau.len() != nv {
            return Err(MmError::DimensionMismatch {
                what: "command.tau",
                expected: nv,
                got: command.tau.len(),
            });
        }
        let q = meas.joints.q.as_slice();
        let v = meas.joints.v.as_slice();
        self.kin.arm_task(q, v, &mut self.task)?;
        self.sys.assemble(&self.task);

        // Current arm-task velocity J_AE v (6 rows).
        mat_vec(&self.task.J_AE, v, self.jv.as_mut_slice());

        let g = self.gains;
        let kind = self.sys.kind;
        let npos = match kind {
            ArmTaskKind::PlanarPosition => 2,
            _ => 3,
        };
        for r in 0..npos {
            let e = split.arm.p[r] - self.task.p_AE[r];
            let de = split.arm.v[r] - self.jv[r];
            self.sys.rhs[r] = split.arm.a[r] + g.arm_kp * e + g.arm_kd * de - self.task.dJ_v_AE[r];
        }
        let mut row = npos;
        if kind == ArmTaskKind::Pose {
            let r_d = *self
                .orientation_target
                .as_ref()
                .or(self.held_orientation.as_ref())
                .unwrap_or(&self.task.R_AE);
            self.held_orientation.get_or_insert(r_d);
            let e_r = rotation_log(&(r_d * self.task.R_AE.transpose()));
            for k in 0..3 {
                self.sys.rhs[3 + k] =
                    g.arm_kp * e_r[k] - g.arm_kd * self.jv[3 + k] - self.task.dJ_v_AE[3 + k];
            }
            row = 6;
        }
        for (k, idx) in self.sys.base.as_array().into_iter().enumerate() {
            if let Some(idx) = idx {
                let mut e = split.base.p[k] - q[idx];
                if k == 2 {
                    e = wrap_angle(e);
                }
                let de = split.base.v[k] - v[idx];
                self.sys.rhs[row] = split.base.a[k] + g.base_kp * e + g.base_kd * de;
                row += 1;
            }
        }
        self.status = self.sys.solve()?;

        self.dynamics.mass_matrix(q, &mut self.m)?;
        // C(q, q̇) q̇ + G(q) in one call (self.g is scratch).
        self.dynamics
            .nonlinear_effects(q, v, &mut self.c, &mut self.g)?;
        let tau = command.tau.as_mut_slice();
        mat_vec(&self.m, self.sys.sol.as_slice(), tau);
        for i in 0..nv {
            tau[i] += self.c[i];
        }
        mat_t_vec_add(&self.task.J_WE_lin, f_contact.as_slice(), tau);
        command.kind = CommandKind::Torque;
        check_finite("tau", tau)
    }

    fn reset(&mut self) {
        self.held_orientation = None;
        self.status = SolveStatus::default();
    }
}
