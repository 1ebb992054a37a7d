//! `granseg analyse replicas DIR... [--group] [--section S] [--out FILE] [--format F]`:
//! combine independent replicas (same parameters, different seeds) of a DSMC or MD run
//! from their `summary.json` files, see [`crate::report::replicas`].
//!
//! Prints one row per measured quantity: the replica mean with its replica standard error
//! `s_R`, the block error `e_B` the runs predict, `s_R/e_B` and `chi^2/(R-1)`; `--out`
//! writes the self-describing combination (version, engine, parameters, replicas and
//! seeds, the combined tree) as JSON, atomically.

use crate::cli::format::{OutputFormat, Table, Value};
use crate::report::replicas::{self, Combined, RunSummary};
use clap::{Args as ClapArgs, Subcommand};
use std::path::PathBuf;

/// Arguments of `granseg analyse`.
#[derive(ClapArgs)]
pub struct Args {
    /// What to analyse.
    #[command(subcommand)]
    what: What,
}

/// The analyses.
#[derive(Subcommand)]
enum What {
    /// Combine replicas of one run (same parameters, different seeds) from their run directories.
    Replicas(ReplicaArgs),
}

/// Options of `granseg analyse replicas`.
#[derive(ClapArgs)]
struct ReplicaArgs {
    /// Run directories (each with a summary.json), or summary.json files.
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Partition the runs by their parameters and combine every group of two or more,
    /// instead of requiring that all runs are replicas of one system.
    #[arg(long)]
    group: bool,
    /// Section of the summaries to combine (`measured`: the quantities with theory beside
    /// them; `analysis`: every fitted quantity).
    #[arg(long, default_value = "measured")]
    section: String,
    /// Write the combination as JSON to this file (with --group: a JSON array of groups).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Output format of the table.
    #[arg(long, value_enum, default_value_t = OutputFormat::Table)]
    format: OutputFormat,
}

/// Run `granseg analyse`.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Replicas(a) => replicas_cmd(a),
    }
}

fn replicas_cmd(a: ReplicaArgs) -> anyhow::Result<()> {
    let runs = replicas::load(&a.runs).map_err(crate::input_error)?;
    let groups: Vec<Vec<usize>> = if a.group {
        replicas::group(&runs)
    } else {
        vec![(0..runs.len()).collect()]
    };
    let mut combined = Vec::new();
    for g in &groups {
        let members: Vec<RunSummary> = g.iter().map(|&i| runs[i].clone()).collect();
        if a.group && members.len() < 2 {
            eprintln!(
                "note: {} has no replica (no other run with its parameters), left out",
                members[0].label
            );
            continue;
        }
        let c = replicas::combine_runs(&members, &a.section).map_err(crate::input_error)?;
        print!("{}", table(&c, &members).render(a.format));
        for n in &c.notes {
            eprintln!("note: {n}");
        }
        combined.push(c);
    }
    if combined.is_empty() {
        return Err(crate::input_error(
            "--group: no two runs share their parameters, nothing to combine",
        ));
    }
    if let Some(out) = &a.out {
        let json = if a.group {
            serde_json::Value::Array(combined.iter().map(|c| c.json.clone()).collect())
        } else {
            combined[0].json.clone()
        };
        crate::run::atomic::write_json_atomic(out, &json)?;
        eprintln!("wrote {}", out.display());
    }
    Ok(())
}

fn table(c: &Combined, members: &[RunSummary]) -> Table {
    let mut t = Table::new([
        "quantity",
        "mean",
        "error",
        "block_error",
        "ratio",
        "chi2_per_dof",
        "replicas",
    ])
    .with_title(format!(
        "{} replicas ({}), section {}: error = scatter of the replicas, block_error = what \
         the runs' block errors predict",
        members.len(),
        members
            .iter()
            .map(|m| m.label.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        c.json["section"].as_str().unwrap_or("?"),
    ));
    for r in &c.rows {
        let e = r.estimate;
        t.push(vec![
            Value::Text(r.path.clone()),
            Value::Num(e.mean.value),
            Value::Num(e.mean.error),
            Value::Num(e.block_error),
            Value::Num(e.ratio),
            Value::Num(e.chi2 / (e.replicas as f64 - 1.0)),
            Value::Int(e.replicas as i64),
        ]);
    }
    t.note(format!(
        "ratio ~ 1 when the blocks of a run are independent; the error of the error is {:.0}% \
         with {} replicas",
        100.0 / (2.0 * (members.len() as f64 - 1.0)).sqrt(),
        members.len()
    ));
    t
}
