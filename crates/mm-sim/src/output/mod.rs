//! What a run produces: the trace of every control step ([`Trace`]), its summary
//! ([`summary::Summary`], `summary.json`), `trajectory.csv` ([`csv`]) and SVG plots
//! ([`plots`]) in `OUT/NAME/`, and `replay.html` ([`replay`]) drawn from the poses of
//! [`frames`]; with the cargo feature `rerun`, optionally `recording.rrd`
//! (`rrd`).
#![allow(non_snake_case)]

pub mod csv;
pub mod frames;
pub mod plots;
pub mod replay;
pub mod result_dir;
#[cfg(feature = "rerun")]
pub mod rrd;
pub mod stream;
pub mod summary;
#[cfg(feature = "rerun")]
pub mod urdf_visuals;

mod run_dir;

pub use crate::trace::{Row, Trace};
pub use run_dir::{
    run_to_dir, run_to_dir_cancellable, run_to_dir_with, OutputOptions, RERUN_FEATURE_MISSING,
};
