//! Property tests over random URDF trees (depth, branching, axes, masses, fixed and
//! prismatic joints, rotated inertials) from `mm_kinematics::testing::random_urdf`.
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_dynamics::*;
use mm_kinematics::testing::random_urdf;
use mm_kinematics::tree::Model;
use nalgebra::DVector;
use proptest::prelude::*;

/// A random model whose mass matrix is well conditioned enough for inversion tests, with
/// a state; `None` for models with massless leaves (singular M) or no joints.
type Setup = (Model, DynamicsData, Vec<f64>, Vec<f64>, Vec<f64>);

fn setup(seed: u64, links: usize) -> Option<Setup> {
    let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
    let n = model.nv();
    if n == 0 {
        return None;
    }
    let mut d = DynamicsData::new(&model);
    let q = vec_seeded(seed ^ 1, model.nq(), -3.0, 3.0);
    let v = vec_seeded(seed ^ 2, n, -2.0, 2.0);
    let a = vec_seeded(seed ^ 3, n, -2.0, 2.0);
    let m = crba(&model, &mut d, &q).unwrap().clone();
    let eig = m.symmetric_eigen().eigenvalues;
    if eig.min() < 1e-6 * eig.max().max(1.0) {
        return None;
    }
    Some((model, d, q, v, a))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn random_trees_crba_equals_rnea_columns(seed in any::<u64>(), links in 2usize..14) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let n = model.nv();
        let mut d = DynamicsData::new(&model);
        let q = vec_seeded(seed, model.nq(), -3.0, 3.0);
        let zero = vec![0.0; n];
        let g = rnea(&model, &mut d, &q, &zero, &zero).unwrap().clone();
        let m = crba(&model, &mut d, &q).unwrap().clone();
        prop_assert_eq!(max_diff(&m, &m.transpose()), 0.0);
        for k in 0..n {
            let mut e = zero.clone();
            e[k] = 1.0;
            let col = rnea(&model, &mut d, &q, &zero, &e).unwrap() - &g;
            prop_assert!((col - m.column(k)).amax() < 1e-10 * (1.0 + m.amax()));
        }
    }

    #[test]
    fn random_trees_aba_inverts_rnea_and_equals_crba_ltdl(seed in any::<u64>(), links in 2usize..14) {
        if let Some((model, mut d, q, v, a)) = setup(seed, links) {
            let tau = rnea(&model, &mut d, &q, &v, &a).unwrap().clone();
            let a1 = aba(&model, &mut d, &q, &v, tau.as_slice()).unwrap().clone();
            let a2 = forward_dynamics_crba(&model, &mut d, &q, &v, tau.as_slice()).unwrap().clone();
            let a_ref = DVector::from_vec(a);
            prop_assert!(max_diff_v(&a1, &a_ref) < 1e-6, "aba {:e}", max_diff_v(&a1, &a_ref));
            prop_assert!(max_diff_v(&a2, &a_ref) < 1e-6, "crba {:e}", max_diff_v(&a2, &a_ref));
        }
    }

    #[test]
    fn random_trees_mdot_minus_two_coriolis_is_skew(seed in any::<u64>(), links in 2usize..14) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let n = model.nv();
        let mut d = DynamicsData::new(&model);
        let q = vec_seeded(seed, model.nq(), -3.0, 3.0);
        let v = vec_seeded(seed ^ 7, n, -2.0, 2.0);
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q + h * v).collect();
        let qm: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q - h * v).collect();
        let mdot = (crba(&model, &mut d, &qp).unwrap().clone() - crba(&model, &mut d, &qm).unwrap().clone()) / (2.0 * h);
        let c = coriolis_matrix(&model, &mut d, &q, &v).unwrap().clone();
        let nn = &mdot - 2.0 * &c;
        prop_assert!((&nn + nn.transpose()).amax() < 1e-6 * (1.0 + mdot.amax()));
        let cv = coriolis_vector(&model, &mut d, &q, &v).unwrap().clone();
        prop_assert!(max_diff_v(&(&c * DVector::from_vec(v.clone())), &cv) < 1e-9 * (1.0 + cv.amax()));
    }

    #[test]
    fn random_trees_gravity_is_gradient_of_potential(seed in any::<u64>(), links in 2usize..14) {
        let model = Model::from_urdf_str(&random_urdf(seed, links), "random.urdf").unwrap();
        let mut d = DynamicsData::new(&model);
        let q = vec_seeded(seed, model.nq(), -3.0, 3.0);
        let g = gravity(&model, &mut d, &q).unwrap().clone();
        let h = 1e-6;
        for k in 0..model.nv() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fd = (potential_energy(&model, &mut d, &qp).unwrap() - potential_energy(&model, &mut d, &qm).unwrap()) / (2.0 * h);
            prop_assert!((fd - g[k]).abs() < 1e-6 * (1.0 + g.amax()));
        }
    }
}
