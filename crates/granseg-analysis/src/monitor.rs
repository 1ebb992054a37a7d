//! The transient monitor of a slab run, shared by DSMC and MD: one record per
//! monitor interval and the result of the steady-state test. Each engine fills
//! them (`granseg_dsmc::engine`, `granseg_md::System`); the test itself (mean
//! energy of the last three intervals against the three before, the Case II
//! wall-speed search finished) is in the engines, on these records.
//!
//! Reduced units: `m = sigma = 1`, `T- = 1`, times `sigma sqrt(m/T-)`.

use serde::{Deserialize, Serialize};

/// One record of the transient monitor (every monitor interval).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MonitorRecord {
    /// Time at the end of the interval (reduced units).
    pub time: f64,
    /// Mean energy per gas particle over the interval: DSMC `<|v|^2>/2`
    /// (kinetic, with the flow), MD `(d/2) sum_s n_s T_s / sum_s n_s` (thermal).
    pub energy: f64,
    /// Upper wall speed `U+` during the interval.
    pub wall_speed: f64,
    /// Case II: bulk viscous heating over bulk dissipation, `R = H/D_w`
    /// ([`crate::shear_control::BulkBalance::ratio`]); 0 if undefined or not Case II.
    pub heating_ratio: f64,
}

/// Result of the steady-state test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteadyState {
    /// Steady (or the maximum transient is exhausted).
    pub steady: bool,
    /// Relative change of the mean energy between the last two triples of monitor intervals.
    pub energy_change: f64,
    /// Case II: relative change of the wall speed over the last three intervals (0 otherwise).
    pub wall_speed_change: f64,
    /// Time elapsed in mean free times.
    pub time_mft: f64,
    /// Whether the maximum transient time was reached.
    pub timed_out: bool,
}
