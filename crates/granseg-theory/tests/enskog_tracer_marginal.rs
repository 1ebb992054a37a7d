//! The marginal segregation curve `Lambda = 0` of the Enskog-Lorentz theory (the paper's Fig. 4:
//! `d = 3`, `alpha = alpha0 = 0.8`, `phi = 0.1`, Case I).
//!
//! Exact check: at `omega = 1` the mechanically identical impurity `mu = 1` has `Lambda = 0`
//! exactly, so the marginal `mu` is 1 at every Sonine level and every `phi`. The ignored test
//! prints the Fig. 4 table (`cargo test -p granseg-theory --release --test enskog_tracer_marginal
//! -- --ignored --nocapture`).

use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::SonineApproximation;
use granseg_theory::diffusion::enskog::{
    EnskogSonine, MarginalSearch, diffusion_coefficients, marginal_curve, marginal_mass_ratio,
    marginal_mass_ratios, temperature_ratio_white_noise,
};
use granseg_theory::gas::transport::CumulantCorrection;

const CUM: CumulantCorrection = CumulantCorrection::FirstSonine;

#[test]
fn equal_size_marginal_mass_is_one() {
    let search = MarginalSearch {
        mu_min: 0.25,
        mu_max: 4.0,
        scan_points: 8,
    };
    for (d, phi) in [(Dimension::Three, 0.1), (Dimension::Two, 0.2)] {
        for lv in EnskogSonine::ALL_WITH_VELOCITY_ONLY {
            let mu = marginal_mass_ratio(d, 0.8, 0.8, 1.0, phi, lv, CUM, search).unwrap();
            assert!((mu - 1.0).abs() < 1e-9, "{d} {lv:?}: {mu}");
        }
    }
}

#[test]
fn marginal_roots_have_lambda_zero_and_bracket_a_sign_change() {
    let search = MarginalSearch {
        mu_min: 0.25,
        mu_max: 8.0,
        scan_points: 10,
    };
    for lv in SonineApproximation::ALL {
        let roots =
            marginal_mass_ratios(Dimension::Three, 0.8, 0.8, 1.5, 0.1, lv, CUM, search).unwrap();
        assert!(!roots.is_empty(), "{lv:?}");
        for mu in roots {
            let m = |mu: f64| Mechanics::new(3, 0.8, 0.8, mu, 1.5).unwrap();
            let lam = |mu: f64| diffusion_coefficients(&m(mu), 0.1, lv, CUM).unwrap().lambda;
            assert!(lam(mu).abs() < 1e-9, "{lv:?} {mu}: {}", lam(mu));
            assert!(lam(mu * 0.98) * lam(mu * 1.02) < 0.0, "{lv:?} {mu}");
        }
    }
}

#[test]
#[ignore = "prints the Fig. 4 table (a few seconds in release)"]
fn fig4_table() {
    let omegas = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0];
    for (d, phi) in [(Dimension::Three, 0.1), (Dimension::Two, 0.1)] {
        let t0 = std::time::Instant::now();
        let curve = marginal_curve(
            d,
            0.8,
            0.8,
            phi,
            &omegas,
            &EnskogSonine::ALL_WITH_VELOCITY_ONLY,
            CUM,
            MarginalSearch::default(),
        )
        .unwrap();
        println!(
            "Fig. 4: d = {d}, alpha = alpha0 = 0.8, phi = {phi}, Case I (chi_I(phi)), cumulants kept"
        );
        println!("omega | V-only std | V-only mod | FirstStandard | FirstModified | Second");
        for p in &curve {
            let f = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v:.6}"));
            let cols: Vec<String> = p.mu.iter().map(|(_, m)| f(*m)).collect();
            println!("{:5} | {}", p.omega, cols.join(" | "));
        }
        for &om in &[0.5, 2.0] {
            let all = marginal_mass_ratios(
                d,
                0.8,
                0.8,
                om,
                phi,
                SonineApproximation::Second,
                CUM,
                MarginalSearch::default(),
            )
            .unwrap();
            println!("all roots (Second) at omega = {om}: {all:?}");
        }
        println!("time {:?}", t0.elapsed());
    }
    for phi in [1e-6, 0.05, 0.1, 0.2, 0.3] {
        for &(mu, om) in &[(0.5, 0.5), (2.0, 1.5), (4.0, 2.0), (1.0, 1.0)] {
            let m = Mechanics::new(3, 0.8, 0.8, mu, om).unwrap();
            let c = temperature_ratio_white_noise(&m, phi, CUM).unwrap();
            let lams: Vec<f64> = EnskogSonine::ALL_WITH_VELOCITY_ONLY
                .iter()
                .map(|&lv| diffusion_coefficients(&m, phi, lv, CUM).unwrap().lambda)
                .collect();
            println!("phi={phi} mu={mu} omega={om}: chi_I={c:.6} Lambda={lams:.5?}");
        }
    }
}
