//! Checks of the NS transport coefficients of the dilute gas (`gas::transport`):
//! exact elastic limit, the heat-flux source moments `M[A]`, `M[B]` from an independent
//! finite-difference / quadrature evaluation of `-(d_t^(1) + V.grad) f^(0)`, and sanity over the
//! physical range. The collision frequencies are checked in `gas_collision_integrals.rs`.

use granseg_core::Dimension;
use granseg_core::numerics::integrate;
use granseg_theory::gas::cooling::{ReferenceState, a2};
use granseg_theory::gas::transport::{
    CumulantCorrection, diffusive_heat_conductivity, ns_transport, shear_viscosity,
    thermal_conductivity,
};
use std::f64::consts::PI;

const DIMS: [Dimension; 2] = [Dimension::Two, Dimension::Three];
const STATES: [ReferenceState; 2] = [ReferenceState::WhiteNoise, ReferenceState::Hcs];
const APPROX: [CumulantCorrection; 2] = [
    CumulantCorrection::Maxwellian,
    CumulantCorrection::FirstSonine,
];

#[test]
fn elastic_limit_gives_chapman_enskog_values() {
    for d in DIMS {
        for s in STATES {
            for a in APPROX {
                assert_eq!(shear_viscosity(d, 1.0, s, a).unwrap(), 1.0);
                let l = thermal_conductivity(d, 1.0, s, a).unwrap();
                assert!(
                    (l - 1.0).abs() <= 2.0 * f64::EPSILON,
                    "{d} {s:?} {a:?}: {l}"
                );
                assert_eq!(diffusive_heat_conductivity(d, 1.0, s, a).unwrap(), 0.0);
            }
        }
    }
}

/// `f0(V; n, T)` of the first Sonine reference state, `m = 1`, as a function of `|V|`.
fn f0(d: Dimension, a2: f64, n: f64, t: f64, v: f64) -> f64 {
    let x = d.f();
    let c2 = v * v / (2.0 * t);
    let s2 = 0.5 * c2 * c2 - 0.5 * (x + 2.0) * c2 + x * (x + 2.0) / 8.0;
    n * (2.0 * PI * t).powf(-x / 2.0) * (-c2).exp() * (1.0 + a2 * s2)
}

/// `M[A]` and `M[B]` by radial quadrature, with `T d f0/dT` and `d f0/d|V|` from central finite
/// differences (nothing of the closed forms used): `A = V (T d_T f0) + (T/m) d_V f0`,
/// `B = V f0 + (T/m) d_V f0`, `M[X] = (1/d) int (V^2/2) V.X dV`.
fn source_moments(d: Dimension, a2: f64) -> (f64, f64) {
    let x = d.f();
    let (n, t) = (1.0, 1.0);
    let h = 1e-5;
    let sd = d.solid_angle();
    let ma = integrate(
        |v| {
            let tdt = t * (f0(d, a2, n, t * (1.0 + h), v) - f0(d, a2, n, t * (1.0 - h), v))
                / (2.0 * h * t);
            let dv = (f0(d, a2, n, t, v + h) - f0(d, a2, n, t, v - h)) / (2.0 * h);
            // V.A = V^2 (T d_T f0) + T V d_|V| f0
            let va = v * v * tdt + t * v * dv;
            sd * v.powf(x - 1.0) * 0.5 * v * v * va / x
        },
        0.0,
        16.0,
        200,
    );
    let mb = integrate(
        |v| {
            let dv = (f0(d, a2, n, t, v + h) - f0(d, a2, n, t, v - h)) / (2.0 * h);
            let vb = v * v * f0(d, a2, n, t, v) + t * v * dv;
            sd * v.powf(x - 1.0) * 0.5 * v * v * vb / x
        },
        0.0,
        16.0,
        200,
    );
    (ma, mb)
}

#[test]
fn heat_flux_sources_match_independent_quadrature() {
    // M[A] = (d+2) n T^2/(2m) (1 + 2 a2), M[B] = (d+2) n T^2/(2m) a2 (n = T = m = 1)
    for d in DIMS {
        for a2v in [0.0, 0.05, -0.03, 0.2] {
            let (ma, mb) = source_moments(d, a2v);
            let k = (d.f() + 2.0) / 2.0;
            assert!(
                (ma - k * (1.0 + 2.0 * a2v)).abs() < 1e-8,
                "{d} {a2v}: M[A] = {ma}"
            );
            assert!((mb - k * a2v).abs() < 1e-8, "{d} {a2v}: M[B] = {mb}");
        }
    }
}

#[test]
fn physical_range_is_finite_and_positive() {
    for d in DIMS {
        for i in 0..=80 {
            let alpha = 0.2 + 0.8 * i as f64 / 80.0;
            for a in APPROX {
                let t = ns_transport(d, alpha, ReferenceState::WhiteNoise, a).unwrap();
                assert!(t.eta.is_finite() && t.eta > 0.0);
                assert!(t.lambda.is_finite() && t.lambda > 0.0);
                assert!(t.mu.is_finite());
                // heated-gas mu* has the sign of a2
                assert!(t.mu * t.a2 >= 0.0);
                let h = ns_transport(d, alpha, ReferenceState::Hcs, a).unwrap();
                assert!(h.eta.is_finite() && h.lambda.is_finite() && h.mu.is_finite());
                // the HCS coefficients exceed the heated ones (cooling enhances transport)
                assert!(h.eta >= t.eta && h.lambda >= t.lambda, "{d} {alpha} {a:?}");
            }
        }
    }
}

#[test]
fn case_one_lambda_decreases_with_inelasticity() {
    // the NS line of Fig. 5: monotonically decreasing for decreasing alpha (alpha in [0.5, 1])
    for d in DIMS {
        for a in APPROX {
            let mut prev = f64::INFINITY;
            for i in 0..=50 {
                let alpha = 1.0 - 0.5 * i as f64 / 50.0;
                let l = thermal_conductivity(d, alpha, ReferenceState::WhiteNoise, a).unwrap();
                assert!(l < prev, "{d} {a:?} alpha = {alpha}: {l} >= {prev}");
                prev = l;
            }
        }
    }
}

/// The table of the report (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn print_table() {
    for d in DIMS {
        println!("d = {d}");
        println!(
            "alpha  a2_WN     eta*(M)  eta*(a2) lambda*(M) lambda*(a2) mu*(a2)   | HCS: eta*(a2) lambda*(a2) mu*(a2)"
        );
        for alpha in [0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
            let m = ns_transport(d, alpha, ReferenceState::WhiteNoise, APPROX[0]).unwrap();
            let s = ns_transport(d, alpha, ReferenceState::WhiteNoise, APPROX[1]).unwrap();
            let h = ns_transport(d, alpha, ReferenceState::Hcs, APPROX[1]).unwrap();
            println!(
                "{alpha:.1}   {:+.5}  {:.5}  {:.5}  {:.5}    {:.5}     {:+.5}  | {:.5} {:.5} {:+.5}",
                a2(d, alpha, ReferenceState::WhiteNoise),
                m.eta,
                s.eta,
                m.lambda,
                s.lambda,
                s.mu,
                h.eta,
                h.lambda,
                h.mu
            );
        }
    }
}
