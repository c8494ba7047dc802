//! Laws of the velocity- and acceleration-level resolvers on the thesis' planar and
//! spatial models and on the 9-DoF Ridgeback + UR10 tree.
#![allow(non_snake_case)]

use mm_core::{Kinematics, MmError};
use mm_kinematics::{PlanarModel, SpatialModel};
use mm_redundancy::velocity_qp::VelocityQpConfig;
use mm_redundancy::{
    AccelerationResolver, JointRange, Manipulability, Objective, ObjectiveSet, ObstacleClearance,
    ProjectedAcceleration, ProjectedGradient, ReducedGradient, TaskRows, VelocityQp,
    VelocityResolver, WeightedPseudoInverse,
};
use nalgebra::{DMatrix, Vector3, Vector6};
use proptest::prelude::*;

fn task_of(j_we: &DMatrix<f64>, task: &TaskRows, qd: &[f64]) -> Vec<f64> {
    task.rows()
        .iter()
        .map(|&r| (0..qd.len()).map(|c| j_we[(r, c)] * qd[c]).sum())
        .collect()
}

fn jac<K: Kinematics>(k: &mut K, q: &[f64]) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, k.nv());
    k.ee_jacobian(q, &mut j).unwrap();
    j
}

/// A configuration away from the arm's singularities (elbow bent).
fn spatial_q() -> impl Strategy<Value = Vec<f64>> {
    (
        -3.0..3.0f64,
        -1.0..1.0f64,
        prop_oneof![0.3..2.5f64, -2.5..-0.3f64],
        -2.0..2.0f64,
        -2.0..2.0f64,
        -3.0..3.0f64,
    )
        .prop_map(|(a, b, c, d, e, f)| vec![a, b, c, d, e, f])
}

fn planar_q() -> impl Strategy<Value = Vec<f64>> {
    (
        -3.0..3.0f64,
        prop_oneof![0.3..2.8f64, -2.8..-0.3f64],
        -5.0..5.0f64,
    )
        .prop_map(|(a, b, c)| vec![a, b, c])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn weighted_pseudo_inverse_reproduces_task_velocity(
        q in spatial_q(), xd in proptest::collection::vec(-1.0..1.0f64, 3),
        w in proptest::collection::vec(0.1..10.0f64, 6),
    ) {
        let task = TaskRows::position();
        let mut r = WeightedPseudoInverse::new(SpatialModel::default(), task, &w, 0.0).unwrap();
        let mut qd = vec![0.0; 6];
        r.solve(&q, &xd, &mut qd).unwrap();
        let got = task_of(&jac(&mut SpatialModel::default(), &q), &task, &qd);
        for i in 0..3 {
            prop_assert!((got[i] - xd[i]).abs() < 1e-9, "{got:?} vs {xd:?}");
        }
    }

    #[test]
    fn weighted_pseudo_inverse_has_minimal_weighted_norm(
        q in planar_q(), xd in proptest::collection::vec(-1.0..1.0f64, 2),
        z in proptest::collection::vec(-1.0..1.0f64, 3),
        w in proptest::collection::vec(0.1..10.0f64, 3),
    ) {
        let task = TaskRows::planar_position();
        let mut r = WeightedPseudoInverse::new(PlanarModel::default(), task, &w, 0.0).unwrap();
        let mut qd = vec![0.0; 3];
        r.solve(&q, &xd, &mut qd).unwrap();
        // Any other solution qd + N z has a weighted norm at least as large.
        let mut nz = z.clone();
        r.workspace().project_null(&mut nz);
        let norm = |x: &[f64]| x.iter().zip(&w).map(|(a, b)| a * a * b).sum::<f64>();
        let other: Vec<f64> = qd.iter().zip(&nz).map(|(a, b)| a + b).collect();
        prop_assert!(norm(&other) >= norm(&qd) - 1e-12);
    }

    #[test]
    fn null_space_projector_annihilates_task_and_is_idempotent(
        q in spatial_q(), w in proptest::collection::vec(0.1..10.0f64, 6),
    ) {
        let task = TaskRows::position();
        let mut r = WeightedPseudoInverse::new(SpatialModel::default(), task, &w, 0.0).unwrap();
        let mut n = DMatrix::zeros(6, 6);
        r.null_space_projector(&q, &mut n).unwrap();
        let j = jac(&mut SpatialModel::default(), &q);
        let jt = j.rows(0, 3).into_owned();
        let jn = &jt * &n;
        prop_assert!(jn.amax() < 1e-10, "J N = {jn}");
        let nn = &n * &n;
        prop_assert!((nn - &n).amax() < 1e-10);
        // rank of N = nv − m = 3: trace of a projector equals its rank.
        prop_assert!((n.trace() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn projected_gradient_tracks_task_and_ascends_objective_in_null_space(
        q in spatial_q(), xd in proptest::collection::vec(-1.0..1.0f64, 3),
    ) {
        let task = TaskRows::position();
        let lo = [-3.0, -2.0, -3.0, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        let hi = [3.0, 2.0, 3.0, f64::INFINITY, f64::INFINITY, f64::INFINITY];
        let obj = ObjectiveSet::new(6)
            .with(1.0, Manipulability::new(6)).unwrap()
            .with(0.5, JointRange::new(&lo, &hi).unwrap()).unwrap();
        let mut r = ProjectedGradient::new(SpatialModel::default(), task, &[1.0; 6], 0.0, obj, 2.0).unwrap();
        let mut qd = vec![0.0; 6];
        r.solve(&q, &xd, &mut qd).unwrap();
        let got = task_of(&jac(&mut SpatialModel::default(), &q), &task, &qd);
        for i in 0..3 {
            prop_assert!((got[i] - xd[i]).abs() < 1e-9);
        }
        // With ẋ = 0 the motion is pure self-motion along the projected gradient: ẇ ≥ 0.
        r.solve(&q, &[0.0; 3], &mut qd).unwrap();
        let mut g = vec![0.0; 6];
        let mut set = ObjectiveSet::new(6)
            .with(1.0, Manipulability::new(6)).unwrap()
            .with(0.5, JointRange::new(&lo, &hi).unwrap()).unwrap();
        set.evaluate(&mut SpatialModel::default(), &task, &q, &mut g).unwrap();
        let wdot: f64 = g.iter().zip(&qd).map(|(a, b)| a * b).sum();
        prop_assert!(wdot >= -1e-12, "ẇ = {wdot}");
    }

    #[test]
    fn reduced_gradient_reproduces_task_velocity(
        q in spatial_q(), xd in proptest::collection::vec(-1.0..1.0f64, 3),
    ) {
        let task = TaskRows::position();
        let obj = ObjectiveSet::new(6).with(1.0, Manipulability::new(6)).unwrap();
        let mut r = ReducedGradient::new(SpatialModel::default(), task, &[0, 1, 2], obj, 1.0).unwrap();
        let mut qd = vec![0.0; 6];
        match r.solve(&q, &xd, &mut qd) {
            Ok(()) => {}
            Err(MmError::Singular { .. }) => return Ok(()), // arm minor singular: reported
            Err(e) => return Err(TestCaseError::fail(format!("{e}"))),
        }
        let got = task_of(&jac(&mut SpatialModel::default(), &q), &task, &qd);
        for i in 0..3 {
            prop_assert!((got[i] - xd[i]).abs() < 1e-8, "{got:?} vs {xd:?}");
        }
    }

    #[test]
    fn acceleration_level_realises_task_acceleration(
        q in spatial_q(), v in proptest::collection::vec(-1.0..1.0f64, 6),
        xdd in proptest::collection::vec(-1.0..1.0f64, 3),
    ) {
        let task = TaskRows::position();
        let obj = ObjectiveSet::new(6).with(1.0, Manipulability::new(6)).unwrap();
        let mut r = ProjectedAcceleration::new(SpatialModel::default(), task, &[1.0; 6], 0.0, obj, 1.0, 2.0).unwrap();
        let mut a = vec![0.0; 6];
        r.solve(&q, &v, &xdd, &mut a).unwrap();
        let mut m = SpatialModel::default();
        let j = jac(&mut m, &q);
        let mut djv = Vector6::zeros();
        m.ee_jdot_v(&q, &v, &mut djv).unwrap();
        let ja = task_of(&j, &task, &a);
        for i in 0..3 {
            prop_assert!((ja[i] + djv[i] - xdd[i]).abs() < 1e-9);
        }
    }
}

fn fd_gradient(
    obj: &mut dyn Objective,
    model: &mut dyn Kinematics,
    task: &TaskRows,
    q: &[f64],
) -> Vec<f64> {
    let n = q.len();
    let mut g = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let h = 1e-6;
    for k in 0..n {
        let mut qp = q.to_vec();
        qp[k] += h;
        let mut qm = q.to_vec();
        qm[k] -= h;
        let wp = obj.evaluate(model, task, &qp, &mut tmp).unwrap();
        let wm = obj.evaluate(model, task, &qm, &mut tmp).unwrap();
        g[k] = (wp - wm) / (2.0 * h);
    }
    g
}

#[test]
fn manipulability_gradient_equals_central_difference() {
    let task = TaskRows::position();
    let mut m = SpatialModel::default();
    let mut obj = Manipulability::new(6);
    for q in [
        [0.3, 0.4, 1.2, 0.1, -0.2, 0.5],
        [-1.0, -0.3, -0.8, 1.0, 2.0, -2.0],
    ] {
        let mut g = vec![0.0; 6];
        obj.evaluate(&mut m, &task, &q, &mut g).unwrap();
        let fd = fd_gradient(&mut obj, &mut m, &task, &q);
        for k in 0..6 {
            assert!((g[k] - fd[k]).abs() < 1e-6, "{g:?} vs {fd:?}");
        }
    }
    let ptask = TaskRows::planar_position();
    let mut pm = PlanarModel::default();
    let mut pobj = Manipulability::new(3);
    let q = [0.4, 1.1, 2.0];
    let mut g = vec![0.0; 3];
    pobj.evaluate(&mut pm, &ptask, &q, &mut g).unwrap();
    let fd = fd_gradient(&mut pobj, &mut pm, &ptask, &q);
    for k in 0..3 {
        assert!((g[k] - fd[k]).abs() < 1e-6, "{g:?} vs {fd:?}");
    }
}

#[test]
fn planar_whole_body_manipulability_equals_closed_form() {
    // J = [J_a | e_x] (2×3): by Cauchy-Binet det(J Jᵀ) = det(J_a)² + J_a,y1² + J_a,y2²,
    // with det(J_a) = l1 l2 sin q2 (Eq. 4.5).
    let mut pm = PlanarModel::default();
    let (l1, l2) = (pm.l1(), pm.l2());
    let q = [0.7, -1.3, 0.0];
    let mut obj = Manipulability::new(3);
    let w = obj
        .value(&mut pm, &TaskRows::planar_position(), &q)
        .unwrap();
    let det_a = l1 * l2 * q[1].sin();
    let jy1 = l1 * q[0].cos() + l2 * (q[0] + q[1]).cos();
    let jy2 = l2 * (q[0] + q[1]).cos();
    let expected = (det_a * det_a + jy1 * jy1 + jy2 * jy2).sqrt();
    assert!((w - expected).abs() < 1e-12, "{w} vs {expected}");
}

#[test]
fn joint_range_and_clearance_gradients_equal_central_difference() {
    let task = TaskRows::position();
    let mut m = SpatialModel::default();
    let lo = [-3.0, -2.0, -3.0, f64::NEG_INFINITY, f64::NEG_INFINITY, -4.0];
    let hi = [3.0, 2.5, 3.0, f64::INFINITY, f64::INFINITY, 4.0];
    let mut jr = JointRange::new(&lo, &hi).unwrap();
    let q = [0.3, 0.4, 1.2, 0.1, -0.2, 0.5];
    let mut g = vec![0.0; 6];
    jr.evaluate(&mut m, &task, &q, &mut g).unwrap();
    let fd = fd_gradient(&mut jr, &mut m, &task, &q);
    for k in 0..6 {
        assert!((g[k] - fd[k]).abs() < 1e-8);
    }
    let mut oc = ObstacleClearance::new(
        SpatialModel::default(),
        &[Vector3::new(2.0, 0.0, 0.5), Vector3::new(-1.0, 1.0, 0.2)],
    )
    .unwrap();
    oc.evaluate(&mut m, &task, &q, &mut g).unwrap();
    let fd = fd_gradient(&mut oc, &mut m, &task, &q);
    for k in 0..6 {
        assert!((g[k] - fd[k]).abs() < 1e-6, "{g:?} vs {fd:?}");
    }
}

#[test]
fn damped_least_squares_stays_finite_where_pseudo_inverse_reports_singularity() {
    // Planar model with link 1 vertical and the arm stretched: the y row of J vanishes.
    let q = [std::f64::consts::FRAC_PI_2, 0.0, 0.0];
    let task = TaskRows::planar_position();
    let mut exact = WeightedPseudoInverse::pseudo_inverse(PlanarModel::default(), task).unwrap();
    let mut qd = vec![0.0; 3];
    assert!(matches!(
        exact.solve(&q, &[0.0, 1.0], &mut qd),
        Err(MmError::Singular { .. })
    ));
    let mut dls = WeightedPseudoInverse::new(PlanarModel::default(), task, &[1.0; 3], 0.1).unwrap();
    dls.solve(&q, &[0.3, 1.0], &mut qd).unwrap();
    assert!(qd.iter().all(|x| x.is_finite() && x.abs() < 1e3));
    // Away from the singularity, DLS = the closed form Jᵀ (J Jᵀ + λ² I)⁻¹ ẋ.
    let q = [0.5, 1.0, 0.0];
    dls.solve(&q, &[0.3, 1.0], &mut qd).unwrap();
    let j = jac(&mut PlanarModel::default(), &q).rows(0, 2).into_owned();
    let a = &j * j.transpose() + DMatrix::identity(2, 2) * 0.01;
    let expected =
        j.transpose() * a.try_inverse().unwrap() * nalgebra::DVector::from_vec(vec![0.3, 1.0]);
    for k in 0..3 {
        assert!((qd[k] - expected[k]).abs() < 1e-12);
    }
}

#[test]
fn resolvers_reject_bad_input_with_clear_errors() {
    let task = TaskRows::position();
    let mut r = WeightedPseudoInverse::pseudo_inverse(SpatialModel::default(), task).unwrap();
    let mut qd = vec![0.0; 6];
    let q = [0.3, 0.4, 1.2, 0.1, -0.2, 0.5];
    assert!(matches!(
        r.solve(&q, &[0.0; 2], &mut qd),
        Err(MmError::DimensionMismatch {
            what: "task_velocity",
            ..
        })
    ));
    assert!(matches!(
        r.solve(&q, &[0.0, f64::NAN, 0.0], &mut qd),
        Err(MmError::NonFinite { .. })
    ));
    let mut bad_q = q;
    bad_q[2] = f64::INFINITY;
    assert!(r.solve(&bad_q, &[0.0; 3], &mut qd).is_err());
    assert!(WeightedPseudoInverse::new(
        SpatialModel::default(),
        task,
        &[1.0, -1.0, 1.0, 1.0, 1.0, 1.0],
        0.0
    )
    .is_err());
    assert!(
        WeightedPseudoInverse::new(SpatialModel::default(), task, &[1.0; 6], f64::NAN).is_err()
    );
    assert!(TaskRows::new(&[0, 0]).is_err());
    assert!(TaskRows::new(&[6]).is_err());
    assert!(ReducedGradient::new(
        SpatialModel::default(),
        task,
        &[0, 1],
        ObjectiveSet::new(6),
        1.0
    )
    .is_err());
}

fn qp_config(nv: usize, vmax: f64, amax: f64) -> VelocityQpConfig {
    VelocityQpConfig {
        task_weight: 1e4,
        joint_weights: vec![1.0; nv],
        velocity_limits: vec![vmax; nv],
        acceleration_limits: vec![amax; nv],
        dt: 0.01,
        k0: 0.0,
        backend: mm_redundancy::QpBackend::Clarabel,
    }
}

#[test]
fn velocity_qp_equals_damped_pseudo_inverse_when_no_bound_is_active() {
    let task = TaskRows::position();
    let mut qp = VelocityQp::new(
        SpatialModel::default(),
        task,
        qp_config(6, 100.0, 1e6),
        ObjectiveSet::new(6),
    )
    .unwrap();
    // λ² = 1 / w_t.
    let mut dls =
        WeightedPseudoInverse::new(SpatialModel::default(), task, &[1.0; 6], 1e-2).unwrap();
    for q in [
        [0.3, 0.4, 1.2, 0.1, -0.2, 0.5],
        [-1.0, -0.3, -0.8, 1.0, 2.0, -2.0],
    ] {
        let xd = [0.2, -0.1, 0.3];
        let mut a = vec![0.0; 6];
        let mut b = vec![0.0; 6];
        qp.solve(&q, &xd, &mut a).unwrap();
        dls.solve(&q, &xd, &mut b).unwrap();
        for k in 0..6 {
            assert!((a[k] - b[k]).abs() < 1e-6, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn velocity_qp_respects_velocity_and_acceleration_limits() {
    let task = TaskRows::position();
    let (vmax, amax, dt) = (0.3, 2.0, 0.01);
    let mut qp = VelocityQp::new(
        SpatialModel::default(),
        task,
        qp_config(6, vmax, amax),
        ObjectiveSet::new(6),
    )
    .unwrap();
    let q = [0.3, 0.4, 1.2, 0.1, -0.2, 0.5];
    let mut prev = [0.0; 6];
    let mut v = vec![0.0; 6];
    for _ in 0..50 {
        qp.solve(&q, &[2.0, -1.0, 1.0], &mut v).unwrap();
        for k in 0..6 {
            assert!(v[k].abs() <= vmax + 1e-12);
            assert!((v[k] - prev[k]).abs() <= amax * dt + 1e-12);
        }
        prev.copy_from_slice(&v);
    }
    // Saturated: at least one joint sits at its velocity limit.
    assert!(v.iter().any(|x| (x.abs() - vmax).abs() < 1e-9));
    qp.reset();
    qp.solve(&q, &[2.0, -1.0, 1.0], &mut v).unwrap();
    assert!(v.iter().all(|x| x.abs() <= amax * dt + 1e-12));
}

#[test]
fn pseudo_inverse_works_on_the_nine_dof_tree() {
    let model = mm_kinematics::robots::ridgeback_ur10();
    let ee = model.frame_id("tool0").expect("tool0 frame");
    let k = mm_kinematics::tree::TreeKinematics::new(model, ee).unwrap();
    let nv = k.nv();
    let q: Vec<f64> = (0..k.nq())
        .map(|i| 0.3 * ((i as f64) * 1.7).sin() + 0.2)
        .collect();
    let task = TaskRows::pose();
    let mut r = WeightedPseudoInverse::pseudo_inverse(k, task).unwrap();
    let mut qd = vec![0.0; nv];
    let xd = [0.1, -0.2, 0.05, 0.0, 0.1, -0.1];
    r.solve(&q, &xd, &mut qd).unwrap();
    let j = jac(r.model_mut(), &q);
    let got = task_of(&j, &task, &qd);
    for i in 0..6 {
        assert!((got[i] - xd[i]).abs() < 1e-9, "{got:?}");
    }
}

#[test]
fn projected_gradient_on_the_nine_dof_tree_tracks_task_and_its_gradient_is_exact() {
    let model = mm_kinematics::robots::ridgeback_ur10();
    let ee = model.frame_id("tool0").expect("tool0 frame");
    let tree = || mm_kinematics::tree::TreeKinematics::new(model.clone(), ee).unwrap();
    let nv = tree().nv();
    let q: Vec<f64> = (0..nv)
        .map(|i| 0.4 * ((i as f64) * 2.3).cos() - 0.1)
        .collect();
    let task = TaskRows::position();
    // Exact manipulability gradient on the URDF tree (polarised J̇v) = central differences.
    let mut k = tree();
    let mut obj = Manipulability::new(nv);
    let mut g = vec![0.0; nv];
    obj.evaluate(&mut k, &task, &q, &mut g).unwrap();
    let fd = fd_gradient(&mut obj, &mut k, &task, &q);
    for i in 0..nv {
        assert!((g[i] - fd[i]).abs() < 1e-6, "{g:?} vs {fd:?}");
    }
    let set = ObjectiveSet::new(nv)
        .with(1.0, Manipulability::new(nv))
        .unwrap();
    let mut r = ProjectedGradient::new(tree(), task, &vec![1.0; nv], 0.0, set, 1.0).unwrap();
    let mut qd = vec![0.0; nv];
    let xd = [0.2, -0.1, 0.05];
    r.solve(&q, &xd, &mut qd).unwrap();
    let got = task_of(&jac(r.model_mut(), &q), &task, &qd);
    for i in 0..3 {
        assert!((got[i] - xd[i]).abs() < 1e-9);
    }
}
