#![allow(clippy::needless_range_loop)]
//! Physics validation of the DSMC engine (fast versions; full-size ones ignored).

use granseg_analysis::profile::{ProfileSeries, field};
use granseg_dsmc::config::{DriveKind, WallKind};
use granseg_dsmc::sums::extra_field;
use granseg_dsmc::{Dsmc, DsmcConfig, Engine, units};

/// Mean and standard error of block values.
fn mean_err(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (v / n).sqrt())
}

/// Bulk thermal conductivity of one block: `T^{3/2}` fitted linearly in the
/// bulk window, `lambda* = -3 q/(2 lambda0(1) slope)` with `q` the bulk mean.
fn lambda_star_block(s: &ProfileSeries, b: usize, margin: f64) -> (f64, f64) {
    let f = &s.blocks[b].fields;
    let (t, q, p) = (&f[field::T], &f[field::QY], &f[field::PYY]);
    let idx: Vec<usize> = (0..s.y.len())
        .filter(|&c| s.y[c].abs() < 0.5 * s.h - margin)
        .collect();
    let m = idx.len() as f64;
    let ym = idx.iter().map(|&c| s.y[c]).sum::<f64>() / m;
    let t32: Vec<f64> = idx.iter().map(|&c| t[c].powf(1.5)).collect();
    let tm = t32.iter().sum::<f64>() / m;
    let sxy: f64 = idx
        .iter()
        .zip(&t32)
        .map(|(&c, tt)| (s.y[c] - ym) * (tt - tm))
        .sum();
    let sxx: f64 = idx.iter().map(|&c| (s.y[c] - ym).powi(2)).sum();
    let slope = sxy / sxx;
    let qm = idx.iter().map(|&c| q[c]).sum::<f64>() / m;
    let pm = idx.iter().map(|&c| p[c]).sum::<f64>() / m;
    (-3.0 * qm / (2.0 * units::lambda0(3, 1.0) * slope), pm)
}

fn fourier(
    particles: u64,
    h: f64,
    cells: usize,
    dt: f64,
    blocks: usize,
    block_time: f64,
) -> DsmcConfig {
    let mut c = DsmcConfig::new(3, particles, h);
    c.system.temperature_ratio = 2.0;
    c.numerics.cells = Some(cells);
    c.numerics.dt = Some(dt);
    c.sampling.blocks = blocks;
    c.sampling.block_time = block_time;
    c.sampling.sample_every = 2;
    c
}

fn check_fourier(cfg: &DsmcConfig, seed: u64, tol: f64) {
    let mut sim = Dsmc::new(cfg, seed).unwrap();
    let s = sim.run();
    let margin = 4.0 * sim.derived().mean_free_path;
    let (ls, ps): (Vec<f64>, Vec<f64>) = (0..s.blocks.len())
        .map(|b| lambda_star_block(&s, b, margin))
        .unzip();
    let (l, le) = mean_err(&ls);
    // pressure uniformity: relative spread of the block-averaged P_yy profile in the bulk
    let np = s.y.len();
    let pyy: Vec<f64> = (0..np)
        .map(|c| {
            s.blocks
                .iter()
                .map(|b| b.fields[field::PYY][c])
                .sum::<f64>()
                / s.blocks.len() as f64
        })
        .collect();
    let bulk: Vec<f64> = (0..np)
        .filter(|&c| s.y[c].abs() < 0.5 * s.h - margin)
        .map(|c| pyy[c])
        .collect();
    let pmax = bulk.iter().cloned().fold(f64::MIN, f64::max);
    let pmin = bulk.iter().cloned().fold(f64::MAX, f64::min);
    let (pm, _) = mean_err(&ps);
    println!(
        "Fourier: lambda/lambda0 = {l:.4} +- {le:.4} (CE 1.025); P_yy bulk {pm:.5}, spread {:.2e}",
        (pmax - pmin) / pm
    );
    assert!(
        (l / 1.025 - 1.0).abs() < tol + 2.0 * le,
        "lambda* = {l} +- {le}"
    );
    assert!(
        (pmax - pmin) / pm < 0.01,
        "P_yy not uniform: {pmin} .. {pmax}"
    );
    // momentum balance holds in every cell, the Knudsen layers included: the wall cells
    // must carry the same P_yy (a double flight of the particles near a wall once made
    // the wall cells 12% low while the bulk looked right)
    for (c, &p) in pyy.iter().enumerate() {
        assert!(
            (p / pm - 1.0).abs() < 0.01,
            "P_yy in cell {c} (y = {}) = {p}, bulk {pm}",
            s.y[c]
        );
    }
}

#[test]
fn elastic_fourier_conductivity_fast() {
    let cfg = fourier(40_000, 20.0, 60, 0.07, 10, 100.0);
    check_fourier(&cfg, 11, 0.03);
}

#[test]
#[ignore]
fn elastic_fourier_conductivity_full() {
    let cfg = fourier(200_000, 30.0, 120, 0.05, 10, 200.0);
    check_fourier(&cfg, 12, 0.03);
}

/// Convergence of the bulk conductivity in cell size and time step (prints a table).
#[test]
#[ignore]
fn fourier_convergence_in_cell_size_and_dt() {
    for (cells, dt) in [
        (80, 0.05),
        (40, 0.05),
        (20, 0.05),
        (10, 0.05),
        (80, 0.025),
        (80, 0.1),
        (80, 0.2),
    ] {
        let cfg = fourier(40_000, 20.0, cells, dt, 10, 100.0);
        let mut sim = Dsmc::new(&cfg, 21).unwrap();
        let s = sim.run();
        let margin = 4.0 * sim.derived().mean_free_path;
        let ls: Vec<f64> = (0..s.blocks.len())
            .map(|b| lambda_star_block(&s, b, margin).0)
            .collect();
        let (l, le) = mean_err(&ls);
        println!(
            "convergence: cell width {:.3} mfp, dt {dt} mft: lambda/lambda0 = {l:.4} +- {le:.4}",
            20.0 / cells as f64
        );
    }
}

/// Convergence of a2 (homogeneous white-noise gas, alpha = 0.5) in the time step.
#[test]
#[ignore]
fn a2_convergence_in_dt() {
    let alpha = 0.5;
    for dt in [0.025, 0.05, 0.1, 0.2, 0.4] {
        let mut sim = Engine::<3>::new(&homogeneous(alpha, 20_000, dt, 10), 6).unwrap();
        let per = (1.0 / dt).round() as u64;
        sim.advance(150 * per);
        let (a2, e, _, _) = measure_a2(&mut sim, 20, 40, per);
        println!(
            "convergence: dt {dt} mft: a2 = {a2:.5} +- {e:.5} (first Sonine {:.5})",
            units::a2_white_noise(3, alpha)
        );
    }
}

/// Homogeneous white-noise heated gas: specular walls, Case I.
fn homogeneous(alpha: f64, particles: u64, dt: f64, cells: usize) -> DsmcConfig {
    let mut c = DsmcConfig::new(3, particles, 10.0);
    c.system.alpha = alpha;
    c.walls.lower.kind = WallKind::Specular;
    c.walls.upper.kind = WallKind::Specular;
    c.drive.kind = DriveKind::CaseI;
    c.numerics.cells = Some(cells);
    c.numerics.dt = Some(dt);
    c
}

/// a2 = d/(d+2) <V^4>/<V^2>^2 - 1 from snapshots, with block errors.
fn measure_a2(
    sim: &mut Engine<3>,
    blocks: usize,
    snaps: usize,
    every: u64,
) -> (f64, f64, f64, f64) {
    let mut a2s = Vec::new();
    let mut chis = Vec::new();
    for _ in 0..blocks {
        let (mut s2, mut s4, mut n) = (0.0, 0.0, 0.0);
        let (mut t0, mut n0) = (0.0, 0.0);
        for _ in 0..snaps {
            sim.advance(every);
            let (_, v) = sim.gas();
            for vi in v {
                let v2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
                s2 += v2;
                s4 += v2 * v2;
                n += 1.0;
            }
            if let Some((_, vi)) = sim.impurity(0) {
                let mu = sim.config().impurities[0].mu;
                for w in vi {
                    t0 += mu * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
                    n0 += 1.0;
                }
            }
        }
        let (m2, m4) = (s2 / n, s4 / n);
        a2s.push(3.0 / 5.0 * m4 / (m2 * m2) - 1.0);
        if n0 > 0.0 {
            chis.push((t0 / n0) / m2);
        }
    }
    let (a, ae) = mean_err(&a2s);
    let (c, ce) = if chis.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        mean_err(&chis)
    };
    (a, ae, c, ce)
}

#[test]
fn homogeneous_white_noise_a2_fast() {
    let alpha = 0.5;
    let mut sim = Engine::<3>::new(&homogeneous(alpha, 20_000, 0.05, 10), 5).unwrap();
    sim.advance(3000);
    let (a2, e, _, _) = measure_a2(&mut sim, 10, 40, 20);
    let th = units::a2_white_noise(3, alpha);
    println!("white noise alpha = {alpha}: a2 = {a2:.5} +- {e:.5}, Sonine {th:.5}");
    assert!(
        (a2 - th).abs() < 3.0 * e + 3e-3,
        "a2 = {a2} +- {e}, theory {th}"
    );
}

/// Case I temperature ratio in the Maxwellian approximation, from the energy
/// balance of each species under the same `xi^2` (independent of the engine):
/// `1 = sbar^{d-1} (s_g^2/2)^{3/2} M (1+alpha0) [(chi-1)/((1+mu) s_g^2) + M(1-alpha0)/2] 8/(1-alpha^2)`,
/// `s_g^2 = chi/mu + 1`, `M = 1/(1+mu)` (derivation: docs/derivations/dsmc_drives.md).
fn chi_i_maxwellian(d: usize, alpha: f64, mu: f64, omega: f64, alpha0: f64) -> f64 {
    let sbar = 0.5 * (1.0 + omega);
    let mm = 1.0 / (1.0 + mu);
    let f = |chi: f64| {
        let sg2 = chi / mu + 1.0;
        sbar.powi(d as i32 - 1)
            * (sg2 / 2.0).powf(1.5)
            * mm
            * (1.0 + alpha0)
            * ((chi - 1.0) / ((1.0 + mu) * sg2) + mm * (1.0 - alpha0) / 2.0)
            * 8.0
            / (1.0 - alpha * alpha)
            - 1.0
    };
    granseg_core::numerics::brent("chi_I", f, 1e-3, 1e3, 1e-13).unwrap()
}

fn homogeneous_chi(
    alpha: f64,
    n: u64,
    n0: u64,
    transient: u64,
    blocks: usize,
    block_time: f64,
) -> Vec<(f64, f64, f64)> {
    let mut cfg = homogeneous(alpha, n, 0.05, 10);
    let sp = [(1.0, 1.0, alpha), (4.0, 1.0, alpha), (0.5, 1.0, alpha)];
    for &(mu, omega, alpha0) in &sp {
        cfg.impurities.push(granseg_dsmc::config::ImpuritySpecies {
            name: None,
            mu,
            omega,
            alpha0,
            particles: n0,
        });
    }
    cfg.sampling.block_time = block_time;
    let mut sim = Dsmc::new(&cfg, 77).unwrap();
    sim.advance(transient);
    sim.start_sampling();
    let mut chis = vec![Vec::new(); sp.len()];
    for _ in 0..blocks {
        let b = sim.sample_block();
        let f = &b.fields;
        let nt: f64 = (0..10).map(|c| f[field::N][c] * f[field::T][c]).sum();
        let nn: f64 = f[field::N].iter().sum();
        for k in 0..sp.len() {
            let n0 = &f[&field::impurity(k, field::N0)];
            let t0 = &f[&field::impurity(k, field::T0)];
            let a: f64 = (0..10).map(|c| n0[c] * t0[c]).sum::<f64>() / n0.iter().sum::<f64>();
            chis[k].push(a / (nt / nn));
        }
    }
    sp.iter()
        .zip(chis)
        .map(|(&(mu, omega, alpha0), c)| {
            let (m, e) = mean_err(&c);
            let th = chi_i_maxwellian(3, alpha, mu, omega, alpha0);
            println!("alpha = {alpha}, mu = {mu}, omega = {omega}: chi = {m:.5} +- {e:.5}, chi_I (Maxwellian balance) = {th:.5}");
            (m, e, th)
        })
        .collect()
}

#[test]
fn homogeneous_white_noise_chi_fast() {
    let r = homogeneous_chi(0.8, 10_000, 10_000, 2000, 10, 20.0);
    // identical impurity: chi = 1
    assert!(
        (r[0].0 - 1.0).abs() < 3.0 * r[0].1 + 2e-4,
        "identical impurity chi = {} +- {}",
        r[0].0,
        r[0].1
    );
    for x in &r[1..] {
        assert!(
            (x.0 / x.2 - 1.0).abs() < 0.01 + 3.0 * x.1,
            "chi = {} +- {}, chi_I = {}",
            x.0,
            x.1,
            x.2
        );
    }
}

#[test]
#[ignore]
fn homogeneous_white_noise_chi_full() {
    let r = homogeneous_chi(0.8, 50_000, 50_000, 4000, 20, 100.0);
    assert!((r[0].0 - 1.0).abs() < 3.0 * r[0].1 + 1e-4);
}

/// Case I and Case II with gradients: an impurity identical to the gas has
/// chi = 1 and n0/n flat (Lambda = 0); Case II heat flux uniform in the bulk.
fn identical_in_gradient(
    kind: DriveKind,
    n: u64,
    h: f64,
    blocks: usize,
    block_time: f64,
) -> Identical {
    let alpha = 0.9;
    let mut cfg = DsmcConfig::new(3, n, h);
    cfg.system.alpha = alpha;
    cfg.system.temperature_ratio = 2.0;
    cfg.drive.kind = kind;
    // chi = 1 and Lambda = 0 hold at any wall speed: a 2% heat-flux balance is plenty
    cfg.drive.balance_tol = 0.02;
    cfg.numerics.monitor_interval = Some(5.0);
    cfg.sampling.block_time = block_time;
    cfg.sampling.blocks = blocks;
    cfg.sampling.sample_every = 2;
    cfg.impurities.push(granseg_dsmc::config::ImpuritySpecies {
        name: None,
        mu: 1.0,
        omega: 1.0,
        alpha0: alpha,
        particles: n,
    });
    let mut sim = Dsmc::new(&cfg, 5).unwrap();
    let s = sim.run();
    let margin = 3.0 * sim.derived().mean_free_path;
    let bulk: Vec<usize> = (0..s.y.len())
        .filter(|&c| s.y[c].abs() < 0.5 * s.h - margin)
        .collect();
    let (mut chis, mut slopes, mut dq) = (Vec::new(), Vec::new(), Vec::new());
    let (mut pyy, mut dpyy) = (Vec::new(), Vec::new());
    for b in &s.blocks {
        let f = &b.fields;
        let (nn, t) = (&f[field::N], &f[field::T]);
        let (n0, t0) = (
            &f[&field::impurity(0, field::N0)],
            &f[&field::impurity(0, field::T0)],
        );
        let a: f64 = bulk.iter().map(|&c| n0[c] * t0[c]).sum::<f64>()
            / bulk.iter().map(|&c| n0[c]).sum::<f64>();
        let g: f64 = bulk.iter().map(|&c| nn[c] * t[c]).sum::<f64>()
            / bulk.iter().map(|&c| nn[c]).sum::<f64>();
        chis.push(a / g);
        // reduced normal stresses T_yy/T of the impurity and of the gas
        let t0yy = &f[&field::impurity(0, field::T0YY)];
        let p0 = bulk.iter().map(|&c| n0[c] * t0yy[c]).sum::<f64>()
            / bulk.iter().map(|&c| n0[c] * t0[c]).sum::<f64>();
        let pg = bulk.iter().map(|&c| nn[c] * f[field::TYY][c]).sum::<f64>()
            / bulk.iter().map(|&c| nn[c] * t[c]).sum::<f64>();
        pyy.push(pg);
        dpyy.push(p0 - pg);
        // slope of ln(n0/n) against ln T (= -Lambda)
        let xs: Vec<f64> = bulk.iter().map(|&c| t[c].ln()).collect();
        let ys: Vec<f64> = bulk.iter().map(|&c| (n0[c] / nn[c]).ln()).collect();
        let m = xs.len() as f64;
        let (xm, ym) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - xm) * (y - ym)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - xm).powi(2)).sum();
        slopes.push(-sxy / sxx);
        // heat flux change across the bulk relative to the dissipation in it
        let q = &f[field::QY];
        let (c0, c1) = (bulk[0], *bulk.last().unwrap());
        let diss: f64 =
            bulk.iter().map(|&c| f[field::DISSIPATION][c]).sum::<f64>() * (s.y[1] - s.y[0]);
        dq.push((q[c1] - q[c0]) / diss.max(1e-300));
    }
    let (chi, che) = mean_err(&chis);
    let (lam, lae) = mean_err(&slopes);
    let (dqm, dqe) = mean_err(&dq);
    let (pg, pge) = mean_err(&pyy);
    let (dp, dpe) = mean_err(&dpyy);
    println!(
        "{kind:?} identical impurity: chi = {chi:.5} +- {che:.5}, Lambda = {lam:.4} +- {lae:.4}; (q(bulk end) - q(bulk start))/bulk dissipation = {dqm:.4} +- {dqe:.4}; gas T_yy/T = {pg:.5} +- {pge:.5}, impurity minus gas {dp:.5} +- {dpe:.5}; wall speeds {:?}",
        sim.wall_speeds()
    );
    Identical {
        chi: (chi, che),
        lambda: (lam, lae),
        gas_pyy: (pg, pge),
        pyy_difference: (dp, dpe),
        wall_speeds: sim.wall_speeds(),
    }
}

/// Bulk measurements on a mechanically identical impurity (mean, error over blocks).
struct Identical {
    chi: (f64, f64),
    lambda: (f64, f64),
    /// The gas's reduced normal stress `T_yy/T` (kinetic).
    gas_pyy: (f64, f64),
    /// The impurity's `T0_yy/T0` minus the gas's `T_yy/T`: zero for an identical impurity.
    pyy_difference: (f64, f64),
    wall_speeds: [f64; 2],
}

/// `chi = 1`, `Lambda = 0` and `P0*_yy = P*_yy` (the identical impurity shares the gas's
/// normal stress anisotropy, which the shear makes differ from 1 in Case II), within
/// `k` errors plus the given margins.
fn check_identical(r: &Identical, k: f64, chi_tol: f64, lambda_tol: f64) {
    let ((chi, che), (lam, lae), (dp, dpe)) = (r.chi, r.lambda, r.pyy_difference);
    assert!(
        (chi - 1.0).abs() < k * che + chi_tol,
        "chi = {chi} +- {che}"
    );
    assert!(lam.abs() < k * lae + lambda_tol, "Lambda = {lam} +- {lae}");
    assert!(
        dp.abs() < k * dpe + chi_tol,
        "P0*_yy - P*_yy = {dp} +- {dpe}"
    );
}

#[test]
fn case_i_identical_impurity_fast() {
    let r = identical_in_gradient(DriveKind::CaseI, 10_000, 10.0, 8, 25.0);
    check_identical(&r, 3.0, 5e-4, 0.01);
}

#[test]
fn case_ii_identical_impurity_fast() {
    let r = identical_in_gradient(DriveKind::CaseIi, 10_000, 10.0, 8, 25.0);
    check_identical(&r, 3.0, 5e-4, 0.01);
    let u = r.wall_speeds;
    assert!(u[1] > 0.0 && u[0] == -u[1]);
    // the sheared gas is anisotropic, so the P_yy check above is not trivial
    let (pg, pge) = r.gas_pyy;
    assert!(1.0 - pg > 10.0 * pge, "gas T_yy/T = {pg} +- {pge}");
}

#[test]
#[ignore]
fn case_i_and_ii_identical_impurity_full() {
    for kind in [DriveKind::CaseI, DriveKind::CaseIi] {
        let r = identical_in_gradient(kind, 100_000, 20.0, 20, 100.0);
        check_identical(&r, 3.0, 2e-4, 0.005);
    }
}

#[test]
fn homogeneous_white_noise_a2_disks_fast() {
    let alpha = 0.5;
    let mut cfg = homogeneous(alpha, 20_000, 0.05, 10);
    cfg.system.d = 2;
    let mut sim = Engine::<2>::new(&cfg, 8).unwrap();
    sim.advance(3000);
    let mut a2s = Vec::new();
    for _ in 0..10 {
        let (mut s2, mut s4, mut n) = (0.0, 0.0, 0.0);
        for _ in 0..40 {
            sim.advance(20);
            for vi in sim.gas().1 {
                let v2 = vi[0] * vi[0] + vi[1] * vi[1];
                s2 += v2;
                s4 += v2 * v2;
                n += 1.0;
            }
        }
        let (m2, m4) = (s2 / n, s4 / n);
        a2s.push(2.0 / 4.0 * m4 / (m2 * m2) - 1.0);
    }
    let (a2, e) = mean_err(&a2s);
    let th = units::a2_white_noise(2, alpha);
    println!("disks, white noise alpha = {alpha}: a2 = {a2:.5} +- {e:.5}, Sonine {th:.5}");
    assert!(
        (a2 - th).abs() < 3.0 * e + 3e-3,
        "a2 = {a2} +- {e}, theory {th}"
    );
}

// ---------------------------------------------------------------------------
// Issue 3: Case I Lambda against the theory; Case II uniform heat flux and chi_II.
// ---------------------------------------------------------------------------

use granseg_analysis::measure::{
    impurity_normal_stress, temperature_ratio, thermal_diffusion_factor,
};
use granseg_analysis::window::{BulkWindow, BulkWindowSpec};
use granseg_core::{Dimension, Mechanics};
use granseg_dsmc::shear_control::bulk_balance;
use granseg_theory::prediction::{Case, predict};
use granseg_theory::shear::{moments::ImpurityGradRates, simple_shear::SimpleShearState};

/// A slab at alpha = alpha0 with impurity species `mus` (omega = 1).
fn slab(
    d: u32,
    kind: DriveKind,
    alpha: f64,
    (n, n0, h, cells): (u64, u64, f64, usize),
    mus: &[f64],
    (blocks, block_time): (usize, f64),
) -> DsmcConfig {
    let mut cfg = DsmcConfig::new(d, n, h);
    cfg.system.alpha = alpha;
    cfg.system.temperature_ratio = 2.0;
    cfg.drive.kind = kind;
    cfg.numerics.cells = Some(cells);
    cfg.numerics.monitor_interval = Some(5.0);
    cfg.sampling.sample_every = 2;
    cfg.sampling.blocks = blocks;
    cfg.sampling.block_time = block_time;
    for &mu in mus {
        cfg.impurities.push(granseg_dsmc::config::ImpuritySpecies {
            name: None,
            mu,
            omega: 1.0,
            alpha0: alpha,
            particles: n0,
        });
    }
    cfg
}

/// Lambda and chi (jackknife over blocks, `granseg-analysis`) of every species
/// in the bulk window leaving out `margin` local mean free paths at each wall.
fn lambda_chi(s: &ProfileSeries, d: u32, margin: f64) -> Vec<((f64, f64), (f64, f64))> {
    let dim = Dimension::new(d).unwrap();
    let w = BulkWindow::resolve(s, BulkWindowSpec::MeanFreePaths(margin), dim).unwrap();
    s.impurity_species()
        .into_iter()
        .map(|k| {
            let l = thermal_diffusion_factor(s, &w, k, 1).unwrap().lambda;
            let c = temperature_ratio(s, &w, k).unwrap().chi;
            ((l.value, l.error), (c.value, c.error))
        })
        .collect()
}

/// Theory tolerance of Lambda: the spread of the three Sonine levels (their
/// truncation error) plus 0.01 for what all three leave out (higher Sonine
/// orders, the gas's non-Gaussian heat-flux distribution); for mu = 2 and 1/2
/// at alpha = 0.9 this is 0.022 and 0.028.
fn lambda_theory(d: u32, alpha: f64, mu: f64, case: Case) -> (f64, f64, f64) {
    let m = Mechanics::new(d, alpha, alpha, mu, 1.0).unwrap();
    let p = predict(&m, case, 0.0).unwrap();
    let l = [p.lambda.first, p.lambda.modified, p.lambda.second].map(|x| x.unwrap());
    let lo = l.iter().cloned().fold(f64::MAX, f64::min);
    let hi = l.iter().cloned().fold(f64::MIN, f64::max);
    (
        l[2],
        hi - lo + 0.01,
        match case {
            Case::I => p.chi_i.unwrap(),
            Case::II => p.chi_ii.unwrap(),
        },
    )
}

fn check_case_i_lambda(cfg: &DsmcConfig, seed: u64, margin: f64) {
    let mut sim = Dsmc::new(cfg, seed).unwrap();
    let s = sim.run();
    for (sp, ((l, le), (c, ce))) in cfg
        .impurities
        .iter()
        .zip(lambda_chi(&s, cfg.system.d, margin))
    {
        let (th, tol, chi_i) = lambda_theory(cfg.system.d, cfg.system.alpha, sp.mu, Case::I);
        println!(
            "Case I mu = {}: Lambda = {l:.4} +- {le:.4}, theory (2nd Sonine) {th:.4} +- {tol:.4}; chi = {c:.5} +- {ce:.5}, chi_I = {chi_i:.5}",
            sp.mu
        );
        assert!(
            (l - th).abs() < 3.0 * le + tol,
            "mu = {}: Lambda = {l} +- {le}, theory {th} +- {tol}",
            sp.mu
        );
    }
}

#[test]
fn case_i_lambda_vs_theory_fast() {
    let cfg = slab(
        3,
        DriveKind::CaseI,
        0.9,
        (10_000, 10_000, 10.0, 30),
        &[2.0, 0.5],
        (8, 25.0),
    );
    check_case_i_lambda(&cfg, 41, 3.0);
}

#[test]
#[ignore]
fn case_i_lambda_vs_theory_full() {
    let cfg = slab(
        3,
        DriveKind::CaseI,
        0.9,
        (60_000, 30_000, 20.0, 60),
        &[2.0, 0.5],
        (16, 50.0),
    );
    check_case_i_lambda(&cfg, 42, 4.0);
}

/// Case II: run, then check that the wall speeds found give a uniform heat flux
/// in the controller's bulk window, `(q_y(top) - q_y(bottom))/D_w` consistent
/// with zero within three block errors plus the controller's stopping
/// tolerance (`drive.balance_tol`, or two error bars of its last hold if the
/// statistics did not allow better); and chi against Grad's chi_II for
/// mu in [1/2, 2] within three errors plus 1.5% (the size of the non-Gaussian
/// corrections, gas a2 and impurity cumulants, that the linear Grad theory
/// leaves out), asserted at alpha >= 0.9 only (the check; the
/// corrections grow with inelasticity). Heavier impurities are printed only
/// (known gap, PHYSICS.md §7).
/// The gas's kinetic `T_yy/T` in window `w`, density-weighted, over all blocks.
fn gas_normal_stress(s: &ProfileSeries, w: &BulkWindow) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for b in &s.blocks {
        let f = &b.fields;
        for c in w.cells() {
            num += f[field::N][c] * f[field::TYY][c];
            den += f[field::N][c] * f[field::T][c];
        }
    }
    num / den
}

fn check_case_ii<const D: usize>(cfg: &DsmcConfig, seed: u64) {
    let mut sim = Engine::<D>::new(cfg, seed).unwrap();
    let st = sim.equilibrate();
    assert!(!st.timed_out, "Case II transient timed out: {st:?}");
    let ctl = sim.shear_control().unwrap().clone();
    assert!(ctl.is_frozen(), "wall-speed search not finished");
    let last = *ctl.holds.last().expect("at least one hold");
    let u = sim.wall_speeds();
    assert!(u[1] > 0.0 && u[0] == -u[1]);
    let mut s = sim.empty_series();
    sim.start_sampling();
    for _ in 0..cfg.sampling.blocks {
        s.blocks.push(sim.sample_block());
    }
    let dv = sim.derived();
    let margin = cfg.drive.bulk_margin * dv.mean_free_path;
    let (mut r, mut dq, mut qrel) = (Vec::new(), Vec::new(), Vec::new());
    for b in &s.blocks {
        let bal = bulk_balance(b, &s.y, s.h, margin).unwrap();
        r.push(bal.ratio());
        dq.push(bal.relative_heat_flux_change());
        let q = &b.fields[field::QY];
        let idx: Vec<usize> = (0..s.y.len())
            .filter(|&c| s.y[c].abs() <= 0.5 * s.h - margin)
            .collect();
        let qm = idx.iter().map(|&c| q[c]).sum::<f64>() / idx.len() as f64;
        qrel.push(bal.heat_flux_change / qm.abs());
    }
    let (rm, re) = mean_err(&r);
    let (dm, de) = mean_err(&dq);
    let (qm, qe) = mean_err(&qrel);
    let tol = cfg.drive.balance_tol.max(2.0 * last.heat_flux_change_error);
    println!(
        "Case II d = {D}, alpha = {}: U+ = -U- = {:.4} after {} holds ({:.0} mft); bulk dq_y/D_w = {dm:.5} +- {de:.5} (tol {tol:.4}), dq_y/|q_y| = {qm:.4} +- {qe:.4}, heating/cooling R = {rm:.5} +- {re:.5}",
        cfg.system.alpha,
        u[1],
        ctl.holds.len(),
        st.time_mft
    );
    assert!(
        dm.abs() < 3.0 * de + tol,
        "q_y not uniform: dq/D_w = {dm} +- {de}"
    );
    let lc = lambda_chi(&s, cfg.system.d, 4.0);
    let dim = Dimension::new(cfg.system.d).unwrap();
    let w = BulkWindow::resolve(&s, BulkWindowSpec::MeanFreePaths(4.0), dim).unwrap();
    for (k, (sp, ((l, le), (c, ce)))) in cfg.impurities.iter().zip(lc).enumerate() {
        let (th, ttol, chi_ii) = lambda_theory(cfg.system.d, cfg.system.alpha, sp.mu, Case::II);
        let p0 = impurity_normal_stress(&s, &w, k).unwrap();
        let m = Mechanics::new(cfg.system.d, cfg.system.alpha, sp.alpha0, sp.mu, sp.omega).unwrap();
        let p0_grad = predict(&m, Case::II, 0.0)
            .unwrap()
            .impurity_normal_stress
            .unwrap();
        // Grad's impurity balance with the measured chi and the measured gas T_yy/T
        let pg = gas_normal_stress(&s, &w);
        let gas_grad = SimpleShearState::new(dim, cfg.system.alpha).unwrap().p_yy;
        let r = ImpurityGradRates::new(&m, c).unwrap();
        let p0_given = 1.0 - (r.zeta0 + r.nu_01 * (pg - 1.0)) / r.nu_00;
        println!(
            "  mu = {}: gas T_yy/T = {pg:.5} (Grad {gas_grad:.5}); impurity Grad balance at the measured chi and gas T_yy/T: P0*_yy = {p0_given:.5}",
            sp.mu
        );
        println!(
            "  mu = {}: chi = {c:.5} +- {ce:.5}, chi_II = {chi_ii:.5} ({:+.2}%); Lambda = {l:.4} +- {le:.4}, theory {th:.4} +- {ttol:.4}; P0*_yy = {:.5} +- {:.5}, Grad {p0_grad:.5} ({:+.2}%)",
            sp.mu,
            100.0 * (c / chi_ii - 1.0),
            p0.value,
            p0.error,
            100.0 * (p0.value / p0_grad - 1.0)
        );
        if (0.5..=2.0).contains(&sp.mu) && cfg.system.alpha >= 0.9 {
            assert!(
                (c / chi_ii - 1.0).abs() < 3.0 * ce / chi_ii + 0.015,
                "mu = {}: chi = {c} +- {ce}, chi_II = {chi_ii}",
                sp.mu
            );
            // Grad's linear closure of the impurity's pressure tensor: 3% (its error on
            // the gas's own P*_yy is ~1%, on the impurity's deviation 1 - P0*_yy ~10%)
            assert!(
                (p0.value / p0_grad - 1.0).abs() < 3.0 * p0.error / p0_grad + 0.03,
                "mu = {}: P0*_yy = {} +- {}, Grad {p0_grad}",
                sp.mu,
                p0.value,
                p0.error
            );
        }
    }
}

#[test]
fn case_ii_uniform_heat_flux_and_chi_fast() {
    let mut cfg = slab(
        3,
        DriveKind::CaseIi,
        0.9,
        (20_000, 10_000, 10.0, 30),
        &[2.0, 0.5],
        (8, 25.0),
    );
    // fast version: ask the controller for a 2% balance (its holds are too short
    // for 0.2% at this size; the full version uses the default)
    cfg.drive.balance_tol = 0.02;
    check_case_ii::<3>(&cfg, 43);
}

#[test]
#[ignore]
fn case_ii_uniform_heat_flux_and_chi_full() {
    for alpha in [0.9, 0.7] {
        let cfg = slab(
            3,
            DriveKind::CaseIi,
            alpha,
            (60_000, 30_000, 20.0, 60),
            &[0.5, 2.0, 4.0],
            (12, 50.0),
        );
        check_case_ii::<3>(&cfg, 44);
    }
}

#[test]
#[ignore]
fn case_ii_uniform_heat_flux_disks_full() {
    let cfg = slab(
        2,
        DriveKind::CaseIi,
        0.9,
        (40_000, 20_000, 20.0, 60),
        &[0.5, 2.0],
        (12, 50.0),
    );
    check_case_ii::<2>(&cfg, 45);
}

/// Elastic gas at rest between specular walls: the collision frequencies are exact,
/// `nu = 4 sqrt(pi) n sigma^2 sqrt(T/m)` (gas-gas, per gas particle) and
/// `nu0 = n pi sigma12^2 sqrt(8 T/(pi m12))` (impurity-gas, per impurity; `sigma12 =
/// (1 + omega)/2`, `m12 = mu/(1 + mu)`, impurity at the gas temperature), and the velocity
/// distribution stays Maxwellian (`a2 = 0`). Checks the candidate selection (majorants,
/// batches, acceptance) against closed forms, with block errors.
fn equilibrium_rates(particles: u64, blocks: usize, block_time: f64, seed: u64) {
    let mut c = DsmcConfig::new(3, particles, 10.0);
    c.system.alpha = 1.0;
    c.system.temperature_ratio = 1.0;
    c.walls.lower.kind = WallKind::Specular;
    c.walls.upper.kind = WallKind::Specular;
    c.drive.kind = DriveKind::None;
    c.numerics.cells = Some(20);
    c.sampling.transient_min = Some(1.0);
    c.sampling.transient_max = 1.0;
    c.sampling.block_time = block_time;
    c.sampling.blocks = blocks;
    for (mu, omega) in [(2.0, 1.0), (0.5, 0.7)] {
        c.impurities.push(granseg_dsmc::config::ImpuritySpecies {
            name: None,
            mu,
            omega,
            alpha0: 1.0,
            particles: particles / 2,
        });
    }
    let mut sim = Dsmc::new(&c, seed).unwrap();
    let s = sim.run();
    let mut r: Vec<[f64; 3]> = Vec::new();
    for b in &s.blocks {
        let f = &b.fields;
        let cells = f[field::N].len() as f64;
        let avg = |name: &str| f[name].iter().sum::<f64>() / cells;
        let n = avg(field::N);
        let t = f[field::N]
            .iter()
            .zip(&f[field::T])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / (n * cells);
        let nu = 2.0 * avg(field::COLLISION_RATE) / n;
        let mut x = [
            nu / (4.0 * std::f64::consts::PI.sqrt() * n * t.sqrt()),
            0.0,
            0.0,
        ];
        for (k, sp) in c.impurities.iter().enumerate() {
            let n0 = avg(&field::impurity(k, field::N0));
            let rate0 = avg(&field::impurity(k, extra_field::COLLISION_RATE0));
            let s12 = 0.5 * (1.0 + sp.omega);
            let m12 = sp.mu / (1.0 + sp.mu);
            let nu0 = n
                * std::f64::consts::PI
                * s12
                * s12
                * (8.0 * t / (std::f64::consts::PI * m12)).sqrt();
            x[1 + k] = rate0 / n0 / nu0;
        }
        r.push(x);
    }
    let (mut sim2, mut a2s) = (Engine::<3>::new(&c, seed + 1).unwrap(), Vec::new());
    for _ in 0..blocks {
        let (a, _, _, _) = measure_a2(&mut sim2, 1, 4, 20);
        a2s.push(a);
    }
    let (a2, a2e) = mean_err(&a2s);
    for (q, what) in [
        "nu/nu_exact",
        "nu0/nu0_exact (mu 2)",
        "nu0/nu0_exact (mu 1/2, omega 0.7)",
    ]
    .iter()
    .enumerate()
    {
        let v: Vec<f64> = r.iter().map(|x| x[q]).collect();
        let (m, e) = mean_err(&v);
        println!("equilibrium: {what} = {m:.5} +- {e:.5}");
        assert!((m - 1.0).abs() < 4.0 * e + 1e-3, "{what} = {m} +- {e}");
    }
    println!("equilibrium: a2 = {a2:.5} +- {a2e:.5}");
    assert!(a2.abs() < 4.0 * a2e + 2e-3, "a2 = {a2} +- {a2e}");
}

#[test]
fn equilibrium_collision_rates_are_exact_fast() {
    equilibrium_rates(20_000, 8, 10.0, 71);
}

#[test]
#[ignore]
fn equilibrium_collision_rates_are_exact_full() {
    equilibrium_rates(200_000, 20, 20.0, 72);
}
