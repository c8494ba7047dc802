//! URDF loader: [`Model::from_urdf_str`] and [`Model::from_urdf_file`] (parsed with roxmltree).
//!
//! Supported: `<link>` with `<inertial>` (`<origin xyz rpy>`, `<mass>`, full `<inertia>`
//! tensor), `<joint>` of type `revolute`, `continuous` (a revolute joint without position
//! limits; position = angle in rad), `prismatic` and `fixed`, with `<origin xyz rpy>`,
//! `<axis xyz>` (default (1, 0, 0), normalised; a zero axis is an error), `<limit>` (kept
//! as [`JointLimits`]). Ignored: `<visual>`, `<collision>`, `<dynamics>`, `<safety_controller>`,
//! `<calibration>`, `<material>`, `<gazebo>`, `<transmission>` and any other element.
//! Rejected with [`UrdfProblem::Unsupported`]: `floating` and `planar` joints and `<mimic>`.
//!
//! Validation (each error names the file, the line, the element and what is wrong; see
//! [`UrdfError`]): missing/duplicate names, unknown links, a link with two parent joints,
//! cycles, several roots, unknown joint types, negative or non-finite mass, an inertia
//! tensor with a negative principal moment (not positive semi-definite), malformed or
//! non-finite numbers. Zero moments and triangle-inequality violations are accepted, as
//! real robot descriptions (and other rigid-body libraries) have them.
//!
//! # Limits
//! Checked before any work that they bound, so that a hostile file can neither hang the
//! loader nor make the algorithms overflow:
//! * files: only regular files (not devices such as `/dev/zero`, FIFOs or folders), at
//!   most [`MAX_URDF_BYTES`] (16 MiB; also the limit of the text given to
//!   [`Model::from_urdf_str`]);
//! * tree size: at most [`MAX_MOVABLE_JOINTS`] movable joints and [`MAX_LINKS`] links,
//!   counted right after the XML parse (the mass matrix of the largest tree is 1000 × 1000);
//! * magnitudes: mass ≤ [`MAX_MASS`] kg, every inertia tensor entry ≤ [`MAX_INERTIA`]
//!   kg·m² in magnitude, every `<origin xyz>` component ≤ [`MAX_LENGTH`] m in magnitude
//!   (spatial inertias and forward kinematics stay far from overflow);
//! * axes: normalised after scaling by the largest |component| (`1e308 1e308 0` is the unit
//!   axis (1, 1, 0)/√2, not a NaN); an axis shorter than 1e-12 is a zero axis.
//!
//! Numbers in messages are in short form ([`mm_core::fmt_num`]: `1e308`); a user's text
//! longer than 40 characters is shortened with `…`.
//!
//! Construction time only: this module allocates freely.
#![allow(non_snake_case)]

use crate::algebra::{Inertia, Transform};
use crate::tree::model::{AxisKind, Body, Frame, FrameId, Joint, JointLimits, KinJoint, Model};
use mm_core::fmt_num;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

/// Largest URDF file (or text), bytes: 16 MiB.
pub const MAX_URDF_BYTES: u64 = 16 << 20;
/// Largest number of movable (`revolute`, `continuous`, `prismatic`) joints.
pub const MAX_MOVABLE_JOINTS: usize = 1000;
/// Largest number of `<link>` elements (and of `<joint>` elements).
pub const MAX_LINKS: usize = 10_000;
/// Largest link mass, kg.
pub const MAX_MASS: f64 = 1e6;
/// Largest magnitude of an inertia tensor entry (`ixx` … `izz`), kg·m².
pub const MAX_INERTIA: f64 = 1e6;
/// Largest magnitude of an `<origin xyz>` component (joint or inertial), m.
pub const MAX_LENGTH: f64 = 1e4;

/// `text`, shortened to 40 characters with `…` (a user's text quoted in a message).
fn short_text(text: &str) -> String {
    const MAX: usize = 40;
    if text.chars().count() <= MAX {
        text.to_string()
    } else {
        let head: String = text.chars().take(MAX).collect();
        format!("{head}…")
    }
}

/// What is wrong with a URDF element (the payload of [`UrdfError::Invalid`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfProblem {
    /// A required attribute is absent.
    #[error("missing attribute `{0}`")]
    MissingAttribute(String),
    /// A required child element is absent.
    #[error("missing element <{0}>")]
    MissingElement(String),
    /// A number or vector attribute cannot be used.
    #[error("attribute `{attribute}` = \"{value}\": {reason}")]
    BadNumber {
        /// Attribute name.
        attribute: String,
        /// Its text.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Two links or two joints share a name.
    #[error("duplicate {what} name `{name}`")]
    Duplicate {
        /// `"link"` or `"joint"`.
        what: String,
        /// The repeated name.
        name: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("unknown link `{0}`")]
    UnknownLink(String),
    /// A link is the child of two joints.
    #[error("link `{link}` is already the child of joint `{other_joint}`")]
    TwoParents {
        /// The link.
        link: String,
        /// The joint seen first.
        other_joint: String,
    },
    /// The joints form a cycle.
    #[error("kinematic cycle through link `{0}`")]
    Cycle(String),
    /// More than one link has no parent joint.
    #[error("two root links (links without a parent joint): `{0}` and `{1}`")]
    MultipleRoots(String, String),
    /// The joint type is not a URDF joint type.
    #[error("unknown joint type `{0}`")]
    UnknownJointType(String),
    /// A valid URDF feature this loader does not support.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A joint axis of zero length.
    #[error("zero joint axis")]
    ZeroAxis,
    /// A mass below zero.
    #[error("negative mass {} kg", fmt_num(*.0))]
    NegativeMass(f64),
    /// A value above its documented limit (see the [module docs](self), "Limits").
    #[error("{what} = {} exceeds the limit of {} {unit}", fmt_num(*.value), fmt_num(*.limit))]
    TooLarge {
        /// What, e.g. `"mass"` or `"inertia ixy"`.
        what: String,
        /// The value (its magnitude is compared).
        value: f64,
        /// The limit.
        limit: f64,
        /// Its unit, e.g. `"kg"`.
        unit: &'static str,
    },
    /// More links or joints than the documented limits.
    #[error("{count} {what}, more than the limit of {limit}")]
    TreeTooLarge {
        /// `"movable joints"`, `"links"` or `"joints"`.
        what: &'static str,
        /// How many the file has.
        count: usize,
        /// The limit ([`MAX_MOVABLE_JOINTS`] or [`MAX_LINKS`]).
        limit: usize,
    },
    /// An inertia tensor that no rigid body has.
    #[error("invalid inertia tensor: {0}")]
    InvalidInertia(String),
    /// Inconsistent joint limits.
    #[error("invalid limit: {0}")]
    InvalidLimit(String),
    /// The document is not a `<robot>`.
    #[error("the root element must be <robot>")]
    NotARobot,
    /// The robot has no links.
    #[error("no <link> elements")]
    NoLinks,
}

/// A URDF that cannot be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file cannot be read (missing, unreadable, not a regular file, not UTF-8).
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The path.
        file: String,
        /// The operating system's message, or what is wrong with the file.
        message: String,
    },
    /// The file or text is larger than [`MAX_URDF_BYTES`] (checked before it is read).
    #[error("{file}: {bytes} bytes, more than the limit of {limit} bytes (16 MiB)")]
    TooLarge {
        /// The source name.
        file: String,
        /// Its size (for a file that grows while read: the bytes read, limit + 1).
        bytes: u64,
        /// [`MAX_URDF_BYTES`].
        limit: u64,
    },
    /// The text is not well-formed XML.
    #[error("{file}:{line}:{column}: XML error: {message}")]
    Xml {
        /// The source name.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The parser's message.
        message: String,
    },
    /// An element is invalid.
    #[error("{file}:{line}: {element}: {problem}")]
    Invalid {
        /// The source name.
        file: String,
        /// 1-based line of the element.
        line: u32,
        /// The element with its name attribute, e.g. `<joint name="elbow">`; an element
        /// without a name is shown below the named link or joint that contains it, e.g.
        /// `<joint name="elbow"> <axis>` or `<link name="l1"> <inertial> <mass>`.
        element: String,
        /// What is wrong.
        problem: UrdfProblem,
    },
}

impl UrdfError {
    /// The problem, for [`UrdfError::Invalid`].
    pub fn problem(&self) -> Option<&UrdfProblem> {
        match self {
            UrdfError::Invalid { problem, .. } => Some(problem),
            _ => None,
        }
    }
    /// The 1-based line, where known.
    pub fn line(&self) -> Option<u32> {
        match self {
            UrdfError::Invalid { line, .. } | UrdfError::Xml { line, .. } => Some(*line),
            UrdfError::Io { .. } | UrdfError::TooLarge { .. } => None,
        }
    }
}

type Node<'a, 'i> = roxmltree::Node<'a, 'i>;

struct Ctx<'a> {
    file: &'a str,
}

impl Ctx<'_> {
    fn err(&self, node: Node<'_, '_>, problem: UrdfProblem) -> UrdfError {
        let pos = node.document().text_pos_at(node.range().start);
        let describe = |n: Node<'_, '_>| {
            let tag = n.tag_name().name();
            match n.attribute("name") {
                Some(name) => format!("<{tag} name=\"{name}\">"),
                None => format!("<{tag}>"),
            }
        };
        // The element, preceded by its ancestors up to the nearest named link or joint.
        let mut path = vec![describe(node)];
        if node.attribute("name").is_none() {
            for a in node.ancestors().skip(1).filter(|a| a.is_element()) {
                if a.has_tag_name("robot") {
                    break;
                }
                path.push(describe(a));
                if a.attribute("name").is_some() {
                    break;
                }
            }
        }
        path.reverse();
        let element = path.join(" ");
        UrdfError::Invalid {
            file: self.file.to_string(),
            line: pos.row,
            element,
            problem,
        }
    }

    fn attr<'n>(&self, node: Node<'n, '_>, name: &str) -> Result<&'n str, UrdfError> {
        node.attribute(name)
            .ok_or_else(|| self.err(node, UrdfProblem::MissingAttribute(name.into())))
    }

    fn bad(&self, node: Node<'_, '_>, attribute: &str, value: &str, reason: &str) -> UrdfError {
        self.err(
            node,
            UrdfProblem::BadNumber {
                attribute: attribute.into(),
                value: short_text(value),
                reason: reason.into(),
            },
        )
    }

    fn number(&self, node: Node<'_, '_>, attribute: &str, text: &str) -> Result<f64, UrdfError> {
        let x: f64 = text
            .trim()
            .parse()
            .map_err(|_| self.bad(node, attribute, text, "not a number"))?;
        if !x.is_finite() {
            return Err(self.bad(node, attribute, text, "not finite"));
        }
        Ok(x)
    }

    fn scalar(&self, node: Node<'_, '_>, attribute: &str) -> Result<Option<f64>, UrdfError> {
        match node.attribute(attribute) {
            None => Ok(None),
            Some(t) => self.number(node, attribute, t).map(Some),
        }
    }

    fn vec3(
        &self,
        node: Node<'_, '_>,
        attribute: &str,
        default: [f64; 3],
    ) -> Result<[f64; 3], UrdfError> {
        let Some(text) = node.attribute(attribute) else {
            return Ok(default);
        };
        let parts: Vec<&str> = text.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(self.bad(
                node,
                attribute,
                text,
                &format!("expected 3 numbers, got {}", parts.len()),
            ));
        }
        let mut out = [0.0; 3];
        for (k, (o, p)) in out.iter_mut().zip(&parts).enumerate() {
            let x: f64 = p.parse().map_err(|_| {
                self.bad(
                    node,
                    attribute,
                    text,
                    &format!("component {k} is not a number"),
                )
            })?;
            if !x.is_finite() {
                return Err(self.bad(
                    node,
                    attribute,
                    text,
                    &format!("component {k} is not finite"),
                ));
            }
            *o = x;
        }
        Ok(out)
    }

    /// `<origin xyz rpy>` child of `node` (identity if absent).
    fn origin(&self, node: Node<'_, '_>) -> Result<Transform, UrdfError> {
        match child(node, "origin") {
            None => Ok(Transform::identity()),
            Some(o) => {
                let xyz = self.vec3(o, "xyz", [0.0; 3])?;
                if let Some(k) = (0..3).find(|&k| xyz[k].abs() > MAX_LENGTH) {
                    return Err(self.err(
                        o,
                        UrdfProblem::TooLarge {
                            what: format!("xyz component {k}"),
                            value: xyz[k],
                            limit: MAX_LENGTH,
                            unit: "m",
                        },
                    ));
                }
                let rpy = self.vec3(o, "rpy", [0.0; 3])?;
                Ok(Transform::from_xyz_rpy(xyz, rpy))
            }
        }
    }

    /// The `<inertial>` of a link, expressed in the link frame.
    fn inertial(&self, link: Node<'_, '_>) -> Result<Inertia, UrdfError> {
        let Some(inertial) = child(link, "inertial") else {
            return Ok(Inertia::zero());
        };
        let X_LI = self.origin(inertial)?;
        let mass_node = child(inertial, "mass")
            .ok_or_else(|| self.err(inertial, UrdfProblem::MissingElement("mass".into())))?;
        let mass = self.number(mass_node, "value", self.attr(mass_node, "value")?)?;
        if mass < 0.0 {
            return Err(self.err(mass_node, UrdfProblem::NegativeMass(mass)));
        }
        if mass > MAX_MASS {
            return Err(self.err(
                mass_node,
                UrdfProblem::TooLarge {
                    what: "mass".into(),
                    value: mass,
                    limit: MAX_MASS,
                    unit: "kg",
                },
            ));
        }
        let inertia_node = child(inertial, "inertia")
            .ok_or_else(|| self.err(inertial, UrdfProblem::MissingElement("inertia".into())))?;
        let mut v = [0.0; 6];
        for (k, name) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
            .iter()
            .enumerate()
        {
            v[k] = self.scalar(inertia_node, name)?.unwrap_or(0.0);
            if v[k].abs() > MAX_INERTIA {
                return Err(self.err(
                    inertia_node,
                    UrdfProblem::TooLarge {
                        what: format!("inertia {name}"),
                        value: v[k],
                        limit: MAX_INERTIA,
                        unit: "kg·m²",
                    },
                ));
            }
        }
        let i = Matrix3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5]);
        if let Some(reason) = inertia_tensor_problem(&i) {
            return Err(self.err(inertia_node, UrdfProblem::InvalidInertia(reason)));
        }
        Ok(X_LI.act_inertia(&Inertia::new(mass, Vector3::zeros(), i)))
    }
}

/// Why `i` cannot be a rotational inertia (or `None` if it can): a principal moment is
/// negative, i.e. the tensor is not positive semi-definite (relative tolerance 1e-9 of
/// the largest moment).
///
/// Deliberately accepted, as by other rigid-body libraries, because real robot
/// descriptions contain them: zero moments (point masses, thin rods, massless links) and
/// moments that violate the triangle inequality `I1 + I2 ≥ I3` by CAD rounding.
fn inertia_tensor_problem(i: &Matrix3<f64>) -> Option<String> {
    if i.iter().all(|x| *x == 0.0) {
        return None;
    }
    let eig = SymmetricEigen::new(*i).eigenvalues;
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    let scale = e[2].abs().max(f64::MIN_POSITIVE);
    if e[0] < -1e-9 * scale {
        return Some(format!(
            "not positive semi-definite (principal moments {:.6e}, {:.6e}, {:.6e}): a moment of inertia cannot be negative",
            e[0], e[1], e[2]
        ));
    }
    None
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.has_tag_name(name))
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Fixed,
    Revolute,
    Continuous,
    Prismatic,
}

struct JointRec<'a, 'i> {
    node: Node<'a, 'i>,
    name: String,
    kind: Kind,
    parent: usize,
    child: usize,
    origin: Transform,
    axis: Vector3<f64>,
    limits: JointLimits,
}

struct LinkRec<'a, 'i> {
    node: Node<'a, 'i>,
    name: String,
    inertia: Inertia,
}

impl Model {
    /// Loads a model from URDF text. `source_name` (e.g. the file name) is only used in
    /// error messages. See the [module docs](crate::tree::urdf) for what is supported.
    ///
    /// # Errors
    /// [`UrdfError`] naming the source, line, element and problem.
    pub fn from_urdf_str(text: &str, source_name: &str) -> Result<Model, UrdfError> {
        let ctx = Ctx { file: source_name };
        if text.len() as u64 > MAX_URDF_BYTES {
            return Err(UrdfError::TooLarge {
                file: source_name.to_string(),
                bytes: text.len() as u64,
                limit: MAX_URDF_BYTES,
            });
        }
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let p = e.pos();
            UrdfError::Xml {
                file: source_name.to_string(),
                line: p.row,
                column: p.col,
                message: e.to_string(),
            }
        })?;
        let robot = doc.root_element();
        if !robot.has_tag_name("robot") {
            return Err(ctx.err(robot, UrdfProblem::NotARobot));
        }
        let name = robot.attribute("name").unwrap_or("").to_string();
        ctx.check_tree_size(robot)?;

        // Links.
        let mut links: Vec<LinkRec> = Vec::new();
        let mut link_index: HashMap<String, usize> = HashMap::new();
        for node in robot
            .children()
            .filter(|c| c.is_element() && c.has_tag_name("link"))
        {
            let lname = ctx.attr(node, "name")?.to_string();
            if link_index.contains_key(&lname) {
                return Err(ctx.err(
                    node,
                    UrdfProblem::Duplicate {
                        what: "link".into(),
                        name: lname,
                    },
                ));
            }
            let inertia = ctx.inertial(node)?;
            link_index.insert(lname.clone(), links.len());
            links.push(LinkRec {
                node,
                name: lname,
                inertia,
            });
        }
        if links.is_empty() {
            return Err(ctx.err(robot, UrdfProblem::NoLinks));
        }

        // Joints.
        let mut joints: Vec<JointRec> = Vec::new();
        let mut joint_names: HashMap<String, usize> = HashMap::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        for node in robot
            .children()
            .filter(|c| c.is_element() && c.has_tag_name("joint"))
        {
            let jname = ctx.attr(node, "name")?.to_string();
            if joint_names.contains_key(&jname) {
                return Err(ctx.err(
                    node,
                    UrdfProblem::Duplicate {
                        what: "joint".into(),
                        name: jname,
                    },
                ));
            }
            let type_text = ctx.attr(node, "type")?;
            let kind = match type_text {
                "fixed" => Kind::Fixed,
                "revolute" => Kind::Revolute,
                "continuous" => Kind::Continuous,
                "prismatic" => Kind::Prismatic,
                "floating" | "planar" => {
                    return Err(ctx.err(
                        node,
                        UrdfProblem::Unsupported(format!(
                            "joint type `{type_text}` (model a mobile base as prismatic/continuous joints)"
                        )),
                    ))
                }
                other => return Err(ctx.err(node, UrdfProblem::UnknownJointType(other.into()))),
            };
            if let Some(m) = child(node, "mimic") {
                return Err(ctx.err(
                    m,
                    UrdfProblem::Unsupported(format!("<mimic> on joint `{jname}`")),
                ));
            }
            let link_of = |tag: &str| -> Result<usize, UrdfError> {
                let n = child(node, tag)
                    .ok_or_else(|| ctx.err(node, UrdfProblem::MissingElement(tag.into())))?;
                let l = ctx.attr(n, "link")?;
                link_index
                    .get(l)
                    .copied()
                    .ok_or_else(|| ctx.err(node, UrdfProblem::UnknownLink(l.into())))
            };
            let parent = link_of("parent")?;
            let childl = link_of("child")?;
            if parent == childl {
                return Err(ctx.err(node, UrdfProblem::Cycle(links[parent].name.clone())));
            }
            if let Some(other) = parent_joint[childl] {
                return Err(ctx.err(
                    node,
                    UrdfProblem::TwoParents {
                        link: links[childl].name.clone(),
                        other_joint: joints[other].name.clone(),
                    },
                ));
            }
            let origin = ctx.origin(node)?;
            let mut axis = Vector3::x();
            let mut limits = JointLimits::default();
            if kind != Kind::Fixed {
                if let Some(a) = child(node, "axis") {
                    let xyz = ctx.vec3(a, "xyz", [1.0, 0.0, 0.0])?;
                    axis = unit_axis(xyz).ok_or_else(|| ctx.err(a, UrdfProblem::ZeroAxis))?;
                    // Exact unit vectors for axis-aligned joints (FK fast path).
                    match AxisKind::of(&axis) {
                        AxisKind::X(s) => axis = Vector3::x() * s as f64,
                        AxisKind::Y(s) => axis = Vector3::y() * s as f64,
                        AxisKind::Z(s) => axis = Vector3::z() * s as f64,
                        AxisKind::General => {}
                    }
                }
                if let Some(l) = child(node, "limit") {
                    limits = ctx.limits(l, kind)?;
                }
            }
            parent_joint[childl] = Some(joints.len());
            joint_names.insert(jname.clone(), joints.len());
            joints.push(JointRec {
                node,
                name: jname,
                kind,
                parent,
                child: childl,
                origin,
                axis,
                limits,
            });
        }

        // Root: the unique link without a parent joint.
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        if roots.len() > 1 {
            return Err(ctx.err(
                links[roots[1]].node,
                UrdfProblem::MultipleRoots(
                    links[roots[0]].name.clone(),
                    links[roots[1]].name.clone(),
                ),
            ));
        }
        let Some(&root) = roots.first() else {
            // Every link has a parent: the graph is a union of cycles.
            let j = &joints[0];
            return Err(ctx.err(j.node, UrdfProblem::Cycle(links[j.child].name.clone())));
        };

        // Children of each link, in file order.
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        for (j, rec) in joints.iter().enumerate() {
            children[rec.parent].push(j);
        }

        // Depth-first traversal from the root; joints in pre-order, children in file order.
        let mut bodies: Vec<Body> = Vec::new();
        let mut frames: Vec<Frame> = vec![Frame {
            name: links[root].name.clone(),
            body: None,
            X_BF: Transform::identity(),
        }];
        let mut root_inertia = links[root].inertia;
        // Per link: (body, placement of the link frame in the body frame, depth).
        let mut place: Vec<Option<(Option<usize>, Transform, usize)>> = vec![None; links.len()];
        place[root] = Some((None, Transform::identity(), 0));
        let mut visited = 1usize;
        let mut max_depth = 0usize;
        let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            let rec = &joints[j];
            let (body, X_BL, depth) = place[rec.parent].expect("parent visited before child");
            let X_BC = X_BL.compose(&rec.origin);
            let child_inertia = links[rec.child].inertia;
            let (cbody, cplace, cdepth) = match rec.kind {
                Kind::Fixed => {
                    let add = X_BC.act_inertia(&child_inertia);
                    match body {
                        None => root_inertia += add,
                        Some(b) => bodies[b].inertia += add,
                    }
                    (body, X_BC, depth)
                }
                Kind::Revolute | Kind::Continuous | Kind::Prismatic => {
                    let k = bodies.len();
                    let joint = if rec.kind == Kind::Prismatic {
                        Joint::Prismatic { axis: rec.axis }
                    } else {
                        Joint::Revolute { axis: rec.axis }
                    };
                    bodies.push(Body {
                        name: links[rec.child].name.clone(),
                        joint_name: rec.name.clone(),
                        parent: body,
                        X_PJ: X_BC,
                        joint,
                        axis_kind: AxisKind::of(&rec.axis),
                        idx_q: k,
                        idx_v: k,
                        inertia: child_inertia,
                        limits: rec.limits,
                    });
                    (Some(k), Transform::identity(), depth + 1)
                }
            };
            max_depth = max_depth.max(cdepth);
            frames.push(Frame {
                name: links[rec.child].name.clone(),
                body: cbody,
                X_BF: cplace,
            });
            place[rec.child] = Some((cbody, cplace, cdepth));
            visited += 1;
            stack.extend(children[rec.child].iter().rev().copied());
        }
        if visited != links.len() {
            // Links not reachable from the root each have a parent: they lie on a cycle.
            let l = (0..links.len())
                .find(|&l| place[l].is_none())
                .expect("an unvisited link exists");
            let j = parent_joint[l].expect("non-root links have a parent joint");
            return Err(ctx.err(joints[j].node, UrdfProblem::Cycle(links[l].name.clone())));
        }

        // Default end-effector: the unique leaf link.
        let leaves: Vec<usize> = (0..links.len())
            .filter(|&l| children[l].is_empty())
            .collect();
        let default_ee = if leaves.len() == 1 {
            let lname = &links[leaves[0]].name;
            frames.iter().position(|f| &f.name == lname).map(FrameId)
        } else {
            None
        };
        let n = bodies.len();
        let kin = bodies.iter().map(KinJoint::of).collect();
        Ok(Model {
            name,
            source: source_name.to_string(),
            root_name: links[root].name.clone(),
            root_inertia,
            bodies,
            kin,
            frames,
            nq: n,
            nv: n,
            default_ee,
            max_depth,
        })
    }

    /// Loads a model from a URDF file (see [`Model::from_urdf_str`]); errors name the path.
    ///
    /// Only a regular file of at most [`MAX_URDF_BYTES`] is read (a device, FIFO or
    /// folder is refused before reading; a file that grows while read is cut at the limit
    /// and refused).
    ///
    /// # Errors
    /// [`UrdfError::Io`] (missing, unreadable, not a regular file, not UTF-8),
    /// [`UrdfError::TooLarge`], and the errors of [`Model::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, UrdfError> {
        let (text, file) = Model::read_urdf_file(path)?;
        Model::from_urdf_str(&text, &file)
    }

    /// The text of the URDF file `path` and its name for messages, read as
    /// [`Model::from_urdf_file`] reads it (a regular file of at most [`MAX_URDF_BYTES`]):
    /// for a caller that keeps the source (e.g. to serialise the model).
    ///
    /// # Errors
    /// [`UrdfError::Io`] naming the file.
    pub fn read_urdf_file(path: impl AsRef<Path>) -> Result<(String, String), UrdfError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let text = read_urdf_text(path, &file)?;
        Ok((text, file))
    }
}

/// Reads the regular file `path` (named `file` in errors) of at most [`MAX_URDF_BYTES`].
fn read_urdf_text(path: &Path, file: &str) -> Result<String, UrdfError> {
    let io = |message: String| UrdfError::Io {
        file: file.to_string(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "a device, FIFO or socket"
        };
        return Err(io(format!("not a regular file ({what})")));
    }
    let too_large = |bytes: u64| UrdfError::TooLarge {
        file: file.to_string(),
        bytes,
        limit: MAX_URDF_BYTES,
    };
    if meta.len() > MAX_URDF_BYTES {
        return Err(too_large(meta.len()));
    }
    let f = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut buf = Vec::with_capacity(meta.len() as usize);
    f.take(MAX_URDF_BYTES + 1)
        .read_to_end(&mut buf)
        .map_err(|e| io(e.to_string()))?;
    if buf.len() as u64 > MAX_URDF_BYTES {
        return Err(too_large(buf.len() as u64));
    }
    String::from_utf8(buf).map_err(|e| {
        io(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// The unit vector along `xyz`, or `None` for a zero axis (length ≤ 1e-12). Scaled by the
/// largest |component| before the norm is taken, so no component overflows or underflows
/// (`[1e308, 1e308, 0]` gives (1, 1, 0)/√2). Axis-aligned directions are made exact unit
/// vectors (the forward-kinematics fast path).
fn unit_axis(xyz: [f64; 3]) -> Option<Vector3<f64>> {
    let scale = xyz.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return None;
    }
    let v = Vector3::new(xyz[0] / scale, xyz[1] / scale, xyz[2] / scale);
    let n = v.norm(); // in [1, √3]
                      // The true length is scale · n (may overflow to +inf: then certainly not zero).
    if scale * n <= 1e-12 {
        return None;
    }
    let axis = v / n;
    Some(match AxisKind::of(&axis) {
        AxisKind::X(s) => Vector3::x() * s as f64,
        AxisKind::Y(s) => Vector3::y() * s as f64,
        AxisKind::Z(s) => Vector3::z() * s as f64,
        AxisKind::General => axis,
    })
}

impl Ctx<'_> {
    /// The tree-size limits, checked on the parsed document before any link is built.
    fn check_tree_size(&self, robot: Node<'_, '_>) -> Result<(), UrdfError> {
        let (mut links, mut joints, mut movable) = (0usize, 0usize, 0usize);
        for c in robot.children().filter(|c| c.is_element()) {
            if c.has_tag_name("link") {
                links += 1;
            } else if c.has_tag_name("joint") {
                joints += 1;
                if matches!(
                    c.attribute("type"),
                    Some("revolute" | "continuous" | "prismatic")
                ) {
                    movable += 1;
                }
            }
        }
        for (what, count, limit) in [
            ("links", links, MAX_LINKS),
            ("joints", joints, MAX_LINKS),
            ("movable joints", movable, MAX_MOVABLE_JOINTS),
        ] {
            if count > limit {
                return Err(self.err(robot, UrdfProblem::TreeTooLarge { what, count, limit }));
            }
        }
        Ok(())
    }

    fn limits(&self, l: Node<'_, '_>, kind: Kind) -> Result<JointLimits, UrdfError> {
        let mut lim = JointLimits {
            lower: self.scalar(l, "lower")?,
            upper: self.scalar(l, "upper")?,
            velocity: self.scalar(l, "velocity")?,
            effort: self.scalar(l, "effort")?,
        };
        if kind == Kind::Continuous {
            lim.lower = None;
            lim.upper = None;
        }
        if let (Some(lo), Some(hi)) = (lim.lower, lim.upper) {
            if lo > hi {
                return Err(self.err(
                    l,
                    UrdfProblem::InvalidLimit(format!(
                        "lower {} > upper {}",
                        fmt_num(lo),
                        fmt_num(hi)
                    )),
                ));
            }
        }
        for (name, v) in [("velocity", lim.velocity), ("effort", lim.effort)] {
            if let Some(x) = v {
                if x < 0.0 {
                    return Err(self.err(
                        l,
                        UrdfProblem::InvalidLimit(format!("{name} {} < 0", fmt_num(x))),
                    ));
                }
            }
        }
        Ok(lim)
    }
}
