//! A velocity-level resolver used as a [`RedundancyResolver`]: closed-loop inverse
//! kinematics integrated over `dt`, then read out as an arm/base split.
//!
//! ```text
//! ẋ_cmd = ṗ_d + K (p_d − p_WE(q))          (task rows of the EE reference, in W)
//! q̇     = resolver(q, ẋ_cmd)              (any VelocityResolver: Eq. 2.5-2.10, QP)
//! q     ← q + q̇ dt                         (explicit Euler; q starts at the measurement)
//! split = ConfigurationSplit(q, q̇)        (arm target p_AE and base pose of the new q)
//! ```
//! The split is the configuration's own, so `FK(split) = p_WE(q)` exactly; it tracks the
//! reference up to the CLIK error (first order with rate K). Split accelerations are zero
//! (a velocity-level scheme has none); ρ is read back from q.
//!
//! [`IntegratingAccelerationResolver`] does the same at acceleration level (second-order
//! CLIK, double integration) for any [`AccelerationResolver`], with split accelerations.
//! The maps ([`ConfigurationSplit`]) exist for the planar and spatial models and, through
//! [`TreeSplit`], for URDF mobile manipulators such as the 9-DoF Ridgeback + UR10.
//!
//! Real-time safe: as the wrapped resolver (yes for all but the QP).
#![allow(non_snake_case)]

use crate::analytic::ee_reference;
use crate::velocity::{AccelerationResolver, VelocityResolver};
use mm_core::validate::{check_non_negative, check_positive, check_vec};
use mm_core::{ArmTask, Kinematics, SplitKinematics};
use mm_core::{
    Measurement, MmError, RedundancyResolver, Reference, Split, SplitFlags, TaskReference,
};
use mm_kinematics::{MobileTree, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap};
use nalgebra::{Vector2, Vector3};

/// Reads an arm/base split off a configuration (the inverse of a resolver's job).
///
/// Implementations: [`PlanarRhoMap`] (`q = [q1, q2, x_b]`), [`SpatialRhoMap`]
/// (`q = [q1, q2, q3, x_b, y_b, θ]`) and [`TreeSplit`] (a URDF [`MobileTree`] with the ρ
/// geometry of a [`SpatialRhoMap`]). Real-time safe: all three allocate nothing per call.
pub trait ConfigurationSplit {
    /// Number of coordinates (nq = nv).
    fn n(&self) -> usize;
    /// EE position p_WE(q) in W (m); planar models put it in the x-y plane.
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError>;
    /// EE linear velocity `ṗ_WE = J_WE,lin(q) v` in W (m/s; planar: z = 0).
    fn ee_velocity(&mut self, q: &[f64], v: &[f64]) -> Result<Vector3<f64>, MmError>;
    /// Writes the split of configuration `q` moving with `v` and accelerating with `a`
    /// (`None`: accelerations zero, a velocity-level scheme has none): arm target p_AE, its
    /// velocity and acceleration (time derivatives of the arm-frame coordinates), base pose
    /// `(x_b, y_b, θ)` with its derivatives, and the ρ record of the configuration. The
    /// split is the configuration's own, so `FK(split) = p_WE(q)` exactly.
    fn split_of(
        &mut self,
        q: &[f64],
        v: &[f64],
        a: Option<&[f64]>,
        split: &mut Split,
    ) -> Result<(), MmError>;
}

impl ConfigurationSplit for PlanarRhoMap {
    fn n(&self) -> usize {
        3
    }
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, 3)?;
        let p = self.model().fk(&[q[0], q[1], q[2]])?;
        Ok(Vector3::new(p.x, p.y, 0.0))
    }
    fn ee_velocity(&mut self, q: &[f64], v: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, 3)?;
        check_vec("v", v, 3)?;
        let pd = self.model().jacobian_xy(&[q[0], q[1], q[2]])? * Vector3::new(v[0], v[1], v[2]);
        Ok(Vector3::new(pd.x, pd.y, 0.0))
    }
    /// Planar `q = [q1, q2, x_b]`: `p_AE` = Eq. 3.1, `v_AE = J_a (q̇1, q̇2)`, base `(x_b, 0, 0)`;
    /// the arm frame only translates with the base, so `a_AE = J a + J̇ v − (ẍ_b, 0)`.
    fn split_of(
        &mut self,
        q: &[f64],
        v: &[f64],
        a: Option<&[f64]>,
        split: &mut Split,
    ) -> Result<(), MmError> {
        check_vec("q", q, 3)?;
        check_vec("v", v, 3)?;
        let m = self.model();
        let p_AE = m.arm_fk(q[0], q[1])?;
        let va = m.arm_jacobian(q[0], q[1])? * Vector2::new(v[0], v[1]);
        let (aa, ab) = match a {
            Some(a) => {
                check_vec("a", a, 3)?;
                let qa = [q[0], q[1], q[2]];
                let ae = m.jacobian_xy(&qa)? * Vector3::new(a[0], a[1], a[2])
                    + m.jdot_v_xy(&qa, &[v[0], v[1], v[2]])?;
                (Vector3::new(ae.x - a[2], ae.y, 0.0), a[2])
            }
            None => (Vector3::zeros(), 0.0),
        };
        let (p, rho) = self.rho_of_q(&[q[0], q[1], q[2]])?;
        *split = Split {
            arm: TaskReference {
                p: Vector3::new(p_AE.x, p_AE.y, 0.0),
                v: Vector3::new(va.x, va.y, 0.0),
                a: aa,
            },
            base: TaskReference {
                p: Vector3::new(q[2], 0.0, 0.0),
                v: Vector3::new(v[2], 0.0, 0.0),
                a: Vector3::new(ab, 0.0, 0.0),
            },
            rho: self.rho_record(rho, p.y)?,
            flags: SplitFlags::default(),
        };
        Ok(())
    }
}

impl ConfigurationSplit for SpatialRhoMap {
    fn n(&self) -> usize {
        6
    }
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, 6)?;
        self.model().fk(&[q[0], q[1], q[2], q[3], q[4], q[5]])
    }
    fn ee_velocity(&mut self, q: &[f64], v: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, 6)?;
        check_vec("v", v, 6)?;
        let j = self
            .model()
            .jacobian_W(&[q[0], q[1], q[2], q[3], q[4], q[5]])?;
        let v6 = nalgebra::Vector6::from_column_slice(v);
        Ok((j * v6).fixed_rows::<3>(0).into_owned())
    }
    /// Spatial `q = [q1, q2, q3, x_b, y_b, θ]`: `p_AE` = Eq. 3.13, `v_AE = J_a q̇_a`,
    /// `a_AE = J_a q̈_a + J̇_a q̇_a` (arm frame), base `(x_b, y_b, θ)` with its derivatives.
    fn split_of(
        &mut self,
        q: &[f64],
        v: &[f64],
        a: Option<&[f64]>,
        split: &mut Split,
    ) -> Result<(), MmError> {
        check_vec("q", q, 6)?;
        check_vec("v", v, 6)?;
        let m = self.model();
        let p_AE = m.arm_fk(q[0], q[1], q[2])?;
        let ja = m.arm_jacobian(q[0], q[1], q[2])?;
        let va = ja * Vector3::new(v[0], v[1], v[2]);
        let (aa, ab) = match a {
            Some(a) => {
                check_vec("a", a, 6)?;
                // The arm alone, seen from A: base at (−d, 0) with θ = 0 and at rest.
                let q_arm = [q[0], q[1], q[2], -m.d(), 0.0, 0.0];
                let v_arm = [v[0], v[1], v[2], 0.0, 0.0, 0.0];
                let djv = m.jdot_v_W(&q_arm, &v_arm)?;
                (
                    ja * Vector3::new(a[0], a[1], a[2]) + djv.fixed_rows::<3>(0),
                    Vector3::new(a[3], a[4], a[5]),
                )
            }
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        let (p, rho) = self.rho_of_q(&[q[0], q[1], q[2], q[3], q[4], q[5]])?;
        *split = Split {
            arm: TaskReference {
                p: p_AE,
                v: va,
                a: aa,
            },
            base: TaskReference {
                p: Vector3::new(q[3], q[4], q[5]),
                v: Vector3::new(v[3], v[4], v[5]),
                a: ab,
            },
            rho: self.rho_record(rho[0], rho[1], q[5], p.z)?,
            flags: SplitFlags::default(),
        };
        Ok(())
    }
}

/// A URDF mobile manipulator ([`MobileTree`], e.g. the 9-DoF
/// [`mm_kinematics::robots::ridgeback_ur10`]) read out as a split, with the ρ geometry of a
/// [`SpatialRhoMap`] for the ρ record (as the spatial resolvers write it for trees):
/// * arm: `p_AE` of [`SplitKinematics::arm_task`] (the tree's arm frame, with its origin
///   offset), `v_AE = J_AE v`, `a_AE = J_AE a + J̇_AE v` (rows 0-2; `p_AE` depends on the arm
///   joints only, so these are the time derivatives of its arm-frame coordinates);
/// * base: the tree's base coordinates `(x_b, y_b, θ)` (a missing one reads 0);
/// * ρ: `ρ1 = |p_AE,xy|`, `ρ2 = atan2(p_AE,y, p_AE,x)`, `ρ3 = ρ2 + θ`, limits and band of the
///   map at the height `p_AE,z` (the spatial convention puts A on the ground, so this is the
///   EE height the map's bounds are written for; use
///   [`MobileTree::ridgeback_ur10_spatial_convention`] or
///   [`MobileTree::with_arm_origin`] to match the map).
///
/// The orientation of the EE is not part of a [`Split`]; a velocity resolver on a position
/// task leaves it free. Real-time safe: yes (buffers made once).
#[derive(Debug, Clone)]
pub struct TreeSplit {
    tree: MobileTree,
    map: SpatialRhoMap,
    task: ArmTask,
}

impl TreeSplit {
    /// Reads splits of `tree` with ρ records of `map`.
    ///
    /// # Errors
    /// [`MmError::Unsupported`] if the tree has `nq ≠ nv` (the integrating resolvers add
    /// `v dt` to `q`).
    pub fn new(tree: MobileTree, map: SpatialRhoMap) -> Result<Self, MmError> {
        if Kinematics::nq(&tree) != Kinematics::nv(&tree) {
            return Err(MmError::Unsupported(
                "TreeSplit needs a tree with nq = nv (no quaternion joints)",
            ));
        }
        let nv = Kinematics::nv(&tree);
        Ok(Self {
            tree,
            map,
            task: ArmTask::zeros(nv),
        })
    }

    /// The built-in 9-DoF UR10 on a Ridgeback in the thesis' spatial arm-frame convention
    /// ([`MobileTree::ridgeback_ur10_spatial_convention`]), with the default spatial map
    /// ([`SpatialModel::default`], the UR10 geometry; [`RhoLimits::spatial_default`]).
    ///
    /// # Errors
    /// Never for the built-in model; as [`TreeSplit::new`] otherwise.
    pub fn ridgeback_ur10() -> Result<Self, MmError> {
        Self::new(
            MobileTree::ridgeback_ur10_spatial_convention()?,
            SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default())?,
        )
    }

    /// The tree.
    pub fn tree(&self) -> &MobileTree {
        &self.tree
    }

    /// The ρ map.
    pub fn map(&self) -> &SpatialRhoMap {
        &self.map
    }
}

impl ConfigurationSplit for TreeSplit {
    fn n(&self) -> usize {
        Kinematics::nv(&self.tree)
    }
    fn ee_position(&mut self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, self.n())?;
        Kinematics::ee_position(&mut self.tree, q)
    }
    fn ee_velocity(&mut self, q: &[f64], v: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, self.n())?;
        self.tree.arm_task(q, v, &mut self.task)?;
        let mut pd = Vector3::zeros();
        for (j, vj) in v.iter().enumerate() {
            for r in 0..3 {
                pd[r] += self.task.J_WE_lin[(r, j)] * vj;
            }
        }
        Ok(pd)
    }
    fn split_of(
        &mut self,
        q: &[f64],
        v: &[f64],
        a: Option<&[f64]>,
        split: &mut Split,
    ) -> Result<(), MmError> {
        let n = self.n();
        check_vec("q", q, n)?;
        check_vec("v", v, n)?;
        if let Some(a) = a {
            check_vec("a", a, n)?;
        }
        self.tree.arm_task(q, v, &mut self.task)?;
        let t = &self.task;
        let mut va = Vector3::zeros();
        let mut aa = Vector3::zeros();
        for j in 0..n {
            for r in 0..3 {
                va[r] += t.J_AE[(r, j)] * v[j];
                if let Some(a) = a {
                    aa[r] += t.J_AE[(r, j)] * a[j];
                }
            }
        }
        if a.is_some() {
            aa += t.dJ_v_AE.fixed_rows::<3>(0);
        }
        let idx = self.tree.base_coordinates().as_array();
        let pick = |x: &[f64]| {
            let mut out = Vector3::zeros();
            for (k, i) in idx.iter().enumerate() {
                if let Some(i) = *i {
                    out[k] = x[i];
                }
            }
            out
        };
        let base_p = pick(q);
        let base_v = pick(v);
        let base_a = a.map_or(Vector3::zeros(), pick);
        let p_AE = t.p_AE;
        let rho1 = p_AE.x.hypot(p_AE.y);
        let rho2 = if rho1 > 0.0 {
            p_AE.y.atan2(p_AE.x)
        } else {
            0.0
        };
        *split = Split {
            arm: TaskReference {
                p: p_AE,
                v: va,
                a: aa,
            },
            base: TaskReference {
                p: base_p,
                v: base_v,
                a: base_a,
            },
            rho: self.map.rho_record(rho1, rho2, base_p.z, p_AE.z)?,
            flags: SplitFlags::default(),
        };
        Ok(())
    }
}

/// Closed-loop inverse kinematics with any [`VelocityResolver`], as a
/// [`RedundancyResolver`] (see the module docs).
#[derive(Debug)]
pub struct IntegratingResolver<R, M> {
    resolver: R,
    map: M,
    gain: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    started: bool,
}

impl<R: VelocityResolver, M: ConfigurationSplit> IntegratingResolver<R, M> {
    /// Wraps `resolver` (task = the first `task_dim` components of the EE position, e.g.
    /// planar rows [0, 1], spatial rows [0, 1, 2]) with the split map `map` and CLIK gain
    /// `gain ≥ 0` (1/s).
    ///
    /// # Errors
    /// Negative/non-finite gain; `resolver.nv() ≠ map.n()`; a task of more than 3 rows.
    pub fn new(resolver: R, map: M, gain: f64) -> Result<Self, MmError> {
        check_non_negative("gain", gain)?;
        mm_core::validate::check_len("resolver nv", resolver.nv(), map.n())?;
        if resolver.task_dim() > 3 {
            return Err(MmError::InvalidParameter {
                name: "task_dim",
                value: resolver.task_dim() as f64,
                reason: "the integrating resolver tracks an EE position (≤ 3 rows)",
            });
        }
        let n = map.n();
        Ok(Self {
            resolver,
            map,
            gain,
            q: vec![0.0; n],
            v: vec![0.0; n],
            started: false,
        })
    }

    /// The integrated configuration.
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }
}

impl<R: VelocityResolver, M: ConfigurationSplit> RedundancyResolver for IntegratingResolver<R, M> {
    /// The first call (and the first after `reset`) starts from `measurement.joints.q`.
    ///
    /// # Errors
    /// [`MmError::Unsupported`] for a separate reference; `dt ≤ 0`; wrong measurement size;
    /// the wrapped resolver's errors (e.g. [`MmError::Singular`]).
    fn resolve(
        &mut self,
        _t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        check_positive("dt", dt)?;
        let r = ee_reference(reference)?;
        if !self.started {
            check_vec(
                "measurement q",
                measurement.joints.q.as_slice(),
                self.q.len(),
            )?;
            self.q.copy_from_slice(measurement.joints.q.as_slice());
            self.started = true;
        }
        let p = self.map.ee_position(&self.q)?;
        let m = self.resolver.task_dim();
        let mut xd = [0.0; 3];
        for (i, x) in xd.iter_mut().enumerate().take(m) {
            *x = r.v[i] + self.gain * (r.p[i] - p[i]);
        }
        self.resolver.solve(&self.q, &xd[..m], &mut self.v)?;
        for (q, v) in self.q.iter_mut().zip(self.v.iter()) {
            *q += v * dt;
        }
        self.map.split_of(&self.q, &self.v, None, split)
    }

    fn reset(&mut self) {
        self.started = false;
        self.v.fill(0.0);
        self.resolver.reset();
    }
}

/// Closed-loop inverse kinematics at acceleration level with any [`AccelerationResolver`]
/// (e.g. [`crate::ProjectedAcceleration`], Eq. 2.11-2.13), as a [`RedundancyResolver`]:
///
/// ```text
/// ẍ_cmd = p̈_d + K_D (ṗ_d − ṗ_WE(q, q̇)) + K_P (p_d − p_WE(q))   (task rows, in W)
/// q̈     = resolver(q, q̇, ẍ_cmd)
/// q̇     ← q̇ + q̈ dt,   q ← q + q̇ dt                         (semi-implicit Euler)
/// split = ConfigurationSplit(q, q̇, q̈)
/// ```
/// The task error obeys `ë + K_D ė + K_P e = 0` up to the integration error (critically
/// damped for `K_D = 2 sqrt(K_P)`). The split is the integrated configuration's own, with its
/// velocities and accelerations (those of the last q̈), so `FK(split) = p_WE(q)` exactly.
/// An acceleration resolver cannot be used as a [`RedundancyResolver`] without such an
/// integrator (it maps accelerations only); this is that documented wrapper.
///
/// Real-time safe: as the wrapped resolver and map (yes for [`crate::ProjectedAcceleration`]
/// with any of this module's maps).
#[derive(Debug)]
pub struct IntegratingAccelerationResolver<R, M> {
    resolver: R,
    map: M,
    kp: f64,
    kd: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    started: bool,
}

impl<R: AccelerationResolver, M: ConfigurationSplit> IntegratingAccelerationResolver<R, M> {
    /// Wraps `resolver` (task = the first `task_dim ≤ 3` components of the EE position) with
    /// the split map `map` and the CLIK gains `kp ≥ 0` (1/s²), `kd ≥ 0` (1/s).
    ///
    /// # Errors
    /// Negative/non-finite gains; `resolver.nv() ≠ map.n()`; a task of more than 3 rows.
    pub fn new(resolver: R, map: M, kp: f64, kd: f64) -> Result<Self, MmError> {
        check_non_negative("kp", kp)?;
        check_non_negative("kd", kd)?;
        mm_core::validate::check_len("resolver nv", resolver.nv(), map.n())?;
        if resolver.task_dim() > 3 {
            return Err(MmError::InvalidParameter {
                name: "task_dim",
                value: resolver.task_dim() as f64,
                reason: "the integrating resolver tracks an EE position (≤ 3 rows)",
            });
        }
        let n = map.n();
        Ok(Self {
            resolver,
            map,
            kp,
            kd,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            started: false,
        })
    }

    /// The integrated configuration q.
    pub fn configuration(&self) -> &[f64] {
        &self.q
    }

    /// The integrated velocity q̇.
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }
}

impl<R: AccelerationResolver, M: ConfigurationSplit> RedundancyResolver
    for IntegratingAccelerationResolver<R, M>
{
    /// The first call (and the first after `reset`) starts from `measurement.joints` (q and
    /// v).
    ///
    /// # Errors
    /// [`MmError::Unsupported`] for a separate reference; `dt ≤ 0`; wrong measurement size;
    /// the wrapped resolver's errors.
    fn resolve(
        &mut self,
        _t: f64,
        dt: f64,
        reference: &Reference,
        measurement: &Measurement,
        split: &mut Split,
    ) -> Result<(), MmError> {
        check_positive("dt", dt)?;
        let r = ee_reference(reference)?;
        if !self.started {
            let n = self.q.len();
            check_vec("measurement q", measurement.joints.q.as_slice(), n)?;
            check_vec("measurement v", measurement.joints.v.as_slice(), n)?;
            self.q.copy_from_slice(measurement.joints.q.as_slice());
            self.v.copy_from_slice(measurement.joints.v.as_slice());
            self.started = true;
        }
        let p = self.map.ee_position(&self.q)?;
        let pd = self.map.ee_velocity(&self.q, &self.v)?;
        let m = self.resolver.task_dim();
        let mut xdd = [0.0; 3];
        for (i, x) in xdd.iter_mut().enumerate().take(m) {
            *x = r.a[i] + self.kd * (r.v[i] - pd[i]) + self.kp * (r.p[i] - p[i]);
        }
        self.resolver
            .solve(&self.q, &self.v, &xdd[..m], &mut self.a)?;
        for ((q, v), a) in self.q.iter_mut().zip(self.v.iter_mut()).zip(self.a.iter()) {
            *v += a * dt;
            *q += *v * dt;
        }
        self.map.split_of(&self.q, &self.v, Some(&self.a), split)
    }

    fn reset(&mut self) {
        self.started = false;
        self.v.fill(0.0);
        self.a.fill(0.0);
    }
}
