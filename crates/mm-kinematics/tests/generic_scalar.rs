//! The scalar-generic kinematics: the `f32` instantiation agrees with `f64` to single
//! precision, and forward-mode dual numbers through FK, the frame Jacobian and the
//! planar closed form reproduce the analytical Jacobian (`∂p/∂q`, `Ṙ Rᵀ`) and `J̇ v`
//! (the derivative of `J` along `v`, times `v`) to 1e-12, on the UR10, the 9-DoF
//! Ridgeback + UR10 and random trees (revolute, continuous, prismatic and fixed joints).
#![allow(non_snake_case)]

use mm_kinematics::num_dual::Dual64;
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::arb_model_state;
use mm_kinematics::tree::{fk, frame_jacobian, frame_jdot_v, frame_pose, Data, FrameId, Model};
use mm_kinematics::PlanarModel;
use nalgebra::{DMatrix, Matrix3, Vector6};
use proptest::prelude::*;

/// `q` as duals with derivative parts `dir`.
fn seeded(q: &[f64], dir: &[f64]) -> Vec<Dual64> {
    q.iter()
        .zip(dir)
        .map(|(&x, &d)| Dual64::new(x, d))
        .collect()
}

/// The unit vector `e_k` of length `n`.
fn unit(n: usize, k: usize) -> Vec<f64> {
    (0..n).map(|i| if i == k { 1.0 } else { 0.0 }).collect()
}

/// `‖a − b‖_F / max(‖b‖_F, 1e-300)`: the error relative to the matrix norm.
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

/// The frame Jacobian (6 × nv, [linear; angular] in W) by dual FK: column k holds
/// `∂p_WF/∂q_k` and the axial vector of `(∂R_WF/∂q_k) R_WFᵀ`.
fn dual_fk_jacobian(model: &Model, q: &[f64], frame: FrameId) -> DMatrix<f64> {
    let n = model.nv();
    let mut d = Data::<Dual64>::for_model(model);
    let mut J = DMatrix::zeros(6, n);
    for k in 0..n {
        let qd = seeded(q, &unit(n, k));
        fk(model, &mut d, &qd).unwrap();
        let X = frame_pose(model, &d, frame).unwrap();
        let R = X.rotation.map(|x| x.re);
        let dR = X.rotation.map(|x| x.eps);
        let W: Matrix3<f64> = dR * R.transpose();
        let w = [W[(2, 1)], W[(0, 2)], W[(1, 0)]];
        let p = X.translation.map(|x| x.eps);
        J.set_column(k, &Vector6::new(p.x, p.y, p.z, w[0], w[1], w[2]));
    }
    J
}

/// `J̇(q, v) v` by the dual Jacobian: with `q` seeded along `v`, the derivative parts of
/// `J(q)` are `J̇ = Σ_k ∂J/∂q_k v_k`.
/// Returns `(J̇, J̇ v)`.
fn dual_jdot_v(
    model: &Model,
    q: &[f64],
    v: &[f64],
    frame: FrameId,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut d = Data::<Dual64>::for_model(model);
    let qd = seeded(q, v);
    let J = frame_jacobian(model, &mut d, &qd, frame).unwrap();
    let dJ = J.map(|x| x.eps);
    let a = &dJ * DMatrix::from_column_slice(v.len(), 1, v);
    (dJ, a)
}

/// Every check of this file at one state, on every frame of `model`; the worst relative
/// error.
fn check_all(model: &Model, q: &[f64], v: &[f64]) -> Result<f64, String> {
    let mut d = Data::new(model);
    let mut d32 = Data::<f32>::for_model(model);
    let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
    let v32: Vec<f32> = v.iter().map(|&x| x as f32).collect();
    let mut worst: f64 = 0.0;
    for f in 0..model.frames().len() {
        let frame = FrameId(f);
        let J = frame_jacobian(model, &mut d, q, frame).unwrap().clone();
        let a = frame_jdot_v(model, &mut d, q, v, frame).unwrap();
        let a = DMatrix::from_column_slice(6, 1, a.as_slice());
        // Dual numbers: the exact derivative of the f64 evaluation.
        let e_J = rel(&dual_fk_jacobian(model, q, frame), &J);
        // Relative to the matrix norm, ‖J̇‖_F |v| (≥ ‖J̇ v‖, which can cancel to nearly 0),
        // with the floor 1e-2 |v|² (1 + ‖J‖) where J̇ (nearly) vanishes (a constant J: both
        // sides are then rounding noise of terms of that size).
        let (dJ, dual_a) = dual_jdot_v(model, q, v, frame);
        let vn = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let scale = (dJ.norm() * vn).max(1e-2 * vn * vn * (1.0 + J.norm()));
        let e_a = (dual_a - &a).norm() / if scale > 0.0 { scale } else { 1.0 };
        // f32: the same results to single precision.
        let J32 = frame_jacobian(model, &mut d32, &q32, frame)
            .unwrap()
            .map(f64::from);
        let a32 = frame_jdot_v(model, &mut d32, &q32, &v32, frame).unwrap();
        let a32 = DMatrix::from_iterator(6, 1, a32.iter().map(|&x| f64::from(x)));
        let scale_J = 1.0 + J.norm();
        let scale_a = 1.0 + a.norm() + J.norm() * (1.0 + J.norm());
        let e_J32 = (J32 - &J).norm() / scale_J;
        let e_a32 = (a32 - &a).norm() / scale_a;
        for (name, e, tol) in [
            ("dual FK Jacobian", e_J, 1e-12),
            ("dual J̇v", e_a, 1e-12),
            ("f32 Jacobian", e_J32, 2e-5),
            ("f32 J̇v", e_a32, 2e-5),
        ] {
            if e.is_nan() || e > tol {
                return Err(format!("frame {f}: {name}: error {e:e} > {tol:e}"));
            }
            worst = worst.max(e);
        }
    }
    Ok(worst)
}

fn state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = mm_kinematics::testing::SplitMix::new(seed);
    let q = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let v = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
    (q, v)
}

#[test]
fn dual_fk_gives_the_analytical_jacobian_and_jdot_v_on_the_robots() {
    for m in [ur10(), ridgeback_ur10()] {
        for seed in 0..5 {
            let (q, v) = state(m.nq(), seed);
            check_all(&m, &q, &v).unwrap_or_else(|e| panic!("{} #{seed}: {e}", m.name()));
        }
    }
}

#[test]
fn f32_fk_agrees_with_f64_to_single_precision() {
    let m = ridgeback_ur10();
    let (q, _) = state(m.nq(), 3);
    let q32: Vec<f32> = q.iter().map(|&x| x as f32).collect();
    let mut d = Data::new(&m);
    let mut d32 = Data::<f32>::for_model(&m);
    let X = fk(&m, &mut d, &q).unwrap().to_vec();
    let X32 = fk(&m, &mut d32, &q32).unwrap();
    for (x, y) in X.iter().zip(X32) {
        assert!((y.rotation.map(f64::from) - x.rotation).amax() < 2e-6);
        assert!((y.translation.map(f64::from) - x.translation).amax() < 1e-5);
    }
}

#[test]
fn dual_inputs_are_checked_like_f64_ones() {
    let m = ur10();
    let mut d = Data::<Dual64>::for_model(&m);
    let mut q = vec![Dual64::from(0.1); 6];
    q[3].eps = f64::INFINITY;
    assert!(matches!(
        fk(&m, &mut d, &q),
        Err(mm_kinematics::mm_core::MmError::NonFinite { index: 3, .. })
    ));
    assert!(fk(&m, &mut d, &q[..5]).is_err());
}

#[test]
fn planar_closed_form_dual_derivatives_equal_its_jacobian_and_jdot_v() {
    let m = PlanarModel::new(1.3, 0.8, 0.2, 0.4).unwrap();
    for seed in 0..20 {
        let (q, v) = state(3, seed);
        let (q3, v3): ([f64; 3], [f64; 3]) = (q.try_into().unwrap(), v.try_into().unwrap());
        let J = m.jacobian_xy(&q3).unwrap();
        let a = m.jdot_v_xy(&q3, &v3).unwrap();
        for k in 0..3 {
            let qd: [Dual64; 3] =
                std::array::from_fn(|i| Dual64::new(q3[i], (i == k) as u8 as f64));
            let p = m.fk(&qd).unwrap();
            let col = nalgebra::Vector2::new(p.x.eps, p.y.eps);
            assert!(
                (col - J.column(k)).norm() <= 1e-12 * J.norm(),
                "seed {seed} k {k}"
            );
        }
        let qv: [Dual64; 3] = std::array::from_fn(|i| Dual64::new(q3[i], v3[i]));
        let Jd = m.jacobian_xy(&qv).unwrap().map(|x| x.eps);
        let dual_a = Jd * nalgebra::Vector3::from(v3);
        assert!(
            (dual_a - a).norm() <= 1e-12 * (a.norm() + J.norm()),
            "seed {seed}"
        );
        // f32 agrees to single precision; the manipulability's derivative is ∂|det J|/∂q2.
        let q32 = q3.map(|x| x as f32);
        let p32 = m.fk(&q32).unwrap().map(f64::from);
        assert!((p32 - m.fk(&q3).unwrap()).amax() < 1e-5);
        let w = m.manipulability(Dual64::new(q3[1], 1.0)).unwrap();
        let dw = 1.3 * 0.8 * q3[1].cos() * q3[1].sin().signum();
        assert!((w.eps - dw).abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_trees_dual_jacobian_and_jdot_v_equal_the_analytical_ones(
        (m, q, v) in arb_model_state(10)
    ) {
        let r = check_all(&m, &q, &v);
        prop_assert!(r.is_ok(), "{:?}", r);
    }
}
