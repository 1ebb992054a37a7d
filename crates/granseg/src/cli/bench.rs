//! `granseg bench` (being written).

/// Arguments of `granseg bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Remaining arguments (placeholder).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    rest: Vec<String>,
}

/// Run `granseg bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let _ = args.rest;
    Err(crate::input_error("granseg bench: not implemented yet"))
}
