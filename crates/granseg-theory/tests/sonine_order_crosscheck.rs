//! Arbitrary-order Sonine solver (`diffusion::sonine_order`) against the sympy closed-form
//! levels (`N = 1` = FirstStandard, `N = 2` = Second), exact limits, and the identical-impurity
//! identity at every order.
use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::sonine_order as so;
use granseg_theory::diffusion::{
    SonineApproximation, TracerOptions, gas_heat_flux, tracer_diffusion,
};
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::impurity::{collision_elements, temperature_ratio_white_noise};

const CUMS: [CumulantCorrection; 2] = [
    CumulantCorrection::Maxwellian,
    CumulantCorrection::FirstSonine,
];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

#[test]
fn cubature_elements_equal_closed_forms_up_to_second_sonine() {
    let mut worst = 0.0f64;
    for d in [Dimension::Two, Dimension::Three] {
        for &(x, beta) in &[
            (1.0, 0.95),
            (0.3, 1.2),
            (4.0, 0.4),
            (0.05, 1.9),
            (50.0, 0.07),
        ] {
            let c = collision_elements(d, x, beta);
            let e = so::collision_elements(d, x, beta, 2).unwrap();
            for i in 0..3 {
                // Galerkin rows are used as a whole: compare relative to the row's largest
                // element (at x = 1e-3 rows mix elements of order 1e5 and 1e1)
                let row: Vec<[(f64, f64); 4]> = (0..3)
                    .map(|j| {
                        let q = i * 3 + j;
                        [
                            (e.lorentz[q], c.lorentz[i][j][0]),
                            (e.lorentz_gas_cumulant[q], c.lorentz[i][j][2]),
                            (e.thermal_force[q], c.thermal_force[i][j][0]),
                            (
                                e.thermal_force_impurity_cumulant[q],
                                c.thermal_force[i][j][1],
                            ),
                        ]
                    })
                    .collect();
                for piece in 0..4 {
                    let scale = row.iter().map(|r| r[piece].1.abs()).fold(1.0f64, f64::max);
                    for (j, r) in row.iter().enumerate() {
                        let (a, b) = r[piece];
                        let r = (a - b).abs() / scale;
                        worst = worst.max(r);
                        assert!(
                            r < 1e-11,
                            "d={d:?} x={x} beta={beta} piece {piece} [{i}][{j}]: {a} vs {b}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("largest relative difference of the 180 x 10 elements: {worst:e}");
}

#[test]
fn orders_one_and_two_reproduce_first_standard_and_second() {
    let mut worst = 0.0f64;
    for d in [2u32, 3] {
        for &(alpha, alpha0, mu, omega) in &[
            (0.9, 0.9, 0.125, 1.0),
            (0.9, 0.9, 8.0, 1.0),
            (0.7, 0.5, 2.5, 1.7),
            (0.5, 0.95, 0.3, 0.6),
            (1.0, 1.0, 1e-6, 1.0),
        ] {
            let m = Mechanics::new(d, alpha, alpha0, mu, omega).unwrap();
            for cum in CUMS {
                let chi = temperature_ratio_white_noise(&m, cum).unwrap();
                let seq = so::tracer_diffusion_sequence(&m, chi, cum, 2).unwrap();
                for (k, lev) in [
                    SonineApproximation::FirstStandard,
                    SonineApproximation::Second,
                ]
                .into_iter()
                .enumerate()
                {
                    let o = TracerOptions {
                        sonine: lev,
                        cumulants: cum,
                        phi: 0.0,
                    };
                    let t = tracer_diffusion(&m, chi, o).unwrap();
                    let s = &seq[k];
                    for (a, b) in [
                        (s.d0, t.d0),
                        (s.dp, t.dp),
                        (s.dt, t.dt),
                        (s.thermal_diffusion_factor(), t.thermal_diffusion_factor()),
                    ] {
                        let r = rel(a, b);
                        worst = worst.max(r);
                        assert!(
                            r < 1e-10,
                            "d={d} {alpha} {alpha0} {mu} {omega} {cum:?} {lev:?}: {a} vs {b}"
                        );
                    }
                }
                let g = so::gas_heat_flux_sequence(m.d, alpha, cum, 2).unwrap();
                for (k, lev) in [
                    SonineApproximation::FirstStandard,
                    SonineApproximation::Second,
                ]
                .into_iter()
                .enumerate()
                {
                    let o = TracerOptions {
                        sonine: lev,
                        cumulants: cum,
                        phi: 0.0,
                    };
                    let h = gas_heat_flux(m.d, alpha, o).unwrap();
                    for (a, b) in [(g[k].lambda, h.lambda), (g[k].mu, h.mu)] {
                        let r = rel(a, b);
                        worst = worst.max(r);
                        assert!(r < 1e-10, "gas d={d} alpha={alpha} {lev:?}: {a} vs {b}");
                    }
                }
            }
        }
    }
    eprintln!("largest relative difference N = 1, 2 vs closed-form levels: {worst:e}");
}

#[test]
fn identical_impurity_has_lambda_zero_at_every_order() {
    // exact identity (gas trial space inside the impurity's, tracer_diffusion.md section 5)
    let mut cases: Vec<(u32, f64, CumulantCorrection, usize)> = Vec::new();
    for d in [2u32, 3] {
        for alpha in [0.2, 0.5, 0.8, 1.0] {
            for cum in CUMS {
                cases.push((d, alpha, cum, 4));
            }
        }
    }
    cases.push((3, 0.7, CumulantCorrection::FirstSonine, 6));
    cases.push((2, 0.3, CumulantCorrection::FirstSonine, 8));
    for (d, alpha, cum, n) in cases {
        let m = Mechanics::new(d, alpha, alpha, 1.0, 1.0).unwrap();
        let seq = so::thermal_diffusion_factor_sequence(&m, 1.0, cum, n).unwrap();
        for (k, l) in seq.iter().enumerate() {
            assert!(
                l.abs() < 1e-11,
                "d={d} alpha={alpha} {cum:?} N={}: {l}",
                k + 1
            );
        }
        // and with chi from the Case I condition (= 1 to round-off)
        let chi = temperature_ratio_white_noise(&m, cum).unwrap();
        let l = so::thermal_diffusion_factor_sequence(&m, chi, cum, 3).unwrap();
        assert!(l.iter().all(|l| l.abs() < 1e-11), "{l:?}");
    }
}

#[test]
#[ignore]
fn table_round_off_of_the_high_order_rule() {
    // elements of order 8 with the order-8 rule against the order-10 rule (more nodes)
    for d in [Dimension::Three, Dimension::Two] {
        for &(x, beta) in &[
            (1e6, 2.0),
            (5.535, 1.689),
            (1.0, 0.95),
            (0.413, 0.211),
            (0.05, 1.9),
        ] {
            let r = rule_difference(d, x, beta, 8, 10);
            println!(
                "d = {}, x = {x}, beta = {beta}: order-8 elements, rule 8 vs 10: {r:.2e}",
                d.get()
            );
        }
    }
}

#[test]
fn elastic_gas_conductivity_chapman_cowling_second_approximation() {
    // lambda*(N = 1) = 1, lambda*(N = 2) = 1 + 1/44 (d = 3, hard spheres; Chapman and Cowling)
    let g = so::gas_heat_flux_sequence(Dimension::Three, 1.0, CumulantCorrection::Maxwellian, 2)
        .unwrap();
    assert!((g[0].lambda - 1.0).abs() < 1e-12, "{}", g[0].lambda);
    assert!((g[1].lambda - 45.0 / 44.0).abs() < 1e-12, "{}", g[1].lambda);
    assert!(g[0].mu.abs() < 1e-12 && g[1].mu.abs() < 1e-12);
}

fn pieces(e: &so::SonineCollisionElements) -> [&Vec<f64>; 4] {
    [
        &e.lorentz,
        &e.lorentz_gas_cumulant,
        &e.thermal_force,
        &e.thermal_force_impurity_cumulant,
    ]
}

/// Largest difference between the order-`lo` elements and the same sub-block computed with the
/// (larger) rule of order `hi`, relative to the largest element of the row of the matrix the
/// piece enters (Lorentz pieces: `M`, thermal-force pieces: `TF`; the cumulant pieces are
/// multiplied by `a2`, `a0` and added to the Maxwellian ones).
fn rule_difference(d: Dimension, x: f64, beta: f64, lo: usize, hi: usize) -> f64 {
    let a = so::collision_elements(d, x, beta, lo).unwrap();
    let b = so::collision_elements(d, x, beta, hi).unwrap();
    let (na, nb) = (lo + 1, hi + 1);
    let (pa, pb) = (pieces(&a), pieces(&b));
    let mut worst = 0.0f64;
    for k in 0..4 {
        let base = pb[k - k % 2];
        let cum = pb[k - k % 2 + 1];
        for i in 0..na {
            let scale = (0..na)
                .map(|j| base[i * nb + j].abs().max(cum[i * nb + j].abs()))
                .fold(1e-300f64, f64::max);
            for j in 0..na {
                worst = worst.max((pa[k][i * na + j] - pb[k][i * nb + j]).abs() / scale);
            }
        }
    }
    worst
}

#[test]
fn cubature_is_exact_more_nodes_change_nothing() {
    // The Gauss rule of order N is exact for the polynomial integrands; a larger rule must give
    // the same sub-block up to round-off (which grows for small x = chi/mu, where
    // c0'^2 = |v0'|^2/(2x) is large and the elements of row i scale as x^(-i)).
    for d in [Dimension::Two, Dimension::Three] {
        for &(x, beta) in &[(0.05, 1.9), (0.3, 1.2), (1.0, 0.95), (50.0, 0.07)] {
            let r = rule_difference(d, x, beta, 2, 5);
            eprintln!("d={d:?} x={x} beta={beta}: N=2 rule vs N=5 rule {r:e}");
            assert!(r < 1e-12, "{r}");
        }
    }
}

#[test]
fn marginal_curve_at_orders_one_and_two_equals_the_closed_form_levels() {
    // Same root finder, two independent Lambda models: the cubature solver at N = 1, 2 and
    // the closed forms FirstStandard, Second (chi_I with cumulants in both).
    let chi = |m: &Mechanics| temperature_ratio_white_noise(m, CumulantCorrection::FirstSonine);
    let omegas = [0.5, 1.0, 2.0];
    for (order, level) in [
        (1, SonineApproximation::FirstStandard),
        (2, SonineApproximation::Second),
    ] {
        for d in [Dimension::Three, Dimension::Two] {
            let a = so::marginal_curve(d, 0.8, 0.8, &omegas, order, &chi).unwrap();
            let b = granseg_theory::diffusion::marginal_curve(
                d,
                0.8,
                0.8,
                &omegas,
                TracerOptions::new(level),
                &chi,
            )
            .unwrap();
            for (p, q) in a.iter().zip(&b) {
                assert_eq!(
                    p.mu.len(),
                    q.mu.len(),
                    "N = {order}, {d:?}, omega {}",
                    p.omega
                );
                for (x, y) in p.mu.iter().zip(&q.mu) {
                    assert!(rel(*x, *y) < 1e-8, "N = {order}, {d:?}: {x} vs {y}");
                }
            }
        }
    }
    // an order outside [1, 10] is an error naming the range, not a panic
    let e = so::marginal_curve(Dimension::Three, 0.8, 0.8, &omegas, 11, &chi).unwrap_err();
    assert!(e.to_string().contains("[1, 10]"), "{e}");
}
