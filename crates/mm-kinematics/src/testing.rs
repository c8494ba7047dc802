//! Test helpers for this crate and its users (feature `testing`).
//!
//! * [`random_urdf`] / [`arb_urdf`]: random valid URDF trees (random depth and branching,
//!   revolute/continuous/prismatic/fixed joints, axis-aligned and general non-unit axes,
//!   random `<origin xyz rpy>` placements, random full inertia tensors with rotated
//!   `<inertial><origin>`), deterministic in a seed.
//! * [`max_abs_diff`] / [`assert_close`]: element-wise comparison of nalgebra matrices
//!   (the `approx` version of the workspace is not the one nalgebra implements).

use nalgebra::{Dim, Matrix, Matrix3, Storage, Vector3};
use proptest::prelude::*;
use std::fmt::Write as _;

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
