//! # granseg-dsmc
//!
//! Direct simulation Monte Carlo (Bird 1994) of the inelastic Boltzmann
//! equation for smooth hard spheres (`d = 3`) or disks (`d = 2`) in a slab
//! between walls at `y = -h/2` and `y = +h/2`, uniform (periodic) in x and z,
//! with impurity test particles of several species (tracer limit: the gas does
//! not feel them, they never meet each other).
//!
//! * Collisions: majorant no-time-counter scheme with repeated collisions per
//!   step, acceptance `|g|/g_max` and contact direction drawn with density
//!   `|s.g|`; gas-gas and impurity-gas candidates interleaved in time so that
//!   impurities see an unbiased gas ([`collide`]; `docs/derivations/dsmc_collisions.md`).
//! * Walls: thermal (diffuse, flux-weighted normal velocity, Maxwellian
//!   tangential velocity shifted by the wall speed) or specular.
//! * Drives ([`config::DriveKind`]): none/elastic (Fourier, Couette), Case I
//!   (white-noise thermostat balancing the measured cooling cell by cell),
//!   Case II (wall speeds found by feedback so that viscous heating balances
//!   cooling in the bulk; `docs/derivations/dsmc_drives.md`).
//! * Sampling: per-cell block averages of the fields of
//!   [`granseg_analysis::profile::field`] (plus [`sums::extra_field`]).
//! * Reproducibility: random streams `granseg_core::rng::stream(seed, step, cell, purpose)`;
//!   bit-identical results for any thread count; checkpoints via [`DsmcState`].
//!
//! Reduced units: `m = sigma = 1`, `T- = 1`, `k_B = 1`.
#![warn(missing_docs)]
// Index loops over velocity components and cells read like the formulas.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod collide;
pub mod config;
pub mod engine;
pub mod enskog;
pub mod error;
pub mod marginal;
mod particles;
pub mod schedule;
pub mod shear_control;
pub mod sums;
pub mod units;

pub use config::DsmcConfig;
pub use engine::{DsmcState, Engine, MonitorRecord, SteadyState, Totals};
pub use error::{DsmcError, Result};

use granseg_analysis::profile::{BlockProfile, ProfileSeries};

/// A DSMC run of either dimension (the config's `system.d` chooses).
#[derive(Debug, Clone)]
pub enum Dsmc {
    /// Hard disks.
    Disks(Engine<2>),
    /// Hard spheres.
    Spheres(Engine<3>),
}

macro_rules! both {
    ($self:ident, $e:ident => $body:expr) => {
        match $self {
            Dsmc::Disks($e) => $body,
            Dsmc::Spheres($e) => $body,
        }
    };
}

impl Dsmc {
    /// A new run (validates the config).
    pub fn new(config: &DsmcConfig, seed: u64) -> Result<Self> {
        match config.system.d {
            2 => Ok(Dsmc::Disks(Engine::new(config, seed)?)),
            _ => Ok(Dsmc::Spheres(Engine::new(config, seed)?)),
        }
    }
    /// Restore a checkpoint.
    pub fn from_state(state: DsmcState) -> Result<Self> {
        match state.config.system.d {
            2 => Ok(Dsmc::Disks(Engine::from_state(state)?)),
            _ => Ok(Dsmc::Spheres(Engine::from_state(state)?)),
        }
    }
    /// The state for a checkpoint.
    pub fn state(&self) -> DsmcState {
        both!(self, e => e.state())
    }
    /// The configuration.
    pub fn config(&self) -> &DsmcConfig {
        both!(self, e => e.config())
    }
    /// Derived quantities.
    pub fn derived(&self) -> &config::Derived {
        both!(self, e => e.derived())
    }
    /// One step.
    pub fn step(&mut self) {
        both!(self, e => e.step())
    }
    /// `n` steps.
    pub fn advance(&mut self, n: u64) {
        both!(self, e => e.advance(n))
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        both!(self, e => e.step_count())
    }
    /// Simulated time.
    pub fn time(&self) -> f64 {
        both!(self, e => e.time())
    }
    /// Steps per mean free time.
    pub fn steps_per_mean_free_time(&self) -> u64 {
        both!(self, e => e.steps_per_mean_free_time())
    }
    /// Counters.
    pub fn totals(&self) -> Totals {
        both!(self, e => e.totals())
    }
    /// Busy and wall time of the parallel block passes.
    pub fn pass_stats(&self) -> schedule::PassStats {
        both!(self, e => e.pass_stats())
    }
    /// Wall speeds `[U-, U+]`.
    pub fn wall_speeds(&self) -> [f64; 2] {
        both!(self, e => e.wall_speeds())
    }
    /// Monitor history.
    pub fn monitor_history(&self) -> &[MonitorRecord] {
        both!(self, e => e.monitor_history())
    }
    /// Steady-state test.
    pub fn steady_state(&self) -> SteadyState {
        both!(self, e => e.steady_state())
    }
    /// Advance until steady.
    pub fn equilibrate(&mut self) -> SteadyState {
        both!(self, e => e.equilibrate())
    }
    /// Start sampling (freezes Case II wall speeds).
    pub fn start_sampling(&mut self) {
        both!(self, e => e.start_sampling())
    }
    /// Stop sampling.
    pub fn stop_sampling(&mut self) {
        both!(self, e => e.stop_sampling())
    }
    /// Whether sampling is on.
    pub fn is_sampling(&self) -> bool {
        both!(self, e => e.is_sampling())
    }
    /// Steps in the current block.
    pub fn block_steps(&self) -> u64 {
        both!(self, e => e.block_steps())
    }
    /// Steps per block.
    pub fn steps_per_block(&self) -> u64 {
        both!(self, e => e.steps_per_block())
    }
    /// Close the current block.
    pub fn take_block(&mut self) -> BlockProfile {
        both!(self, e => e.take_block())
    }
    /// Run one full block and return it.
    pub fn sample_block(&mut self) -> BlockProfile {
        both!(self, e => e.sample_block())
    }
    /// Empty series with the cell centres.
    pub fn empty_series(&self) -> ProfileSeries {
        both!(self, e => e.empty_series())
    }
    /// Equilibrate and sample all blocks.
    pub fn run(&mut self) -> ProfileSeries {
        both!(self, e => e.run())
    }
    /// Bytes per particle.
    pub fn bytes_per_particle(&self) -> f64 {
        both!(self, e => e.bytes_per_particle())
    }
}
