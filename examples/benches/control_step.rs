//! One full controller update (resolution, contact observer, force law, composition,
//! task-space inverse dynamics) on the planar, spatial and 9-DoF models, beside one RNEA +
//! one CRBA on the 9-DoF model (the yardstick of the pipeline's performance target).
//!
//! `cargo bench -p mm-examples --bench control_step`

use criterion::{criterion_group, criterion_main, Criterion};
use mm_core::na::Vector3;
use mm_core::{
    CommandKind, Composer, ContactObserver, Controller, ControllerInput, ControllerOutput,
    ForceLaw, Measurement, MotionController, RedundancyResolver, Reference, TaskReference,
};
use mm_examples::{thesis_9dof_controller, thesis_planar_controller, thesis_spatial_controller};
use std::hint::black_box;

fn bench_update<R, O, F, C, M>(
    c: &mut Criterion,
    name: &str,
    ctrl: &mut Controller<R, O, F, C, M>,
    q: &[f64],
    target: Vector3<f64>,
) where
    R: RedundancyResolver,
    O: ContactObserver,
    F: ForceLaw,
    C: Composer,
    M: MotionController,
{
    let n = q.len();
    let mut meas = Measurement::zeros(n, n);
    meas.joints.q.copy_from_slice(q);
    meas.joints.v.fill(0.1);
    meas.force = Vector3::new(2.0, 0.0, 0.0);
    let reference = Reference::EndEffector(TaskReference {
        p: target,
        v: Vector3::new(0.1, 0.0, 0.0),
        a: Vector3::zeros(),
    });
    let mut out = ControllerOutput::new(CommandKind::Torque, n, n);
    let mut t = 0.0;
    c.bench_function(name, |b| {
        b.iter(|| {
            t += 0.001;
            let input = ControllerInput {
                reference: &reference,
                measurement: &meas,
            };
            ctrl.update(t, 0.001, black_box(&input), &mut out).unwrap();
        })
    });
    black_box(&out);
}

fn control_step(c: &mut Criterion) {
    let mut planar =
        thesis_planar_controller(Vector3::new(10.0, 0.0, 0.0), 0.001, 0.01, 0.01).unwrap();
    bench_update(
        c,
        "control_step/planar3",
        &mut planar,
        &[0.5, 1.2, 3.0],
        Vector3::new(8.0, 2.0, 0.0),
    );
    let mut spatial = thesis_spatial_controller(Vector3::new(10.0, 0.0, 0.0)).unwrap();
    bench_update(
        c,
        "control_step/spatial6",
        &mut spatial,
        &[0.0, 0.3, 0.8, 0.5, 0.2, 0.0],
        Vector3::new(1.6, 0.3, 1.0),
    );
    let mut nine = thesis_9dof_controller(Vector3::new(10.0, 0.0, 0.0)).unwrap();
    let q9 = [0.3, 0.0, 0.0, 0.0, -1.0, 1.4, -1.9, -1.57, 0.0];
    bench_update(
        c,
        "control_step/ridgeback_ur10",
        &mut nine,
        &q9,
        Vector3::new(1.6, 0.3, 1.0),
    );

    // Yardstick: one RNEA + one CRBA on the same 9-DoF model.
    let model = mm_kinematics::robots::ridgeback_ur10();
    let mut data = mm_dynamics::DynamicsData::new(&model);
    let v = [0.1; 9];
    let a = [0.2; 9];
    c.bench_function("yardstick/ridgeback_ur10/rnea+crba", |b| {
        b.iter(|| {
            mm_dynamics::rnea(&model, &mut data, black_box(&q9), &v, &a).unwrap();
            mm_dynamics::crba(&model, &mut data, black_box(&q9)).unwrap();
        })
    });
}

criterion_group!(benches, control_step);
criterion_main!(benches);
