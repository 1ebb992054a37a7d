//! Marginal mass ratio by Enskog DSMC: the bracket logic on synthetic values,
//! a mechanically identical impurity (Lambda = 0 exactly), and the issue-4 runs
//! (ignored, they print the table against the three Sonine levels).

mod common;
use common::mean_err;
use granseg_analysis::stats::Estimate;
use granseg_core::Dimension;
use granseg_core::Mechanics;
use granseg_dsmc::marginal::{
    BulkGas, LambdaSign, MarginalSpec, ReplicaBudget, SpeciesLambda, bracket_sign_changes,
    bulk_gas, combine_replicas, lambda_sign, measure_lambdas, mu_root, refinement_mus,
    replica_seed, search_marginal, search_marginal_replicated, slab_lambda,
};
use granseg_theory::diffusion::enskog::{
    EnskogSonine, MarginalSearch, marginal_curve, temperature_ratio_white_noise,
    thermal_diffusion_factor,
};
use granseg_theory::gas::transport::CumulantCorrection;

fn pt(mu: f64, v: f64, e: f64) -> SpeciesLambda {
    SpeciesLambda {
        mu,
        lambda: Estimate::new(v, e),
        chi: Estimate::new(1.0, 0.0),
        uniform: true,
    }
}

#[test]
fn bracket_logic_on_synthetic_values() {
    assert_eq!(
        lambda_sign(Estimate::new(0.05, 0.02), 2.0),
        LambdaSign::Positive
    );
    assert_eq!(
        lambda_sign(Estimate::new(-0.05, 0.02), 2.0),
        LambdaSign::Negative
    );
    assert_eq!(
        lambda_sign(Estimate::new(0.03, 0.02), 2.0),
        LambdaSign::Unresolved
    );
    // Lambda = 0.5 (mu - 1.3), errors 0.02, unsorted input: points at 1.25 and
    // 1.32 are within 2 sigma of zero
    let mus = [1.6, 1.1, 1.32, 1.8, 1.25];
    let p: Vec<SpeciesLambda> = mus.iter().map(|&m| pt(m, 0.5 * (m - 1.3), 0.02)).collect();
    let b = bracket_sign_changes(&p, 2.0);
    assert_eq!(b.len(), 1);
    assert_eq!((b[0].mu_lower, b[0].mu_upper), (1.1, 1.6));
    assert_eq!(b[0].sign_lower, LambdaSign::Negative);
    assert_eq!(b[0].unresolved, vec![1.25, 1.32]);
    let z = b[0].mu_zero.unwrap();
    assert!((z.value - 1.3).abs() < 1e-12, "{z:?}");
    // all one sign: no bracket
    let q: Vec<SpeciesLambda> = mus.iter().map(|&m| pt(m, 0.1 + m, 0.01)).collect();
    assert!(bracket_sign_changes(&q, 2.0).is_empty());
    // two sign changes
    let r = [pt(0.5, 1.0, 0.1), pt(1.0, -1.0, 0.1), pt(2.0, 1.0, 0.1)];
    let b = bracket_sign_changes(&r, 2.0);
    assert_eq!(b.len(), 2);
    assert_eq!((b[1].mu_lower, b[1].mu_upper), (1.0, 2.0));
    // refinement points strictly inside, geometric
    let m = refinement_mus(1.0, 4.0, 3);
    assert!((m[1] - 2.0).abs() < 1e-12 && m[0] > 1.0 && m[2] < 4.0);
}

/// Replica combination: mean of the replicas, error the larger of the replica
/// standard error and the jackknife error of the mean.
#[test]
fn replicas_combine_with_the_larger_of_scatter_and_jackknife_errors() {
    // scatter dominates: values 0.1, 0.3, 0.2 (s = 0.1, s/sqrt 3 = 0.0577), jackknife 0.01
    let runs: Vec<Vec<SpeciesLambda>> = [0.1, 0.3, 0.2]
        .iter()
        .map(|&v| vec![pt(2.0, v, 0.01), pt(0.5, -v, 0.2)])
        .collect();
    let c = combine_replicas(&runs).unwrap();
    assert!((c[0].combined.lambda.value - 0.2).abs() < 1e-12);
    assert!((c[0].combined.lambda.error - 0.1 / 3f64.sqrt()).abs() < 1e-12);
    assert!((c[0].jackknife_error - 0.01 * 3f64.sqrt() / 3.0).abs() < 1e-12);
    // jackknife dominates: sqrt(3 x 0.04)/3 = 0.1155 > 0.0577
    assert!((c[1].combined.lambda.error - (0.12f64).sqrt() / 3.0).abs() < 1e-12);
    assert_eq!(c[1].combined.mu, 0.5);
    // one replica: its own error; mismatched species: error
    let one = combine_replicas(&runs[..1]).unwrap();
    assert_eq!(one[0].combined.lambda, Estimate::new(0.1, 0.01));
    let bad = vec![runs[0].clone(), vec![pt(3.0, 0.1, 0.1), pt(0.5, 0.1, 0.1)]];
    assert!(combine_replicas(&bad).is_err());
    assert!(combine_replicas(&[]).is_err());
    // distinct replica seeds
    assert_ne!(replica_seed(5, 1), replica_seed(5, 2));
    assert_eq!(replica_seed(5, 0), 5);
    let s = MarginalSpec::fig4(1.0);
    let e = search_marginal_replicated(&s, &[1.0], 0, 1, ReplicaBudget { min: 3, max: 2 })
        .unwrap_err()
        .to_string();
    assert!(e.contains("replica"), "{e}");
}

#[test]
fn bad_parameters_are_errors_naming_them() {
    let s = MarginalSpec::fig4(1.0);
    let e = s.config(&[]).unwrap_err().to_string();
    assert!(e.contains("mus"), "{e}");
    let mut t = s.clone();
    t.blocks = 2;
    assert!(t.config(&[1.0]).unwrap_err().to_string().contains("blocks"));
    let e = search_marginal(&s, &[1.0, -2.0], 0, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("mus") && e.contains("-2"), "{e}");
    let mut u = s.clone();
    u.phi = 0.7;
    let e = measure_lambdas(&u, &[1.0], 1).unwrap_err().to_string();
    assert!(e.contains("phi"), "{e}");
}

/// Two species mechanically identical to the gas (mu = omega = 1,
/// alpha0 = alpha) in one Case I slab with a temperature gradient: each is a
/// gas particle, so n0/n is uniform and Lambda = 0, chi = 1 exactly.
///
/// The within-run jackknife error of such a short run is about half the
/// seed-to-seed scatter of its Lambda (slow fluctuations of the impurity
/// profile; `dsmc_enskog.md` sections 9.5 and 10.5), so a fixed-seed test
/// against a multiple of the jackknife error fails by chance for a large
/// fraction of trajectories. Here the error comes from the scatter of
/// `R = 8` independent replicas (seeds `replica_seed(11, r)`): the mean over
/// replicas of the two species' mean, `t = mean/(s/sqrt(R))` with `R - 1 = 7`
/// degrees of freedom, must satisfy `|t| < 5.408` (Student's t, two-sided
/// 0.1%: one chance failure per thousand trajectories); `chi - 1` likewise,
/// with the 1e-3 allowance of the single-run version.
#[test]
fn identical_impurities_have_zero_lambda() {
    let mut s = MarginalSpec::fig4(1.0);
    s.particles = 5000;
    s.impurities_per_species = 3000;
    s.h_mean_free_paths = 8.0;
    s.cells = 16;
    s.dt = 0.04;
    s.blocks = 10;
    s.block_time = 4.0;
    s.transient = 15.0;
    const R: u64 = 8;
    const T_7_0999: f64 = 5.408;
    // independent replicas, one thread each (results do not depend on the threads)
    let runs: Vec<Vec<SpeciesLambda>> = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..R)
            .map(|rep| {
                let s = &s;
                sc.spawn(move || measure_lambdas(s, &[1.0, 1.0], replica_seed(11, rep)).unwrap())
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let (mut lam, mut chi) = (Vec::new(), Vec::new());
    for (rep, r) in runs.iter().enumerate() {
        for x in r {
            println!(
                "identical, replica {rep}: Lambda = {:.4} +- {:.4}, chi = {:.4} +- {:.4}",
                x.lambda.value, x.lambda.error, x.chi.value, x.chi.error
            );
            assert!(x.lambda.error > 0.0 && x.lambda.error < 0.1);
        }
        lam.push(0.5 * (r[0].lambda.value + r[1].lambda.value));
        chi.push(0.5 * (r[0].chi.value + r[1].chi.value));
    }
    // mean and standard error of the replica values (independent, as block values)
    let (l, el) = mean_err(&lam);
    let (c, ec) = mean_err(&chi);
    println!(
        "identical, {R} replicas: Lambda = {l:.4} +- {el:.4} (t = {:.2}), chi = {c:.4} +- {ec:.4}",
        l / el
    );
    assert!(el > 0.0 && l.abs() < T_7_0999 * el, "Lambda {l} +- {el}");
    assert!((c - 1.0).abs() < T_7_0999 * ec + 1e-3, "chi {c} +- {ec}");
}

fn theory(omega: f64) -> Vec<(EnskogSonine, Option<f64>)> {
    marginal_curve(
        Dimension::Three,
        0.8,
        0.8,
        0.1,
        &[omega],
        &EnskogSonine::ALL,
        CumulantCorrection::FirstSonine,
        MarginalSearch::default(),
    )
    .unwrap()
    .remove(0)
    .mu
}

fn fig4_run(omega: f64, mus: &[f64], seed: u64) {
    spec_run(MarginalSpec::fig4(omega), mus, seed);
}

fn spec_run(spec: MarginalSpec, mus: &[f64], seed: u64) {
    let omega = spec.omega;
    let t0 = std::time::Instant::now();
    let r = search_marginal(&spec, mus, 3, seed).unwrap();
    println!(
        "omega = {omega} (d = 3, alpha = alpha0 = 0.8, phi = {}, T+/T- = {}, h = {} mfp, N = {}, N0 = {}/species, {} blocks x {} mft), wall time {:.0} s",
        spec.phi,
        spec.temperature_ratio,
        spec.h_mean_free_paths,
        spec.particles,
        spec.impurities_per_species,
        spec.blocks,
        spec.block_time,
        t0.elapsed().as_secs_f64()
    );
    for (name, set) in [("first", &r.first), ("refined", &r.refined)] {
        for x in set.iter() {
            let th: Vec<String> = EnskogSonine::ALL
                .iter()
                .map(|&l| {
                    let m = Mechanics::new(3, 0.8, 0.8, x.mu, omega).unwrap();
                    let v =
                        thermal_diffusion_factor(&m, spec.phi, l, CumulantCorrection::FirstSonine);
                    format!("{:+.4}", v.unwrap_or(f64::NAN))
                })
                .collect();
            println!(
                "  {name:8} mu = {:.4}: Lambda = {:+.4} +- {:.4} ({:?}), chi = {:.4} +- {:.4}, uniform {}; theory Lambda (1st std, 1st mod, 2nd) {}",
                x.mu,
                x.lambda.value,
                x.lambda.error,
                lambda_sign(x.lambda, spec.z_resolved),
                x.chi.value,
                x.chi.error,
                x.uniform,
                th.join(" ")
            );
        }
    }
    for b in &r.brackets {
        println!(
            "  bracket: mu in ({:.4}, {:.4}), unresolved inside {:?}, linear zero {:?}",
            b.mu_lower, b.mu_upper, b.unresolved, b.mu_zero
        );
    }
    for (l, m) in theory(omega) {
        println!("  theory {l:?}: marginal mu = {m:?}");
    }
}

#[test]
#[ignore]
fn marginal_mu_omega_2() {
    fig4_run(2.0, &[1.1, 1.3, 1.45, 1.6, 1.8], 21);
}

#[test]
#[ignore]
fn marginal_mu_omega_half() {
    fig4_run(0.5, &[0.6, 0.68, 0.74, 0.8, 0.9], 31);
}

#[test]
#[ignore]
fn marginal_mu_omega_1_5() {
    fig4_run(1.5, &[1.1, 1.3, 1.5, 1.7, 1.9], 41);
}

/// Theory `Lambda(mu)` at the species of the runs above (three Sonine levels).
#[test]
#[ignore]
fn theory_lambda_table() {
    for (omega, mus) in [
        (2.0, vec![1.1, 1.3, 1.45, 1.6, 1.8]),
        (0.5, vec![0.6, 0.68, 0.74, 0.8, 0.9]),
        (1.5, vec![1.0, 1.1, 1.2, 1.3, 1.45]),
        (2.0, vec![2.0, 2.2, 2.5, 3.0]),
        (0.5, vec![0.85, 0.95, 1.05, 1.15, 1.3]),
    ] {
        for mu in mus {
            let th: Vec<String> = EnskogSonine::ALL
                .iter()
                .map(|&l| {
                    let m = Mechanics::new(3, 0.8, 0.8, mu, omega).unwrap();
                    let v = thermal_diffusion_factor(&m, 0.1, l, CumulantCorrection::FirstSonine);
                    format!("{:+.4}", v.unwrap_or(f64::NAN))
                })
                .collect();
            let m = Mechanics::new(3, 0.8, 0.8, mu, omega).unwrap();
            let chi = temperature_ratio_white_noise(&m, 0.1, CumulantCorrection::FirstSonine)
                .unwrap_or(f64::NAN);
            let second = EnskogSonine::ALL[2];
            let lp: Vec<String> = [0.06, 0.08, 0.12, 0.14]
                .iter()
                .map(|&phi| {
                    let v =
                        thermal_diffusion_factor(&m, phi, second, CumulantCorrection::FirstSonine);
                    format!("{:+.4}", v.unwrap_or(f64::NAN))
                })
                .collect();
            println!(
                "omega = {omega} mu = {mu}: theory Lambda {}; chi_I {chi:.4}; 2nd-level Lambda at phi = 0.06, 0.08, 0.12, 0.14: {}",
                th.join(" "),
                lp.join(" ")
            );
        }
        for (l, m) in theory(omega) {
            println!("  theory {l:?}: marginal mu = {m:?}");
        }
    }
}

/// Wider scan at omega = 2 (the first scan found Lambda < 0 up to mu = 1.8).
#[test]
#[ignore]
fn marginal_mu_omega_2_wide() {
    fig4_run(2.0, &[1.8, 2.0, 2.2, 2.5, 3.0], 22);
}

/// Wider scan at omega = 0.5 (the first scan found Lambda < 0 up to mu = 0.9).
#[test]
#[ignore]
fn marginal_mu_omega_half_wide() {
    fig4_run(0.5, &[0.85, 0.95, 1.05, 1.15, 1.3], 32);
}

/// Near-dilute control (phi = 0.001, same slab in mean free paths, omega = 2):
/// separates a dense-gas (non-local) discrepancy from one of the slab itself.
#[test]
#[ignore]
fn lambda_near_dilute_omega_2() {
    let mut s = MarginalSpec::fig4(2.0);
    s.phi = 0.001;
    spec_run(s, &[1.2, 1.6, 2.0], 51);
}

/// Weak-gradient control at phi = 0.1, omega = 2 (T+/T- = 1.5: the local volume
/// fraction varies less across the slab).
#[test]
#[ignore]
fn lambda_weak_gradient_omega_2() {
    let mut s = MarginalSpec::fig4(2.0);
    s.temperature_ratio = 1.5;
    spec_run(s, &[1.6, 2.0, 2.5], 61);
}

/// Wall-layer control: as [`lambda_weak_gradient_omega_2`] with a bulk window
/// leaving out 4 local mean free paths at each wall instead of 2.
#[test]
#[ignore]
fn lambda_weak_gradient_wide_margin_omega_2() {
    let mut s = MarginalSpec::fig4(2.0);
    s.temperature_ratio = 1.5;
    s.wall_margin = 4.0;
    spec_run(s, &[1.6, 2.0, 2.5], 61);
}

/// The issue-4 Fig. 4 spec at reduced size (minutes per omega on one core):
/// 12000 gas particles, 5000 impurities per species, 36 blocks of 5 mean free
/// times after 30 (gas) + 30 (impurities re-placed on the gas) of transient.
fn fig4_small(omega: f64) -> MarginalSpec {
    let mut s = MarginalSpec::fig4(omega);
    s.particles = 12000;
    s.impurities_per_species = 5000;
    s.blocks = 36;
    s.transient = 30.0;
    s
}

/// Theory marginal `mu` for the slab: the root of the slab-fit `Lambda`
/// ([`slab_lambda`]) over the measured bulk gas, at each Sonine level.
fn slab_theory_roots(gas: &BulkGas, omega: f64, guess: f64) -> Vec<Option<f64>> {
    EnskogSonine::ALL
        .iter()
        .map(|&l| {
            let f = |mu: f64| {
                let m = Mechanics::new(3, 0.8, 0.8, mu, omega).unwrap();
                slab_lambda(gas, |phi| {
                    thermal_diffusion_factor(&m, phi, l, CumulantCorrection::FirstSonine)
                        .unwrap_or(f64::NAN)
                })
            };
            mu_root(f, 0.6 * guess, 1.8 * guess)
        })
        .collect()
}

/// The bulk gas of the Fig. 4 slab (the gas does not depend on the tracer species).
fn fig4_bulk_gas() -> BulkGas {
    use granseg_dsmc::enskog::{EnskogOptions, EnskogRun};
    let s = fig4_small(1.0);
    let mut c = s.config(&[1.0]).unwrap();
    c.impurities.clear();
    c.system.particles = 30000;
    let mut run = EnskogRun::new(&c, EnskogOptions::default(), 77).unwrap();
    let series = run.run_blocks(40.0, 24);
    bulk_gas(&series, Dimension::Three, s.wall_margin).unwrap()
}

/// Fig. 4 data: for each omega (`FIG4_OMEGAS`, default 0.5, 0.75, 1.25, 1.5,
/// 1.75, 2) six species around the theory marginal mu, replicas (3, up to 4),
/// the DSMC bracket against the theory at phi = 0.1 and the theory for the
/// slab's phi(y).
#[test]
#[ignore]
fn fig4_table() {
    let omegas: Vec<f64> = std::env::var("FIG4_OMEGAS")
        .unwrap_or("0.5 0.75 1.25 1.5 1.75 2".into())
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let t0 = std::time::Instant::now();
    let gas = fig4_bulk_gas();
    let mean_phi = gas.phi.iter().sum::<f64>() / gas.phi.len() as f64;
    println!(
        "bulk gas: {} cells, phi from {:.4} to {:.4} (mean {mean_phi:.4}), T from {:.3} to {:.3} ({:.0} s)",
        gas.phi.len(),
        gas.phi.iter().cloned().fold(f64::INFINITY, f64::min),
        gas.phi.iter().cloned().fold(0.0, f64::max),
        gas.ln_t[0].exp(),
        gas.ln_t[gas.ln_t.len() - 1].exp(),
        t0.elapsed().as_secs_f64()
    );
    for (k, &omega) in omegas.iter().enumerate() {
        let th: Vec<Option<f64>> = theory(omega).into_iter().map(|x| x.1).collect();
        let guess = th[2].unwrap_or(1.0);
        let slab = slab_theory_roots(&gas, omega, guess);
        // FIG4_FACTORS: species at these multiples of the theory root
        let factors: Vec<f64> = std::env::var("FIG4_FACTORS")
            .unwrap_or("0.88 0.97 1.075 1.19 1.31 1.45".into())
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let mus: Vec<f64> = factors
            .iter()
            .map(|f| (f * guess * 1000.0).round() / 1000.0)
            .collect();
        let mut spec = fig4_small(omega);
        // FIG4_RESOLUTION="dt cells" (default MarginalSpec::fig4: 0.02 48)
        if let Ok(r) = std::env::var("FIG4_RESOLUTION") {
            let x: Vec<f64> = r.split_whitespace().map(|t| t.parse().unwrap()).collect();
            spec.dt = x[0];
            spec.cells = x[1] as usize;
        }
        let max_replicas = std::env::var("FIG4_MAX_REPLICAS").map_or(4, |v| v.parse().unwrap());
        let t1 = std::time::Instant::now();
        let r = search_marginal_replicated(
            &spec,
            &mus,
            0,
            1000 + 10 * k as u64,
            ReplicaBudget {
                min: 3,
                max: max_replicas,
            },
        )
        .unwrap();
        println!(
            "omega = {omega} (dt = {}, cells = {}): {} replicas, {:.0} s",
            spec.dt,
            spec.cells,
            r.scan_replicas,
            t1.elapsed().as_secs_f64()
        );
        for x in &r.scan {
            let c = x.combined;
            let tl: Vec<String> = EnskogSonine::ALL
                .iter()
                .map(|&l| {
                    let m = Mechanics::new(3, 0.8, 0.8, c.mu, omega).unwrap();
                    let uni = thermal_diffusion_factor(&m, 0.1, l, CumulantCorrection::FirstSonine)
                        .unwrap_or(f64::NAN);
                    let sl = slab_lambda(&gas, |phi| {
                        thermal_diffusion_factor(&m, phi, l, CumulantCorrection::FirstSonine)
                            .unwrap_or(f64::NAN)
                    });
                    format!("{uni:+.3}/{sl:+.3}")
                })
                .collect();
            let reps: Vec<String> = x
                .replicas
                .iter()
                .map(|e| format!("{:+.3}", e.value))
                .collect();
            println!(
                "  mu = {:.3}: Lambda = {:+.4} +- {:.4} (replica err {:.4}, jackknife {:.4}; replicas {}), chi = {:.4} +- {:.4}; theory Lambda phi=0.1/slab (1st std, 1st mod, 2nd) {}",
                c.mu,
                c.lambda.value,
                c.lambda.error,
                x.replica_error,
                x.jackknife_error,
                reps.join(" "),
                c.chi.value,
                c.chi.error,
                tl.join(" ")
            );
        }
        let f = |o: Option<f64>| o.map_or("none".to_string(), |v| format!("{v:.4}"));
        for b in &r.brackets {
            println!(
                "  DSMC bracket: mu in ({:.4}, {:.4}), unresolved {:?}, linear zero {}",
                b.mu_lower,
                b.mu_upper,
                b.unresolved,
                b.mu_zero.map_or("none".into(), |e| format!(
                    "{:.4} +- {:.4}",
                    e.value, e.error
                ))
            );
        }
        println!(
            "  FIG4 omega = {omega}: theory phi = 0.1 (1st std, 1st mod, 2nd) {} {} {}; theory slab {} {} {}",
            f(th[0]),
            f(th[1]),
            f(th[2]),
            f(slab[0]),
            f(slab[1]),
            f(slab[2])
        );
    }
}

/// Resolution control at phi = 0.1, omega = 2: halve dt and the cell width
/// (dt = 0.02, 48 cells, dy = 0.29 sigma) and compare `Lambda` of two species
/// with the Fig. 4 runs (dt = 0.04, 24 cells). A numerical (splitting or
/// cell-averaging) artefact would move `Lambda`.
#[test]
#[ignore]
fn lambda_resolution_control_omega_2() {
    // RESOLUTION="dt cells dt cells ..." overrides the pairs
    let pairs: Vec<(f64, usize)> = std::env::var("RESOLUTION")
        .map(|v| {
            let x: Vec<f64> = v.split_whitespace().map(|t| t.parse().unwrap()).collect();
            x.chunks(2).map(|c| (c[0], c[1] as usize)).collect()
        })
        .unwrap_or(vec![(0.04, 24), (0.02, 48)]);
    // RESOLUTION_OMEGA="omega mu1 mu2 ..." overrides the species
    let om: Vec<f64> = std::env::var("RESOLUTION_OMEGA")
        .unwrap_or("2 1.545 1.71".into())
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    for (dt, cells) in pairs {
        let mut s = fig4_small(om[0]);
        s.dt = dt;
        s.cells = cells;
        let mus = &om[1..];
        let runs: Vec<Vec<SpeciesLambda>> = (0..3)
            .map(|r| measure_lambdas(&s, mus, replica_seed(5000, r)).unwrap())
            .collect();
        for x in combine_replicas(&runs).unwrap() {
            println!(
                "omega = {}, dt = {dt}, cells = {cells}: mu = {}: Lambda = {:+.4} +- {:.4}, chi = {:.4}",
                om[0],
                x.combined.mu,
                x.combined.lambda.value,
                x.combined.lambda.error,
                x.combined.chi.value
            );
        }
    }
}
