//! The discrete-time closed loop of the planar thesis controller (Fig. 4.6: analytic
//! resolver, task-space inverse dynamics with K_P, K_D) and the rigid-body plant of
//! Eq. (5.1), and its linearisation about a trajectory point from the analytical
//! derivatives of RNEA and ABA.
//!
//! # The map
//! One control period `dt` is the map
//!
//! ```text
//! x_{k+1} = F(x_k, u_k),     x = [q1, q2, x_b, q̇1, q̇2, ẋ_b, x̄_b],   u = [p_x, p_y, ṗ_x, ṗ_y, p̈_x, p̈_y]
//! ```
//!
//! `u` is the end-effector reference (m, m/s, m/s² in W) sampled at `t_k`; `x̄_b` (m) is the
//! state of the resolver, the base position it planned last (its `BaseReference::LastPlanned`
//! mode, the thesis' choice and the scenarios' default; with `measured_base = true` the
//! resolver reads the measured `x_b` instead, and the state is the six plant coordinates).
//! Inside one period: the resolver splits `u` (Eq. 4.7, errata), the controller computes
//!
//! ```text
//! a_arm = p̈_AE,d + K_P (p_AE,d − p_AE(q)) + K_D (ṗ_AE,d − J_A(q) q̇)      Eq. (4.8)
//! a_b   = ẍ_b,d + K_P (x_b,d − x_b) + K_D (ẋ_b,d − ẋ_b)
//! α     = J_task(q)⁻¹ ([a_arm; a_b] − [J̇_A q̇; 0])                         Eq. (2.11)
//! τ     = M(q) α + C(q, q̇) q̇ + G(q) = RNEA(q, q̇, α)                       Eq. (4.2), f = 0
//! ```
//!
//! and the plant integrates `M q̈ + C q̇ + G = τ` with `τ` held over the period (zero-order
//! hold) by the simulator's integrator (RK4 or semi-implicit Euler) in
//! `ceil(dt / physics_dt)` substeps.
//!
//! # What is linearised how
//! [`Linearisation::jacobians`] computes `A = ∂F/∂x` and `B = ∂F/∂u` at a point without any
//! finite difference:
//!
//! * **plant** — `∂q̈/∂q`, `∂q̈/∂q̇`, `∂q̈/∂τ = M⁻¹` by the analytical ABA derivatives
//!   ([`mm_dynamics::aba_derivatives()`]) on the URDF tree of the same robot (written from the
//!   scenario's `[planar]` parameters), at every integrator stage;
//! * **integrator** — the exact chain rule through the stages of RK4 (or of semi-implicit
//!   Euler) and the substeps: a tangent matrix is propagated with the state;
//! * **controller** — `∂τ/∂q = ∂RNEA/∂q + M ∂α/∂q`, `∂τ/∂q̇ = ∂RNEA/∂q̇ + M ∂α/∂q̇`,
//!   `∂τ/∂(split) = M ∂α/∂(split)` with the analytical RNEA derivatives
//!   ([`mm_dynamics::rnea_derivatives()`]); `∂α/∂x` by the exact chain rule of the linear
//!   solve `J_A α = b` (`∂α = J_A⁻¹ (∂b − ∂J_A α)`) with the task kinematics' derivatives
//!   `∂(J_A q̇)/∂q`, `∂(J_A α + J̇_A q̇)/∂q`, `∂(J̇_A q̇)/∂q̇` of the end-effector frame
//!   on the same tree ([`mm_kinematics::tree::frame_acceleration_derivatives()`]);
//! * **resolver** — the exact chain rule of its piecewise map: inside the manipulability
//!   band it is affine (`ρ = x − d − x̄_b`: the arm takes the EE reference, the base holds
//!   `x̄_b`, so `x̄_b` is kept: `∂x̄_b'/∂x̄_b = 1`); on a band edge `ρ = b(y)` it no longer
//!   depends on `x̄_b`, and `B` would need the edge's third height derivative (for
//!   `∂ρ̈/∂y`), which the band jets do not provide, so there only `A` is computed;
//! * **composer** — with `p_f = 0` (no force law) the parallel composition is the identity
//!   while ρ is inside the workspace limits (the band lies inside them), and the
//!   pre-resolution composition is the identity.
//!
//! The linearisation covers free-space motion (no walls, an ideal force sensor, no force
//! law), no joint limits, and an arm away from singular configurations (where the
//! controller switches to damped least squares).
//!
//! # The closed form
//! With an exact model, `q̈ = α` at the start of each period, so the task error obeys
//! `ë + K_D ė + K_P e = 0` — continuous poles `s = −K_D/2 ± √(K_D²/4 − K_P)` — but with the
//! acceleration held over the period: per task row the ZOH double integrator
//! `[e; ė]_{k+1} = [[1 − K_P dt²/2, dt − K_D dt²/2], [−K_P dt, 1 − K_D dt]] [e; ė]_k`
//! ([`zoh_poles`]). Jury's test gives its stability region ([`zoh_dt_margin`]): the first
//! bound to fail is `1 + tr + det = 4 − 2 K_D dt > 0`, i.e. `dt < 2/K_D`. At rest without
//! gravity the linearised `A` equals this closed form exactly (three task rows, each root
//! three times, plus the resolver's eigenvalue 1); along a trajectory, gravity, Coriolis
//! terms and the motion within the period move the eigenvalues slightly.
//!
//! [`ClosedLoop`] is the same map run by the simulator's own blocks, built from the scenario
//! file as `mm-sim run` builds them; the tests compare the two (central differences of
//! [`ClosedLoop::step`] against [`Linearisation::jacobians`]).
//!
//! Real-time safety: [`Linearisation::jacobians`] allocates nothing after
//! [`Linearisation::new`] (fixed-size matrices and the buffers of a
//! [`mm_dynamics::DerivativesData`]); the analysis helpers ([`eigenvalues`], [`margin`]) allocate.
#![allow(non_snake_case)]

use mm_core::na::{DMatrix, Vector3};
use mm_core::{
    CommandKind, ControllerInput, ControllerOutput, Measurement, MmError, Reference, TaskReference,
};
use mm_kinematics::{PlanarInertials, PlanarModel, PlanarRhoMap};
use mm_redundancy::Band;
use mm_sim::blocks::composer::{ParallelKind, PreResolutionKind};
use mm_sim::blocks::force_law::NoForceLaw;
use mm_sim::blocks::motion::InverseDynamicsKind;
use mm_sim::blocks::observer::NoObserver;
use mm_sim::blocks::plant::{DynamicConfig, DynamicKind};
use mm_sim::blocks::resolver::AnalyticKind;
use mm_sim::blocks::{BuildCtx, ModelCtx};
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::Plant;
use mm_sim::run::{build_blocks, build_trajectory, BoxedController};
use mm_sim::scenario::{IntegratorName, LoadedScenario, ModelName, ScenarioError, SensorConfig};
use mm_sim::trajectory::Trajectory;

mod jacobians;
mod spectrum;

pub use jacobians::{planar_urdf, substeps, Linearisation, PointInfo, SplitBranch};
pub use mm_core::motion::IdGains;
pub use spectrum::{
    closed_form_spectrum, continuous_poles, eigenvalues, margin, spectral_radius,
    spectrum_distance, tracking_block, zoh_dt_margin, zoh_gain_margin, zoh_poles,
};

/// Number of reference inputs `u = [p_x, p_y, ṗ_x, ṗ_y, p̈_x, p̈_y]`.
pub const NU: usize = 6;

/// Why a scenario cannot be linearised, or a block failed.
#[derive(Debug)]
pub enum LineariseError {
    /// The scenario file or its blocks.
    Scenario(ScenarioError),
    /// A model or block error.
    Model(MmError),
    /// The scenario uses something the linearisation does not cover (named).
    Unsupported(String),
}

impl std::fmt::Display for LineariseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LineariseError::Scenario(e) => write!(f, "{e}"),
            LineariseError::Model(e) => write!(f, "{e}"),
            LineariseError::Unsupported(m) => write!(f, "not linearisable: {m}"),
        }
    }
}

impl std::error::Error for LineariseError {}

impl From<ScenarioError> for LineariseError {
    fn from(e: ScenarioError) -> Self {
        LineariseError::Scenario(e)
    }
}

impl From<MmError> for LineariseError {
    fn from(e: MmError) -> Self {
        LineariseError::Model(e)
    }
}

/// The state of the closed loop: plant `q = [q1, q2, x_b]` (rad, rad, m), `v = q̇`, and the
/// resolver's planned base position `x̄_b` (m; equal to `q[2]` when the resolver measures
/// the base).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopState {
    /// Configuration `[q1, q2, x_b]`.
    pub q: Vector3<f64>,
    /// Velocity `[q̇1, q̇2, ẋ_b]`.
    pub v: Vector3<f64>,
    /// The resolver's base position x̄_b, m.
    pub xb_bar: f64,
}

impl LoopState {
    /// The state as `[q, v, x̄_b]` (the first `n` entries: 7, or 6 without the resolver).
    pub fn to_vec(&self, n: usize) -> Vec<f64> {
        let mut x: Vec<f64> = self.q.iter().chain(self.v.iter()).copied().collect();
        x.push(self.xb_bar);
        x.truncate(n);
        x
    }

    /// `self + δx` for a state increment of length 6 or 7 (with 6, `x̄_b` is kept, unless
    /// `measured`, where it follows `x_b`).
    pub fn plus(&self, dx: &[f64], measured: bool) -> LoopState {
        let mut s = *self;
        for i in 0..3 {
            s.q[i] += dx[i];
            s.v[i] += dx[3 + i];
        }
        if dx.len() > 6 {
            s.xb_bar += dx[6];
        }
        if measured {
            s.xb_bar = s.q[2];
        }
        s
    }
}

/// The reference input as `u = [p_x, p_y, ṗ_x, ṗ_y, p̈_x, p̈_y]`.
pub fn input_of(r: &TaskReference) -> [f64; NU] {
    [r.p.x, r.p.y, r.v.x, r.v.y, r.a.x, r.a.y]
}

/// `r + δu` for an increment of `u` ([`input_of`]'s order).
pub fn reference_plus(r: &TaskReference, du: &[f64; NU]) -> TaskReference {
    let mut o = *r;
    o.p.x += du[0];
    o.p.y += du[1];
    o.v.x += du[2];
    o.v.y += du[3];
    o.a.x += du[4];
    o.a.y += du[5];
    o
}

/// What the linearisation needs to know of a planar scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Geometry (l1, l2, d, h).
    pub model: PlanarModel,
    /// Mass properties (Eq. 3.7-3.11).
    pub inertials: PlanarInertials,
    /// Gravity along −y_W, m/s².
    pub gravity: f64,
    /// The motion controller's gains (Eq. 4.8).
    pub gains: IdGains,
    /// The resolver's ρ map.
    pub map: PlanarRhoMap,
    /// The resolver's band.
    pub band: Band,
    /// Whether the resolver measures the base (`measured_base = true`) or keeps its plan.
    pub measured_base: bool,
    /// Control period, s.
    pub control_dt: f64,
    /// Largest physics step, s.
    pub physics_dt: f64,
    /// The plant's integrator.
    pub method: Method,
    /// The scenario's initial state (the resolver's x̄_b starts at the measured x_b).
    pub initial: LoopState,
}

impl LoopConfig {
    /// Dimension of the state: 7 (with the resolver's x̄_b) or 6.
    pub fn nx(&self) -> usize {
        if self.measured_base {
            6
        } else {
            7
        }
    }
}

fn unsupported(what: impl Into<String>) -> LineariseError {
    LineariseError::Unsupported(what.into())
}

/// Checks that the scenario is a free-space planar inverse-dynamics loop and extracts its
/// parameters; returns them with the model context the blocks are built on.
fn config_of(loaded: &LoadedScenario) -> Result<(LoopConfig, ModelCtx), LineariseError> {
    let s = &loaded.scenario;
    if s.model != ModelName::Planar3 {
        return Err(unsupported("model must be planar3"));
    }
    if !s.walls.is_empty() {
        return Err(unsupported(
            "walls (the linearisation is of free-space motion)",
        ));
    }
    if s.sensor != SensorConfig::default() {
        return Err(unsupported("a non-ideal force sensor"));
    }
    let c = &s.controller;
    if !c.observer.is::<NoObserver>() {
        return Err(unsupported("controller.observer must be none"));
    }
    if !c.force_law.is::<NoForceLaw>() {
        return Err(unsupported("controller.force_law must be none"));
    }
    if !(c.composer.is::<ParallelKind>() || c.composer.is::<PreResolutionKind>()) {
        return Err(unsupported("controller.composer"));
    }
    let (band, measured_base) = match c.resolver.config::<AnalyticKind>() {
        Some(r) => (r.band, r.measured_base),
        None => return Err(unsupported("controller.resolver must be analytic")),
    };
    let gains = match c.motion.config::<InverseDynamicsKind>() {
        Some(m) => IdGains {
            arm_kp: m.k_p,
            arm_kd: m.k_d,
            base_kp: m.base_k_p.unwrap_or(m.k_p),
            base_kd: m.base_k_d.unwrap_or(m.k_d),
        },
        None => return Err(unsupported("controller.motion must be inverse_dynamics")),
    };
    match s.plant.config::<DynamicKind>() {
        Some(DynamicConfig {
            q_min: None,
            q_max: None,
            v_max: None,
            effort_max: None,
            ..
        }) => {}
        _ => {
            return Err(unsupported(
                "plant must be dynamic without joint limits (they make the map non-smooth)",
            ))
        }
    }
    let file = loaded.file();
    let limits = c
        .resolver
        .declared()
        .rho_limits(true)
        .map_err(|error| ScenarioError::Model {
            file: file.clone(),
            key: "controller.resolver".into(),
            error,
        })?;
    let ctx = ModelCtx::build(s, &file, loaded.dir(), limits, s.plant.declared().gravity)?;
    let (model, dynamics, map) = match &ctx {
        ModelCtx::Planar {
            model,
            dynamics,
            map,
        } => (*model, *dynamics, *map),
        _ => return Err(unsupported("model must be planar3")),
    };
    let q0 = &s.initial.q;
    let v0 = s.initial.v.clone().unwrap_or_else(|| vec![0.0; 3]);
    if q0.len() != 3 || v0.len() != 3 {
        return Err(unsupported("initial.q and initial.v need 3 entries"));
    }
    let q = Vector3::new(q0[0], q0[1], q0[2]);
    let cfg = LoopConfig {
        model,
        inertials: *dynamics.inertials(),
        gravity: dynamics.g(),
        gains,
        map,
        band: if band {
            Band::Manipulability
        } else {
            Band::WorkspaceLimits
        },
        measured_base,
        control_dt: s.control_dt,
        physics_dt: s.physics_dt.unwrap_or(s.control_dt / 10.0),
        method: match s.integrator {
            IntegratorName::Rk4 => Method::Rk4,
            IntegratorName::SemiImplicitEuler => Method::SemiImplicitEuler,
        },
        initial: LoopState {
            q,
            v: Vector3::new(v0[0], v0[1], v0[2]),
            xb_bar: q[2],
        },
    };
    Ok((cfg, ctx))
}

/// The closed loop run by the simulator's own blocks (plant, resolver, composer, motion
/// controller of `mm_sim::blocks`, built from the scenario as `mm-sim run` builds them).
pub struct ClosedLoop {
    cfg: LoopConfig,
    plant: Box<dyn Plant + Send>,
    controller: BoxedController,
    trajectory: Box<dyn Trajectory>,
    meas: Measurement,
    out: ControllerOutput,
}

impl std::fmt::Debug for ClosedLoop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClosedLoop")
            .field("cfg", &self.cfg)
            .finish_non_exhaustive()
    }
}

impl ClosedLoop {
    /// Builds the blocks of `loaded`.
    ///
    /// # Errors
    /// [`LineariseError::Unsupported`] for a scenario that is not a free-space planar
    /// inverse-dynamics loop (walls, a force law or observer, a noisy sensor, joint limits,
    /// another model, resolver or motion controller); the blocks' errors.
    pub fn from_scenario(loaded: &LoadedScenario) -> Result<Self, LineariseError> {
        let (cfg, model) = config_of(loaded)?;
        let s = &loaded.scenario;
        let file = loaded.file();
        let trajectory = build_trajectory(&s.trajectory, loaded.dir()).map_err(|(key, m)| {
            ScenarioError::Invalid {
                file: file.clone(),
                key,
                message: m,
            }
        })?;
        let env = Environment::new(vec![]);
        let ctx = BuildCtx {
            file: &file,
            dir: loaded.dir(),
            initial: &s.initial,
            control_dt: s.control_dt,
            extensions: &s.extensions,
            robot_keys: s
                .robot
                .as_ref()
                .map_or(&mm_sim::registry::NO_EXTENSIONS, |r| &r.extensions),
            model: &model,
            env: &env,
            method: cfg.method,
            physics_dt: cfg.physics_dt,
            plant: None,
        };
        let (plant, controller) = build_blocks(s, &ctx)?;
        Ok(Self {
            cfg,
            plant,
            controller,
            trajectory,
            meas: Measurement::zeros(3, 3),
            out: ControllerOutput::new(CommandKind::Torque, 3, 3),
        })
    }

    /// The loop with another end-effector reference (e.g. [`Hold`] for an equilibrium).
    pub fn with_trajectory(mut self, trajectory: Box<dyn Trajectory>) -> Self {
        self.trajectory = trajectory;
        self
    }

    /// The scenario's parameters.
    pub fn config(&self) -> &LoopConfig {
        &self.cfg
    }

    /// The end-effector reference at `t` (s).
    ///
    /// # Errors
    /// NaN/inf `t`.
    pub fn reference(&self, t: f64) -> Result<TaskReference, MmError> {
        self.trajectory.sample(t)
    }

    /// The map `F`: one control period `dt` (s) from state `x` at time `t` under the
    /// reference `r`, through the scenario's controller and plant. The resolver starts from
    /// `x.xb_bar` (it is reset and given `x̄_b` as the measured base, which is what its
    /// `LastPlanned` mode does with a remembered plan).
    ///
    /// # Errors
    /// The blocks' errors (unreachable reference, non-finite state, …).
    pub fn step(
        &mut self,
        t: f64,
        dt: f64,
        x: &LoopState,
        r: &TaskReference,
    ) -> Result<LoopState, MmError> {
        self.plant.set_state(x.q.as_slice(), x.v.as_slice())?;
        self.meas.joints.q.copy_from(&x.q);
        self.meas.joints.v.copy_from(&x.v);
        let xb = if self.cfg.measured_base {
            x.q[2]
        } else {
            x.xb_bar
        };
        self.meas.base_pose = Vector3::new(xb, 0.0, 0.0);
        self.meas.force = self.plant.contact().f_WE;
        self.controller.reset();
        let reference = Reference::EndEffector(*r);
        let input = ControllerInput {
            reference: &reference,
            measurement: &self.meas,
        };
        self.controller.update(t, dt, &input, &mut self.out)?;
        self.plant.step(t, dt, &self.out.command)?;
        let s = self.plant.state();
        let q = Vector3::new(s.q[0], s.q[1], s.q[2]);
        Ok(LoopState {
            q,
            v: Vector3::new(s.v[0], s.v[1], s.v[2]),
            xb_bar: if self.cfg.measured_base {
                q[2]
            } else {
                self.out.split_resolved.base.p.x
            },
        })
    }

    /// Runs `steps` periods of `dt` from `x0` at `t0` under the scenario's reference;
    /// returns the states `x_0 … x_steps` (the loop `mm-sim run` runs, for `x0` the initial
    /// state and `t0 = 0`).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    pub fn run(
        &mut self,
        x0: &LoopState,
        t0: f64,
        dt: f64,
        steps: usize,
    ) -> Result<Vec<LoopState>, MmError> {
        let mut xs = Vec::with_capacity(steps + 1);
        xs.push(*x0);
        let mut x = *x0;
        for k in 0..steps {
            let t = t0 + k as f64 * dt;
            let r = self.reference(t)?;
            x = self.step(t, dt, &x, &r)?;
            xs.push(x);
        }
        Ok(xs)
    }
}

/// A reference that rests at one end-effector position (m, in W) for all time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold(pub Vector3<f64>);

impl Trajectory for Hold {
    fn sample(&self, t: f64) -> Result<TaskReference, MmError> {
        mm_core::validate::check_finite("t", &[t])?;
        Ok(TaskReference::at_rest(self.0))
    }

    fn duration(&self) -> Option<f64> {
        Some(0.0)
    }
}

/// A copy of `loaded` with both gains of the motion controller (K_P and K_D, arm and base
/// rows) multiplied by `scale`.
///
/// # Errors
/// [`LineariseError::Unsupported`] if the motion controller is not inverse dynamics or
/// `scale` is not finite and > 0.
pub fn with_gain_scale(
    loaded: &LoadedScenario,
    scale: f64,
) -> Result<LoadedScenario, LineariseError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(unsupported(format!("gain scale {scale} (must be > 0)")));
    }
    let mut l = loaded.clone();
    match l
        .scenario
        .controller
        .motion
        .config_mut::<InverseDynamicsKind>()
    {
        Some(m) => {
            m.base_k_p = Some(m.base_k_p.unwrap_or(m.k_p) * scale);
            m.base_k_d = Some(m.base_k_d.unwrap_or(m.k_d) * scale);
            m.k_p *= scale;
            m.k_d *= scale;
        }
        None => return Err(unsupported("controller.motion must be inverse_dynamics")),
    }
    Ok(l)
}

/// `gains` with every entry multiplied by `scale`.
pub fn scaled_gains(gains: &IdGains, scale: f64) -> IdGains {
    IdGains {
        arm_kp: gains.arm_kp * scale,
        arm_kd: gains.arm_kd * scale,
        base_kp: gains.base_kp * scale,
        base_kd: gains.base_kd * scale,
    }
}

/// The response of the loop to a state perturbation, simulated and predicted.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviationStudy {
    /// Simulated deviations `x'_k − x_k`, k = 0 … steps (each nx long), divided by the
    /// perturbation's scale.
    pub simulated: Vec<Vec<f64>>,
    /// `A_{k−1} ⋯ A_0 δx` with `A_j` at the nominal state of step j (time-varying).
    pub varying: Vec<Vec<f64>>,
    /// `A_0^k δx` with the Jacobian of the first point frozen.
    pub frozen: Vec<Vec<f64>>,
    /// The nominal states `x_0 … x_steps`.
    pub nominal: Vec<LoopState>,
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn rel_err(p: &[f64], s: &[f64]) -> f64 {
    let d: Vec<f64> = p.iter().zip(s).map(|(a, b)| a - b).collect();
    norm(&d) / norm(s)
}

impl DeviationStudy {
    /// Runs the loop from `x0` and from `x0 + eps · dx` (nx entries) for `steps` periods of
    /// `dt` from `t0` under the scenario's reference, and predicts the deviation from the
    /// Jacobians `A` of `lin`.
    ///
    /// # Errors
    /// `dx` of the wrong length or `eps ≤ 0`; the blocks' and the linearisation's errors.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        cl: &mut ClosedLoop,
        lin: &mut Linearisation,
        x0: &LoopState,
        dx: &[f64],
        eps: f64,
        t0: f64,
        dt: f64,
        steps: usize,
    ) -> Result<Self, MmError> {
        let nx = lin.config().nx();
        mm_core::validate::check_len("dx", dx.len(), nx)?;
        mm_core::validate::check_positive("eps", eps)?;
        let measured = lin.config().measured_base;
        let scaled: Vec<f64> = dx.iter().map(|d| d * eps).collect();
        let nominal = cl.run(x0, t0, dt, steps)?;
        let perturbed = cl.run(&x0.plus(&scaled, measured), t0, dt, steps)?;
        let simulated: Vec<Vec<f64>> = nominal
            .iter()
            .zip(&perturbed)
            .map(|(a, b)| {
                let (a, b) = (a.to_vec(nx), b.to_vec(nx));
                b.iter().zip(&a).map(|(p, n)| (p - n) / eps).collect()
            })
            .collect();
        let mut varying = vec![dx.to_vec()];
        let mut frozen = vec![dx.to_vec()];
        let mut a0 = DMatrix::zeros(nx, nx);
        for (k, x) in nominal.iter().take(steps).enumerate() {
            let r = cl.reference(t0 + k as f64 * dt)?;
            lin.jacobians(x, &r, dt)?;
            if k == 0 {
                a0.copy_from(lin.a());
            }
            let v = lin.a() * mm_core::na::DVector::from_column_slice(&varying[k]);
            varying.push(v.iter().copied().collect());
            let f = &a0 * mm_core::na::DVector::from_column_slice(&frozen[k]);
            frozen.push(f.iter().copied().collect());
        }
        Ok(Self {
            simulated,
            varying,
            frozen,
            nominal,
        })
    }

    /// Largest relative error `‖pred_k − sim_k‖ / ‖sim_k‖` over k = 1 … steps of the
    /// time-varying prediction.
    pub fn max_rel_error_varying(&self) -> f64 {
        (1..self.simulated.len())
            .map(|k| rel_err(&self.varying[k], &self.simulated[k]))
            .fold(0.0, f64::max)
    }

    /// The same for the frozen `A^k δx`.
    pub fn max_rel_error_frozen(&self) -> f64 {
        (1..self.simulated.len())
            .map(|k| rel_err(&self.frozen[k], &self.simulated[k]))
            .fold(0.0, f64::max)
    }

    /// Relative error of the time-varying prediction at step k.
    pub fn rel_error_varying(&self, k: usize) -> f64 {
        rel_err(&self.varying[k], &self.simulated[k])
    }

    /// Relative error of the frozen prediction at step k.
    pub fn rel_error_frozen(&self, k: usize) -> f64 {
        rel_err(&self.frozen[k], &self.simulated[k])
    }

    /// `‖δx_steps‖ / ‖δx_0‖` of the simulation (Euclidean norm of the mixed-unit state).
    pub fn growth(&self) -> f64 {
        norm(&self.simulated[self.simulated.len() - 1]) / norm(&self.simulated[0])
    }
}

/// End-effector position error `|p_WE(q) − p_ref|` (m) of a state under a reference.
///
/// # Errors
/// NaN/inf `q`.
pub fn ee_error(model: &PlanarModel, x: &LoopState, r: &TaskReference) -> Result<f64, MmError> {
    let p = model.fk(&[x.q[0], x.q[1], x.q[2]])?;
    Ok((p.x - r.p.x).hypot(p.y - r.p.y))
}
