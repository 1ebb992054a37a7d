//! `granseg reproduce <figure>... | all --budget quick|paper [--jobs N] [--out DIR]`:
//! redraw the paper's figures from fresh runs (theory + simulations of the recipes),
//! with `<figure>.svg`, `<figure>.png`, `<figure>.csv`, `report.md` and `report.html`
//! in the output directory. Finished runs are cached under `<out>/runs/` by the hash of
//! their effective config: a rerun skips them, an interrupted reproduction resumes.

use crate::recipes::driver::{self, ReproduceOptions};
use crate::recipes::sweep::fmt_duration;
use crate::recipes::{Budget, Recipe};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `granseg reproduce`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Figures to reproduce (fig2a, fig2b, fig3, fig4, fig5, lambda_dilute, p0yy_case2)
    /// or `all`.
    #[arg(required = true)]
    pub figures: Vec<String>,
    /// Run sizes: `quick` (all figures in minutes) or `paper` (paper-quality error bars).
    #[arg(long, value_enum, default_value = "quick")]
    pub budget: Budget,
    /// Runs executed in parallel.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Output directory.
    #[arg(long, default_value = "granseg-reproduce")]
    pub out: PathBuf,
    /// Run cache directory (default `<out>/runs`).
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Directory of recipe files (default: `./recipes` if it exists, else the built-in copies).
    #[arg(long)]
    pub recipes: Option<PathBuf>,
    /// Theory only: skip the simulations.
    #[arg(long)]
    pub theory_only: bool,
    /// Print the plan and the expected time, run nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Redraw the figures and reports from the runs already in the cache; run nothing
    /// (runs not in the cache are reported as missing).
    #[arg(long, conflicts_with = "theory_only")]
    pub from_cache: bool,
}

/// The engine of `--from-cache`: every run that is not in the cache fails with this
/// message, so nothing is simulated.
struct CacheOnly(String);

impl crate::recipes::engine::Engine for CacheOnly {
    fn name(&self) -> &str {
        &self.0
    }
    fn run(
        &self,
        _config: &toml::Table,
        _dir: &std::path::Path,
    ) -> anyhow::Result<serde_json::Value> {
        anyhow::bail!("not in the run cache (--from-cache: nothing is simulated)")
    }
}

/// The recipes named on the command line.
pub fn select(all: Vec<Recipe>, names: &[String]) -> anyhow::Result<Vec<Recipe>> {
    if names.iter().any(|n| n == "all") {
        return Ok(all);
    }
    let mut out = Vec::new();
    for n in names {
        match all.iter().find(|r| &r.name == n) {
            Some(r) => out.push(r.clone()),
            None => {
                return Err(crate::input_error(format!(
                    "unknown figure `{n}`: valid are {} or all",
                    all.iter()
                        .map(|r| r.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
    }
    Ok(out)
}

/// Load the recipes: `--recipes DIR`, else `./recipes`, else the built-in copies.
pub fn load_recipes(dir: Option<&PathBuf>) -> anyhow::Result<Vec<Recipe>> {
    let local = PathBuf::from("recipes");
    let dir = dir
        .cloned()
        .or_else(|| (local.is_dir() && local.join("fig2a.toml").exists()).then_some(local));
    match dir {
        Some(d) => crate::recipes::load_dir(&d).map_err(crate::input_error),
        None => driver::builtin_recipes().map_err(crate::input_error),
    }
}

/// Print the plan ([`crate::recipes::plan`]): runs per recipe, the expected time from the
/// measured time of the runs' counterparts in the cache, and for the paper budget the
/// projected error bars beside the spread of the compared theories.
pub fn print_plan(
    recipes: &[Recipe],
    budget: Budget,
    jobs: usize,
    cache: &std::path::Path,
) -> anyhow::Result<()> {
    let p = crate::recipes::plan::plan(recipes, budget, jobs, cache)?;
    eprint!(
        "{}",
        crate::recipes::plan::render(&p, driver::load_average())
    );
    Ok(())
}

/// The engines by name: DSMC as child processes of this executable, one thread per run
/// when `jobs` runs share the cores.
pub fn engines(
    jobs: usize,
) -> anyhow::Result<BTreeMap<String, Box<dyn crate::recipes::engine::Engine>>> {
    let exe = std::env::current_exe()?;
    let threads = (driver::cores() / jobs.max(1)).max(1);
    Ok(crate::recipes::engine::engines(exe, Some(threads)))
}

/// Run `granseg reproduce`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.jobs == 0 {
        return Err(crate::input_error("--jobs = 0: must be at least 1"));
    }
    let recipes = select(load_recipes(args.recipes.as_ref())?, &args.figures)?;
    let cache = args.cache.clone().unwrap_or_else(|| args.out.join("runs"));
    if !args.theory_only && !args.from_cache {
        print_plan(&recipes, args.budget, args.jobs, &cache)?;
    }
    if args.dry_run {
        return Ok(());
    }
    let opts = ReproduceOptions {
        theory_only: args.theory_only,
        ..ReproduceOptions::command_line(args.budget, args.jobs, args.out.clone(), cache)
    };
    let engines = if args.from_cache {
        crate::recipes::engine::ENGINES
            .iter()
            .map(|n| {
                let e: Box<dyn crate::recipes::engine::Engine> = Box::new(CacheOnly(n.to_string()));
                (n.to_string(), e)
            })
            .collect()
    } else {
        engines(args.jobs)?
    };
    let rep = driver::reproduce(&recipes, &engines, &opts)?;
    print_outputs(&rep);
    Ok(())
}

/// Print the files a reproduction wrote, one line per figure, then the report.
/// Shared by `granseg reproduce` and `granseg sweep`.
pub(crate) fn print_outputs(rep: &driver::Reproduction) {
    for (fd, files) in &rep.figures {
        println!(
            "{}: {}, {}, {}",
            fd.recipe.name,
            files.svg.display(),
            files.png.display(),
            files.csv.display()
        );
    }
    println!(
        "report: {} and {} ({})",
        rep.report_md.display(),
        rep.report_html.display(),
        fmt_duration(rep.seconds)
    );
}
