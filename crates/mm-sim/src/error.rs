//! Errors of loading, validating and running a scenario: one line each, naming the file,
//! and the line:column or key where known.

use std::fmt;

/// A scenario error.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioError {
    /// The file could not be read.
    Io {
        /// File name.
        file: String,
        /// The OS error message.
        message: String,
    },
    /// TOML syntax or schema error (unknown key, wrong type, missing key).
    Parse {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A value is out of range or inconsistent with the model.
    Invalid {
        /// File name.
        file: String,
        /// Dotted key (e.g. `controller.force_law.k_i`).
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A block rejected its parameters when the scenario was built.
    Model {
        /// File name.
        file: String,
        /// The dotted key of the table whose block failed (e.g. `controller.motion`).
        key: String,
        /// The block's error.
        error: mm_core::MmError,
    },
    /// A built scenario failed while running: which stage of the control step failed at
    /// which simulated time.
    Run {
        /// File name.
        file: String,
        /// Simulated time of the failing step, s.
        t: f64,
        /// What failed.
        stage: RunStage,
        /// Its error ([`mm_core::MmError::External`] for a block written outside Rust, e.g.
        /// in Python, whose exception its caller holds).
        error: mm_core::MmError,
    },
    /// The run was stopped from outside (its cancel flag,
    /// [`crate::run::Simulation::set_cancel`]: e.g. Ctrl-C in Python) before it finished.
    Cancelled {
        /// File name.
        file: String,
        /// Simulated time of the first step not run, s.
        t: f64,
    },
}

/// The stage of a control step that failed ([`ScenarioError::Run`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RunStage {
    /// Sampling the end-effector (or base) reference.
    Reference,
    /// The force sensor.
    Sensor,
    /// The controller's update (resolver, observer, force law, composer, motion).
    Controller,
    /// Evaluating the state for the record (ρ of the configuration).
    State,
    /// The plant's step.
    Plant,
}

impl fmt::Display for RunStage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            RunStage::Reference => "reference",
            RunStage::Sensor => "sensor",
            RunStage::Controller => "controller",
            RunStage::State => "state",
            RunStage::Plant => "plant",
        })
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScenarioError::Io { file, message } => write!(f, "{file}: {message}"),
            ScenarioError::Parse {
                file,
                line,
                column,
                message,
            } => write!(f, "{file}:{line}:{column}: {message}"),
            ScenarioError::Invalid { file, key, message } => write!(f, "{file}: {key}: {message}"),
            ScenarioError::Model { file, key, error } => write!(f, "{file}: {key}: {error}"),
            ScenarioError::Run {
                file,
                t,
                stage,
                error,
            } => write!(f, "{file}: run at t = {t:.3} s: {stage}: {error}"),
            ScenarioError::Cancelled { file, t } => {
                write!(f, "{file}: run cancelled at t = {t:.3} s")
            }
        }
    }
}

impl std::error::Error for ScenarioError {}

/// 1-based (line, column) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Converts a TOML error into a one-line [`ScenarioError::Parse`].
///
/// For an unknown key inside a table the toml crate reports the table's span; the position
/// is then moved to the first line at or after it that defines that key.
pub fn from_toml(file: &str, text: &str, e: &toml::de::Error) -> ScenarioError {
    let mut offset = e.span().map_or(0, |s| s.start);
    if let Some(key) = unknown_key(e.message()) {
        if let Some(found) = find_key(text, offset, key) {
            offset = found;
        }
    } else if is_kind_error(e.message()) {
        // A block table's `kind` (the registry reports the table's span): its own line, if
        // the table is a `[header]` table (an inline table keeps the table's position).
        if let Some(found) = find_kind_in_table(text, offset) {
            offset = found;
        }
    }
    let (line, column) = line_column(text, offset);
    let mut message = e.message().trim().replace('\n', " ");
    if let Some(key) = dotted_key_at(text, offset) {
        if !message.contains(&format!("`{}`", key.rsplit('.').next().unwrap_or(&key))) {
            message.push_str(&format!(" (key `{key}`)"));
        }
    }
    ScenarioError::Parse {
        file: file.to_string(),
        line,
        column,
        message,
    }
}

/// The dotted key (`sensor.bias`) of the `key = value` line at byte `offset`: the line's key
/// under the nearest table header above it (`[sensor]`, `[[walls]]`).
fn dotted_key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?.trim_start();
    let (key, _) = line.split_once('=')?;
    let key = key.trim();
    if key.is_empty()
        || !key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
    {
        return None;
    }
    let above = &text[..start];
    let table = above
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| {
            let name = l.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            if l.starts_with("[[") {
                // An array of tables: its index is the count of its headers so far.
                let n = above.lines().filter(|x| x.trim() == l).count();
                format!("{name}[{}]", n.saturating_sub(1))
            } else {
                name
            }
        });
    Some(match table {
        Some(t) if !t.is_empty() => format!("{t}.{key}"),
        _ => key.to_string(),
    })
}

/// The key named by a serde "unknown field `key`" message.
fn unknown_key(message: &str) -> Option<&str> {
    let rest = message.split("unknown field `").nth(1)?;
    rest.split('`').next()
}

/// Whether `message` is the registry's error about a block table's `kind`.
fn is_kind_error(message: &str) -> bool {
    message.starts_with("unknown kind `") || message.starts_with("`kind` must be a string")
}

/// Byte offset of the `kind =` line of the `[header]` table at `from` (before the next
/// header line).
fn find_kind_in_table(text: &str, from: usize) -> Option<usize> {
    let from = from.min(text.len());
    let line_start = text[..from].rfind('\n').map_or(0, |i| i + 1);
    let mut lines = text[line_start..].split_inclusive('\n');
    let first = lines.next()?;
    if !first.trim_start().starts_with('[') {
        return None;
    }
    let mut pos = line_start + first.len();
    for line in lines {
        let trimmed = line.trim_start();
        let header = trimmed
            .trim_start_matches('[')
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '"' || c == '\'');
        if trimmed.starts_with('[') && header {
            return None;
        }
        if let Some(after) = trimmed.strip_prefix("kind") {
            if after.trim_start().starts_with('=') {
                return Some(pos + (line.len() - trimmed.len()));
            }
        }
        pos += line.len();
    }
    None
}

/// Byte offset of the first line at or after `from` that starts with `key =`.
fn find_key(text: &str, from: usize, key: &str) -> Option<usize> {
    let from = from.min(text.len());
    let line_start = text[..from].rfind('\n').map_or(0, |i| i + 1);
    let mut pos = line_start;
    for line in text[line_start..].split_inclusive('\n') {
        let trimmed = line.trim_start();
        if let Some(after) = trimmed.strip_prefix(key) {
            if after.trim_start().starts_with('=') {
                return Some(pos + (line.len() - trimmed.len()));
            }
        }
        pos += line.len();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kind_line_of_a_header_table_is_found_and_no_later_one() {
        let t = "[a]\nx = 1\nkind = \"k\"\n[b]\nkind = \"m\"\n";
        assert_eq!(find_kind_in_table(t, 0), Some(10));
        assert_eq!(
            find_kind_in_table(t, t.find("[b]").unwrap()),
            Some(t.rfind("kind").unwrap())
        );
        let no_kind = "[a]\nx = [\n[1.0, 2.0],\n]\n[b]\nkind = \"m\"\n";
        assert_eq!(find_kind_in_table(no_kind, 0), None);
        let inline = "inner = { kind = \"k\" }\n[b]\nkind = \"m\"\n";
        assert_eq!(find_kind_in_table(inline, 8), None);
    }

    #[test]
    fn line_column_counts_from_one() {
        let t = "a = 1\nbb = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, 6), (2, 1));
        assert_eq!(line_column(t, 8), (2, 3));
    }
}
