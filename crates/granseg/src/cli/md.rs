//! `granseg md`: event-driven molecular dynamics.
//!
//! * `granseg md run config.toml [--out DIR] [--force] [--quiet] [--threads N]`:
//!   a run in a run directory (config, checkpoint, blocks, profiles, summary),
//!   driven by the shared driver of [`crate::run`] (transient, sampling
//!   blocks, progress, Ctrl-C checkpoint). The transient ends at the first
//!   steady monitor interval after `sampling.transient`
//!   ([`granseg_md::System::steady_state`], the DSMC test; Case II wall
//!   speeds found by feedback are frozen then), or at `sampling.transient_max`.
//!   The summary has the measured quantities with their block error bars
//!   (`measured.thermal_conductivity_lambda_star.md`, impurity `chi` and
//!   `Lambda`, ...) in the layout of `granseg dsmc run`, with the theory
//!   beside them.
//! * `granseg md run --resume DIR`: continue an interrupted run.
//! * `granseg md check config.toml`: validate a config and print the derived
//!   box, cells and time scales.
//! * `granseg md bench [--n N] [--phi PHI] [--alpha A]`: events per second
//!   and bytes per particle in a periodic box.
//!
//! The config has the tables of [`granseg_md::setup::Setup`] (`[system]`,
//! `[[impurity]]`, `[walls.lower]`, `[walls.upper]`, `[drive]`,
//! `[numerics]`, `[sampling]`). One driver step is one initial mean free time
//! of simulated time.

use crate::run::driver::{Checkpoint, read_checkpoint};
use crate::run::{DriverState, Outcome, RunControl, RunDir, Simulation, drive, write_json_atomic};
use anyhow::{Context, Result};
use granseg_analysis::profile::{BlockProfile, ProfileSeries};
use granseg_md::{MdError, Setup, State, System};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Arguments of `granseg md`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Run MD from a TOML config (or resume a run directory).
    Run {
        /// The config file (not needed with --resume).
        config: Option<PathBuf>,
        /// Output run directory (default: the config name without extension).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the interrupted run in this directory.
        #[arg(long)]
        resume: Option<PathBuf>,
        /// Overwrite an existing run directory.
        #[arg(long)]
        force: bool,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Wall-clock seconds between periodic checkpoints.
        #[arg(long, default_value_t = 300.0)]
        checkpoint_every: f64,
        /// Worker threads (accepted for the sweep runner; the MD engine is serial).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Validate a config and print the derived quantities.
    Check {
        /// The config file.
        config: PathBuf,
    },
    /// Events per second and bytes per particle, periodic box of spheres.
    Bench {
        /// Number of particles.
        #[arg(long, default_value_t = 100_000)]
        n: usize,
        /// Packing fraction.
        #[arg(long, default_value_t = 0.1)]
        phi: f64,
        /// Restitution (below 1: white-noise heated with local balance).
        #[arg(long, default_value_t = 1.0)]
        alpha: f64,
        /// Events to time.
        #[arg(long, default_value_t = 5_000_000)]
        events: u64,
    },
}

/// Parse and validate a config file.
pub fn read_setup(path: &std::path::Path) -> Result<Setup> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading config {}", path.display()))
        .map_err(crate::input_error)?;
    let setup: Setup = toml::from_str(&text)
        .map_err(|e| crate::input_error(format!("{}: {e}", path.display())))?;
    setup.validate().map_err(crate::input_error)?;
    Ok(setup)
}

/// The engine for either dimension.
#[derive(Debug, Clone)]
pub enum Engine {
    /// Disks.
    Two(System<2>),
    /// Spheres.
    Three(System<3>),
}

macro_rules! with {
    ($e:expr, $s:ident => $body:expr) => {
        match $e {
            Engine::Two($s) => $body,
            Engine::Three($s) => $body,
        }
    };
}

impl Engine {
    /// Build from a setup.
    pub fn new(setup: &Setup) -> std::result::Result<Self, MdError> {
        Ok(match setup.system.d {
            2 => Engine::Two(System::<2>::new(setup)?),
            _ => Engine::Three(System::<3>::new(setup)?),
        })
    }
    fn from_state(st: &State) -> std::result::Result<Self, MdError> {
        Ok(match st.d {
            2 => Engine::Two(System::<2>::from_state(st)?),
            _ => Engine::Three(System::<3>::from_state(st)?),
        })
    }
}

/// `granseg md run` as a [`Simulation`] of the shared driver: one step is
/// one initial mean free time.
pub struct MdSim {
    eng: Engine,
    st: MdRunState,
    error: Option<MdError>,
}

/// Driver-side state of an MD run (serialised in checkpoints).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MdRunState {
    steps: u64,
    block_start: u64,
    sampling: bool,
}

/// Checkpointed state: the engine and the driver-side counters.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MdCheckpoint {
    engine: State,
    run: MdRunState,
}

impl MdSim {
    fn setup(&self) -> &Setup {
        with!(&self.eng, s => s.setup())
    }
    fn tau(&self) -> f64 {
        with!(&self.eng, s => s.mean_free_time())
    }
}

impl Simulation for MdSim {
    type State = MdCheckpoint;
    fn engine(&self) -> &'static str {
        "md"
    }
    fn state(&self) -> MdCheckpoint {
        MdCheckpoint {
            engine: with!(&self.eng, s => s.state()),
            run: self.st.clone(),
        }
    }
    fn step(&mut self) {
        if self.error.is_none() {
            let tau = self.tau();
            let t = (self.st.steps + 1) as f64 * tau;
            if let Err(e) = with!(&mut self.eng, s => s.run_until(t)) {
                self.error = Some(e);
            }
        }
        self.st.steps += 1;
    }
    fn steps(&self) -> u64 {
        self.st.steps
    }
    fn time_mft(&self) -> f64 {
        self.st.steps as f64
    }
    fn collisions(&self) -> u64 {
        with!(&self.eng, s => s.counters().gas_gas)
    }
    fn transient_done(&self) -> bool {
        self.error.is_some() || with!(&self.eng, s => s.steady_state().steady)
    }
    fn transient_steps_estimate(&self) -> u64 {
        self.setup().sampling.transient.ceil() as u64
    }
    fn start_sampling(&mut self) -> serde_json::Value {
        let (steady, feedback) =
            with!(&self.eng, s => (s.steady_state(), s.wall_feedback_active()));
        with!(&mut self.eng, s => s.start_sampling());
        self.st.sampling = true;
        self.st.block_start = self.st.steps;
        let [lo, up] = with!(&self.eng, s => s.wall_speeds());
        let history = with!(&self.eng, s => s.monitor_history().to_vec());
        let tail = &history[history.len().saturating_sub(10)..];
        serde_json::json!({
            "transient_mean_free_times": self.st.steps,
            "steady_state": steady,
            "wall_speeds": { "lower": lo, "upper": up, "found_by_feedback": feedback },
            "monitor_intervals": history.len(),
            "monitor_last": tail,
        })
    }
    fn steps_per_block(&self) -> u64 {
        self.setup().sampling.block_time.ceil().max(1.0) as u64
    }
    fn block_complete(&self) -> bool {
        self.error.is_some() || self.st.steps - self.st.block_start >= self.steps_per_block()
    }
    fn take_block(&mut self) -> BlockProfile {
        self.st.block_start = self.st.steps;
        with!(&mut self.eng, s => {
            s.end_block();
            let series = s.take_series();
            series.and_then(|mut x| x.blocks.pop()).unwrap_or_default()
        })
    }
    fn blocks_wanted(&self) -> usize {
        self.setup().sampling.blocks
    }
    fn empty_series(&self) -> ProfileSeries {
        with!(&mut self.eng.clone(), s => {
            s.start_sampling();
            s.take_series().unwrap_or_default()
        })
    }
}

/// Run `granseg md`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Check { config } => {
            let setup = read_setup(&config)?;
            let eng = Engine::new(&setup).map_err(crate::input_error)?;
            with!(&eng, s => {
                println!("particles: {}", s.len());
                println!("box lengths: {:?}", s.box_lengths());
                println!("cells: {:?}", s.cells());
                println!("initial Enskog mean free time: {:.6}", s.mean_free_time());
                println!("bytes per particle: {:.1}", s.bytes_per_particle());
                s.validate().map_err(|e| anyhow::anyhow!(e))?;
            });
            Ok(())
        }
        Command::Bench {
            n,
            phi,
            alpha,
            events,
        } => bench(n, phi, alpha, events),
        Command::Run {
            config,
            out,
            resume,
            force,
            quiet,
            checkpoint_every,
            threads,
        } => {
            if let Some(t) = threads
                && !(1..=1024).contains(&t)
            {
                return Err(crate::input_error(format!(
                    "invalid --threads = {t}: must be an integer from 1 to 1024"
                )));
            }
            crate::run::interrupt::install();
            let ctl = |dir: &RunDir| RunControl {
                checkpoint: dir.checkpoint(),
                checkpoint_every: Some(Duration::from_secs_f64(checkpoint_every.max(1.0))),
                stop_after_steps: None,
                quiet,
                line_every: Duration::from_secs(10),
            };
            let (dir, mut sim, mut driver) = if let Some(root) = resume {
                let dir = RunDir::new(root);
                let cp: Checkpoint<MdCheckpoint> = read_checkpoint(&dir.checkpoint(), "md")?;
                let eng = Engine::from_state(&cp.state.engine).map_err(crate::input_error)?;
                let mut driver = cp.driver;
                driver.sessions += 1;
                (
                    dir,
                    MdSim {
                        eng,
                        st: cp.state.run,
                        error: None,
                    },
                    driver,
                )
            } else {
                let Some(config) = config else {
                    return Err(crate::input_error(
                        "granseg md run: give a config file or --resume DIR",
                    ));
                };
                let setup = read_setup(&config)?;
                let dir = RunDir::new(out.unwrap_or_else(|| config.with_extension("")));
                dir.create_fresh(force)?;
                crate::run::write_atomic(
                    &dir.config(),
                    toml::to_string(&setup)
                        .context("serialising config")?
                        .as_bytes(),
                )?;
                let eng = Engine::new(&setup).map_err(crate::input_error)?;
                let sim = MdSim {
                    eng,
                    st: MdRunState {
                        steps: 0,
                        block_start: 0,
                        sampling: false,
                    },
                    error: None,
                };
                let driver = DriverState::new(&sim);
                (dir, sim, driver)
            };
            let t0 = Instant::now();
            let outcome = drive(&mut sim, &mut driver, &ctl(&dir))?;
            if let Some(e) = sim.error.take() {
                return Err(anyhow::anyhow!(e).context("MD run stopped"));
            }
            let wall = t0.elapsed().as_secs_f64();
            match outcome {
                Outcome::Finished(st) => {
                    dir.write_profiles(&driver.series)?;
                    let (summary, lines) = build_summary(&sim, &driver, &st, wall);
                    write_json_atomic(&dir.summary(), &summary)?;
                    if !quiet {
                        for l in &lines {
                            eprintln!("{l}");
                        }
                    }
                    eprintln!("md run finished: {}", dir.root.display());
                }
                Outcome::Interrupted(_) => eprintln!(
                    "md run interrupted; checkpoint written; continue with: granseg md run --resume {}",
                    dir.root.display()
                ),
            }
            Ok(())
        }
    }
}

fn est(e: Option<granseg_analysis::Estimate>) -> serde_json::Value {
    match e {
        Some(e) => serde_json::json!({ "value": e.value, "error": e.error }),
        None => serde_json::Value::Null,
    }
}

fn fmt_est(e: Option<granseg_analysis::Estimate>) -> String {
    e.map_or("n/a".into(), |e| {
        format!("{:.4} +- {:.4}", e.value, e.error)
    })
}

/// `summary.json` of a finished run: parameters, the transient, every
/// measured quantity with its error bar from the sampled blocks (the shared
/// slab analysis [`granseg_analysis::analyze`], dilute gas units) and the
/// theory beside it (Case I for the thermostat, Case II for sheared walls), in
/// the layout of `granseg dsmc run` (values under `md`).
fn build_summary(
    sim: &MdSim,
    driver: &DriverState,
    stats: &crate::run::RunStats,
    wall: f64,
) -> (serde_json::Value, Vec<String>) {
    use granseg_analysis::{AnalysisOptions, analyze};
    use granseg_md::setup::DriveKind;
    use granseg_theory::prediction::{Case, predict};
    use serde_json::json;
    let setup = sim.setup().clone();
    let d = setup.system.d;
    let dim = if d == 2 {
        granseg_core::Dimension::Two
    } else {
        granseg_core::Dimension::Three
    };
    let mut lines = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let periodic = setup.walls.is_none();
    let analysis = if periodic {
        None
    } else {
        match analyze(&driver.series, &AnalysisOptions::dilute(dim)) {
            Ok(a) => Some(a),
            Err(e) => {
                notes.push(format!("analysis failed: {e}"));
                None
            }
        }
    };
    let case = match setup.drive.kind {
        DriveKind::WhiteNoise => Some(Case::I),
        DriveKind::CaseIi => Some(Case::II),
        DriveKind::None => None,
    };
    let alpha = setup.system.alpha;
    let gas_theory = case.and_then(|c| {
        let m = granseg_core::Mechanics::new(d, alpha, alpha, 1.0, 1.0).ok()?;
        predict(&m, c, 0.0).ok()
    });
    let lambda_theory = gas_theory.as_ref().and_then(|p| match case {
        Some(Case::I) => Some(p.lambda_star_ns),
        Some(Case::II) => p.lambda_star_grad,
        None => None,
    });
    let mut impurities = Vec::new();
    for (k, imp) in setup.impurity.iter().enumerate() {
        let ia = analysis
            .as_ref()
            .and_then(|a| a.impurities.iter().find(|i| i.species == k));
        let lam = ia.and_then(|i| i.thermal_diffusion.as_ref().map(|t| t.lambda));
        let chi = ia.and_then(|i| i.temperature_ratio.map(|t| t.chi));
        let p = case.and_then(|c| {
            let m = granseg_core::Mechanics::new(d, alpha, imp.alpha0, imp.mu, imp.omega).ok()?;
            predict(&m, c, 0.0).ok()
        });
        lines.push(format!(
            "impurity {k} (mu = {}, omega = {}, alpha0 = {}): Lambda = {}, chi = {}",
            imp.mu,
            imp.omega,
            imp.alpha0,
            fmt_est(lam),
            fmt_est(chi)
        ));
        impurities.push(json!({
            "species": k,
            "mu": imp.mu, "omega": imp.omega, "alpha0": imp.alpha0, "particles": imp.number,
            "Lambda": {
                "md": est(lam),
                "theory": p.as_ref().map(crate::report::lambda_theory_json),
            },
            "chi": {
                "md": est(chi),
                "theory": p.as_ref().map(crate::report::chi_theory_json),
            },
        }));
    }
    let lambda_star = analysis.as_ref().and_then(|a| a.thermal_conductivity);
    let a_star = analysis
        .as_ref()
        .and_then(|a| a.shear_rate.as_ref().map(|f| f.slope));
    let (u_lo, u_up, feedback, tc, counters, h, tau, time, bpp) = with!(&sim.eng, s => {
        let [lo, up] = s.wall_speeds();
        (lo, up, s.wall_speeds_from_feedback(), s.tc_fraction(), *s.counters(),
         s.homogeneous(), s.mean_free_time(), s.time(), s.bytes_per_particle())
    });
    // Case II: the bulk energy balance of every sampling block (the
    // controller's window) and the wall-speed search
    let balances: Vec<_> = with!(&sim.eng, s => driver
        .series
        .blocks
        .iter()
        .filter_map(|b| s.bulk_balance(b))
        .collect());
    let block_est = |f: &dyn Fn(&granseg_analysis::shear_control::BulkBalance) -> f64| {
        let x: Vec<f64> = balances.iter().map(f).filter(|v| v.is_finite()).collect();
        granseg_analysis::stats::block_mean(&x).ok()
    };
    let dq_rel = block_est(&|b| b.relative_heat_flux_change());
    let shear_control = with!(&sim.eng, s => s.shear_control().map(|c| json!({
        "phase": c.phase,
        "holds": c.holds,
        "response": c.response,
        "settings_mean_free_times": {
            "relax_time": c.settings.relax_time / tau,
            "hold_time": c.settings.hold_time / tau,
            "tol": c.settings.tol,
        },
    })));
    if setup.drive.kind == DriveKind::CaseIi && dq_rel.is_some() {
        lines.push(format!(
            "bulk balance over the sampling blocks: (q_y(top) - q_y(bottom))/D_w = {}",
            fmt_est(dq_rel)
        ));
    }
    if !periodic {
        lines.push(format!(
            "lambda* = {} (theory {}), a* = {}, wall speeds U- = {u_lo:.5}, U+ = {u_up:.5}",
            fmt_est(lambda_star),
            lambda_theory.map_or("n/a".into(), |x| format!("{x:.4}")),
            fmt_est(a_star),
        ));
    }
    if let Some(a) = &analysis {
        for n in &a.notes {
            lines.push(format!("note: {n}"));
        }
    }
    let json = json!({
        "granseg_version": env!("CARGO_PKG_VERSION"),
        "engine": "md",
        "seed": setup.system.seed,
        "status": "finished",
        "setup": setup,
        "transient": driver.transient,
        "wall_speeds": { "lower": u_lo, "upper": u_up, "found_by_feedback": feedback },
        "shear_control": shear_control,
        "measured": {
            "impurities": impurities,
            "shear_rate_a_star": { "md": est(a_star) },
            "thermal_conductivity_lambda_star": { "md": est(lambda_star), "theory": lambda_theory },
            "bulk_density": est(analysis.as_ref().and_then(|a| a.bulk_density)),
            "bulk_balance": (setup.drive.kind == DriveKind::CaseIi).then(|| json!({
                "heat_flux_change_over_dissipation": est(dq_rel),
                "heating_over_dissipation": est(block_est(&|b| b.ratio())),
                "blocks": balances.len(),
            })),
            "bulk_temperature": est(analysis.as_ref().and_then(|a| a.bulk_temperature)),
            "checks": analysis.as_ref().map(|a| json!({
                "qy_uniform": a.heat_flux.as_ref().map(|u| u.uniform),
                "Pyy_uniform": a.normal_stress.as_ref().map(|u| u.uniform),
                "temperature_drift_per_block": est(a.temperature_drift),
            })),
        },
        "analysis": analysis,
        "notes": notes,
        "final_state": {
            "time": time,
            "temperature": h.temperature,
            "impurity_temperature": h.impurity_temperature,
            "a2": h.a2,
        },
        "run": {
            "wall_seconds": stats.wall_seconds,
            "session_wall_seconds": wall,
            "sessions": stats.sessions,
            "steps": stats.steps,
            "simulated_time": time,
            "mean_free_time": tau,
            "simulated_mean_free_times": time / tau,
            "counters": counters,
            "tc_fraction": tc,
            "events_per_second": counters.events() as f64 / stats.wall_seconds.max(1e-9),
            "bytes_per_particle": bpp,
        },
    });
    (json, lines)
}

/// CPU time of this thread in seconds (Linux `/proc/thread-self/schedstat`; NaN
/// elsewhere), so that rates are per core even on a loaded machine.
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|x| x.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn bench(n: usize, phi: f64, alpha: f64, events: u64) -> Result<()> {
    let mut setup = Setup::periodic(3, n, phi, alpha, 1);
    if alpha < 1.0 {
        setup.drive.kind = granseg_md::setup::DriveKind::WhiteNoise;
    }
    let mut s = System::<3>::new(&setup).map_err(crate::input_error)?;
    s.run_events(10 * n as u64)
        .map_err(|e| anyhow::anyhow!(e))?;
    let c0 = *s.counters();
    let t0 = Instant::now();
    let cpu0 = cpu_seconds();
    s.run_events(events).map_err(|e| anyhow::anyhow!(e))?;
    let wall = t0.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let el = if cpu.is_finite() && cpu > 0.0 {
        cpu
    } else {
        wall
    };
    let c = *s.counters();
    println!(
        "N = {n}, phi = {phi}, alpha = {alpha}: {:.3e} events per CPU second, {:.3e} collisions per CPU second \
         (wall {wall:.2} s, CPU {cpu:.2} s), {:.1} bytes/particle, \
         stale fraction {:.3}, crossings per collision {:.2}, kicks {}",
        (c.events() - c0.events()) as f64 / el,
        (c.collisions - c0.collisions) as f64 / el,
        s.bytes_per_particle(),
        (c.stale - c0.stale) as f64 / (c.events() - c0.events()).max(1) as f64,
        (c.crossings - c0.crossings) as f64 / (c.collisions - c0.collisions).max(1) as f64,
        c.kicks - c0.kicks
    );
    Ok(())
}
