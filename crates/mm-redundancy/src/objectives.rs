//! Secondary objectives `w(q)` for null-space methods (thesis §2.1.2, below Eq. 2.8),
//! each with its exact gradient `∂w/∂q` (no finite differences).
//!
//! All objectives are to be **maximised** (the projected gradient ascends them, Eq. 2.8).
//! * [`Manipulability`]: `w = sqrt(det(J Jᵀ))` (Yoshikawa) of the task Jacobian.
//! * [`JointRange`]: `w = −1/(2n) Σ ((q_i − q̄_i)/(q_iM − q_im))²`.
//! * [`ObstacleClearance`]: `w = min_o ‖p(q) − o‖` of a robot control point.
//!
//! Real-time safe: yes, after construction (buffers are sized from `nv`).
#![allow(non_snake_case)]

use crate::linalg::{cholesky_det, cholesky_in_place, cholesky_solve_in_place, MAX_TASK};
use crate::task::TaskRows;
use mm_core::validate::{check_finite, check_len, check_vec};
use mm_core::{Kinematics, MmError};
use nalgebra::{DMatrix, Isometry3, Vector3, Vector6};

/// A differentiable secondary objective `w(q)` to maximise. `Send`, so that a resolver
/// holding objectives can move to another thread (a real-time loop).
pub trait Objective: std::fmt::Debug + Send {
    /// Returns `w(q)` and writes `∂w/∂q` (len nv) into `grad`. `model` is the robot whose
    /// task Jacobian J (rows `task` of J_WE) the resolver uses.
    fn evaluate(
        &mut self,
        model: &mut dyn Kinematics,
        task: &TaskRows,
        q: &[f64],
        grad: &mut [f64],
    ) -> Result<f64, MmError>;
}

/// A weighted sum `Σ c_i w_i(q)` of objectives with its gradient.
#[derive(Debug, Default)]
pub struct ObjectiveSet {
    terms: Vec<(f64, Box<dyn Objective>)>,
    tmp: Vec<f64>,
}

impl ObjectiveSet {
    /// An empty set for a model with `nv` velocity coordinates (gradient ≡ 0).
    pub fn new(nv: usize) -> Self {
        Self {
            terms: Vec::new(),
            tmp: vec![0.0; nv],
        }
    }

    /// Adds `weight · objective` (weight finite, may be any sign; > 0 to maximise).
    ///
    /// # Errors
    /// [`MmError::InvalidParameter`] for a non-finite weight.
    pub fn with(
        mut self,
        weight: f64,
        objective: impl Objective + 'static,
    ) -> Result<Self, MmError> {
        if !weight.is_finite() {
            return Err(MmError::InvalidParameter {
                name: "objective weight",
                value: weight,
                reason: "must be finite",
            });
        }
        self.terms.push((weight, Box::new(objective)));
        Ok(self)
    }

    /// True if there are no terms.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// Returns `Σ c_i w_i(q)` and writes its gradient into `grad` (len nv).
    pub fn evaluate(
        &mut self,
        model: &mut dyn Kinematics,
        task: &TaskRows,
        q: &[f64],
        grad: &mut [f64],
    ) -> Result<f64, MmError> {
        grad.fill(0.0);
        let mut w = 0.0;
        for (c, obj) in self.terms.iter_mut() {
            w += *c * obj.evaluate(model, task, q, &mut self.tmp)?;
            for (g, t) in grad.iter_mut().zip(self.tmp.iter()) {
                *g += *c * t;
            }
        }
        Ok(w)
    }
}

/// Manipulability `w(q) = sqrt(det(J Jᵀ))` of the task Jacobian (thesis §2.1.2, after its ref. 27;
/// for the planar 2-link arm it reduces to Eq. 4.5 `l1 l2 |sin q2|`).
///
/// Gradient: `∂w/∂q_k = w · tr((J Jᵀ)⁻¹ (∂J/∂q_k) Jᵀ)`. The columns of `∂J/∂q_k` are the
/// second derivatives `∂²p/∂q_k∂q_j` of the EE position, obtained exactly from the model's
/// `J̇(q, v) v` (whose linear part is the quadratic form `vᵀ H v`) by polarisation:
/// `H_kj = (Q(e_k + e_j) − Q(e_k) − Q(e_j)) / 2`, `nv (nv + 1) / 2` calls of `ee_jdot_v`.
/// Needs a position task (rows 0-2) and `nq = nv`.
#[derive(Debug, Clone)]
pub struct Manipulability {
    j_we: DMatrix<f64>,
    /// H[k*nv + j] = ∂²p/∂q_k∂q_j (3-vectors).
    hess: Vec<Vector3<f64>>,
    diag: Vec<Vector3<f64>>,
    v: Vec<f64>,
}

impl Manipulability {
    /// For a model with `nv` velocity coordinates.
    pub fn new(nv: usize) -> Self {
        Self {
            j_we: DMatrix::zeros(6, nv),
            hess: vec![Vector3::zeros(); nv * nv],
            diag: vec![Vector3::zeros(); nv],
            v: vec![0.0; nv],
        }
    }

    /// `w(q)` alone.
    pub fn value(
        &mut self,
        model: &mut dyn Kinematics,
        task: &TaskRows,
        q: &[f64],
    ) -> Result<f64, MmError> {
        model.ee_jacobian(q, &mut self.j_we)?;
        let (_, det) = gram(&self.j_we, task)?;
        Ok(det.max(0.0).sqrt())
    }
}

/// Gram matrix `J Jᵀ` of the task rows, its Cholesky factor (if regular) and det.
fn gram(
    j_we: &DMatrix<f64>,
    task: &TaskRows,
) -> Result<(Option<crate::linalg::Small>, f64), MmError> {
    let m = task.dim();
    let rows = task.rows();
    let mut a = [[0.0; MAX_TASK]; MAX_TASK];
    for i in 0..m {
        for k in 0..m {
            a[i][k] = (0..j_we.ncols())
                .map(|c| j_we[(rows[i], c)] * j_we[(rows[k], c)])
                .sum();
        }
    }
    let mut l = a;
    match cholesky_in_place(&mut l, m, "J Jᵀ") {
        Ok(()) => Ok((Some(l), cholesky_det(&l, m))),
        Err(MmError::Singular { .. }) => Ok((None, 0.0)),
        Err(e) => Err(e),
    }
}

impl Objective for Manipulability {
    fn evaluate(
        &mut self,
        model: &mut dyn Kinematics,
        task: &TaskRows,
        q: &[f64],
        grad: &mut [f64],
    ) -> Result<f64, MmError> {
        let nv = self.v.len();
        check_len("grad", grad.len(), nv)?;
        if !task.is_position() {
            return Err(MmError::Unsupported(
                "manipulability gradient needs a position task (rows 0-2 of J_WE)",
            ));
        }
        if model.nq() != nv || model.nv() != nv {
            return Err(MmError::Unsupported(
                "manipulability gradient needs a model with nq = nv = the objective's nv",
            ));
        }
        model.ee_jacobian(q, &mut self.j_we)?;
        let (l, det) = gram(&self.j_we, task)?;
        let Some(l) = l else {
            // Singular: w = 0 is the minimum; no useful direction from this formula.
            grad.fill(0.0);
            return Ok(0.0);
        };
        let w = det.sqrt();
        // Hessian of p by polarisation of the quadratic form Q(v) = linear part of J̇(q,v) v.
        let mut dj = Vector6::zeros();
        for k in 0..nv {
            self.v.fill(0.0);
            self.v[k] = 1.0;
            model.ee_jdot_v(q, &self.v, &mut dj)?;
            self.diag[k] = dj.fixed_rows::<3>(0).into_owned();
        }
        for k in 0..nv {
            self.hess[k * nv + k] = self.diag[k];
            for j in (k + 1)..nv {
                self.v.fill(0.0);
                self.v[k] = 1.0;
                self.v[j] = 1.0;
                model.ee_jdot_v(q, &self.v, &mut dj)?;
                let h = (dj.fixed_rows::<3>(0) - self.diag[k] - self.diag[j]) * 0.5;
                self.hess[k * nv + j] = h;
                self.hess[j * nv + k] = h;
            }
        }
        let m = task.dim();
        let rows = task.rows();
        for k in 0..nv {
            // B = (∂J/∂q_k) Jᵀ (m × m); tr(A⁻¹ B) = Σ_i (A⁻¹ B)_ii, columnwise solves.
            let mut tr = 0.0;
            for i in 0..m {
                let mut col = [0.0; MAX_TASK];
                for (r, cr) in col.iter_mut().enumerate().take(m) {
                    *cr = (0..nv)
                        .map(|c| self.hess[k * nv + c][rows[r]] * self.j_we[(rows[i], c)])
                        .sum();
                }
                cholesky_solve_in_place(&l, m, &mut col);
                tr += col[i];
            }
            grad[k] = w * tr;
        }
        Ok(w)
    }
}

/// Joint-range objective `w = −1/(2n) Σ_i ((q_i − q̄_i)/(q_iM − q_im))²` (thesis §2.1.2),
/// `q̄_i` the middle of `[q_im, q_iM]`, `n = nv`. Joints with an infinite bound (e.g. the
/// base) are left out of the sum (their term is 0); `∂w/∂q_i = −(q_i − q̄_i)/(n (q_iM − q_im)²)`.
#[derive(Debug, Clone)]
pub struct JointRange {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl JointRange {
    /// Bounds `lower`, `upper` (len nv, rad or m; ±inf for an unlimited joint).
    ///
    /// # Errors
    /// Different lengths, NaN, or `lower ≥ upper` for a joint.
    pub fn new(lower: &[f64], upper: &[f64]) -> Result<Self, MmError> {
        check_len("upper", upper.len(), lower.len())?;
        for (&lo, &hi) in lower.iter().zip(upper) {
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(MmError::InvalidParameter {
                    name: "joint range",
                    value: hi - lo,
                    reason: "needs lower < upper, no NaN",
                });
            }
        }
        Ok(Self {
            lower: lower.to_vec(),
            upper: upper.to_vec(),
        })
    }
}

impl Objective for JointRange {
    fn evaluate(
        &mut self,
        _model: &mut dyn Kinematics,
        _task: &TaskRows,
        q: &[f64],
        grad: &mut [f64],
    ) -> Result<f64, MmError> {
        let n = self.lower.len();
        check_vec("q", q, n)?;
        check_len("grad", grad.len(), n)?;
        let mut w = 0.0;
        for i in 0..n {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            if lo.is_finite() && hi.is_finite() {
                let range = hi - lo;
                let e = q[i] - 0.5 * (lo + hi);
                w -= (e / range).powi(2) / (2.0 * n as f64);
                grad[i] = -e / (n as f64 * range * range);
            } else {
                grad[i] = 0.0;
            }
        }
        Ok(w)
    }
}

/// Obstacle clearance `w = min_o ‖p_WC(q) − o‖` (thesis §2.1.2) of a control point C of the
/// robot (e.g. the elbow or the base), given as its own [`Kinematics`] model whose
/// "end-effector" is C (same q as the robot). Obstacles are points `o` in W (m).
/// Gradient (of the closest obstacle): `J_WCᵀ (p − o) / ‖p − o‖` (linear rows of J_WC).
#[derive(Debug)]
pub struct ObstacleClearance<P> {
    point: P,
    obstacles: Vec<Vector3<f64>>,
    j: DMatrix<f64>,
}

impl<P: Kinematics + std::fmt::Debug> ObstacleClearance<P> {
    /// Clearance of `point`'s frame from `obstacles` (≥ 1, finite, in W, m).
    ///
    /// # Errors
    /// No obstacle, or a non-finite coordinate.
    pub fn new(point: P, obstacles: &[Vector3<f64>]) -> Result<Self, MmError> {
        if obstacles.is_empty() {
            return Err(MmError::InvalidParameter {
                name: "obstacles",
                value: 0.0,
                reason: "at least one obstacle point",
            });
        }
        for o in obstacles {
            check_finite("obstacle", o.as_slice())?;
        }
        let nv = point.nv();
        Ok(Self {
            point,
            obstacles: obstacles.to_vec(),
            j: DMatrix::zeros(6, nv),
        })
    }
}

impl<P: Kinematics + std::fmt::Debug + Send> Objective for ObstacleClearance<P> {
    fn evaluate(
        &mut self,
        _model: &mut dyn Kinematics,
        _task: &TaskRows,
        q: &[f64],
        grad: &mut [f64],
    ) -> Result<f64, MmError> {
        check_len("grad", grad.len(), self.point.nv())?;
        let mut x = Isometry3::identity();
        self.point.ee_pose(q, &mut x)?;
        let p = x.translation.vector;
        let mut best = f64::INFINITY;
        let mut dir = Vector3::zeros();
        for o in &self.obstacles {
            let d = p - o;
            let n = d.norm();
            if n < best {
                best = n;
                dir = d;
            }
        }
        if best.is_nan() || best <= 0.0 {
            return Err(MmError::Singular {
                what: "obstacle clearance (control point on an obstacle)",
                measure: best,
            });
        }
        dir /= best;
        self.point.ee_jacobian(q, &mut self.j)?;
        for (c, g) in grad.iter_mut().enumerate() {
            *g = (0..3).map(|r| self.j[(r, c)] * dir[r]).sum();
        }
        Ok(best)
    }
}

/// Validates a gain `k ≥ 0`.
pub(crate) fn check_gain(name: &'static str, k: f64) -> Result<(), MmError> {
    mm_core::validate::check_non_negative(name, k)
}
