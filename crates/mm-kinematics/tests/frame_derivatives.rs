//! The analytical derivatives of a frame's velocity `ν = J v` and classical acceleration
//! `α = J a + J̇ v` (`mm_kinematics::tree::frame_acceleration_derivatives`) equal
//! (1) forward-mode dual numbers through the independent generic `frame_jacobian` and
//! `frame_jdot_v` to 1e-12, and (2) central differences of the `f64` functions, on the UR10,
//! the 9-DoF Ridgeback + UR10 and random trees (revolute, continuous, prismatic and fixed
//! joints); the values themselves equal `J v` and `J a + J̇ v`.
#![allow(non_snake_case)]

use mm_kinematics::num_dual::Dual64;
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::{arb_model_state, SplitMix};
use mm_kinematics::tree::{
    frame_acceleration_derivatives, frame_jacobian, frame_jdot_v, Data, FrameDerivativesData,
    FrameId, Model,
};
use mm_kinematics::PlanarModel;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn duals(x: &[f64], dir: Option<usize>) -> Vec<Dual64> {
    x.iter()
        .enumerate()
        .map(|(i, &x)| Dual64::new(x, (Some(i) == dir) as u8 as f64))
        .collect()
}

/// `(ν, α)` in dual arithmetic with `q` seeded along `e_kq` and `v` along `e_kv`: their
/// `eps` parts are the directional derivatives, by `J v` and `J a + J̇ v` from the generic
/// Jacobian and `J̇ v` code (not the derivative code under test).
fn dual_nu_alpha(
    m: &Model,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    frame: FrameId,
    kq: Option<usize>,
    kv: Option<usize>,
) -> (DVector<f64>, DVector<f64>) {
    let mut d = Data::<Dual64>::for_model(m);
    let (qd, vd, ad) = (duals(q, kq), duals(v, kv), duals(a, None));
    let J = frame_jacobian(m, &mut d, &qd, frame).unwrap().clone();
    let jdv = *frame_jdot_v(m, &mut d, &qd, &vd, frame).unwrap();
    let (vv, av) = (DVector::from_vec(vd), DVector::from_vec(ad));
    let nu = &J * vv;
    let alpha = &J * av + DVector::from_column_slice(jdv.as_slice());
    (nu.map(|x| x.eps), alpha.map(|x| x.eps))
}

/// `(ν, α)` in `f64` from the generic Jacobian and `J̇ v`.
fn nu_alpha(
    m: &Model,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    frame: FrameId,
) -> (DVector<f64>, DVector<f64>) {
    let mut d = Data::new(m);
    let J = frame_jacobian(m, &mut d, q, frame).unwrap().clone();
    let jdv = *frame_jdot_v(m, &mut d, q, v, frame).unwrap();
    let nu = &J * DVector::from_column_slice(v);
    let alpha = &J * DVector::from_column_slice(a) + DVector::from_column_slice(jdv.as_slice());
    (nu, alpha)
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>, scale: f64) -> f64 {
    (a - b).norm() / scale.max(1e-300)
}

struct Analytic {
    nu: DVector<f64>,
    alpha: DVector<f64>,
    J: DMatrix<f64>,
    dnu_dq: DMatrix<f64>,
    dalpha_dq: DMatrix<f64>,
    dalpha_dv: DMatrix<f64>,
}

fn analytic(m: &Model, q: &[f64], v: &[f64], a: &[f64], frame: FrameId) -> Analytic {
    let mut d = Data::new(m);
    let mut out = FrameDerivativesData::new(m);
    frame_acceleration_derivatives(m, &mut d, &mut out, q, v, a, frame).unwrap();
    Analytic {
        nu: DVector::from_column_slice(out.velocity().as_slice()),
        alpha: DVector::from_column_slice(out.acceleration().as_slice()),
        J: d.jacobian().clone(),
        dnu_dq: out.dvelocity_dq().clone(),
        dalpha_dq: out.dacceleration_dq().clone(),
        dalpha_dv: out.dacceleration_dv().clone(),
    }
}

/// Every law of this file at one state, on every frame; the worst error.
fn check_all(m: &Model, q: &[f64], v: &[f64], a: &[f64]) -> Result<f64, String> {
    let n = m.nv();
    let mut worst: f64 = 0.0;
    for f in 0..m.frames().len() {
        let frame = FrameId(f);
        let an = analytic(m, q, v, a, frame);
        let (nu, alpha) = nu_alpha(m, q, v, a, frame);
        let mut dual_nu_q = DMatrix::zeros(6, n);
        let mut dual_al_q = DMatrix::zeros(6, n);
        let mut dual_al_v = DMatrix::zeros(6, n);
        for k in 0..n {
            let (dn, da) = dual_nu_alpha(m, q, v, a, frame, Some(k), None);
            dual_nu_q.set_column(k, &dn);
            dual_al_q.set_column(k, &da);
            let (_, da) = dual_nu_alpha(m, q, v, a, frame, None, Some(k));
            dual_al_v.set_column(k, &da);
        }
        // Scales: the sizes of the terms that make up each quantity (a result can cancel
        // to nearly zero, its terms cannot).
        let vn = DVector::from_column_slice(v).norm();
        let an_ = DVector::from_column_slice(a).norm();
        let jn = 1.0 + an.J.norm();
        let s_nu = jn * (1.0 + vn);
        let s_al = jn * jn * (1.0 + an_ + vn * vn);
        let col = |x: &DVector<f64>| DMatrix::from_column_slice(6, 1, x.as_slice());
        for (name, e, tol) in [
            ("ν = J v", rel(&col(&an.nu), &col(&nu), s_nu), 1e-13),
            (
                "α = J a + J̇ v",
                rel(&col(&an.alpha), &col(&alpha), s_al),
                1e-13,
            ),
            ("dual ∂ν/∂q", rel(&an.dnu_dq, &dual_nu_q, s_nu * jn), 1e-12),
            (
                "dual ∂α/∂q",
                rel(&an.dalpha_dq, &dual_al_q, s_al * jn),
                1e-12,
            ),
            ("dual ∂α/∂v", rel(&an.dalpha_dv, &dual_al_v, s_al), 1e-12),
        ] {
            if e.is_nan() || e > tol {
                return Err(format!("frame {f}: {name}: error {e:e} > {tol:e}"));
            }
            worst = worst.max(e);
        }
    }
    Ok(worst)
}

fn state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = SplitMix::new(seed);
    let q = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let v = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
    let a = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();
    (q, v, a)
}

#[test]
fn frame_derivatives_equal_dual_numbers_on_the_robots() {
    for m in [ur10(), ridgeback_ur10()] {
        for seed in 0..4 {
            let (q, v, a) = state(m.nv(), seed);
            check_all(&m, &q, &v, &a).unwrap_or_else(|e| panic!("{} #{seed}: {e}", m.name()));
        }
    }
}

#[test]
fn frame_derivatives_equal_central_differences() {
    let m = ridgeback_ur10();
    let ee = m.default_ee().unwrap();
    let (q, v, a) = state(m.nv(), 11);
    let an = analytic(&m, &q, &v, &a, ee);
    let h = 1e-6;
    for k in 0..m.nv() {
        let shift = |x: &[f64], s: f64| {
            let mut y = x.to_vec();
            y[k] += s;
            y
        };
        let (np, ap) = nu_alpha(&m, &shift(&q, h), &v, &a, ee);
        let (nm, am) = nu_alpha(&m, &shift(&q, -h), &v, &a, ee);
        let fd_nu = (np - nm) / (2.0 * h);
        let fd_al = (ap - am) / (2.0 * h);
        let (_, ap) = nu_alpha(&m, &q, &shift(&v, h), &a, ee);
        let (_, am) = nu_alpha(&m, &q, &shift(&v, -h), &a, ee);
        let fd_al_v = (ap - am) / (2.0 * h);
        for (name, fd, col) in [
            ("∂ν/∂q", fd_nu, an.dnu_dq.column(k).into_owned()),
            ("∂α/∂q", fd_al, an.dalpha_dq.column(k).into_owned()),
            ("∂α/∂v", fd_al_v, an.dalpha_dv.column(k).into_owned()),
        ] {
            let e = (&fd - &col).norm() / (1.0 + col.norm());
            assert!(e < 1e-7, "column {k} of {name}: {e:e}\n{fd}\n{col}");
        }
    }
}

#[test]
fn zero_acceleration_gives_jdot_v_and_its_derivatives() {
    // With a = 0, α = J̇ v, and ∂α/∂v does not depend on a.
    let m = ur10();
    let ee = m.default_ee().unwrap();
    let (q, v, a) = state(6, 5);
    let zero = vec![0.0; 6];
    let at0 = analytic(&m, &q, &v, &zero, ee);
    let mut d = Data::new(&m);
    let jdv = *frame_jdot_v(&m, &mut d, &q, &v, ee).unwrap();
    assert!(
        (DVector::from_column_slice(jdv.as_slice()) - &at0.alpha).norm()
            < 1e-14 * (1.0 + jdv.norm())
    );
    let with_a = analytic(&m, &q, &v, &a, ee);
    assert!((&with_a.dalpha_dv - &at0.dalpha_dv).norm() < 1e-13 * (1.0 + at0.dalpha_dv.norm()));
    // ∂(J a)/∂q = ∂α/∂q(a) − ∂α/∂q(0) = ∂ν/∂q at v = a.
    let nu_at_a = analytic(&m, &q, &a, &zero, ee);
    let dJa = &with_a.dalpha_dq - &at0.dalpha_dq;
    assert!((&dJa - &nu_at_a.dnu_dq).norm() < 1e-12 * (1.0 + dJa.norm()));
}

#[test]
fn planar_arm_frame_derivatives_equal_the_closed_form() {
    // The thesis' planar arm as a tree: p = Σ l_i (cos φ_i, sin φ_i), φ_1 = q1,
    // φ_2 = q1 + q2, so ∂(J w)/∂q has the closed form −Σ l_i (cos φ_i, sin φ_i) ω_i(w) ∂φ_i.
    let pm = PlanarModel::new(1.3, 0.8, 0.2, 0.4).unwrap();
    let urdf = format!(
        r#"<robot name="arm2">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="ee"/>
  <joint name="q1" type="continuous"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="q2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="{} 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="tip" type="fixed"><parent link="l2"/><child link="ee"/>
    <origin xyz="{} 0 0"/></joint>
</robot>"#,
        pm.l1(),
        pm.l2()
    );
    let m = Model::from_urdf_str(&urdf, "arm2.urdf").unwrap();
    let ee = m.default_ee().unwrap();
    for seed in 0..10 {
        let mut rng = SplitMix::new(seed);
        let q: Vec<f64> = (0..2).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let w: Vec<f64> = (0..2).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let an = analytic(&m, &q, &w, &[0.0, 0.0], ee);
        let (l1, l2) = (pm.l1(), pm.l2());
        let (p1, p2) = (q[0], q[0] + q[1]);
        let (w1, w2) = (w[0], w[0] + w[1]);
        // ṗ = l1 w1 (−sin φ1, cos φ1) + l2 w2 (−sin φ2, cos φ2).
        let d1 = [
            -l1 * w1 * p1.cos() - l2 * w2 * p2.cos(),
            -l1 * w1 * p1.sin() - l2 * w2 * p2.sin(),
        ];
        let d2 = [-l2 * w2 * p2.cos(), -l2 * w2 * p2.sin()];
        for (k, d) in [d1, d2].iter().enumerate() {
            assert!(
                (an.dnu_dq[(0, k)] - d[0]).abs() < 1e-13,
                "seed {seed} col {k}"
            );
            assert!(
                (an.dnu_dq[(1, k)] - d[1]).abs() < 1e-13,
                "seed {seed} col {k}"
            );
        }
        // J̇ v = −Σ l_i ω_i² (cos φ_i, sin φ_i): its ∂/∂v.
        let dv1 = [
            -2.0 * l1 * w1 * p1.cos() - 2.0 * l2 * w2 * p2.cos(),
            -2.0 * l1 * w1 * p1.sin() - 2.0 * l2 * w2 * p2.sin(),
        ];
        let dv2 = [-2.0 * l2 * w2 * p2.cos(), -2.0 * l2 * w2 * p2.sin()];
        for (k, d) in [dv1, dv2].iter().enumerate() {
            assert!(
                (an.dalpha_dv[(0, k)] - d[0]).abs() < 1e-13,
                "seed {seed} col {k}"
            );
            assert!(
                (an.dalpha_dv[(1, k)] - d[1]).abs() < 1e-13,
                "seed {seed} col {k}"
            );
        }
    }
}

#[test]
fn bad_inputs_are_errors() {
    let m = ur10();
    let other = ridgeback_ur10();
    let ee = m.default_ee().unwrap();
    let mut d = Data::new(&m);
    let mut out = FrameDerivativesData::new(&m);
    let x = [0.1; 6];
    let mut nan = x;
    nan[2] = f64::NAN;
    assert!(frame_acceleration_derivatives(&m, &mut d, &mut out, &x[..5], &x, &x, ee).is_err());
    assert!(frame_acceleration_derivatives(&m, &mut d, &mut out, &x, &x, &x[..5], ee).is_err());
    assert!(frame_acceleration_derivatives(&m, &mut d, &mut out, &x, &nan, &x, ee).is_err());
    assert!(frame_acceleration_derivatives(&m, &mut d, &mut out, &x, &x, &nan, ee).is_err());
    let mut out9 = FrameDerivativesData::new(&other);
    assert!(frame_acceleration_derivatives(&m, &mut d, &mut out9, &x, &x, &x, ee).is_err());
    assert!(
        frame_acceleration_derivatives(&m, &mut d, &mut out, &x, &x, &x, FrameId(10_000)).is_err()
    );
    assert!(frame_acceleration_derivatives(&m, &mut d, &mut out, &x, &x, &x, ee).is_ok());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn random_trees_frame_derivatives_equal_dual_numbers(
        (m, q, v) in arb_model_state(10), seed in 0u64..1000
    ) {
        let mut rng = SplitMix::new(seed);
        let a: Vec<f64> = (0..m.nv()).map(|_| rng.uniform(-5.0, 5.0)).collect();
        let r = check_all(&m, &q, &v, &a);
        prop_assert!(r.is_ok(), "{:?}", r);
    }
}
