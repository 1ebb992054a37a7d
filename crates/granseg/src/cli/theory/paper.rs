//! `granseg theory paper`: the paper's dilute predictions in two tables.
//!
//! 1. Temperature ratios and thermal diffusion factor vs the mass ratio: chi_I,
//!    chi_II and Lambda at the three Sonine levels, with chi_I (Case I) and with
//!    chi_II (Case II); defaults d = 3, alpha = alpha0 = 0.9, omega = 1,
//!    mu in {1/8, 1/4, 1/2, 1, 2, 4, 8}.
//! 2. Reduced thermal conductivity lambda* vs alpha: NS Case I (white-noise
//!    heated gas) and Grad Case II (sheared gas with uniform heat flux);
//!    default alpha in {0.5, 0.6, ..., 1}.

use super::params::{ImpurityFlags, mechanics_columns, mechanics_values};
use crate::cli::format::{Domain, OutputFormat, Table, parse_dims, parse_list};
use crate::input_error;
use granseg_core::Mechanics;
use granseg_theory::gas::cooling::ReferenceState;
use granseg_theory::gas::transport::{CumulantCorrection, ns_transport};
use granseg_theory::prediction::{Case, predict};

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

/// Build the two tables of the paper from [`granseg_theory::prediction::predict`].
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
    let dims = parse_dims(&a.dim).map_err(input_error)?;

    let mut cols = mechanics_columns();
    cols.extend(
        [
            "case",
            "chi",
            "Lambda_first",
            "Lambda_modified",
            "Lambda_second",
        ]
        .map(String::from),
    );
    let mut t1 = Table::new(cols)
        .with_title(
            "Temperature ratio chi = T0/T and thermal diffusion factor Lambda (dilute gas; \
             Lambda > 0: impurity to the cold wall)",
        )
        .with_inputs(6);
    for case in [Case::I, Case::II] {
        for m in &points {
            let p = predict(m, case, 0.0).map_err(input_error)?;
            for f in &p.failures {
                if f.starts_with("chi_hcs") || f.starts_with("zeta0") {
                    continue;
                }
                warn_once(f, m);
            }
            let mut row = mechanics_values(m);
            row.push(case.to_string().into());
            row.push(p.chi.into());
            row.push(p.lambda.first.into());
            row.push(p.lambda.modified.into());
            row.push(p.lambda.second.into());
            t1.push(row);
        }
    }
    t1.note(
        "case I: white-noise thermostat, chi = chi_I from chi zeta0 = mu zeta (NS); \
         case II: sheared gas, chi = chi_II (Grad).",
    );
    t1.note(
        "Lambda_<level>: NS tracer diffusion of the white-noise heated gas with the case's chi \
         (standard first, modified first, second Sonine).",
    );
    let mut t2 = Table::new(
        [
            "d",
            "alpha",
            "lambda_star_I",
            "lambda_star_I_maxwell",
            "lambda_star_II",
            "a_star",
        ]
        .map(String::from),
    )
    .with_title("Reduced thermal conductivity lambda* = lambda/lambda0 (dilute gas)")
    .with_inputs(2);
    for &d in &dims {
        for &alpha in &alphas {
            let m = Mechanics::new(d, alpha, alpha, 1.0, 1.0).map_err(input_error)?;
            let p = predict(&m, Case::II, 0.0).map_err(input_error)?;
            let maxwell = ns_transport(
                m.d,
                alpha,
                ReferenceState::WhiteNoise,
                CumulantCorrection::Maxwellian,
            )
            .map_err(input_error)?;
            if p.lambda_star_grad.is_none() || p.shear.is_none() {
                for f in &p.failures {
                    warn_once(f, &m);
                }
            }
            t2.push(vec![
                d.into(),
                alpha.into(),
                p.lambda_star_ns.into(),
                maxwell.lambda.into(),
                p.lambda_star_grad.into(),
                p.shear.map(|s| s.shear_rate).into(),
            ]);
        }
    }
    t2.note(
        "lambda_star_I: NS, white-noise heated gas (Case I), first Sonine with a2 (maxwell: a2 = 0);",
    );
    t2.note(
        "lambda_star_II: Grad's 13 moments, sheared gas with uniform heat flux (Case II); \
         a_star: its reduced shear rate.",
    );
    super::quantities::flush_warnings();
    Ok((t1, t2))
}

fn warn_once(failure: &str, m: &Mechanics) {
    let at = format!(
        "d = {}, alpha = {}, alpha0 = {}, mu = {}, omega = {}",
        m.d, m.alpha, m.impurity.alpha0, m.impurity.mu, m.impurity.omega
    );
    super::quantities::warn("prediction", &failure, &at);
}

/// The aligned form of the first table: one sub-table per case.
fn split_by_case(t: &Table) -> String {
    let case_col = t.columns.iter().position(|c| c == "case").unwrap_or(5);
    let mut out = String::new();
    for (case, label) in [
        (
            "I",
            "Case I: white-noise thermostat, chi = chi_I (chi zeta0 = mu zeta)",
        ),
        ("II", "Case II: sheared gas, chi = chi_II (Grad's method)"),
    ] {
        let mut sub = Table::new(t.columns.clone()).with_inputs(t.inputs);
        sub.title = Some(match &t.title {
            Some(title) if case == "I" => format!("{title}\n\n{label}"),
            _ => label.to_string(),
        });
        sub.rows = t
            .rows
            .iter()
            .filter(|r| r.get(case_col) == Some(&case.into()))
            .cloned()
            .collect();
        if case == "II" {
            sub.notes = t.notes.clone();
        }
        out.push_str(&sub.render(OutputFormat::Table));
        out.push('\n');
    }
    out
}

/// Run `granseg theory paper`.
pub fn run(a: &PaperArgs, format: OutputFormat) -> anyhow::Result<()> {
    let (t1, t2) = tables(a)?;
    match format {
        OutputFormat::Table => {
            print!("{}{}", split_by_case(&t1), t2.render(format));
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
