//! A small dense QP on clarabel 0.11, built once and updated in place.
//!
//! ```text
//! minimise ½ xᵀ P x + cᵀ x    subject to   A x + s = b,  s ∈ K
//! ```
//! with `P` (n × n, symmetric PSD, all upper-triangular entries kept) and `A` (m × n, every
//! entry kept), so that new values can be written through clarabel's update API without
//! changing the sparsity pattern (DEPS.md: needs `presolve_enable = false` and
//! `input_sparse_dropzeros = false`; we also disable equilibration so that the scaling
//! computed at construction never goes stale after an update).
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
        for cone in cones {
            m += match cone {
                SupportedConeT::ZeroConeT(k)
                | SupportedConeT::NonnegativeConeT(k)
                | SupportedConeT::SecondOrderConeT(k) => *k,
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

    /// Pushes the current data into clarabel and solves; read the result with
    /// [`DenseQp::solution`].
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
        Ok(())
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
