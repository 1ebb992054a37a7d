//! Independent check of the whole first-order Enskog-Lorentz problem of
//! `granseg_theory::diffusion::enskog` (`first_order_solution`): the residual of the kinetic
//! equation itself, evaluated WITHOUT the gradient expansion, is projected on
//! `psi_i = V0_y P_i(c0^2)` for the solution `f0^(1)` the code found, gradient by gradient
//! (`grad ln n0`, `grad ln n`, `grad ln T`), piece by piece.
//!
//! * Kinetic source: the zeroth-order fields are given small exponential profiles along `y`
//!   (`n0(y)`, `n(y)`, `T(y)`, `phi(y) = phi n(y)/n`), with `chi(phi(y))` re-solved from the
//!   Case I balance (`temperature_ratio_white_noise`) at each position and `a0(chi(y))`
//!   (`impurity::fourth_cumulant`) - the gas cumulant `a2` of the white-noise heated Enskog gas does
//!   not depend on `phi`. `-int psi_i v_y d_y f0^(0)` is a central difference in `y` of the velocity
//!   moment (radial Gauss-Legendre quadrature of the position-dependent distribution), and the
//!   acceleration term `-(d_y p/rho) int psi_i d_{v_y} f0^(0)` uses a central difference of the
//!   Enskog pressure `p(y) = n T p*(phi(y))` (gas helper).
//! * Noise: `(xi^2/2) int psi_i Lap f0^(1)` by quadrature, `xi^2 = zeta` from an independent
//!   Monte Carlo of the gas-gas energy loss (Enskog `g`, `a2`).
//! * Collisions: Monte Carlo of the non-local Enskog-Lorentz moment
//!   `sigma_bar^(d-1) int Theta(s.g)(s.g) g0(phi(sigma_bar s_y/2)) f0(0, v1) f(sigma_bar s_y, v2) [psi(v1') - psi(v1)]`
//!   with the full position-dependent partner distribution (density, temperature and cumulant
//!   form at the partner's position), the impurity's `f0^(0) + f0^(1)` and the gas's
//!   `f^(0) + f^(1)` (the code's heat-flux modes), the contact value at the midpoint, the
//!   post-collision velocity from `granseg_core::collision::collide_test_particle`; symmetric
//!   difference in the gradient amplitude with common random numbers. Cumulant products are
//!   linearised as in the theory (`(1 + a0 S2)(1 + a2 S2) -> 1 + a0 S2 + a2 S2`).
//!
//! Checked: every piece against the code's (kinetic to 1e-6 relative, the sampled ones within
//! 5 sigma), and the total residual vanishing on the trial space (`i < n_impurity`) within
//! 5 sigma.

#![allow(clippy::needless_range_loop)] // index-heavy tables

use granseg_core::collision::collide_test_particle;
use granseg_core::numerics::integrate;
use granseg_core::rng::stream;
use granseg_core::{Dimension, Impurity, Mechanics};
use granseg_theory::diffusion::SonineApproximation;
use granseg_theory::diffusion::enskog::{
    EnskogSonine, FirstOrderSolution, first_order_solution, temperature_ratio_white_noise,
    temperature_ratio_white_noise_state,
};
use granseg_theory::gas::contact::{compressibility_factor, contact_value, impurity_contact_value};
use granseg_theory::gas::cooling::a2_white_noise;
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::impurity::fourth_cumulant;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::PI;

const FS: CumulantCorrection = CumulantCorrection::FirstSonine;

fn s2(d: f64, c: f64) -> f64 {
    c * c / 2.0 - (d + 2.0) * c / 2.0 + d * (d + 2.0) / 8.0
}

/// `P_i(c)`, `P_i'(c)`, `P_i''(c)` of the module's convention (`c = c0^2`).
fn poly(d: f64, i: usize, c: f64) -> (f64, f64, f64) {
    match i {
        0 => (1.0, 0.0, 0.0),
        1 => (c - (d + 2.0) / 2.0, 1.0, 0.0),
        _ => (
            c * c / 2.0 - (d + 4.0) * c / 2.0 + (d + 2.0) * (d + 4.0) / 8.0,
            c - (d + 4.0) / 2.0,
            1.0,
        ),
    }
}

fn solid_angle(d: usize) -> f64 {
    if d == 3 { 4.0 * PI } else { 2.0 * PI }
}

/// Number density at volume fraction `phi` (`sigma = 1`).
fn density(d: usize, phi: f64) -> f64 {
    if d == 3 {
        6.0 * phi / PI
    } else {
        4.0 * phi / PI
    }
}

/// `int d^d v h(v)` of an isotropic integrand by radial Gauss-Legendre quadrature on
/// `[0, 14 sqrt(theta)]` (`theta` the variance scale).
fn radial(d: usize, theta: f64, h: impl Fn(f64) -> f64) -> f64 {
    let vmax = 14.0 * theta.sqrt();
    solid_angle(d) * integrate(|v| v.powi(d as i32 - 1) * h(v), 0.0, vmax, 160)
}

/// Normalised Gaussian of variance `theta` per component at speed `v`.
fn gauss(d: usize, theta: f64, v: f64) -> f64 {
    (2.0 * PI * theta).powf(-(d as f64) / 2.0) * (-v * v / (2.0 * theta)).exp()
}

struct Point {
    d: usize,
    mech: Mechanics,
    phi: f64,
    level: EnskogSonine,
}

/// Kinetic source `[k][i]` per unit gradient and per `n0` (independent of the code).
fn kinetic_source(p: &Point, x_ref: f64) -> [[f64; 3]; 3] {
    let d = p.d;
    let df = d as f64;
    let dim = p.mech.d;
    let mu = p.mech.impurity.mu;
    let a2 = a2_white_noise(dim, p.mech.alpha);
    let n = density(d, p.phi);
    // zeroth-order fields at position y for gradient kind k (unit log-gradients)
    let fields = |k: usize, y: f64| {
        let (kn0, kn, kt) = match k {
            0 => (1.0, 0.0, 0.0),
            1 => (0.0, 1.0, 0.0),
            _ => (0.0, 0.0, 1.0),
        };
        let n0y = (kn0 * y).exp();
        let ny = n * (kn * y).exp();
        let ty = (kt * y).exp();
        let phiy = p.phi * (kn * y).exp();
        let chi = temperature_ratio_white_noise(&p.mech, phiy, FS).unwrap();
        let a0 = fourth_cumulant(&p.mech, chi, a2).unwrap();
        let pressure = ny * ty * compressibility_factor(dim, p.mech.alpha, phiy).unwrap();
        (n0y, ny, ty, chi / mu * ty, a0, pressure)
    };
    let mut out = [[0.0; 3]; 3];
    let h = 1e-4;
    for k in 0..3 {
        for i in 0..3 {
            // streaming: -(1/d) d_y int v^2 P_i(v^2/(2 x_ref)) f0^(0)(y, v)/n0
            let mom = |y: f64| {
                let (n0y, _, _, th, a0, _) = fields(k, y);
                n0y / df
                    * radial(d, th, |v| {
                        let c = v * v / (2.0 * th);
                        v * v
                            * poly(df, i, v * v / (2.0 * x_ref)).0
                            * gauss(d, th, v)
                            * (1.0 + a0 * s2(df, c))
                    })
            };
            let stream = -(mom(h) - mom(-h)) / (2.0 * h);
            // acceleration: -(d_y p/n) int psi_i d_{v_y} f0 = (d_y p/n) int f0 d_{v_y} psi_i
            let dp = (fields(k, h).5 - fields(k, -h).5) / (2.0 * h);
            let (_, _, _, th, a0, _) = fields(k, 0.0);
            let acc = dp / n / df
                * radial(d, th, |v| {
                    let c = v * v / (2.0 * th);
                    let (pi, dpi, _) = poly(df, i, v * v / (2.0 * x_ref));
                    (df * pi + v * v / x_ref * dpi) * gauss(d, th, v) * (1.0 + a0 * s2(df, c))
                });
            out[k][i] = stream + acc;
        }
    }
    out
}

/// Cooling rate `zeta` (`T = 1`) of the Enskog gas by Monte Carlo of the energy loss:
/// `(d/2) n zeta = (1/2) n^2 g Omega_d E[Theta(s.g)(s.g) (1-alpha^2)(s.g)^2/4 w]`.
fn zeta_mc<const D: usize>(p: &Point, samples: usize, seed: u64) -> (f64, f64) {
    let df = D as f64;
    let alpha = p.mech.alpha;
    let a2 = a2_white_noise(p.mech.d, alpha);
    let g = contact_value(p.mech.d, p.phi).unwrap();
    let n = density(D, p.phi);
    let pref = n * g * solid_angle(D) * (1.0 - alpha * alpha) / (4.0 * df);
    let mut rng = stream(seed, 1, 2, 3);
    let (mut s, mut s2s) = (0.0, 0.0);
    for _ in 0..samples {
        let z1: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let z2: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let mut e: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let ne = e.iter().map(|q| q * q).sum::<f64>().sqrt();
        e.iter_mut().for_each(|q| *q /= ne);
        let sg: f64 = (0..D).map(|k| e[k] * (z1[k] - z2[k])).sum();
        let mut val = 0.0;
        if sg > 0.0 {
            let c1 = z1.iter().map(|q| q * q).sum::<f64>() / 2.0;
            let c2 = z2.iter().map(|q| q * q).sum::<f64>() / 2.0;
            val = pref * sg * sg * sg * (1.0 + a2 * s2(df, c1) + a2 * s2(df, c2));
        }
        s += val;
        s2s += val * val;
    }
    let m = s / samples as f64;
    (m, ((s2s / samples as f64 - m * m) / samples as f64).sqrt())
}

/// Noise term `(xi^2/2) int psi_i Lap f0^(1)/n0` per unit `xi^2` (quadrature).
fn fokker_planck_per_xi2(p: &Point, sol: &FirstOrderSolution) -> [[f64; 3]; 3] {
    let d = p.d;
    let df = d as f64;
    let x = sol.x;
    let aw = sol.impurity_weight_cumulant;
    let mut out = [[0.0; 3]; 3];
    for k in 0..3 {
        for i in 0..3 {
            // Lap(v_y P_i) = v_y [(d+2) P_i'/x + P_i'' v^2/x^2]
            out[k][i] = 0.5 / df
                * radial(d, x, |v| {
                    let c = v * v / (2.0 * x);
                    let (_, dpi, ddpi) = poly(df, i, c);
                    let lap = (df + 2.0) * dpi / x + ddpi * v * v / (x * x);
                    let f1: f64 = (0..sol.n_impurity)
                        .map(|j| poly(df, j, c).0 * sol.a[k][j])
                        .sum();
                    v * v * lap * f1 * gauss(d, x, v) * (1.0 + aw * s2(df, c))
                });
        }
    }
    out
}

/// Sampled collision moments `[piece][k][i]` (piece 0 local Lorentz, 1 non-local, 2 thermal
/// force) per `n0`, mean and standard error.
type Pieces = [[[f64; 3]; 3]; 3];

#[allow(clippy::needless_range_loop)]
fn collisions_mc<const D: usize>(
    p: &Point,
    sol: &FirstOrderSolution,
    samples: usize,
    seed: u64,
) -> (Pieces, Pieces) {
    let df = D as f64;
    let dim = p.mech.d;
    let imp = p.mech.impurity;
    let x = sol.x;
    let (a0, a2) = (sol.a0, sol.a2);
    let (aw, ag) = (sol.impurity_weight_cumulant, sol.gas_weight_cumulant);
    let sbar = 0.5 * (1.0 + imp.omega);
    let n = density(D, p.phi);
    let g0 = |ph: f64| impurity_contact_value(dim, ph, imp.omega).unwrap();
    let pref = solid_angle(D) * sbar.powi(D as i32 - 1) * n;
    let eps = 1e-3;
    let mut sum = [[[0.0; 3]; 3]; 3];
    let mut sum2 = [[[0.0; 3]; 3]; 3];
    let mut rng = stream(seed, D as u64, 17, 23);
    for _ in 0..samples {
        let z1: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let z2: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let mut s: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let ns = s.iter().map(|v| v * v).sum::<f64>().sqrt();
        s.iter_mut().for_each(|v| *v /= ns);
        let v1: [f64; D] = std::array::from_fn(|k| x.sqrt() * z1[k]);
        let c1 = v1.iter().map(|v| v * v).sum::<f64>() / (2.0 * x);
        let c2 = z2.iter().map(|v| v * v).sum::<f64>() / 2.0;
        let (s20, s2g) = (s2(df, c1), s2(df, c2));
        let y2 = sbar * s[D - 1];
        // kernel Theta(s.g)(s.g)(psi_i(v1') - psi_i(v1)) with the partner at temperature t2
        let kernel = |t2: f64| -> [f64; 3] {
            let v2: [f64; D] = std::array::from_fn(|k| t2.sqrt() * z2[k]);
            let sg: f64 = (0..D).map(|k| s[k] * (v1[k] - v2[k])).sum();
            let mut out = [0.0; 3];
            if sg <= 0.0 {
                return out;
            }
            // s points from the impurity to the partner; the law wants s from partner to impurity
            let s_ij: [f64; D] = std::array::from_fn(|k| -s[k]);
            let mut v1p = v1;
            collide_test_particle(&mut v1p, &v2, imp.mu, 1.0, imp.alpha0, &s_ij);
            let c1p = v1p.iter().map(|q| q * q).sum::<f64>() / (2.0 * x);
            for i in 0..3 {
                out[i] = sg * (v1p[D - 1] * poly(df, i, c1p).0 - v1[D - 1] * poly(df, i, c1).0);
            }
            out
        };
        let k_0 = kernel(1.0);
        let w_zero = 1.0 + a0 * s20 + a2 * s2g;
        for k in 0..3 {
            let (kn, kt) = match k {
                0 => (0.0, 0.0),
                1 => (1.0, 0.0),
                _ => (0.0, 1.0),
            };
            // non-local: partner density, temperature and contact value at their positions
            let nl = |e: f64| -> [f64; 3] {
                let n2 = (e * kn * y2).exp();
                let t2 = (e * kt * y2).exp();
                let gm = g0(p.phi * (e * kn * 0.5 * y2).exp());
                let kk = kernel(t2);
                std::array::from_fn(|i| pref * gm * n2 * w_zero * kk[i])
            };
            let (np, nm) = (nl(eps), nl(-eps));
            // local Lorentz: f0^(1) against the local f^(0)
            let phi0: f64 = (0..sol.n_impurity)
                .map(|j| poly(df, j, c1).0 * sol.a[k][j])
                .sum::<f64>()
                * v1[D - 1];
            // thermal force: f0^(0) against the gas's f^(1) (b[0] grad ln n, b[1] grad ln T)
            let phig: f64 = if k == 0 {
                0.0
            } else {
                (0..3)
                    .map(|j| poly(df, j, c2).0 * sol.b[k - 1][j])
                    .sum::<f64>()
                    * z2[D - 1]
            };
            let g00 = g0(p.phi);
            for i in 0..3 {
                let vals = [
                    pref * g00 * phi0 * (1.0 + aw * s20 + a2 * s2g) * k_0[i],
                    (np[i] - nm[i]) / (2.0 * eps),
                    pref * g00 * phig * (1.0 + a0 * s20 + ag * s2g) * k_0[i],
                ];
                for q in 0..3 {
                    sum[q][k][i] += vals[q];
                    sum2[q][k][i] += vals[q] * vals[q];
                }
            }
        }
    }
    let nn = samples as f64;
    let mut mean = [[[0.0; 3]; 3]; 3];
    let mut err = [[[0.0; 3]; 3]; 3];
    for q in 0..3 {
        for k in 0..3 {
            for i in 0..3 {
                mean[q][k][i] = sum[q][k][i] / nn;
                let var = sum2[q][k][i] / nn - mean[q][k][i] * mean[q][k][i];
                err[q][k][i] = (var.max(0.0) / nn).sqrt();
            }
        }
    }
    (mean, err)
}

/// Run the check at one point; returns the largest |deviation|/sigma of the sampled pieces and
/// of the residual on the trial space.
#[allow(clippy::needless_range_loop)]
fn check<const D: usize>(p: &Point, samples: usize, seed: u64, verbose: bool) -> (f64, f64) {
    let ratio = temperature_ratio_white_noise_state(&p.mech, p.phi, FS).unwrap();
    let sol = first_order_solution(&p.mech, p.phi, ratio, p.level, FS).unwrap();
    let kin = kinetic_source(p, sol.x);
    let (zeta, zeta_err) = zeta_mc::<D>(p, samples, seed + 1000);
    let fp1 = fokker_planck_per_xi2(p, &sol);
    let (coll, coll_err) = collisions_mc::<D>(p, &sol, samples, seed);
    let names = ["grad ln n0", "grad ln n", "grad ln T"];
    let imp = p.mech.impurity;
    let tag = format!(
        "d={D} mu={} omega={} alpha={} alpha0={} phi={} {:?}",
        imp.mu, imp.omega, p.mech.alpha, imp.alpha0, p.phi, p.level
    );
    // xi^2: MC vs the code's
    assert!(
        (zeta - sol.xi2).abs() < 5.0 * zeta_err,
        "{tag}: zeta MC {zeta} +- {zeta_err}, code {}",
        sol.xi2
    );
    let mut worst_piece: f64 = 0.0;
    let mut worst_res: f64 = 0.0;
    for k in 0..3 {
        for i in 0..3 {
            // kinetic source: deterministic, tight
            let kc = sol.kinetic[k][i];
            assert!(
                (kin[k][i] - kc).abs() < 1e-6 * (1.0 + kc.abs()),
                "{tag} {} i={i}: kinetic source {} (finite difference) vs code {kc}",
                names[k],
                kin[k][i]
            );
            let fp = zeta * fp1[k][i];
            let fp_err = zeta_err * fp1[k][i].abs();
            let code = [
                sol.lorentz[k][i],
                sol.nonlocal[k][i],
                sol.thermal_force[k][i],
            ];
            for q in 0..3 {
                let (m, e) = (coll[q][k][i], coll_err[q][k][i]);
                let dev = (m - code[q]).abs() / e.max(1e-300);
                if e > 0.0 {
                    worst_piece = worst_piece.max(dev);
                }
                assert!(
                    (m - code[q]).abs() < 5.0 * e + 1e-12,
                    "{tag} {} i={i} piece {q}: MC {m} +- {e}, code {}",
                    names[k],
                    code[q]
                );
            }
            let res = kin[k][i] + fp + coll[0][k][i] + coll[1][k][i] + coll[2][k][i];
            // the three sampled pieces share random numbers: bound the error by their sum
            let res_err = coll_err[0][k][i] + coll_err[1][k][i] + coll_err[2][k][i] + fp_err;
            if verbose {
                println!(
                    "{tag} {:10} i={i}: kin {:+.5} fp {:+.5} lor {:+.5} ({:+.5}) nl {:+.5} ({:+.5}) tf {:+.5} ({:+.5}) residual {:+.5} +- {:.5}",
                    names[k],
                    kin[k][i],
                    fp,
                    coll[0][k][i],
                    code[0],
                    coll[1][k][i],
                    code[1],
                    coll[2][k][i],
                    code[2],
                    res,
                    res_err
                );
            }
            if i < sol.n_impurity {
                worst_res = worst_res.max(res.abs() / res_err);
                assert!(
                    res.abs() < 5.0 * res_err + 1e-12,
                    "{tag} {} i={i}: residual {res} +- {res_err}",
                    names[k]
                );
            }
        }
    }
    println!(
        "{tag}: max |MC - code|/sigma = {worst_piece:.2}, max |residual|/sigma = {worst_res:.2}"
    );
    (worst_piece, worst_res)
}

fn point(d: usize, alpha: f64, mu: f64, omega: f64, phi: f64, level: EnskogSonine) -> Point {
    Point {
        d,
        mech: Mechanics {
            d: Dimension::new(d as u32).unwrap(),
            alpha,
            impurity: Impurity {
                mu,
                omega,
                alpha0: alpha,
            },
        },
        phi,
        level,
    }
}

const LEVELS: [EnskogSonine; 3] = EnskogSonine::ALL;

#[test]
fn residual_fig4_points_spheres() {
    // the DSMC marginal points of Fig. 4 (alpha = alpha0 = 0.8, phi = 0.1)
    for (m, lv) in LEVELS.iter().enumerate() {
        check::<3>(
            &point(3, 0.8, 1.86, 2.0, 0.1, *lv),
            300_000,
            10 + m as u64,
            false,
        );
        check::<3>(
            &point(3, 0.8, 0.86, 0.5, 0.1, *lv),
            300_000,
            20 + m as u64,
            false,
        );
    }
}

#[test]
fn residual_identical_impurity_and_disks() {
    // identical impurity: exercises the gas's own heat-flux modes
    check::<3>(
        &point(
            3,
            0.8,
            1.0,
            1.0,
            0.2,
            EnskogSonine::Tracer(SonineApproximation::Second),
        ),
        300_000,
        30,
        false,
    );
    let mut p = point(
        2,
        0.7,
        2.5,
        1.5,
        0.2,
        EnskogSonine::Tracer(SonineApproximation::FirstModified),
    );
    p.mech.impurity.alpha0 = 0.9;
    check::<2>(&p, 300_000, 31, false);
}

#[test]
#[ignore = "long run (4e6 samples per point) printing every piece"]
fn residual_long() {
    for (m, lv) in LEVELS.iter().enumerate() {
        check::<3>(
            &point(3, 0.8, 1.86, 2.0, 0.1, *lv),
            4_000_000,
            40 + m as u64,
            true,
        );
        check::<3>(
            &point(3, 0.8, 0.86, 0.5, 0.1, *lv),
            4_000_000,
            50 + m as u64,
            true,
        );
    }
    check::<3>(
        &point(
            3,
            0.8,
            1.0,
            1.0,
            0.2,
            EnskogSonine::Tracer(SonineApproximation::Second),
        ),
        4_000_000,
        60,
        true,
    );
}
