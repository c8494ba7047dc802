//! The model of a scenario: `model = "planar3" | "spatial6" | "ridgeback_ur10" | "urdf"`
//! with its parameter tables `[planar]`, `[spatial]` and `[robot]`, built into a
//! [`ModelCtx`] that every other block builder reads.
#![allow(non_snake_case)]

use crate::config::extensions::Extensions;
use crate::error::ScenarioError;
use mm_core::na::Vector3;
use mm_core::{ArmTaskKind, BaseCoordinates, Dynamics, Kinematics, MmError, SplitKinematics};
use mm_dynamics::{PlanarDynamics, TreeDynamics};
use mm_force::ArmGeometry;
use mm_kinematics::tree::Model as TreeModel;
use mm_kinematics::{
    MobileTree, PlanarInertials, PlanarModel, PlanarRhoMap, RhoLimits, SpatialModel, SpatialRhoMap,
};
use serde::Deserialize;
use std::path::Path;

/// Built-in models (the `model` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelName {
    /// The thesis' planar 3-DoF model, q = [q1, q2, x_b] (parameters in `[planar]`).
    Planar3,
    /// The thesis' spatial 6-DoF model, q = [q1, q2, q3, x_b, y_b, θ] (UR10 + Ridgeback;
    /// geometry in `[spatial]`).
    Spatial6,
    /// The built-in 9-DoF UR10 on a Ridgeback, q = [x_b, y_b, θ, q1 … q6], full-pose arm task.
    RidgebackUr10,
    /// A URDF mobile manipulator (`[robot]` table).
    Urdf,
}

/// `[planar]`: parameters of the thesis' planar model (§3.1, Eq. 3.1-3.11). Defaults are the
/// thesis simulation's.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanarParams {
    /// Link 1 length l1, m (default 3.5).
    #[serde(default = "planar_l")]
    pub l1: f64,
    /// Link 2 length l2, m (default 3.5).
    #[serde(default = "planar_l")]
    pub l2: f64,
    /// Horizontal offset d of the shoulder from the base position, m (default 0).
    #[serde(default)]
    pub d: f64,
    /// Shoulder height h above the base line, m (default 0).
    #[serde(default)]
    pub h: f64,
    /// Base mass m0, kg (default 10).
    #[serde(default = "planar_m0")]
    pub m0: f64,
    /// Link 1 mass m1, kg (default 5).
    #[serde(default = "planar_m")]
    pub m1: f64,
    /// Link 2 mass m2, kg (default 5).
    #[serde(default = "planar_m")]
    pub m2: f64,
    /// Distance of link 1's centre of mass from joint 1, m (default l1 / 2).
    #[serde(default)]
    pub c1: Option<f64>,
    /// Distance of link 2's centre of mass from joint 2, m (default l2 / 2).
    #[serde(default)]
    pub c2: Option<f64>,
    /// Link 1 moment of inertia about its centre of mass, kg·m² (default m1 l1² / 12).
    #[serde(default)]
    pub i1: Option<f64>,
    /// Link 2 moment of inertia about its centre of mass, kg·m² (default m2 l2² / 12).
    #[serde(default)]
    pub i2: Option<f64>,
}

fn planar_l() -> f64 {
    3.5
}
fn planar_m0() -> f64 {
    PlanarInertials::default().m0
}
fn planar_m() -> f64 {
    PlanarInertials::default().m1
}

impl Default for PlanarParams {
    fn default() -> Self {
        Self {
            l1: planar_l(),
            l2: planar_l(),
            d: 0.0,
            h: 0.0,
            m0: planar_m0(),
            m1: planar_m(),
            m2: planar_m(),
            c1: None,
            c2: None,
            i1: None,
            i2: None,
        }
    }
}

impl PlanarParams {
    /// The inertial parameters (Eq. 3.7-3.11) with the documented defaults filled in.
    pub fn inertials(&self) -> PlanarInertials {
        PlanarInertials {
            m0: self.m0,
            m1: self.m1,
            m2: self.m2,
            c1: self.c1.unwrap_or(self.l1 / 2.0),
            c2: self.c2.unwrap_or(self.l2 / 2.0),
            i1: self.i1.unwrap_or(self.m1 * self.l1 * self.l1 / 12.0),
            i2: self.i2.unwrap_or(self.m2 * self.l2 * self.l2 / 12.0),
        }
    }
}

/// `[spatial]`: geometry of the thesis' spatial model (§3.2, Eq. 3.13), defaults the UR10
/// on the Ridgeback.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpatialParams {
    /// Shoulder height above the ground l1, m (default 0.7803).
    #[serde(default)]
    pub l1: Option<f64>,
    /// Upper-arm length l2, m (default 0.612).
    #[serde(default)]
    pub l2: Option<f64>,
    /// Forearm length l3, m (default 0.5723).
    #[serde(default)]
    pub l3: Option<f64>,
    /// Mount offset d along the base's x axis, m (default 0.27).
    #[serde(default)]
    pub d: Option<f64>,
}

impl SpatialParams {
    /// True when every key is at its default (the geometry of `models/spatial6.urdf`).
    pub fn is_default(&self) -> bool {
        self.l1.is_none() && self.l2.is_none() && self.l3.is_none() && self.d.is_none()
    }

    /// The model with the defaults filled in.
    ///
    /// # Errors
    /// [`SpatialModel::new`]'s.
    pub fn model(&self) -> Result<SpatialModel, MmError> {
        let d = SpatialModel::default();
        SpatialModel::new(
            self.l1.unwrap_or(d.l1()),
            self.l2.unwrap_or(d.l2()),
            self.l3.unwrap_or(d.l3()),
            self.d.unwrap_or(d.d()),
        )
    }
}

/// `[robot]`: a URDF mobile manipulator, the base written as joints (x, y, yaw), an arm
/// mounted on it.
///
/// The spatial resolvers and composers of the thesis (§3.2) split the end-effector task with
/// the arm geometry `l1, l2, l3, d`; the motion controller then tracks
/// `[EE in the arm frame; base pose]` on the full tree (`mm_kinematics::MobileTree`).
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// URDF file, relative to the scenario file (required for `model = "urdf"`; ignored
    /// otherwise: `ridgeback_ur10` uses the built-in file).
    #[serde(default)]
    pub file: Option<String>,
    /// End-effector link (default `tool0`).
    #[serde(default = "default_ee")]
    pub ee: String,
    /// Link of the arm mount, the arm frame A (default `arm_base_link`).
    #[serde(default = "default_mount")]
    pub arm_mount: String,
    /// Names of the base's x, y and yaw joints (default the built-in robot's).
    #[serde(
        default = "default_base_joints",
        deserialize_with = "crate::config::exact::array"
    )]
    pub base_joints: [String; 3],
    /// Origin of the resolver's arm frame relative to the mount, in mount axes, m
    /// (default `[0, −0.01, −0.653]`: on the ground below the Ridgeback's mount, as the
    /// thesis' spatial model).
    #[serde(
        default = "default_arm_origin",
        deserialize_with = "crate::config::exact::array"
    )]
    pub arm_origin: [f64; 3],
    /// Shoulder height above the ground, m (resolver geometry; default 0.7803).
    #[serde(default)]
    pub l1: Option<f64>,
    /// Upper-arm length, m (default 0.612).
    #[serde(default)]
    pub l2: Option<f64>,
    /// Forearm length, m (default 0.5723).
    #[serde(default)]
    pub l3: Option<f64>,
    /// Mount offset along the base's x axis, m (default 0.27).
    #[serde(default)]
    pub d: Option<f64>,
    /// The registered keys of `[robot]` beyond these
    /// ([`crate::registry::Registry::add_robot_key`]), by type.
    #[serde(skip)]
    #[schemars(skip)]
    pub extensions: Extensions,
}

fn default_ee() -> String {
    "tool0".into()
}
fn default_mount() -> String {
    "arm_base_link".into()
}
fn default_base_joints() -> [String; 3] {
    [
        "base_x_joint".into(),
        "base_y_joint".into(),
        "base_theta_joint".into(),
    ]
}
fn default_arm_origin() -> [f64; 3] {
    [0.0, -0.01, -0.653]
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            file: None,
            ee: default_ee(),
            arm_mount: default_mount(),
            base_joints: default_base_joints(),
            arm_origin: default_arm_origin(),
            l1: None,
            l2: None,
            l3: None,
            d: None,
            extensions: Extensions::default(),
        }
    }
}

/// Joint limits of a model per velocity coordinate (±inf: none), enforced by the plants.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelLimits {
    /// Lower position limits (rad, m).
    pub q_lo: Vec<f64>,
    /// Upper position limits (rad, m).
    pub q_hi: Vec<f64>,
    /// Velocity limits (rad/s, m/s).
    pub v_max: Vec<f64>,
    /// Effort limits (N·m, N).
    pub effort: Vec<f64>,
}

impl ModelLimits {
    /// No limits on `n` coordinates.
    pub fn none(n: usize) -> Self {
        Self {
            q_lo: vec![f64::NEG_INFINITY; n],
            q_hi: vec![f64::INFINITY; n],
            v_max: vec![f64::INFINITY; n],
            effort: vec![f64::INFINITY; n],
        }
    }

    /// The `<limit>` elements of a URDF tree, in the tree's velocity order; `perm[i]` is the
    /// tree coordinate of model coordinate `i` (identity: `None`).
    pub fn of_tree(tree: &TreeModel, perm: Option<&[usize]>) -> Self {
        let n = tree.nv();
        let mut l = Self::none(n);
        for b in tree.bodies() {
            let tree_i = b.idx_v();
            let i = perm.map_or(Some(tree_i), |p| p.iter().position(|&t| t == tree_i));
            let Some(i) = i else { continue };
            let lim = b.limits();
            l.q_lo[i] = lim.lower.unwrap_or(f64::NEG_INFINITY);
            l.q_hi[i] = lim.upper.unwrap_or(f64::INFINITY);
            l.v_max[i] = lim.velocity.unwrap_or(f64::INFINITY);
            l.effort[i] = lim.effort.unwrap_or(f64::INFINITY);
        }
        l
    }
}

/// The coordinate order of the spatial thesis model in `models/spatial6.urdf` (base first):
/// thesis coordinate `i` is tree coordinate `SPATIAL6_PERM[i]`.
pub const SPATIAL6_PERM: [usize; 6] = [3, 4, 5, 0, 1, 2];

/// The model of a scenario and the maps the blocks share.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum ModelCtx {
    /// The thesis' planar model with its closed-form dynamics.
    Planar {
        /// Kinematics (Eq. 3.1-3.4).
        model: PlanarModel,
        /// Dynamics (Eq. 3.7-3.11) with the plant's gravity.
        dynamics: PlanarDynamics,
        /// The ρ map with the resolver's limits.
        map: PlanarRhoMap,
    },
    /// The thesis' spatial model; its dynamics are those of `models/spatial6.urdf` in the
    /// thesis' coordinate order (only with the default geometry).
    Spatial {
        /// Kinematics (Eq. 3.13-3.16).
        model: SpatialModel,
        /// The ρ map with the resolver's limits.
        map: SpatialRhoMap,
        /// The URDF tree of the same robot (for the dynamic plant and the joint limits);
        /// `None` when `[spatial]` changes the geometry.
        tree: Option<TreeModel>,
        /// Gravity (m/s², in W) of the dynamic plant.
        gravity_W: Vector3<f64>,
    },
    /// A URDF mobile manipulator.
    Tree {
        /// The tree.
        tree: TreeModel,
        /// Its split-task view (boxed: the largest variant by far).
        kin: Box<MobileTree>,
        /// The thesis' spatial ρ map with the `[robot]` geometry.
        map: SpatialRhoMap,
        /// Gravity (m/s², in W) of the dynamic plant.
        gravity_W: Vector3<f64>,
    },
}

/// A generic construction over the concrete model types (see the module docs of
/// [`crate::blocks`]): `visit` is called once with the model's split-task kinematics and a
/// factory of its dynamics.
pub trait ModelVisitor {
    /// What the visit builds.
    type Output;
    /// Builds with the kinematics `kin` and fresh dynamics from `dynamics()`.
    fn visit<K, D>(self, kin: K, dynamics: &dyn Fn() -> Result<D, MmError>) -> Self::Output
    where
        K: Kinematics + SplitKinematics + Clone + Send + 'static,
        D: Dynamics + Send + 'static;
}

/// The scenario keys a model is built from: `model`, `[planar]`, `[spatial]`, `[robot]`
/// and `initial.q` (a `&Scenario` converts into it).
#[derive(Debug, Clone, Copy)]
pub struct ModelSpec<'a> {
    /// `model`.
    pub model: ModelName,
    /// `[planar]` (defaults when absent).
    pub planar: Option<&'a PlanarParams>,
    /// `[spatial]` (defaults when absent).
    pub spatial: Option<&'a SpatialParams>,
    /// `[robot]` (defaults when absent).
    pub robot: Option<&'a RobotConfig>,
    /// `initial.q` (its length is checked against the model's coordinates).
    pub q0: &'a [f64],
}

impl ModelCtx {
    /// Builds the model of `spec` (`file`, `dir`: the scenario file and its folder) with
    /// the ρ limits `limits` and plant gravity magnitude `gravity` (m/s²).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the key (`initial.q`, `robot.*`, `planar.*`, …).
    pub fn build<'a>(
        spec: impl Into<ModelSpec<'a>>,
        file: &str,
        dir: &Path,
        limits: RhoLimits,
        gravity: f64,
    ) -> Result<Self, ScenarioError> {
        let invalid = |key: &str, message: String| ScenarioError::Invalid {
            file: file.to_string(),
            key: key.to_string(),
            message,
        };
        let model_err = |key: &'static str| {
            move |error: MmError| ScenarioError::Model {
                file: file.to_string(),
                key: key.to_string(),
                error,
            }
        };
        let s: ModelSpec<'a> = spec.into();
        let ctx = match s.model {
            ModelName::Planar3 => {
                let p = s.planar.copied().unwrap_or_default();
                let model = PlanarModel::new(p.l1, p.l2, p.d, p.h).map_err(model_err("planar"))?;
                let dynamics = PlanarDynamics::new(model, p.inertials(), gravity)
                    .map_err(model_err("planar"))?;
                let map =
                    PlanarRhoMap::new(model, limits).map_err(model_err("controller.resolver"))?;
                ModelCtx::Planar {
                    model,
                    dynamics,
                    map,
                }
            }
            ModelName::Spatial6 => {
                let p = s.spatial.copied().unwrap_or_default();
                let model = p.model().map_err(model_err("spatial"))?;
                let map =
                    SpatialRhoMap::new(model, limits).map_err(model_err("controller.resolver"))?;
                let tree = if p.is_default() {
                    Some(
                        TreeModel::from_urdf_str(
                            mm_kinematics::spatial::SPATIAL6_URDF,
                            "models/spatial6.urdf",
                        )
                        .map_err(|e| invalid("model", e.to_string()))?,
                    )
                } else {
                    None
                };
                ModelCtx::Spatial {
                    model,
                    map,
                    tree,
                    gravity_W: Vector3::new(0.0, 0.0, -gravity),
                }
            }
            ModelName::RidgebackUr10 | ModelName::Urdf => {
                let r = s.robot.cloned().unwrap_or_default();
                let tree = if s.model == ModelName::RidgebackUr10 {
                    mm_kinematics::robots::ridgeback_ur10()
                } else {
                    let Some(f) = r.file.as_ref() else {
                        return Err(invalid(
                            "robot.file",
                            "model = \"urdf\" needs the URDF file".into(),
                        ));
                    };
                    let path = dir.join(f);
                    let text = crate::config::limits::read_text(
                        &path,
                        crate::config::limits::MAX_DATA_BYTES,
                    )
                    .map_err(|e| invalid("robot.file", format!("{}: {e}", path.display())))?;
                    TreeModel::from_urdf_str(&text, &path.display().to_string())
                        .map_err(|e| invalid("robot.file", e.to_string()))?
                };
                let [jx, jy, jt] = &r.base_joints;
                let base = MobileTree::base_coordinates_of(&tree, Some(jx), Some(jy), Some(jt))
                    .map_err(|e| invalid("robot.base_joints", e.to_string()))?;
                let n_arm = tree.nv().saturating_sub(3);
                let kind = match n_arm {
                    3 => ArmTaskKind::Position,
                    6 => ArmTaskKind::Pose,
                    k => {
                        return Err(invalid(
                            "model",
                            format!(
                                "the arm needs 3 or 6 joints besides the base's x, y, yaw; this robot has {k}"
                            ),
                        ))
                    }
                };
                let geometry = SpatialParams {
                    l1: r.l1,
                    l2: r.l2,
                    l3: r.l3,
                    d: r.d,
                }
                .model()
                .map_err(model_err("robot"))?;
                let map = SpatialRhoMap::new(geometry, limits)
                    .map_err(model_err("controller.resolver"))?;
                let kin = MobileTree::new(tree.clone(), &r.ee, &r.arm_mount, base, kind)
                    .map_err(|e| invalid("robot", e.to_string()))?
                    .with_arm_origin(Vector3::from(r.arm_origin));
                ModelCtx::Tree {
                    tree,
                    kin: Box::new(kin),
                    map,
                    gravity_W: Vector3::new(0.0, 0.0, -gravity),
                }
            }
        };
        if s.q0.len() != ctx.nv() {
            return Err(invalid(
                "initial.q",
                format!(
                    "needs {} values for {:?}, got {}",
                    ctx.nv(),
                    s.model,
                    s.q0.len()
                ),
            ));
        }
        Ok(ctx)
    }

    /// Number of (position = velocity) coordinates.
    pub fn nv(&self) -> usize {
        match self {
            ModelCtx::Planar { .. } => 3,
            ModelCtx::Spatial { .. } => 6,
            ModelCtx::Tree { tree, .. } => tree.nv(),
        }
    }

    /// Where the base coordinates are in q.
    pub fn base(&self) -> BaseCoordinates {
        match self {
            ModelCtx::Planar { model, .. } => model.base_coordinates(),
            ModelCtx::Spatial { model, .. } => model.base_coordinates(),
            ModelCtx::Tree { kin, .. } => kin.base_coordinates(),
        }
    }

    /// The arm geometry of the ρ-level blocks (resolvers, composers).
    pub fn geometry(&self) -> ArmGeometry {
        match self {
            ModelCtx::Planar { map, .. } => ArmGeometry::Planar(*map),
            ModelCtx::Spatial { map, .. } | ModelCtx::Tree { map, .. } => {
                ArmGeometry::Spatial(*map)
            }
        }
    }

    /// The model's own joint limits (URDF `<limit>`; none for the planar model, whose
    /// thesis parameters state none).
    pub fn limits(&self) -> ModelLimits {
        match self {
            ModelCtx::Planar { .. } => ModelLimits::none(3),
            ModelCtx::Spatial { tree: Some(t), .. } => {
                ModelLimits::of_tree(t, Some(&SPATIAL6_PERM))
            }
            ModelCtx::Spatial { tree: None, .. } => ModelLimits::none(6),
            ModelCtx::Tree { tree, .. } => ModelLimits::of_tree(tree, None),
        }
    }

    /// Calls `v` with the concrete kinematics and a factory of the dynamics.
    ///
    /// # Errors
    /// The spatial model with a custom `[spatial]` geometry has no dynamics: the factory
    /// then returns [`MmError::Unsupported`].
    pub fn visit<V: ModelVisitor>(&self, v: V) -> V::Output {
        match self {
            ModelCtx::Planar {
                model, dynamics, ..
            } => {
                let d = *dynamics;
                v.visit(*model, &move || Ok(d))
            }
            ModelCtx::Spatial {
                model,
                tree,
                gravity_W,
                ..
            } => {
                let (tree, g) = (tree.clone(), *gravity_W);
                v.visit(*model, &move || match &tree {
                    Some(t) => TreeDynamics::new(t.clone(), g)?.with_permutation(&SPATIAL6_PERM),
                    None => Err(MmError::Unsupported(
                        "spatial6 has rigid-body dynamics only with the default geometry (models/spatial6.urdf); remove [spatial] or use model = \"urdf\"",
                    )),
                })
            }
            ModelCtx::Tree {
                tree,
                kin,
                gravity_W,
                ..
            } => {
                let (tree, g) = (tree.clone(), *gravity_W);
                v.visit((**kin).clone(), &move || TreeDynamics::new(tree.clone(), g))
            }
        }
    }

    /// Initial base heading θ (rad) of the configuration `q` (0 without a yaw coordinate).
    pub fn heading_of(&self, q: &[f64]) -> f64 {
        self.base().theta.map_or(0.0, |i| q[i])
    }
}
