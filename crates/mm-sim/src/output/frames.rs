//! The poses a viewer draws of one configuration, from the model's own forward kinematics:
//! every displayed frame (the base, the joint origins, the end-effector) in W, the link
//! segments between them, the base pose and the size of its footprint.
//!
//! The replay page (`replay.html`) and other viewers draw these points and never evaluate
//! kinematics themselves, so what they show is what the simulator computed.
//!
//! | model | frames (in order) | segments |
//! |---|---|---|
//! | `planar3` | `base` (x_b, 0, 0), `arm_base` (Eq. 3.3's p_WA), `elbow`, `ee` | base–arm_base–elbow–ee |
//! | `spatial6` | `base` (x_b, y_b, 0), `arm_base` (Eq. 3.15's p_WA, on the ground), `shoulder` (l1 above it), `elbow`, `ee` | the chain in order |
//! | `ridgeback_ur10`, `urdf` | the base body (the yaw joint's), the arm mount, every other movable body's origin (its joint), the end-effector frame | each body to its parent, the arm's first body to the mount |
//!
//! The end-effector pose is the model's [`Kinematics::ee_pose`], the function the plants
//! evaluate for `p_WE` (`trajectory.csv`'s `ee_x, ee_y, ee_z`); the other points are
//! the same model's FK of the intermediate frames: Eq. (3.1)'s first link for the planar
//! arm, Eq. (3.13)'s upper arm for the spatial arm, [`mm_kinematics::tree::fk()`] of every
//! body for a URDF tree (the base's prismatic x and y bodies are not drawn: their origins
//! lie on the world axes).
//!
//! [`FrameExport::update`] allocates nothing (its buffers are allocated by
//! [`FrameExport::new`]).
#![allow(non_snake_case)]

use crate::blocks::ModelCtx;
use mm_core::na::{Isometry3, Matrix3, Rotation3, Vector3};
use mm_core::validate::check_vec;
use mm_core::{ArmTask, BaseCoordinates, Kinematics, MmError, SplitKinematics};
use mm_kinematics::tree::{fk, Data};
use mm_kinematics::{MobileTree, PlanarModel, SpatialModel};

/// Footprint of the Clearpath Ridgeback, m (length along the base's x axis, width, height),
/// as in `models/ridgeback_ur10.urdf`'s inertia box.
pub const RIDGEBACK_FOOTPRINT: [f64; 3] = [0.96, 0.793, 0.316];

/// The world pose of one displayed frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePose {
    /// Origin p_WF, m, W.
    pub p: Vector3<f64>,
    /// Orientation R_WF (columns: the frame's axes in W).
    pub r: Matrix3<f64>,
}

impl FramePose {
    fn identity() -> Self {
        Self {
            p: Vector3::zeros(),
            r: Matrix3::identity(),
        }
    }
}

/// The base pose in the plane: position (x, y) in m (W) and heading θ in rad (0 and 0 for
/// coordinates the model does not have, e.g. y and θ of the planar model).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BasePose {
    /// x_b, m.
    pub x: f64,
    /// y_b, m.
    pub y: f64,
    /// θ, rad.
    pub theta: f64,
}

/// The box a viewer draws for the base, in the base frame B (origin at the base pose,
/// x along the heading, the up axis of the model's view: y_W for the planar model, z_W
/// otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Extent along B's x axis, m.
    pub length: f64,
    /// Extent along B's lateral axis (z_W for planar, y_B for the spatial models), m
    /// (0 for the planar model: it has no lateral extent).
    pub width: f64,
    /// Extent along the up axis, m.
    pub height: f64,
    /// Centre of the box in B (x, lateral, up), m.
    pub center: [f64; 3],
}

/// Which plane the model moves in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Space {
    /// The vertical x-y plane of W (y up): the thesis' planar model.
    PlanarXY,
    /// 3-D with z_W up (spatial and URDF models): top (x-y) and side (x-z) views.
    Spatial,
}

#[derive(Debug, Clone)]
enum Kind {
    Planar(PlanarModel),
    Spatial(SpatialModel),
    Tree(Box<TreeParts>),
}

#[derive(Debug, Clone)]
struct TreeParts {
    kin: MobileTree,
    data: Data,
    /// Displayed bodies in frame order after the base and the mount; `(frame index, body)`.
    bodies: Vec<(usize, usize)>,
    /// Frame index of the base body (`None` if the tree has no yaw joint).
    base_body: Option<(usize, usize)>,
    /// Frame index, body (None: fixed to the world) and placement in its body of the mount.
    mount: (usize, Option<usize>, mm_kinematics::algebra::Transform),
    /// The arm task (for the origin of the ρ map's arm frame) and zero velocities.
    task: ArmTask,
    zeros: Vec<f64>,
}

/// The displayed frames of a model and their poses at the last [`FrameExport::update`].
#[derive(Debug, Clone)]
pub struct FrameExport {
    kind: Kind,
    names: Vec<String>,
    segments: Vec<[usize; 2]>,
    poses: Vec<FramePose>,
    ee_index: usize,
    base_idx: BaseCoordinates,
    base: BasePose,
    footprint: Footprint,
    space: Space,
    nq: usize,
    x_we: Isometry3<f64>,
    rho_center: Vector3<f64>,
}

fn rot_z(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::z_axis(), a).matrix()
}

fn rot_minus_y(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&-Vector3::y_axis(), a).matrix()
}

impl FrameExport {
    /// The displayed frames of `model` (see the [module docs](self)); all poses are at the
    /// origin until the first [`FrameExport::update`].
    pub fn new(model: &ModelCtx) -> Self {
        let (kind, names, segments, ee_index, footprint, space): (
            Kind,
            Vec<String>,
            Vec<[usize; 2]>,
            usize,
            Footprint,
            Space,
        ) = match model {
            ModelCtx::Planar { model, .. } => {
                let reach = model.reach();
                let (len, h) = (0.3 * reach, 0.08 * reach);
                (
                    Kind::Planar(*model),
                    ["base", "arm_base", "elbow", "ee"]
                        .map(String::from)
                        .to_vec(),
                    vec![[0, 1], [1, 2], [2, 3]],
                    3,
                    Footprint {
                        length: len,
                        width: 0.0,
                        height: h,
                        center: [0.0, 0.0, -0.5 * h],
                    },
                    Space::PlanarXY,
                )
            }
            ModelCtx::Spatial { model, .. } => (
                Kind::Spatial(*model),
                ["base", "arm_base", "shoulder", "elbow", "ee"]
                    .map(String::from)
                    .to_vec(),
                vec![[0, 1], [1, 2], [2, 3], [3, 4]],
                4,
                ridgeback_footprint(),
                Space::Spatial,
            ),
            ModelCtx::Tree { kin, .. } => {
                let (parts, names, segments, ee_index) = tree_parts(kin);
                (
                    Kind::Tree(Box::new(parts)),
                    names,
                    segments,
                    ee_index,
                    ridgeback_footprint(),
                    Space::Spatial,
                )
            }
        };
        let n = names.len();
        Self {
            kind,
            names,
            segments,
            poses: vec![FramePose::identity(); n],
            ee_index,
            base_idx: model.base(),
            base: BasePose::default(),
            footprint,
            space,
            nq: model.nv(),
            x_we: Isometry3::identity(),
            rho_center: Vector3::zeros(),
        }
    }

    /// Computes every displayed pose at the configuration `q` (the model's coordinates,
    /// rad and m). Allocates nothing.
    ///
    /// # Errors
    /// [`MmError::DimensionMismatch`] if `q` does not have the model's length,
    /// [`MmError::NonFinite`] for a NaN/inf entry.
    pub fn update(&mut self, q: &[f64]) -> Result<(), MmError> {
        check_vec("q", q, self.nq)?;
        let at = |i: Option<usize>| i.map_or(0.0, |i| q[i]);
        self.base = BasePose {
            x: at(self.base_idx.x),
            y: at(self.base_idx.y),
            theta: at(self.base_idx.theta),
        };
        let b = self.base;
        let p = &mut self.poses;
        match &mut self.kind {
            Kind::Planar(m) => {
                m.ee_pose(q, &mut self.x_we)?;
                let (q1, xb) = (q[0], q[2]);
                let a = m.arm_base_W(xb)?;
                p[0] = FramePose {
                    p: Vector3::new(xb, 0.0, 0.0),
                    r: Matrix3::identity(),
                };
                p[1] = FramePose {
                    p: Vector3::new(a.x, a.y, 0.0),
                    r: Matrix3::identity(),
                };
                // Eq. (3.1), first link: the elbow at p_WA + l1 (cos q1, sin q1).
                let (s1, c1) = q1.sin_cos();
                p[2] = FramePose {
                    p: Vector3::new(a.x + m.l1() * c1, a.y + m.l1() * s1, 0.0),
                    r: rot_z(q1),
                };
                self.rho_center = p[1].p;
            }
            Kind::Spatial(m) => {
                m.ee_pose(q, &mut self.x_we)?;
                let (q1, q2) = (q[0], q[1]);
                let a = m.arm_base_W(b.x, b.y, b.theta)?;
                let r_b = rot_z(b.theta);
                let r_1 = rot_z(b.theta + q1);
                p[0] = FramePose {
                    p: Vector3::new(b.x, b.y, 0.0),
                    r: r_b,
                };
                p[1] = FramePose { p: a, r: r_b };
                p[2] = FramePose {
                    p: a + Vector3::new(0.0, 0.0, m.l1()),
                    r: r_1,
                };
                // Eq. (3.13) with l3 = 0: the elbow at p_WA + R_z(θ) (r1 cos q1, r1 sin q1,
                // l1 + l2 sin q2), r1 = l2 cos q2.
                let (s1, c1) = q1.sin_cos();
                let (s2, c2) = q2.sin_cos();
                let r1 = m.l2() * c2;
                let p_AE = Vector3::new(r1 * c1, r1 * s1, m.l1() + m.l2() * s2);
                p[3] = FramePose {
                    p: a + r_b * p_AE,
                    r: r_1 * rot_minus_y(q2),
                };
                self.rho_center = a;
            }
            Kind::Tree(t) => {
                let TreeParts {
                    kin,
                    data,
                    bodies,
                    base_body,
                    mount,
                    task,
                    zeros,
                } = &mut **t;
                kin.ee_pose(q, &mut self.x_we)?;
                let model = kin.model();
                let X_WB = fk(model, data, q)?;
                let pose_of = |x: &mm_kinematics::algebra::Transform| FramePose {
                    p: x.translation,
                    r: x.rotation,
                };
                if let Some((f, body)) = *base_body {
                    p[f] = pose_of(&X_WB[body]);
                }
                let (mf, mb, X_BM) = &*mount;
                p[*mf] = match mb {
                    Some(body) => pose_of(&X_WB[*body].compose(X_BM)),
                    None => pose_of(X_BM),
                };
                for &(f, body) in bodies.iter() {
                    p[f] = pose_of(&X_WB[body]);
                }
                // p_WE = O + R_WA p_AE with O the origin of the arm frame of the ρ map
                // (mm_kinematics::mobile_tree): O = p_WE − R_WA p_AE.
                kin.arm_task(q, zeros, task)?;
                self.rho_center = self.x_we.translation.vector - p[*mf].r * task.p_AE;
            }
        }
        let e = &self.x_we;
        p[self.ee_index] = FramePose {
            p: e.translation.vector,
            r: *e.rotation.to_rotation_matrix().matrix(),
        };
        Ok(())
    }

    /// Names of the displayed frames (URDF link names for a tree), in [`FrameExport::poses`]
    /// order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The link segments, as pairs of indices into [`FrameExport::poses`].
    pub fn segments(&self) -> &[[usize; 2]] {
        &self.segments
    }

    /// The poses of the last [`FrameExport::update`].
    pub fn poses(&self) -> &[FramePose] {
        &self.poses
    }

    /// Index of the end-effector in [`FrameExport::poses`].
    pub fn ee_index(&self) -> usize {
        self.ee_index
    }

    /// End-effector position p_WE (m, W) of the last update: the translation of the
    /// model's [`Kinematics::ee_pose`].
    pub fn ee(&self) -> Vector3<f64> {
        self.poses[self.ee_index].p
    }

    /// Origin of the arm frame of the ρ map at the last update (m, W): the actual ρ (ρ1) is
    /// the horizontal distance of the EE from it (planar: ρ = x_WE − x of this point,
    /// Eq. 3.4; spatial: Eq. 3.16's p_WA; URDF tree: the `[robot]` arm frame).
    pub fn rho_center(&self) -> Vector3<f64> {
        self.rho_center
    }

    /// The base pose of the last update.
    pub fn base(&self) -> BasePose {
        self.base
    }

    /// The base box ([`RIDGEBACK_FOOTPRINT`] for the spatial and URDF models; for the
    /// planar model, whose base has no geometry in the thesis, a cart `0.3 (l1 + l2)` long
    /// and `0.08 (l1 + l2)` high below the base line y = 0).
    pub fn footprint(&self) -> Footprint {
        self.footprint
    }

    /// The plane or space of the model.
    pub fn space(&self) -> Space {
        self.space
    }

    /// Number of position coordinates `update` takes.
    pub fn nq(&self) -> usize {
        self.nq
    }
}

fn ridgeback_footprint() -> Footprint {
    let [length, width, height] = RIDGEBACK_FOOTPRINT;
    Footprint {
        length,
        width,
        height,
        center: [0.0, 0.0, 0.5 * height],
    }
}

/// The displayed frames of a URDF tree: base body, mount, the other bodies (but the base's
/// x and y bodies), the EE; segments from each to its nearest displayed ancestor, the arm's
/// first body (on the EE's chain) from the mount.
fn tree_parts(kin: &MobileTree) -> (TreeParts, Vec<String>, Vec<[usize; 2]>, usize) {
    let model = kin.model();
    let base = kin.base_coordinates();
    let bodies = model.bodies();
    let skipped = |b: usize| {
        let v = bodies[b].idx_v();
        Some(v) == base.x || Some(v) == base.y
    };
    let mut names = Vec::new();
    let mut point_of_body: Vec<Option<usize>> = vec![None; bodies.len()];
    let base_body = bodies
        .iter()
        .position(|b| Some(b.idx_v()) == base.theta)
        .map(|b| {
            names.push(bodies[b].name().to_string());
            point_of_body[b] = Some(0);
            (0, b)
        });
    let mount_frame = model.frame(kin.mount());
    let mount_idx = names.len();
    names.push(mount_frame.name().to_string());
    let mount_body = mount_frame.body();
    let mount = (mount_idx, mount_body, *mount_frame.placement());
    let mut shown = Vec::new();
    for (i, b) in bodies.iter().enumerate() {
        if skipped(i) || Some(b.idx_v()) == base.theta {
            continue;
        }
        point_of_body[i] = Some(names.len());
        shown.push((names.len(), i));
        names.push(b.name().to_string());
    }
    let ee_frame = model.frame(kin.ee());
    let ee_index = names.len();
    names.push(ee_frame.name().to_string());
    // The EE's chain of bodies.
    let mut on_chain = vec![false; bodies.len()];
    let mut cur = ee_frame.body();
    while let Some(b) = cur {
        on_chain[b] = true;
        cur = bodies[b].parent();
    }
    // Nearest displayed ancestor point of a body (inclusive).
    let displayed = |mut cur: Option<usize>| -> Option<usize> {
        while let Some(b) = cur {
            if let Some(p) = point_of_body[b] {
                return Some(p);
            }
            cur = bodies[b].parent();
        }
        None
    };
    let mut segments = Vec::new();
    if let Some(p) = displayed(mount_body) {
        segments.push([p, mount_idx]);
    }
    for &(f, i) in &shown {
        let parent = bodies[i].parent();
        let from = if on_chain[i] && parent == mount_body {
            Some(mount_idx)
        } else {
            displayed(parent)
        };
        if let Some(from) = from {
            segments.push([from, f]);
        }
    }
    let ee_from = if ee_frame.body() == mount_body {
        Some(mount_idx)
    } else {
        displayed(ee_frame.body())
    };
    if let Some(from) = ee_from {
        segments.push([from, ee_index]);
    }
    let nv = model.nv();
    let parts = TreeParts {
        kin: kin.clone(),
        data: Data::new(model),
        bodies: shown,
        base_body,
        mount,
        task: ArmTask::zeros(nv),
        zeros: vec![0.0; nv],
    };
    (parts, names, segments, ee_index)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::assert_close;

    fn ctx(text: &str) -> ModelCtx {
        let s = crate::scenario::parse("t.toml", text).unwrap();
        let planar = s.model == crate::scenario::ModelName::Planar3;
        let limits = s.controller.resolver.declared().rho_limits(planar).unwrap();
        ModelCtx::build(
            &s,
            "t.toml",
            std::path::Path::new("."),
            limits,
            mm_dynamics::STANDARD_GRAVITY,
        )
        .unwrap()
    }

    fn shipped(name: &str) -> ModelCtx {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios")
            .join(format!("{name}.toml"));
        ctx(&std::fs::read_to_string(p).unwrap())
    }

    #[test]
    fn planar_links_have_the_model_lengths_and_end_at_the_fk_ee() {
        let m = shipped("fig5_13_wall_block");
        let mut f = FrameExport::new(&m);
        let q = [0.4, -1.1, 2.5];
        f.update(&q).unwrap();
        let ModelCtx::Planar { model, .. } = &m else {
            unreachable!()
        };
        let ee = model.fk(&q).unwrap();
        assert_close!(f.ee(), Vector3::new(ee.x, ee.y, 0.0), epsilon = 1e-12);
        let p = f.poses();
        assert_close!((p[2].p - p[1].p).norm(), model.l1(), epsilon = 1e-12);
        assert_close!((p[3].p - p[2].p).norm(), model.l2(), epsilon = 1e-12);
        assert_eq!(
            f.base(),
            BasePose {
                x: 2.5,
                y: 0.0,
                theta: 0.0
            }
        );
        assert_eq!(f.space(), Space::PlanarXY);
    }

    #[test]
    fn spatial_chain_has_the_model_lengths_and_ends_at_the_fk_ee() {
        let m = shipped("e1_smooth");
        let mut f = FrameExport::new(&m);
        let q = [0.3, 0.5, -0.9, 1.0, -2.0, 0.7];
        f.update(&q).unwrap();
        let ModelCtx::Spatial { model, .. } = &m else {
            unreachable!()
        };
        assert_close!(f.ee(), model.fk(&q).unwrap(), epsilon = 1e-12);
        let p = f.poses();
        assert_close!((p[2].p - p[1].p).norm(), model.l1(), epsilon = 1e-12);
        assert_close!((p[3].p - p[2].p).norm(), model.l2(), epsilon = 1e-12);
        assert_close!((p[4].p - p[3].p).norm(), model.l3(), epsilon = 1e-12);
        assert_close!(p[0].p, Vector3::new(1.0, -2.0, 0.0), epsilon = 0.0);
    }

    #[test]
    fn tree_frames_are_the_fk_body_origins_and_end_at_the_fk_ee() {
        let m = shipped("ridgeback_ur10_wall_dynamic");
        let mut f = FrameExport::new(&m);
        let q = [0.5, -0.2, 0.3, 0.1, -1.0, 1.4, -1.97, -1.2, 0.2];
        f.update(&q).unwrap();
        let ModelCtx::Tree { kin, tree, .. } = &m else {
            unreachable!()
        };
        let mut k = (**kin).clone();
        assert_close!(f.ee(), k.ee_position(&q).unwrap(), epsilon = 1e-12);
        let names = f.names();
        assert_eq!(names[0], "base_link");
        assert_eq!(names[1], "arm_base_link");
        assert_eq!(names.last().unwrap(), "tool0");
        assert!(!names
            .iter()
            .any(|n| n == "base_x_link" || n == "base_y_link"));
        // Base at (x, y) on the ground, the mount at its URDF offset, every arm body at its
        // FK origin.
        let p = f.poses();
        assert_close!(p[0].p, Vector3::new(0.5, -0.2, 0.0), epsilon = 1e-12);
        let (s, c) = 0.3f64.sin_cos();
        let mount = Vector3::new(0.5 + 0.27 * c - 0.01 * s, -0.2 + 0.27 * s + 0.01 * c, 0.653);
        assert_close!(p[1].p, mount, epsilon = 1e-12);
        let mut data = Data::new(tree);
        let X = fk(tree, &mut data, &q).unwrap();
        for (i, n) in names.iter().enumerate() {
            if let Some(b) = tree.bodies().iter().position(|b| b.name() == n) {
                assert_close!(p[i].p, X[b].translation, epsilon = 1e-12);
            }
        }
        // Every displayed frame is on a segment; the shoulder hangs from the mount.
        for i in 0..names.len() {
            assert!(f.segments().iter().any(|s| s.contains(&i)), "{}", names[i]);
        }
        let shoulder = names.iter().position(|n| n == "shoulder_link").unwrap();
        assert!(f.segments().contains(&[1, shoulder]));
        assert_eq!(f.segments().len(), names.len() - 1, "a tree of segments");
    }

    #[test]
    fn update_rejects_a_wrong_length_and_nan() {
        let mut f = FrameExport::new(&shipped("fig5_13_wall_block"));
        assert!(matches!(
            f.update(&[0.0, 1.0]),
            Err(MmError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            f.update(&[0.0, f64::NAN, 1.0]),
            Err(MmError::NonFinite { .. })
        ));
    }
}
