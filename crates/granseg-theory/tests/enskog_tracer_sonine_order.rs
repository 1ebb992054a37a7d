//! The arbitrary-order Enskog-Lorentz solution (`diffusion::enskog::sonine_order`, elements by
//! cubature) against the closed-form levels of `diffusion::enskog` (sympy elements): `N = 1` is
//! `FirstStandard` and `N = 2` is `Second`, to round-off; an identical impurity has
//! `Lambda = 0` at every order; bad input is an error naming the parameter.
//! Ignored: the convergence table `N = 1..6` at the Fig. 4 points
//! (`docs/derivations/enskog_dsmc_validation.md`, section 7.7).

use granseg_core::{Dimension, Impurity, Mechanics};
use granseg_theory::diffusion::SonineApproximation;
use granseg_theory::diffusion::enskog::{EnskogSonine, diffusion_coefficients, sonine_order};
use granseg_theory::gas::transport::CumulantCorrection;

const FS: CumulantCorrection = CumulantCorrection::FirstSonine;

fn mech(mu: f64, omega: f64) -> Mechanics {
    Mechanics {
        d: Dimension::Three,
        alpha: 0.8,
        impurity: Impurity {
            mu,
            omega,
            alpha0: 0.8,
        },
    }
}

#[test]
fn orders_one_and_two_equal_the_closed_form_levels() {
    for (mu, omega, phi) in [(1.86, 2.0, 0.1), (0.86, 0.5, 0.1), (2.5, 1.5, 0.25)] {
        let m = mech(mu, omega);
        for (order, lv) in [
            (1, SonineApproximation::FirstStandard),
            (2, SonineApproximation::Second),
        ] {
            let got = sonine_order::diffusion_coefficients(&m, phi, order).unwrap();
            let want = diffusion_coefficients(&m, phi, EnskogSonine::Tracer(lv), FS).unwrap();
            println!(
                "mu={mu} omega={omega} phi={phi} N={order}: Lambda {} vs closed form {}",
                got.lambda, want.lambda
            );
            assert!(
                (got.lambda - want.lambda).abs() < 1e-9,
                "N = {order}: {} vs {}",
                got.lambda,
                want.lambda
            );
            for k in 0..3 {
                let (a, b) = (got.mass_flux[k], want.mass_flux[k]);
                assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "J[{k}] {a} vs {b}");
            }
            for (a, b) in [(got.d0, want.d0), (got.dp, want.dp), (got.dt, want.dt)] {
                assert!((a - b).abs() < 1e-9 * (1.0 + a.abs()), "{a} vs {b}");
            }
        }
    }
}

#[test]
fn identical_impurity_has_zero_lambda_at_every_order() {
    let m = Mechanics {
        d: Dimension::Three,
        alpha: 0.7,
        impurity: Impurity {
            mu: 1.0,
            omega: 1.0,
            alpha0: 0.7,
        },
    };
    for order in 1..=4 {
        let l = sonine_order::thermal_diffusion_factor(&m, 0.2, order).unwrap();
        assert!(l.abs() < 1e-10, "N = {order}: Lambda = {l}");
    }
}

#[test]
fn bad_input_is_an_error_naming_the_parameter() {
    let m = mech(2.0, 1.0);
    let e = sonine_order::thermal_diffusion_factor(&m, 0.1, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Sonine order N") && e.contains("[1, 10]"), "{e}");
    let e = sonine_order::thermal_diffusion_factor(&m, 0.6, 2)
        .unwrap_err()
        .to_string();
    assert!(e.contains("phi"), "{e}");
    let disks = Mechanics {
        d: Dimension::Two,
        ..m
    };
    let e = sonine_order::thermal_diffusion_factor(&disks, 0.1, 2)
        .unwrap_err()
        .to_string();
    assert!(e.contains("d = 2") || e.contains("invalid d"), "{e}");
}

#[test]
#[ignore = "convergence table, N = 1..6 (about a minute)"]
fn sonine_order_convergence_table() {
    for (mu, omega) in [
        (0.74, 0.5),
        (0.864, 0.5),
        (1.44, 2.0),
        (1.859, 2.0),
        (2.0, 1.0),
    ] {
        let m = mech(mu, omega);
        let mut line = format!("phi=0.1 omega={omega} mu={mu}:");
        for order in 1..=6 {
            let lam = sonine_order::thermal_diffusion_factor(&m, 0.1, order).unwrap();
            line += &format!(" N={order}: {lam:+.5}");
        }
        println!("{line}");
    }
}
