//! Navier-Stokes tracer diffusion and `Lambda` at an arbitrary Sonine order `N`, with the
//! collision matrix elements computed by exact Gaussian cubature (independent of the sympy
//! closed forms of [`crate::impurity::collision_elements`]).
//!
//! # Problem (same as [`super`]; derivation `docs/derivations/sonine_arbitrary_order.md`)
//!
//! First-order Chapman-Enskog solution of the Boltzmann-Lorentz equation of an impurity in the
//! dilute white-noise heated gas (local balance `m0 xi^2 = zeta0 T0` at the given `chi`), with
//! the thermal force `J0[f0^(0), f^(1)]` of the gas's heat-flux distribution and the
//! Fokker-Planck term `-(xi^2/2) lap_V`. Galerkin trial spaces at order `N` (Maxwellian weights):
//! $$ f_0^{(1)} = f_{0M}\,\mathbf V\cdot\sum_{k=0}^{N}\mathbf c_k S_k^{(d/2)}(c_0^2),\qquad
//!    f^{(1)} = f_M\,\mathbf V\cdot\sum_{k=1}^{N}\mathbf b_k S_k^{(d/2)}(c^2), $$
//! `S_k^{(d/2)}` the Sonine (generalised Laguerre) polynomials, test functions `V S_i`. The gas
//! space is contained in the impurity's, which makes `Lambda = 0` exact for an impurity
//! identical to the gas at every `N`. `N = 1` is [`super::SonineApproximation::FirstStandard`],
//! `N = 2` is [`super::SonineApproximation::Second`] (same spaces, same reference-state
//! cumulant terms), reproduced to round-off (tests `sonine_order_*`).
//!
//! # Matrix elements
//!
//! `R = sqrt(2 pi/(1+x)) E[Theta(g_d) g_d A (psi(v0') - psi(v0))]` with `v0 = W + k g`,
//! `v = W - (1-k) g`, `k = x/(1+x)`, `W ~ N(0, k)`, `g ~ N(0, 1+x)` independent, `s = e_d`,
//! `v0' = v0 - beta g_d e_d` (reduced units gas `m = T = 1`, `x = chi/mu`,
//! `beta = (1+alpha0)/(1+mu)`). The integrand is a polynomial, so a tensor Gauss rule is exact:
//! Gauss-Hermite in `W` (`2N+4` nodes per component), Gauss-Laguerre in `g_d^2/(2(1+x))` and (d = 3)
//! in `|g_perp|^2/(2(1+x))` (`N+2` nodes; `g_perp` along `e_1` by the rotation symmetry about
//! `s`), Gauss-Hermite in `g_1` for d = 2. The single-species Gaussian moments (sources,
//! Fokker-Planck, fluxes) use Gauss-Laguerre with weight `y^(d/2-1) e^(-y)`.

use crate::error::{Result, TheoryError};
use crate::gas::cooling::{a2_white_noise, cooling_rate as gas_cooling_rate};
use crate::gas::transport::CumulantCorrection;
use crate::impurity::{ImpurityZerothOrder, collision_prefactor, x_beta, zeroth_order_raw};
use granseg_core::error::check_restitution;
use granseg_core::numerics::gamma;
use granseg_core::{CoreError, Dimension, Impurity, Mechanics};

use super::TracerDiffusion;

/// Lowest supported Sonine order `N` (impurity polynomials `S_0, S_1`, gas `S_1`).
pub const MIN_ORDER: usize = 1;
/// Highest supported Sonine order `N`.
pub const MAX_ORDER: usize = 10;
pub(crate) const MAXP: usize = MAX_ORDER + 1;

pub(crate) fn check_order(order: usize) -> Result<()> {
    if (MIN_ORDER..=MAX_ORDER).contains(&order) {
        Ok(())
    } else {
        Err(CoreError::out_of_range(
            "Sonine order N",
            order,
            &format!("an integer in [{MIN_ORDER}, {MAX_ORDER}]"),
        )
        .into())
    }
}

/// Gauss-Laguerre rule for `int_0^inf t^alpha e^(-t) f(t) dt` with `n` nodes (Newton on the
/// three-term recurrence, Numerical Recipes initial guesses; `alpha > -1`). Weights sum to
/// `Gamma(alpha + 1)`.
fn gauss_laguerre(n: usize, alpha: f64) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    // Gamma(alpha + n)/Gamma(n) = Gamma(alpha + 1) prod_{j=1}^{n-1} (alpha + j)/j
    let mut gratio = gamma(alpha + 1.0);
    for j in 1..n {
        gratio *= (alpha + j as f64) / j as f64;
    }
    let mut z = 0.0;
    for i in 0..n {
        if i == 0 {
            z = (1.0 + alpha) * (3.0 + 0.92 * alpha) / (1.0 + 2.4 * nf + 1.8 * alpha);
        } else if i == 1 {
            z += (15.0 + 6.25 * alpha) / (1.0 + 0.9 * alpha + 2.5 * nf);
        } else {
            let ai = (i - 1) as f64;
            z += ((1.0 + 2.55 * ai) / (1.9 * ai) + 1.26 * ai * alpha / (1.0 + 3.5 * ai))
                * (z - x[i - 2])
                / (1.0 + 0.3 * alpha);
        }
        let mut pp = 1.0;
        let mut p2 = 0.0;
        for it in 0..100 {
            let mut p1 = 1.0;
            p2 = 0.0;
            for j in 1..=n {
                let p3 = p2;
                p2 = p1;
                let jf = j as f64;
                p1 = ((2.0 * jf - 1.0 + alpha - z) * p2 - (jf - 1.0 + alpha) * p3) / jf;
            }
            pp = (nf * p1 - (nf + alpha) * p2) / z;
            let z1 = z;
            z = z1 - p1 / pp;
            if (z - z1).abs() <= 1e-15 * z && it > 0 {
                break;
            }
        }
        x[i] = z;
        w[i] = -gratio / (pp * nf * p2);
    }
    (x, w)
}

/// Gauss-Hermite rule for the standard normal, `E[f(z)]`, `z ~ N(0, 1)`, `n` nodes (Newton on
/// the orthonormal recurrence, Numerical Recipes initial guesses). Nodes in increasing order.
pub(crate) fn gauss_hermite_normal(n: usize) -> (Vec<f64>, Vec<f64>) {
    let pim4 = std::f64::consts::PI.powf(-0.25);
    let nf = n as f64;
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let m = n.div_ceil(2);
    let mut z = 0.0;
    for i in 0..m {
        z = match i {
            0 => (2.0 * nf + 1.0).sqrt() - 1.85575 * (2.0 * nf + 1.0).powf(-1.0 / 6.0),
            1 => z - 1.14 * nf.powf(0.426) / z,
            2 => 1.86 * z - 0.86 * x[0],
            3 => 1.91 * z - 0.91 * x[1],
            _ => 2.0 * z - x[i - 2],
        };
        let mut pp = 1.0;
        for it in 0..100 {
            let mut p1 = pim4;
            let mut p2 = 0.0;
            for j in 0..n {
                let p3 = p2;
                p2 = p1;
                let jf = j as f64;
                p1 = z * (2.0 / (jf + 1.0)).sqrt() * p2 - (jf / (jf + 1.0)).sqrt() * p3;
            }
            pp = (2.0 * nf).sqrt() * p2;
            let z1 = z;
            z = z1 - p1 / pp;
            if (z - z1).abs() <= 1e-15 * z.abs().max(1.0) && it > 0 {
                break;
            }
        }
        x[i] = z;
        x[n - 1 - i] = -z;
        w[i] = 2.0 / (pp * pp);
        w[n - 1 - i] = w[i];
    }
    // physicists' weight e^(-x^2) -> standard normal: z = sqrt2 x, weights / sqrt(pi)
    let s = std::f64::consts::PI.sqrt();
    let mut out: Vec<(f64, f64)> = x
        .iter()
        .zip(&w)
        .map(|(&a, &b)| (a * 2f64.sqrt(), b / s))
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    (
        out.iter().map(|p| p.0).collect(),
        out.iter().map(|p| p.1).collect(),
    )
}

/// Sonine polynomials `S_0^(m)(y) .. S_(n-1)^(m)(y)` (generalised Laguerre `L_k^(m)`) by the
/// recurrence `(k+1) S_(k+1) = (2k+1+m-y) S_k - (k+m) S_(k-1)`.
#[inline]
pub(crate) fn sonine_all(m: f64, y: f64, n: usize, out: &mut [f64; MAXP + 2]) {
    out[0] = 1.0;
    if n > 1 {
        out[1] = 1.0 + m - y;
    }
    for k in 1..n.saturating_sub(1) {
        let kf = k as f64;
        out[k + 1] = ((2.0 * kf + 1.0 + m - y) * out[k] - (kf + m) * out[k - 1]) / (kf + 1.0);
    }
}

/// Boltzmann-Lorentz collision elements `R(x, beta)` up to Sonine order `N` (same convention
/// as [`crate::impurity::CollisionElements`]: the integral equals
/// `Omega_d sqrt(1+x)/sqrt(2 pi) R`, `n = n0 = 1`, `sigma_bar = 1`, gas `T = m = 1`), test
/// functions `psi_i = V0 S_i(c0^2)`, `c0^2 = V0^2/(2x)`, `c^2 = V^2/2`, `S_i = S_i^(d/2)`,
/// `S2(y) = S_2^(d/2-1)(y)` the cumulant polynomial. Index `[i * n + j]`, `n = N + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct SonineCollisionElements {
    /// Number of polynomials `n = N + 1`.
    pub n: usize,
    /// `int f0_M f_M K sum_a v0_a S_j(c0^2) [psi_i,a(v0') - psi_i,a(v0)]` (Maxwellian partners).
    pub lorentz: Vec<f64>,
    /// As `lorentz` with the gas partner weighted by `S2(c^2)`.
    pub lorentz_gas_cumulant: Vec<f64>,
    /// Thermal force: trial `v_a S_l(c^2)` on the gas, Maxwellian partners.
    pub thermal_force: Vec<f64>,
    /// As `thermal_force` with the impurity partner weighted by `S2(c0^2)`.
    pub thermal_force_impurity_cumulant: Vec<f64>,
}

/// Compute [`SonineCollisionElements`] at `x = chi/mu > 0`, `beta = (1+alpha0)/(1+mu)` in
/// `(0, 2]`, up to order `N` by the exact tensor Gauss rule of the module doc.
/// Errors: `order` outside `[MIN_ORDER, MAX_ORDER]`, `x` or `beta` out of range.
pub fn collision_elements(
    d: Dimension,
    x: f64,
    beta: f64,
    order: usize,
) -> Result<SonineCollisionElements> {
    check_order(order)?;
    if !(x.is_finite() && x > 0.0) {
        return Err(CoreError::out_of_range("x = chi/mu", x, "finite and > 0").into());
    }
    if !(beta.is_finite() && beta > 0.0 && beta <= 2.0) {
        return Err(CoreError::out_of_range("beta = (1+alpha0)/(1+mu)", beta, "(0, 2]").into());
    }
    Ok(elements_raw(d, x, beta, order + 1))
}

#[allow(clippy::needless_range_loop)]
fn elements_raw(d: Dimension, x: f64, beta: f64, n: usize) -> SonineCollisionElements {
    let nn = n - 1; // order N
    let m = 0.5 * d.f();
    let md = m - 1.0;
    let s2 = |y: f64| 0.5 * y * y - (md + 2.0) * y + 0.5 * (md + 1.0) * (md + 2.0);
    let k = x / (1.0 + x);
    let u = 1.0 + x;
    let (sk, ix) = (k.sqrt(), 1.0 / x);
    let nw = 2 * nn + 4;
    let nt = nn + 2;
    let (zh, wh) = gauss_hermite_normal(nw);
    let (tl, wl) = gauss_laguerre(nt, 0.0);
    // half Hermite rule for an even variable
    let half: Vec<(f64, f64)> = zh
        .iter()
        .zip(&wh)
        .filter(|(z, _)| **z >= 0.0)
        .map(|(&z, &w)| (z, if z > 0.0 { 2.0 * w } else { w }))
        .collect();
    let mut lor0 = [[0.0; MAXP]; MAXP];
    let mut lor2 = [[0.0; MAXP]; MAXP];
    let mut tf0 = [[0.0; MAXP]; MAXP];
    let mut tf1 = [[0.0; MAXP]; MAXP];
    let mut p0 = [0.0; MAXP + 2];
    let mut p0p = [0.0; MAXP + 2];
    let mut pg = [0.0; MAXP + 2];
    let mut a = [0.0; MAXP];
    let mut b = [0.0; MAXP];
    // point: weight, W (3 comps), g = (g1, 0, gd) (d = 3) or (g1, gd) (d = 2)
    let mut point = |wt: f64, w: [f64; 3], g1: f64, gd: f64| {
        // components: 0 (along g_perp), 1 (transverse, d = 3 only), 2 (along s)
        let v0 = [w[0] + k * g1, w[1], w[2] + k * gd];
        let v = [w[0] - (1.0 - k) * g1, w[1], w[2] - (1.0 - k) * gd];
        let v0p = [v0[0], v0[1], v0[2] - beta * gd];
        let dot = |p: &[f64; 3], q: &[f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
        let a00 = dot(&v0, &v0);
        let app = dot(&v0p, &v0p);
        let a0p = dot(&v0, &v0p);
        let av0 = dot(&v, &v0);
        let avp = dot(&v, &v0p);
        let c0 = 0.5 * a00 * ix;
        let c0p = 0.5 * app * ix;
        let cg = 0.5 * dot(&v, &v);
        sonine_all(m, c0, n, &mut p0);
        sonine_all(m, c0p, n, &mut p0p);
        sonine_all(m, cg, n, &mut pg);
        for i in 0..n {
            a[i] = a0p * p0p[i] - a00 * p0[i];
            b[i] = avp * p0p[i] - av0 * p0[i];
        }
        let wg = wt * s2(cg);
        let wi = wt * s2(c0);
        for j in 0..n {
            let (l0, l2) = (wt * p0[j], wg * p0[j]);
            let (t0, t1) = (wt * pg[j], wi * pg[j]);
            for i in 0..n {
                lor0[i][j] += a[i] * l0;
                lor2[i][j] += a[i] * l2;
                tf0[i][j] += b[i] * t0;
                tf1[i][j] += b[i] * t1;
            }
        }
    };
    for (&t, &wt) in tl.iter().zip(&wl) {
        let gd = (2.0 * u * t).sqrt();
        match d {
            Dimension::Three => {
                for (&tr, &wr) in tl.iter().zip(&wl) {
                    let g1 = (2.0 * u * tr).sqrt();
                    for (&z0, &w0) in zh.iter().zip(&wh) {
                        for &(z1, w1) in &half {
                            for (&z2, &w2) in zh.iter().zip(&wh) {
                                point(wt * wr * w0 * w1 * w2, [sk * z0, sk * z1, sk * z2], g1, gd);
                            }
                        }
                    }
                }
            }
            Dimension::Two => {
                let su = u.sqrt();
                for (&zg, &wg) in zh.iter().zip(&wh) {
                    let g1 = su * zg;
                    for (&z0, &w0) in zh.iter().zip(&wh) {
                        for (&z2, &w2) in zh.iter().zip(&wh) {
                            point(wt * wg * w0 * w2, [sk * z0, 0.0, sk * z2], g1, gd);
                        }
                    }
                }
            }
        }
    }
    let flat = |a: &[[f64; MAXP]; MAXP]| -> Vec<f64> {
        (0..n).flat_map(|i| (0..n).map(move |j| a[i][j])).collect()
    };
    SonineCollisionElements {
        n,
        lorentz: flat(&lor0),
        lorentz_gas_cumulant: flat(&lor2),
        thermal_force: flat(&tf0),
        thermal_force_impurity_cumulant: flat(&tf1),
    }
}

/// Single-species Gaussian moments up to `n` polynomials (index `[i]`, `[i * n + j]` for `fp`),
/// `<F> = int y^(d/2-1) e^(-y) F(y) dy / Gamma(d/2)`, `y = c^2`, pieces `[0]` Maxwellian,
/// `[1]` cumulant weight `S2(y)`; same definitions as [`super::GaussianMoments`].
struct Moments {
    src_n0: [Vec<f64>; 2],
    src_t: [Vec<f64>; 2],
    src_p: [Vec<f64>; 2],
    fp: Vec<f64>,
    flux: Vec<f64>,
    heat: Vec<f64>,
}

#[allow(clippy::needless_range_loop)]
fn moments(d: Dimension, n: usize) -> Moments {
    let dd = d.f();
    let m = 0.5 * dd;
    let (ys, ws) = gauss_laguerre(n + 5, m - 1.0);
    let norm: f64 = ws.iter().sum();
    let md = m - 1.0;
    let s2 = |y: f64| 0.5 * y * y - (md + 2.0) * y + 0.5 * (md + 1.0) * (md + 2.0);
    let mut out = Moments {
        src_n0: [vec![0.0; n], vec![0.0; n]],
        src_t: [vec![0.0; n], vec![0.0; n]],
        src_p: [vec![0.0; n], vec![0.0; n]],
        fp: vec![0.0; n * n],
        flux: vec![0.0; n],
        heat: vec![0.0; n],
    };
    let mut p = [0.0; MAXP + 2];
    let mut p1 = [0.0; MAXP + 2];
    let mut p2 = [0.0; MAXP + 2];
    for (&y, &w) in ys.iter().zip(&ws) {
        let w = w / norm;
        sonine_all(m, y, n, &mut p);
        sonine_all(m + 1.0, y, n, &mut p1);
        sonine_all(m + 2.0, y, n, &mut p2);
        // S_i' = -S_(i-1)^(m+1), S_i'' = S_(i-2)^(m+2)
        let d1 = |i: usize| if i >= 1 { -p1[i - 1] } else { 0.0 };
        let d2 = |i: usize| if i >= 2 { p2[i - 2] } else { 0.0 };
        let wc = [w, w * s2(y)];
        for i in 0..n {
            for (q, &wq) in wc.iter().enumerate() {
                out.src_n0[q][i] += wq * 2.0 * y * p[i];
                out.src_t[q][i] += wq * 2.0 * y * (p[i] + y * d1(i));
                out.src_p[q][i] += -wq * (dd * p[i] + 2.0 * y * d1(i));
            }
            out.flux[i] += w * 2.0 / dd * y * p[i];
            out.heat[i] += w * 2.0 * y * y * p[i];
            let lap = (2.0 * dd + 4.0) * d1(i) + 4.0 * y * d2(i);
            for j in 0..n {
                out.fp[i * n + j] += w * p[j] * y * lap;
            }
        }
    }
    out
}

/// Assembled Galerkin quantities (reduced by `nu`), dense `n x n`.
struct Assembled {
    n: usize,
    m: Vec<f64>,
    tf: Vec<f64>,
    src_n0: Vec<f64>,
    src_t: Vec<f64>,
    src_p: Vec<f64>,
    flux: Vec<f64>,
    heat: Vec<f64>,
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    d: Dimension,
    x: f64,
    beta: f64,
    pref: f64,
    a0: f64,
    a2: f64,
    zeta0: f64,
    n: usize,
) -> Assembled {
    let e = elements_raw(d, x, beta, n);
    let g = moments(d, n);
    let s = pref * (1.0 + x).sqrt();
    let xi2 = zeta0 * x;
    let mut out = Assembled {
        n,
        m: vec![0.0; n * n],
        tf: vec![0.0; n * n],
        src_n0: vec![0.0; n],
        src_t: vec![0.0; n],
        src_p: vec![0.0; n],
        flux: vec![0.0; n],
        heat: g.heat.clone(),
    };
    for i in 0..n {
        for j in 0..n {
            let q = i * n + j;
            out.m[q] = -s * (e.lorentz[q] + a2 * e.lorentz_gas_cumulant[q]) - 0.5 * xi2 * g.fp[q];
            out.tf[q] = s * (e.thermal_force[q] + a0 * e.thermal_force_impurity_cumulant[q]);
        }
        out.src_n0[i] = x * (g.src_n0[0][i] + a0 * g.src_n0[1][i]);
        out.src_t[i] = x * (g.src_t[0][i] + a0 * g.src_t[1][i]);
        out.src_p[i] = g.src_p[0][i] + a0 * g.src_p[1][i];
        out.flux[i] = x * g.flux[i];
    }
    out
}

/// Solve the dense `n x n` system `a c = r` (row-major `a`) for several right-hand sides by
/// Gaussian elimination with partial pivoting; `None` if singular or non-finite.
fn solve(mut a: Vec<f64>, mut r: Vec<Vec<f64>>, n: usize) -> Option<Vec<Vec<f64>>> {
    for col in 0..n {
        let piv =
            (col..n).max_by(|&p, &q| a[p * n + col].abs().total_cmp(&a[q * n + col].abs()))?;
        let pv = a[piv * n + col];
        if !pv.is_finite() || pv.abs() < 1e-300 {
            return None;
        }
        if piv != col {
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            for rr in r.iter_mut() {
                rr.swap(col, piv);
            }
        }
        for row in col + 1..n {
            let f = a[row * n + col] / a[col * n + col];
            for c in col..n {
                a[row * n + c] -= f * a[col * n + c];
            }
            for rr in r.iter_mut() {
                rr[row] -= f * rr[col];
            }
        }
    }
    for rr in r.iter_mut() {
        for row in (0..n).rev() {
            let mut v = rr[row];
            for c in row + 1..n {
                v -= a[row * n + c] * rr[c];
            }
            rr[row] = v / a[row * n + row];
            if !rr[row].is_finite() {
                return None;
            }
        }
    }
    Some(r)
}

/// Sub-block of the first `n` polynomials of an assembled system of size `full.n`.
fn sub(full: &[f64], nfull: usize, n: usize) -> Vec<f64> {
    (0..n)
        .flat_map(|i| (0..n).map(move |j| full[i * nfull + j]))
        .collect()
}

/// The gas's first-order heat-flux distribution at Sonine order `N`:
/// `f^(1) = f_M V . sum_(l=1)^N [b_T,l grad ln T + b_n,l grad ln n] S_l(c^2)` (reduced by `1/nu`),
/// and `lambda* = -(2(d-1)/(d^2(d+2))) sum_l b_T,l <2 c^4 S_l>` (likewise `mu*` with `b_n`),
/// i.e. `q = -lambda grad T - mu grad n` over `lambda0`, `n mu/(T lambda0)` in reduced units.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GasHeatFluxOrder {
    /// Sonine order `N`.
    pub order: usize,
    /// Reduced thermal conductivity `lambda*` at order `N`.
    pub lambda: f64,
    /// Reduced density-gradient coefficient `mu*` at order `N`.
    pub mu: f64,
    /// Coefficients `b_T,l`, `l = 0..N` (`b_T,0 = 0`: no mass flux).
    pub coef_t: Vec<f64>,
    /// Coefficients `b_n,l`, `l = 0..N` (`b_n,0 = 0`).
    pub coef_n: Vec<f64>,
}

fn gas_from(full: &Assembled, d: Dimension, order: usize) -> Option<GasHeatFluxOrder> {
    let n = order + 1;
    let nf = full.n;
    let kg = order;
    let mut a = vec![0.0; kg * kg];
    for k in 0..kg {
        for l in 0..kg {
            let q = (k + 1) * nf + l + 1;
            a[k * kg + l] = full.m[q] - full.tf[q];
        }
    }
    let rt: Vec<f64> = (1..n).map(|k| -(full.src_t[k] + full.src_p[k])).collect();
    let rn: Vec<f64> = (1..n).map(|k| -(full.src_n0[k] + full.src_p[k])).collect();
    let sol = solve(a, vec![rt, rn], kg)?;
    let mut coef_t = vec![0.0; n];
    let mut coef_n = vec![0.0; n];
    coef_t[1..].copy_from_slice(&sol[0]);
    coef_n[1..].copy_from_slice(&sol[1]);
    let dd = d.f();
    let fac = -2.0 * (dd - 1.0) / (dd * dd * (dd + 2.0));
    let heat = |c: &[f64]| -> f64 { c.iter().zip(&full.heat).map(|(a, b)| a * b).sum() };
    Some(GasHeatFluxOrder {
        order,
        lambda: fac * heat(&coef_t),
        mu: fac * heat(&coef_n),
        coef_t,
        coef_n,
    })
}

fn gas_assembled(d: Dimension, alpha: f64, cumulants: CumulantCorrection, n: usize) -> Assembled {
    let a2 = match cumulants {
        CumulantCorrection::Maxwellian => 0.0,
        CumulantCorrection::FirstSonine => a2_white_noise(d, alpha),
    };
    let zeta = gas_cooling_rate(d, alpha, a2);
    assemble(
        d,
        1.0,
        0.5 * (1.0 + alpha),
        collision_prefactor(d, 1.0),
        a2,
        a2,
        zeta,
        n,
    )
}

/// Gas heat-flux distributions and `lambda*`, `mu*` for `N = 1..=max_order` (elements computed
/// once at `max_order`; lower orders are sub-blocks). Errors: `alpha` outside `(0, 1]`,
/// `max_order` outside `[MIN_ORDER, MAX_ORDER]`, singular systems.
pub fn gas_heat_flux_sequence(
    d: Dimension,
    alpha: f64,
    cumulants: CumulantCorrection,
    max_order: usize,
) -> Result<Vec<GasHeatFluxOrder>> {
    check_restitution("alpha", alpha)?;
    check_order(max_order)?;
    let full = gas_assembled(d, alpha, cumulants, max_order + 1);
    (1..=max_order)
        .map(|o| {
            gas_from(&full, d, o).ok_or_else(|| TheoryError::NoSolution {
                what: "gas heat-flux distribution (arbitrary Sonine order)".into(),
                reason: format!("singular Galerkin system at alpha = {alpha}, N = {o}"),
            })
        })
        .collect()
}

/// Reduced gas thermal conductivity `lambda*` at Sonine order `N` (see [`GasHeatFluxOrder`]).
pub fn gas_thermal_conductivity(
    d: Dimension,
    alpha: f64,
    cumulants: CumulantCorrection,
    order: usize,
) -> Result<f64> {
    check_order(order)?;
    Ok(gas_heat_flux_sequence(d, alpha, cumulants, order)?[order - 1].lambda)
}

/// Tracer diffusion coefficients at Sonine orders `N = 1..=max_order` for a given `chi`
/// (reduced `D* = m nu D/T`, basis `(grad ln x0, grad ln p, grad ln T)`, as
/// [`super::TracerDiffusion`]); the reference state (`a2`, `a0(chi)`, `zeta0*`) is that of
/// [`crate::impurity::zeroth_order`] with `cumulants`. Elements are computed once at
/// `max_order`. Errors: invalid mechanics, `chi` not finite and positive, `max_order` outside
/// `[MIN_ORDER, MAX_ORDER]`, singular or non-physical (`D0 <= 0`) Galerkin systems.
pub fn tracer_diffusion_sequence(
    mech: &Mechanics,
    chi: f64,
    cumulants: CumulantCorrection,
    max_order: usize,
) -> Result<Vec<TracerDiffusion>> {
    mech.validate()?;
    check_order(max_order)?;
    if !(chi.is_finite() && chi > 0.0) {
        return Err(CoreError::out_of_range("chi", chi, "finite and > 0").into());
    }
    let n = max_order + 1;
    let gas = gas_assembled(mech.d, mech.alpha, cumulants, n);
    let z = zeroth_order_raw(mech, chi, cumulants);
    let imp: &Impurity = &mech.impurity;
    let (x, beta) = x_beta(imp.mu, imp.alpha0, chi);
    let full = assemble(
        mech.d,
        x,
        beta,
        collision_prefactor(mech.d, imp.omega),
        z.a0,
        z.a2,
        z.zeta0,
        n,
    );
    let fail = |o: usize, why: &str| TheoryError::NoSolution {
        what: "tracer diffusion coefficients (arbitrary Sonine order)".into(),
        reason: format!(
            "{why} at N = {o} (alpha = {}, alpha0 = {}, mu = {}, omega = {}, chi = {chi})",
            mech.alpha, imp.alpha0, imp.mu, imp.omega
        ),
    };
    let mut out = Vec::with_capacity(max_order);
    for o in 1..=max_order {
        let g = gas_from(&gas, mech.d, o).ok_or_else(|| fail(o, "singular gas system"))?;
        let t = impurity_from(&full, &g, z, o).ok_or_else(|| fail(o, "singular system"))?;
        if !(t.d0.is_finite() && t.dp.is_finite() && t.dt.is_finite() && t.d0 > 0.0) {
            return Err(fail(o, "non-physical (D0 <= 0 or non-finite) solution"));
        }
        out.push(t);
    }
    Ok(out)
}

#[allow(clippy::needless_range_loop)]
fn impurity_from(
    full: &Assembled,
    gas: &GasHeatFluxOrder,
    z: ImpurityZerothOrder,
    order: usize,
) -> Option<TracerDiffusion> {
    let n = order + 1;
    let nf = full.n;
    let mut r = vec![vec![0.0; n]; 3];
    for i in 0..n {
        let mut tf_t = 0.0;
        let mut tf_n = 0.0;
        for l in 0..n {
            tf_t += full.tf[i * nf + l] * gas.coef_t[l];
            tf_n += full.tf[i * nf + l] * gas.coef_n[l];
        }
        r[0][i] = -full.src_n0[i];
        r[1][i] = -full.src_t[i] + tf_t - tf_n;
        r[2][i] = -full.src_p[i] + tf_n;
    }
    let c = solve(sub(&full.m, nf, n), r, n)?;
    let dcoef = |cc: &[f64]| -> f64 { -(0..n).map(|j| cc[j] * full.flux[j]).sum::<f64>() };
    let (dn0, dt, dp) = (dcoef(&c[0]), dcoef(&c[1]), dcoef(&c[2]));
    Some(TracerDiffusion {
        d0: dn0,
        dp: dp + dn0,
        dt: dt - dn0,
        zeroth: z,
    })
}

/// Tracer diffusion coefficients at Sonine order `N` ([`tracer_diffusion_sequence`]).
pub fn tracer_diffusion(
    mech: &Mechanics,
    chi: f64,
    cumulants: CumulantCorrection,
    order: usize,
) -> Result<TracerDiffusion> {
    check_order(order)?;
    Ok(tracer_diffusion_sequence(mech, chi, cumulants, order)?
        .pop()
        .expect("non-empty sequence"))
}

/// `Lambda = DT*/D0*` at Sonine order `N` for a given `chi`, reference-state cumulants kept
/// ([`CumulantCorrection::FirstSonine`], the default of [`super::TracerOptions`]).
/// `N = 1` equals [`super::SonineApproximation::FirstStandard`], `N = 2`
/// [`super::SonineApproximation::Second`]. Errors as [`tracer_diffusion_sequence`].
pub fn thermal_diffusion_factor(mech: &Mechanics, chi: f64, order: usize) -> Result<f64> {
    Ok(
        tracer_diffusion(mech, chi, CumulantCorrection::FirstSonine, order)?
            .thermal_diffusion_factor(),
    )
}

/// Convergence sequence `Lambda(N)`, `N = 1..=max_order`, for a given `chi` and cumulant
/// treatment (elements computed once; see [`tracer_diffusion_sequence`]).
pub fn thermal_diffusion_factor_sequence(
    mech: &Mechanics,
    chi: f64,
    cumulants: CumulantCorrection,
    max_order: usize,
) -> Result<Vec<f64>> {
    Ok(tracer_diffusion_sequence(mech, chi, cumulants, max_order)?
        .iter()
        .map(|t| t.thermal_diffusion_factor())
        .collect())
}

/// Marginal curve `Lambda = 0` in the `(omega, mu)` plane at Sonine order `N`: the roots `mu`
/// for each `omega` ([`super::marginal_roots`]: geometric scan of `[MU_MIN, MU_MAX]`, Brent)
/// of [`thermal_diffusion_factor`] at the temperature ratio `chi(mechanics)` (e.g. `chi_I`,
/// [`crate::impurity::temperature_ratio_white_noise`]). One evaluation costs the elements of
/// order `N` (d = 3: ~12 ms at `N = 4`, ~0.1 s at `N = 6`, `sonine_arbitrary_order.md`), and a
/// curve needs ~70 per `omega`. Errors as [`tracer_diffusion_sequence`] and those of `chi`.
pub fn marginal_curve(
    d: granseg_core::Dimension,
    alpha: f64,
    alpha0: f64,
    omegas: &[f64],
    order: usize,
    chi: &dyn Fn(&Mechanics) -> Result<f64>,
) -> Result<Vec<super::MarginalPoint>> {
    check_order(order)?;
    super::marginal_roots(d, alpha, alpha0, omegas, &|m: &Mechanics| {
        thermal_diffusion_factor(m, chi(m)?, order)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrature_rules_integrate_moments() {
        for &alpha in &[0.0, 0.5, -0.5] {
            for n in [3, 8, 24] {
                let (t, w) = gauss_laguerre(n, alpha);
                for p in 0..(2 * n) {
                    let s: f64 = t.iter().zip(&w).map(|(t, w)| w * t.powi(p as i32)).sum();
                    let ex = gamma(alpha + 1.0 + p as f64);
                    assert!(
                        (s / ex - 1.0).abs() < 1e-12,
                        "alpha={alpha} n={n} p={p}: {s} {ex}"
                    );
                }
            }
        }
        for n in [2, 5, 20, 30] {
            let (z, w) = gauss_hermite_normal(n);
            for p in 0..(2 * n) {
                let s: f64 = z.iter().zip(&w).map(|(z, w)| w * z.powi(p as i32)).sum();
                let ex = if p % 2 == 1 {
                    0.0
                } else {
                    (1..p).step_by(2).map(|q| q as f64).product::<f64>()
                };
                // round-off relative to the sum of the absolute terms
                let abs: f64 = z
                    .iter()
                    .zip(&w)
                    .map(|(z, w)| w * z.abs().powi(p as i32))
                    .sum();
                assert!((s - ex).abs() < 1e-13 * abs, "n={n} p={p}: {s} {ex}");
            }
        }
    }

    #[test]
    fn order_out_of_range_is_an_error() {
        let m = Mechanics::new(3, 0.9, 0.9, 2.0, 1.0).unwrap();
        for o in [0, MAX_ORDER + 1] {
            let e = thermal_diffusion_factor(&m, 1.0, o)
                .unwrap_err()
                .to_string();
            assert!(e.contains("Sonine order N") && e.contains("[1, 10]"), "{e}");
        }
    }
}
