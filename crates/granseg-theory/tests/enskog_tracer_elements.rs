//! Independent Monte Carlo check of the new closed-form elements of the Enskog-Lorentz operator
//! (`granseg_theory::diffusion::enskog::elements::nonlocal_elements`), `d = 2` and `3`, at
//! states with `chi != 1`, `mu != 1`, `omega != 1`.
//!
//! Method: the *nonlocal* Enskog-Lorentz collision integral itself is sampled, not its gradient
//! expansion. The gas has linear profiles `n(y) = n (1 + eps k_n y)`, `T(y) = 1 + eps k_T y`
//! around the impurity at `y = 0`; for a contact direction `s` drawn uniformly on the unit sphere
//! the partner sits at `y2 = sigma_bar s_y` with a Maxwellian (times `1 + a2 S2`) at `n(y2)`,
//! `T(y2)` (velocity `V = sqrt(T(y2)) Z`, `Z` standard normal), and the contact value is the
//! tracer-limit BMCSL / Jenkins-Mancini `g0` of the gas helper evaluated at the midpoint
//! `phi(y2/2)`. The post-collision impurity velocity comes from
//! `granseg_core::collision::collide_test_particle` (the simulations' law). With common random
//! numbers the symmetric difference in `eps` gives
//! `d/d eps int psi_i,y J_EL / (n0 n sigma_bar^d Omega_d g0)
//!  = N^n_i (1 + (1/2) d ln g0/d ln phi) k_n + N^T_i k_T`,
//! which is compared with the closed forms piece by piece (Maxwellian, `a0` weight `S2(c0^2)`,
//! `a2` weight `S2(c^2)`), with a 5-sigma tolerance from the sample variance. Nothing of the
//! closed forms or of the gradient expansion enters the sampling.

use granseg_core::Dimension;
use granseg_core::collision::collide_test_particle;
use granseg_core::rng::stream;
use granseg_theory::diffusion::enskog::elements::nonlocal_elements;
use granseg_theory::gas::contact::impurity_contact_value;
use rand_distr::{Distribution, StandardNormal};

fn s2(d: f64, c: f64) -> f64 {
    c * c / 2.0 - (d + 2.0) * c / 2.0 + d * (d + 2.0) / 8.0
}

fn p_i(d: f64, i: usize, c: f64) -> f64 {
    match i {
        0 => 1.0,
        1 => c - (d + 2.0) / 2.0,
        _ => c * c / 2.0 - (d + 4.0) * c / 2.0 + (d + 2.0) * (d + 4.0) / 8.0,
    }
}

/// `[grad][i][piece]` table of sampled derivatives.
type Table = [[[f64; 3]; 3]; 2];

/// Mean and standard error of `d/d eps` of the sampled integral, `[grad][i][piece]`,
/// grad 0 = density (`k_n = 1`), 1 = temperature (`k_T = 1`).
#[allow(clippy::needless_range_loop)]
fn sample<const D: usize>(
    mu: f64,
    chi: f64,
    alpha0: f64,
    omega: f64,
    phi: f64,
    n_samples: usize,
    seed: u64,
) -> (Table, Table) {
    let d = Dimension::new(D as u32).unwrap();
    let df = D as f64;
    let x = chi / mu;
    let sbar = 0.5 * (1.0 + omega);
    let g0 = |p: f64| impurity_contact_value(d, p, omega).unwrap();
    let g00 = g0(phi);
    let eps = 1e-3;
    let mut sum = [[[0.0; 3]; 3]; 2];
    let mut sum2 = [[[0.0; 3]; 3]; 2];
    let mut rng = stream(seed, D as u64, 7, 11);
    for _ in 0..n_samples {
        let z0: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let z: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let mut s: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let ns = s.iter().map(|v| v * v).sum::<f64>().sqrt();
        s.iter_mut().for_each(|v| *v /= ns);
        let v0: [f64; D] = std::array::from_fn(|k| x.sqrt() * z0[k]);
        let c0 = v0.iter().map(|v| v * v).sum::<f64>() / (2.0 * x);
        let cz = z.iter().map(|v| v * v).sum::<f64>() / 2.0;
        let y2 = sbar * s[D - 1];
        // value of the sampled integrand at gradient strength e for (grad kind)
        let eval = |e: f64, kind: usize| -> [[f64; 3]; 3] {
            let (kn, kt) = if kind == 0 { (1.0, 0.0) } else { (0.0, 1.0) };
            let t2 = 1.0 + e * kt * y2;
            let n2 = 1.0 + e * kn * y2;
            let phim = phi * (1.0 + e * kn * 0.5 * y2);
            let v: [f64; D] = std::array::from_fn(|k| t2.sqrt() * z[k]);
            let g: [f64; D] = std::array::from_fn(|k| v0[k] - v[k]);
            let sg: f64 = (0..D).map(|k| s[k] * g[k]).sum();
            let mut out = [[0.0; 3]; 3];
            if sg <= 0.0 {
                return out;
            }
            let s_core: [f64; D] = std::array::from_fn(|k| -s[k]);
            let mut v0p = v0;
            collide_test_particle(&mut v0p, &v, mu, 1.0, alpha0, &s_core);
            let c0p = v0p.iter().map(|q| q * q).sum::<f64>() / (2.0 * x);
            let w = sg * g0(phim) * n2;
            for i in 0..3 {
                // y component of psi_i(V0') - psi_i(V0), y = last axis
                let dpsi = v0p[D - 1] * p_i(df, i, c0p) - v0[D - 1] * p_i(df, i, c0);
                let b = w * dpsi;
                out[i] = [b, b * s2(df, c0), b * s2(df, cz)];
            }
            out
        };
        for kind in 0..2 {
            let (p, m) = (eval(eps, kind), eval(-eps, kind));
            for i in 0..3 {
                for q in 0..3 {
                    // normalise by sigma_bar n g0 (n = 1 here) and take d/d eps
                    let val = (p[i][q] - m[i][q]) / (2.0 * eps) / (sbar * g00);
                    sum[kind][i][q] += val;
                    sum2[kind][i][q] += val * val;
                }
            }
        }
    }
    let nn = n_samples as f64;
    let mut mean = [[[0.0; 3]; 3]; 2];
    let mut err = [[[0.0; 3]; 3]; 2];
    for k in 0..2 {
        for i in 0..3 {
            for q in 0..3 {
                mean[k][i][q] = sum[k][i][q] / nn;
                let var = sum2[k][i][q] / nn - mean[k][i][q] * mean[k][i][q];
                err[k][i][q] = (var.max(0.0) / nn).sqrt();
            }
        }
    }
    (mean, err)
}

#[allow(clippy::needless_range_loop)]
fn check<const D: usize>(mu: f64, chi: f64, alpha0: f64, omega: f64, phi: f64, seed: u64) {
    check_n::<D>(mu, chi, alpha0, omega, phi, seed, 1_500_000);
}

#[allow(clippy::needless_range_loop)]
fn check_n<const D: usize>(
    mu: f64,
    chi: f64,
    alpha0: f64,
    omega: f64,
    phi: f64,
    seed: u64,
    samples: usize,
) {
    let d = Dimension::new(D as u32).unwrap();
    let (mean, err) = sample::<D>(mu, chi, alpha0, omega, phi, samples, seed);
    let beta = (1.0 + alpha0) / (1.0 + mu);
    let e = nonlocal_elements(d, chi / mu, beta);
    // d ln g0 / d ln phi by an independent central difference of the gas helper's g0
    let g0 = |p: f64| impurity_contact_value(d, p, omega).unwrap();
    let h = 1e-6;
    let l0 = phi * (g0(phi + h).ln() - g0(phi - h).ln()) / (2.0 * h);
    let mut worst: f64 = 0.0;
    let mut worst_abs: f64 = 0.0;
    for i in 0..3 {
        for q in 0..3 {
            // the MC normalises by E over s uniform: int ds = Omega_d E_s, and the closed forms
            // carry 1/d (trace over the vector index): E_s[s_y ...] = (1/d) E_s[s . ...]
            let want = [e.nonlocal_n[i][q] * (1.0 + 0.5 * l0), e.nonlocal_t[i][q]];
            for k in 0..2 {
                let (m, s) = (mean[k][i][q], err[k][i][q]);
                if s > 0.0 {
                    worst = worst.max((m - want[k]).abs() / s);
                }
                worst_abs = worst_abs.max((m - want[k]).abs());
                assert!(
                    (m - want[k]).abs() < 5.0 * s + 1e-12,
                    "d={D} mu={mu} chi={chi} alpha0={alpha0} omega={omega} phi={phi} grad {k} i={i} piece {q}: \
                     MC {m} +- {s}, closed form {}",
                    want[k]
                );
            }
        }
    }
    println!(
        "d={D} mu={mu} chi={chi} alpha0={alpha0} omega={omega} phi={phi}: N^n_1 MC {:.5} +- {:.5} vs {:.5}; \
         max |MC - closed|/sigma = {worst:.2}, max |MC - closed| = {worst_abs:.2e}",
        mean[0][1][0],
        err[0][1][0],
        e.nonlocal_n[1][0] * (1.0 + 0.5 * l0)
    );
}

#[test]
fn nonlocal_elements_against_monte_carlo_disks() {
    check::<2>(2.5, 1.3, 0.7, 1.6, 0.2, 1);
    check::<2>(0.3, 0.8, 0.9, 0.6, 0.1, 2);
}

#[test]
fn nonlocal_elements_against_monte_carlo_spheres() {
    check::<3>(2.5, 1.3, 0.7, 1.6, 0.2, 3);
    check::<3>(0.3, 0.8, 0.9, 0.6, 0.1, 4);
}

#[test]
#[ignore = "long run (2e7 samples per point) for the residual table"]
fn nonlocal_elements_against_monte_carlo_long() {
    check_n::<2>(2.5, 1.3, 0.7, 1.6, 0.2, 11, 20_000_000);
    check_n::<2>(0.3, 0.8, 0.9, 0.6, 0.1, 12, 20_000_000);
    check_n::<3>(2.5, 1.3, 0.7, 1.6, 0.2, 13, 20_000_000);
    check_n::<3>(0.3, 0.8, 0.9, 0.6, 0.1, 14, 20_000_000);
}
