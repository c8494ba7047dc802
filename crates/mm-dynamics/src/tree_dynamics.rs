//! [`TreeDynamics`]: a kinematic tree with its dynamics buffers and gravity, as a
//! [`mm_core::Dynamics`] — optionally in a different coordinate order than the tree's.
//!
//! A URDF stores a mobile base first (its joints are nearer the root), while the thesis
//! orders arm first: planar `[q1, q2, x_b]`, spatial `[q1, q2, q3, x_b, y_b, θ]`.
//! [`TreeDynamics::with_permutation`] maps between the two, so the same tree serves the
//! thesis' controllers unchanged.
//!
//! Real-time safe: yes (every method after construction).
#![allow(non_snake_case)]

use crate::aba::aba;
use crate::coriolis::coriolis_vector;
use crate::crba::crba;
use crate::data::DynamicsData;
use crate::forward::forward_dynamics_crba;
use crate::gravity::gravity;
use crate::rnea::rnea;
use crate::validate::{check_model, DynamicsModelError};
use mm_core::validate::{check_len, check_vec};
use mm_core::{Dynamics, DynamicsWorkspace, MmError};
use mm_kinematics::tree::Model;
use nalgebra::{DMatrix, DVector, Vector3};
use std::sync::Arc;

/// A tree [`Model`], its [`DynamicsData`] and gravity, seen in the user's coordinate order.
///
/// With permutation `perm`, user coordinate `k` is tree coordinate `perm[k]` (same for q, v
/// and τ). Without one the orders coincide.
///
/// **Shared model.** The model is held as an [`Arc<Model>`]: a [`Model`] is immutable after
/// loading, and one robot usually needs it several times — the plant, the controller's
/// dynamics, the kinematics — so they share one copy (bodies, names, frames) instead of
/// each cloning it, and cloning a `TreeDynamics` copies only its buffers. The constructors
/// take `impl Into<Arc<Model>>`: pass a `Model` (moved into a new `Arc`) or an `Arc<Model>`
/// (shared).
#[derive(Debug, Clone)]
pub struct TreeDynamics {
    model: Arc<Model>,
    data: DynamicsData,
    perm: Vec<usize>,
    q_tree: Vec<f64>,
    v_tree: Vec<f64>,
    w_tree: Vec<f64>,
}

impl TreeDynamics {
    /// Dynamics of `model` with free-fall acceleration `gravity_W` (m/s², in W), in the
    /// tree's own coordinate order. As [`TreeDynamics::checked`], with the `Copy`
    /// [`MmError`] (the joint and link names of a [`DynamicsModelError`] are lost).
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for a NaN/inf gravity; [`MmError::Unsupported`] if
    /// `nq ≠ nv`; [`MmError::Singular`] if a joint moves no mass ([`check_model`]).
    pub fn new(model: impl Into<Arc<Model>>, gravity_W: Vector3<f64>) -> Result<Self, MmError> {
        Self::checked(model, gravity_W).map_err(MmError::from)
    }

    /// Dynamics of `model` with free-fall acceleration `gravity_W` (m/s², in W), in the
    /// tree's own coordinate order, after [`check_model`]: every joint must move some mass,
    /// so that forward dynamics exists at every configuration.
    ///
    /// # Errors
    /// [`DynamicsModelError::NoMass`] naming the joint and link that move no mass;
    /// [`DynamicsModelError::Invalid`] with [`MmError::NonFinite`] for a NaN/inf gravity or
    /// [`MmError::Unsupported`] if `nq ≠ nv` (every joint of the tree model has one
    /// coordinate).
    pub fn checked(
        model: impl Into<Arc<Model>>,
        gravity_W: Vector3<f64>,
    ) -> Result<Self, DynamicsModelError> {
        let model = model.into();
        if model.nq() != model.nv() {
            return Err(MmError::Unsupported("TreeDynamics needs nq == nv").into());
        }
        check_model(&model)?;
        let data = DynamicsData::with_gravity(&model, gravity_W)?;
        let n = model.nv();
        Ok(Self {
            perm: (0..n).collect(),
            q_tree: vec![0.0; n],
            v_tree: vec![0.0; n],
            w_tree: vec![0.0; n],
            model,
            data,
        })
    }

    /// Uses the coordinate order `perm`: user coordinate `k` is tree coordinate `perm[k]`.
    /// E.g. a planar URDF stored `[x_b, q1, q2]` is used as `[q1, q2, x_b]` with
    /// `perm = [1, 2, 0]`.
    ///
    /// # Errors
    /// [`MmError::DimensionMismatch`] if `perm.len() ≠ nv`; [`MmError::InvalidParameter`]
    /// if `perm` is not a permutation of `0..nv`.
    pub fn with_permutation(mut self, perm: &[usize]) -> Result<Self, MmError> {
        let n = self.model.nv();
        check_len("perm", perm.len(), n)?;
        let mut seen = vec![false; n];
        for &p in perm {
            if p >= n || seen[p] {
                return Err(MmError::InvalidParameter {
                    name: "perm",
                    value: p as f64,
                    reason: "must be a permutation of 0..nv",
                });
            }
            seen[p] = true;
        }
        self.perm.copy_from_slice(perm);
        Ok(self)
    }

    /// The tree model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The shared tree model (clone it to share the model with another block).
    pub fn shared_model(&self) -> &Arc<Model> {
        &self.model
    }

    /// The dynamics buffers (in tree order).
    pub fn data(&self) -> &DynamicsData {
        &self.data
    }

    /// The permutation (user coordinate `k` = tree coordinate `perm()[k]`).
    pub fn permutation(&self) -> &[usize] {
        &self.perm
    }

    fn load(&mut self, q: &[f64], v: Option<&[f64]>, w: Option<&[f64]>) -> Result<(), MmError> {
        let n = self.perm.len();
        check_vec("q", q, n)?;
        for (k, &p) in self.perm.iter().enumerate() {
            self.q_tree[p] = q[k];
        }
        if let Some(v) = v {
            check_vec("v", v, n)?;
            for (k, &p) in self.perm.iter().enumerate() {
                self.v_tree[p] = v[k];
            }
        }
        if let Some(w) = w {
            check_vec("a/tau", w, n)?;
            for (k, &p) in self.perm.iter().enumerate() {
                self.w_tree[p] = w[k];
            }
        }
        Ok(())
    }

    fn unload(perm: &[usize], tree: &DVector<f64>, out: &mut [f64]) {
        for (k, &p) in perm.iter().enumerate() {
            out[k] = tree[p];
        }
    }

    /// Inverse dynamics `τ = M a + C v + G` in user order (see [`crate::rnea()`]).
    ///
    /// # Errors
    /// Wrong lengths (including `tau`) or NaN/inf inputs.
    pub fn inverse_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        tau: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        check_len("tau", tau.len(), self.perm.len())?;
        self.load(q, Some(v), Some(a))?;
        let t = rnea(
            &self.model,
            &mut self.data,
            &self.q_tree,
            &self.v_tree,
            &self.w_tree,
        )?;
        Self::unload(&self.perm, t, tau.as_mut_slice());
        Ok(())
    }

    /// Forward dynamics `q̈ = M⁻¹ (τ − C v − G)` in user order by the articulated-body
    /// algorithm (see [`crate::aba()`]; O(n), the choice for long chains). The
    /// [`Dynamics::forward_dynamics`] of this type uses CRBA + tree `LᵀDL` instead, which is
    /// cheaper for the ≤ 9-DoF robots of this project (see `benches/README.md`).
    ///
    /// # Errors
    /// Wrong lengths (including `qdd`), NaN/inf inputs, [`MmError::Singular`].
    pub fn forward_dynamics_aba(
        &mut self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        qdd: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        check_len("qdd", qdd.len(), self.perm.len())?;
        self.load(q, Some(v), Some(tau))?;
        let a = aba(
            &self.model,
            &mut self.data,
            &self.q_tree,
            &self.v_tree,
            &self.w_tree,
        )?;
        Self::unload(&self.perm, a, qdd.as_mut_slice());
        Ok(())
    }
}

impl Dynamics for TreeDynamics {
    fn nv(&self) -> usize {
        self.perm.len()
    }

    /// `m` must be nv × nv (it is never resized).
    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MmError> {
        let n = self.perm.len();
        check_len("m.rows", m.nrows(), n)?;
        check_len("m.cols", m.ncols(), n)?;
        self.load(q, None, None)?;
        let mt = crba(&self.model, &mut self.data, &self.q_tree)?;
        for (c, &pc) in self.perm.iter().enumerate() {
            for (r, &pr) in self.perm.iter().enumerate() {
                m[(r, c)] = mt[(pr, pc)];
            }
        }
        Ok(())
    }

    fn coriolis(&mut self, q: &[f64], v: &[f64], c: &mut DVector<f64>) -> Result<(), MmError> {
        check_len("c", c.len(), self.perm.len())?;
        self.load(q, Some(v), None)?;
        let t = coriolis_vector(&self.model, &mut self.data, &self.q_tree, &self.v_tree)?;
        Self::unload(&self.perm, t, c.as_mut_slice());
        Ok(())
    }

    fn gravity(&mut self, q: &[f64], g: &mut DVector<f64>) -> Result<(), MmError> {
        check_len("g", g.len(), self.perm.len())?;
        self.load(q, None, None)?;
        let t = gravity(&self.model, &mut self.data, &self.q_tree)?;
        Self::unload(&self.perm, t, g.as_mut_slice());
        Ok(())
    }

    /// `C(q, v) v + G(q)` by one RNEA pass at zero acceleration (`scratch` unused).
    fn nonlinear_effects(
        &mut self,
        q: &[f64],
        v: &[f64],
        n: &mut DVector<f64>,
        _scratch: &mut DVector<f64>,
    ) -> Result<(), MmError> {
        check_len("n", n.len(), self.perm.len())?;
        self.load(q, Some(v), None)?;
        self.w_tree.fill(0.0);
        let t = rnea(
            &self.model,
            &mut self.data,
            &self.q_tree,
            &self.v_tree,
            &self.w_tree,
        )?;
        Self::unload(&self.perm, t, n.as_mut_slice());
        Ok(())
    }

    /// [`crate::forward_dynamics_crba()`]: CRBA and the tree-sparse `LᵀDL` factorisation
    /// (`ws` unused).
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        v: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
        _ws: &mut DynamicsWorkspace,
    ) -> Result<(), MmError> {
        let n = self.perm.len();
        check_len("qdd", qdd.len(), n)?;
        self.load(q, Some(v), Some(tau))?;
        let a = forward_dynamics_crba(
            &self.model,
            &mut self.data,
            &self.q_tree,
            &self.v_tree,
            &self.w_tree,
        )?;
        Self::unload(&self.perm, a, qdd);
        Ok(())
    }
}
