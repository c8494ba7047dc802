//! Laws of the pre-resolution composer (thesis §7.1).
use mm_core::{Composer, Reference, Split, TaskReference};
use mm_force::PreResolutionComposer;
use nalgebra::Vector3;

#[test]
fn pre_resolution_shifts_end_effector_reference_by_offset() {
    let mut c = PreResolutionComposer::new().unwrap();
    let r = TaskReference {
        p: Vector3::new(1.0, 2.0, 3.0),
        v: Vector3::new(0.1, 0.0, 0.0),
        a: Vector3::new(0.0, 0.2, 0.0),
    };
    let p_f = Vector3::new(0.01, -0.02, 0.03);
    let mut out = Reference::EndEffector(TaskReference::default());
    c.before_resolution(&Reference::EndEffector(r), &p_f, &mut out)
        .unwrap();
    match out {
        Reference::EndEffector(o) => {
            assert_eq!(o.p, r.p + p_f);
            assert_eq!((o.v, o.a), (r.v, r.a));
        }
        _ => panic!("kind changed"),
    }
}

#[test]
fn pre_resolution_separate_reference_moves_arm_by_offset_in_world() {
    let mut c = PreResolutionComposer::new().unwrap();
    let theta = 0.7f64;
    let arm = TaskReference::at_rest(Vector3::new(0.8, 0.1, 0.4));
    let base = TaskReference::at_rest(Vector3::new(2.0, -1.0, theta));
    let p_f = Vector3::new(0.05, -0.03, 0.02);
    let mut out = Reference::EndEffector(TaskReference::default());
    c.before_resolution(&Reference::Separate { arm, base }, &p_f, &mut out)
        .unwrap();
    let Reference::Separate { arm: a2, base: b2 } = out else {
        panic!("kind changed")
    };
    assert_eq!(b2, base);
    // world displacement of the EE = R_WB (Δp_AE)
    let d = a2.p - arm.p;
    let (s, co) = theta.sin_cos();
    let world = Vector3::new(co * d.x - s * d.y, s * d.x + co * d.y, d.z);
    assert!((world - p_f).amax() < 1e-15);
}

#[test]
fn pre_resolution_copies_split_and_rejects_nan() {
    let mut c = PreResolutionComposer::new().unwrap();
    let mut split = Split::default();
    split.arm.p = Vector3::new(1.0, 0.5, 0.0);
    split.rho.value = [1.0, 0.0, 0.0];
    let mut out = Split::default();
    c.after_resolution(&split, &Vector3::new(0.3, 0.3, 0.3), &mut out)
        .unwrap();
    assert_eq!(out, split);
    let r = Reference::EndEffector(TaskReference::default());
    let mut o = r;
    assert!(c
        .before_resolution(&r, &Vector3::new(f64::NAN, 0.0, 0.0), &mut o)
        .is_err());
    let bad = Reference::EndEffector(TaskReference::at_rest(Vector3::new(
        0.0,
        f64::INFINITY,
        0.0,
    )));
    assert!(c
        .before_resolution(&bad, &Vector3::zeros(), &mut o)
        .is_err());
    assert_eq!(o, r);
}
