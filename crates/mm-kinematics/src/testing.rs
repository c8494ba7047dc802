//! Test helpers for this crate and its users (feature `testing`).
//!
//! * [`random_urdf`] / [`arb_urdf`] / [`arb_model`]: random valid URDF trees (random
//!   depth and branching, revolute/continuous/prismatic/fixed joints, axis-aligned and
//!   general non-unit axes, random `<origin xyz rpy>` placements, random full inertia
//!   tensors with rotated `<inertial><origin>`), deterministic in a seed.
//! * [`configuration_ranges`], [`arb_configuration`], [`arb_velocity`],
//!   [`arb_model_state`]: proptest strategies of configurations that respect each joint's
//!   type and position limits, and of velocities within the velocity limits.
//! * Consistency checks of any [`Kinematics`] (the differential kinematics `v = J(q) q̇`
//!   of thesis §2.1.2 and the `J̇ q̇` term of Eq. (2.11)):
//!   [`check_jacobian_fd`] (J against central differences of the forward kinematics),
//!   [`check_jdot_v_fd`] (J̇v against the central difference of J along v), their
//!   all-frames forms for a tree [`check_all_frames_jacobian_fd`] /
//!   [`check_all_frames_jdot_v_fd`], and [`check_ik_round_trip`] (IK from a perturbed
//!   start reaches the FK pose of a configuration).
//! * [`max_abs_diff`] / [`assert_close`]: element-wise comparison of nalgebra matrices
//!   (the `approx` version of the workspace is not the one nalgebra implements).
//!
//! These helpers are for tests: they allocate freely.
#![allow(non_snake_case)]

use crate::algebra::log3;
use crate::tree::{
    fk_frame, solve_ik, Data, FrameId, IkError, IkOptions, IkTarget, Joint, Model, TreeKinematics,
};
use mm_core::{Kinematics, MmError};
use nalgebra::{DMatrix, Dim, Isometry3, Matrix, Matrix3, Storage, Vector3, Vector6};
use proptest::prelude::*;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::sync::Arc;

/// Largest absolute element-wise difference of two matrices of the same shape
/// (`+inf` if the shapes differ or an entry is NaN).
pub fn max_abs_diff<R: Dim, C: Dim, S1, S2, R2: Dim, C2: Dim>(
    a: &Matrix<f64, R, C, S1>,
    b: &Matrix<f64, R2, C2, S2>,
) -> f64
where
    S1: Storage<f64, R, C>,
    S2: Storage<f64, R2, C2>,
{
    if a.shape() != b.shape() {
        return f64::INFINITY;
    }
    let mut m = 0.0_f64;
    for (x, y) in a.iter().zip(b.iter()) {
        let d = (x - y).abs();
        if d.is_nan() {
            return f64::INFINITY;
        }
        m = m.max(d);
    }
    m
}

/// Panics (with both matrices in the message) unless `max_abs_diff(a, b) <= tol`.
#[track_caller]
pub fn assert_close<R: Dim, C: Dim, S1, S2, R2: Dim, C2: Dim>(
    a: &Matrix<f64, R, C, S1>,
    b: &Matrix<f64, R2, C2, S2>,
    tol: f64,
) where
    S1: Storage<f64, R, C> + std::fmt::Debug,
    S2: Storage<f64, R2, C2> + std::fmt::Debug,
{
    let d = max_abs_diff(a, b);
    assert!(
        d <= tol,
        "matrices differ by {d:e} > {tol:e}:\n left: {a}\nright: {b}"
    );
}

/// A small deterministic generator (SplitMix64).
#[derive(Debug, Clone)]
pub struct SplitMix(u64);

impl SplitMix {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// Uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

fn rpy_to_matrix(r: f64, p: f64, y: f64) -> Matrix3<f64> {
    crate::algebra::rpy_to_matrix(r, p, y)
}

/// A random valid URDF with `n_links ≥ 1` links (so at most `n_links − 1` movable
/// joints), deterministic in `seed`.
///
/// Each non-root link k gets a parent among the earlier links (the previous one with
/// probability ½: deep chains; else uniform: branching), a joint that is `fixed` (20 %),
/// `prismatic` (20 %), `continuous` (20 %) or `revolute` (40 %), an axis that is ±x/±y/±z
/// (40 %) or a random non-unit vector, and a random `<origin xyz rpy>`. 85 % of the links
/// have an inertial: mass in [0.1, 5) kg, a rotated `<inertial><origin>` and a full
/// (rotated box) inertia tensor. Joint elements appear in shuffled file order.
pub fn random_urdf(seed: u64, n_links: usize) -> String {
    let n = n_links.max(1);
    let mut rng = SplitMix::new(seed);
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>\n<robot name=\"random_{seed}\">");
    for k in 0..n {
        if rng.unit() < 0.85 {
            let mass = rng.uniform(0.1, 5.0);
            let (dx, dy, dz) = (
                rng.uniform(0.02, 0.6),
                rng.uniform(0.02, 0.6),
                rng.uniform(0.02, 0.6),
            );
            let d = Vector3::new(dy * dy + dz * dz, dx * dx + dz * dz, dx * dx + dy * dy)
                * (mass / 12.0);
            let r = rpy_to_matrix(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.5, 1.5),
                rng.uniform(-3.0, 3.0),
            );
            let i = r * Matrix3::from_diagonal(&d) * r.transpose();
            let _ = writeln!(
                s,
                "  <link name=\"l{k}\">\n    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\n      <mass value=\"{mass}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>\n  </link>",
                rng.uniform(-0.3, 0.3),
                rng.uniform(-0.3, 0.3),
                rng.uniform(-0.3, 0.3),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.5, 1.5),
                rng.uniform(-3.0, 3.0),
                i[(0, 0)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 1)],
                i[(1, 2)],
                i[(2, 2)],
            );
        } else {
            let _ = writeln!(s, "  <link name=\"l{k}\"/>");
        }
    }
    let mut joints: Vec<String> = Vec::new();
    for k in 1..n {
        let parent = if rng.unit() < 0.5 {
            k - 1
        } else {
            rng.below(k)
        };
        let u = rng.unit();
        let ty = if u < 0.2 {
            "fixed"
        } else if u < 0.4 {
            "prismatic"
        } else if u < 0.6 {
            "continuous"
        } else {
            "revolute"
        };
        let axis = if rng.unit() < 0.4 {
            let mut a = [0.0; 3];
            a[rng.below(3)] = if rng.unit() < 0.5 { 1.0 } else { -1.0 };
            a
        } else {
            let scale = rng.uniform(0.3, 3.0);
            [
                rng.uniform(-1.0, 1.0) * scale,
                rng.uniform(-1.0, 1.0) * scale,
                rng.uniform(-1.0, 1.0) * scale + 0.05,
            ]
        };
        let mut j = String::new();
        let _ = write!(
            j,
            "  <joint name=\"j{k}\" type=\"{ty}\">\n    <parent link=\"l{parent}\"/>\n    <child link=\"l{k}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\n    <axis xyz=\"{} {} {}\"/>\n",
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.5, 0.5),
            rng.uniform(-3.1, 3.1),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.1, 3.1),
            axis[0],
            axis[1],
            axis[2]
        );
        if ty == "revolute" || ty == "prismatic" {
            let _ = writeln!(
                j,
                "    <limit lower=\"-3\" upper=\"3\" effort=\"100\" velocity=\"2\"/>"
            );
        }
        j.push_str("  </joint>");
        joints.push(j);
    }
    // Shuffle the joint elements (Fisher-Yates).
    for i in (1..joints.len()).rev() {
        let k = rng.below(i + 1);
        joints.swap(i, k);
    }
    for j in joints {
        let _ = writeln!(s, "{j}");
    }
    s.push_str("</robot>\n");
    s
}

/// A proptest strategy of random URDFs with 1 to `max_links` links (see [`random_urdf`]).
pub fn arb_urdf(max_links: usize) -> impl Strategy<Value = String> {
    (any::<u64>(), 1..=max_links.max(1)).prop_map(|(seed, n)| random_urdf(seed, n))
}

/// A proptest strategy of random models (see [`random_urdf`]), with the seed-derived
/// source name `random_<seed>.urdf`.
pub fn arb_model(max_links: usize) -> impl Strategy<Value = crate::tree::Model> {
    arb_urdf(max_links).prop_map(|text| {
        crate::tree::Model::from_urdf_str(&text, "random.urdf")
            .expect("random_urdf generates valid URDF")
    })
}

/// Half-width (rad) of the sampled range of a revolute joint without position limits
/// (URDF `continuous`, or `revolute` without `<limit lower upper>`): `[−2π, 2π]`, so every
/// angle is reached and wrapping is exercised.
pub const UNLIMITED_REVOLUTE_RANGE: f64 = 2.0 * PI;

/// Half-width (m) of the sampled range of a prismatic joint without position limits.
pub const UNLIMITED_PRISMATIC_RANGE: f64 = 1.0;

/// The sampled interval `[lo, hi]` of every position coordinate of `model`, indexed by
/// `idx_q`: the URDF limits where both are given; one limit and a range of
/// [`UNLIMITED_REVOLUTE_RANGE`] (rad) or [`UNLIMITED_PRISMATIC_RANGE`] (m) beyond it where
/// only one is; `[−2π, 2π]` for unlimited revolute (continuous) joints and `[−1, 1]` m for
/// unlimited prismatic ones.
pub fn configuration_ranges(model: &Model) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); model.nq()];
    for b in model.bodies() {
        let w = match b.joint() {
            Joint::Prismatic { .. } => UNLIMITED_PRISMATIC_RANGE,
            _ => UNLIMITED_REVOLUTE_RANGE,
        };
        let l = b.limits();
        out[b.idx_q()] = match (l.lower, l.upper) {
            (Some(lo), Some(hi)) => (lo, hi),
            (Some(lo), None) => (lo, lo + w),
            (None, Some(hi)) => (hi - w, hi),
            (None, None) => (-w, w),
        };
    }
    out
}

/// Uniform samples of `[lo, hi]` per entry (a point interval gives that point).
fn arb_box(ranges: Vec<(f64, f64)>) -> impl Strategy<Value = Vec<f64>> {
    ranges
        .into_iter()
        .map(|(lo, hi)| (0.0..=1.0f64).prop_map(move |u| lo + u * (hi - lo)))
        .collect::<Vec<_>>()
}

/// A proptest strategy of configurations `q` (len `nq`) of `model`, each coordinate
/// uniform in its [`configuration_ranges`] interval (inside the joint limits).
pub fn arb_configuration(model: &Model) -> impl Strategy<Value = Vec<f64>> {
    arb_box(configuration_ranges(model))
}

/// A proptest strategy of velocities `v` (len `nv`) of `model`: each coordinate uniform in
/// `[−b, b]`, `b` = the joint's URDF velocity limit (rad/s or m/s) where given, else
/// `default_speed`.
pub fn arb_velocity(model: &Model, default_speed: f64) -> impl Strategy<Value = Vec<f64>> {
    let mut ranges = vec![(0.0, 0.0); model.nv()];
    for b in model.bodies() {
        let s = b.limits().velocity.unwrap_or(default_speed).abs();
        ranges[b.idx_v()] = (-s, s);
    }
    arb_box(ranges)
}

/// A proptest strategy of random models (see [`arb_model`]) with a configuration from
/// [`arb_configuration`] and a velocity from [`arb_velocity`] (2 rad/s or m/s where the
/// URDF gives no velocity limit).
pub fn arb_model_state(max_links: usize) -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    arb_model(max_links).prop_flat_map(|m| {
        let q = arb_configuration(&m);
        let v = arb_velocity(&m, 2.0);
        (Just(m), q, v)
    })
}

/// Errors unless a finite-difference step over `q` makes sense for `kin`.
fn check_fd_input<K: Kinematics + ?Sized>(kin: &K, q: &[f64], h: f64) -> Result<(), MmError> {
    if kin.nq() != kin.nv() {
        return Err(MmError::Unsupported(
            "finite differences over q need nq == nv",
        ));
    }
    mm_core::validate::check_vec("q", q, kin.nq())?;
    mm_core::validate::check_positive("h", h)
}

fn rotation(x: &Isometry3<f64>) -> Matrix3<f64> {
    x.rotation.to_rotation_matrix().into_inner()
}

/// The central-difference Jacobian (6 × nv, rows [linear; angular] in W) of `kin` at `q`
/// with step `h` (rad or m): column k is
/// `[(p(q + h e_k) − p(q − h e_k)) / 2h; log(R(q + h e_k) R(q − h e_k)ᵀ) / 2h]`,
/// the finite-difference form of `v = J(q) q̇` (thesis §2.1.2). Truncation error O(h²),
/// rounding error O(ε / h): `h = 1e-6` suits unit-scale models.
///
/// # Errors
/// `MmError::Unsupported` if `nq ≠ nv`; bad `q` or `h ≤ 0`; any error of `kin`.
pub fn fd_jacobian<K: Kinematics + ?Sized>(
    kin: &mut K,
    q: &[f64],
    h: f64,
) -> Result<DMatrix<f64>, MmError> {
    check_fd_input(kin, q, h)?;
    let n = kin.nv();
    let mut J = DMatrix::zeros(6, n);
    let (mut xp, mut xm) = (Isometry3::identity(), Isometry3::identity());
    let mut qs = q.to_vec();
    for k in 0..n {
        qs[k] = q[k] + h;
        kin.ee_pose(&qs, &mut xp)?;
        qs[k] = q[k] - h;
        kin.ee_pose(&qs, &mut xm)?;
        qs[k] = q[k];
        let lin = (xp.translation.vector - xm.translation.vector) / (2.0 * h);
        let ang = log3(&(rotation(&xp) * rotation(&xm).transpose())) / (2.0 * h);
        for r in 0..3 {
            J[(r, k)] = lin[r];
            J[(r + 3, k)] = ang[r];
        }
    }
    Ok(J)
}

/// Largest absolute difference between `kin`'s Jacobian at `q` and [`fd_jacobian`] with
/// step `h` (m/rad for the linear rows, 1 for the angular rows). A correct Jacobian gives
/// about `1e-9` for `h = 1e-6` on unit-scale models.
///
/// # Errors
/// As [`fd_jacobian`].
pub fn check_jacobian_fd<K: Kinematics + ?Sized>(
    kin: &mut K,
    q: &[f64],
    h: f64,
) -> Result<f64, MmError> {
    let fd = fd_jacobian(kin, q, h)?;
    let mut J = DMatrix::zeros(6, kin.nv());
    kin.ee_jacobian(q, &mut J)?;
    Ok(max_abs_diff(&J, &fd))
}

/// The central difference of `J` along `v`: `(J(q + h v) − J(q − h v)) v / 2h`, the
/// finite-difference form of `J̇(q, v) v`, the term of thesis Eq. (2.11)
/// (`a = J q̈ + J̇ q̇`).
///
/// # Errors
/// As [`fd_jacobian`]; also bad `v`.
pub fn fd_jdot_v<K: Kinematics + ?Sized>(
    kin: &mut K,
    q: &[f64],
    v: &[f64],
    h: f64,
) -> Result<Vector6<f64>, MmError> {
    check_fd_input(kin, q, h)?;
    mm_core::validate::check_vec("v", v, kin.nv())?;
    let n = kin.nv();
    let along = |t: f64| -> Vec<f64> { q.iter().zip(v).map(|(a, b)| a + t * b).collect() };
    let (mut jp, mut jm) = (DMatrix::zeros(6, n), DMatrix::zeros(6, n));
    kin.ee_jacobian(&along(h), &mut jp)?;
    kin.ee_jacobian(&along(-h), &mut jm)?;
    let mut out = Vector6::zeros();
    for r in 0..6 {
        let mut s = 0.0;
        for k in 0..n {
            s += (jp[(r, k)] - jm[(r, k)]) * v[k];
        }
        out[r] = s / (2.0 * h);
    }
    Ok(out)
}

/// Largest absolute difference between `kin`'s `J̇ v` at `(q, v)` and [`fd_jdot_v`]
/// with step `h` (m/s², rad/s²). A correct `J̇ v` gives about `1e-7 · (1 + |J̇ v|)` for
/// `h = 1e-6`.
///
/// # Errors
/// As [`fd_jdot_v`].
pub fn check_jdot_v_fd<K: Kinematics + ?Sized>(
    kin: &mut K,
    q: &[f64],
    v: &[f64],
    h: f64,
) -> Result<f64, MmError> {
    let fd = fd_jdot_v(kin, q, v, h)?;
    let mut a = Vector6::zeros();
    kin.ee_jdot_v(q, v, &mut a)?;
    Ok(max_abs_diff(&a, &fd))
}

/// [`check_jacobian_fd`] for every frame of `model` (one [`TreeKinematics`] per frame,
/// sharing one copy of the model): the largest error over all frames.
///
/// # Errors
/// As [`check_jacobian_fd`].
pub fn check_all_frames_jacobian_fd(model: &Model, q: &[f64], h: f64) -> Result<f64, MmError> {
    let shared = Arc::new(model.clone());
    let mut worst = 0.0_f64;
    for f in 0..model.frames().len() {
        let mut kin = TreeKinematics::new(Arc::clone(&shared), FrameId(f))?;
        worst = worst.max(check_jacobian_fd(&mut kin, q, h)?);
    }
    Ok(worst)
}

/// [`check_jdot_v_fd`] for every frame of `model`: the largest error over all frames.
///
/// # Errors
/// As [`check_jdot_v_fd`].
pub fn check_all_frames_jdot_v_fd(
    model: &Model,
    q: &[f64],
    v: &[f64],
    h: f64,
) -> Result<f64, MmError> {
    let shared = Arc::new(model.clone());
    let mut worst = 0.0_f64;
    for f in 0..model.frames().len() {
        let mut kin = TreeKinematics::new(Arc::clone(&shared), FrameId(f))?;
        worst = worst.max(check_jdot_v_fd(&mut kin, q, v, h)?);
    }
    Ok(worst)
}

/// What [`check_ik_round_trip`] asks the IK to reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RoundTripTarget {
    /// The frame origin only ([`IkTarget::Position`]).
    Position,
    /// The full pose ([`IkTarget::Pose`]).
    Pose,
}

/// The outcome of a converged [`check_ik_round_trip`], measured by an independent FK of
/// the solution (not the solver's own residual).
#[derive(Debug, Clone, PartialEq)]
pub struct IkRoundTrip {
    /// The configuration the IK found (len `nq`).
    pub q: Vec<f64>,
    /// Iterations the IK used.
    pub iterations: usize,
    /// `|p_WF(q) − p_WF(q_true)|`, m.
    pub position_error: f64,
    /// `|log(R_WF(q) R_WF(q_true)ᵀ)|`, rad (also reported for position targets, where the
    /// IK leaves the orientation free).
    pub orientation_error: f64,
}

/// IK∘FK round trip: the pose (or position) of `frame` at `q_true` is the target;
/// [`solve_ik`] starts from `q_true + offset` and the solution's frame pose is compared
/// with the target by forward kinematics.
///
/// # Errors
/// [`IkError::Input`] for bad input (lengths, NaN, frame); [`IkError::NotConverged`] if
/// the IK stalls or runs out of iterations (a large offset, a singular target).
pub fn check_ik_round_trip(
    model: &Model,
    frame: FrameId,
    target: RoundTripTarget,
    q_true: &[f64],
    offset: &[f64],
    options: &IkOptions,
) -> Result<IkRoundTrip, IkError> {
    mm_core::validate::check_vec("offset", offset, model.nq())?;
    let mut data = Data::new(model);
    let X_target = fk_frame(model, &mut data, q_true, frame)?;
    let ik_target = match target {
        RoundTripTarget::Position => IkTarget::Position(X_target.translation),
        RoundTripTarget::Pose => IkTarget::Pose(X_target),
    };
    let mut q: Vec<f64> = q_true.iter().zip(offset).map(|(a, b)| a + b).collect();
    let sol = solve_ik(model, &mut data, frame, &ik_target, &mut q, options)?;
    // A fresh workspace: the check does not read anything the solver left behind.
    let mut check = Data::new(model);
    let X = fk_frame(model, &mut check, &q, frame)?;
    Ok(IkRoundTrip {
        position_error: (X.translation - X_target.translation).norm(),
        orientation_error: log3(&(X.rotation * X_target.rotation.transpose())).norm(),
        iterations: sol.iterations,
        q,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_urdfs_load_and_have_one_body_per_movable_joint() {
        for seed in 0..50 {
            let text = random_urdf(seed, 1 + (seed as usize % 12));
            let m = crate::tree::Model::from_urdf_str(&text, "random.urdf")
                .unwrap_or_else(|e| panic!("seed {seed}: {e}\n{text}"));
            let movable = text.matches("type=\"revolute\"").count()
                + text.matches("type=\"continuous\"").count()
                + text.matches("type=\"prismatic\"").count();
            assert_eq!(m.nv(), movable);
            for (i, b) in m.bodies().iter().enumerate() {
                assert!(b.parent().is_none_or(|p| p < i));
            }
        }
    }
}
