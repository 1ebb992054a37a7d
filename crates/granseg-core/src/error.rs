//! Errors of the core crate. Every message names the parameter, the value
//! received and the valid range, so that a user can fix the input.

use thiserror::Error;

/// Errors raised while validating parameters or running numerical tools.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// A parameter is outside its valid range.
    #[error("invalid {name} = {value}: must be {range}")]
    OutOfRange {
        /// Name of the parameter as the user writes it (`alpha`, `mu`, ...).
        name: String,
        /// The value received, formatted.
        value: String,
        /// Human-readable description of the valid range.
        range: String,
    },
    /// A root finder could not bracket or converge on a root.
    #[error("root finding failed for {what}: {reason}")]
    RootNotFound {
        /// What was being solved for.
        what: String,
        /// Why it failed.
        reason: String,
    },
}

/// Result alias of the core crate.
pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    /// Build an [`CoreError::OutOfRange`] error.
    pub fn out_of_range(name: &str, value: impl std::fmt::Display, range: &str) -> Self {
        CoreError::OutOfRange {
            name: name.to_string(),
            value: value.to_string(),
            range: range.to_string(),
        }
    }
}

/// Check that `value` is finite and in the half-open interval `(0, 1]`
/// (coefficients of normal restitution).
pub fn check_restitution(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 && value <= 1.0 {
        Ok(value)
    } else {
        Err(CoreError::out_of_range(name, value, "in (0, 1]"))
    }
}

/// Check that `value` is finite and strictly positive.
pub fn check_positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::out_of_range(name, value, "finite and > 0"))
    }
}
