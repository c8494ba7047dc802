//! A small dense primal active-set solver for box-constrained QPs, allocation-free.
//!
//! ```text
//! minimise ½ xᵀ H x + cᵀ x    subject to   lo ≤ x ≤ hi        (H symmetric positive definite)
//! ```
//! Primal active set (Nocedal & Wright, Alg. 16.3) specialised to bounds: the working set is
//! a set of variables fixed at a bound; each iteration solves the reduced system
//! `H_FF x_F = −(c_F + H_FW x_W)` on the free variables by a Cholesky factorisation in a
//! preallocated buffer, then either takes a blocking bound into the working set or drops the
//! bound with the most negative multiplier. The previous call's working set is the warm
//! start, so a control loop typically needs one or two iterations. Finite termination: at
//! most `4 n + 10` iterations, otherwise [`MmError::Solver`].
//!
//! Meant for the ≤ ~20 variables of a whole-body velocity QP; checked against clarabel in
//! `tests/active_set.rs`. Real-time safe: yes (no allocation after `new`).

use mm_core::validate::{check_finite, check_len};
use mm_core::MmError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Free,
    Lower,
    Upper,
}

/// Box-constrained dense QP solver with preallocated buffers for `n` variables.
#[derive(Debug, Clone)]
pub struct BoxQp {
    n: usize,
    state: Vec<State>,
    free: Vec<usize>,
    l: Vec<f64>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    g: Vec<f64>,
    iterations: usize,
}

impl BoxQp {
    /// A solver for `n` variables.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            state: vec![State::Free; n],
            free: vec![0; n],
            l: vec![0.0; n * n],
            rhs: vec![0.0; n],
            x: vec![0.0; n],
            g: vec![0.0; n],
            iterations: 0,
        }
    }

    /// Number of variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Iterations of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Forgets the warm-start working set.
    pub fn reset(&mut self) {
        self.state.fill(State::Free);
    }

    /// Solves the QP; `h` is row-major n × n (only its symmetric part is meaningful), the
    /// result is written to `x`.
    ///
    /// # Errors
    /// Wrong lengths, NaN/inf data, `lo > hi`, [`MmError::Singular`] if a reduced Hessian is
    /// not positive definite, [`MmError::Solver`] if the iteration limit is reached.
    pub fn solve(
        &mut self,
        h: &[f64],
        c: &[f64],
        lo: &[f64],
        hi: &[f64],
        x: &mut [f64],
    ) -> Result<(), MmError> {
        let n = self.n;
        check_len("H", h.len(), n * n)?;
        check_len("c", c.len(), n)?;
        check_len("lo", lo.len(), n)?;
        check_len("hi", hi.len(), n)?;
        check_len("x", x.len(), n)?;
        check_finite("H", h)?;
        check_finite("c", c)?;
        check_finite("lo", lo)?;
        check_finite("hi", hi)?;
        for i in 0..n {
            if lo[i] > hi[i] {
                return Err(MmError::InvalidParameter {
                    name: "box",
                    value: lo[i] - hi[i],
                    reason: "lo must be ≤ hi",
                });
            }
        }
        // Feasible start: warm-start bounds, free variables at the previous point clamped.
        for i in 0..n {
            self.x[i] = match self.state[i] {
                State::Lower => lo[i],
                State::Upper => hi[i],
                State::Free => self.x[i].clamp(lo[i], hi[i]),
            };
        }
        let max_iter = 4 * n + 10;
        for it in 0..max_iter {
            self.iterations = it + 1;
            // Reduced Newton step on the free variables.
            let mut nf = 0;
            for i in 0..n {
                if self.state[i] == State::Free {
                    self.free[nf] = i;
                    nf += 1;
                }
            }
            for a in 0..nf {
                let i = self.free[a];
                let mut s = -c[i];
                for j in 0..n {
                    if self.state[j] != State::Free {
                        s -= h[i * n + j] * self.x[j];
                    }
                }
                self.rhs[a] = s;
                for b in 0..=a {
                    self.l[a * n + b] = h[i * n + self.free[b]];
                }
            }
            chol_solve(&mut self.l, n, nf, &mut self.rhs)?;
            // Largest feasible step towards the reduced minimiser.
            let mut alpha = 1.0;
            let mut block = None;
            for a in 0..nf {
                let i = self.free[a];
                let p = self.rhs[a] - self.x[i];
                if p > 0.0 && self.x[i] + p > hi[i] {
                    let t = (hi[i] - self.x[i]) / p;
                    if t < alpha {
                        alpha = t;
                        block = Some((i, State::Upper));
                    }
                } else if p < 0.0 && self.x[i] + p < lo[i] {
                    let t = (lo[i] - self.x[i]) / p;
                    if t < alpha {
                        alpha = t;
                        block = Some((i, State::Lower));
                    }
                }
            }
            for a in 0..nf {
                let i = self.free[a];
                self.x[i] += alpha * (self.rhs[a] - self.x[i]);
            }
            if let Some((i, s)) = block {
                self.x[i] = if s == State::Upper { hi[i] } else { lo[i] };
                self.state[i] = s;
                continue;
            }
            // Reduced minimiser reached: check the multipliers of the working set.
            for i in 0..n {
                self.g[i] = c[i] + (0..n).map(|j| h[i * n + j] * self.x[j]).sum::<f64>();
            }
            let mut worst = 0.0;
            let mut drop = None;
            for i in 0..n {
                let lambda = match self.state[i] {
                    State::Lower => self.g[i],
                    State::Upper => -self.g[i],
                    State::Free => continue,
                };
                if lambda < worst {
                    worst = lambda;
                    drop = Some(i);
                }
            }
            let scale = self.g.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            match drop {
                Some(i) if worst < -1e-12 * scale => self.state[i] = State::Free,
                _ => {
                    x.copy_from_slice(&self.x);
                    return Ok(());
                }
            }
        }
        Err(MmError::Solver("box QP active set: iteration limit"))
    }
}

/// In-place Cholesky of the lower triangle of the `m × m` leading block of `l` (row stride
/// `stride`) and solve of `l lᵀ y = b` (b ← y).
fn chol_solve(l: &mut [f64], stride: usize, m: usize, b: &mut [f64]) -> Result<(), MmError> {
    let mut scale: f64 = 1.0;
    for i in 0..m {
        scale = scale.max(l[i * stride + i].abs());
    }
    for j in 0..m {
        let mut d = l[j * stride + j];
        for k in 0..j {
            d -= l[j * stride + k] * l[j * stride + k];
        }
        if d.is_nan() || d <= 1e-14 * scale {
            return Err(MmError::Singular {
                what: "reduced Hessian of the box QP",
                measure: d,
            });
        }
        let ljj = d.sqrt();
        l[j * stride + j] = ljj;
        for i in (j + 1)..m {
            let mut s = l[i * stride + j];
            for k in 0..j {
                s -= l[i * stride + k] * l[j * stride + k];
            }
            l[i * stride + j] = s / ljj;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * stride + k] * b[k];
        }
        b[i] = s / l[i * stride + i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in (i + 1)..m {
            s -= l[k * stride + i] * b[k];
        }
        b[i] = s / l[i * stride + i];
    }
    Ok(())
}
