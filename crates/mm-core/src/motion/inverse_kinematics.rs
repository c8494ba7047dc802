//! Inverse-kinematics motion controller: the variant the thesis ran on the real robot
//! (§6, Fig. 6.2), where the arm takes joint position commands and the base velocity
//! commands.
//!
//! Closed-loop inverse kinematics on the split task `x = [p_AE; base pose]`:
//! ```text
//!   ẋ_c   = ẋ_d + K (x_d − x)                    (first-order task error dynamics)
//!   q̇_c   = J_task⁻¹ ẋ_c                          (damped near singularities)
//!   q̇_c  ← s · q̇_c,  s ∈ (0, 1] the largest scale meeting |q̇_c,i| ≤ v_max,i and
//!           |q̇_c,i − q̇_prev,i| ≤ a_max,i dt       (direction-preserving limits)
//!   q_c   = q + q̇_c dt
//! ```
//! The output is a [`CommandKind::Position`] command with `q` (set-points) and `v`
//! (velocity commands; for the base these are what a mobile-base driver takes).
//!
//! Real-time safe: yes (no allocation in `update` after `new`).
#![allow(non_snake_case)]

use super::task_system::{SolveStatus, TaskSystem};
use super::wrap_angle;
use crate::linalg::rotation_log;
use crate::state::{ActuatorCommand, CommandKind, Measurement, Split};
use crate::task::{ArmTask, ArmTaskKind, SplitKinematics};
use crate::traits::MotionController;
use crate::validate::{check_finite, check_len, check_non_negative, check_positive};
use crate::MmError;
use nalgebra::{DVector, Matrix3, Vector3};

/// Velocity and acceleration limits per velocity coordinate (rad/s, m/s; rad/s², m/s²).
#[derive(Debug, Clone, PartialEq)]
pub struct IkLimits {
    /// Maximum |q̇_c,i|.
    pub v_max: DVector<f64>,
    /// Maximum |q̈_c,i| (change of the velocity command per second).
    pub a_max: DVector<f64>,
}

impl IkLimits {
    /// No limits for a model with `nv` coordinates.
    pub fn unlimited(nv: usize) -> Self {
        Self {
            v_max: DVector::from_element(nv, f64::INFINITY),
            a_max: DVector::from_element(nv, f64::INFINITY),
        }
    }
}

/// Closed-loop inverse-kinematics controller (see the module docs).
#[derive(Debug)]
pub struct InverseKinematicsController<K> {
    kin: K,
    gain: f64,
    limits: IkLimits,
    sys: TaskSystem,
    task: ArmTask,
    v_prev: DVector<f64>,
    held_orientation: Option<Matrix3<f64>>,
    status: SolveStatus,
    scale: f64,
}

impl<K: SplitKinematics> InverseKinematicsController<K> {
    /// `gain` K (1/s, > 0) of the task error; `limits` per velocity coordinate;
    /// `damping` λ for damped least squares near singularities.
    ///
    /// # Errors
    /// Non-positive gain, negative or NaN limits, wrong limit lengths, non-square task.
    pub fn new(kin: K, gain: f64, limits: IkLimits, damping: f64) -> Result<Self, MmError> {
        check_positive("gain", gain)?;
        let nv = kin.nv();
        if kin.nq() != nv {
            return Err(MmError::Unsupported(
                "inverse-kinematics controller needs nq == nv (one position per velocity)",
            ));
        }
        check_len("limits.v_max", limits.v_max.len(), nv)?;
        check_len("limits.a_max", limits.a_max.len(), nv)?;
        for (&vm, &am) in limits.v_max.iter().zip(limits.a_max.iter()) {
            if vm.is_nan() || vm <= 0.0 {
                return Err(MmError::InvalidParameter {
                    name: "limits.v_max",
                    value: vm,
                    reason: "must be > 0 (inf = unlimited)",
                });
            }
            check_non_negative("limits.a_max", if am.is_infinite() { 0.0 } else { am })?;
        }
        let sys = TaskSystem::new(kin.arm_task_kind(), kin.base_coordinates(), nv, damping)?;
        Ok(Self {
            kin,
            gain,
            limits,
            sys,
            task: ArmTask::zeros(nv),
            v_prev: DVector::zeros(nv),
            held_orientation: None,
            status: SolveStatus::default(),
            scale: 1.0,
        })
    }

    /// How the last task system was solved.
    pub fn status(&self) -> SolveStatus {
        self.status
    }

    /// The scale factor applied to the last velocity command by the limits (1 = none).
    pub fn limit_scale(&self) -> f64 {
        self.scale
    }
}

impl<K: SplitKinematics> MotionController for InverseKinematicsController<K> {
    fn update(
        &mut self,
        _t: f64,
        dt: f64,
        split: &Split,
        meas: &Measurement,
        _f_contact: &Vector3<f64>,
        command: &mut ActuatorCommand,
    ) -> Result<(), MmError> {
        check_positive("dt", dt)?;
        let nq = self.kin.nq();
        let nv = self.kin.nv();
        meas.check(nq, nv)?;
        split.arm.check_finite()?;
        split.base.check_finite()?;
        check_len("command.q", command.q.len(), nq)?;
        check_len("command.v", command.v.len(), nv)?;
        let q = meas.joints.q.as_slice();
        let v = meas.joints.v.as_slice();
        self.kin.arm_task(q, v, &mut self.task)?;
        self.sys.assemble(&self.task);
        let k = self.gain;
        let kind = self.sys.kind;
        let npos = if kind == ArmTaskKind::PlanarPosition {
            2
        } else {
            3
        };
        for r in 0..npos {
            self.sys.rhs[r] = split.arm.v[r] + k * (split.arm.p[r] - self.task.p_AE[r]);
        }
        let mut row = npos;
        if kind == ArmTaskKind::Pose {
            let r_d = *self.held_orientation.get_or_insert(self.task.R_AE);
            let e_r = rotation_log(&(r_d * self.task.R_AE.transpose()));
            for j in 0..3 {
                self.sys.rhs[3 + j] = k * e_r[j];
            }
            row = 6;
        }
        for (j, idx) in self.sys.base.as_array().into_iter().enumerate() {
            if let Some(idx) = idx {
                let mut e = split.base.p[j] - q[idx];
                if j == 2 {
                    e = wrap_angle(e);
                }
                self.sys.rhs[row] = split.base.v[j] + k * e;
                row += 1;
            }
        }
        self.status = self.sys.solve()?;

        // Direction-preserving scaling to meet the velocity and acceleration limits.
        let mut s: f64 = 1.0;
        for i in 0..nv {
            let vc = self.sys.sol[i];
            let vmax = self.limits.v_max[i];
            if vc.abs() > vmax {
                s = s.min(vmax / vc.abs());
            }
        }
        for i in 0..nv {
            let dv = s * self.sys.sol[i] - self.v_prev[i];
            let dmax = self.limits.a_max[i] * dt;
            if dv.abs() > dmax {
                // Find the largest s' ≤ s with |s' v_i − v_prev,i| ≤ dmax.
                let vc = self.sys.sol[i];
                if vc.abs() > 0.0 {
                    let hi = (self.v_prev[i] + dmax.copysign(vc)) / vc;
                    s = s.min(hi.max(0.0));
                }
            }
        }
        self.scale = s;
        for i in 0..nv {
            let mut vc = s * self.sys.sol[i];
            // Acceleration limits may still bind on joints that must slow down.
            let dmax = self.limits.a_max[i] * dt;
            vc = vc.clamp(self.v_prev[i] - dmax, self.v_prev[i] + dmax);
            vc = vc.clamp(-self.limits.v_max[i], self.limits.v_max[i]);
            command.v[i] = vc;
            self.v_prev[i] = vc;
        }
        for i in 0..nq {
            command.q[i] = q[i] + command.v[i] * dt;
        }
        command.kind = CommandKind::Position;
        check_finite("command.v", command.v.as_slice())
    }

    fn reset(&mut self) {
        self.v_prev.fill(0.0);
        self.held_orientation = None;
        self.status = SolveStatus::default();
        self.scale = 1.0;
    }
}
