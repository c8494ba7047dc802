//! `mm-sim inspect MODEL [--ee FRAME] [--q Q] [--v V] [--a A] [--tau TAU] [--gravity G]
//! [--derivatives]`:
//! the kinematics and dynamics of a model at one state, as one JSON object on stdout
//! (the contract in `docs/inspect.md`).
//!
//! Fields, in user coordinates (see [`super::subject`] for the coordinate order):
//! `p_WE` (m, in W), `R_WE`, `J_WE` (6 × nv: rows 0-2 linear velocity of E's origin, rows
//! 3-5 angular velocity, in W), `dJ_v` (J̇_WE v, the classical acceleration at a = 0),
//! `M` (nv × nv), `C` = C(q, v) v, `G` = G(q), `tau` = M a + C + G (thesis Eq. 2.17 without
//! contact), `qdd` = M⁻¹ (tau_in − C − G); with `--derivatives` also `dtau_dq`, `dtau_dv`,
//! `dqdd_dq`, `dqdd_dv`, `dqdd_dtau` ([`super::inspect_derivatives`]). Matrices are arrays
//! of rows.
#![allow(non_snake_case)]

use super::args::{parse_gravity, parse_vector};
use super::inspect_derivatives::{derivative_fields, DerivativeFields};
use super::subject::Subject;
use super::{print_json, CliError};
use mm_core::Dynamics;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Arguments of `mm-sim inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// A built-in model (`mm-sim models` lists them) or the path of a URDF file.
    pub model: String,
    /// End-effector frame: a link name (default: the model's EE, for a URDF the unique leaf link).
    #[arg(long, value_name = "FRAME")]
    pub ee: Option<String>,
    /// Configuration, comma-separated, length nq (rad, m); default zeros.
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Velocity, comma-separated, length nv (rad/s, m/s); default zeros.
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub v: Option<String>,
    /// Acceleration for inverse dynamics, length nv (rad/s², m/s²); default zeros.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub a: Option<String>,
    /// Generalised forces for forward dynamics, length nv (N·m, N); default zeros.
    #[arg(long, value_name = "TAU", allow_hyphen_values = true)]
    pub tau: Option<String>,
    /// Free-fall acceleration in the world frame, m/s² (default: 0,0,-9.81 for URDF files,
    /// the model's own for built-ins).
    #[arg(long, value_name = "GX,GY,GZ", allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Also print the analytical derivatives `dtau_dq`, `dtau_dv` (at q, v, a) and
    /// `dqdd_dq`, `dqdd_dv`, `dqdd_dtau` (at q, v, tau).
    #[arg(long)]
    pub derivatives: bool,
}

/// The JSON object printed by `inspect` (field order as in `docs/inspect.md`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectReport {
    /// Model argument (built-in name or URDF path).
    pub model: String,
    /// Number of position coordinates.
    pub nq: usize,
    /// Number of velocity coordinates.
    pub nv: usize,
    /// Movable joints in coordinate order.
    pub joints: Vec<String>,
    /// EE frame name.
    pub ee: String,
    /// Configuration used (len nq).
    pub q: Vec<f64>,
    /// Velocity used (len nv).
    pub v: Vec<f64>,
    /// Acceleration used (len nv).
    pub a: Vec<f64>,
    /// Generalised forces used for `qdd` (len nv).
    pub tau_in: Vec<f64>,
    /// EE origin in W, m (3).
    pub p_WE: Vec<f64>,
    /// EE orientation in W (3 × 3, rows).
    pub R_WE: Vec<Vec<f64>>,
    /// EE Jacobian (6 × nv, rows; linear rows first, world coordinates).
    pub J_WE: Vec<Vec<f64>>,
    /// J̇_WE v: classical linear and angular acceleration of E at a = 0, in W (6).
    pub dJ_v: Vec<f64>,
    /// Mass matrix M(q) (nv × nv).
    pub M: Vec<Vec<f64>>,
    /// Coriolis and centrifugal vector C(q, v) v (nv).
    pub C: Vec<f64>,
    /// Gravity vector G(q) (nv).
    pub G: Vec<f64>,
    /// Inverse dynamics M a + C + G (nv).
    pub tau: Vec<f64>,
    /// Forward dynamics M⁻¹ (tau_in − C − G) (nv).
    pub qdd: Vec<f64>,
    /// With `--derivatives`: the derivative fields (absent from the JSON otherwise).
    #[serde(flatten)]
    pub derivatives: Option<DerivativeFields>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}

/// Smallest ratio `L_ii² / max_j M_jj` of the Cholesky factor below which M counts as
/// singular for `qdd` (a relative pivot of ~1e-13 loses every digit of a double).
pub const SINGULAR_PIVOT_RATIO: f64 = 1e-13;

/// Errors with a clear message unless `m` is (numerically) positive definite; the message
/// names the joint (user coordinate order, `joints[k]`) of the first pivot of the
/// Cholesky factorisation `M = L Lᵀ` whose relative size `L_kk² / max_j M_jj` is below
/// [`SINGULAR_PIVOT_RATIO`] (or not positive).
fn check_mass_matrix(m: &DMatrix<f64>, joints: &[String]) -> Result<(), CliError> {
    let n = m.nrows();
    if n == 0 {
        return Ok(());
    }
    let max_diag = (0..n).map(|i| m[(i, i)]).fold(0.0_f64, f64::max);
    let singular = |k: usize, measure: f64| {
        let joint = joints.get(k).map_or("?", String::as_str);
        CliError::new(format!(
            "qdd: the mass matrix M is singular at this q (relative pivot {} at joint \
             `{joint}`, coordinate {k}): the joint moves (almost) no mass or inertia that \
             the joints before it do not already move",
            mm_core::fmt_num(measure)
        ))
    };
    if !max_diag.is_finite() || max_diag <= 0.0 {
        return Err(singular(0, 0.0));
    }
    // Cholesky by columns, stopping at the first small pivot (construction-time code).
    let mut l = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        let d = m[(k, k)] - (0..k).map(|j| l[(k, j)] * l[(k, j)]).sum::<f64>();
        let ratio = d / max_diag;
        if !(ratio.is_finite() && ratio >= SINGULAR_PIVOT_RATIO) {
            return Err(singular(k, ratio));
        }
        let lkk = d.sqrt();
        l[(k, k)] = lkk;
        for i in k + 1..n {
            let s = m[(i, k)] - (0..k).map(|j| l[(i, j)] * l[(k, j)]).sum::<f64>();
            l[(i, k)] = s / lkk;
        }
    }
    Ok(())
}

/// Computes the report of `subject` at the given state (lengths and finiteness checked).
///
/// # Errors
/// Wrong lengths / NaN / inf inputs, a singular mass matrix, or a non-finite result.
pub fn inspect(
    subject: &mut Subject,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau_in: Vec<f64>,
) -> Result<InspectReport, CliError> {
    let nv = subject.nv();
    let dyn_err = |e: mm_core::MmError| CliError::new(format!("dynamics: {e}"));
    let ee = subject.ee_state(&q, &v)?;
    let mut M = DMatrix::zeros(nv, nv);
    subject.dynamics.mass_matrix(&q, &mut M).map_err(dyn_err)?;
    let mut C = DVector::zeros(nv);
    subject.dynamics.coriolis(&q, &v, &mut C).map_err(dyn_err)?;
    let mut G = DVector::zeros(nv);
    subject.dynamics.gravity(&q, &mut G).map_err(dyn_err)?;
    let mut tau = DVector::zeros(nv);
    subject
        .dynamics
        .inverse_dynamics(&q, &v, &a, &mut tau)
        .map_err(dyn_err)?;
    check_mass_matrix(&M, &subject.joints)?;
    let mut qdd = DVector::zeros(nv);
    subject
        .dynamics
        .forward_dynamics_aba(&q, &v, &tau_in, &mut qdd)
        .map_err(|e| match e {
            mm_core::MmError::Singular { measure, .. } => CliError::new(format!(
                "qdd: the mass matrix M is singular at this q (measure {measure:e})"
            )),
            e => dyn_err(e),
        })?;

    let report = InspectReport {
        model: subject.name.clone(),
        nq: subject.nq(),
        nv,
        joints: subject.joints.clone(),
        ee: subject.ee.clone(),
        q,
        v,
        a,
        tau_in,
        p_WE: ee.p_WE.iter().copied().collect(),
        R_WE: (0..3)
            .map(|r| ee.R_WE.row(r).iter().copied().collect())
            .collect(),
        J_WE: rows(&ee.J_WE),
        dJ_v: ee.dJ_v.iter().copied().collect(),
        M: rows(&M),
        C: C.iter().copied().collect(),
        G: G.iter().copied().collect(),
        tau: tau.iter().copied().collect(),
        qdd: qdd.iter().copied().collect(),
        derivatives: None,
    };
    check_report_finite(&report)?;
    Ok(report)
}

/// The joint of coordinate `i` (`"coordinate i"` when out of range), for messages.
fn joint_of(joints: &[String], i: usize) -> String {
    match joints.get(i) {
        Some(j) => format!("joint `{j}`"),
        None => format!("coordinate {i}"),
    }
}

/// JSON has no NaN: a non-finite result is an error, never a silent `null`. The message
/// names the field and, for the joint-space fields (`C`, `G`, `tau`, `qdd`, `M` and the
/// columns of `J_WE`), the joint of the first non-finite entry.
fn check_report_finite(r: &InspectReport) -> Result<(), CliError> {
    let fail = |name: &str, at: String| {
        Err(CliError::new(format!(
            "{name}: the result is not finite at {at} (inputs too large?)"
        )))
    };
    for (name, v) in [("p_WE", &r.p_WE), ("dJ_v", &r.dJ_v)] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return fail(name, format!("entry {i}"));
        }
    }
    if let Some(i) = r.R_WE.iter().flatten().position(|x| !x.is_finite()) {
        return fail("R_WE", format!("entry {i}"));
    }
    for (name, v) in [("C", &r.C), ("G", &r.G), ("tau", &r.tau), ("qdd", &r.qdd)] {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return fail(name, joint_of(&r.joints, i));
        }
    }
    for (name, m) in [("J_WE", &r.J_WE), ("M", &r.M)] {
        for row in m {
            if let Some(j) = row.iter().position(|x| !x.is_finite()) {
                return fail(name, format!("column of {}", joint_of(&r.joints, j)));
            }
        }
    }
    Ok(())
}

/// Runs `mm-sim inspect`.
///
/// # Errors
/// See [`Subject::load`] and [`inspect`]; every message begins with the `MODEL` argument
/// (the built-in name or the URDF file) and names the argument, line or joint.
pub fn run(args: &InspectArgs) -> Result<(), CliError> {
    let in_model = |e: CliError| e.in_model(&args.model);
    let gravity = args
        .gravity
        .as_deref()
        .map(parse_gravity)
        .transpose()
        .map_err(in_model)?;
    let mut subject = Subject::load(&args.model, args.ee.as_deref(), gravity)?;
    let (nq, nv) = (subject.nq(), subject.nv());
    let mut report = (|| {
        let q = parse_vector("--q", args.q.as_deref(), nq, "nq")?;
        let v = parse_vector("--v", args.v.as_deref(), nv, "nv")?;
        let a = parse_vector("--a", args.a.as_deref(), nv, "nv")?;
        let tau = parse_vector("--tau", args.tau.as_deref(), nv, "nv")?;
        inspect(&mut subject, q, v, a, tau)
    })()
    .map_err(in_model)?;
    if args.derivatives {
        let r = &report;
        report.derivatives =
            Some(derivative_fields(&subject, &r.q, &r.v, &r.a, &r.tau_in).map_err(in_model)?);
    }
    print_json(&report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_mass_matrix_is_rejected_and_spd_accepted() {
        let spd = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        assert!(check_mass_matrix(&spd, &[]).is_ok());
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let joints = ["a".to_string(), "b".to_string()];
        let e = check_mass_matrix(&singular, &joints).unwrap_err();
        assert!(e.0.contains("singular") && e.0.contains("joint `b`"), "{e}");
        let zero_row = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let e = check_mass_matrix(&zero_row, &joints).unwrap_err();
        assert!(e.0.contains("joint `a`"), "{e}");
    }

    #[test]
    fn a_non_finite_result_names_the_field_and_the_joint() {
        // Inputs are bounded (1e12), so no CLI input reaches this check any more; it guards
        // the JSON against a NaN from any other source.
        let mut s = Subject::load("planar3", None, None).unwrap();
        let r = inspect(
            &mut s,
            vec![0.1; 3],
            vec![0.0; 3],
            vec![0.0; 3],
            vec![0.0; 3],
        )
        .unwrap();
        let mut bad = r.clone();
        bad.tau[1] = f64::NAN;
        let e = check_report_finite(&bad).unwrap_err();
        assert!(
            e.0.starts_with("tau: the result is not finite at joint `"),
            "{e}"
        );
        let mut bad = r;
        bad.dJ_v[2] = f64::INFINITY;
        let e = check_report_finite(&bad).unwrap_err();
        assert!(
            e.0.starts_with("dJ_v: the result is not finite at entry 2"),
            "{e}"
        );
    }

    #[test]
    fn inverse_then_forward_dynamics_round_trip_on_ur10() {
        let mut s = Subject::load("ur10", None, None).unwrap();
        let q = vec![0.1, -1.0, 1.2, 0.3, -0.4, 0.5];
        let v = vec![0.2, -0.1, 0.3, 0.0, 0.5, -0.2];
        let a = vec![1.0, -2.0, 0.5, 0.1, 0.0, 3.0];
        let r = inspect(&mut s, q.clone(), v.clone(), a.clone(), vec![0.0; 6]).unwrap();
        let r2 = inspect(&mut s, q, v, vec![0.0; 6], r.tau.clone()).unwrap();
        for (x, y) in r2.qdd.iter().zip(&a) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
    }
}
