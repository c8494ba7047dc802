//! Result folders that are never mixed or lost: a run writes into a fresh hidden staging
//! folder `OUT/.NAME.tmp-PID` and renames it to `OUT/NAME` when complete.
//!
//! * A crash or `SIGKILL` at any point leaves `OUT/NAME` as it was (the previous complete
//!   result) or, between the two renames of the replacement, absent — never a mix. Left-over
//!   staging folders are hidden and removed by the next run of the same name.
//! * Concurrent runs into the same `OUT/NAME` are serialised by an advisory lock on
//!   `OUT/.NAME.lock` (released by the OS when a process dies): the second run fails at once
//!   with an error naming the folder.
//! * Symbolic links are never followed: an `OUT/NAME` or lock file that is a symbolic link is
//!   an error, and files are created only inside the fresh staging folder.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

/// A result folder being written.
#[derive(Debug)]
pub struct ResultDir {
    staging: PathBuf,
    target: PathBuf,
    /// Holds the advisory lock while the folder is written.
    _lock: File,
}

fn is_symlink(p: &Path) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink())
}

/// Checks that `out` exists (or can be created) and that files can be created in it.
///
/// # Errors
/// A message naming `out`.
pub fn check_writable(out: &Path) -> Result<(), String> {
    let e = |m: String| format!("{}: {m}", out.display());
    if is_symlink(out) && !out.is_dir() {
        return Err(e("a symbolic link that is not a folder".into()));
    }
    std::fs::create_dir_all(out).map_err(|x| e(x.to_string()))?;
    let probe = out.join(format!(".mm-write-probe-{}", std::process::id()));
    OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|x| e(format!("not writable ({x})")))?;
    std::fs::remove_file(&probe).map_err(|x| e(x.to_string()))
}

impl ResultDir {
    /// Starts writing `out/name`: takes the lock, removes left-overs of killed runs, creates
    /// the staging folder.
    ///
    /// # Errors
    /// A message naming the folder: not writable, locked by another run, a symbolic link.
    pub fn begin(out: &Path, name: &str) -> Result<Self, String> {
        let target = out.join(name);
        let e = |m: String| format!("{}: {m}", target.display());
        std::fs::create_dir_all(out).map_err(|x| format!("{}: {x}", out.display()))?;
        if is_symlink(&target) {
            return Err(e("is a symbolic link; it is not replaced".into()));
        }
        let lock_path = out.join(format!(".{name}.lock"));
        if is_symlink(&lock_path) {
            return Err(e(format!("{} is a symbolic link", lock_path.display())));
        }
        let lock = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(|x| e(format!("cannot open the lock {}: {x}", lock_path.display())))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(e(
                    "another run is writing this result folder (same --out and name); wait for it or use another --out".into(),
                ))
            }
            Err(std::fs::TryLockError::Error(x)) => return Err(e(format!("lock: {x}"))),
        }
        // Left-overs of runs that were killed (we hold the lock: nobody else writes them).
        let prefixes = [format!(".{name}.tmp-"), format!(".{name}.old-")];
        if let Ok(rd) = std::fs::read_dir(out) {
            for entry in rd.flatten() {
                let n = entry.file_name().to_string_lossy().into_owned();
                if prefixes.iter().any(|p| n.starts_with(p.as_str()))
                    && entry.file_type().is_ok_and(|t| t.is_dir())
                {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
        }
        let staging = out.join(format!(".{name}.tmp-{}", std::process::id()));
        std::fs::create_dir(&staging).map_err(|x| e(format!("staging folder: {x}")))?;
        Ok(Self {
            staging,
            target,
            _lock: lock,
        })
    }

    /// The staging folder to write into.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the complete staging folder into place (replacing a previous result).
    ///
    /// # Errors
    /// A message naming the folder.
    pub fn commit(self) -> Result<PathBuf, String> {
        let e = |m: String| format!("{}: {m}", self.target.display());
        let old = self.staging.with_file_name(
            self.staging
                .file_name()
                .map(|n| n.to_string_lossy().replace(".tmp-", ".old-"))
                .unwrap_or_default(),
        );
        let had_old = match std::fs::symlink_metadata(&self.target) {
            Ok(m) if m.file_type().is_symlink() => {
                return Err(e("is a symbolic link; it is not replaced".into()))
            }
            Ok(m) if m.is_dir() => {
                std::fs::rename(&self.target, &old).map_err(|x| e(x.to_string()))?;
                true
            }
            Ok(_) => return Err(e("exists and is not a folder".into())),
            Err(_) => false,
        };
        std::fs::rename(&self.staging, &self.target).map_err(|x| e(x.to_string()))?;
        if had_old {
            let _ = std::fs::remove_dir_all(&old);
        }
        Ok(self.target.clone())
    }
}

impl Drop for ResultDir {
    fn drop(&mut self) {
        // Not committed (an error while writing): leave no staging folder behind.
        if self.staging.exists() {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}
