//! `summary.json` of a DSMC run: parameters, seed, version, every measured
//! quantity with its error and the theory value beside it, the wall speeds
//! (Case II: found by feedback), warnings, run time and throughput.
//!
//! Enskog runs (`system.collision_model = "enskog"`) carry the Enskog theory
//! at the mean volume fraction `phi` ([`granseg_theory::prediction::predict`]
//! with `phi`) and `measured.collisional_transfer`: bulk averages of the
//! kinetic and collisional parts of `P_yy`, the collisional `P_xy` and `q_y`,
//! the contact value used by the engine, beside the Enskog equation of state
//! `P_yy = n T [1 + 2^(d-2) (1 + alpha) phi chi(phi)]` evaluated cell by cell
//! ([`granseg_theory::gas::contact::compressibility_factor`]).

use super::config::DsmcRunConfig;
use super::sim::{DsmcSim, EnskogSim, enskog_wall_speeds};
use crate::run::{DriverState, RunStats};
use anyhow::Result;
use granseg_analysis::profile::{ProfileSeries, field};
use granseg_analysis::window::BulkWindow;
use granseg_analysis::{AnalysisOptions, Estimate, SlabGas, analyze};
use granseg_core::{Dimension, Mechanics};
use granseg_dsmc::config::{CollisionModel, Derived, DriveKind};
use granseg_dsmc::enskog::{field_enskog, particle_volume};
use granseg_theory::gas::contact;
use granseg_theory::prediction::{Case, Prediction, predict};
use serde_json::{Value, json};

/// What the summary needs from an engine (either collision model).
pub struct EngineFacts {
    /// Derived quantities of the run.
    pub derived: Derived,
    /// Wall speeds `[U-, U+]` at the end.
    pub wall_speeds: [f64; 2],
    /// Simulated time (reduced units).
    pub time: f64,
    /// Gas-gas collisions.
    pub collisions: u64,
    /// Impurity-gas collisions.
    pub impurity_collisions: u64,
    /// Particle moves (Boltzmann engine).
    pub moves: Option<u64>,
    /// Memory per particle (Boltzmann engine).
    pub bytes_per_particle: Option<f64>,
    /// The collision model.
    pub model: CollisionModel,
    /// Mean volume fraction `phi = n V_d` (Enskog).
    pub phi: Option<f64>,
    /// The engine's counters as JSON.
    pub counters: Value,
}

impl EngineFacts {
    /// Facts of a Boltzmann run.
    pub fn boltzmann(sim: &DsmcSim) -> Self {
        let e = &sim.engine;
        let t = e.totals();
        EngineFacts {
            derived: *e.derived(),
            wall_speeds: e.wall_speeds(),
            time: e.time(),
            collisions: t.collisions,
            impurity_collisions: t.impurity_collisions,
            moves: Some(t.moves),
            bytes_per_particle: Some(e.bytes_per_particle()),
            model: CollisionModel::Boltzmann,
            phi: None,
            counters: serde_json::to_value(t).unwrap_or(Value::Null),
        }
    }

    /// Facts of an Enskog run.
    pub fn enskog(sim: &EnskogSim) -> Self {
        let e = &sim.engine;
        let t = e.totals();
        EngineFacts {
            derived: *e.derived(),
            wall_speeds: enskog_wall_speeds(e.config()),
            time: e.time(),
            collisions: t.collisions,
            impurity_collisions: t.impurity_collisions,
            moves: None,
            bytes_per_particle: None,
            model: CollisionModel::Enskog,
            phi: Some(e.volume_fraction()),
            counters: serde_json::to_value(t).unwrap_or(Value::Null),
        }
    }
}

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
    facts: &EngineFacts,
    driver: &DriverState,
    stats: &RunStats,
    warnings: &[String],
    threads: usize,
) -> Result<Summary> {
    let dv = &facts.derived;
    // The theory's volume fraction: 0 (dilute) for Boltzmann, the mean phi for Enskog.
    let phi_theory = match facts.model {
        CollisionModel::Enskog => facts.phi.unwrap_or(0.0),
        CollisionModel::Boltzmann => 0.0,
    };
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
            match predict(&m, c, phi_theory) {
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
        predict(&m, c, phi_theory).ok()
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
    let [u_lo, u_up] = facts.wall_speeds;
    let mut impurities = Vec::new();
    for (k, imp) in cfg.impurities.iter().enumerate() {
        let ia = analysis
            .as_ref()
            .and_then(|a| a.impurities.iter().find(|i| i.species == k));
        let lam = ia.and_then(|i| i.thermal_diffusion.as_ref().map(|t| t.lambda));
        let uniform = ia.and_then(|i| i.thermal_diffusion.as_ref().map(|t| t.uniform));
        let chi = ia.and_then(|i| i.temperature_ratio.map(|t| t.chi));
        let chi_uniform = ia.and_then(|i| i.temperature_ratio.map(|t| t.uniform));
        let chi_bend = ia.and_then(|i| i.temperature_ratio.map(|t| t.relative_curvature));
        let p0yy = ia.and_then(|i| i.normal_stress);
        let p = theory[k].as_ref();
        impurities.push(json!({
            "species": k,
            "name": imp.name,
            "mu": imp.mu, "omega": imp.omega, "alpha0": imp.alpha0, "particles": imp.particles,
            "Lambda": {
                "dsmc": est(lam),
                "uniform_in_bulk": uniform,
                "theory": p.map(crate::report::lambda_theory_json),
            },
            "chi": {
                "dsmc": est(chi),
                "uniform_in_bulk": chi_uniform,
                "relative_change_centre_to_window_ends": est(chi_bend),
                "theory": p.map(crate::report::chi_theory_json),
            },
            "P0yy_reduced": {
                "dsmc": est(p0yy),
                "theory_grad": p.and_then(|p| p.impurity_normal_stress),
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
        if let Some(l) = p.and_then(|p| p.lambda_anisotropic) {
            lines.push(format!(
                "  Case II with the impurity's Grad normal stress: Lambda_2nd/P0*_yy = {l:.4} \
                 (P0*_yy = {}; DSMC P0*_yy = {})",
                fmt_opt(p.and_then(|p| p.impurity_normal_stress)),
                fmt_est(p0yy)
            ));
        }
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
    let collisional = match (facts.model, &analysis) {
        (CollisionModel::Enskog, Some(a)) => {
            let c = collisional_transfer(&driver.series, &a.window, d, alpha);
            if let Some(z) = c
                .get("Pyy_over_enskog_eos")
                .and_then(|v| v.get("value"))
                .and_then(Value::as_f64)
            {
                lines.push(format!(
                    "Enskog: phi = {:.4}, bulk P_yy (kinetic + collisional) / Enskog EOS = {z:.4}; collisional/kinetic = {} (theory {})",
                    phi_theory,
                    c["collisional_over_kinetic"]["dsmc"]
                        .get("value")
                        .and_then(Value::as_f64)
                        .map_or("n/a".into(), |v| format!("{v:.4}")),
                    c["collisional_over_kinetic"]["theory"]
                        .as_f64()
                        .map_or("n/a".into(), |v| format!("{v:.4}")),
                ));
            }
            c
        }
        _ => Value::Null,
    };
    let sim_time = facts.time;
    let wall = stats.wall_seconds.max(1e-9);
    let json = json!({
        "granseg_version": env!("CARGO_PKG_VERSION"),
        "engine": "dsmc",
        "seed": cfg.run.seed,
        "status": "finished",
        "parameters": {
            "d": dv.d,
            "collision_model": facts.model,
            "volume_fraction_phi": facts.phi,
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
            "collisional_transfer": collisional,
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
            "collisions": facts.collisions,
            "impurity_collisions": facts.impurity_collisions,
            "moves": facts.moves,
            "collisions_per_second": facts.collisions as f64 / wall,
            "moves_per_second": facts.moves.map(|m| m as f64 / wall),
            "collisions_per_second_last_session": stats.collisions_per_second,
            "bytes_per_particle": facts.bytes_per_particle,
            "counters": facts.counters,
        },
    });
    Ok(Summary { json, lines })
}

/// Bulk averages (cells of `window`, per block, then mean and standard error
/// over the blocks) of the Enskog fields, beside the Enskog equation of
/// state. Per block: `P_yy`, its kinetic and collisional parts, the
/// collisional `P_xy` and `q_y`, the engine's contact value `chi`, the
/// theory `P_EOS = <n T Z(phi)>` with `Z = 1 + 2^(d-2)(1+alpha) phi chi(phi)`,
/// `phi = n V_d` per cell, the ratio `P_yy/P_EOS`, and the ratio of the
/// collisional to the kinetic part (theory: `Z(phi_bulk) - 1`, `phi_bulk` the
/// bulk mean density times `V_d`).
pub fn collisional_transfer(
    series: &ProfileSeries,
    window: &BulkWindow,
    d: Dimension,
    alpha: f64,
) -> Value {
    let cells = window.cells();
    let nc = window.len().max(1) as f64;
    let vd = particle_volume(d.get() as usize);
    let mean = |v: &[f64]| v[cells.clone()].iter().sum::<f64>() / nc;
    let mut per: std::collections::BTreeMap<&str, Vec<f64>> = Default::default();
    for b in &series.blocks {
        let f = |name: &str| b.fields.get(name).map(|v| mean(v));
        let (Some(n), Some(t)) = (b.fields.get(field::N), b.fields.get(field::T)) else {
            continue;
        };
        let eos: Option<f64> = cells
            .clone()
            .map(|i| {
                contact::compressibility_factor(d, alpha, n[i] * vd)
                    .ok()
                    .map(|z| n[i] * t[i] * z)
            })
            .sum::<Option<f64>>()
            .map(|s| s / nc);
        let vals = [
            ("Pyy", f(field::PYY)),
            ("Pyy_kinetic", f(field_enskog::PYY_KINETIC)),
            ("Pyy_collisional", f(field_enskog::PYY_COLLISIONAL)),
            ("Pxy_collisional", f(field_enskog::PXY_COLLISIONAL)),
            ("qy_collisional", f(field_enskog::QY_COLLISIONAL)),
            ("chi_contact", f(field_enskog::CHI)),
            ("n", f(field::N)),
            ("Pyy_enskog_eos", eos),
        ];
        for (k, v) in vals {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                per.entry(k).or_default().push(v);
            }
        }
        if let (Some(p), Some(e)) = (f(field::PYY), eos) {
            per.entry("Pyy_over_enskog_eos").or_default().push(p / e);
        }
        if let (Some(c), Some(k)) = (
            f(field_enskog::PYY_COLLISIONAL),
            f(field_enskog::PYY_KINETIC),
        ) {
            per.entry("collisional_over_kinetic")
                .or_default()
                .push(c / k);
        }
    }
    let e = |k: &str| {
        per.get(k)
            .and_then(|v| granseg_analysis::stats::block_mean(v).ok())
            .map_or(
                Value::Null,
                |m| json!({ "value": m.value, "error": m.error }),
            )
    };
    let phi_bulk = per
        .get("n")
        .and_then(|v| granseg_analysis::stats::block_mean(v).ok())
        .map(|m| m.value * vd);
    let z_theory = phi_bulk.and_then(|p| contact::compressibility_factor(d, alpha, p).ok());
    let chi_theory = phi_bulk.and_then(|p| contact::contact_value(d, p).ok());
    json!({
        "phi_bulk": phi_bulk,
        "Pyy": e("Pyy"),
        "Pyy_kinetic": e("Pyy_kinetic"),
        "Pyy_collisional": e("Pyy_collisional"),
        "Pxy_collisional": e("Pxy_collisional"),
        "qy_collisional": e("qy_collisional"),
        "Pyy_enskog_eos": e("Pyy_enskog_eos"),
        "Pyy_over_enskog_eos": e("Pyy_over_enskog_eos"),
        "collisional_over_kinetic": {
            "dsmc": e("collisional_over_kinetic"),
            "theory": z_theory.map(|z| z - 1.0),
        },
        "chi_contact": { "dsmc": e("chi_contact"), "theory": chi_theory },
    })
}
