//! [`ModelError`]: a name lookup or a model-level construction that failed.
//!
//! Construction time only: the error carries the names involved (it allocates). The
//! real-time algorithms keep returning the `Copy` error [`mm_core::MmError`]; a
//! `ModelError` converts into it (losing the names) where a caller's `?` needs that.

use mm_core::MmError;

/// A model lookup or a construction step that failed, naming what was asked for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// No link (frame) of that name.
    #[error("{file}: no link `{name}` in model `{model}`{}", hint(candidates))]
    UnknownFrame {
        /// The robot name of the model.
        model: String,
        /// The model's source ([`crate::tree::Model::source`], the URDF file).
        file: String,
        /// The name that was asked for.
        name: String,
        /// Link names that are close to `name` (edit distance or substring), closest first.
        candidates: Vec<String>,
    },
    /// No movable joint of that name (fixed joints are merged away and have no id).
    #[error(
        "{file}: no movable joint `{name}` in model `{model}`{}",
        hint(candidates)
    )]
    UnknownJoint {
        /// The robot name of the model.
        model: String,
        /// The model's source ([`crate::tree::Model::source`], the URDF file).
        file: String,
        /// The name that was asked for.
        name: String,
        /// Movable joint names that are close to `name`, closest first.
        candidates: Vec<String>,
    },
    /// The arm frame of a [`crate::MobileTree`] moves with a joint that is not a base
    /// coordinate.
    #[error(
        "{file}: arm frame `{mount}` moves with joint `{joint}`, which is not a base coordinate"
    )]
    MountMovesWithArm {
        /// The model's source ([`crate::tree::Model::source`], the URDF file).
        file: String,
        /// The arm-frame (mount) link.
        mount: String,
        /// The first non-base joint between the mount and the root.
        joint: String,
    },
    /// A construction step rejected its input for another reason (sizes, indices, frames).
    #[error(transparent)]
    Invalid(#[from] MmError),
}

fn hint(candidates: &[String]) -> String {
    if candidates.is_empty() {
        String::new()
    } else {
        let list: Vec<String> = candidates.iter().map(|c| format!("`{c}`")).collect();
        format!(" (did you mean {}?)", list.join(", "))
    }
}

impl From<ModelError> for MmError {
    /// The `Copy` form of the error, without the names (for callers whose error type is
    /// [`MmError`]).
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::UnknownFrame { .. } => MmError::InvalidParameter {
                name: "frame",
                value: f64::NAN,
                reason: "no link of that name in the model",
            },
            ModelError::UnknownJoint { .. } => MmError::InvalidParameter {
                name: "joint",
                value: f64::NAN,
                reason: "no movable joint of that name in the model",
            },
            ModelError::MountMovesWithArm { .. } => MmError::InvalidParameter {
                name: "mount",
                value: f64::NAN,
                reason: "the arm frame must move only with the base joints",
            },
            ModelError::Invalid(e) => e,
        }
    }
}

/// Up to five of `names` close to `wanted`: case-insensitive edit distance at most
/// `max(2, len / 3)`, or one name containing the other; closest first.
pub(crate) fn close_names<'a>(wanted: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let w = wanted.to_lowercase();
    let limit = (w.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, &str)> = names
        .filter_map(|n| {
            let l = n.to_lowercase();
            let d = edit_distance(&w, &l);
            let contains = !w.is_empty() && (l.contains(&w) || w.contains(&l));
            (d <= limit || contains).then_some((d, n))
        })
        .collect();
    scored.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(b.1)));
    scored.dedup_by(|a, b| a.1 == b.1);
    scored
        .into_iter()
        .take(5)
        .map(|(_, n)| n.to_string())
        .collect()
}

/// Levenshtein distance over chars (insertions, deletions, substitutions).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = if ca == *cb {
                diag
            } else {
                1 + diag.min(up).min(row[j])
            };
            diag = up;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_matches_hand_computed_values() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("tool0", "tool0"), 0);
        assert_eq!(edit_distance("tool", "tool0"), 1);
    }

    #[test]
    fn close_names_are_sorted_by_distance_and_exclude_far_names() {
        let names = [
            "tool0",
            "wrist_1_link",
            "wrist_2_link",
            "base_link",
            "Tool1",
        ];
        let c = close_names("tool", names.iter().copied());
        assert_eq!(c, ["Tool1", "tool0"]);
        let c = close_names("wrist_3_link", names.iter().copied());
        assert_eq!(c, ["wrist_1_link", "wrist_2_link"]);
        assert!(close_names("gripper", names.iter().copied()).is_empty());
    }

    #[test]
    fn conversion_to_mm_error_keeps_the_kind() {
        let e = ModelError::UnknownJoint {
            model: "m".into(),
            file: "m.urdf".into(),
            name: "j".into(),
            candidates: vec![],
        };
        assert!(matches!(
            MmError::from(e),
            MmError::InvalidParameter { name: "joint", .. }
        ));
        let inner = MmError::Unsupported("x");
        assert_eq!(MmError::from(ModelError::from(inner)), inner);
    }
}
