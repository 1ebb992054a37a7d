//! The split candidate proposal of the Enskog engine
//! (`numerics.enskog_proposal = "split"`, `docs/derivations/dsmc_enskog.md`
//! section 14) against independent closed forms, as the other proposals are
//! checked in `enskog_homogeneous.rs` and `enskog_binned.rs`: the homogeneous
//! elastic gas (periodic) alone (every gas candidate in `SplitDraw::run`, the
//! benchmark's path) and with an impurity (mu = 2, omega = 2; gas candidates
//! one by one between the impurity candidates), cells narrower and wider than
//! `sigma`: `nu/nu_B = g(phi)` (Carnahan-Starling), `p/(nT) = 1 + 4 phi
//! g(phi)`, `nu0/nu0_B = chi0(phi, omega)` (BMCSL); the mechanically identical
//! impurity in the Case I slab (its candidates take the binned proposal, the
//! gas's the split one: no segregation, `T0 = T` only if both sample the same
//! Enskog kernel); checkpoint bit-identity.

mod common;
use common::{check_homogeneous, dense_config};
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::EnskogProposal;

fn split_config(phi: f64, particles: u64, h_sigma: f64, cells: usize) -> DsmcConfig {
    let mut c = dense_config(3, phi, particles, h_sigma, cells);
    c.numerics.enskog_proposal = Some(EnskogProposal::Split);
    c
}

fn check(phi: f64, particles: u64, cells: usize, blocks: usize, seed: u64, impurity: bool) {
    let c = split_config(phi, particles, 20.0, cells);
    check_homogeneous(c, blocks, seed, impurity, "split");
}

#[test]
fn split_gas_alone_gives_the_enskog_rate_and_pressure() {
    check(0.1, 8000, 80, 12, 71, false);
    check(0.2, 8000, 80, 12, 72, false);
}

#[test]
fn split_with_impurity_gives_the_enskog_rates_and_pressure() {
    check(0.1, 8000, 80, 12, 73, true);
    check(0.2, 8000, 80, 12, 74, true);
}

#[test]
fn split_wide_cells_give_the_enskog_rates_and_pressure() {
    check(0.1, 8000, 5, 12, 75, true);
    check(0.2, 8000, 5, 12, 76, false);
}

#[test]
#[ignore]
fn split_rates_and_pressure_long() {
    for (phi, seed) in [(0.1, 81), (0.2, 82)] {
        check(phi, 40000, 80, 40, seed, false);
    }
    for (phi, seed) in [(0.1, 83), (0.2, 84)] {
        check(phi, 40000, 80, 40, seed, true);
    }
}

/// The identical impurity of [`common::assert_identical_impurity_uniform`]:
/// gas candidates split, impurity candidates binned; cells of sigma/2.
fn identical_impurity(particles: u64, blocks: usize, seed: u64) {
    common::identical_impurity_with(EnskogProposal::Split, particles, blocks, seed, "split");
}

#[test]
fn split_identical_impurity_does_not_segregate() {
    identical_impurity(6000, 15, 77);
}

#[test]
#[ignore]
fn split_identical_impurity_does_not_segregate_long() {
    identical_impurity(40000, 60, 78);
}

/// A split run restored from its serialised state continues bit-identically.
#[test]
fn split_checkpoint_restores_the_run_bit_identically() {
    let c = common::checkpoint_config(Some(EnskogProposal::Split), 48, 1.5);
    common::assert_checkpoint_bit_identical(&c, 36);
}

/// The long identical impurity over seeds (`IDENT_SEEDS`, comma-separated;
/// `IDENT_PROPOSAL` = `split` (default) or `binned`): each seed's difference and
/// `T0/T` printed by the helper; it fails only on its own 4-error criterion.
#[test]
#[ignore]
fn identical_impurity_over_seeds() {
    let proposal = std::env::var("IDENT_PROPOSAL").map_or(EnskogProposal::Split, |p| {
        p.parse().expect("IDENT_PROPOSAL")
    });
    let seeds: Vec<u64> = std::env::var("IDENT_SEEDS")
        .unwrap_or_else(|_| "78".into())
        .split(',')
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    for s in seeds {
        let r = std::panic::catch_unwind(|| {
            common::identical_impurity_with(
                proposal,
                40000,
                60,
                s,
                &format!("{proposal:?} seed {s}"),
            )
        });
        if r.is_err() {
            println!("  (seed {s}: outside 4 errors)");
        }
    }
}
