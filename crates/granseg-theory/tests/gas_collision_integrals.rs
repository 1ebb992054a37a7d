//! Independent numerical check of the closed-form collision integrals of the gas:
//! the cooling rate `zeta*`, the fourth-moment integral behind `a2` (HCS and white noise),
//! and the Navier-Stokes collision frequencies `nu_eta*`, `nu_kappa*` with their `a2` terms.
//!
//! Method: deterministic cubature of the weak form of the inelastic Boltzmann operator,
//! `int psi J[f, h] = sigma^(d-1) int dv1 dv2 dsigma Theta(sigma.g)(sigma.g) f(v1) h(v2) [psi(v1') - psi(v1)]`,
//! with the post-collision velocity from `granseg_core::collision::collide_pair` (the same law the
//! simulations use). Units `m = sigma = n = 1`, `T = 1/2` (so `v0 = sqrt(2T/m) = 1` and `c = v`),
//! `f_M(c) = pi^(-d/2) exp(-c^2)`, `f = f_M [1 + a2 S2(c^2)]`, linear in `a2`.
//! Coordinates: centre of mass `G = (c1 + c2)/2` (Gauss-Hermite in each component, exact for the
//! polynomial integrands), relative velocity `g = c1 - c2` along a fixed axis (the integrands are
//! rotation invariant scalars, so `int dg -> Omega_d int g^(d-1) dg`, Gauss-Legendre on [0, 14]),
//! and the contact direction relative to `g` (Gauss-Legendre in the polar angle, trapezoid in the
//! azimuth). Nothing of the closed forms enters the cubature.

use granseg_core::Dimension;
use granseg_core::collision::collide_pair;
use granseg_core::numerics::gauss_legendre;
use granseg_theory::gas::cooling::{ReferenceState, a2, a2_hcs, a2_white_noise, cooling_rate};
use granseg_theory::gas::transport::{
    heat_flux_collision_frequency, shear_viscosity_collision_frequency,
};
use granseg_theory::gas::units::eta0;
use std::f64::consts::PI;

/// Gauss-Hermite nodes and weights for `int exp(-x^2) h(x) dx` (Newton on the orthonormal
/// Hermite recurrence, as in Numerical Recipes `gauher`).
fn gauss_hermite(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let pim4 = PI.powf(-0.25);
    let m = n.div_ceil(2);
    let mut z = 0.0f64;
    for i in 0..m {
        z = match i {
            0 => (2.0 * n as f64 + 1.0).sqrt() - 1.85575 * (2.0 * n as f64 + 1.0).powf(-0.16667),
            1 => z - 1.14 * (n as f64).powf(0.426) / z,
            2 => 1.86 * z - 0.86 * x[0],
            3 => 1.91 * z - 0.91 * x[1],
            _ => 2.0 * z - x[i - 2],
        };
        let mut pp = 0.0;
        for _ in 0..100 {
            let mut p1 = pim4;
            let mut p2 = 0.0;
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                p1 = z * (2.0 / (j as f64 + 1.0)).sqrt() * p2
                    - (j as f64 / (j as f64 + 1.0)).sqrt() * p3;
            }
            pp = (2.0 * n as f64).sqrt() * p2;
            let z1 = z;
            z = z1 - p1 / pp;
            if (z - z1).abs() < 1e-15 {
                break;
            }
        }
        x[i] = z;
        x[n - 1 - i] = -z;
        w[i] = 2.0 / (pp * pp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

/// `S2(x) = x^2/2 - (d+2)x/2 + d(d+2)/8`.
fn s2(d: f64, x: f64) -> f64 {
    0.5 * x * x - 0.5 * (d + 2.0) * x + d * (d + 2.0) / 8.0
}

fn sq<const D: usize>(a: &[f64; D]) -> f64 {
    a.iter().map(|x| x * x).sum()
}

/// Traceless tensor `c_i c_j - c^2 delta_ij/d`, stored as a full D x D array.
fn r_tensor<const D: usize>(c: &[f64; D]) -> [[f64; D]; D] {
    let c2 = sq(c) / D as f64;
    let mut r = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..D {
            r[i][j] = c[i] * c[j] - if i == j { c2 } else { 0.0 };
        }
    }
    r
}

fn contract<const D: usize>(a: &[[f64; D]; D], b: &[[f64; D]; D]) -> f64 {
    let mut s = 0.0;
    for i in 0..D {
        for j in 0..D {
            s += a[i][j] * b[i][j];
        }
    }
    s
}

/// Heat-flux Sonine vector `(c^2 - (d+2)/2) c` (with `m V^2/(2T) = c^2` in these units).
fn s_vector<const D: usize>(c: &[f64; D]) -> [f64; D] {
    let k = sq(c) - (D as f64 + 2.0) / 2.0;
    let mut s = [0.0; D];
    for i in 0..D {
        s[i] = k * c[i];
    }
    s
}

fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    (0..D).map(|k| a[k] * b[k]).sum()
}

/// The integrals, each split as `X0 + a2 X1` (linear in the cumulant). Signs: `mu_p =
/// -int c^p J[f,f]`; `L_eta = int R:L[f_M R]`, `L_kappa = int S.L[f_M S]` with
/// `L X = -(J[f0, X] + J[X, f0])`.
#[derive(Debug, Default, Clone, Copy)]
struct Moments {
    mu2: [f64; 2],
    mu4: [f64; 2],
    l_eta: [f64; 2],
    l_kappa: [f64; 2],
}

#[allow(clippy::needless_range_loop)]
fn collision_moments<const D: usize>(alpha: f64) -> Moments {
    let d = D as f64;
    let (hx, hw) = gauss_hermite(6);
    let (gx, gw) = gauss_legendre(48);
    let gmax = 14.0;
    let (tx, tw) = gauss_legendre(20);
    let nphi = if D == 3 { 12 } else { 1 };
    // G components: G_k = x/sqrt(2), weight w/sqrt(2) for int exp(-2 G_k^2)
    let nh = hx.len();
    let ng_total = nh.pow(D as u32);
    let omega_d = if D == 3 { 4.0 * PI } else { 2.0 * PI };
    let norm = PI.powf(-d); // f_M(c1) f_M(c2) prefactor
    let mut acc = [0.0f64; 8];
    for ig in 0..ng_total {
        let mut big_g = [0.0; D];
        let mut wg_c = 1.0;
        let mut r = ig;
        for k in 0..D {
            let i = r % nh;
            r /= nh;
            big_g[k] = hx[i] / 2f64.sqrt();
            wg_c *= hw[i] / 2f64.sqrt();
        }
        for (xg, wgl) in gx.iter().zip(&gw) {
            let g = 0.5 * gmax * (xg + 1.0);
            let wg = 0.5 * gmax * wgl * g.powi(D as i32 - 1) * (-0.5 * g * g).exp() * omega_d;
            let mut c1 = big_g;
            let mut c2 = big_g;
            c1[D - 1] += 0.5 * g;
            c2[D - 1] -= 0.5 * g;
            let c1sq = sq(&c1);
            let c2sq = sq(&c2);
            let s2_sum = s2(d, c1sq) + s2(d, c2sq);
            let (s2_1, s2_2) = (s2(d, c1sq), s2(d, c2sq));
            let r1 = r_tensor(&c1);
            let r2 = r_tensor(&c2);
            let sv1 = s_vector(&c1);
            let sv2 = s_vector(&c2);
            for (xt, wt) in tx.iter().zip(&tw) {
                // polar angle theta in (0, pi/2) (d = 3) or (-pi/2, pi/2) (d = 2) from g
                let (theta, wtheta) = if D == 3 {
                    let th = 0.25 * PI * (xt + 1.0);
                    (th, 0.25 * PI * wt * th.sin())
                } else {
                    (0.5 * PI * xt, 0.5 * PI * wt)
                };
                for iphi in 0..nphi {
                    let mut s = [0.0; D];
                    let wphi;
                    if D == 3 {
                        let phi = 2.0 * PI * iphi as f64 / nphi as f64;
                        s[0] = theta.sin() * phi.cos();
                        s[1] = theta.sin() * phi.sin();
                        s[D - 1] = theta.cos();
                        wphi = 2.0 * PI / nphi as f64;
                    } else {
                        s[0] = theta.sin();
                        s[D - 1] = theta.cos();
                        wphi = 1.0;
                    }
                    let sg = g * theta.cos(); // sigma.g > 0
                    let w = norm * wg_c * wg * wtheta * wphi * sg;
                    let mut v1 = c1;
                    let mut v2 = c2;
                    collide_pair(&mut v1, &mut v2, 1.0, 1.0, alpha, &s);
                    let v1sq = sq(&v1);
                    let dc2 = v1sq - c1sq;
                    let dc4 = v1sq * v1sq - c1sq * c1sq;
                    acc[0] -= w * dc2;
                    acc[1] -= w * s2_sum * dc2;
                    acc[2] -= w * dc4;
                    acc[3] -= w * s2_sum * dc4;
                    // viscosity: psi = R, X = f_M R
                    let r1p = r_tensor(&v1);
                    let mut dr = r1p;
                    for i in 0..D {
                        for j in 0..D {
                            dr[i][j] -= r1[i][j];
                        }
                    }
                    let e0 = contract(&r2, &dr) + contract(&r1, &dr);
                    let e1 = s2_1 * contract(&r2, &dr) + s2_2 * contract(&r1, &dr);
                    acc[4] -= w * e0;
                    acc[5] -= w * e1;
                    // heat flux: psi = S, X = f_M S
                    let sv1p = s_vector(&v1);
                    let mut ds = sv1p;
                    for i in 0..D {
                        ds[i] -= sv1[i];
                    }
                    let k0 = dot(&sv2, &ds) + dot(&sv1, &ds);
                    let k1 = s2_1 * dot(&sv2, &ds) + s2_2 * dot(&sv1, &ds);
                    acc[6] -= w * k0;
                    acc[7] -= w * k1;
                }
            }
        }
    }
    Moments {
        mu2: [acc[0], acc[1]],
        mu4: [acc[2], acc[3]],
        l_eta: [acc[4], acc[5]],
        l_kappa: [acc[6], acc[7]],
    }
}

/// One-particle Maxwellian norms `int f_M R:R` and `int f_M S.S` (Gauss-Hermite, exact).
#[allow(clippy::needless_range_loop)]
fn trial_norms<const D: usize>() -> (f64, f64) {
    let (hx, hw) = gauss_hermite(8);
    let nh = hx.len();
    let (mut nr, mut ns) = (0.0, 0.0);
    for ic in 0..nh.pow(D as u32) {
        let mut c = [0.0; D];
        let mut w = PI.powf(-(D as f64) / 2.0);
        let mut r = ic;
        for k in 0..D {
            let i = r % nh;
            r /= nh;
            c[k] = hx[i];
            w *= hw[i];
        }
        let rt = r_tensor(&c);
        nr += w * contract(&rt, &rt);
        let sv = s_vector(&c);
        ns += w * dot(&sv, &sv);
    }
    (nr, ns)
}

/// `nu = nT/eta0` in these units (`n = m = sigma = 1`, `T = 1/2`).
fn nu(d: Dimension) -> f64 {
    0.5 / eta0(d, 1.0, 1.0, 0.5)
}

struct Reduced {
    zeta: [f64; 2],
    a2_wn: f64,
    a2_hcs: f64,
    nu_eta: [f64; 2],
    nu_kappa: [f64; 2],
}

fn reduced<const D: usize>(alpha: f64) -> Reduced {
    let d = Dimension::from_const::<D>().unwrap();
    let x = D as f64;
    let m = collision_moments::<D>(alpha);
    let (nr, ns) = trial_norms::<D>();
    let nu = nu(d);
    // zeta = 2 mu2/d (from (d/2) n T zeta = mu2/2 with n = 1, T = 1/2)
    let zeta = [2.0 * m.mu2[0] / x / nu, 2.0 * m.mu2[1] / x / nu];
    // white noise: mu4 = (d+2) mu2; HCS: mu4 = (d+2)(1+a2) mu2 (linear in a2)
    let a2_wn = -(m.mu4[0] - (x + 2.0) * m.mu2[0]) / (m.mu4[1] - (x + 2.0) * m.mu2[1]);
    let a2_hcs = (m.mu4[0] - (x + 2.0) * m.mu2[0]) / ((x + 2.0) * (m.mu2[1] + m.mu2[0]) - m.mu4[1]);
    Reduced {
        zeta,
        a2_wn,
        a2_hcs,
        nu_eta: [m.l_eta[0] / nr / nu, m.l_eta[1] / nr / nu],
        nu_kappa: [m.l_kappa[0] / ns / nu, m.l_kappa[1] / ns / nu],
    }
}

const ALPHAS: [f64; 5] = [0.2, 0.5, 0.7, 0.9, 1.0];

fn check_all<const D: usize>() -> f64 {
    let d = Dimension::from_const::<D>().unwrap();
    let mut worst = 0.0f64;
    let mut check = |what: &str, alpha: f64, got: f64, want: f64, tol: f64| {
        let err = (got - want).abs();
        worst = worst.max(err);
        assert!(
            err <= tol,
            "d = {D}, alpha = {alpha}: {what}: cubature {got:.15} vs closed form {want:.15} (|diff| = {err:e})"
        );
    };
    for alpha in ALPHAS {
        let r = reduced::<D>(alpha);
        // zeta* = zeta*_M (1 + 3 a2/16): coefficient of a2^0 and of a2^1
        let z0 = cooling_rate(d, alpha, 0.0);
        let z1 = cooling_rate(d, alpha, 1.0) - z0;
        check("zeta*(a2 = 0)", alpha, r.zeta[0], z0, 1e-11);
        check("d zeta*/d a2", alpha, r.zeta[1], z1, 1e-11);
        if alpha < 1.0 {
            check(
                "a2 white noise",
                alpha,
                r.a2_wn,
                a2_white_noise(d, alpha),
                1e-11,
            );
            check("a2 HCS", alpha, r.a2_hcs, a2_hcs(d, alpha), 1e-11);
        }
        let e0 = shear_viscosity_collision_frequency(d, alpha, 0.0);
        let e1 = shear_viscosity_collision_frequency(d, alpha, 1.0) - e0;
        check("nu_eta*(a2 = 0)", alpha, r.nu_eta[0], e0, 1e-11);
        check("d nu_eta*/d a2", alpha, r.nu_eta[1], e1, 1e-11);
        let k0 = heat_flux_collision_frequency(d, alpha, 0.0);
        let k1 = heat_flux_collision_frequency(d, alpha, 1.0) - k0;
        check("nu_kappa*(a2 = 0)", alpha, r.nu_kappa[0], k0, 1e-11);
        check("d nu_kappa*/d a2", alpha, r.nu_kappa[1], k1, 1e-11);
        // the a2 of the state, as used by the library
        let _ = a2(d, alpha, ReferenceState::WhiteNoise);
    }
    worst
}

#[test]
fn collision_integrals_disks() {
    let w = check_all::<2>();
    eprintln!("d = 2: worst |cubature - closed form| = {w:e}");
}

#[test]
fn collision_integrals_spheres() {
    let w = check_all::<3>();
    eprintln!("d = 3: worst |cubature - closed form| = {w:e}");
}

/// Print the cubature values (run with `--ignored --nocapture`) for the report.
#[test]
#[ignore]
fn print_residuals() {
    fn row<const D: usize>(alpha: f64) {
        let d = Dimension::from_const::<D>().unwrap();
        let r = reduced::<D>(alpha);
        let e0 = shear_viscosity_collision_frequency(d, alpha, 0.0);
        let e1 = shear_viscosity_collision_frequency(d, alpha, 1.0) - e0;
        let k0 = heat_flux_collision_frequency(d, alpha, 0.0);
        let k1 = heat_flux_collision_frequency(d, alpha, 1.0) - k0;
        let z0 = cooling_rate(d, alpha, 0.0);
        let z1 = cooling_rate(d, alpha, 1.0) - z0;
        println!(
            "d={D} alpha={alpha:.2} zeta0 {:.3e} zeta1 {:.3e} a2wn {:.3e} a2hcs {:.3e} nueta0 {:.3e} nueta1 {:.3e} nukap0 {:.3e} nukap1 {:.3e}",
            r.zeta[0] - z0,
            r.zeta[1] - z1,
            r.a2_wn - a2_white_noise(d, alpha),
            r.a2_hcs - a2_hcs(d, alpha),
            r.nu_eta[0] - e0,
            r.nu_eta[1] - e1,
            r.nu_kappa[0] - k0,
            r.nu_kappa[1] - k1
        );
        println!(
            "      values: a2wn {:.10} a2hcs {:.10} nueta {:.10} {:.10} nukap {:.10} {:.10}",
            r.a2_wn, r.a2_hcs, r.nu_eta[0], r.nu_eta[1], r.nu_kappa[0], r.nu_kappa[1]
        );
    }
    for a in ALPHAS {
        row::<2>(a);
        row::<3>(a);
    }
}

/// Print `mu_2^(0,1)`, `mu_4^(0,1)` in units of `K = pi^((d-1)/2)/(sqrt(2) Gamma(d/2))`
/// (run with `--ignored --nocapture`), for the derivation document.
#[test]
#[ignore]
fn print_fourth_moment_integrals() {
    fn row<const D: usize>(alpha: f64) {
        let x = D as f64;
        let k = PI.powf((x - 1.0) / 2.0) / (2f64.sqrt() * granseg_core::numerics::gamma(x / 2.0));
        let m = collision_moments::<D>(alpha);
        println!(
            "{D} {alpha} {:.15} {:.15} {:.15} {:.15}",
            m.mu2[0] / k,
            m.mu2[1] / k,
            m.mu4[0] / k,
            m.mu4[1] / k
        );
    }
    for a in [0.0, 0.2, 0.4, 0.5, 0.6, 0.8, 1.0] {
        row::<2>(a);
        row::<3>(a);
    }
}
