#![allow(clippy::needless_range_loop)]
//! Case II heavy impurities (issue 3; `docs/derivations/case_ii_heavy_impurity.md`):
//! independent replicas of the Case II table slab at a given, fixed wall speed,
//! with the impurity's own stress tensor sampled from the particles.
//!
//! `cargo test --release -p granseg-dsmc --test case_ii_replicas -- --ignored --nocapture`
//! (about 5 CPU-minutes per replica). Environment: `CASE2_CONFIG` (default
//! `configs/case2_heavy_replica.toml`), `CASE2_SEEDS` (comma separated, default
//! `101,102,103,104`), `CASE2_OUT` (directory for `series_<seed>.json` and
//! `moments_<seed>.json`; default: none written).
//!
//! Every run: `Engine::hold_wall_speed(U)` with `U = drive.initial_wall_speed`
//! (the speed found by the controller on the table slab), `equilibrate`, then
//! `sampling.blocks` blocks. Besides the engine's profiles, every
//! `MOMENT_EVERY` steps the per-cell moments of each species are summed from
//! the particle copies `Engine::gas`/`Engine::impurity`: count, `sum v_i`,
//! `sum v_i v_j` (xx, yy, zz, xy). Per block and cell they give
//! `u_i = <v_i>` and `T_ij = m (<v_i v_j> - u_i u_j)` (reduced units m = sigma = 1,
//! T- = 1; y in mean free paths at the mean density).

use granseg_analysis::measure::{temperature_ratio, thermal_diffusion_factor};
use granseg_analysis::profile::ProfileSeries;
use granseg_analysis::replicas::combine;
use granseg_analysis::{BulkWindow, BulkWindowSpec, Estimate};
use granseg_dsmc::{DsmcConfig, Engine};
use serde::Serialize;

/// Steps between two moment samples from the particle copies.
const MOMENT_EVERY: u64 = 10;
/// Sums per cell and species: count, v_x, v_y, v_z, v_x^2, v_y^2, v_z^2, v_x v_y.
const NS: usize = 8;

/// Per-block moments of one species.
#[derive(Serialize)]
struct SpeciesBlock {
    /// Mean number of particles in the cell per sample.
    count: Vec<f64>,
    ux: Vec<f64>,
    uy: Vec<f64>,
    txx: Vec<f64>,
    tyy: Vec<f64>,
    tzz: Vec<f64>,
    /// `m (<v_x v_y> - u_x u_y)`.
    txy: Vec<f64>,
}

#[derive(Serialize)]
struct Moments {
    seed: u64,
    wall_speed: f64,
    y: Vec<f64>,
    h: f64,
    masses: Vec<f64>,
    names: Vec<String>,
    /// `blocks[b][species]`, species 0 = gas, then the impurities in config order.
    blocks: Vec<Vec<SpeciesBlock>>,
}

fn load_config(path: &str) -> DsmcConfig {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut v: toml::Table = toml::from_str(&text).unwrap();
    // `[run]` and `[output]` belong to the `granseg` binary.
    v.remove("run");
    v.remove("output");
    DsmcConfig::from_toml(&toml::to_string(&v).unwrap()).unwrap()
}

fn accumulate(y: &[f64], v: &[[f64; 3]], h: f64, cells: usize, s: &mut [f64]) {
    let dy = h / cells as f64;
    for (yi, vi) in y.iter().zip(v) {
        let c = (((yi + 0.5 * h) / dy) as usize).min(cells - 1);
        let a = &mut s[c * NS..(c + 1) * NS];
        a[0] += 1.0;
        a[1] += vi[0];
        a[2] += vi[1];
        a[3] += vi[2];
        a[4] += vi[0] * vi[0];
        a[5] += vi[1] * vi[1];
        a[6] += vi[2] * vi[2];
        a[7] += vi[0] * vi[1];
    }
}

fn to_block(s: &[f64], samples: f64, mass: f64, cells: usize) -> SpeciesBlock {
    let mut b = SpeciesBlock {
        count: vec![0.0; cells],
        ux: vec![0.0; cells],
        uy: vec![0.0; cells],
        txx: vec![0.0; cells],
        tyy: vec![0.0; cells],
        tzz: vec![0.0; cells],
        txy: vec![0.0; cells],
    };
    for c in 0..cells {
        let a = &s[c * NS..(c + 1) * NS];
        let n = a[0].max(1.0);
        let (ux, uy, uz) = (a[1] / n, a[2] / n, a[3] / n);
        b.count[c] = a[0] / samples;
        b.ux[c] = ux;
        b.uy[c] = uy;
        b.txx[c] = mass * (a[4] / n - ux * ux);
        b.tyy[c] = mass * (a[5] / n - uy * uy);
        b.tzz[c] = mass * (a[6] / n - uz * uz);
        b.txy[c] = mass * (a[7] / n - ux * uy);
    }
    b
}

#[test]
#[ignore = "replicas of the Case II table slab: ~5 CPU-min each"]
fn case_ii_heavy_replicas() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let path = std::env::var("CASE2_CONFIG")
        .unwrap_or_else(|_| format!("{root}/configs/case2_heavy_replica.toml"));
    let seeds: Vec<u64> = std::env::var("CASE2_SEEDS")
        .unwrap_or_else(|_| "101,102,103,104".into())
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let out = std::env::var("CASE2_OUT").ok();
    let cfg = load_config(&path);
    let u = cfg
        .drive
        .initial_wall_speed
        .expect("drive.initial_wall_speed: the fixed wall speed");
    let ns = cfg.impurities.len();
    let mut masses = vec![1.0];
    masses.extend(cfg.impurities.iter().map(|s| s.mu));
    let mut names = vec!["gas".to_string()];
    names.extend(
        cfg.impurities
            .iter()
            .enumerate()
            .map(|(k, s)| s.name.clone().unwrap_or(format!("{k}"))),
    );
    let mut lam: Vec<Vec<Estimate>> = vec![Vec::new(); ns];
    let mut chi: Vec<Vec<Estimate>> = vec![Vec::new(); ns];
    for &seed in &seeds {
        let t0 = std::time::Instant::now();
        let mut e = Engine::<3>::new(&cfg, seed).unwrap();
        e.hold_wall_speed(u);
        let st = e.equilibrate();
        e.start_sampling();
        let mut series: ProfileSeries = e.empty_series();
        let (h, cells) = (series.h, series.y.len());
        let mut mom = Moments {
            seed,
            wall_speed: u,
            y: series.y.clone(),
            h,
            masses: masses.clone(),
            names: names.clone(),
            blocks: Vec::new(),
        };
        let spb = e.steps_per_block();
        for _ in 0..cfg.sampling.blocks {
            let mut sums = vec![vec![0.0; cells * NS]; ns + 1];
            let mut samples = 0.0;
            let mut done = 0;
            while done < spb {
                let k = MOMENT_EVERY.min(spb - done);
                e.advance(k);
                done += k;
                let (y, v) = e.gas();
                accumulate(&y, &v, h, cells, &mut sums[0]);
                for s in 0..ns {
                    let (y, v) = e.impurity(s).unwrap();
                    accumulate(&y, &v, h, cells, &mut sums[s + 1]);
                }
                samples += 1.0;
            }
            series.blocks.push(e.take_block());
            mom.blocks.push(
                sums.iter()
                    .zip(&masses)
                    .map(|(s, &m)| to_block(s, samples, m, cells))
                    .collect(),
            );
        }
        let window = BulkWindow::resolve(
            &series,
            BulkWindowSpec::default(),
            granseg_core::Dimension::Three,
        )
        .unwrap();
        print!(
            "seed {seed}: U = {u}, transient {:.0} mft, {:.0} s;",
            st.time_mft,
            t0.elapsed().as_secs_f64()
        );
        for k in 0..ns {
            let l = thermal_diffusion_factor(&series, &window, k, 1)
                .unwrap()
                .lambda;
            let c = temperature_ratio(&series, &window, k).unwrap().chi;
            print!(
                "  {}: Lambda {:.4} +- {:.4}, chi {:.4} +- {:.4}",
                names[k + 1],
                l.value,
                l.error,
                c.value,
                c.error
            );
            lam[k].push(l);
            chi[k].push(c);
        }
        println!();
        if let Some(dir) = &out {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(
                format!("{dir}/series_{seed}.json"),
                serde_json::to_string(&series).unwrap(),
            )
            .unwrap();
            std::fs::write(
                format!("{dir}/moments_{seed}.json"),
                serde_json::to_string(&mom).unwrap(),
            )
            .unwrap();
        }
    }
    if seeds.len() >= 2 {
        println!("species | Lambda replica mean +- s_R | block e_B | s_R/e_B | chi2/(R-1) | chi");
        for k in 0..ns {
            let l = combine(&lam[k]).unwrap();
            let c = combine(&chi[k]).unwrap();
            println!(
                "{} | {:.4} +- {:.4} | {:.4} | {:.2} | {:.2} | {:.4} +- {:.4} (e_B {:.4})",
                names[k + 1],
                l.mean.value,
                l.mean.error,
                l.block_error,
                l.ratio,
                l.chi2 / (l.replicas as f64 - 1.0),
                c.mean.value,
                c.mean.error,
                c.block_error
            );
        }
    }
}

/// Grad's simple-shear state of each impurity of the table (`P0_ij/(n0 T0)`,
/// `granseg_theory::shear::impurity`), at `chi_II` and at a given `chi`
/// (the DSMC value, `CASE2_CHI` = comma-separated list in config order).
#[test]
#[ignore = "prints Grad's impurity pressure tensors for the note"]
fn grad_impurity_pressure_tensors() {
    use granseg_core::Mechanics;
    use granseg_theory::shear::impurity::ImpurityShearState;
    let chis: Vec<f64> = std::env::var("CASE2_CHI")
        .unwrap_or_default()
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    println!("gas: a*, P*_xx, P*_yy, P*_xy (Grad)");
    for (k, mu) in [0.25, 0.5, 2.0, 4.0].into_iter().enumerate() {
        let m = Mechanics::new(3, 0.9, 0.9, mu, 1.0).unwrap();
        let s = ImpurityShearState::new(&m).unwrap();
        if k == 0 {
            println!(
                "gas: a* {:.4}, P*_xx {:.4}, P*_yy {:.4}, P*_xy {:.4}",
                s.gas.shear_rate, s.gas.p_xx, s.gas.p_yy, s.gas.p_xy
            );
        }
        println!(
            "mu {mu}: chi_II {:.4}, P0*_xx {:.4}, P0*_yy {:.4}, P0*_zz {:.4}, P0*_xy {:.4}",
            s.chi,
            s.p0_xx,
            s.p0_yy,
            s.p0_zz.unwrap(),
            s.p0_xy
        );
        if let Some(&c) = chis.get(k) {
            let t = ImpurityShearState::at(&m, c).unwrap();
            println!(
                "   at chi {c}: P0*_xx {:.4}, P0*_yy {:.4}, P0*_xy {:.4}, energy residual {:.2e}",
                t.p0_xx,
                t.p0_yy,
                t.p0_xy,
                t.energy_residual()
            );
        }
    }
}
