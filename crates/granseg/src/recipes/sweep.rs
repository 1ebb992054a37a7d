//! The sweep runner: runs a list of effective configs in parallel, with a run cache.
//!
//! Each run lives in `<cache>/<id>/`, `id` = [`super::hash::run_id`] of its engine and
//! effective config. The runner writes `sweep-config.toml` (the effective config) before
//! starting, the engine fills the directory, and on success the runner writes
//! `summary.json` and then the marker `.done` (both atomically: temporary file, then
//! rename). A run with `.done` is a cache hit and is not run again; a directory without
//! it is an interrupted run, handed back to the engine (which may resume it). So an
//! interrupted sweep resumes where it stopped. Runs with the same id are run once.
//!
//! Parallelism is over runs (`jobs` worker threads pulling from one queue); the progress
//! display shows runs done, running and queued and an ETA weighted by the engines' cost
//! estimates (a bar on a terminal, one line per finished run otherwise).

use super::RunSpec;
use super::engine::Engine;
use std::collections::{BTreeMap, VecDeque};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Options of a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Worker threads (runs in parallel), at least 1.
    pub jobs: usize,
    /// The run cache directory.
    pub cache_dir: PathBuf,
    /// No progress output at all.
    pub quiet: bool,
}

/// The outcome of one run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// Run id.
    pub id: String,
    /// Run directory.
    pub dir: PathBuf,
    /// The summary, or why the run failed.
    pub summary: Result<serde_json::Value, String>,
    /// Taken from the cache.
    pub cached: bool,
    /// Wall time of the run in seconds (0 for cache hits).
    pub seconds: f64,
}

/// Write `bytes` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp{}",
        path.extension().and_then(|e| e.to_str()).unwrap_or(""),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

/// The cached summary of a finished run in `dir`, if any.
pub fn cached_summary(dir: &Path) -> Option<serde_json::Value> {
    if !dir.join(".done").exists() {
        return None;
    }
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    serde_json::from_str(&text).ok()
}

struct Progress {
    total: usize,
    done: usize,
    failed: usize,
    running: usize,
    cost_total: f64,
    cost_done: f64,
    start: Instant,
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
}

impl Progress {
    fn eta(&self) -> String {
        if self.cost_done <= 0.0 {
            return "?".into();
        }
        let el = self.start.elapsed().as_secs_f64();
        let rest = el / self.cost_done * (self.cost_total - self.cost_done);
        fmt_duration(rest)
    }
    fn line(&self) -> String {
        let queued = self.total - self.done - self.running;
        format!(
            "runs: {}/{} done{}, {} running, {} queued, elapsed {}, ETA {}",
            self.done,
            self.total,
            if self.failed > 0 {
                format!(" ({} failed)", self.failed)
            } else {
                String::new()
            },
            self.running,
            queued,
            fmt_duration(self.start.elapsed().as_secs_f64()),
            self.eta()
        )
    }
    fn update(&self, event: Option<String>) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => {
                b.set_position(self.done as u64);
                b.set_message(self.line());
                if let Some(e) = event {
                    b.println(e);
                }
            }
            None => {
                if let Some(e) = event {
                    eprintln!("{e}");
                    eprintln!("  {}", self.line());
                }
            }
        }
    }
}

/// `1h02m`, `3m20s`, `12.3s`.
pub fn fmt_duration(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    if s < 60.0 {
        format!("{s:.1}s")
    } else if s < 3600.0 {
        format!("{}m{:02}s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!(
            "{}h{:02}m",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    }
}

/// Run every spec (deduplicated by id) with the engines of `engines` (by name) and return
/// the outcomes by id. Failures of single runs are reported in their outcome, not as an
/// error; an error is returned only if the cache directory cannot be used.
pub fn run_all(
    runs: &[RunSpec],
    engines: &BTreeMap<String, Box<dyn Engine>>,
    opts: &SweepOptions,
) -> std::io::Result<BTreeMap<String, RunOutcome>> {
    std::fs::create_dir_all(&opts.cache_dir)?;
    let mut unique: BTreeMap<String, &RunSpec> = BTreeMap::new();
    for r in runs {
        unique.entry(r.id.clone()).or_insert(r);
    }
    let mut outcomes = BTreeMap::new();
    let mut queue = VecDeque::new();
    let mut cost_total = 0.0;
    for (id, spec) in &unique {
        let dir = opts.cache_dir.join(id);
        if let Some(summary) = cached_summary(&dir) {
            outcomes.insert(
                id.clone(),
                RunOutcome {
                    id: id.clone(),
                    dir,
                    summary: Ok(summary),
                    cached: true,
                    seconds: 0.0,
                },
            );
        } else {
            let cost = engines
                .get(&spec.engine)
                .map_or(1.0, |e| e.cost(&spec.config));
            cost_total += cost;
            queue.push_back((*spec, dir, cost));
        }
    }
    // Longest runs first: better balance of the workers near the end of the sweep.
    queue.make_contiguous().sort_by(|a, b| b.2.total_cmp(&a.2));
    let n_cached = outcomes.len();
    if queue.is_empty() {
        if !opts.quiet && n_cached > 0 {
            eprintln!("runs: all {n_cached} taken from the cache");
        }
        return Ok(outcomes);
    }
    let total = queue.len();
    let bar = if !opts.quiet && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("[{bar:30}] {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.enable_steady_tick(std::time::Duration::from_millis(500));
        Some(b)
    } else {
        None
    };
    if !opts.quiet {
        eprintln!(
            "runs: {total} to run ({n_cached} cached) on {} worker(s); cache {}",
            opts.jobs.max(1),
            opts.cache_dir.display()
        );
    }
    let progress = Mutex::new(Progress {
        total,
        done: 0,
        failed: 0,
        running: 0,
        cost_total,
        cost_done: 0.0,
        start: Instant::now(),
        bar,
        quiet: opts.quiet,
    });
    let queue = Mutex::new(queue);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.max(1).min(total) {
            s.spawn(|| {
                while let Some((spec, dir, cost)) =
                    queue.lock().map(|mut q| q.pop_front()).ok().flatten()
                {
                    if let Ok(mut p) = progress.lock() {
                        p.running += 1;
                        p.update(None);
                    }
                    let t0 = Instant::now();
                    let summary = run_one(spec, &dir, engines);
                    let secs = t0.elapsed().as_secs_f64();
                    if let Ok(mut p) = progress.lock() {
                        p.running -= 1;
                        p.done += 1;
                        // The ETA is weighted by the cost of the runs that finished; a failed
                        // run leaves the total (it was not really run).
                        if summary.is_ok() {
                            p.cost_done += cost;
                        } else {
                            p.cost_total -= cost;
                        }
                        let what = match &summary {
                            Ok(_) => format!(
                                "run {} ({}) finished in {}",
                                spec.id,
                                spec.engine,
                                fmt_duration(secs)
                            ),
                            Err(e) => {
                                p.failed += 1;
                                format!(
                                    "run {} ({}) FAILED after {}: {e}",
                                    spec.id,
                                    spec.engine,
                                    fmt_duration(secs)
                                )
                            }
                        };
                        p.update(Some(what));
                    }
                    if let Ok(mut r) = results.lock() {
                        r.push(RunOutcome {
                            id: spec.id.clone(),
                            dir,
                            summary,
                            cached: false,
                            seconds: secs,
                        });
                    }
                }
            });
        }
    });
    if let Ok(p) = progress.lock()
        && let Some(b) = &p.bar
    {
        b.finish_with_message(p.line());
    }
    for r in results.into_inner().unwrap_or_default() {
        outcomes.insert(r.id.clone(), r);
    }
    Ok(outcomes)
}

fn run_one(
    spec: &RunSpec,
    dir: &Path,
    engines: &BTreeMap<String, Box<dyn Engine>>,
) -> Result<serde_json::Value, String> {
    let engine = engines
        .get(&spec.engine)
        .ok_or_else(|| format!("no engine `{}`", spec.engine))?;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let cfg_text = toml::to_string(&spec.config).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("sweep-config.toml"), cfg_text.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    let summary = engine
        .run(&spec.config, dir)
        .map_err(|e| format!("{e:#}"))?;
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("summary.json"), text.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    write_atomic(&dir.join(".done"), spec.id.as_bytes())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::super::engine::FnEngine;
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    fn spec(i: i64) -> RunSpec {
        let mut cfg = toml::Table::new();
        cfg.insert("i".into(), toml::Value::Integer(i));
        RunSpec {
            engine: "fake".into(),
            id: super::super::hash::run_id("fake", &cfg),
            config: cfg,
            params: BTreeMap::new(),
            species: Vec::new(),
        }
    }

    #[test]
    fn cache_skips_finished_runs_and_retries_failed_ones() {
        let dir = std::env::temp_dir().join(format!("granseg-sweep-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        static CALLS: AtomicUsize = AtomicUsize::new(0);
        let mk = || {
            let mut m: BTreeMap<String, Box<dyn Engine>> = BTreeMap::new();
            m.insert(
                "fake".into(),
                Box::new(FnEngine::new("fake", |c: &toml::Table, _d: &Path| {
                    CALLS.fetch_add(1, Ordering::SeqCst);
                    let i = c["i"].as_integer().unwrap_or(0);
                    if i == 3 {
                        anyhow::bail!("i = 3 fails")
                    }
                    Ok(serde_json::json!({ "x": i }))
                })),
            );
            m
        };
        let runs: Vec<RunSpec> = (0..5).map(spec).chain([spec(1)]).collect();
        let opts = SweepOptions {
            jobs: 2,
            cache_dir: dir.clone(),
            quiet: true,
        };
        let out = run_all(&runs, &mk(), &opts).unwrap();
        assert_eq!(out.len(), 5);
        assert_eq!(CALLS.load(Ordering::SeqCst), 5);
        assert!(out[&runs[3].id].summary.is_err());
        assert_eq!(out[&runs[2].id].summary.as_ref().unwrap()["x"], 2);
        // Second sweep: only the failed run is retried.
        let out = run_all(&runs, &mk(), &opts).unwrap();
        assert_eq!(CALLS.load(Ordering::SeqCst), 6);
        assert!(out[&runs[0].id].cached && !out[&runs[3].id].cached);
        std::fs::remove_dir_all(&dir).ok();
    }
}
