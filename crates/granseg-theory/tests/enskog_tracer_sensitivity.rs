//! Sensitivity of the Case I Enskog `Lambda` to the inputs a simulation measures
//! (`chi`, the bulk ratio `-d ln n/d ln T`), printed at the Fig. 4 DSMC marginal points
//! (ignored test; a diagnostic table for `docs/derivations/enskog_tracer_audit.md`).

use granseg_core::{Dimension, Impurity, Mechanics};
use granseg_theory::diffusion::enskog::{
    EnskogSonine, TemperatureRatio, diffusion_coefficients_with_ratio,
    temperature_ratio_white_noise_state,
};
use granseg_theory::gas::transport::CumulantCorrection;

const FS: CumulantCorrection = CumulantCorrection::FirstSonine;

#[test]
#[ignore = "diagnostic table"]
fn lambda_sensitivity_table() {
    let d = Dimension::new(3).unwrap();
    for phi in [0.1, 0.05] {
        for (omega, mu) in [
            (0.5, 0.74),
            (0.5, 0.864),
            (2.0, 1.44),
            (2.0, 1.859),
            (1.0, 2.0),
        ] {
            let mech = Mechanics {
                d,
                alpha: 0.8,
                impurity: Impurity {
                    mu,
                    omega,
                    alpha0: 0.8,
                },
            };
            let ratio = temperature_ratio_white_noise_state(&mech, phi, FS).unwrap();
            for lv in EnskogSonine::ALL {
                let t = diffusion_coefficients_with_ratio(&mech, phi, ratio, lv, FS).unwrap();
                let [jn0, jn, jt] = t.mass_flux;
                let r = t.gas.p_star / (t.gas.p_star + t.gas.phi_dp_star);
                // Lambda(r') = (J_T - r'(J_n0 + J_n))/J_n0
                let dl_dr = -(jn0 + jn) / jn0;
                let r_zero = jt / (jn0 + jn);
                let h = 1e-4 * ratio.chi;
                let lam = |c: f64| {
                    let rr = TemperatureRatio {
                        chi: c,
                        dlnchi_dlnphi: ratio.dlnchi_dlnphi,
                    };
                    diffusion_coefficients_with_ratio(&mech, phi, rr, lv, FS)
                        .unwrap()
                        .lambda
                };
                let dl_dlnchi = ratio.chi * (lam(ratio.chi + h) - lam(ratio.chi - h)) / (2.0 * h);
                let lam0 = |l: f64| {
                    let rr = TemperatureRatio {
                        chi: ratio.chi,
                        dlnchi_dlnphi: l,
                    };
                    diffusion_coefficients_with_ratio(&mech, phi, rr, lv, FS)
                        .unwrap()
                        .lambda
                };
                println!(
                    "phi={phi} omega={omega} mu={mu} {lv:?}: chi={:.5} dlnchi/dlnphi={:.5} Lambda={:+.4} \
                     J=({jn0:.4},{jn:.4},{jt:.4}) r={r:.4} dLambda/dr'={dl_dr:+.4} r'(Lambda=0)={r_zero:.4} \
                     dLambda/dln chi={dl_dlnchi:+.4} Lambda(dlnchi=0)={:+.4}",
                    ratio.chi,
                    ratio.dlnchi_dlnphi,
                    t.lambda,
                    lam0(0.0)
                );
            }
        }
    }
}

#[test]
#[ignore = "diagnostic table"]
fn marginal_mu_against_phi_table() {
    use granseg_theory::diffusion::enskog::{MarginalSearch, marginal_mass_ratio};
    let d = Dimension::new(3).unwrap();
    for omega in [0.5, 0.75, 1.25, 1.5, 1.75, 2.0] {
        let mut line = format!("omega={omega}:");
        for phi in [1e-6, 0.05, 0.075, 0.1, 0.125, 0.15, 0.2, 0.25] {
            let m: Vec<String> = EnskogSonine::ALL
                .iter()
                .map(|lv| {
                    marginal_mass_ratio(d, 0.8, 0.8, omega, phi, *lv, FS, MarginalSearch::default())
                        .map(|v| format!("{v:.4}"))
                        .unwrap_or_else(|_| "none".into())
                })
                .collect();
            line += &format!(" phi={phi}: {}", m.join("/"));
        }
        println!("{line}");
    }
}

/// Where `Lambda` comes from: with `j0 = 0` and uniform `p`,
/// `Lambda = [J_T - r (J_n0 + J_n)]/J_n0`; each `J` is split by source (kinetic, non-local,
/// thermal force), so `Lambda = -r + sum_q [J_T,q - r J_n,q]/J_n0`.
#[test]
#[ignore = "diagnostic table"]
fn lambda_by_source_table() {
    use granseg_theory::diffusion::enskog::first_order_solution;
    let d = Dimension::new(3).unwrap();
    for phi in [1e-6, 0.05, 0.1] {
        for (omega, mu) in [(0.5, 0.864), (1.0, 2.0), (2.0, 1.44), (2.0, 1.859)] {
            let mech = Mechanics {
                d,
                alpha: 0.8,
                impurity: Impurity {
                    mu,
                    omega,
                    alpha0: 0.8,
                },
            };
            let ratio = temperature_ratio_white_noise_state(&mech, phi, FS).unwrap();
            let lv = EnskogSonine::ALL[2];
            let s = first_order_solution(&mech, phi, ratio, lv, FS).unwrap();
            let r = s.gas.p_star / (s.gas.p_star + s.gas.phi_dp_star);
            let jn0 = s.mass_flux[0];
            let part = |q: usize| (s.mass_flux_parts[2][q] - r * s.mass_flux_parts[1][q]) / jn0;
            let total = -r + part(0) + part(1) + part(2);
            println!(
                "phi={phi} omega={omega} mu={mu} Second: Lambda={total:+.4} = -r ({:+.4}) + kinetic {:+.4} + non-local {:+.4} + thermal force {:+.4}",
                -r,
                part(0),
                part(1),
                part(2)
            );
        }
    }
}

/// The gas heat-flux coefficients behind the thermal force (kinetic parts live in `f^(1)`), and
/// the effective conductivities at uniform pressure (`grad ln n = -r grad ln T`):
/// `q = -lambda0 (lambda* - r mu*) dT/dy` (total), kinetic part `lambda_k* - r mu_k*`.
#[test]
#[ignore = "diagnostic table"]
fn gas_heat_flux_table() {
    use granseg_theory::gas::enskog_transport::ns_transport;
    let d = Dimension::new(3).unwrap();
    for phi in [1e-6, 0.05, 0.1, 0.15] {
        let t = ns_transport(d, 0.8, phi, FS).unwrap();
        let dg = granseg_theory::diffusion::enskog::DenseGas::new(d, 0.8, phi, 1.0).unwrap();
        let r = dg.p_star / (dg.p_star + dg.phi_dp_star);
        println!(
            "phi={phi}: p*={:.5} r={r:.5} lambda_k*={:.5} mu_k*={:.5} lambda*={:.5} mu*={:.5} \
             kinetic (lambda_k*-r mu_k*)={:.5} total (lambda*-r mu*)={:.5}",
            t.p_star,
            t.lambda_k,
            t.mu_k,
            t.lambda,
            t.mu,
            t.lambda_k - r * t.mu_k,
            t.lambda - r * t.mu
        );
    }
}
