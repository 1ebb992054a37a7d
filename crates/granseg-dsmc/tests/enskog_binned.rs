//! The binned candidate proposal of the Enskog engine
//! (`numerics.enskog_proposal = "binned"`, `docs/derivations/dsmc_enskog.md`
//! section 9) against independent closed forms, as the default proposal is
//! checked in `enskog_homogeneous.rs` and `enskog_validation.rs`: homogeneous
//! elastic gas (periodic) with cells narrower than `sigma` (every candidate
//! on the binned path) and wider than `2 sigma` (interior path, impulse form):
//! `nu/nu_B = g(phi)` (Carnahan-Starling), `p/(nT) = 1 + 4 phi g(phi)`, and the
//! impurity (mu = 2, omega = 2) collision frequency over its Boltzmann value
//! `= chi0(phi, omega)` (BMCSL); the mechanically identical impurity in the
//! Case I slab (no segregation, `T0 = T`); checkpoint bit-identity.

mod common;
use common::{assert_identical_impurity_uniform, dense_config, mean_err};
use granseg_analysis::profile::field;
use granseg_core::Dimension;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::{DriveKind, EnskogProposal, ImpuritySpecies, WallKind};
use granseg_dsmc::enskog::{self, EnskogOptions, EnskogSlab};
use granseg_dsmc::sums::extra_field;
use granseg_theory::gas::contact::{compressibility_factor, contact_value, impurity_contact_value};

/// A block mean and its error.
type MeanErr = (f64, f64);

fn binned_config(phi: f64, particles: u64, h_sigma: f64, cells: usize) -> DsmcConfig {
    let mut c = dense_config(3, phi, particles, h_sigma, cells);
    c.numerics.enskog_proposal = Some(EnskogProposal::Binned);
    c
}

/// Homogeneous elastic gas (periodic), with an impurity species (mu = 2,
/// omega = 2) or, `impurity = false`, the gas alone: `(nu/nu_B, p/(nT))` and
/// `nu0/nu0_B` with block errors. The gas alone takes other code than the gas
/// with impurities (in a binned cell without impurities every candidate is a
/// gas boundary candidate, `BoundaryDraw` in `enskog.rs`: the benchmark's path).
fn homogeneous(
    phi: f64,
    particles: u64,
    h_sigma: f64,
    cells: usize,
    blocks: usize,
    seed: u64,
    impurity: bool,
) -> ([MeanErr; 2], Option<MeanErr>) {
    let mut c = binned_config(phi, particles, h_sigma, cells);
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

fn check_homogeneous(
    phi: f64,
    particles: u64,
    h_sigma: f64,
    cells: usize,
    blocks: usize,
    seed: u64,
    impurity: bool,
) {
    let ([a, b], q) = homogeneous(phi, particles, h_sigma, cells, blocks, seed, impurity);
    let g = contact_value(Dimension::Three, phi).unwrap();
    let z = compressibility_factor(Dimension::Three, 1.0, phi).unwrap();
    println!(
        "binned, phi = {phi}, dy = {:.3} sigma, impurity {impurity}: nu/nu_B = {:.4} +- {:.4} (g = {g:.4}); p/nT = {:.4} +- {:.4} ({z:.4})",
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

#[test]
fn binned_narrow_cells_give_the_enskog_rates_and_pressure() {
    check_homogeneous(0.1, 8000, 20.0, 80, 12, 31, true);
    check_homogeneous(0.2, 8000, 20.0, 80, 12, 32, true);
}

#[test]
fn binned_gas_alone_gives_the_enskog_rate_and_pressure() {
    check_homogeneous(0.1, 8000, 20.0, 80, 12, 51, false);
    check_homogeneous(0.2, 8000, 20.0, 80, 12, 52, false);
}

#[test]
fn binned_wide_cells_interior_path_gives_the_enskog_rates_and_pressure() {
    check_homogeneous(0.1, 8000, 20.0, 5, 12, 33, true);
    check_homogeneous(0.2, 8000, 20.0, 5, 12, 34, true);
}

#[test]
#[ignore]
fn binned_rates_and_pressure_long() {
    for (phi, seed) in [(0.1, 41), (0.2, 42)] {
        check_homogeneous(phi, 40000, 20.0, 80, 40, seed, true);
    }
    for (phi, seed) in [(0.1, 61), (0.2, 62)] {
        check_homogeneous(phi, 40000, 20.0, 80, 40, seed, false);
    }
}

/// The identical impurity of [`common::assert_identical_impurity_uniform`] with the binned
/// proposal, cells of sigma/2.
fn identical_impurity(particles: u64, blocks: usize, seed: u64) {
    let c = binned_config(0.1, particles, 12.0, 24);
    assert_identical_impurity_uniform(c, particles, blocks, seed, "binned");
}

#[test]
fn binned_identical_impurity_does_not_segregate() {
    identical_impurity(6000, 15, 35);
}

#[test]
#[ignore]
fn binned_identical_impurity_does_not_segregate_long() {
    identical_impurity(40000, 60, 45);
}

/// A binned run restored from its serialised state continues bit-identically.
#[test]
fn binned_checkpoint_restores_the_run_bit_identically() {
    let mut c = binned_config(0.1, 2000, 12.0, 48);
    c.system.alpha = 0.8;
    c.drive.kind = DriveKind::CaseI;
    c.sampling.block_time = 1.0;
    c.impurities.push(ImpuritySpecies {
        name: None,
        mu: 2.0,
        omega: 1.5,
        alpha0: 0.8,
        particles: 500,
    });
    let mut a = enskog::EnskogRun::new(&c, EnskogOptions::default(), 36).unwrap();
    a.advance(60);
    a.start_sampling();
    a.advance(7);
    let json = serde_json::to_string(&a.state()).unwrap();
    let st: enskog::EnskogState = serde_json::from_str(&json).unwrap();
    let mut b = enskog::EnskogRun::from_state(st).unwrap();
    let left = a.steps_per_block() - a.block_steps();
    a.advance(left);
    b.advance(left);
    assert_eq!(a.take_block(), b.take_block());
    assert_eq!(a.state(), b.state());
}

/// `Lambda = 0`, `chi = 1` of a mechanically identical impurity species in the
/// Case I slab at phi = 0.1 with the binned proposal (the state of
/// `marginal_fixed_points::identical_impurity_lambda_converged`: 20000 +
/// 20000 particles, dt = 0.02, 48 cells, 30 + 30 mean free times of
/// transient, 36 blocks of 5, three replicas or `BINNED_REPLICAS`).
#[test]
#[ignore]
fn binned_identical_impurity_lambda_converged() {
    use granseg_dsmc::marginal::{
        MarginalSpec, combine_replicas, measure_fixed_points, replica_seed,
    };
    let mut spec = MarginalSpec::fig4(1.0);
    spec.dt = 0.02;
    spec.cells = 48;
    spec.particles = 20000;
    spec.impurities_per_species = 20000;
    spec.blocks = 36;
    spec.transient = 30.0;
    spec.proposal = match std::env::var("BINNED_PROPOSAL").as_deref() {
        Ok("uniform") => Some(EnskogProposal::Uniform),
        _ => Some(EnskogProposal::Binned),
    };
    if std::env::var("BINNED_FOURIER").is_ok() {
        spec.alpha = 1.0;
        spec.alpha0 = 1.0;
        spec.temperature_ratio = 2.0;
    }
    let reps: u64 = std::env::var("BINNED_REPLICAS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let runs: Vec<_> = (0..reps)
        .map(|k| {
            let r = measure_fixed_points(&spec, &[(1.0, 1.0)], replica_seed(4100, k))
                .unwrap()
                .species;
            println!(
                "  replica {k}: Lambda = {:+.4} +- {:.4}, chi = {:.4}",
                r[0].lambda.value, r[0].lambda.error, r[0].chi.value
            );
            r
        })
        .collect();
    let c = &combine_replicas(&runs).unwrap()[0];
    println!(
        "binned, identical impurity: Lambda = {:+.4} +- {:.4} (replica err {:.4}, jackknife {:.4}), chi = {:.4} +- {:.4}",
        c.combined.lambda.value,
        c.combined.lambda.error,
        c.replica_error,
        c.jackknife_error,
        c.combined.chi.value,
        c.combined.chi.error
    );
    assert!(c.combined.lambda.value.abs() < 4.0 * c.combined.lambda.error);
    assert!((c.combined.chi.value - 1.0).abs() < 4.0 * c.combined.chi.error + 1e-3);
}
