//! The DSMC benchmark of issue 3: elastic Fourier flow, d = 3, `T+/T- = 2`,
//! `h = 30` mean free paths at the mean density, 200 cells, `dt = 0.07` mean
//! free times (SPARTA reaches about 7.5e5 collisions and 2e7 particle moves
//! per CPU-second on this problem).

use crate::config::DsmcConfig;
use crate::schedule::PassStats;
use crate::{Dsmc, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The benchmark configuration with `particles` gas particles.
pub fn fourier_config(particles: u64) -> DsmcConfig {
    let mut c = DsmcConfig::new(3, particles, 30.0);
    c.system.temperature_ratio = 2.0;
    c.numerics.cells = Some(200);
    c.numerics.dt = Some(0.07);
    c.sampling.sample_every = 10;
    c
}

/// One benchmark measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BenchResult {
    /// Gas particles.
    pub particles: u64,
    /// Rayon threads.
    pub threads: usize,
    /// Timed steps.
    pub steps: u64,
    /// Wall-clock seconds of the timed steps.
    pub seconds: f64,
    /// Collisions per wall-clock second.
    pub collisions_per_s: f64,
    /// Particle moves per wall-clock second.
    pub moves_per_s: f64,
    /// Collisions per second per thread (wall clock).
    pub collisions_per_s_per_core: f64,
    /// CPU seconds of the timed steps (all threads; from the per-thread
    /// scheduler statistics, else process user + system time).
    pub cpu_seconds: f64,
    /// Collisions per CPU-second (the machine is shared: this is the figure
    /// that does not depend on how much of a core the process got).
    pub collisions_per_cpu_s: f64,
    /// Particle moves per CPU-second.
    pub moves_per_cpu_s: f64,
    /// Accepted fraction of candidate pairs.
    pub acceptance: f64,
    /// Heap bytes per particle held by the engine.
    pub bytes_per_particle: f64,
}

/// Run the benchmark: `warmup` steps untimed, then `steps` timed, in a rayon
/// pool of `threads` threads.
pub fn run(
    particles: u64,
    threads: usize,
    warmup: u64,
    steps: u64,
    seed: u64,
) -> Result<BenchResult> {
    run_detailed(particles, threads, warmup, steps, seed).map(|(r, _)| r)
}

/// [`run`], and the busy and wall time of the block passes in the timed steps
/// ([`crate::schedule::PassStats`]): `busy_s / (threads * seconds)` is the
/// fraction of the threads' time spent working, `busy_s / capacity_s` the same
/// within the parallel passes only (the rest of a step is serial).
pub fn run_detailed(
    particles: u64,
    threads: usize,
    warmup: u64,
    steps: u64,
    seed: u64,
) -> Result<(BenchResult, PassStats)> {
    let cfg = fourier_config(particles);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| {
            crate::DsmcError::invalid("threads", threads, format!("a usable thread count ({e})"))
        })?;
    let mut sim = Dsmc::new(&cfg, seed)?;
    pool.install(|| sim.advance(warmup));
    let t0 = sim.totals();
    let p0 = sim.pass_stats();
    let c0 = cpu_seconds();
    let s0 = thread_cpu_ns();
    let start = Instant::now();
    pool.install(|| sim.advance(steps));
    let seconds = start.elapsed().as_secs_f64();
    let cpu = match (s0, thread_cpu_ns()) {
        (Some(a), Some(b)) => cpu_seconds_between(&a, &b),
        _ => cpu_seconds() - c0,
    }
    .max(1e-9);
    let t1 = sim.totals();
    let p1 = sim.pass_stats();
    let pass = PassStats {
        busy_s: p1.busy_s - p0.busy_s,
        capacity_s: p1.capacity_s - p0.capacity_s,
    };
    let coll = (t1.collisions - t0.collisions) as f64;
    let moves = (t1.moves - t0.moves) as f64;
    let cand = (t1.candidates - t0.candidates) as f64;
    let result = BenchResult {
        particles,
        threads,
        steps,
        seconds,
        collisions_per_s: coll / seconds,
        moves_per_s: moves / seconds,
        collisions_per_s_per_core: coll / seconds / threads as f64,
        cpu_seconds: cpu,
        collisions_per_cpu_s: coll / cpu,
        moves_per_cpu_s: moves / cpu,
        acceptance: coll / cand.max(1.0),
        bytes_per_particle: sim.bytes_per_particle(),
    };
    Ok((result, pass))
}

/// CPU time (user + system) of this process in seconds, from `/proc/self/stat`
/// (clock ticks of 1/100 s); 0 where unavailable.
pub fn cpu_seconds() -> f64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // fields after the command name (which is in parentheses)
    let Some(rest) = s.rsplit(')').next() else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    // rest starts at field 3 (state); utime is field 14, stime 15
    let ut: f64 = f.get(11).and_then(|x| x.parse().ok()).unwrap_or(0.0);
    let st: f64 = f.get(12).and_then(|x| x.parse().ok()).unwrap_or(0.0);
    (ut + st) / 100.0
}

/// On-CPU time of each live thread of this process (thread id, nanoseconds),
/// from the first field of `/proc/self/task/<tid>/schedstat`; `None` where
/// unavailable.
pub fn thread_cpu_ns() -> Option<Vec<(u64, u64)>> {
    let mut v = Vec::new();
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let e = e.ok()?;
        let tid: u64 = e.file_name().to_str()?.parse().ok()?;
        let s = std::fs::read_to_string(e.path().join("schedstat")).ok()?;
        v.push((tid, s.split_whitespace().next()?.parse().ok()?));
    }
    Some(v)
}

/// CPU seconds used between two [`thread_cpu_ns`] snapshots by the threads
/// alive at the second one (nanosecond resolution).
pub fn cpu_seconds_between(a: &[(u64, u64)], b: &[(u64, u64)]) -> f64 {
    b.iter()
        .map(|&(tid, t)| {
            let t0 = a.iter().find(|x| x.0 == tid).map_or(0, |x| x.1);
            t.saturating_sub(t0)
        })
        .sum::<u64>() as f64
        * 1e-9
}

/// Current load average (1 min), for reporting.
pub fn load_average() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|x| x.parse().ok()))
        .unwrap_or(f64::NAN)
}
