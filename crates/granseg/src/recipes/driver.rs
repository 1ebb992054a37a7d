//! The driver behind `granseg reproduce` and `granseg sweep`: expand the recipes' series
//! into runs, run them through the cache ([`super::sweep`]), evaluate the theory and write
//! per figure an SVG, a PNG and a CSV, then `report.md` and `report.html`.

use super::engine::Engine;
use super::sweep::{RunOutcome, SweepOptions, run_all};
use super::{Budget, Recipe, RunSpec, expand};
use crate::report::{self, FigureData, FigureFiles, ReportMeta};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The recipes shipped with granseg (copies of `recipes/*.toml` at build time).
pub const BUILTIN: &[(&str, &str)] = &[
    ("fig2a", include_str!("../../../../recipes/fig2a.toml")),
    ("fig2b", include_str!("../../../../recipes/fig2b.toml")),
    ("fig3", include_str!("../../../../recipes/fig3.toml")),
    ("fig4", include_str!("../../../../recipes/fig4.toml")),
    ("fig5", include_str!("../../../../recipes/fig5.toml")),
    (
        "lambda_dilute",
        include_str!("../../../../recipes/lambda_dilute.toml"),
    ),
    (
        "p0yy_case2",
        include_str!("../../../../recipes/p0yy_case2.toml"),
    ),
];

/// The built-in recipes, parsed.
pub fn builtin_recipes() -> Result<Vec<Recipe>, super::RecipeError> {
    BUILTIN
        .iter()
        .map(|(n, t)| Recipe::parse(t, &format!("recipes/{n}.toml")))
        .collect()
}

/// Options of a reproduction.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// Run sizes.
    pub budget: Budget,
    /// Runs in parallel.
    pub jobs: usize,
    /// Output directory (figures, CSV, reports).
    pub out: PathBuf,
    /// Run cache (default `<out>/runs`).
    pub cache: PathBuf,
    /// Skip the simulations (theory only).
    pub theory_only: bool,
    /// No progress output.
    pub quiet: bool,
    /// Command line for the report.
    pub command: String,
}

impl ReproduceOptions {
    /// Options for `budget` on `jobs` workers writing into `out`, with the cache
    /// `<out>/runs`, simulations on, no progress output and an empty command line.
    pub fn new(budget: Budget, jobs: usize, out: PathBuf) -> Self {
        ReproduceOptions {
            budget,
            jobs,
            cache: out.join("runs"),
            out,
            theory_only: false,
            quiet: true,
            command: String::new(),
        }
    }

    /// The options of the command line: progress shown, the command line for the report.
    pub fn command_line(budget: Budget, jobs: usize, out: PathBuf, cache: PathBuf) -> Self {
        ReproduceOptions {
            cache,
            quiet: false,
            command: std::env::args().collect::<Vec<_>>().join(" "),
            ..ReproduceOptions::new(budget, jobs, out)
        }
    }
}

/// What a reproduction produced.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// Per recipe: the data and the files.
    pub figures: Vec<(FigureData, FigureFiles)>,
    /// Run outcomes by id.
    pub outcomes: BTreeMap<String, RunOutcome>,
    /// `report.md`.
    pub report_md: PathBuf,
    /// `report.html`.
    pub report_html: PathBuf,
    /// Wall time, seconds.
    pub seconds: f64,
}

/// All runs of the recipes for a budget (not deduplicated).
pub fn all_runs(recipes: &[Recipe], budget: Budget) -> anyhow::Result<Vec<RunSpec>> {
    let mut runs = Vec::new();
    for r in recipes {
        for s in &r.simulation {
            runs.extend(expand(s, budget).map_err(|e| {
                crate::input_error(format!("recipe {}: series “{}”: {e}", r.name, s.label))
            })?);
        }
    }
    Ok(runs)
}

/// The 1-minute load average of the machine (`/proc/loadavg`), if the system has one.
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// Mean 1-minute load average at the end of the timed runs of `cache` (`load_average` in
/// their `timing.json`) and the number of runs that recorded it, if any did.
pub fn measured_load(cache: &Path) -> Option<(f64, usize)> {
    let rd = std::fs::read_dir(cache).ok()?;
    let loads: Vec<f64> = rd
        .flatten()
        .filter_map(|e| std::fs::read_to_string(e.path().join("timing.json")).ok())
        .filter_map(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .filter_map(|v| v["load_average"].as_f64())
        .collect();
    (!loads.is_empty()).then(|| (loads.iter().sum::<f64>() / loads.len() as f64, loads.len()))
}

/// The cores of the machine.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// How much slower than on a machine of its own a run is when the 1-minute load average
/// is `load` on `cores` cores (fair share of the cores): `max(1, load/cores)`.
pub fn load_slowdown(load: f64, cores: usize) -> f64 {
    (load / cores.max(1) as f64).max(1.0)
}

/// Wall seconds of the timed run in `dir` (its `timing.json`) divided by the
/// [`load_slowdown`] at the load average it recorded: the time on a machine that runs
/// only the reproduction's jobs (a run timed before loads were recorded counts as is).
pub fn quiet_seconds(dir: &Path) -> Option<f64> {
    let t = std::fs::read_to_string(dir.join("timing.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&t).ok()?;
    let s = v["seconds"].as_f64().filter(|s| *s > 0.0)?;
    Some(
        s / v["load_average"]
            .as_f64()
            .map_or(1.0, |l| load_slowdown(l, cores())),
    )
}

/// Cost units per second measured on the cached runs of `cache` (`timing.json` files,
/// their seconds corrected for the load as in [`quiet_seconds`]), if any.
pub fn measured_rate(cache: &Path) -> Option<(f64, usize)> {
    let rd = std::fs::read_dir(cache).ok()?;
    let (mut cost, mut secs, mut n) = (0.0, 0.0, 0usize);
    for e in rd.flatten() {
        let t = std::fs::read_to_string(e.path().join("timing.json")).ok();
        if let Some(v) = t.and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok()) {
            let c = v["cost"].as_f64().unwrap_or(0.0);
            let s = quiet_seconds(&e.path()).unwrap_or(0.0);
            if c > 0.0 && s > 0.0 {
                cost += c;
                secs += s;
                n += 1;
            }
        }
    }
    (n > 0).then(|| (cost / secs, n))
}

/// Assumed throughput in cost units (simulated particles x mean free times) per second per
/// job when no run has been timed yet, on a core of its own: the quick budget of session 2
/// (1.09e9 cost units of DSMC) took 11 CPU-minutes, 1.65e6 per CPU-second.
pub const ASSUMED_RATE: f64 = 1.65e6;

/// Run the recipes: simulations (unless `theory_only`), theory, figures, report.
pub fn reproduce(
    recipes: &[Recipe],
    engines: &BTreeMap<String, Box<dyn Engine>>,
    opts: &ReproduceOptions,
) -> anyhow::Result<Reproduction> {
    let t0 = Instant::now();
    std::fs::create_dir_all(&opts.out)?;
    let runs = if opts.theory_only {
        Vec::new()
    } else {
        all_runs(recipes, opts.budget)?
    };
    let outcomes = if runs.is_empty() {
        BTreeMap::new()
    } else {
        let sweep = SweepOptions {
            jobs: opts.jobs,
            cache_dir: opts.cache.clone(),
            quiet: opts.quiet,
        };
        let out = run_all(&runs, engines, &sweep)?;
        // Timing of the new runs, for later estimates.
        for o in out.values().filter(|o| !o.cached && o.summary.is_ok()) {
            if let Some(spec) = runs.iter().find(|r| r.id == o.id) {
                let cost = engines
                    .get(&spec.engine)
                    .map_or(1.0, |e| e.cost(&spec.config));
                let t = serde_json::json!({
                    "seconds": o.seconds,
                    "cost": cost,
                    "engine": spec.engine,
                    "load_average": load_average(),
                });
                let _ = super::sweep::write_atomic(
                    &o.dir.join("timing.json"),
                    t.to_string().as_bytes(),
                );
            }
        }
        out
    };
    let mut figures = Vec::new();
    for r in recipes {
        let fd = report::build(r, opts.budget, &outcomes);
        let files = report::write_figure(&fd, &opts.out)?;
        figures.push((fd, files));
    }
    let n_new = outcomes.values().filter(|o| !o.cached).count();
    let n_cached = outcomes.values().filter(|o| o.cached).count();
    let n_failed = outcomes.values().filter(|o| o.summary.is_err()).count();
    let seconds = t0.elapsed().as_secs_f64();
    let meta = ReportMeta {
        budget: opts.budget,
        wall_seconds: seconds,
        runs: (n_new, n_cached, n_failed),
        command: opts.command.clone(),
    };
    let (report_md, report_html) = report::write_report(&figures, &meta, &opts.out)?;
    Ok(Reproduction {
        figures,
        outcomes,
        report_md,
        report_html,
        seconds,
    })
}
