//! `granseg dsmc` (being written).

/// Arguments of `granseg dsmc`.
#[derive(clap::Args)]
pub struct Args {
    /// Remaining arguments (placeholder).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    rest: Vec<String>,
}

/// Run `granseg dsmc`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let _ = args.rest;
    Err(crate::input_error("granseg dsmc: not implemented yet"))
}
