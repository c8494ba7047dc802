//! The scalar-generic dynamics against the analytical derivatives and the `f64` path:
//!
//! * forward-mode dual numbers (`num_dual::Dual64`) through the generic RNEA give
//!   `∂τ/∂q`, `∂τ/∂v`, `∂τ/∂a` and through the generic ABA `∂q̈/∂q`, `∂q̈/∂v`, `∂q̈/∂τ`
//!   equal to [`rnea_derivatives`] / [`aba_derivatives`] to 1e-12 relative to the matrix
//!   norm, on the UR10, the 9-DoF Ridgeback + UR10, the planar tree and random trees
//!   (revolute, continuous, prismatic, fixed joints, general axes) — for the forward
//!   dynamics to `max(1e-12, 2 ε cond(M))`, the rounding of any solve with M — and their
//!   real parts are the `f64` results to rounding;
//! * dual CRBA along `v` is `Ṁ = C + Cᵀ` (the Coriolis matrix), dual G, C v, the
//!   energies and the CRBA forward dynamics are the derivatives they must be;
//! * the thesis' closed-form planar model, through dual numbers, has the tree's analytical
//!   derivatives;
//! * the `f32` instantiation agrees with `f64` to single precision.
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_dynamics::*;
use mm_kinematics::num_dual::Dual64;
use mm_kinematics::testing::random_urdf;
use mm_kinematics::tree::Model;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;

/// `x` as dual numbers with zero derivative parts.
fn constant(x: &[f64]) -> Vec<Dual64> {
    x.iter().map(|&x| Dual64::from_re(x)).collect()
}

/// `x` as dual numbers with derivative part 1 at index `k` (the direction `e_k`).
fn seeded(x: &[f64], k: usize) -> Vec<Dual64> {
    x.iter()
        .enumerate()
        .map(|(i, &x)| Dual64::new(x, if i == k { 1.0 } else { 0.0 }))
        .collect()
}

/// `x` as dual numbers with derivative parts `dir`.
fn along(x: &[f64], dir: &[f64]) -> Vec<Dual64> {
    x.iter()
        .zip(dir)
        .map(|(&x, &d)| Dual64::new(x, d))
        .collect()
}

/// The nv × n matrix whose column k is the derivative part of `f(k)`.
fn columns(rows: usize, n: usize, mut f: impl FnMut(usize) -> DVector<Dual64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(rows, n);
    for k in 0..n {
        let col = f(k);
        for r in 0..rows {
            out[(r, k)] = col[r].eps;
        }
    }
    out
}

/// `‖a − b‖_F / max(‖b‖_F, floor)`: the error relative to the matrix norm, with a floor
/// for a `b` that vanishes (then both sides are rounding noise of the size of the terms
/// that cancelled; the callers pass `floor` = 1e-2 × the natural size of those terms, so
/// that the test is `‖a − b‖ ≤ 1e-12 max(‖b‖, 0.01 S)`).
fn rel_floor(a: &DMatrix<f64>, b: &DMatrix<f64>, floor: f64) -> f64 {
    (a - b).norm() / b.norm().max(floor).max(f64::MIN_POSITIVE)
}

/// [`rel_floor`] with the floor 1e-300 (for matrices that do not vanish).
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    rel_floor(a, b, 1e-300)
}

/// Relative difference of two vectors (rounding-level agreement of two evaluations).
fn vec_rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

const DUAL_TOL: f64 = 1e-12;

/// The tolerance of a forward-dynamics derivative: [`DUAL_TOL`], or the rounding of a
/// backward-stable solve with M, `2 ε cond(M)`, where that is larger. Two correct routes
/// to `M⁻¹ ∂τ/∂x` (the ABA's own recursion in dual numbers, the analytical `LᵀDL` solve)
/// differ by that much: on the 9-DoF robot cond(M) reaches 3e5 (a 1e-11 bound), and the
/// relative error reaches 5e-12 at the worst of 200 states.
fn aba_tol(m: &DMatrix<f64>) -> f64 {
    let e = m.clone().symmetric_eigen().eigenvalues;
    let cond = if e.min() > 0.0 {
        e.max() / e.min()
    } else {
        f64::INFINITY
    };
    DUAL_TOL.max(2.0 * f64::EPSILON * cond)
}

/// Dual-number buffers for `model` with free-fall acceleration `g`.
fn dual_data(model: &Model, g: Vector3<f64>) -> DynamicsData<Dual64> {
    let mut d = DynamicsData::<Dual64>::for_model(model);
    d.set_gravity(g).unwrap();
    d
}

fn worst(errs: &[(&str, f64)], tol: f64) -> Result<f64, String> {
    let mut w: f64 = 0.0;
    for &(name, e) in errs {
        if e.is_nan() || e > tol {
            return Err(format!("{name}: relative error {e:e} > {tol:e}"));
        }
        w = w.max(e);
    }
    Ok(w)
}

/// Dual RNEA against `rnea_derivatives` at `(q, v, a)`; the real parts against `rnea`.
fn check_rnea_dual(
    model: &Model,
    g: Vector3<f64>,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<f64, String> {
    let n = model.nv();
    let mut dd = DerivativesData::with_gravity(model, g).unwrap();
    rnea_derivatives(model, &mut dd, q, v, a).unwrap();
    let mut d = DynamicsData::with_gravity(model, g).unwrap();
    let tau = rnea(model, &mut d, q, v, a).unwrap().clone();
    let mut dual = dual_data(model, g);
    let (qc, vc, ac) = (constant(q), constant(v), constant(a));
    let dq = columns(n, n, |k| {
        rnea(model, &mut dual, &seeded(q, k), &vc, &ac)
            .unwrap()
            .clone()
    });
    let dv = columns(n, n, |k| {
        rnea(model, &mut dual, &qc, &seeded(v, k), &ac)
            .unwrap()
            .clone()
    });
    let da = columns(n, n, |k| {
        rnea(model, &mut dual, &qc, &vc, &seeded(a, k))
            .unwrap()
            .clone()
    });
    // The real parts are the f64 evaluation (to rounding: nalgebra may take another
    // summation order for f64 products).
    let re = rnea(model, &mut dual, &qc, &vc, &ac).unwrap().map(|x| x.re);
    let e_re = vec_rel(&re, &tau);
    // Natural sizes of the terms that may cancel: ‖M‖ (|a| + |v|² + |g|) in ∂τ/∂q,
    // ‖M‖ |v| in ∂τ/∂v.
    let nm = dd.dtau_da().norm();
    let floor_q = 1e-2 * nm * (norm(a) + norm(v).powi(2) + g.norm());
    let floor_v = 1e-2 * nm * norm(v);
    worst(
        &[
            ("real part vs f64 τ", e_re * 1e-2),
            ("dtau_dq", rel_floor(&dq, dd.dtau_dq(), floor_q)),
            ("dtau_dv", rel_floor(&dv, dd.dtau_dv(), floor_v)),
            ("dtau_da", rel(&da, dd.dtau_da())),
        ],
        DUAL_TOL,
    )
}

/// Dual ABA against `aba_derivatives` at `(q, v, τ)`; the real parts against `aba`.
fn check_aba_dual(
    model: &Model,
    g: Vector3<f64>,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<f64, String> {
    let n = model.nv();
    let mut dd = DerivativesData::with_gravity(model, g).unwrap();
    aba_derivatives(model, &mut dd, q, v, tau).unwrap();
    let mut d = DynamicsData::with_gravity(model, g).unwrap();
    let qdd = aba(model, &mut d, q, v, tau).unwrap().clone();
    let mut dual = dual_data(model, g);
    let (qc, vc, tc) = (constant(q), constant(v), constant(tau));
    let dq = columns(n, n, |k| {
        aba(model, &mut dual, &seeded(q, k), &vc, &tc)
            .unwrap()
            .clone()
    });
    let dv = columns(n, n, |k| {
        aba(model, &mut dual, &qc, &seeded(v, k), &tc)
            .unwrap()
            .clone()
    });
    let dt = columns(n, n, |k| {
        aba(model, &mut dual, &qc, &vc, &seeded(tau, k))
            .unwrap()
            .clone()
    });
    let re = aba(model, &mut dual, &qc, &vc, &tc).unwrap().map(|x| x.re);
    let e_re = vec_rel(&re, &qdd);
    // Natural sizes of the terms that may cancel: those of ∂τ/∂x (see `check_rnea_dual`,
    // at a = q̈) times ‖M⁻¹‖.
    let s = dd.dqdd_dtau().norm() * dd.dtau_da().norm();
    let floor_q = 1e-2 * s * (qdd.norm() + norm(v).powi(2) + g.norm());
    let floor_v = 1e-2 * s * norm(v);
    worst(
        &[
            ("real part vs f64 q̈", e_re * 1e-2),
            ("dqdd_dq", rel_floor(&dq, dd.dqdd_dq(), floor_q)),
            ("dqdd_dv", rel_floor(&dv, dd.dqdd_dv(), floor_v)),
            ("dqdd_dtau", rel(&dt, dd.dqdd_dtau())),
        ],
        aba_tol(dd.dtau_da()),
    )
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn state(seed: u64, model: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.nv();
    (
        vec_seeded(seed, model.nq(), -3.0, 3.0),
        vec_seeded(seed ^ 0x55, n, -2.0, 2.0),
        vec_seeded(seed ^ 0xaa, n, -3.0, 3.0),
    )
}

/// Condition number of M(q) (∞ for a singular or empty M).
fn cond_mass(model: &Model, q: &[f64]) -> f64 {
    let mut d = DynamicsData::new(model);
    let m = crba(model, &mut d, q).unwrap().clone();
    if m.nrows() == 0 {
        return f64::INFINITY;
    }
    let e = m.symmetric_eigen().eigenvalues;
    if e.min() <= 0.0 {
        f64::INFINITY
    } else {
        e.max() / e.min()
    }
}

#[test]
fn dual_rnea_gives_the_analytical_rnea_derivatives_on_the_robots() {
    for (name, model) in models() {
        for seed in 0..4 {
            let (q, v, a) = state(seed, &model);
            let g = if seed % 2 == 0 {
                DEFAULT_GRAVITY_W
            } else {
                Vector3::new(1.5, -9.0, 3.0)
            };
            let e = check_rnea_dual(&model, g, &q, &v, &a)
                .unwrap_or_else(|e| panic!("{name} #{seed}: {e}"));
            assert!(e < DUAL_TOL);
        }
    }
}

#[test]
fn dual_aba_gives_the_analytical_aba_derivatives_on_the_robots() {
    for (name, model) in models() {
        for seed in 0..4 {
            let (q, v, a) = state(seed, &model);
            let tau: Vec<f64> = a.iter().map(|x| 10.0 * x).collect();
            check_aba_dual(&model, DEFAULT_GRAVITY_W, &q, &v, &tau)
                .unwrap_or_else(|e| panic!("{name} #{seed}: {e}"));
        }
    }
}

#[test]
fn dual_crba_along_v_is_the_mass_matrix_rate_c_plus_c_transpose() {
    // Ṁ(q, v) = C(q, v) + C(q, v)ᵀ for the Coriolis matrix of `coriolis_matrix`.
    for (name, model) in models() {
        let (q, v, _) = state(7, &model);
        let mut d = DynamicsData::new(&model);
        let c = coriolis_matrix(&model, &mut d, &q, &v).unwrap().clone();
        let mut dual = DynamicsData::<Dual64>::for_model(&model);
        let mdot = crba(&model, &mut dual, &along(&q, &v))
            .unwrap()
            .map(|x| x.eps);
        let e = rel(&mdot, &(&c + c.transpose()));
        assert!(e < DUAL_TOL, "{name}: {e:e}");
    }
}

#[test]
fn dual_gravity_coriolis_and_energies_have_the_analytical_derivatives() {
    for (name, model) in models() {
        let n = model.nv();
        let (q, v, _) = state(9, &model);
        let z = vec![0.0; n];
        let mut dd = DerivativesData::new(&model);
        let mut dual = DynamicsData::<Dual64>::for_model(&model);
        let (qc, vc) = (constant(&q), constant(&v));
        // ∂G/∂q = ∂τ/∂q at v = a = 0.
        rnea_derivatives(&model, &mut dd, &q, &z, &z).unwrap();
        let dg = columns(n, n, |k| {
            gravity(&model, &mut dual, &seeded(&q, k)).unwrap().clone()
        });
        let e = rel(&dg, dd.dtau_dq());
        assert!(e < DUAL_TOL, "{name}: dG/dq {e:e}");
        // ∂(C v)/∂v = ∂τ/∂v at a = 0, and ∂(C v)/∂q with g = 0 ... as ∂τ/∂q at g = 0.
        rnea_derivatives(&model, &mut dd, &q, &v, &z).unwrap();
        let dcv = columns(n, n, |k| {
            coriolis_vector(&model, &mut dual, &qc, &seeded(&v, k))
                .unwrap()
                .clone()
        });
        let e = rel(&dcv, dd.dtau_dv());
        assert!(e < DUAL_TOL, "{name}: d(Cv)/dv {e:e}");
        let mut dd0 = DerivativesData::with_gravity(&model, Vector3::zeros()).unwrap();
        rnea_derivatives(&model, &mut dd0, &q, &v, &z).unwrap();
        let dcq = columns(n, n, |k| {
            coriolis_vector(&model, &mut dual, &seeded(&q, k), &vc)
                .unwrap()
                .clone()
        });
        let e = rel(&dcq, dd0.dtau_dq());
        assert!(e < DUAL_TOL, "{name}: d(Cv)/dq {e:e}");
        // ∂T/∂v = M v and ∂V/∂q = G.
        let mut d = DynamicsData::new(&model);
        let mv = crba(&model, &mut d, &q).unwrap() * DVector::from_column_slice(&v);
        let g = gravity(&model, &mut d, &q).unwrap().clone();
        for k in 0..n {
            let t = kinetic_energy(&model, &mut dual, &qc, &seeded(&v, k)).unwrap();
            assert!(
                (t.eps - mv[k]).abs() <= 1e-12 * mv.norm().max(1.0),
                "{name}: dT/dv"
            );
            let p = potential_energy(&model, &mut dual, &seeded(&q, k)).unwrap();
            assert!(
                (p.eps - g[k]).abs() <= 1e-12 * g.norm().max(1.0),
                "{name}: dV/dq"
            );
        }
        // The CRBA forward dynamics has the ABA's derivatives.
        let tau: Vec<f64> = (0..n).map(|k| 3.0 - k as f64).collect();
        aba_derivatives(&model, &mut dd, &q, &v, &tau).unwrap();
        let tc = constant(&tau);
        let dfd = columns(n, n, |k| {
            forward_dynamics_crba(&model, &mut dual, &seeded(&q, k), &vc, &tc)
                .unwrap()
                .clone()
        });
        let e = rel(&dfd, dd.dqdd_dq());
        assert!(
            e < aba_tol(dd.dtau_da()),
            "{name}: forward_dynamics_crba {e:e}"
        );
    }
}

#[test]
fn dual_rnea_with_wrenches_adds_the_derivative_of_jt_f() {
    // τ_f(q) = RNEA_f(q, v, a) − RNEA(q, v, a) = Jᵀ(q) f for a force f at the EE: its dual
    // derivative along q_k equals ∂Jᵀ/∂q_k f by the dual Jacobian.
    let model = mm_kinematics::robots::ridgeback_ur10();
    let ee = model.default_ee().unwrap();
    let n = model.nv();
    let (q, v, a) = state(4, &model);
    let f = Vector3::new(3.0, -2.0, 5.0);
    let w = [FrameWrench::force(ee, f)];
    let mut dual = DynamicsData::<Dual64>::for_model(&model);
    let mut kin = mm_kinematics::tree::Data::<Dual64>::for_model(&model);
    let (vc, ac) = (constant(&v), constant(&a));
    for k in 0..n {
        let qk = seeded(&q, k);
        let t_f = rnea_with_wrenches(&model, &mut dual, &qk, &vc, &ac, &w)
            .unwrap()
            .clone();
        let t_0 = rnea(&model, &mut dual, &qk, &vc, &ac).unwrap().clone();
        let J = mm_kinematics::tree::frame_jacobian(&model, &mut kin, &qk, ee).unwrap();
        let fd: Vector3<Dual64> = f.map(Dual64::from_re);
        for j in 0..n {
            let jtf: Dual64 = (0..3).map(|r| J[(r, j)] * fd[r]).sum();
            let got = t_f[j] - t_0[j];
            assert!((got.re - jtf.re).abs() < 1e-10, "value {j}");
            assert!(
                (got.eps - jtf.eps).abs() < 1e-10,
                "derivative {j} along q_{k}"
            );
        }
    }
}

#[test]
fn planar_closed_form_through_dual_numbers_has_the_tree_derivatives() {
    // Closed form q = [q1, q2, x_b]; the planar tree [x_b, q1, q2], gravity −y.
    let p = mm_kinematics::PlanarInertials::default();
    let tree = Model::from_urdf_str(&planar3_urdf(3.5, &p), "planar3.urdf").unwrap();
    let closed = PlanarDynamics::default();
    let g = Vector3::new(0.0, -STANDARD_GRAVITY, 0.0);
    let perm = [1usize, 2, 0]; // closed-form index i is tree index perm[i]
    let mut dd = DerivativesData::with_gravity(&tree, g).unwrap();
    for seed in 0..10 {
        let (qc, vc, ac) = state(seed, &tree);
        let (q, v, a) = (
            Vector3::new(qc[0], qc[1], qc[2]),
            Vector3::new(vc[0], vc[1], vc[2]),
            Vector3::new(ac[0], ac[1], ac[2]),
        );
        let to_tree = |x: &Vector3<f64>| {
            let mut t = [0.0; 3];
            for i in 0..3 {
                t[perm[i]] = x[i];
            }
            t
        };
        rnea_derivatives(&tree, &mut dd, &to_tree(&q), &to_tree(&v), &to_tree(&a)).unwrap();
        let permuted = |m: &DMatrix<f64>| DMatrix::from_fn(3, 3, |i, j| m[(perm[i], perm[j])]);
        let d3 = |x: &Vector3<f64>, k: Option<usize>| {
            Vector3::from_fn(|i, _| Dual64::new(x[i], (Some(i) == k) as u8 as f64))
        };
        let tau_cols = |which: usize| {
            DMatrix::from_fn(3, 3, |r, k| {
                let (qd, vd, ad) = match which {
                    0 => (d3(&q, Some(k)), d3(&v, None), d3(&a, None)),
                    1 => (d3(&q, None), d3(&v, Some(k)), d3(&a, None)),
                    _ => (d3(&q, None), d3(&v, None), d3(&a, Some(k))),
                };
                closed.inverse_dynamics3(&qd, &vd, &ad)[r].eps
            })
        };
        // The closed form and the tree differ by the rounding of two formulas: 1e-12.
        assert!(
            rel(&tau_cols(0), &permuted(dd.dtau_dq())) < 1e-12,
            "seed {seed} dq"
        );
        assert!(
            rel(&tau_cols(1), &permuted(dd.dtau_dv())) < 1e-12,
            "seed {seed} dv"
        );
        assert!(
            rel(&tau_cols(2), &permuted(dd.dtau_da())) < 1e-12,
            "seed {seed} da"
        );
        // Forward dynamics: ∂q̈/∂q of the closed form against the tree's ABA derivatives.
        let tau = closed.inverse_dynamics3(&q, &v, &a);
        aba_derivatives(&tree, &mut dd, &to_tree(&q), &to_tree(&v), &to_tree(&tau)).unwrap();
        let fd = DMatrix::from_fn(3, 3, |r, k| {
            closed
                .forward_dynamics3(&d3(&q, Some(k)), &d3(&v, None), &d3(&tau, None))
                .unwrap()[r]
                .eps
        });
        assert!(
            rel(&fd, &permuted(dd.dqdd_dq())) < 1e-11,
            "seed {seed} dqdd_dq"
        );
        // Ṁ = C + Cᵀ of the closed form's Coriolis matrix, through a dual M.
        let qv = Vector3::from_fn(|i, _| Dual64::new(q[i], v[i]));
        let mdot: Matrix3<f64> = closed.mass_matrix3(&qv).map(|x| x.eps);
        let c = closed.coriolis_matrix3(&q, &v);
        assert!((mdot - (c + c.transpose())).norm() <= 1e-12 * mdot.norm().max(1.0));
        // f32 agrees to single precision.
        let t32 = closed.inverse_dynamics3(
            &q.map(|x| x as f32),
            &v.map(|x| x as f32),
            &a.map(|x| x as f32),
        );
        assert!(
            (t32.map(f64::from) - tau).norm() <= 1e-5 * tau.norm().max(1.0),
            "f32"
        );
    }
}

/// Every f32 result against the f64 one, relative to the f64 result's norm.
fn check_f32(model: &Model, q: &[f64], v: &[f64], a: &[f64]) -> Result<f64, String> {
    let c = |x: &[f64]| x.iter().map(|&x| x as f32).collect::<Vec<f32>>();
    let (q32, v32, a32) = (c(q), c(v), c(a));
    let mut d = DynamicsData::new(model);
    let mut s = DynamicsData::<f32>::for_model(model);
    let up = |x: &DMatrix<f32>| x.map(f64::from);
    let upv = |x: &DVector<f32>| DMatrix::from_iterator(x.len(), 1, x.iter().map(|&y| y as f64));
    let col = |x: &DVector<f64>| DMatrix::from_column_slice(x.len(), 1, x.as_slice());
    let mut errs = Vec::new();
    let t = col(rnea(model, &mut d, q, v, a).unwrap());
    let t32 = upv(rnea(model, &mut s, &q32, &v32, &a32).unwrap());
    // τ is a sum of terms of the size of M a, C v and G: relative to their sum.
    let m = crba(model, &mut d, q).unwrap().clone();
    let g = col(gravity(model, &mut d, q).unwrap());
    let cv = col(coriolis_vector(model, &mut d, q, v).unwrap());
    let scale = (m.norm() * DVector::from_column_slice(a).norm() + cv.norm() + g.norm()).max(1.0);
    errs.push(("rnea", (t32 - &t).norm() / scale));
    let g32 = upv(gravity(model, &mut s, &q32).unwrap());
    errs.push(("gravity", (g32 - &g).norm() / g.norm().max(1.0)));
    let cv32 = upv(coriolis_vector(model, &mut s, &q32, &v32).unwrap());
    errs.push(("coriolis_vector", (cv32 - &cv).norm() / cv.norm().max(1.0)));
    let m32 = up(crba(model, &mut s, &q32).unwrap());
    errs.push(("crba", rel(&m32, &m)));
    let cm = coriolis_matrix(model, &mut d, q, v).unwrap().clone();
    let cm32 = up(coriolis_matrix(model, &mut s, &q32, &v32).unwrap());
    errs.push(("coriolis_matrix", (cm32 - &cm).norm() / cm.norm().max(1.0)));
    let mut w: f64 = 0.0;
    for (name, e) in errs {
        if e.is_nan() || e > 1e-5 {
            return Err(format!("{name}: f32 relative error {e:e}"));
        }
        w = w.max(e);
    }
    Ok(w)
}

#[test]
fn f32_dynamics_agree_with_f64_to_single_precision() {
    for (name, model) in models() {
        for seed in 0..4 {
            let (q, v, a) = state(seed, &model);
            check_f32(&model, &q, &v, &a).unwrap_or_else(|e| panic!("{name} #{seed}: {e}"));
        }
        // Forward dynamics: q̈ to single precision times the conditioning of M.
        let (q, v, a) = state(5, &model);
        let tau: Vec<f64> = a.iter().map(|x| 10.0 * x).collect();
        let c = |x: &[f64]| x.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let mut d = DynamicsData::new(&model);
        let mut s = DynamicsData::<f32>::for_model(&model);
        let qdd = aba(&model, &mut d, &q, &v, &tau).unwrap().clone();
        let qdd32 = aba(&model, &mut s, &c(&q), &c(&v), &c(&tau))
            .unwrap()
            .map(f64::from);
        let fd32 = forward_dynamics_crba(&model, &mut s, &c(&q), &c(&v), &c(&tau))
            .unwrap()
            .map(f64::from);
        let k = cond_mass(&model, &q);
        let tol = 1e-6 * k.max(1.0);
        assert!(
            (&qdd32 - &qdd).norm() <= tol * qdd.norm().max(1.0),
            "{name}: aba f32"
        );
        assert!(
            (&fd32 - &qdd).norm() <= tol * qdd.norm().max(1.0),
            "{name}: crba fd f32"
        );
    }
}

#[test]
fn dual_inputs_are_checked_and_singular_joints_reported() {
    let model = mm_kinematics::robots::ur10();
    let mut dual = DynamicsData::<Dual64>::for_model(&model);
    let z = constant(&[0.0; 6]);
    let mut bad = z.clone();
    bad[4] = Dual64::new(0.0, f64::NAN);
    assert!(matches!(
        rnea(&model, &mut dual, &z, &bad, &z),
        Err(mm_core::MmError::NonFinite {
            what: "v",
            index: 4
        })
    ));
    assert!(matches!(
        aba(&model, &mut dual, &z[..5], &z, &z),
        Err(mm_core::MmError::DimensionMismatch { what: "q", .. })
    ));
    let urdf = r#"<robot name="r"><link name="a"/>
      <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/></joint>
    </robot>"#;
    let m = Model::from_urdf_str(urdf, "r.urdf").unwrap();
    let mut d = DynamicsData::<Dual64>::for_model(&m);
    let two = constant(&[0.1, 0.2]);
    assert!(matches!(
        aba(&m, &mut d, &two, &two, &two),
        Err(mm_core::MmError::Singular { .. })
    ));
    let mut s = DynamicsData::<f32>::for_model(&m);
    assert!(matches!(
        forward_dynamics_crba(&m, &mut s, &[0.1, 0.2], &[0.0; 2], &[1.0; 2]),
        Err(mm_core::MmError::Singular { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_trees_dual_rnea_equals_the_analytical_derivatives(
        seed in any::<u64>(), links in 1usize..12, gx in -10.0..10.0f64, gz in -10.0..10.0f64,
    ) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let (q, v, a) = state(seed, &model);
        let r = check_rnea_dual(&model, Vector3::new(gx, 1.0, gz), &q, &v, &a);
        prop_assert!(r.is_ok(), "{:?}", r);
        let r = check_f32(&model, &q, &v, &a);
        prop_assert!(r.is_ok(), "{:?}", r);
    }

    #[test]
    fn random_trees_dual_aba_equals_the_analytical_derivatives(
        seed in any::<u64>(), links in 2usize..12,
    ) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let (q, v, a) = state(seed, &model);
        // Invertible M only (massless leaves make it singular; the tolerance grows with the
        // condition number, see `aba_tol`).
        if model.nv() > 0 && cond_mass(&model, &q) < 1e8 {
            let tau: Vec<f64> = a.iter().map(|x| 5.0 * x).collect();
            let r = check_aba_dual(&model, DEFAULT_GRAVITY_W, &q, &v, &tau);
            prop_assert!(r.is_ok(), "{:?}", r);
        }
    }
}

#[test]
fn dual32_rnea_derivatives_agree_with_dual64_to_single_precision() {
    use mm_kinematics::num_dual::Dual32;
    let model = mm_kinematics::robots::ur10();
    let (q, v, a) = state(2, &model);
    let n = model.nv();
    let mut d64 = DynamicsData::<Dual64>::for_model(&model);
    let mut d32 = DynamicsData::<Dual32>::for_model(&model);
    let c32 = |x: &[f64], k: Option<usize>| -> Vec<Dual32> {
        x.iter()
            .enumerate()
            .map(|(i, &x)| Dual32::new(x as f32, (Some(i) == k) as u8 as f32))
            .collect()
    };
    for k in 0..n {
        let t64 = rnea(
            &model,
            &mut d64,
            &seeded(&q, k),
            &constant(&v),
            &constant(&a),
        )
        .unwrap()
        .map(|x| x.eps);
        let t32 = rnea(
            &model,
            &mut d32,
            &c32(&q, Some(k)),
            &c32(&v, None),
            &c32(&a, None),
        )
        .unwrap()
        .map(|x| f64::from(x.eps));
        assert!(
            (&t32 - &t64).norm() <= 1e-4 * t64.norm().max(1.0),
            "column {k}"
        );
    }
}
