//! # mm-sim
//!
//! The closed-loop simulator of `mm`, the thesis' scenarios as TOML files and the `mm-sim`
//! CLI (`run`, `scenarios`, `check`, `models`, `inspect`, `bench`).
//!
//! Simulator building blocks:
//! * [`environment`]: compliant walls (soft contact, Eq. 3.12); [`sensor`]: a force sensor
//!   with noise, bias, bounded drift, sample rate and delay, seeded by [`rng`];
//! * [`trajectory`]: C² end-effector references (min-jerk paths, "DSL", flattened ellipse,
//!   sinusoid, circle, CSV waypoints);
//! * [`integrator`] and [`plant`]: the rigid-body plant of Eq. 5.1 (RK4 / semi-implicit
//!   Euler, physics substeps) and a kinematic servo plant;
//! * [`scenario`]: the TOML schema (`docs/scenarios.md`); [`run`]: the closed loop;
//!   [`output`]: trace, `trajectory.csv`, `summary.json`, SVG plots;
//! * [`controllers`]: ready-made thesis controllers for the planar, spatial and 9-DoF models;
//! * [`sweep`]: dotted-key overrides, parameter grids and the `sweep.csv` table of
//!   `mm-sim sweep`.

pub mod blocks;
pub mod controllers;
pub mod environment;
pub mod integrator;
pub mod output;
pub mod plant;
pub mod rng;
pub mod run;
pub mod scenario;
pub mod sensor;
pub mod sweep;
pub mod trajectory;

/// A number for an error message in short form: plain for `1e-4 ≤ |v| < 1e6` (and 0),
/// else scientific (`1e308`, `-5e-324`); NaN and ±inf as such.
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 || (v.is_finite() && (1e-4..1e6).contains(&v.abs())) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    //! Closeness assertions for scalars and vectors (nalgebra uses another `approx`).
    use mm_core::na::Vector3;

    /// Distance between two values of the same kind.
    pub trait Dist {
        /// Largest absolute difference.
        fn dist(&self, other: &Self) -> f64;
    }
    impl Dist for f64 {
        fn dist(&self, other: &Self) -> f64 {
            (self - other).abs()
        }
    }
    impl Dist for Vector3<f64> {
        fn dist(&self, other: &Self) -> f64 {
            (self - other).amax()
        }
    }

    /// Asserts `|a − b| ≤ tol` (max norm for vectors).
    macro_rules! assert_close {
        ($a:expr, $b:expr, epsilon = $tol:expr) => {{
            let (a, b) = ($a, $b);
            let d = $crate::test_util::Dist::dist(&a, &b);
            assert!(
                d <= $tol,
                "{:?} != {:?} (distance {d:e} > {:e})",
                a,
                b,
                $tol
            );
        }};
    }
    pub(crate) use assert_close;
}
