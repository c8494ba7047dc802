//! Every per-step call of the simulator's building blocks allocates nothing after
//! construction (counting global allocator, per thread).

use mm_core::na::Vector3;
use mm_core::testing::count_allocations;
use mm_core::{ActuatorCommand, CommandKind};
use mm_dynamics::PlanarDynamics;
use mm_kinematics::planar::PlanarModel;
use mm_sim::environment::{Environment, Wall};
use mm_sim::integrator::Method;
use mm_sim::plant::{DynamicPlant, Plant, ServoParams, ServoPlant};
use mm_sim::sensor::{ForceSensor, ForceSensorParams};
use mm_sim::trajectory::{letters, Curve, Periodic, PhaseTiming, Trajectory};

#[global_allocator]
static ALLOC: mm_core::testing::CountingAlloc = mm_core::testing::CountingAlloc;

fn walls() -> Environment {
    Environment::new(vec![
        Wall::axis_aligned(0, 10.75, true).unwrap(),
        Wall::axis_aligned(1, 0.75, false).unwrap(),
    ])
}

#[test]
fn dynamic_plant_step_allocates_nothing() {
    for method in [Method::Rk4, Method::SemiImplicitEuler] {
        let mut plant = DynamicPlant::new(
            PlanarModel::default(),
            PlanarDynamics::default(),
            walls(),
            method,
            1e-3,
            &[0.3, 0.9, 5.0],
        )
        .unwrap();
        let mut cmd = ActuatorCommand::zeros(CommandKind::Torque, 3, 3);
        cmd.tau[0] = 100.0;
        plant.step(0.0, 0.01, &cmd).unwrap();
        let n = count_allocations(|| {
            for k in 1..20 {
                plant.step(k as f64 * 0.01, 0.01, &cmd).unwrap();
            }
            plant.contact()
        });
        assert_eq!(n, 0, "{method:?}");
    }
}

#[test]
fn servo_plant_step_allocates_nothing() {
    let mut params = ServoParams::ideal(3);
    params.time_constant = mm_core::na::DVector::from_element(3, 0.02);
    params.position_gain = mm_core::na::DVector::from_element(3, 2.0);
    let mut plant = ServoPlant::new(
        PlanarModel::default(),
        walls(),
        params,
        1e-3,
        &[0.3, 0.9, 5.0],
    )
    .unwrap();
    let mut cmd = ActuatorCommand::zeros(CommandKind::Position, 3, 3);
    cmd.q.copy_from_slice(&[0.5, 1.0, 5.5]);
    plant.step(0.0, 0.01, &cmd).unwrap();
    let n = count_allocations(|| {
        for k in 1..20 {
            plant.step(k as f64 * 0.01, 0.01, &cmd).unwrap();
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn sensor_environment_and_trajectories_allocate_nothing() {
    let p = ForceSensorParams {
        noise_std: 0.1,
        bias: Vector3::new(0.2, 0.0, 0.0),
        drift_rate: 0.5,
        drift_bound: 1.0,
        rate_hz: Some(50.0),
        delay_s: 0.05,
    };
    let mut sensor = ForceSensor::new(p, 0.01, 7).unwrap();
    sensor.measure(0.0, &Vector3::zeros()).unwrap();
    let env = walls();
    let dsl = letters::dsl(
        Vector3::new(6.0, 1.0, 0.0),
        Vector3::x(),
        Vector3::y(),
        2.0,
        0.5,
    )
    .unwrap();
    let ellipse = Periodic::new(
        Curve::FlattenedEllipse {
            center: Vector3::new(10.0, 1.5, 0.0),
            a: 1.0,
            b: 1.0,
            flatness: 3.0,
            e1: Vector3::x(),
            e2: Vector3::y(),
        },
        PhaseTiming {
            phi0: 0.0,
            omega: 0.5,
            ramp: 2.0,
        },
        None,
    )
    .unwrap();
    dsl.sample(0.0).unwrap();
    let n = count_allocations(|| {
        let mut acc = 0.0;
        for k in 1..200 {
            let t = k as f64 * 0.01;
            acc += sensor.measure(t, &Vector3::new(1.0, 2.0, 3.0)).unwrap().x;
            acc += env
                .contact(&Vector3::new(10.8, 0.7, 0.0), &Vector3::zeros())
                .f_WE
                .x;
            acc += dsl.sample(t * 10.0).unwrap().p.x + ellipse.sample(t).unwrap().a.y;
        }
        acc
    });
    assert_eq!(n, 0);
}

#[test]
fn latency_loop_allocates_nothing_per_step() {
    // The timed loop of `mm-sim bench --latency`: 100 and 400 steps (plus the warm-up)
    // make the same number of allocations (all of them at construction).
    for model in mm_sim::latency::LATENCY_MODELS {
        let short = count_allocations(|| mm_sim::latency::latency(model, 100).unwrap());
        let long = count_allocations(|| mm_sim::latency::latency(model, 400).unwrap());
        assert_eq!(short, long, "{model}: {short} vs {long} allocations");
    }
}

#[test]
fn frame_export_update_allocates_nothing() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for name in [
        "fig5_13_wall_block",
        "e1_smooth",
        "ridgeback_ur10_wall_dynamic",
    ] {
        let loaded = mm_sim::scenario::load(&dir.join(format!("{name}.toml"))).unwrap();
        let s = &loaded.scenario;
        let planar = s.model == mm_sim::scenario::ModelName::Planar3;
        let limits = s.controller.resolver.declared().rho_limits(planar).unwrap();
        let model =
            mm_sim::blocks::ModelCtx::build(s, &loaded.file(), loaded.dir(), limits, 9.81).unwrap();
        let mut f = mm_sim::output::frames::FrameExport::new(&model);
        let mut q = s.initial.q.clone();
        f.update(&q).unwrap();
        let n = count_allocations(|| {
            for k in 0..20 {
                q[0] += 0.01 * k as f64;
                f.update(&q).unwrap();
            }
            f.ee()
        });
        assert_eq!(n, 0, "{name}");
    }
}
