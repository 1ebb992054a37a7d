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
use common::dense_config;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::EnskogProposal;

fn binned_config(phi: f64, particles: u64, h_sigma: f64, cells: usize) -> DsmcConfig {
    let mut c = dense_config(3, phi, particles, h_sigma, cells);
    c.numerics.enskog_proposal = Some(EnskogProposal::Binned);
    c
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
    let c = binned_config(phi, particles, h_sigma, cells);
    common::check_homogeneous(c, blocks, seed, impurity, "binned");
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
    common::identical_impurity_with(EnskogProposal::Binned, particles, blocks, seed, "binned");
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
    let c = common::checkpoint_config(Some(EnskogProposal::Binned), 48, 1.5);
    common::assert_checkpoint_bit_identical(&c, 36);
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
    spec.proposal = Some(
        std::env::var("BINNED_PROPOSAL").map_or(EnskogProposal::Binned, |p| {
            p.parse().expect("BINNED_PROPOSAL")
        }),
    );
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
