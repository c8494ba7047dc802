//! Damped-least-squares numerical inverse kinematics of one frame: the position-level
//! counterpart of the thesis' inverse kinematics Eq. (2.2), `q̇ = J⁻¹ v`, used where the
//! thesis' robot is commanded by joint positions (§6, Fig. 6.2). The damping keeps the
//! step finite at the singularities of §2.1.1.
//!
//! Each iteration: FK, error `e` (position: `p* − p_WF`; pose: `[p* − p_WF; log(R* R_WFᵀ)]`,
//! world coordinates), Jacobian `J` (the position rows or all 6), step
//! `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` (Levenberg-Marquardt / DLS), clamped to a maximum norm,
//! with backtracking: the step is halved until the residual `|e|` decreases.
//! Position limits of the joints are enforced if [`IkOptions::clamp_to_limits`] is set.
//! Real-time safe: yes (no allocation after [`Data::new`]; `J Jᵀ` is a static 6×6 and is
//! solved by a static Cholesky factorisation).
#![allow(non_snake_case)]

use crate::algebra::{log3, Transform};
use crate::tree::data::Data;
use crate::tree::fk::{check_data, check_frame, fk_placements, fk_unchecked, frame_pose};
use crate::tree::jacobian::jacobian_from_placements;
use crate::tree::model::{FrameId, Model};
use mm_core::validate::{check_finite, check_positive, check_vec};
use mm_core::MmError;
use nalgebra::{Matrix6, Vector3, Vector6};

/// What the IK should reach, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum IkTarget {
    /// The frame origin at `p_WF*` (m); orientation free.
    Position(Vector3<f64>),
    /// The full pose `X_WF*`.
    Pose(Transform),
}

/// Settings of [`solve_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Maximum number of iterations (≥ 1).
    pub max_iterations: usize,
    /// Converged when the residual norm `|e|` is at most this (m, and rad for poses).
    pub tolerance: f64,
    /// Damping λ (> 0; m or rad): trades accuracy near singularities for step size.
    pub damping: f64,
    /// Largest joint step norm per iteration (> 0; rad or m).
    pub max_step: f64,
    /// Clamp each coordinate to its URDF position limits (where present) after each step.
    pub clamp_to_limits: bool,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-10,
            damping: 1e-3,
            max_step: 0.5,
            clamp_to_limits: false,
        }
    }
}

/// The outcome of a converged [`solve_ik`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Iterations used.
    pub iterations: usize,
    /// Final residual norm `|e|`.
    pub residual: f64,
}

/// Why [`solve_ik`] failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// Bad input (lengths, NaN/inf, frame, options).
    #[error(transparent)]
    Input(#[from] MmError),
    /// The residual did not reach the tolerance (an unreachable target, a bad initial
    /// guess or too few iterations); `q` holds the best configuration found.
    #[error("IK did not converge: residual {residual:e} after {iterations} iterations")]
    NotConverged {
        /// Iterations used.
        iterations: usize,
        /// Best residual norm reached.
        residual: f64,
    },
}

/// Moves `q` (len `nq`; in: initial guess, out: solution or best effort) until `frame`
/// reaches `target`.
///
/// # Errors
/// [`IkError::Input`] on bad input, [`IkError::NotConverged`] (with the residual) if the
/// tolerance is not reached.
pub fn solve_ik(
    model: &Model,
    data: &mut Data,
    frame: FrameId,
    target: &IkTarget,
    q: &mut [f64],
    options: &IkOptions,
) -> Result<IkSolution, IkError> {
    check_vec("q", q, model.nq)?;
    check_data(model, data)?;
    check_frame(model, frame)?;
    match target {
        IkTarget::Position(p) => check_finite("target", p.as_slice())?,
        IkTarget::Pose(x) => {
            check_finite("target.rotation", x.rotation.as_slice())?;
            check_finite("target.translation", x.translation.as_slice())?;
        }
    }
    check_positive("damping", options.damping)?;
    check_positive("max_step", options.max_step)?;
    mm_core::validate::check_non_negative("tolerance", options.tolerance)?;
    if options.max_iterations == 0 {
        return Err(MmError::InvalidParameter {
            name: "max_iterations",
            value: 0.0,
            reason: "must be >= 1",
        }
        .into());
    }
    let rows = match target {
        IkTarget::Position(_) => 3,
        IkTarget::Pose(_) => 6,
    };
    let nv = model.nv;
    let lambda2 = options.damping * options.damping;

    fk_unchecked(model, data, q);
    let mut e = error(model, data, frame, target);
    let mut residual = e.norm();
    for it in 0..options.max_iterations {
        if residual <= options.tolerance {
            return Ok(IkSolution {
                iterations: it,
                residual,
            });
        }
        jacobian_from_placements(model, data, frame);
        // A = J Jᵀ + λ² I (rows used), identity on unused rows.
        let J = &data.J;
        let mut A = Matrix6::identity();
        for r in 0..rows {
            for c in r..rows {
                let mut s = 0.0;
                for k in 0..nv {
                    s += J[(r, k)] * J[(c, k)];
                }
                A[(r, c)] = s;
                A[(c, r)] = s;
            }
            A[(r, r)] += lambda2;
        }
        // e has zero angular rows for position targets.
        let y = match A.cholesky() {
            Some(ch) => ch.solve(&e),
            None => {
                return Err(MmError::Singular {
                    what: "IK damped normal equations",
                    measure: lambda2,
                }
                .into())
            }
        };
        // Δq = Jᵀ y
        let dq = &mut data.dq_ik;
        for k in 0..nv {
            let mut s = 0.0;
            for r in 0..rows {
                s += J[(r, k)] * y[r];
            }
            dq[k] = s;
        }
        let n = dq.norm();
        if n > options.max_step {
            *dq *= options.max_step / n;
        }
        // Backtracking line search on the residual.
        let mut alpha = 1.0;
        let mut improved = false;
        for _ in 0..20 {
            for b in &model.bodies {
                data.q_ik[b.idx_q] = q[b.idx_q] + alpha * data.dq_ik[b.idx_v];
            }
            if options.clamp_to_limits {
                for b in &model.bodies {
                    let x = &mut data.q_ik[b.idx_q];
                    if let Some(lo) = b.limits.lower {
                        *x = x.max(lo);
                    }
                    if let Some(hi) = b.limits.upper {
                        *x = x.min(hi);
                    }
                }
            }
            fk_placements(model, &mut data.X_WB, data.q_ik.as_slice());
            let e_new = error(model, data, frame, target);
            let r_new = e_new.norm();
            if r_new < residual {
                q.copy_from_slice(data.q_ik.as_slice());
                e = e_new;
                residual = r_new;
                improved = true;
                break;
            }
            alpha *= 0.5;
        }
        if !improved {
            // Stalled at a local minimum of the residual (unreachable target).
            fk_unchecked(model, data, q);
            return Err(IkError::NotConverged {
                iterations: it + 1,
                residual,
            });
        }
    }
    if residual <= options.tolerance {
        Ok(IkSolution {
            iterations: options.max_iterations,
            residual,
        })
    } else {
        Err(IkError::NotConverged {
            iterations: options.max_iterations,
            residual,
        })
    }
}

/// The task error at the current FK, rows [linear; angular] (angular zero for positions).
fn error(model: &Model, data: &Data, frame: FrameId, target: &IkTarget) -> Vector6<f64> {
    let X = frame_pose(model, data, frame).expect("frame checked by the caller");
    match target {
        IkTarget::Position(p) => {
            let d = p - X.translation;
            Vector6::new(d.x, d.y, d.z, 0.0, 0.0, 0.0)
        }
        IkTarget::Pose(T) => {
            let d = T.translation - X.translation;
            let w = log3(&(T.rotation * X.rotation.transpose()));
            Vector6::new(d.x, d.y, d.z, w.x, w.y, w.z)
        }
    }
}
