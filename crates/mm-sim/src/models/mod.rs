//! The built-in models, in one table that the CLI (`mm-sim models`, `inspect`, `bench`), the
//! scenario files (`model = …`), the latency probe and the Python bindings read.
//!
//! | name | coordinates (user order) | gravity (W) | kinematics | scenario `model` |
//! |---|---|---|---|---|
//! | `planar3` | `[q1, q2, x_b]` (thesis Eq. 3.11) | `(0, −g, 0)` | closed form, Eq. (3.1)-(3.3) | yes |
//! | `spatial6` | `[q1, q2, q3, x_b, y_b, θ]` | `(0, 0, −g)` | closed form, Eq. (3.13)-(3.15) | yes |
//! | `ur10` | the URDF's joints | `(0, 0, −g)` | tree | no (a fixed arm) |
//! | `ridgeback_ur10` | `[x_b, y_b, θ, q1 … q6]` (the URDF's joints) | `(0, 0, −g)` | tree | yes |
//!
//! g = [`STANDARD_GRAVITY`](mm_dynamics::STANDARD_GRAVITY) = 9.81 m/s², the one gravity
//! constant of the project (frame-explicit field names: `gravity_W` is in W). The dynamics of the thesis models are those of their URDF trees
//! (`models/planar3.urdf`, `models/spatial6.urdf`) in the thesis' coordinate order.

#![allow(non_snake_case)]

pub mod robot;

use mm_dynamics::STANDARD_GRAVITY;
pub use robot::{
    ModelCtx, ModelLimits, ModelName, ModelSpec, ModelVisitor, PlanarParams, RobotConfig,
    SpatialParams, SPATIAL6_PERM,
};

/// Which closed-form kinematics a built-in has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClosedForm {
    /// None: the tree is the model.
    None,
    /// [`mm_kinematics::PlanarModel::default`] (thesis §3.1.1).
    Planar,
    /// [`mm_kinematics::SpatialModel::default`] (thesis §3.2.1).
    Spatial,
}

/// A built-in model: its URDF tree, coordinate order and names, gravity.
#[derive(Debug, Clone, Copy)]
pub struct BuiltInModel {
    /// The name on the command line and in scenario files.
    pub name: &'static str,
    /// One line for `mm-sim models`.
    pub summary: &'static str,
    /// URDF text of the tree.
    pub urdf: &'static str,
    /// Source name of the URDF (for messages).
    pub source: &'static str,
    /// Number of coordinates (position = velocity coordinates).
    pub nv: usize,
    /// User coordinate `k` is tree coordinate `perm[k]`; empty: the tree's order.
    pub perm: &'static [usize],
    /// Names of the user coordinates; empty: the tree's movable joints, in tree order.
    pub coordinates: &'static [&'static str],
    /// Free-fall acceleration in W, m/s².
    pub gravity_W: [f64; 3],
    /// Closed-form kinematics of the default EE, if any.
    pub closed_form: ClosedForm,
    /// The scenario files' `model` of it (`None`: not a mobile manipulator).
    pub scenario: Option<ModelName>,
}

/// Gravity of URDF files without an explicit one, m/s² in W.
pub const URDF_GRAVITY_W: [f64; 3] = [0.0, 0.0, -STANDARD_GRAVITY];

/// The built-in models, in the order `mm-sim models` lists them.
pub const BUILT_IN_MODELS: [BuiltInModel; 4] = [
    BuiltInModel {
        name: "planar3",
        nv: 3,
        summary: "thesis planar 3-DoF mobile manipulator (§3.1): q = [q1, q2, x_b], \
                  l1 = l2 = 3.5 m, gravity -y (0,-9.81,0), EE ee_link",
        urdf: mm_kinematics::planar::PLANAR3_URDF,
        source: "models/planar3.urdf",
        perm: &[1, 2, 0],
        coordinates: &["q1", "q2", "x_b"],
        gravity_W: [0.0, -STANDARD_GRAVITY, 0.0],
        closed_form: ClosedForm::Planar,
        scenario: Some(ModelName::Planar3),
    },
    BuiltInModel {
        name: "spatial6",
        nv: 6,
        summary: "thesis spatial 6-DoF model (§3.2, UR10 joints 1-3 on an omnidirectional \
                  base): q = [q1, q2, q3, x_b, y_b, theta], gravity -z, EE ee_link",
        urdf: mm_kinematics::spatial::SPATIAL6_URDF,
        source: "models/spatial6.urdf",
        perm: &[3, 4, 5, 0, 1, 2],
        coordinates: &["q1", "q2", "q3", "x_b", "y_b", "theta"],
        gravity_W: URDF_GRAVITY_W,
        closed_form: ClosedForm::Spatial,
        scenario: Some(ModelName::Spatial6),
    },
    BuiltInModel {
        name: "ur10",
        nv: 6,
        summary: "fixed-base UR10 (published kinematics and inertials): \
                  q = [shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2, wrist_3], \
                  gravity -z, EE tool0",
        urdf: mm_kinematics::robots::UR10_URDF,
        source: "models/ur10.urdf",
        perm: &[],
        coordinates: &[],
        gravity_W: URDF_GRAVITY_W,
        closed_form: ClosedForm::None,
        scenario: None,
    },
    BuiltInModel {
        name: "ridgeback_ur10",
        nv: 9,
        summary: "UR10 on a Ridgeback omnidirectional base, 9 DoF: \
                  q = [x_b, y_b, theta, q1 .. q6], gravity -z, EE tool0",
        urdf: mm_kinematics::robots::RIDGEBACK_UR10_URDF,
        source: "models/ridgeback_ur10.urdf",
        perm: &[],
        coordinates: &[],
        gravity_W: URDF_GRAVITY_W,
        closed_form: ClosedForm::None,
        scenario: Some(ModelName::RidgebackUr10),
    },
];

/// The built-in called `name`, if any.
pub fn built_in(name: &str) -> Option<&'static BuiltInModel> {
    BUILT_IN_MODELS.iter().find(|b| b.name == name)
}

/// The names of the built-ins, in table order.
pub fn names() -> Vec<&'static str> {
    BUILT_IN_MODELS.iter().map(|b| b.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_tree_has_the_tables_coordinates_and_permutation() {
        for b in BUILT_IN_MODELS {
            let tree = mm_kinematics::tree::Model::from_urdf_str(b.urdf, b.source).unwrap();
            assert_eq!(tree.nv(), b.nv, "{}", b.name);
            if !b.perm.is_empty() {
                let mut p = b.perm.to_vec();
                p.sort_unstable();
                assert_eq!(p, (0..b.nv).collect::<Vec<_>>(), "{}", b.name);
            }
            if !b.coordinates.is_empty() {
                assert_eq!(b.coordinates.len(), b.nv, "{}", b.name);
            }
            assert_eq!(
                b.gravity_W.iter().map(|g| g * g).sum::<f64>().sqrt(),
                STANDARD_GRAVITY
            );
        }
        assert_eq!(built_in("spatial6").unwrap().perm, SPATIAL6_PERM);
        assert!(built_in("nope").is_none());
    }

    #[test]
    fn every_scenario_model_but_urdf_is_a_built_in() {
        let named: Vec<ModelName> = BUILT_IN_MODELS.iter().filter_map(|b| b.scenario).collect();
        assert_eq!(
            named,
            [
                ModelName::Planar3,
                ModelName::Spatial6,
                ModelName::RidgebackUr10
            ]
        );
        for m in crate::latency::LATENCY_MODELS {
            assert!(built_in(m).is_some_and(|b| b.scenario.is_some()), "{m}");
        }
    }
}
