//! `granseg theory paper`: the paper's dilute predictions in two tables.
//!
//! 1. Temperature ratios and thermal diffusion factor vs the mass ratio: chi_I,
//!    chi_II and Lambda at the three Sonine levels, with chi_I (Case I) and with
//!    chi_II (Case II); defaults d = 3, alpha = alpha0 = 0.9, omega = 1,
//!    mu in {1/8, 1/4, 1/2, 1, 2, 4, 8}.
//! 2. Reduced thermal conductivity lambda* vs alpha: NS Case I (white-noise
//!    heated gas) and Grad Case II (sheared gas with uniform heat flux);
//!    default alpha in {0.5, 0.6, ..., 1}.

use super::params::ImpurityFlags;
use crate::cli::format::{Domain, OutputFormat, Table, parse_list};
use crate::input_error;

/// Flags of `granseg theory paper` (all optional; the defaults are the paper's).
#[derive(clap::Args, Debug, Clone)]
pub struct PaperArgs {
    /// Spatial dimension of both tables: 2 or 3.
    #[arg(long = "dim", short = 'd', default_value = "3")]
    pub dim: String,
    /// Gas restitution of the chi/Lambda table.
    #[arg(long, default_value = "0.9")]
    pub alpha: String,
    /// Impurity-gas restitution of the chi/Lambda table [default: equal to alpha].
    #[arg(long)]
    pub alpha0: Option<String>,
    /// Diameter ratio of the chi/Lambda table.
    #[arg(long, default_value = "1")]
    pub omega: String,
    /// Mass ratios of the chi/Lambda table.
    #[arg(long, default_value = "0.125:8:log:7")]
    pub mu: String,
    /// Restitution coefficients of the lambda* table.
    #[arg(long, default_value = "0.5:1:6")]
    pub conductivity_alpha: String,
}

impl Default for PaperArgs {
    fn default() -> Self {
        PaperArgs {
            dim: "3".into(),
            alpha: "0.9".into(),
            alpha0: None,
            omega: "1".into(),
            mu: "0.125:8:log:7".into(),
            conductivity_alpha: "0.5:1:6".into(),
        }
    }
}

/// Build the two tables of the paper.
pub fn tables(a: &PaperArgs) -> anyhow::Result<(Table, Table)> {
    let imp = ImpurityFlags {
        gas: super::params::GasFlags {
            dim: a.dim.clone(),
            alpha: a.alpha.clone(),
        },
        alpha0: a.alpha0.clone(),
        mu: a.mu.clone(),
        omega: a.omega.clone(),
    };
    let points = imp.points().map_err(input_error)?;
    let alphas = parse_list(
        "conductivity-alpha",
        &a.conductivity_alpha,
        Domain::Restitution,
    )
    .map_err(input_error)?;
    let _ = points;
    let _ = alphas;
    anyhow::bail!("granseg theory paper: the theory modules are not available yet")
}

/// Run `granseg theory paper`.
pub fn run(a: &PaperArgs, format: OutputFormat) -> anyhow::Result<()> {
    let (t1, t2) = tables(a)?;
    match format {
        OutputFormat::Table => {
            print!("{}\n{}", t1.render(format), t2.render(format));
        }
        OutputFormat::Csv => {
            print!("{}\n{}", t1.render(format), t2.render(format));
        }
        OutputFormat::Json => {
            println!(
                "{{\n\"temperature_ratio_and_thermal_diffusion\": {},\n\"thermal_conductivity\": {}}}",
                t1.render(format).trim_end(),
                t2.render(format).trim_end()
            );
        }
    }
    Ok(())
}
