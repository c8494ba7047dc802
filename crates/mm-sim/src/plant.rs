//! Plants: what the controller drives in simulation.
//!
//! * [`DynamicPlant`]: the rigid-body model with contact, Eq. (2.17) / (5.1):
//!   ```text
//!   M(q) q̈ + C(q, q̇) q̇ + G(q) = τ − J_WE,linᵀ f_WE,     f_WE from the [`Environment`]
//!   ```
//!   (`f_WE` is the force the end-effector exerts on the walls, so the walls push back
//!   with `−f_WE`), integrated with RK4 or semi-implicit Euler at a physics step finer
//!   than the control period (the torque is held over the substeps; the contact force is
//!   re-evaluated at every integrator stage).
//! * [`ServoPlant`]: a kinematic model of position-controlled joints and a
//!   velocity-commanded base for the inverse-kinematics controller (thesis §6, Fig. 6.2):
//!   each coordinate follows `v_ref = v_cmd + k_p (q_cmd − q)` through a first-order lag
//!   of time constant `T`, with velocity and acceleration limits.
//!
//! Both implement [`Plant`]; neither allocates in [`Plant::step`] (proven by
//! `tests/allocations.rs`).
#![allow(non_snake_case)]

use crate::environment::{ContactSample, Environment};
use crate::integrator::{Integrator, Method, SecondOrderSystem};
use mm_core::na::{DMatrix, DVector, Isometry3, Vector3};
use mm_core::validate::{check_finite, check_len, check_non_negative, check_positive, check_vec};
use mm_core::{
    ActuatorCommand, CommandKind, Dynamics, DynamicsWorkspace, JointState, Kinematics, MmError,
};

/// A simulated robot with its environment.
pub trait Plant {
    /// Number of position coordinates.
    fn nq(&self) -> usize;
    /// Number of velocity coordinates.
    fn nv(&self) -> usize;
    /// The true joint state.
    fn state(&self) -> &JointState;
    /// Sets the joint state (and re-evaluates the contact).
    ///
    /// # Errors
    /// Wrong lengths or NaN/inf.
    fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), MmError>;
    /// Advances the plant from `t` by the control period `dt` (s) under `command`.
    ///
    /// # Errors
    /// A command of the wrong kind or size, NaN/inf, a model error, or a state that
    /// became non-finite (the state is then left at the last good substep).
    fn step(&mut self, t: f64, dt: f64, command: &ActuatorCommand) -> Result<(), MmError>;
    /// End-effector position p_WE (m) and velocity (m/s) in W at the current state.
    fn ee(&self) -> (Vector3<f64>, Vector3<f64>);
    /// The contact (true force f_WE, depth) at the current state.
    fn contact(&self) -> ContactSample;
    /// How many control steps so far saturated a joint limit (see [`JointLimits`]).
    fn saturation(&self) -> Saturation {
        Saturation::default()
    }
}

/// Joint limits a plant enforces, per velocity coordinate (±inf: none).
///
/// * position `q_lo ≤ q ≤ q_hi`: after each physics substep q is clamped and the velocity
///   component that points out of the range is zeroed (an inelastic joint stop);
/// * velocity `|v| ≤ v_max`: clamped after each substep;
/// * effort `|τ| ≤ effort` (dynamic plant): the commanded torque is clamped.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    /// Lower position limits (rad, m).
    pub q_lo: DVector<f64>,
    /// Upper position limits (rad, m).
    pub q_hi: DVector<f64>,
    /// Velocity limits (rad/s, m/s), > 0.
    pub v_max: DVector<f64>,
    /// Effort limits (N·m, N), > 0.
    pub effort: DVector<f64>,
}

impl JointLimits {
    /// No limits on `n` coordinates.
    pub fn none(n: usize) -> Self {
        Self {
            q_lo: DVector::from_element(n, f64::NEG_INFINITY),
            q_hi: DVector::from_element(n, f64::INFINITY),
            v_max: DVector::from_element(n, f64::INFINITY),
            effort: DVector::from_element(n, f64::INFINITY),
        }
    }

    /// Checks sizes and ranges.
    ///
    /// # Errors
    /// Wrong lengths, NaN, `q_lo > q_hi`, non-positive velocity or effort limits.
    pub fn validate(&self, n: usize) -> Result<(), MmError> {
        check_len("limits.q_lo", self.q_lo.len(), n)?;
        check_len("limits.q_hi", self.q_hi.len(), n)?;
        check_len("limits.v_max", self.v_max.len(), n)?;
        check_len("limits.effort", self.effort.len(), n)?;
        for i in 0..n {
            if self.q_lo[i].is_nan() || self.q_hi[i].is_nan() || self.q_lo[i] > self.q_hi[i] {
                return Err(MmError::InvalidParameter {
                    name: "limits.q_lo",
                    value: self.q_lo[i],
                    reason: "must be <= q_hi, no NaN",
                });
            }
            for (name, x) in [
                ("limits.v_max", self.v_max[i]),
                ("limits.effort", self.effort[i]),
            ] {
                if x.is_nan() || x <= 0.0 {
                    return Err(MmError::InvalidParameter {
                        name,
                        value: x,
                        reason: "must be > 0 (inf = none)",
                    });
                }
            }
        }
        Ok(())
    }

    /// Clamps `q`, `v` into the position and velocity limits; returns (position clamped,
    /// velocity clamped).
    fn clamp_state(&self, q: &mut [f64], v: &mut [f64]) -> (bool, bool) {
        let (mut pos, mut vel) = (false, false);
        for i in 0..q.len() {
            if q[i] < self.q_lo[i] {
                q[i] = self.q_lo[i];
                v[i] = v[i].max(0.0);
                pos = true;
            } else if q[i] > self.q_hi[i] {
                q[i] = self.q_hi[i];
                v[i] = v[i].min(0.0);
                pos = true;
            }
            let vm = self.v_max[i];
            if v[i].abs() > vm {
                v[i] = v[i].clamp(-vm, vm);
                vel = true;
            }
        }
        (pos, vel)
    }
}

/// Control steps in which a plant saturated a limit of each kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Saturation {
    /// Steps with a joint at a position limit.
    pub position: u64,
    /// Steps with a velocity clamped.
    pub velocity: u64,
    /// Steps with a torque command clamped.
    pub effort: u64,
}

impl Saturation {
    fn count(&mut self, pos: bool, vel: bool, eff: bool) {
        self.position += u64::from(pos);
        self.velocity += u64::from(vel);
        self.effort += u64::from(eff);
    }
}

/// Number of physics substeps for a control period `dt` and a maximal physics step `h`.
fn substeps(dt: f64, h: f64) -> usize {
    ((dt / h) - 1e-9).ceil().max(1.0) as usize
}

/// End-effector position, linear velocity and contact at (q, v); `jac` is 6 × nv scratch.
fn ee_and_contact<K: Kinematics>(
    kin: &mut K,
    env: &Environment,
    q: &[f64],
    v: &[f64],
    x_we: &mut Isometry3<f64>,
    jac: &mut DMatrix<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>, ContactSample), MmError> {
    kin.ee_pose(q, x_we)?;
    let p = x_we.translation.vector;
    let (ve, c) = ee_velocity_and_contact(kin, env, q, v, &p, jac)?;
    Ok((p, ve, c))
}

/// End-effector linear velocity and contact at (q, v) for the end-effector position `p`
/// (m, W) at `q`; `jac` is 6 × nv scratch.
fn ee_velocity_and_contact<K: Kinematics>(
    kin: &mut K,
    env: &Environment,
    q: &[f64],
    v: &[f64],
    p: &Vector3<f64>,
    jac: &mut DMatrix<f64>,
) -> Result<(Vector3<f64>, ContactSample), MmError> {
    kin.ee_jacobian(q, jac)?;
    // ṗ_WE = J_WE,lin v (rows 0-2 of the column-major 6 × nv Jacobian).
    let mut ve = Vector3::zeros();
    for (col, &vj) in jac.as_slice().chunks_exact(6).zip(v) {
        ve += Vector3::new(col[0], col[1], col[2]) * vj;
    }
    let c = env.contact(p, &ve);
    Ok((ve, c))
}

/// The right-hand side of Eq. (5.1) and its buffers.
#[derive(Debug)]
struct RigidBodySystem<K, D> {
    kin: K,
    dynamics: D,
    env: Environment,
    tau: DVector<f64>,
    /// M(q) for [`DynamicPlant::kinetic_energy`].
    m: DMatrix<f64>,
    ws: DynamicsWorkspace,
    rhs: DVector<f64>,
    jac: DMatrix<f64>,
    x_we: Isometry3<f64>,
}

impl<K: Kinematics, D: Dynamics> SecondOrderSystem for RigidBodySystem<K, D> {
    /// Eq. (5.1): `q̈ = M⁻¹ (τ − J_WE,linᵀ f − C − G)` by [`Dynamics::forward_dynamics`].
    fn acceleration(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Result<(), MmError> {
        // The Jacobian is needed only while a wall is penetrated (for ṗ_WE and Jᵀ f), the
        // end-effector pose only if there are walls.
        let p = if self.env.walls().is_empty() {
            None
        } else {
            Some(self.kin.ee_position(q)?)
        };
        let touching = p.is_some_and(|p| self.env.walls().iter().any(|w| w.depth(&p) > 0.0));
        let f_WE = if let (true, Some(p)) = (touching, p) {
            ee_velocity_and_contact(&mut self.kin, &self.env, q, v, &p, &mut self.jac)?
                .1
                .f_WE
        } else {
            Vector3::zeros()
        };
        // The generalised force τ − Jᵀ f, then the model's forward dynamics.
        self.rhs.copy_from(&self.tau);
        if touching {
            // Column j of the 6 × nv Jacobian: (J_WE,linᵀ f)_j = J[0..3, j] · f.
            for (r, col) in self.rhs.iter_mut().zip(self.jac.as_slice().chunks_exact(6)) {
                let mut jt_f = 0.0;
                for k in 0..3 {
                    jt_f += col[k] * f_WE[k];
                }
                *r -= jt_f;
            }
        }
        self.dynamics
            .forward_dynamics(q, v, self.rhs.as_slice(), a, &mut self.ws)
    }
}

/// The rigid-body plant of Eq. (5.1); see the module documentation.
///
/// Real-time safe: yes (no allocation in `step` after `new`).
#[derive(Debug)]
pub struct DynamicPlant<K, D> {
    sys: RigidBodySystem<K, D>,
    integ: Integrator,
    physics_dt: f64,
    /// `(dt, substeps(dt, physics_dt))` of the last step (the control period rarely changes).
    substeps_of_dt: (f64, usize),
    state: JointState,
    ee: (Vector3<f64>, Vector3<f64>),
    contact: ContactSample,
    limits: JointLimits,
    saturation: Saturation,
}

impl<K: Kinematics, D: Dynamics> DynamicPlant<K, D> {
    /// A plant of the model (`kin`, `dynamics`) in `env`, integrated with `method` at a
    /// physics step of at most `physics_dt` s, starting at rest at `q0`.
    ///
    /// # Errors
    /// `DimensionMismatch` if the models disagree on `nv`, `nq ≠ nv`, or `q0` has the wrong
    /// length; `InvalidParameter` for `physics_dt ≤ 0`; model errors at `q0`.
    pub fn new(
        kin: K,
        dynamics: D,
        env: Environment,
        method: Method,
        physics_dt: f64,
        q0: &[f64],
    ) -> Result<Self, MmError> {
        let nv = kin.nv();
        check_len("dynamics.nv", dynamics.nv(), nv)?;
        check_len("kinematics.nq (the integrators need nq = nv)", kin.nq(), nv)?;
        check_positive("physics_dt", physics_dt)?;
        let sys = RigidBodySystem {
            kin,
            dynamics,
            env,
            tau: DVector::zeros(nv),
            m: DMatrix::zeros(nv, nv),
            ws: DynamicsWorkspace::new(nv),
            rhs: DVector::zeros(nv),
            jac: DMatrix::zeros(6, nv),
            x_we: Isometry3::identity(),
        };
        let mut plant = Self {
            sys,
            integ: Integrator::new(method, nv),
            physics_dt,
            substeps_of_dt: (f64::NAN, 1),
            state: JointState::zeros(nv, nv),
            ee: (Vector3::zeros(), Vector3::zeros()),
            contact: ContactSample::default(),
            limits: JointLimits::none(nv),
            saturation: Saturation::default(),
        };
        plant.set_state(q0, &vec![0.0; nv])?;
        Ok(plant)
    }

    /// Enforces `limits` from now on (default: none).
    ///
    /// # Errors
    /// As [`JointLimits::validate`].
    pub fn with_limits(mut self, limits: JointLimits) -> Result<Self, MmError> {
        limits.validate(self.state.v.len())?;
        self.limits = limits;
        Ok(self)
    }

    /// Kinetic energy `½ vᵀ M(q) v` at the current state, J.
    ///
    /// # Errors
    /// Model errors.
    pub fn kinetic_energy(&mut self) -> Result<f64, MmError> {
        let q = self.state.q.as_slice();
        self.sys.dynamics.mass_matrix(q, &mut self.sys.m)?;
        let v = &self.state.v;
        let mut e = 0.0;
        for i in 0..v.len() {
            for j in 0..v.len() {
                e += v[i] * self.sys.m[(i, j)] * v[j];
            }
        }
        Ok(0.5 * e)
    }

    /// The environment.
    pub fn environment(&self) -> &Environment {
        &self.sys.env
    }

    fn refresh(&mut self) -> Result<(), MmError> {
        let (p, v, c) = ee_and_contact(
            &mut self.sys.kin,
            &self.sys.env,
            self.state.q.as_slice(),
            self.state.v.as_slice(),
            &mut self.sys.x_we,
            &mut self.sys.jac,
        )?;
        self.ee = (p, v);
        self.contact = c;
        Ok(())
    }
}

impl<K: Kinematics, D: Dynamics> Plant for DynamicPlant<K, D> {
    fn nq(&self) -> usize {
        self.state.q.len()
    }
    fn nv(&self) -> usize {
        self.state.v.len()
    }
    fn state(&self) -> &JointState {
        &self.state
    }
    fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), MmError> {
        check_vec("q", q, self.nq())?;
        check_vec("v", v, self.nv())?;
        self.state.q.copy_from_slice(q);
        self.state.v.copy_from_slice(v);
        self.refresh()
    }
    fn step(&mut self, t: f64, dt: f64, command: &ActuatorCommand) -> Result<(), MmError> {
        if command.kind != CommandKind::Torque {
            return Err(MmError::Unsupported(
                "the dynamic plant takes torque commands",
            ));
        }
        check_vec("command.tau", command.tau.as_slice(), self.nv())?;
        check_positive("dt", dt)?;
        check_finite("t", &[t])?;
        self.sys.tau.copy_from(&command.tau);
        let mut eff = false;
        for (t, &e) in self.sys.tau.iter_mut().zip(self.limits.effort.iter()) {
            if t.abs() > e {
                *t = t.clamp(-e, e);
                eff = true;
            }
        }
        let n = match self.substeps_of_dt {
            (last_dt, n) if last_dt == dt => n,
            _ => {
                let n = substeps(dt, self.physics_dt);
                self.substeps_of_dt = (dt, n);
                n
            }
        };
        let h = dt / n as f64;
        let (mut pos, mut vel) = (false, false);
        for k in 0..n {
            self.integ.step(
                &mut self.sys,
                t + k as f64 * h,
                h,
                &mut self.state.q,
                &mut self.state.v,
            )?;
            let (p, v) = self
                .limits
                .clamp_state(self.state.q.as_mut_slice(), self.state.v.as_mut_slice());
            pos |= p;
            vel |= v;
        }
        self.saturation.count(pos, vel, eff);
        self.refresh()
    }
    fn ee(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.ee
    }
    fn contact(&self) -> ContactSample {
        self.contact
    }
    fn saturation(&self) -> Saturation {
        self.saturation
    }
}

/// Parameters of [`ServoPlant`], per velocity coordinate where a vector.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoParams {
    /// Velocity limits, rad/s or m/s (> 0; inf = none).
    pub v_max: DVector<f64>,
    /// Acceleration limits, rad/s² or m/s² (> 0; inf = none).
    pub a_max: DVector<f64>,
    /// Time constant T of the first-order velocity lag per coordinate, s (0: no lag).
    pub time_constant: DVector<f64>,
    /// Position-error gain k_p of the servo per coordinate, 1/s (≥ 0).
    pub position_gain: DVector<f64>,
    /// Position limits per coordinate (rad, m; ±inf: none): q is clamped and the
    /// outward velocity zeroed.
    pub q_lo: DVector<f64>,
    /// Upper position limits.
    pub q_hi: DVector<f64>,
}

impl ServoParams {
    /// No limits, no lag, gain 0 (the plant integrates the commanded velocity exactly).
    pub fn ideal(nv: usize) -> Self {
        Self {
            v_max: DVector::from_element(nv, f64::INFINITY),
            a_max: DVector::from_element(nv, f64::INFINITY),
            time_constant: DVector::zeros(nv),
            position_gain: DVector::zeros(nv),
            q_lo: DVector::from_element(nv, f64::NEG_INFINITY),
            q_hi: DVector::from_element(nv, f64::INFINITY),
        }
    }

    fn validate(&self, nv: usize) -> Result<(), MmError> {
        check_len("servo.v_max", self.v_max.len(), nv)?;
        check_len("servo.a_max", self.a_max.len(), nv)?;
        for (&vm, &am) in self.v_max.iter().zip(self.a_max.iter()) {
            for (name, x) in [("servo.v_max", vm), ("servo.a_max", am)] {
                if x.is_nan() || x <= 0.0 {
                    return Err(MmError::InvalidParameter {
                        name,
                        value: x,
                        reason: "must be > 0 (inf = unlimited)",
                    });
                }
            }
        }
        check_len("servo.time_constant", self.time_constant.len(), nv)?;
        check_len("servo.position_gain", self.position_gain.len(), nv)?;
        check_len("servo.q_lo", self.q_lo.len(), nv)?;
        check_len("servo.q_hi", self.q_hi.len(), nv)?;
        for i in 0..nv {
            check_non_negative("servo.time_constant", self.time_constant[i])?;
            check_non_negative("servo.position_gain", self.position_gain[i])?;
            if self.q_lo[i].is_nan() || self.q_hi[i].is_nan() || self.q_lo[i] > self.q_hi[i] {
                return Err(MmError::InvalidParameter {
                    name: "servo.q_lo",
                    value: self.q_lo[i],
                    reason: "must be <= q_hi, no NaN",
                });
            }
        }
        Ok(())
    }
}

/// A kinematic plant of servo-controlled coordinates; see the module documentation.
///
/// Per physics substep `h`:
/// ```text
/// v_ref = clamp(v_cmd + k_p (q_cmd − q), ±v_max)
/// Δv    = clamp((v_ref − v)(1 − e^{−h/T}), ±a_max h)      (exact lag step; T = 0: Δv = v_ref − v)
/// v    ← v + Δv,   q ← q + h v
/// ```
/// Contact forces do not move a kinematic plant; they are computed for the sensor.
///
/// Real-time safe: yes.
#[derive(Debug)]
pub struct ServoPlant<K> {
    kin: K,
    env: Environment,
    params: ServoParams,
    physics_dt: f64,
    state: JointState,
    jac: DMatrix<f64>,
    x_we: Isometry3<f64>,
    ee: (Vector3<f64>, Vector3<f64>),
    contact: ContactSample,
    saturation: Saturation,
}

impl<K: Kinematics> ServoPlant<K> {
    /// A servo plant of `kin` in `env`, physics step at most `physics_dt` s, at rest at `q0`.
    ///
    /// # Errors
    /// `nq ≠ nv`, bad parameters, wrong `q0` length.
    pub fn new(
        kin: K,
        env: Environment,
        params: ServoParams,
        physics_dt: f64,
        q0: &[f64],
    ) -> Result<Self, MmError> {
        let nv = kin.nv();
        check_len(
            "kinematics.nq (the servo plant needs nq = nv)",
            kin.nq(),
            nv,
        )?;
        params.validate(nv)?;
        check_positive("physics_dt", physics_dt)?;
        let mut p = Self {
            kin,
            env,
            params,
            physics_dt,
            state: JointState::zeros(nv, nv),
            jac: DMatrix::zeros(6, nv),
            x_we: Isometry3::identity(),
            ee: (Vector3::zeros(), Vector3::zeros()),
            contact: ContactSample::default(),
            saturation: Saturation::default(),
        };
        p.set_state(q0, &vec![0.0; nv])?;
        Ok(p)
    }

    fn refresh(&mut self) -> Result<(), MmError> {
        let (p, v, c) = ee_and_contact(
            &mut self.kin,
            &self.env,
            self.state.q.as_slice(),
            self.state.v.as_slice(),
            &mut self.x_we,
            &mut self.jac,
        )?;
        self.ee = (p, v);
        self.contact = c;
        Ok(())
    }
}

impl<K: Kinematics> Plant for ServoPlant<K> {
    fn nq(&self) -> usize {
        self.state.q.len()
    }
    fn nv(&self) -> usize {
        self.state.v.len()
    }
    fn state(&self) -> &JointState {
        &self.state
    }
    fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<(), MmError> {
        check_vec("q", q, self.nq())?;
        check_vec("v", v, self.nv())?;
        self.state.q.copy_from_slice(q);
        self.state.v.copy_from_slice(v);
        self.refresh()
    }
    fn step(&mut self, t: f64, dt: f64, command: &ActuatorCommand) -> Result<(), MmError> {
        if command.kind != CommandKind::Position {
            return Err(MmError::Unsupported(
                "the servo plant takes position/velocity commands",
            ));
        }
        let n = self.nv();
        check_vec("command.q", command.q.as_slice(), n)?;
        check_vec("command.v", command.v.as_slice(), n)?;
        check_positive("dt", dt)?;
        check_finite("t", &[t])?;
        let steps = substeps(dt, self.physics_dt);
        let h = dt / steps as f64;
        // The coordinates are independent: each runs through all substeps in turn.
        let (q, v) = (self.state.q.as_mut_slice(), self.state.v.as_mut_slice());
        let (cq, cv) = (command.q.as_slice(), command.v.as_slice());
        let mut pos = false;
        for i in 0..n {
            let tc = self.params.time_constant[i];
            let lag = if tc > 0.0 { 1.0 - (-h / tc).exp() } else { 1.0 };
            let kp = self.params.position_gain[i];
            let vm = self.params.v_max[i];
            let dmax = self.params.a_max[i] * h;
            let (lo, hi) = (self.params.q_lo[i], self.params.q_hi[i]);
            let (mut qi, mut vi) = (q[i], v[i]);
            for _ in 0..steps {
                let v_ref = (cv[i] + kp * (cq[i] - qi)).clamp(-vm, vm);
                let dv = ((v_ref - vi) * lag).clamp(-dmax, dmax);
                vi = (vi + dv).clamp(-vm, vm);
                qi += h * vi;
                if qi < lo {
                    (qi, vi, pos) = (lo, vi.max(0.0), true);
                } else if qi > hi {
                    (qi, vi, pos) = (hi, vi.min(0.0), true);
                }
            }
            (q[i], v[i]) = (qi, vi);
        }
        self.saturation.count(pos, false, false);
        check_finite("q (servo)", self.state.q.as_slice())?;
        self.refresh()
    }
    fn ee(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.ee
    }
    fn contact(&self) -> ContactSample {
        self.contact
    }
    fn saturation(&self) -> Saturation {
        self.saturation
    }
}
