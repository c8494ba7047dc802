//! Bring your own ρ-level objective: a user-written QP term that pulls the mobile base
//! towards a home position (e.g. a charging dock), combined with the thesis' base-motion
//! term (Eq. 4.2) and the manipulability measure (Eq. 4.3) in the planar QP resolver, run in
//! the thesis' pipeline with the inverse-dynamics motion controller.
//!
//! `cargo run --example custom_rho_objective`

use mm_core::motion::{IdGains, InverseDynamicsController};
use mm_core::na::{Matrix2, Vector2, Vector3};
use mm_core::{Controller, MmError, NoForceControl, TaskReference};
use mm_dynamics::planar::PlanarDynamics;
use mm_examples::run_planar;
use mm_kinematics::{PlanarModel, PlanarRhoMap, RhoLimits};
use mm_redundancy::{
    Band, BaseMotion, BaseReference, ManipulabilityMeasure, PlanarQpResolver, RhoGeometry,
    RhoModel, RhoObjective, RhoQpContext,
};
use mm_sim::environment::Environment;

/// `weight (x_b − x_home)²` (1/m²): the base prefers `x_home` (m, in W). With the planar
/// split `x_b = x_ee − d − ρ` (Eq. 3.5) this is a target on ρ: `ρ_t = x_ee − d − x_home`.
#[derive(Debug)]
struct HomeBase {
    weight: f64,
    x_home: f64,
}

impl RhoObjective for HomeBase {
    fn validate(&self, model: RhoModel) -> Result<(), MmError> {
        mm_core::validate::check_non_negative("weight", self.weight)?;
        mm_core::validate::check_finite("x_home", &[self.x_home])?;
        if model != RhoModel::Planar {
            return Err(MmError::Unsupported(
                "HomeBase is written for the planar model",
            ));
        }
        Ok(())
    }
    fn add_terms(
        &self,
        ctx: &RhoQpContext<'_>,
        h: &mut Matrix2<f64>,
        c: &mut Vector2<f64>,
    ) -> Result<(), MmError> {
        let RhoGeometry::Planar(map) = ctx.geometry else {
            return Err(MmError::Unsupported(
                "HomeBase is written for the planar model",
            ));
        };
        let target = ctx.p_ee.x - map.model().d() - self.x_home;
        ctx.add_rho1_target(self.weight, target, h, c);
        Ok(())
    }
}

fn main() -> Result<(), MmError> {
    let model = PlanarModel::default();
    let map = PlanarRhoMap::new(model, RhoLimits::thesis_planar())?;
    let x_home = 1.0;
    let resolver = PlanarQpResolver::new(
        map,
        BaseReference::LastPlanned,
        Band::WorkspaceLimits,
        vec![
            Box::new(BaseMotion { weight: 1.0 }),
            Box::new(ManipulabilityMeasure { weight: 0.05 }),
            Box::new(HomeBase {
                weight: 0.5,
                x_home,
            }),
        ],
        &[],
    )?;
    let motion =
        InverseDynamicsController::new(model, PlanarDynamics::default(), IdGains::default(), 1e-3)?;
    let mut ctrl = Controller::new(
        resolver,
        NoForceControl,
        NoForceControl,
        NoForceControl,
        motion,
    );
    // A horizontal line at 0.5 m/s from x = 6 m to x = 8.5 m, then at rest.
    let line = |t: f64| {
        let s = t.min(5.0);
        TaskReference {
            p: Vector3::new(6.0 + 0.5 * s, 2.0, 0.0),
            v: Vector3::new(if t < 5.0 { 0.5 } else { 0.0 }, 0.0, 0.0),
            a: Vector3::zeros(),
        }
    };
    let stats = run_planar(&mut ctrl, Environment::new(vec![]), line, 8.0, 0.01)?;
    println!(
        "home-base objective: EE RMS error {:.3e} m; final ρ {:.3} m; base at x_b = {:.3} m \
         (home {x_home} m)",
        stats.ee_rms_error, stats.final_rho, stats.final_base_x
    );
    Ok(())
}
