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

use crate::blocks::{BuildCtx, ModelCtx};
use crate::environment::{Environment, Wall};
use crate::integrator::Method;
use crate::plant::Plant;
use crate::scenario::{
    IntegratorName, LoadedScenario, RunStage, Scenario, ScenarioError, TrajectoryConfig,
};
use crate::sensor::{ForceSensor, ForceSensorParams};
use crate::trace::{Recorder, Row, Trace};
use crate::trajectory::{
    csv::waypoints_from_csv, letters, Curve, Path, Periodic, PhaseTiming, Trajectory,
};
use mm_core::na::Vector3;
use mm_core::{
    ArmTask, BaseCoordinates, CommandKind, Composer, ContactObserver, Controller, ControllerInput,
    ControllerOutput, ForceLaw, Measurement, MmError, MotionController, RedundancyResolver,
    Reference, SplitKinematics, TaskReference,
};
use mm_kinematics::MobileTree;
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// How often (in control steps) a run reads its cancel flag ([`Simulation::set_cancel`]).
pub const CANCEL_CHECK_STEPS: usize = 64;

/// The controller with boxed blocks, as built from a scenario: `Send`, so a built
/// controller (or simulation) may move to another thread (a real-time loop, a Python
/// thread).
pub type BoxedController = Controller<
    Box<dyn RedundancyResolver + Send>,
    Box<dyn ContactObserver + Send>,
    Box<dyn ForceLaw + Send>,
    Box<dyn Composer + Send>,
    Box<dyn MotionController + Send>,
>;

/// Which model (for the redundancy parameter of the actual state).
#[derive(Debug, Clone)]
enum RhoOfState {
    Planar(PlanarRhoMap),
    Spatial(SpatialRhoMap),
    /// A URDF mobile manipulator: ρ1 = horizontal distance of the EE from the resolver's
    /// arm-frame origin (buffers preallocated).
    Tree(Box<(MobileTree, ArmTask, Vec<f64>, SpatialRhoMap)>),
}

impl RhoOfState {
    fn of(model: &ModelCtx) -> Self {
        match model {
            ModelCtx::Planar { map, .. } => RhoOfState::Planar(*map),
            ModelCtx::Spatial { map, .. } => RhoOfState::Spatial(*map),
            ModelCtx::Tree { kin, map, .. } => {
                let nv = kin.nv();
                RhoOfState::Tree(Box::new((
                    (**kin).clone(),
                    ArmTask::zeros(nv),
                    vec![0.0; nv],
                    *map,
                )))
            }
        }
    }

    /// The world EE position (m, W) of an arm target `p_AE` (arm frame) with the base at
    /// `base` = (x_b, y_b, θ): `p_WE = p_WA(base) + R_z(θ) p_AE` (planar: θ = 0, the arm
    /// frame in the x-y plane); the bypass records it as the EE reference.
    fn ee_of_split(
        &self,
        p_AE: &Vector3<f64>,
        base: &Vector3<f64>,
    ) -> Result<Vector3<f64>, MmError> {
        let spatial = |map: &SpatialRhoMap| -> Result<Vector3<f64>, MmError> {
            let p_WA = map.model().arm_base_W(base.x, base.y, base.z)?;
            let (s, c) = base.z.sin_cos();
            Ok(Vector3::new(
                p_WA.x + c * p_AE.x - s * p_AE.y,
                p_WA.y + s * p_AE.x + c * p_AE.y,
                p_AE.z,
            ))
        };
        match self {
            RhoOfState::Planar(m) => {
                let p_WA = m.model().arm_base_W(base.x)?;
                Ok(Vector3::new(p_WA.x + p_AE.x, p_WA.y + p_AE.y, 0.0))
            }
            RhoOfState::Spatial(m) => spatial(m),
            RhoOfState::Tree(b) => spatial(&b.3),
        }
    }

    /// Actual ρ (ρ1) of configuration q with end-effector position `p_WE` (m, W), m.
    fn rho(&mut self, q: &[f64], p_WE: &Vector3<f64>) -> Result<f64, MmError> {
        match self {
            RhoOfState::Planar(m) => m.rho_of_ee(p_WE.x, q[2]),
            RhoOfState::Spatial(m) => Ok(m.rho_of_ee(p_WE, &Vector3::new(q[3], q[4], q[5]))?[0]),
            RhoOfState::Tree(b) => {
                let (kin, task, zeros, _) = &mut **b;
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
    plant: Box<dyn Plant + Send>,
    controller: BoxedController,
    trajectory: Box<dyn Trajectory>,
    /// The base trajectory of a resolver bypass (the `trajectory` is then the arm target).
    base_trajectory: Option<Box<dyn Trajectory>>,
    sensor: ForceSensor,
    base: BaseCoordinates,
    rho_of_state: RhoOfState,
    /// The model (for the displayed frames of the outputs).
    model: ModelCtx,
    env: Environment,
    command_kind: CommandKind,
    /// Whether the observer takes Eq. (4.11)'s position error (fed before each update).
    observer_uses_position_error: bool,
    /// Stops the run when set ([`Simulation::set_cancel`]).
    cancel: Option<Arc<AtomicBool>>,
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
            let text =
                crate::scenario::limits::read_text(&path, crate::scenario::limits::MAX_DATA_BYTES)
                    .map_err(|e| {
                        (
                            "trajectory.file".to_string(),
                            format!("{}: {e}", path.display()),
                        )
                    })?;
            let rows = text.lines().count();
            if rows > crate::scenario::limits::MAX_CSV_ROWS + 1 {
                return Err((
                    "trajectory.file".to_string(),
                    format!(
                        "{}: {rows} lines, more than {} waypoints",
                        path.display(),
                        crate::scenario::limits::MAX_CSV_ROWS
                    ),
                ));
            }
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

/// The plant and the controller of `ctx.scenario`'s block tables, built on `ctx` through
/// the kinds their tables name: the plant first (its [`crate::registry::PlantProvided`]
/// limits go to the motion controller through [`BuildCtx::plant`]), then the resolver,
/// observer, force law, composer and motion controller (Fig. 4.6). `ctx.plant` is ignored.
///
/// # Errors
/// The failing block's [`ScenarioError`], naming its key.
pub fn build_blocks(
    s: &Scenario,
    ctx: &BuildCtx<'_>,
) -> Result<(Box<dyn Plant + Send>, BoxedController), ScenarioError> {
    use crate::registry::{
        ComposerFamily, Family, ForceLawFamily, MotionFamily, ObserverFamily, PlantFamily,
        ResolverFamily,
    };
    let c = &s.controller;
    let plant = s.plant.build(ctx, PlantFamily::KEY)?;
    let ctx = BuildCtx {
        plant: Some(&plant.provided),
        ..*ctx
    };
    let controller = Controller::new(
        c.resolver.build(&ctx, ResolverFamily::KEY)?.block,
        c.observer.build(&ctx, ObserverFamily::KEY)?.block,
        c.force_law.build(&ctx, ForceLawFamily::KEY)?.block,
        c.composer.build(&ctx, ComposerFamily::KEY)?.block,
        c.motion.build(&ctx, MotionFamily::KEY)?.block,
    );
    Ok((plant.block, controller))
}

/// A constructor's parameter error in the file's words: `key_of(name)` is the file's
/// dotted key of the constructor's parameter `name` (`None`: the error stays a
/// [`ScenarioError::Model`] of the table `table`).
fn param_error(
    file: &str,
    table: &str,
    error: MmError,
    key_of: impl Fn(&str) -> Option<String>,
) -> ScenarioError {
    let keyed = match &error {
        MmError::NonFinite { what, index } => {
            key_of(what).map(|k| (format!("{k}[{index}]"), "must be finite".to_string()))
        }
        MmError::InvalidParameter {
            name,
            value,
            reason,
        } => key_of(name).map(|k| (k, format!("{reason}, got {}", crate::fmt_num(*value)))),
        _ => None,
    };
    match keyed {
        Some((key, message)) => ScenarioError::Invalid {
            file: file.to_string(),
            key,
            message,
        },
        None => ScenarioError::Model {
            file: file.to_string(),
            key: table.to_string(),
            error,
        },
    }
}

/// The file's key of a [`Wall::new`] parameter of `walls[i]`.
fn wall_key(i: usize) -> impl Fn(&str) -> Option<String> {
    move |name| {
        let leaf = match name {
            "wall.point" => "point",
            "wall.normal" => "normal",
            "wall.k_s" => "stiffness",
            "wall.k_d" => "damping",
            _ => return None,
        };
        Some(format!("walls[{i}].{leaf}"))
    }
}

/// The file's key of a [`ForceSensor::new`] parameter (the sensor's `delay_s` is the file's
/// `sensor.delay`).
fn sensor_key(name: &str) -> Option<String> {
    match name {
        "sensor.delay_s" => Some("sensor.delay".into()),
        "control_dt" => Some("control_dt".into()),
        n if n.starts_with("sensor.") => Some(n.to_string()),
        _ => None,
    }
}

impl Simulation {
    /// Builds every block of `loaded` (see [`crate::blocks`]).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key, or [`ScenarioError::Model`] naming the
    /// table whose block rejected its parameters.
    pub fn build(loaded: &LoadedScenario) -> Result<Self, ScenarioError> {
        let file = loaded.file();
        let s: &Scenario = &loaded.scenario;
        let invalid = |key: &str, message: String| ScenarioError::Invalid {
            file: file.clone(),
            key: key.to_string(),
            message,
        };
        let c = &s.controller;
        let planar = s.model == crate::scenario::ModelName::Planar3;
        // What the blocks declare before anything is built.
        let resolver = c.resolver.declared();
        let plant_declared = s.plant.declared();
        let limits = resolver
            .rho_limits(planar)
            .map_err(|error| ScenarioError::Model {
                file: file.clone(),
                key: "controller.resolver".into(),
                error,
            })?;
        let model = ModelCtx::build(s, &file, loaded.dir(), limits, plant_declared.gravity)?;
        let n = model.nv();
        let v0 = s.initial.v.clone().unwrap_or_else(|| vec![0.0; n]);
        let trajectory =
            build_trajectory(&s.trajectory, loaded.dir()).map_err(|(k, m)| invalid(&k, m))?;
        let base_trajectory = match &resolver.bypass_base {
            Some(cfg) => Some(build_trajectory(cfg, loaded.dir()).map_err(|(k, m)| {
                invalid(&k.replacen("trajectory", "controller.resolver.base", 1), m)
            })?),
            None => None,
        };
        let mut walls = Vec::with_capacity(s.walls.len());
        for (i, w) in s.walls.iter().enumerate() {
            walls.push(
                Wall::new(v3(w.point), v3(w.normal), w.stiffness, w.damping).map_err(|error| {
                    param_error(&file, &format!("walls[{i}]"), error, wall_key(i))
                })?,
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
        let sensor = ForceSensor::new(sensor_params, s.control_dt, s.seed)
            .map_err(|error| param_error(&file, "sensor", error, sensor_key))?;
        let physics_dt = s.physics_dt.unwrap_or(s.control_dt / 10.0);
        let method = match s.integrator {
            IntegratorName::Rk4 => Method::Rk4,
            IntegratorName::SemiImplicitEuler => Method::SemiImplicitEuler,
        };
        let ctx = BuildCtx {
            file: &file,
            dir: loaded.dir(),
            initial: &s.initial,
            control_dt: s.control_dt,
            extensions: &s.extensions,
            robot_keys: s
                .robot
                .as_ref()
                .map_or(&crate::registry::NO_EXTENSIONS, |r| &r.extensions),
            model: &model,
            env: &env,
            method,
            physics_dt,
            plant: None,
        };
        let (plant, controller) = build_blocks(s, &ctx)?;
        let mut sim = Self {
            name: loaded.name(),
            file: file.clone(),
            duration: s.duration,
            dt: s.control_dt,
            seed: s.seed,
            plant,
            controller,
            trajectory,
            base_trajectory,
            sensor,
            base: model.base(),
            rho_of_state: RhoOfState::of(&model),
            model,
            env,
            command_kind: plant_declared.command,
            observer_uses_position_error: c.observer.declared().uses_position_error,
            cancel: None,
        };
        sim.plant
            .set_state(&s.initial.q, &v0)
            .map_err(|error| ScenarioError::Model {
                file: file.clone(),
                key: "initial".into(),
                error,
            })?;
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

    /// The model the simulation was built with (e.g. for
    /// [`crate::output::frames::FrameExport`]).
    pub fn model(&self) -> &ModelCtx {
        &self.model
    }

    /// The label of the command columns (`tau` for torques, `v_cmd` for velocity
    /// commands), as in `trajectory.csv`'s header.
    pub fn command_label(&self) -> &'static str {
        match self.command_kind {
            CommandKind::Torque => "tau",
            CommandKind::Position => "v_cmd",
            _ => "u",
        }
    }

    /// The controller built from the scenario's blocks (Fig. 4.6).
    pub fn controller(&self) -> &BoxedController {
        &self.controller
    }

    /// The controller, mutably: its five blocks are public fields, so a caller may replace
    /// one with an implementation of its own before [`Simulation::run`], e.g.
    /// `sim.controller_mut().force_law = Box::new(my_law)` (the Python bindings plug in
    /// force laws and resolvers written in Python this way). The loop resets every block
    /// before its first step and calls them exactly as it calls the built ones.
    pub fn controller_mut(&mut self) -> &mut BoxedController {
        &mut self.controller
    }

    /// Consumes the simulation and returns its controller, for stepping it outside the
    /// closed loop (the measurement and reference then come from the caller).
    pub fn into_controller(self) -> BoxedController {
        self.controller
    }

    /// What the motion controller commands (the plant's input).
    pub fn command_kind(&self) -> CommandKind {
        self.command_kind
    }

    /// Where the base coordinates are in `q`; the loop measures the base pose
    /// `(x_b, y_b, θ)` as `q` at these indices (0 where the model has none).
    pub fn base_coordinates(&self) -> BaseCoordinates {
        self.base
    }

    /// Whether the observer takes Eq. (4.11)'s position error: the loop then calls
    /// [`ContactObserver::set_position_error`] with `p_ref − p_WE` before each update.
    pub fn observer_uses_position_error(&self) -> bool {
        self.observer_uses_position_error
    }

    /// Number of position coordinates of the model.
    pub fn nq(&self) -> usize {
        self.plant.nq()
    }

    /// Number of velocity coordinates of the model.
    pub fn nv(&self) -> usize {
        self.plant.nv()
    }

    /// Runs the scenario keeping every step in memory; `progress(k)` is called every 1000
    /// steps.
    ///
    /// # Errors
    /// [`ScenarioError::Model`] with the failing block's error and the time it failed.
    ///
    /// The wall-clock time of the trace (and so `realtime_factor`) is that of the loop: the
    /// clock starts after the buffers (the trace for all steps included) are allocated.
    pub fn run(&mut self, progress: &mut dyn FnMut(usize)) -> Result<Trace, ScenarioError> {
        let mut rec =
            Recorder::keep_all(Trace::new(self.plant.nq(), self.plant.nv(), self.steps()));
        let res = self.run_with(&mut rec, progress);
        let mut trace = rec.into_trace();
        let stats = res.map_err(|f| f.error)?;
        trace.wall_time_s = stats.wall_time_s;
        trace.saturation = stats.saturation;
        trace.dt = self.dt;
        Ok(trace)
    }

    /// An empty trace of this simulation's row layout (`dt` set), for sinks.
    pub fn layout(&self) -> Trace {
        let mut t = Trace::new(self.plant.nq(), self.plant.nv(), 0);
        t.dt = self.dt;
        t
    }

    /// Runs the scenario into `rec` (in memory or streamed); `progress(k)` is called every
    /// 1000 steps. On an error the rows simulated so far are in `rec` (flushed to its sink).
    ///
    /// # Errors
    /// A [`RunFailure`] (boxed: it is large and rare): the error, the time it happened, and
    /// the loop's statistics so far.
    ///
    /// The wall-clock time is that of the loop, without the time spent in `rec`'s sink.
    pub fn run_with(
        &mut self,
        rec: &mut Recorder<'_>,
        progress: &mut dyn FnMut(usize),
    ) -> Result<RunStats, Box<RunFailure>> {
        let started = Instant::now();
        let mut t_now = 0.0;
        let res = self.run_loop(rec, progress, &mut t_now);
        let flushed = rec.flush();
        let stats = RunStats {
            wall_time_s: (started.elapsed().saturating_sub(rec.sink_time())).as_secs_f64(),
            saturation: self.plant.saturation(),
        };
        let res = res.and_then(|()| {
            flushed.map_err(|message| ScenarioError::Io {
                file: self.file.clone(),
                message,
            })
        });
        match res {
            Ok(()) => Ok(stats),
            Err(error) => Err(Box::new(RunFailure {
                error,
                t: t_now,
                stats,
            })),
        }
    }

    /// Lets `flag` stop a run: [`Simulation::run_with`] (and so `run`, sweeps, Python)
    /// reads it every [`CANCEL_CHECK_STEPS`] control steps and, once it is set, stops with
    /// [`ScenarioError::Cancelled`], keeping the steps run so far in the recorder. The flag
    /// is not reset by the run.
    pub fn set_cancel(&mut self, flag: Arc<AtomicBool>) {
        self.cancel = Some(flag);
    }

    fn run_loop(
        &mut self,
        rec: &mut Recorder<'_>,
        progress: &mut dyn FnMut(usize),
        t_now: &mut f64,
    ) -> Result<(), ScenarioError> {
        let mut buffers = self.begin();
        for k in 0..self.steps() {
            *t_now = k as f64 * self.dt;
            if k % CANCEL_CHECK_STEPS == 0
                && self
                    .cancel
                    .as_ref()
                    .is_some_and(|c| c.load(Ordering::Relaxed))
            {
                return Err(ScenarioError::Cancelled {
                    file: self.file.clone(),
                    t: *t_now,
                });
            }
            self.step(k, &mut buffers, rec)?;
            if (k + 1) % 1000 == 0 {
                progress(k + 1);
            }
        }
        Ok(())
    }

    /// Prepares a run: resets every block and the sensor (seeded), and returns the loop's
    /// buffers (allocated here, once). Then [`Simulation::step`] for k = 0, 1, … advances
    /// the closed loop; [`Simulation::run_with`] is exactly that loop.
    pub fn begin(&mut self) -> StepBuffers {
        let nq = self.plant.nq();
        let nv = self.plant.nv();
        let mut out = ControllerOutput::new(mm_core::CommandKind::Torque, nq, nv);
        out.command = mm_core::ActuatorCommand::zeros(self.command_kind, nq, nv);
        self.controller.reset();
        self.sensor.reset(self.seed);
        StepBuffers {
            meas: Measurement::zeros(nq, nv),
            out,
        }
    }

    /// Control step `k` (t = k · control_dt, s) of the closed loop of the module docs:
    /// reference, measured force, controller update, the row of the step into `rec`, plant
    /// step. Allocation-free (`tests/loop_allocations.rs`). A caller with its own loop (a
    /// cancellable run, a bridge) calls it after [`Simulation::begin`], for increasing `k`.
    ///
    /// # Errors
    /// [`ScenarioError::Run`] naming the time and the stage that failed;
    /// [`ScenarioError::Io`] if `rec`'s sink fails.
    pub fn step(
        &mut self,
        k: usize,
        buffers: &mut StepBuffers,
        rec: &mut Recorder<'_>,
    ) -> Result<(), ScenarioError> {
        let StepBuffers { meas, out } = buffers;
        let dt = self.dt;
        let t = k as f64 * dt;
        let file = &self.file;
        let err = |stage: RunStage| {
            move |error: MmError| ScenarioError::Run {
                file: file.clone(),
                t,
                stage,
                error,
            }
        };
        let traj_ref = self
            .trajectory
            .sample(t)
            .map_err(err(RunStage::Reference))?;
        let (reference, p_ref) = match &mut self.base_trajectory {
            Some(bt) => {
                let base: TaskReference = bt.sample(t).map_err(err(RunStage::Reference))?;
                let p = self
                    .rho_of_state
                    .ee_of_split(&traj_ref.p, &base.p)
                    .map_err(err(RunStage::Reference))?;
                (
                    Reference::Separate {
                        arm: traj_ref,
                        base,
                    },
                    p,
                )
            }
            None => (Reference::EndEffector(traj_ref), traj_ref.p),
        };
        let contact = self.plant.contact();
        meas.force = self
            .sensor
            .measure(t, &contact.f_WE)
            .map_err(err(RunStage::Sensor))?;
        meas.joints.q.copy_from(&self.plant.state().q);
        meas.joints.v.copy_from(&self.plant.state().v);
        for (j, idx) in self.base.as_array().into_iter().enumerate() {
            meas.base_pose[j] = idx.map_or(0.0, |i| meas.joints.q[i]);
        }
        let input = ControllerInput {
            reference: &reference,
            measurement: meas,
        };
        // Eq. (4.11)'s position condition: e = p_d − p_WE (observers that use it).
        if self.observer_uses_position_error {
            let (p_WE_now, _) = self.plant.ee();
            self.controller
                .observer
                .set_position_error(&(p_ref - p_WE_now));
        }
        self.controller
            .update(t, dt, &input, out)
            .map_err(err(RunStage::Controller))?;
        let (p_WE, _) = self.plant.ee();
        let rho = self
            .rho_of_state
            .rho(meas.joints.q.as_slice(), &p_WE)
            .map_err(err(RunStage::State))?;
        let io = |message: String| ScenarioError::Io {
            file: file.clone(),
            message,
        };
        rec.push(&Row {
            t,
            q: meas.joints.q.as_slice(),
            v: meas.joints.v.as_slice(),
            u: if out.command.kind == CommandKind::Torque {
                out.command.tau.as_slice()
            } else {
                out.command.v.as_slice()
            },
            p_WE,
            p_ref,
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
            ref_depth: self.env.contact(&p_ref, &Vector3::zeros()).max_depth,
        })
        .map_err(io)?;
        self.plant
            .step(t, dt, &out.command)
            .map_err(err(RunStage::Plant))?;
        Ok(())
    }
}

/// The buffers of a running loop ([`Simulation::begin`], [`Simulation::step`]): the
/// measurement and the controller output, allocated once per run.
#[derive(Debug, Clone)]
pub struct StepBuffers {
    meas: Measurement,
    out: ControllerOutput,
}

impl StepBuffers {
    /// The measurement of the last step (joint state, base pose, measured force).
    pub fn measurement(&self) -> &Measurement {
        &self.meas
    }

    /// The controller's output of the last step (split, contact, offset, command).
    pub fn output(&self) -> &ControllerOutput {
        &self.out
    }
}

/// What a finished loop measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStats {
    /// Wall-clock time of the control loop (without the output sink), s.
    pub wall_time_s: f64,
    /// The plant's limit saturations.
    pub saturation: crate::plant::Saturation,
}

/// A run that stopped with an error.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailure {
    /// The error.
    pub error: ScenarioError,
    /// Simulated time of the failing step, s.
    pub t: f64,
    /// The loop's statistics up to the failure.
    pub stats: RunStats,
}
