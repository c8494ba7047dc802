//! The streamed output of a run: rows go from the control loop into a fixed block of the
//! [`Recorder`], and each full block to a [`RowSink`] — for `mm-sim run`, the
//! [`StreamOutput`] that writes `trajectory.csv`, updates the summary online and keeps
//! decimated copies for the plots and for `replay.html` ([`super::replay`]). Memory is constant whatever the duration.
//!
//! The time spent in the sink is measured per block and left out of the loop's wall-clock
//! time (`realtime_factor` is the loop's, as for an in-memory run).

use super::csv::CsvWriter;
use super::replay::ReplayRecorder;
use super::summary::SummaryAccumulator;
use crate::trace::Trace;
pub use crate::trace::{Recorder, RowSink, BLOCK_ROWS};
use std::path::Path;

/// Largest number of rows kept for the plots (the CSV always has every row).
pub const PLOT_ROWS: usize = 20_000;

/// A trace of at most [`PLOT_ROWS`] rows that keeps every `stride`-th row, doubling the
/// stride when full (constant memory; the plots of long runs are decimated, the CSV is not).
#[derive(Debug, Clone)]
pub struct Decimated {
    trace: Trace,
    stride: usize,
    seen: usize,
}

impl Decimated {
    /// An empty decimated trace of `layout`'s shape.
    pub fn new(layout: &Trace) -> Self {
        Self {
            trace: layout.with_layout(PLOT_ROWS),
            stride: 1,
            seen: 0,
        }
    }

    /// Offers the next row.
    pub fn add(&mut self, row: &[f64]) {
        if self.seen.is_multiple_of(self.stride) {
            if self.trace.len() >= PLOT_ROWS {
                self.trace.keep_every_other_row();
                self.stride *= 2;
            }
            if self.seen.is_multiple_of(self.stride) {
                self.trace.push_values(row);
            }
        }
        self.seen += 1;
    }

    /// The kept rows.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }
}

/// The sink of `mm-sim run`: `trajectory.csv`, the online summary and the plot rows.
#[derive(Debug)]
pub struct StreamOutput {
    csv: Option<CsvWriter>,
    /// The summary so far.
    pub summary: SummaryAccumulator,
    /// The rows kept for the plots.
    pub plot: Decimated,
    /// The displayed frames of `replay.html` (none: no page).
    pub replay: Option<ReplayRecorder>,
    /// The writer of `recording.rrd` (feature `rerun`; none: no recording).
    #[cfg(feature = "rerun")]
    pub rrd: Option<super::rrd::RrdWriter>,
}

impl StreamOutput {
    /// Creates `dir/trajectory.csv` for rows of `layout`'s shape (`layout.dt` set).
    ///
    /// # Errors
    /// I/O errors naming the file.
    pub fn create(
        dir: &Path,
        layout: &Trace,
        command_label: &str,
        name: &str,
    ) -> Result<Self, String> {
        Ok(Self {
            csv: Some(CsvWriter::create(
                &dir.join("trajectory.csv"),
                layout,
                command_label,
            )?),
            summary: SummaryAccumulator::new(name, layout, layout.dt),
            plot: Decimated::new(layout),
            replay: None,
            #[cfg(feature = "rerun")]
            rrd: None,
        })
    }

    /// Flushes and syncs `trajectory.csv`.
    ///
    /// # Errors
    /// I/O errors naming the file.
    pub fn finish_csv(&mut self) -> Result<(), String> {
        match self.csv.take() {
            Some(w) => w.finish(),
            None => Ok(()),
        }
    }
}

impl RowSink for StreamOutput {
    fn rows(&mut self, block: &Trace) -> Result<(), String> {
        for k in 0..block.len() {
            let r = block.row(k);
            if let Some(w) = self.csv.as_mut() {
                w.write_row(r)?;
            }
            self.summary.add(r);
            self.plot.add(r);
            if let Some(rep) = self.replay.as_mut() {
                rep.add(r)?;
            }
        }
        #[cfg(feature = "rerun")]
        if let Some(rrd) = self.rrd.as_mut() {
            rrd.rows(block)?;
        }
        Ok(())
    }
}
