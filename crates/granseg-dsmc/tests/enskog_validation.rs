//! Enskog DSMC: bad input, the inelastic collisional transfer, the mechanically
//! identical impurity (chi = 1, no segregation) and the dilute limit against
//! the Boltzmann engine (an independent code path).

mod common;
use common::{dense_config, mean_err};
use granseg_analysis::profile::{BlockProfile, field};
use granseg_core::Dimension;
use granseg_dsmc::config::{DriveKind, EnskogProposal, ImpuritySpecies, WallKind};
use granseg_dsmc::enskog::{self, EnskogOptions, EnskogSlab, density_for_volume_fraction};
use granseg_dsmc::{DsmcConfig, Engine};
use granseg_theory::gas::contact::compressibility_factor;

#[test]
fn volume_fraction_out_of_range_is_an_error_naming_phi_and_the_range() {
    for (d, phi, max) in [(3, 0.55, "0.5"), (3, 0.5, "0.5"), (2, 0.7, "0.65")] {
        let c = dense_config(d, phi, 4000, 20.0, 20);
        let e = enskog::validate(&c).unwrap_err().to_string();
        assert!(
            e.contains("phi") && e.contains(max) && e.contains(&format!("{phi}")),
            "{e}"
        );
        assert!(EnskogSlab::<3>::new(&c, EnskogOptions::default(), 1).is_err());
    }
    // the Enskog engine needs the physical density
    let c = DsmcConfig::new(3, 4000, 10.0);
    let e = enskog::validate(&c).unwrap_err().to_string();
    assert!(e.contains("system.density"), "{e}");
    // fine at phi = 0.1
    assert!(enskog::validate(&dense_config(3, 0.1, 4000, 20.0, 20)).is_ok());
}

#[test]
fn coarse_cells_warn_that_the_nonlocal_step_is_under_resolved() {
    let w = enskog::warnings(&dense_config(3, 0.1, 4000, 20.0, 10));
    assert!(
        w.iter()
            .any(|s| s.contains("under-resolved") && s.contains("non-local")),
        "{w:?}"
    );
    let w = enskog::warnings(&dense_config(3, 0.1, 4000, 20.0, 20));
    assert!(!w.iter().any(|s| s.contains("non-local")), "{w:?}");
}

/// Heated (Case I) homogeneous gas, alpha = 0.8, phi = 0.1: the collisional
/// transfer gives p/(nT) = 1 + 2 (1 + alpha) phi g exactly for any isotropic
/// velocity distribution (it depends on <g^2> = 2 d T only).
#[test]
fn heated_gas_pressure_carries_the_inelastic_collisional_transfer() {
    let (phi, alpha) = (0.1, 0.8);
    let mut c = dense_config(3, phi, 8000, 20.0, 20);
    c.system.alpha = alpha;
    c.drive.kind = DriveKind::CaseI;
    c.walls.lower.kind = WallKind::Specular;
    c.walls.upper.kind = WallKind::Specular;
    let mut e = EnskogSlab::<3>::new(&c, EnskogOptions { periodic: true }, 5).unwrap();
    let s = e.run_blocks(10.0, 12);
    let z: Vec<f64> = s
        .blocks
        .iter()
        .map(|b| {
            let (n, t, p) = (
                &b.fields[field::N],
                &b.fields[field::T],
                &b.fields[field::PYY],
            );
            let nt: f64 = n.iter().zip(t).map(|(a, b)| a * b).sum();
            p.iter().sum::<f64>() / nt
        })
        .collect();
    let (m, err) = mean_err(&z);
    let zt = compressibility_factor(Dimension::Three, alpha, phi).unwrap();
    println!("heated phi = {phi} alpha = {alpha}: p/nT = {m:.4} +- {err:.4}, Enskog {zt:.4}");
    assert!((m - zt).abs() < 4.0 * err + 0.005 * zt);
}

/// The identical impurity of [`common::assert_identical_impurity_uniform`] with the
/// uniform proposal (the others have the same check in `enskog_binned.rs` and
/// `enskog_split.rs`), cells of sigma/2.
fn identical_impurity(particles: u64, blocks: usize, seed: u64) {
    common::identical_impurity_with(EnskogProposal::Uniform, particles, blocks, seed, "uniform");
}

#[test]
fn identical_impurity_does_not_segregate() {
    identical_impurity(6000, 15, 3);
}

#[test]
#[ignore]
fn identical_impurity_does_not_segregate_long() {
    identical_impurity(40000, 60, 13);
}

/// phi = 1e-4, Fourier flow (elastic, thermal walls T+/T- = 2, h = 10 mean
/// free paths): the Enskog engine agrees with the Boltzmann engine (heat flux
/// and temperature profile) within error bars.
fn dilute_limit(particles: u64, blocks: usize, seed: u64) {
    let phi = 1e-4;
    let n = density_for_volume_fraction(3, phi);
    let lam = granseg_dsmc::units::mean_free_path(3, n);
    let mut c = dense_config(3, phi, particles, 10.0 * lam, 20);
    c.system.temperature_ratio = 2.0;
    c.drive.kind = DriveKind::Elastic;
    // blocks longer than the slow relaxation of the slab's total energy (a
    // few thermal diffusion times), otherwise consecutive blocks are
    // correlated and the block errors too small
    c.sampling.block_time = 12.0;
    let transient = 80.0;
    let mut en = EnskogSlab::<3>::new(&c, EnskogOptions::default(), seed).unwrap();
    let se = en.run_blocks(transient, blocks);
    let mut bo = Engine::<3>::new(&c, seed + 1).unwrap();
    let steps = (transient * bo.derived().mean_free_time / bo.derived().dt).round() as u64;
    bo.advance(steps);
    bo.start_sampling();
    let sb: Vec<BlockProfile> = (0..blocks).map(|_| bo.sample_block()).collect();
    let q = |bs: &[BlockProfile]| {
        let xs: Vec<f64> = bs
            .iter()
            .map(|b| {
                let v = &b.fields[field::QY];
                v[5..15].iter().sum::<f64>() / 10.0
            })
            .collect();
        mean_err(&xs)
    };
    let (qe, eqe) = q(&se.blocks);
    let (qb, eqb) = q(&sb);
    println!(
        "phi = 1e-4 Fourier: q_y Enskog {qe:.5e} +- {eqe:.2e}, Boltzmann {qb:.5e} +- {eqb:.2e}"
    );
    for name in [field::N, field::COLLISION_RATE] {
        let a = mean_err(
            &se.blocks
                .iter()
                .map(|b| b.fields[name][10])
                .collect::<Vec<_>>(),
        );
        let b = mean_err(&sb.iter().map(|b| b.fields[name][10]).collect::<Vec<_>>());
        println!(
            "  {name}[10]: Enskog {:.5e} +- {:.2e}, Boltzmann {:.5e} +- {:.2e}",
            a.0, a.1, b.0, b.1
        );
    }
    assert!(
        (qe - qb).abs() < 4.0 * (eqe * eqe + eqb * eqb).sqrt(),
        "q_y"
    );
    let mut chi2 = 0.0;
    for c in 0..20 {
        let te = mean_err(
            &se.blocks
                .iter()
                .map(|b| b.fields[field::T][c])
                .collect::<Vec<_>>(),
        );
        let tb = mean_err(&sb.iter().map(|b| b.fields[field::T][c]).collect::<Vec<_>>());
        chi2 += (te.0 - tb.0).powi(2) / (te.1 * te.1 + tb.1 * tb.1);
        if c % 4 == 0 {
            println!(
                "  T[{c}]: Enskog {:.4} +- {:.4}, Boltzmann {:.4} +- {:.4}",
                te.0, te.1, tb.0, tb.1
            );
        }
    }
    println!("  chi^2 of T profiles = {chi2:.1} for 20 cells");
    // 20 degrees of freedom: P(chi^2 > 45) ~ 1e-3
    assert!(chi2 < 45.0, "T profiles differ");
}

/// Fast version: independent replicas (errors from the replica scatter, which
/// is immune to the slow correlations between consecutive blocks of one run):
/// slab-averaged temperature and bulk heat flux.
#[test]
fn dilute_limit_agrees_with_boltzmann_engine() {
    let phi = 1e-4;
    let n = density_for_volume_fraction(3, phi);
    let lam = granseg_dsmc::units::mean_free_path(3, n);
    let mut c = dense_config(3, phi, 3000, 10.0 * lam, 20);
    c.system.temperature_ratio = 2.0;
    c.drive.kind = DriveKind::Elastic;
    c.sampling.block_time = 40.0;
    let transient = 40.0;
    let obs = |b: &BlockProfile| {
        let t = &b.fields[field::T];
        let q = &b.fields[field::QY];
        (
            t.iter().sum::<f64>() / 20.0,
            q[5..15].iter().sum::<f64>() / 10.0,
        )
    };
    let (mut te, mut qe, mut tb, mut qb) = (vec![], vec![], vec![], vec![]);
    for r in 0..6u64 {
        let mut en = EnskogSlab::<3>::new(&c, EnskogOptions::default(), 100 + r).unwrap();
        let s = en.run_blocks(transient, 1);
        let (t, q) = obs(&s.blocks[0]);
        te.push(t);
        qe.push(q);
        let mut bo = Engine::<3>::new(&c, 200 + r).unwrap();
        let steps = (transient * bo.derived().mean_free_time / bo.derived().dt).round() as u64;
        bo.advance(steps);
        bo.start_sampling();
        let (t, q) = obs(&bo.sample_block());
        tb.push(t);
        qb.push(q);
    }
    let (te, tb, qe, qb) = (mean_err(&te), mean_err(&tb), mean_err(&qe), mean_err(&qb));
    println!(
        "phi = 1e-4 Fourier, 6 replicas: <T> Enskog {:.4} +- {:.4}, Boltzmann {:.4} +- {:.4}; q_y Enskog {:.4e} +- {:.1e}, Boltzmann {:.4e} +- {:.1e}",
        te.0, te.1, tb.0, tb.1, qe.0, qe.1, qb.0, qb.1
    );
    assert!(
        (te.0 - tb.0).abs() < 4.0 * (te.1 * te.1 + tb.1 * tb.1).sqrt(),
        "<T>"
    );
    assert!(
        (qe.0 - qb.0).abs() < 4.0 * (qe.1 * qe.1 + qb.1 * qb.1).sqrt(),
        "q_y"
    );
}

#[test]
#[ignore]
fn dilute_limit_agrees_with_boltzmann_engine_long() {
    dilute_limit(40000, 30, 17);
}

/// Checkpoint: a run restored from its serialised state (JSON) mid-block
/// continues bit-identically (Case I, impurities, thermal walls).
#[test]
fn checkpoint_restores_the_run_bit_identically() {
    let c = common::checkpoint_config(None, 24, 1.0);
    let (a, b) = common::assert_checkpoint_bit_identical(&c, 11);
    assert_eq!(a.monitor_history(), b.monitor_history());
    // a state that does not fit its config is an error, not a panic
    let mut bad = a.state();
    bad.gas.y.pop();
    assert!(enskog::EnskogRun::from_state(bad).is_err());
}

/// Observables of one Case I slab run for the dilute comparison: per species
/// `Lambda` and `chi` (with jackknife errors), and the gas profiles (T, n,
/// collision rate per particle) cell by cell.
struct CaseIRun {
    lambda: Vec<(f64, f64)>,
    chi: Vec<(f64, f64)>,
    t: Vec<f64>,
    n: Vec<f64>,
    nu: Vec<f64>,
}

/// Size of the Case I comparison.
struct CaseISize {
    phi: f64,
    particles: u64,
    per_species: u64,
    cells: usize,
    dt: f64,
    blocks: usize,
    replicas: u64,
    transient: f64,
}

const CASE_I_EXTRA: [(f64, f64); 2] = [(0.8, 0.5), (1.6, 2.0)];
const CASE_I_MUS: [f64; 4] = [0.5, 2.0, 0.8, 1.6];

/// The Case I comparison slab: d = 3, alpha = 0.8, thermal walls T+/T- = 3,
/// h = 12 dilute mean free paths at volume fraction `phi`; species (mu, omega):
/// (0.5, 1), (2, 1), (0.8, 0.5), (1.6, 2), alpha0 = 0.8.
fn case_i_config(z: &CaseISize) -> DsmcConfig {
    use granseg_dsmc::marginal::MarginalSpec;
    let mut s = MarginalSpec::fig4(1.0);
    s.phi = z.phi;
    s.particles = z.particles;
    s.impurities_per_species = z.per_species;
    s.blocks = z.blocks;
    s.cells = z.cells;
    s.dt = z.dt;
    let mut c = s.config(&[0.5, 2.0]).unwrap();
    for (mu, omega) in CASE_I_EXTRA {
        c.impurities.push(ImpuritySpecies {
            name: None,
            mu,
            omega,
            alpha0: 0.8,
            particles: z.per_species,
        });
    }
    c
}

fn analyse_case_i(s: &granseg_analysis::profile::ProfileSeries) -> CaseIRun {
    let l = granseg_dsmc::marginal::species_lambdas(s, Dimension::Three, &CASE_I_MUS, 2.0).unwrap();
    let mean = |name: &str| {
        let m = s.blocks.len() as f64;
        (0..s.y.len())
            .map(|c| s.blocks.iter().map(|b| b.fields[name][c]).sum::<f64>() / m)
            .collect::<Vec<f64>>()
    };
    let n = mean(field::N);
    let rate = mean(field::COLLISION_RATE);
    CaseIRun {
        lambda: l.iter().map(|x| (x.lambda.value, x.lambda.error)).collect(),
        chi: l.iter().map(|x| (x.chi.value, x.chi.error)).collect(),
        t: mean(field::T),
        nu: rate.iter().zip(&n).map(|(r, n)| 2.0 * r / n).collect(),
        n,
    }
}

/// Replica mean and error: the larger of the replica standard error and the
/// jackknife error of the mean (as `granseg_dsmc::marginal::combine_replicas`).
fn replica_mean(xs: &[(f64, f64)]) -> (f64, f64) {
    let r = xs.len() as f64;
    let m = xs.iter().map(|x| x.0).sum::<f64>() / r;
    let jk = xs.iter().map(|x| x.1 * x.1).sum::<f64>().sqrt() / r;
    let rep = if xs.len() > 1 {
        (xs.iter().map(|x| (x.0 - m).powi(2)).sum::<f64>() / (r - 1.0) / r).sqrt()
    } else {
        0.0
    };
    (m, rep.max(jk))
}

/// Run both engines on the same Case I slab (independent seeds, `replicas`
/// each; same transient, then `blocks` blocks) and compare `Lambda`, `chi`
/// and the gas profiles. Returns the largest |z| of `Lambda` and `chi` and the
/// chi^2 of the temperature profile (per cell, replica errors).
fn case_i_replicas(z: &CaseISize) -> (f64, f64, f64) {
    let mut c = case_i_config(z);
    // CASE_I_PROPOSAL=split|binned|uniform: the Enskog engine's proposal
    // (default: the config default)
    if let Ok(p) = std::env::var("CASE_I_PROPOSAL") {
        c.numerics.enskog_proposal = Some(p.parse().expect("CASE_I_PROPOSAL"));
    }
    let blocks = z.blocks;
    let (mut re, mut rb) = (Vec::new(), Vec::new());
    for r in 0..z.replicas {
        let mut en = EnskogSlab::<3>::new(&c, EnskogOptions::default(), 300 + r).unwrap();
        re.push(analyse_case_i(&en.run_blocks(z.transient, blocks)));
        let mut bo = Engine::<3>::new(&c, 400 + r).unwrap();
        let steps = (z.transient * bo.derived().mean_free_time / bo.derived().dt).round() as u64;
        bo.advance(steps);
        bo.start_sampling();
        let mut s = bo.empty_series();
        for _ in 0..blocks {
            s.blocks.push(bo.sample_block());
        }
        rb.push(analyse_case_i(&s));
    }
    println!(
        "Case I phi = {}, N = {}, N0 = {}/species, {} cells, dt = {}, transient {} + {blocks} blocks, {} replicas per engine (mean +- error: max of replica and jackknife errors)",
        z.phi, z.particles, z.per_species, z.cells, z.dt, z.transient, z.replicas
    );
    let (mut worst_l, mut worst_c): (f64, f64) = (0.0, 0.0);
    for (k, mu) in CASE_I_MUS.iter().enumerate() {
        let omega = if k < 2 { 1.0 } else { CASE_I_EXTRA[k - 2].1 };
        for what in ["Lambda", "chi"] {
            let get = |r: &CaseIRun| {
                if what == "Lambda" {
                    r.lambda[k]
                } else {
                    r.chi[k]
                }
            };
            let a = replica_mean(&re.iter().map(get).collect::<Vec<_>>());
            let b = replica_mean(&rb.iter().map(get).collect::<Vec<_>>());
            let zz = (a.0 - b.0) / (a.1 * a.1 + b.1 * b.1).sqrt();
            if what == "Lambda" {
                worst_l = worst_l.max(zz.abs());
            } else {
                worst_c = worst_c.max(zz.abs());
            }
            println!(
                "  mu = {mu}, omega = {omega}: {what:6} Enskog {:+.4} +- {:.4}, Boltzmann {:+.4} +- {:.4}, z = {zz:+.2}",
                a.0, a.1, b.0, b.1
            );
        }
    }
    let cells = z.cells;
    let mut chi2 = 0.0;
    for cc in 0..cells {
        let st = |runs: &[CaseIRun], f: &dyn Fn(&CaseIRun) -> f64| {
            mean_err(&runs.iter().map(f).collect::<Vec<_>>())
        };
        let te = st(&re, &|r| r.t[cc]);
        let tb = st(&rb, &|r| r.t[cc]);
        chi2 += (te.0 - tb.0).powi(2) / (te.1 * te.1 + tb.1 * tb.1);
        if cc % (cells / 6).max(1) == 0 || cc == cells - 1 {
            let ne = st(&re, &|r| r.n[cc]);
            let nb = st(&rb, &|r| r.n[cc]);
            let ve = st(&re, &|r| r.nu[cc]);
            let vb = st(&rb, &|r| r.nu[cc]);
            println!(
                "  cell {cc:2}: T {:.4} +- {:.4} / {:.4} +- {:.4}; n {:.5e} +- {:.1e} / {:.5e} +- {:.1e}; nu {:.5e} +- {:.1e} / {:.5e} +- {:.1e} (Enskog / Boltzmann)",
                te.0, te.1, tb.0, tb.1, ne.0, ne.1, nb.0, nb.1, ve.0, ve.1, vb.0, vb.1
            );
        }
    }
    println!(
        "  largest |z|: Lambda {worst_l:.2}, chi {worst_c:.2}; chi^2 of T over {cells} cells: {chi2:.1}"
    );
    (worst_l, worst_c, chi2)
}

/// phi = 1e-4, Case I slab with four impurity species: the Enskog engine
/// (interior and non-local collision paths) against the Boltzmann engine,
/// fast version (12 cells, dt = 0.08, 3 replicas): `chi = T0/T` of the four
/// species. `Lambda` and the profiles are printed only: in runs this short the
/// impurity profiles relax over ~h^2/(pi^2 D0), longer than a block, and the
/// block and 3-replica errors of `Lambda` are not reliable (seen: |z| up to 4
/// between identical set-ups); `Lambda` is compared by the long version.
#[test]
fn case_i_dilute_limit_agrees_with_boltzmann_engine() {
    let (_, worst_chi, _) = case_i_replicas(&CaseISize {
        phi: 1e-4,
        particles: 4000,
        per_species: 1500,
        cells: 12,
        dt: 0.08,
        blocks: 16,
        replicas: 3,
        transient: 50.0,
    });
    // 4 comparisons: P(max |z| > 4) ~ 3e-4
    assert!(worst_chi < 4.0, "chi differs: |z| = {worst_chi}");
}

/// Full version (about 2 minutes): phi = 1e-4, 24 cells, dt = 0.04, 4
/// replicas of 36 blocks after 60 mean free times (`CASE_I_PHI`,
/// `CASE_I_PROPOSAL` to change phi and the Enskog proposal).
#[test]
#[ignore]
fn case_i_dilute_limit_agrees_with_boltzmann_engine_long() {
    let phi = std::env::var("CASE_I_PHI").map_or(1e-4, |s| s.parse().unwrap());
    let (worst_l, worst_c, _) = case_i_replicas(&CaseISize {
        phi,
        particles: 20000,
        per_species: 8000,
        cells: 24,
        dt: 0.04,
        blocks: 36,
        replicas: 4,
        transient: 60.0,
    });
    assert!(worst_l < 4.0, "Lambda differs: |z| = {worst_l}");
    assert!(worst_c < 4.0, "chi differs: |z| = {worst_c}");
}

/// Homogeneous elastic gas (periodic) with cells 4 sigma wide and the binned
/// proposal, so that half the gas particles (and a quarter of the omega = 2
/// impurities) take the interior path (partner cell independent of the contact direction, `s`
/// drawn with density ~ |s.g|) and the others the non-local one: gas
/// collision frequency `nu = g(phi) 4 sqrt(pi) n sqrt(T)`, pressure
/// `p/(nT) = 1 + 4 phi g(phi)` (Carnahan-Starling) and the impurity
/// (mu = 2, omega = 2) collision frequency
/// `nu0 = chi0 n pi sigma0^2 sqrt(8 T (1 + mu)/(pi mu))` (BMCSL contact
/// value), all independent closed forms.
#[test]
fn wide_cells_interior_path_gives_the_enskog_rates_and_pressure() {
    for (phi, seed) in [(0.1, 21u64), (0.2, 22)] {
        let mut c = dense_config(3, phi, 8000, 20.0, 5);
        // binned: the gas's interior path (the default split has none; its
        // wide cells: `enskog_split.rs`)
        c.numerics.enskog_proposal = Some(EnskogProposal::Binned);
        common::check_homogeneous(c, 12, seed, true, "wide cells, binned proposal");
    }
}
