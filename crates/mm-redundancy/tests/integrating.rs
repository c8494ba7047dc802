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
