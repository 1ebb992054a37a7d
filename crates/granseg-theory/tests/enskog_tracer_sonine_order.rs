//! Sonine-order convergence of the Enskog-Lorentz `Lambda` (Case I, d = 3): the first-order
//! problem of `diffusion::enskog` rebuilt on `N + 1` Sonine polynomials `V0 S_j(c0^2)`,
//! `S_j = S_j^(d/2)` (Maxwellian trial weights; gas `f^(1)` on `V S_1 .. V S_N`, solved from the
//! same elements at `x = 1`), to see whether the truncation at two or three polynomials can
//! explain the gap to the Enskog DSMC. Ingredients:
//!
//! * Lorentz and thermal-force elements at any order: `diffusion::sonine_order::collision_elements`
//!   (exact Gauss cubature, independent of the closed forms).
//! * Non-local elements `N^n_i`, `N^T_i` (definitions in `enskog_tracer_collision_elements.md`)
//!   by a tensor Gauss-Hermite / Gauss-Legendre cubature written here.
//! * Gaussian moments (sources, noise, flux) by Gauss-Legendre quadrature of the `c0^2` law.
//!
//! Fast test: `N = 1` and `N = 2` reproduce `FirstStandard` and `Second` of the closed-form code.
//! Ignored test: the convergence table (`N = 1..6`) at the Fig. 4 points.

#![allow(clippy::needless_range_loop)] // index-heavy small linear algebra

mod common;
use granseg_core::numerics::{gauss_legendre, integrate};
use granseg_core::{Dimension, Impurity, Mechanics};
use granseg_theory::diffusion::SonineApproximation;
use granseg_theory::diffusion::enskog::{
    EnskogSonine, first_order_solution, temperature_ratio_white_noise_state,
};
use granseg_theory::diffusion::sonine_order::collision_elements;
use granseg_theory::gas::transport::CumulantCorrection;
use std::f64::consts::PI;

const FS: CumulantCorrection = CumulantCorrection::FirstSonine;

/// Generalised Laguerre (Sonine) polynomial `S_k^(m)(y)` by the recurrence.
fn sonine(m: f64, k: i64, y: f64) -> f64 {
    if k < 0 {
        return 0.0;
    }
    let (mut a, mut b) = (1.0, 1.0 + m - y);
    if k == 0 {
        return a;
    }
    for j in 1..k {
        let jf = j as f64;
        let c = ((2.0 * jf + 1.0 + m - y) * b - (jf + m) * a) / (jf + 1.0);
        a = b;
        b = c;
    }
    b
}

/// `S_k^(m)`, first and second derivative (`S_k^(m)' = -S_(k-1)^(m+1)`).
fn sonine_d(m: f64, k: usize, y: f64) -> (f64, f64, f64) {
    let k = k as i64;
    (
        sonine(m, k, y),
        -sonine(m + 1.0, k - 1, y),
        sonine(m + 2.0, k - 2, y),
    )
}

fn s2(d: f64, c: f64) -> f64 {
    c * c / 2.0 - (d + 2.0) * c / 2.0 + d * (d + 2.0) / 8.0
}

fn ds2(d: f64, c: f64) -> f64 {
    c - (d + 2.0) / 2.0
}

/// Gauss-Hermite rule for the standard normal density: the shared rule for
/// `exp(-t^2)` ([`common::gauss_hermite`]) with `x = sqrt(2) t`, `w -> w/sqrt(pi)`.
fn gauss_hermite_normal(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (x, w) = common::gauss_hermite(n);
    let nodes = x.iter().map(|t| t * 2f64.sqrt()).collect();
    let weights = w.iter().map(|v| v / PI.sqrt()).collect();
    (nodes, weights)
}

/// Non-local elements (d = 3) `[i][piece]`, pieces `[Maxwellian, a0 S2(c0^2), a2 S2(c^2)]` for
/// `N^n` and `[Maxwellian, a0, a2]` of `tau` for `N^T`, on `psi_i = V0 S_i(c0^2)`, `i <= order`.
fn nonlocal_sonine(x: f64, beta: f64, order: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let d = 3.0;
    let m = d / 2.0;
    let k = x / (1.0 + x);
    let u = 1.0 + x;
    let nh = order + 6;
    let (zh, wh) = gauss_hermite_normal(nh);
    let (zl, wl) = gauss_legendre(60);
    let gmax = 10.0 * u.sqrt();
    let n = order + 1;
    let mut nn = vec![[0.0; 3]; n];
    let mut nt = vec![[0.0; 3]; n];
    let (sk, su) = (k.sqrt(), u.sqrt());
    for (a0, wa0) in zh.iter().zip(&wh) {
        for (a1, wa1) in zh.iter().zip(&wh) {
            for (a2, wa2) in zh.iter().zip(&wh) {
                let w = [sk * a0, sk * a1, sk * a2];
                let ww = wa0 * wa1 * wa2;
                for (b0, wb0) in zh.iter().zip(&wh) {
                    for (b1, wb1) in zh.iter().zip(&wh) {
                        let wperp = ww * wb0 * wb1;
                        for (t, wt) in zl.iter().zip(&wl) {
                            let gd = 0.5 * gmax * (t + 1.0);
                            let dens = (-gd * gd / (2.0 * u)).exp() / (2.0 * PI * u).sqrt();
                            let wt = wperp * wt * 0.5 * gmax * dens;
                            let g = [su * b0, su * b1, gd];
                            let v0: [f64; 3] = std::array::from_fn(|q| w[q] + k * g[q]);
                            let v: [f64; 3] = std::array::from_fn(|q| w[q] - (1.0 - k) * g[q]);
                            let v0p = [v0[0], v0[1], v0[2] - beta * gd];
                            let c0 = (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]) / (2.0 * x);
                            let c0p =
                                (v0p[0] * v0p[0] + v0p[1] * v0p[1] + v0p[2] * v0p[2]) / (2.0 * x);
                            let c = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / 2.0;
                            let (s20, s2g) = (s2(d, c0), s2(d, c));
                            let tau0 = c - d / 2.0;
                            let tau_a2 = (c - d / 2.0) * s2g - c * ds2(d, c);
                            let kern = wt * gd / d;
                            for i in 0..n {
                                let dpsi = v0p[2] * sonine(m, i as i64, c0p)
                                    - v0[2] * sonine(m, i as i64, c0);
                                let b = kern * dpsi;
                                nn[i][0] += b;
                                nn[i][1] += b * s20;
                                nn[i][2] += b * s2g;
                                nt[i][0] += b * tau0;
                                nt[i][1] += b * tau0 * s20;
                                nt[i][2] += b * tau_a2;
                            }
                        }
                    }
                }
            }
        }
    }
    (nn, nt)
}

/// `E[h(y)]`, `y = c^2 ~ Gamma(d/2, 1)` (d = 3).
fn gamma_mean(h: impl Fn(f64) -> f64) -> f64 {
    // y = t^2: y^(1/2) e^(-y) dy = 2 t^2 e^(-t^2) dt (smooth at 0); Gamma(3/2) = sqrt(pi)/2
    integrate(|t| 2.0 * t * t * (-t * t).exp() * h(t * t), 0.0, 10.0, 240) / (0.5 * PI.sqrt())
}

fn solve(mut a: Vec<Vec<f64>>, mut r: Vec<f64>) -> Vec<f64> {
    let n = r.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        r.swap(c, p);
        for q in c + 1..n {
            let f = a[q][c] / a[c][c];
            for j in c..n {
                a[q][j] -= f * a[c][j];
            }
            r[q] -= f * r[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| a[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / a[c][c];
    }
    x
}

/// Blocks of one species' first-order problem at order `N` in residual form
/// `sum_j M_ij A_j + src_i = 0`.
struct Blocks {
    /// `(K sq/d) R^L + (xi^2/2) FP`.
    m: Vec<Vec<f64>>,
    /// `(K sq/d) R^T` (thermal force per gas mode `b_l`).
    t: Vec<Vec<f64>>,
    /// Sources `[k][i]` (k = grad ln n0, grad ln n, grad ln T) without the thermal force.
    src: [Vec<f64>; 3],
    /// `flux_j = (1/d) E[2 c0^2 S_j]`.
    flux: Vec<f64>,
}

#[allow(clippy::too_many_arguments)]
fn blocks(
    order: usize,
    x: f64,
    beta: f64,
    k0: f64,
    sbar: f64,
    a0: f64,
    a2: f64,
    xi2: f64,
    pstar: f64,
    phidp: f64,
    l0: f64,
    lchi: f64,
    chi_da0: f64,
) -> Blocks {
    let d = 3.0;
    let m = 1.5;
    let n = order + 1;
    let el = collision_elements(Dimension::Three, x, beta, order).unwrap();
    let sq = ((1.0 + x) / (2.0 * PI)).sqrt();
    let (nn, nt) = nonlocal_sonine(x, beta, order);
    let mut mm = vec![vec![0.0; n]; n];
    let mut tt = vec![vec![0.0; n]; n];
    let mut src = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut flux = vec![0.0; n];
    for i in 0..n {
        for j in 0..n {
            let rl = el.lorentz[i * n + j] + a2 * el.lorentz_gas_cumulant[i * n + j];
            let rt =
                el.thermal_force[i * n + j] + a0 * el.thermal_force_impurity_cumulant[i * n + j];
            let fp = gamma_mean(|y| {
                let (_, dp, ddp) = sonine_d(m, i, y);
                sonine(m, j as i64, y) * 2.0 * y * ((d + 2.0) * dp + 2.0 * y * ddp)
            }) / d;
            mm[i][j] = k0 * sq / d * rl + 0.5 * xi2 * fp;
            tt[i][j] = k0 * sq / d * rt;
        }
        let w0 = |y: f64| 1.0 + a0 * s2(d, y);
        let si = |y: f64| sonine(m, i as i64, y);
        let mi = gamma_mean(|y| 2.0 * y * si(y) * w0(y));
        let mt = gamma_mean(|y| {
            let (s, ds, _) = sonine_d(m, i, y);
            2.0 * y * (s + y * ds) * w0(y)
        });
        let ma = gamma_mean(|y| 2.0 * y * si(y) * s2(d, y));
        let di = gamma_mean(|y| {
            let (s, ds, _) = sonine_d(m, i, y);
            (d * s + 2.0 * y * ds) * w0(y)
        });
        let nni = nn[i][0] + a0 * nn[i][1] + a2 * nn[i][2];
        let nti = nt[i][0] + a0 * nt[i][1] + a2 * nt[i][2];
        src[0][i] = -x * mi / d;
        src[1][i] = -(x * mt * lchi + x * ma * chi_da0 * lchi - (pstar + phidp) * di) / d
            + sbar * k0 * nni * (1.0 + 0.5 * l0);
        src[2][i] = -(x * mt - pstar * di) / d + sbar * k0 * nti;
        flux[i] = gamma_mean(|y| 2.0 * y * si(y)) / d;
    }
    Blocks {
        m: mm,
        t: tt,
        src,
        flux,
    }
}

/// `Lambda` (and `J`) at Sonine order `N` for the Case I impurity at `phi` (d = 3).
fn lambda_order(mech: &Mechanics, phi: f64, order: usize) -> (f64, [f64; 3]) {
    let ratio = temperature_ratio_white_noise_state(mech, phi, FS).unwrap();
    // state quantities (chi, a0, a2, xi^2, EOS, contact values) from the code
    let st = first_order_solution(
        mech,
        phi,
        ratio,
        EnskogSonine::Tracer(SonineApproximation::Second),
        FS,
    )
    .unwrap();
    let ds = st.gas;
    let n_dens = 6.0 * phi / PI;
    let imp = mech.impurity;
    let omega_d = 4.0 * PI;
    let alpha = mech.alpha;
    // gas: x = 1, beta = (1+alpha)/2, a0 = a2, sigma_bar = 1, g0 = g, chi fixed
    let kg = n_dens * omega_d * ds.g;
    let gb = blocks(
        order,
        1.0,
        0.5 * (1.0 + alpha),
        kg,
        1.0,
        st.a2,
        st.a2,
        st.xi2,
        ds.p_star,
        ds.phi_dp_star,
        ds.dlng,
        0.0,
        0.0,
    );
    // gas rows/cols 1..N: sum_l (M + T)_il b_l + src_i = 0
    let ng = order;
    let mut gm = vec![vec![0.0; ng]; ng];
    for i in 0..ng {
        for l in 0..ng {
            gm[i][l] = gb.m[i + 1][l + 1] + gb.t[i + 1][l + 1];
        }
    }
    let mut b = [vec![0.0; order + 1], vec![0.0; order + 1]];
    for (q, k) in [1usize, 2].into_iter().enumerate() {
        // the gas's grad ln n source is the impurity's grad ln n0 plus grad ln n parts (n0 -> n)
        let r: Vec<f64> = (0..ng)
            .map(|i| {
                if k == 1 {
                    -(gb.src[0][i + 1] + gb.src[1][i + 1])
                } else {
                    -gb.src[k][i + 1]
                }
            })
            .collect();
        let s = solve(gm.clone(), r);
        b[q][1..].copy_from_slice(&s);
    }
    // impurity
    let x = st.x;
    let beta = (1.0 + imp.alpha0) / (1.0 + imp.mu);
    let sbar = 0.5 * (1.0 + imp.omega);
    let k0 = n_dens * sbar * sbar * omega_d * ds.g0;
    let ib = blocks(
        order,
        x,
        beta,
        k0,
        sbar,
        st.a0,
        st.a2,
        st.xi2,
        ds.p_star,
        ds.phi_dp_star,
        ds.dlng0,
        ratio.dlnchi_dlnphi,
        st.da0_dchi * ratio.chi,
    );
    let n = order + 1;
    let mut j = [0.0; 3];
    for k in 0..3 {
        let r: Vec<f64> = (0..n)
            .map(|i| {
                let tf: f64 = if k == 0 {
                    0.0
                } else {
                    (0..n).map(|l| ib.t[i][l] * b[k - 1][l]).sum()
                };
                -(ib.src[k][i] + tf)
            })
            .collect();
        let a = solve(ib.m.clone(), r);
        j[k] = imp.mu * x * (0..n).map(|q| a[q] * ib.flux[q]).sum::<f64>();
    }
    let rr = ds.p_star / (ds.p_star + ds.phi_dp_star);
    ((j[2] - rr * (j[0] + j[1])) / j[0], j)
}

fn mech(mu: f64, omega: f64) -> Mechanics {
    Mechanics {
        d: Dimension::Three,
        alpha: 0.8,
        impurity: Impurity {
            mu,
            omega,
            alpha0: 0.8,
        },
    }
}

#[test]
fn orders_one_and_two_equal_the_closed_form_levels() {
    for (mu, omega, phi) in [(1.86, 2.0, 0.1), (0.86, 0.5, 0.1), (2.5, 1.5, 0.25)] {
        let m = mech(mu, omega);
        for (order, lv) in [
            (1, SonineApproximation::FirstStandard),
            (2, SonineApproximation::Second),
        ] {
            let (lam, j) = lambda_order(&m, phi, order);
            let ratio = temperature_ratio_white_noise_state(&m, phi, FS).unwrap();
            let code = first_order_solution(&m, phi, ratio, EnskogSonine::Tracer(lv), FS).unwrap();
            let want = (code.mass_flux[2]
                - code.gas.p_star / (code.gas.p_star + code.gas.phi_dp_star)
                    * (code.mass_flux[0] + code.mass_flux[1]))
                / code.mass_flux[0];
            println!(
                "mu={mu} omega={omega} phi={phi} N={order}: Lambda {lam} vs code {want}; J {j:?} vs {:?}",
                code.mass_flux
            );
            assert!((lam - want).abs() < 1e-9, "N = {order}: {lam} vs {want}");
            for k in 0..3 {
                assert!((j[k] - code.mass_flux[k]).abs() < 1e-9 * (1.0 + j[k].abs()));
            }
        }
    }
}

#[test]
#[ignore = "convergence table, N = 1..6 (about a minute)"]
fn sonine_order_convergence_table() {
    for (mu, omega) in [
        (0.74, 0.5),
        (0.864, 0.5),
        (1.44, 2.0),
        (1.859, 2.0),
        (2.0, 1.0),
    ] {
        let m = mech(mu, omega);
        let mut line = format!("phi=0.1 omega={omega} mu={mu}:");
        for order in 1..=6 {
            let (lam, _) = lambda_order(&m, 0.1, order);
            line += &format!(" N={order}: {lam:+.5}");
        }
        println!("{line}");
    }
}
