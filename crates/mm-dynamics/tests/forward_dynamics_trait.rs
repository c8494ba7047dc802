//! `Dynamics::forward_dynamics`: the overrides of the planar closed form and of the tree
//! (CRBA + `LᵀDL`) against the trait's default (dense M, Cholesky), against ABA, and
//! against inverse dynamics (`M q̈ + C v + G = τ`).
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_core::{Dynamics, DynamicsWorkspace, MmError};
use mm_dynamics::*;
use nalgebra::{DMatrix, DVector, Vector3};

/// Only the required methods, delegated: the trait's provided `nonlinear_effects` and
/// `forward_dynamics` (the default paths) run on a real model.
struct DefaultsOnly<D>(D);

impl<D: Dynamics> Dynamics for DefaultsOnly<D> {
    fn nv(&self) -> usize {
        self.0.nv()
    }
    fn mass_matrix(&mut self, q: &[f64], m: &mut DMatrix<f64>) -> Result<(), MmError> {
        self.0.mass_matrix(q, m)
    }
    fn coriolis(&mut self, q: &[f64], v: &[f64], c: &mut DVector<f64>) -> Result<(), MmError> {
        self.0.coriolis(q, v, c)
    }
    fn gravity(&mut self, q: &[f64], g: &mut DVector<f64>) -> Result<(), MmError> {
        self.0.gravity(q, g)
    }
}

fn ridgeback_thesis_order() -> TreeDynamics {
    let model = mm_kinematics::robots::ridgeback_ur10();
    TreeDynamics::new(model, DEFAULT_GRAVITY_W)
        .unwrap()
        .with_permutation(&[3, 4, 5, 6, 7, 8, 0, 1, 2])
        .unwrap()
}

/// `M q̈ + C v + G − τ`, max abs, from the model's own M and nonlinear effects.
fn residual<D: Dynamics>(d: &mut D, q: &[f64], v: &[f64], tau: &[f64], qdd: &[f64]) -> f64 {
    let n = d.nv();
    let mut m = DMatrix::zeros(n, n);
    let (mut h, mut s) = (DVector::zeros(n), DVector::zeros(n));
    d.mass_matrix(q, &mut m).unwrap();
    d.nonlinear_effects(q, v, &mut h, &mut s).unwrap();
    let r = m * DVector::from_column_slice(qdd) + h - DVector::from_column_slice(tau);
    r.amax()
}

#[test]
fn tree_forward_dynamics_equals_aba_default_path_and_inverts_rnea() {
    let mut d = ridgeback_thesis_order();
    let mut reference = DefaultsOnly(ridgeback_thesis_order());
    let n = d.nv();
    let mut ws = DynamicsWorkspace::new(n);
    for seed in 0..5 {
        let q = vec_seeded(10 * seed, n, -2.0, 2.0);
        let v = vec_seeded(10 * seed + 1, n, -1.5, 1.5);
        let tau = vec_seeded(10 * seed + 2, n, -40.0, 40.0);
        let mut a = vec![0.0; n];
        d.forward_dynamics(&q, &v, &tau, &mut a, &mut ws).unwrap();
        let mut a_default = vec![0.0; n];
        reference
            .forward_dynamics(&q, &v, &tau, &mut a_default, &mut ws)
            .unwrap();
        let mut a_aba = DVector::zeros(n);
        d.forward_dynamics_aba(&q, &v, &tau, &mut a_aba).unwrap();
        let scale = 1.0 + a_aba.amax();
        for k in 0..n {
            assert!(
                (a[k] - a_aba[k]).abs() <= 1e-10 * scale,
                "seed {seed} k {k}"
            );
            assert!(
                (a[k] - a_default[k]).abs() <= 1e-10 * scale,
                "seed {seed} k {k}"
            );
        }
        assert!(residual(&mut d, &q, &v, &tau, &a) <= 1e-9 * (1.0 + tau_max(&tau)));
    }
}

fn tau_max(tau: &[f64]) -> f64 {
    tau.iter().fold(0.0_f64, |m, t| m.max(t.abs()))
}

#[test]
fn planar_forward_dynamics_equals_closed_form_and_default_path() {
    let mut d = PlanarDynamics::default();
    let fresh = PlanarDynamics::default();
    let mut reference = DefaultsOnly(PlanarDynamics::default());
    let mut ws = DynamicsWorkspace::new(3);
    for seed in 0..8 {
        let q = vec_seeded(seed, 3, -3.0, 3.0);
        let v = vec_seeded(seed + 100, 3, -2.0, 2.0);
        let tau = vec_seeded(seed + 200, 3, -50.0, 50.0);
        let mut a = [0.0; 3];
        d.forward_dynamics(&q, &v, &tau, &mut a, &mut ws).unwrap();
        let closed = fresh
            .forward_dynamics3(
                &Vector3::from_column_slice(&q),
                &Vector3::from_column_slice(&v),
                &Vector3::from_column_slice(&tau),
            )
            .unwrap();
        // The same closed form, the trigonometric terms from the cache: bit for bit.
        assert_eq!(a, [closed[0], closed[1], closed[2]], "seed {seed}");
        let mut a_default = [0.0; 3];
        reference
            .forward_dynamics(&q, &v, &tau, &mut a_default, &mut ws)
            .unwrap();
        for k in 0..3 {
            assert!((a[k] - a_default[k]).abs() <= 1e-11 * (1.0 + closed.amax()));
        }
        assert!(residual(&mut d, &q, &v, &tau, &a) <= 1e-10 * (1.0 + tau_max(&tau)));
    }
}

#[test]
fn planar_nonlinear_effects_equal_coriolis_plus_gravity_bit_for_bit() {
    let mut d = PlanarDynamics::default();
    let (q, v) = ([0.4, -1.1, 2.0], [0.7, -0.3, 0.2]);
    let (mut c, mut g) = (DVector::zeros(3), DVector::zeros(3));
    d.coriolis(&q, &v, &mut c).unwrap();
    d.gravity(&q, &mut g).unwrap();
    let (mut h, mut s) = (DVector::zeros(3), DVector::zeros(3));
    d.nonlinear_effects(&q, &v, &mut h, &mut s).unwrap();
    assert_eq!(h, c + g);
}

#[test]
fn forward_dynamics_rejects_bad_sizes_and_non_finite_input() {
    let mut planar = PlanarDynamics::default();
    let mut tree = ridgeback_thesis_order();
    let mut default = DefaultsOnly(PlanarDynamics::default());
    let mut ws3 = DynamicsWorkspace::new(3);
    let z3 = [0.0; 3];
    let mut a3 = [0.0; 3];
    let mut a2 = [0.0; 2];
    let nan = [0.0, f64::NAN, 0.0];
    for d in [&mut planar as &mut dyn Dynamics, &mut default] {
        assert!(matches!(
            d.forward_dynamics(&z3, &z3, &z3, &mut a2, &mut ws3),
            Err(MmError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            d.forward_dynamics(&z3, &z3, &z3[..2], &mut a3, &mut ws3),
            Err(MmError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            d.forward_dynamics(&z3, &z3, &nan, &mut a3, &mut ws3),
            Err(MmError::NonFinite { .. })
        ));
        assert!(matches!(
            d.forward_dynamics(&nan, &z3, &z3, &mut a3, &mut ws3),
            Err(MmError::NonFinite { .. })
        ));
    }
    let mut wrong_ws = DynamicsWorkspace::new(4);
    assert!(matches!(
        default.forward_dynamics(&z3, &z3, &z3, &mut a3, &mut wrong_ws),
        Err(MmError::DimensionMismatch { .. })
    ));
    let z9 = [0.0; 9];
    let mut a9 = [0.0; 9];
    let mut ws9 = DynamicsWorkspace::new(9);
    assert!(tree
        .forward_dynamics(&z9, &z9, &z9[..8], &mut a9, &mut ws9)
        .is_err());
    let mut nan9 = z9;
    nan9[4] = f64::INFINITY;
    assert!(matches!(
        tree.forward_dynamics(&z9, &nan9, &z9, &mut a9, &mut ws9),
        Err(MmError::NonFinite { .. })
    ));
}

#[test]
fn singular_planar_mass_matrix_is_reported_by_every_path() {
    // Link 2 a point mass on the joint-2 axis (c2 = 0, I2 = 0): nothing resists q̈2, M22 = 0.
    let p = mm_kinematics::PlanarInertials {
        c2: 0.0,
        i2: 0.0,
        ..Default::default()
    };
    let d = PlanarDynamics::new(mm_kinematics::PlanarModel::default(), p, 9.81).unwrap();
    let mut ws = DynamicsWorkspace::new(3);
    let mut a = [0.0; 3];
    let z = [0.0; 3];
    let mut closed = d;
    let r = closed.forward_dynamics(&z, &z, &z, &mut a, &mut ws);
    assert!(matches!(r, Err(MmError::Singular { .. })), "{r:?}");
    let r = DefaultsOnly(d).forward_dynamics(&z, &z, &z, &mut a, &mut ws);
    assert!(matches!(r, Err(MmError::Singular { .. })), "{r:?}");
}
