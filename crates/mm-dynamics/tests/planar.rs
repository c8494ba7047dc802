//! Laws of the closed-form planar model (thesis Eq. 3.7-3.11, errata fixed).
#![allow(non_snake_case)]

use mm_core::{Dynamics, MmError};
use mm_dynamics::PlanarDynamics;
use mm_kinematics::{PlanarInertials, PlanarModel};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;

fn model() -> PlanarDynamics {
    PlanarDynamics::default()
}

fn v3(x: &[f64]) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

/// Kinetic energy from the COM velocities of Eq. (3.10), with the corrected ẏ_m2.
fn kinetic_energy_from_com_velocities(
    m: &PlanarDynamics,
    q: &Vector3<f64>,
    qd: &Vector3<f64>,
) -> f64 {
    let (s1, c1, s12, c12) = (
        q[0].sin(),
        q[0].cos(),
        (q[0] + q[1]).sin(),
        (q[0] + q[1]).cos(),
    );
    let (p, l1) = (m.inertials(), m.model().l1());
    let (w1, w2, xb) = (qd[0], qd[1], qd[2]);
    let x1 = xb - p.c1 * s1 * w1;
    let y1 = p.c1 * c1 * w1;
    let x2 = xb - l1 * s1 * w1 - p.c2 * s12 * (w1 + w2);
    let y2 = l1 * c1 * w1 + p.c2 * c12 * (w1 + w2);
    0.5 * p.m0 * xb * xb
        + 0.5 * p.m1 * (x1 * x1 + y1 * y1)
        + 0.5 * p.i1 * w1 * w1
        + 0.5 * p.m2 * (x2 * x2 + y2 * y2)
        + 0.5 * p.i2 * (w1 + w2) * (w1 + w2)
}

/// Central difference of M along the direction `qd`: Ṁ = dM/dt for q̇ = qd.
fn mdot_fd(m: &PlanarDynamics, q: &Vector3<f64>, qd: &Vector3<f64>) -> Matrix3<f64> {
    let h = 1e-6;
    (m.mass_matrix3(&(q + qd * h)) - m.mass_matrix3(&(q - qd * h))) / (2.0 * h)
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite(q in mm_core::testing::strategies::configuration(3)) {
        let m = model().mass_matrix3(&v3(&q));
        prop_assert!((m - m.transpose()).amax() == 0.0);
        let eig = m.symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {eig}");
    }

    #[test]
    fn mass_matrix_reproduces_kinetic_energy_of_com_velocities(
        q in mm_core::testing::strategies::configuration(3),
        qd in mm_core::testing::strategies::velocity(3),
    ) {
        let m = model();
        let (q, qd) = (v3(&q), v3(&qd));
        let t = m.kinetic_energy3(&q, &qd);
        let t_ref = kinetic_energy_from_com_velocities(&m, &q, &qd);
        prop_assert!((t - t_ref).abs() <= 1e-12 * (1.0 + t_ref.abs()), "{t} vs {t_ref}");
    }

    #[test]
    fn coriolis_matrix_times_velocity_equals_coriolis_vector(
        q in mm_core::testing::strategies::configuration(3),
        qd in mm_core::testing::strategies::velocity(3),
    ) {
        let m = model();
        let (q, qd) = (v3(&q), v3(&qd));
        let cv = m.coriolis3(&q, &qd);
        let cm = m.coriolis_matrix3(&q, &qd) * qd;
        prop_assert!((cv - cm).amax() < 1e-11, "{cv} vs {cm}");
    }

    #[test]
    fn mdot_minus_two_coriolis_is_skew(
        q in mm_core::testing::strategies::configuration(3),
        qd in mm_core::testing::strategies::velocity(3),
    ) {
        let m = model();
        let (q, qd) = (v3(&q), v3(&qd));
        let n = mdot_fd(&m, &q, &qd) - 2.0 * m.coriolis_matrix3(&q, &qd);
        prop_assert!((n + n.transpose()).amax() < 1e-7, "{n}");
    }

    #[test]
    fn coriolis_vector_follows_from_lagrange_equations(
        q in mm_core::testing::strategies::configuration(3),
        qd in mm_core::testing::strategies::velocity(3),
    ) {
        // C q̇ = Ṁ q̇ − ∂T/∂q, with T from the COM velocities (independent of M).
        let m = model();
        let (q, qd) = (v3(&q), v3(&qd));
        let h = 1e-6;
        let mut dT_dq = Vector3::zeros();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            dT_dq[k] = (kinetic_energy_from_com_velocities(&m, &(q + e), &qd)
                - kinetic_energy_from_com_velocities(&m, &(q - e), &qd)) / (2.0 * h);
        }
        let c_ref = mdot_fd(&m, &q, &qd) * qd - dT_dq;
        let c = m.coriolis3(&q, &qd);
        prop_assert!((c - c_ref).amax() < 1e-6 * (1.0 + c.amax()), "{c} vs {c_ref}");
    }

    #[test]
    fn gravity_is_gradient_of_potential_energy(q in mm_core::testing::strategies::configuration(3)) {
        let m = model();
        let q = v3(&q);
        let h = 1e-6;
        let g = m.gravity3(&q);
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = h;
            let fd = (m.potential_energy3(&(q + e)) - m.potential_energy3(&(q - e))) / (2.0 * h);
            prop_assert!((g[k] - fd).abs() < 1e-6, "k={k}: {} vs {fd}", g[k]);
        }
    }

    #[test]
    fn forward_dynamics_inverts_inverse_dynamics(
        q in mm_core::testing::strategies::configuration(3),
        qd in mm_core::testing::strategies::velocity(3),
        qdd in mm_core::testing::strategies::velocity(3),
    ) {
        let m = model();
        let (q, qd, qdd) = (v3(&q), v3(&qd), v3(&qdd));
        let tau = m.inverse_dynamics3(&q, &qd, &qdd);
        let back = m.forward_dynamics3(&q, &qd, &tau).unwrap();
        prop_assert!((back - qdd).amax() < 1e-10, "{back} vs {qdd}");
    }
}

fn rk4_step(m: &PlanarDynamics, x: &mut [Vector3<f64>; 2], tau: &Vector3<f64>, dt: f64) {
    let f = |q: &Vector3<f64>, v: &Vector3<f64>| (*v, m.forward_dynamics3(q, v, tau).unwrap());
    let (q, v) = (x[0], x[1]);
    let k1 = f(&q, &v);
    let k2 = f(&(q + k1.0 * (dt / 2.0)), &(v + k1.1 * (dt / 2.0)));
    let k3 = f(&(q + k2.0 * (dt / 2.0)), &(v + k2.1 * (dt / 2.0)));
    let k4 = f(&(q + k3.0 * dt), &(v + k3.1 * dt));
    x[0] = q + (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0) * (dt / 6.0);
    x[1] = v + (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1) * (dt / 6.0);
}

#[test]
fn total_energy_is_conserved_in_free_motion_with_gravity() {
    // τ = 0: E = T + V is a constant of motion. RK4, dt = 1 ms, 10 s.
    let m = model();
    let mut x = [Vector3::new(0.3, -0.8, 0.0), Vector3::new(1.0, -0.5, 0.2)];
    let e0 = m.kinetic_energy3(&x[0], &x[1]) + m.potential_energy3(&x[0]);
    let mut max_rel = 0.0_f64;
    for _ in 0..10_000 {
        rk4_step(&m, &mut x, &Vector3::zeros(), 1e-3);
        let e = m.kinetic_energy3(&x[0], &x[1]) + m.potential_energy3(&x[0]);
        max_rel = max_rel.max((e - e0).abs() / e0.abs().max(1.0));
    }
    eprintln!("planar RK4 10 s, dt 1 ms: max relative energy drift {max_rel:e}");
    assert!(max_rel < 1e-8, "relative energy drift {max_rel:e}");
}

#[test]
fn power_balance_energy_rate_equals_velocity_times_torque() {
    let m = model();
    let (q, qd, tau) = (
        Vector3::new(0.4, 1.1, -0.3),
        Vector3::new(-0.7, 0.9, 0.5),
        Vector3::new(20.0, -5.0, 3.0),
    );
    let qdd = m.forward_dynamics3(&q, &qd, &tau).unwrap();
    let energy =
        |q: &Vector3<f64>, qd: &Vector3<f64>| m.kinetic_energy3(q, qd) + m.potential_energy3(q);
    let h = 1e-6;
    let de = (energy(&(q + qd * h), &(qd + qdd * h)) - energy(&(q - qd * h), &(qd - qdd * h)))
        / (2.0 * h);
    assert!((de - qd.dot(&tau)).abs() < 1e-6, "{de} vs {}", qd.dot(&tau));
}

#[test]
fn trait_outputs_equal_static_methods() {
    let mut m = model();
    let q = [0.2, -0.4, 1.0];
    let v = [0.5, 0.1, -0.3];
    let mut mm = DMatrix::zeros(3, 3);
    let mut c = DVector::zeros(3);
    let mut g = DVector::zeros(3);
    m.mass_matrix(&q, &mut mm).unwrap();
    m.coriolis(&q, &v, &mut c).unwrap();
    m.gravity(&q, &mut g).unwrap();
    assert_eq!(
        mm,
        DMatrix::from_column_slice(3, 3, m.mass_matrix3(&v3(&q)).as_slice())
    );
    assert_eq!(c.as_slice(), m.coriolis3(&v3(&q), &v3(&v)).as_slice());
    assert_eq!(g.as_slice(), m.gravity3(&v3(&q)).as_slice());
    assert_eq!(m.nv(), 3);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut m = model();
    let mut mm = DMatrix::zeros(3, 3);
    let mut c = DVector::zeros(3);
    assert!(matches!(
        m.mass_matrix(&[0.0, 0.0], &mut mm),
        Err(MmError::DimensionMismatch { what: "q", .. })
    ));
    assert!(matches!(
        m.coriolis(&[0.0; 3], &[0.0, f64::NAN, 0.0], &mut c),
        Err(MmError::NonFinite {
            what: "v",
            index: 1
        })
    ));
    let mut wrong = DMatrix::zeros(2, 3);
    assert!(m.mass_matrix(&[0.0; 3], &mut wrong).is_err());
    let mut wrong_g = DVector::zeros(4);
    assert!(m.gravity(&[0.0; 3], &mut wrong_g).is_err());
}

#[test]
fn singular_mass_matrix_is_reported() {
    // Link 2 a point mass on the joint-2 axis (c2 = 0, I2 = 0): nothing resists q̈2, M22 = 0.
    let p = PlanarInertials {
        c2: 0.0,
        i2: 0.0,
        ..Default::default()
    };
    let m = PlanarDynamics::new(PlanarModel::default(), p, 9.81).unwrap();
    let z = Vector3::<f64>::zeros();
    let r = m.forward_dynamics3(&z, &z, &z);
    assert!(matches!(r, Err(MmError::Singular { .. })), "{r:?}");
}
