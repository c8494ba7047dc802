//! Bring your own force law: a proportional law with a dead band (ignores force errors
//! smaller than the sensor's noise), plugged into the thesis' planar pipeline in place of
//! the PI law, pushing against a wall.
//!
//! `cargo run --example custom_force_law`

use mm_core::motion::{IdGains, InverseDynamicsController};
use mm_core::na::Vector3;
use mm_core::{Controller, ForceLaw, MmError, TaskReference};
use mm_dynamics::planar::PlanarDynamics;
use mm_examples::run_planar;
use mm_force::{ArmGeometry, ParallelComposition, ThresholdObserver, ThresholdObserverParams};
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits};
use mm_redundancy::{Band, BaseReference, PlanarAnalyticResolver};
use mm_sim::environment::{Environment, Wall};

/// `ṗ_f = k (Δf − clamp(Δf, −b, b))` per axis: integrates only force errors beyond `b` N.
#[derive(Debug, Default)]
struct DeadbandIntegral {
    k: f64,
    band: f64,
    p_f: Vector3<f64>,
}

impl ForceLaw for DeadbandIntegral {
    fn update(
        &mut self,
        dt: f64,
        f_d: &Vector3<f64>,
        f: &Vector3<f64>,
        p_f: &mut Vector3<f64>,
    ) -> Result<(), MmError> {
        mm_core::validate::check_finite("f", f.as_slice())?;
        for i in 0..3 {
            let df = f_d[i] - f[i];
            self.p_f[i] += self.k * (df - df.clamp(-self.band, self.band)) * dt;
        }
        *p_f = self.p_f;
        Ok(())
    }
    fn reset(&mut self) {
        self.p_f = Vector3::zeros();
    }
}

fn main() -> Result<(), MmError> {
    let model = PlanarModel::default();
    let map = PlanarRhoMap::new(model, RhoLimits::thesis_planar())?;
    let resolver =
        PlanarAnalyticResolver::new(map, BaseReference::LastPlanned, Band::Manipulability);
    let observer = ThresholdObserver::new(ThresholdObserverParams {
        f_desired: Vector3::new(10.0, 0.0, 0.0),
        threshold: Vector3::repeat(0.5),
    })?;
    let law = DeadbandIntegral {
        k: 0.002,
        band: 0.2,
        ..Default::default()
    };
    let composer = ParallelComposition::new(ArmGeometry::Planar(map))?;
    let motion =
        InverseDynamicsController::new(model, PlanarDynamics::default(), IdGains::default(), 1e-3)?;
    let mut ctrl = Controller::new(resolver, observer, law, composer, motion);
    let wall = Wall::axis_aligned(0, 8.3, true)?;
    let still = |_t: f64| TaskReference::at_rest(Vector3::new(8.35, 2.0, 0.0));
    let stats = run_planar(&mut ctrl, Environment::new(vec![wall]), still, 30.0, 0.01)?;
    println!(
        "dead-band law: final contact force {:.3} N (target 10 N ± 0.2 N dead band)",
        stats.final_force
    );
    Ok(())
}
