//! The run loop shared by all engines: transient, sampling blocks, periodic
//! and Ctrl-C checkpoints, resume.
//!
//! The loop, between any two steps of the engine:
//!
//! 1. in the transient: if [`Simulation::transient_done`], start sampling;
//! 2. in the sampling phase: if all blocks are done, finish; if
//!    [`Simulation::block_complete`], close the block and store it;
//! 3. if Ctrl-C was pressed (or the test limit [`RunControl::stop_after_steps`]
//!    is reached), write a checkpoint and return [`Outcome::Interrupted`];
//! 4. one [`Simulation::step`].
//!
//! Decisions 1 and 2 depend on the engine state only, never on wall time, so a
//! resumed run retraces the uninterrupted one exactly. Periodic checkpoints
//! (wall-clock interval) read the state without changing it.

use super::atomic::write_json_atomic;
use super::interrupt;
use super::progress::{Reporter, Status};
use anyhow::Result;
use granseg_analysis::profile::{BlockProfile, ProfileSeries};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::{Duration, Instant};

/// What an engine provides to be driven (DSMC, MD).
pub trait Simulation {
    /// Everything needed to continue the run bit-identically.
    type State: Serialize + DeserializeOwned;
    /// Engine name (`"dsmc"`, `"md"`), recorded in checkpoints.
    fn engine(&self) -> &'static str;
    /// The state for a checkpoint.
    fn state(&self) -> Self::State;
    /// One unit of work (a DSMC time step, an MD time slice).
    fn step(&mut self);
    /// Steps done so far (all sessions).
    fn steps(&self) -> u64;
    /// Simulated time in mean free times (display only).
    fn time_mft(&self) -> f64;
    /// Gas-gas collisions so far (all sessions).
    fn collisions(&self) -> u64;
    /// Whether the transient is over (steady state reached or time exhausted).
    /// Must depend on the state only.
    fn transient_done(&self) -> bool;
    /// Estimate of the steps of the transient (for the progress bar).
    fn transient_steps_estimate(&self) -> u64;
    /// End the transient and start sampling; returns what to record about the
    /// transient (for example the steady-state test).
    fn start_sampling(&mut self) -> serde_json::Value;
    /// Steps per sampling block.
    fn steps_per_block(&self) -> u64;
    /// Whether the current block has all its steps.
    fn block_complete(&self) -> bool;
    /// Close the current block (time averages since the last one) and start the next.
    fn take_block(&mut self) -> BlockProfile;
    /// Number of blocks wanted.
    fn blocks_wanted(&self) -> usize;
    /// An empty series with the cell geometry.
    fn empty_series(&self) -> ProfileSeries;
}

/// Phase of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Before sampling.
    Transient,
    /// Sampling blocks.
    Sampling,
    /// All blocks done.
    Done,
}

/// The driver's part of a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriverState {
    /// Current phase.
    pub phase: Phase,
    /// Blocks sampled so far.
    pub series: ProfileSeries,
    /// What the engine reported when sampling started.
    pub transient: Option<serde_json::Value>,
    /// Step at which sampling started.
    pub sampling_start_step: Option<u64>,
    /// Wall-clock seconds of the previous sessions.
    pub wall_seconds: f64,
    /// Collisions at the start of the current session (for throughput).
    #[serde(default)]
    pub session_start_collisions: u64,
    /// Number of sessions (1 + resumes).
    pub sessions: u32,
}

impl DriverState {
    /// A fresh run of `sim`.
    pub fn new<S: Simulation>(sim: &S) -> Self {
        DriverState {
            phase: Phase::Transient,
            series: sim.empty_series(),
            transient: None,
            sampling_start_step: None,
            wall_seconds: 0.0,
            session_start_collisions: sim.collisions(),
            sessions: 1,
        }
    }
}

/// A checkpoint file: driver and engine state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint<S> {
    /// Format version (1).
    pub format: u32,
    /// Engine name.
    pub engine: String,
    /// granseg version that wrote it.
    pub granseg_version: String,
    /// Driver state.
    pub driver: DriverState,
    /// Engine state.
    pub state: S,
}

/// Write a checkpoint of `sim` and `driver` to `path` atomically.
pub fn write_checkpoint<S: Simulation>(
    path: &Path,
    sim: &S,
    driver: &DriverState,
    session_seconds: f64,
) -> Result<()> {
    let mut d = driver.clone();
    d.wall_seconds += session_seconds;
    let cp = Checkpoint {
        format: 1,
        engine: sim.engine().to_string(),
        granseg_version: env!("CARGO_PKG_VERSION").to_string(),
        driver: d,
        state: sim.state(),
    };
    write_json_atomic(path, &cp)
}

/// Read a checkpoint written by [`write_checkpoint`].
pub fn read_checkpoint<T: DeserializeOwned>(path: &Path, engine: &str) -> Result<Checkpoint<T>> {
    use anyhow::Context;
    let text = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let cp: Checkpoint<T> = serde_json::from_slice(&text)
        .with_context(|| format!("{} is not a valid {engine} checkpoint", path.display()))?;
    if cp.format != 1 || cp.engine != engine {
        anyhow::bail!(
            "{}: checkpoint format {} of engine `{}`, expected format 1 of `{engine}`",
            path.display(),
            cp.format,
            cp.engine
        );
    }
    Ok(cp)
}

/// How the loop is controlled.
#[derive(Debug, Clone)]
pub struct RunControl {
    /// Where checkpoints go.
    pub checkpoint: std::path::PathBuf,
    /// Wall-clock interval between periodic checkpoints (`None`: only at the
    /// end and on Ctrl-C).
    pub checkpoint_every: Option<Duration>,
    /// Behave as if Ctrl-C was pressed once this many steps were done in this
    /// session (tests of interrupt and resume).
    pub stop_after_steps: Option<u64>,
    /// No progress output.
    pub quiet: bool,
    /// Interval of the plain progress lines (non-terminal stderr).
    pub line_every: Duration,
}

/// Throughput and timing of a run (all sessions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Wall-clock seconds, all sessions.
    pub wall_seconds: f64,
    /// Wall-clock seconds of this session.
    pub session_seconds: f64,
    /// Steps done.
    pub steps: u64,
    /// Gas-gas collisions.
    pub collisions: u64,
    /// Gas-gas collisions per wall-clock second in this session.
    pub collisions_per_second: f64,
    /// Number of sessions (1 + resumes).
    pub sessions: u32,
}

/// How [`drive`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// All blocks sampled.
    Finished(RunStats),
    /// Stopped by Ctrl-C (or the test limit); checkpoint written.
    Interrupted(RunStats),
}

/// Run `sim` from `driver` until all blocks are sampled or Ctrl-C.
pub fn drive<S: Simulation>(
    sim: &mut S,
    driver: &mut DriverState,
    ctl: &RunControl,
) -> Result<Outcome> {
    interrupt::install();
    let start = Instant::now();
    let mut last_cp = Instant::now();
    let mut reporter = Reporter::new(ctl.quiet, ctl.line_every);
    let session_steps0 = sim.steps();
    let session_coll0 = sim.collisions();
    driver.session_start_collisions = session_coll0;
    let stats = |sim: &S, driver: &DriverState, start: &Instant| {
        let s = start.elapsed().as_secs_f64();
        RunStats {
            wall_seconds: driver.wall_seconds + s,
            session_seconds: s,
            steps: sim.steps(),
            collisions: sim.collisions(),
            collisions_per_second: (sim.collisions() - session_coll0) as f64 / s.max(1e-9),
            sessions: driver.sessions,
        }
    };
    loop {
        match driver.phase {
            Phase::Transient => {
                if sim.transient_done() {
                    driver.transient = Some(sim.start_sampling());
                    driver.sampling_start_step = Some(sim.steps());
                    driver.phase = Phase::Sampling;
                    reporter.println(&format!(
                        "transient done after {:.1} mean free times; sampling {} blocks",
                        sim.time_mft(),
                        sim.blocks_wanted()
                    ));
                    continue;
                }
            }
            Phase::Sampling => {
                if driver.series.blocks.len() >= sim.blocks_wanted() {
                    driver.phase = Phase::Done;
                    continue;
                }
                if sim.block_complete() {
                    driver.series.blocks.push(sim.take_block());
                    continue;
                }
            }
            Phase::Done => {
                reporter.finish();
                let st = stats(sim, driver, &start);
                write_checkpoint(&ctl.checkpoint, sim, driver, st.session_seconds)?;
                return Ok(Outcome::Finished(st));
            }
        }
        let session_steps = sim.steps() - session_steps0;
        if interrupt::requested() || ctl.stop_after_steps.is_some_and(|n| session_steps >= n) {
            reporter.finish();
            let st = stats(sim, driver, &start);
            write_checkpoint(&ctl.checkpoint, sim, driver, st.session_seconds)?;
            interrupt::clear();
            return Ok(Outcome::Interrupted(st));
        }
        if ctl.checkpoint_every.is_some_and(|e| last_cp.elapsed() >= e) {
            write_checkpoint(&ctl.checkpoint, sim, driver, start.elapsed().as_secs_f64())?;
            last_cp = Instant::now();
        }
        sim.step();
        let transient = driver.phase == Phase::Transient;
        let spb = sim.steps_per_block();
        let total = match driver.sampling_start_step {
            Some(s0) => s0 + spb * sim.blocks_wanted() as u64,
            None => {
                sim.transient_steps_estimate().max(sim.steps()) + spb * sim.blocks_wanted() as u64
            }
        };
        reporter.update(&Status {
            steps: sim.steps(),
            total_steps: total,
            time_mft: sim.time_mft(),
            session_collisions: sim.collisions() - session_coll0,
            blocks: (driver.series.blocks.len(), sim.blocks_wanted()),
            transient,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use granseg_analysis::profile::field;

    /// A toy engine: x_{k+1} = (a x_k + 1) mod 1, a deterministic "random" walk;
    /// transient done at step 7, blocks of 5 steps, block value = mean of x.
    #[derive(Clone, Serialize, Deserialize)]
    struct Toy {
        x: f64,
        step: u64,
        sampling: bool,
        acc: f64,
        n: u64,
    }

    impl Simulation for Toy {
        type State = Toy;
        fn engine(&self) -> &'static str {
            "toy"
        }
        fn state(&self) -> Toy {
            self.clone()
        }
        fn step(&mut self) {
            self.x = (self.x * 3.7 + 0.123).fract();
            self.step += 1;
            if self.sampling {
                self.acc += self.x;
                self.n += 1;
            }
        }
        fn steps(&self) -> u64 {
            self.step
        }
        fn time_mft(&self) -> f64 {
            self.step as f64
        }
        fn collisions(&self) -> u64 {
            self.step * 10
        }
        fn transient_done(&self) -> bool {
            self.step >= 7
        }
        fn transient_steps_estimate(&self) -> u64 {
            7
        }
        fn start_sampling(&mut self) -> serde_json::Value {
            self.sampling = true;
            serde_json::json!({"at": self.step})
        }
        fn steps_per_block(&self) -> u64 {
            5
        }
        fn block_complete(&self) -> bool {
            self.n >= 5
        }
        fn take_block(&mut self) -> BlockProfile {
            let mut b = BlockProfile {
                duration: self.n as f64,
                ..Default::default()
            };
            b.fields
                .insert(field::T.into(), vec![self.acc / self.n as f64]);
            self.acc = 0.0;
            self.n = 0;
            b
        }
        fn blocks_wanted(&self) -> usize {
            4
        }
        fn empty_series(&self) -> ProfileSeries {
            ProfileSeries {
                y: vec![0.0],
                h: 1.0,
                blocks: Vec::new(),
            }
        }
    }

    #[test]
    fn interrupted_and_resumed_equals_uninterrupted() {
        let dir = std::env::temp_dir().join(format!("granseg-driver-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ctl = |stop| RunControl {
            checkpoint: dir.join("checkpoint.json"),
            checkpoint_every: None,
            stop_after_steps: stop,
            quiet: true,
            line_every: Duration::from_secs(10),
        };
        let toy = Toy {
            x: 0.3,
            step: 0,
            sampling: false,
            acc: 0.0,
            n: 0,
        };
        let mut a = toy.clone();
        let mut da = DriverState::new(&a);
        assert!(matches!(
            drive(&mut a, &mut da, &ctl(None)).unwrap(),
            Outcome::Finished(_)
        ));
        assert_eq!(da.series.blocks.len(), 4);
        assert_eq!(a.steps(), 27);
        // interrupt at several points, including inside the transient and at block edges
        for stops in [vec![3, 5, 100], vec![7], vec![12, 1, 1, 1]] {
            let mut b = toy.clone();
            let mut db = DriverState::new(&b);
            for s in stops {
                match drive(&mut b, &mut db, &ctl(Some(s))).unwrap() {
                    Outcome::Finished(_) => break,
                    Outcome::Interrupted(_) => {
                        let cp: Checkpoint<Toy> =
                            read_checkpoint(&dir.join("checkpoint.json"), "toy").unwrap();
                        b = cp.state;
                        db = cp.driver;
                        db.sessions += 1;
                    }
                }
            }
            if db.phase != Phase::Done {
                drive(&mut b, &mut db, &ctl(None)).unwrap();
            }
            assert_eq!(db.series, da.series);
            assert_eq!(db.transient, da.transient);
            assert_eq!(b.steps(), a.steps());
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
