//! Helpers shared by the Enskog DSMC integration tests.
#![allow(dead_code)]

use granseg_analysis::profile::{BlockProfile, field};
use granseg_analysis::stats::block_mean;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::{DriveKind, ImpuritySpecies};
use granseg_dsmc::enskog::{EnskogOptions, EnskogSlab, density_for_volume_fraction};

/// Mean and standard error of block values ([`block_mean`]).
pub fn mean_err(xs: &[f64]) -> (f64, f64) {
    let e = block_mean(xs).expect("at least two finite block values");
    (e.value, e.error)
}

/// Per-block bulk and near-wall means of `n0/n` (normalised by the global
/// ratio) and bulk `T0/T`.
pub fn impurity_stats(b: &BlockProfile, y: &[f64], h: f64) -> (f64, f64, f64) {
    let n = &b.fields[field::N];
    let n0 = &b.fields[&field::impurity(0, field::N0)];
    let t = &b.fields[field::T];
    let t0 = &b.fields[&field::impurity(0, field::T0)];
    let tot: f64 = n.iter().sum::<f64>() / n0.iter().sum::<f64>();
    let (mut bulk, mut nb, mut outer, mut no, mut tr, mut nt) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for c in 0..y.len() {
        let r = n0[c] / n[c] * tot;
        if y[c].abs() < 0.25 * h {
            bulk += r;
            nb += 1.0;
            tr += t0[c] / t[c];
            nt += 1.0;
        } else {
            outer += r;
            no += 1.0;
        }
    }
    (bulk / nb, outer / no, tr / nt)
}

/// A slab of the dense gas at volume fraction `phi` between the default thermal walls:
/// `h_sigma` wide (in sigma), `cells` cells, `dt = 0.04`, blocks of 4 mean free times.
pub fn dense_config(d: u32, phi: f64, particles: u64, h_sigma: f64, cells: usize) -> DsmcConfig {
    let mut c = DsmcConfig::new(d, particles, 10.0);
    c.system.h = None;
    c.system.h_sigma = Some(h_sigma);
    c.system.density = Some(density_for_volume_fraction(d as usize, phi));
    c.numerics.cells = Some(cells);
    c.numerics.dt = Some(0.04);
    c.sampling.block_time = 4.0;
    c
}

/// Mechanically identical impurity (mu = omega = 1, alpha0 = alpha = 0.8, `particles` of
/// them) in the Case I slab `c` (d = 3): the impurity is a gas particle, so n0/n is uniform
/// (bulk minus near-wall mean zero within 4 block errors; Lambda = 0) and T0/T = 1 in the
/// bulk (4 block errors; chi = 1). 20 mean free times of transient, then `blocks` blocks.
pub fn assert_identical_impurity_uniform(
    mut c: DsmcConfig,
    particles: u64,
    blocks: usize,
    seed: u64,
    label: &str,
) {
    c.system.alpha = 0.8;
    c.drive.kind = DriveKind::CaseI;
    c.impurities.push(ImpuritySpecies {
        name: None,
        mu: 1.0,
        omega: 1.0,
        alpha0: 0.8,
        particles,
    });
    let mut e = EnskogSlab::<3>::new(&c, EnskogOptions::default(), seed).unwrap();
    let s = e.run_blocks(20.0, blocks);
    let st: Vec<(f64, f64, f64)> = s
        .blocks
        .iter()
        .map(|b| impurity_stats(b, &s.y, s.h))
        .collect();
    let (b, eb) = mean_err(&st.iter().map(|x| x.0).collect::<Vec<_>>());
    let (o, eo) = mean_err(&st.iter().map(|x| x.1).collect::<Vec<_>>());
    let (r, er) = mean_err(&st.iter().map(|x| x.2).collect::<Vec<_>>());
    let d = mean_err(&st.iter().map(|x| x.0 - x.1).collect::<Vec<_>>());
    println!(
        "{label}, identical impurity phi = 0.1: n0/n bulk {b:.4} +- {eb:.4}, near walls {o:.4} +- {eo:.4}, difference {:.4} +- {:.4}; T0/T bulk {r:.4} +- {er:.4}",
        d.0, d.1
    );
    assert!(
        d.0.abs() < 4.0 * d.1,
        "segregation of an identical impurity"
    );
    assert!((r - 1.0).abs() < 4.0 * er, "T0/T");
}
