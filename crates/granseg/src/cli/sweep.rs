//! `granseg sweep sweep.toml [--budget quick|paper] [--jobs N] [--out DIR]`: a user-defined
//! grid of runs in the recipe format (`recipes/*.toml`, see `granseg::recipes`), with the
//! same run cache, figures, CSV and report as `granseg reproduce`.

use crate::recipes::driver::{self, ReproduceOptions};
use crate::recipes::{Budget, Recipe};
use std::path::PathBuf;

/// Arguments of `granseg sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The sweep file (recipe format, version = 1).
    pub file: PathBuf,
    /// Which budget table of the file to apply.
    #[arg(long, value_enum, default_value = "quick")]
    pub budget: Budget,
    /// Runs executed in parallel.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Output directory.
    #[arg(long, default_value = "granseg-sweep")]
    pub out: PathBuf,
    /// Run cache directory (default `<out>/runs`).
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Print the plan and the expected time, run nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// Run `granseg sweep`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.jobs == 0 {
        return Err(crate::input_error("--jobs = 0: must be at least 1"));
    }
    let recipe = Recipe::load(&args.file).map_err(crate::input_error)?;
    let cache = args.cache.clone().unwrap_or_else(|| args.out.join("runs"));
    let recipes = vec![recipe];
    super::reproduce::print_plan(&recipes, args.budget, args.jobs, &cache)?;
    if args.dry_run {
        return Ok(());
    }
    let opts = ReproduceOptions::command_line(args.budget, args.jobs, args.out.clone(), cache);
    let rep = driver::reproduce(&recipes, &super::reproduce::engines(args.jobs)?, &opts)?;
    super::reproduce::print_outputs(&rep);
    Ok(())
}
