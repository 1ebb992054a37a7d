//! Convergence of the arbitrary-order Sonine solution (`diffusion::sonine_order`) in `N`:
//! elastic Lorentz limit (exact `Lambda = -1/2`), elastic gas conductivity (Chapman-Cowling),
//! and the paper's point (d = 3, alpha = alpha0 = 0.9, omega = 1) with `chi_I` and `chi_II`.
//! The long tables are `#[ignore]`d: `cargo test -p granseg-theory --release --test
//! sonine_order_convergence -- --ignored --nocapture`.
use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::sonine_order as so;
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::impurity::temperature_ratio_white_noise;
use granseg_theory::shear::impurity::temperature_ratio as chi_ii;
use std::time::Instant;

const FS: CumulantCorrection = CumulantCorrection::FirstSonine;

#[test]
fn elastic_lorentz_limit_lowest_order_and_monotone_approach_to_minus_one_half() {
    // N = 1: Chapman-Cowling's first approximation, -5/13 (d = 3), -4/11 (d = 2); the exact
    // Lorentz value is -1/2 (tracer_diffusion.md section 7). The Galerkin sequence approaches
    // it from above, monotonically.
    for (d, first) in [(3u32, -5.0 / 13.0), (2, -4.0 / 11.0)] {
        let m = Mechanics::new(d, 1.0, 1.0, 1e-6, 1.0).unwrap();
        let seq = so::thermal_diffusion_factor_sequence(&m, 1.0, FS, 5).unwrap();
        assert!((seq[0] - first).abs() < 1e-6, "d={d}: {seq:?}");
        for w in seq.windows(2) {
            assert!(w[1] < w[0] && w[1] > -0.5, "d={d}: {seq:?}");
        }
    }
}

#[test]
fn elastic_gas_has_no_density_gradient_heat_flux_and_increasing_conductivity() {
    for d in [Dimension::Two, Dimension::Three] {
        let g = so::gas_heat_flux_sequence(d, 1.0, FS, 5).unwrap();
        for w in g.windows(2) {
            assert!(w[1].lambda >= w[0].lambda - 1e-13, "{d:?}");
        }
        for h in &g {
            assert!(h.mu.abs() < 1e-12, "{d:?} N={}: mu* = {}", h.order, h.mu);
        }
    }
}

#[test]
#[ignore]
fn table_elastic_lorentz_limit() {
    for d in [3u32, 2] {
        for mu in [1e-6, 1e-8] {
            let m = Mechanics::new(d, 1.0, 1.0, mu, 1.0).unwrap();
            let seq = so::thermal_diffusion_factor_sequence(&m, 1.0, FS, so::MAX_ORDER).unwrap();
            println!("elastic Lorentz limit d = {d}, mu = {mu:e} (exact -1/2):");
            for (k, l) in seq.iter().enumerate() {
                println!(
                    "  N = {:2}  Lambda = {l:.10}  Lambda + 1/2 = {:.3e}",
                    k + 1,
                    l + 0.5
                );
            }
        }
    }
}

#[test]
#[ignore]
fn table_elastic_gas_conductivity() {
    for d in [Dimension::Three, Dimension::Two] {
        let g = so::gas_heat_flux_sequence(d, 1.0, CumulantCorrection::Maxwellian, so::MAX_ORDER)
            .unwrap();
        println!("elastic gas lambda*(N), d = {}:", d.get());
        for h in &g {
            println!("  N = {:2}  lambda* = {:.10}", h.order, h.lambda);
        }
    }
    for alpha in [0.9, 0.5] {
        for d in [Dimension::Three, Dimension::Two] {
            let g = so::gas_heat_flux_sequence(d, alpha, FS, 8).unwrap();
            let s: Vec<String> = g.iter().map(|h| format!("{:.6}", h.lambda)).collect();
            let t: Vec<String> = g.iter().map(|h| format!("{:.6}", h.mu)).collect();
            println!("alpha = {alpha} d = {}: lambda* {}", d.get(), s.join(" "));
            println!("alpha = {alpha} d = {}: mu*     {}", d.get(), t.join(" "));
        }
    }
}

#[test]
#[ignore]
fn table_paper_point() {
    let nmax = 10;
    for (name, case) in [("chi_I", 0), ("chi_II", 1)] {
        println!("d = 3, alpha = alpha0 = 0.9, omega = 1, {name}; Lambda(N), N = 1..{nmax}:");
        for mu in [0.125, 0.25, 0.5, 2.0, 4.0, 8.0] {
            let m = Mechanics::new(3, 0.9, 0.9, mu, 1.0).unwrap();
            let chi = if case == 0 {
                temperature_ratio_white_noise(&m, FS).unwrap()
            } else {
                chi_ii(&m).unwrap()
            };
            let seq = so::thermal_diffusion_factor_sequence(&m, chi, FS, nmax).unwrap();
            let s: Vec<String> = seq.iter().map(|l| format!("{l:+.6}")).collect();
            println!("  mu = {mu:5}  chi = {chi:.6}  {}", s.join(" "));
        }
    }
}

#[test]
#[ignore]
fn timing_per_point() {
    for d in [3u32, 2] {
        for n in [1, 2, 4, 6, 8, 10] {
            let m = Mechanics::new(d, 0.9, 0.9, 0.5, 1.0).unwrap();
            let chi = temperature_ratio_white_noise(&m, FS).unwrap();
            let reps = if n <= 4 { 20 } else { 3 };
            let t = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(
                    so::thermal_diffusion_factor_sequence(&m, chi, FS, n).unwrap(),
                );
            }
            let dt = t.elapsed().as_secs_f64() / reps as f64;
            println!(
                "d = {d}, N = {n:2}: {:.2} ms per point (whole sequence 1..N)",
                dt * 1e3
            );
        }
    }
}
