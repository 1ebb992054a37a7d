//! Independent Monte Carlo check of EVERY closed-form Boltzmann-Lorentz collision element
//! (`granseg_theory::impurity::collision_elements`) and of the Gaussian moments
//! (`granseg_theory::diffusion::gaussian_moments`), d = 2 and 3, at points with
//! chi != 1, mu != 1, alpha0 != 1 (omega only enters through the prefactor, checked
//! separately against `gas::units`).
//!
//! The Monte Carlo samples the impurity velocity from a Maxwellian of variance
//! `x = chi/mu` (T0 = chi, m0 = mu), the gas velocity from one of variance 1, the contact
//! direction uniformly on the unit sphere, keeps approaching pairs with weight
//! `Omega_d |s.g|` and applies the collision law of `granseg_core::collision`
//! (`collide_test_particle`), so it shares no algebra with the sympy derivation. Velocities
//! are drawn from Maxwellians 1.6 times wider and reweighted (importance sampling), which keeps
//! the variance of the high-degree integrands finite and the standard errors reliable.
#![allow(clippy::needless_range_loop)]

use granseg_core::Dimension;
use granseg_core::collision::collide_test_particle;
use granseg_core::rng::stream;
use granseg_theory::diffusion::gaussian_moments;
use granseg_theory::impurity::{collision_elements, collision_prefactor};
use rand_distr::{Distribution, StandardNormal};

fn sonine(d: f64, i: usize, c: f64) -> f64 {
    match i {
        0 => 1.0,
        1 => (d + 2.0) / 2.0 - c,
        _ => c * c / 2.0 - (d + 4.0) * c / 2.0 + (d + 2.0) * (d + 4.0) / 8.0,
    }
}
fn s2(d: f64, c: f64) -> f64 {
    c * c / 2.0 - (d + 2.0) * c / 2.0 + d * (d + 2.0) / 8.0
}
fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    (0..D).map(|k| a[k] * b[k]).sum()
}

/// Running mean and variance of many estimators at once.
struct Acc {
    n: f64,
    s: Vec<f64>,
    s2: Vec<f64>,
}
impl Acc {
    fn new(k: usize) -> Self {
        Acc {
            n: 0.0,
            s: vec![0.0; k],
            s2: vec![0.0; k],
        }
    }
    fn add(&mut self, v: &[f64]) {
        self.n += 1.0;
        for (k, x) in v.iter().enumerate() {
            self.s[k] += x;
            self.s2[k] += x * x;
        }
    }
    fn mean_se(&self, k: usize) -> (f64, f64) {
        let m = self.s[k] / self.n;
        let var = (self.s2[k] / self.n - m * m).max(0.0);
        (m, (var / self.n).sqrt())
    }
}

const NELEM: usize = 27 + 27 + 6;
const TAU: f64 = 1.6;

fn mc_elements<const D: usize>(mu: f64, chi: f64, alpha0: f64, n: usize, seed: u64) -> Acc {
    let d = D as f64;
    let x = chi / mu;
    let omega_d = if D == 2 {
        2.0 * std::f64::consts::PI
    } else {
        4.0 * std::f64::consts::PI
    };
    let mut rng = stream(seed, D as u64, 0, 0);
    let mut acc = Acc::new(NELEM);
    let mut out = vec![0.0; NELEM];
    for _ in 0..n {
        let mut v0 = [0.0; D];
        let mut v = [0.0; D];
        let mut s = [0.0; D];
        // importance sampling from Maxwellians TAU times wider (lighter tails of the
        // high-degree polynomial integrands), reweighted to the true Maxwellians
        let (mut z0sq, mut zsq) = (0.0, 0.0);
        for k in 0..D {
            let z0: f64 = StandardNormal.sample(&mut rng);
            let z: f64 = StandardNormal.sample(&mut rng);
            v0[k] = (x * TAU).sqrt() * z0;
            v[k] = TAU.sqrt() * z;
            z0sq += z0 * z0;
            zsq += z * z;
            s[k] = StandardNormal.sample(&mut rng);
        }
        let iw = TAU.powf(d) * (-(z0sq + zsq) * (TAU - 1.0) / 2.0).exp();
        let ns = dot(&s, &s).sqrt();
        for k in 0..D {
            s[k] /= ns;
        }
        let g: [f64; D] = std::array::from_fn(|k| v0[k] - v[k]);
        let sg = dot(&s, &g);
        out.iter_mut().for_each(|o| *o = 0.0);
        if sg < 0.0 {
            let w = iw * omega_d * (-sg);
            let mut v0p = v0;
            collide_test_particle(&mut v0p, &v, mu, 1.0, alpha0, &s);
            let c0 = dot(&v0, &v0) / (2.0 * x);
            let c0p = dot(&v0p, &v0p) / (2.0 * x);
            let cg = dot(&v, &v) / 2.0;
            let wts = [1.0, s2(d, c0), s2(d, cg)];
            for i in 0..3 {
                let pi_new = sonine(d, i, c0p);
                let pi_old = sonine(d, i, c0);
                let diff: [f64; D] = std::array::from_fn(|a| v0p[a] * pi_new - v0[a] * pi_old);
                for j in 0..3 {
                    let lor = sonine(d, j, c0) * dot(&v0, &diff);
                    let tf = sonine(d, j, cg) * dot(&v, &diff);
                    for p in 0..3 {
                        out[(i * 3 + j) * 3 + p] = w * lor * wts[p];
                        out[27 + (i * 3 + j) * 3 + p] = w * tf * wts[p];
                    }
                }
            }
            let e2 = dot(&v0p, &v0p) - dot(&v0, &v0);
            let e4 = dot(&v0p, &v0p).powi(2) - dot(&v0, &v0).powi(2);
            for p in 0..3 {
                out[54 + p] = w * e2 * wts[p];
                out[57 + p] = w * e4 * wts[p];
            }
        }
        acc.add(&out);
    }
    acc
}

fn check_point(d: Dimension, mu: f64, chi: f64, alpha0: f64, seed: u64) -> f64 {
    check_point_n(d, mu, chi, alpha0, seed, 400_000)
}

fn check_point_n(d: Dimension, mu: f64, chi: f64, alpha0: f64, seed: u64, n: usize) -> f64 {
    let acc = match d {
        Dimension::Two => mc_elements::<2>(mu, chi, alpha0, n, seed),
        Dimension::Three => mc_elements::<3>(mu, chi, alpha0, n, seed),
    };
    let x = chi / mu;
    let beta = (1.0 + alpha0) / (1.0 + mu);
    let e = collision_elements(d, x, beta);
    let norm = d.solid_angle() * (1.0 + x).sqrt() / (2.0 * std::f64::consts::PI).sqrt();
    let mut exact = vec![0.0; NELEM];
    for i in 0..3 {
        for j in 0..3 {
            for p in 0..3 {
                exact[(i * 3 + j) * 3 + p] = norm * e.lorentz[i][j][p];
                exact[27 + (i * 3 + j) * 3 + p] = norm * e.thermal_force[i][j][p];
            }
        }
    }
    for k in 0..2 {
        for p in 0..3 {
            exact[54 + 3 * k + p] = norm * e.scalar[k][p];
        }
    }
    let mut worst: f64 = 0.0;
    let mut worst_rel: f64 = 0.0;
    let mut n_rel = 0;
    for k in 0..NELEM {
        let (m, se) = acc.mean_se(k);
        if se < 0.01 * exact[k].abs() {
            // well-resolved elements: relative deviation
            worst_rel = worst_rel.max(((m - exact[k]) / exact[k]).abs());
            n_rel += 1;
        }
        let z = (m - exact[k]) / (se + 1e-12 * exact[k].abs() + 1e-14);
        worst = worst.max(z.abs());
        assert!(
            z.abs() < 5.0,
            "d={d} mu={mu} chi={chi} alpha0={alpha0} element {k}: exact {} MC {m} +- {se} (z = {z:.2})",
            exact[k]
        );
    }
    println!(
        "d={d} mu={mu} chi={chi} alpha0={alpha0}: max |z| = {worst:.2}, max relative deviation {worst_rel:.2e} over the {n_rel} elements with SE < 1%"
    );
    worst
}

#[test]
fn collision_elements_match_monte_carlo_d3() {
    let mut w: f64 = 0.0;
    w = w.max(check_point(Dimension::Three, 2.5, 1.4, 0.7, 11));
    w = w.max(check_point(Dimension::Three, 0.3, 0.8, 0.85, 12));
    w = w.max(check_point(Dimension::Three, 4.0, 2.2, 0.5, 13));
    println!("d = 3: largest |MC - exact|/SE over 3 x 60 elements = {w:.2}");
}

#[test]
fn collision_elements_match_monte_carlo_d2() {
    let mut w: f64 = 0.0;
    w = w.max(check_point(Dimension::Two, 2.5, 1.4, 0.7, 21));
    w = w.max(check_point(Dimension::Two, 0.3, 0.8, 0.85, 22));
    w = w.max(check_point(Dimension::Two, 6.0, 0.6, 0.4, 23));
    println!("d = 2: largest |MC - exact|/SE over 3 x 60 elements = {w:.2}");
}

/// Long version (run with `--ignored`): 4e7 samples per point, same six points.
#[test]
#[ignore]
fn collision_elements_match_monte_carlo_long() {
    let n = 40_000_000;
    check_point_n(Dimension::Three, 2.5, 1.4, 0.7, 111, n);
    check_point_n(Dimension::Three, 0.3, 0.8, 0.85, 112, n);
    check_point_n(Dimension::Three, 4.0, 2.2, 0.5, 113, n);
    check_point_n(Dimension::Two, 2.5, 1.4, 0.7, 121, n);
    check_point_n(Dimension::Two, 0.3, 0.8, 0.85, 122, n);
    check_point_n(Dimension::Two, 6.0, 0.6, 0.4, 123, n);
}

#[test]
fn prefactor_is_omega_d_over_sqrt_2pi_nu() {
    for d in [Dimension::Two, Dimension::Three] {
        for omega in [0.2, 1.0, 3.0] {
            let nu = granseg_theory::gas::units::nu_dilute(d, 1.0, 1.0, 1.0, 1.0);
            let sbar: f64 = 0.5 * (1.0 + omega);
            let exact = sbar.powi(d.get() as i32 - 1) * d.solid_angle()
                / ((2.0 * std::f64::consts::PI).sqrt() * nu);
            let p = collision_prefactor(d, omega);
            assert!((p - exact).abs() < 1e-14 * exact, "{p} {exact}");
        }
    }
}

/// Gaussian moments by Monte Carlo with common random numbers: velocities `V = sqrt(x) Z`,
/// the temperature derivative by a central difference in `x` at fixed test function, the
/// pressure source and the Fokker-Planck term by finite-difference divergence/Laplacian.
fn gaussian_check<const D: usize>(x: f64, seed: u64) {
    let d = D as f64;
    let dim = Dimension::from_const::<D>().unwrap();
    let g = gaussian_moments(dim);
    let n = 200_000;
    let h = 1e-3;
    let mut rng = stream(seed, 7, D as u64, 0);
    // estimators: src_n0[i][p] (6), src_t (6), src_p (6), fp[i][j][p] (18), flux[j][p] (6), heat (6)
    let mut acc = Acc::new(48);
    let psi = |i: usize, v: &[f64; D]| -> [f64; D] {
        let c = dot(v, v) / (2.0 * x);
        std::array::from_fn(|a| v[a] * sonine(d, i, c))
    };
    let mut out = vec![0.0; 48];
    for _ in 0..n {
        let z: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let at = |xx: f64| -> [f64; D] { std::array::from_fn(|a| xx.sqrt() * z[a]) };
        let v = at(x);
        let c = dot(&v, &v) / (2.0 * x);
        let wts = [1.0, s2(d, c)];
        let (vp, vm) = (at(x * (1.0 + h)), at(x * (1.0 - h)));
        let (cp, cm) = (
            dot(&vp, &vp) / (2.0 * x * (1.0 + h)),
            dot(&vm, &vm) / (2.0 * x * (1.0 - h)),
        );
        for i in 0..3 {
            let pv = psi(i, &v);
            // divergence and Laplacian of psi_i by central differences
            let mut div = 0.0;
            let mut lap = [0.0; D];
            let hh = 1e-3 * x.sqrt();
            for b in 0..D {
                let mut a1 = v;
                let mut a2 = v;
                a1[b] += hh;
                a2[b] -= hh;
                let (p1, p2) = (psi(i, &a1), psi(i, &a2));
                div += (p1[b] - p2[b]) / (2.0 * hh);
                for a in 0..D {
                    lap[a] += (p1[a] - 2.0 * pv[a] + p2[a]) / (hh * hh);
                }
            }
            for p in 0..2 {
                out[i * 2 + p] = dot(&pv, &v) * wts[p] / x;
                // T d/dT of <psi . V w> at fixed psi: x d/dx, weight follows the distribution
                let wp = if p == 0 { 1.0 } else { s2(d, cp) };
                let wm = if p == 0 { 1.0 } else { s2(d, cm) };
                let fp_ = dot(&psi(i, &vp), &vp) * wp;
                let fm_ = dot(&psi(i, &vm), &vm) * wm;
                out[6 + i * 2 + p] = (fp_ - fm_) / (2.0 * h) / x;
                // (T/m) int psi . d_V f = -int f div psi
                out[12 + i * 2 + p] = -div * wts[p];
            }
            for j in 0..3 {
                let trial: [f64; D] = std::array::from_fn(|a| v[a] * sonine(d, j, c));
                for p in 0..2 {
                    out[18 + (i * 3 + j) * 2 + p] = dot(&trial, &lap) * wts[p];
                }
            }
            for p in 0..2 {
                out[36 + i * 2 + p] = dot(&v, &v) * sonine(d, i, c) * wts[p] / (d * x);
            }
        }
        // gas heat moments at x = 1: (V^2/2) V^2 P_l w with V = z
        let cg = dot(&z, &z) / 2.0;
        for l in 0..3 {
            for p in 0..2 {
                let wg = if p == 0 { 1.0 } else { s2(d, cg) };
                out[42 + l * 2 + p] = 0.5 * dot(&z, &z).powi(2) * sonine(d, l, cg) * wg;
            }
        }
        acc.add(&out);
    }
    let mut exact = vec![0.0; 48];
    for i in 0..3 {
        for p in 0..2 {
            exact[i * 2 + p] = g.src_n0[i][p];
            exact[6 + i * 2 + p] = g.src_t[i][p];
            exact[12 + i * 2 + p] = g.src_p[i][p];
            exact[36 + i * 2 + p] = g.flux[i][p];
            exact[42 + i * 2 + p] = g.heat[i][p];
            for j in 0..3 {
                exact[18 + (i * 3 + j) * 2 + p] = g.fp[i][j][p];
            }
        }
    }
    for k in 0..48 {
        let (m, se) = acc.mean_se(k);
        // finite differences add a bias of order h^2 relative
        let tol = 5.0 * se + 1e-5 * (1.0 + exact[k].abs());
        assert!(
            (m - exact[k]).abs() < tol,
            "d={D} x={x} moment {k}: exact {} MC {m} +- {se}",
            exact[k]
        );
    }
    // eps = <c^2 S2 P_1>/<c^2>
    let mut rng = stream(seed, 8, D as u64, 0);
    let (mut a, mut b) = (0.0, 0.0);
    for _ in 0..n {
        let z: [f64; D] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let c = dot(&z, &z) / 2.0;
        a += c * s2(d, c) * sonine(d, 1, c);
        b += c;
    }
    assert!(
        (a / b - g.eps).abs() < 0.05 * g.eps.abs(),
        "eps {} vs {}",
        a / b,
        g.eps
    );
}

#[test]
fn gaussian_moments_match_monte_carlo() {
    gaussian_check::<2>(0.7, 31);
    gaussian_check::<3>(1.9, 32);
}
