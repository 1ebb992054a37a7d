//! Enskog DSMC `Lambda` at fixed `(omega, mu)` points (issue 4, the Fig. 4
//! state) against the Enskog tracer theory, and the exact check of a
//! mechanically identical impurity (`Lambda = 0`) at the converged
//! resolution. The long runs are ignored tests that print tables; see
//! `docs/derivations/enskog_dsmc_validation.md` (section 7).
//!
//! Environment of the ignored tests (all optional):
//! `FP_PHI` (0.1), `FP_RESOLUTION` = "dt cells" (0.02 48), `FP_PARTICLES`
//! (gas), `FP_IMPURITIES` (per species), `FP_REPLICAS`, `FP_BLOCKS`,
//! `FP_TRANSIENT`, `FP_SEED`, `FP_SPECIES` = "omega mu omega mu ...", `FP_TEMPERATURE_RATIO`
//! (T+/T-, 3), `FP_H` (width in dilute mean free paths, 12) and
//! `FP_CASE` = "case_i" | "fourier" (identical impurity only), `FP_PROPOSAL` =
//! "split" | "binned" | "uniform" (default: the engine's `auto`).

use granseg_analysis::stats::Estimate;
use granseg_core::Mechanics;
use granseg_dsmc::marginal::{
    FixedPointRun, MarginalSpec, SpeciesLambda, combine_replicas, measure_fixed_points,
    replica_seed, slab_lambda,
};
use granseg_theory::diffusion::enskog::{EnskogSonine, thermal_diffusion_factor};
use granseg_theory::gas::transport::CumulantCorrection;
use std::io::Write;

fn env_f(key: &str, default: f64) -> f64 {
    std::env::var(key).map_or(default, |v| v.parse().unwrap())
}

fn env_list(key: &str, default: &str) -> Vec<f64> {
    std::env::var(key)
        .unwrap_or(default.into())
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

/// The Fig. 4 spec at the converged resolution, sized by the environment.
fn spec_from_env(particles: u64, per_species: u64, blocks: usize) -> MarginalSpec {
    let mut s = MarginalSpec::fig4(1.0);
    s.phi = env_f("FP_PHI", 0.1);
    let r = env_list("FP_RESOLUTION", "0.02 48");
    s.dt = r[0];
    s.cells = r[1] as usize;
    s.particles = env_f("FP_PARTICLES", particles as f64) as u64;
    s.impurities_per_species = env_f("FP_IMPURITIES", per_species as f64) as u64;
    s.blocks = env_f("FP_BLOCKS", blocks as f64) as usize;
    s.transient = env_f("FP_TRANSIENT", 30.0);
    s.temperature_ratio = env_f("FP_TEMPERATURE_RATIO", s.temperature_ratio);
    s.h_mean_free_paths = env_f("FP_H", s.h_mean_free_paths);
    // the candidate proposal (default: the engine's `auto`)
    if let Ok(p) = std::env::var("FP_PROPOSAL") {
        s.proposal = Some(p.parse().expect("FP_PROPOSAL"));
    }
    s
}

/// `R` replicas of one fixed-point run (one at a time; each printed as it ends).
fn replicas(spec: &MarginalSpec, species: &[(f64, f64)], seed: u64, r: u64) -> Vec<FixedPointRun> {
    (0..r)
        .map(|k| {
            let t = std::time::Instant::now();
            let run = measure_fixed_points(spec, species, replica_seed(seed, k)).unwrap();
            let vals: Vec<String> = run
                .species
                .iter()
                .map(|x| format!("{:+.4}+-{:.4}", x.lambda.value, x.lambda.error))
                .collect();
            println!(
                "  replica {k}: {:.0} s wall, Lambda {}",
                t.elapsed().as_secs_f64(),
                vals.join(" ")
            );
            std::io::stdout().flush().ok();
            run
        })
        .collect()
}

fn describe(spec: &MarginalSpec) -> String {
    format!(
        "d = 3, phi = {}, alpha = {}, alpha0 = {}, T+/T- = {}, h = {} mfp, dt = {}, {} cells, N = {}, N0 = {}/species, {} + {} mft transient, {} blocks x {} mft",
        spec.phi,
        spec.alpha,
        spec.alpha0,
        spec.temperature_ratio,
        spec.h_mean_free_paths,
        spec.dt,
        spec.cells,
        spec.particles,
        spec.impurities_per_species,
        spec.transient,
        spec.transient,
        spec.blocks,
        spec.block_time
    )
}

/// Mechanically identical impurity (mu = omega = 1, alpha0 = alpha) at
/// phi = 0.1 and the converged resolution, as many impurities as gas
/// particles, replicas: `Lambda = 0` and `chi = 1` exactly. `FP_CASE =
/// "fourier"`: elastic (alpha = alpha0 = 1, T+/T- = 2, no noise), otherwise
/// Case I (alpha = alpha0 = 0.8, T+/T- = 3).
#[test]
#[ignore]
fn identical_impurity_lambda_converged() {
    let mut spec = spec_from_env(20000, 20000, 36);
    let fourier = std::env::var("FP_CASE").is_ok_and(|v| v == "fourier");
    if fourier {
        spec.alpha = 1.0;
        spec.alpha0 = 1.0;
        spec.temperature_ratio = 2.0;
    }
    let reps = env_f("FP_REPLICAS", 3.0) as u64;
    let seed = env_f("FP_SEED", 4100.0) as u64;
    println!(
        "identical impurity ({}): {}",
        if fourier { "Fourier" } else { "Case I" },
        describe(&spec)
    );
    let runs = replicas(&spec, &[(1.0, 1.0)], seed, reps);
    let sl: Vec<Vec<SpeciesLambda>> = runs.iter().map(|r| r.species.clone()).collect();
    let c = &combine_replicas(&sl).unwrap()[0];
    println!(
        "IDENTICAL {}: Lambda = {:+.4} +- {:.4} (replica err {:.4}, jackknife {:.4}, {} replicas), chi = {:.4} +- {:.4}",
        if fourier { "fourier" } else { "case_i" },
        c.combined.lambda.value,
        c.combined.lambda.error,
        c.replica_error,
        c.jackknife_error,
        reps,
        c.combined.chi.value,
        c.combined.chi.error
    );
}

/// Theory `Lambda` (three Sonine levels) at uniform `phi` and for the slab's
/// `phi(y)` ([`slab_lambda`] over the measured bulk gas).
fn theory_lambdas(spec: &MarginalSpec, gas: &[FixedPointRun], mu: f64, omega: f64) -> String {
    EnskogSonine::ALL
        .iter()
        .map(|&l| {
            let m = Mechanics::new(3, spec.alpha, spec.alpha0, mu, omega).unwrap();
            let f = |phi: f64| {
                thermal_diffusion_factor(&m, phi, l, CumulantCorrection::FirstSonine)
                    .unwrap_or(f64::NAN)
            };
            let slab: Vec<f64> = gas.iter().map(|r| slab_lambda(&r.gas, f)).collect();
            let slab = slab.iter().sum::<f64>() / slab.len() as f64;
            format!("{:+.4}/{:+.4}", f(spec.phi), slab)
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `Lambda` at fixed `(omega, mu)` (not only the roots), all species in one
/// run per replica, against the theory at the three Sonine levels.
#[test]
#[ignore]
fn fixed_point_lambda_table() {
    let spec = spec_from_env(20000, 6000, 36);
    let om_mu = env_list(
        "FP_SPECIES",
        "0.5 0.6 0.5 0.74 0.5 0.86 0.5 1.0 2 1.2 2 1.44 2 1.86 2 2.4 1 2 1 0.5",
    );
    let species: Vec<(f64, f64)> = om_mu.chunks(2).map(|c| (c[1], c[0])).collect();
    let reps = env_f("FP_REPLICAS", 3.0) as u64;
    let seed = env_f("FP_SEED", 4200.0) as u64;
    println!("fixed points: {}", describe(&spec));
    let runs = replicas(&spec, &species, seed, reps);
    let sl: Vec<Vec<SpeciesLambda>> = runs.iter().map(|r| r.species.clone()).collect();
    let comb = combine_replicas(&sl).unwrap();
    let g = &runs[0].gas;
    println!(
        "bulk gas (replica 0): {} cells, phi {:.4} to {:.4}, T {:.3} to {:.3}",
        g.phi.len(),
        g.phi.iter().cloned().fold(f64::INFINITY, f64::min),
        g.phi.iter().cloned().fold(0.0, f64::max),
        g.ln_t[0].exp(),
        g.ln_t[g.ln_t.len() - 1].exp()
    );
    // the bulk gas's d ln n/d ln T (uniform pressure: -1/(1 + d ln p*/d ln phi))
    for (r, run) in runs.iter().enumerate() {
        let g = &run.gas;
        let x: Vec<f64> = g.ln_t.clone();
        let y: Vec<f64> = g.phi.iter().map(|p| p.ln()).collect();
        let f = granseg_analysis::fit::fit_line(&x, &y, None).unwrap();
        let phi_m = g.phi.iter().sum::<f64>() / g.phi.len() as f64;
        let d3 = granseg_core::Dimension::Three;
        let ps = |p: f64| {
            granseg_theory::gas::contact::compressibility_factor(d3, spec.alpha, p).unwrap()
        };
        let h = 1e-5;
        let dlp = (ps(phi_m + h).ln() - ps(phi_m - h).ln()) / (2.0 * h) * phi_m;
        println!(
            "  replica {r}: bulk d ln n/d ln T = {:+.4} +- {:.4}; uniform-pressure EOS at the mean bulk phi {phi_m:.4}: {:+.4}",
            f.slope.value,
            f.slope.error,
            -1.0 / (1.0 + dlp)
        );
    }
    println!(
        "| omega | mu | DSMC Lambda | replica err | jackknife | DSMC chi | theory Lambda phi/slab (1st std, 1st mod, 2nd) |"
    );
    for (x, &(mu, omega)) in comb.iter().zip(&species) {
        let c = x.combined;
        let e = |v: Estimate| format!("{:+.4} +- {:.4}", v.value, v.error);
        println!(
            "| {omega} | {mu} | {} | {:.4} | {:.4} | {:.4} +- {:.4} | {} |",
            e(c.lambda),
            x.replica_error,
            x.jackknife_error,
            c.chi.value,
            c.chi.error,
            theory_lambdas(&spec, &runs, mu, omega)
        );
    }
}
