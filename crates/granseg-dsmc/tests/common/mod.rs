//! Helpers shared by the Enskog DSMC integration tests.
#![allow(dead_code)]

use granseg_analysis::profile::{BlockProfile, field};
use granseg_analysis::stats::block_mean;
use granseg_core::Dimension;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::{DriveKind, EnskogProposal, ImpuritySpecies, WallKind};
use granseg_dsmc::enskog::{
    EnskogOptions, EnskogSlab, density_for_volume_fraction, volume_fraction,
};
use granseg_dsmc::sums::extra_field;
use granseg_theory::gas::contact::{compressibility_factor, contact_value, impurity_contact_value};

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
    // transient: 20 mean free times, or `IDENT_TRANSIENT` (a study of the transient)
    let transient = std::env::var("IDENT_TRANSIENT")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20.0);
    let s = e.run_blocks(transient, blocks);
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

/// A block mean and its error.
pub type MeanErr = (f64, f64);

/// Homogeneous elastic gas (periodic; `c` a d = 3 config from [`dense_config`]
/// with its proposal), with an impurity species (mu = 2, omega = 2, half as
/// many particles as the gas) or, `impurity = false`, the gas alone:
/// `(nu/nu_B, p/(nT))` and `nu0/nu0_B` with block errors. The gas alone takes
/// other code than the gas with impurities (in a cell without impurity
/// candidates the binned proposal's gas candidates take `BoundaryDraw`, the
/// split proposal's `SplitDraw::run`, in `enskog.rs`: the benchmark's paths).
pub fn homogeneous(
    mut c: DsmcConfig,
    blocks: usize,
    seed: u64,
    impurity: bool,
) -> ([MeanErr; 2], Option<MeanErr>) {
    let particles = c.system.particles;
    c.walls.lower.kind = WallKind::Specular;
    c.walls.upper.kind = WallKind::Specular;
    c.drive.kind = DriveKind::Elastic;
    if impurity {
        c.impurities.push(ImpuritySpecies {
            name: None,
            mu: 2.0,
            omega: 2.0,
            alpha0: 1.0,
            particles: particles / 2,
        });
    }
    let mut e = EnskogSlab::<3>::new(&c, EnskogOptions { periodic: true }, seed).unwrap();
    let s = e.run_blocks(2.0, blocks);
    let (mut a, mut b, mut q) = (vec![], vec![], vec![]);
    for blk in &s.blocks {
        let avg = |name: &str| {
            let v = &blk.fields[name];
            v.iter().sum::<f64>() / v.len() as f64
        };
        let n = avg(field::N);
        let (nv, tv) = (&blk.fields[field::N], &blk.fields[field::T]);
        let t = nv.iter().zip(tv).map(|(x, y)| x * y).sum::<f64>() / nv.len() as f64 / n;
        a.push(
            2.0 * avg(field::COLLISION_RATE)
                / n
                / (4.0 * std::f64::consts::PI.sqrt() * n * t.sqrt()),
        );
        b.push(avg(field::PYY) / (n * t));
        if !impurity {
            continue;
        }
        let n0 = avg(&field::impurity(0, field::N0));
        let r0 = avg(&field::impurity(0, extra_field::COLLISION_RATE0));
        let s0: f64 = 1.5;
        let g0 = (8.0 * t * 3.0 / (std::f64::consts::PI * 2.0)).sqrt();
        q.push(r0 / n0 / (n * std::f64::consts::PI * s0 * s0 * g0));
    }
    ([mean_err(&a), mean_err(&b)], impurity.then(|| mean_err(&q)))
}

/// [`homogeneous`] against the Enskog values with the Carnahan-Starling
/// (gas) and BMCSL (impurity) contact values: 4 block errors plus the
/// `O(dt^2, dy)` allowance of 0.5 % (as `enskog_homogeneous.rs`).
pub fn check_homogeneous(c: DsmcConfig, blocks: usize, seed: u64, impurity: bool, label: &str) {
    let phi = volume_fraction(3, c.system.density.expect("an Enskog config"));
    let (h_sigma, cells) = (
        c.system.h_sigma.unwrap_or(f64::NAN),
        c.numerics.cells.unwrap_or(0),
    );
    let ([a, b], q) = homogeneous(c, blocks, seed, impurity);
    let g = contact_value(Dimension::Three, phi).unwrap();
    let z = compressibility_factor(Dimension::Three, 1.0, phi).unwrap();
    println!(
        "{label}, phi = {phi:.3}, dy = {:.3} sigma, impurity {impurity}: nu/nu_B = {:.4} +- {:.4} (g = {g:.4}); p/nT = {:.4} +- {:.4} ({z:.4})",
        h_sigma / cells as f64,
        a.0,
        a.1,
        b.0,
        b.1,
    );
    // 4 standard errors plus the O(dt^2, dy) allowance of 0.5 % (as enskog_homogeneous.rs)
    assert!((a.0 - g).abs() < 4.0 * a.1 + 0.005 * g, "nu");
    assert!((b.0 - z).abs() < 4.0 * b.1 + 0.005 * z, "p");
    if let Some(q) = q {
        let g0 = impurity_contact_value(Dimension::Three, phi, 2.0).unwrap();
        println!("  nu0/nu0_B = {:.4} +- {:.4} (chi0 = {g0:.4})", q.0, q.1);
        assert!((q.0 - g0).abs() < 4.0 * q.1 + 0.005 * g0, "nu0");
    }
}

/// A run of config `c` (seed `seed`) restored from its serialised state
/// (JSON) in the middle of a block continues bit-identically: 60 steps, start
/// sampling, 7 steps, save and restore, finish the block in both. Returns
/// the original and the restored run.
pub fn assert_checkpoint_bit_identical(
    c: &DsmcConfig,
    seed: u64,
) -> (
    granseg_dsmc::enskog::EnskogRun,
    granseg_dsmc::enskog::EnskogRun,
) {
    use granseg_dsmc::enskog::{EnskogRun, EnskogState};
    let mut a = EnskogRun::new(c, EnskogOptions::default(), seed).unwrap();
    a.advance(60);
    a.start_sampling();
    a.advance(7);
    let json = serde_json::to_string(&a.state()).unwrap();
    let st: EnskogState = serde_json::from_str(&json).unwrap();
    let mut b = EnskogRun::from_state(st).unwrap();
    assert_eq!(b.step_count(), a.step_count());
    let left = a.steps_per_block() - a.block_steps();
    a.advance(left);
    b.advance(left);
    assert_eq!(a.take_block(), b.take_block());
    assert_eq!(a.state(), b.state());
    (a, b)
}

/// The mechanically identical impurity of [`assert_identical_impurity_uniform`]
/// at phi = 0.1 in the Case I slab of 12 sigma, cells of sigma/2, with the
/// given candidate proposal (`label` for the output).
pub fn identical_impurity_with(
    proposal: EnskogProposal,
    particles: u64,
    blocks: usize,
    seed: u64,
    label: &str,
) {
    // 24 cells (sigma/2), or `IDENT_CELLS` (a study of the resolution)
    let cells = std::env::var("IDENT_CELLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24);
    let mut c = dense_config(3, 0.1, particles, 12.0, cells);
    c.numerics.enskog_proposal = Some(proposal);
    assert_identical_impurity_uniform(c, particles, blocks, seed, label);
}

/// The Case I slab of the checkpoint tests (phi = 0.1, h = 12 sigma, alpha =
/// alpha0 = 0.8, 2000 gas particles, 500 impurities mu = 2 of diameter ratio
/// `omega`, blocks of one mean free time), with `cells` cells and the given
/// proposal (`None`: the default).
pub fn checkpoint_config(proposal: Option<EnskogProposal>, cells: usize, omega: f64) -> DsmcConfig {
    let mut c = dense_config(3, 0.1, 2000, 12.0, cells);
    c.numerics.enskog_proposal = proposal;
    c.system.alpha = 0.8;
    c.drive.kind = DriveKind::CaseI;
    c.sampling.block_time = 1.0;
    c.impurities.push(ImpuritySpecies {
        name: None,
        mu: 2.0,
        omega,
        alpha0: 0.8,
        particles: 500,
    });
    c
}
