//! The `granseg` command line: theory, simulations, analysis and figures.

use clap::{Parser, Subcommand};

/// granseg: kinetic theory and simulation of impurity segregation in driven granular gases.
#[derive(Parser)]
#[command(name = "granseg", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print theoretical predictions.
    Theory,
}

fn main() {
    let cli = Cli::parse();
    match cli.command {
        Command::Theory => println!("theory: not yet implemented"),
    }
}
