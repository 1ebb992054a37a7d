//! Test-particle Monte Carlo of the Enskog-Lorentz equation in a PRESCRIBED Navier-Stokes
//! Enskog gas (d = 3): the impurities are the only simulated particles; the gas is given
//! analytically everywhere (also beyond the impurities' walls), so there are no cells, no gas
//! noise and no gas wall layers. It separates the impurity's kinetics (exact here, all orders in
//! the gradients) from the gas simulation of the Enskog DSMC.
//!
//! Gas: `T(y) = exp(kappa y)`, uniform pressure `n T p*(phi) = const` (`phi = 0.1` at `y = 0`), the
//! local distribution `n phi_M(V; T) [1 + a2 S2(c^2) + beta(y) V_y P_1(c^2)]` with the kinetic
//! heat-flux mode of `gas::enskog_transport` (`beta = 2 q_k/((d+2) n T^2)`,
//! `q_k = -lambda0(T) T (lambda_k* d ln T/dy + mu_k* d ln n/dy)`), and the white-noise covariance
//! `xi^2(y) = T zeta(n, T)` (Enskog `zeta = g zeta* n T/eta0(T)`).
//!
//! Impurities: free flight with specular walls at `+-L/2`, white-noise kicks `sqrt(xi^2 dt) Z`,
//! Enskog-Lorentz collisions by thinning: candidates at the majorant rate
//! `sigma_bar^2 4 pi g0_max n_max G` (`G = |v| + 7 sqrt(T_max)`), `s` uniform, the partner at
//! `y + sigma_bar s_y` with a velocity drawn from the gas distribution there (rejection), accepted
//! with `g0(phi(y + sigma_bar s_y/2)) n(y + sigma_bar s_y) (s.g)_+/(g0_max n_max G)`; post-collision
//! velocity from `granseg_core::collision::collide_test_particle`. `Lambda` is the fitted slope
//! of `-ln(n0/n)` against `ln T` away from the walls.
//!
//! `cargo test -p granseg-theory --release --test enskog_tracer_test_particles -- --ignored --nocapture`

#![allow(clippy::needless_range_loop)]

use granseg_core::collision::collide_test_particle;
use granseg_core::rng::stream;
use granseg_core::{Dimension, Impurity, Mechanics};
use granseg_theory::diffusion::enskog::{EnskogSonine, diffusion_coefficients};
use granseg_theory::gas::contact::{compressibility_factor, contact_value, impurity_contact_value};
use granseg_theory::gas::cooling::{a2_white_noise, cooling_rate};
use granseg_theory::gas::enskog_transport::ns_transport;
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::gas::units::{eta0, lambda0};
use rand::RngExt;
use rand_distr::{Distribution, Poisson, StandardNormal};
use std::f64::consts::PI;

const D3: Dimension = Dimension::Three;
const FS: CumulantCorrection = CumulantCorrection::FirstSonine;

/// Tabulated prescribed gas on `[-ymax, ymax]`.
struct Gas {
    y0: f64,
    dy: f64,
    t: Vec<f64>,
    n: Vec<f64>,
    phi: Vec<f64>,
    g0: Vec<f64>,
    beta: Vec<f64>,
    xi2: Vec<f64>,
    a2: f64,
}

impl Gas {
    #[allow(clippy::too_many_arguments)]
    fn new(
        alpha: f64,
        omega: f64,
        phi_ref: f64,
        kappa: f64,
        ymax: f64,
        thermal_force: bool,
        uniform_q: bool,
    ) -> Gas {
        let a2 = a2_white_noise(D3, alpha);
        let c = phi_ref * compressibility_factor(D3, alpha, phi_ref).unwrap();
        let m = 40001;
        let dy = 2.0 * ymax / (m - 1) as f64;
        let mut g = Gas {
            y0: -ymax,
            dy,
            t: vec![],
            n: vec![],
            phi: vec![],
            g0: vec![],
            beta: vec![],
            xi2: vec![],
            a2,
        };
        // temperature profile: T = exp(kappa y), or (uniform_q) the Case I profile with a uniform
        // NS heat flux, sqrt(T) lambda_eff(phi(T)) dT/dy = lambda_eff(phi_ref) kappa (T(0) = 1),
        // lambda_eff = lambda* - r mu* at uniform pressure
        let phi_of_t = |t: f64| {
            let (mut lo, mut hi) = (1e-9, 0.49);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if mid * compressibility_factor(D3, alpha, mid).unwrap() < c / t {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let r_of = |phi: f64| {
            let h = 1e-6;
            let pstar = compressibility_factor(D3, alpha, phi).unwrap();
            let dps = (compressibility_factor(D3, alpha, phi + h).unwrap()
                - compressibility_factor(D3, alpha, phi - h).unwrap())
                / (2.0 * h);
            pstar / (pstar + phi * dps)
        };
        let leff = |t: f64| {
            let phi = phi_of_t(t);
            let tr = ns_transport(D3, alpha, phi, FS).unwrap();
            tr.lambda - r_of(phi) * tr.mu
        };
        let mut temps = vec![1.0; m];
        if uniform_q {
            let cq = leff(1.0) * kappa;
            let slope = |t: f64| cq / (t.sqrt() * leff(t));
            let mid = (m - 1) / 2;
            for dir in [1i64, -1] {
                let mut t = 1.0;
                let mut k = mid as i64;
                while (0..m as i64).contains(&(k + dir)) {
                    let h = dir as f64 * dy;
                    let k1 = slope(t);
                    let k2 = slope(t + 0.5 * h * k1);
                    t += h * k2;
                    k += dir;
                    temps[k as usize] = t;
                }
            }
        } else {
            for k in 0..m {
                temps[k] = (kappa * (-ymax + k as f64 * dy)).exp();
            }
        }
        for k in 0..m {
            let t = temps[k];
            // local d ln T/dy
            let kl = if k == 0 || k == m - 1 {
                kappa
            } else {
                (temps[k + 1].ln() - temps[k - 1].ln()) / (2.0 * dy)
            };
            let phi = phi_of_t(t);
            let n = 6.0 * phi / PI;
            let pstar = compressibility_factor(D3, alpha, phi).unwrap();
            let h = 1e-6;
            let dps = (compressibility_factor(D3, alpha, phi + h).unwrap()
                - compressibility_factor(D3, alpha, phi - h).unwrap())
                / (2.0 * h);
            let r = pstar / (pstar + phi * dps);
            let tr = ns_transport(D3, alpha, phi, FS).unwrap();
            // d ln T/dy = kappa, d ln n/dy = -r kappa
            let qk = -lambda0(D3, 1.0, 1.0, t) * t * (tr.lambda_k * kl - tr.mu_k * r * kl);
            let beta = if thermal_force {
                2.0 * qk / (5.0 * n * t * t)
            } else {
                0.0
            };
            let zeta = contact_value(D3, phi).unwrap() * cooling_rate(D3, alpha, a2) * n * t
                / eta0(D3, 1.0, 1.0, t);
            g.t.push(t);
            g.n.push(n);
            g.phi.push(phi);
            g.g0.push(impurity_contact_value(D3, phi, omega).unwrap());
            g.beta.push(beta);
            g.xi2.push(t * zeta);
        }
        g
    }

    /// Linear interpolation of table `v` at `y`.
    fn at(&self, v: &[f64], y: f64) -> f64 {
        let u = ((y - self.y0) / self.dy).clamp(0.0, (v.len() - 1) as f64 - 1e-9);
        let k = u.floor() as usize;
        let f = u - k as f64;
        v[k] * (1.0 - f) + v[k + 1] * f
    }

    fn max(v: &[f64]) -> f64 {
        v.iter().cloned().fold(0.0, f64::max)
    }
}

fn s2(c: f64) -> f64 {
    c * c / 2.0 - 2.5 * c + 15.0 / 8.0
}

fn normal3(rng: &mut impl rand::Rng) -> [f64; 3] {
    std::array::from_fn(|_| StandardNormal.sample(rng))
}

/// Simulate and return (Lambda, its error from the spread of `batches` independent batches,
/// measured chi).
#[allow(clippy::too_many_arguments)]
fn run(
    mu: f64,
    omega: f64,
    kappa: f64,
    thermal_force: bool,
    impurities: usize,
    transient: f64,
    measure: f64,
    seed: u64,
    lambda_init: f64,
) -> (f64, f64, f64) {
    let alpha = 0.8;
    let alpha0 = 0.8;
    let half = 8.0; // walls at +-L/2, L = 16 sigma
    let sbar = 0.5 * (1.0 + omega);
    let uniform_q = std::env::var("TP_UNIFORM_Q").is_ok_and(|v| v == "1");
    let gas = Gas::new(
        alpha,
        omega,
        0.1,
        kappa,
        half + sbar + 0.5,
        thermal_force,
        uniform_q,
    );
    let (nmax, g0max, tmax) = (Gas::max(&gas.n), Gas::max(&gas.g0), Gas::max(&gas.t));
    let rate0 = sbar * sbar * 4.0 * PI * g0max * nmax;
    let dt = 0.01;
    let window = 5.0; // fit |y| < window (3 sigma from the walls)
    let nbins = 20;
    let batches: usize = std::env::var("TP_BATCHES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let per = impurities / batches;
    let mut lambdas = vec![];
    let mut chis = vec![];
    for b in 0..batches {
        let mut hist = vec![0.0f64; nbins];
        let (mut e0, mut e_gas) = (0.0f64, 0.0f64);
        for p in 0..per {
            let mut rng = stream(seed, b as u64, p as u64, 99);
            // start: n0 proportional to n T^(-lambda_init), Maxwellian at T(y)/mu
            let w0 = |y: f64| gas.at(&gas.n, y) * gas.at(&gas.t, y).powf(-lambda_init);
            let w0max = (0..=160)
                .map(|k| w0(-half + k as f64 * 0.1))
                .fold(0.0, f64::max)
                * 1.01;
            let mut y;
            loop {
                y = (rng.random::<f64>() * 2.0 - 1.0) * half;
                if rng.random::<f64>() < w0(y) / w0max {
                    break;
                }
            }
            let t0 = gas.at(&gas.t, y);
            let z = normal3(&mut rng);
            let mut v: [f64; 3] = std::array::from_fn(|k| z[k] * (t0 / mu).sqrt());
            let steps = ((transient + measure) / dt) as usize;
            let first = (transient / dt) as usize;
            for step in 0..steps {
                // free flight, specular walls (y is component 1)
                y += v[1] * dt;
                if y > half {
                    y = 2.0 * half - y;
                    v[1] = -v[1];
                } else if y < -half {
                    y = -2.0 * half - y;
                    v[1] = -v[1];
                }
                // noise
                let a = (gas.at(&gas.xi2, y) * dt).sqrt();
                let z = normal3(&mut rng);
                for k in 0..3 {
                    v[k] += a * z[k];
                }
                // collisions (thinning)
                let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let gbound = speed + 7.0 * tmax.sqrt();
                let mean = rate0 * gbound * dt;
                let ncand = Poisson::new(mean).unwrap().sample(&mut rng) as usize;
                for _ in 0..ncand {
                    let mut s = normal3(&mut rng);
                    let ns = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
                    s.iter_mut().for_each(|q| *q /= ns);
                    let y2 = y + sbar * s[1];
                    let ym = y + 0.5 * sbar * s[1];
                    // partner velocity from the gas distribution at y2 (rejection)
                    let t2 = gas.at(&gas.t, y2);
                    let b2 = gas.at(&gas.beta, y2);
                    let v2 = loop {
                        let z = normal3(&mut rng);
                        let c2 = (z[0] * z[0] + z[1] * z[1] + z[2] * z[2]) / 2.0;
                        let w = 1.0 + gas.a2 * s2(c2) + b2 * t2.sqrt() * z[1] * (c2 - 2.5);
                        if rng.random::<f64>() * 2.0 < w.clamp(0.0, 2.0) {
                            break [z[0] * t2.sqrt(), z[1] * t2.sqrt(), z[2] * t2.sqrt()];
                        }
                    };
                    let sg: f64 = (0..3).map(|k| s[k] * (v[k] - v2[k])).sum();
                    if sg <= 0.0 {
                        continue;
                    }
                    let acc = gas.at(&gas.g0, ym) * gas.at(&gas.n, y2) * sg.min(gbound)
                        / (g0max * nmax * gbound);
                    if rng.random::<f64>() < acc {
                        let s_ij = [-s[0], -s[1], -s[2]];
                        collide_test_particle(&mut v, &v2, mu, 1.0, alpha0, &s_ij);
                    }
                }
                if step >= first && step % 10 == 0 && y.abs() < window {
                    let k = (((y + window) / (2.0 * window)) * nbins as f64) as usize;
                    hist[k.min(nbins - 1)] += 1.0;
                    let tl = gas.at(&gas.t, y);
                    e0 += mu * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / (3.0 * tl);
                    e_gas += 1.0;
                }
            }
        }
        // fit -ln(n0/n) = Lambda ln T + c over the bins (weights = counts)
        let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for k in 0..nbins {
            if hist[k] <= 0.0 {
                continue;
            }
            let ya = -window + (k as f64 + 0.5) * 2.0 * window / nbins as f64;
            // bin average of n (Simpson)
            let hw = window / nbins as f64;
            let nb = (gas.at(&gas.n, ya - hw) + 4.0 * gas.at(&gas.n, ya) + gas.at(&gas.n, ya + hw))
                / 6.0;
            let xk = gas.at(&gas.t, ya).ln();
            let yk = -(hist[k] / nb).ln();
            let w = hist[k];
            sw += w;
            sx += w * xk;
            sy += w * yk;
            sxx += w * xk * xk;
            sxy += w * xk * yk;
        }
        let slope = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
        lambdas.push(slope);
        chis.push(e0 / e_gas.max(1.0));
    }
    let m = lambdas.iter().sum::<f64>() / batches as f64;
    let var = lambdas.iter().map(|l| (l - m) * (l - m)).sum::<f64>() / (batches - 1) as f64;
    let chi = chis.iter().sum::<f64>() / batches as f64;
    (m, (var / batches as f64).sqrt(), chi)
}

fn theory(mu: f64, omega: f64, phi: f64) -> (f64, f64) {
    let mech = Mechanics {
        d: D3,
        alpha: 0.8,
        impurity: Impurity {
            mu,
            omega,
            alpha0: 0.8,
        },
    };
    let t = diffusion_coefficients(&mech, phi, EnskogSonine::ALL[2], FS).unwrap();
    (t.lambda, t.ratio.chi)
}

#[test]
#[ignore = "test-particle Monte Carlo (minutes)"]
fn test_particle_lambda_in_prescribed_gas() {
    let imp: usize = std::env::var("TP_IMPURITIES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4000);
    let points: Vec<(f64, f64, f64, bool)> = match std::env::var("TP_POINTS") {
        Ok(s) => s
            .split(';')
            .map(|p| {
                let v: Vec<f64> = p.split(',').map(|x| x.trim().parse().unwrap()).collect();
                (v[0], v[1], v[2], v.get(3).is_none_or(|x| *x != 0.0))
            })
            .collect(),
        Err(_) => vec![(1.0, 1.0, 0.05, true), (1.86, 2.0, 0.05, true)],
    };
    for (mu, omega, kappa, tf) in points {
        let transient: f64 = std::env::var("TP_TRANSIENT")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(150.0);
        let lambda_init: f64 = std::env::var("TP_LAMBDA_INIT")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.0);
        let (l, e, chi) = run(mu, omega, kappa, tf, imp, transient, 250.0, 7, lambda_init);
        let (lt_lo, _) = theory(mu, omega, 0.085);
        let (lt, chit) = theory(mu, omega, 0.1);
        let (lt_hi, _) = theory(mu, omega, 0.12);
        println!(
            "mu={mu} omega={omega} kappa={kappa} thermal_force={tf} transient={transient} start Lambda={lambda_init}: MC Lambda = {l:+.4} +- {e:.4}, chi = {chi:.4}; \
             theory (Second) Lambda = {lt:+.4} (phi 0.085: {lt_lo:+.4}, 0.12: {lt_hi:+.4}), chi_I = {chit:.4}"
        );
    }
}
