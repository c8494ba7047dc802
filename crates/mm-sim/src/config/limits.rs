//! The documented limits of scenario files (`docs/scenarios.md`, "Limits"): every quantity
//! that sets a loop count or an allocation is bounded and checked by `mm-sim check`, so a
//! scenario that checks finishes in time proportional to `duration / physics_dt`, at most
//! [`MAX_PHYSICS_STEPS`] physics steps.

use std::io::Read;
use std::path::Path;

/// Largest number of control steps, `duration / control_dt`.
pub const MAX_CONTROL_STEPS: f64 = 5e6;
/// Largest number of physics substeps per control period, `control_dt / physics_dt`
/// (also the largest number of sensor samples per control period).
pub const MAX_SUBSTEPS: f64 = 1e4;
/// Largest number of physics steps of a run, `duration / physics_dt`.
pub const MAX_PHYSICS_STEPS: f64 = 5e7;
/// Largest scenario file, bytes.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;
/// Largest CSV trajectory or URDF file, bytes.
pub const MAX_DATA_BYTES: u64 = 16 << 20;
/// Largest number of CSV waypoints.
pub const MAX_CSV_ROWS: usize = 1_000_000;
/// Bidirectional-text control characters (they can reverse how the text around them reads).
const BIDI_CONTROLS: [char; 12] = [
    '\u{061C}', '\u{200E}', '\u{200F}', '\u{202A}', '\u{202B}', '\u{202C}', '\u{202D}', '\u{202E}',
    '\u{2066}', '\u{2067}', '\u{2068}', '\u{2069}',
];

/// Whether `c` is a bidirectional-text control character.
pub fn is_bidi_control(c: char) -> bool {
    BIDI_CONTROLS.contains(&c)
}

/// Longest `description`, characters.
pub const MAX_DESCRIPTION_CHARS: usize = 1000;

/// Checks a description: at most [`MAX_DESCRIPTION_CHARS`] characters, no control or
/// bidirectional-text control characters.
///
/// # Errors
/// What is wrong, for the key `description`.
pub fn check_description(d: &str) -> Result<(), String> {
    let n = d.chars().count();
    if n > MAX_DESCRIPTION_CHARS {
        return Err(format!("{n} characters, more than {MAX_DESCRIPTION_CHARS}"));
    }
    if let Some(c) = d.chars().find(|c| is_bidi_control(*c) || c.is_control()) {
        return Err(format!(
            "holds the control character U+{:04X} (bidirectional or other control characters change how the text reads)",
            c as u32
        ));
    }
    Ok(())
}

/// Largest gravity magnitude of a plant, m/s².
pub const MAX_GRAVITY: f64 = 1e3;

/// Largest magnitude of any number in a scenario file (beyond it the algorithms
/// overflow: squares of 1e154 are infinite).
pub const MAX_MAGNITUDE: f64 = 1e12;

/// The dotted key (`a.b[2].c`) and value of the first number in `v` whose magnitude
/// exceeds [`MAX_MAGNITUDE`]; `prefix` is the key of `v`.
pub fn first_huge_number(v: &toml::Value, prefix: &mut String) -> Option<(String, f64)> {
    let n = prefix.len();
    let found = match v {
        toml::Value::Integer(i) => {
            ((*i as f64).abs() > MAX_MAGNITUDE).then(|| (prefix.clone(), *i as f64))
        }
        toml::Value::Float(x) => (x.abs() > MAX_MAGNITUDE).then(|| (prefix.clone(), *x)),
        toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| {
            prefix.truncate(n);
            prefix.push_str(&format!("[{i}]"));
            first_huge_number(x, prefix)
        }),
        toml::Value::Table(t) => t.iter().find_map(|(k, x)| {
            prefix.truncate(n);
            if n > 0 {
                prefix.push('.');
            }
            prefix.push_str(k);
            first_huge_number(x, prefix)
        }),
        _ => None,
    };
    prefix.truncate(n);
    found
}

/// Largest link length, offset or shoulder height of a model, m.
pub const MAX_LENGTH: f64 = 1e3;
/// Largest coordinate of a wall point, m.
pub const MAX_POSITION: f64 = 1e6;
/// Largest mass, kg.
pub const MAX_MASS: f64 = 1e6;
/// Largest moment of inertia, kg·m².
pub const MAX_INERTIA: f64 = 1e9;
/// Largest wall stiffness (N/m) or damping (N·s/m).
pub const MAX_STIFFNESS: f64 = 1e9;
/// Largest desired force, sensor bias, noise or drift, N.
pub const MAX_FORCE: f64 = 1e6;
/// Longest scenario name (output folder), characters.
pub const MAX_NAME_LEN: usize = 100;

/// Reads a regular file of at most `max_bytes` as UTF-8 text (devices, FIFOs and folders
/// are refused before anything is read).
///
/// # Errors
/// A one-line message: not a regular file, too large, unreadable, not UTF-8.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("not a regular file".to_string());
    }
    if meta.len() > max_bytes {
        return Err(format!(
            "{} bytes, more than the limit of {max_bytes} bytes",
            meta.len()
        ));
    }
    let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut buf = Vec::with_capacity(meta.len() as usize);
    // The size may change between the check and the read: never read past the limit.
    f.take(max_bytes + 1)
        .read_to_end(&mut buf)
        .map_err(|e| e.to_string())?;
    if buf.len() as u64 > max_bytes {
        return Err(format!("more than the limit of {max_bytes} bytes"));
    }
    String::from_utf8(buf).map_err(|_| "not UTF-8 text".to_string())
}

/// Checks a scenario name: 1 to [`MAX_NAME_LEN`] characters of `A-Z a-z 0-9 _ - .`, not
/// starting with `.` (it names the output folder).
///
/// # Errors
/// What is wrong, as a message.
pub fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty() || name.chars().count() > MAX_NAME_LEN {
        return Err(format!("must have 1 to {MAX_NAME_LEN} characters"));
    }
    if name.starts_with('.') {
        return Err("must not start with `.`".to_string());
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Err(format!(
            "{c:?} is not allowed (letters, digits, `_`, `-`, `.`)"
        ));
    }
    Ok(())
}
