//! The closed loop: a scenario built into blocks, run step by step, recorded and summarised.
//!
//! ```text
//!  t_k = k · control_dt
//!  reference  = trajectory.sample(t_k)                      (p_WE, ṗ, p̈ in W)
//!  f_meas     = sensor.measure(t_k, f_true(plant state))    (noise, bias, drift, delay)
//!  command    = controller.update(t_k, reference, {q, v, base pose, f_meas})
//!               (observer → force law → composer → resolver → composer → motion)
//!  record row k (state at t_k, command, signals)
//!  plant.step(t_k, control_dt, command)                     (physics substeps)
//! ```
//! Building allocates (blocks, buffers, the trace for all steps); the loop itself does not
//! (the trace is preallocated).
#![allow(non_snake_case)]

use crate::environment::{Environment, Wall};
use crate::integrator::Method;
use crate::output::{Row, Trace};
use crate::plant::{DynamicPlant, Plant, ServoParams, ServoPlant};
use crate::scenario::{
    Axes, ComposerConfig, ForceLawConfig, IntegratorName, LoadedScenario, ModelName, MotionConfig,
    ObserverConfig, PlantConfig, ResolverConfig, RobotConfig, Scenario, ScenarioError,
    TrajectoryConfig,
};
use crate::sensor::{ForceSensor, ForceSensorParams};
use crate::trajectory::{
    csv::waypoints_from_csv, letters, Curve, Path, Periodic, PhaseTiming, Trajectory,
};
use mm_core::motion::{IdGains, IkLimits, InverseDynamicsController, InverseKinematicsController};
use mm_core::na::{DVector, Vector3};
use mm_core::{
    ArmTask, ArmTaskKind, BaseCoordinates, CommandKind, Composer, ContactObserver, Controller,
    ControllerInput, ControllerOutput, ForceLaw, Measurement, MmError, MotionController,
    RedundancyResolver, Reference, SplitKinematics,
};
use mm_dynamics::{PlanarDynamics, TreeDynamics};
use mm_force::{
    ArmGeometry, BiasEstimation, ContactDirection, LowPass, ParallelComposition, PiDecay,
    PiDecayParams, PreResolutionComposer, RobustObserver, RobustObserverParams, ThresholdObserver,
    ThresholdObserverParams,
};
use mm_kinematics::tree::Model as TreeModel;
use mm_kinematics::MobileTree;
use mm_kinematics::{
    PlanarInertials, PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap,
};
use mm_redundancy::{
    Band, BaseReference, HeadingPolicy, PlanarAnalyticResolver, PlanarSmoothHandover,
    SmoothHandover, SpatialAnalyticResolver,
};
use std::time::Instant;

/// The controller with boxed blocks, as built from a scenario.
pub type BoxedController = Controller<
    Box<dyn RedundancyResolver>,
    Box<dyn ContactObserver>,
    Box<dyn ForceLaw>,
    Box<dyn Composer>,
    Box<dyn MotionController>,
>;

/// Which model (for the redundancy parameter of the actual state).
#[derive(Debug, Clone)]
enum RhoOfState {
    Planar(PlanarRhoMap),
    Spatial(SpatialRhoMap),
    /// A URDF mobile manipulator: ρ1 = horizontal distance of the EE from the resolver's
    /// arm-frame origin (buffers preallocated).
    Tree(Box<(MobileTree, ArmTask, Vec<f64>)>),
}

impl RhoOfState {
    /// Actual ρ (ρ1) of configuration q with end-effector position `p_WE` (m, W), m.
    fn rho(&mut self, q: &[f64], p_WE: &Vector3<f64>) -> Result<f64, MmError> {
        match self {
            RhoOfState::Planar(m) => m.rho_of_ee(p_WE.x, q[2]),
            RhoOfState::Spatial(m) => Ok(m.rho_of_ee(p_WE, &Vector3::new(q[3], q[4], q[5]))?[0]),
            RhoOfState::Tree(b) => {
                let (kin, task, zeros) = &mut **b;
                kin.arm_task(q, zeros, task)?;
                Ok(task.p_AE.x.hypot(task.p_AE.y))
            }
        }
    }
}

/// A scenario built into runnable blocks.
pub struct Simulation {
    /// Scenario name.
    pub name: String,
    /// Scenario file (for messages).
    pub file: String,
    duration: f64,
    dt: f64,
    seed: u64,
    plant: Box<dyn Plant>,
    controller: BoxedController,
    trajectory: Box<dyn Trajectory>,
    sensor: ForceSensor,
    base: BaseCoordinates,
    rho_of_state: RhoOfState,
    env: Environment,
    command_kind: CommandKind,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("name", &self.name)
            .field("file", &self.file)
            .field("duration", &self.duration)
            .field("control_dt", &self.dt)
            .field("nq", &self.plant.nq())
            .field("command_kind", &self.command_kind)
            .finish_non_exhaustive()
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn axes(a: Axes) -> Vector3<f64> {
    v3(a.vector())
}

/// Builds the trajectory of a scenario; `dir` resolves relative CSV paths.
///
/// # Errors
/// `(key, message)` of the offending setting.
pub fn build_trajectory(
    cfg: &TrajectoryConfig,
    dir: &std::path::Path,
) -> Result<Box<dyn Trajectory>, (String, String)> {
    let model = |e: MmError| ("trajectory".to_string(), e.to_string());
    Ok(match cfg {
        TrajectoryConfig::Polyline { points, speed } => {
            let pts: Vec<Vector3<f64>> = points.iter().map(|p| v3(*p)).collect();
            Box::new(Path::polyline(&pts, *speed, 0.2).map_err(model)?)
        }
        TrajectoryConfig::Csv { file, speed } => {
            let path = dir.join(file);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                (
                    "trajectory.file".to_string(),
                    format!("{}: {e}", path.display()),
                )
            })?;
            let p = waypoints_from_csv(&text, *speed, 0.2).map_err(|e| {
                (
                    "trajectory.file".to_string(),
                    format!("{}: {e}", path.display()),
                )
            })?;
            Box::new(p)
        }
        TrajectoryConfig::Dsl {
            origin,
            height,
            speed,
            right,
            up,
        } => Box::new(
            letters::dsl(v3(*origin), v3(*right), v3(*up), *height, *speed).map_err(model)?,
        ),
        TrajectoryConfig::Circle {
            center,
            radius,
            period,
            ramp,
            phase,
            e1,
            e2,
        } => {
            let curve = Curve::Circle {
                center: v3(*center),
                radius: *radius,
                e1: v3(*e1),
                e2: v3(*e2),
            };
            let timing = PhaseTiming {
                phi0: *phase,
                omega: std::f64::consts::TAU / period,
                ramp: *ramp,
            };
            Box::new(Periodic::new(curve, timing, None).map_err(model)?)
        }
        TrajectoryConfig::FlattenedEllipse {
            center,
            a,
            b,
            flatness,
            period,
            ramp,
            phase,
            e1,
            e2,
        } => {
            let curve = Curve::FlattenedEllipse {
                center: v3(*center),
                a: *a,
                b: *b,
                flatness: *flatness,
                e1: v3(*e1),
                e2: v3(*e2),
            };
            let timing = PhaseTiming {
                phi0: *phase,
                omega: std::f64::consts::TAU / period,
                ramp: *ramp,
            };
            Box::new(Periodic::new(curve, timing, None).map_err(model)?)
        }
        TrajectoryConfig::Sinusoid {
            origin,
            wavelength,
            amplitude,
            period,
            ramp,
        } => {
            let curve = Curve::Sinusoid {
                origin: v3(*origin),
                advance: v3(*wavelength) / std::f64::consts::TAU,
                amplitude: v3(*amplitude),
            };
            let timing = PhaseTiming {
                phi0: 0.0,
                omega: std::f64::consts::TAU / period,
                ramp: *ramp,
            };
            Box::new(Periodic::new(curve, timing, None).map_err(model)?)
        }
    })
}

/// Default servo limits of the spatial model: UR10 joint speeds 2.16, 2.16, 3.15 rad/s and
/// Ridgeback 1.1, 1.1 m/s, 2.0 rad/s (ROBOT.md); accelerations 4 rad/s² for the arm (our
/// choice; the UR10 datasheet states none) and 2.5 m/s², 1.0 rad/s² for the base.
const SPATIAL_V_MAX: [f64; 6] = [2.16, 2.16, 3.15, 1.1, 1.1, 2.0];
const SPATIAL_A_MAX: [f64; 6] = [4.0, 4.0, 4.0, 2.5, 2.5, 1.0];

impl Simulation {
    /// Builds every block of `loaded`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key, or [`ScenarioError::Model`] when a block
    /// rejects its parameters.
    pub fn build(loaded: &LoadedScenario) -> Result<Self, ScenarioError> {
        let file = loaded.file();
        let s: &Scenario = &loaded.scenario;
        let invalid = |key: &str, message: String| ScenarioError::Invalid {
            file: file.clone(),
            key: key.to_string(),
            message,
        };
        let model_err = |error: MmError| ScenarioError::Model {
            file: file.clone(),
            error,
        };
        // URDF mobile manipulators (built-in 9-DoF robot or a user file).
        let tree_robot: Option<(TreeModel, RobotConfig)> = match s.model {
            ModelName::RidgebackUr10 => Some((
                mm_kinematics::robots::ridgeback_ur10(),
                s.robot.clone().unwrap_or_default(),
            )),
            ModelName::Urdf => {
                let r = s.robot.clone().unwrap_or_default();
                let Some(f) = r.file.as_ref() else {
                    return Err(invalid(
                        "robot.file",
                        "model = \"urdf\" needs the URDF file".into(),
                    ));
                };
                let model = TreeModel::from_urdf_file(loaded.dir().join(f))
                    .map_err(|e| invalid("robot.file", e.to_string()))?;
                Some((model, r))
            }
            ModelName::Planar3 | ModelName::Spatial6 => None,
        };
        let n = match (&s.model, &tree_robot) {
            (ModelName::Planar3, _) => 3,
            (ModelName::Spatial6, _) => 6,
            (_, Some((m, _))) => m.nv(),
            (_, None) => 0,
        };
        if s.initial.q.len() != n {
            return Err(invalid(
                "initial.q",
                format!(
                    "needs {n} values for {:?}, got {}",
                    s.model,
                    s.initial.q.len()
                ),
            ));
        }
        let v0 = s.initial.v.clone().unwrap_or_else(|| vec![0.0; n]);
        let trajectory =
            build_trajectory(&s.trajectory, loaded.dir()).map_err(|(k, m)| invalid(&k, m))?;
        let mut walls = Vec::with_capacity(s.walls.len());
        for w in &s.walls {
            walls.push(
                Wall::new(v3(w.point), v3(w.normal), w.stiffness, w.damping).map_err(model_err)?,
            );
        }
        let env = Environment::new(walls);
        let sensor_params = ForceSensorParams {
            noise_std: s.sensor.noise_std,
            bias: v3(s.sensor.bias),
            drift_rate: s.sensor.drift_rate,
            drift_bound: s.sensor.drift_bound,
            rate_hz: s.sensor.rate_hz,
            delay_s: s.sensor.delay,
        };
        let sensor = ForceSensor::new(sensor_params, s.control_dt, s.seed).map_err(model_err)?;
        let physics_dt = s.physics_dt.unwrap_or(s.control_dt / 10.0);
        let method = match s.integrator {
            IntegratorName::Rk4 => Method::Rk4,
            IntegratorName::SemiImplicitEuler => Method::SemiImplicitEuler,
        };
        let c = &s.controller;
        let (rho_min, delta, margin) = match c.resolver {
            ResolverConfig::Analytic {
                rho_min,
                delta,
                margin,
                ..
            }
            | ResolverConfig::Smooth {
                rho_min,
                delta,
                margin,
                ..
            } => (rho_min, delta, margin),
        };
        let default_limits = match s.model {
            ModelName::Planar3 => RhoLimits::thesis_planar(),
            _ => RhoLimits::spatial_default(),
        };
        let limits = RhoLimits::new(
            rho_min.unwrap_or(default_limits.rho_min()),
            margin.unwrap_or(default_limits.margin()),
            delta.unwrap_or(default_limits.delta()),
        )
        .map_err(model_err)?;
        let band_of = |b: bool| {
            if b {
                Band::Manipulability
            } else {
                Band::WorkspaceLimits
            }
        };
        let base_ref_of = |m: bool| {
            if m {
                BaseReference::Measured
            } else {
                BaseReference::LastPlanned
            }
        };

        // Observer and force law.
        let observer: Box<dyn ContactObserver> = match c.observer {
            ObserverConfig::None => Box::new(mm_core::NoForceControl),
            ObserverConfig::Threshold {
                f_desired,
                threshold,
            } => Box::new(
                ThresholdObserver::new(ThresholdObserverParams {
                    f_desired: axes(f_desired),
                    threshold: axes(threshold),
                })
                .map_err(model_err)?,
            ),
            ObserverConfig::Robust {
                f_desired,
                on_threshold,
                off_threshold,
                debounce,
                cutoff_hz,
                bias_time_constant,
            } => {
                let fd = axes(f_desired);
                let dir = |x: f64| {
                    if x > 0.0 {
                        ContactDirection::Positive
                    } else if x < 0.0 {
                        ContactDirection::Negative
                    } else {
                        ContactDirection::Either
                    }
                };
                Box::new(mm_force::ContactGate(
                    RobustObserver::new(RobustObserverParams {
                        direction: [dir(fd.x), dir(fd.y), dir(fd.z)],
                        on_threshold: Vector3::repeat(on_threshold),
                        off_threshold: Vector3::repeat(off_threshold),
                        debounce_on: debounce,
                        debounce_off: debounce,
                        f_desired: fd,
                        bias: BiasEstimation {
                            initial_samples: 10,
                            time_constant: Some(bias_time_constant),
                        },
                        low_pass: LowPass::CutoffHz(cutoff_hz),
                        max_consecutive_invalid: 5,
                    })
                    .map_err(model_err)?,
                ))
            }
        };
        let force_law: Box<dyn ForceLaw> = match c.force_law {
            ForceLawConfig::None => Box::new(mm_core::NoForceControl),
            ForceLawConfig::PiDecay {
                k_p,
                k_i,
                k_d,
                limit,
            } => Box::new(
                PiDecay::new(PiDecayParams {
                    k_p: axes(k_p),
                    k_i: axes(k_i),
                    k_d: axes(k_d),
                    limit: limit.map_or(Vector3::repeat(f64::INFINITY), axes),
                })
                .map_err(model_err)?,
            ),
        };

        let (plant, resolver, composer, motion, base, rho_of_state): ModelBlocks = match s.model {
            ModelName::Planar3 => {
                let model = PlanarModel::default();
                let map = PlanarRhoMap::new(model, limits).map_err(model_err)?;
                let resolver: Box<dyn RedundancyResolver> = match c.resolver {
                    ResolverConfig::Analytic {
                        band,
                        measured_base,
                        ..
                    } => Box::new(PlanarAnalyticResolver::new(
                        map,
                        base_ref_of(measured_base),
                        band_of(band),
                    )),
                    ResolverConfig::Smooth {
                        band, width, v_eps, ..
                    } => Box::new(
                        PlanarSmoothHandover::new(map, band_of(band), width, v_eps)
                            .map_err(model_err)?,
                    ),
                };
                let composer: Box<dyn Composer> = match c.composer {
                    ComposerConfig::Parallel => Box::new(
                        ParallelComposition::new(ArmGeometry::Planar(map)).map_err(model_err)?,
                    ),
                    ComposerConfig::PreResolution => {
                        Box::new(PreResolutionComposer::new().map_err(model_err)?)
                    }
                };
                let (plant, motion): (Box<dyn Plant>, Box<dyn MotionController>) =
                    match (&s.plant, &c.motion) {
                        (
                            PlantConfig::Dynamic { gravity },
                            MotionConfig::InverseDynamics { k_p, k_d, damping },
                        ) => {
                            let dynamics =
                                PlanarDynamics::new(model, PlanarInertials::default(), *gravity)
                                    .map_err(model_err)?;
                            let plant = DynamicPlant::new(
                                model,
                                dynamics,
                                env.clone(),
                                method,
                                physics_dt,
                                &s.initial.q,
                            )
                            .map_err(model_err)?;
                            let gains = IdGains {
                                arm_kp: *k_p,
                                arm_kd: *k_d,
                                base_kp: *k_p,
                                base_kd: *k_d,
                            };
                            let ctl =
                                InverseDynamicsController::new(model, dynamics, gains, *damping)
                                    .map_err(model_err)?;
                            (Box::new(plant), Box::new(ctl))
                        }
                        (PlantConfig::Servo { .. }, MotionConfig::InverseKinematics { .. }) => {
                            servo_blocks(s, model, &env, physics_dt, None, &invalid, &model_err)?
                        }
                        _ => {
                            return Err(invalid(
                                "controller.motion.kind",
                                "does not match plant.kind".into(),
                            ))
                        }
                    };
                (
                    plant,
                    resolver,
                    composer,
                    motion,
                    model.base_coordinates(),
                    RhoOfState::Planar(map),
                )
            }
            ModelName::Spatial6 => {
                let model = SpatialModel::default();
                let map = SpatialRhoMap::new(model, limits).map_err(model_err)?;
                let heading = HeadingPolicy::Fixed(s.initial.q[5]);
                let (resolver, composer) = spatial_split_blocks(map, heading, c, &model_err)?;
                let (plant, motion) = match (&s.plant, &c.motion) {
                    (PlantConfig::Servo { .. }, MotionConfig::InverseKinematics { .. }) => {
                        servo_blocks(s, model, &env, physics_dt, Some((&SPATIAL_V_MAX, &SPATIAL_A_MAX)), &invalid, &model_err)?
                    }
                    _ => {
                        return Err(invalid(
                            "plant.kind",
                            "spatial6 runs with plant.kind = \"servo\" and the inverse_kinematics controller (thesis §6)"
                                .into(),
                        ))
                    }
                };
                (
                    plant,
                    resolver,
                    composer,
                    motion,
                    model.base_coordinates(),
                    RhoOfState::Spatial(map),
                )
            }
            ModelName::RidgebackUr10 | ModelName::Urdf => {
                let Some((tree, r)) = tree_robot else {
                    return Err(invalid("model", "the URDF robot did not load".into()));
                };
                tree_blocks(
                    s, tree, &r, limits, c, &env, method, physics_dt, &invalid, &model_err,
                )?
            }
        };
        let command_kind = match s.plant {
            PlantConfig::Dynamic { .. } => CommandKind::Torque,
            PlantConfig::Servo { .. } => CommandKind::Position,
        };
        let mut sim = Self {
            name: loaded.name(),
            file: file.clone(),
            duration: s.duration,
            dt: s.control_dt,
            seed: s.seed,
            plant,
            controller: Controller::new(resolver, observer, force_law, composer, motion),
            trajectory,
            sensor,
            base,
            rho_of_state,
            env,
            command_kind,
        };
        sim.plant.set_state(&s.initial.q, &v0).map_err(model_err)?;
        Ok(sim)
    }

    /// Number of control steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// Simulated duration, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Control period, s.
    pub fn control_dt(&self) -> f64 {
        self.dt
    }

    /// The walls.
    pub fn environment(&self) -> &Environment {
        &self.env
    }

    /// Runs the scenario; `progress(k)` is called every 1000 steps.
    ///
    /// # Errors
    /// [`ScenarioError::Model`] with the failing block's error and the time it failed.
    ///
    /// The wall-clock time of the trace (and so `realtime_factor`) is that of the loop: the
    /// clock starts after the buffers (the trace for all steps included) are allocated.
    pub fn run(&mut self, progress: &mut dyn FnMut(usize)) -> Result<Trace, ScenarioError> {
        let nq = self.plant.nq();
        let nv = self.plant.nv();
        let steps = self.steps();
        let mut trace = Trace::new(nq, nv, steps);
        let mut meas = Measurement::zeros(nq, nv);
        let mut out = ControllerOutput::new(mm_core::CommandKind::Torque, nq, nv);
        out.command = mm_core::ActuatorCommand::zeros(self.command_kind, nq, nv);
        let started = Instant::now();
        self.controller.reset();
        self.sensor.reset(self.seed);
        let file = self.file.clone();
        let err = |error: MmError| ScenarioError::Model {
            file: file.clone(),
            error,
        };
        let dt = self.dt;
        for k in 0..steps {
            let t = k as f64 * dt;
            let ee_ref = self.trajectory.sample(t).map_err(err)?;
            let contact = self.plant.contact();
            meas.force = self.sensor.measure(t, &contact.f_WE).map_err(err)?;
            meas.joints.q.copy_from(&self.plant.state().q);
            meas.joints.v.copy_from(&self.plant.state().v);
            for (j, idx) in self.base.as_array().into_iter().enumerate() {
                meas.base_pose[j] = idx.map_or(0.0, |i| meas.joints.q[i]);
            }
            let reference = Reference::EndEffector(ee_ref);
            let input = ControllerInput {
                reference: &reference,
                measurement: &meas,
            };
            if let Err(e) = self.controller.update(t, dt, &input, &mut out) {
                return Err(ScenarioError::Invalid {
                    file: self.file.clone(),
                    key: format!("run at t = {t:.3} s"),
                    message: e.to_string(),
                });
            }
            let (p_WE, _) = self.plant.ee();
            let rho = self
                .rho_of_state
                .rho(meas.joints.q.as_slice(), &p_WE)
                .map_err(err)?;
            trace.push(&Row {
                t,
                q: meas.joints.q.as_slice(),
                v: meas.joints.v.as_slice(),
                u: if out.command.kind == CommandKind::Torque {
                    out.command.tau.as_slice()
                } else {
                    out.command.v.as_slice()
                },
                p_WE,
                p_ref: ee_ref.p,
                base: meas.base_pose,
                rho,
                rho_cmd: out.split.rho.value[0],
                band: out.split.rho.band,
                limits: out.split.rho.limits,
                f_meas: meas.force,
                f_true: contact.f_WE,
                f_desired: out.contact.f_desired,
                p_f: out.p_f,
                depth: contact.max_depth,
                in_contact: contact.active > 0,
                ref_depth: self.env.contact(&ee_ref.p, &Vector3::zeros()).max_depth,
            });
            if let Err(e) = self.plant.step(t, dt, &out.command) {
                return Err(ScenarioError::Invalid {
                    file: self.file.clone(),
                    key: format!("plant at t = {t:.3} s"),
                    message: e.to_string(),
                });
            }
            if (k + 1) % 1000 == 0 {
                progress(k + 1);
            }
        }
        trace.wall_time_s = started.elapsed().as_secs_f64();
        trace.dt = dt;
        Ok(trace)
    }
}

type ServoBlocks = (Box<dyn Plant>, Box<dyn MotionController>);

/// The model-dependent blocks of a simulation.
type ModelBlocks = (
    Box<dyn Plant>,
    Box<dyn RedundancyResolver>,
    Box<dyn Composer>,
    Box<dyn MotionController>,
    BaseCoordinates,
    RhoOfState,
);

/// The servo plant and the inverse-kinematics controller for `model`; `defaults` are the
/// model's own velocity/acceleration limits (none: unlimited).
fn servo_blocks<K>(
    s: &Scenario,
    model: K,
    env: &Environment,
    physics_dt: f64,
    defaults: Option<(&[f64], &[f64])>,
    invalid: &dyn Fn(&str, String) -> ScenarioError,
    model_err: &dyn Fn(MmError) -> ScenarioError,
) -> Result<ServoBlocks, ScenarioError>
where
    K: mm_core::Kinematics + SplitKinematics + Clone + 'static,
{
    let n = mm_core::Kinematics::nv(&model);
    let (
        PlantConfig::Servo {
            v_max,
            a_max,
            time_constant,
            position_gain,
        },
        MotionConfig::InverseKinematics {
            gain,
            v_max: ik_v,
            a_max: ik_a,
            damping,
        },
    ) = (&s.plant, &s.controller.motion)
    else {
        return Err(invalid(
            "plant.kind",
            "servo blocks need plant.kind = \"servo\"".into(),
        ));
    };
    let pick = |key: &str,
                given: &Option<Vec<f64>>,
                default: Option<&[f64]>|
     -> Result<DVector<f64>, ScenarioError> {
        match (given, default) {
            (Some(v), _) if v.len() != n => {
                Err(invalid(key, format!("needs {n} values, got {}", v.len())))
            }
            (Some(v), _) => Ok(DVector::from_column_slice(v)),
            (None, Some(d)) => Ok(DVector::from_column_slice(d)),
            (None, None) => Ok(DVector::from_element(n, f64::INFINITY)),
        }
    };
    let pv = pick("plant.v_max", v_max, defaults.map(|d| d.0))?;
    let pa = pick("plant.a_max", a_max, defaults.map(|d| d.1))?;
    let cv = match ik_v {
        Some(_) => pick("controller.motion.v_max", ik_v, None)?,
        None => pv.clone(),
    };
    let ca = match ik_a {
        Some(_) => pick("controller.motion.a_max", ik_a, None)?,
        None => pa.clone(),
    };
    let params = ServoParams {
        v_max: pv,
        a_max: pa,
        time_constant: *time_constant,
        position_gain: *position_gain,
    };
    let plant = ServoPlant::new(model.clone(), env.clone(), params, physics_dt, &s.initial.q)
        .map_err(model_err)?;
    let ctl = InverseKinematicsController::new(
        model,
        *gain,
        IkLimits {
            v_max: cv,
            a_max: ca,
        },
        *damping,
    )
    .map_err(model_err)?;
    Ok((Box::new(plant), Box::new(ctl)))
}

/// The UR10/Ridgeback velocity limits in the built-in 9-DoF order [x, y, θ, q1 … q6].
const RIDGEBACK_V_MAX: [f64; 9] = [1.1, 1.1, 2.0, 2.16, 2.16, 3.15, 3.2, 3.2, 3.2];
/// Acceleration limits in the same order.
const RIDGEBACK_A_MAX: [f64; 9] = [2.5, 2.5, 1.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0];

/// A redundancy resolver and the composer that follows it.
type SplitBlocks = (Box<dyn RedundancyResolver>, Box<dyn Composer>);

/// The thesis' spatial resolver (analytic or smooth handover) and composer on `map`
/// (shared by `spatial6` and the URDF mobile manipulators).
fn spatial_split_blocks(
    map: SpatialRhoMap,
    heading: HeadingPolicy,
    c: &crate::scenario::ControllerConfig,
    model_err: &dyn Fn(MmError) -> ScenarioError,
) -> Result<SplitBlocks, ScenarioError> {
    let band_of = |b: bool| {
        if b {
            Band::Manipulability
        } else {
            Band::WorkspaceLimits
        }
    };
    let resolver: Box<dyn RedundancyResolver> = match c.resolver {
        ResolverConfig::Analytic {
            band,
            measured_base,
            ..
        } => Box::new(
            SpatialAnalyticResolver::new(
                map,
                if measured_base {
                    BaseReference::Measured
                } else {
                    BaseReference::LastPlanned
                },
                heading,
                band_of(band),
            )
            .map_err(model_err)?,
        ),
        ResolverConfig::Smooth {
            band, width, v_eps, ..
        } => Box::new(
            SmoothHandover::new(map, heading, band_of(band), width, v_eps).map_err(model_err)?,
        ),
    };
    let composer: Box<dyn Composer> = match c.composer {
        ComposerConfig::Parallel => {
            Box::new(ParallelComposition::new(ArmGeometry::Spatial(map)).map_err(model_err)?)
        }
        ComposerConfig::PreResolution => Box::new(PreResolutionComposer::new().map_err(model_err)?),
    };
    Ok((resolver, composer))
}

/// The model-dependent blocks of a URDF mobile manipulator: the thesis' spatial resolver
/// and composer with the arm geometry of `r`, and the whole-body split task of
/// [`MobileTree`] (servo plant + inverse kinematics, or rigid-body plant + inverse dynamics
/// with the tree's dynamics and gravity along −z).
#[allow(clippy::too_many_arguments)]
fn tree_blocks(
    s: &Scenario,
    tree: TreeModel,
    r: &RobotConfig,
    limits: RhoLimits,
    c: &crate::scenario::ControllerConfig,
    env: &Environment,
    method: Method,
    physics_dt: f64,
    invalid: &dyn Fn(&str, String) -> ScenarioError,
    model_err: &dyn Fn(MmError) -> ScenarioError,
) -> Result<ModelBlocks, ScenarioError> {
    let [jx, jy, jt] = &r.base_joints;
    let base = MobileTree::base_coordinates_of(&tree, Some(jx), Some(jy), Some(jt))
        .map_err(|e| invalid("robot.base_joints", e.to_string()))?;
    let n_arm = tree.nv() - 3;
    let kind = match n_arm {
        3 => ArmTaskKind::Position,
        6 => ArmTaskKind::Pose,
        k => {
            return Err(invalid(
                "model",
                format!(
                    "the arm needs 3 or 6 joints besides the base's x, y, yaw; this robot has {k}"
                ),
            ))
        }
    };
    let d = SpatialModel::default();
    let geometry = SpatialModel::new(
        r.l1.unwrap_or(d.l1()),
        r.l2.unwrap_or(d.l2()),
        r.l3.unwrap_or(d.l3()),
        r.d.unwrap_or(d.d()),
    )
    .map_err(model_err)?;
    let map = SpatialRhoMap::new(geometry, limits).map_err(model_err)?;
    let kin = MobileTree::new(tree.clone(), &r.ee, &r.arm_mount, base, kind)
        .map_err(|e| invalid("robot", e.to_string()))?
        .with_arm_origin(Vector3::from(r.arm_origin));
    let theta0 = base.theta.map_or(0.0, |i| s.initial.q[i]);
    let heading = HeadingPolicy::Fixed(theta0);
    let (resolver, composer) = spatial_split_blocks(map, heading, c, model_err)?;
    let builtin_limits = (n_arm == 6
        && base
            == BaseCoordinates {
                x: Some(0),
                y: Some(1),
                theta: Some(2),
            })
    .then_some((&RIDGEBACK_V_MAX[..], &RIDGEBACK_A_MAX[..]));
    let (plant, motion): (Box<dyn Plant>, Box<dyn MotionController>) = match (&s.plant, &c.motion) {
        (PlantConfig::Servo { .. }, MotionConfig::InverseKinematics { .. }) => {
            servo_blocks(s, kin.clone(), env, physics_dt, builtin_limits, invalid, model_err)?
        }
        (PlantConfig::Dynamic { gravity }, MotionConfig::InverseDynamics { k_p, k_d, damping }) => {
            let g = Vector3::new(0.0, 0.0, -*gravity);
            let plant = DynamicPlant::new(
                kin.clone(),
                TreeDynamics::new(tree.clone(), g).map_err(model_err)?,
                env.clone(),
                method,
                physics_dt,
                &s.initial.q,
            )
            .map_err(model_err)?;
            let gains = IdGains {
                arm_kp: *k_p,
                arm_kd: *k_d,
                base_kp: *k_p,
                base_kd: *k_d,
            };
            let ctl = InverseDynamicsController::new(
                kin.clone(),
                TreeDynamics::new(tree, g).map_err(model_err)?,
                gains,
                *damping,
            )
            .map_err(model_err)?;
            (Box::new(plant), Box::new(ctl))
        }
        _ => {
            return Err(invalid(
                "controller.motion.kind",
                "does not match plant.kind (servo needs inverse_kinematics, dynamic needs inverse_dynamics)".into(),
            ))
        }
    };
    let nv = kin.nv();
    let rho = RhoOfState::Tree(Box::new((kin, ArmTask::zeros(nv), vec![0.0; nv])));
    Ok((plant, resolver, composer, motion, base, rho))
}

/// Runs a loaded scenario and writes `OUT/NAME/{trajectory.csv, summary.json, *.svg}`.
///
/// # Errors
/// Build or run errors of the scenario; output errors as [`ScenarioError::Io`].
pub fn run_to_dir(
    loaded: &LoadedScenario,
    out: &std::path::Path,
    progress: &mut dyn FnMut(usize),
) -> Result<crate::output::summary::Summary, ScenarioError> {
    let mut sim = Simulation::build(loaded)?;
    let trace = sim.run(progress)?;
    let summary = crate::output::summary::Summary::of(&sim.name, &trace);
    let dir = out.join(&sim.name);
    let io = |message: String| ScenarioError::Io {
        file: dir.display().to_string(),
        message,
    };
    std::fs::create_dir_all(&dir).map_err(|e| io(e.to_string()))?;
    let label = match sim.command_kind {
        CommandKind::Torque => "tau",
        CommandKind::Position => "v_cmd",
    };
    crate::output::csv::write_csv(&dir.join("trajectory.csv"), &trace, label).map_err(io)?;
    std::fs::write(dir.join("summary.json"), summary.to_json() + "\n")
        .map_err(|e| io(e.to_string()))?;
    crate::output::plots::write_plots(&dir, &sim.name, &trace, &sim.env).map_err(io)?;
    Ok(summary)
}
