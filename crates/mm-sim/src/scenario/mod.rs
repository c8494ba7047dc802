//! Scenario files (TOML): the typed schema, loading with precise errors, and validation.
//!
//! Every table rejects unknown keys (`#[serde(deny_unknown_fields)]`); errors name the file
//! and the line:column (syntax, schema) or the dotted key (ranges, consistency). The keys,
//! units and defaults are documented in `docs/scenarios.md`; each field's doc
//! here says the same.

pub use crate::config::{exact, limits, Axes, Initial, TrajectoryConfig};
pub use crate::error::{self, RunStage, ScenarioError};

pub use crate::blocks::composer::ComposerConfig;
pub use crate::blocks::force_law::ForceLawConfig;
pub use crate::blocks::motion::MotionConfig;
pub use crate::blocks::observer::ObserverConfig;
pub use crate::blocks::plant::{PerCoordinate, PlantConfig};
pub use crate::blocks::resolver::{
    BackendName, HeadingConfig, HeadingName, JointObjectiveConfig, ResolverConfig,
    RhoConstraintConfig, RhoObjectiveConfig,
};
use crate::models::ModelSpec;
pub use crate::models::{ModelName, PlanarParams, RobotConfig, SpatialParams};
use crate::registry::tables::{RobotKeys, WithTables};
pub use crate::registry::BlockConfig;
use crate::registry::Registry;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// One scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (output folder `OUT/NAME/`); default: the file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// One-line description (listed by `mm-sim scenarios`).
    pub description: String,
    /// The robot: `"planar3"` (thesis §3.1), `"spatial6"` (thesis §3.2, UR10 + Ridgeback),
    /// `"ridgeback_ur10"` (the full 9-DoF robot) or `"urdf"` (a mobile manipulator from a
    /// URDF file, described by the `[robot]` table).
    pub model: ModelName,
    /// The URDF mobile manipulator (`model = "urdf"`; optional overrides for
    /// `"ridgeback_ur10"`).
    #[serde(default, deserialize_with = "robot_with_keys")]
    pub robot: Option<RobotConfig>,
    /// Parameters of the planar model (`model = "planar3"` only).
    #[serde(default)]
    pub planar: Option<PlanarParams>,
    /// Geometry of the spatial model (`model = "spatial6"` only).
    #[serde(default)]
    pub spatial: Option<SpatialParams>,
    /// Simulated time, s (> 0).
    pub duration: f64,
    /// Control period, s (> 0); the thesis simulated with 0.01 s.
    #[serde(default = "default_control_dt")]
    pub control_dt: f64,
    /// Largest physics step, s (0 < physics_dt ≤ control_dt); default control_dt / 10.
    #[serde(default)]
    pub physics_dt: Option<f64>,
    /// Integration scheme of the dynamic plant.
    #[serde(default)]
    pub integrator: IntegratorName,
    /// Seed of the sensor noise.
    #[serde(default)]
    pub seed: u64,
    /// Initial state.
    pub initial: Initial,
    /// The plant.
    #[serde(default)]
    pub plant: PlantConfig,
    /// The end-effector reference.
    pub trajectory: TrajectoryConfig,
    /// Compliant walls (none: free space).
    #[serde(default)]
    pub walls: Vec<WallConfig>,
    /// The force sensor.
    #[serde(default)]
    pub sensor: SensorConfig,
    /// The controller blocks.
    pub controller: ControllerConfig,
    /// The top-level tables a registration added (`[ros2]`, …), by type
    /// ([`crate::registry::TableKind`]); empty for the core tables alone.
    #[serde(skip)]
    #[schemars(skip)]
    pub extensions: crate::registry::Extensions,
}

fn default_control_dt() -> f64 {
    0.01
}

/// `[robot]` with the registered robot keys ([`Registry::add_robot_key`]) split off into
/// [`RobotConfig::extensions`].
fn robot_with_keys<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<RobotConfig>, D::Error> {
    let WithTables(mut robot, keys, _) = WithTables::<RobotConfig, RobotKeys>::deserialize(d)?;
    robot.extensions = keys;
    Ok(Some(robot))
}

impl<'a> From<&'a Scenario> for ModelSpec<'a> {
    fn from(s: &'a Scenario) -> Self {
        ModelSpec {
            model: s.model,
            planar: s.planar.as_ref(),
            spatial: s.spatial.as_ref(),
            robot: s.robot.as_ref(),
            q0: &s.initial.q,
        }
    }
}

impl Registry {
    /// The JSON Schema (draft 2020-12) of a scenario file whose block tables may name the
    /// kinds of this registry: the scenario's tables as the parser reads them (unknown keys
    /// are not allowed anywhere), each block table a `kind` among the registered ones with
    /// that kind's keys, and every number within the magnitude bound of scenario files
    /// (±1e12). Cross-table rules (lengths per coordinate, model-dependent kinds, files) stay
    /// `mm-sim check`'s. `mm-sim schema` prints it.
    pub fn scenario_schema(&self) -> serde_json::Value {
        self.document_schema::<Scenario>()
    }
}

/// Integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorName {
    /// Classical Runge-Kutta 4.
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
}

/// One compliant wall, Eq. (3.12).
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    /// A point of the surface, m.
    #[serde(deserialize_with = "exact::array")]
    pub point: [f64; 3],
    /// Penetration direction (into the wall), any non-zero vector.
    #[serde(deserialize_with = "exact::array")]
    pub normal: [f64; 3],
    /// Stiffness k_s, N/m (default 1000).
    #[serde(default = "default_stiffness")]
    pub stiffness: f64,
    /// Damping k_d, N·s/m (default 0).
    #[serde(default)]
    pub damping: f64,
}

fn default_stiffness() -> f64 {
    crate::environment::DEFAULT_STIFFNESS
}

/// The force sensor.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// White-noise std per axis, N (default 0).
    #[serde(default)]
    pub noise_std: f64,
    /// Constant bias, N (default 0).
    #[serde(default, deserialize_with = "exact::array")]
    pub bias: [f64; 3],
    /// Drift random-walk intensity, N/√s (default 0).
    #[serde(default)]
    pub drift_rate: f64,
    /// Drift bound per axis, N (default 0).
    #[serde(default)]
    pub drift_bound: f64,
    /// Sample rate, Hz (default: every control period).
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// Delay, s (default 0).
    #[serde(default)]
    pub delay: f64,
}

/// The controller blocks (thesis Fig. 4.6): each table names a registered kind
/// ([`crate::registry`]).
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Redundancy resolution.
    pub resolver: ResolverConfig,
    /// Contact observer (default none).
    #[serde(default)]
    pub observer: ObserverConfig,
    /// Force law (default none).
    #[serde(default)]
    pub force_law: ForceLawConfig,
    /// Composer (default parallel composition).
    #[serde(default)]
    pub composer: ComposerConfig,
    /// Motion controller.
    pub motion: MotionConfig,
}

/// A parsed scenario with where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedScenario {
    /// The file's path.
    pub path: PathBuf,
    /// The scenario.
    pub scenario: Scenario,
    /// The TOML text `scenario` was parsed from (with any sweep overrides applied); `None`
    /// for a scenario built or changed in code. A run folder keeps it as `scenario.toml`.
    pub source: Option<String>,
    /// The block kinds the text was parsed with (sweeps parse their variants, and runs check
    /// their source, with the same kinds).
    pub registry: Registry,
}

impl LoadedScenario {
    /// The scenario's name (the `name` key, else the file stem).
    pub fn name(&self) -> String {
        self.scenario.name.clone().unwrap_or_else(|| {
            self.path.file_stem().map_or_else(
                || "scenario".to_string(),
                |s| s.to_string_lossy().into_owned(),
            )
        })
    }

    /// The file name for messages.
    pub fn file(&self) -> String {
        self.path.display().to_string()
    }

    /// The folder the file is in (relative paths in the scenario are resolved from it).
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or_else(|| Path::new("."))
    }
}

/// Parses scenario text with the shipped block kinds; `file` names it in errors.
///
/// # Errors
/// [`ScenarioError::Parse`] with line and column, then [`validate`]'s errors.
pub fn parse(file: &str, text: &str) -> Result<Scenario, ScenarioError> {
    parse_with(&Registry::builtin(), file, text)
}

/// Parses scenario text; the block tables may name the kinds of `registry`; `file` names
/// the text in errors.
///
/// # Errors
/// [`ScenarioError::Parse`] with line and column (an unknown kind lists the registered ones
/// and the closest), then [`validate`]'s errors.
pub fn parse_with(registry: &Registry, file: &str, text: &str) -> Result<Scenario, ScenarioError> {
    let WithTables(mut s, extensions, _) = registry
        .scope(|| toml::from_str::<WithTables<Scenario>>(text))
        .map_err(|e| error::from_toml(file, text, &e))?;
    s.extensions = extensions;
    // Any number beyond the magnitude bound would overflow somewhere downstream.
    let v: toml::Value = toml::from_str(text).map_err(|e| error::from_toml(file, text, &e))?;
    if let Some((key, x)) = limits::first_huge_number(&v, &mut String::new()) {
        return Err(ScenarioError::Invalid {
            file: file.to_string(),
            key,
            message: format!(
                "|{}| exceeds the limit {} for any number in a scenario",
                crate::fmt_num(x),
                crate::fmt_num(limits::MAX_MAGNITUDE)
            ),
        });
    }
    validate(file, &s)?;
    Ok(s)
}

/// Reads and parses a scenario file with the shipped block kinds.
///
/// # Errors
/// [`ScenarioError::Io`] if unreadable; as [`parse`].
pub fn load(path: &Path) -> Result<LoadedScenario, ScenarioError> {
    load_with(&Registry::builtin(), path)
}

/// Reads and parses a scenario file whose block tables may name the kinds of `registry`.
///
/// # Errors
/// [`ScenarioError::Io`] if unreadable; as [`parse_with`].
pub fn load_with(registry: &Registry, path: &Path) -> Result<LoadedScenario, ScenarioError> {
    let file = path.display().to_string();
    let text = limits::read_text(path, limits::MAX_SCENARIO_BYTES).map_err(|message| {
        ScenarioError::Io {
            file: file.clone(),
            message,
        }
    })?;
    let scenario = parse_with(registry, &file, &text)?;
    if scenario.name.is_none() {
        let stem = path
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        limits::check_name(&stem).map_err(|m| ScenarioError::Invalid {
            file: file.clone(),
            key: "name".to_string(),
            message: format!("the file stem `{stem}` is no valid name ({m}): set `name`"),
        })?;
    }
    Ok(LoadedScenario {
        path: path.to_path_buf(),
        scenario,
        source: Some(text),
        registry: registry.clone(),
    })
}

/// The scenario files (`*.toml`) of a folder and its subfolders, sorted by path
/// (symbolic links are not followed).
///
/// # Errors
/// [`ScenarioError::Io`] if a folder cannot be read.
pub fn files_in(dir: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    let mut out = Vec::new();
    collect_files(dir, &mut out, 0)?;
    out.sort();
    Ok(out)
}

/// Folder depth below a `run DIR` argument that [`files_in`] descends to.
pub const MAX_FOLDER_DEPTH: usize = 8;

fn collect_files(dir: &Path, out: &mut Vec<PathBuf>, depth: usize) -> Result<(), ScenarioError> {
    let io = |e: std::io::Error| ScenarioError::Io {
        file: dir.display().to_string(),
        message: e.to_string(),
    };
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let path = entry.path();
        let kind = entry.file_type().map_err(io)?;
        if kind.is_dir() && depth < MAX_FOLDER_DEPTH {
            collect_files(&path, out, depth + 1)?;
        } else if kind.is_file() && path.extension().is_some_and(|x| x == "toml") {
            out.push(path);
        }
    }
    Ok(())
}

/// Checks ranges and consistency that do not need the model (the model-dependent checks,
/// such as the length of `initial.q`, happen when the scenario is built).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the dotted key.
pub fn validate(file: &str, s: &Scenario) -> Result<(), ScenarioError> {
    let bad = |key: &str, message: String| ScenarioError::Invalid {
        file: file.to_string(),
        key: key.to_string(),
        message,
    };
    let positive = |key: &str, v: f64| -> Result<(), ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(bad(key, format!("must be finite and > 0, got {v}")))
        }
    };
    let finite = |key: &str, v: &[f64]| -> Result<(), ScenarioError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(bad(key, "must be finite".to_string()))
        }
    };
    // Magnitudes beyond which the algorithms overflow or lose all precision.
    let at_most = |key: &str, v: f64, max: f64| -> Result<(), ScenarioError> {
        if v.abs() <= max {
            Ok(())
        } else {
            Err(bad(
                key,
                format!(
                    "|{}| exceeds the limit {}",
                    crate::fmt_num(v),
                    crate::fmt_num(max)
                ),
            ))
        }
    };
    positive("duration", s.duration)?;
    positive("control_dt", s.control_dt)?;
    match (&s.model, &s.robot) {
        (ModelName::Urdf, None) => {
            return Err(bad(
                "robot",
                "model = \"urdf\" needs a [robot] table with `file`".to_string(),
            ))
        }
        (ModelName::Urdf, Some(r)) if r.file.is_none() => {
            return Err(bad(
                "robot.file",
                "model = \"urdf\" needs the URDF file".to_string(),
            ))
        }
        (ModelName::Planar3 | ModelName::Spatial6, Some(_)) => {
            return Err(bad(
                "robot",
                "only for model = \"urdf\" or \"ridgeback_ur10\"".to_string(),
            ))
        }
        _ => {}
    }
    if s.planar.is_some() && s.model != ModelName::Planar3 {
        return Err(bad("planar", "only for model = \"planar3\"".to_string()));
    }
    if s.spatial.is_some() && s.model != ModelName::Spatial6 {
        return Err(bad("spatial", "only for model = \"spatial6\"".to_string()));
    }
    if let Some(p) = &s.planar {
        for (key, v) in [
            ("planar.l1", p.l1),
            ("planar.l2", p.l2),
            ("planar.m0", p.m0),
            ("planar.m1", p.m1),
            ("planar.m2", p.m2),
        ] {
            positive(key, v)?;
        }
        for (key, v) in [
            ("planar.l1", p.l1),
            ("planar.l2", p.l2),
            ("planar.d", p.d),
            ("planar.h", p.h),
        ] {
            at_most(key, v, limits::MAX_LENGTH)?;
        }
        for (key, v) in [
            ("planar.m0", p.m0),
            ("planar.m1", p.m1),
            ("planar.m2", p.m2),
        ] {
            at_most(key, v, limits::MAX_MASS)?;
        }
        for (key, v) in [("planar.i1", p.i1), ("planar.i2", p.i2)] {
            if let Some(v) = v {
                at_most(key, v, limits::MAX_INERTIA)?;
            }
        }
        finite("planar.d", &[p.d])?;
        finite("planar.h", &[p.h])?;
        for (key, v) in [
            ("planar.c1", p.c1),
            ("planar.c2", p.c2),
            ("planar.i1", p.i1),
            ("planar.i2", p.i2),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(bad(key, format!("must be finite and >= 0, got {v}")));
                }
            }
        }
    }
    if let Some(p) = &s.spatial {
        for (key, v) in [("spatial.l2", p.l2), ("spatial.l3", p.l3)] {
            if let Some(v) = v {
                positive(key, v)?;
            }
        }
        for (key, v) in [("spatial.l1", p.l1), ("spatial.d", p.d)] {
            if let Some(v) = v {
                finite(key, &[v])?;
            }
        }
        for (key, v) in [
            ("spatial.l1", p.l1),
            ("spatial.l2", p.l2),
            ("spatial.l3", p.l3),
            ("spatial.d", p.d),
        ] {
            if let Some(v) = v {
                at_most(key, v, limits::MAX_LENGTH)?;
            }
        }
    }
    if let Some(r) = &s.robot {
        finite("robot.arm_origin", &r.arm_origin)?;
        for (key, v) in [("robot.l1", r.l1), ("robot.l2", r.l2), ("robot.l3", r.l3)] {
            if let Some(v) = v {
                positive(key, v)?;
            }
        }
        if let Some(d) = r.d {
            finite("robot.d", &[d])?;
        }
        for (key, v) in [
            ("robot.l1", r.l1),
            ("robot.l2", r.l2),
            ("robot.l3", r.l3),
            ("robot.d", r.d),
        ] {
            if let Some(v) = v {
                at_most(key, v, limits::MAX_LENGTH)?;
            }
        }
        for (i, v) in r.arm_origin.iter().enumerate() {
            at_most(&format!("robot.arm_origin[{i}]"), *v, limits::MAX_LENGTH)?;
        }
    }
    if let Some(h) = s.physics_dt {
        positive("physics_dt", h)?;
        if h > s.control_dt * (1.0 + 1e-9) {
            return Err(bad(
                "physics_dt",
                format!("must be <= control_dt ({}), got {h}", s.control_dt),
            ));
        }
    }
    if s.duration < s.control_dt {
        return Err(bad(
            "duration",
            format!(
                "shorter than one control period ({} s)",
                crate::fmt_num(s.control_dt)
            ),
        ));
    }
    if s.duration / s.control_dt > limits::MAX_CONTROL_STEPS {
        return Err(bad(
            "duration",
            format!(
                "more than {} control steps (duration / control_dt)",
                crate::fmt_num(limits::MAX_CONTROL_STEPS)
            ),
        ));
    }
    let physics_dt = s.physics_dt.unwrap_or(s.control_dt / 10.0);
    if s.control_dt / physics_dt > limits::MAX_SUBSTEPS {
        return Err(bad(
            "physics_dt",
            format!(
                "more than {} physics substeps per control period (control_dt / physics_dt)",
                crate::fmt_num(limits::MAX_SUBSTEPS)
            ),
        ));
    }
    if s.duration / physics_dt > limits::MAX_PHYSICS_STEPS {
        return Err(bad(
            "physics_dt",
            format!(
                "more than {} physics steps in all (duration / physics_dt)",
                crate::fmt_num(limits::MAX_PHYSICS_STEPS)
            ),
        ));
    }
    if let Some(r) = s.sensor.rate_hz {
        if r.is_finite() && r * s.control_dt > limits::MAX_SUBSTEPS {
            return Err(bad(
                "sensor.rate_hz",
                format!(
                    "more than {} samples per control period",
                    crate::fmt_num(limits::MAX_SUBSTEPS)
                ),
            ));
        }
    }
    if let Some(name) = &s.name {
        limits::check_name(name).map_err(|m| bad("name", m))?;
    }
    limits::check_description(&s.description).map_err(|m| bad("description", m))?;
    finite("initial.q", &s.initial.q)?;
    if let Some(v) = &s.initial.v {
        finite("initial.v", v)?;
        if v.len() != s.initial.q.len() {
            return Err(bad(
                "initial.v",
                format!(
                    "length {} differs from initial.q ({})",
                    v.len(),
                    s.initial.q.len()
                ),
            ));
        }
    }
    // A magnitude limit of the file; a non-finite value is left to the constructor's rule.
    let finite_at_most = |key: &str, v: f64, max: f64| {
        if v.is_finite() {
            at_most(key, v, max)
        } else {
            Ok(())
        }
    };
    // A wall's own rules (finite point and normal, a non-zero normal, stiffness > 0,
    // damping >= 0) are `Wall::new`'s, checked when the scenario is built; here only the
    // file's magnitude limits.
    for (i, w) in s.walls.iter().enumerate() {
        let key = format!("walls[{i}]");
        finite_at_most(
            &format!("{key}.stiffness"),
            w.stiffness,
            limits::MAX_STIFFNESS,
        )?;
        finite_at_most(&format!("{key}.damping"), w.damping, limits::MAX_STIFFNESS)?;
        for (j, v) in w.point.iter().enumerate() {
            finite_at_most(&format!("{key}.point[{j}]"), *v, limits::MAX_POSITION)?;
        }
    }
    // The sensor's own rules (rate > 0, noise, drift and delay >= 0, finite bias) are
    // `ForceSensor::new`'s; here only the file's magnitude limits.
    for (j, v) in s.sensor.bias.iter().enumerate() {
        finite_at_most(&format!("sensor.bias[{j}]"), *v, limits::MAX_FORCE)?;
    }
    for (key, v) in [
        ("sensor.noise_std", s.sensor.noise_std),
        ("sensor.drift_rate", s.sensor.drift_rate),
        ("sensor.drift_bound", s.sensor.drift_bound),
    ] {
        finite_at_most(key, v, limits::MAX_FORCE)?;
    }
    match &s.trajectory {
        TrajectoryConfig::Polyline { points, speed } => {
            positive("trajectory.speed", *speed)?;
            if points.len() < 2 {
                return Err(bad(
                    "trajectory.points",
                    "needs at least 2 points".to_string(),
                ));
            }
        }
        TrajectoryConfig::Csv { speed, .. } => positive("trajectory.speed", *speed)?,
        TrajectoryConfig::Dsl { height, speed, .. } => {
            positive("trajectory.height", *height)?;
            positive("trajectory.speed", *speed)?;
        }
        TrajectoryConfig::Circle { radius, period, .. } => {
            positive("trajectory.radius", *radius)?;
            positive("trajectory.period", *period)?;
        }
        TrajectoryConfig::FlattenedEllipse {
            a,
            b,
            flatness,
            period,
            ..
        } => {
            positive("trajectory.a", *a)?;
            positive("trajectory.b", *b)?;
            positive("trajectory.flatness", *flatness)?;
            positive("trajectory.period", *period)?;
        }
        TrajectoryConfig::Sinusoid { period, .. } => positive("trajectory.period", *period)?,
    }
    // Checks spanning tables, through what the blocks declare.
    let plant = s.plant.declared();
    // The model's dynamics take the plant's gravity before any block is built.
    if !(plant.gravity.is_finite() && plant.gravity >= 0.0) {
        return Err(bad(
            "plant.gravity",
            format!(
                "must be finite and >= 0, got {}",
                crate::fmt_num(plant.gravity)
            ),
        ));
    }
    at_most("plant.gravity", plant.gravity, limits::MAX_GRAVITY)?;
    let motion = s.controller.motion.declared();
    if plant.command != motion.command {
        return Err(bad(
            "controller.motion.kind",
            match plant.command {
                mm_core::CommandKind::Position => format!(
                    "the {} plant takes position commands: use inverse_kinematics",
                    s.plant.kind()
                ),
                _ => format!(
                    "the {} plant takes torques: use inverse_dynamics (or joint_pd)",
                    s.plant.kind()
                ),
            },
        ));
    }
    if s.controller.resolver.declared().bypass_base.is_some()
        && !s.controller.composer.declared().passes_arm_target
    {
        return Err(bad(
            "controller.composer.kind",
            "the bypass gives the arm target directly: use the parallel composer".to_string(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocks::motion::{InverseDynamicsConfig, InverseDynamicsKind};

    const MINIMAL: &str = r#"
description = "test"
model = "planar3"
duration = 1.0

[initial]
q = [0.5, 1.0, 0.0]

[trajectory]
kind = "circle"
center = [5.0, 1.0, 0.0]
radius = 1.0
period = 10.0

[controller.resolver]
kind = "analytic"

[controller.motion]
kind = "inverse_dynamics"
"#;

    #[test]
    fn minimal_scenario_parses_with_documented_defaults() {
        let s = parse("min.toml", MINIMAL).unwrap();
        assert_eq!(s.control_dt, 0.01);
        assert_eq!(s.physics_dt, None);
        assert_eq!(s.integrator, IntegratorName::Rk4);
        assert_eq!(s.plant, PlantConfig::default());
        assert_eq!(s.controller.observer.kind(), "none");
        assert_eq!(s.controller.force_law.kind(), "none");
        assert_eq!(s.controller.composer.kind(), "parallel");
        assert_eq!(s.plant.kind(), "dynamic");
        assert_eq!(
            s.controller.motion.config::<InverseDynamicsKind>(),
            Some(&InverseDynamicsConfig {
                k_p: 1200.0,
                k_d: 70.0,
                base_k_p: None,
                base_k_d: None,
                damping: 1e-3
            })
        );
        assert!(s.walls.is_empty());
    }

    #[test]
    fn unknown_keys_are_rejected_with_file_line_and_column() {
        let text = MINIMAL.replace("radius = 1.0", "radius = 1.0\nradiuss = 2.0");
        let e = parse("bad.toml", &text).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("bad.toml:"), "{msg}");
        assert!(msg.contains("radiuss"), "{msg}");
        match e {
            ScenarioError::Parse { line, column, .. } => assert_eq!((line, column), (13, 1)),
            other => panic!("{other:?}"),
        }
        let top = format!("{MINIMAL}\n[sensorr]\nnoise_std = 1.0\n");
        let msg = parse("bad.toml", &top).unwrap_err().to_string();
        assert!(msg.contains("sensorr"), "{msg}");
    }

    #[test]
    fn out_of_range_values_name_their_key() {
        let e = parse(
            "x.toml",
            &MINIMAL.replace("duration = 1.0", "duration = -1.0"),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.toml: duration: must be finite and > 0, got -1"
        );
        let e = parse(
            "x.toml",
            &MINIMAL.replace("duration = 1.0", "duration = 1.0\nphysics_dt = 0.1"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("physics_dt"), "{e}");
        let e = parse(
            "x.toml",
            &MINIMAL.replace("duration = 1.0", "duration = 1e9"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("duration: more than 5e6"), "{e}");
        let servo = format!("{MINIMAL}\n[plant]\nkind = \"servo\"\n");
        let e = parse("x.toml", &servo).unwrap_err();
        assert!(e.to_string().contains("controller.motion.kind"), "{e}");
    }

    #[test]
    fn scalar_or_vector_gains_are_accepted() {
        let text = format!(
            "{MINIMAL}\n[controller.force_law]\nkind = \"pi_decay\"\nk_p = 0.001\nk_i = [0.0, 0.01, 0.0]\n"
        );
        let s = parse("x.toml", &text).unwrap();
        let c = s
            .controller
            .force_law
            .config::<crate::blocks::force_law::PiDecayKind>()
            .unwrap();
        assert_eq!(c.k_p.vector(), [0.001; 3]);
        assert_eq!(c.k_i.vector(), [0.0, 0.01, 0.0]);
        assert_eq!(c.k_d.vector(), [0.0; 3]);
        assert_eq!(c.limit, None);
    }
}
