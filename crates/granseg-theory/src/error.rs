//! Errors of the theory crate.

use granseg_core::CoreError;
use thiserror::Error;

/// Errors raised by theory computations.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TheoryError {
    /// Invalid parameter or failed root search from the core crate.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A physical solution does not exist for the parameters given.
    #[error("no physical solution for {what}: {reason}")]
    NoSolution {
        /// What was being computed.
        what: String,
        /// Why no solution exists.
        reason: String,
    },
}

/// Result alias of the theory crate.
pub type Result<T> = std::result::Result<T, TheoryError>;
