//! Cost of the Enskog collision step against the Boltzmann one, per collision,
//! on the issue-3 benchmark problem (one thread; the Enskog state is the same
//! problem in the dense gas's units, [`granseg_dsmc::enskog::bench_config`]).
//! Ignored: run with
//! `cargo test -p granseg-dsmc --release --test enskog_bench -- --ignored --nocapture`.
//!
//! Both engines come from the same build and run alternately: each round runs
//! the Boltzmann benchmark, then the Enskog one at every `phi` with each
//! candidate proposal (`uniform`, `binned` and `split`; the default `auto` is
//! `split`, [`granseg_dsmc::config::EnskogProposal`]); the ratio of a round uses that
//! round's Boltzmann figure, and the medians over the rounds are printed at
//! the end. Environment (optional): `ENSKOG_BENCH_ROUNDS`
//! (default 1), `ENSKOG_BENCH_PHI` (comma-separated, default `1e-4,0.1,0.2`),
//! `ENSKOG_BENCH_N` (default 200000), `ENSKOG_BENCH_BOLTZMANN=0` to skip the
//! Boltzmann runs and `ENSKOG_BENCH_PROPOSAL=uniform`, `binned` or `split` to run
//! one proposal only (profiling).

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len();
    if m == 0 {
        return f64::NAN;
    }
    if m % 2 == 1 {
        v[m / 2]
    } else {
        0.5 * (v[m / 2 - 1] + v[m / 2])
    }
}

use granseg_dsmc::config::EnskogProposal;
use granseg_dsmc::enskog::{bench_config_with, bench_run_config};

#[test]
#[ignore]
fn enskog_vs_boltzmann_collisions_per_cpu_second() {
    let n: u64 = env_or("ENSKOG_BENCH_N", 200_000);
    let rounds: usize = env_or("ENSKOG_BENCH_ROUNDS", 1);
    let boltzmann = env_or("ENSKOG_BENCH_BOLTZMANN", 1u32) != 0;
    let phis: Vec<f64> = std::env::var("ENSKOG_BENCH_PHI")
        .unwrap_or_else(|_| "1e-4,0.1,0.2".into())
        .split(',')
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    let mut b_rate = Vec::new();
    let proposals = [
        EnskogProposal::Uniform,
        EnskogProposal::Binned,
        EnskogProposal::Split,
    ];
    let only: Option<EnskogProposal> = std::env::var("ENSKOG_BENCH_PROPOSAL")
        .ok()
        .filter(|p| !p.is_empty())
        .map(|p| p.parse().expect("ENSKOG_BENCH_PROPOSAL"));
    let mut e_rate = vec![Vec::new(); proposals.len() * phis.len()];
    let mut ratio = vec![Vec::new(); proposals.len() * phis.len()];
    for round in 0..rounds {
        let mut b_now = f64::NAN;
        if boltzmann {
            let b = granseg_dsmc::bench::run(n, 1, 50, 200, 1).unwrap();
            println!(
                "round {round}: Boltzmann: {:.3e} collisions per CPU-s, {:.3e} moves per CPU-s, acceptance {:.3}; load {:.2}",
                b.collisions_per_cpu_s,
                b.moves_per_cpu_s,
                b.acceptance,
                granseg_dsmc::bench::load_average()
            );
            b_now = b.collisions_per_cpu_s;
            b_rate.push(b_now);
        }
        for (q, &(phi, prop)) in phis
            .iter()
            .flat_map(|&phi| proposals.iter().map(move |&p| (phi, p)))
            .collect::<Vec<_>>()
            .iter()
            .enumerate()
        {
            if only.is_some_and(|o| o != prop) {
                continue;
            }
            let cfg = bench_config_with(n, phi, prop);
            let e = bench_run_config(&cfg, 50, 200, 1).unwrap();
            let r = b_now / e.collisions_per_cpu_s;
            println!(
                "round {round}: Enskog phi = {phi} {prop:?}: {:.3e} collisions per CPU-s, {:.3e} moves per CPU-s, acceptance {:.3}; Enskog/Boltzmann cost per collision {r:.2}; load {:.2}",
                e.collisions_per_cpu_s,
                e.moves_per_cpu_s,
                e.acceptance,
                granseg_dsmc::bench::load_average()
            );
            e_rate[q].push(e.collisions_per_cpu_s);
            ratio[q].push(r);
        }
    }
    println!(
        "medians over {rounds} rounds: Boltzmann {:.3e} collisions per CPU-s",
        median(&b_rate)
    );
    for (q, phi) in phis.iter().enumerate() {
        for (p, prop) in proposals.iter().enumerate() {
            println!(
                "medians: phi = {phi} {prop:?}: Enskog {:.3e} collisions per CPU-s, Enskog/Boltzmann cost per collision {:.2}",
                median(&e_rate[proposals.len() * q + p]),
                median(&ratio[proposals.len() * q + p])
            );
        }
    }
}
