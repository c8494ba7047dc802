//! Laws of the plants: energy conservation, Eq. (5.1) with contact, servo limits.
#![allow(non_snake_case)]

use mm_core::na::{DVector, Matrix3, Vector3};
use mm_core::{ActuatorCommand, CommandKind, Dynamics, MmError};
use mm_dynamics::PlanarDynamics;
use mm_kinematics::planar::PlanarModel;
use mm_kinematics::PlanarInertials;
use mm_sim::environment::{Environment, Wall};
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant, ServoParams, ServoPlant};

fn planar(g: f64) -> (PlanarModel, PlanarDynamics) {
    let m = PlanarModel::default();
    (
        m,
        PlanarDynamics::new(m, PlanarInertials::default(), g).unwrap(),
    )
}

fn energy(d: &PlanarDynamics, q: &DVector<f64>, v: &DVector<f64>) -> f64 {
    let q3 = Vector3::new(q[0], q[1], q[2]);
    let v3 = Vector3::new(v[0], v[1], v[2]);
    d.kinetic_energy3(&q3, &v3) + d.potential_energy3(&q3)
}

/// Runs the unforced plant for `t_end` s and returns the largest relative energy error.
fn energy_drift(g: f64, method: Method, physics_dt: f64, t_end: f64) -> f64 {
    let (m, d) = planar(g);
    let q0 = [0.4, 1.1, 0.5];
    let mut plant =
        DynamicPlant::new(m, d, Environment::default(), method, physics_dt, &q0).unwrap();
    plant.set_state(&q0, &[1.0, -1.5, 0.3]).unwrap();
    let e0 = energy(&d, &plant.state().q, &plant.state().v);
    let tau = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let dt = 0.01;
    let mut worst: f64 = 0.0;
    for k in 0..(t_end / dt) as usize {
        plant.step(k as f64 * dt, dt, &tau).unwrap();
        let e = energy(&d, &plant.state().q, &plant.state().v);
        worst = worst.max((e - e0).abs() / e0.abs());
    }
    worst
}

#[test]
fn unforced_plant_conserves_kinetic_energy_without_gravity() {
    // RK4 at 1 ms over 10 s of tumbling arm motion: measured relative drift 3.4e-12;
    // bound 1e-10.
    let drift = energy_drift(0.0, Method::Rk4, 1e-3, 10.0);
    assert!(drift < 1e-10, "relative energy drift {drift:e}");
    // Semi-implicit Euler is symplectic: bounded, O(h) error; at 0.1 ms measured 1.6e-4,
    // bound 1e-3.
    let drift_euler = energy_drift(0.0, Method::SemiImplicitEuler, 1e-4, 10.0);
    assert!(drift_euler < 1e-3, "relative energy drift {drift_euler:e}");
}

#[test]
fn unforced_plant_conserves_total_energy_with_gravity() {
    // RK4 at 1 ms over 5 s of swinging under gravity: measured 1.7e-9; bound 1e-8.
    let drift = energy_drift(9.81, Method::Rk4, 1e-3, 5.0);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn kinetic_energy_method_equals_the_closed_form() {
    let (m, d) = planar(0.0);
    let mut plant = DynamicPlant::new(
        m,
        d,
        Environment::default(),
        Method::Rk4,
        1e-3,
        &[0.2, 0.3, 1.0],
    )
    .unwrap();
    plant
        .set_state(&[0.2, 0.3, 1.0], &[0.5, -0.2, 0.7])
        .unwrap();
    let e = d.kinetic_energy3(&Vector3::new(0.2, 0.3, 1.0), &Vector3::new(0.5, -0.2, 0.7));
    assert!((plant.kinetic_energy().unwrap() - e).abs() < 1e-12 * e);
}

#[test]
fn horizontal_momentum_is_conserved_when_nothing_pushes_along_x() {
    // Without gravity and walls nothing acts along x_W: the x-momentum (M v)[x_b] is constant.
    let (m, d) = planar(0.0);
    let q0 = [0.4, 1.1, 0.5];
    let mut plant =
        DynamicPlant::new(m, d, Environment::default(), Method::Rk4, 1e-3, &q0).unwrap();
    plant.set_state(&q0, &[1.0, -1.5, 0.3]).unwrap();
    let px = |q: &DVector<f64>, v: &DVector<f64>| {
        let mm = d.mass_matrix3(&Vector3::new(q[0], q[1], q[2]));
        (mm * Vector3::new(v[0], v[1], v[2]))[2]
    };
    let p0 = px(&plant.state().q, &plant.state().v);
    let tau = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    for k in 0..500 {
        plant.step(k as f64 * 0.01, 0.01, &tau).unwrap();
    }
    let p1 = px(&plant.state().q, &plant.state().v);
    assert!((p1 - p0).abs() < 1e-8 * (1.0 + p0.abs()), "{p0} → {p1}");
}

/// Closed-form acceleration of Eq. (5.1) with nalgebra's 3×3 inverse (test oracle).
fn expected_qdd(
    d: &PlanarDynamics,
    m: &PlanarModel,
    q: [f64; 3],
    v: [f64; 3],
    tau: Vector3<f64>,
    f: Vector3<f64>,
) -> Vector3<f64> {
    let q3 = Vector3::from(q);
    let v3 = Vector3::from(v);
    let mm: Matrix3<f64> = d.mass_matrix3(&q3);
    let c = d.coriolis3(&q3, &v3);
    let g = d.gravity3(&q3);
    let j = m.jacobian_xy(&q).unwrap();
    let jt_f = j.transpose() * f.xy();
    mm.try_inverse().unwrap() * (tau - c - g - jt_f)
}

#[test]
fn plant_acceleration_follows_eq_5_1_including_the_wall_reaction() {
    let (m, d) = planar(9.81);
    let q = [0.3, 0.9, 1.0];
    let p_WE = m.fk(&q).unwrap();
    // A wall 2 cm behind the end-effector along x: the EE pushes it with 20 N along +x.
    let wall = Wall::axis_aligned(0, p_WE.x - 0.02, true).unwrap();
    let mut plant =
        DynamicPlant::new(m, d, Environment::new(vec![wall]), Method::Rk4, 1e-5, &q).unwrap();
    let c = plant.contact();
    assert_eq!(c.active, 1);
    assert!((c.f_WE - Vector3::new(20.0, 0.0, 0.0)).norm() < 1e-9);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    cmd.tau.copy_from_slice(&[5.0, -3.0, 2.0]);
    let h = 1e-5;
    plant.step(0.0, h, &cmd).unwrap();
    let a_expected = expected_qdd(&d, &m, q, [0.0; 3], Vector3::new(5.0, -3.0, 2.0), c.f_WE);
    for i in 0..3 {
        let a = plant.state().v[i] / h;
        assert!(
            (a - a_expected[i]).abs() < 1e-4 * (1.0 + a_expected[i].abs()),
            "joint {i}: {a} vs {}",
            a_expected[i]
        );
    }
}

#[test]
fn gravity_compensated_arm_is_pushed_out_of_the_wall() {
    let (m, d) = planar(9.81);
    let q = [0.3, 0.9, 1.0];
    let p_WE = m.fk(&q).unwrap();
    let wall = Wall::axis_aligned(0, p_WE.x - 0.01, true).unwrap();
    let mut plant =
        DynamicPlant::new(m, d, Environment::new(vec![wall]), Method::Rk4, 1e-3, &q).unwrap();
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    let mut g = DVector::zeros(3);
    let mut dd = d;
    dd.gravity(&q, &mut g).unwrap();
    cmd.tau.copy_from(&g);
    plant.step(0.0, 0.01, &cmd).unwrap();
    let (p, v) = plant.ee();
    assert!(v.x < 0.0, "EE velocity {v:?}");
    assert!(p.x < p_WE.x);
}

#[test]
fn dynamic_plant_rejects_bad_commands_and_states() {
    let (m, d) = planar(9.81);
    let mut plant = DynamicPlant::new(
        m,
        d,
        Environment::default(),
        Method::Rk4,
        1e-3,
        &[0.1, 0.2, 0.0],
    )
    .unwrap();
    let pos = ActuatorCommand::zeros(CommandKind::Position, 3, 3);
    assert!(matches!(
        plant.step(0.0, 0.01, &pos),
        Err(MmError::Unsupported(_))
    ));
    let mut nan = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    nan.tau[1] = f64::NAN;
    assert!(matches!(
        plant.step(0.0, 0.01, &nan),
        Err(MmError::NonFinite { .. })
    ));
    let short = ActuatorCommand::zeros(CommandKind::Torque, 3, 2);
    assert!(plant.step(0.0, 0.01, &short).is_err());
    assert!(plant.set_state(&[0.0, 0.0], &[0.0, 0.0, 0.0]).is_err());
    let ok = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    assert!(plant.step(0.0, 0.0, &ok).is_err());
    let (m, d) = planar(9.81);
    assert!(DynamicPlant::new(m, d, Environment::default(), Method::Rk4, 0.0, &[0.0; 3]).is_err());
}

fn servo(params: ServoParams) -> ServoPlant<PlanarModel> {
    ServoPlant::new(
        PlanarModel::default(),
        Environment::default(),
        params,
        1e-3,
        &[0.5, 1.0, 0.0],
    )
    .unwrap()
}

#[test]
fn ideal_servo_integrates_the_commanded_velocity_exactly() {
    let mut p = servo(ServoParams::ideal(3));
    let mut cmd = ActuatorCommand::zeros(CommandKind::Position, 3, 3);
    cmd.v.copy_from_slice(&[0.1, -0.2, 0.5]);
    for k in 0..100 {
        p.step(k as f64 * 0.01, 0.01, &cmd).unwrap();
    }
    let q = &p.state().q;
    assert!(
        (q[0] - 0.6).abs() < 1e-12 && (q[1] - 0.8).abs() < 1e-12 && (q[2] - 0.5).abs() < 1e-12,
        "{q:?}"
    );
}

#[test]
fn servo_lag_reaches_63_percent_after_one_time_constant() {
    let mut params = ServoParams::ideal(3);
    params.time_constant = mm_core::na::DVector::from_element(3, 0.1);
    let mut p = servo(params);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Position, 3, 3);
    cmd.v.copy_from_slice(&[0.0, 0.0, 1.0]);
    for k in 0..10 {
        p.step(k as f64 * 0.01, 0.01, &cmd).unwrap();
    }
    let v = p.state().v[2];
    assert!((v - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "v after T: {v}");
}

#[test]
fn servo_respects_velocity_and_acceleration_limits_and_reaches_its_target() {
    let mut params = ServoParams::ideal(3);
    params.v_max = DVector::from_vec(vec![0.5, 0.5, 1.1]);
    params.a_max = DVector::from_vec(vec![2.0, 2.0, 2.5]);
    params.time_constant = mm_core::na::DVector::from_element(3, 0.02);
    params.position_gain = mm_core::na::DVector::from_element(3, 5.0);
    let mut p = servo(params);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Position, 3, 3);
    cmd.q.copy_from_slice(&[1.5, 0.0, 3.0]);
    let mut v_prev = p.state().v.clone();
    for k in 0..1000 {
        p.step(k as f64 * 0.01, 0.01, &cmd).unwrap();
        let v = &p.state().v;
        for i in 0..3 {
            assert!(v[i].abs() <= [0.5, 0.5, 1.1][i] + 1e-12);
            assert!((v[i] - v_prev[i]).abs() <= [2.0, 2.0, 2.5][i] * 0.01 + 1e-12);
        }
        v_prev.copy_from(v);
    }
    let q = &p.state().q;
    assert!(
        (q[0] - 1.5).abs() < 1e-6 && q[1].abs() < 1e-6 && (q[2] - 3.0).abs() < 1e-6,
        "{q:?}"
    );
}

#[test]
fn servo_plant_rejects_torques_and_bad_limits() {
    let mut p = servo(ServoParams::ideal(3));
    let tau = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    assert!(matches!(
        p.step(0.0, 0.01, &tau),
        Err(MmError::Unsupported(_))
    ));
    let mut bad = ServoParams::ideal(3);
    bad.v_max[0] = 0.0;
    assert!(ServoPlant::new(
        PlanarModel::default(),
        Environment::default(),
        bad,
        1e-3,
        &[0.0; 3]
    )
    .is_err());
    let mut bad = ServoParams::ideal(3);
    bad.time_constant = mm_core::na::DVector::from_element(3, -1.0);
    assert!(ServoPlant::new(
        PlanarModel::default(),
        Environment::default(),
        bad,
        1e-3,
        &[0.0; 3]
    )
    .is_err());
    assert!(ServoPlant::new(
        PlanarModel::default(),
        Environment::default(),
        ServoParams::ideal(2),
        1e-3,
        &[0.0; 3]
    )
    .is_err());
}
