//! The plan printed before a reproduction starts: per figure the runs to do, their
//! expected time, and for the `paper` budget the projected error bars next to the spread
//! of the theories the figure compares (`|chi_I - chi_II|` for Figs. 2a and 2b).
//!
//! **Time.** A run of the plan whose counterpart in the other budget (same series, same
//! grid point) has been timed in the cache (`timing.json`, written after every new run)
//! is expected to take `t_measured x cost(run)/cost(counterpart)` (`t_measured` corrected
//! for the load average the run recorded, [`super::driver::quiet_seconds`]), with the engines' cost
//! model ([`super::engine::Engine::cost`]: particles x (transient + sampled time), the
//! Enskog and MD factors cancel in the ratio). Runs without a timed counterpart take
//! `cost/rate`, the rate measured on every timed run of the cache or, with none,
//! [`super::driver::ASSUMED_RATE`]. The runs are then scheduled as the sweep runner does
//! (longest first, each to the first free of `jobs` workers): the expected time is the
//! finish of the last worker on a machine that runs only these jobs; at the present load
//! average `L` it is longer by `max(1, (L + jobs)/cores)`.
//!
//! **Error bars.** A measured error scales as `1/sqrt(N x t)`, `N` the particles of the
//! measured species (the impurity species for impurity quantities, the gas for gas
//! quantities) and `t = blocks x block_time` the sampled time. The projected error of a
//! paper point is the quick run's error `e_quick sqrt(N_q t_q / (N_p t_p))`. Two theories
//! whose values differ by `Delta` are *resolved* by an error bar `e` when
//! `Delta >= 3 e` ([`RESOLVE_BARS`]): a measurement within 1.5 e of one theory is then at
//! least 1.5 e from the other. The issue asks for this wherever the theories differ by
//! more than 2 percent ([`SEPARATION`]) of their mean magnitude.

use super::engine::{Measurement, engine_for};
use super::sweep::{RunOutcome, cached_summary, fmt_duration};
use super::{Budget, Recipe, RunSpec, as_f64, expand};
use crate::report::{self, fmt_num};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// Relative spread of the compared theories above which the error bars must resolve them
/// (the 2 percent).
pub const SEPARATION: f64 = 0.02;

/// Error bars that resolve two theories: their spread is at least this many bars.
pub const RESOLVE_BARS: f64 = 3.0;

/// The sampling statistics `N x t` of a run config: `N` the mean particles per impurity
/// species (`species = true`) or the gas particles (`system.particles`), `t` the sampled
/// time `sampling.blocks x sampling.block_time` (the engines' defaults 20 and 50 when the
/// config omits them).
pub fn statistics(config: &toml::Table, species: bool) -> f64 {
    let get = |a: &str, b: &str| config.get(a).and_then(|t| t.get(b)).and_then(as_f64);
    let gas = get("system", "particles").unwrap_or(1.0);
    let n = if species {
        let per: Vec<f64> = config
            .get("impurity")
            .and_then(|v| v.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.get("particles").and_then(as_f64))
                    .collect()
            })
            .unwrap_or_default();
        if per.is_empty() {
            gas
        } else {
            per.iter().sum::<f64>() / per.len() as f64
        }
    } else {
        gas
    };
    let t =
        get("sampling", "blocks").unwrap_or(20.0) * get("sampling", "block_time").unwrap_or(50.0);
    n * t
}

/// Finish time of the last of `jobs` workers when the runs of `seconds` are handed out
/// longest first, each to the first free worker (the sweep runner's order).
pub fn makespan(seconds: &[f64], jobs: usize) -> f64 {
    let mut s: Vec<f64> = seconds.to_vec();
    s.sort_by(|a, b| b.total_cmp(a));
    let mut workers = vec![0.0f64; jobs.max(1)];
    for t in s {
        if let Some(w) = workers.iter_mut().min_by(|a, b| a.total_cmp(b)) {
            *w += t;
        }
    }
    workers.into_iter().fold(0.0, f64::max)
}

/// How the time of a run was estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeBasis {
    /// In the cache already: no time.
    Cached,
    /// Scaled from the measured time of its counterpart in the other budget.
    Measured,
    /// From the cost model and the throughput.
    Rate,
}

/// One run to do, with its expected wall time.
#[derive(Debug, Clone)]
pub struct RunTime {
    /// Run id.
    pub id: String,
    /// Engine.
    pub engine: String,
    /// Expected seconds (0 for cached runs).
    pub seconds: f64,
    /// How it was estimated.
    pub basis: TimeBasis,
}

/// One point of a figure with its projected error bar.
#[derive(Debug, Clone)]
pub struct ProjectedRow {
    /// Series label and the parameters that tell the point apart.
    pub point: String,
    /// The compared theory values (quantity, value), those that exist.
    pub theory: Vec<(String, f64)>,
    /// The quick run's measurement, if the cache has it.
    pub quick: Option<Measurement>,
    /// `sqrt(N_q t_q / (N_b t_b))`: projected error over quick error.
    pub factor: f64,
}

impl ProjectedRow {
    /// `max - min` of the theory values (0 with fewer than two).
    pub fn spread(&self) -> f64 {
        let (lo, hi) = self
            .theory
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, v)| {
                (l.min(*v), h.max(*v))
            });
        if self.theory.len() < 2 { 0.0 } else { hi - lo }
    }
    /// The spread relative to the mean magnitude of the theory values; 0 when the values
    /// agree to rounding (`spread <= 1e-9 (1 + mean)`, e.g. every theory's Lambda = 0 of
    /// an identical impurity).
    pub fn relative_spread(&self) -> f64 {
        let m = self.theory.iter().map(|(_, v)| v.abs()).sum::<f64>() / self.theory.len() as f64;
        let d = self.spread();
        if d > 1e-9 * (1.0 + m) { d / m } else { 0.0 }
    }
    /// The projected error bar of the budget.
    pub fn projected(&self) -> Option<f64> {
        self.quick
            .map(|m| m.error * self.factor)
            .filter(|e| e.is_finite())
    }
    /// Whether the theories must be resolved here (spread above [`SEPARATION`]).
    pub fn needs_resolution(&self) -> bool {
        self.relative_spread() > SEPARATION
    }
    /// Whether the projected error resolves the theories ([`RESOLVE_BARS`]), if known.
    pub fn resolved(&self) -> Option<bool> {
        self.projected().map(|e| self.spread() >= RESOLVE_BARS * e)
    }
}

/// The plan of one figure.
#[derive(Debug, Clone)]
pub struct FigurePlan {
    /// Recipe name.
    pub name: String,
    /// Distinct runs of the figure (those shared with an earlier figure are counted there).
    pub runs: Vec<RunTime>,
    /// Projected error bars per point (budget `paper` only; empty otherwise).
    pub rows: Vec<ProjectedRow>,
}

/// The plan of a reproduction.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Budget planned.
    pub budget: Budget,
    /// Workers.
    pub jobs: usize,
    /// Per figure.
    pub figures: Vec<FigurePlan>,
    /// Throughput (cost units per second per job) for runs without a timed counterpart,
    /// and where it comes from.
    pub rate: (f64, String),
    /// Expected wall time, seconds ([`makespan`]).
    pub seconds: f64,
}

impl Plan {
    /// All distinct runs.
    pub fn runs(&self) -> impl Iterator<Item = &RunTime> {
        self.figures.iter().flat_map(|f| f.runs.iter())
    }
}

fn other(budget: Budget) -> Budget {
    match budget {
        Budget::Quick => Budget::Paper,
        Budget::Paper => Budget::Quick,
    }
}

/// The runs of a series in `budget` beside their counterparts in the quick budget (the
/// grid and species are the same in every budget: the lists align).
fn paired(s: &super::SimulationSeries, budget: Budget) -> Result<Vec<(RunSpec, RunSpec)>, String> {
    let a = expand(s, budget)?;
    let b = expand(s, other(budget))?;
    Ok(a.into_iter().zip(b).collect())
}

/// Plan `recipes` for `budget` on `jobs` workers with the run cache `cache`.
pub fn plan(recipes: &[Recipe], budget: Budget, jobs: usize, cache: &Path) -> anyhow::Result<Plan> {
    let rate = match super::driver::measured_rate(cache) {
        Some((r, n)) => (
            r,
            match super::driver::measured_load(cache) {
                Some((l, k)) => format!(
                    "measured on {n} earlier run(s), mean load average {l:.1} over the {k} \
                     that recorded it"
                ),
                None => format!("measured on {n} earlier run(s)"),
            },
        ),
        None => (
            super::driver::ASSUMED_RATE,
            "assumed for a core of its own, no run timed yet".to_string(),
        ),
    };
    let mut seen = BTreeSet::new();
    let mut figures = Vec::new();
    for r in recipes {
        let mut runs = Vec::new();
        // Per quick run id: projected error over quick error for species and gas quantities.
        let mut factors: BTreeMap<String, (f64, f64)> = BTreeMap::new();
        let mut quick_outcomes: BTreeMap<String, RunOutcome> = BTreeMap::new();
        for s in &r.simulation {
            let pairs = paired(s, budget).map_err(|e| {
                crate::input_error(format!("recipe {}: series “{}”: {e}", r.name, s.label))
            })?;
            for (run, twin) in pairs {
                let cost = |c: &toml::Table| engine_for(&run.engine).map_or(1.0, |e| e.cost(c));
                let (quick, target) = match budget {
                    Budget::Quick => (&run, &run),
                    Budget::Paper => (&twin, &run),
                };
                let f = |species: bool| {
                    let species = species && !run.species.is_empty();
                    (statistics(&quick.config, species) / statistics(&target.config, species))
                        .sqrt()
                };
                factors.insert(quick.id.clone(), (f(true), f(false)));
                let qdir = cache.join(&quick.id);
                if let Some(summary) = cached_summary(&qdir) {
                    quick_outcomes.insert(
                        quick.id.clone(),
                        RunOutcome {
                            id: quick.id.clone(),
                            dir: qdir,
                            summary: Ok(summary),
                            cached: true,
                            seconds: 0.0,
                        },
                    );
                }
                if !seen.insert(run.id.clone()) {
                    continue;
                }
                let (seconds, basis) = if cached_summary(&cache.join(&run.id)).is_some() {
                    (0.0, TimeBasis::Cached)
                } else if let Some(t) = super::driver::quiet_seconds(&cache.join(&twin.id)) {
                    (
                        t * cost(&run.config) / cost(&twin.config).max(f64::MIN_POSITIVE),
                        TimeBasis::Measured,
                    )
                } else {
                    (cost(&run.config) / rate.0, TimeBasis::Rate)
                };
                runs.push(RunTime {
                    id: run.id.clone(),
                    engine: run.engine.clone(),
                    seconds,
                    basis,
                });
            }
        }
        let mut rows = Vec::new();
        if budget == Budget::Paper {
            let fd = report::build(r, Budget::Quick, &quick_outcomes);
            let labels = point_labels(&fd.table, r.simulation.len() > 1);
            for (row, point) in fd.table.iter().zip(labels) {
                let first = row.run.split_whitespace().next().unwrap_or_default();
                rows.push(ProjectedRow {
                    point,
                    theory: row
                        .theory
                        .iter()
                        .filter_map(|c| c.theory.as_ref().ok().map(|v| (c.quantity.clone(), *v)))
                        .collect(),
                    quick: row.sim.as_ref().ok().copied(),
                    factor: factors.get(first).map_or(f64::NAN, |&(sp, gas)| {
                        if super::engine::is_gas_quantity(&row.quantity) {
                            gas
                        } else {
                            sp
                        }
                    }),
                });
            }
        }
        figures.push(FigurePlan {
            name: r.name.clone(),
            runs,
            rows,
        });
    }
    let times: Vec<f64> = figures
        .iter()
        .flat_map(|f| f.runs.iter().map(|r| r.seconds))
        .filter(|s| *s > 0.0)
        .collect();
    Ok(Plan {
        budget,
        jobs,
        seconds: makespan(&times, jobs),
        figures,
        rate,
    })
}

/// Per table row: the series (when the figure has several) and the parameters that are
/// not the same in every row of the figure.
fn point_labels(table: &[report::TableRow], with_series: bool) -> Vec<String> {
    let split = |p: &str| -> Vec<String> { p.split(", ").map(String::from).collect() };
    let common: Vec<String> = match table.first() {
        Some(r0) => split(&r0.params)
            .into_iter()
            .filter(|t| table.iter().all(|r| split(&r.params).contains(t)))
            .collect(),
        None => Vec::new(),
    };
    table
        .iter()
        .map(|r| {
            let own: Vec<String> = split(&r.params)
                .into_iter()
                .filter(|t| !common.contains(t))
                .collect();
            let own = own.join(", ");
            match (with_series, own.is_empty()) {
                (true, true) => r.series.clone(),
                (true, false) => format!("{}: {own}", r.series),
                (false, _) => own,
            }
        })
        .collect()
}

/// The plan as text: one summary line, then per figure its runs and time and (budget
/// `paper`) the table of projected error bars with the unresolved points flagged.
pub fn render(plan: &Plan, load_now: Option<f64>) -> String {
    let mut out = String::new();
    let all: Vec<&RunTime> = plan.runs().collect();
    let todo = all.iter().filter(|r| r.basis != TimeBasis::Cached).count();
    let measured = all
        .iter()
        .filter(|r| r.basis == TimeBasis::Measured)
        .count();
    let cores = super::driver::cores();
    let now = match load_now {
        Some(l) => format!(
            "; about {} at the present load average {l:.1} on {cores} core(s)",
            fmt_duration(plan.seconds * super::driver::load_slowdown(l + plan.jobs as f64, cores))
        ),
        None => String::new(),
    };
    let _ = writeln!(
        out,
        "plan: {} recipe(s), {} distinct run(s), {todo} to run; budget {}; expected time {} \
         on {} job(s) with the machine to itself{now} ({measured} run(s) timed from their \
         counterpart's measured time x the cost ratio, {} from the cost model at {:.2e} \
         particle-mean-free-times/s per job, {})",
        plan.figures.len(),
        all.len(),
        plan.budget.name(),
        fmt_duration(plan.seconds),
        plan.jobs,
        todo - measured,
        plan.rate.0,
        plan.rate.1,
    );
    for f in &plan.figures {
        let secs: f64 = f.runs.iter().map(|r| r.seconds).sum();
        let n_todo = f
            .runs
            .iter()
            .filter(|r| r.basis != TimeBasis::Cached)
            .count();
        let _ = writeln!(
            out,
            "{}: {} run(s), {n_todo} to run, {} of run time",
            f.name,
            f.runs.len(),
            fmt_duration(secs)
        );
        if plan.budget != Budget::Paper || f.rows.is_empty() {
            continue;
        }
        if f.rows.iter().all(|r| r.quick.is_none()) {
            let _ = writeln!(
                out,
                "  (no quick run of {} in the cache: run `--budget quick` first for projected \
                 error bars)",
                f.name
            );
            continue;
        }
        let w = f
            .rows
            .iter()
            .map(|r| r.point.chars().count())
            .max()
            .unwrap_or(5)
            .max(5);
        // One table per run of rows with the same compared theories.
        let mut groups: Vec<(Vec<String>, Vec<&ProjectedRow>)> = Vec::new();
        for r in &f.rows {
            let names: Vec<String> = r.theory.iter().map(|(n, _)| n.clone()).collect();
            match groups.last_mut() {
                Some((n, g)) if *n == names => g.push(r),
                _ => groups.push((names, vec![r])),
            }
        }
        for (compare, rows) in groups {
            render_group(&mut out, &compare, &rows, w);
        }
    }
    out
}

/// The projected error bars of rows that compare the theories `compare`.
fn render_group(out: &mut String, compare: &[String], rows: &[&ProjectedRow], w: usize) {
    let mut head = format!("  {:<w$}", "point");
    for q in compare {
        let _ = write!(head, " {q:>12}");
    }
    let _ = write!(
        head,
        " {:>10} {:>10} {:>10} {:>8}",
        "|Δ theory|", "σ quick", "σ paper", "|Δ|/σ"
    );
    let _ = writeln!(out, "{head}");
    let (mut need, mut ok) = (0usize, 0usize);
    let mut worst: Option<(f64, String)> = None;
    for r in rows {
        let mut line = format!("  {:<w$}", r.point);
        for (_, v) in &r.theory {
            let _ = write!(line, " {:>12}", fmt_num(*v));
        }
        let e = r.projected();
        let ratio = e.map(|e| r.spread() / e);
        let _ = write!(
            line,
            " {:>10} {:>10} {:>10} {:>8}",
            fmt_num(r.spread()),
            r.quick.map_or("–".into(), |m| fmt_num(m.error)),
            e.map_or("–".into(), fmt_num),
            ratio.map_or("–".into(), |x| format!("{x:.1}"))
        );
        if r.needs_resolution() {
            need += 1;
            match r.resolved() {
                Some(true) => ok += 1,
                Some(false) => line.push_str("  NOT RESOLVED at 3σ"),
                None => line.push_str("  no quick error"),
            }
            if let Some(x) = ratio
                && worst.as_ref().is_none_or(|(w, _)| x < *w)
            {
                worst = Some((x, r.point.clone()));
            }
        } else if compare.len() > 1 {
            line.push_str("  (theories within 2%)");
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
    if compare.len() > 1 {
        let _ = write!(
            out,
            "  -> {need} of {} point(s) have {} more than 2% apart; {ok} of them resolved \
             (|Δ| >= 3σ) by the paper budget",
            rows.len(),
            compare.join(", ")
        );
        if let Some((x, p)) = worst {
            let _ = write!(out, "; tightest: {p} at {x:.1}σ");
            if x < RESOLVE_BARS {
                let _ = write!(
                    out,
                    " (needs {:.1}x the paper statistics)",
                    (RESOLVE_BARS / x).powi(2)
                );
            }
        }
        let _ = writeln!(out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn makespan_longest_first() {
        assert_eq!(makespan(&[], 2), 0.0);
        assert_eq!(makespan(&[3.0, 1.0, 1.0, 1.0], 2), 3.0);
        assert_eq!(makespan(&[2.0, 2.0, 2.0], 1), 6.0);
        assert_eq!(makespan(&[5.0, 4.0, 3.0, 3.0], 2), 8.0);
    }

    #[test]
    fn statistics_of_species_and_gas() {
        let c: toml::Table = toml::from_str(
            "system = { particles = 1000 }\nsampling = { blocks = 10, block_time = 2.0 }\n\
             impurity = [{ particles = 10 }, { particles = 30 }]",
        )
        .unwrap();
        assert_eq!(statistics(&c, true), 20.0 * 20.0);
        assert_eq!(statistics(&c, false), 1000.0 * 20.0);
    }

    #[test]
    fn resolution_of_two_theories() {
        let row = |e: f64| ProjectedRow {
            point: "mu = 2".into(),
            theory: vec![("chi_II".into(), 1.116), ("chi_I".into(), 1.170)],
            quick: Some(Measurement {
                value: 1.1,
                error: e,
            }),
            factor: 0.5,
        };
        assert!((row(0.01).spread() - 0.054).abs() < 1e-12);
        assert!(row(0.01).needs_resolution());
        assert_eq!(row(0.01).resolved(), Some(true)); // 0.054 >= 3 x 0.005
        assert_eq!(row(0.04).resolved(), Some(false)); // 0.054 < 3 x 0.02
        let zero = ProjectedRow {
            theory: vec![
                ("Lambda_first".into(), 3e-17),
                ("Lambda_second".into(), -2e-16),
            ],
            ..row(0.01)
        };
        assert!(!zero.needs_resolution());
    }
}
