//! The integrating (closed-loop IK) adapter turns velocity-level resolvers into
//! position-level ones.
#![allow(non_snake_case)]

use mm_core::{Measurement, RedundancyResolver, Reference, Split, TaskReference};
use mm_kinematics::{RhoLimits, SpatialModel, SpatialRhoMap};
use mm_redundancy::{
    IntegratingResolver, Manipulability, ObjectiveSet, ProjectedGradient, TaskRows,
};
use nalgebra::Vector3;

#[test]
fn integrating_projected_gradient_tracks_a_trajectory_and_its_split_is_its_configuration() {
    let map = SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    let obj = ObjectiveSet::new(6)
        .with(1.0, Manipulability::new(6))
        .unwrap();
    let pg = ProjectedGradient::new(
        SpatialModel::default(),
        TaskRows::position(),
        &[1.0; 6],
        0.0,
        obj,
        0.5,
    )
    .unwrap();
    let mut r = IntegratingResolver::new(pg, map, 20.0).unwrap();
    let mut meas = Measurement::zeros(6, 6);
    let q0 = [0.0, 0.3, -0.9, 0.0, 0.0, 0.0];
    meas.joints.q.copy_from_slice(&q0);
    let p0 = SpatialModel::default().fk(&q0).unwrap();
    let dt = 0.002;
    let mut split = Split::default();
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let t = k as f64 * dt;
        let p = p0 + Vector3::new(0.3 * t, 0.1 * (t).sin(), 0.05 * (2.0 * t).sin());
        let v = Vector3::new(0.3, 0.1 * t.cos(), 0.1 * (2.0 * t).cos());
        r.resolve(
            t,
            dt,
            &Reference::EndEffector(TaskReference {
                p,
                v,
                a: Vector3::zeros(),
            }),
            &meas,
            &mut split,
        )
        .unwrap();
        let q = r.configuration();
        let fk = SpatialModel::default()
            .fk(&[q[0], q[1], q[2], q[3], q[4], q[5]])
            .unwrap();
        if k > 100 {
            worst = worst.max((fk - p).norm());
        }
        // The split is the configuration's own: p_WE = p_WA + R_z(θ) p_AE (Eq. 3.15).
        let (b, a) = (split.base.p, split.arm.p);
        let d = SpatialModel::default().d();
        let (st, ct) = b.z.sin_cos();
        let rebuilt = Vector3::new(
            b.x + d * ct + ct * a.x - st * a.y,
            b.y + d * st + st * a.x + ct * a.y,
            a.z,
        );
        assert!((rebuilt - fk).norm() < 1e-12);
        assert_eq!([b.x, b.y, b.z], [q[3], q[4], q[5]]);
    }
    // First-order CLIK with rate 20/s and Euler at 500 Hz: tracking error ≪ 1 mm.
    assert!(worst < 1e-3, "worst tracking error {worst}");
}

use mm_core::{ArmTaskKind, BaseCoordinates, Kinematics};
use mm_kinematics::{MobileTree, PlanarModel, PlanarRhoMap};
use mm_redundancy::velocity_qp::VelocityQpConfig;
use mm_redundancy::{
    ConfigurationSplit, IntegratingAccelerationResolver, JointRange, ProjectedAcceleration,
    QpBackend, ReducedGradient, TreeSplit, VelocityQp, VelocityResolver, WeightedPseudoInverse,
};

/// Initial configuration of the E1 experiment on the 9-DoF robot.
const Q0: [f64; 9] = [
    0.0,
    0.0,
    0.0,
    0.0,
    -1.0,
    1.4,
    -1.97,
    -std::f64::consts::FRAC_PI_2,
    0.0,
];

/// The mount frame's pose through an independent view of the tree (the mount as "EE").
fn mount_pose(q: &[f64]) -> nalgebra::Isometry3<f64> {
    let mut m = MobileTree::new(
        mm_kinematics::robots::ridgeback_ur10(),
        "arm_base_link",
        "arm_base_link",
        BaseCoordinates {
            x: Some(0),
            y: Some(1),
            theta: Some(2),
        },
        ArmTaskKind::Pose,
    )
    .unwrap();
    let mut x = nalgebra::Isometry3::identity();
    m.ee_pose(q, &mut x).unwrap();
    x
}

/// `p_WE` rebuilt from a tree split: `X_WA (p_AE + p_MO)` with the spatial convention's
/// origin offset `p_MO = (0, −0.01, −0.653)`.
fn tree_fk_of_split(q: &[f64], split: &Split) -> Vector3<f64> {
    let x = mount_pose(q);
    let p = split.arm.p + Vector3::new(0.0, -0.01, -0.653);
    (x * nalgebra::Point3::from(p)).coords
}

/// Central differences of the split along `q(t) = q + v t + ½ a t²` (velocity `v + a t`):
/// the reported velocities and accelerations are the time derivatives of the positions.
fn split_derivatives_are_time_derivatives(
    map: &mut dyn ConfigurationSplit,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) {
    let n = q.len();
    let at = |map: &mut dyn ConfigurationSplit, t: f64| {
        let qt: Vec<f64> = (0..n)
            .map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t)
            .collect();
        let vt: Vec<f64> = (0..n).map(|i| v[i] + a[i] * t).collect();
        let mut s = Split::default();
        map.split_of(&qt, &vt, Some(a), &mut s).unwrap();
        s
    };
    let h = 1e-5;
    let (s0, sp, sm) = (at(map, 0.0), at(map, h), at(map, -h));
    let fd_v = (sp.arm.p - sm.arm.p) / (2.0 * h);
    let fd_a = (sp.arm.v - sm.arm.v) / (2.0 * h);
    assert!((fd_v - s0.arm.v).norm() < 1e-7, "{fd_v} vs {}", s0.arm.v);
    assert!((fd_a - s0.arm.a).norm() < 1e-6, "{fd_a} vs {}", s0.arm.a);
    let fd_bv = (sp.base.p - sm.base.p) / (2.0 * h);
    let fd_ba = (sp.base.v - sm.base.v) / (2.0 * h);
    assert!((fd_bv - s0.base.v).norm() < 1e-7);
    assert!((fd_ba - s0.base.a).norm() < 1e-6);
    // The velocity-level readout has zero accelerations and the same rest.
    let mut s = Split::default();
    map.split_of(q, v, None, &mut s).unwrap();
    assert_eq!(s.arm.a, Vector3::zeros());
    assert_eq!(
        (s.arm.p, s.arm.v, s.base.p),
        (s0.arm.p, s0.arm.v, s0.base.p)
    );
}

#[test]
fn split_velocities_and_accelerations_are_the_time_derivatives_on_every_model() {
    let mut planar = PlanarRhoMap::new(PlanarModel::default(), RhoLimits::thesis_planar()).unwrap();
    split_derivatives_are_time_derivatives(
        &mut planar,
        &[0.4, 1.1, 0.3],
        &[0.2, -0.5, 0.7],
        &[1.0, 0.3, -0.4],
    );
    let mut spatial =
        SpatialRhoMap::new(SpatialModel::default(), RhoLimits::spatial_default()).unwrap();
    split_derivatives_are_time_derivatives(
        &mut spatial,
        &[0.3, 0.4, -0.9, 0.1, -0.2, 0.5],
        &[0.1, -0.2, 0.3, 0.05, 0.1, -0.1],
        &[0.5, 0.2, -0.3, 0.1, -0.2, 0.4],
    );
    let mut tree = TreeSplit::ridgeback_ur10().unwrap();
    split_derivatives_are_time_derivatives(
        &mut tree,
        &Q0,
        &[0.1, -0.2, 0.3, 0.2, -0.1, 0.3, 0.2, -0.4, 0.1],
        &[0.3, 0.1, -0.2, 0.5, 0.2, -0.3, 0.1, 0.2, -0.5],
    );
}

#[test]
fn tree_split_rebuilds_the_ee_and_reads_rho_off_the_arm_target() {
    let mut tree = TreeSplit::ridgeback_ur10().unwrap();
    for q in [
        Q0,
        [0.5, -0.3, 0.8, 0.4, -1.2, 1.0, -1.5, -1.2, 0.3],
        [-1.0, 2.0, -2.5, -0.7, -0.8, 1.9, -2.2, -1.9, 0.9],
    ] {
        let mut s = Split::default();
        tree.split_of(&q, &[0.0; 9], None, &mut s).unwrap();
        let p = tree.ee_position(&q).unwrap();
        assert!((tree_fk_of_split(&q, &s) - p).norm() < 1e-12);
        assert_eq!([s.base.p.x, s.base.p.y, s.base.p.z], [q[0], q[1], q[2]]);
        let [rho1, rho2, rho3] = s.rho.value;
        assert!((rho1 - s.arm.p.x.hypot(s.arm.p.y)).abs() < 1e-15);
        assert!((rho2.cos() * rho1 - s.arm.p.x).abs() < 1e-12);
        assert!((rho2.sin() * rho1 - s.arm.p.y).abs() < 1e-12);
        assert!((rho3 - rho2 - q[2]).abs() < 1e-15);
    }
}

/// Runs a velocity resolver through the integrating adapter on the 9-DoF tree towards a
/// reachable target; checks the split every step and the convergence at the end.
fn tree_clik_converges<R: VelocityResolver>(resolver: R, name: &str) {
    let mut r =
        IntegratingResolver::new(resolver, TreeSplit::ridgeback_ur10().unwrap(), 10.0).unwrap();
    let mut check = TreeSplit::ridgeback_ur10().unwrap();
    let mut meas = Measurement::zeros(9, 9);
    meas.joints.q.copy_from_slice(&Q0);
    let target = Vector3::new(1.5, 0.45, 0.85);
    let reference = Reference::EndEffector(TaskReference::at_rest(target));
    let mut split = Split::default();
    for _ in 0..400 {
        r.resolve(0.0, 0.01, &reference, &meas, &mut split).unwrap();
        let q = r.configuration().to_vec();
        let p = check.ee_position(&q).unwrap();
        let rebuilt = tree_fk_of_split(&q, &split);
        assert!(
            (rebuilt - p).norm() < 1e-12,
            "{name}: split vs FK {}",
            (rebuilt - p).norm()
        );
    }
    let q = r.configuration().to_vec();
    let err = (check.ee_position(&q).unwrap() - target).norm();
    assert!(err < 1e-6, "{name}: final error {err}");
}

#[test]
fn integrated_split_on_the_9dof_tree_rebuilds_the_ee_and_clik_converges_for_every_velocity_resolver(
) {
    let tree = || MobileTree::ridgeback_ur10().unwrap();
    let task = TaskRows::position();
    let mut lo = [-3.0; 9];
    let mut hi = [3.0; 9];
    for i in 0..3 {
        lo[i] = f64::NEG_INFINITY;
        hi[i] = f64::INFINITY;
    }
    let objectives = || {
        ObjectiveSet::new(9)
            .with(1.0, JointRange::new(&lo, &hi).unwrap())
            .unwrap()
    };
    tree_clik_converges(
        WeightedPseudoInverse::new(tree(), task, &[1.0; 9], 0.0).unwrap(),
        "weighted pseudo-inverse",
    );
    tree_clik_converges(
        ProjectedGradient::new(tree(), task, &[1.0; 9], 0.0, objectives(), 0.5).unwrap(),
        "projected gradient",
    );
    tree_clik_converges(
        ReducedGradient::new(tree(), task, &[0, 1, 4], objectives(), 0.5).unwrap(),
        "reduced gradient",
    );
    for backend in [QpBackend::Clarabel, QpBackend::ActiveSet] {
        let cfg = VelocityQpConfig {
            task_weight: 1e6,
            joint_weights: vec![1.0; 9],
            velocity_limits: vec![2.0; 9],
            acceleration_limits: vec![50.0; 9],
            dt: 0.01,
            k0: 0.0,
            backend,
        };
        tree_clik_converges(
            VelocityQp::new(tree(), task, cfg, ObjectiveSet::new(9)).unwrap(),
            &format!("velocity QP {backend:?}"),
        );
    }
}

#[test]
fn acceleration_level_clik_on_the_9dof_tree_converges_and_its_split_is_its_configuration() {
    let pa = ProjectedAcceleration::new(
        MobileTree::ridgeback_ur10().unwrap(),
        TaskRows::position(),
        &[1.0; 9],
        0.0,
        ObjectiveSet::new(9),
        0.0,
        2.0,
    )
    .unwrap();
    let (kp, kd) = (25.0, 10.0);
    let mut r =
        IntegratingAccelerationResolver::new(pa, TreeSplit::ridgeback_ur10().unwrap(), kp, kd)
            .unwrap();
    let mut check = TreeSplit::ridgeback_ur10().unwrap();
    let mut meas = Measurement::zeros(9, 9);
    meas.joints.q.copy_from_slice(&Q0);
    let target = Vector3::new(1.5, 0.45, 0.85);
    let reference = Reference::EndEffector(TaskReference::at_rest(target));
    let mut split = Split::default();
    for _ in 0..800 {
        r.resolve(0.0, 0.01, &reference, &meas, &mut split).unwrap();
        let q = r.configuration().to_vec();
        let p = check.ee_position(&q).unwrap();
        assert!((tree_fk_of_split(&q, &split) - p).norm() < 1e-12);
    }
    let q = r.configuration().to_vec();
    let err = (check.ee_position(&q).unwrap() - target).norm();
    assert!(err < 1e-6, "final error {err}");
    // At rest at the end: the split's velocities vanish with the error.
    assert!(split.arm.v.norm() < 1e-5 && split.base.v.norm() < 1e-5);
    // Bad gains are rejected.
    let pa = ProjectedAcceleration::new(
        MobileTree::ridgeback_ur10().unwrap(),
        TaskRows::position(),
        &[1.0; 9],
        0.0,
        ObjectiveSet::new(9),
        0.0,
        2.0,
    )
    .unwrap();
    assert!(IntegratingAccelerationResolver::new(
        pa,
        TreeSplit::ridgeback_ur10().unwrap(),
        -1.0,
        1.0
    )
    .is_err());
}
