//! Shared helpers of the tree-dynamics tests.
#![allow(dead_code, non_snake_case)]

use mm_dynamics::{crba, DynamicsData};
use mm_kinematics::tree::Model;
use mm_kinematics::PlanarInertials;
use nalgebra::{DMatrix, DVector};

/// The thesis' planar model as a URDF, tree order `[x_b, q1, q2]`: prismatic x base
/// (mass m0), revolute-z links with COM at `c_i` along x and `I_zz = I_i`.
pub fn planar3_urdf(l1: f64, p: &PlanarInertials) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="planar3">
  <link name="world"/>
  <link name="base"><inertial><origin xyz="0 0 0"/><mass value="{m0}"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="link1"><inertial><origin xyz="{c1} 0 0"/><mass value="{m1}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="{i1}" iyz="0" izz="{i1}"/></inertial></link>
  <link name="link2"><inertial><origin xyz="{c2} 0 0"/><mass value="{m2}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="{i2}" iyz="0" izz="{i2}"/></inertial></link>
  <link name="ee"/>
  <joint name="x_b" type="prismatic"><parent link="world"/><child link="base"/>
    <axis xyz="1 0 0"/><limit lower="-100" upper="100" effort="1000" velocity="2"/></joint>
  <joint name="q1" type="continuous"><parent link="base"/><child link="link1"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="q2" type="continuous"><parent link="link1"/><child link="link2"/>
    <origin xyz="{l1} 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="ee" type="fixed"><parent link="link2"/><child link="ee"/>
    <origin xyz="3.5 0 0"/></joint>
</robot>
"#,
        m0 = p.m0,
        m1 = p.m1,
        m2 = p.m2,
        c1 = p.c1,
        c2 = p.c2,
        i1 = p.i1,
        i2 = p.i2,
        l1 = l1
    )
}

/// Max |a − b| over two matrices of the same shape.
pub fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax()
}

/// Max |a − b| over two vectors.
pub fn max_diff_v(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax()
}

/// A deterministic pseudo-random vector in [lo, hi].
pub fn vec_seeded(seed: u64, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    let mut rng = mm_kinematics::testing::SplitMix::new(seed);
    (0..n).map(|_| rng.uniform(lo, hi)).collect()
}

/// Smallest eigenvalue of M(q) (for filtering random models with massless leaves).
pub fn min_eig_mass(model: &Model, data: &mut DynamicsData, q: &[f64]) -> f64 {
    let m = crba(model, data, q).unwrap().clone();
    if m.nrows() == 0 {
        return f64::INFINITY;
    }
    m.symmetric_eigen().eigenvalues.min()
}

/// The test models: UR10, Ridgeback + UR10 (9-DoF), planar3.
pub fn models() -> Vec<(&'static str, Model)> {
    vec![
        ("ur10", mm_kinematics::robots::ur10()),
        ("ridgeback_ur10", mm_kinematics::robots::ridgeback_ur10()),
        (
            "planar3",
            Model::from_urdf_str(
                &planar3_urdf(3.5, &PlanarInertials::default()),
                "planar3.urdf",
            )
            .unwrap(),
        ),
    ]
}
