//! The DSMC engine seen by the shared driver ([`crate::run::Simulation`]).

use crate::run::Simulation;
use granseg_analysis::profile::{BlockProfile, ProfileSeries};
use granseg_dsmc::{Dsmc, DsmcState};

/// A DSMC run driven by [`crate::run::drive`].
pub struct DsmcSim {
    /// The engine.
    pub engine: Dsmc,
}

impl DsmcSim {
    /// Whether the engine has just closed a monitor interval (steadiness is
    /// tested only there, so that the test is a function of the state).
    fn at_monitor_boundary(&self) -> bool {
        self.engine
            .monitor_history()
            .last()
            .is_some_and(|r| r.time == self.engine.time())
    }
}

impl Simulation for DsmcSim {
    type State = DsmcState;

    fn engine(&self) -> &'static str {
        "dsmc"
    }
    fn state(&self) -> DsmcState {
        self.engine.state()
    }
    fn step(&mut self) {
        self.engine.step();
    }
    fn steps(&self) -> u64 {
        self.engine.step_count()
    }
    fn time_mft(&self) -> f64 {
        self.engine.time() / self.engine.derived().mean_free_time
    }
    fn collisions(&self) -> u64 {
        self.engine.totals().collisions
    }
    fn transient_done(&self) -> bool {
        self.at_monitor_boundary() && self.engine.steady_state().steady
    }
    fn transient_steps_estimate(&self) -> u64 {
        let t = self.engine.config().sampling.transient_min.unwrap_or(0.0);
        (t * self.engine.steps_per_mean_free_time() as f64) as u64
    }
    fn start_sampling(&mut self) -> serde_json::Value {
        let st = self.engine.steady_state();
        self.engine.start_sampling();
        let [lo, up] = self.engine.wall_speeds();
        serde_json::json!({
            "steady_state": st,
            "time_mean_free_times": self.time_mft(),
            "steps": self.engine.step_count(),
            "wall_speeds": { "lower": lo, "upper": up },
        })
    }
    fn steps_per_block(&self) -> u64 {
        self.engine.steps_per_block()
    }
    fn block_complete(&self) -> bool {
        self.engine.block_steps() >= self.engine.steps_per_block()
    }
    fn take_block(&mut self) -> BlockProfile {
        self.engine.take_block()
    }
    fn blocks_wanted(&self) -> usize {
        self.engine.config().sampling.blocks
    }
    fn empty_series(&self) -> ProfileSeries {
        self.engine.empty_series()
    }
}
