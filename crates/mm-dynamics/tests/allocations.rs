//! Every tree algorithm and the planar model allocate nothing per call after construction.
use mm_core::testing::{count_allocations, CountingAlloc};
use mm_core::{Dynamics, DynamicsWorkspace};
use mm_dynamics::*;
use mm_kinematics::tree::FrameId;
use nalgebra::{DMatrix, DVector, Vector3};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn check(name: &str, mut f: impl FnMut()) {
    f(); // warm-up
    let n = count_allocations(&mut f);
    assert_eq!(n, 0, "{name} allocated {n} times");
}

#[test]
fn tree_algorithms_allocate_nothing() {
    for model in [
        mm_kinematics::robots::ur10(),
        mm_kinematics::robots::ridgeback_ur10(),
    ] {
        let n = model.nv();
        let mut d = DynamicsData::new(&model);
        let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.5).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.1 * i as f64 + 0.2).collect();
        let a: Vec<f64> = (0..n).map(|i| -0.2 * i as f64).collect();
        let w = [FrameWrench::force(
            FrameId(model.frames().len() - 1),
            Vector3::new(1.0, 2.0, 3.0),
        )];
        check("rnea", || {
            rnea(&model, &mut d, &q, &v, &a).unwrap();
        });
        check("rnea_with_wrenches", || {
            rnea_with_wrenches(&model, &mut d, &q, &v, &a, &w).unwrap();
        });
        check("gravity", || {
            gravity(&model, &mut d, &q).unwrap();
        });
        check("coriolis_vector", || {
            coriolis_vector(&model, &mut d, &q, &v).unwrap();
        });
        check("coriolis_matrix", || {
            coriolis_matrix(&model, &mut d, &q, &v).unwrap();
        });
        check("crba", || {
            crba(&model, &mut d, &q).unwrap();
        });
        check("aba", || {
            aba(&model, &mut d, &q, &v, &a).unwrap();
        });
        check("aba_with_wrenches", || {
            aba_with_wrenches(&model, &mut d, &q, &v, &a, &w).unwrap();
        });
        check("forward_dynamics_crba", || {
            forward_dynamics_crba(&model, &mut d, &q, &v, &a).unwrap();
        });
        let (mut out_v, mut out_m) = (DVector::zeros(n), DMatrix::zeros(n, n));
        check("_into forms", || {
            rnea_into(&model, &mut d, &q, &v, &a, &mut out_v).unwrap();
            rnea_with_wrenches_into(&model, &mut d, &q, &v, &a, &w, &mut out_v).unwrap();
            gravity_into(&model, &mut d, &q, &mut out_v).unwrap();
            coriolis_vector_into(&model, &mut d, &q, &v, &mut out_v).unwrap();
            aba_into(&model, &mut d, &q, &v, &a, &mut out_v).unwrap();
            aba_with_wrenches_into(&model, &mut d, &q, &v, &a, &w, &mut out_v).unwrap();
            forward_dynamics_crba_into(&model, &mut d, &q, &v, &a, &mut out_v).unwrap();
            crba_into(&model, &mut d, &q, &mut out_m).unwrap();
            coriolis_matrix_into(&model, &mut d, &q, &v, &mut out_m).unwrap();
        });
        let (mut short, mut wide) = (DVector::zeros(n - 1), DMatrix::zeros(n, n + 1));
        check("_into size errors", || {
            assert!(rnea_into(&model, &mut d, &q, &v, &a, &mut short).is_err());
            assert!(crba_into(&model, &mut d, &q, &mut wide).is_err());
        });
        check("energies", || {
            kinetic_energy(&model, &mut d, &q, &v).unwrap();
            potential_energy(&model, &mut d, &q).unwrap();
        });
        check("errors", || {
            assert!(rnea(&model, &mut d, &q[1..], &v, &a).is_err());
        });
        let mut dd = DerivativesData::new(&model);
        check("rnea_derivatives", || {
            rnea_derivatives(&model, &mut dd, &q, &v, &a).unwrap();
        });
        check("aba_derivatives", || {
            aba_derivatives(&model, &mut dd, &q, &v, &a).unwrap();
        });
        check("derivative errors", || {
            assert!(rnea_derivatives(&model, &mut dd, &q[1..], &v, &a).is_err());
            assert!(aba_derivatives(&model, &mut dd, &q, &v, &a[1..]).is_err());
        });
    }
}

#[test]
fn tree_dynamics_and_planar_model_allocate_nothing() {
    let model = mm_kinematics::robots::ridgeback_ur10();
    let n = model.nv();
    let perm: Vec<usize> = (0..n).rev().collect();
    let mut td = TreeDynamics::new(model, DEFAULT_GRAVITY_W)
        .unwrap()
        .with_permutation(&perm)
        .unwrap();
    let q = vec![0.3; n];
    let v = vec![-0.2; n];
    let mut m = DMatrix::zeros(n, n);
    let mut c = DVector::zeros(n);
    let mut g = DVector::zeros(n);
    let mut out = DVector::zeros(n);
    let mut ws = DynamicsWorkspace::new(n);
    check("TreeDynamics", || {
        td.mass_matrix(&q, &mut m).unwrap();
        td.coriolis(&q, &v, &mut c).unwrap();
        td.gravity(&q, &mut g).unwrap();
        td.inverse_dynamics(&q, &v, &v, &mut out).unwrap();
        td.forward_dynamics_aba(&q, &v, &v, &mut out).unwrap();
        td.forward_dynamics(&q, &v, &v, out.as_mut_slice(), &mut ws)
            .unwrap();
    });
    let mut p = PlanarDynamics::default();
    let (mut m3, mut c3, mut g3) = (DMatrix::zeros(3, 3), DVector::zeros(3), DVector::zeros(3));
    let mut ws3 = DynamicsWorkspace::new(3);
    check("PlanarDynamics", || {
        p.mass_matrix(&[0.1, 0.2, 0.3], &mut m3).unwrap();
        p.coriolis(&[0.1, 0.2, 0.3], &[1.0, 2.0, 3.0], &mut c3)
            .unwrap();
        p.gravity(&[0.1, 0.2, 0.3], &mut g3).unwrap();
        let q = Vector3::new(0.1, 0.2, 0.3);
        std::hint::black_box(p.coriolis_matrix3(&q, &q));
        std::hint::black_box(p.forward_dynamics3(&q, &q, &q).unwrap());
        let mut a = [0.0; 3];
        p.forward_dynamics(
            &[0.1, 0.2, 0.3],
            &[1.0, 2.0, 3.0],
            &[4.0, 5.0, 6.0],
            &mut a,
            &mut ws3,
        )
        .unwrap();
        std::hint::black_box(a);
    });
}

/// Every generic algorithm in the scalar `T` on UR10 and Ridgeback + UR10, after one
/// warm-up call: no allocation.
fn generic_algorithms_allocate_nothing<T: mm_kinematics::Real>(label: &str, of: impl Fn(f64) -> T) {
    for model in [
        mm_kinematics::robots::ur10(),
        mm_kinematics::robots::ridgeback_ur10(),
    ] {
        let n = model.nv();
        let mut d = DynamicsData::<T>::for_model(&model);
        let q: Vec<T> = (0..n).map(|i| of(0.3 * i as f64 - 0.5)).collect();
        let v: Vec<T> = (0..n).map(|i| of(0.1 * i as f64 + 0.2)).collect();
        let a: Vec<T> = (0..n).map(|i| of(-0.2 * i as f64)).collect();
        let w = [FrameWrench::force(
            FrameId(model.frames().len() - 1),
            Vector3::new(1.0, 2.0, 3.0),
        )];
        let (mut out_v, mut out_m) = (DVector::<T>::zeros(n), DMatrix::<T>::zeros(n, n));
        let mut kin = mm_kinematics::tree::Data::<T>::for_model(&model);
        let ee = model.default_ee().unwrap();
        check(label, || {
            rnea(&model, &mut d, &q, &v, &a).unwrap();
            rnea_with_wrenches(&model, &mut d, &q, &v, &a, &w).unwrap();
            gravity(&model, &mut d, &q).unwrap();
            coriolis_vector(&model, &mut d, &q, &v).unwrap();
            coriolis_matrix(&model, &mut d, &q, &v).unwrap();
            crba(&model, &mut d, &q).unwrap();
            aba(&model, &mut d, &q, &v, &a).unwrap();
            aba_with_wrenches(&model, &mut d, &q, &v, &a, &w).unwrap();
            forward_dynamics_crba(&model, &mut d, &q, &v, &a).unwrap();
            rnea_into(&model, &mut d, &q, &v, &a, &mut out_v).unwrap();
            crba_into(&model, &mut d, &q, &mut out_m).unwrap();
            kinetic_energy(&model, &mut d, &q, &v).unwrap();
            potential_energy(&model, &mut d, &q).unwrap();
            mm_kinematics::tree::fk(&model, &mut kin, &q).unwrap();
            mm_kinematics::tree::frame_jacobian(&model, &mut kin, &q, ee).unwrap();
            mm_kinematics::tree::frame_jdot_v(&model, &mut kin, &q, &v, ee).unwrap();
            assert!(rnea(&model, &mut d, &q[1..], &v, &a).is_err());
        });
    }
    let p = PlanarDynamics::default();
    let x = Vector3::new(of(0.1), of(0.2), of(0.3));
    check(label, || {
        std::hint::black_box(p.inverse_dynamics3(&x, &x, &x));
        std::hint::black_box(p.coriolis_matrix3(&x, &x));
        std::hint::black_box(p.forward_dynamics3(&x, &x, &x).unwrap());
    });
}

#[test]
fn f32_and_dual_instantiations_allocate_nothing() {
    generic_algorithms_allocate_nothing::<f32>("f32", |x| x as f32);
    generic_algorithms_allocate_nothing::<mm_kinematics::num_dual::Dual64>("Dual64", |x| {
        mm_kinematics::num_dual::Dual64::new(x, 1.0)
    });
}
