//! The value types of scenario files that the core tables and the blocks share: the initial
//! state, the end-effector reference (`[trajectory]`), per-axis values, the fixed-length
//! arrays ([`exact`]) and the documented limits ([`limits`]). They sit below the registry and
//! the blocks, which read them, and the [`Scenario`](crate::scenario::Scenario) that holds
//! them.

pub mod exact;
pub mod extensions;
pub mod limits;

use serde::Deserialize;
use std::path::PathBuf;

/// Initial joint state.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Configuration q (len nq; rad, m).
    pub q: Vec<f64>,
    /// Velocity (len nv); default zeros.
    #[serde(default)]
    pub v: Option<Vec<f64>>,
}

/// The end-effector reference, in W.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum TrajectoryConfig {
    /// Straight lines through `points`, stopping at each (minimum-jerk timing).
    Polyline {
        /// Waypoints, m.
        points: Vec<[f64; 3]>,
        /// Nominal speed, m/s.
        speed: f64,
    },
    /// Waypoints from a CSV file (`x,y,z` or `t,x,y,z`), path relative to the scenario file.
    Csv {
        /// CSV file.
        file: PathBuf,
        /// Nominal speed, m/s, when the file has no `t` column (default 0.5).
        #[serde(default = "default_speed")]
        speed: f64,
    },
    /// The letters "DSL" (Fig. 5.10).
    Dsl {
        /// Lower-left corner of the "D", m.
        origin: [f64; 3],
        /// Letter height, m (default 2).
        #[serde(default = "default_height")]
        height: f64,
        /// Nominal speed, m/s (default 0.5).
        #[serde(default = "default_speed")]
        speed: f64,
        /// Writing direction (default x).
        #[serde(default = "ex")]
        right: [f64; 3],
        /// Up direction (default y).
        #[serde(default = "ey")]
        up: [f64; 3],
    },
    /// A circle.
    Circle {
        /// Centre, m.
        center: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Period of one turn, s.
        period: f64,
        /// Smooth-start duration, s (default 2).
        #[serde(default = "default_ramp")]
        ramp: f64,
        /// Start phase, rad (default −π/2: the bottom).
        #[serde(default = "default_phase")]
        phase: f64,
        /// First in-plane axis (default x).
        #[serde(default = "ex")]
        e1: [f64; 3],
        /// Second in-plane axis (default y).
        #[serde(default = "ey")]
        e2: [f64; 3],
    },
    /// The ellipse with two flattened sides (Fig. 5.11).
    FlattenedEllipse {
        /// Centre, m.
        center: [f64; 3],
        /// Semi-axis along e1, m.
        a: f64,
        /// Semi-axis along e2, m (flattened sides at ±b).
        b: f64,
        /// Flatness k (default 3).
        #[serde(default = "default_flatness")]
        flatness: f64,
        /// Period of one turn, s.
        period: f64,
        /// Smooth-start duration, s (default 2).
        #[serde(default = "default_ramp")]
        ramp: f64,
        /// Start phase, rad (default −π/2: the middle of the lower side).
        #[serde(default = "default_phase")]
        phase: f64,
        /// First in-plane axis (default x).
        #[serde(default = "ex")]
        e1: [f64; 3],
        /// Second in-plane axis (default y).
        #[serde(default = "ey")]
        e2: [f64; 3],
    },
    /// A sine wave `origin + d λ φ/2π + A sin φ`.
    Sinusoid {
        /// Start point, m.
        origin: [f64; 3],
        /// Advance per period (wavelength vector), m.
        wavelength: [f64; 3],
        /// Amplitude vector, m.
        amplitude: [f64; 3],
        /// Period, s.
        period: f64,
        /// Smooth-start duration, s (default 2).
        #[serde(default = "default_ramp")]
        ramp: f64,
    },
}

fn default_speed() -> f64 {
    0.5
}
fn default_height() -> f64 {
    2.0
}
fn default_ramp() -> f64 {
    2.0
}
fn default_phase() -> f64 {
    -std::f64::consts::FRAC_PI_2
}
fn default_flatness() -> f64 {
    3.0
}
fn ex() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn ey() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

/// A scalar (all axes) or a per-axis 3-vector.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Axes {
    /// The same value on x, y, z.
    All(f64),
    /// Per axis.
    Each([f64; 3]),
}

impl Axes {
    /// As a 3-vector.
    pub fn vector(self) -> [f64; 3] {
        match self {
            Axes::All(v) => [v; 3],
            Axes::Each(v) => v,
        }
    }
}
