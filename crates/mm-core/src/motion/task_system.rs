//! Assembly and solution of the square split-task system shared by the motion controllers.
#![allow(non_snake_case)]

use crate::linalg::{cholesky_in_place, cholesky_solve_in_place, lu_solve_in_place};
use crate::task::{ArmTask, ArmTaskKind, BaseCoordinates};
use crate::MmError;
use nalgebra::{DMatrix, DVector};

/// How the last task system was solved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveStatus {
    /// The arm Jacobian was (near) singular and damped least squares was used.
    pub singular: bool,
    /// Smallest relative LU pivot of the task Jacobian (1 = well conditioned, 0 = singular).
    pub min_relative_pivot: f64,
}

/// Arm-task rows of the 6-row `J_AE` used by each task kind.
pub(crate) fn arm_rows(kind: ArmTaskKind) -> &'static [usize] {
    match kind {
        ArmTaskKind::PlanarPosition => &[0, 1],
        ArmTaskKind::Position => &[0, 1, 2],
        ArmTaskKind::Pose => &[0, 1, 2, 3, 4, 5],
    }
}

/// Preallocated buffers for `J_task x = b`.
#[derive(Debug, Clone)]
pub(crate) struct TaskSystem {
    pub kind: ArmTaskKind,
    pub base: BaseCoordinates,
    jac: DMatrix<f64>,
    normal: DMatrix<f64>,
    pub rhs: DVector<f64>,
    pub sol: DVector<f64>,
    pub damping: f64,
    pub pivot_threshold: f64,
    /// Velocity coordinates that are not base coordinates (the arm's), in order.
    arm_cols: Vec<usize>,
    /// Base coordinate indices, in row order of the base rows.
    base_idx: Vec<usize>,
    /// The arm block `J_A[:, arm_cols]` (dim × dim), its LU workspace and right-hand side.
    arm_block: DMatrix<f64>,
    lu_arm: DMatrix<f64>,
    rhs_arm: DVector<f64>,
    /// `J_A[:, base]` (dim × nbase; zero for models that follow the `SplitKinematics`
    /// contract, kept for generality).
    cross: DMatrix<f64>,
    /// Largest |entry| of the task Jacobian (≥ 1: the base rows are unit rows).
    scale: f64,
}

impl TaskSystem {
    /// Checks that the task is square for a model with `nv` coordinates.
    pub fn new(
        kind: ArmTaskKind,
        base: BaseCoordinates,
        nv: usize,
        damping: f64,
    ) -> Result<Self, MmError> {
        let nbase = base.as_array().iter().filter(|b| b.is_some()).count();
        let n = kind.dim() + nbase;
        if n != nv {
            return Err(MmError::DimensionMismatch {
                what: "split task rows (arm task + base coordinates) vs nv",
                expected: nv,
                got: n,
            });
        }
        for idx in base.as_array().into_iter().flatten() {
            if idx >= nv {
                return Err(MmError::DimensionMismatch {
                    what: "base coordinate index",
                    expected: nv,
                    got: idx,
                });
            }
        }
        crate::validate::check_positive("damping", damping)?;
        let base_idx: Vec<usize> = base.as_array().into_iter().flatten().collect();
        let arm_cols: Vec<usize> = (0..nv).filter(|j| !base_idx.contains(j)).collect();
        let dim = kind.dim();
        let nbase = base_idx.len();
        Ok(Self {
            arm_cols,
            base_idx,
            arm_block: DMatrix::zeros(dim, dim),
            cross: DMatrix::zeros(dim, nbase),
            scale: 1.0,
            lu_arm: DMatrix::zeros(dim, dim),
            rhs_arm: DVector::zeros(dim),
            kind,
            base,
            jac: DMatrix::zeros(nv, nv),
            normal: DMatrix::zeros(nv, nv),
            rhs: DVector::zeros(nv),
            sol: DVector::zeros(nv),
            damping,
            pivot_threshold: 1e-6,
        })
    }

    /// Copies the arm rows of the task Jacobian, split into the arm block and the base
    /// cross terms (the full matrix is only assembled if the damped fallback needs it).
    pub fn assemble(&mut self, task: &ArmTask) {
        let rows = arm_rows(self.kind);
        let dim = rows.len();
        // Column-major storage: column c of J_AE starts at c · stride.
        let stride = task.J_AE.nrows();
        let jac = task.J_AE.as_slice();
        let mut scale: f64 = 1.0;
        let block = self.arm_block.as_mut_slice();
        for (jj, &c) in self.arm_cols.iter().enumerate() {
            let col = &jac[c * stride..(c + 1) * stride];
            for (r, &src) in rows.iter().enumerate() {
                let x = col[src];
                if x.abs() > scale {
                    scale = x.abs();
                }
                block[r + jj * dim] = x;
            }
        }
        let cross = self.cross.as_mut_slice();
        for (b, &c) in self.base_idx.iter().enumerate() {
            let col = &jac[c * stride..(c + 1) * stride];
            for (r, &src) in rows.iter().enumerate() {
                let x = col[src];
                if x.abs() > scale {
                    scale = x.abs();
                }
                cross[r + b * dim] = x;
            }
        }
        self.scale = scale;
    }

    /// The full task Jacobian `[[J_A], [base unit rows]]` into `jac`.
    fn full_jacobian(&mut self) {
        let dim = self.kind.dim();
        self.jac.fill(0.0);
        for (jj, &c) in self.arm_cols.iter().enumerate() {
            for r in 0..dim {
                self.jac[(r, c)] = self.arm_block[(r, jj)];
            }
        }
        for (b, &c) in self.base_idx.iter().enumerate() {
            for r in 0..dim {
                self.jac[(r, c)] = self.cross[(r, b)];
            }
            self.jac[(dim + b, c)] = 1.0;
        }
    }

    /// Solves `J_task · sol = rhs`; near-singular systems are solved by damped least
    /// squares `(JᵀJ + λ² I) sol = Jᵀ rhs`.
    ///
    /// The system is block triangular (base rows are unit rows), so the base coordinates
    /// are read off directly and only the arm block (dim × dim) is factorised.
    pub fn solve(&mut self) -> Result<SolveStatus, MmError> {
        let n = self.jac.nrows();
        let dim = self.kind.dim();
        {
            let (sol, rhs) = (self.sol.as_mut_slice(), self.rhs.as_slice());
            for (b, &idx) in self.base_idx.iter().enumerate() {
                sol[idx] = rhs[dim + b];
            }
            // Arm rows: J_A[:, arm] α_arm = rhs_arm − J_A[:, base] α_base.
            let (cross, rhs_arm) = (self.cross.as_slice(), self.rhs_arm.as_mut_slice());
            for (i, ra) in rhs_arm.iter_mut().enumerate() {
                let mut r = rhs[i];
                for (b, &idx) in self.base_idx.iter().enumerate() {
                    r -= cross[i + b * dim] * sol[idx];
                }
                *ra = r;
            }
        }
        self.lu_arm
            .as_mut_slice()
            .copy_from_slice(self.arm_block.as_slice());
        let pivot = match lu_solve_in_place(&mut self.lu_arm, &mut self.rhs_arm) {
            Ok(p) => p / self.scale,
            Err(MmError::Singular { .. }) => 0.0,
            Err(e) => return Err(e),
        };
        if pivot >= self.pivot_threshold {
            let (sol, rhs_arm) = (self.sol.as_mut_slice(), self.rhs_arm.as_slice());
            for (&c, &x) in self.arm_cols.iter().zip(rhs_arm) {
                sol[c] = x;
            }
            return Ok(SolveStatus {
                singular: false,
                min_relative_pivot: pivot,
            });
        }
        self.full_jacobian();
        // Damped least squares.
        let lambda2 = self.damping * self.damping;
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for k in 0..n {
                    s += self.jac[(k, i)] * self.jac[(k, j)];
                }
                self.normal[(i, j)] = s + if i == j { lambda2 } else { 0.0 };
            }
            let mut s = 0.0;
            for k in 0..n {
                s += self.jac[(k, i)] * self.rhs[k];
            }
            self.sol[i] = s;
        }
        cholesky_in_place(&mut self.normal)?;
        cholesky_solve_in_place(&self.normal, &mut self.sol);
        Ok(SolveStatus {
            singular: true,
            min_relative_pivot: pivot,
        })
    }
}
