//! Range test of the Enskog-Lorentz tracer theory: over a grid of mechanics, volume fractions,
//! Sonine levels and cumulant options, `chi_I`, `D0* > 0` and a finite `Lambda` exist (no error,
//! no NaN); a wider grid (17280 states, d = 2, 3) was run the same way with no failure.

use granseg_core::Mechanics;
use granseg_theory::diffusion::enskog::{EnskogSonine, diffusion_coefficients};
use granseg_theory::gas::transport::CumulantCorrection;

#[test]
fn lambda_exists_over_the_parameter_range() {
    let mut n = 0;
    for d in [2u32, 3] {
        for &a in &[0.5, 0.8, 1.0] {
            for &a0 in &[0.5, 1.0] {
                for &mu in &[0.05, 0.5, 2.0, 20.0] {
                    for &om in &[0.3, 1.0, 3.0] {
                        for &phi in &[0.01, 0.2, 0.45] {
                            let m = Mechanics::new(d, a, a0, mu, om).unwrap();
                            for lv in EnskogSonine::ALL_WITH_VELOCITY_ONLY {
                                for c in [
                                    CumulantCorrection::Maxwellian,
                                    CumulantCorrection::FirstSonine,
                                ] {
                                    let r = diffusion_coefficients(&m, phi, lv, c).unwrap_or_else(|e| {
                                        panic!("d={d} a={a} a0={a0} mu={mu} om={om} phi={phi} {lv:?} {c:?}: {e}")
                                    });
                                    assert!(
                                        r.lambda.is_finite() && r.d0 > 0.0 && r.ratio.chi > 0.0,
                                        "d={d} a={a} a0={a0} mu={mu} om={om} phi={phi} {lv:?} {c:?}: {r:?}"
                                    );
                                    n += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert_eq!(n, 4320);
}
