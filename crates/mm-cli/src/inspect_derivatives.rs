//! The fields of `mm-sim inspect --derivatives` (`docs/inspect.md`): the analytical
//! derivatives of the inverse dynamics at `(q, v, a)` and of the forward dynamics at
//! `(q, v, tau_in)` ([`mm_dynamics::rnea_derivatives`], [`mm_dynamics::aba_derivatives`]),
//! on the tree, in user coordinates (row = output component, column = input coordinate,
//! arrays of rows like `M`).
#![allow(non_snake_case)]

use super::subject::Subject;
use super::CliError;
use mm_dynamics::{aba_derivatives, rnea_derivatives, DerivativesData};
use nalgebra::DMatrix;
use serde::Serialize;

/// The derivative fields of the `inspect` report (each nv × nv, rows).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DerivativeFields {
    /// `∂τ/∂q` at (q, v, a).
    pub dtau_dq: Vec<Vec<f64>>,
    /// `∂τ/∂v` at (q, v, a).
    pub dtau_dv: Vec<Vec<f64>>,
    /// `∂q̈/∂q` at (q, v, tau_in).
    pub dqdd_dq: Vec<Vec<f64>>,
    /// `∂q̈/∂v` at (q, v, tau_in).
    pub dqdd_dv: Vec<Vec<f64>>,
    /// `∂q̈/∂τ = M⁻¹` at q.
    pub dqdd_dtau: Vec<Vec<f64>>,
}

impl DerivativeFields {
    /// The fields by name, for finiteness checks.
    pub fn matrices(&self) -> [(&'static str, &Vec<Vec<f64>>); 5] {
        [
            ("dtau_dq", &self.dtau_dq),
            ("dtau_dv", &self.dtau_dv),
            ("dqdd_dq", &self.dqdd_dq),
            ("dqdd_dv", &self.dqdd_dv),
            ("dqdd_dtau", &self.dqdd_dtau),
        ]
    }
}

/// `m` (tree coordinates) as rows in user coordinates: entry `(r, c)` is
/// `m[(perm[r], perm[c])]`.
fn user_rows(m: &DMatrix<f64>, perm: &[usize]) -> Vec<Vec<f64>> {
    perm.iter()
        .map(|&r| perm.iter().map(|&c| m[(r, c)]).collect())
        .collect()
}

/// A user-coordinate vector in tree order (`tree[perm[k]] = user[k]`).
fn to_tree(user: &[f64], perm: &[usize]) -> Vec<f64> {
    let mut t = vec![0.0; user.len()];
    for (k, &p) in perm.iter().enumerate() {
        t[p] = user[k];
    }
    t
}

/// The derivative fields of `subject` at the inputs of `inspect` (lengths checked by the
/// caller; errors name the quantity).
///
/// # Errors
/// A singular mass matrix (`dqdd_*`), a non-finite result.
pub fn derivative_fields(
    subject: &Subject,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau_in: &[f64],
) -> Result<DerivativeFields, CliError> {
    let model = subject.tree();
    let perm = &subject.perm;
    let (q, v, a, tau) = (
        to_tree(q, perm),
        to_tree(v, perm),
        to_tree(a, perm),
        to_tree(tau_in, perm),
    );
    let mut d = DerivativesData::with_gravity(model, subject.gravity)
        .map_err(|e| CliError::new(format!("--gravity: {e}")))?;
    rnea_derivatives(model, &mut d, &q, &v, &a)
        .map_err(|e| CliError::new(format!("dtau_dq: {e}")))?;
    let (dtau_dq, dtau_dv) = (user_rows(d.dtau_dq(), perm), user_rows(d.dtau_dv(), perm));
    aba_derivatives(model, &mut d, &q, &v, &tau).map_err(|e| match e {
        mm_core::MmError::Singular { measure, .. } => CliError::new(format!(
            "dqdd_dq: the mass matrix M is singular at this q (measure {measure:e})"
        )),
        e => CliError::new(format!("dqdd_dq: {e}")),
    })?;
    let f = DerivativeFields {
        dtau_dq,
        dtau_dv,
        dqdd_dq: user_rows(d.dqdd_dq(), perm),
        dqdd_dv: user_rows(d.dqdd_dv(), perm),
        dqdd_dtau: user_rows(d.dqdd_dtau(), perm),
    };
    if let Some((name, _)) = f
        .matrices()
        .iter()
        .find(|(_, m)| m.iter().flatten().any(|x| !x.is_finite()))
    {
        return Err(CliError::new(format!(
            "{name}: the result is not finite (inputs too large?)"
        )));
    }
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inspect::inspect;

    #[test]
    fn permuted_builtin_derivatives_equal_the_urdf_tree_ones_reordered() {
        // planar3 in user order [q1, q2, x_b] is the tree [x_b, q1, q2] permuted by [1, 2, 0].
        let s = Subject::load("planar3", None, None).unwrap();
        let (q, v, a, t) = (
            [0.3, -0.5, 1.0],
            [0.2, 0.4, -0.3],
            [1.0, 0.0, -2.0],
            [5.0; 3],
        );
        let f = derivative_fields(&s, &q, &v, &a, &t).unwrap();
        let mut d = DerivativesData::with_gravity(s.tree(), s.gravity).unwrap();
        let (qt, vt, at) = ([1.0, 0.3, -0.5], [-0.3, 0.2, 0.4], [-2.0, 1.0, 0.0]);
        rnea_derivatives(s.tree(), &mut d, &qt, &vt, &at).unwrap();
        let perm = [1, 2, 0];
        for r in 0..3 {
            for c in 0..3 {
                assert_eq!(f.dtau_dq[r][c], d.dtau_dq()[(perm[r], perm[c])]);
            }
        }
    }

    #[test]
    fn dqdd_dtau_inverts_the_reported_mass_matrix() {
        let mut s = Subject::load("ridgeback_ur10", None, None).unwrap();
        let q: Vec<f64> = (0..9).map(|i| 0.2 * i as f64 - 0.7).collect();
        let z = vec![0.0; 9];
        let r = inspect(&mut s, q.clone(), z.clone(), z.clone(), z.clone()).unwrap();
        let f = derivative_fields(&s, &q, &z, &z, &z).unwrap();
        let m = DMatrix::from_fn(9, 9, |i, j| r.M[i][j]);
        let minv = DMatrix::from_fn(9, 9, |i, j| f.dqdd_dtau[i][j]);
        assert!((m * minv - DMatrix::identity(9, 9)).amax() < 1e-9);
    }
}
