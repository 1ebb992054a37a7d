//! Errors of the MD engine. Every message names the parameter, the value and
//! the valid range (input errors), or what went wrong in the dynamics.

use thiserror::Error;

/// Errors raised by `granseg-md`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MdError {
    /// A parameter is outside its valid range.
    #[error("invalid {name} = {value}: must be {range}")]
    OutOfRange {
        /// Name of the parameter as the user writes it.
        name: String,
        /// The value received, formatted.
        value: String,
        /// The valid range.
        range: String,
    },
    /// The initialiser cannot place the particles without overlaps.
    #[error("cannot place {n} particles without overlap at packing fraction phi = {phi}: {reason}")]
    Packing {
        /// Number of particles requested.
        n: usize,
        /// Packing fraction requested.
        phi: f64,
        /// Why it failed and what to change.
        reason: String,
    },
    /// The event rate exploded (inelastic collapse or a bug): the run is stopped
    /// instead of hanging.
    #[error(
        "event-rate runaway at t = {time}: {rate:.3e} collisions per particle per unit time, \
         {factor:.1} times the Enskog estimate {reference:.3e} (limit numerics.max_rate_factor = {limit}); \
         inelastic collapse? raise numerics.t_c (TC model) or lower the inelasticity"
    )]
    Runaway {
        /// Simulated time at detection.
        time: f64,
        /// Measured collisions per particle per unit time.
        rate: f64,
        /// Enskog estimate at the current temperature.
        reference: f64,
        /// rate / reference.
        factor: f64,
        /// The configured limit.
        limit: f64,
    },
    /// The simulated time stopped advancing.
    #[error("simulated time stalled at t = {time} after {events} events without progress")]
    Stalled {
        /// Simulated time.
        time: f64,
        /// Events processed without advancing time.
        events: u64,
    },
    /// An invariant check failed (see `System::validate`).
    #[error("invariant violated: {0}")]
    Invariant(String),
    /// A checkpoint does not match the engine.
    #[error("bad checkpoint: {0}")]
    Checkpoint(String),
}

/// Result alias of the MD crate.
pub type Result<T> = std::result::Result<T, MdError>;

impl MdError {
    /// Build an [`MdError::OutOfRange`].
    pub fn out_of_range(name: &str, value: impl std::fmt::Display, range: &str) -> Self {
        MdError::OutOfRange {
            name: name.to_string(),
            value: value.to_string(),
            range: range.to_string(),
        }
    }
}

impl From<granseg_core::CoreError> for MdError {
    fn from(e: granseg_core::CoreError) -> Self {
        match e {
            granseg_core::CoreError::OutOfRange { name, value, range } => {
                MdError::OutOfRange { name, value, range }
            }
            other => MdError::Invariant(other.to_string()),
        }
    }
}

/// `value` finite and `> 0`, else an error naming `name`.
pub(crate) fn positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MdError::out_of_range(name, value, "finite and > 0"))
    }
}

/// `value` finite and `>= 0`, else an error naming `name`.
pub(crate) fn non_negative(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(MdError::out_of_range(name, value, "finite and >= 0"))
    }
}
