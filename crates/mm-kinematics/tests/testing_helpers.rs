//! The public test helpers of feature `testing`: each one accepts correct kinematics and
//! rejects deliberately wrong ones, and the strategies respect the joint limits.

use mm_core::{Kinematics, MmError};
use mm_kinematics::robots::{ridgeback_ur10, ur10};
use mm_kinematics::testing::{
    arb_configuration, arb_model_state, arb_velocity, check_all_frames_jacobian_fd,
    check_all_frames_jdot_v_fd, check_ik_round_trip, check_jacobian_fd, check_jdot_v_fd,
    configuration_ranges, fd_jacobian, RoundTripTarget, UNLIMITED_PRISMATIC_RANGE,
    UNLIMITED_REVOLUTE_RANGE,
};
use mm_kinematics::tree::{IkError, IkOptions, Model, TreeKinematics};
use mm_kinematics::{MobileTree, PlanarModel, SpatialModel};
use nalgebra::{DMatrix, Isometry3, Vector6};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;

const Q6: [f64; 6] = [0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
const V6: [f64; 6] = [0.5, -1.0, 1.5, 0.7, -2.0, 1.1];
const H: f64 = 1e-6;

/// How [`Corrupt`] breaks the kinematics it wraps.
#[derive(Clone, Copy)]
enum Fault {
    /// Adds `delta` to J[row, col].
    JacobianEntry(usize, usize, f64),
    /// Returns [angular; linear] instead of [linear; angular].
    SwappedRows,
    /// Returns J̇v = 0.
    NoJdot,
    /// Drops the angular half of J̇v.
    NoAngularJdot,
    /// Claims one more position coordinate than velocity coordinates.
    ExtraCoordinate,
}

struct Corrupt<K> {
    inner: K,
    fault: Fault,
}

impl<K: Kinematics> Kinematics for Corrupt<K> {
    fn nq(&self) -> usize {
        match self.fault {
            Fault::ExtraCoordinate => self.inner.nq() + 1,
            _ => self.inner.nq(),
        }
    }
    fn nv(&self) -> usize {
        self.inner.nv()
    }
    fn ee_pose(&mut self, q: &[f64], x: &mut Isometry3<f64>) -> Result<(), MmError> {
        self.inner.ee_pose(q, x)
    }
    fn ee_jacobian(&mut self, q: &[f64], j: &mut DMatrix<f64>) -> Result<(), MmError> {
        self.inner.ee_jacobian(q, j)?;
        match self.fault {
            Fault::JacobianEntry(r, c, d) => j[(r, c)] += d,
            Fault::SwappedRows => {
                for r in 0..3 {
                    j.swap_rows(r, r + 3);
                }
            }
            _ => {}
        }
        Ok(())
    }
    fn ee_jdot_v(&mut self, q: &[f64], v: &[f64], a: &mut Vector6<f64>) -> Result<(), MmError> {
        self.inner.ee_jdot_v(q, v, a)?;
        match self.fault {
            Fault::NoJdot => *a = Vector6::zeros(),
            Fault::NoAngularJdot => a.fixed_rows_mut::<3>(3).fill(0.0),
            _ => {}
        }
        Ok(())
    }
}

fn ur10_kin() -> TreeKinematics {
    TreeKinematics::with_default_ee(ur10()).unwrap()
}

#[test]
fn jacobian_check_accepts_every_kinematics_of_the_crate() {
    assert!(check_jacobian_fd(&mut ur10_kin(), &Q6, H).unwrap() < 1e-8);
    let mut planar = PlanarModel::default();
    assert!(check_jacobian_fd(&mut planar, &[0.4, -0.9, 1.3], H).unwrap() < 1e-7);
    let mut spatial = SpatialModel::default();
    let q = [0.3, -0.8, 1.1, 0.5, -0.2, 0.7];
    assert!(check_jacobian_fd(&mut spatial, &q, H).unwrap() < 1e-8);
    let mut mobile = MobileTree::ridgeback_ur10().unwrap();
    let q9 = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    assert!(check_jacobian_fd(&mut mobile, &q9, H).unwrap() < 1e-8);
}

#[test]
fn jacobian_check_detects_a_wrong_entry_and_swapped_rows() {
    for (fault, at_least) in [
        (Fault::JacobianEntry(2, 4, 1e-4), 0.9e-4),
        (Fault::JacobianEntry(5, 0, -0.3), 0.29),
        (Fault::SwappedRows, 0.1),
    ] {
        let mut k = Corrupt {
            inner: ur10_kin(),
            fault,
        };
        let e = check_jacobian_fd(&mut k, &Q6, H).unwrap();
        assert!(e >= at_least, "error {e:e} < {at_least:e}");
    }
}

#[test]
fn fd_jacobian_of_a_revolute_base_joint_is_its_closed_form_column() {
    // The UR10's first joint turns about world z through the origin: column 0 is
    // [ẑ × p; ẑ] = [(−p_y, p_x, 0); (0, 0, 1)].
    let mut k = ur10_kin();
    let fd = fd_jacobian(&mut k, &Q6, H).unwrap();
    let mut x = Isometry3::identity();
    k.ee_pose(&Q6, &mut x).unwrap();
    let p = x.translation.vector;
    let expect = [-p.y, p.x, 0.0, 0.0, 0.0, 1.0];
    for r in 0..6 {
        assert!((fd[(r, 0)] - expect[r]).abs() < 1e-8, "row {r}");
    }
}

#[test]
fn jdot_check_accepts_correct_terms_and_detects_missing_ones() {
    assert!(check_jdot_v_fd(&mut ur10_kin(), &Q6, &V6, H).unwrap() < 1e-6);
    let mut mobile = MobileTree::ridgeback_ur10().unwrap();
    let q9 = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let v9 = [0.4, -0.3, 1.2, 0.5, -1.0, 1.5, 0.7, -2.0, 1.1];
    assert!(check_jdot_v_fd(&mut mobile, &q9, &v9, H).unwrap() < 1e-6);
    for fault in [Fault::NoJdot, Fault::NoAngularJdot] {
        let mut k = Corrupt {
            inner: ur10_kin(),
            fault,
        };
        let e = check_jdot_v_fd(&mut k, &Q6, &V6, H).unwrap();
        assert!(e > 0.1, "missing term not detected: {e:e}");
    }
}

#[test]
fn fd_checks_reject_bad_input_with_errors() {
    let mut k = ur10_kin();
    assert!(matches!(
        check_jacobian_fd(&mut k, &Q6[..5], H),
        Err(MmError::DimensionMismatch { what: "q", .. })
    ));
    assert!(matches!(
        check_jacobian_fd(&mut k, &Q6, 0.0),
        Err(MmError::InvalidParameter { name: "h", .. })
    ));
    let mut q = Q6;
    q[3] = f64::NAN;
    assert!(matches!(
        check_jacobian_fd(&mut k, &q, H),
        Err(MmError::NonFinite {
            what: "q",
            index: 3
        })
    ));
    assert!(check_jdot_v_fd(&mut k, &Q6, &V6[..4], H).is_err());
    let mut extra = Corrupt {
        inner: ur10_kin(),
        fault: Fault::ExtraCoordinate,
    };
    assert!(matches!(
        check_jacobian_fd(&mut extra, &[0.0; 7], H),
        Err(MmError::Unsupported(_))
    ));
}

#[test]
fn ik_round_trip_reaches_ur10_poses_and_reports_failure_as_an_error() {
    let m = ur10();
    let ee = m.default_ee().unwrap();
    let offset = [0.2, -0.1, 0.15, -0.2, 0.1, 0.2];
    let opts = IkOptions::default();
    let r = check_ik_round_trip(&m, ee, RoundTripTarget::Pose, &Q6, &offset, &opts).unwrap();
    assert!(
        r.position_error < 1e-9 && r.orientation_error < 1e-9,
        "{r:?}"
    );
    assert!(r.iterations > 0);
    let r = check_ik_round_trip(&m, ee, RoundTripTarget::Position, &Q6, &offset, &opts).unwrap();
    assert!(r.position_error < 1e-9, "{r:?}");
    // One iteration from a far start does not converge: an error, not a false success.
    let one = IkOptions {
        max_iterations: 1,
        ..IkOptions::default()
    };
    let far = [1.0; 6];
    assert!(matches!(
        check_ik_round_trip(&m, ee, RoundTripTarget::Pose, &Q6, &far, &one),
        Err(IkError::NotConverged { .. })
    ));
    assert!(matches!(
        check_ik_round_trip(&m, ee, RoundTripTarget::Pose, &Q6, &far[..2], &opts),
        Err(IkError::Input(MmError::DimensionMismatch { .. }))
    ));
}

const KINDS: &str = r#"<robot name="kinds">
  <link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <link name="l5"/><link name="l6"/>
  <joint name="rev" type="revolute"><parent link="l0"/><child link="l1"/>
    <limit lower="-0.5" upper="1.0" velocity="3"/></joint>
  <joint name="cont" type="continuous"><parent link="l1"/><child link="l2"/>
    <limit lower="-9" upper="9" velocity="0.5"/></joint>
  <joint name="pri" type="prismatic"><parent link="l2"/><child link="l3"/>
    <limit lower="0.1" upper="0.4"/></joint>
  <joint name="pri_free" type="prismatic"><parent link="l3"/><child link="l4"/></joint>
  <joint name="rev_low" type="revolute"><parent link="l4"/><child link="l5"/>
    <limit lower="0.2"/></joint>
  <joint name="pri_high" type="prismatic"><parent link="l5"/><child link="l6"/>
    <limit upper="-0.3"/></joint>
</robot>"#;

#[test]
fn configuration_ranges_follow_joint_types_and_limits() {
    let m = Model::from_urdf_str(KINDS, "kinds.urdf").unwrap();
    let r = configuration_ranges(&m);
    let (w_r, w_p) = (UNLIMITED_REVOLUTE_RANGE, UNLIMITED_PRISMATIC_RANGE);
    assert_eq!(
        r,
        [
            (-0.5, 1.0),
            (-w_r, w_r), // continuous: the URDF limits do not apply
            (0.1, 0.4),
            (-w_p, w_p),
            (0.2, 0.2 + w_r),
            (-0.3 - w_p, -0.3),
        ]
    );
    // Velocities: the URDF limit where given, else the default speed.
    let mut runner = TestRunner::deterministic();
    let strat = arb_velocity(&m, 7.0);
    let bounds = [3.0, 0.5, 7.0, 7.0, 7.0, 7.0];
    let mut reached = [0.0f64; 6];
    for _ in 0..200 {
        let v = strat.new_tree(&mut runner).unwrap().current();
        for k in 0..6 {
            assert!(v[k].abs() <= bounds[k], "v[{k}] = {}", v[k]);
            reached[k] = reached[k].max(v[k].abs());
        }
    }
    // The samples spread over the range (not stuck at a point).
    for k in 0..6 {
        assert!(
            reached[k] > 0.8 * bounds[k],
            "v[{k}] reached only {}",
            reached[k]
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn sampled_states_have_the_model_sizes_and_respect_the_limits(
        (m, q, v) in arb_model_state(10)
    ) {
        prop_assert_eq!(q.len(), m.nq());
        prop_assert_eq!(v.len(), m.nv());
        for b in m.bodies() {
            let x = q[b.idx_q()];
            let l = b.limits();
            prop_assert!(l.lower.is_none_or(|lo| x >= lo) && l.upper.is_none_or(|hi| x <= hi));
            prop_assert!(l.velocity.is_none_or(|s| v[b.idx_v()].abs() <= s));
        }
    }

    #[test]
    fn ur10_configurations_stay_inside_the_urdf_limits(q in arb_configuration(&ur10())) {
        for (b, x) in ur10().bodies().iter().zip(&q) {
            prop_assert!(*x >= b.limits().lower.unwrap() && *x <= b.limits().upper.unwrap());
        }
    }

    #[test]
    fn all_frames_checks_accept_random_trees((m, q, v) in arb_model_state(10)) {
        let ej = check_all_frames_jacobian_fd(&m, &q, H).unwrap();
        prop_assert!(ej < 1e-6, "Jacobian error {:e}", ej);
        let ea = check_all_frames_jdot_v_fd(&m, &q, &v, H).unwrap();
        prop_assert!(ea < 1e-4, "J̇v error {:e}", ea);
    }
}

#[test]
fn all_frames_checks_cover_the_mobile_robot() {
    let m = ridgeback_ur10();
    let q = [1.5, -0.7, 0.9, 0.3, -1.2, 0.8, 0.1, -0.5, 2.0];
    let v = [0.4, -0.3, 1.2, 0.5, -1.0, 1.5, 0.7, -2.0, 1.1];
    assert!(check_all_frames_jacobian_fd(&m, &q, H).unwrap() < 1e-8);
    assert!(check_all_frames_jdot_v_fd(&m, &q, &v, H).unwrap() < 1e-6);
}
