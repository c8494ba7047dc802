//! The task (which rows of J_WE the resolvers track) and the shared weighted, damped
//! pseudo-inverse workspace (thesis Eq. 2.5-2.7).
//!
//! For a task Jacobian `J` (m × nv, the selected rows of J_WE), a diagonal positive weight
//! `W` (nv) and a damping `λ ≥ 0`:
//!
//! ```text
//! J_W⁺ = W⁻¹ Jᵀ (J W⁻¹ Jᵀ + λ² I)⁻¹          (Eq. 2.5; λ = 0, W = I gives Eq. 2.6)
//! N_W  = I − J_W⁺ J                          (null-space projector of Eq. 2.7)
//! ```
//!
//! Nothing is formed explicitly: `A = J W⁻¹ Jᵀ + λ² I` (m × m, m ≤ 6) is Cholesky-factored
//! on a stack array and `J_W⁺ x`, `N_W x` are applied with loops over J's entries, so the
//! whole path is allocation-free after construction (a damped Cholesky instead of
//! an SVD pseudo-inverse, which allocates). With `λ > 0` (damped least squares) `J N_W = O(λ²)` instead of 0.
#![allow(non_snake_case)]

use crate::linalg::{cholesky_in_place, cholesky_solve_in_place, Small, MAX_TASK};
use mm_core::validate::{check_finite, check_len, check_non_negative, check_positive};
use mm_core::{Kinematics, MmError};
use nalgebra::{DMatrix, Vector6};

/// Which rows of the 6 × nv Jacobian J_WE form the task (0-2: linear velocity of E in W,
/// 3-5: angular velocity in W), in order. At most 6 rows, no repetitions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskRows {
    rows: [usize; MAX_TASK],
    m: usize,
}

impl TaskRows {
    /// The end-effector position in 3-D: rows `[0, 1, 2]` (m = 3; the spatial models).
    pub const fn position() -> Self {
        Self {
            rows: [0, 1, 2, 0, 0, 0],
            m: 3,
        }
    }

    /// The end-effector position in the vertical x-y plane: rows `[0, 1]` (m = 2; the
    /// thesis' planar model, §3.1).
    pub const fn planar_position() -> Self {
        Self {
            rows: [0, 1, 0, 0, 0, 0],
            m: 2,
        }
    }

    /// Position and orientation: rows `[0, …, 5]` (m = 6).
    pub const fn pose() -> Self {
        Self {
            rows: [0, 1, 2, 3, 4, 5],
            m: 6,
        }
    }

    /// Arbitrary rows of J_WE.
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] if `rows` is empty, longer than 6, has an index > 5 or
    /// a repeated index.
    pub fn new(rows: &[usize]) -> Result<Self, MmError> {
        if rows.is_empty() || rows.len() > MAX_TASK {
            return Err(MmError::InvalidParameter {
                name: "task rows",
                value: rows.len() as f64,
                reason: "between 1 and 6 rows of J_WE",
            });
        }
        let mut r = [0; MAX_TASK];
        for (i, &row) in rows.iter().enumerate() {
            if row >= 6 || rows[..i].contains(&row) {
                return Err(MmError::InvalidParameter {
                    name: "task row",
                    value: row as f64,
                    reason: "row indices of J_WE are 0..=5 and distinct",
                });
            }
            r[i] = row;
        }
        Ok(Self {
            rows: r,
            m: rows.len(),
        })
    }

    /// Task dimension m.
    pub const fn dim(&self) -> usize {
        self.m
    }

    /// The selected rows of J_WE.
    pub fn rows(&self) -> &[usize] {
        &self.rows[..self.m]
    }

    /// True if every row is a linear-velocity row (0-2), i.e. the task is a position.
    pub fn is_position(&self) -> bool {
        self.rows().iter().all(|&r| r < 3)
    }

    /// Copies the task rows of a 6-vector (e.g. `J̇ v` or a twist) into `out[..m]`.
    pub fn select(&self, x: &Vector6<f64>, out: &mut [f64; MAX_TASK]) {
        for (i, &r) in self.rows().iter().enumerate() {
            out[i] = x[r];
        }
    }
}

/// Buffers and factor of the weighted, damped pseudo-inverse of a model's task Jacobian.
///
/// Real-time safe: yes (every method is allocation-free after [`PinvWorkspace::new`]).
#[derive(Debug, Clone)]
pub struct PinvWorkspace {
    task: TaskRows,
    /// J_WE (6 × nv) at the last loaded configuration.
    pub(crate) j_we: DMatrix<f64>,
    w_inv: Vec<f64>,
    lambda2: f64,
    l: Small,
}

impl PinvWorkspace {
    /// A workspace for `nv` velocity coordinates, the task `task`, joint weights `weights`
    /// (W's diagonal, len nv, each > 0; large weight = joint moves less) and damping `λ`
    /// (`damping ≥ 0`; 0 gives the exact weighted pseudo-inverse of Eq. 2.5).
    ///
    /// # Errors
    /// Wrong `weights` length, non-positive/non-finite weight, negative/non-finite damping,
    /// or `nv < task.dim()` (no redundancy to resolve).
    pub fn new(nv: usize, task: TaskRows, weights: &[f64], damping: f64) -> Result<Self, MmError> {
        check_len("weights", weights.len(), nv)?;
        for &w in weights {
            check_positive("weight", w)?;
        }
        check_non_negative("damping", damping)?;
        if nv < task.dim() {
            return Err(MmError::InvalidParameter {
                name: "nv",
                value: nv as f64,
                reason: "the model needs at least as many joints as task rows",
            });
        }
        Ok(Self {
            task,
            j_we: DMatrix::zeros(6, nv),
            w_inv: weights.iter().map(|w| 1.0 / w).collect(),
            lambda2: damping * damping,
            l: [[0.0; MAX_TASK]; MAX_TASK],
        })
    }

    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.w_inv.len()
    }

    /// The task.
    pub fn task(&self) -> &TaskRows {
        &self.task
    }

    /// Task Jacobian entry `J[i, k]` (row i of the task, joint k).
    #[inline]
    pub fn j(&self, i: usize, k: usize) -> f64 {
        self.j_we[(self.task.rows[i], k)]
    }

    /// Computes J_WE at `q` with `model` and factors `A = J W⁻¹ Jᵀ + λ² I`.
    ///
    /// # Errors
    /// The model's errors (wrong length, NaN), or [`MmError::Singular`] if `A` is singular
    /// (λ = 0 at a singular configuration).
    pub fn load<K: Kinematics + ?Sized>(
        &mut self,
        model: &mut K,
        q: &[f64],
    ) -> Result<(), MmError> {
        model.ee_jacobian(q, &mut self.j_we)?;
        check_finite("J_WE", self.j_we.as_slice())?;
        self.factor()
    }

    /// Factors `A` for the Jacobian currently stored.
    pub(crate) fn factor(&mut self) -> Result<(), MmError> {
        let m = self.task.m;
        let nv = self.nv();
        for i in 0..m {
            for k in 0..=i {
                let mut s = 0.0;
                for c in 0..nv {
                    s += self.j(i, c) * self.w_inv[c] * self.j(k, c);
                }
                self.l[i][k] = s;
                self.l[k][i] = s;
            }
            self.l[i][i] += self.lambda2;
        }
        cholesky_in_place(&mut self.l, m, "J W⁻¹ Jᵀ + λ² I")
    }

    /// `out = J_W⁺ v` (Eq. 2.5) for the task vector `v[..m]`.
    pub fn apply_pinv(&self, v: &[f64; MAX_TASK], out: &mut [f64]) {
        let m = self.task.m;
        let mut y = *v;
        cholesky_solve_in_place(&self.l, m, &mut y);
        for (c, o) in out.iter_mut().enumerate() {
            let mut s = 0.0;
            for (i, yi) in y.iter().enumerate().take(m) {
                s += self.j(i, c) * yi;
            }
            *o = self.w_inv[c] * s;
        }
    }

    /// `x ← N_W x = x − J_W⁺ J x` (the projector of Eq. 2.7).
    pub fn project_null(&self, x: &mut [f64]) {
        let m = self.task.m;
        let mut jx = [0.0; MAX_TASK];
        for (i, jxi) in jx.iter_mut().enumerate().take(m) {
            *jxi = (0..x.len()).map(|c| self.j(i, c) * x[c]).sum();
        }
        cholesky_solve_in_place(&self.l, m, &mut jx);
        for (c, xc) in x.iter_mut().enumerate() {
            let mut s = 0.0;
            for (i, yi) in jx.iter().enumerate().take(m) {
                s += self.j(i, c) * yi;
            }
            *xc -= self.w_inv[c] * s;
        }
    }

    /// `out[..m] = J x`.
    pub fn apply_j(&self, x: &[f64], out: &mut [f64; MAX_TASK]) {
        for (i, o) in out.iter_mut().enumerate().take(self.task.m) {
            *o = (0..x.len()).map(|c| self.j(i, c) * x[c]).sum();
        }
    }

    /// Writes the null-space projector `N_W = I − J_W⁺ J` (nv × nv) for the loaded
    /// Jacobian into `n` (which must be nv × nv); column by column, allocation-free.
    ///
    /// # Errors
    /// [`MmError::DimensionMismatch`] if `n` is not nv × nv.
    pub fn projector(&self, n: &mut DMatrix<f64>) -> Result<(), MmError> {
        let nv = self.nv();
        check_len("N rows", n.nrows(), nv)?;
        check_len("N cols", n.ncols(), nv)?;
        for c in 0..nv {
            let mut col = n.column_mut(c);
            col.fill(0.0);
            col[c] = 1.0;
            self.project_null(col.as_mut_slice());
        }
        Ok(())
    }
}

/// Copies a task vector (len m) into a stack array, checking length and finiteness.
pub(crate) fn task_vector(
    what: &'static str,
    x: &[f64],
    m: usize,
) -> Result<[f64; MAX_TASK], MmError> {
    check_len(what, x.len(), m)?;
    check_finite(what, x)?;
    let mut out = [0.0; MAX_TASK];
    out[..m].copy_from_slice(x);
    Ok(out)
}
