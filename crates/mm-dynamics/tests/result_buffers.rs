//! Separate result buffers and the `_into` forms: results of different algorithms do not
//! overwrite one another, an `_into` call equals its buffered form bit for bit and leaves
//! the data's buffer alone, and a wrong output size is a clear error.
#![allow(non_snake_case)]

mod common;

use common::*;
use mm_core::MmError;
use mm_dynamics::*;
use mm_kinematics::tree::{FrameId, Model};
use nalgebra::{DMatrix, DVector, Vector3};

/// A state of `model` from `seed`.
fn state(model: &Model, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.nv();
    (
        vec_seeded(seed, model.nq(), -3.0, 3.0),
        vec_seeded(seed + 1, n, -2.0, 2.0),
        vec_seeded(seed + 2, n, -2.0, 2.0),
    )
}

fn tip(model: &Model) -> [FrameWrench; 1] {
    [FrameWrench::force(
        FrameId(model.frames().len() - 1),
        Vector3::new(3.0, -2.0, 5.0),
    )]
}

#[test]
fn results_of_all_algorithms_stay_readable_together_and_equal_fresh_evaluations() {
    for (name, model) in models() {
        let (q, v, a) = state(&model, 11);
        let mut d = DynamicsData::new(&model);
        rnea(&model, &mut d, &q, &v, &a).unwrap();
        gravity(&model, &mut d, &q).unwrap();
        coriolis_vector(&model, &mut d, &q, &v).unwrap();
        crba(&model, &mut d, &q).unwrap();
        coriolis_matrix(&model, &mut d, &q, &v).unwrap();
        aba(&model, &mut d, &q, &v, &a).unwrap();
        // Oracle: every algorithm alone on fresh data.
        let fresh = || DynamicsData::new(&model);
        assert_eq!(
            d.tau(),
            rnea(&model, &mut fresh(), &q, &v, &a).unwrap(),
            "{name}"
        );
        assert_eq!(d.g(), gravity(&model, &mut fresh(), &q).unwrap(), "{name}");
        assert_eq!(
            d.cv(),
            coriolis_vector(&model, &mut fresh(), &q, &v).unwrap(),
            "{name}"
        );
        assert_eq!(d.m(), crba(&model, &mut fresh(), &q).unwrap(), "{name}");
        assert_eq!(
            d.c(),
            coriolis_matrix(&model, &mut fresh(), &q, &v).unwrap(),
            "{name}"
        );
        assert_eq!(
            d.qdd(),
            aba(&model, &mut fresh(), &q, &v, &a).unwrap(),
            "{name}"
        );
        // And the buffers hold what the equation of motion ties together:
        // τ = M a + C v + G (Eq. 2.17).
        let a = DVector::from_column_slice(&a);
        let rebuilt = d.m() * &a + d.cv() + d.g();
        assert!(
            max_diff_v(d.tau(), &rebuilt) < 1e-9 * (1.0 + d.tau().amax()),
            "{name}"
        );
        assert!(
            max_diff_v(&(d.c() * DVector::from_column_slice(&v)), d.cv())
                < 1e-9 * (1.0 + d.cv().amax())
        );
    }
}

#[test]
fn forward_dynamics_crba_leaves_the_mass_matrix_of_crba_alone() {
    for (name, model) in models() {
        let (q, v, tau) = state(&model, 5);
        let mut d = DynamicsData::new(&model);
        let m = crba(&model, &mut d, &q).unwrap().clone();
        let (q2, v2, _) = state(&model, 77);
        forward_dynamics_crba(&model, &mut d, &q2, &v2, &tau).unwrap();
        assert_eq!(d.m(), &m, "{name}");
        // The solution still inverts M q̈ = τ − C v − G at (q2, v2).
        let qdd = d.qdd().clone();
        let tau_back = rnea(&model, &mut d, &q2, &v2, qdd.as_slice()).unwrap();
        let tau = DVector::from_column_slice(&tau);
        assert!(
            max_diff_v(tau_back, &tau) < 1e-8 * (1.0 + tau.amax()),
            "{name}"
        );
        let _ = v;
    }
}

/// Data with gravity along every axis (the planar tree moves in the x-y plane: no G(q) under
/// the default gravity along −z).
fn data(model: &Model) -> DynamicsData {
    DynamicsData::with_gravity(model, Vector3::new(1.0, -9.81, -9.81)).unwrap()
}

/// Runs `buffered` at state `s1` (filling the data's buffer), then `into` at state `s2`;
/// the caller's buffer must equal `buffered` at `s2` on fresh data bit for bit, and the data's
/// buffer must still hold the result at `s1`.
fn check_into<T: PartialEq + Clone + std::fmt::Debug>(
    name: &str,
    model: &Model,
    buffered: impl Fn(&mut DynamicsData, u64) -> T,
    read: impl Fn(&DynamicsData) -> T,
    into: impl Fn(&mut DynamicsData, u64, &mut T),
    mut out: T,
) {
    let mut d = data(model);
    let first = buffered(&mut d, 1);
    into(&mut d, 2, &mut out);
    assert_eq!(read(&d), first, "{name}: the data's buffer changed");
    let expect = buffered(&mut data(model), 2);
    assert_eq!(out, expect, "{name}: _into differs from the buffered form");
    assert_ne!(
        first, expect,
        "{name}: the two states should give different results"
    );
}

#[test]
fn into_forms_equal_buffered_forms_and_leave_the_data_buffers_alone() {
    for (name, model) in models() {
        let n = model.nv();
        let m = &model;
        let w = tip(m);
        let vec = || DVector::zeros(n);
        let mat = || DMatrix::zeros(n, n);
        let st = |s: u64| state(m, s * 10);
        check_into(
            &format!("{name} rnea"),
            m,
            |d, s| {
                let (q, v, a) = st(s);
                rnea(m, d, &q, &v, &a).unwrap().clone()
            },
            |d| d.tau().clone(),
            |d, s, out| {
                let (q, v, a) = st(s);
                rnea_into(m, d, &q, &v, &a, out).unwrap()
            },
            vec(),
        );
        check_into(
            &format!("{name} rnea_with_wrenches"),
            m,
            |d, s| {
                let (q, v, a) = st(s);
                rnea_with_wrenches(m, d, &q, &v, &a, &w).unwrap().clone()
            },
            |d| d.tau().clone(),
            |d, s, out| {
                let (q, v, a) = st(s);
                rnea_with_wrenches_into(m, d, &q, &v, &a, &w, out).unwrap()
            },
            vec(),
        );
        check_into(
            &format!("{name} gravity"),
            m,
            |d, s| gravity(m, d, &st(s).0).unwrap().clone(),
            |d| d.g().clone(),
            |d, s, out| gravity_into(m, d, &st(s).0, out).unwrap(),
            vec(),
        );
        check_into(
            &format!("{name} coriolis_vector"),
            m,
            |d, s| {
                let (q, v, _) = st(s);
                coriolis_vector(m, d, &q, &v).unwrap().clone()
            },
            |d| d.cv().clone(),
            |d, s, out| {
                let (q, v, _) = st(s);
                coriolis_vector_into(m, d, &q, &v, out).unwrap()
            },
            vec(),
        );
        check_into(
            &format!("{name} crba"),
            m,
            |d, s| crba(m, d, &st(s).0).unwrap().clone(),
            |d| d.m().clone(),
            |d, s, out| crba_into(m, d, &st(s).0, out).unwrap(),
            mat(),
        );
        check_into(
            &format!("{name} coriolis_matrix"),
            m,
            |d, s| {
                let (q, v, _) = st(s);
                coriolis_matrix(m, d, &q, &v).unwrap().clone()
            },
            |d| d.c().clone(),
            |d, s, out| {
                let (q, v, _) = st(s);
                coriolis_matrix_into(m, d, &q, &v, out).unwrap()
            },
            mat(),
        );
        check_into(
            &format!("{name} aba"),
            m,
            |d, s| {
                let (q, v, t) = st(s);
                aba(m, d, &q, &v, &t).unwrap().clone()
            },
            |d| d.qdd().clone(),
            |d, s, out| {
                let (q, v, t) = st(s);
                aba_into(m, d, &q, &v, &t, out).unwrap()
            },
            vec(),
        );
        check_into(
            &format!("{name} aba_with_wrenches"),
            m,
            |d, s| {
                let (q, v, t) = st(s);
                aba_with_wrenches(m, d, &q, &v, &t, &w).unwrap().clone()
            },
            |d| d.qdd().clone(),
            |d, s, out| {
                let (q, v, t) = st(s);
                aba_with_wrenches_into(m, d, &q, &v, &t, &w, out).unwrap()
            },
            vec(),
        );
        check_into(
            &format!("{name} forward_dynamics_crba"),
            m,
            |d, s| {
                let (q, v, t) = st(s);
                forward_dynamics_crba(m, d, &q, &v, &t).unwrap().clone()
            },
            |d| d.qdd().clone(),
            |d, s, out| {
                let (q, v, t) = st(s);
                forward_dynamics_crba_into(m, d, &q, &v, &t, out).unwrap()
            },
            vec(),
        );
    }
}

#[test]
fn into_forms_reject_wrong_output_sizes_and_write_nothing() {
    let model = mm_kinematics::robots::ur10();
    let mut d = DynamicsData::new(&model);
    let (q, v, a) = state(&model, 3);
    let w = tip(&model);
    let bad_len = |r: Result<(), MmError>| {
        assert_eq!(
            r,
            Err(MmError::DimensionMismatch {
                what: "out",
                expected: 6,
                got: 5
            })
        )
    };
    let mut short = DVector::from_element(5, 7.0);
    bad_len(rnea_into(&model, &mut d, &q, &v, &a, &mut short));
    bad_len(rnea_with_wrenches_into(
        &model, &mut d, &q, &v, &a, &w, &mut short,
    ));
    bad_len(gravity_into(&model, &mut d, &q, &mut short));
    bad_len(coriolis_vector_into(&model, &mut d, &q, &v, &mut short));
    bad_len(aba_into(&model, &mut d, &q, &v, &a, &mut short));
    bad_len(aba_with_wrenches_into(
        &model, &mut d, &q, &v, &a, &w, &mut short,
    ));
    bad_len(forward_dynamics_crba_into(
        &model, &mut d, &q, &v, &a, &mut short,
    ));
    assert!(short.iter().all(|&x| x == 7.0));
    let mut rows = DMatrix::from_element(5, 6, 7.0);
    let mut cols = DMatrix::from_element(6, 7, 7.0);
    let rows_err = Err(MmError::DimensionMismatch {
        what: "out.rows",
        expected: 6,
        got: 5,
    });
    let cols_err = Err(MmError::DimensionMismatch {
        what: "out.cols",
        expected: 6,
        got: 7,
    });
    assert_eq!(crba_into(&model, &mut d, &q, &mut rows), rows_err);
    assert_eq!(crba_into(&model, &mut d, &q, &mut cols), cols_err);
    assert_eq!(
        coriolis_matrix_into(&model, &mut d, &q, &v, &mut rows),
        rows_err
    );
    assert_eq!(
        coriolis_matrix_into(&model, &mut d, &q, &v, &mut cols),
        cols_err
    );
    assert!(rows.iter().chain(cols.iter()).all(|&x| x == 7.0));
    // Bad inputs are reported before the output is looked at.
    assert!(matches!(
        rnea_into(&model, &mut d, &q[1..], &v, &a, &mut short),
        Err(MmError::DimensionMismatch { what: "q", .. })
    ));
}
