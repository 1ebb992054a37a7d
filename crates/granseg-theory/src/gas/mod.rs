//! The monocomponent granular gas: units, cooling rate and cumulant, transport coefficients.

pub mod cooling;
pub mod units;
