//! Errors of the analysis crate. Every message names the quantity, the value
//! received and what is needed, so that a user can act on it (more blocks, a
//! wider slab, a narrower boundary-layer margin, ...).

use thiserror::Error;

/// Errors raised while analysing sampled profiles.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    /// A field needed for a quantity was not sampled.
    #[error("field `{name}` is not in the sampled profiles (available: {available})")]
    MissingField {
        /// Name of the missing field (see [`crate::profile::field`]).
        name: String,
        /// Comma-separated names of the fields that are present.
        available: String,
    },
    /// Not enough samples (blocks, cells, points) for an error bar or a fit.
    #[error("{what}: got {got}, need at least {need}")]
    TooFew {
        /// What is being counted.
        what: String,
        /// How many there are.
        got: usize,
        /// How many are needed.
        need: usize,
    },
    /// Arrays that must have the same length do not.
    #[error("{what}: length {got}, expected {expected}")]
    LengthMismatch {
        /// Which array.
        what: String,
        /// Its length.
        got: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A value that enters a logarithm, a ratio or a weight is not usable.
    #[error("{what} = {value} in cell {cell} (y = {y}) of the {sample}: must be {range}")]
    BadValue {
        /// Which quantity.
        what: String,
        /// The value found.
        value: f64,
        /// Cell index.
        cell: usize,
        /// Cell centre.
        y: f64,
        /// Which sample: "mean of all blocks", "mean without block 3", ...
        sample: String,
        /// What it must be.
        range: String,
    },
    /// A parameter of the analysis is outside its valid range.
    #[error("invalid {name} = {value}: must be {range}")]
    OutOfRange {
        /// Name of the parameter.
        name: String,
        /// The value received, formatted.
        value: String,
        /// The valid range.
        range: String,
    },
    /// The normal equations of a fit are singular (for example all `x` equal).
    #[error("singular least-squares problem in {what}: {reason}")]
    SingularFit {
        /// Which fit.
        what: String,
        /// Why.
        reason: String,
    },
}

impl AnalysisError {
    /// Build an [`AnalysisError::OutOfRange`].
    pub fn out_of_range(name: &str, value: impl std::fmt::Display, range: &str) -> Self {
        AnalysisError::OutOfRange {
            name: name.to_string(),
            value: value.to_string(),
            range: range.to_string(),
        }
    }

    /// Build an [`AnalysisError::TooFew`].
    pub fn too_few(what: &str, got: usize, need: usize) -> Self {
        AnalysisError::TooFew {
            what: what.to_string(),
            got,
            need,
        }
    }
}

/// Result alias of the analysis crate.
pub type Result<T> = std::result::Result<T, AnalysisError>;
