//! The `granseg` command line: theory, simulations, analysis and figures.
//!
//! Each subcommand lives in its own module under `cli/` and exposes a clap
//! `Args` struct and a `run` function. Errors caused by the user's input are
//! wrapped in [`InputError`] and exit with code 2; other failures exit with 1.

mod cli;

use clap::{Parser, Subcommand};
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
}

/// An error caused by the user's input (bad parameter, bad config): exit code 2.
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Wrap any displayable error as an [`InputError`] (exit code 2).
pub fn input_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(InputError(e.to_string()))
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
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = if e.downcast_ref::<InputError>().is_some() {
                2
            } else {
                1
            };
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(code)
        }
    }
}
