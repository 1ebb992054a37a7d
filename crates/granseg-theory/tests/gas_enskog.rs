//! Moderately dense (Enskog) gas: contact values, equation of state, cooling rate and `a2`
//! reduce to the dilute values as `phi -> 0` (to round-off); input validation; the mixture
//! contact value reduces to the monocomponent one at `omega = 1`.

use granseg_core::Dimension;
use granseg_theory::gas::contact::{
    compressibility_factor, contact_value, impurity_contact_value, max_volume_fraction,
};
use granseg_theory::gas::cooling::{self, ReferenceState};
use granseg_theory::gas::enskog;

const DIMS: [Dimension; 2] = [Dimension::Two, Dimension::Three];

#[test]
fn dilute_limit_to_round_off() {
    let phi = 1e-14;
    for d in DIMS {
        assert!((contact_value(d, phi).unwrap() - 1.0).abs() < 1e-13);
        for omega in [0.2, 1.0, 5.0] {
            assert!((impurity_contact_value(d, phi, omega).unwrap() - 1.0).abs() < 1e-13);
        }
        for alpha in [0.2, 0.5, 0.8, 0.95, 1.0] {
            assert!((compressibility_factor(d, alpha, phi).unwrap() - 1.0).abs() < 1e-13);
            for state in [ReferenceState::WhiteNoise, ReferenceState::Hcs] {
                let a = cooling::a2(d, alpha, state);
                assert_eq!(enskog::a2(d, alpha, phi, state).unwrap(), a);
                let z = cooling::cooling_rate(d, alpha, a);
                for ze in [
                    enskog::cooling_rate(d, alpha, phi, a).unwrap(),
                    enskog::cooling_rate_dilute_units(d, alpha, phi, a).unwrap(),
                ] {
                    assert!(
                        (ze - z).abs() <= 1e-13 * z.abs(),
                        "{d} {alpha}: {ze} vs {z}"
                    );
                }
            }
        }
    }
}

#[test]
fn a2_is_density_independent_and_zeta_scales_with_g() {
    for d in DIMS {
        for phi in [0.05, 0.1, 0.3, 0.45] {
            let g = contact_value(d, phi).unwrap();
            for alpha in [0.3, 0.8] {
                let s = ReferenceState::WhiteNoise;
                let a = enskog::a2(d, alpha, phi, s).unwrap();
                assert_eq!(a, cooling::a2(d, alpha, s));
                let z0 = enskog::cooling_rate_dilute_units(d, alpha, phi, a).unwrap();
                assert!((z0 - g * cooling::cooling_rate(d, alpha, a)).abs() < 1e-14);
                let p = compressibility_factor(d, alpha, phi).unwrap();
                let z = enskog::cooling_rate(d, alpha, phi, a).unwrap();
                assert!((z * p - z0).abs() < 1e-14);
            }
        }
    }
}

#[test]
fn volume_fraction_outside_range_is_an_error_naming_phi_and_range() {
    for d in DIMS {
        let max = max_volume_fraction(d);
        for bad in [0.0, -0.1, max, 0.9, f64::NAN, f64::INFINITY] {
            for e in [
                contact_value(d, bad).unwrap_err().to_string(),
                compressibility_factor(d, 0.9, bad).unwrap_err().to_string(),
                enskog::cooling_rate(d, 0.9, bad, 0.0)
                    .unwrap_err()
                    .to_string(),
                enskog::a2(d, 0.9, bad, ReferenceState::WhiteNoise)
                    .unwrap_err()
                    .to_string(),
                impurity_contact_value(d, bad, 1.0).unwrap_err().to_string(),
            ] {
                assert!(
                    e.contains("phi") && e.contains(&format!("(0, {max})")),
                    "{d} {bad}: {e}"
                );
            }
        }
    }
    let e = enskog::cooling_rate(Dimension::Three, 1.2, 0.1, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("alpha"), "{e}");
}

#[test]
fn mixture_contact_value_properties() {
    for d in DIMS {
        for phi in [0.01, 0.1, 0.2, 0.4] {
            let g = contact_value(d, phi).unwrap();
            let g0 = impurity_contact_value(d, phi, 1.0).unwrap();
            assert!((g - g0).abs() <= 1e-14 * g);
            // a larger impurity has a larger contact value with the gas
            let small = impurity_contact_value(d, phi, 0.5).unwrap();
            let big = impurity_contact_value(d, phi, 2.0).unwrap();
            assert!(small < g && g < big);
        }
    }
}

#[test]
fn heated_enskog_transport_over_the_physical_range() {
    use granseg_theory::gas::enskog_transport::ns_transport;
    use granseg_theory::gas::transport::CumulantCorrection;
    for d in DIMS {
        let max = max_volume_fraction(d);
        for i in 0..=16 {
            let alpha = 0.2 + 0.8 * i as f64 / 16.0;
            for j in 1..20 {
                let phi = max * j as f64 / 20.0;
                for a in [
                    CumulantCorrection::Maxwellian,
                    CumulantCorrection::FirstSonine,
                ] {
                    let t = ns_transport(d, alpha, phi, a).unwrap();
                    for v in [
                        t.eta,
                        t.lambda,
                        t.mu,
                        t.bulk_viscosity,
                        t.eta_k,
                        t.lambda_k,
                        t.mu_k,
                    ] {
                        assert!(v.is_finite(), "{d} {alpha} {phi} {a:?}: {t:?}");
                    }
                    assert!(
                        t.eta > 0.0 && t.lambda > 0.0 && t.bulk_viscosity > 0.0,
                        "{t:?}"
                    );
                }
            }
        }
    }
}

/// Table for the report (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn print_enskog_table() {
    use granseg_theory::gas::enskog_transport::ns_transport;
    use granseg_theory::gas::transport::CumulantCorrection;
    for d in DIMS {
        for phi in [0.1, 0.2] {
            println!(
                "d = {d}, phi = {phi}: alpha, g, p*, eta*, lambda*, mu* (with a2) | lambda* (a2 = 0)"
            );
            for alpha in [0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
                let t = ns_transport(d, alpha, phi, CumulantCorrection::FirstSonine).unwrap();
                let m = ns_transport(d, alpha, phi, CumulantCorrection::Maxwellian).unwrap();
                println!(
                    "{alpha:.1} {:.5} {:.5} {:.5} {:.5} {:+.5} | {:.5}",
                    t.g, t.p_star, t.eta, t.lambda, t.mu, m.lambda
                );
            }
        }
    }
}
