//! `summary.json` of a DSMC run: parameters, seed, version, every measured
//! quantity with its error and the theory value beside it, the wall speeds
//! (Case II: found by feedback), warnings, run time and throughput.

use super::config::DsmcRunConfig;
use super::sim::DsmcSim;
use crate::run::{DriverState, RunStats};
use anyhow::Result;
use granseg_analysis::{AnalysisOptions, Estimate, SlabGas, analyze};
use granseg_core::{Dimension, Mechanics};
use granseg_dsmc::config::DriveKind;
use granseg_theory::prediction::{Case, Prediction, predict};
use serde_json::{Value, json};

/// The summary document and the lines printed at the end of a run.
pub struct Summary {
    /// `summary.json`.
    pub json: Value,
    /// Human-readable lines of the main results.
    pub lines: Vec<String>,
}

fn est(e: Option<Estimate>) -> Value {
    match e {
        Some(e) => json!({ "value": e.value, "error": e.error }),
        None => Value::Null,
    }
}

fn fmt_est(e: Option<Estimate>) -> String {
    e.map_or("n/a".into(), |e| {
        format!("{:.4} +- {:.4}", e.value, e.error)
    })
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("n/a".into(), |v| format!("{v:.4}"))
}

/// The theory case matching a drive: Case I for the thermostat, Case II for
/// shear; the elastic drives are the common `alpha = 1` limit of both (Case I).
fn theory_case(kind: DriveKind) -> Option<Case> {
    match kind {
        DriveKind::CaseI | DriveKind::Elastic => Some(Case::I),
        DriveKind::CaseIi => Some(Case::II),
        DriveKind::None => None,
    }
}

/// Build the summary of a finished run.
pub fn build(
    cfg: &DsmcRunConfig,
    sim: &DsmcSim,
    driver: &DriverState,
    stats: &RunStats,
    warnings: &[String],
    threads: usize,
) -> Result<Summary> {
    let eng = &sim.engine;
    let dv = eng.derived();
    let d = Dimension::new(dv.d as u32)?;
    let opt = AnalysisOptions {
        gas: SlabGas::dilute(d),
        window: cfg.output.bulk_window,
        sub_windows: cfg.output.sub_windows,
    };
    let mut lines = Vec::new();
    let mut notes = Vec::new();
    let analysis = match analyze(&driver.series, &opt) {
        Ok(a) => Some(a),
        Err(e) => {
            notes.push(format!("analysis failed: {e}"));
            lines.push(format!("analysis failed: {e}"));
            None
        }
    };
    let case = theory_case(cfg.drive.kind);
    let alpha = cfg.system.alpha;
    let mut theory = Vec::new();
    for (k, imp) in cfg.impurities.iter().enumerate() {
        let p: Option<Prediction> = case.and_then(|c| {
            let m = Mechanics::new(dv.d as u32, alpha, imp.alpha0, imp.mu, imp.omega).ok()?;
            match predict(&m, c, 0.0) {
                Ok(p) => Some(p),
                Err(e) => {
                    notes.push(format!("theory for impurity {k}: {e}"));
                    None
                }
            }
        });
        theory.push(p);
    }
    // The gas-only theory values (any impurity gives the same; use the first, or
    // an impurity identical to the gas).
    let gas_theory = case.and_then(|c| {
        let m = Mechanics::new(dv.d as u32, alpha, alpha, 1.0, 1.0).ok()?;
        predict(&m, c, 0.0).ok()
    });
    let lambda_star_theory = gas_theory.as_ref().and_then(|p| match case {
        Some(Case::I) => Some(p.lambda_star_ns),
        Some(Case::II) => p.lambda_star_grad,
        None => None,
    });
    let a_star_theory = match case {
        Some(Case::II) => gas_theory
            .as_ref()
            .and_then(|p| p.shear.as_ref().map(|s| s.shear_rate)),
        Some(Case::I) => Some(0.0),
        None => None,
    };
    let [u_lo, u_up] = eng.wall_speeds();
    let mut impurities = Vec::new();
    for (k, imp) in cfg.impurities.iter().enumerate() {
        let ia = analysis
            .as_ref()
            .and_then(|a| a.impurities.iter().find(|i| i.species == k));
        let lam = ia.and_then(|i| i.thermal_diffusion.as_ref().map(|t| t.lambda));
        let uniform = ia.and_then(|i| i.thermal_diffusion.as_ref().map(|t| t.uniform));
        let chi = ia.and_then(|i| i.temperature_ratio.map(|t| t.chi));
        let p = theory[k].as_ref();
        impurities.push(json!({
            "species": k,
            "name": imp.name,
            "mu": imp.mu, "omega": imp.omega, "alpha0": imp.alpha0, "particles": imp.particles,
            "Lambda": {
                "dsmc": est(lam),
                "uniform_in_bulk": uniform,
                "theory": p.map(|p| json!({
                    "first_sonine": p.lambda.first,
                    "modified_first_sonine": p.lambda.modified,
                    "second_sonine": p.lambda.second,
                    "chi_used": p.chi,
                })),
            },
            "chi": {
                "dsmc": est(chi),
                "theory": p.map(|p| json!({ "chi_I": p.chi_i, "chi_II": p.chi_ii })),
            },
        }));
        lines.push(format!(
            "impurity {k} (mu = {}, omega = {}, alpha0 = {}): Lambda = {} (theory 1st/mod/2nd Sonine: {} / {} / {}), chi = {} (chi_I = {}, chi_II = {})",
            imp.mu,
            imp.omega,
            imp.alpha0,
            fmt_est(lam),
            fmt_opt(p.and_then(|p| p.lambda.first)),
            fmt_opt(p.and_then(|p| p.lambda.modified)),
            fmt_opt(p.and_then(|p| p.lambda.second)),
            fmt_est(chi),
            fmt_opt(p.and_then(|p| p.chi_i)),
            fmt_opt(p.and_then(|p| p.chi_ii)),
        ));
    }
    let a_star = analysis
        .as_ref()
        .and_then(|a| a.shear_rate.as_ref().map(|f| f.slope));
    let lambda_star = analysis.as_ref().and_then(|a| a.thermal_conductivity);
    lines.push(format!(
        "a* = {} (theory {}), lambda* = {} (theory {}), wall speeds U- = {u_lo:.5}, U+ = {u_up:.5}",
        fmt_est(a_star),
        fmt_opt(a_star_theory),
        fmt_est(lambda_star),
        fmt_opt(lambda_star_theory),
    ));
    if let Some(a) = &analysis {
        for n in &a.notes {
            lines.push(format!("note: {n}"));
        }
    }
    let totals = eng.totals();
    let sim_time = eng.time();
    let wall = stats.wall_seconds.max(1e-9);
    let json = json!({
        "granseg_version": env!("CARGO_PKG_VERSION"),
        "engine": "dsmc",
        "seed": cfg.run.seed,
        "status": "finished",
        "parameters": {
            "d": dv.d,
            "alpha": alpha,
            "temperature_ratio": cfg.system.temperature_ratio,
            "drive": cfg.drive.kind,
            "gas_particles": dv.n_gas,
            "mean_density": dv.density,
            "h_sigma": dv.h,
            "h_mean_free_paths": dv.h / dv.mean_free_path,
            "cells": dv.cells,
            "dt_mean_free_times": dv.dt / dv.mean_free_time,
            "blocks": cfg.sampling.blocks,
            "block_time_mean_free_times": cfg.sampling.block_time,
            "bulk_window": cfg.output.bulk_window,
            "impurities": cfg.impurities,
        },
        "transient": driver.transient,
        "wall_speeds": {
            "lower": u_lo,
            "upper": u_up,
            "found_by_feedback": cfg.drive.kind == DriveKind::CaseIi && alpha < 1.0,
        },
        "measured": {
            "impurities": impurities,
            "shear_rate_a_star": { "dsmc": est(a_star), "theory": a_star_theory },
            "thermal_conductivity_lambda_star": { "dsmc": est(lambda_star), "theory": lambda_star_theory },
            "bulk_density": est(analysis.as_ref().and_then(|a| a.bulk_density)),
            "bulk_temperature": est(analysis.as_ref().and_then(|a| a.bulk_temperature)),
            "checks": analysis.as_ref().map(|a| json!({
                "T_linear_in_s": a.temperature.as_ref().map(|t| t.linear),
                "T_relative_curvature": est(a.temperature.as_ref().and_then(|t| t.relative_curvature)),
                "qy_uniform": a.heat_flux.as_ref().map(|u| u.uniform),
                "qy_relative_change": est(a.heat_flux.as_ref().and_then(|u| u.relative_change)),
                "Pyy_uniform": a.normal_stress.as_ref().map(|u| u.uniform),
                "Pyy_relative_change": est(a.normal_stress.as_ref().and_then(|u| u.relative_change)),
                "temperature_drift_per_block": est(a.temperature_drift),
            })),
        },
        "analysis": analysis,
        "theory": theory,
        "warnings": warnings,
        "notes": notes,
        "run": {
            "wall_seconds": stats.wall_seconds,
            "sessions": stats.sessions,
            "threads": threads,
            "steps": stats.steps,
            "simulated_time": sim_time,
            "simulated_mean_free_times": sim_time / dv.mean_free_time,
            "collisions": totals.collisions,
            "impurity_collisions": totals.impurity_collisions,
            "moves": totals.moves,
            "collisions_per_second": totals.collisions as f64 / wall,
            "moves_per_second": totals.moves as f64 / wall,
            "collisions_per_second_last_session": stats.collisions_per_second,
            "bytes_per_particle": eng.bytes_per_particle(),
        },
    });
    Ok(Summary { json, lines })
}
