//! Exact limits of the Enskog-Lorentz tracer theory (`granseg_theory::diffusion::enskog`):
//!
//! * mechanically identical impurity (`mu = omega = 1`, `alpha0 = alpha`): `chi_I = 1` and
//!   `Lambda = 0` to round-off at every Sonine level, every `phi`, `d = 2, 3`, with and without
//!   cumulants;
//! * `phi -> 0`: `chi_I`, `Lambda` and the diffusion coefficients equal those of the dilute
//!   Boltzmann-Lorentz theory of `granseg_theory::diffusion` / `granseg_theory::impurity`
//!   (written independently by another helper) to round-off;
//! * the gas's own first-Sonine heat-flux distribution, solved from this module's nonlocal
//!   elements and sources, equals the kinetic `lambda_k*`, `mu_k*` of
//!   `granseg_theory::gas::enskog_transport` (an independent derivation checked by cubature);
//! * the dense cooling rate is `(g0/p*)` times the dilute one and `chi_I(phi)` satisfies
//!   `chi zeta0 = mu zeta` with both Enskog rates;
//! * elastic limits and bad input.

use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::enskog::{
    DenseGas, EnskogSonine, MarginalSearch, TemperatureRatio, diffusion_coefficients,
    diffusion_coefficients_with_ratio, gas_kinetic_heat_coefficients, impurity_cooling_rate,
    marginal_mass_ratio, temperature_ratio_white_noise, temperature_ratio_white_noise_state,
};
use granseg_theory::diffusion::{SonineApproximation, TracerOptions, tracer_diffusion};
use granseg_theory::gas::cooling::a2_white_noise;
use granseg_theory::gas::enskog::cooling_rate as enskog_gas_cooling_rate;
use granseg_theory::gas::enskog_transport::ns_transport;
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::impurity;

const CUM: [CumulantCorrection; 2] = [
    CumulantCorrection::Maxwellian,
    CumulantCorrection::FirstSonine,
];
const DIMS: [u32; 2] = [2, 3];

fn mech(d: u32, a: f64, a0: f64, mu: f64, om: f64) -> Mechanics {
    Mechanics::new(d, a, a0, mu, om).unwrap()
}

#[test]
fn identical_impurity_has_chi_one_and_lambda_zero_exactly() {
    for d in DIMS {
        for alpha in [0.5, 0.8, 0.95, 1.0] {
            let m = mech(d, alpha, alpha, 1.0, 1.0);
            for phi in [1e-3, 0.1, 0.3, 0.45] {
                for c in CUM {
                    let r = temperature_ratio_white_noise_state(&m, phi, c).unwrap();
                    assert!(
                        (r.chi - 1.0).abs() < 1e-13,
                        "d={d} a={alpha} phi={phi}: chi={}",
                        r.chi
                    );
                    assert!(r.dlnchi_dlnphi.abs() < 1e-12, "{}", r.dlnchi_dlnphi);
                    for lv in EnskogSonine::ALL_WITH_VELOCITY_ONLY {
                        let t = diffusion_coefficients(&m, phi, lv, c).unwrap();
                        assert!(
                            t.lambda.abs() < 1e-12,
                            "d={d} alpha={alpha} phi={phi} {lv:?} {c:?}: Lambda = {:e}",
                            t.lambda
                        );
                        // j0 proportional to grad ln(n0/n) only
                        let [jn0, jn, jt] = t.mass_flux;
                        assert!((jn0 + jn).abs() < 1e-12 * jn0.abs(), "{jn0} {jn}");
                        assert!(jt.abs() < 1e-12 * jn0.abs(), "{jt}");
                    }
                }
            }
        }
    }
}

#[test]
fn dilute_limit_equals_boltzmann_lorentz_theory() {
    let phi = 1e-15;
    for d in DIMS {
        for &(a, a0, mu, om) in &[
            (0.8, 0.8, 2.0, 1.5),
            (0.8, 0.8, 0.3, 0.7),
            (0.6, 0.9, 5.0, 2.0),
            (0.9, 0.7, 0.5, 1.0),
        ] {
            let m = mech(d, a, a0, mu, om);
            for c in CUM {
                let chi_b = impurity::temperature_ratio_white_noise(&m, c).unwrap();
                let chi_e = temperature_ratio_white_noise(&m, phi, c).unwrap();
                assert!((chi_b - chi_e).abs() < 1e-14 * chi_b, "{chi_b} {chi_e}");
                for lv in SonineApproximation::ALL {
                    let opt = TracerOptions {
                        sonine: lv,
                        cumulants: c,
                        phi: 0.0,
                    };
                    let b = tracer_diffusion(&m, chi_b, opt).unwrap();
                    let e = diffusion_coefficients(&m, phi, lv, c).unwrap();
                    let lb = b.thermal_diffusion_factor();
                    assert!(
                        (lb - e.lambda).abs() < 1e-14 * (1.0 + lb.abs()),
                        "d={d} {a} {a0} {mu} {om} {lv:?} {c:?}: dilute {lb} enskog {}",
                        e.lambda
                    );
                    for (x, y, w) in [(e.d0, b.d0, "D0"), (e.dp, b.dp, "Dp"), (e.dt, b.dt, "DT")] {
                        assert!(
                            (x - y).abs() < 1e-14 * (b.d0.abs() + y.abs()),
                            "{w}: enskog {x} dilute {y} (d={d} {lv:?} {c:?})"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn gas_heat_flux_distribution_matches_enskog_gas_transport() {
    for d in [Dimension::Two, Dimension::Three] {
        for phi in [0.05, 0.2, 0.4] {
            for alpha in [0.3, 0.6, 0.8, 1.0] {
                for c in CUM {
                    let (lk, mk) = gas_kinetic_heat_coefficients(d, alpha, phi, c).unwrap();
                    let t = ns_transport(d, alpha, phi, c).unwrap();
                    assert!(
                        (lk - t.lambda_k).abs() < 1e-13 * t.lambda_k,
                        "{lk} {}",
                        t.lambda_k
                    );
                    assert!(
                        (mk - t.mu_k).abs() < 1e-13 * (1.0 + t.mu_k.abs()),
                        "{mk} {}",
                        t.mu_k
                    );
                }
            }
        }
    }
}

#[test]
fn temperature_ratio_balances_the_enskog_cooling_rates() {
    for d in DIMS {
        for &(a, a0, mu, om) in &[(0.8, 0.8, 2.0, 1.5), (0.7, 0.9, 0.25, 0.5)] {
            let m = mech(d, a, a0, mu, om);
            for phi in [0.05, 0.2] {
                for c in CUM {
                    let chi = temperature_ratio_white_noise(&m, phi, c).unwrap();
                    let a2 = match c {
                        CumulantCorrection::Maxwellian => 0.0,
                        CumulantCorrection::FirstSonine => a2_white_noise(m.d, a),
                    };
                    let a0c = match c {
                        CumulantCorrection::Maxwellian => 0.0,
                        CumulantCorrection::FirstSonine => {
                            impurity::fourth_cumulant(&m, chi, a2).unwrap()
                        }
                    };
                    let z0 = impurity_cooling_rate(&m, phi, chi, a2, a0c).unwrap();
                    let z = enskog_gas_cooling_rate(m.d, a, phi, a2).unwrap();
                    assert!(
                        (chi * z0 - mu * z).abs() < 1e-12 * mu * z,
                        "{} {}",
                        chi * z0,
                        mu * z
                    );
                    // density derivative against a finite difference of chi_I(phi)
                    let r = temperature_ratio_white_noise_state(&m, phi, c).unwrap();
                    let h = 1e-5;
                    let fd = phi
                        * ((temperature_ratio_white_noise(&m, phi + h, c).unwrap()).ln()
                            - (temperature_ratio_white_noise(&m, phi - h, c).unwrap()).ln())
                        / (2.0 * h);
                    assert!(
                        (fd - r.dlnchi_dlnphi).abs() < 1e-7,
                        "{fd} {}",
                        r.dlnchi_dlnphi
                    );
                }
            }
        }
    }
}

#[test]
fn contact_value_derivative_matches_finite_difference() {
    for d in [Dimension::Two, Dimension::Three] {
        for &(phi, om) in &[(0.05, 0.5), (0.2, 2.0), (0.4, 1.3)] {
            let g0 =
                |p: f64| granseg_theory::gas::contact::impurity_contact_value(d, p, om).unwrap();
            let h = 1e-6;
            let fd = phi * ((g0(phi + h)).ln() - (g0(phi - h)).ln()) / (2.0 * h);
            let an = DenseGas::new(d, 0.8, phi, om).unwrap().dlng0;
            assert!((fd - an).abs() < 1e-8, "{fd} {an}");
        }
    }
}

#[test]
fn elastic_gas_and_impurity_have_chi_one() {
    for d in DIMS {
        for &(mu, om) in &[(0.1, 0.5), (4.0, 2.0)] {
            let m = mech(d, 1.0, 1.0, mu, om);
            for c in CUM {
                let chi = temperature_ratio_white_noise(&m, 0.2, c).unwrap();
                assert!((chi - 1.0).abs() < 1e-12, "{chi}");
            }
        }
    }
}

#[test]
fn bad_volume_fraction_is_an_error_naming_phi_and_range() {
    let m = mech(3, 0.8, 0.8, 2.0, 1.0);
    for bad in [0.0, -0.1, 0.5, 0.7, f64::NAN] {
        let e = diffusion_coefficients(&m, bad, SonineApproximation::Second, CUM[1])
            .unwrap_err()
            .to_string();
        assert!(e.contains("phi") && e.contains("(0, 0.5)"), "{e}");
        let e = temperature_ratio_white_noise(&m, bad, CUM[1])
            .unwrap_err()
            .to_string();
        assert!(e.contains("phi") && e.contains("(0, 0.5)"), "{e}");
    }
    let m2 = mech(2, 0.8, 0.8, 2.0, 1.0);
    let e = diffusion_coefficients(&m2, 0.66, SonineApproximation::Second, CUM[1])
        .unwrap_err()
        .to_string();
    assert!(e.contains("phi") && e.contains("(0, 0.65)"), "{e}");
    let e = marginal_mass_ratio(
        Dimension::Three,
        0.8,
        0.8,
        1.0,
        0.6,
        SonineApproximation::Second,
        CUM[1],
        MarginalSearch::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("phi"), "{e}");
    let e = diffusion_coefficients_with_ratio(
        &m,
        0.1,
        TemperatureRatio {
            chi: -1.0,
            dlnchi_dlnphi: 0.0,
        },
        SonineApproximation::Second,
        CUM[1],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("chi"), "{e}");
}

/// Elastic Lorentz limit (`mu -> 0`, `alpha = alpha0 = 1`, dilute): Chapman and Cowling's first
/// approximation to thermal diffusion gives `Lambda = -5/13` (PHYSICS.md section 7; the exact
/// value is `-1/2`). The two first-Sonine levels coincide here (no cumulants) and give `-5/13`;
/// the second level moves towards `-1/2`.
#[test]
fn elastic_lorentz_limit_is_minus_five_thirteenths() {
    let m = mech(3, 1.0, 1.0, 1e-6, 1.0);
    let c = CumulantCorrection::Maxwellian;
    for lv in [
        SonineApproximation::FirstStandard,
        SonineApproximation::FirstModified,
    ] {
        let l = diffusion_coefficients(&m, 1e-12, lv, c).unwrap().lambda;
        assert!((l + 5.0 / 13.0).abs() < 1e-5, "{lv:?}: {l}");
    }
    let l2 = diffusion_coefficients(&m, 1e-12, SonineApproximation::Second, c)
        .unwrap()
        .lambda;
    assert!(l2 < -5.0 / 13.0 && l2 > -0.5, "{l2}");
}

/// Elastic dense hard spheres, one-polynomial level: the tracer diffusion coefficient is
/// Chapman and Cowling's first approximation divided by the contact value (Enskog),
/// `D0 = 3/(8 n sigma_bar^2 g0) sqrt(T (m + m0)/(2 pi m m0))`; for disks
/// `D0 = 1/(2 n sigma_bar g0) sqrt(T (m + m0)/(2 pi m m0))` (Gass 1971 for `m0 = m`:
/// `(1/(2 n sigma g)) sqrt(T/(pi m))`); in the reduced units of the module `D0* = nu D0 m/T`,
/// `nu = n p*/eta0`.
#[test]
fn elastic_enskog_tracer_diffusion_is_chapman_cowling_over_g0() {
    use granseg_theory::gas::units::eta0;
    for d in [Dimension::Two, Dimension::Three] {
        for &(mu, om) in &[(0.25, 0.5), (1.0, 1.0), (3.0, 1.7)] {
            for phi in [0.01, 0.1, 0.3] {
                let m = mech(d.get(), 1.0, 1.0, mu, om);
                for modified in [false, true] {
                    let t = diffusion_coefficients(
                        &m,
                        phi,
                        EnskogSonine::VelocityOnly { modified },
                        CumulantCorrection::FirstSonine,
                    )
                    .unwrap();
                    let n = phi / d.particle_volume(1.0);
                    let sbar = 0.5 * (1.0 + om);
                    let g0 = t.gas.g0;
                    let pref = match d {
                        Dimension::Three => 3.0 / (8.0 * n * sbar * sbar * g0),
                        Dimension::Two => 1.0 / (2.0 * n * sbar * g0),
                    };
                    let d0 = pref * ((1.0 + mu) / (2.0 * std::f64::consts::PI * mu)).sqrt();
                    let nu = n * t.gas.p_star / eta0(d, 1.0, 1.0, 1.0);
                    assert!(
                        (t.d0 - nu * d0).abs() < 1e-12 * t.d0,
                        "mu={mu} om={om} phi={phi}: {} vs {}",
                        t.d0,
                        nu * d0
                    );
                }
            }
        }
    }
}
