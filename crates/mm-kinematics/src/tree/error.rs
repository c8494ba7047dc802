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

#[cfg(test)]
mod tests {
    use super::*;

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
