//! The immutable, validated kinematic tree [`Model`].
//!
//! # Data layout
//! * The **root link** of the URDF is fixed to the world W: its frame *is* W. It is not a
//!   body; everything attached to it through fixed joints stays world-fixed.
//! * **Bodies** = the movable joints with the links they move. Body `i` has exactly one
//!   joint (one position coordinate `q[idx_q]`, one velocity coordinate `v[idx_v]`),
//!   a parent body index `parent` (`None` = the root/world) with `parent < i`, and a
//!   fixed placement `X_PJ` of its joint frame J in the parent body frame P (for the root:
//!   in W). The body frame B is the joint frame moved by the joint: `X_PB(q) = X_PJ · X_J(q)`.
//!   It coincides with the URDF child link's frame.
//! * **Order**: bodies (and so `q`, `v` coordinates: `idx_q = idx_v = i` today, but the
//!   two are kept apart) are numbered depth-first from the root, children in file order
//!   (the contract of `mm-sim inspect` field `joints`).
//! * Links attached through **fixed joints** are merged into the body that carries them:
//!   their inertials are transformed into the body frame and added to its [`Inertia`].
//! * **Frames**: every URDF link is a named [`Frame`] (parent body or root + fixed
//!   placement `X_BF`), so the pose/Jacobian of any link is available, including merged
//!   ones. Frames are numbered in the same depth-first order (the root link is frame 0).
//! * Gravity is not part of the kinematic model.
#![allow(non_snake_case)]

use crate::algebra::{rotation_from_sin_cos, Inertia, Motion, Transform};
use crate::scalar::Real;
use crate::tree::error::ModelError;
use mm_core::format::close_names;
use nalgebra::{Matrix3, Vector3};

/// Which coordinate axis a unit joint axis is, if any (a fast path for FK).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AxisKind {
    /// ±x (sign in the payload: +1 or −1).
    X(i8),
    /// ±y.
    Y(i8),
    /// ±z.
    Z(i8),
    /// Any other direction.
    General,
}

impl AxisKind {
    pub(crate) fn of(axis: &Vector3<f64>) -> Self {
        let s = |v: f64| if v > 0.0 { 1 } else { -1 };
        if axis.y == 0.0 && axis.z == 0.0 {
            AxisKind::X(s(axis.x))
        } else if axis.x == 0.0 && axis.z == 0.0 {
            AxisKind::Y(s(axis.y))
        } else if axis.x == 0.0 && axis.y == 0.0 {
            AxisKind::Z(s(axis.z))
        } else {
            AxisKind::General
        }
    }
}

/// A movable joint, with its unit axis in the joint frame.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Joint {
    /// Rotation by `q` (rad) about `axis` (URDF `revolute` and `continuous`).
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Translation by `q` (m) along `axis` (URDF `prismatic`).
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
}

impl Joint {
    /// The unit axis in the joint frame.
    #[inline]
    pub fn axis(&self) -> &Vector3<f64> {
        match self {
            Joint::Revolute { axis } | Joint::Prismatic { axis } => axis,
        }
    }

    /// Number of position coordinates (1).
    #[inline]
    pub fn nq(&self) -> usize {
        1
    }

    /// Number of velocity coordinates (1).
    #[inline]
    pub fn nv(&self) -> usize {
        1
    }

    /// The joint transform `X_J(q)` = placement of the body frame in the joint frame, for
    /// a joint position `q` (rad or m) of any scalar `T` ([`Real`]; the axis is an `f64`
    /// parameter).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    #[inline]
    pub fn transform<T: Real>(&self, q: T) -> Transform<T> {
        let axis = self.axis().map(T::of_f64);
        match self {
            Joint::Revolute { .. } => {
                let (s, c) = q.fast_sin_cos();
                Transform::from_rotation(rotation_from_sin_cos(&axis, s, c))
            }
            Joint::Prismatic { .. } => Transform::from_translation(axis * q),
        }
    }

    /// The motion subspace `S` in the body (= joint) frame, [angular; linear]: the body's
    /// spatial velocity relative to its parent is `S q̇`. Revolute: `(axis, 0)`;
    /// prismatic: `(0, axis)`. It is constant in the body frame (`Ṡ = 0` there).
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self {
            Joint::Revolute { axis } => Motion::new(*axis, Vector3::zeros()),
            Joint::Prismatic { axis } => Motion::new(Vector3::zeros(), *axis),
        }
    }
}

/// Limits of a joint from the URDF `<limit>` element (each optional).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointLimits {
    /// Lower position limit (rad or m); `None` for continuous joints or when absent.
    pub lower: Option<f64>,
    /// Upper position limit (rad or m).
    pub upper: Option<f64>,
    /// Velocity limit (rad/s or m/s), ≥ 0.
    pub velocity: Option<f64>,
    /// Effort limit (N·m or N), ≥ 0.
    pub effort: Option<f64>,
}

/// A movable body: one joint and the links it moves (merged through fixed joints).
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub(crate) name: String,
    pub(crate) joint_name: String,
    pub(crate) parent: Option<usize>,
    pub(crate) X_PJ: Transform,
    pub(crate) joint: Joint,
    pub(crate) axis_kind: AxisKind,
    pub(crate) idx_q: usize,
    pub(crate) idx_v: usize,
    pub(crate) inertia: Inertia,
    pub(crate) limits: JointLimits,
}

impl Body {
    /// Name of the URDF link that is this body's frame (the joint's child link).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Name of the movable URDF joint.
    pub fn joint_name(&self) -> &str {
        &self.joint_name
    }
    /// Parent body index (`< self` index), or `None` if the parent is the root link (world).
    pub fn parent(&self) -> Option<usize> {
        self.parent
    }
    /// `X_PJ`: the fixed placement of the joint frame in the parent body frame (or in W for
    /// the root), from the URDF joint `<origin>` (composed with any fixed joints between).
    pub fn placement(&self) -> &Transform {
        &self.X_PJ
    }
    /// The joint.
    pub fn joint(&self) -> &Joint {
        &self.joint
    }
    /// Index of the joint's position coordinate in `q`.
    pub fn idx_q(&self) -> usize {
        self.idx_q
    }
    /// Index of the joint's velocity coordinate in `v`.
    pub fn idx_v(&self) -> usize {
        self.idx_v
    }
    /// Spatial inertia in the body frame, including every link merged by fixed joints.
    pub fn inertia(&self) -> &Inertia {
        &self.inertia
    }
    /// Joint limits (whatever the URDF gave).
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }
    /// `X_PB(q) = X_PJ · X_J(q)`: placement of this body in its parent for joint
    /// position `q` (rad or m) of any scalar `T` ([`Real`]; `X_PJ` and the axis are `f64`
    /// parameters).
    ///
    /// Scalar `T`: any [`Real`] (`f64`, `f32`, dual numbers such as `num_dual::Dual64`);
    /// the model's parameters stay `f64`.
    #[inline]
    pub fn parent_placement<T: Real>(&self, q: T) -> Transform<T> {
        joint_placement(&self.X_PJ, &self.joint, self.axis_kind, q)
    }
}

/// The part of a body the kinematic loops read, packed contiguously (≈ 140 bytes instead
/// of the full [`Body`] with names, limits and inertia).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct KinJoint {
    pub(crate) X_PJ: Transform,
    pub(crate) joint: Joint,
    pub(crate) axis_kind: AxisKind,
    /// Parent body index, or [`NO_PARENT`].
    pub(crate) parent: u32,
    pub(crate) idx_q: u32,
    pub(crate) idx_v: u32,
    /// `X_PJ.rotation` is exactly the identity (URDF `rpy="0 0 0"`): FK skips a 3×3 product.
    pub(crate) rot_identity: bool,
}

/// `KinJoint::parent` of a body attached to the root.
pub(crate) const NO_PARENT: u32 = u32::MAX;

impl KinJoint {
    pub(crate) fn of(b: &Body) -> Self {
        Self {
            X_PJ: b.X_PJ,
            joint: b.joint,
            axis_kind: b.axis_kind,
            parent: b.parent.map_or(NO_PARENT, |p| p as u32),
            idx_q: b.idx_q as u32,
            idx_v: b.idx_v as u32,
            rot_identity: b.X_PJ.rotation == Matrix3::identity(),
        }
    }
}

/// A placement `(R, p)` read in the scalar `T` of an algorithm, column by column: a model
/// parameter (`f64`, converted entry by entry where it is read, so that nothing is copied
/// for `T = f64`) or a placement already in `T`.
pub(crate) trait PlacementIn<T: Real> {
    /// Column `j` of `R`.
    fn col(&self, j: usize) -> Vector3<T>;
    /// `R`.
    fn rot(&self) -> Matrix3<T>;
    /// `p`.
    fn trans(&self) -> Vector3<T>;
}

/// A model's `f64` placement as a [`PlacementIn`] of any scalar.
pub(crate) struct ParamPlacement<'a>(pub(crate) &'a Transform);

impl<T: Real> PlacementIn<T> for ParamPlacement<'_> {
    #[inline(always)]
    fn col(&self, j: usize) -> Vector3<T> {
        let r = &self.0.rotation;
        Vector3::new(
            T::of_f64(r[(0, j)]),
            T::of_f64(r[(1, j)]),
            T::of_f64(r[(2, j)]),
        )
    }
    #[inline(always)]
    fn rot(&self) -> Matrix3<T> {
        self.0.rotation.map(T::of_f64)
    }
    #[inline(always)]
    fn trans(&self) -> Vector3<T> {
        self.0.translation.map(T::of_f64)
    }
}

/// A placement in the scalar `T` as a [`PlacementIn`].
pub(crate) struct StatePlacement<'a, T>(pub(crate) &'a Transform<T>);

impl<T: Real> PlacementIn<T> for StatePlacement<'_, T> {
    #[inline(always)]
    fn col(&self, j: usize) -> Vector3<T> {
        self.0.rotation.column(j).into_owned()
    }
    #[inline(always)]
    fn rot(&self) -> Matrix3<T> {
        self.0.rotation
    }
    #[inline(always)]
    fn trans(&self) -> Vector3<T> {
        self.0.translation
    }
}

/// `X_PJ · X_J(q)` with fast paths for axis-aligned joints, for the parameter `X_PJ`
/// (`f64`) and a joint position of any scalar `T`.
#[inline(always)]
pub(crate) fn joint_placement<T: Real>(
    X_PJ: &Transform,
    joint: &Joint,
    kind: AxisKind,
    q: T,
) -> Transform<T> {
    joint_placement_from(&ParamPlacement(X_PJ), joint, kind, q)
}

/// `X · X_J(q)` with fast paths for axis-aligned joints, for a placement `X` read in the
/// scalar `T` ([`PlacementIn`]; the joint axis is an `f64` parameter).
#[inline(always)]
pub(crate) fn joint_placement_from<T: Real>(
    X: &impl PlacementIn<T>,
    joint: &Joint,
    kind: AxisKind,
    q: T,
) -> Transform<T> {
    match joint {
        Joint::Revolute { axis } => {
            let (s, c) = q.fast_sin_cos();
            let rot = match kind {
                AxisKind::Z(sign) => {
                    let s = s * T::of_f64(sign as f64);
                    let (c0, c1) = (X.col(0), X.col(1));
                    let n0 = c0 * c + c1 * s;
                    let n1 = c1 * c - c0 * s;
                    Matrix3::from_columns(&[n0, n1, X.col(2)])
                }
                AxisKind::Y(sign) => {
                    // Ry: x' = c x − s z, z' = s x + c z (columns)
                    let s = s * T::of_f64(sign as f64);
                    let (c0, c2) = (X.col(0), X.col(2));
                    let n0 = c0 * c - c2 * s;
                    let n2 = c0 * s + c2 * c;
                    Matrix3::from_columns(&[n0, X.col(1), n2])
                }
                AxisKind::X(sign) => {
                    let s = s * T::of_f64(sign as f64);
                    let (c1, c2) = (X.col(1), X.col(2));
                    let n1 = c1 * c + c2 * s;
                    let n2 = c2 * c - c1 * s;
                    Matrix3::from_columns(&[X.col(0), n1, n2])
                }
                AxisKind::General => X.rot() * rotation_from_sin_cos(&axis.map(T::of_f64), s, c),
            };
            Transform::new(rot, X.trans())
        }
        Joint::Prismatic { axis } => {
            let r = X.rot();
            Transform::new(r, X.trans() + r * (axis.map(T::of_f64) * q))
        }
    }
}

/// Identifier of a [`Frame`] of a [`Model`] (an index into [`Model::frames`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub usize);

/// Identifier of a movable joint of a [`Model`]: the index of the [`Body`] it moves
/// (an index into [`Model::bodies`]; its coordinates are [`Body::idx_q`] / [`Body::idx_v`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// A named frame rigidly attached to a body (or to the root link = world).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub(crate) name: String,
    pub(crate) body: Option<usize>,
    pub(crate) X_BF: Transform,
}

impl Frame {
    /// The URDF link name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The body the frame is attached to, or `None` for the root link (world-fixed).
    pub fn body(&self) -> Option<usize> {
        self.body
    }
    /// `X_BF`: the fixed placement of the frame in its body frame (or in W).
    pub fn placement(&self) -> &Transform {
        &self.X_BF
    }
}

/// An immutable, validated kinematic tree; see the [module docs](self) for the layout.
///
/// Build it with [`Model::from_urdf_str`] / [`Model::from_urdf_file`] or take a built-in
/// robot from [`crate::robots`].
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    /// Where the model came from (the URDF file or source name), for messages.
    pub(crate) source: String,
    pub(crate) root_name: String,
    pub(crate) root_inertia: Inertia,
    pub(crate) bodies: Vec<Body>,
    /// Hot copy of `bodies` for the kinematic loops (same order).
    pub(crate) kin: Vec<KinJoint>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    pub(crate) default_ee: Option<FrameId>,
    pub(crate) max_depth: usize,
}

impl Model {
    /// The robot name (URDF `<robot name>`).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The source the model was loaded from: the URDF file path of
    /// [`Model::from_urdf_file`] or the `source_name` of [`Model::from_urdf_str`] (named in
    /// the model's error messages).
    pub fn source(&self) -> &str {
        &self.source
    }
    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// Number of movable bodies (= movable joints).
    pub fn nbodies(&self) -> usize {
        self.bodies.len()
    }
    /// The bodies, in coordinate order (parents before children).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// Body `i`. Panics if `i >= nbodies()` (an index from this model is always valid).
    pub fn body(&self, i: usize) -> &Body {
        &self.bodies[i]
    }
    /// Name of the root link (fixed to the world; its frame is W).
    pub fn root_name(&self) -> &str {
        &self.root_name
    }
    /// Inertia of everything fixed to the root link, in W (irrelevant for dynamics).
    pub fn root_inertia(&self) -> &Inertia {
        &self.root_inertia
    }
    /// All frames (one per URDF link), depth-first; frame 0 is the root link.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// Frame `id`. Panics if `id` does not come from this model.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }
    /// The frame of the link called `name`.
    ///
    /// # Errors
    /// [`ModelError::UnknownFrame`] naming the model, `name` and the close link names.
    pub fn frame_id(&self, name: &str) -> Result<FrameId, ModelError> {
        self.find_frame(name)
            .ok_or_else(|| ModelError::UnknownFrame {
                model: self.name.clone(),
                file: self.source.clone(),
                name: name.to_string(),
                candidates: close_names(name, self.frames.iter().map(|f| f.name.as_str())),
            })
    }
    /// The frame of the link called `name`, if any (the lookup of [`Model::frame_id`]
    /// without the error; does not allocate).
    pub fn find_frame(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name).map(FrameId)
    }
    /// The movable joint called `name`.
    ///
    /// # Errors
    /// [`ModelError::UnknownJoint`] naming the model, `name` and the close movable joint
    /// names (fixed joints are merged into their parent body and have no id).
    pub fn joint_id(&self, name: &str) -> Result<JointId, ModelError> {
        self.find_joint(name)
            .ok_or_else(|| ModelError::UnknownJoint {
                model: self.name.clone(),
                file: self.source.clone(),
                name: name.to_string(),
                candidates: close_names(name, self.joint_names()),
            })
    }
    /// The movable joint called `name`, if any (the lookup of [`Model::joint_id`] without
    /// the error; does not allocate).
    pub fn find_joint(&self, name: &str) -> Option<JointId> {
        self.bodies
            .iter()
            .position(|b| b.joint_name == name)
            .map(JointId)
    }
    /// The body moved by joint `id`. Panics if `id` does not come from this model.
    pub fn joint_body(&self, id: JointId) -> &Body {
        &self.bodies[id.0]
    }
    /// The default end-effector frame: the unique leaf link of the URDF (a link that is no
    /// joint's parent), if there is exactly one; otherwise `None` and the caller must name
    /// the frame.
    pub fn default_ee(&self) -> Option<FrameId> {
        self.default_ee
    }
    /// Names of the movable joints in coordinate order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.bodies.iter().map(|b| b.joint_name.as_str())
    }
    /// Largest number of bodies on a root-to-leaf path (≤ `nbodies`).
    pub fn max_depth(&self) -> usize {
        self.max_depth
    }
    /// Total mass of all bodies plus the root, kg.
    pub fn total_mass(&self) -> f64 {
        self.root_inertia.mass + self.bodies.iter().map(|b| b.inertia.mass).sum::<f64>()
    }
    /// Whether body `ancestor` is `body` or on its path to the root.
    pub fn is_ancestor(&self, ancestor: usize, body: usize) -> bool {
        let mut k = Some(body);
        while let Some(i) = k {
            if i == ancestor {
                return true;
            }
            if i < ancestor {
                return false;
            }
            k = self.bodies[i].parent;
        }
        false
    }
}
