//! The joint-space PD controller of thesis Eq. (2.20) on inverse dynamics (2.18) drives the
//! planar model (closed-form dynamics under gravity) to a set-point: each joint error
//! follows the critically damped closed form, and the steady-state error is zero.

use mm_core::motion::{JointPdController, JointPdGains};
use mm_core::na::{DVector, Vector3};
use mm_core::testing::count_allocations;
use mm_core::{ActuatorCommand, CommandKind, Dynamics, Measurement, MotionController, Split};
use mm_dynamics::PlanarDynamics;
use mm_kinematics::planar::PlanarModel;
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant};

#[global_allocator]
static ALLOC: mm_core::testing::CountingAlloc = mm_core::testing::CountingAlloc;

/// Set-point split: arm target p_AE = (4, 2) m, base x_b = 1.5 m, at rest.
fn set_point() -> Split {
    let mut split = Split::default();
    split.arm.p = Vector3::new(4.0, 2.0, 0.0);
    split.base.p = Vector3::new(1.5, 0.0, 0.0);
    split
}

#[test]
fn joint_pd_stabilises_the_planar_model_at_a_set_point_with_zero_steady_state_error() {
    let omega = 10.0;
    let mut ctrl = JointPdController::new(
        PlanarModel::default(),
        PlanarDynamics::default(),
        JointPdGains::critically_damped(3, omega),
        1e-3,
    )
    .unwrap();
    let dynamics = PlanarDynamics::default();
    let q0 = [0.3, 0.9, 1.0];
    let dt = 1e-3;
    let mut plant = DynamicPlant::new(
        PlanarModel::default(),
        dynamics,
        Environment::default(),
        Method::Rk4,
        dt,
        &q0,
    )
    .unwrap();
    let split = set_point();
    let mut meas = Measurement::zeros(3, 3);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let mut e0 = DVector::zeros(3);
    let steps = 3000;
    for k in 0..steps {
        meas.joints.q.copy_from(&plant.state().q);
        meas.joints.v.copy_from(&plant.state().v);
        let t = k as f64 * dt;
        ctrl.update(t, dt, &split, &meas, &Vector3::zeros(), &mut cmd)
            .unwrap();
        assert!(ctrl.target_status().converged);
        if k == 0 {
            e0 = ctrl.target_position() - DVector::from_row_slice(&q0);
        }
        // Joint error against ë + 2ω ė + ω² e = 0 from rest: e = e0 (1 + ω t) e^{−ω t}.
        if k % 100 == 0 {
            for i in 0..3 {
                let e = ctrl.target_position()[i] - meas.joints.q[i];
                let pred = e0[i] * (1.0 + omega * t) * (-omega * t).exp();
                assert!(
                    (e - pred).abs() < 2e-2 * e0.amax(),
                    "t = {t}, joint {i}: e = {e}, predicted {pred}"
                );
            }
        }
        plant.step(t, dt, &cmd).unwrap();
    }
    assert!(e0.amax() > 0.1, "the start is far from the set-point");
    // Zero steady-state error: the end-effector is at base + p_AE (d = h = 0) by the
    // model's forward kinematics, the joints at rest.
    let (p_we, v_we) = plant.ee();
    let q_d = ctrl.target_position().clone();
    assert!((plant.state().q.clone() - &q_d).amax() < 1e-9);
    assert!(plant.state().v.amax() < 1e-9);
    assert!(
        (p_we - Vector3::new(1.5 + 4.0, 2.0, 0.0)).norm() < 1e-9,
        "{p_we}"
    );
    assert!(v_we.norm() < 1e-9);
    // The steady torque is exactly the gravity torque G(q_d).
    let mut g = DVector::zeros(3);
    PlanarDynamics::default()
        .gravity(q_d.as_slice(), &mut g)
        .unwrap();
    assert!(g.amax() > 1.0, "gravity acts");
    assert!(
        (&cmd.tau - &g).amax() < 1e-6 * g.amax(),
        "{} vs {g}",
        cmd.tau
    );
}

#[test]
fn joint_pd_keeps_the_ik_branch_of_its_start_and_update_allocates_nothing() {
    let mut ctrl = JointPdController::new(
        PlanarModel::default(),
        PlanarDynamics::default(),
        JointPdGains::critically_damped(3, 10.0),
        1e-3,
    )
    .unwrap();
    let split = set_point();
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let mut targets = Vec::new();
    for q2 in [0.9, -0.9] {
        ctrl.reset();
        let mut meas = Measurement::zeros(3, 3);
        meas.joints.q.copy_from_slice(&[0.3, q2, 1.0]);
        ctrl.update(0.0, 1e-3, &split, &meas, &Vector3::zeros(), &mut cmd)
            .unwrap();
        let q_d = ctrl.target_position().clone();
        // Elbow sign of the start kept.
        assert_eq!(q_d[1].signum(), q2.signum());
        // q_d solves the split task: FK of the arm is the target.
        let mut m = PlanarModel::default();
        let p = mm_core::Kinematics::ee_position(&mut m, q_d.as_slice()).unwrap();
        assert!((p - Vector3::new(5.5, 2.0, 0.0)).norm() < 1e-10);
        targets.push(q_d);
        let n = count_allocations(|| {
            for k in 1..50 {
                meas.joints.q[0] += 1e-3;
                ctrl.update(
                    k as f64 * 1e-3,
                    1e-3,
                    &split,
                    &meas,
                    &Vector3::zeros(),
                    &mut cmd,
                )
                .unwrap();
            }
        });
        assert_eq!(n, 0);
    }
    assert!((&targets[0] - &targets[1]).amax() > 0.1, "two branches");
}
