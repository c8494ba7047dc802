//! The allocation-free active-set box-QP solver against clarabel and against the KKT
//! conditions.

use clarabel::solver::SupportedConeT::NonnegativeConeT;
use mm_kinematics::SpatialModel;
use mm_redundancy::active_set::BoxQp;
use mm_redundancy::qp::DenseQp;
use mm_redundancy::{
    ObjectiveSet, QpBackend, TaskRows, VelocityQp, VelocityQpConfig, VelocityResolver,
};
use proptest::prelude::*;

fn problem() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
    (1usize..10).prop_flat_map(|n| {
        (
            Just(n),
            proptest::collection::vec(-1.0..1.0f64, n * n),
            proptest::collection::vec(-3.0..3.0f64, n),
            proptest::collection::vec(-1.0..0.5f64, n),
            proptest::collection::vec(0.0..1.0f64, n),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn box_qp_solution_equals_clarabel_and_satisfies_kkt((n, a, c, lo, width) in problem()) {
        // H = AᵀA + 0.1 I (SPD).
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = (0..n).map(|k| a[k * n + i] * a[k * n + j]).sum::<f64>() + if i == j { 0.1 } else { 0.0 };
            }
        }
        let hi: Vec<f64> = lo.iter().zip(&width).map(|(l, w)| l + w).collect();
        let mut qp = BoxQp::new(n);
        let mut x = vec![0.0; n];
        qp.solve(&h, &c, &lo, &hi, &mut x).unwrap();
        // KKT: feasibility, and the gradient's sign at active bounds / zero when free.
        for i in 0..n {
            prop_assert!(x[i] >= lo[i] - 1e-12 && x[i] <= hi[i] + 1e-12);
            let g: f64 = c[i] + (0..n).map(|j| h[i * n + j] * x[j]).sum::<f64>();
            if (x[i] - lo[i]).abs() < 1e-12 && (x[i] - hi[i]).abs() > 1e-12 {
                prop_assert!(g >= -1e-9);
            } else if (x[i] - hi[i]).abs() < 1e-12 && (x[i] - lo[i]).abs() > 1e-12 {
                prop_assert!(g <= 1e-9);
            } else if (x[i] - lo[i]).abs() > 1e-12 && (x[i] - hi[i]).abs() > 1e-12 {
                prop_assert!(g.abs() < 1e-9, "free gradient {g}");
            }
        }
        // Same minimiser as clarabel.
        let mut cl = DenseQp::new(n, &[NonnegativeConeT(2 * n)]).unwrap();
        for i in 0..n {
            for j in i..n {
                cl.set_p(i, j, h[i * n + j]);
            }
            cl.set_c(i, c[i]);
            cl.set_a(i, i, 1.0);
            cl.set_b(i, hi[i]);
            cl.set_a(n + i, i, -1.0);
            cl.set_b(n + i, -lo[i]);
        }
        cl.solve().unwrap();
        for i in 0..n {
            prop_assert!((x[i] - cl.solution()[i]).abs() < 1e-6, "{x:?} vs {:?}", cl.solution());
        }
        // Warm start: solving again converges in one iteration to the same point.
        let mut y = vec![0.0; n];
        qp.solve(&h, &c, &lo, &hi, &mut y).unwrap();
        prop_assert_eq!(qp.iterations(), 1);
        for i in 0..n {
            prop_assert!((x[i] - y[i]).abs() < 1e-12);
        }
    }
}

#[test]
fn velocity_qp_backends_agree_with_limits_active() {
    let cfg = |backend| VelocityQpConfig {
        task_weight: 1e4,
        joint_weights: vec![1.0; 6],
        velocity_limits: vec![0.4; 6],
        acceleration_limits: vec![3.0; 6],
        dt: 0.01,
        k0: 0.0,
        backend,
    };
    let task = TaskRows::position();
    let mut a = VelocityQp::new(
        SpatialModel::default(),
        task,
        cfg(QpBackend::Clarabel),
        ObjectiveSet::new(6),
    )
    .unwrap();
    let mut b = VelocityQp::new(
        SpatialModel::default(),
        task,
        cfg(QpBackend::ActiveSet),
        ObjectiveSet::new(6),
    )
    .unwrap();
    let mut q = [0.3, 0.4, 1.2, 0.1, -0.2, 0.5];
    let (mut va, mut vb) = ([0.0; 6], [0.0; 6]);
    let mut active = 0;
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let xd = [1.5 * t.sin(), 0.8 * t.cos(), 0.3];
        a.solve(&q, &xd, &mut va).unwrap();
        b.solve(&q, &xd, &mut vb).unwrap();
        for i in 0..6 {
            assert!((va[i] - vb[i]).abs() < 1e-6, "step {k}: {va:?} vs {vb:?}");
            if (vb[i].abs() - 0.4).abs() < 1e-9 {
                active += 1;
            }
            q[i] += vb[i] * 0.01;
        }
    }
    assert!(active > 0, "the limits must be exercised");
}

#[test]
fn box_qp_rejects_bad_input() {
    let mut qp = BoxQp::new(2);
    let mut x = [0.0; 2];
    let h = [1.0, 0.0, 0.0, 1.0];
    assert!(qp
        .solve(&h, &[0.0; 2], &[1.0, 0.0], &[0.0, 1.0], &mut x)
        .is_err());
    assert!(qp
        .solve(&h, &[f64::NAN, 0.0], &[0.0; 2], &[1.0; 2], &mut x)
        .is_err());
    assert!(qp
        .solve(
            &[1.0, 0.0, 0.0, -1.0],
            &[1.0, 1.0],
            &[-1.0; 2],
            &[1.0; 2],
            &mut x
        )
        .is_err());
    assert!(qp
        .solve(&h, &[0.0; 3], &[0.0; 2], &[1.0; 2], &mut x)
        .is_err());
}
