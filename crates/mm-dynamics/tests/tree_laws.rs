//! Laws of the tree dynamics algorithms, checked one against another, against finite
//! differences, physics and the thesis' closed-form planar model.
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_core::{Dynamics, MmError};
use mm_dynamics::*;
use mm_kinematics::tree::{frame_jacobian, Data, Model};
use mm_kinematics::{PlanarInertials, PlanarModel};
use nalgebra::{DMatrix, DVector, Vector3};

fn states(model: &Model, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.nv();
    (
        vec_seeded(seed, model.nq(), -3.0, 3.0),
        vec_seeded(seed + 1, n, -2.0, 2.0),
        vec_seeded(seed + 2, n, -2.0, 2.0),
    )
}

fn scale(x: &DMatrix<f64>) -> f64 {
    1.0 + x.amax()
}

#[test]
fn crba_columns_equal_rnea_on_unit_accelerations() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        let n = model.nv();
        for seed in 0..5 {
            let (q, _, _) = states(&model, 10 * seed);
            let zero = vec![0.0; n];
            let g = rnea(&model, &mut d, &q, &zero, &zero).unwrap().clone();
            let m = crba(&model, &mut d, &q).unwrap().clone();
            let mut worst = 0.0_f64;
            for k in 0..n {
                let mut e = zero.clone();
                e[k] = 1.0;
                let col = rnea(&model, &mut d, &q, &zero, &e).unwrap() - &g;
                worst = worst.max((col - m.column(k)).amax());
            }
            assert!(worst < 1e-11 * scale(&m), "{name}: {worst:e}");
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        for seed in 0..5 {
            let (q, _, _) = states(&model, 7 * seed + 3);
            let m = crba(&model, &mut d, &q).unwrap().clone();
            assert_eq!(max_diff(&m, &m.transpose()), 0.0, "{name}");
            assert!(m.symmetric_eigen().eigenvalues.min() > 0.0, "{name}");
        }
    }
}

#[test]
fn aba_inverts_rnea() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        for seed in 0..5 {
            let (q, v, a) = states(&model, 11 * seed);
            let tau = rnea(&model, &mut d, &q, &v, &a).unwrap().clone();
            let back = aba(&model, &mut d, &q, &v, tau.as_slice()).unwrap().clone();
            let err = max_diff_v(&back, &DVector::from_vec(a.clone()));
            assert!(err < 1e-9, "{name}: {err:e}");
        }
    }
}

#[test]
fn crba_ltdl_forward_dynamics_equals_aba() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        for seed in 0..5 {
            let (q, v, tau) = states(&model, 13 * seed);
            let tau: Vec<f64> = tau.iter().map(|t| 20.0 * t).collect();
            let a1 = aba(&model, &mut d, &q, &v, &tau).unwrap().clone();
            let a2 = forward_dynamics_crba(&model, &mut d, &q, &v, &tau)
                .unwrap()
                .clone();
            let err = max_diff_v(&a1, &a2);
            assert!(err < 1e-9 * (1.0 + a1.amax()), "{name}: {err:e}");
        }
    }
}

#[test]
fn mdot_minus_two_coriolis_is_skew() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        for seed in 0..5 {
            let (q, v, _) = states(&model, 17 * seed);
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q + h * v).collect();
            let qm: Vec<f64> = q.iter().zip(&v).map(|(q, v)| q - h * v).collect();
            let mp = crba(&model, &mut d, &qp).unwrap().clone();
            let mm = crba(&model, &mut d, &qm).unwrap().clone();
            let mdot = (mp - mm) / (2.0 * h);
            let c = coriolis_matrix(&model, &mut d, &q, &v).unwrap().clone();
            let n = &mdot - 2.0 * &c;
            let asym = (&n + n.transpose()).amax();
            assert!(asym < 1e-6 * scale(&mdot), "{name}: {asym:e}");
        }
    }
}

#[test]
fn coriolis_matrix_times_v_equals_rnea_minus_gravity() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        let n = model.nv();
        for seed in 0..5 {
            let (q, v, _) = states(&model, 19 * seed);
            let zero = vec![0.0; n];
            let full = rnea(&model, &mut d, &q, &v, &zero).unwrap().clone();
            let g = gravity(&model, &mut d, &q).unwrap().clone();
            let cv = coriolis_vector(&model, &mut d, &q, &v).unwrap().clone();
            let cm = coriolis_matrix(&model, &mut d, &q, &v).unwrap().clone();
            let e1 = max_diff_v(&(&full - &g), &cv);
            let e2 = max_diff_v(&(&cm * DVector::from_vec(v.clone())), &cv);
            assert!(e1 < 1e-10 * (1.0 + cv.amax()), "{name}: {e1:e}");
            assert!(e2 < 1e-10 * (1.0 + cv.amax()), "{name}: {e2:e}");
        }
    }
}

#[test]
fn gravity_equals_rnea_at_rest_and_gradient_of_potential_energy() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        if name == "planar3" {
            d.set_gravity(Vector3::new(0.0, -9.81, 0.0)).unwrap();
        }
        let n = model.nv();
        for seed in 0..5 {
            let (q, _, _) = states(&model, 23 * seed);
            let zero = vec![0.0; n];
            let at_rest = rnea(&model, &mut d, &q, &zero, &zero).unwrap().clone();
            let g = gravity(&model, &mut d, &q).unwrap().clone();
            assert!(
                max_diff_v(&at_rest, &g) < 1e-12 * (1.0 + g.amax()),
                "{name}"
            );
            let h = 1e-6;
            for k in 0..n {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += h;
                qm[k] -= h;
                let fd = (potential_energy(&model, &mut d, &qp).unwrap()
                    - potential_energy(&model, &mut d, &qm).unwrap())
                    / (2.0 * h);
                assert!(
                    (fd - g[k]).abs() < 1e-6 * (1.0 + g.amax()),
                    "{name} k={k}: {fd} vs {}",
                    g[k]
                );
            }
        }
    }
}

#[test]
fn kinetic_energy_equals_half_v_m_v() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        let (q, v, _) = states(&model, 29);
        let m = crba(&model, &mut d, &q).unwrap().clone();
        let v = DVector::from_vec(v);
        let t = kinetic_energy(&model, &mut d, &q, v.as_slice()).unwrap();
        let t_ref = 0.5 * v.dot(&(&m * &v));
        assert!(
            (t - t_ref).abs() < 1e-12 * (1.0 + t_ref),
            "{name}: {t} vs {t_ref}"
        );
    }
}

fn planar_pair() -> (PlanarDynamics, TreeDynamics) {
    let closed = PlanarDynamics::default();
    let urdf = planar3_urdf(closed.model().l1(), closed.inertials());
    let model = Model::from_urdf_str(&urdf, "planar3.urdf").unwrap();
    let tree = TreeDynamics::new(model, Vector3::new(0.0, -closed.g(), 0.0))
        .unwrap()
        .with_permutation(&[1, 2, 0])
        .unwrap();
    (closed, tree)
}

/// The shipped `models/planar3.urdf` of mm-kinematics (same robot, its own file).
const SHIPPED_PLANAR3: &str = include_str!("../../mm-kinematics/models/planar3.urdf");

#[test]
fn shipped_planar3_urdf_reproduces_planar_closed_form() {
    let closed = PlanarDynamics::default();
    let model = Model::from_urdf_str(SHIPPED_PLANAR3, "planar3.urdf").unwrap();
    let mut tree = TreeDynamics::new(model, Vector3::new(0.0, -closed.g(), 0.0))
        .unwrap()
        .with_permutation(&[1, 2, 0])
        .unwrap();
    check_planar_pair(closed, &mut tree, "shipped planar3.urdf");
}

#[test]
fn tree_reproduces_planar_closed_form() {
    let (closed, mut tree) = planar_pair();
    check_planar_pair(closed, &mut tree, "test planar3 URDF");
}

fn check_planar_pair(mut closed: PlanarDynamics, tree: &mut TreeDynamics, what: &str) {
    let (mut m1, mut m2) = (DMatrix::zeros(3, 3), DMatrix::zeros(3, 3));
    let (mut c1, mut c2, mut g1, mut g2) = (
        DVector::zeros(3),
        DVector::zeros(3),
        DVector::zeros(3),
        DVector::zeros(3),
    );
    let mut worst = [0.0_f64; 4];
    for seed in 0..200 {
        let q = vec_seeded(seed, 3, -3.2, 3.2);
        let v = vec_seeded(seed + 1000, 3, -2.0, 2.0);
        closed.mass_matrix(&q, &mut m1).unwrap();
        tree.mass_matrix(&q, &mut m2).unwrap();
        closed.coriolis(&q, &v, &mut c1).unwrap();
        tree.coriolis(&q, &v, &mut c2).unwrap();
        closed.gravity(&q, &mut g1).unwrap();
        tree.gravity(&q, &mut g2).unwrap();
        worst[0] = worst[0].max(max_diff(&m1, &m2));
        worst[1] = worst[1].max(max_diff_v(&c1, &c2));
        worst[2] = worst[2].max(max_diff_v(&g1, &g2));
        // The Coriolis matrices need not be equal (C is not unique), but both factor C v.
        let qv = Vector3::new(q[0], q[1], q[2]);
        let vv = Vector3::new(v[0], v[1], v[2]);
        let cm = closed.coriolis_matrix3(&qv, &vv) * vv;
        worst[3] = worst[3].max((cm - Vector3::new(c2[0], c2[1], c2[2])).amax());
    }
    eprintln!(
        "{what}: planar tree vs closed form max |diff|: M {:e}, Cv {:e}, G {:e}, C(q,v)v {:e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst[0] <= 1e-12, "M {:e}", worst[0]);
    assert!(worst[1] <= 1e-12, "C {:e}", worst[1]);
    assert!(worst[2] <= 1e-12, "G {:e}", worst[2]);
    assert!(worst[3] <= 1e-12, "C matrix {:e}", worst[3]);
}

#[test]
fn tree_forward_dynamics_matches_planar_closed_form() {
    let (closed, mut tree) = planar_pair();
    let q = [0.4, -1.0, 0.7];
    let v = [0.3, 0.8, -0.2];
    let tau = [30.0, -10.0, 5.0];
    let a_ref = closed
        .forward_dynamics3(&Vector3::from(q), &Vector3::from(v), &Vector3::from(tau))
        .unwrap();
    let mut a = DVector::zeros(3);
    tree.forward_dynamics_aba(&q, &v, &tau, &mut a).unwrap();
    assert!((a - DVector::from_column_slice(a_ref.as_slice())).amax() < 1e-11);
    let mut back = DVector::zeros(3);
    tree.inverse_dynamics(&q, &v, a_ref.as_slice(), &mut back)
        .unwrap();
    assert!((back - DVector::from_column_slice(&tau)).amax() < 1e-10);
}

fn energy(model: &Model, d: &mut DynamicsData, q: &[f64], v: &[f64]) -> f64 {
    kinetic_energy(model, d, q, v).unwrap() + potential_energy(model, d, q).unwrap()
}

/// RK4 of the free plant (τ = 0); returns the max relative drift of T + V.
fn rk4_energy_drift(model: &Model, d: &mut DynamicsData, steps: usize, dt: f64) -> f64 {
    let n = model.nv();
    let mut q = vec_seeded(5, n, -1.5, 1.5);
    let mut v = vec_seeded(6, n, -1.0, 1.0);
    let tau = vec![0.0; n];
    let e0 = energy(model, d, &q, &v);
    let mut worst = 0.0_f64;
    let f = |d: &mut DynamicsData, q: &[f64], v: &[f64]| aba(model, d, q, v, &tau).unwrap().clone();
    for _ in 0..steps {
        let k1v = f(d, &q, &v);
        let k1q = DVector::from_column_slice(&v);
        let q2: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * dt * k1q[i]).collect();
        let v2: Vec<f64> = (0..n).map(|i| v[i] + 0.5 * dt * k1v[i]).collect();
        let k2v = f(d, &q2, &v2);
        let k2q = DVector::from_column_slice(&v2);
        let q3: Vec<f64> = (0..n).map(|i| q[i] + 0.5 * dt * k2q[i]).collect();
        let v3: Vec<f64> = (0..n).map(|i| v[i] + 0.5 * dt * k2v[i]).collect();
        let k3v = f(d, &q3, &v3);
        let k3q = DVector::from_column_slice(&v3);
        let q4: Vec<f64> = (0..n).map(|i| q[i] + dt * k3q[i]).collect();
        let v4: Vec<f64> = (0..n).map(|i| v[i] + dt * k3v[i]).collect();
        let k4v = f(d, &q4, &v4);
        let k4q = DVector::from_column_slice(&v4);
        for i in 0..n {
            q[i] += dt / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
            v[i] += dt / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
        }
        let e = energy(model, d, &q, &v);
        worst = worst.max((e - e0).abs() / e0.abs().max(1e-9));
    }
    worst
}

#[test]
fn energy_is_conserved_in_free_motion_without_gravity() {
    for (name, model) in models() {
        let mut d = DynamicsData::with_gravity(&model, Vector3::zeros()).unwrap();
        // 10 s at 1 ms.
        let drift = rk4_energy_drift(&model, &mut d, 10_000, 1e-3);
        eprintln!("{name}: RK4 10 s, dt 1 ms, g = 0: max relative energy drift {drift:e}");
        assert!(drift < 1e-9, "{name}: {drift:e}");
    }
}

#[test]
fn power_balance_energy_rate_equals_v_dot_tau() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        if name == "planar3" {
            d.set_gravity(Vector3::new(0.0, -9.81, 0.0)).unwrap();
        }
        let (q, v, tau) = states(&model, 31);
        let a = aba(&model, &mut d, &q, &v, &tau).unwrap().clone();
        let h = 1e-6;
        let qp: Vec<f64> = (0..q.len()).map(|i| q[i] + h * v[i]).collect();
        let vp: Vec<f64> = (0..q.len()).map(|i| v[i] + h * a[i]).collect();
        let qm: Vec<f64> = (0..q.len()).map(|i| q[i] - h * v[i]).collect();
        let vm: Vec<f64> = (0..q.len()).map(|i| v[i] - h * a[i]).collect();
        let de = (energy(&model, &mut d, &qp, &vp) - energy(&model, &mut d, &qm, &vm)) / (2.0 * h);
        let p: f64 = v.iter().zip(&tau).map(|(v, t)| v * t).sum();
        assert!(
            (de - p).abs() < 1e-5 * (1.0 + p.abs()),
            "{name}: {de} vs {p}"
        );
    }
}

#[test]
fn wrench_on_environment_adds_jacobian_transpose_force() {
    for (name, model) in models() {
        let mut d = DynamicsData::new(&model);
        let mut kd = Data::new(&model);
        let frame = model.frames().len() - 1;
        let frame = mm_kinematics::tree::FrameId(frame);
        let (q, v, a) = states(&model, 37);
        let w = FrameWrench {
            frame,
            force_W: Vector3::new(3.0, -4.0, 5.0),
            torque_W: Vector3::new(0.5, 0.2, -0.7),
        };
        let tau0 = rnea(&model, &mut d, &q, &v, &a).unwrap().clone();
        let tau_w = rnea_with_wrenches(&model, &mut d, &q, &v, &a, &[w])
            .unwrap()
            .clone();
        let J = frame_jacobian(&model, &mut kd, &q, frame).unwrap().clone();
        let wr = DVector::from_vec(vec![3.0, -4.0, 5.0, 0.5, 0.2, -0.7]);
        let expect = &tau0 + J.transpose() * wr;
        assert!(max_diff_v(&tau_w, &expect) < 1e-11, "{name}");
        // The plant with the same contact wrench recovers a.
        let back = aba_with_wrenches(&model, &mut d, &q, &v, tau_w.as_slice(), &[w])
            .unwrap()
            .clone();
        assert!(max_diff_v(&back, &DVector::from_vec(a)) < 1e-9, "{name}");
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let model = mm_kinematics::robots::ur10();
    let mut d = DynamicsData::new(&model);
    let z = [0.0; 6];
    assert!(matches!(
        rnea(&model, &mut d, &z[..5], &z, &z),
        Err(MmError::DimensionMismatch { what: "q", .. })
    ));
    let mut nan = z;
    nan[2] = f64::NAN;
    assert!(matches!(
        rnea(&model, &mut d, &z, &nan, &z),
        Err(MmError::NonFinite {
            what: "v",
            index: 2
        })
    ));
    assert!(matches!(
        aba(&model, &mut d, &z, &z, &nan),
        Err(MmError::NonFinite { what: "tau", .. })
    ));
    assert!(crba(&model, &mut d, &[f64::INFINITY; 6]).is_err());
    assert!(coriolis_matrix(&model, &mut d, &z, &z[..3]).is_err());
    assert!(forward_dynamics_crba(&model, &mut d, &z, &z, &z[..1]).is_err());
    assert!(potential_energy(&model, &mut d, &nan).is_err());
    // data of another model
    let other = mm_kinematics::robots::ridgeback_ur10();
    let mut d9 = DynamicsData::new(&other);
    assert!(matches!(
        gravity(&model, &mut d9, &z),
        Err(MmError::DimensionMismatch { .. })
    ));
    // wrench on a frame that does not exist, NaN wrench
    let bad = FrameWrench::force(mm_kinematics::tree::FrameId(999), Vector3::x());
    assert!(rnea_with_wrenches(&model, &mut d, &z, &z, &z, &[bad]).is_err());
    let nanw = FrameWrench::force(
        mm_kinematics::tree::FrameId(1),
        Vector3::new(f64::NAN, 0.0, 0.0),
    );
    assert!(rnea_with_wrenches(&model, &mut d, &z, &z, &z, &[nanw]).is_err());
    assert!(d.set_gravity(Vector3::new(0.0, f64::NAN, 0.0)).is_err());
    assert_eq!(d.gravity_w(), &DEFAULT_GRAVITY_W);
    // TreeDynamics: bad permutation, wrong output sizes
    let td = TreeDynamics::new(model.clone(), DEFAULT_GRAVITY_W).unwrap();
    assert!(td.clone().with_permutation(&[0, 1, 2, 3, 4, 4]).is_err());
    assert!(td.clone().with_permutation(&[0, 1]).is_err());
    let mut td = td;
    let mut m = DMatrix::zeros(5, 6);
    assert!(td.mass_matrix(&z, &mut m).is_err());
}

#[test]
fn joint_without_inertia_is_reported_singular_not_nan() {
    // A massless leaf link on a revolute joint: M has a zero row/column.
    let urdf = r#"<robot name="r">
      <link name="a"/>
      <link name="b"><inertial><mass value="2"/><origin xyz="0.1 0 0"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="c"/>
      <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="0.5 0 0"/><axis xyz="0 1 0"/></joint>
    </robot>"#;
    let model = Model::from_urdf_str(urdf, "r.urdf").unwrap();
    let mut d = DynamicsData::new(&model);
    let z = [0.0; 2];
    assert!(matches!(
        aba(&model, &mut d, &z, &z, &z),
        Err(MmError::Singular { .. })
    ));
    assert!(matches!(
        forward_dynamics_crba(&model, &mut d, &z, &z, &z),
        Err(MmError::Singular { .. })
    ));
}

#[test]
fn planar_tree_dynamics_is_usable_as_trait_object_in_thesis_order() {
    let (_, tree) = planar_pair();
    let mut boxed: Box<dyn Dynamics> = Box::new(tree);
    assert_eq!(boxed.nv(), 3);
    let mut g = DVector::zeros(3);
    boxed.gravity(&[0.0, 0.0, 5.0], &mut g).unwrap();
    // Arm horizontal: gravity torques on q1, q2; none on the base (x_b, last).
    let p = PlanarInertials::default();
    let l1 = PlanarModel::default().l1();
    let g1 = 9.81 * (p.m1 * p.c1 + p.m2 * (l1 + p.c2));
    assert!((g[0] - g1).abs() < 1e-12 && g[2].abs() < 1e-12, "{g}");
}

#[test]
fn permutation_reorders_mass_matrix_coriolis_gravity_and_dynamics() {
    // Ridgeback + UR10 stored base-first [x_b, y_b, θ, arm…], used arm-first [arm…, x_b, y_b, θ].
    let model = mm_kinematics::robots::ridgeback_ur10();
    let n = model.nv();
    let perm: Vec<usize> = (3..n).chain(0..3).collect();
    let mut plain = TreeDynamics::new(model.clone(), DEFAULT_GRAVITY_W).unwrap();
    let mut thesis = TreeDynamics::new(model, DEFAULT_GRAVITY_W)
        .unwrap()
        .with_permutation(&perm)
        .unwrap();
    let q_user = vec_seeded(3, n, -2.0, 2.0);
    let v_user = vec_seeded(4, n, -1.0, 1.0);
    let mut q_tree = vec![0.0; n];
    let mut v_tree = vec![0.0; n];
    for k in 0..n {
        q_tree[perm[k]] = q_user[k];
        v_tree[perm[k]] = v_user[k];
    }
    let (mut mt, mut mu) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    plain.mass_matrix(&q_tree, &mut mt).unwrap();
    thesis.mass_matrix(&q_user, &mut mu).unwrap();
    let (mut ct, mut cu, mut gt, mut gu) = (
        DVector::zeros(n),
        DVector::zeros(n),
        DVector::zeros(n),
        DVector::zeros(n),
    );
    plain.coriolis(&q_tree, &v_tree, &mut ct).unwrap();
    thesis.coriolis(&q_user, &v_user, &mut cu).unwrap();
    plain.gravity(&q_tree, &mut gt).unwrap();
    thesis.gravity(&q_user, &mut gu).unwrap();
    for r in 0..n {
        assert_eq!(cu[r], ct[perm[r]]);
        assert_eq!(gu[r], gt[perm[r]]);
        for c in 0..n {
            assert_eq!(mu[(r, c)], mt[(perm[r], perm[c])]);
        }
    }
    // Base x (user index n − 3) carries the whole mass.
    assert!(
        (mu[(n - 3, n - 3)] - thesis.model().total_mass() + thesis.model().root_inertia().mass)
            .abs()
            < 1e-9
    );
    let mut qdd = DVector::zeros(n);
    let tau = vec_seeded(5, n, -10.0, 10.0);
    thesis
        .forward_dynamics_aba(&q_user, &v_user, &tau, &mut qdd)
        .unwrap();
    let mut back = DVector::zeros(n);
    thesis
        .inverse_dynamics(&q_user, &v_user, qdd.as_slice(), &mut back)
        .unwrap();
    assert!(max_diff_v(&back, &DVector::from_vec(tau)) < 1e-9);
}

/// M does not depend on the position of a mobile base (prismatic x/y joints at the root):
/// at 1000 m from the world origin it equals M at the origin, and the RNEA columns, to
/// rounding, i.e. the world-aligned CRBA loses no digits far from the origin.
#[test]
fn mass_matrix_is_invariant_to_base_translation_far_from_origin() {
    let ridgeback = mm_kinematics::robots::ridgeback_ur10();
    let names: Vec<&str> = ridgeback.joint_names().collect();
    assert_eq!(
        &names[..2],
        &["base_x_joint", "base_y_joint"],
        "coordinate order"
    );
    let planar = common::models().pop().unwrap().1;
    for (model, moved) in [(ridgeback, &[0usize, 1][..]), (planar, &[0usize][..])] {
        let n = model.nv();
        let mut d = DynamicsData::new(&model);
        for seed in 0..4 {
            let (mut q, _, _) = states(&model, 31 * seed + 5);
            for &k in moved {
                q[k] = 0.0;
            }
            let m0 = crba(&model, &mut d, &q).unwrap().clone();
            for (k, &c) in moved.iter().zip(&[1000.0, -1000.0]) {
                q[*k] = c;
            }
            let m = crba(&model, &mut d, &q).unwrap().clone();
            let err = max_diff(&m, &m0) / m0.amax();
            assert!(
                err < 1e-13,
                "{}: M(x = 1000) − M(x = 0): {err:e}",
                model.name()
            );
            let zero = vec![0.0; n];
            let g = rnea(&model, &mut d, &q, &zero, &zero).unwrap().clone();
            for k in 0..n {
                let mut e = zero.clone();
                e[k] = 1.0;
                let col = rnea(&model, &mut d, &q, &zero, &e).unwrap() - &g;
                let err = (col - m.column(k)).amax() / m.amax();
                assert!(err < 1e-9, "{}: column {k}: {err:e}", model.name());
            }
        }
    }
}

#[test]
fn nonlinear_effects_equal_coriolis_plus_gravity_in_user_order() {
    use mm_core::Dynamics;
    let model = mm_kinematics::robots::ridgeback_ur10();
    let perm = [3, 4, 5, 6, 7, 8, 0, 1, 2];
    let mut d = mm_dynamics::TreeDynamics::new(model, nalgebra::Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_permutation(&perm)
        .unwrap();
    let q = [0.1, -0.9, 1.2, -0.4, 0.6, 0.2, 0.5, -0.3, 0.8];
    let v = [0.3, -0.2, 0.5, 0.1, -0.4, 0.7, 0.2, 0.1, -0.6];
    let (mut c, mut g) = (nalgebra::DVector::zeros(9), nalgebra::DVector::zeros(9));
    d.coriolis(&q, &v, &mut c).unwrap();
    d.gravity(&q, &mut g).unwrap();
    let (mut n, mut scratch) = (nalgebra::DVector::zeros(9), nalgebra::DVector::zeros(9));
    d.nonlinear_effects(&q, &v, &mut n, &mut scratch).unwrap();
    let expect = &c + &g;
    assert!((n - &expect).amax() <= 1e-10 * expect.amax().max(1.0));
}
