//! Exact limits and consistency checks of the tracer theory (PHYSICS.md sections 4 and 7).
use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::*;
use granseg_theory::gas::cooling::ReferenceState;
use granseg_theory::gas::transport::{
    CumulantCorrection, diffusive_heat_conductivity, thermal_conductivity,
};
use granseg_theory::impurity::*;

const CUMS: [CumulantCorrection; 2] = [
    CumulantCorrection::Maxwellian,
    CumulantCorrection::FirstSonine,
];

fn opts(s: SonineApproximation, c: CumulantCorrection) -> TracerOptions {
    TracerOptions {
        sonine: s,
        cumulants: c,
        phi: 0.0,
    }
}

#[test]
fn identical_impurity_has_lambda_zero_at_every_level() {
    for d in [2, 3] {
        for alpha in [0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 0.99, 1.0] {
            let m = Mechanics::new(d, alpha, alpha, 1.0, 1.0).unwrap();
            for c in CUMS {
                for s in SonineApproximation::ALL {
                    // chi given exactly
                    let t = tracer_diffusion(&m, 1.0, opts(s, c)).unwrap();
                    assert!(
                        t.thermal_diffusion_factor().abs() < 1e-12,
                        "d={d} alpha={alpha} {s:?} {c:?}: {t:?}"
                    );
                    // chi from the Case I condition
                    let p = thermal_diffusion_factor_case_i(&m, opts(s, c)).unwrap();
                    assert!(
                        (p.chi - 1.0).abs() < 1e-12 && p.lambda.abs() < 1e-11,
                        "{p:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn first_sonine_gas_heat_flux_matches_gas_transport() {
    for d in [Dimension::Two, Dimension::Three] {
        for alpha in [0.2, 0.5, 0.8, 0.95, 1.0] {
            for c in CUMS {
                let g =
                    gas_heat_flux(d, alpha, opts(SonineApproximation::FirstStandard, c)).unwrap();
                let l = thermal_conductivity(d, alpha, ReferenceState::WhiteNoise, c).unwrap();
                let mu =
                    diffusive_heat_conductivity(d, alpha, ReferenceState::WhiteNoise, c).unwrap();
                assert!(
                    (g.lambda - l).abs() < 1e-12 * l,
                    "d={d} alpha={alpha} {c:?}: {} vs {l}",
                    g.lambda
                );
                assert!(
                    (g.mu - mu).abs() < 1e-12,
                    "d={d} alpha={alpha} {c:?}: mu* {} vs {mu}",
                    g.mu
                );
            }
        }
    }
}

#[test]
fn elastic_gas_conductivity_chapman_cowling() {
    // first approximation: lambda* = 1 (definition of lambda0); second approximation for hard
    // spheres: [lambda]_2 = (1 + 1/44) [lambda]_1 (Chapman and Cowling 1970, section 10.21)
    for d in [Dimension::Two, Dimension::Three] {
        let g = gas_heat_flux(
            d,
            1.0,
            TracerOptions::new(SonineApproximation::FirstStandard),
        )
        .unwrap();
        assert!(
            (g.lambda - 1.0).abs() < 1e-13 && g.mu.abs() < 1e-13,
            "{g:?}"
        );
    }
    let g = gas_heat_flux(
        Dimension::Three,
        1.0,
        TracerOptions::new(SonineApproximation::Second),
    )
    .unwrap();
    assert!(
        (g.lambda - (1.0 + 1.0 / 44.0)).abs() < 1e-12,
        "{}",
        g.lambda
    );
}

#[test]
fn elastic_lorentz_limit() {
    // mu -> 0, alpha = alpha0 = 1: exact Lambda = -1/2 (mean free path independent of speed);
    // the lowest consistent order gives -5/13 in d = 3; the second Sonine order is closer.
    for d in [2, 3] {
        let m = Mechanics::new(d, 1.0, 1.0, 1e-6, 1.0).unwrap();
        let l1 = thermal_diffusion_factor(
            &m,
            1.0,
            TracerOptions::new(SonineApproximation::FirstStandard),
        )
        .unwrap();
        let lm = thermal_diffusion_factor(
            &m,
            1.0,
            TracerOptions::new(SonineApproximation::FirstModified),
        )
        .unwrap();
        let l2 = thermal_diffusion_factor(&m, 1.0, TracerOptions::new(SonineApproximation::Second))
            .unwrap();
        if d == 3 {
            assert!((l1 + 5.0 / 13.0).abs() < 1e-5, "{l1}");
        }
        // elastic: a0 = a2 = 0, so modified = standard; at x = chi/mu = 1e6 the closed forms
        // cancel terms of order x^2, leaving a0 ~ 1e-10 from rounding (hence 1e-8, not 1e-12)
        assert!(
            (l1 - lm).abs() < 1e-8,
            "elastic: modified = standard: {l1} {lm}"
        );
        let m4 = Mechanics::new(d, 1.0, 1.0, 1e-4, 1.0).unwrap();
        let a = thermal_diffusion_factor(
            &m4,
            1.0,
            TracerOptions::new(SonineApproximation::FirstStandard),
        )
        .unwrap();
        let b = thermal_diffusion_factor(
            &m4,
            1.0,
            TracerOptions::new(SonineApproximation::FirstModified),
        )
        .unwrap();
        assert!((a - b).abs() < 1e-13, "{a} {b}");
        assert!(l2 < l1 && l2 > -0.5, "{l1} {l2}");
    }
}

#[test]
fn sign_of_lambda_heavy_and_light() {
    // d = 3, alpha = alpha0 = 0.9, omega = 1: heavy to the cold wall, light to the hot wall
    for s in SonineApproximation::ALL {
        for c in CUMS {
            let heavy = Mechanics::new(3, 0.9, 0.9, 2.0, 1.0).unwrap();
            let light = Mechanics::new(3, 0.9, 0.9, 0.5, 1.0).unwrap();
            assert!(
                thermal_diffusion_factor_case_i(&heavy, opts(s, c))
                    .unwrap()
                    .lambda
                    > 0.0
            );
            assert!(
                thermal_diffusion_factor_case_i(&light, opts(s, c))
                    .unwrap()
                    .lambda
                    < 0.0
            );
        }
    }
}

#[test]
fn elastic_self_diffusion_near_chapman_cowling() {
    // [D]_1 = 3/(8 n sigma^2) sqrt(T/(pi m)) for spheres, i.e. D* = 2d/(d+2); the two-term
    // (and three-term) expansion raises it by about 1-2 percent (Chapman and Cowling 10.3)
    for d in [2u32, 3] {
        let m = Mechanics::new(d, 1.0, 1.0, 1.0, 1.0).unwrap();
        let df = d as f64;
        for s in SonineApproximation::ALL {
            let t = tracer_diffusion(&m, 1.0, TracerOptions::new(s)).unwrap();
            let r = t.d0 / (2.0 * df / (df + 2.0));
            assert!(r > 1.0 && r < 1.03, "d={d} {s:?}: D0*/[D]_1 = {r}");
        }
    }
}

#[test]
fn marginal_curve_passes_through_the_identical_impurity() {
    // alpha0 = alpha: mu = omega = 1 is a root of Lambda = 0
    let pts = marginal_curve_case_i(
        Dimension::Three,
        0.8,
        0.8,
        &[1.0, 0.5, 2.0],
        TracerOptions::new(SonineApproximation::Second),
    )
    .unwrap();
    assert!(
        pts[0].mu.iter().any(|m| (m - 1.0).abs() < 1e-9),
        "{:?}",
        pts[0]
    );
    for p in &pts {
        for &mu in &p.mu {
            let m = Mechanics::new(3, 0.8, 0.8, mu, p.omega).unwrap();
            let l = thermal_diffusion_factor_case_i(
                &m,
                TracerOptions::new(SonineApproximation::Second),
            )
            .unwrap()
            .lambda;
            assert!(l.abs() < 1e-9, "{l}");
        }
    }
}

#[test]
fn bad_input_is_reported() {
    let m = Mechanics::new(3, 0.9, 0.9, 1.0, 1.0).unwrap();
    let e = tracer_diffusion(&m, f64::NAN, TracerOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("chi = NaN"), "{e}");
    let o = TracerOptions {
        phi: 0.1,
        ..TracerOptions::default()
    };
    let e = tracer_diffusion(&m, 1.0, o).unwrap_err().to_string();
    assert!(e.contains("phi = 0.1"), "{e}");
    let e = marginal_curve_case_i(Dimension::Three, 1.5, 0.9, &[1.0], TracerOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("alpha = 1.5"), "{e}");
    let e = marginal_curve_case_i(
        Dimension::Three,
        0.9,
        0.9,
        &[-1.0],
        TracerOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("omega = -1"), "{e}");
    let e = marginal_curve_case_i(Dimension::Three, 0.9, 0.9, &[], TracerOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("omega list"), "{e}");
    let bad = granseg_core::Mechanics {
        d: Dimension::Three,
        alpha: 0.9,
        impurity: granseg_core::Impurity {
            mu: 0.0,
            omega: 1.0,
            alpha0: 0.9,
        },
    };
    let e = temperature_ratio_white_noise(&bad, CumulantCorrection::FirstSonine)
        .unwrap_err()
        .to_string();
    assert!(e.contains("mu = 0"), "{e}");
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn physical_range_is_finite(
            d in 2u32..=3, alpha in 0.2f64..=1.0, alpha0 in 0.2f64..=1.0,
            lmu in (1.0f64/20.0).ln()..=20f64.ln(), lom in (0.2f64).ln()..=5f64.ln(),
        ) {
            let m = Mechanics::new(d, alpha, alpha0, lmu.exp(), lom.exp()).unwrap();
            for c in CUMS {
                let chi = temperature_ratio_white_noise(&m, c).unwrap();
                prop_assert!(chi.is_finite() && chi > 0.0);
                let z = zeroth_order(&m, chi, c).unwrap();
                // the root satisfies the Case I condition
                prop_assert!((chi * z.zeta0 - m.impurity.mu * z.zeta).abs() < 1e-9 * (1.0 + m.impurity.mu * z.zeta));
                prop_assert!(z.a0.abs() < 0.5, "a0 = {}", z.a0);
                for s in SonineApproximation::ALL {
                    let t = tracer_diffusion(&m, chi, opts(s, c)).unwrap();
                    prop_assert!(t.d0 > 0.0 && t.dt.is_finite() && t.dp.is_finite());
                    prop_assert!(t.thermal_diffusion_factor().is_finite());
                }
            }
            let chi = temperature_ratio_hcs(&m).unwrap();
            prop_assert!(chi.is_finite() && chi > 0.0);
        }
    }
}

#[test]
fn elastic_isotopic_thermal_diffusion_chapman_cowling() {
    // Chapman and Cowling's first approximation for rigid elastic spheres of equal size and
    // nearly equal masses: k_T = (105/118) x1 x2 (m1 - m2)/(m1 + m2); in the tracer limit
    // Lambda = k_T/x0, so dLambda/dmu at mu = 1 is (105/118)/2.
    let e = 1e-4;
    let o = TracerOptions::new(SonineApproximation::FirstStandard);
    let lp = thermal_diffusion_factor(&Mechanics::new(3, 1.0, 1.0, 1.0 + e, 1.0).unwrap(), 1.0, o)
        .unwrap();
    let lm = thermal_diffusion_factor(&Mechanics::new(3, 1.0, 1.0, 1.0 - e, 1.0).unwrap(), 1.0, o)
        .unwrap();
    let a = (lp - lm) / e; // = 2 dLambda/dmu
    assert!((a - 105.0 / 118.0).abs() < 1e-7, "{a}");
}
