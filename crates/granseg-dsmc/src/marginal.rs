//! The marginal mass ratio of segregation (`Lambda = 0`, the BNE/RBNE
//! boundary of the paper's Fig. 4) measured by Enskog DSMC; derivation and
//! error logic in `docs/derivations/dsmc_marginal.md`.
//!
//! One Case I slab run ([`crate::enskog::EnskogRun`], thermal walls at `T- = 1`
//! and `T+`, measured dissipation) carries several impurity species at once
//! (tracer limit: the species never meet, the gas never feels them, so every
//! species sees the same gas and the runs share its noise). For each species the
//! thermal diffusion factor
//! `Lambda = -d ln(n0/n)/d ln T` is the weighted bulk fit of
//! [`granseg_analysis::measure::thermal_diffusion_factor`] (jackknife error over
//! the sampling blocks). A species is *resolved* when `|Lambda| > z sigma`
//! (`z = 2` by default) and *unresolved* otherwise. The marginal `mu` lies
//! between two consecutive resolved species of opposite sign
//! ([`bracket_sign_changes`]); [`search_marginal`] then places a second run's
//! species inside that interval and brackets again on the union of the points.
//!
//! Caveat: the errors are jackknife errors within one run; the species of a
//! run share the gas and its slow fluctuations, so a run's whole `Lambda(mu)`
//! can shift by more than these errors (seen between the first and the
//! refinement run); [`MarginalSearchResult::first_brackets`] (one run) is the
//! safer bracket.
//! Reduced units `m = sigma = 1`, `T- = 1`.

use crate::config::{DriveKind, ImpuritySpecies, WallKind, XiSource};
use crate::enskog::{EnskogOptions, EnskogRun, density_for_volume_fraction};
use crate::error::DsmcError;
use crate::{DsmcConfig, units};
use granseg_analysis::AnalysisError;
use granseg_analysis::fit::fit_line;
use granseg_analysis::measure::{temperature_ratio, thermal_diffusion_factor};
use granseg_analysis::profile::ProfileSeries;
use granseg_analysis::stats::Estimate;
use granseg_analysis::window::{BulkWindow, BulkWindowSpec};
use granseg_core::Dimension;
use serde::{Deserialize, Serialize};

/// Errors of the marginal-mass-ratio measurement.
#[derive(Debug, thiserror::Error)]
pub enum MarginalError {
    /// The DSMC configuration is invalid.
    #[error(transparent)]
    Dsmc(#[from] DsmcError),
    /// The profile analysis failed (too few blocks or cells, empty cells).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// A parameter of the search is out of range.
    #[error("invalid {key} = {value}: must be {allowed}")]
    Invalid {
        /// The parameter.
        key: String,
        /// The value received.
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

fn invalid(key: &str, value: impl std::fmt::Display, allowed: &str) -> MarginalError {
    MarginalError::Invalid {
        key: key.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// Result alias of this module.
pub type Result<T> = std::result::Result<T, MarginalError>;

/// The physical state and the size of one marginal-search run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarginalSpec {
    /// Dimension (2 or 3).
    pub d: u32,
    /// Gas-gas restitution `alpha` in (0, 1].
    pub alpha: f64,
    /// Impurity-gas restitution `alpha0` in (0, 1].
    pub alpha0: f64,
    /// Diameter ratio `omega = sigma0/sigma`.
    pub omega: f64,
    /// Mean solid volume fraction `phi = n V_d`.
    pub phi: f64,
    /// Wall temperature ratio `T+/T-`.
    pub temperature_ratio: f64,
    /// Slab width in dilute mean free paths `lambda(n) = 1/(sqrt(2) pi n)` (d = 3).
    pub h_mean_free_paths: f64,
    /// Simulated gas particles.
    pub particles: u64,
    /// Simulated impurities of each species.
    pub impurities_per_species: u64,
    /// Cells across the slab (keep `dy <= sigma`).
    pub cells: usize,
    /// Time step in dilute mean free times (divide by `chi(phi)` for the same accuracy).
    pub dt: f64,
    /// Block length in dilute mean free times.
    pub block_time: f64,
    /// Sampling blocks (errors from their scatter; at least 4).
    pub blocks: usize,
    /// Transient, dilute mean free times: the gas relaxes for this long, the
    /// impurities are re-placed on the gas, then they relax for this long
    /// again before sampling ([`measure_lambdas`]).
    pub transient: f64,
    /// Bulk window: local (dilute) mean free paths left out next to each wall.
    pub wall_margin: f64,
    /// A species is resolved when `|Lambda| > z_resolved sigma` (default 2).
    pub z_resolved: f64,
    /// Candidate proposal of the Enskog engine (`numerics.enskog_proposal`;
    /// default `auto`, that is `split`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proposal: Option<crate::config::EnskogProposal>,
}

impl MarginalSpec {
    /// The issue-4 state `d = 3`, `alpha = alpha0 = 0.8`, `phi = 0.1`, at
    /// diameter ratio `omega`, with `T+/T- = 3`, `h = 12` mean free paths
    /// (14.1 sigma), at the converged resolution of the Enskog DSMC
    /// (`docs/derivations/enskog_dsmc_validation.md`: `dt <= 0.02` dilute mean
    /// free times and cells `<= 0.3 sigma`): 48 cells (0.29 sigma),
    /// `dt = 0.02`; 30000 gas particles and 12000 impurities per species,
    /// 200 mean free times of transient (gas, then again after the impurities
    /// are re-placed on it: large heavy impurities relax over about 100 mean
    /// free times at `h = 12`, and 30 + 30 underestimated `|Lambda|` of
    /// `omega = 2, mu = 2.4` by a third, `enskog_dsmc_validation.md` section
    /// 7.3) and 48 blocks of 5.
    pub fn fig4(omega: f64) -> Self {
        MarginalSpec {
            d: 3,
            alpha: 0.8,
            alpha0: 0.8,
            omega,
            phi: 0.1,
            temperature_ratio: 3.0,
            h_mean_free_paths: 12.0,
            particles: 30000,
            impurities_per_species: 12000,
            cells: 48,
            dt: 0.02,
            block_time: 5.0,
            blocks: 48,
            transient: 200.0,
            wall_margin: 2.0,
            z_resolved: 2.0,
            proposal: None,
        }
    }

    /// The Case I Enskog config with one impurity species per `mu` of `mus`
    /// (all with this spec's `omega` and `alpha0`). Validated by
    /// [`crate::enskog::validate`] when the run is built.
    pub fn config(&self, mus: &[f64]) -> Result<DsmcConfig> {
        let species: Vec<(f64, f64)> = mus.iter().map(|&mu| (mu, self.omega)).collect();
        self.config_species(&species)
    }

    /// The Case I Enskog config with one impurity species per `(mu, omega)` of
    /// `species` (each with this spec's `alpha0`; the spec's own `omega` is not
    /// used): impurities are test particles, so species of different size and
    /// mass share one gas. With `alpha = alpha0 = 1` the measured noise
    /// vanishes and the slab is elastic Fourier flow. Validated by
    /// [`crate::enskog::validate`] when the run is built.
    pub fn config_species(&self, species: &[(f64, f64)]) -> Result<DsmcConfig> {
        if species.is_empty() {
            return Err(invalid("mus", "[]", "at least one mass ratio"));
        }
        if self.blocks < 4 {
            return Err(invalid("blocks", self.blocks, ">= 4"));
        }
        if !(self.z_resolved.is_finite() && self.z_resolved >= 0.0) {
            return Err(invalid("z_resolved", self.z_resolved, "finite and >= 0"));
        }
        if !(self.h_mean_free_paths.is_finite() && self.h_mean_free_paths > 0.0) {
            return Err(invalid(
                "h_mean_free_paths",
                self.h_mean_free_paths,
                "finite and > 0",
            ));
        }
        if !(self.transient.is_finite() && self.transient >= 0.0) {
            return Err(invalid("transient", self.transient, "finite and >= 0"));
        }
        let d = self.d as usize;
        let n = density_for_volume_fraction(d, self.phi);
        let mut c = DsmcConfig::new(self.d, self.particles, self.h_mean_free_paths);
        c.system.h = None;
        c.system.h_sigma = Some(self.h_mean_free_paths * units::mean_free_path(d, n));
        c.system.density = Some(n);
        c.system.alpha = self.alpha;
        c.system.temperature_ratio = self.temperature_ratio;
        c.walls.lower.kind = WallKind::Thermal;
        c.walls.upper.kind = WallKind::Thermal;
        c.drive.kind = DriveKind::CaseI;
        c.drive.xi = XiSource::Measured;
        c.numerics.cells = Some(self.cells);
        c.numerics.dt = Some(self.dt);
        c.numerics.enskog_proposal = self.proposal;
        c.sampling.block_time = self.block_time;
        c.sampling.blocks = self.blocks;
        for (k, &(mu, omega)) in species.iter().enumerate() {
            c.impurities.push(ImpuritySpecies {
                name: Some(format!("mu{k}")),
                mu,
                omega,
                alpha0: self.alpha0,
                particles: self.impurities_per_species,
            });
        }
        Ok(c)
    }
}

/// `Lambda` and `chi = T0/T` of one species of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeciesLambda {
    /// Mass ratio `mu`.
    pub mu: f64,
    /// `Lambda` (jackknife over blocks).
    pub lambda: Estimate,
    /// `chi = T0/T` in the bulk (density weighted, jackknife).
    pub chi: Estimate,
    /// Sub-window uniformity check of `Lambda` passed.
    pub uniform: bool,
}

/// The sign of a measured `Lambda`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LambdaSign {
    /// `Lambda > z sigma` (impurity to the cold wall).
    Positive,
    /// `Lambda < -z sigma` (impurity to the hot wall).
    Negative,
    /// `|Lambda| <= z sigma`.
    Unresolved,
}

/// The sign of `lambda` with resolution `z` error bars.
pub fn lambda_sign(lambda: Estimate, z: f64) -> LambdaSign {
    if lambda.value > z * lambda.error {
        LambdaSign::Positive
    } else if lambda.value < -z * lambda.error {
        LambdaSign::Negative
    } else {
        LambdaSign::Unresolved
    }
}

/// Analyse a run's profiles: `Lambda` and `chi` of every impurity species
/// (`mus[k]` the mass ratio of species `k`), in the bulk window leaving out
/// `wall_margin` local mean free paths at each wall, `Lambda` uniformity on two
/// sub-windows.
pub fn species_lambdas(
    series: &ProfileSeries,
    d: Dimension,
    mus: &[f64],
    wall_margin: f64,
) -> Result<Vec<SpeciesLambda>> {
    let w = BulkWindow::resolve(series, BulkWindowSpec::MeanFreePaths(wall_margin), d)?;
    mus.iter()
        .enumerate()
        .map(|(k, &mu)| {
            let td = thermal_diffusion_factor(series, &w, k, 2)?;
            let chi = temperature_ratio(series, &w, k)?.chi;
            Ok(SpeciesLambda {
                mu,
                lambda: td.lambda,
                chi,
                uniform: td.uniform,
            })
        })
        .collect()
}

/// Run one Enskog DSMC Case I slab with one impurity species per `mu` of
/// `mus` (spec [`MarginalSpec::config`], random seed `seed`): gas transient of
/// `spec.transient`, impurities re-placed on the relaxed gas
/// ([`EnskogRun::place_impurities_on_gas`]: `n0/n` uniform), impurity
/// transient of `spec.transient` again, then `spec.blocks` blocks; `Lambda` of
/// each species from [`species_lambdas`].
pub fn measure_lambdas(spec: &MarginalSpec, mus: &[f64], seed: u64) -> Result<Vec<SpeciesLambda>> {
    let species: Vec<(f64, f64)> = mus.iter().map(|&mu| (mu, spec.omega)).collect();
    Ok(measure_fixed_points(spec, &species, seed)?.species)
}

/// `Lambda` of several `(mu, omega)` species measured in one slab run, and the
/// run's bulk gas.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixedPointRun {
    /// One entry per species, in the order given (`mu` as given; the species'
    /// `omega` is the caller's).
    pub species: Vec<SpeciesLambda>,
    /// The bulk gas of the run ([`bulk_gas`], same window as the fit).
    pub gas: BulkGas,
}

/// As [`measure_lambdas`], for species of any `(mu, omega)` in one run
/// ([`MarginalSpec::config_species`]; tracer limit: one gas for all): gas
/// transient of `spec.transient`, impurities re-placed on the gas, impurity
/// transient of `spec.transient`, `spec.blocks` blocks; `Lambda` and `chi`
/// of each species ([`species_lambdas`]) and the bulk gas ([`bulk_gas`]).
pub fn measure_fixed_points(
    spec: &MarginalSpec,
    species: &[(f64, f64)],
    seed: u64,
) -> Result<FixedPointRun> {
    let cfg = spec.config_species(species)?;
    let mut run = EnskogRun::new(&cfg, EnskogOptions::default(), seed)?;
    let steps = (spec.transient * run.derived().mean_free_time / run.derived().dt).round() as u64;
    run.advance(steps);
    run.place_impurities_on_gas();
    let series = run.run_blocks(spec.transient, spec.blocks);
    let d = if spec.d == 2 {
        Dimension::Two
    } else {
        Dimension::Three
    };
    let mus: Vec<f64> = species.iter().map(|s| s.0).collect();
    Ok(FixedPointRun {
        species: species_lambdas(&series, d, &mus, spec.wall_margin)?,
        gas: bulk_gas(&series, d, spec.wall_margin)?,
    })
}

/// An interval of `mu` holding a sign change of `Lambda`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginalBracket {
    /// Largest resolved `mu` below the change.
    pub mu_lower: f64,
    /// Smallest resolved `mu` above the change.
    pub mu_upper: f64,
    /// Sign of `Lambda` at `mu_lower`.
    pub sign_lower: LambdaSign,
    /// The unresolved `mu` values strictly inside (`Lambda` within `z` errors of zero).
    pub unresolved: Vec<f64>,
    /// Zero of the weighted straight line through the points in
    /// `[mu_lower, mu_upper]` (`mu* = -a/b`, error by propagation with the
    /// intercept-slope covariance).
    pub mu_zero: Option<Estimate>,
}

/// Every sign change of `Lambda` among `points` (any order; sorted by `mu`
/// here): consecutive *resolved* points of opposite sign (resolution `z`),
/// with the unresolved points between them. Empty if the resolved points all
/// have one sign (the marginal `mu` then lies outside the scanned range, or
/// among unresolved points at its ends).
pub fn bracket_sign_changes(points: &[SpeciesLambda], z: f64) -> Vec<MarginalBracket> {
    let mut p: Vec<SpeciesLambda> = points
        .iter()
        .copied()
        .filter(|s| s.mu.is_finite() && s.lambda.value.is_finite())
        .collect();
    p.sort_by(|a, b| a.mu.total_cmp(&b.mu));
    let mut out = Vec::new();
    let mut last: Option<(usize, LambdaSign)> = None;
    for (i, s) in p.iter().enumerate() {
        let sg = lambda_sign(s.lambda, z);
        if sg == LambdaSign::Unresolved {
            continue;
        }
        if let Some((j, sj)) = last
            && sj != sg
        {
            let inside = &p[j..=i];
            out.push(MarginalBracket {
                mu_lower: p[j].mu,
                mu_upper: s.mu,
                sign_lower: sj,
                unresolved: p[j + 1..i].iter().map(|q| q.mu).collect(),
                mu_zero: line_zero(inside),
            });
        }
        last = Some((i, sg));
    }
    out
}

fn line_zero(p: &[SpeciesLambda]) -> Option<Estimate> {
    let x: Vec<f64> = p.iter().map(|s| s.mu).collect();
    let y: Vec<f64> = p.iter().map(|s| s.lambda.value).collect();
    let e: Vec<f64> = p.iter().map(|s| s.lambda.error).collect();
    let sig = if e.iter().all(|v| *v > 0.0 && v.is_finite()) {
        Some(e.as_slice())
    } else {
        None
    };
    fit_line(&x, &y, sig).ok()?.zero()
}

/// `count` mass ratios evenly spaced in `ln mu` strictly inside `(lo, hi)`.
pub fn refinement_mus(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (1..=count)
        .map(|i| (a + (b - a) * i as f64 / (count + 1) as f64).exp())
        .collect()
}

/// Outcome of [`search_marginal`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginalSearchResult {
    /// Diameter ratio.
    pub omega: f64,
    /// Species of the first run.
    pub first: Vec<SpeciesLambda>,
    /// Species of the refinement run (empty if no bracket was found).
    pub refined: Vec<SpeciesLambda>,
    /// Brackets on the first run alone.
    pub first_brackets: Vec<MarginalBracket>,
    /// Brackets on the union of both runs' points.
    pub brackets: Vec<MarginalBracket>,
}

/// Measure `Lambda` for the species `mus` in one run (seed `seed`), bracket
/// its sign change(s), then, if `refine > 0` and a bracket exists, run again
/// (seed `seed + 1`) with `refine` species evenly spaced in `ln mu` inside the
/// bracket closest to `mu = 1` in `ln mu` and bracket again on all points.
pub fn search_marginal(
    spec: &MarginalSpec,
    mus: &[f64],
    refine: usize,
    seed: u64,
) -> Result<MarginalSearchResult> {
    if let Some(m) = mus.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
        return Err(invalid("mus", m, "finite and > 0"));
    }
    let first = measure_lambdas(spec, mus, seed)?;
    let first_brackets = bracket_sign_changes(&first, spec.z_resolved);
    let target = first_brackets.iter().min_by(|a, b| {
        let c = |x: &MarginalBracket| (x.mu_lower * x.mu_upper).sqrt().ln().abs();
        c(a).total_cmp(&c(b))
    });
    let refined = match target {
        Some(b) if refine > 0 => measure_lambdas(
            spec,
            &refinement_mus(b.mu_lower, b.mu_upper, refine),
            seed + 1,
        )?,
        _ => Vec::new(),
    };
    let all: Vec<SpeciesLambda> = first.iter().chain(&refined).copied().collect();
    let brackets = bracket_sign_changes(&all, spec.z_resolved);
    Ok(MarginalSearchResult {
        omega: spec.omega,
        first,
        refined,
        first_brackets,
        brackets,
    })
}

/// Seed of replica `r` of master seed `seed` (distinct for distinct `r`;
/// replica 0 is `seed` itself).
pub fn replica_seed(seed: u64, r: u64) -> u64 {
    seed.wrapping_add(r.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// `Lambda` and `chi` of one species combined over independent replicas.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplicaLambda {
    /// The combined values ([`combine_replicas`]); `uniform` if every replica passed.
    pub combined: SpeciesLambda,
    /// `Lambda` of each replica (with its jackknife error).
    pub replicas: Vec<Estimate>,
    /// Replica standard error of the mean, `s/sqrt(R)` (`s` the sample standard
    /// deviation of the replica values; NaN for one replica).
    pub replica_error: f64,
    /// Jackknife error of the mean, `sqrt(sum e_r^2)/R`.
    pub jackknife_error: f64,
}

/// Combine the per-replica results of the same species list (`runs[r][k]`:
/// replica `r`, species `k`). For each species the value is the replica mean
/// and the error the larger of the replica standard error `s/sqrt(R)` and the
/// jackknife error of the mean `sqrt(sum e_r^2)/R` (the replica scatter
/// includes the slow run-level fluctuations the within-run jackknife misses;
/// the jackknife bound guards against a small `s` from few replicas). One
/// replica: its jackknife errors. Errors if the runs do not carry the same
/// species.
pub fn combine_replicas(runs: &[Vec<SpeciesLambda>]) -> Result<Vec<ReplicaLambda>> {
    let Some(first) = runs.first() else {
        return Err(invalid("replicas", 0, ">= 1"));
    };
    if runs
        .iter()
        .any(|r| r.len() != first.len() || r.iter().zip(first).any(|(a, b)| a.mu != b.mu))
    {
        return Err(invalid(
            "replicas",
            "runs with different species",
            "the same mass ratios in every replica",
        ));
    }
    let rn = runs.len() as f64;
    let comb = |xs: &[Estimate]| -> (Estimate, f64, f64) {
        let m = xs.iter().map(|e| e.value).sum::<f64>() / rn;
        let jk = xs.iter().map(|e| e.error * e.error).sum::<f64>().sqrt() / rn;
        let rep = if xs.len() > 1 {
            let v = xs.iter().map(|e| (e.value - m).powi(2)).sum::<f64>() / (rn - 1.0);
            (v / rn).sqrt()
        } else {
            f64::NAN
        };
        let err = if rep.is_finite() { rep.max(jk) } else { jk };
        (Estimate::new(m, err), rep, jk)
    };
    Ok((0..first.len())
        .map(|k| {
            let lam: Vec<Estimate> = runs.iter().map(|r| r[k].lambda).collect();
            let chi: Vec<Estimate> = runs.iter().map(|r| r[k].chi).collect();
            let (l, rep, jk) = comb(&lam);
            let (c, _, _) = comb(&chi);
            ReplicaLambda {
                combined: SpeciesLambda {
                    mu: first[k].mu,
                    lambda: l,
                    chi: c,
                    uniform: runs.iter().all(|r| r[k].uniform),
                },
                replicas: lam,
                replica_error: rep,
                jackknife_error: jk,
            }
        })
        .collect())
}

/// Replica counts of an error-aware search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReplicaBudget {
    /// Replicas run first (at least 2 for a replica error).
    pub min: usize,
    /// Most replicas per species set.
    pub max: usize,
}

impl Default for ReplicaBudget {
    fn default() -> Self {
        ReplicaBudget { min: 3, max: 6 }
    }
}

/// `R` replicas (seeds [`replica_seed`]`(seed, r)`, `r` in `from..to`) of
/// [`measure_lambdas`], run in parallel (results do not depend on the thread count).
fn replica_runs(
    spec: &MarginalSpec,
    mus: &[f64],
    seed: u64,
    from: usize,
    to: usize,
) -> Result<Vec<Vec<SpeciesLambda>>> {
    use rayon::prelude::*;
    (from..to)
        .into_par_iter()
        .map(|r| measure_lambdas(spec, mus, replica_seed(seed, r as u64)))
        .collect()
}

/// Outcome of [`search_marginal_replicated`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplicatedSearchResult {
    /// Diameter ratio.
    pub omega: f64,
    /// Species of the scan, combined over `scan_replicas` replicas.
    pub scan: Vec<ReplicaLambda>,
    /// Replicas of the scan.
    pub scan_replicas: usize,
    /// Species of the refinement (empty if the scan found no bracket).
    pub refined: Vec<ReplicaLambda>,
    /// Replicas of the refinement.
    pub refined_replicas: usize,
    /// Brackets on the scan alone.
    pub scan_brackets: Vec<MarginalBracket>,
    /// Brackets on the union of scan and refinement points.
    pub brackets: Vec<MarginalBracket>,
}

/// Error-aware marginal search with replica errors. Scan: `budget.min`
/// replicas of the species `mus` (seed `seed`), then one replica more at a
/// time while no sign change is bracketed and some species is unresolved, up
/// to `budget.max`. Refinement (if `refine > 0` and a bracket exists):
/// `refine` species evenly spaced in `ln mu` inside the bracket closest to
/// `mu = 1` (seed `seed + 1`), `budget.min` replicas, more while every
/// refinement species is unresolved (no new information), up to `budget.max`.
/// The result brackets the sign change on the union of the combined points:
/// the marginal `mu` lies in `(mu_lower, mu_upper)`, the species left
/// unresolved inside are within `z` replica errors of `Lambda = 0`.
pub fn search_marginal_replicated(
    spec: &MarginalSpec,
    mus: &[f64],
    refine: usize,
    seed: u64,
    budget: ReplicaBudget,
) -> Result<ReplicatedSearchResult> {
    if let Some(m) = mus.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
        return Err(invalid("mus", m, "finite and > 0"));
    }
    if budget.min < 1 || budget.max < budget.min {
        return Err(invalid(
            "replica budget",
            format!("min {} max {}", budget.min, budget.max),
            "1 <= min <= max",
        ));
    }
    let z = spec.z_resolved;
    let mut runs = replica_runs(spec, mus, seed, 0, budget.min)?;
    let mut scan = combine_replicas(&runs)?;
    loop {
        let pts: Vec<SpeciesLambda> = scan.iter().map(|s| s.combined).collect();
        let unresolved = pts
            .iter()
            .any(|p| lambda_sign(p.lambda, z) == LambdaSign::Unresolved);
        if !bracket_sign_changes(&pts, z).is_empty() || !unresolved || runs.len() >= budget.max {
            break;
        }
        let r = runs.len();
        runs.extend(replica_runs(spec, mus, seed, r, r + 1)?);
        scan = combine_replicas(&runs)?;
    }
    let scan_pts: Vec<SpeciesLambda> = scan.iter().map(|s| s.combined).collect();
    let scan_brackets = bracket_sign_changes(&scan_pts, z);
    let target = scan_brackets.iter().min_by(|a, b| {
        let c = |x: &MarginalBracket| (x.mu_lower * x.mu_upper).sqrt().ln().abs();
        c(a).total_cmp(&c(b))
    });
    let (mut refined, mut refined_replicas) = (Vec::new(), 0);
    if let (Some(b), true) = (target, refine > 0) {
        let rm = refinement_mus(b.mu_lower, b.mu_upper, refine);
        let mut rr = replica_runs(spec, &rm, seed + 1, 0, budget.min)?;
        refined = combine_replicas(&rr)?;
        while rr.len() < budget.max
            && refined
                .iter()
                .all(|s| lambda_sign(s.combined.lambda, z) == LambdaSign::Unresolved)
        {
            let r = rr.len();
            rr.extend(replica_runs(spec, &rm, seed + 1, r, r + 1)?);
            refined = combine_replicas(&rr)?;
        }
        refined_replicas = rr.len();
    }
    let all: Vec<SpeciesLambda> = scan_pts
        .iter()
        .copied()
        .chain(refined.iter().map(|s| s.combined))
        .collect();
    Ok(ReplicatedSearchResult {
        omega: spec.omega,
        scan,
        scan_replicas: runs.len(),
        refined,
        refined_replicas,
        scan_brackets,
        brackets: bracket_sign_changes(&all, z),
    })
}

/// The gas in the bulk window of a slab run: local volume fraction
/// `phi_c = n_c V_d`, `ln T_c` and fit weight `n_c` per bulk cell (mean over blocks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BulkGas {
    /// Local volume fraction per bulk cell.
    pub phi: Vec<f64>,
    /// `ln T` per bulk cell.
    pub ln_t: Vec<f64>,
    /// Fit weight per bulk cell (the gas density: the impurity count, hence
    /// the inverse variance of `ln(n0/n)`, is proportional to it).
    pub weight: Vec<f64>,
}

/// The bulk gas of `series` in the window leaving out `wall_margin` local mean
/// free paths at each wall (as [`species_lambdas`]).
pub fn bulk_gas(series: &ProfileSeries, d: Dimension, wall_margin: f64) -> Result<BulkGas> {
    use granseg_analysis::profile::field;
    let w = BulkWindow::resolve(series, BulkWindowSpec::MeanFreePaths(wall_margin), d)?;
    let m = series.mean_block(None)?;
    let n = m.field(field::N)?;
    let t = m.field(field::T)?;
    let vd = crate::enskog::particle_volume(d.get() as usize);
    let cells = w.cells();
    Ok(BulkGas {
        phi: cells.clone().map(|c| n[c] * vd).collect(),
        ln_t: cells.clone().map(|c| t[c].ln()).collect(),
        weight: cells.map(|c| n[c]).collect(),
    })
}

/// The `Lambda` a slab fit measures when the local thermal diffusion factor
/// depends on the local volume fraction, `Lambda(phi(y))`: integrate
/// `d(-ln(n0/n))/d ln T = Lambda(phi)` over the bulk cells (trapezoidal rule,
/// `Lambda` at the mean `phi` of neighbouring cells) and fit the result
/// against `ln T` with the weights of `gas` (weighted least-squares slope).
/// Equals `Lambda(phi)` when `phi` is uniform; otherwise a weighted average
/// over the slab's range of `phi` (in a Case I slab `phi ~ 1/T` varies by
/// `T+/T-`). NaN if `lambda_of_phi` is NaN somewhere or the window has fewer
/// than 2 cells.
pub fn slab_lambda(gas: &BulkGas, lambda_of_phi: impl Fn(f64) -> f64) -> f64 {
    let n = gas.phi.len();
    if n < 2 {
        return f64::NAN;
    }
    let mut z = vec![0.0; n];
    for c in 1..n {
        let l = lambda_of_phi(0.5 * (gas.phi[c] + gas.phi[c - 1]));
        z[c] = z[c - 1] + l * (gas.ln_t[c] - gas.ln_t[c - 1]);
    }
    let sw: f64 = gas.weight.iter().sum();
    let xm = gas
        .ln_t
        .iter()
        .zip(&gas.weight)
        .map(|(x, w)| x * w)
        .sum::<f64>()
        / sw;
    let zm = z.iter().zip(&gas.weight).map(|(x, w)| x * w).sum::<f64>() / sw;
    let (mut sxz, mut sxx) = (0.0, 0.0);
    for c in 0..n {
        let dx = gas.ln_t[c] - xm;
        sxz += gas.weight[c] * dx * (z[c] - zm);
        sxx += gas.weight[c] * dx * dx;
    }
    sxz / sxx
}

/// Root in `mu` of `f(mu)` in `[lo, hi]` by bisection in `ln mu` (60
/// halvings); `None` if `f` has the same sign (or is NaN) at both ends.
pub fn mu_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let (fa, fb) = (f(lo), f(hi));
    if !(fa.is_finite() && fb.is_finite()) || fa * fb > 0.0 {
        return None;
    }
    let mut sa = fa;
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        let fm = f(m.exp());
        if !fm.is_finite() {
            return None;
        }
        if (fm > 0.0) == (sa > 0.0) {
            a = m;
            sa = fm;
        } else {
            b = m;
        }
    }
    Some((0.5 * (a + b)).exp())
}
