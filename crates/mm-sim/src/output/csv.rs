//! `trajectory.csv`: one row per control step, columns as [`super::Trace::columns`].

use super::Trace;
use std::io::Write;
use std::path::Path;

/// Writes `trace` as CSV to `path`; `command_label` names the command columns
/// (`tau` for torques, `v_cmd` for velocity commands).
///
/// # Errors
/// I/O errors, as text naming the file.
pub fn write_csv(path: &Path, trace: &Trace, command_label: &str) -> Result<(), String> {
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let f = std::fs::File::create(path).map_err(err)?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "{}", trace.columns(command_label).join(",")).map_err(err)?;
    let mut line = String::with_capacity(trace.ncols() * 12);
    for k in 0..trace.len() {
        line.clear();
        for (i, x) in trace.row(k).iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(&format!("{x}"));
        }
        writeln!(w, "{line}").map_err(err)?;
    }
    w.flush().map_err(err)
}
