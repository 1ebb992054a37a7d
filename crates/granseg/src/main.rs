//! The `granseg` command line: theory, simulations, analysis and figures.
//!
//! Each subcommand lives in its own module under `granseg::cli` and exposes a
//! clap `Args` struct and a `run` function.

use clap::{Parser, Subcommand};
use granseg::cli;
use std::process::ExitCode;

/// granseg: kinetic theory and simulation of impurity segregation in driven granular gases.
#[derive(Parser)]
#[command(name = "granseg", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Theoretical predictions (cooling rates, temperature ratios, Lambda, lambda*, ...).
    Theory(cli::theory::Args),
    /// DSMC of the inelastic Boltzmann/Enskog equations in the slab.
    Dsmc(cli::dsmc::Args),
    /// Event-driven molecular dynamics.
    Md(cli::md::Args),
    /// Redraw the paper's figures from fresh runs.
    Reproduce(cli::reproduce::Args),
    /// Run a user-defined parameter sweep.
    Sweep(cli::sweep::Args),
    /// Benchmarks of the engines (throughputs).
    Bench(cli::bench::Args),
    /// Analysis of finished runs (replicas of one run combined).
    #[command(alias = "analyze")]
    Analyse(cli::analyse::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Theory(a) => cli::theory::run(a),
        Command::Dsmc(a) => cli::dsmc::run(a),
        Command::Md(a) => cli::md::run(a),
        Command::Reproduce(a) => cli::reproduce::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Analyse(a) => cli::analyse::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(granseg::exit_code(&e))
        }
    }
}
