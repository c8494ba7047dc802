//! Bring your own redundancy resolver: a user-written block that keeps the arm at a fixed
//! reach and lets the base do all horizontal motion, plugged into the same pipeline as the
//! thesis' resolver, with the thesis' force and motion blocks.
//!
//! `cargo run --example custom_resolver`

use mm_core::motion::{IdGains, InverseDynamicsController};
use mm_core::na::Vector3;
use mm_core::{
    Controller, Measurement, MmError, NoForceControl, RedundancyResolver, Reference, Split,
    TaskReference,
};
use mm_dynamics::planar::PlanarDynamics;
use mm_examples::run_planar;
use mm_kinematics::PlanarModel;
use mm_sim::environment::Environment;

/// Keeps the planar arm's horizontal reach at `rho` (m): `x_b = x_WE − ρ − d` (Eq. 3.5).
#[derive(Debug)]
struct FixedReach {
    rho: f64,
    model: PlanarModel,
}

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
            return Err(MmError::Unsupported(
                "FixedReach needs an end-effector reference",
            ));
        };
        let (d, h) = (self.model.d(), self.model.h());
        split.arm = TaskReference {
            p: Vector3::new(self.rho, r.p.y - h, 0.0),
            v: Vector3::new(0.0, r.v.y, 0.0),
            a: Vector3::new(0.0, r.a.y, 0.0),
        };
        split.base = TaskReference {
            p: Vector3::new(r.p.x - self.rho - d, 0.0, 0.0),
            v: Vector3::new(r.v.x, 0.0, 0.0),
            a: Vector3::new(r.a.x, 0.0, 0.0),
        };
        split.rho.value = [self.rho, 0.0, 0.0];
        Ok(())
    }
    fn reset(&mut self) {}
}

fn main() -> Result<(), MmError> {
    let model = PlanarModel::default();
    let motion =
        InverseDynamicsController::new(model, PlanarDynamics::default(), IdGains::default(), 1e-3)?;
    let resolver = FixedReach { rho: 4.0, model };
    let mut ctrl = Controller::new(
        resolver,
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    // A horizontal line at 1 m/s: the base carries the arm along.
    let line = |t: f64| TaskReference {
        p: Vector3::new(6.0 + t, 2.0, 0.0),
        v: Vector3::new(1.0, 0.0, 0.0),
        a: Vector3::zeros(),
    };
    let stats = run_planar(&mut ctrl, Environment::new(vec![]), line, 5.0, 0.01)?;
    println!("fixed-reach resolver: EE RMS error {:.3e} m; ρ stayed at {:.3} m; base moved to x_b = {:.3} m", stats.ee_rms_error, stats.final_rho, stats.final_base_x);
    Ok(())
}
