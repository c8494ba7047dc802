//! A small dense QP on clarabel 0.11, built once and updated in place.
//!
//! ```text
//! minimise ½ xᵀ P x + cᵀ x    subject to   A x + s = b,  s ∈ K
//! ```
//! with `P` (n × n, symmetric PSD, all upper-triangular entries kept) and `A` (m × n, every
//! entry kept), so that new values can be written through clarabel's update API without
//! changing the sparsity pattern (clarabel 0.11 needs `presolve_enable = false` and
//! `input_sparse_dropzeros = false`; we also disable equilibration so that the scaling
//! computed at construction never goes stale after an update).
//!
//! After each interior-point solve the answer is *polished* on the identified active set
//! (see [`DenseQp::solve`]), which makes it exact to rounding whenever no second-order cone
//! is active.
//!
//! Allocation: `new` allocates (clarabel's setup, ~100 allocations); each [`DenseQp::solve`]
//! allocates exactly once — clarabel's internal timers on a reused solver, no setting turns
//! it off (measured in `tests/allocations.rs`). Not real-time safe in the strict sense; use
//! the analytic resolvers in a hard loop.
#![allow(non_snake_case)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use mm_core::MmError;

/// A dense QP with a fixed shape `(n, m, cones)` whose data can be rewritten in place.
pub struct DenseQp {
    n: usize,
    m: usize,
    /// Upper triangle of P, column-major: column j holds rows 0..=j.
    pub(crate) p_vals: Vec<f64>,
    /// Linear cost c (n).
    pub(crate) c: Vec<f64>,
    /// A, column-major (m × n).
    pub(crate) a_vals: Vec<f64>,
    /// Right-hand side b (m).
    pub(crate) b: Vec<f64>,
    solver: DefaultSolver<f64>,
    /// The last solution (n).
    x: Vec<f64>,
    /// Rows of zero cones (equalities) and of second-order cones: (first row, dimension).
    zero_rows: Vec<(usize, usize)>,
    soc_rows: Vec<(usize, usize)>,
    /// Polishing buffers: KKT matrix (n + m)², right-hand side, candidate.
    kkt: Vec<f64>,
    rhs: Vec<f64>,
    active: Vec<usize>,
}

impl std::fmt::Debug for DenseQp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseQp")
            .field("n", &self.n)
            .field("m", &self.m)
            .field("x", &self.x)
            .finish_non_exhaustive()
    }
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .equilibrate_enable(false)
        .max_iter(100)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .expect("constant clarabel settings are valid")
}

impl DenseQp {
    /// A QP with `n` variables and constraint rows partitioned into `cones` (zero,
    /// nonnegative or second-order cones; their dimensions sum to m). Data starts as `P = I`, `c = 0`, `A = 0`, `b = 1`; write the
    /// real data with the setters before [`DenseQp::solve`].
    ///
    /// # Errors
    /// [`MmError::Solver`] if clarabel rejects the shape.
    pub fn new(n: usize, cones: &[SupportedConeT<f64>]) -> Result<Self, MmError> {
        let mut m = 0;
        let mut zero_rows = Vec::new();
        let mut soc_rows = Vec::new();
        for cone in cones {
            m += match cone {
                SupportedConeT::ZeroConeT(k) => {
                    zero_rows.push((m, *k));
                    *k
                }
                SupportedConeT::NonnegativeConeT(k) => *k,
                SupportedConeT::SecondOrderConeT(k) => {
                    soc_rows.push((m, *k));
                    *k
                }
                _ => {
                    return Err(MmError::Unsupported(
                        "DenseQp supports zero, nonnegative and second-order cones",
                    ))
                }
            };
        }
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut p_vals = Vec::new();
        colptr.push(0);
        for j in 0..n {
            for i in 0..=j {
                rowval.push(i);
                p_vals.push(if i == j { 1.0 } else { 0.0 });
            }
            colptr.push(rowval.len());
        }
        let P = CscMatrix::new(n, n, colptr, rowval, p_vals.clone());
        let mut acol = Vec::with_capacity(n + 1);
        let mut arow = Vec::new();
        acol.push(0);
        for _ in 0..n {
            arow.extend(0..m);
            acol.push(arow.len());
        }
        let a_vals = vec![0.0; m * n];
        let A = CscMatrix::new(m, n, acol, arow, a_vals.clone());
        let c = vec![0.0; n];
        let b = vec![1.0; m];
        let solver = DefaultSolver::new(&P, &c, &A, &b, cones, settings())
            .map_err(|_| MmError::Solver("clarabel rejected the QP shape"))?;
        Ok(Self {
            n,
            m,
            p_vals,
            c,
            a_vals,
            b,
            solver,
            x: vec![0.0; n],
            zero_rows,
            soc_rows,
            kkt: vec![0.0; (n + m) * (n + m)],
            rhs: vec![0.0; n + m],
            active: Vec::with_capacity(m),
        })
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of constraint rows.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Index of `P[i][j]` (i ≤ j) in the upper-triangular value array.
    #[inline]
    pub(crate) fn p_index(i: usize, j: usize) -> usize {
        j * (j + 1) / 2 + i
    }

    /// Sets `P[i][j] = P[j][i] = v`.
    #[inline]
    pub fn set_p(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        self.p_vals[Self::p_index(i, j)] = v;
    }

    /// Sets `A[row][col] = v`.
    #[inline]
    pub fn set_a(&mut self, row: usize, col: usize, v: f64) {
        self.a_vals[col * self.m + row] = v;
    }

    /// Sets `c[i] = v`.
    #[inline]
    pub fn set_c(&mut self, i: usize, v: f64) {
        self.c[i] = v;
    }

    /// Sets `b[row] = v`.
    #[inline]
    pub fn set_b(&mut self, row: usize, v: f64) {
        self.b[row] = v;
    }

    /// Pushes the current data into clarabel and solves, then polishes the answer on the
    /// active set identified from the slacks (exact KKT solve, kept only if feasible with
    /// non-negative multipliers; skipped while a second-order cone is active). Read the
    /// result with [`DenseQp::solution`].
    ///
    /// # Errors
    /// [`MmError::NonFinite`] for NaN/inf data; [`MmError::Solver`] if clarabel reports
    /// anything but (almost) solved.
    pub fn solve(&mut self) -> Result<(), MmError> {
        mm_core::validate::check_finite("QP P", &self.p_vals)?;
        mm_core::validate::check_finite("QP c", &self.c)?;
        mm_core::validate::check_finite("QP A", &self.a_vals)?;
        mm_core::validate::check_finite("QP b", &self.b)?;
        let upd = |r: Result<(), clarabel::solver::DataUpdateError>| {
            r.map_err(|_| MmError::Solver("clarabel refused the data update"))
        };
        upd(self.solver.update_P(&self.p_vals))?;
        upd(self.solver.update_q(&self.c))?;
        upd(self.solver.update_A(&self.a_vals))?;
        upd(self.solver.update_b(&self.b))?;
        self.solver.solve();
        match self.solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(MmError::Solver("QP infeasible"))
            }
            _ => return Err(MmError::Solver("QP not solved")),
        }
        self.x.copy_from_slice(&self.solver.solution.x);
        self.polish();
        Ok(())
    }

    /// `b[row] − A[row] · x`.
    fn slack(&self, row: usize, x: &[f64]) -> f64 {
        self.b[row]
            - (0..self.n)
                .map(|j| self.a_vals[j * self.m + row] * x[j])
                .sum::<f64>()
    }

    fn is_zero_row(&self, row: usize) -> bool {
        self.zero_rows.iter().any(|&(s, k)| row >= s && row < s + k)
    }

    fn is_soc_row(&self, row: usize) -> bool {
        self.soc_rows.iter().any(|&(s, k)| row >= s && row < s + k)
    }

    fn soc_margin(&self, x: &[f64]) -> f64 {
        let mut worst = f64::INFINITY;
        for &(s, k) in &self.soc_rows {
            let t = self.slack(s, x);
            let r: f64 = (s + 1..s + k)
                .map(|i| self.slack(i, x).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.min(t - r);
        }
        worst
    }

    /// Polishing (as in OSQP): the interior-point answer sits up to ~1e-5 inside constraints
    /// that are (nearly) active. Take the rows whose slack is below 1e-4 as the active set,
    /// solve the equality-constrained KKT system `[P Aₐᵀ; Aₐ 0] [x; λ] = [−c; bₐ]` exactly,
    /// drop rows with negative multipliers and repeat; keep the result only if it is
    /// feasible, otherwise keep the interior-point solution. Skipped while a second-order
    /// cone is active (its boundary is not linear). Allocation-free (preallocated buffers;
    /// `Vec::remove` on the preallocated active list does not allocate).
    fn polish(&mut self) {
        const TOL: f64 = 1e-4;
        let (n, m) = (self.n, self.m);
        let x0 = self.solver.solution.x.as_slice();
        if !self.soc_rows.is_empty() && self.soc_margin(x0) < 1e-6 {
            return;
        }
        self.active.clear();
        for row in 0..m {
            if self.is_soc_row(row) {
                continue;
            }
            if self.is_zero_row(row) || self.slack(row, x0) < TOL * self.b[row].abs().max(1.0) {
                self.active.push(row);
            }
        }
        // A few active-set iterations from the identified set: drop the row with the most
        // negative multiplier until the multipliers are non-negative.
        for _ in 0..=m {
            let k = self.active.len();
            let dim = n + k;
            let kkt = &mut self.kkt[..dim * dim];
            kkt.fill(0.0);
            for i in 0..n {
                for j in 0..n {
                    let (a, b) = if i <= j { (i, j) } else { (j, i) };
                    kkt[i * dim + j] = self.p_vals[Self::p_index(a, b)];
                }
                self.rhs[i] = -self.c[i];
            }
            for (r, &row) in self.active.iter().enumerate() {
                for j in 0..n {
                    let a = self.a_vals[j * m + row];
                    kkt[(n + r) * dim + j] = a;
                    kkt[j * dim + n + r] = a;
                }
                self.rhs[n + r] = self.b[row];
            }
            if !solve_dense(kkt, dim, &mut self.rhs[..dim]) {
                return;
            }
            // Multipliers of active inequality rows must be ≥ 0 (Ax ≤ b convention).
            let mut worst = (-1e-9, None);
            for (r, &row) in self.active.iter().enumerate() {
                if !self.is_zero_row(row) && self.rhs[n + r] < worst.0 {
                    worst = (self.rhs[n + r], Some(r));
                }
            }
            if let (_, Some(r)) = worst {
                self.active.remove(r);
                continue;
            }
            let cand = &self.rhs[..n];
            for row in 0..m {
                if !self.is_soc_row(row) && !self.is_zero_row(row) && self.slack(row, cand) < -1e-9
                {
                    return;
                }
            }
            if !self.soc_rows.is_empty() && self.soc_margin(cand) < -1e-9 {
                return;
            }
            if cand.iter().all(|v| v.is_finite()) {
                self.x.copy_from_slice(cand);
            }
            return;
        }
    }

    /// The solution of the last successful [`DenseQp::solve`] (n).
    pub fn solution(&self) -> &[f64] {
        &self.x
    }

    /// `b[row]`.
    pub fn b(&self, row: usize) -> f64 {
        self.b[row]
    }
}

/// Solves the row-major `n × n` system `a x = b` in place by Gaussian elimination with
/// partial pivoting (`b` becomes `x`); false if (numerically) singular.
fn solve_dense(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    let scale = a
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for k in 0..n {
        let mut piv = k;
        for i in (k + 1)..n {
            if a[i * n + k].abs() > a[piv * n + k].abs() {
                piv = i;
            }
        }
        if a[piv * n + k].abs() <= 1e-13 * scale {
            return false;
        }
        if piv != k {
            for j in 0..n {
                a.swap(k * n + j, piv * n + j);
            }
            b.swap(k, piv);
        }
        for i in (k + 1)..n {
            let f = a[i * n + k] / a[k * n + k];
            if f != 0.0 {
                for j in k..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in (i + 1)..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
    true
}
