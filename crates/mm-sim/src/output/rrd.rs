//! `recording.rrd`: a run as a [Rerun](https://rerun.io) recording (cargo feature `rerun`,
//! `mm-sim run … --rerun`; how to open it: `docs/rerun.md`).
//!
//! The writer is one more consumer of the streamed run's blocks ([`super::stream::StreamOutput`]):
//! it receives the recorded rows after the control loop has recorded them, so the loop itself
//! is unchanged (its zero-allocation rule holds; the writer allocates per block, outside the
//! loop's timed part). The robot's geometry comes from the model's forward kinematics
//! through [`FrameExport`] (the same poses as `replay.html`). Every logged quantity is on one
//! timeline, [`TIMELINE`] (`sim_time`, the simulated time t in seconds), so the viewer's
//! time slider plays the whole run.
//!
//! Decimation: at most [`MAX_RRD_ROWS`] rows are logged — every `stride`-th control step,
//! `stride = ⌈steps / MAX_RRD_ROWS⌉` (1 for every shipped scenario); `trajectory.csv` keeps
//! every step.
//!
//! Entities (positions in the world frame W, m; forces in N):
//!
//! | entity | archetype | what |
//! |---|---|---|
//! | `world` | `ViewCoordinates` (static) | planar models: +y up (the vertical x-y plane); the others: +z up |
//! | `world/robot/frames/NAME` | `Transform3D` per step, `TransformAxes3D` (static) | every displayed frame of [`FrameExport`] (URDF link names for a tree): its pose in W and its axes |
//! | `world/robot/frames/NAME/visual_LINK_i` | `Transform3D` + `Boxes3D`/`Cylinders3D`/`Ellipsoids3D`/`Asset3D` (static) | the URDF's own `<visual>` geometry ([`super::urdf_visuals`]) of `model = "urdf"` |
//! | `world/robot/links` | `LineStrips3D` per step | the link segments between the frame origins |
//! | `world/robot/joints` | `Points3D` per step | the frame origins |
//! | `world/robot/base` | `Boxes3D` per step | the base footprint box at the base pose |
//! | `world/ee` | `Points3D` per step | the end-effector p_WE (`ee_x, ee_y, ee_z` of `trajectory.csv`, as f32) |
//! | `world/reference` | `Points3D` per step | the reference p_ref (`ref_*`) |
//! | `world/force` | `Arrows3D` per step | the true contact force f_WE at the end-effector, 2 % of the initial base-to-EE distance per newton |
//! | `world/paths/ee`, `world/paths/reference` | `LineStrips3D` (static) | the whole end-effector and reference paths |
//! | `world/walls/i` | `Mesh3D` + `LineStrips3D` (static) | wall i: the part of its plane around the run's bounding box |
//! | `plots/rho/*` | `Scalars` per step | ρ (actual and commanded), the manipulability band and the hard limits, m |
//! | `plots/force/*` | `Scalars` per step | \|f\| (true and measured) and \|f_d\|, N |
//! | `plots/ee_error` | `Scalars` per step | \|p_WE − p_ref\|, m |
//! | `plots/ee_position/{x,y,z}` | `Scalars` per step | p_WE in f64 (equal to `trajectory.csv`) |
//!
//! A blueprint lays out the 3-D view (`world`) beside the ρ, force and error plots.
#![allow(non_snake_case)]

use super::frames::{FrameExport, Space};
use super::urdf_visuals::{Geometry, Visual};
use super::Trace;
use crate::blocks::ModelCtx;
use crate::environment::Wall;
use crate::run::Simulation;
use crate::scenario::{LoadedScenario, ModelName};
use ::rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, Horizontal, SelectionPanel, Spatial3DView,
    TimePanel, TimeSeriesView, Vertical,
};
use ::rerun::{
    Arrows3D, Asset3D, Boxes3D, Color, Cylinders3D, Ellipsoids3D, FillMode, LineStrips3D, Mesh3D,
    Points3D, Quaternion, RecordingStream, RecordingStreamBuilder, RecordingStreamError, Scalars,
    SeriesLines, TextDocument, TimeColumn, Transform3D, TransformAxes3D, ViewCoordinates,
};
use mm_core::na::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// The timeline of every logged quantity: simulated time, s.
pub const TIMELINE: &str = "sim_time";
/// Largest number of control steps logged (the rest are decimated away, see the module docs).
pub const MAX_RRD_ROWS: usize = 20_000;
/// File name of the recording in a run folder.
pub const FILE_NAME: &str = "recording.rrd";

const EE_COLOR: [u8; 3] = [230, 57, 70];
const REF_COLOR: [u8; 3] = [29, 120, 230];
const FORCE_COLOR: [u8; 3] = [200, 30, 200];
const LINK_COLOR: [u8; 3] = [245, 150, 30];
const JOINT_COLOR: [u8; 3] = [60, 60, 70];
const BASE_COLOR: [u8; 3] = [40, 150, 110];
const WALL_COLOR: [u8; 4] = [150, 150, 160, 110];

fn rgb(c: [u8; 3]) -> Color {
    Color::from_rgb(c[0], c[1], c[2])
}

/// What the writer needs to know about the run besides its rows.
#[derive(Debug, Clone)]
pub struct RrdScene {
    /// Scenario name (the recording's name; its application id is `mm-sim`).
    pub name: String,
    /// The displayed frames of the model (the robot's geometry).
    pub frames: FrameExport,
    /// The walls of the environment.
    pub walls: Vec<Wall>,
    /// Number of control steps of the run (for the decimation stride).
    pub steps: usize,
    /// The URDF's own visuals (empty unless `model = "urdf"`), and the reasons of those
    /// not shown.
    pub visuals: super::urdf_visuals::Visuals,
    /// For each visual shown: the displayed frame it is attached to and its pose there.
    visual_parents: Vec<(usize, mm_kinematics::algebra::Transform)>,
}

impl RrdScene {
    /// The scene of a built simulation of `loaded`: its frames, walls, steps and, for
    /// `model = "urdf"`, the visuals of the URDF file.
    ///
    /// # Errors
    /// The URDF file cannot be read or its `<visual>` elements are malformed.
    pub fn of(loaded: &LoadedScenario, sim: &Simulation) -> Result<Self, String> {
        let frames = FrameExport::new(sim.model());
        let mut visuals = super::urdf_visuals::Visuals::default();
        let mut visual_parents = Vec::new();
        if let (ModelName::Urdf, Some(file), ModelCtx::Tree { tree, .. }) = (
            loaded.scenario.model,
            loaded.scenario.robot.as_ref().and_then(|r| r.file.as_ref()),
            sim.model(),
        ) {
            let path = loaded.dir().join(file);
            let text =
                crate::scenario::limits::read_text(&path, crate::scenario::limits::MAX_DATA_BYTES)
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            let dir = path.parent().unwrap_or(Path::new("."));
            let parsed = super::urdf_visuals::parse(&text, dir)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            visuals.skipped = parsed.skipped;
            for v in parsed.shown {
                match visual_parent(tree, &frames, &v.link) {
                    Some(parent) => {
                        visual_parents.push(parent);
                        visuals.shown.push(v);
                    }
                    None => visuals.skipped.push(format!(
                        "link {}: not on a displayed frame (a base coordinate's carrier)",
                        v.link
                    )),
                }
            }
        }
        Ok(Self {
            name: sim.name.clone(),
            frames,
            walls: sim.environment().walls().to_vec(),
            steps: sim.steps(),
            visuals,
            visual_parents,
        })
    }
}

/// The displayed frame that carries link `link` and the link's placement in it: the link
/// itself, or the body it is fixed to (its frame is displayed under the body's name).
fn visual_parent(
    tree: &mm_kinematics::tree::Model,
    frames: &FrameExport,
    link: &str,
) -> Option<(usize, mm_kinematics::algebra::Transform)> {
    let names = frames.names();
    if let Some(i) = names.iter().position(|n| n == link) {
        return Some((i, mm_kinematics::algebra::Transform::identity()));
    }
    let f = tree.frame(tree.find_frame(link)?);
    let body = tree.body(f.body()?);
    let i = names.iter().position(|n| n == body.name())?;
    Some((i, *f.placement()))
}

/// One time series: entity path, display name, colour and how its value is computed.
struct Series {
    path: &'static str,
    name: &'static str,
    color: [u8; 3],
    value: Value,
    values: Vec<f64>,
}

/// How a series' value is computed from a row.
#[derive(Clone, Copy)]
enum Value {
    /// One column.
    Col(usize),
    /// The Euclidean norm of three consecutive columns.
    Norm(usize),
}

impl Value {
    fn of(self, r: &[f64]) -> f64 {
        match self {
            Value::Col(c) => r[c],
            Value::Norm(c) => (r[c] * r[c] + r[c + 1] * r[c + 1] + r[c + 2] * r[c + 2]).sqrt(),
        }
    }
}

/// Column indices of the trace rows.
#[derive(Debug, Clone, Copy)]
struct Cols {
    nq: usize,
    ee: usize,
    reference: usize,
    f_true: usize,
}

/// The per-step robot geometry of one block (cleared after each block).
#[derive(Default)]
struct RobotBlock {
    /// Per displayed frame: translations and rotations of the block's rows.
    translations: Vec<Vec<[f32; 3]>>,
    rotations: Vec<Vec<Quaternion>>,
    /// Frame origins, `nframes` per row.
    joints: Vec<[f32; 3]>,
    /// Link segments, `nseg` per row.
    segments: Vec<[[f32; 3]; 2]>,
    /// Base box centre and orientation, one per row.
    base_center: Vec<[f32; 3]>,
    base_rotation: Vec<Quaternion>,
}

/// Writes `recording.rrd` from the rows of a run (see the module docs). Create it with
/// [`RrdWriter::create`], give it every block of rows ([`RrdWriter::rows`]), then call
/// [`RrdWriter::finish`].
pub struct RrdWriter {
    rec: RecordingStream,
    path: PathBuf,
    stride: usize,
    seen: usize,
    cols: Cols,
    scene: RrdScene,
    series: Vec<Series>,
    /// Force arrow length per newton, m/N (set from the first row).
    m_per_n: Option<f64>,
    // Per-block buffers (cleared after each block).
    times: Vec<f64>,
    ee: Vec<[f32; 3]>,
    reference: Vec<[f32; 3]>,
    force: Vec<[f32; 3]>,
    robot: RobotBlock,
    // Whole-run paths (decimated like the rest) and their bounding box.
    ee_path: Vec<[f32; 3]>,
    ref_path: Vec<[f32; 3]>,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
}

impl std::fmt::Debug for RrdWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RrdWriter")
            .field("path", &self.path)
            .field("stride", &self.stride)
            .field("rows_seen", &self.seen)
            .finish_non_exhaustive()
    }
}

fn f32x3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn col3(r: &[f64], c: usize) -> Vector3<f64> {
    Vector3::new(r[c], r[c + 1], r[c + 2])
}

fn quat(r: &Matrix3<f64>) -> Quaternion {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let c = q.coords; // (x, y, z, w)
    Quaternion::from_xyzw([c.x as f32, c.y as f32, c.z as f32, c.w as f32])
}

impl RrdWriter {
    /// Creates `path` (a new file) for rows of `layout`'s shape and logs the static parts
    /// (view coordinates, blueprint, styles, frame axes, URDF visuals).
    ///
    /// # Errors
    /// The file cannot be created, a mesh file cannot be read, or the SDK rejects the data
    /// (as text naming the file).
    pub fn create(path: &Path, layout: &Trace, scene: RrdScene) -> Result<Self, String> {
        let name = path.display().to_string();
        let rec = RecordingStreamBuilder::new("mm-sim")
            .recording_name(scene.name.clone())
            .save(path)
            .map_err(|e| format!("{name}: {e}"))?;
        let col = |c: &str| layout.col(c);
        let series = vec![
            (
                "plots/rho/rho",
                "ρ (actual)",
                [29, 120, 230],
                Value::Col(col("rho")),
            ),
            (
                "plots/rho/rho_cmd",
                "ρ (commanded)",
                [120, 170, 240],
                Value::Col(col("rho_cmd")),
            ),
            (
                "plots/rho/band_lo",
                "band low",
                [60, 160, 90],
                Value::Col(col("band_lo")),
            ),
            (
                "plots/rho/band_hi",
                "band high",
                [60, 160, 90],
                Value::Col(col("band_hi")),
            ),
            (
                "plots/rho/rho_min",
                "ρ_min",
                [120, 120, 120],
                Value::Col(col("rho_lo")),
            ),
            (
                "plots/rho/rho_max",
                "ρ_max",
                [120, 120, 120],
                Value::Col(col("rho_hi")),
            ),
            (
                "plots/force/f_true",
                "|f| (true)",
                [29, 120, 230],
                Value::Norm(col("f_true_x")),
            ),
            (
                "plots/force/f_meas",
                "|f| (measured)",
                [240, 150, 40],
                Value::Norm(col("f_meas_x")),
            ),
            (
                "plots/force/f_d",
                "|f_d|",
                [230, 57, 70],
                Value::Norm(col("f_d_x")),
            ),
            (
                "plots/ee_error",
                "|p_WE − p_ref|",
                [29, 120, 230],
                Value::Col(col("ee_err")),
            ),
            (
                "plots/ee_position/x",
                "ee x",
                [230, 57, 70],
                Value::Col(col("ee_x")),
            ),
            (
                "plots/ee_position/y",
                "ee y",
                [60, 160, 90],
                Value::Col(col("ee_y")),
            ),
            (
                "plots/ee_position/z",
                "ee z",
                [29, 120, 230],
                Value::Col(col("ee_z")),
            ),
        ]
        .into_iter()
        .map(|(path, name, color, value)| Series {
            path,
            name,
            color,
            value,
            values: Vec::with_capacity(super::stream::BLOCK_ROWS),
        })
        .collect();
        let nframes = scene.frames.names().len();
        let robot = RobotBlock {
            translations: vec![Vec::with_capacity(super::stream::BLOCK_ROWS); nframes],
            rotations: vec![Vec::with_capacity(super::stream::BLOCK_ROWS); nframes],
            ..RobotBlock::default()
        };
        let w = Self {
            rec,
            path: path.to_path_buf(),
            stride: scene.steps.div_ceil(MAX_RRD_ROWS).max(1),
            seen: 0,
            cols: Cols {
                nq: scene.frames.nq(),
                ee: col("ee_x"),
                reference: col("ref_x"),
                f_true: col("f_true_x"),
            },
            scene,
            series,
            m_per_n: None,
            times: Vec::with_capacity(super::stream::BLOCK_ROWS),
            ee: Vec::with_capacity(super::stream::BLOCK_ROWS),
            reference: Vec::with_capacity(super::stream::BLOCK_ROWS),
            force: Vec::with_capacity(super::stream::BLOCK_ROWS),
            robot,
            ee_path: Vec::new(),
            ref_path: Vec::new(),
            lo: Vector3::repeat(f64::INFINITY),
            hi: Vector3::repeat(f64::NEG_INFINITY),
        };
        w.log_static().map_err(|e| w.err(e))?;
        Ok(w)
    }

    fn err(&self, e: impl std::fmt::Display) -> String {
        format!("{}: {e}", self.path.display())
    }

    /// The decimation stride: every `stride`-th control step is logged.
    pub fn stride(&self) -> usize {
        self.stride
    }

    fn log_static(&self) -> Result<(), String> {
        let rec = &self.rec;
        let e = |x: RecordingStreamError| self.err(x);
        let planar = self.scene.frames.space() == Space::PlanarXY;
        let up = if planar {
            ViewCoordinates::RIGHT_HAND_Y_UP()
        } else {
            ViewCoordinates::RIGHT_HAND_Z_UP()
        };
        rec.log_static("world", &up).map_err(e)?;
        let blueprint = Blueprint::new(
            Horizontal::new([
                Spatial3DView::new("robot").with_origin("world").into(),
                Vertical::new([
                    TimeSeriesView::new("ρ: actual, commanded, band, limits [m]")
                        .with_origin("plots/rho")
                        .into(),
                    TimeSeriesView::new("contact force [N]")
                        .with_origin("plots/force")
                        .into(),
                    TimeSeriesView::new("end-effector error [m]")
                        .with_origin("plots/ee_error")
                        .into(),
                ])
                .into(),
            ])
            .with_column_shares([3.0, 2.0]),
        )
        .with_blueprint_panel(
            BlueprintPanel::new().with_state(::rerun::blueprint::components::PanelState::Collapsed),
        )
        .with_selection_panel(
            SelectionPanel::new().with_state(::rerun::blueprint::components::PanelState::Collapsed),
        )
        .with_time_panel(TimePanel::new().with_timeline(TIMELINE));
        blueprint
            .send(rec, BlueprintActivation::default())
            .map_err(e)?;
        for s in &self.series {
            rec.log_static(
                s.path,
                &SeriesLines::new()
                    .with_names([s.name])
                    .with_colors([rgb(s.color)])
                    .with_widths([1.5]),
            )
            .map_err(e)?;
        }
        let styles: [(&str, [u8; 3], f32); 3] = [
            ("world/ee", EE_COLOR, -6.0),
            ("world/reference", REF_COLOR, -4.0),
            ("world/robot/joints", JOINT_COLOR, -4.0),
        ];
        for (path, c, r) in styles {
            rec.log_static(
                path,
                &Points3D::update_fields()
                    .with_colors([rgb(c)])
                    .with_radii([r]),
            )
            .map_err(e)?;
        }
        rec.log_static(
            "world/force",
            &Arrows3D::update_fields()
                .with_colors([rgb(FORCE_COLOR)])
                .with_radii([-2.5]),
        )
        .map_err(e)?;
        rec.log_static(
            "world/robot/links",
            &LineStrips3D::update_fields()
                .with_colors([rgb(LINK_COLOR)])
                .with_radii([-3.0]),
        )
        .map_err(e)?;
        let fp = self.scene.frames.footprint();
        // The planar model's base has no lateral extent: draw a thin slab.
        let width = if planar { 0.05 * fp.length } else { fp.width };
        let half = if planar {
            [fp.length / 2.0, fp.height / 2.0, width / 2.0]
        } else {
            [fp.length / 2.0, width / 2.0, fp.height / 2.0]
        };
        rec.log_static(
            "world/robot/base",
            &Boxes3D::update_fields()
                .with_half_sizes([half.map(|x| x as f32)])
                .with_colors([rgb(BASE_COLOR)])
                .with_fill_mode(FillMode::MajorWireframe)
                .with_radii([-1.5]),
        )
        .map_err(e)?;
        let axis = (0.15 * fp.length) as f32;
        for name in self.scene.frames.names() {
            rec.log_static(
                format!("world/robot/frames/{name}").as_str(),
                &TransformAxes3D::new(axis),
            )
            .map_err(e)?;
        }
        self.log_visuals()?;
        Ok(())
    }

    /// The URDF's visuals, each as a static child of the displayed frame that carries it.
    fn log_visuals(&self) -> Result<(), String> {
        let rec = &self.rec;
        let e = |x: RecordingStreamError| self.err(x);
        let names = self.scene.frames.names();
        let mut count = std::collections::HashMap::<&str, usize>::new();
        for (v, (parent, X_FL)) in self
            .scene
            .visuals
            .shown
            .iter()
            .zip(&self.scene.visual_parents)
        {
            let i = count.entry(v.link.as_str()).or_insert(0);
            let path = format!(
                "world/robot/frames/{}/visual_{}_{i}",
                names[*parent], v.link
            );
            *i += 1;
            let Visual {
                xyz,
                rotation,
                geometry,
                rgba,
                ..
            } = v;
            // Pose of the visual in the displayed frame: X_FL · X_LV.
            let p = X_FL.act_point(xyz);
            let r = X_FL.rotation * rotation.to_rotation_matrix().matrix();
            let mut t = Transform3D::from_translation(f32x3(&p)).with_quaternion(quat(&r));
            let color = rgba.map(|c| Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3]));
            match geometry {
                Geometry::Box { size } => {
                    let mut b = Boxes3D::from_half_sizes([size.map(|x| (x / 2.0) as f32)])
                        .with_fill_mode(FillMode::Solid);
                    if let Some(c) = color {
                        b = b.with_colors([c]);
                    }
                    rec.log_static(path.as_str(), &[&t as &dyn ::rerun::AsComponents, &b])
                }
                Geometry::Cylinder { radius, length } => {
                    let mut c3 =
                        Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                            .with_fill_mode(FillMode::Solid);
                    if let Some(c) = color {
                        c3 = c3.with_colors([c]);
                    }
                    rec.log_static(path.as_str(), &[&t as &dyn ::rerun::AsComponents, &c3])
                }
                Geometry::Sphere { radius } => {
                    let mut s =
                        Ellipsoids3D::from_radii([*radius as f32]).with_fill_mode(FillMode::Solid);
                    if let Some(c) = color {
                        s = s.with_colors([c]);
                    }
                    rec.log_static(path.as_str(), &[&t as &dyn ::rerun::AsComponents, &s])
                }
                Geometry::Mesh { path: file, scale } => {
                    t = t.with_scale(scale.map(|x| x as f32));
                    let mut a = Asset3D::from_file_path(file)
                        .map_err(|x| format!("{}: {x}", file.display()))?;
                    if let Some(c) = color {
                        a = a.with_albedo_factor(*c);
                    }
                    rec.log_static(path.as_str(), &[&t as &dyn ::rerun::AsComponents, &a])
                }
            }
            .map_err(e)?;
        }
        if !self.scene.visuals.skipped.is_empty() {
            let text = format!(
                "URDF visuals not shown:\n\n{}",
                self.scene
                    .visuals
                    .skipped
                    .iter()
                    .map(|s| format!("- {s}"))
                    .collect::<Vec<_>>()
                    .join("\n")
            );
            rec.log_static(
                "world/robot/visuals_not_shown",
                &TextDocument::from_markdown(text),
            )
            .map_err(e)?;
        }
        Ok(())
    }

    /// Takes the rows of one block (every `stride`-th control step is logged).
    ///
    /// # Errors
    /// The forward kinematics of a row failed, or the SDK rejects the data (as text naming
    /// the file).
    pub fn rows(&mut self, block: &Trace) -> Result<(), String> {
        let cols = self.cols;
        for k in 0..block.len() {
            let seen = self.seen;
            self.seen += 1;
            if !seen.is_multiple_of(self.stride) {
                continue;
            }
            let r = block.row(k);
            self.times.push(r[0]);
            for s in &mut self.series {
                s.values.push(s.value.of(r));
            }
            let p_WE = col3(r, cols.ee);
            let p_ref = col3(r, cols.reference);
            let (ee, rf) = (f32x3(&p_WE), f32x3(&p_ref));
            self.ee.push(ee);
            self.reference.push(rf);
            self.ee_path.push(ee);
            self.ref_path.push(rf);
            self.robot_row(&r[1..1 + cols.nq])?;
            let b = self.scene.frames.base();
            let base = Vector3::new(b.x, b.y, 0.0);
            for p in [p_WE, p_ref, base] {
                self.lo = self.lo.inf(&p);
                self.hi = self.hi.sup(&p);
            }
            // Arrow scale: 2 % of the initial base-to-end-effector distance per newton.
            let m_per_n = *self
                .m_per_n
                .get_or_insert_with(|| 0.02 * (p_WE - base).norm().max(0.1));
            self.force.push(f32x3(&(col3(r, cols.f_true) * m_per_n)));
        }
        self.send_block().map_err(|e| self.err(e))
    }

    /// The robot's geometry at configuration `q` (FK of the displayed frames).
    fn robot_row(&mut self, q: &[f64]) -> Result<(), String> {
        let frames = &mut self.scene.frames;
        frames
            .update(q)
            .map_err(|e| format!("{}: forward kinematics: {e}", self.path.display()))?;
        let poses = frames.poses();
        let rb = &mut self.robot;
        for (i, f) in poses.iter().enumerate() {
            rb.translations[i].push(f32x3(&f.p));
            rb.rotations[i].push(quat(&f.r));
            rb.joints.push(f32x3(&f.p));
        }
        for [a, b] in frames.segments() {
            rb.segments.push([f32x3(&poses[*a].p), f32x3(&poses[*b].p)]);
        }
        let b = frames.base();
        let fp = frames.footprint();
        let (s, c) = b.theta.sin_cos();
        let (center, r) = if frames.space() == Space::PlanarXY {
            // B: x along x_W, lateral along z_W, up along y_W.
            (
                Vector3::new(b.x + fp.center[0], fp.center[2], fp.center[1]),
                Matrix3::identity(),
            )
        } else {
            let r = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
            (
                Vector3::new(b.x, b.y, 0.0) + r * Vector3::from(fp.center),
                r,
            )
        };
        rb.base_center.push(f32x3(&center));
        rb.base_rotation.push(quat(&r));
        Ok(())
    }

    /// Logs the collected block rows as columns on [`TIMELINE`].
    fn send_block(&mut self) -> Result<(), RecordingStreamError> {
        if self.times.is_empty() {
            return Ok(());
        }
        let n = self.times.len();
        let time = || TimeColumn::new_duration_secs(TIMELINE, self.times.iter().copied());
        let rec = &self.rec;
        for s in &mut self.series {
            rec.send_columns(
                s.path,
                [time()],
                Scalars::new(s.values.drain(..)).columns_of_unit_batches()?,
            )?;
        }
        for (path, pts) in [
            ("world/ee", &mut self.ee),
            ("world/reference", &mut self.reference),
        ] {
            rec.send_columns(
                path,
                [time()],
                Points3D::update_fields()
                    .with_positions(pts.drain(..))
                    .columns_of_unit_batches()?,
            )?;
        }
        // The force arrow starts at the end-effector of the same row.
        let origins: Vec<[f32; 3]> = self.ee_path[self.ee_path.len() - n..].to_vec();
        rec.send_columns(
            "world/force",
            [time()],
            Arrows3D::update_fields()
                .with_vectors(self.force.drain(..))
                .with_origins(origins)
                .columns_of_unit_batches()?,
        )?;
        let rb = &mut self.robot;
        let names = self.scene.frames.names();
        for (i, name) in names.iter().enumerate() {
            rec.send_columns(
                format!("world/robot/frames/{name}").as_str(),
                [time()],
                Transform3D::update_fields()
                    .with_many_translation(rb.translations[i].drain(..))
                    .with_many_quaternion(rb.rotations[i].drain(..))
                    .columns_of_unit_batches()?,
            )?;
        }
        let nf = names.len();
        rec.send_columns(
            "world/robot/joints",
            [time()],
            Points3D::update_fields()
                .with_positions(rb.joints.drain(..))
                .columns(std::iter::repeat_n(nf, n))?,
        )?;
        let ns = self.scene.frames.segments().len();
        rec.send_columns(
            "world/robot/links",
            [time()],
            LineStrips3D::update_fields()
                .with_strips(rb.segments.drain(..))
                .columns(std::iter::repeat_n(ns, n))?,
        )?;
        rec.send_columns(
            "world/robot/base",
            [time()],
            Boxes3D::update_fields()
                .with_centers(rb.base_center.drain(..))
                .with_quaternions(rb.base_rotation.drain(..))
                .columns_of_unit_batches()?,
        )?;
        self.times.clear();
        Ok(())
    }

    /// Logs the whole-run paths and the walls, flushes and closes the file.
    ///
    /// # Errors
    /// The SDK or the file sink failed (as text naming the file).
    pub fn finish(mut self) -> Result<(), String> {
        self.send_block().map_err(|e| self.err(e))?;
        self.log_paths_and_walls().map_err(|e| self.err(e))?;
        self.rec.flush_blocking().map_err(|e| self.err(e))?;
        Ok(())
    }

    fn log_paths_and_walls(&self) -> Result<(), RecordingStreamError> {
        let rec = &self.rec;
        for (path, pts, c) in [
            ("world/paths/ee", &self.ee_path, EE_COLOR),
            ("world/paths/reference", &self.ref_path, REF_COLOR),
        ] {
            rec.log_static(
                path,
                &LineStrips3D::new([pts.iter().copied()])
                    .with_colors([rgb(c)])
                    .with_radii([-1.0]),
            )?;
        }
        if self.lo.x > self.hi.x {
            return Ok(()); // no rows: nothing to size the walls by
        }
        let span = (self.hi - self.lo).amax().max(0.1);
        let (lo, hi) = (
            self.lo.add_scalar(-0.25 * span),
            self.hi.add_scalar(0.25 * span),
        );
        for (i, w) in self.scene.walls.iter().enumerate() {
            let v = wall_quad(w, &lo, &hi).map(|p| f32x3(&p));
            let path = format!("world/walls/{i}");
            let c = WALL_COLOR;
            rec.log_static(
                path.as_str(),
                &Mesh3D::new(v)
                    .with_triangle_indices([[0u32, 1, 2], [0, 2, 3]])
                    .with_albedo_factor(*Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])),
            )?;
            rec.log_static(
                format!("{path}/outline").as_str(),
                &LineStrips3D::new([[v[0], v[1], v[2], v[3], v[0]]])
                    .with_colors([Color::from_rgb(110, 110, 120)])
                    .with_radii([-1.0]),
            )?;
        }
        Ok(())
    }
}

/// The four corners (in order around it) of the rectangle of wall `w`'s plane that covers
/// the box `[lo, hi]` (m, W) projected onto the plane.
fn wall_quad(w: &Wall, lo: &Vector3<f64>, hi: &Vector3<f64>) -> [Vector3<f64>; 4] {
    let n = w.normal();
    // An in-plane basis (u, v): u ⟂ n, from the axis least aligned with n.
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vector3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let u = n.cross(&a).normalize();
    let v = n.cross(&u);
    let p0 = w.point();
    // The projection of the box centre onto the plane, and the box's extent along u and v.
    let c = (lo + hi) / 2.0;
    let c = c - n * (c - p0).dot(&n);
    let (mut umax, mut vmax) = (0.0f64, 0.0f64);
    for corner in 0..8 {
        let p = Vector3::new(
            if corner & 1 == 0 { lo.x } else { hi.x },
            if corner & 2 == 0 { lo.y } else { hi.y },
            if corner & 4 == 0 { lo.z } else { hi.z },
        );
        umax = umax.max((p - c).dot(&u).abs());
        vmax = vmax.max((p - c).dot(&v).abs());
    }
    [
        c - u * umax - v * vmax,
        c + u * umax - v * vmax,
        c + u * umax + v * vmax,
        c - u * umax + v * vmax,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_quad_lies_in_the_wall_plane_and_covers_the_projected_box() {
        let w = Wall::new(
            Vector3::new(1.35, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            1e3,
            0.0,
        )
        .unwrap();
        let (lo, hi) = (Vector3::new(-1.0, -0.5, 0.0), Vector3::new(1.4, 0.5, 1.2));
        let q = wall_quad(&w, &lo, &hi);
        for p in &q {
            assert!((p.x - 1.35).abs() < 1e-15, "{p}");
        }
        let (ymin, ymax) = q
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.y), b.max(p.y)));
        let (zmin, zmax) = q
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.z), b.max(p.z)));
        assert!((ymin + 0.5).abs() < 1e-12 && (ymax - 0.5).abs() < 1e-12);
        assert!(zmin.abs() < 1e-12 && (zmax - 1.2).abs() < 1e-12);
    }

    #[test]
    fn quaternion_of_a_rotation_about_z_is_half_the_angle() {
        let a = 0.7f64;
        let r = Matrix3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0);
        let q = quat(&r);
        let want = [0.0, 0.0, (a / 2.0).sin() as f32, (a / 2.0).cos() as f32];
        for (g, w) in q.0.iter().zip(want) {
            assert!((g - w).abs() < 1e-7, "{q:?}");
        }
    }
}
