//! `granseg dsmc`: DSMC runs of the slab from a TOML config.
//!
//! * `granseg dsmc run CONFIG [--out DIR] [--seed N] [--threads N] [--force]`
//!   runs a config into a run directory ([`crate::run::RunDir`]);
//! * `granseg dsmc run --resume DIR [--threads N]` continues an interrupted
//!   run from its checkpoint (the same numbers as an uninterrupted run);
//! * `granseg dsmc check CONFIG` parses and validates a config and prints the
//!   effective config and the warnings.
//!
//! Bad input (unknown keys, wrong types, values out of range) exits with code
//! 2 and a message naming the key, the value and what is allowed.

mod config;
mod sim;
mod summary;

pub use config::{DsmcRunConfig, OutputSection, RunSection};
pub use sim::DsmcSim;

use crate::run::driver::{Checkpoint, read_checkpoint};
use crate::run::{DriverState, Outcome, RunControl, RunDir, drive};
use anyhow::{Context, Result};
use granseg_dsmc::{Dsmc, DsmcState};
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `granseg dsmc`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Run a DSMC simulation (or resume one) into a run directory.
    Run(RunArgs),
    /// Parse and validate a config; print the effective config and warnings.
    Check(CheckArgs),
}

/// Arguments of `granseg dsmc run`.
#[derive(clap::Args, Debug, Clone)]
pub struct RunArgs {
    /// The TOML config (not with --resume).
    pub config: Option<PathBuf>,
    /// Run directory (default: [output].directory, else runs/<config name>-seed<seed>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the interrupted run in this directory.
    #[arg(long, conflicts_with_all = ["config", "out", "seed", "force"])]
    pub resume: Option<PathBuf>,
    /// Master seed (overrides [run].seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Overwrite a run directory that already holds a run.
    #[arg(long)]
    pub force: bool,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
    /// Act as if Ctrl-C was pressed after this many steps (tests).
    #[arg(long, hide = true)]
    pub interrupt_after_steps: Option<u64>,
}

/// Arguments of `granseg dsmc check`.
#[derive(clap::Args, Debug, Clone)]
pub struct CheckArgs {
    /// The TOML config.
    pub config: PathBuf,
}

/// Run `granseg dsmc`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Run(a) => run_command(a),
        Command::Check(a) => check_command(a),
    }
}

/// Read, parse and validate a config file; returns it with its warnings.
pub fn load_config(path: &std::path::Path) -> Result<(DsmcRunConfig, Vec<String>)> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| crate::input_error(format!("cannot read config {}: {e}", path.display())))?;
    let cfg = DsmcRunConfig::parse(&text, &path.display().to_string())?;
    let warnings = cfg.validate()?;
    Ok((cfg, warnings))
}

fn check_command(a: CheckArgs) -> Result<()> {
    let (cfg, warnings) = load_config(&a.config)?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    print!("{}", cfg.effective()?.to_toml()?);
    Ok(())
}

fn run_command(a: RunArgs) -> Result<()> {
    // Ctrl-C from here on writes a checkpoint instead of killing the process.
    crate::run::interrupt::install();
    let threads = a.threads;
    if let Some(t) = threads
        && !(1..=1024).contains(&t)
    {
        return Err(crate::input_error(format!(
            "invalid --threads = {t}: must be an integer from 1 to 1024"
        )));
    }
    // Set up: fresh run or resume.
    let (cfg, warnings, dir, sim, driver) = match &a.resume {
        Some(dir) => {
            let rd = RunDir::new(dir);
            if !rd.checkpoint().exists() {
                return Err(crate::input_error(format!(
                    "--resume {}: no checkpoint.json there (not a run directory, or the run \
                     never started)",
                    dir.display()
                )));
            }
            let (cfg, warnings) = load_config(&rd.config())?;
            let cp: Checkpoint<DsmcState> = read_checkpoint(&rd.checkpoint(), "dsmc")?;
            if cp.state.config != cfg.engine() {
                return Err(crate::input_error(format!(
                    "{}: the engine tables differ from the checkpoint's; restore the file or \
                     start a new run",
                    rd.config().display()
                )));
            }
            let engine = Dsmc::from_state(cp.state).context("restoring the checkpoint")?;
            let mut driver = cp.driver;
            driver.sessions += 1;
            (cfg, warnings, rd, DsmcSim { engine }, driver)
        }
        None => {
            let path = a.config.as_ref().ok_or_else(|| {
                crate::input_error("granseg dsmc run: give a config file or --resume DIR")
            })?;
            let (mut cfg, warnings) = load_config(path)?;
            if let Some(s) = a.seed {
                cfg.run.seed = s;
            }
            if let Some(t) = threads {
                cfg.run.threads = Some(t);
            }
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "dsmc".into());
            let root = a
                .out
                .clone()
                .or_else(|| cfg.output.directory.clone())
                .unwrap_or_else(|| PathBuf::from(format!("runs/{stem}-seed{}", cfg.run.seed)));
            cfg.output.directory = Some(root.clone());
            let cfg = cfg.effective()?;
            let rd = RunDir::new(root);
            rd.create_fresh(a.force)?;
            crate::run::write_atomic(&rd.config(), cfg.to_toml()?.as_bytes())?;
            let engine = Dsmc::new(&cfg.engine(), cfg.run.seed).map_err(crate::input_error)?;
            let sim = DsmcSim { engine };
            let driver = DriverState::new(&sim);
            (cfg, warnings, rd, sim, driver)
        }
    };
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let nthreads = threads.or(cfg.run.threads);
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = nthreads {
        pool = pool.num_threads(t);
    }
    let pool = pool.build().context("starting the worker threads")?;
    let ctl = RunControl {
        checkpoint: dir.checkpoint(),
        checkpoint_every: (cfg.run.checkpoint_minutes > 0.0)
            .then(|| Duration::from_secs_f64(cfg.run.checkpoint_minutes * 60.0)),
        stop_after_steps: a.interrupt_after_steps,
        quiet: a.quiet,
        line_every: Duration::from_secs_f64(cfg.output.progress_seconds),
    };
    let (mut sim, mut driver) = (sim, driver);
    if !a.quiet {
        let dv = sim.engine.derived();
        eprintln!(
            "granseg dsmc run: d = {}, {} gas particles, h = {:.2} mean free paths, {} cells, \
             dt = {:.4} mean free times, {} blocks; run directory {}",
            dv.d,
            dv.n_gas,
            dv.h / dv.mean_free_path,
            dv.cells,
            dv.dt / dv.mean_free_time,
            cfg.sampling.blocks,
            dir.root.display()
        );
    }
    let outcome = pool.install(|| drive(&mut sim, &mut driver, &ctl))?;
    match outcome {
        Outcome::Interrupted(st) => {
            eprintln!(
                "interrupted at step {} (t = {:.1} mean free times, {} of {} blocks); checkpoint \
                 written to {}; continue with: granseg dsmc run --resume {}",
                st.steps,
                sim.engine.time() / sim.engine.derived().mean_free_time,
                driver.series.blocks.len(),
                cfg.sampling.blocks,
                dir.checkpoint().display(),
                dir.root.display()
            );
            Ok(())
        }
        Outcome::Finished(st) => {
            dir.write_profiles(&driver.series)?;
            let threads_used = pool.current_num_threads();
            let s = summary::build(&cfg, &sim, &driver, &st, &warnings, threads_used)?;
            crate::run::write_json_atomic(&dir.summary(), &s.json)?;
            if !a.quiet {
                for line in &s.lines {
                    eprintln!("{line}");
                }
                eprintln!("results in {}", dir.root.display());
            }
            Ok(())
        }
    }
}
