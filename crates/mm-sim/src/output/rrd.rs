//! `recording.rrd`: a run as a [Rerun](https://rerun.io) recording (cargo feature `rerun`,
//! `mm-sim run … --rerun`; how to open it: `docs/rerun.md`).
//!
//! The writer is a [`RowSink`] of the streamed run: it receives the recorded rows block by
//! block, after the control loop has recorded them, so the loop itself is unchanged (its
//! zero-allocation rule holds; the writer allocates per block, outside the loop's timed
//! part). Every logged quantity is on one timeline, [`TIMELINE`] (`sim_time`, the simulated
//! time t in seconds), so the viewer's time slider plays the whole run.
//!
//! Decimation: at most [`MAX_RRD_ROWS`] rows are logged — every `stride`-th control step,
//! `stride = ⌈steps / MAX_RRD_ROWS⌉` (1 for every shipped scenario); `trajectory.csv` keeps
//! every step.
//!
//! Entities (all positions in the world frame W, m; forces in N):
//!
//! | entity | archetype | what |
//! |---|---|---|
//! | `world` | `ViewCoordinates` (static) | planar models: +y up (the vertical x-y plane); the others: +z up |
//! | `world/ee` | `Points3D` per step | the end-effector position p_WE (`ee_x, ee_y, ee_z` of `trajectory.csv`, as f32) |
//! | `world/reference` | `Points3D` per step | the reference p_ref (`ref_*`) |
//! | `world/force` | `Arrows3D` per step | the true contact force f_WE at the end-effector, [`RrdWriter`]'s scale (m/N) |
//! | `world/paths/ee`, `world/paths/reference` | `LineStrips3D` (static) | the whole end-effector and reference paths |
//! | `world/walls/i` | `Mesh3D` + `LineStrips3D` (static) | wall i: the part of its plane around the run's bounding box |
//! | `plots/rho/*` | `Scalars` per step | ρ (actual and commanded), the manipulability band and the hard limits, m |
//! | `plots/force/*` | `Scalars` per step | \|f\| (true and measured) and \|f_d\|, N |
//! | `plots/ee_error` | `Scalars` per step | \|p_WE − p_ref\|, m |
//! | `plots/ee_position/{x,y,z}` | `Scalars` per step | p_WE in f64 (equal to `trajectory.csv`) |
#![allow(non_snake_case)]

use super::stream::RowSink;
use super::Trace;
use crate::environment::Wall;
use ::rerun::{
    Arrows3D, Color, LineStrips3D, Mesh3D, Points3D, RecordingStream, RecordingStreamBuilder,
    Scalars, SeriesLines, TimeColumn, ViewCoordinates,
};
use mm_core::na::Vector3;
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
const WALL_COLOR: [u8; 4] = [150, 150, 160, 110];

/// What the writer needs to know about the run besides its rows.
#[derive(Debug, Clone)]
pub struct RrdScene<'a> {
    /// Scenario name (the recording's application id is `mm-sim`, its name this).
    pub name: &'a str,
    /// Whether the model is planar (the vertical x-y plane, +y up); else +z is up.
    pub planar: bool,
    /// The walls of the environment.
    pub walls: &'a [Wall],
    /// Number of control steps of the run (for the decimation stride).
    pub steps: usize,
}

/// One time series: entity path, display name, colour and the trace column it plots.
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
    ee: usize,
    reference: usize,
    base: usize,
    f_true: usize,
}

/// Writes `recording.rrd` from the rows of a run (see the module docs). Create it with
/// [`RrdWriter::create`], hand it the rows as a [`RowSink`], then call [`RrdWriter::finish`].
pub struct RrdWriter {
    rec: RecordingStream,
    path: PathBuf,
    stride: usize,
    seen: usize,
    cols: Cols,
    walls: Vec<Wall>,
    series: Vec<Series>,
    /// Force arrow length per newton, m/N (set from the first row).
    m_per_n: Option<f64>,
    // Per-block buffers (cleared after each block).
    times: Vec<f64>,
    ee: Vec<[f32; 3]>,
    reference: Vec<[f32; 3]>,
    force_origin: Vec<[f32; 3]>,
    force: Vec<[f32; 3]>,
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

fn f32x3(r: &[f64], c: usize) -> [f32; 3] {
    [r[c] as f32, r[c + 1] as f32, r[c + 2] as f32]
}

impl RrdWriter {
    /// Creates `path` (a new file) for rows of `layout`'s shape and logs the static parts
    /// (view coordinates, series styles).
    ///
    /// # Errors
    /// The file cannot be created, or the SDK rejects the data (as text naming the file).
    pub fn create(path: &Path, layout: &Trace, scene: &RrdScene<'_>) -> Result<Self, String> {
        let name = path.display().to_string();
        let rec = RecordingStreamBuilder::new("mm-sim")
            .recording_name(scene.name)
            .save(path)
            .map_err(|e| format!("{name}: {e}"))?;
        let col = |c: &str| layout.col(c);
        let series = vec![
            ("plots/rho/rho", "ρ (actual)", [29, 120, 230], Value::Col(col("rho"))),
            ("plots/rho/rho_cmd", "ρ (commanded)", [120, 170, 240], Value::Col(col("rho_cmd"))),
            ("plots/rho/band_lo", "band low", [60, 160, 90], Value::Col(col("band_lo"))),
            ("plots/rho/band_hi", "band high", [60, 160, 90], Value::Col(col("band_hi"))),
            ("plots/rho/rho_min", "ρ_min", [120, 120, 120], Value::Col(col("rho_lo"))),
            ("plots/rho/rho_max", "ρ_max", [120, 120, 120], Value::Col(col("rho_hi"))),
            ("plots/force/f_true", "|f| (true)", [29, 120, 230], Value::Norm(col("f_true_x"))),
            ("plots/force/f_meas", "|f| (measured)", [240, 150, 40], Value::Norm(col("f_meas_x"))),
            ("plots/force/f_d", "|f_d|", [230, 57, 70], Value::Norm(col("f_d_x"))),
            ("plots/ee_error", "|p_WE − p_ref|", [29, 120, 230], Value::Col(col("ee_err"))),
            ("plots/ee_position/x", "ee x", [230, 57, 70], Value::Col(col("ee_x"))),
            ("plots/ee_position/y", "ee y", [60, 160, 90], Value::Col(col("ee_y"))),
            ("plots/ee_position/z", "ee z", [29, 120, 230], Value::Col(col("ee_z"))),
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
        let w = Self {
            rec,
            path: path.to_path_buf(),
            stride: scene.steps.div_ceil(MAX_RRD_ROWS).max(1),
            seen: 0,
            cols: Cols {
                ee: col("ee_x"),
                reference: col("ref_x"),
                base: col("base_x"),
                f_true: col("f_true_x"),
            },
            walls: scene.walls.to_vec(),
            series,
            m_per_n: None,
            times: Vec::with_capacity(super::stream::BLOCK_ROWS),
            ee: Vec::with_capacity(super::stream::BLOCK_ROWS),
            reference: Vec::with_capacity(super::stream::BLOCK_ROWS),
            force_origin: Vec::with_capacity(super::stream::BLOCK_ROWS),
            force: Vec::with_capacity(super::stream::BLOCK_ROWS),
            ee_path: Vec::new(),
            ref_path: Vec::new(),
            lo: Vector3::repeat(f64::INFINITY),
            hi: Vector3::repeat(f64::NEG_INFINITY),
        };
        w.log_static(scene.planar).map_err(|e| w.err(e))?;
        Ok(w)
    }

    fn err(&self, e: impl std::fmt::Display) -> String {
        format!("{}: {e}", self.path.display())
    }

    /// The decimation stride: every `stride`-th control step is logged.
    pub fn stride(&self) -> usize {
        self.stride
    }

    fn log_static(&self, planar: bool) -> Result<(), ::rerun::RecordingStreamError> {
        let rec = &self.rec;
        let up = if planar {
            ViewCoordinates::RIGHT_HAND_Y_UP()
        } else {
            ViewCoordinates::RIGHT_HAND_Z_UP()
        };
        rec.log_static("world", &up)?;
        for s in &self.series {
            rec.log_static(
                s.path,
                &SeriesLines::new()
                    .with_names([s.name])
                    .with_colors([Color::from_rgb(s.color[0], s.color[1], s.color[2])])
                    .with_widths([1.5]),
            )?;
        }
        let rgb = |c: [u8; 3]| Color::from_rgb(c[0], c[1], c[2]);
        rec.log_static(
            "world/ee",
            &Points3D::update_fields()
                .with_colors([rgb(EE_COLOR)])
                .with_radii([-6.0]),
        )?;
        rec.log_static(
            "world/reference",
            &Points3D::update_fields()
                .with_colors([rgb(REF_COLOR)])
                .with_radii([-4.0]),
        )?;
        rec.log_static(
            "world/force",
            &Arrows3D::update_fields()
                .with_colors([rgb(FORCE_COLOR)])
                .with_radii([-2.5]),
        )?;
        Ok(())
    }

    /// Logs the collected block rows as columns on [`TIMELINE`].
    fn send_block(&mut self) -> Result<(), ::rerun::RecordingStreamError> {
        if self.times.is_empty() {
            return Ok(());
        }
        let time = || TimeColumn::new_duration_secs(TIMELINE, self.times.iter().copied());
        let rec = &self.rec;
        for s in &mut self.series {
            rec.send_columns(
                s.path,
                [time()],
                Scalars::new(s.values.drain(..)).columns_of_unit_batches()?,
            )?;
        }
        rec.send_columns(
            "world/ee",
            [time()],
            Points3D::update_fields()
                .with_positions(self.ee.drain(..))
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            "world/reference",
            [time()],
            Points3D::update_fields()
                .with_positions(self.reference.drain(..))
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            "world/force",
            [time()],
            Arrows3D::update_fields()
                .with_vectors(self.force.drain(..))
                .with_origins(self.force_origin.drain(..))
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

    fn log_paths_and_walls(&self) -> Result<(), ::rerun::RecordingStreamError> {
        let rec = &self.rec;
        let rgb = |c: [u8; 3]| Color::from_rgb(c[0], c[1], c[2]);
        rec.log_static(
            "world/paths/ee",
            &LineStrips3D::new([self.ee_path.iter().copied()])
                .with_colors([rgb(EE_COLOR)])
                .with_radii([-1.0]),
        )?;
        rec.log_static(
            "world/paths/reference",
            &LineStrips3D::new([self.ref_path.iter().copied()])
                .with_colors([rgb(REF_COLOR)])
                .with_radii([-1.0]),
        )?;
        if self.lo.x > self.hi.x {
            return Ok(()); // no rows: nothing to size the walls by
        }
        let span = (self.hi - self.lo).amax().max(0.1);
        let (lo, hi) = (self.lo.add_scalar(-0.25 * span), self.hi.add_scalar(0.25 * span));
        for (i, w) in self.walls.iter().enumerate() {
            let quad = wall_quad(w, &lo, &hi);
            let v: Vec<[f32; 3]> = quad
                .iter()
                .map(|p| [p.x as f32, p.y as f32, p.z as f32])
                .collect();
            let path = format!("world/walls/{i}");
            let c = WALL_COLOR;
            rec.log_static(
                path.as_str(),
                &Mesh3D::new(v.iter().copied())
                    .with_triangle_indices([[0u32, 1, 2], [0, 2, 3]])
                    .with_albedo_factor(Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])),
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
    // An in-plane basis (u, v): u ⟂ n along the axis least aligned with n.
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

impl RowSink for RrdWriter {
    fn rows(&mut self, block: &Trace) -> Result<(), String> {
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
            let ee = f32x3(r, cols.ee);
            let rf = f32x3(r, cols.reference);
            self.ee.push(ee);
            self.reference.push(rf);
            self.ee_path.push(ee);
            self.ref_path.push(rf);
            let p_WE = Vector3::new(r[cols.ee], r[cols.ee + 1], r[cols.ee + 2]);
            let p_ref = Vector3::new(r[cols.reference], r[cols.reference + 1], r[cols.reference + 2]);
            let base = Vector3::new(r[cols.base], r[cols.base + 1], 0.0);
            for p in [p_WE, p_ref, base] {
                self.lo = self.lo.inf(&p);
                self.hi = self.hi.sup(&p);
            }
            // Arrow scale: 2 % of the initial base-to-end-effector distance per newton.
            let m_per_n = *self.m_per_n.get_or_insert_with(|| {
                0.02 * (p_WE - base).xy().norm().max(0.1)
            });
            self.force_origin.push(ee);
            let f = f32x3(r, cols.f_true);
            self.force.push(f.map(|x| x * m_per_n as f32));
        }
        self.send_block().map_err(|e| self.err(e))
    }
}
