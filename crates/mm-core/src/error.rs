//! The error type shared by every block of the control loop.
//!
//! Every field is `Copy` (`&'static str` and numbers), so constructing or returning an
//! error never allocates: an error can be raised inside a real-time `update`. Numbers in
//! the messages are in short form ([`crate::fmt_num`]: `1e308`, not 309 digits).

/// Errors raised by the models, algorithms and controller blocks of `mm`.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MmError {
    /// A vector or matrix has the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument (e.g. `"q"`).
        what: &'static str,
        /// Expected length (or rows × cols flattened).
        expected: usize,
        /// Length that was passed.
        got: usize,
    },
    /// An input contains NaN or ±inf.
    #[error("{what}[{index}] is not finite")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Index of the first offending entry.
        index: usize,
    },
    /// A position target lies outside the reachable workspace.
    #[error("target unreachable: {} m outside the workspace", crate::fmt_num(*.distance))]
    Unreachable {
        /// Distance from the target to the workspace boundary, m (> 0).
        distance: f64,
    },
    /// The configuration is singular (or too close to it) for the requested operation.
    #[error("singular configuration in {what} (measure {measure:e})")]
    Singular {
        /// Which operation met the singularity.
        what: &'static str,
        /// The offending measure (smallest pivot, singular value or determinant).
        measure: f64,
    },
    /// A parameter is outside its valid range (negative gain, non-positive mass, …).
    #[error("invalid parameter {name} = {}: {reason}", crate::fmt_num(*.value))]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// The block cannot handle this kind of input (e.g. separate arm/base references
    /// given to a resolver that needs an end-effector reference).
    #[error("unsupported: {0}")]
    Unsupported(&'static str),
    /// An iterative solver did not converge or reported failure.
    #[error("solver failed: {0}")]
    Solver(&'static str),
    /// A block implemented outside Rust (e.g. a Python callback) failed; its caller holds
    /// the original error (e.g. the Python exception) and re-raises it.
    #[error("external block failed: {0}")]
    External(&'static str),
}

#[cfg(test)]
mod tests {
    use super::MmError;

    #[test]
    fn messages_print_huge_values_in_short_form() {
        let e = MmError::InvalidParameter {
            name: "mass",
            value: 1e308,
            reason: "must be at most 1e6",
        };
        assert_eq!(
            e.to_string(),
            "invalid parameter mass = 1e308: must be at most 1e6"
        );
        let e = MmError::Unreachable { distance: 0.5 };
        assert_eq!(
            e.to_string(),
            "target unreachable: 0.5 m outside the workspace"
        );
    }
}
