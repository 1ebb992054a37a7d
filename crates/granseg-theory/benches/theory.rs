//! Speed of the theory: temperature ratios, the thermal diffusion factor at second
//! Sonine order and a 200-point marginal curve (issue 2 targets: one Lambda point
//! < 10 us, a 200-point marginal curve < 100 ms).
//!
//! Run with `cargo bench -p granseg-theory`. Parameter points are fixed (no randomness).

use divan::{Bencher, black_box};
use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::{self, SonineApproximation, TracerOptions, enskog};
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::{impurity, shear};

fn main() {
    divan::main();
}

/// The paper's point `d = 3, alpha = alpha0 = 0.9, omega = 1` at mass ratio `mu`.
fn paper_point(mu: f64) -> Mechanics {
    Mechanics::new(3, 0.9, 0.9, mu, 1.0).expect("valid parameters")
}

/// chi_I (white noise, cumulants kept): Maxwellian bracket + Brent, then the corrected root.
#[divan::bench(args = [0.125, 2.0, 8.0])]
fn chi_i(b: Bencher, mu: f64) {
    let m = paper_point(mu);
    b.bench(|| {
        impurity::temperature_ratio_white_noise(black_box(&m), CumulantCorrection::FirstSonine)
            .expect("chi_I")
    });
}

/// chi_II (Grad, impurity in simple shear): bracketing scan + Brent in ln chi.
#[divan::bench(args = [0.125, 2.0, 8.0])]
fn chi_ii(b: Bencher, mu: f64) {
    let m = paper_point(mu);
    b.bench(|| shear::temperature_ratio(black_box(&m)).expect("chi_II"));
}

/// One Lambda point at second Sonine order for a given chi (gas heat flux, impurity
/// Galerkin system and solve; the issue's < 10 us target).
#[divan::bench(args = [0.125, 2.0, 8.0])]
fn lambda_second_given_chi(b: Bencher, mu: f64) {
    let m = paper_point(mu);
    let opts = TracerOptions::new(SonineApproximation::Second);
    b.bench(|| diffusion::thermal_diffusion_factor(black_box(&m), 1.2, opts).expect("Lambda"));
}

/// One Case I point at second Sonine order including the root for chi_I.
#[divan::bench(args = [0.125, 2.0, 8.0])]
fn lambda_second_case_i(b: Bencher, mu: f64) {
    let m = paper_point(mu);
    let opts = TracerOptions::new(SonineApproximation::Second);
    b.bench(|| diffusion::thermal_diffusion_factor_case_i(black_box(&m), opts).expect("Lambda"));
}

/// One Case II point at second Sonine order including the root for chi_II.
#[divan::bench(args = [0.125, 2.0, 8.0])]
fn lambda_second_case_ii(b: Bencher, mu: f64) {
    let m = paper_point(mu);
    let opts = TracerOptions::new(SonineApproximation::Second);
    b.bench(|| {
        let chi = shear::temperature_ratio(black_box(&m)).expect("chi_II");
        diffusion::thermal_diffusion_factor(&m, chi, opts).expect("Lambda")
    });
}

/// 200 values of omega in [1/5, 5], geometric.
fn omegas_200() -> Vec<f64> {
    (0..200)
        .map(|i| (0.2f64.ln() + 25f64.ln() * i as f64 / 199.0).exp())
        .collect()
}

/// The marginal curve of Fig. 4 (dilute): 200 values of omega in [1/5, 5] (geometric),
/// `alpha = alpha0 = 0.8`, Case I chi, second Sonine (the issue's < 100 ms target).
#[divan::bench(sample_count = 10)]
fn marginal_curve_200(b: Bencher) {
    let omegas = omegas_200();
    let opts = TracerOptions::new(SonineApproximation::Second);
    b.bench(|| {
        diffusion::marginal_curve_case_i(Dimension::Three, 0.8, 0.8, black_box(&omegas), opts)
            .expect("marginal curve")
    });
}

/// The same 200-point curve with Grad's chi_II (Case II), second Sonine.
#[divan::bench(sample_count = 5)]
fn marginal_curve_200_case_ii(b: Bencher) {
    let omegas = omegas_200();
    let opts = TracerOptions::new(SonineApproximation::Second);
    let chi = |m: &Mechanics| shear::temperature_ratio(m);
    b.bench(|| {
        diffusion::marginal_curve(Dimension::Three, 0.8, 0.8, black_box(&omegas), opts, &chi)
            .expect("marginal curve")
    });
}

/// The paper's Fig. 4 proper: the Enskog gas at phi = 0.1, 200 omegas, second Sonine,
/// mu scanned on the dilute curve's range and resolution.
#[divan::bench(sample_count = 3)]
fn marginal_curve_200_enskog_phi_0_1(b: Bencher) {
    let omegas = omegas_200();
    let search = enskog::MarginalSearch {
        mu_min: diffusion::MU_MIN,
        mu_max: diffusion::MU_MAX,
        scan_points: diffusion::MU_SCAN_INTERVALS,
    };
    b.bench(|| {
        for &omega in black_box(&omegas) {
            enskog::marginal_mass_ratios(
                Dimension::Three,
                0.8,
                0.8,
                omega,
                0.1,
                SonineApproximation::Second,
                CumulantCorrection::FirstSonine,
                search,
            )
            .expect("marginal mu");
        }
    });
}

/// Grad's Case II thermal conductivity (closed form).
#[divan::bench]
fn lambda_star_grad(b: Bencher) {
    b.bench(|| shear::thermal_conductivity(Dimension::Three, black_box(0.7)));
}
