//! The trace of a run and the recorder the control loop writes it through: [`Row`] (one
//! control step's signals, borrowed), [`Trace`] (rows in one preallocated column-major-free
//! buffer) and [`Recorder`], which keeps every row or hands full blocks to a [`RowSink`].
//! The loop ([`crate::run`]) knows only these types; the outputs ([`crate::output`]: CSV,
//! summary, plots, replay page, Rerun recording) are sinks.
#![allow(non_snake_case)]

use std::time::{Duration, Instant};

use mm_core::na::Vector3;

/// One control step's signals (borrowed; copied into the [`Trace`]).
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// Time, s.
    pub t: f64,
    /// Joint positions (rad, m).
    pub q: &'a [f64],
    /// Joint velocities (rad/s, m/s).
    pub v: &'a [f64],
    /// Command: torques τ (N·m, N) or velocity commands (rad/s, m/s).
    pub u: &'a [f64],
    /// End-effector position p_WE, m, W.
    pub p_WE: Vector3<f64>,
    /// End-effector reference (before force composition), m, W.
    pub p_ref: Vector3<f64>,
    /// Base pose (x_b, y_b, θ), m, m, rad.
    pub base: Vector3<f64>,
    /// Actual ρ (ρ1) of the state, m.
    pub rho: f64,
    /// Commanded ρ of the composed split, m.
    pub rho_cmd: f64,
    /// Manipulability band of the split, m.
    pub band: [f64; 2],
    /// Hard ρ limits of the split, m.
    pub limits: [f64; 2],
    /// Measured force, N, W.
    pub f_meas: Vector3<f64>,
    /// True contact force f_WE, N, W.
    pub f_true: Vector3<f64>,
    /// Desired force of the observer, N, W.
    pub f_desired: Vector3<f64>,
    /// Force-law offset p_f, m, W.
    pub p_f: Vector3<f64>,
    /// Largest penetration, m.
    pub depth: f64,
    /// Whether any wall is penetrated.
    pub in_contact: bool,
    /// Largest penetration of the reference p_ref into a wall, m (0 if outside all).
    pub ref_depth: f64,
}

/// Every control step of a run, stored row-major in one preallocated buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    nq: usize,
    nv: usize,
    ncols: usize,
    data: Vec<f64>,
    /// Control period, s.
    pub dt: f64,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
    /// The plant's limit saturations over the run.
    pub saturation: crate::plant::Saturation,
}

/// Column offsets after the joint blocks (see [`Trace::columns`]).
const TAIL: [&str; 32] = [
    "ee_x",
    "ee_y",
    "ee_z",
    "ref_x",
    "ref_y",
    "ref_z",
    "base_x",
    "base_y",
    "base_theta",
    "rho",
    "rho_cmd",
    "band_lo",
    "band_hi",
    "rho_lo",
    "rho_hi",
    "f_meas_x",
    "f_meas_y",
    "f_meas_z",
    "f_true_x",
    "f_true_y",
    "f_true_z",
    "f_d_x",
    "f_d_y",
    "f_d_z",
    "p_f_x",
    "p_f_y",
    "p_f_z",
    "depth",
    "contact",
    "ref_depth",
    "ee_err",
    "_pad",
];

impl Trace {
    /// An empty trace with room for `steps` rows of a model with `nq`, `nv` coordinates.
    ///
    /// The buffer is written once here, so that its memory pages are mapped before the loop
    /// records into it (no page faults in [`Trace::push`]).
    pub fn new(nq: usize, nv: usize, steps: usize) -> Self {
        let ncols = 1 + nq + 2 * nv + TAIL.len() - 1;
        let mut data = Vec::with_capacity(steps * ncols);
        data.resize(steps * ncols, 0.0);
        data.clear();
        Self {
            nq,
            nv,
            ncols,
            data,
            dt: 0.0,
            wall_time_s: 0.0,
            saturation: Default::default(),
        }
    }

    /// Column names: `t`, `q0..`, `v0..`, `u0..`, then the task-space signals.
    pub fn columns(&self, command_label: &str) -> Vec<String> {
        let mut c = vec!["t".to_string()];
        c.extend((0..self.nq).map(|i| format!("q{i}")));
        c.extend((0..self.nv).map(|i| format!("v{i}")));
        c.extend((0..self.nv).map(|i| format!("{command_label}{i}")));
        c.extend(TAIL[..TAIL.len() - 1].iter().map(|s| s.to_string()));
        c
    }

    /// Removes every row (the capacity stays).
    pub fn clear(&mut self) {
        self.data.clear();
    }

    /// Appends a row given as its `ncols` values (as [`Trace::row`] returns them).
    ///
    /// # Panics
    /// If `row` does not have [`Trace::ncols`] entries (a programming error).
    pub fn push_values(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.ncols, "row length");
        self.data.extend_from_slice(row);
    }

    /// Keeps rows 0, 2, 4, … (halves the rows in place, for decimation).
    pub fn keep_every_other_row(&mut self) {
        let (n, c) = (self.len(), self.ncols);
        for (dst, src) in (0..n).step_by(2).enumerate() {
            self.data.copy_within(src * c..(src + 1) * c, dst * c);
        }
        self.data.truncate(n.div_ceil(2) * c);
    }

    /// An empty trace with the same layout and `dt`, room for `rows` rows.
    pub fn with_layout(&self, rows: usize) -> Self {
        let mut t = Self::new(self.nq, self.nv, rows);
        t.dt = self.dt;
        t
    }

    /// Appends a row (no allocation while within the capacity given to [`Trace::new`]).
    pub fn push(&mut self, r: &Row<'_>) {
        let d = &mut self.data;
        d.push(r.t);
        d.extend_from_slice(r.q);
        d.extend_from_slice(r.v);
        d.extend_from_slice(r.u);
        d.extend_from_slice(r.p_WE.as_slice());
        d.extend_from_slice(r.p_ref.as_slice());
        d.extend_from_slice(r.base.as_slice());
        d.extend_from_slice(&[
            r.rho,
            r.rho_cmd,
            r.band[0],
            r.band[1],
            r.limits[0],
            r.limits[1],
        ]);
        d.extend_from_slice(r.f_meas.as_slice());
        d.extend_from_slice(r.f_true.as_slice());
        d.extend_from_slice(r.f_desired.as_slice());
        d.extend_from_slice(r.p_f.as_slice());
        d.push(r.depth);
        d.push(if r.in_contact { 1.0 } else { 0.0 });
        d.push(r.ref_depth);
        d.push((r.p_WE - r.p_ref).norm());
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len() / self.ncols
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Row `k` as a slice.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.ncols..(k + 1) * self.ncols]
    }

    /// Index of a task-space column by name (see [`Trace::columns`]).
    ///
    /// # Panics
    /// If `name` is not one of the task-space column names (a programming error: the names
    /// are fixed).
    pub fn col(&self, name: &str) -> usize {
        let base = 1 + self.nq + 2 * self.nv;
        base + TAIL
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    }

    /// Column `name` over all rows.
    pub fn series(&self, name: &str) -> Vec<f64> {
        let c = if name == "t" { 0 } else { self.col(name) };
        (0..self.len()).map(|k| self.row(k)[c]).collect()
    }

    /// Joint position `i` over all rows.
    pub fn q(&self, i: usize) -> Vec<f64> {
        (0..self.len()).map(|k| self.row(k)[1 + i]).collect()
    }

    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        self.nq
    }
}

/// Rows per block of a streamed run.
pub const BLOCK_ROWS: usize = 4096;

/// Receives the recorded rows block by block.
pub trait RowSink {
    /// Consumes the rows of `block`.
    ///
    /// # Errors
    /// An I/O error, as text naming the file.
    fn rows(&mut self, block: &Trace) -> Result<(), String>;
}

/// The recorder of the control loop: a preallocated block of rows, flushed to a sink when
/// full (or kept whole when there is no sink). `push` allocates nothing.
pub struct Recorder<'s> {
    block: Trace,
    sink: Option<&'s mut dyn RowSink>,
    sink_time: Duration,
}

impl std::fmt::Debug for Recorder<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("rows", &self.block.len())
            .field("streaming", &self.sink.is_some())
            .finish()
    }
}

impl<'s> Recorder<'s> {
    /// Keeps every row in `trace` (its capacity should be the number of steps).
    pub fn keep_all(trace: Trace) -> Self {
        Self {
            block: trace,
            sink: None,
            sink_time: Duration::ZERO,
        }
    }

    /// Streams blocks of [`BLOCK_ROWS`] rows of `layout`'s shape to `sink`.
    pub fn streaming(layout: &Trace, sink: &'s mut dyn RowSink) -> Self {
        Self {
            block: layout.with_layout(BLOCK_ROWS),
            sink: Some(sink),
            sink_time: Duration::ZERO,
        }
    }

    /// Records one row (flushing a full block first).
    ///
    /// # Errors
    /// The sink's error.
    pub fn push(&mut self, row: &Row<'_>) -> Result<(), String> {
        if self.sink.is_some() && self.block.len() >= BLOCK_ROWS {
            self.flush()?;
        }
        self.block.push(row);
        Ok(())
    }

    /// Hands the recorded rows to the sink (nothing without one).
    ///
    /// # Errors
    /// The sink's error.
    pub fn flush(&mut self) -> Result<(), String> {
        if let Some(sink) = self.sink.as_mut() {
            let t0 = Instant::now();
            sink.rows(&self.block)?;
            self.block.clear();
            self.sink_time += t0.elapsed();
        }
        Ok(())
    }

    /// Time spent in the sink so far.
    pub fn sink_time(&self) -> Duration {
        self.sink_time
    }

    /// The kept rows (all of them without a sink).
    pub fn into_trace(self) -> Trace {
        self.block
    }
}
