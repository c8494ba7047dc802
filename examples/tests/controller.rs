//! Laws of the composed controller on the thesis' models (planar, spatial) and the 9-DoF
//! robot: the control law against a hand computation from the closed forms, exponential
//! convergence with a perfect model, block swaps, and zero allocations per update.
#![allow(non_snake_case)]

use mm_core::motion::{IdGains, InverseDynamicsController};
use mm_core::na::{DVector, Matrix2, Matrix3, Vector2, Vector3};
use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{
    ActuatorCommand, CommandKind, Controller, ControllerInput, ControllerOutput, Measurement,
    MotionController, NoForceControl, Reference, Split, TaskReference,
};
use mm_dynamics::planar::PlanarDynamics;
use mm_dynamics::TreeDynamics;
use mm_examples::thesis_planar_controller;
use mm_kinematics::{MobileTree, PlanarModel, RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::{Band, BaseReference, Bypass, HeadingPolicy, SpatialAnalyticResolver};
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn planar_control_law_equals_hand_computation_from_the_closed_forms() {
    // Thesis defaults: l1 = l2 = 3.5, m0 = 10, m1 = m2 = 5, c = l/2, I = m l²/12, g = 9.81.
    let (l1, l2, m0, m1, m2, g) = (3.5, 3.5, 10.0, 5.0, 5.0, 9.81);
    let (c1, c2) = (l1 / 2.0, l2 / 2.0);
    let (i1, i2) = (m1 * l1 * l1 / 12.0, m2 * l2 * l2 / 12.0);
    let (kp, kd) = (1200.0, 70.0);
    let q: [f64; 3] = [0.4, 1.1, 2.0];
    let v: [f64; 3] = [0.3, -0.2, 0.5];
    let f = Vector3::new(5.0, -2.0, 0.0);
    let split = Split {
        arm: TaskReference {
            p: Vector3::new(4.0, 2.5, 0.0),
            v: Vector3::new(0.1, 0.2, 0.0),
            a: Vector3::new(0.3, -0.1, 0.0),
        },
        base: TaskReference {
            p: Vector3::new(2.2, 0.0, 0.0),
            v: Vector3::new(0.4, 0.0, 0.0),
            a: Vector3::new(0.1, 0.0, 0.0),
        },
        ..Default::default()
    };

    // Hand computation: Eq. 3.1-3.3, 4.8, 2.11, 3.7-3.11 (errata), 4.2.
    let (s1, co1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let w1 = v[0];
    let w12 = v[0] + v[1];
    let p = Vector2::new(l1 * co1 + l2 * c12, l1 * s1 + l2 * s12);
    let J = Matrix2::new(
        -l1 * s1 - l2 * s12,
        -l2 * s12,
        l1 * co1 + l2 * c12,
        l2 * c12,
    );
    let Jdqd = Vector2::new(
        -l1 * co1 * w1 * w1 - l2 * c12 * w12 * w12,
        -l1 * s1 * w1 * w1 - l2 * s12 * w12 * w12,
    );
    let pd = J * Vector2::new(v[0], v[1]);
    let a_arm = split.arm.a.xy() + kp * (split.arm.p.xy() - p) + kd * (split.arm.v.xy() - pd);
    let alpha_arm = J.try_inverse().unwrap() * (a_arm - Jdqd);
    let alpha_b = split.base.a.x + kp * (split.base.p.x - q[2]) + kd * (split.base.v.x - v[2]);
    let alpha = Vector3::new(alpha_arm.x, alpha_arm.y, alpha_b);
    let cq2 = q[1].cos();
    let m11 = i1 + i2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cq2);
    let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * cq2);
    let m22 = i2 + m2 * c2 * c2;
    let m13 = -(m1 * c1 + m2 * l1) * s1 - m2 * c2 * s12;
    let m23 = -m2 * c2 * s12;
    let m33 = m0 + m1 + m2;
    let M = Matrix3::new(m11, m12, m13, m12, m22, m23, m13, m23, m33);
    let sq2 = q[1].sin();
    let C = Vector3::new(
        -m2 * l1 * c2 * sq2 * (2.0 * v[0] * v[1] + v[1] * v[1]),
        m2 * l1 * c2 * sq2 * v[0] * v[0],
        -(m1 * c1 + m2 * l1) * co1 * v[0] * v[0] - m2 * c2 * c12 * w12 * w12,
    );
    let G = Vector3::new(
        g * ((m1 * c1 + m2 * l1) * co1 + m2 * c2 * c12),
        g * m2 * c2 * c12,
        0.0,
    );
    let jtf = Vector3::new(
        J[(0, 0)] * f.x + J[(1, 0)] * f.y,
        J[(0, 1)] * f.x + J[(1, 1)] * f.y,
        f.x,
    );
    let tau = M * alpha + C + G + jtf;

    let mut ctrl = InverseDynamicsController::new(
        PlanarModel::default(),
        PlanarDynamics::default(),
        IdGains::default(),
        1e-3,
    )
    .unwrap();
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q.copy_from_slice(&q);
    meas.joints.v.copy_from_slice(&v);
    let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
    ctrl.update(0.0, 0.01, &split, &meas, &f, &mut cmd).unwrap();
    for i in 0..3 {
        assert!(
            (cmd.tau[i] - tau[i]).abs() <= 1e-9 * tau[i].abs().max(1.0),
            "tau[{i}] = {} vs hand {}",
            cmd.tau[i],
            tau[i]
        );
    }
}

/// Critically damped PD error `e(t) = (e0 + (ė0 + ω e0) t) e^{−ωt}`.
fn pd_error(e0: f64, de0: f64, w: f64, t: f64) -> f64 {
    (e0 + (de0 + w * e0) * t) * (-w * t).exp()
}

#[test]
fn bypassed_planar_loop_converges_with_the_pd_rates_per_task_row() {
    // Perfect model, no contact, separate arm and base targets (resolver bypass, §4.4):
    // each task row obeys ë + K_D ė + K_P e = 0.
    let w = 8.0;
    let gains = IdGains {
        arm_kp: w * w,
        arm_kd: 2.0 * w,
        base_kp: w * w,
        base_kd: 2.0 * w,
    };
    let model = PlanarModel::default();
    let motion =
        InverseDynamicsController::new(model, PlanarDynamics::default(), gains, 1e-3).unwrap();
    let mut ctrl = Controller::new(
        Bypass,
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    let arm = TaskReference::at_rest(Vector3::new(4.2, 2.0, 0.0));
    let base = TaskReference::at_rest(Vector3::new(1.0, 0.0, 0.0));
    let reference = Reference::Separate { arm, base };
    // Start off target: arm at (4.0, 2.3), base at 0.7.
    let qa = mm_kinematics::analytic_ik::two_link_ik(
        3.5,
        3.5,
        &Vector2::new(4.0, 2.3),
        mm_kinematics::Elbow::Up,
    )
    .unwrap();
    let q0 = [qa.x, qa.y, 0.7];
    let dt = 1e-3;
    let mut plant = DynamicPlant::new(
        model,
        PlanarDynamics::default(),
        Environment::new(vec![]),
        Method::Rk4,
        dt / 4.0,
        &q0,
    )
    .unwrap();
    let mut meas = Measurement::zeros(3, 3);
    let mut out = ControllerOutput::new(CommandKind::Torque, 3, 3);
    for k in 0..1500 {
        let t = k as f64 * dt;
        meas.joints.q.copy_from(&plant.state().q);
        meas.joints.v.copy_from(&plant.state().v);
        ctrl.update(
            t,
            dt,
            &ControllerInput {
                reference: &reference,
                measurement: &meas,
            },
            &mut out,
        )
        .unwrap();
        plant.step(t, dt, &out.command).unwrap();
        if k % 100 == 99 {
            let t1 = t + dt;
            let s = plant.state();
            let p_AE = model.arm_fk(s.q[0], s.q[1]).unwrap();
            let ex = arm.p.x - p_AE.x;
            let ey = arm.p.y - p_AE.y;
            let eb = base.p.x - s.q[2];
            // Sampled at 1 kHz the continuous-time law holds to ~1 % of the initial error.
            assert!(
                (ex - pd_error(0.2, 0.0, w, t1)).abs() < 2e-3,
                "t {t1}: ex {ex}"
            );
            assert!(
                (ey - pd_error(-0.3, 0.0, w, t1)).abs() < 3e-3,
                "t {t1}: ey {ey}"
            );
            assert!(
                (eb - pd_error(0.3, 0.0, w, t1)).abs() < 3e-3,
                "t {t1}: eb {eb}"
            );
        }
    }
    // The bypass: arm and base reached their own targets independently.
    let s = plant.state();
    assert!((s.q[2] - 1.0).abs() < 1e-3);
    assert!((model.arm_fk(s.q[0], s.q[1]).unwrap() - Vector2::new(4.2, 2.0)).norm() < 1e-3);
}

#[test]
fn swapping_the_force_blocks_changes_nothing_in_free_space() {
    // Without contact the thesis' observer reports f_d = 0, the PI law keeps p_f = 0 and the
    // composition is the identity: the commands equal those of pure motion control.
    let mut thesis =
        thesis_planar_controller(Vector3::new(10.0, 0.0, 0.0), 0.001, 0.01, 0.01).unwrap();
    let model = PlanarModel::default();
    let map = mm_kinematics::PlanarRhoMap::new(model, RhoLimits::thesis_planar()).unwrap();
    let motion =
        InverseDynamicsController::new(model, PlanarDynamics::default(), IdGains::default(), 1e-3)
            .unwrap();
    let resolver = mm_redundancy::PlanarAnalyticResolver::new(
        map,
        BaseReference::LastPlanned,
        Band::Manipulability,
    );
    let mut plain = Controller::new(
        resolver,
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q.copy_from_slice(&[0.5, 1.2, 3.0]);
    meas.joints.v.copy_from_slice(&[0.1, 0.0, -0.2]);
    meas.base_pose.x = 3.0;
    let mut o1 = ControllerOutput::new(CommandKind::Torque, 3, 3);
    let mut o2 = o1.clone();
    for k in 0..50 {
        let t = k as f64 * 0.01;
        let r = Reference::EndEffector(TaskReference::at_rest(Vector3::new(
            8.0 + 0.1 * t,
            2.0,
            0.0,
        )));
        let input = ControllerInput {
            reference: &r,
            measurement: &meas,
        };
        thesis.update(t, 0.01, &input, &mut o1).unwrap();
        plain.update(t, 0.01, &input, &mut o2).unwrap();
        assert_eq!(o1.split, o2.split);
        assert_eq!(o1.command.tau, o2.command.tau);
    }
}

#[test]
fn spatial_and_9dof_loops_converge_and_update_allocates_nothing() {
    // Spatial thesis model: SpatialModel kinematics + the spatial6 tree's dynamics in the
    // thesis order; the 9-DoF robot: MobileTree (arm frame in the spatial convention) +
    // TreeDynamics; both with the thesis' analytic resolver (θ fixed at 0).
    let map = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let resolver = || {
        SpatialAnalyticResolver::new(
            map,
            BaseReference::LastPlanned,
            HeadingPolicy::Fixed(0.0),
            Band::Manipulability,
        )
        .unwrap()
    };
    let target = Vector3::new(1.6, 0.3, 1.0);
    let reference = Reference::EndEffector(TaskReference::at_rest(target));
    let g = Vector3::new(0.0, 0.0, -9.81);

    // --- spatial 6-DoF
    let tree6 = mm_kinematics::tree::Model::from_urdf_str(
        mm_kinematics::spatial::SPATIAL6_URDF,
        "spatial6.urdf",
    )
    .unwrap();
    let dyn6 = || {
        TreeDynamics::new(tree6.clone(), g)
            .unwrap()
            .with_permutation(&[3, 4, 5, 0, 1, 2])
            .unwrap()
    };
    let motion =
        InverseDynamicsController::new(SpatialModel::default(), dyn6(), IdGains::default(), 1e-3)
            .unwrap();
    let mut ctrl = Controller::new(
        resolver(),
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    let q0 = map
        .q_of_rho(
            &Vector3::new(1.5, 0.2, 1.1),
            0.8,
            0.0,
            0.0,
            mm_kinematics::Elbow::Up,
        )
        .unwrap();
    let mut plant = DynamicPlant::new(
        SpatialModel::default(),
        dyn6(),
        Environment::new(vec![]),
        Method::Rk4,
        1e-3,
        &q0,
    )
    .unwrap();
    let err = closed_loop(&mut ctrl, &mut plant, &reference, target, 3.0);
    assert!(err < 1e-4, "spatial final EE error {err}");
    let n = count_update_allocations(&mut ctrl, &reference, 6);
    assert_eq!(n, 0, "spatial pipeline update allocations");

    // --- 9-DoF UR10 on a Ridgeback
    let model9 = mm_kinematics::robots::ridgeback_ur10();
    let motion = InverseDynamicsController::new(
        MobileTree::ridgeback_ur10_spatial_convention().unwrap(),
        TreeDynamics::new(model9.clone(), g).unwrap(),
        IdGains::default(),
        1e-3,
    )
    .unwrap();
    let mut ctrl = Controller::new(
        resolver(),
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    let q0 = [0.3, 0.0, 0.0, 0.0, -1.0, 1.4, -1.9, -1.57, 0.0];
    let kin9 = mm_kinematics::tree::TreeKinematics::with_ee_name(model9.clone(), "tool0").unwrap();
    let mut plant = DynamicPlant::new(
        kin9,
        TreeDynamics::new(model9, g).unwrap(),
        Environment::new(vec![]),
        Method::Rk4,
        1e-3,
        &q0,
    )
    .unwrap();
    let err = closed_loop(&mut ctrl, &mut plant, &reference, target, 3.0);
    assert!(err < 1e-4, "9-DoF final EE error {err}");
    let n = count_update_allocations(&mut ctrl, &reference, 9);
    assert_eq!(n, 0, "9-DoF pipeline update allocations");
}

type Ctrl<M> =
    Controller<SpatialAnalyticResolver, NoForceControl, NoForceControl, NoForceControl, M>;

fn measure(plant: &dyn Plant, meas: &mut Measurement, base_idx: [usize; 3]) {
    meas.joints.q.copy_from(&plant.state().q);
    meas.joints.v.copy_from(&plant.state().v);
    meas.base_pose = Vector3::new(
        plant.state().q[base_idx[0]],
        plant.state().q[base_idx[1]],
        plant.state().q[base_idx[2]],
    );
}

fn closed_loop<M: MotionController, P: Plant>(
    ctrl: &mut Ctrl<M>,
    plant: &mut P,
    reference: &Reference,
    target: Vector3<f64>,
    duration: f64,
) -> f64 {
    let n = plant.nv();
    let base_idx = if n == 6 { [3, 4, 5] } else { [0, 1, 2] };
    let mut meas = Measurement::zeros(n, n);
    let mut out = ControllerOutput::new(CommandKind::Torque, n, n);
    let dt = 0.01;
    for k in 0..(duration / dt) as usize {
        let t = k as f64 * dt;
        measure(plant, &mut meas, base_idx);
        if let Err(e) = ctrl.update(
            t,
            dt,
            &ControllerInput {
                reference,
                measurement: &meas,
            },
            &mut out,
        ) {
            panic!(
                "n = {n}, step {k}: {e}; q = {}, split = {:?}, tau = {}",
                meas.joints.q, out.split, out.command.tau
            );
        }
        plant.step(t, dt, &out.command).unwrap();
    }
    (plant.ee().0 - target).norm()
}

fn count_update_allocations<M: MotionController>(
    ctrl: &mut Ctrl<M>,
    reference: &Reference,
    n: usize,
) -> usize {
    let mut meas = Measurement::zeros(n, n);
    if n == 9 {
        meas.joints.q.copy_from(&DVector::from_row_slice(&[
            0.3, 0.0, 0.0, 0.0, -1.0, 1.4, -1.9, -1.57, 0.0,
        ]));
    } else {
        meas.joints
            .q
            .copy_from(&DVector::from_row_slice(&[0.0, 0.3, 0.8, 0.5, 0.2, 0.0]));
    }
    let mut out = ControllerOutput::new(CommandKind::Torque, n, n);
    let input = ControllerInput {
        reference,
        measurement: &meas,
    };
    ctrl.update(0.0, 0.01, &input, &mut out).unwrap();
    count_allocations(|| {
        for k in 1..50 {
            ctrl.update(k as f64 * 0.01, 0.01, &input, &mut out)
                .unwrap();
        }
    })
}

#[test]
fn thesis_planar_pipeline_with_force_blocks_allocates_nothing() {
    let mut ctrl =
        thesis_planar_controller(Vector3::new(10.0, 0.0, 0.0), 0.001, 0.01, 0.01).unwrap();
    let mut meas = Measurement::zeros(3, 3);
    meas.joints.q.copy_from_slice(&[0.5, 1.2, 3.0]);
    meas.force = Vector3::new(3.0, 0.0, 0.0); // in contact on x
    let r = Reference::EndEffector(TaskReference::at_rest(Vector3::new(8.0, 2.0, 0.0)));
    let input = ControllerInput {
        reference: &r,
        measurement: &meas,
    };
    let mut out = ControllerOutput::new(CommandKind::Torque, 3, 3);
    ctrl.update(0.0, 0.01, &input, &mut out).unwrap();
    let n = count_allocations(|| {
        for k in 1..100 {
            ctrl.update(k as f64 * 0.01, 0.01, &input, &mut out)
                .unwrap();
        }
    });
    assert_eq!(n, 0);
    assert!(
        out.p_f.x > 0.0,
        "the force law pushes towards the wall: p_f = {}",
        out.p_f
    );
}
