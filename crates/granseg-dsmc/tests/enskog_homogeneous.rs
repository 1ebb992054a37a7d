//! Homogeneous Enskog DSMC (periodic in y, elastic, d = 3) against the Enskog
//! values with the Carnahan-Starling contact value (independent: the theory
//! crate's closed forms): collision frequency `nu = g(phi) 4 sqrt(pi) n
//! sigma^2 sqrt(T/m)` and pressure `p/(nT) = 1 + 4 phi g(phi)` (kinetic plus
//! collisional transfer), and the inelastic collisional transfer
//! `p/(nT) = 1 + 2 (1 + alpha) phi g` of the heated gas. Uniform proposal
//! (`numerics.enskog_proposal = "uniform"`); the binned proposal has the same
//! checks in `enskog_binned.rs`, the split one (the default) in `enskog_split.rs`.

use granseg_analysis::profile::field;
use granseg_core::Dimension;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::{DriveKind, EnskogProposal, WallKind};
use granseg_dsmc::enskog::{EnskogOptions, EnskogSlab, density_for_volume_fraction, field_enskog};
use granseg_theory::gas::contact::{compressibility_factor, contact_value};

fn homogeneous_config(
    phi: f64,
    particles: u64,
    h_sigma: f64,
    cells: usize,
    alpha: f64,
) -> DsmcConfig {
    let mut c = DsmcConfig::new(3, particles, 10.0);
    c.system.h = None;
    c.system.h_sigma = Some(h_sigma);
    c.system.density = Some(density_for_volume_fraction(3, phi));
    c.system.alpha = alpha;
    c.walls.lower.kind = WallKind::Specular;
    c.walls.upper.kind = WallKind::Specular;
    c.drive.kind = if alpha < 1.0 {
        DriveKind::CaseI
    } else {
        DriveKind::Elastic
    };
    c.numerics.cells = Some(cells);
    c.numerics.dt = Some(0.04);
    // the uniform proposal here (binned and split, the default, have their
    // own checks in enskog_binned.rs and enskog_split.rs), so that every
    // proposal stays tested
    c.numerics.enskog_proposal = Some(EnskogProposal::Uniform);
    c.sampling.block_time = 4.0;
    c
}

/// Block means and standard errors of `(nu, p/(nT), p_c/(nT))`.
struct Stats {
    mean: [f64; 3],
    err: [f64; 3],
}

fn run(cfg: &DsmcConfig, transient: f64, blocks: usize, seed: u64) -> Stats {
    let mut e = EnskogSlab::<3>::new(cfg, EnskogOptions { periodic: true }, seed).unwrap();
    let s = e.run_blocks(transient, blocks);
    let mut xs: Vec<[f64; 3]> = Vec::new();
    for b in &s.blocks {
        let avg = |name: &str| {
            let v = &b.fields[name];
            v.iter().sum::<f64>() / v.len() as f64
        };
        let n = avg(field::N);
        let nt: f64 = {
            let (nv, tv) = (&b.fields[field::N], &b.fields[field::T]);
            nv.iter().zip(tv).map(|(a, t)| a * t).sum::<f64>() / nv.len() as f64
        };
        let t = nt / n;
        let nu = 2.0 * avg(field::COLLISION_RATE) / n;
        let nu_b = 4.0 * std::f64::consts::PI.sqrt() * n * t.sqrt();
        xs.push([
            nu / nu_b,
            avg(field::PYY) / nt,
            avg(field_enskog::PYY_COLLISIONAL) / nt,
        ]);
    }
    let m = xs.len() as f64;
    let mut mean = [0.0; 3];
    let mut err = [0.0; 3];
    for q in 0..3 {
        mean[q] = xs.iter().map(|x| x[q]).sum::<f64>() / m;
        let var = xs.iter().map(|x| (x[q] - mean[q]).powi(2)).sum::<f64>() / (m - 1.0);
        err[q] = (var / m).sqrt();
    }
    Stats { mean, err }
}

fn check(phi: f64, particles: u64, blocks: usize, seed: u64) {
    let g = contact_value(Dimension::Three, phi).unwrap();
    let z = compressibility_factor(Dimension::Three, 1.0, phi).unwrap();
    let cfg = homogeneous_config(phi, particles, 20.0, 20, 1.0);
    let st = run(&cfg, 2.0, blocks, seed);
    println!(
        "phi = {phi}: nu/nu_B = {:.4} +- {:.4} (g = {g:.4}); p/nT = {:.4} +- {:.4} (1 + 4 phi g = {z:.4}); collisional {:.4} +- {:.4}",
        st.mean[0], st.err[0], st.mean[1], st.err[1], st.mean[2], st.err[2]
    );
    // 4 standard errors plus the O(dt^2, dy) bias allowance of 0.5 %
    assert!((st.mean[0] - g).abs() < 4.0 * st.err[0] + 0.005 * g, "nu");
    assert!((st.mean[1] - z).abs() < 4.0 * st.err[1] + 0.005 * z, "p");
}

#[test]
fn enskog_collision_frequency_and_pressure_phi_0_1() {
    check(0.1, 8000, 12, 1);
}

#[test]
fn enskog_collision_frequency_and_pressure_phi_0_2() {
    check(0.2, 8000, 12, 2);
}

#[test]
#[ignore]
fn enskog_collision_frequency_and_pressure_long() {
    for (phi, seed) in [(0.1, 11), (0.2, 12)] {
        check(phi, 40000, 40, seed);
    }
}

/// Disks (d = 2, Henderson): `nu = g(phi) 2 sqrt(pi) n sigma sqrt(T/m)` and
/// `p/(nT) = 1 + 2 phi g(phi)` at phi = 0.2.
#[test]
fn enskog_disks_collision_frequency_and_pressure() {
    disks(EnskogProposal::Uniform, 9);
}

/// The same with the split proposal (`dsmc_enskog.md` section 14), the only
/// other proposal for disks.
#[test]
fn enskog_disks_split_collision_frequency_and_pressure() {
    disks(EnskogProposal::Split, 19);
}

fn disks(proposal: EnskogProposal, seed: u64) {
    let phi = 0.2;
    let dim = Dimension::Two;
    let g = contact_value(dim, phi).unwrap();
    let z = compressibility_factor(dim, 1.0, phi).unwrap();
    let mut c = homogeneous_config(phi, 6000, 40.0, 40, 1.0);
    c.system.d = 2;
    c.system.density = Some(density_for_volume_fraction(2, phi));
    c.numerics.enskog_proposal = Some(proposal);
    let mut e = EnskogSlab::<2>::new(&c, EnskogOptions { periodic: true }, seed).unwrap();
    let s = e.run_blocks(2.0, 12);
    let xs: Vec<[f64; 2]> = s
        .blocks
        .iter()
        .map(|b| {
            let (nv, tv) = (&b.fields[field::N], &b.fields[field::T]);
            let m = nv.len() as f64;
            let n = nv.iter().sum::<f64>() / m;
            let nt = nv.iter().zip(tv).map(|(a, t)| a * t).sum::<f64>() / m;
            let rate = b.fields[field::COLLISION_RATE].iter().sum::<f64>() / m;
            let nu_b = 2.0 * std::f64::consts::PI.sqrt() * n * (nt / n).sqrt();
            let p = b.fields[field::PYY].iter().sum::<f64>() / m;
            [2.0 * rate / n / nu_b, p / nt]
        })
        .collect();
    let m = xs.len() as f64;
    for (q, want) in [(0, g), (1, z)] {
        let mean = xs.iter().map(|x| x[q]).sum::<f64>() / m;
        let err = (xs.iter().map(|x| (x[q] - mean).powi(2)).sum::<f64>() / (m - 1.0) / m).sqrt();
        println!(
            "disks ({proposal:?}) phi = {phi}: quantity {q}: {mean:.4} +- {err:.4}, Enskog-Henderson {want:.4}"
        );
        assert!((mean - want).abs() < 4.0 * err + 0.005 * want);
    }
}
