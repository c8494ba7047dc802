//! The user force law inside the thesis pipeline (Fig. 4.6): mm-force's threshold
//! observer (Eq. 4.11) and pre-resolution composer, with a resolver and a motion
//! controller written here as test doubles.

use mm_downstream_force_law::IntegralForceLaw;
use mm_force::mm_core::{
    ActuatorCommand, CommandKind, Controller, ControllerInput, ControllerOutput, Measurement,
    MotionController, RedundancyResolver,
};
use mm_force::prelude::*;

/// Planar split with a fixed reach ρ: arm target (ρ, y), base x_b = x − ρ.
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
        split.arm = TaskReference::at_rest(Vector3::new(self.0, r.p.y, 0.0));
        split.base = TaskReference::at_rest(Vector3::new(r.p.x - self.0, 0.0, 0.0));
        Ok(())
    }
    fn reset(&mut self) {}
}

/// An ideal position servo: commands q = (arm x, arm y, base x) of the split it receives.
#[derive(Debug)]
struct EchoMotion;

impl MotionController for EchoMotion {
    fn update(
        &mut self,
        _t: f64,
        _dt: f64,
        split: &Split,
        _m: &Measurement,
        _f: &Vector3<f64>,
        command: &mut ActuatorCommand,
    ) -> Result<(), MmError> {
        command.kind = CommandKind::Position;
        command.q[0] = split.arm.p.x;
        command.q[1] = split.arm.p.y;
        command.q[2] = split.base.p.x;
        Ok(())
    }
    fn reset(&mut self) {}
}

const WALL_X: f64 = 2.0;
const K_WALL: f64 = 1000.0;
const F_D: f64 = 10.0;

fn controller(
) -> Controller<FixedReach, ThresholdObserver, IntegralForceLaw, PreResolutionComposer, EchoMotion>
{
    let observer = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::new(F_D, 0.0, 0.0),
        threshold: Vector3::repeat(0.5),
    })
    .unwrap();
    Controller::new(
        FixedReach(0.5),
        observer,
        IntegralForceLaw::new(0.02, 0.05).unwrap(),
        PreResolutionComposer::new().unwrap(),
        EchoMotion,
    )
}

#[test]
fn user_force_law_offset_reaches_the_split_and_regulates_the_force() {
    let mut ctrl = controller();
    // The reference penetrates the wall by 4 mm: 4 N measured at the start, F_D asked.
    let reference = Reference::EndEffector(TaskReference::at_rest(Vector3::new(
        WALL_X + 0.004,
        1.0,
        0.0,
    )));
    let mut meas = Measurement::zeros(3, 3);
    meas.force = Vector3::new(4.0, 0.0, 0.0);
    let mut out = ControllerOutput::new(CommandKind::Position, 3, 3);
    let dt = 0.01;
    ctrl.update(
        0.0,
        dt,
        &ControllerInput {
            reference: &reference,
            measurement: &meas,
        },
        &mut out,
    )
    .unwrap();
    // The law: p_f = K_I (f_d − f) dt on x only (y, z out of contact: f_d = f = 0).
    let p_f = 0.02 * (F_D - 4.0) * dt;
    assert!((out.p_f - Vector3::new(p_f, 0.0, 0.0)).norm() < 1e-15);
    assert_eq!(out.p_f, *ctrl.force_law.offset());
    // The composer shifted the reference, the resolver split the shifted target and the
    // motion controller tracked that split.
    let Reference::EndEffector(r) = out.reference else {
        panic!("end-effector reference expected");
    };
    assert!((r.p.x - (WALL_X + 0.004 + p_f)).abs() < 1e-15);
    assert!((out.split.base.p.x - (WALL_X + 0.004 + p_f - 0.5)).abs() < 1e-15);
    assert_eq!(out.command.q[2], out.split.base.p.x);

    // Closed loop against the wall: the EE is where the servo puts it.
    for k in 1..3000 {
        let ee_x = out.command.q[2] + out.command.q[0];
        meas.force.x = K_WALL * (ee_x - WALL_X).max(0.0);
        ctrl.update(
            k as f64 * dt,
            dt,
            &ControllerInput {
                reference: &reference,
                measurement: &meas,
            },
            &mut out,
        )
        .unwrap();
    }
    let ee_x = out.command.q[2] + out.command.q[0];
    let f = K_WALL * (ee_x - WALL_X).max(0.0);
    assert!((f - F_D).abs() < 1e-9, "force {f}");
    // The integral law settles where the wall gives f_d: p_f = f_d / k − 4 mm.
    assert!((out.p_f.x - (F_D / K_WALL - 0.004)).abs() < 1e-12);

    // Controller::reset reaches the user law.
    ctrl.reset();
    assert_eq!(*ctrl.force_law.offset(), Vector3::zeros());
}

#[test]
fn user_force_law_errors_propagate_through_the_pipeline() {
    assert!(IntegralForceLaw::new(-1.0, 0.05).is_err());
    let mut ctrl = controller();
    let reference = Reference::EndEffector(TaskReference::at_rest(Vector3::new(1.0, 1.0, 0.0)));
    let meas = Measurement::zeros(3, 3);
    let mut out = ControllerOutput::new(CommandKind::Position, 3, 3);
    let input = ControllerInput {
        reference: &reference,
        measurement: &meas,
    };
    assert!(matches!(
        ctrl.update(0.0, 0.0, &input, &mut out),
        Err(MmError::InvalidParameter { name: "dt", .. })
    ));
    // Boxed, as a scenario loader would hold it.
    let mut law: Box<dyn ForceLaw> = Box::new(IntegralForceLaw::new(0.02, 0.05).unwrap());
    let mut p_f = Vector3::zeros();
    assert!(law
        .update(
            0.01,
            &Vector3::new(f64::NAN, 0.0, 0.0),
            &Vector3::zeros(),
            &mut p_f
        )
        .is_err());
}
