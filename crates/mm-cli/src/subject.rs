//! Resolving the `MODEL` argument of `inspect`/`bench` into what the commands compute with:
//! a built-in model or a URDF file, its end-effector frame, coordinate order and gravity.
//!
//! # Built-in models
//! The table of [`mm_sim::models`] (name, URDF, coordinate order, gravity, closed forms).
//!
//! The thesis models' closed-form kinematics are used for their documented EE (`ee_link`);
//! any other `--ee` link is computed on the tree with the same permutation (the two agree
//! to 1e-12, `mm-kinematics/tests/thesis_tree.rs`).
//!
//! # URDF files
//! Coordinates in tree order (depth-first from the root, children in file order), gravity
//! `(0, 0, −9.81)`, EE: `--ee LINK` or the unique leaf link.
#![allow(non_snake_case)]

use super::CliError;
use mm_core::Kinematics;
use mm_dynamics::{DynamicsModelError, TreeDynamics};
use mm_kinematics::tree::{fk_frame, frame_jacobian, frame_jdot_v, Data, FrameId, Model};
use mm_kinematics::{PlanarModel, SpatialModel};
use nalgebra::{DMatrix, Isometry3, Matrix3, Vector3, Vector6};
use std::path::Path;

pub use mm_sim::models::{built_in, BuiltInModel, ClosedForm, BUILT_IN_MODELS, URDF_GRAVITY_W};

/// How the EE pose, Jacobian and J̇v are computed.
#[derive(Debug, Clone)]
enum EeKinematics {
    /// The thesis' planar model in closed form (user coordinates).
    Planar(PlanarModel),
    /// The thesis' spatial model in closed form (user coordinates).
    Spatial(SpatialModel),
    /// The tree, at frame `frame` (coordinates permuted).
    Tree { data: Data, frame: FrameId },
}

/// The EE kinematics at one state, in user coordinates and world frame W.
#[derive(Debug, Clone, PartialEq)]
pub struct EeState {
    /// p_WE, m.
    pub p_WE: Vector3<f64>,
    /// R_WE (columns: E's axes in W).
    pub R_WE: Matrix3<f64>,
    /// J_WE, 6 × nv: rows 0-2 ṗ_WE, rows 3-5 ω_WE, in W.
    pub J_WE: DMatrix<f64>,
    /// J̇_WE v: classical acceleration of E's origin and angular acceleration at a = 0, in W.
    pub dJ_v: Vector6<f64>,
}

/// A resolved model: names, sizes, EE frame, kinematics and dynamics, in user coordinates.
#[derive(Debug, Clone)]
pub struct Subject {
    /// The model argument as given (built-in name or URDF path).
    pub name: String,
    /// Movable joints' names in user coordinate order.
    pub joints: Vec<String>,
    /// The EE frame's (link's) name.
    pub ee: String,
    /// Free-fall acceleration used, m/s² in W.
    pub gravity: Vector3<f64>,
    /// User coordinate `k` is tree coordinate `perm[k]`.
    pub perm: Vec<usize>,
    /// The EE frame in the tree.
    pub ee_frame: FrameId,
    kinematics: EeKinematics,
    /// Dynamics of the tree, in user coordinates.
    pub dynamics: TreeDynamics,
}

/// The link names of `model`, for error messages (at most 20, then `… (N links)`).
fn link_list(model: &Model) -> String {
    const SHOWN: usize = 20;
    let frames = model.frames();
    let names: Vec<&str> = frames.iter().take(SHOWN).map(|f| f.name()).collect();
    let mut s = names.join(", ");
    if frames.len() > SHOWN {
        s += &format!(", … ({} links)", frames.len());
    }
    s
}

impl Subject {
    /// Loads `model` (a built-in name or a URDF path) with EE `ee` (default: the model's
    /// documented EE / the unique leaf link) and gravity `gravity` (default: the model's).
    ///
    /// # Errors
    /// Unknown model, unreadable or invalid URDF (the message names the file and line),
    /// unknown `--ee` link, several leaves without `--ee`, non-finite gravity.
    pub fn load(
        model: &str,
        ee: Option<&str>,
        gravity: Option<Vector3<f64>>,
    ) -> Result<Self, CliError> {
        let (tree, perm, g_default, closed) = if let Some(b) = built_in(model) {
            let tree = Model::from_urdf_str(b.urdf, b.source)
                .map_err(|e| CliError::new(format!("{}: built-in model: {e}", b.name)))?;
            let n = tree.nv();
            let perm: Vec<usize> = if b.perm.is_empty() {
                (0..n).collect()
            } else {
                b.perm.to_vec()
            };
            (tree, perm, Vector3::from(b.gravity_W), b.closed_form)
        } else {
            let path = Path::new(model);
            if !path.exists() && !looks_like_path(model) {
                let names: Vec<&str> = BUILT_IN_MODELS.iter().map(|b| b.name).collect();
                return Err(CliError::new(format!(
                    "unknown model `{model}`: not a built-in ({}) and no such file",
                    names.join(", ")
                )));
            }
            let tree = Model::from_urdf_file(path).map_err(|e| CliError::new(e.to_string()))?;
            let n = tree.nv();
            (
                tree,
                (0..n).collect(),
                Vector3::from(URDF_GRAVITY_W),
                ClosedForm::None,
            )
        };
        if tree.nq() != tree.nv() {
            return Err(CliError::new(format!(
                "{model}: nq = {} differs from nv = {} (unsupported)",
                tree.nq(),
                tree.nv()
            )));
        }
        let default_ee = tree.default_ee();
        let ee_frame = match ee {
            Some(name) => tree.find_frame(name).ok_or_else(|| {
                CliError::new(format!(
                    "{model}: --ee: no link `{name}` (links: {})",
                    link_list(&tree)
                ))
            })?,
            None => default_ee.ok_or_else(|| {
                CliError::new(format!(
                    "{model}: the tree has several leaf links, --ee LINK is required (links: {})",
                    link_list(&tree)
                ))
            })?,
        };
        let gravity = gravity.unwrap_or(g_default);
        let kinematics = match closed {
            ClosedForm::Planar if Some(ee_frame) == default_ee => {
                EeKinematics::Planar(PlanarModel::default())
            }
            ClosedForm::Spatial if Some(ee_frame) == default_ee => {
                EeKinematics::Spatial(SpatialModel::default())
            }
            _ => EeKinematics::Tree {
                data: Data::new(&tree),
                frame: ee_frame,
            },
        };
        let tree_names: Vec<String> = tree.joint_names().map(str::to_string).collect();
        let joints = perm.iter().map(|&p| tree_names[p].clone()).collect();
        let ee_name = tree.frame(ee_frame).name().to_string();
        let dynamics = TreeDynamics::checked(tree, gravity)
            .map_err(|e| match e {
                DynamicsModelError::Invalid(e) => CliError::new(format!("{model}: --gravity: {e}")),
                e => CliError::new(format!("{model}: {e}")),
            })?
            .with_permutation(&perm)
            .map_err(|e| CliError::new(format!("{model}: {e}")))?;
        Ok(Self {
            name: model.to_string(),
            joints,
            ee: ee_name,
            gravity,
            perm,
            ee_frame,
            kinematics,
            dynamics,
        })
    }

    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        self.dynamics.model().nq()
    }

    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.dynamics.model().nv()
    }

    /// The tree model (tree coordinate order).
    pub fn tree(&self) -> &Model {
        self.dynamics.model()
    }

    /// EE pose, Jacobian and J̇v at (q, v), user coordinates (len nq, nv; checked).
    ///
    /// # Errors
    /// Wrong lengths or NaN/inf (from the kinematics).
    pub fn ee_state(&mut self, q: &[f64], v: &[f64]) -> Result<EeState, CliError> {
        let nv = self.nv();
        let err = |e: mm_core::MmError| CliError::new(format!("kinematics: {e}"));
        let k: &mut dyn Kinematics = match &mut self.kinematics {
            EeKinematics::Planar(m) => m,
            EeKinematics::Spatial(m) => m,
            EeKinematics::Tree { data, frame } => {
                return tree_ee_state(self.dynamics.model(), &self.perm, data, *frame, q, v)
            }
        };
        let mut x = Isometry3::identity();
        k.ee_pose(q, &mut x).map_err(err)?;
        let mut J_WE = DMatrix::zeros(6, nv);
        k.ee_jacobian(q, &mut J_WE).map_err(err)?;
        let mut dJ_v = Vector6::zeros();
        k.ee_jdot_v(q, v, &mut dJ_v).map_err(err)?;
        Ok(EeState {
            p_WE: x.translation.vector,
            R_WE: *x.rotation.to_rotation_matrix().matrix(),
            J_WE,
            dJ_v,
        })
    }
}

/// [`Subject::ee_state`] on the tree: permutes into tree order, runs FK, the frame
/// Jacobian and J̇v, permutes the Jacobian's columns back.
fn tree_ee_state(
    tree: &Model,
    perm: &[usize],
    data: &mut Data,
    frame: FrameId,
    q: &[f64],
    v: &[f64],
) -> Result<EeState, CliError> {
    let err = |e: mm_core::MmError| CliError::new(format!("kinematics: {e}"));
    mm_core::validate::check_vec("q", q, perm.len()).map_err(err)?;
    mm_core::validate::check_vec("v", v, perm.len()).map_err(err)?;
    let mut qt = vec![0.0; q.len()];
    let mut vt = vec![0.0; v.len()];
    for (k, &p) in perm.iter().enumerate() {
        qt[p] = q[k];
        vt[p] = v[k];
    }
    let X = fk_frame(tree, data, &qt, frame).map_err(err)?;
    let Jt = frame_jacobian(tree, data, &qt, frame).map_err(err)?;
    let mut J_WE = DMatrix::zeros(6, perm.len());
    for (k, &p) in perm.iter().enumerate() {
        J_WE.set_column(k, &Jt.column(p));
    }
    let dJ_v = *frame_jdot_v(tree, data, &qt, &vt, frame).map_err(err)?;
    Ok(EeState {
        p_WE: X.translation,
        R_WE: X.rotation,
        J_WE,
        dJ_v,
    })
}

/// Whether `arg` is meant as a file (so that a missing file is reported as such, not as
/// an unknown model name).
fn looks_like_path(arg: &str) -> bool {
    arg.contains('/') || arg.contains('\\') || arg.to_ascii_lowercase().ends_with(".urdf")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_built_in_loads_with_a_permutation_of_its_coordinates() {
        for b in BUILT_IN_MODELS {
            let s = Subject::load(b.name, None, None).unwrap();
            let mut p = s.perm.clone();
            p.sort_unstable();
            assert_eq!(p, (0..s.nv()).collect::<Vec<_>>(), "{}", b.name);
            assert_eq!(s.joints.len(), s.nv());
            assert_eq!(s.gravity, Vector3::from(b.gravity_W));
        }
    }

    #[test]
    fn thesis_models_use_the_thesis_joint_order() {
        let s = Subject::load("planar3", None, None).unwrap();
        assert_eq!(s.joints, ["shoulder_joint", "elbow_joint", "base_x_joint"]);
        let s = Subject::load("spatial6", None, None).unwrap();
        assert_eq!(
            &s.joints[3..],
            ["base_x_joint", "base_y_joint", "base_theta_joint"]
        );
    }

    #[test]
    fn closed_form_and_tree_kinematics_agree_for_the_thesis_models() {
        // The default EE uses the closed form; naming the same link explicitly as a
        // different (but identical) frame is not possible, so compare with a tree-backed
        // subject built by hand.
        for name in ["planar3", "spatial6"] {
            let mut closed = Subject::load(name, None, None).unwrap();
            let mut tree = closed.clone();
            assert!(!matches!(tree.kinematics, EeKinematics::Tree { .. }));
            tree.kinematics = EeKinematics::Tree {
                data: Data::new(tree.tree()),
                frame: tree.ee_frame,
            };
            let n = closed.nv();
            let q: Vec<f64> = (0..n).map(|i| 0.3 * i as f64 - 0.7).collect();
            let v: Vec<f64> = (0..n).map(|i| 0.5 - 0.2 * i as f64).collect();
            let a = closed.ee_state(&q, &v).unwrap();
            let b = tree.ee_state(&q, &v).unwrap();
            assert!((a.p_WE - b.p_WE).norm() < 1e-12, "{name}");
            assert!((a.R_WE - b.R_WE).norm() < 1e-12, "{name}");
            assert!((a.J_WE - b.J_WE).norm() < 1e-12, "{name}");
            assert!((a.dJ_v - b.dJ_v).norm() < 1e-12, "{name}");
        }
    }

    #[test]
    fn unknown_names_and_missing_files_are_told_apart() {
        let e = Subject::load("no_such_robot", None, None).unwrap_err();
        assert!(e.0.contains("unknown model `no_such_robot`"), "{e}");
        let e = Subject::load("/nonexistent/robot.urdf", None, None).unwrap_err();
        assert!(
            e.0.contains("/nonexistent/robot.urdf") && e.0.contains("cannot read"),
            "{e}"
        );
    }

    #[test]
    fn unknown_ee_link_is_an_error_naming_it() {
        let e = Subject::load("ur10", Some("nope"), None).unwrap_err();
        assert!(e.0.contains("--ee") && e.0.contains("nope"), "{e}");
    }
}
