//! The analytical RNEA and ABA derivatives against independent oracles: five-point central
//! differences of `rnea`/`aba`, the CRBA (`∂τ/∂a = M`), `M M⁻¹ = 1`, on the UR10, the
//! 9-DoF Ridgeback + UR10, the planar tree and random trees (revolute, continuous,
//! prismatic and fixed joints, general axes, random gravity).
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_core::MmError;
use mm_dynamics::*;
use mm_kinematics::testing::random_urdf;
use mm_kinematics::tree::Model;
use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;

/// Fourth-order central difference of `f` (R^n → R^m) in the direction of each
/// coordinate of `x`: column k ≈ ∂f/∂x_k, truncation O(h⁴).
fn fd(x: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let m = f(x).len();
    let mut out = DMatrix::zeros(m, n);
    let mut y = x.to_vec();
    for k in 0..n {
        let mut at = |d: f64| {
            y[k] = x[k] + d;
            let r = f(&y);
            y[k] = x[k];
            r
        };
        let col = (at(-2.0 * h) - at(2.0 * h) + (at(h) - at(-h)) * 8.0) / (12.0 * h);
        out.set_column(k, &col);
    }
    out
}

/// `max |a − b| / max(1, max |b|)`.
fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

const H: f64 = 1e-3;
const TOL: f64 = 1e-7;

/// The RNEA derivatives at `(q, v, a)` against central differences of `rnea` and against
/// the CRBA; returns the worst relative error.
fn check_rnea(
    model: &Model,
    gravity: Vector3<f64>,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<f64, String> {
    let mut dd = DerivativesData::with_gravity(model, gravity).unwrap();
    let mut d = DynamicsData::with_gravity(model, gravity).unwrap();
    rnea_derivatives(model, &mut dd, q, v, a).unwrap();
    let tau = rnea(model, &mut d, q, v, a).unwrap().clone();
    let m = crba(model, &mut d, q).unwrap().clone();
    let dq = fd(q, H, |x| rnea(model, &mut d, x, v, a).unwrap().clone());
    let dv = fd(v, H, |x| rnea(model, &mut d, q, x, a).unwrap().clone());
    let errs = [
        ("tau", (dd.tau() - &tau).amax() / tau.amax().max(1.0)),
        ("dtau_da vs crba", rel_err(dd.dtau_da(), &m)),
        ("dtau_dq", rel_err(dd.dtau_dq(), &dq)),
        ("dtau_dv", rel_err(dd.dtau_dv(), &dv)),
    ];
    let mut worst: f64 = 0.0;
    for (name, e) in errs {
        let tol = if name.starts_with("dtau_d") && name != "dtau_da vs crba" {
            TOL
        } else {
            1e-12
        };
        if e.is_nan() || e > tol {
            return Err(format!("{name}: relative error {e:e}"));
        }
        worst = worst.max(e);
    }
    Ok(worst)
}

/// The ABA derivatives at `(q, v, τ)` against central differences of `aba`, and
/// `M⁻¹ M = 1`; returns the worst relative error.
fn check_aba(
    model: &Model,
    gravity: Vector3<f64>,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<f64, String> {
    let mut dd = DerivativesData::with_gravity(model, gravity).unwrap();
    let mut d = DynamicsData::with_gravity(model, gravity).unwrap();
    aba_derivatives(model, &mut dd, q, v, tau).unwrap();
    let qdd = aba(model, &mut d, q, v, tau).unwrap().clone();
    let m = crba(model, &mut d, q).unwrap().clone();
    let dq = fd(q, H, |x| aba(model, &mut d, x, v, tau).unwrap().clone());
    let dv = fd(v, H, |x| aba(model, &mut d, q, x, tau).unwrap().clone());
    let dt = fd(tau, H, |x| aba(model, &mut d, q, v, x).unwrap().clone());
    let n = model.nv();
    let eye = DMatrix::identity(n, n);
    let tau_v = DVector::from_column_slice(tau);
    let errs = [
        ("qdd", (dd.qdd() - &qdd).amax() / qdd.amax().max(1.0), 1e-9),
        (
            "tau at qdd",
            (dd.tau() - &tau_v).amax() / tau_v.amax().max(1.0),
            1e-9,
        ),
        ("M Minv = 1", rel_err(&(&m * dd.dqdd_dtau()), &eye), 1e-9),
        (
            "Minv symmetric",
            rel_err(dd.dqdd_dtau(), &dd.dqdd_dtau().transpose()),
            1e-9,
        ),
        ("dqdd_dtau", rel_err(dd.dqdd_dtau(), &dt), TOL),
        ("dqdd_dq", rel_err(dd.dqdd_dq(), &dq), 1e-6),
        ("dqdd_dv", rel_err(dd.dqdd_dv(), &dv), TOL),
    ];
    let mut worst: f64 = 0.0;
    for (name, e, tol) in errs {
        if e.is_nan() || e > tol {
            return Err(format!("{name}: relative error {e:e}"));
        }
        worst = worst.max(e);
    }
    Ok(worst)
}

fn state(seed: u64, model: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.nv();
    (
        vec_seeded(seed, model.nq(), -3.0, 3.0),
        vec_seeded(seed ^ 0x55, n, -2.0, 2.0),
        vec_seeded(seed ^ 0xaa, n, -3.0, 3.0),
    )
}

#[test]
fn rnea_derivatives_equal_central_differences_on_the_robots() {
    for (name, model) in models() {
        for seed in 0..6 {
            let (q, v, a) = state(seed, &model);
            let g = if seed % 2 == 0 {
                DEFAULT_GRAVITY_W
            } else {
                Vector3::new(1.5, -9.0, 3.0)
            };
            check_rnea(&model, g, &q, &v, &a).unwrap_or_else(|e| panic!("{name} #{seed}: {e}"));
        }
    }
}

#[test]
fn aba_derivatives_equal_central_differences_on_the_robots() {
    for (name, model) in models() {
        for seed in 0..6 {
            let (q, v, a) = state(seed, &model);
            let tau: Vec<f64> = a.iter().map(|x| 10.0 * x).collect();
            check_aba(&model, DEFAULT_GRAVITY_W, &q, &v, &tau)
                .unwrap_or_else(|e| panic!("{name} #{seed}: {e}"));
        }
    }
}

#[test]
fn rnea_derivatives_at_rest_without_gravity_vanish_in_q_and_v() {
    // v = a = 0, g = 0: τ ≡ 0 in a neighbourhood of q, so ∂τ/∂q = 0; ∂τ/∂v = 0 at v = 0.
    let model = mm_kinematics::robots::ridgeback_ur10();
    let n = model.nv();
    let mut dd = DerivativesData::with_gravity(&model, Vector3::zeros()).unwrap();
    let q = vec_seeded(3, n, -2.0, 2.0);
    rnea_derivatives(&model, &mut dd, &q, &vec![0.0; n], &vec![0.0; n]).unwrap();
    assert_eq!(dd.dtau_dq().amax(), 0.0);
    assert_eq!(dd.dtau_dv().amax(), 0.0);
    assert!(dd.dtau_da().amax() > 1.0);
}

#[test]
fn dtau_dv_times_v_is_twice_the_coriolis_vector() {
    // C(q, v) v is homogeneous of degree 2 in v (Euler): ∂τ/∂v · v = 2 C(q, v) v.
    for (name, model) in models() {
        let (q, v, _) = state(11, &model);
        let n = model.nv();
        let mut dd = DerivativesData::new(&model);
        let mut d = DynamicsData::new(&model);
        rnea_derivatives(&model, &mut dd, &q, &v, &vec![0.0; n]).unwrap();
        let cv = coriolis_vector(&model, &mut d, &q, &v).unwrap().clone();
        let lhs = dd.dtau_dv() * DVector::from_column_slice(&v);
        let err = (&lhs - &cv * 2.0).amax() / cv.amax().max(1.0);
        assert!(err < 1e-12, "{name}: {err:e}");
    }
}

#[test]
fn derivatives_reject_bad_inputs_with_clear_errors() {
    let model = mm_kinematics::robots::ur10();
    let mut dd = DerivativesData::new(&model);
    let z = [0.0; 6];
    assert!(matches!(
        rnea_derivatives(&model, &mut dd, &z[..5], &z, &z),
        Err(MmError::DimensionMismatch { what: "q", .. })
    ));
    assert!(matches!(
        aba_derivatives(&model, &mut dd, &z, &z, &z[..4]),
        Err(MmError::DimensionMismatch { what: "tau", .. })
    ));
    let mut nan = z;
    nan[2] = f64::NAN;
    assert!(matches!(
        rnea_derivatives(&model, &mut dd, &z, &nan, &z),
        Err(MmError::NonFinite { .. })
    ));
    assert!(matches!(
        aba_derivatives(&model, &mut dd, &z, &z, &nan),
        Err(MmError::NonFinite { .. })
    ));
    // Data made for another model.
    let other = mm_kinematics::robots::ridgeback_ur10();
    assert!(matches!(
        rnea_derivatives(&other, &mut dd, &[0.0; 9], &[0.0; 9], &[0.0; 9]),
        Err(MmError::DimensionMismatch { .. })
    ));
    assert!(DerivativesData::with_gravity(&model, Vector3::new(0.0, f64::INFINITY, 0.0)).is_err());
}

#[test]
fn aba_derivatives_of_a_massless_leaf_joint_are_singular() {
    let urdf = r#"<robot name="r"><link name="a"/>
      <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/></joint>
    </robot>"#;
    let model = Model::from_urdf_str(urdf, "r.urdf").unwrap();
    let mut dd = DerivativesData::new(&model);
    let r = aba_derivatives(&model, &mut dd, &[0.1, 0.2], &[0.0; 2], &[1.0; 2]);
    assert!(matches!(r, Err(MmError::Singular { .. })), "{r:?}");
    // The RNEA derivatives exist for any tree.
    rnea_derivatives(&model, &mut dd, &[0.1, 0.2], &[0.3; 2], &[1.0; 2]).unwrap();
    assert!(dd.dtau_dq().iter().all(|x| x.is_finite()));
}

#[test]
fn derivatives_of_a_model_without_joints_are_empty() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint></robot>"#;
    let model = Model::from_urdf_str(urdf, "r.urdf").unwrap();
    let mut dd = DerivativesData::new(&model);
    rnea_derivatives(&model, &mut dd, &[], &[], &[]).unwrap();
    aba_derivatives(&model, &mut dd, &[], &[], &[]).unwrap();
    assert_eq!(dd.dqdd_dq().len(), 0);
}

#[test]
fn derivatives_far_from_the_world_origin_keep_their_digits() {
    // A mobile base 1000 m away: the reference point of the pass is the base, so the
    // derivatives equal those at the origin (translation invariance in x, y).
    let model = mm_kinematics::robots::ridgeback_ur10();
    let (mut q, v, a) = state(5, &model);
    let mut near = DerivativesData::new(&model);
    rnea_derivatives(&model, &mut near, &q, &v, &a).unwrap();
    q[0] += 1000.0;
    q[1] -= 700.0;
    let mut far = DerivativesData::new(&model);
    rnea_derivatives(&model, &mut far, &q, &v, &a).unwrap();
    assert!(rel_err(far.dtau_dq(), near.dtau_dq()) < 1e-12);
    assert!(rel_err(far.dtau_dv(), near.dtau_dv()) < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_trees_rnea_derivatives_equal_central_differences(
        seed in any::<u64>(), links in 1usize..12, gx in -10.0..10.0f64, gz in -10.0..10.0f64,
    ) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let (q, v, a) = state(seed, &model);
        let r = check_rnea(&model, Vector3::new(gx, 1.0, gz), &q, &v, &a);
        prop_assert!(r.is_ok(), "{:?}", r);
    }

    #[test]
    fn random_trees_aba_derivatives_equal_central_differences(
        seed in any::<u64>(), links in 2usize..12,
    ) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let mut d = DynamicsData::new(&model);
        let (q, v, a) = state(seed, &model);
        // Well-conditioned M only (massless leaves make it singular; central differences
        // of a badly conditioned M⁻¹ lose the digits the comparison needs).
        if model.nv() > 0 && min_eig_mass(&model, &mut d, &q) > 1e-3 {
            let tau: Vec<f64> = a.iter().map(|x| 5.0 * x).collect();
            let r = check_aba(&model, DEFAULT_GRAVITY_W, &q, &v, &tau);
            prop_assert!(r.is_ok(), "{:?}", r);
        }
    }
}
