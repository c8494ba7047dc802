//! `replay.html`: one self-contained page (inline script and style, the browser's own SVG,
//! no network) that plays a run back: the robot (link segments between the frames of
//! [`super::frames`], the base footprint, the end-effector), the reference and EE paths,
//! the walls, the contact force, the ρ band, and the time series of ρ, |f| and the EE
//! error with a cursor at the current time.
//!
//! # Data
//! The page embeds one JSON object (`<script id="mm-data" type="application/json">`).
//! The display is decimated, the CSV never: every [`stride`]-th control step (about
//! [`DISPLAY_DT`] apart, at most [`MAX_FRAMES`] frames) and the last one. Each quantity is
//! an integer array in fixed units (`"units"` in the JSON: 0.1 mm, 1e-4 rad, 1 mN, 1 µm,
//! 0.1 ms; `null` for a non-finite value). The frames' positions come from the model's FK
//! ([`FrameExport`]); the page draws them as they are.
//!
//! # Two writers, one page
//! During a run the rows reach [`ReplayRecorder::add`] through the streaming sink
//! ([`super::stream::StreamOutput`]); [`rebuild`] (`mm-sim replay DIR`) feeds it the rows
//! of `trajectory.csv` instead, with the model rebuilt from `scenario.toml` (and
//! `robot.urdf` for `model = "urdf"`) and the numbers of `summary.json`. The CSV holds
//! every value with its shortest round-trip decimal, so both give the same bytes.

use super::frames::{FrameExport, Space};
use crate::blocks::ModelCtx;
use crate::scenario::{ModelName, Scenario};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Target time between two displayed frames, s.
pub const DISPLAY_DT: f64 = 0.02;
/// Largest number of displayed frames (longer runs are decimated further).
pub const MAX_FRAMES: usize = 4000;
/// File name of the page in a run folder.
pub const FILE_NAME: &str = "replay.html";
/// File name of the scenario source in a run folder.
pub const SCENARIO_FILE: &str = "scenario.toml";
/// File name of the URDF copy in the run folder of a `model = "urdf"` scenario.
pub const URDF_FILE: &str = "robot.urdf";

/// Units of the embedded integers: position (m), angle (rad), force (N), EE error (m),
/// time (s) per unit.
const POS: f64 = 1e-4;
const ANG: f64 = 1e-4;
const FORCE: f64 = 1e-3;
const ERR: f64 = 1e-6;
const TIME: f64 = 1e-4;

/// A non-finite value (written as `null`).
const NONE: i64 = i64::MIN;

const TEMPLATE: &str = include_str!("../../assets/replay.html");
const SCRIPT: &str = include_str!("../../assets/replay.js");

/// Control steps per displayed frame for control period `dt` (s) and `steps` steps:
/// `round(DISPLAY_DT / dt)`, at least 1, and at least `ceil(steps / MAX_FRAMES)`.
pub fn stride(dt: f64, steps: usize) -> usize {
    let by_rate = if dt > 0.0 && dt.is_finite() {
        (DISPLAY_DT / dt).round().max(1.0) as usize
    } else {
        1
    };
    by_rate.max(steps.div_ceil(MAX_FRAMES))
}

fn quantize(x: f64, unit: f64) -> i64 {
    let v = (x / unit).round();
    if v.is_finite() && v.abs() < 9e15 {
        v as i64
    } else {
        NONE
    }
}

/// The column indices of a row that the replay reads.
#[derive(Debug, Clone)]
struct Cols {
    t: usize,
    q: Vec<usize>,
    /// Joint velocities `v0…` and the command columns after them (`tau0…`, `v_cmd0…`).
    v: Vec<usize>,
    u: Vec<usize>,
    u_label: String,
    reference: usize,
    rho: [usize; 6],
    f_true: usize,
    f_meas: usize,
    f_d: usize,
    err: usize,
    contact: usize,
}

impl Cols {
    /// Finds the columns by name (`trajectory.csv`'s header).
    fn of(names: &[String], nq: usize) -> Result<Self, String> {
        let find = |n: &str| {
            names
                .iter()
                .position(|c| c == n)
                .ok_or_else(|| format!("no column `{n}`"))
        };
        let q = (0..nq)
            .map(|i| find(&format!("q{i}")))
            .collect::<Result<Vec<_>, _>>()?;
        let v = (0..nq)
            .map(|i| find(&format!("v{i}")))
            .collect::<Result<Vec<_>, _>>()?;
        // The command: the nq columns after the velocities, named LABEL0….
        let first_u = v.last().map_or(0, |&i| i + 1);
        let u: Vec<usize> = (first_u..first_u + nq).collect();
        let u_label = names
            .get(first_u)
            .map(|n| {
                n.trim_end_matches(|ch: char| ch.is_ascii_digit())
                    .to_string()
            })
            .unwrap_or_default();
        for (k, &i) in u.iter().enumerate() {
            if names.get(i) != Some(&format!("{u_label}{k}")) {
                return Err(format!(
                    "no command column `{u_label}{k}` after the velocities"
                ));
            }
        }
        let rho = [
            find("rho")?,
            find("rho_cmd")?,
            find("band_lo")?,
            find("band_hi")?,
            find("rho_lo")?,
            find("rho_hi")?,
        ];
        let three = |n: &str| -> Result<usize, String> {
            let i = find(&format!("{n}_x"))?;
            for (k, a) in ["y", "z"].iter().enumerate() {
                if find(&format!("{n}_{a}"))? != i + k + 1 {
                    return Err(format!("columns `{n}_x, {n}_y, {n}_z` are not in order"));
                }
            }
            Ok(i)
        };
        Ok(Self {
            t: find("t")?,
            q,
            v,
            u,
            u_label,
            reference: three("ref")?,
            rho,
            f_true: three("f_true")?,
            f_meas: three("f_meas")?,
            f_d: three("f_d")?,
            err: find("ee_err")?,
            contact: find("contact")?,
        })
    }

    fn width(&self) -> usize {
        [
            self.t,
            self.reference + 2,
            self.f_true + 2,
            self.f_meas + 2,
            self.f_d + 2,
            self.err,
            self.contact,
        ]
        .into_iter()
        .chain(self.q.iter().copied())
        .chain(self.v.iter().copied())
        .chain(self.u.iter().copied())
        .chain(self.rho)
        .max()
        .unwrap_or(0)
            + 1
    }
}

/// The displayed frames of a run, recorded row by row.
#[derive(Debug, Clone)]
pub struct ReplayRecorder {
    export: FrameExport,
    cols: Cols,
    dims: usize,
    stride: usize,
    seen: usize,
    q: Vec<f64>,
    last: Vec<f64>,
    last_kept: bool,
    t: Vec<i64>,
    pts: Vec<i64>,
    base: Vec<i64>,
    rho_center: Vec<i64>,
    reference: Vec<i64>,
    f_true: Vec<i64>,
    /// The force the sensor model measured (noise, bias, drift, delay), N.
    f_meas: Vec<i64>,
    f_d: Vec<i64>,
    rho: Vec<i64>,
    err: Vec<i64>,
    contact: Vec<i64>,
    /// |f| (N) and the EE error (m) over the rows of each frame's bucket (the rows after
    /// the previous displayed frame up to this one): the charts draw their envelope, so a
    /// peak between two frames survives the decimation.
    f_min: Vec<i64>,
    f_max: Vec<i64>,
    err_min: Vec<i64>,
    err_max: Vec<i64>,
    /// |f_meas| over each frame's bucket, N.
    fm_min: Vec<i64>,
    fm_max: Vec<i64>,
    /// Joint space per frame: q (rad, m), v (rad/s, m/s), the command (its own unit).
    jq: Vec<i64>,
    jv: Vec<i64>,
    ju: Vec<i64>,
    bucket: Bucket,
}

/// Running extremes of one frame's bucket.
#[derive(Debug, Clone, Copy)]
struct Bucket {
    f: (f64, f64),
    err: (f64, f64),
    f_meas: (f64, f64),
}

impl Bucket {
    const EMPTY: Bucket = Bucket {
        f: (f64::INFINITY, f64::NEG_INFINITY),
        err: (f64::INFINITY, f64::NEG_INFINITY),
        f_meas: (f64::INFINITY, f64::NEG_INFINITY),
    };

    fn add(&mut self, f: f64, err: f64, f_meas: f64) {
        let widen = |r: &mut (f64, f64), x: f64| {
            if x.is_finite() {
                *r = (r.0.min(x), r.1.max(x));
            }
        };
        widen(&mut self.f, f);
        widen(&mut self.err, err);
        widen(&mut self.f_meas, f_meas);
    }
}

impl ReplayRecorder {
    /// A recorder for the rows (columns named `columns`, as `trajectory.csv`'s header) of
    /// a run of `model` at control period `dt` (s) with `steps` control steps.
    ///
    /// # Errors
    /// A message naming a missing column.
    pub fn new(
        model: &ModelCtx,
        columns: &[String],
        dt: f64,
        steps: usize,
    ) -> Result<Self, String> {
        let export = FrameExport::new(model);
        let cols = Cols::of(columns, export.nq())?;
        let dims = match export.space() {
            Space::PlanarXY => 2,
            Space::Spatial => 3,
        };
        let stride = stride(dt, steps);
        let frames = steps.div_ceil(stride) + 1;
        let n = export.names().len();
        let cap = |w: usize| Vec::with_capacity(frames * w);
        Ok(Self {
            q: vec![0.0; export.nq()],
            last: Vec::with_capacity(cols.width()),
            last_kept: false,
            t: cap(1),
            pts: cap(n * dims),
            base: cap(3),
            rho_center: cap(dims),
            reference: cap(dims),
            f_true: cap(dims),
            f_meas: cap(dims),
            f_d: cap(dims),
            rho: cap(6),
            err: cap(1),
            contact: cap(1),
            f_min: cap(1),
            f_max: cap(1),
            err_min: cap(1),
            err_max: cap(1),
            fm_min: cap(1),
            fm_max: cap(1),
            jq: cap(export.nq()),
            jv: cap(export.nq()),
            ju: cap(export.nq()),
            bucket: Bucket::EMPTY,
            export,
            cols,
            dims,
            stride,
            seen: 0,
        })
    }

    /// Offers the next row (every control step, in order).
    ///
    /// # Errors
    /// A message if the row is shorter than the columns read.
    pub fn add(&mut self, row: &[f64]) -> Result<(), String> {
        if row.len() < self.cols.width() {
            return Err(format!(
                "row {} has {} values, needs {}",
                self.seen,
                row.len(),
                self.cols.width()
            ));
        }
        let c = &self.cols;
        let norm = |i: usize| {
            (0..self.dims)
                .map(|k| row[i + k] * row[i + k])
                .sum::<f64>()
                .sqrt()
        };
        self.bucket.add(norm(c.f_true), row[c.err], norm(c.f_meas));
        let keep = self.seen.is_multiple_of(self.stride);
        if keep {
            self.record(row);
        }
        self.last.clear();
        self.last.extend_from_slice(row);
        self.last_kept = keep;
        self.seen += 1;
        Ok(())
    }

    /// Rows offered so far.
    pub fn rows_seen(&self) -> usize {
        self.seen
    }

    /// Number of displayed frames (after [`ReplayRecorder::add`]s, the last row included).
    pub fn frames(&self) -> usize {
        self.t.len() + usize::from(!self.last_kept && self.seen > 0)
    }

    fn record(&mut self, row: &[f64]) {
        let c = &self.cols;
        for (qi, &ci) in self.q.iter_mut().zip(&c.q) {
            *qi = row[ci];
        }
        self.t.push(quantize(row[c.t], TIME));
        let d = self.dims;
        match self.export.update(&self.q) {
            Ok(()) => {
                for p in self.export.poses() {
                    for k in 0..d {
                        self.pts.push(quantize(p.p[k], POS));
                    }
                }
                let b = self.export.base();
                self.base.extend([
                    quantize(b.x, POS),
                    quantize(b.y, POS),
                    quantize(b.theta, ANG),
                ]);
                let c = self.export.rho_center();
                for k in 0..d {
                    self.rho_center.push(quantize(c[k], POS));
                }
            }
            Err(_) => {
                // A non-finite state: nothing to draw in this frame.
                let n = self.export.names().len() * d;
                self.pts.extend(std::iter::repeat_n(NONE, n));
                self.base.extend([NONE; 3]);
                self.rho_center.extend(std::iter::repeat_n(NONE, d));
            }
        }
        for k in 0..d {
            self.reference.push(quantize(row[c.reference + k], POS));
            self.f_true.push(quantize(row[c.f_true + k], FORCE));
            self.f_meas.push(quantize(row[c.f_meas + k], FORCE));
            self.f_d.push(quantize(row[c.f_d + k], FORCE));
        }
        for &i in &c.rho {
            self.rho.push(quantize(row[i], POS));
        }
        self.err.push(quantize(row[c.err], ERR));
        self.contact.push(quantize(row[c.contact], 1.0));
        for k in 0..c.q.len() {
            self.jq.push(quantize(row[c.q[k]], POS));
            self.jv.push(quantize(row[c.v[k]], POS));
            self.ju.push(quantize(row[c.u[k]], FORCE));
        }
        // The bucket ends with this row (offered to it before the frame is recorded).
        // (An empty bucket's ±inf quantize to "none".)
        let b = std::mem::replace(&mut self.bucket, Bucket::EMPTY);
        self.f_min.push(quantize(b.f.0, FORCE));
        self.f_max.push(quantize(b.f.1, FORCE));
        self.err_min.push(quantize(b.err.0, ERR));
        self.err_max.push(quantize(b.err.1, ERR));
        self.fm_min.push(quantize(b.f_meas.0, FORCE));
        self.fm_max.push(quantize(b.f_meas.1, FORCE));
    }

    /// Records the last row if it was not a displayed one (the final state is always
    /// shown).
    fn finish(&mut self) {
        if !self.last_kept && self.seen > 0 {
            let last = std::mem::take(&mut self.last);
            self.record(&last);
            self.last = last;
            self.last_kept = true;
        }
    }
}

/// What the page shows besides the frames: names, walls, the summary.
#[derive(Debug, Clone)]
pub struct ReplayMeta {
    /// Scenario name.
    pub name: String,
    /// Its one-line description.
    pub description: String,
    /// The `model` key.
    pub model: String,
    /// Control period, s.
    pub dt: f64,
    /// The walls: (point m W, unit normal into the wall), from the scenario.
    pub walls: Vec<([f64; 3], [f64; 3])>,
    /// `summary.json` as compact JSON.
    pub summary: String,
}

/// Largest `trajectory.csv` `mm-sim replay` reads, bytes (a bound against unbounded
/// inputs; a longer CSV is refused with its size named).
pub const MAX_RUN_CSV_BYTES: u64 = 2 << 30;

impl ReplayMeta {
    /// Marks the run as cut short: its summary's `status` becomes
    /// `truncated: trajectory.csv ends at t = … s of … s` (unless it already reports a
    /// failure), which the page shows in place of "ok".
    pub fn mark_truncated(&mut self, t_end: f64, duration: f64) {
        if let Ok(serde_json::Value::Object(mut m)) =
            serde_json::from_str::<serde_json::Value>(&self.summary)
        {
            if m.get("status").and_then(|s| s.as_str()) == Some("ok") {
                m.insert(
                    "status".into(),
                    serde_json::Value::String(format!(
                        "truncated: trajectory.csv ends at t = {t_end:.3} s of {duration:.3} s"
                    )),
                );
                self.summary = serde_json::Value::Object(m).to_string();
            }
        }
    }

    /// The metadata of scenario `s` named `name`, with the summary `summary_json` (the
    /// text of `summary.json`).
    ///
    /// # Errors
    /// A message if `summary_json` is not a JSON object.
    pub fn new(name: &str, s: &Scenario, summary_json: &str) -> Result<Self, String> {
        let v: serde_json::Value =
            serde_json::from_str(summary_json).map_err(|e| format!("not JSON: {e}"))?;
        if !v.is_object() {
            return Err("not a JSON object".into());
        }
        let walls = s
            .walls
            .iter()
            .map(|w| {
                let n = w.normal;
                let len = n
                    .iter()
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt()
                    .max(f64::MIN_POSITIVE);
                (w.point, n.map(|x| x / len))
            })
            .collect();
        let model = match s.model {
            ModelName::Planar3 => "planar3",
            ModelName::Spatial6 => "spatial6",
            ModelName::RidgebackUr10 => "ridgeback_ur10",
            ModelName::Urdf => "urdf",
        };
        Ok(Self {
            name: name.to_string(),
            description: s.description.clone(),
            model: model.to_string(),
            dt: s.control_dt,
            walls,
            summary: v.to_string(),
        })
    }
}

fn json_str(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

fn int_array(out: &mut String, key: &str, v: &[i64]) {
    let _ = write!(out, ",\"{key}\":[");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        if *x == NONE {
            out.push_str("null");
        } else {
            let _ = write!(out, "{x}");
        }
    }
    out.push(']');
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

/// The embedded JSON of a page.
pub fn data_json(meta: &ReplayMeta, rec: &mut ReplayRecorder) -> String {
    rec.finish();
    let e = &rec.export;
    let mut o = String::with_capacity(64 * 1024 + 8 * rec.pts.len());
    let _ = write!(
        o,
        "{{\"version\":1,\"name\":{},\"description\":{},\"model\":{},\"space\":\"{}\",\"dims\":{}",
        json_str(&meta.name),
        json_str(&meta.description),
        json_str(&meta.model),
        match e.space() {
            Space::PlanarXY => "planar_xy",
            Space::Spatial => "spatial",
        },
        rec.dims
    );
    let _ = write!(
        o,
        ",\"dt\":{},\"stride\":{},\"frames\":{},\"units\":{{\"pos\":{POS:e},\"ang\":{ANG:e},\"force\":{FORCE:e},\"err\":{ERR:e},\"time\":{TIME:e}}}",
        num(meta.dt),
        rec.stride,
        rec.t.len()
    );
    let names: Vec<String> = e.names().iter().map(|n| json_str(n)).collect();
    let segs: Vec<String> = e
        .segments()
        .iter()
        .map(|s| format!("[{},{}]", s[0], s[1]))
        .collect();
    let f = e.footprint();
    let _ = write!(
        o,
        ",\"names\":[{}],\"segments\":[{}],\"ee\":{},\"footprint\":{{\"length\":{},\"width\":{},\"height\":{},\"center\":[{},{},{}]}}",
        names.join(","),
        segs.join(","),
        e.ee_index(),
        num(f.length),
        num(f.width),
        num(f.height),
        num(f.center[0]),
        num(f.center[1]),
        num(f.center[2])
    );
    let walls: Vec<String> = meta
        .walls
        .iter()
        .map(|(p, n)| {
            format!(
                "{{\"point\":[{},{},{}],\"normal\":[{},{},{}]}}",
                num(p[0]),
                num(p[1]),
                num(p[2]),
                num(n[0]),
                num(n[1]),
                num(n[2])
            )
        })
        .collect();
    let _ = write!(
        o,
        ",\"walls\":[{}],\"summary\":{}",
        walls.join(","),
        meta.summary
    );
    int_array(&mut o, "t", &rec.t);
    int_array(&mut o, "pts", &rec.pts);
    int_array(&mut o, "base", &rec.base);
    int_array(&mut o, "rc", &rec.rho_center);
    int_array(&mut o, "ref", &rec.reference);
    int_array(&mut o, "f", &rec.f_true);
    int_array(&mut o, "fd", &rec.f_d);
    int_array(&mut o, "rho", &rec.rho);
    int_array(&mut o, "err", &rec.err);
    int_array(&mut o, "contact", &rec.contact);
    int_array(&mut o, "f_min", &rec.f_min);
    int_array(&mut o, "f_max", &rec.f_max);
    int_array(&mut o, "err_min", &rec.err_min);
    int_array(&mut o, "err_max", &rec.err_max);
    int_array(&mut o, "fm", &rec.f_meas);
    int_array(&mut o, "fm_min", &rec.fm_min);
    int_array(&mut o, "fm_max", &rec.fm_max);
    int_array(&mut o, "jq", &rec.jq);
    int_array(&mut o, "jv", &rec.jv);
    int_array(&mut o, "ju", &rec.ju);
    let _ = write!(
        o,
        ",\"ju_label\":{}",
        serde_json::to_string(&rec.cols.u_label).unwrap_or_else(|_| "\"\"".into())
    );
    o.push('}');
    o
}

/// The Content-Security-Policy of every page: nothing from anywhere (`default-src 'none'`),
/// and of scripts only the page's own (its SHA-256 hash), so that no string of a scenario,
/// URDF or summary can run as code even if it reached the markup; inline styles and
/// `data:` images are allowed (the page draws with them).
pub fn content_security_policy() -> String {
    use base64::Engine as _;
    use sha2::Digest as _;
    // The script element's text exactly as the template writes it.
    let text = format!("\n{SCRIPT}\n");
    let hash = sha2::Sha256::digest(text.as_bytes());
    let b64 = base64::engine::general_purpose::STANDARD.encode(hash);
    format!(
        "default-src 'none'; script-src 'sha256-{b64}'; style-src 'unsafe-inline'; \
         img-src data:; base-uri 'none'; form-action 'none'"
    )
}

use crate::scenario::limits::is_bidi_control;

/// The embedded JSON made safe inside a `<script>` element: `<`, `>` and `&` as JSON
/// escapes (`\u003c` …: no `</script>`, `<!--` or `<script` can appear, whatever the
/// strings hold; JSON has these characters only inside strings), and bidirectional-text
/// controls replaced by U+FFFD.
fn script_safe(json: &str) -> String {
    let mut out = String::with_capacity(json.len() + 16);
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            c if is_bidi_control(c) => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// The page: the template with the policy, the script and the data filled in.
pub fn page(meta: &ReplayMeta, rec: &mut ReplayRecorder) -> String {
    let data = script_safe(&data_json(meta, rec));
    let title: String = meta
        .name
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .chars()
        .map(|c| if is_bidi_control(c) { '\u{FFFD}' } else { c })
        .collect();
    TEMPLATE
        .replacen("{{CSP}}", &content_security_policy(), 1)
        .replacen("{{TITLE}}", &title, 1)
        .replacen("{{SCRIPT}}", SCRIPT, 1)
        .replacen("{{DATA}}", &data, 1)
}

/// Writes `dir/replay.html`.
///
/// # Errors
/// I/O errors naming the file.
pub fn write_page(dir: &Path, meta: &ReplayMeta, rec: &mut ReplayRecorder) -> Result<(), String> {
    let path = dir.join(FILE_NAME);
    // Written beside it and renamed over it: a `replay.html` that is a symbolic link is
    // replaced, never followed (its target is not written).
    let staging = dir.join(format!(".{FILE_NAME}.{}.tmp", std::process::id()));
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    std::fs::write(&staging, page(meta, rec)).map_err(|e| io(&staging, e))?;
    std::fs::rename(&staging, &path).map_err(|e| {
        let _ = std::fs::remove_file(&staging);
        io(&path, e)
    })
}

/// The model of scenario `s` as the simulator builds it (`file`, `dir`: the scenario file
/// and the folder its relative paths are resolved from).
///
/// # Errors
/// The scenario error, as text.
pub fn model_of(s: &Scenario, file: &str, dir: &Path) -> Result<ModelCtx, String> {
    let planar = s.model == ModelName::Planar3;
    let limits = s
        .controller
        .resolver
        .declared()
        .rho_limits(planar)
        .map_err(|e| format!("{file}: controller.resolver: {e}"))?;
    ModelCtx::build(s, file, dir, limits, s.plant.declared().gravity).map_err(|e| e.to_string())
}

/// `mm-sim replay DIR`: rebuilds `DIR/replay.html` from the run folder `DIR`
/// (`scenario.toml`, `summary.json`, `trajectory.csv`, and `robot.urdf` for a URDF model);
/// returns the page's path. `registry` holds the block kinds `scenario.toml` may name.
///
/// # Errors
/// A message naming the folder (not a run folder) or the missing or corrupt file.
pub fn rebuild(dir: &Path, registry: &crate::registry::Registry) -> Result<PathBuf, String> {
    let d = dir.display();
    if !dir.is_dir() {
        return Err(format!("{d}: no such folder"));
    }
    let files = [SCENARIO_FILE, "summary.json", "trajectory.csv"];
    if files.iter().all(|f| !dir.join(f).exists()) {
        return Err(format!(
            "{d}: not a run folder (none of {} in it; `mm-sim run` writes them)",
            files.join(", ")
        ));
    }
    let read = |name: &str, max: u64| -> Result<String, String> {
        let p = dir.join(name);
        if !p.is_file() {
            return Err(format!("{}: missing", p.display()));
        }
        crate::scenario::limits::read_text(&p, max).map_err(|e| format!("{}: {e}", p.display()))
    };
    let scenario_path = dir.join(SCENARIO_FILE);
    let scenario_file = scenario_path.display().to_string();
    let text = read(SCENARIO_FILE, crate::scenario::limits::MAX_SCENARIO_BYTES)?;
    let mut s =
        crate::scenario::parse_with(registry, &scenario_file, &text).map_err(|e| e.to_string())?;
    let summary_path = dir.join("summary.json");
    let summary_text = read("summary.json", 1 << 20)?;
    let summary: serde_json::Value = serde_json::from_str(&summary_text)
        .map_err(|e| format!("{}: not valid JSON: {e}", summary_path.display()))?;
    let name = summary
        .get("name")
        .and_then(|n| n.as_str())
        .ok_or_else(|| format!("{}: no string `name`", summary_path.display()))?
        .to_string();
    if s.model == ModelName::Urdf {
        if !dir.join(URDF_FILE).is_file() {
            return Err(format!("{}: missing", dir.join(URDF_FILE).display()));
        }
        if let Some(r) = s.robot.as_mut() {
            r.file = Some(URDF_FILE.to_string());
        }
    }
    let model = model_of(&s, &scenario_file, dir)?;
    let meta = ReplayMeta::new(&name, &s, &summary_text)
        .map_err(|e| format!("{}: {e}", summary_path.display()))?;
    let mut meta = meta;
    let csv_path = dir.join("trajectory.csv");
    let csv_name = csv_path.display().to_string();
    // Only a regular file within the limit is read (not a FIFO, a device, a growing file).
    let info = std::fs::metadata(&csv_path).map_err(|e| {
        if csv_path.exists() {
            format!("{csv_name}: {e}")
        } else {
            format!("{csv_name}: missing")
        }
    })?;
    if !info.is_file() {
        return Err(format!("{csv_name}: not a regular file"));
    }
    if info.len() > MAX_RUN_CSV_BYTES {
        return Err(format!(
            "{csv_name}: {} bytes, more than the limit of {MAX_RUN_CSV_BYTES} bytes",
            info.len()
        ));
    }
    let f = std::fs::File::open(&csv_path).map_err(|e| format!("{csv_name}: {e}"))?;
    let mut lines = std::io::BufRead::lines(std::io::BufReader::new(std::io::Read::take(
        f,
        MAX_RUN_CSV_BYTES,
    )));
    let header: Vec<String> = match lines.next() {
        Some(Ok(h)) => h
            .trim_start_matches('\u{FEFF}')
            .split(',')
            .map(|c| c.trim().to_string())
            .collect(),
        Some(Err(e)) => return Err(format!("{csv_name}: {e}")),
        None => return Err(format!("{csv_name}: empty (no header)")),
    };
    if header.first().map(String::as_str) != Some("t") {
        return Err(format!("{csv_name}: line 1: the first column is not `t`"));
    }
    // The planned steps, as the run's recorder was given them (a failed run has fewer rows).
    let steps = (s.duration / s.control_dt).round() as usize;
    let mut rec = ReplayRecorder::new(&model, &header, s.control_dt, steps)
        .map_err(|e| format!("{csv_name}: {e}"))?;
    let mut row: Vec<f64> = Vec::with_capacity(header.len());
    let (mut rows, mut blank, mut last_t) = (0usize, None::<usize>, f64::NEG_INFINITY);
    for (i, line) in lines.enumerate() {
        let line = line.map_err(|e| format!("{csv_name}: {e}"))?;
        let lineno = i + 2;
        // Blank lines are allowed at the end only.
        if line.trim().is_empty() {
            blank.get_or_insert(lineno);
            continue;
        }
        if let Some(b) = blank {
            return Err(format!("{csv_name}: line {b} is empty"));
        }
        rows += 1;
        if rows > steps {
            return Err(format!(
                "{csv_name}: line {lineno}: more rows than the run's {steps} control steps"
            ));
        }
        row.clear();
        for (k, cell) in line.split(',').enumerate() {
            let x: f64 = cell.trim().parse().map_err(|_| {
                format!(
                    "{csv_name}: line {lineno}, column {}: `{cell}` is not a number",
                    k + 1
                )
            })?;
            row.push(x);
        }
        if row.len() != header.len() {
            return Err(format!(
                "{csv_name}: line {lineno} has {} values, the header {}",
                row.len(),
                header.len()
            ));
        }
        let t = row[0];
        if !t.is_finite() || t <= last_t {
            return Err(format!(
                "{csv_name}: line {lineno}: t = {} is not a finite time after the previous row's",
                crate::fmt_num(t)
            ));
        }
        last_t = t;
        rec.add(&row).map_err(|e| format!("{csv_name}: {e}"))?;
    }
    // A CSV that ends before the run's duration (cut, or a failed run) is marked as such.
    if rows < steps {
        meta.mark_truncated(last_t.max(0.0), s.duration);
    }
    if rec.rows_seen() == 0 {
        return Err(format!("{csv_name}: no rows"));
    }
    write_page(dir, &meta, &mut rec)?;
    Ok(dir.join(FILE_NAME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_policy_hash_is_that_of_the_script_element_the_template_writes() {
        use base64::Engine as _;
        use sha2::Digest as _;
        let page = TEMPLATE.replacen("{{SCRIPT}}", SCRIPT, 1);
        // The last <script> element without attributes: the page's own code.
        let open = page.rfind("<script>").unwrap() + "<script>".len();
        let close = open + page[open..].find("</script>").unwrap();
        let hash = sha2::Sha256::digest(&page.as_bytes()[open..close]);
        let expected = base64::engine::general_purpose::STANDARD.encode(hash);
        let csp = content_security_policy();
        assert!(
            csp.contains(&format!("script-src 'sha256-{expected}'")),
            "{csp}"
        );
        assert!(csp.starts_with("default-src 'none';"));
        assert!(TEMPLATE.contains("content=\"{{CSP}}\""));
    }

    #[test]
    fn script_safe_escapes_markup_and_neutralises_bidi_controls() {
        let s = script_safe("{\"a\":\"</script><!--&\u{202E}\"}");
        assert_eq!(
            s,
            "{\"a\":\"\\u003c/script\\u003e\\u003c!--\\u0026\u{FFFD}\"}"
        );
        let v: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(v["a"], "</script><!--&\u{FFFD}");
    }
}
