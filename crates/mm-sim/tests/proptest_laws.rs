//! Property tests over random walls, paths and curves.
#![allow(non_snake_case)]

use mm_core::na::Vector3;
use mm_sim::environment::Wall;
use mm_sim::trajectory::{Curve, Path, Periodic, PhaseTiming, Trajectory};
use proptest::prelude::*;

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = Vector3<f64>> {
    (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

/// Central-difference check of v = ṗ and a = v̇ at time t (relative tolerance).
fn derivatives_consistent(traj: &dyn Trajectory, t: f64) -> Result<(), TestCaseError> {
    let h = 1e-6;
    let r = traj.sample(t).unwrap();
    let (rp, rm) = (traj.sample(t + h).unwrap(), traj.sample(t - h).unwrap());
    let v_fd = (rp.p - rm.p) / (2.0 * h);
    let a_fd = (rp.v - rm.v) / (2.0 * h);
    prop_assert!(
        (v_fd - r.v).norm() <= 1e-5 * (1.0 + r.v.norm()),
        "v {:?} vs {:?}",
        r.v,
        v_fd
    );
    prop_assert!(
        (a_fd - r.a).norm() <= 1e-4 * (1.0 + r.a.norm()),
        "a {:?} vs {:?}",
        r.a,
        a_fd
    );
    Ok(())
}

proptest! {
    #[test]
    fn wall_force_is_along_the_normal_and_proportional_to_depth(
        point in vec3(-5.0, 5.0),
        normal in vec3(-1.0, 1.0).prop_filter("non-zero", |n| n.norm() > 1e-3),
        p in vec3(-5.0, 5.0),
        k in 10.0..5000.0f64,
    ) {
        let w = Wall::new(point, normal, k, 0.0).unwrap();
        let n = normal.normalize();
        let depth = (p - point).dot(&n);
        let f = w.force(&p, &Vector3::zeros());
        if depth <= 0.0 {
            prop_assert_eq!(f, Vector3::zeros());
        } else {
            prop_assert!(f.cross(&n).norm() <= 1e-9 * (1.0 + f.norm()));
            prop_assert!((f.dot(&n) - k * depth).abs() <= 1e-9 * (1.0 + k * depth));
        }
    }

    #[test]
    fn random_polylines_have_consistent_derivatives_and_pass_their_points(
        pts in proptest::collection::vec(vec3(-3.0, 3.0), 2..6),
        speed in 0.1..2.0f64,
        u in 0.0..1.0f64,
    ) {
        let path = Path::polyline(&pts, speed, 0.2).unwrap();
        let d = path.duration().unwrap();
        derivatives_consistent(&path, u * d)?;
        for (i, &t) in path.join_times().iter().enumerate() {
            let r = path.sample(t).unwrap();
            prop_assert!((r.p - pts[i]).norm() < 1e-9);
            prop_assert!(r.v.norm() < 1e-9);
        }
    }

    #[test]
    fn random_flattened_ellipses_and_sinusoids_have_consistent_derivatives(
        center in vec3(-3.0, 3.0),
        a in 0.1..2.0f64,
        b in 0.1..2.0f64,
        k in 0.1..8.0f64,
        omega in 0.1..3.0f64,
        ramp in 0.0..3.0f64,
        t in 0.01..20.0f64,
        amp in vec3(-1.0, 1.0),
    ) {
        let timing = PhaseTiming { phi0: 0.3, omega, ramp };
        let e = Periodic::new(
            Curve::FlattenedEllipse { center, a, b, flatness: k, e1: Vector3::x(), e2: Vector3::z() },
            timing,
            None,
        )
        .unwrap();
        derivatives_consistent(&e, t)?;
        let s = Periodic::new(
            Curve::Sinusoid { origin: center, advance: Vector3::new(0.2, 0.1, 0.0), amplitude: amp },
            timing,
            None,
        )
        .unwrap();
        derivatives_consistent(&s, t)?;
    }
}
