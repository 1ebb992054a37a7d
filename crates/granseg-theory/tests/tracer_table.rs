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
