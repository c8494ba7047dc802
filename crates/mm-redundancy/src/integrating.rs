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
//! Real-time safe: as the wrapped resolver (yes for all but the QP).
#![allow(non_snake_case)]

use crate::analytic::ee_reference;
use crate::velocity::VelocityResolver;
use mm_core::validate::{check_non_negative, check_positive, check_vec};
use mm_core::{
    Measurement, MmError, RedundancyResolver, Reference, Split, SplitFlags, TaskReference,
};
use mm_kinematics::{PlanarRhoMap, SpatialRhoMap};
use nalgebra::{Vector2, Vector3};

/// Reads an arm/base split off a configuration (the inverse of a resolver's job).
pub trait ConfigurationSplit {
    /// Number of coordinates (nq = nv).
    fn n(&self) -> usize;
    /// EE position p_WE(q) in W (m); planar models put it in the x-y plane.
    fn ee_position(&self, q: &[f64]) -> Result<Vector3<f64>, MmError>;
    /// Writes the split of configuration `q` moving with `v` (accelerations zero).
    fn split_of(&self, q: &[f64], v: &[f64], split: &mut Split) -> Result<(), MmError>;
}

impl ConfigurationSplit for PlanarRhoMap {
    fn n(&self) -> usize {
        3
    }
    fn ee_position(&self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, 3)?;
        let p = self.model().fk(&[q[0], q[1], q[2]])?;
        Ok(Vector3::new(p.x, p.y, 0.0))
    }
    /// Planar `q = [q1, q2, x_b]`: `p_AE` = Eq. 3.1, `v_AE = J_a (q̇1, q̇2)`, base `(x_b, 0, 0)`.
    fn split_of(&self, q: &[f64], v: &[f64], split: &mut Split) -> Result<(), MmError> {
        check_vec("q", q, 3)?;
        check_vec("v", v, 3)?;
        let m = self.model();
        let p_AE = m.arm_fk(q[0], q[1])?;
        let va = m.arm_jacobian(q[0], q[1])? * Vector2::new(v[0], v[1]);
        let (p, rho) = self.rho_of_q(&[q[0], q[1], q[2]])?;
        *split = Split {
            arm: TaskReference {
                p: Vector3::new(p_AE.x, p_AE.y, 0.0),
                v: Vector3::new(va.x, va.y, 0.0),
                a: Vector3::zeros(),
            },
            base: TaskReference {
                p: Vector3::new(q[2], 0.0, 0.0),
                v: Vector3::new(v[2], 0.0, 0.0),
                a: Vector3::zeros(),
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
    fn ee_position(&self, q: &[f64]) -> Result<Vector3<f64>, MmError> {
        check_vec("q", q, 6)?;
        self.model().fk(&[q[0], q[1], q[2], q[3], q[4], q[5]])
    }
    /// Spatial `q = [q1, q2, q3, x_b, y_b, θ]`: `p_AE` = Eq. 3.13, `v_AE = J_a q̇_a` (arm
    /// frame), base `(x_b, y_b, θ)` with `(ẋ_b, ẏ_b, θ̇)`.
    fn split_of(&self, q: &[f64], v: &[f64], split: &mut Split) -> Result<(), MmError> {
        check_vec("q", q, 6)?;
        check_vec("v", v, 6)?;
        let m = self.model();
        let p_AE = m.arm_fk(q[0], q[1], q[2])?;
        let va = m.arm_jacobian(q[0], q[1], q[2])? * Vector3::new(v[0], v[1], v[2]);
        let (p, rho) = self.rho_of_q(&[q[0], q[1], q[2], q[3], q[4], q[5]])?;
        *split = Split {
            arm: TaskReference {
                p: p_AE,
                v: va,
                a: Vector3::zeros(),
            },
            base: TaskReference {
                p: Vector3::new(q[3], q[4], q[5]),
                v: Vector3::new(v[3], v[4], v[5]),
                a: Vector3::zeros(),
            },
            rho: self.rho_record(rho[0], rho[1], q[5], p.z)?,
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
        self.map.split_of(&self.q, &self.v, split)
    }

    fn reset(&mut self) {
        self.started = false;
        self.v.fill(0.0);
        self.resolver.reset();
    }
}
