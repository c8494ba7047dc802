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
//!   ([`mm_dynamics::aba_derivatives`]) on the URDF tree of the same robot (written from the
//!   scenario's `[planar]` parameters), at every integrator stage;
//! * **integrator** — the exact chain rule through the stages of RK4 (or of semi-implicit
//!   Euler) and the substeps: a tangent matrix is propagated with the state;
//! * **controller** — `∂τ/∂q = ∂RNEA/∂q + M ∂α/∂q`, `∂τ/∂q̇ = ∂RNEA/∂q̇ + M ∂α/∂q̇`,
//!   `∂τ/∂(split) = M ∂α/∂(split)` with the analytical RNEA derivatives
//!   ([`mm_dynamics::rnea_derivatives`]); `∂α/∂x` by the exact chain rule of the closed-form
//!   task kinematics of the two-link arm (`p_AE`, `J_A`, `J̇_A q̇` are sums of the rotating
//!   link vectors `l_i (cos φ_i, sin φ_i)`, `φ_1 = q1`, `φ_2 = q1 + q2`, whose derivatives
//!   are the perpendicular vectors) and of the linear solve `J_A α = b`
//!   (`∂α = J_A⁻¹ (∂b − ∂J_A α)`);
//! * **resolver** — the exact chain rule of its piecewise map: inside the manipulability
//!   band it is affine (`ρ = x − d − x̄_b`: the arm takes the EE reference, the base holds
//!   `x̄_b`, so `x̄_b` is kept: `∂x̄_b'/∂x̄_b = 1`); on a band edge `ρ = b(y)` it no longer
//!   depends on `x̄_b`, and `B` would need the edge's third height derivative (for
//!   `∂ρ̈/∂y`), which the band jets do not provide, so there only `A` is computed;
//! * **composer** — the parallel composition with `p_f = 0` is the identity while ρ is
//!   inside the workspace limits (the band lies inside them).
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
//! [`DerivativesData`]); the analysis helpers ([`eigenvalues`], [`margin`]) allocate.
#![allow(non_snake_case)]

use mm_core::na::{Complex, DMatrix, Matrix2, Matrix3, SMatrix, Schur, Vector2, Vector3};
use mm_core::{
    CommandKind, ControllerInput, ControllerOutput, Measurement, MmError, Reference, TaskReference,
};
use mm_dynamics::{aba_derivatives, rnea_derivatives, DerivativesData};
use mm_kinematics::rho::{values, EdgeJet};
use mm_kinematics::tree::Model;
use mm_kinematics::{PlanarInertials, PlanarModel, PlanarRhoMap};
use mm_redundancy::{Band, BaseReference, PlanarAnalyticResolver};
use mm_sim::blocks::{BuildCtx, ModelCtx};
use mm_sim::environment::Environment;
use mm_sim::integrator::Method;
use mm_sim::plant::Plant;
use mm_sim::run::{build_trajectory, BoxedController};
use mm_sim::scenario::{
    ComposerConfig, ForceLawConfig, IntegratorName, LoadedScenario, ModelName, MotionConfig,
    ObserverConfig, PlantConfig, ResolverConfig, ScenarioError, SensorConfig,
};
use mm_sim::trajectory::Trajectory;

pub use mm_core::motion::IdGains;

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
    if !matches!(c.observer, ObserverConfig::None {}) {
        return Err(unsupported("controller.observer must be none"));
    }
    if !matches!(c.force_law, ForceLawConfig::None {}) {
        return Err(unsupported("controller.force_law must be none"));
    }
    if !matches!(
        c.composer,
        ComposerConfig::Parallel {} | ComposerConfig::PreResolution {}
    ) {
        return Err(unsupported("controller.composer"));
    }
    let (band, measured_base) = match c.resolver {
        ResolverConfig::Analytic {
            band,
            measured_base,
            ..
        } => (band, measured_base),
        _ => return Err(unsupported("controller.resolver must be analytic")),
    };
    let gains = match c.motion {
        MotionConfig::InverseDynamics {
            k_p,
            k_d,
            base_k_p,
            base_k_d,
            ..
        } => IdGains {
            arm_kp: k_p,
            arm_kd: k_d,
            base_kp: base_k_p.unwrap_or(k_p),
            base_kd: base_k_d.unwrap_or(k_d),
        },
        _ => return Err(unsupported("controller.motion must be inverse_dynamics")),
    };
    match s.plant {
        PlantConfig::Dynamic {
            q_min: None,
            q_max: None,
            v_max: None,
            effort_max: None,
            ..
        } => {}
        _ => {
            return Err(unsupported(
                "plant must be dynamic without joint limits (they make the map non-smooth)",
            ))
        }
    }
    let file = loaded.file();
    let limits = c
        .resolver
        .rho_limits(true)
        .map_err(|error| ScenarioError::Model {
            file: file.clone(),
            key: "controller.resolver".into(),
            error,
        })?;
    let ctx = ModelCtx::build(s, &file, loaded.dir(), limits, s.plant.gravity())?;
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
    plant: Box<dyn Plant>,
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
            scenario: s,
            model: &model,
            env: &env,
        };
        let plant = s.plant.build(&ctx, cfg.method, cfg.physics_dt)?;
        let c = &s.controller;
        let controller = mm_core::Controller::new(
            c.resolver.build(&ctx)?,
            c.observer.build(&ctx)?,
            c.force_law.build(&ctx)?,
            c.composer.build(&ctx)?,
            c.motion.build(&ctx, &plant.v_max, &plant.a_max)?,
        );
        Ok(Self {
            cfg,
            plant: plant.plant,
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

/// Which piece of the resolver's map is active at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SplitBranch {
    /// ρ inside the band: the arm takes the EE reference, the base holds x̄_b.
    InBand,
    /// ρ at the lower band edge (the base follows).
    LowerEdge,
    /// ρ at the upper band edge.
    UpperEdge,
}

/// What [`Linearisation::jacobians`] found at the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointInfo {
    /// The resolver's branch.
    pub branch: SplitBranch,
    /// The commanded reach ρ, m.
    pub rho: f64,
    /// Whether [`Linearisation::b`] holds `B` (not on a band edge).
    pub has_b: bool,
    /// Number of physics substeps per period.
    pub substeps: usize,
}

/// Indices of the split vector `S = [p_AE,d (2), ṗ_AE,d (2), p̈_AE,d (2), x_b,d, ẋ_b,d, ẍ_b,d]`.
const AP: usize = 0;
const AV: usize = 2;
const AA: usize = 4;
const BP: usize = 6;
const BV: usize = 7;
const BA: usize = 8;

/// Seeds of the tangent: `[δq (3), δv (3), δx̄_b, δu (6)]`.
const NS: usize = 13;
const XB: usize = 6;
const U0: usize = 7;

type Tangent = SMatrix<f64, 3, NS>;

/// The split and its derivatives.
struct SplitJet {
    s: [f64; 9],
    /// `∂S/∂x̄_b`.
    ds_dxb: [f64; 9],
    /// `∂S/∂u` (9 × 6).
    ds_du: SMatrix<f64, 9, NU>,
    /// The next x̄_b and its derivatives.
    xb_next_dxb: f64,
    xb_next_du: [f64; NU],
    branch: SplitBranch,
    rho: f64,
}

/// The linearisation of the closed loop (see the module docs).
#[derive(Debug, Clone)]
pub struct Linearisation {
    cfg: LoopConfig,
    tree: Model,
    /// Thesis coordinate `i` is tree coordinate `perm[i]`.
    perm: [usize; 3],
    deriv: DerivativesData,
    resolver: PlanarAnalyticResolver,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
}

/// The URDF tree of the planar robot with geometry `model` and masses `p` (base-first:
/// prismatic `base_x_joint` along x, revolute `shoulder_joint` at `(d, h)` and
/// `elbow_joint` at `l1` along link 1, both about z; the robot moves in the x-y plane).
pub fn planar_urdf(model: &PlanarModel, p: &PlanarInertials) -> String {
    let (l1, l2, d, h) = (model.l1(), model.l2(), model.d(), model.h());
    let link = |name: &str, m: f64, c: f64, i: f64| {
        format!(
            r#"  <link name="{name}">
    <inertial>
      <origin xyz="{c} 0 0" rpy="0 0 0"/>
      <mass value="{m}"/>
      <inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/>
    </inertial>
  </link>
"#
        )
    };
    let joint = |name: &str, parent: &str, child: &str, x: f64, y: f64| {
        format!(
            r#"  <joint name="{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{x} {y} 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1000" upper="1000" effort="1" velocity="1"/>
  </joint>
"#
        )
    };
    format!(
        r#"<?xml version="1.0"?>
<robot name="planar3_of_scenario">
  <link name="world"/>
  <joint name="base_x_joint" type="prismatic">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000000" upper="1000000" effort="1" velocity="1"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="{m0}"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
{j1}{k1}{j2}{k2}  <joint name="ee_joint" type="fixed">
    <parent link="link2"/>
    <child link="ee_link"/>
    <origin xyz="{l2} 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee_link"/>
</robot>
"#,
        m0 = p.m0,
        j1 = joint("shoulder_joint", "base_link", "link1", d, h),
        k1 = link("link1", p.m1, p.c1, p.i1),
        j2 = joint("elbow_joint", "link1", "link2", l1, 0.0),
        k2 = link("link2", p.m2, p.c2, p.i2),
    )
}

/// Number of physics substeps of a control period (the plant's rule).
pub fn substeps(dt: f64, physics_dt: f64) -> usize {
    ((dt / physics_dt) - 1e-9).ceil().max(1.0) as usize
}

/// Rotating link vectors of the two-link arm at `q`: `u_i = (cos φ_i, sin φ_i)`,
/// `n_i = (−sin φ_i, cos φ_i)` for `φ_1 = q1`, `φ_2 = q1 + q2`, scaled by `l_i`.
struct Links {
    u: [Vector2<f64>; 2],
    n: [Vector2<f64>; 2],
}

impl Links {
    fn of(model: &PlanarModel, q: &Vector3<f64>) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (l1, l2) = (model.l1(), model.l2());
        Self {
            u: [
                Vector2::new(l1 * c1, l1 * s1),
                Vector2::new(l2 * c12, l2 * s12),
            ],
            n: [
                Vector2::new(-l1 * s1, l1 * c1),
                Vector2::new(-l2 * s12, l2 * c12),
            ],
        }
    }

    /// `∂φ_i/∂q_j` (1 or 0; the base coordinate moves no angle).
    fn s(i: usize, j: usize) -> f64 {
        match (i, j) {
            (_, 0) => 1.0,
            (1, 1) => 1.0,
            _ => 0.0,
        }
    }

    /// Angular rates `Ω_i(w) = Σ_j ∂φ_i/∂q_j w_j`.
    fn rates(w: &Vector3<f64>) -> [f64; 2] {
        [w[0], w[0] + w[1]]
    }

    /// `J_A` (2 × 2, arm columns).
    fn jacobian(&self) -> Matrix2<f64> {
        let c0 = self.n[0] + self.n[1];
        Matrix2::new(c0.x, self.n[1].x, c0.y, self.n[1].y)
    }

    /// `∂(J_A w)/∂q_j = −Σ_i u_i Ω_i(w) ∂φ_i/∂q_j`.
    fn d_jw_dq(&self, w: &Vector3<f64>, j: usize) -> Vector2<f64> {
        let o = Self::rates(w);
        -(self.u[0] * (o[0] * Self::s(0, j)) + self.u[1] * (o[1] * Self::s(1, j)))
    }

    /// `J̇_A v = −Σ_i u_i Ω_i(v)²`.
    fn jdot_v(&self, v: &Vector3<f64>) -> Vector2<f64> {
        let o = Self::rates(v);
        -(self.u[0] * (o[0] * o[0]) + self.u[1] * (o[1] * o[1]))
    }

    /// `∂(J̇_A v)/∂q_j = −Σ_i n_i Ω_i(v)² ∂φ_i/∂q_j`.
    fn d_jdotv_dq(&self, v: &Vector3<f64>, j: usize) -> Vector2<f64> {
        let o = Self::rates(v);
        -(self.n[0] * (o[0] * o[0] * Self::s(0, j)) + self.n[1] * (o[1] * o[1] * Self::s(1, j)))
    }

    /// `∂(J̇_A v)/∂v_j = −2 Σ_i u_i Ω_i(v) ∂φ_i/∂q_j`.
    fn d_jdotv_dv(&self, v: &Vector3<f64>, j: usize) -> Vector2<f64> {
        let o = Self::rates(v);
        -(self.u[0] * (2.0 * o[0] * Self::s(0, j)) + self.u[1] * (2.0 * o[1] * Self::s(1, j)))
    }
}

impl Linearisation {
    /// The linearisation of the loop `cfg` (builds the URDF tree of its robot).
    ///
    /// # Errors
    /// The tree does not build (invalid parameters).
    pub fn new(cfg: &LoopConfig) -> Result<Self, MmError> {
        let text = planar_urdf(&cfg.model, &cfg.inertials);
        let tree = Model::from_urdf_str(&text, "planar3 of the scenario")
            .map_err(|_| MmError::Unsupported("the planar parameters give no valid URDF tree"))?;
        let idx = |name: &str| -> Result<usize, MmError> {
            let id = tree
                .joint_id(name)
                .map_err(|_| MmError::Unsupported("planar tree joint missing"))?;
            Ok(tree.joint_body(id).idx_v())
        };
        let perm = [
            idx("shoulder_joint")?,
            idx("elbow_joint")?,
            idx("base_x_joint")?,
        ];
        let deriv = DerivativesData::with_gravity(&tree, Vector3::new(0.0, -cfg.gravity, 0.0))?;
        let base_ref = if cfg.measured_base {
            BaseReference::Measured
        } else {
            BaseReference::LastPlanned
        };
        let nx = cfg.nx();
        Ok(Self {
            cfg: *cfg,
            resolver: PlanarAnalyticResolver::new(cfg.map, base_ref, cfg.band),
            tree,
            perm,
            deriv,
            a: DMatrix::zeros(nx, nx),
            b: DMatrix::zeros(nx, NU),
        })
    }

    /// The loop's parameters.
    pub fn config(&self) -> &LoopConfig {
        &self.cfg
    }

    /// Replaces the motion controller's gains (for gain-margin studies).
    ///
    /// # Errors
    /// Negative or non-finite gains.
    pub fn set_gains(&mut self, gains: IdGains) -> Result<(), MmError> {
        for (name, g) in [
            ("arm_kp", gains.arm_kp),
            ("arm_kd", gains.arm_kd),
            ("base_kp", gains.base_kp),
            ("base_kd", gains.base_kd),
        ] {
            mm_core::validate::check_non_negative(name, g)?;
        }
        self.cfg.gains = gains;
        Ok(())
    }

    /// `A = ∂F/∂x` of the last [`jacobians`](Self::jacobians) (nx × nx, state order of the
    /// module docs).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// `B = ∂F/∂u` of the last [`jacobians`](Self::jacobians) (nx × 6), `None` on a band
    /// edge (see the module docs).
    pub fn b(&self, info: &PointInfo) -> Option<&DMatrix<f64>> {
        info.has_b.then_some(&self.b)
    }

    fn to_tree(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let mut t = Vector3::zeros();
        for i in 0..3 {
            t[self.perm[i]] = x[i];
        }
        t
    }

    fn vec_from_tree(&self, t: &[f64]) -> Vector3<f64> {
        Vector3::from_fn(|i, _| t[self.perm[i]])
    }

    fn mat_from_tree(&self, t: &DMatrix<f64>) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| t[(self.perm[i], self.perm[j])])
    }

    /// The resolver's split at `(u, x̄_b)` and its derivatives (module docs).
    fn split(&self, r: &TaskReference, xb_bar: f64) -> Result<SplitJet, MmError> {
        mm_core::validate::check_finite("x̄_b", &[xb_bar])?;
        r.check_finite()?;
        let (x, y) = (r.p.x, r.p.y);
        let jets = self.resolver.interval_jet(y)?;
        let band = values(jets);
        let d = self.cfg.model.d();
        let free = x - d - xb_bar;
        let mut ds_du = SMatrix::<f64, 9, NU>::zeros();
        let mut ds_dxb = [0.0; 9];
        // Rows that are the same on every branch: p_AE,d,y = y − h, ṗ_AE,d,y, p̈_AE,d,y.
        ds_du[(AP + 1, 1)] = 1.0;
        ds_du[(AV + 1, 3)] = 1.0;
        ds_du[(AA + 1, 5)] = 1.0;
        let (rho, rho_d, rho_dd, branch, xb_next_dxb, mut xb_next_du) =
            if free < band[0] || free > band[1] {
                let upper = free > band[1];
                let EdgeJet { value: b, d1, d2 } = jets[usize::from(upper)];
                let (vy, ay) = (r.v.y, r.a.y);
                // ρ = b(y), ρ̇ = b′ ẏ, ρ̈ = b″ ẏ² + b′ ÿ; x_b = x − ρ − d. ∂ρ̈/∂y (needs b‴)
                // is left out: B is not reported on an edge.
                ds_du[(AP, 1)] = d1;
                ds_du[(AV, 1)] = d2 * vy;
                ds_du[(AV, 3)] = d1;
                ds_du[(AA, 3)] = 2.0 * d2 * vy;
                ds_du[(AA, 5)] = d1;
                ds_du[(BP, 0)] = 1.0;
                ds_du[(BP, 1)] = -d1;
                ds_du[(BV, 1)] = -d2 * vy;
                ds_du[(BV, 2)] = 1.0;
                ds_du[(BV, 3)] = -d1;
                ds_du[(BA, 3)] = -2.0 * d2 * vy;
                ds_du[(BA, 4)] = 1.0;
                ds_du[(BA, 5)] = -d1;
                let branch = if upper {
                    SplitBranch::UpperEdge
                } else {
                    SplitBranch::LowerEdge
                };
                let du = [1.0, -d1, 0.0, 0.0, 0.0, 0.0];
                (b, d1 * vy, d2 * vy * vy + d1 * ay, branch, 0.0, du)
            } else {
                // ρ = x − d − x̄_b: the arm takes the EE reference, the base holds x̄_b.
                ds_du[(AP, 0)] = 1.0;
                ds_du[(AV, 2)] = 1.0;
                ds_du[(AA, 4)] = 1.0;
                ds_dxb[AP] = -1.0;
                ds_dxb[BP] = 1.0;
                (free, r.v.x, r.a.x, SplitBranch::InBand, 1.0, [0.0; NU])
            };
        let p_AE = self.cfg.map.arm_target(&Vector2::new(x, y), rho)?;
        let x_b = self.cfg.map.base_of_rho(x, rho)?;
        if self.cfg.measured_base {
            xb_next_du = [0.0; NU];
        }
        Ok(SplitJet {
            s: [
                p_AE.x,
                p_AE.y,
                rho_d,
                r.v.y,
                rho_dd,
                r.a.y,
                x_b,
                r.v.x - rho_d,
                r.a.x - rho_dd,
            ],
            ds_dxb,
            ds_du,
            xb_next_dxb,
            xb_next_du,
            branch,
            rho,
        })
    }

    /// `(q̈, ∂q̈/∂q, ∂q̈/∂v, M⁻¹)` of the plant at `(q, v, τ)` (thesis order) by the ABA
    /// derivatives.
    fn forward(
        &mut self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        tau: &Vector3<f64>,
    ) -> Result<(Vector3<f64>, Matrix3<f64>, Matrix3<f64>, Matrix3<f64>), MmError> {
        let (qt, vt, tt) = (self.to_tree(q), self.to_tree(v), self.to_tree(tau));
        aba_derivatives(
            &self.tree,
            &mut self.deriv,
            qt.as_slice(),
            vt.as_slice(),
            tt.as_slice(),
        )?;
        Ok((
            self.vec_from_tree(self.deriv.qdd().as_slice()),
            self.mat_from_tree(self.deriv.dqdd_dq()),
            self.mat_from_tree(self.deriv.dqdd_dv()),
            self.mat_from_tree(self.deriv.dqdd_dtau()),
        ))
    }

    /// Tangent of the stage derivative: `[dq̇; dq̈] = [dv; Aq dq + Av dv + M⁻¹ dτ]`.
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &mut self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        tau: &Vector3<f64>,
        dq: &Tangent,
        dv: &Tangent,
        dtau: &Tangent,
    ) -> Result<(Vector3<f64>, Tangent), MmError> {
        let (a, aq, av, minv) = self.forward(q, v, tau)?;
        Ok((a, aq * dq + av * dv + minv * dtau))
    }

    /// Computes `A` (and `B` off the band edges) of the loop at state `x` under the
    /// reference `r` for the control period `dt` (s) with the configured gains. The state
    /// and input orders are those of the module docs.
    ///
    /// # Errors
    /// Non-finite inputs, `dt ≤ 0`, an unreachable reference height, a (near-)singular arm
    /// (the controller's damped least squares is not linearised), model errors.
    pub fn jacobians(
        &mut self,
        x: &LoopState,
        r: &TaskReference,
        dt: f64,
    ) -> Result<PointInfo, MmError> {
        mm_core::validate::check_positive("dt", dt)?;
        mm_core::validate::check_finite("q", x.q.as_slice())?;
        mm_core::validate::check_finite("v", x.v.as_slice())?;
        let measured = self.cfg.measured_base;
        let xb = if measured { x.q[2] } else { x.xb_bar };
        let sp = self.split(r, xb)?;
        let g = self.cfg.gains;
        let (q, v) = (x.q, x.v);

        // Controller: α and its derivatives (seeds [q, v, x̄_b, u]).
        let links = Links::of(&self.cfg.model, &q);
        let J = links.jacobian();
        let scale = J.amax().max(1.0);
        let det = J.determinant();
        let p1 = J[(0, 0)].abs().max(J[(1, 0)].abs());
        let pivot = if p1 > 0.0 {
            p1.min(det.abs() / p1) / scale
        } else {
            0.0
        };
        // The controller's LU threshold (below it: damped least squares).
        if !(pivot >= 1e-6) {
            return Err(MmError::Singular {
                what: "linearisation: arm Jacobian (the controller would use damped least squares)",
                measure: pivot,
            });
        }
        let Jinv = J.try_inverse().ok_or(MmError::Singular {
            what: "linearisation: arm Jacobian",
            measure: det,
        })?;
        let p = links.u[0] + links.u[1];
        let jv = J * Vector2::new(v[0], v[1]);
        let jdv = links.jdot_v(&v);
        let s = &sp.s;
        let rhs = Vector2::new(
            s[AA] + g.arm_kp * (s[AP] - p.x) + g.arm_kd * (s[AV] - jv.x) - jdv.x,
            s[AA + 1] + g.arm_kp * (s[AP + 1] - p.y) + g.arm_kd * (s[AV + 1] - jv.y) - jdv.y,
        );
        let al = Jinv * rhs;
        let alpha = Vector3::new(
            al.x,
            al.y,
            s[BA] + g.base_kp * (s[BP] - q[2]) + g.base_kd * (s[BV] - v[2]),
        );
        // ∂α/∂seed (3 × NS).
        let mut dalpha = Tangent::zeros();
        for j in 0..3 {
            let jcol = if j < 2 {
                J.column(j).into_owned()
            } else {
                Vector2::zeros()
            };
            let drhs_q =
                -jcol * g.arm_kp - links.d_jw_dq(&v, j) * g.arm_kd - links.d_jdotv_dq(&v, j);
            let da_q = Jinv * (drhs_q - links.d_jw_dq(&alpha, j));
            let drhs_v = -jcol * g.arm_kd - links.d_jdotv_dv(&v, j);
            let da_v = Jinv * drhs_v;
            for r in 0..2 {
                dalpha[(r, j)] = da_q[r];
                dalpha[(r, 3 + j)] = da_v[r];
            }
        }
        dalpha[(2, 2)] = -g.base_kp;
        dalpha[(2, 5)] = -g.base_kd;
        // ∂α/∂S (3 × 9), then through the split.
        let mut da_ds = SMatrix::<f64, 3, 9>::zeros();
        for c in 0..2 {
            let col = Jinv.column(c);
            for r in 0..2 {
                da_ds[(r, AP + c)] = col[r] * g.arm_kp;
                da_ds[(r, AV + c)] = col[r] * g.arm_kd;
                da_ds[(r, AA + c)] = col[r];
            }
        }
        da_ds[(2, BP)] = g.base_kp;
        da_ds[(2, BV)] = g.base_kd;
        da_ds[(2, BA)] = 1.0;
        let da_dxb = da_ds * SMatrix::<f64, 9, 1>::from_column_slice(&sp.ds_dxb);
        let da_du = da_ds * sp.ds_du;
        let xb_col = if measured { 2 } else { XB };
        for r in 0..3 {
            dalpha[(r, xb_col)] += da_dxb[r];
            for c in 0..NU {
                dalpha[(r, U0 + c)] = da_du[(r, c)];
            }
        }

        // τ = RNEA(q, v, α): dτ = ∂τ/∂q dq + ∂τ/∂v dv + M dα.
        let (qt, vt, at) = (self.to_tree(&q), self.to_tree(&v), self.to_tree(&alpha));
        rnea_derivatives(
            &self.tree,
            &mut self.deriv,
            qt.as_slice(),
            vt.as_slice(),
            at.as_slice(),
        )?;
        let tau = self.vec_from_tree(self.deriv.tau().as_slice());
        let dtau_dq = self.mat_from_tree(self.deriv.dtau_dq());
        let dtau_dv = self.mat_from_tree(self.deriv.dtau_dv());
        let m = self.mat_from_tree(self.deriv.dtau_da());
        let mut dtau = m * dalpha;
        for i in 0..3 {
            for j in 0..3 {
                dtau[(i, j)] += dtau_dq[(i, j)];
                dtau[(i, 3 + j)] += dtau_dv[(i, j)];
            }
        }

        // Plant: the integrator's stages with the tangent, τ held.
        let n = substeps(dt, self.cfg.physics_dt);
        let hs = dt / n as f64;
        let (mut qk, mut vk) = (q, v);
        let mut dq = Tangent::zeros();
        let mut dv = Tangent::zeros();
        for i in 0..3 {
            dq[(i, i)] = 1.0;
            dv[(i, 3 + i)] = 1.0;
        }
        for _ in 0..n {
            match self.cfg.method {
                Method::SemiImplicitEuler => {
                    let (a, da) = self.stage(&qk, &vk, &tau, &dq, &dv, &dtau)?;
                    vk += a * hs;
                    dv += da * hs;
                    qk += vk * hs;
                    dq += dv * hs;
                }
                Method::Rk4 => {
                    let (a1, da1) = self.stage(&qk, &vk, &tau, &dq, &dv, &dtau)?;
                    let (k1q, dk1q) = (vk, dv);
                    let c = 0.5 * hs;
                    let (q2, v2) = (qk + k1q * c, vk + a1 * c);
                    let (dq2, dv2) = (dq + dk1q * c, dv + da1 * c);
                    let (a2, da2) = self.stage(&q2, &v2, &tau, &dq2, &dv2, &dtau)?;
                    let (q3, v3) = (qk + v2 * c, vk + a2 * c);
                    let (dq3, dv3) = (dq + dv2 * c, dv + da2 * c);
                    let (a3, da3) = self.stage(&q3, &v3, &tau, &dq3, &dv3, &dtau)?;
                    let (q4, v4) = (qk + v3 * hs, vk + a3 * hs);
                    let (dq4, dv4) = (dq + dv3 * hs, dv + da3 * hs);
                    let (a4, da4) = self.stage(&q4, &v4, &tau, &dq4, &dv4, &dtau)?;
                    let h6 = hs / 6.0;
                    qk += (k1q + v2 * 2.0 + v3 * 2.0 + v4) * h6;
                    vk += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * h6;
                    dq += (dk1q + dv2 * 2.0 + dv3 * 2.0 + dv4) * h6;
                    dv += (da1 + da2 * 2.0 + da3 * 2.0 + da4) * h6;
                }
            }
        }

        // Assemble A (nx × nx) and B (nx × 6).
        let nx = self.cfg.nx();
        for i in 0..3 {
            for j in 0..nx {
                self.a[(i, j)] = dq[(i, j)];
                self.a[(3 + i, j)] = dv[(i, j)];
            }
            for c in 0..NU {
                self.b[(i, c)] = dq[(i, U0 + c)];
                self.b[(3 + i, c)] = dv[(i, U0 + c)];
            }
        }
        if !measured {
            for j in 0..6 {
                self.a[(6, j)] = 0.0;
            }
            self.a[(6, 6)] = sp.xb_next_dxb;
            for c in 0..NU {
                self.b[(6, c)] = sp.xb_next_du[c];
            }
        }
        let has_b = sp.branch == SplitBranch::InBand;
        Ok(PointInfo {
            branch: sp.branch,
            rho: sp.rho,
            has_b,
            substeps: n,
        })
    }
}

/// Eigenvalues of a square matrix, sorted by modulus (largest first), then by real and
/// imaginary part.
///
/// By nalgebra's real Schur decomposition; its shifted QR iteration has no exceptional
/// shifts and can stall on exactly structured matrices (such as the closed form's
/// `A_d ⊗ I₃`), so on a stall the decomposition is retried on `Q A Qᵀ` for a fixed
/// pseudo-random orthogonal `Q` (a similarity: the same eigenvalues, backward stable).
///
/// # Errors
/// [`MmError::DimensionMismatch`] for a non-square matrix, [`MmError::NonFinite`] for
/// NaN/inf entries, [`MmError::Solver`] if no attempt converges.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, MmError> {
    let n = a.nrows();
    mm_core::validate::check_len("A.ncols (square)", a.ncols(), n)?;
    mm_core::validate::check_finite("A", a.as_slice())?;
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
    };
    for attempt in 0..5 {
        let m = if attempt == 0 {
            a.clone()
        } else {
            let q = DMatrix::from_fn(n, n, |_, _| next()).qr().q();
            &q * a * q.transpose()
        };
        if let Some(schur) = Schur::try_new(m, f64::EPSILON, 10_000) {
            let (_, t) = schur.unpack();
            let mut e = quasi_triangular_eigenvalues(&t);
            if e.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                sort_spectrum(&mut e);
                return Ok(e);
            }
        }
    }
    Err(MmError::Solver("Schur decomposition did not converge"))
}

/// Eigenvalues of a real quasi-triangular (Schur) matrix: its 1 × 1 diagonal entries and
/// the roots of its 2 × 2 diagonal blocks (with a complex square root, so a block with real
/// roots gives them too).
fn quasi_triangular_eigenvalues(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = t.nrows();
    let mut e = Vec::with_capacity(n);
    let mut m = 0;
    while m < n {
        if m + 1 < n && t[(m + 1, m)] != 0.0 {
            let (a, b, c, d) = (t[(m, m)], t[(m, m + 1)], t[(m + 1, m)], t[(m + 1, m + 1)]);
            let half = 0.5 * (a + d);
            let disc = Complex::new(0.25 * (a - d) * (a - d) + b * c, 0.0).sqrt();
            e.push(Complex::new(half, 0.0) + disc);
            e.push(Complex::new(half, 0.0) - disc);
            m += 2;
        } else {
            e.push(Complex::new(t[(m, m)], 0.0));
            m += 1;
        }
    }
    e
}

/// Sorts by modulus (largest first), then by real and imaginary part.
fn sort_spectrum(e: &mut [Complex<f64>]) {
    e.sort_by(|x, y| {
        y.norm()
            .total_cmp(&x.norm())
            .then(y.re.total_cmp(&x.re))
            .then(y.im.total_cmp(&x.im))
    });
}

/// Spectral radius `max |λ_i|` of a square matrix.
///
/// # Errors
/// As [`eigenvalues`].
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64, MmError> {
    Ok(eigenvalues(a)?.first().map_or(0.0, |l| l.norm()))
}

/// The tracking block `A[0..6, 0..6]` (plant state); with the resolver state, `A` is block
/// upper triangular (`x̄_b'` does not depend on the plant state), so its eigenvalues are
/// those of this block and `A[6, 6]`.
pub fn tracking_block(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.view((0, 0), (6, 6)).into_owned()
}

/// Continuous-time poles of `ë + K_D ė + K_P e = 0`: `s = −K_D/2 ± √(K_D²/4 − K_P)` (1/s).
pub fn continuous_poles(kp: f64, kd: f64) -> [Complex<f64>; 2] {
    let disc = Complex::new(kd * kd / 4.0 - kp, 0.0).sqrt();
    let c = Complex::new(-kd / 2.0, 0.0);
    [c + disc, c - disc]
}

/// Eigenvalues of the ZOH computed-torque error map
/// `[[1 − K_P dt²/2, dt − K_D dt²/2], [−K_P dt, 1 − K_D dt]]` (module docs): the roots of
/// `z² − tr z + det` with `tr = 2 − K_P dt²/2 − K_D dt`, `det = 1 − K_D dt + K_P dt²/2`.
pub fn zoh_poles(kp: f64, kd: f64, dt: f64) -> [Complex<f64>; 2] {
    let tr = 2.0 - kp * dt * dt / 2.0 - kd * dt;
    let det = 1.0 - kd * dt + kp * dt * dt / 2.0;
    let disc = Complex::new(tr * tr / 4.0 - det, 0.0).sqrt();
    let c = Complex::new(tr / 2.0, 0.0);
    [c + disc, c - disc]
}

/// The largest stable period of the ZOH computed-torque map (Jury: `det < 1`,
/// `1 + tr + det > 0`, `det > −1`; `1 − tr + det = K_P dt² > 0` always):
/// `min(2/K_D, 2 K_D/K_P, smallest positive root of K_P dt²/2 − K_D dt + 2)` (s).
pub fn zoh_dt_margin(kp: f64, kd: f64) -> f64 {
    let mut m = f64::INFINITY;
    if kd > 0.0 {
        m = m.min(2.0 / kd);
    }
    if kp > 0.0 {
        m = m.min(2.0 * kd / kp);
        let disc = kd * kd - 4.0 * kp;
        if disc >= 0.0 {
            m = m.min((kd - disc.sqrt()) / kp);
        }
    }
    m
}

/// The largest common scale `s` of both gains (`s K_P`, `s K_D`) at period `dt` for which
/// the ZOH computed-torque map stays stable: from `1 + tr + det = 4 − 2 s K_D dt > 0` and
/// `det = 1 − s (K_D dt − K_P dt²/2) > −1` (`det < 1` does not depend on `s`).
pub fn zoh_gain_margin(kp: f64, kd: f64, dt: f64) -> f64 {
    let mut m = f64::INFINITY;
    if kd > 0.0 {
        m = m.min(2.0 / (kd * dt));
    }
    let w = kd * dt - kp * dt * dt / 2.0;
    if w > 0.0 {
        m = m.min(2.0 / w);
    }
    m
}

/// Finds `p` in `[lo, hi]` where `radius(p)` crosses 1 by bisection to `tol`, given
/// `radius(lo) < 1 ≤ radius(hi)` (else [`MmError::InvalidParameter`]); returns the last
/// stable `p`.
///
/// # Errors
/// The bracket does not bracket a crossing, or `radius`'s error.
pub fn margin(
    mut radius: impl FnMut(f64) -> Result<f64, MmError>,
    mut lo: f64,
    mut hi: f64,
    tol: f64,
) -> Result<f64, MmError> {
    if !(radius(lo)? < 1.0) {
        return Err(MmError::InvalidParameter {
            name: "margin lower bracket",
            value: lo,
            reason: "must be stable (spectral radius < 1)",
        });
    }
    if !(radius(hi)? >= 1.0) {
        return Err(MmError::InvalidParameter {
            name: "margin upper bracket",
            value: hi,
            reason: "must be unstable (spectral radius >= 1)",
        });
    }
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if radius(mid)? < 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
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
    match &mut l.scenario.controller.motion {
        MotionConfig::InverseDynamics {
            k_p,
            k_d,
            base_k_p,
            base_k_d,
            ..
        } => {
            *base_k_p = Some(base_k_p.unwrap_or(*k_p) * scale);
            *base_k_d = Some(base_k_d.unwrap_or(*k_d) * scale);
            *k_p *= scale;
            *k_d *= scale;
        }
        _ => return Err(unsupported("controller.motion must be inverse_dynamics")),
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

/// The spectrum the closed form predicts for the tracking block: the ZOH roots of the arm
/// gains twice (two arm task rows) and of the base gains once, sorted as [`eigenvalues`].
pub fn closed_form_spectrum(gains: &IdGains, dt: f64) -> Vec<Complex<f64>> {
    let arm = zoh_poles(gains.arm_kp, gains.arm_kd, dt);
    let base = zoh_poles(gains.base_kp, gains.base_kd, dt);
    let mut z: Vec<Complex<f64>> = arm
        .iter()
        .chain(arm.iter())
        .chain(base.iter())
        .copied()
        .collect();
    z.sort_by(|x, y| {
        y.norm()
            .total_cmp(&x.norm())
            .then(y.re.total_cmp(&x.re))
            .then(y.im.total_cmp(&x.im))
    });
    z
}

/// Largest distance between two spectra of equal length, pairing each value of `b` with
/// the nearest unused value of `a` (greedy).
pub fn spectrum_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let mut used = vec![false; a.len()];
    let mut worst: f64 = 0.0;
    for z in b {
        let mut best = (f64::INFINITY, usize::MAX);
        for (i, l) in a.iter().enumerate() {
            let d = (l - z).norm();
            if !used[i] && d < best.0 {
                best = (d, i);
            }
        }
        if best.1 == usize::MAX {
            return f64::INFINITY;
        }
        used[best.1] = true;
        worst = worst.max(best.0);
    }
    if a.len() == b.len() {
        worst
    } else {
        f64::INFINITY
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
