//! Tables of the tracer theory (printed; run with `--ignored --nocapture`).
use granseg_core::Mechanics;
use granseg_theory::diffusion::*;
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::impurity::*;

#[test]
#[ignore]
fn print_table_d3_alpha09() {
    println!("mu chi_I(cum) chi_I(max) | Lambda: std mod second | (Maxwellian: std second)");
    for mu in [0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0] {
        let m = Mechanics::new(3, 0.9, 0.9, mu, 1.0).unwrap();
        let chi = temperature_ratio_white_noise(&m, CumulantCorrection::FirstSonine).unwrap();
        let chim = temperature_ratio_white_noise(&m, CumulantCorrection::Maxwellian).unwrap();
        let l: Vec<f64> = SonineApproximation::ALL
            .iter()
            .map(|&s| thermal_diffusion_factor(&m, chi, TracerOptions::new(s)).unwrap())
            .collect();
        let lm: Vec<f64> = [
            SonineApproximation::FirstStandard,
            SonineApproximation::Second,
        ]
        .iter()
        .map(|&s| {
            let o = TracerOptions {
                sonine: s,
                cumulants: CumulantCorrection::Maxwellian,
                phi: 0.0,
            };
            thermal_diffusion_factor(&m, chim, o).unwrap()
        })
        .collect();
        println!(
            "{mu:6} {chi:.6} {chim:.6} | {:+.6} {:+.6} {:+.6} | {:+.6} {:+.6}",
            l[0], l[1], l[2], lm[0], lm[1]
        );
    }
}

#[test]
#[ignore]
fn print_lorentz_limit() {
    for d in [2, 3] {
        for mu in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
            let m = Mechanics::new(d, 1.0, 1.0, mu, 1.0).unwrap();
            let l: Vec<f64> = SonineApproximation::ALL
                .iter()
                .map(|&s| thermal_diffusion_factor(&m, 1.0, TracerOptions::new(s)).unwrap())
                .collect();
            println!("d={d} mu={mu:e}: {:.8} {:.8} {:.8}", l[0], l[1], l[2]);
        }
    }
}

#[test]
#[ignore]
fn print_lorentz_a0() {
    for mu in [1e-2, 1e-4, 1e-6] {
        let m = Mechanics::new(3, 1.0, 1.0, mu, 1.0).unwrap();
        let a0 = fourth_cumulant(&m, 1.0, 0.0).unwrap();
        let z = zeroth_order(&m, 1.0, CumulantCorrection::FirstSonine).unwrap();
        println!("mu={mu:e} a0={a0:e} zeta0={:e}", z.zeta0);
    }
}

#[test]
#[ignore]
fn print_timings() {
    use std::time::Instant;
    let o = TracerOptions::new(SonineApproximation::Second);
    let m = Mechanics::new(3, 0.8, 0.8, 2.0, 1.5).unwrap();
    let n = 20000;
    let t = Instant::now();
    let mut s = 0.0;
    for k in 0..n {
        s += thermal_diffusion_factor(&m, 1.1 + 1e-6 * k as f64, o).unwrap();
    }
    let per = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "Lambda (second Sonine, given chi, gas rebuilt each call): {:.2} us  ({s:.3})",
        per * 1e6
    );
    let gas = gas_heat_flux(m.d, m.alpha, o).unwrap();
    let t = Instant::now();
    for k in 0..n {
        s += tracer_diffusion_with_gas(&gas, &m.impurity, 1.1 + 1e-6 * k as f64)
            .unwrap()
            .thermal_diffusion_factor();
    }
    println!(
        "Lambda (second Sonine, given chi, gas reused): {:.2} us",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    let t = Instant::now();
    for _ in 0..2000 {
        s += thermal_diffusion_factor_case_i(&m, o).unwrap().lambda;
    }
    println!(
        "Lambda Case I (chi_I solved, cumulants): {:.2} us",
        t.elapsed().as_secs_f64() / 2000.0 * 1e6
    );
    println!("checksum {s}");
    let omegas: Vec<f64> = (0..200)
        .map(|i| 0.2 * 25f64.powf(i as f64 / 199.0))
        .collect();
    let t = Instant::now();
    let pts = marginal_curve_case_i(m.d, 0.8, 0.8, &omegas, o).unwrap();
    println!(
        "200-point marginal curve (Case I, second Sonine): {:.1} ms, {} roots",
        t.elapsed().as_secs_f64() * 1e3,
        pts.iter().map(|p| p.mu.len()).sum::<usize>()
    );
}

#[test]
#[ignore]
fn print_case_ii_table() {
    println!("mu chi_II | Lambda(chi_II): std mod second | D0* DT* Dp* (second, chi_I)");
    for mu in [0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0] {
        let m = Mechanics::new(3, 0.9, 0.9, mu, 1.0).unwrap();
        let chi2 = granseg_theory::shear::impurity::temperature_ratio(&m).unwrap();
        let l: Vec<f64> = SonineApproximation::ALL
            .iter()
            .map(|&s| thermal_diffusion_factor(&m, chi2, TracerOptions::new(s)).unwrap())
            .collect();
        let chi = temperature_ratio_white_noise(&m, CumulantCorrection::FirstSonine).unwrap();
        let t = tracer_diffusion(&m, chi, TracerOptions::new(SonineApproximation::Second)).unwrap();
        println!(
            "{mu:6} {chi2:.6} | {:+.6} {:+.6} {:+.6} | {:.5} {:+.5} {:+.5}",
            l[0], l[1], l[2], t.d0, t.dt, t.dp
        );
    }
    for s in SonineApproximation::ALL {
        let pts = marginal_curve_case_i(
            granseg_core::Dimension::Three,
            0.8,
            0.8,
            &[0.5, 0.75, 1.0, 1.5, 2.0, 3.0],
            TracerOptions::new(s),
        )
        .unwrap();
        let v: Vec<String> = pts
            .iter()
            .map(|p| {
                format!(
                    "w={}: {:?}",
                    p.omega,
                    p.mu.iter().map(|m| format!("{m:.4}")).collect::<Vec<_>>()
                )
            })
            .collect();
        println!("marginal alpha=alpha0=0.8 dilute {s:?}: {}", v.join("; "));
    }
}

#[test]
#[ignore]
fn print_isotopic_slope() {
    for d in [2, 3] {
        for s in SonineApproximation::ALL {
            let e = 1e-4;
            let lp = thermal_diffusion_factor(
                &Mechanics::new(d, 1.0, 1.0, 1.0 + e, 1.0).unwrap(),
                1.0,
                TracerOptions::new(s),
            )
            .unwrap();
            let lm = thermal_diffusion_factor(
                &Mechanics::new(d, 1.0, 1.0, 1.0 - e, 1.0).unwrap(),
                1.0,
                TracerOptions::new(s),
            )
            .unwrap();
            // Lambda ~ A (mu-1)/(mu+1) => dLambda/dmu = A/2
            println!(
                "d={d} {s:?}: A = {:.8}  (105/118 = {:.8})",
                (lp - lm) / (2.0 * e) * 2.0,
                105.0 / 118.0
            );
        }
    }
}

/// Dense grid over the physical range: every point solvable; the Case I condition with
/// cumulants has exactly one sign change on [chi_M/4, 4 chi_M] (`chi_M` the Maxwellian root)
/// where the impurity cumulant is small (|a0| < 0.5; far from chi_M, in extreme corners, the
/// linear cumulant theory has spurious roots with a0 of order 5, which the solver never reaches
/// because it brackets next to chi_M).
#[test]
#[ignore]
fn grid_over_physical_range() {
    let mut n = 0;
    let mut worst_a0: f64 = 0.0;
    for d in [2u32, 3] {
        for ia in 0..6 {
            let alpha = 0.2 + 0.16 * ia as f64;
            for ia0 in 0..6 {
                let alpha0 = 0.2 + 0.16 * ia0 as f64;
                for im in 0..15 {
                    let mu = 0.05 * 400f64.powf(im as f64 / 14.0);
                    for io in 0..9 {
                        let omega = 0.2 * 25f64.powf(io as f64 / 8.0);
                        let m = Mechanics::new(d, alpha, alpha0, mu, omega).unwrap();
                        let chim =
                            temperature_ratio_white_noise(&m, CumulantCorrection::Maxwellian)
                                .unwrap();
                        let chi =
                            temperature_ratio_white_noise(&m, CumulantCorrection::FirstSonine)
                                .unwrap();
                        let f = |c: f64| {
                            let z = zeroth_order(&m, c, CumulantCorrection::FirstSonine).unwrap();
                            (c * z.zeta0 - mu * z.zeta, z.a0)
                        };
                        let mut changes = 0;
                        let mut prev = f(chim / 4.0);
                        for k in 1..=200 {
                            let c = chim / 4.0 * 16f64.powf(k as f64 / 200.0);
                            let v = f(c);
                            if v.0.signum() != prev.0.signum()
                                && v.1.abs() < 0.5
                                && prev.1.abs() < 0.5
                            {
                                changes += 1;
                            }
                            prev = v;
                        }
                        assert!(
                            changes == 1 || (alpha == 1.0 && alpha0 == 1.0),
                            "{m:?}: {changes} sign changes"
                        );
                        let z = zeroth_order(&m, chi, CumulantCorrection::FirstSonine).unwrap();
                        worst_a0 = worst_a0.max(z.a0.abs());
                        for s in SonineApproximation::ALL {
                            let t = tracer_diffusion(&m, chi, TracerOptions::new(s)).unwrap();
                            assert!(t.d0 > 0.0 && t.thermal_diffusion_factor().is_finite());
                        }
                        n += 1;
                    }
                }
            }
        }
    }
    println!("{n} points ok; max |a0| = {worst_a0:.4}");
}

#[test]
#[ignore]
fn print_two_roots_case() {
    let m = Mechanics::new(2, 0.2, 0.84, 0.05, 5.0).unwrap();
    let chim = temperature_ratio_white_noise(&m, CumulantCorrection::Maxwellian).unwrap();
    let chi = temperature_ratio_white_noise(&m, CumulantCorrection::FirstSonine).unwrap();
    println!("chi_M = {chim}, chi_cum = {chi}");
    for k in 0..=40 {
        let c = chim / 4.0 * 16f64.powf(k as f64 / 40.0);
        let z = zeroth_order(&m, c, CumulantCorrection::FirstSonine).unwrap();
        println!(
            "chi {c:.5} a0 {:+.4} a2 {:+.4} F {:+.5e} Fmax {:+.5e}",
            z.a0,
            z.a2,
            c * z.zeta0 - m.impurity.mu * z.zeta,
            c * cooling_rate_maxwellian(&m, c).unwrap()
                - m.impurity.mu * granseg_theory::gas::cooling::cooling_rate(m.d, 0.2, 0.0)
        );
    }
}
