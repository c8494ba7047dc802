//! Laws of the motion controllers and the pipeline, on a Cartesian mobile manipulator
//! whose dynamics are exactly linear (a test model: base x_b prismatic, arm with two
//! prismatic joints along x and y of the arm frame), so the closed-loop error has a closed
//! form. The controllers on the thesis' own models are tested in the crates that own them.
#![allow(non_snake_case)]

use mm_core::motion::{IdGains, IkLimits, InverseDynamicsController, InverseKinematicsController};
use mm_core::na::{DMatrix, DVector, Vector3};
use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{
    ActuatorCommand, ArmTask, ArmTaskKind, BaseCoordinates, CommandKind, Controller,
    ControllerInput, ControllerOutput, Dynamics, Measurement, MmError, MotionController,
    NoForceControl, RedundancyResolver, Reference, Split, SplitKinematics, TaskReference,
};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

const MA: f64 = 2.0; // arm mass, kg
const MB: f64 = 10.0; // base mass, kg
const G: f64 = 9.81;

/// q = [a_x, a_y, x_b]; p_AE = (a_x, k·a_y); p_WE = (x_b + a_x, k·a_y).
#[derive(Debug)]
struct Cartesian {
    k: f64,
}

impl SplitKinematics for Cartesian {
    fn nq(&self) -> usize {
        3
    }
    fn nv(&self) -> usize {
        3
    }
    fn base_coordinates(&self) -> BaseCoordinates {
        BaseCoordinates {
            x: Some(2),
            y: None,
            theta: None,
        }
    }
    fn arm_task_kind(&self) -> ArmTaskKind {
        ArmTaskKind::PlanarPosition
    }
    fn arm_task(&mut self, q: &[f64], _v: &[f64], out: &mut ArmTask) -> Result<(), MmError> {
        out.p_AE = Vector3::new(q[0], self.k * q[1], 0.0);
        out.J_AE.fill(0.0);
        out.J_AE[(0, 0)] = 1.0;
        out.J_AE[(1, 1)] = self.k;
        out.J_WE_lin.fill(0.0);
        out.J_WE_lin[(0, 0)] = 1.0;
        out.J_WE_lin[(0, 2)] = 1.0;
        out.J_WE_lin[(1, 1)] = self.k;
        out.dJ_v_AE.fill(0.0);
        Ok(())
    }
}

/// Exact dynamics of the Cartesian robot, gravity along −y (moves only a_y).
#[derive(Debug)]
struct CartesianDyn;

fn mass() -> DMatrix<f64> {
    DMatrix::from_row_slice(3, 3, &[MA, 0.0, MA, 0.0, MA, 0.0, MA, 0.0, MA + MB])
}

impl Dynamics for CartesianDyn {
    fn nv(&self) -> usize {
        3
    }
    fn mass_matrix(&mut self, _q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MmError> {
        m.fill(0.0);
        m[(0, 0)] = MA;
        m[(0, 2)] = MA;
        m[(2, 0)] = MA;
        m[(1, 1)] = MA;
        m[(2, 2)] = MA + MB;
        Ok(())
    }
    fn coriolis(&mut self, _q: &[f64], _v: &[f64], c: &mut DVector<f64>) -> Result<(), MmError> {
        c.fill(0.0);
        Ok(())
    }
    fn gravity(&mut self, _q: &[f64], g: &mut DVector<f64>) -> Result<(), MmError> {
        g.fill(0.0);
        g[1] = MA * G;
        Ok(())
    }
}

/// Test resolver: the thesis' planar split with a fixed reach ρ (x_b = x − ρ).
#[derive(Debug)]
struct FixedReach(f64);

impl RedundancyResolver for FixedReach {
    fn resolve(
        &mut self,
        _t: f64,
        _dt: f64,
        reference: &Reference,
        _m: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let Reference::EndEffector(r) = reference else {
            return Err(MmError::Unsupported("needs an end-effector reference"));
        };
        split.arm.p = Vector3::new(self.0, r.p.y, 0.0);
        split.arm.v = Vector3::new(0.0, r.v.y, 0.0);
        split.arm.a = Vector3::new(0.0, r.a.y, 0.0);
        split.base.p = Vector3::new(r.p.x - self.0, 0.0, 0.0);
        split.base.v = Vector3::new(r.v.x, 0.0, 0.0);
        split.base.a = Vector3::new(r.a.x, 0.0, 0.0);
        Ok(())
    }
    fn reset(&mut self) {}
}

fn gains(kp: f64, kd: f64) -> IdGains {
    IdGains {
        arm_kp: kp,
        arm_kd: kd,
        base_kp: kp,
        base_kd: kd,
    }
}

#[test]
fn inverse_dynamics_equals_hand_computation() {
    let mut c =
        InverseDynamicsController::new(Cartesian { k: 1.0 }, CartesianDyn, gains(4.0, 3.0), 1e-3)
            .unwrap();
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q.copy_from_slice(&[0.5, 0.2, 1.0]);
    meas.joints.v.copy_from_slice(&[0.1, -0.1, 0.3]);
    let mut split = Split::default();
    split.arm.p = Vector3::new(0.6, 0.4, 0.0);
    split.arm.v = Vector3::new(0.0, 0.1, 0.0);
    split.arm.a = Vector3::new(1.0, 0.0, 0.0);
    split.base.p = Vector3::new(1.5, 0.0, 0.0);
    split.base.a = Vector3::new(-0.5, 0.0, 0.0);
    let f = Vector3::new(3.0, -1.0, 0.0);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    c.update(0.0, 0.01, &split, &meas, &f, &mut cmd).unwrap();
    // Eq. (4.8) per row, J_task = I.
    let a0 = 1.0 + 4.0 * 0.1 + 3.0 * (0.0 - 0.1);
    let a1 = 0.0 + 4.0 * 0.2 + 3.0 * (0.1 + 0.1);
    let a2 = -0.5 + 4.0 * 0.5 + 3.0 * (0.0 - 0.3);
    let alpha = DVector::from_vec(vec![a0, a1, a2]);
    let mut tau = mass() * alpha;
    tau[1] += MA * G;
    // + J_WEᵀ f
    tau[0] += f.x;
    tau[1] += f.y;
    tau[2] += f.x;
    assert!((cmd.tau - tau).amax() < 1e-12);
    assert!(!c.status().singular);
}

/// Simulates the exact plant M q̈ = τ − G (zero-order hold, exact integration of the
/// piecewise-constant acceleration).
fn run_closed_loop<M: MotionController>(
    ctrl: &mut M,
    reference: impl Fn(f64) -> TaskReference,
    t_end: f64,
    dt: f64,
) -> Vec<(f64, f64, f64)> {
    let mut resolver = FixedReach(0.5);
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q.copy_from_slice(&[0.5, 0.3, -0.2]); // start off the reference
    let mut split = Split::default();
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let minv = mass().try_inverse().unwrap();
    let mut log = Vec::new();
    let mut t = 0.0;
    while t < t_end {
        let r = reference(t);
        resolver
            .resolve(t, dt, &Reference::EndEffector(r), &meas, &mut split)
            .unwrap();
        ctrl.update(t, dt, &split, &meas, &Vector3::zeros(), &mut cmd)
            .unwrap();
        let mut rhs = cmd.tau.clone();
        rhs[1] -= MA * G;
        let qdd = &minv * rhs;
        let q = meas.joints.q.clone();
        let v = meas.joints.v.clone();
        meas.joints.q = q + &v * dt + &qdd * (0.5 * dt * dt);
        meas.joints.v = v + qdd * dt;
        t += dt;
        let r = reference(t);
        let ex = meas.joints.q[2] + meas.joints.q[0] - r.p.x;
        let ey = meas.joints.q[1] - r.p.y;
        log.push((t, ex, ey));
    }
    log
}

#[test]
fn inverse_dynamics_error_decays_with_the_pd_rate() {
    // Critically damped PD: K_P = ω², K_D = 2ω, ω = 10 rad/s. The EE y error obeys
    // ë + K_D ė + K_P e = 0 → e(t) = (e0 + (ė0 + ω e0) t) e^{−ω t}.
    let w = 10.0;
    let mut c = InverseDynamicsController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        gains(w * w, 2.0 * w),
        1e-3,
    )
    .unwrap();
    let reference = |t: f64| TaskReference {
        p: Vector3::new(1.0 + 0.2 * t, 0.5 * (t).sin(), 0.0),
        v: Vector3::new(0.2, 0.5 * t.cos(), 0.0),
        a: Vector3::new(0.0, -0.5 * t.sin(), 0.0),
    };
    let dt = 1e-4;
    let log = run_closed_loop(&mut c, reference, 1.5, dt);
    let e0 = 0.3; // a_y(0) − y_d(0)
    let de0 = 0.0 - 0.5; // ė(0) = 0 − ẏ_d(0)
    for &(t, _ex, ey) in log.iter().step_by(500) {
        let pred = (e0 + (de0 + w * e0) * t) * (-w * t).exp();
        assert!(
            (ey - pred).abs() < 2e-3 * e0,
            "t = {t}: e = {ey}, predicted {pred}"
        );
    }
    let (_, ex, ey) = *log.last().unwrap();
    assert!(
        ex.abs() < 1e-5 && ey.abs() < 1e-5,
        "final error ({ex}, {ey})"
    );
}

#[test]
fn inverse_kinematics_controller_tracks_with_first_order_error_and_respects_limits() {
    let nv = 3;
    let limits = IkLimits {
        v_max: DVector::from_element(nv, 2.0),
        a_max: DVector::from_element(nv, 50.0),
    };
    let mut c = InverseKinematicsController::new(Cartesian { k: 1.0 }, 20.0, limits, 1e-3).unwrap();
    let mut meas = Measurement::zeros(3, 3);
    let mut split = Split::default();
    split.arm.p = Vector3::new(0.4, 0.3, 0.0);
    split.base.p = Vector3::new(5.0, 0.0, 0.0);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Position, 3, 3);
    let dt = 0.001;
    let mut vmax_seen: f64 = 0.0;
    let mut prev = DVector::zeros(3);
    for _ in 0..5000 {
        c.update(0.0, dt, &split, &meas, &Vector3::zeros(), &mut cmd)
            .unwrap();
        assert_eq!(cmd.kind, CommandKind::Position);
        vmax_seen = vmax_seen.max(cmd.v.amax());
        assert!(
            (&cmd.v - &prev).amax() <= 50.0 * dt + 1e-12,
            "acceleration limit"
        );
        prev.copy_from(&cmd.v);
        // ideal servo: the joint reaches the set-point
        meas.joints.q.copy_from(&cmd.q);
        meas.joints.v.copy_from(&cmd.v);
    }
    assert!(vmax_seen <= 2.0 + 1e-12, "velocity limit: {vmax_seen}");
    assert!((meas.joints.q[2] - 5.0).abs() < 1e-6);
    assert!((meas.joints.q[0] - 0.4).abs() < 1e-6 && (meas.joints.q[1] - 0.3).abs() < 1e-6);
}

#[test]
fn singular_arm_jacobian_is_damped_and_flagged_not_nan() {
    let mut c = InverseDynamicsController::new(
        Cartesian { k: 0.0 },
        CartesianDyn,
        IdGains::default(),
        1e-2,
    )
    .unwrap();
    let meas = Measurement::zeros(3, 3);
    let mut split = Split::default();
    split.arm.p = Vector3::new(0.1, 0.1, 0.0);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    c.update(0.0, 0.01, &split, &meas, &Vector3::zeros(), &mut cmd)
        .unwrap();
    assert!(c.status().singular);
    assert!(cmd.tau.iter().all(|x| x.is_finite()));
}

#[test]
fn bad_inputs_are_errors() {
    assert!(InverseDynamicsController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        gains(-1.0, 1.0),
        1e-3
    )
    .is_err());
    let mut c = InverseDynamicsController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        IdGains::default(),
        1e-3,
    )
    .unwrap();
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q[0] = f64::NAN;
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let e = c.update(
        0.0,
        0.01,
        &Split::default(),
        &meas,
        &Vector3::zeros(),
        &mut cmd,
    );
    assert_eq!(
        e,
        Err(MmError::NonFinite {
            what: "q",
            index: 0
        })
    );
    let short = Measurement::zeros(2, 2);
    assert!(c
        .update(
            0.0,
            0.01,
            &Split::default(),
            &short,
            &Vector3::zeros(),
            &mut cmd
        )
        .is_err());
}

#[test]
fn pipeline_update_allocates_nothing_and_boxed_blocks_work() {
    let motion = InverseDynamicsController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        IdGains::default(),
        1e-3,
    )
    .unwrap();
    let mut ctrl = Controller::new(
        FixedReach(0.5),
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    let reference = Reference::EndEffector(TaskReference::at_rest(Vector3::new(1.0, 0.2, 0.0)));
    let meas = Measurement::zeros(3, 3);
    let mut out = ControllerOutput::new(CommandKind::Torque, 3, 3);
    let input = ControllerInput {
        reference: &reference,
        measurement: &meas,
    };
    ctrl.update(0.0, 0.01, &input, &mut out).unwrap();
    let n = count_allocations(|| {
        for k in 0..100 {
            ctrl.update(k as f64 * 0.01, 0.01, &input, &mut out)
                .unwrap();
        }
    });
    assert_eq!(n, 0);
    assert!((out.split.base.p.x - 0.5).abs() < 1e-15);

    // The same diagram with boxed blocks gives the same command.
    let motion = InverseDynamicsController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        IdGains::default(),
        1e-3,
    )
    .unwrap();
    let mut boxed = Controller::new(
        Box::new(FixedReach(0.5)) as Box<dyn RedundancyResolver>,
        Box::new(NoForceControl) as Box<dyn mm_core::ContactObserver>,
        Box::new(NoForceControl) as Box<dyn mm_core::ForceLaw>,
        Box::new(NoForceControl) as Box<dyn mm_core::Composer>,
        Box::new(motion) as Box<dyn MotionController>,
    );
    let mut out2 = ControllerOutput::new(CommandKind::Torque, 3, 3);
    boxed.update(1.0, 0.01, &input, &mut out2).unwrap();
    assert_eq!(out.command.tau, out2.command.tau);
}

/// A stateful composer: shifts the base target by `0.01 m × (calls since reset)`, so its
/// output shows whether its state was forgotten.
#[derive(Debug, Default)]
struct CountingComposer {
    calls: usize,
}

impl mm_core::Composer for CountingComposer {
    fn before_resolution(
        &mut self,
        reference: &Reference,
        _p_f: &Vector3<f64>,
        out: &mut Reference,
    ) -> Result<(), MmError> {
        *out = *reference;
        Ok(())
    }
    fn after_resolution(
        &mut self,
        split: &Split,
        _p_f: &Vector3<f64>,
        out: &mut Split,
    ) -> Result<(), MmError> {
        *out = *split;
        out.base.p.x += 0.01 * self.calls as f64;
        self.calls += 1;
        Ok(())
    }
    fn reset(&mut self) {
        self.calls = 0;
    }
}

#[test]
fn controller_reset_resets_the_composer_also_through_a_box() {
    let motion = InverseDynamicsController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        IdGains::default(),
        1e-3,
    )
    .unwrap();
    let mut ctrl = Controller::new(
        FixedReach(0.5),
        NoForceControl,
        NoForceControl,
        Box::new(CountingComposer::default()) as Box<dyn mm_core::Composer>,
        motion,
    );
    let reference = Reference::EndEffector(TaskReference::at_rest(Vector3::new(1.0, 0.2, 0.0)));
    let meas = Measurement::zeros(3, 3);
    let input = ControllerInput {
        reference: &reference,
        measurement: &meas,
    };
    let mut first = ControllerOutput::new(CommandKind::Torque, 3, 3);
    ctrl.update(0.0, 0.01, &input, &mut first).unwrap();
    let mut later = ControllerOutput::new(CommandKind::Torque, 3, 3);
    for k in 1..4 {
        ctrl.update(k as f64 * 0.01, 0.01, &input, &mut later)
            .unwrap();
    }
    // Three calls after the first: the base target moved by 3 × 0.01 m.
    assert!((later.split.base.p.x - first.split.base.p.x - 0.03).abs() < 1e-12);
    ctrl.reset();
    let mut again = ControllerOutput::new(CommandKind::Torque, 3, 3);
    ctrl.update(0.0, 0.01, &input, &mut again).unwrap();
    assert_eq!(again.split, first.split);
    assert_eq!(again.command, first.command);
}

#[test]
fn joint_pd_equals_hand_computation_of_eq_2_20_on_2_18() {
    use mm_core::motion::{JointPdController, JointPdGains};
    // k = 2: the arm task p_AE,y = 2 a_y, so q_d,1 = p_y / 2 and q̇_d,1 = ṗ_y / 2.
    let gains = JointPdGains {
        kp: DVector::from_vec(vec![4.0, 9.0, 16.0]),
        kd: DVector::from_vec(vec![3.0, 5.0, 7.0]),
    };
    let mut c = JointPdController::new(Cartesian { k: 2.0 }, CartesianDyn, gains, 1e-3).unwrap();
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q.copy_from_slice(&[0.5, 0.2, 1.0]);
    meas.joints.v.copy_from_slice(&[0.1, -0.1, 0.3]);
    let mut split = Split::default();
    split.arm.p = Vector3::new(0.6, 0.4, 0.0);
    split.arm.v = Vector3::new(0.0, 0.1, 0.0);
    split.arm.a = Vector3::new(1.0, -0.2, 0.0);
    split.base.p = Vector3::new(1.5, 0.0, 0.0);
    split.base.v = Vector3::new(0.2, 0.0, 0.0);
    split.base.a = Vector3::new(-0.5, 0.0, 0.0);
    let f = Vector3::new(3.0, -1.0, 0.0);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    c.update(0.0, 0.01, &split, &meas, &f, &mut cmd).unwrap();
    let q_d = [0.6, 0.2, 1.5];
    let v_d = [0.0, 0.05, 0.2];
    let a_d = [1.0, -0.1, -0.5];
    for i in 0..3 {
        assert!((c.target_position()[i] - q_d[i]).abs() < 1e-12);
        assert!((c.target_velocity()[i] - v_d[i]).abs() < 1e-12);
        assert!((c.target_acceleration()[i] - a_d[i]).abs() < 1e-12);
    }
    let (q, v) = ([0.5, 0.2, 1.0], [0.1, -0.1, 0.3]);
    let (kp, kd) = ([4.0, 9.0, 16.0], [3.0, 5.0, 7.0]);
    let alpha = DVector::from_fn(3, |i, _| {
        a_d[i] + kp[i] * (q_d[i] - q[i]) + kd[i] * (v_d[i] - v[i])
    });
    let mut tau = mass() * alpha;
    tau[1] += MA * G;
    // + J_WEᵀ f with J_WE,lin = [[1, 0, 1], [0, k, 0], [0, 0, 0]].
    tau[0] += f.x;
    tau[1] += 2.0 * f.y;
    tau[2] += f.x;
    assert!((&cmd.tau - &tau).amax() < 1e-12, "{} vs {}", cmd.tau, tau);
    assert_eq!(cmd.kind, CommandKind::Torque);
    let st = c.target_status();
    assert!(st.converged && !st.singular && st.residual <= 1e-12);
    // A linear task: one Newton step reaches the target.
    assert_eq!(st.iterations, 1);
}

#[test]
fn joint_pd_rejects_bad_gains_and_inputs_and_allocates_nothing() {
    use mm_core::motion::{JointPdController, JointPdGains};
    let bad = |gains| JointPdController::new(Cartesian { k: 1.0 }, CartesianDyn, gains, 1e-3);
    assert!(matches!(
        bad(JointPdGains::uniform(2, 1.0, 1.0)),
        Err(MmError::DimensionMismatch {
            what: "gains.kp",
            ..
        })
    ));
    let mut g = JointPdGains::uniform(3, 1.0, 1.0);
    g.kd[2] = -1.0;
    assert!(matches!(
        bad(g),
        Err(MmError::InvalidParameter {
            name: "gains.kd",
            ..
        })
    ));
    let mut g = JointPdGains::uniform(3, 1.0, 1.0);
    g.kp[0] = f64::NAN;
    assert!(bad(g).is_err());
    assert!(JointPdController::new(
        Cartesian { k: 1.0 },
        CartesianDyn,
        JointPdGains::uniform(3, 1.0, 1.0),
        0.0
    )
    .is_err());

    let mut c = bad(JointPdGains::critically_damped(3, 10.0)).unwrap();
    assert!(c.set_target_solver(5, 0.0).is_err());
    let mut meas = Measurement::zeros(3, 3);
    let mut split = Split::default();
    split.arm.p = Vector3::new(0.3, 0.1, 0.0);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let zero = Vector3::zeros();
    c.update(0.0, 0.01, &split, &meas, &zero, &mut cmd).unwrap();
    let n = count_allocations(|| {
        for k in 0..100 {
            meas.joints.q[0] = 0.001 * k as f64;
            c.update(0.0, 0.01, &split, &meas, &zero, &mut cmd).unwrap();
        }
    });
    assert_eq!(n, 0);
    let before = cmd.clone();
    let mut nan_split = split;
    nan_split.base.v.x = f64::NAN;
    assert!(c
        .update(0.0, 0.01, &nan_split, &meas, &zero, &mut cmd)
        .is_err());
    assert_eq!(cmd, before, "no NaN written on error");
    let mut short = ActuatorCommand::zeros(CommandKind::Torque, 3, 2);
    assert!(matches!(
        c.update(0.0, 0.01, &split, &meas, &zero, &mut short),
        Err(MmError::DimensionMismatch {
            what: "command.tau",
            ..
        })
    ));
}
