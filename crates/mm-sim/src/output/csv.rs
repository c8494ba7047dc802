//! `trajectory.csv`: one row per control step, columns as [`super::Trace::columns`].
//!
//! [`CsvWriter`] writes row by row (the streamed output of a run); [`write_csv`] writes a
//! whole in-memory trace through the same writer, so both give the same bytes.

use super::Trace;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

/// A `trajectory.csv` being written row by row (buffered; no allocation per row once the
/// line buffer has grown to a row's length).
#[derive(Debug)]
pub struct CsvWriter {
    path: String,
    w: std::io::BufWriter<std::fs::File>,
    line: String,
}

impl CsvWriter {
    /// Creates `path` (which must not exist: the result folders are fresh) and writes the
    /// header of `layout`'s columns; `command_label` names the command columns.
    ///
    /// # Errors
    /// I/O errors, as text naming the file.
    pub fn create(path: &Path, layout: &Trace, command_label: &str) -> Result<Self, String> {
        let name = path.display().to_string();
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| format!("{name}: {e}"))?;
        let mut w = Self {
            path: name,
            w: std::io::BufWriter::with_capacity(1 << 16, f),
            line: String::with_capacity(layout.ncols() * 24),
        };
        let header = layout.columns(command_label).join(",");
        writeln!(w.w, "{header}").map_err(|e| w.err(e))?;
        Ok(w)
    }

    fn err(&self, e: std::io::Error) -> String {
        format!("{}: {e}", self.path)
    }

    /// Writes one row.
    ///
    /// # Errors
    /// I/O errors, naming the file.
    pub fn write_row(&mut self, row: &[f64]) -> Result<(), String> {
        self.line.clear();
        for (i, x) in row.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            // Writing into a String cannot fail.
            let _ = write!(self.line, "{x}");
        }
        self.line.push('\n');
        let r = self.w.write_all(self.line.as_bytes());
        r.map_err(|e| self.err(e))
    }

    /// Flushes and syncs the file.
    ///
    /// # Errors
    /// I/O errors, naming the file.
    pub fn finish(mut self) -> Result<(), String> {
        self.w.flush().map_err(|e| format!("{}: {e}", self.path))?;
        let r = self.w.get_ref().sync_all();
        r.map_err(|e| format!("{}: {e}", self.path))
    }
}

/// Writes `trace` as CSV to `path` (a new file); `command_label` names the command columns
/// (`tau` for torques, `v_cmd` for velocity commands).
///
/// # Errors
/// I/O errors, as text naming the file.
pub fn write_csv(path: &Path, trace: &Trace, command_label: &str) -> Result<(), String> {
    let mut w = CsvWriter::create(path, trace, command_label)?;
    for k in 0..trace.len() {
        w.write_row(trace.row(k))?;
    }
    w.finish()
}
