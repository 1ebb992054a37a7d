//! The DSMC engines seen by the shared driver ([`crate::run::Simulation`]): one
//! adapter, [`Sim`], over the small interface [`DsmcEngine`] that the Boltzmann
//! engine ([`Dsmc`], driven as [`DsmcSim`]) and the Enskog engine ([`EnskogRun`],
//! driven as [`EnskogSim`]) both provide. The loop is the same for both: the
//! transient runs until the monitor energy is steady (tested only at the end of a
//! monitor interval, so that the test is a function of the state), then the
//! sampling blocks.

use crate::run::Simulation;
use granseg_analysis::profile::{BlockProfile, ProfileSeries};
use granseg_dsmc::config::Derived;
use granseg_dsmc::enskog::{EnskogRun, EnskogState};
use granseg_dsmc::{Dsmc, DsmcConfig, DsmcState, MonitorRecord, SteadyState};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// What the driver needs of a DSMC engine (implemented by [`Dsmc`] and
/// [`EnskogRun`], each forwarding to its own methods).
pub trait DsmcEngine {
    /// Checkpoint state.
    type State: Serialize + DeserializeOwned;
    /// Engine name recorded in checkpoints.
    const NAME: &'static str;
    /// The state for a checkpoint.
    fn state(&self) -> Self::State;
    /// One time step.
    fn step_once(&mut self);
    /// Steps done.
    fn step_count(&self) -> u64;
    /// Simulated time (reduced units).
    fn time(&self) -> f64;
    /// Derived quantities (mean free time, dt, ...).
    fn derived(&self) -> &Derived;
    /// The configuration.
    fn config(&self) -> &DsmcConfig;
    /// Gas-gas collisions so far.
    fn collisions(&self) -> u64;
    /// The monitor records (one per monitor interval).
    fn monitor_history(&self) -> &[MonitorRecord];
    /// The steady-state test on the monitor history.
    fn steady_state(&self) -> SteadyState;
    /// Time steps per mean free time (for the transient's step estimate).
    fn steps_per_mean_free_time(&self) -> f64;
    /// Start the sampling blocks.
    fn start_sampling(&mut self);
    /// Wall speeds `[U-, U+]` in `sqrt(T-/m)` units.
    fn wall_speeds(&self) -> [f64; 2];
    /// Steps of one sampling block.
    fn steps_per_block(&self) -> u64;
    /// Steps done in the current block.
    fn block_steps(&self) -> u64;
    /// The finished block's profile.
    fn take_block(&mut self) -> BlockProfile;
    /// An empty profile series with this run's cells and species.
    fn empty_series(&self) -> ProfileSeries;
}

/// The [`DsmcEngine`] methods that both engines have under the same name: forwarded to
/// the inherent method of `$engine`.
macro_rules! forward_engine_methods {
    ($engine:ty) => {
        fn step_count(&self) -> u64 {
            <$engine>::step_count(self)
        }
        fn time(&self) -> f64 {
            <$engine>::time(self)
        }
        fn derived(&self) -> &Derived {
            <$engine>::derived(self)
        }
        fn config(&self) -> &DsmcConfig {
            <$engine>::config(self)
        }
        fn collisions(&self) -> u64 {
            self.totals().collisions
        }
        fn monitor_history(&self) -> &[MonitorRecord] {
            <$engine>::monitor_history(self)
        }
        fn steady_state(&self) -> SteadyState {
            <$engine>::steady_state(self)
        }
        fn start_sampling(&mut self) {
            <$engine>::start_sampling(self)
        }
        fn steps_per_block(&self) -> u64 {
            <$engine>::steps_per_block(self)
        }
        fn block_steps(&self) -> u64 {
            <$engine>::block_steps(self)
        }
        fn take_block(&mut self) -> BlockProfile {
            <$engine>::take_block(self)
        }
        fn empty_series(&self) -> ProfileSeries {
            <$engine>::empty_series(self)
        }
    };
}

impl DsmcEngine for Dsmc {
    type State = DsmcState;
    const NAME: &'static str = "dsmc";
    forward_engine_methods!(Dsmc);
    fn state(&self) -> DsmcState {
        Dsmc::state(self)
    }
    fn step_once(&mut self) {
        self.step();
    }
    fn steps_per_mean_free_time(&self) -> f64 {
        Dsmc::steps_per_mean_free_time(self) as f64
    }
    fn wall_speeds(&self) -> [f64; 2] {
        Dsmc::wall_speeds(self)
    }
}

impl DsmcEngine for EnskogRun {
    type State = EnskogState;
    const NAME: &'static str = ENSKOG_ENGINE;
    forward_engine_methods!(EnskogRun);
    fn state(&self) -> EnskogState {
        EnskogRun::state(self)
    }
    fn step_once(&mut self) {
        self.advance(1);
    }
    fn steps_per_mean_free_time(&self) -> f64 {
        let dv = EnskogRun::derived(self);
        dv.mean_free_time / dv.dt
    }
    fn wall_speeds(&self) -> [f64; 2] {
        enskog_wall_speeds(EnskogRun::config(self))
    }
}

/// A DSMC run driven by [`crate::run::drive`].
pub struct Sim<E> {
    /// The engine.
    pub engine: E,
}

/// A Boltzmann DSMC run ([`Dsmc`]), checkpoints of engine `dsmc`.
pub type DsmcSim = Sim<Dsmc>;

/// An Enskog DSMC run ([`EnskogRun`]), checkpoints of engine [`ENSKOG_ENGINE`].
pub type EnskogSim = Sim<EnskogRun>;

/// Engine name recorded in the checkpoints of Enskog runs.
pub const ENSKOG_ENGINE: &str = "dsmc-enskog";

/// Wall speeds of an Enskog run: those of the config (no Case II feedback).
pub fn enskog_wall_speeds(cfg: &DsmcConfig) -> [f64; 2] {
    [
        cfg.walls.lower.velocity.unwrap_or(0.0),
        cfg.walls.upper.velocity.unwrap_or(0.0),
    ]
}

impl<E: DsmcEngine> Sim<E> {
    /// Whether the engine has just closed a monitor interval (steadiness is
    /// tested only there, so that the test is a function of the state).
    fn at_monitor_boundary(&self) -> bool {
        self.engine
            .monitor_history()
            .last()
            .is_some_and(|r| r.time == self.engine.time())
    }
}

impl<E: DsmcEngine> Simulation for Sim<E> {
    type State = E::State;

    fn engine(&self) -> &'static str {
        E::NAME
    }
    fn state(&self) -> E::State {
        self.engine.state()
    }
    fn step(&mut self) {
        self.engine.step_once();
    }
    fn steps(&self) -> u64 {
        self.engine.step_count()
    }
    fn time_mft(&self) -> f64 {
        self.engine.time() / self.engine.derived().mean_free_time
    }
    fn collisions(&self) -> u64 {
        self.engine.collisions()
    }
    fn transient_done(&self) -> bool {
        self.at_monitor_boundary() && self.engine.steady_state().steady
    }
    fn transient_steps_estimate(&self) -> u64 {
        let t = self.engine.config().sampling.transient_min.unwrap_or(0.0);
        (t * self.engine.steps_per_mean_free_time()) as u64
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
