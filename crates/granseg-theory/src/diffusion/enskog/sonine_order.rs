//! The Enskog-Lorentz first-order problem of [`super`] (Case I, spheres) at an arbitrary Sonine
//! order `N`, with every element computed by cubature, independent of the closed forms of
//! [`super::elements`].
//!
//! # Trial spaces (derivation `docs/derivations/enskog_tracer_sonine_order.md`)
//! `f0^(1) = f0_M V0.sum_{j=0..N} A_j S_j(c0^2)` on `N + 1` Sonine polynomials
//! `S_j = S_j^(d/2)` with Maxwellian weight, and the gas's heat-flux distribution
//! `f^(1) = f_M V.sum_{l=1..N} b_l S_l(c^2)` solved from the same equations at `x = 1`
//! (`mu = omega = 1`, `alpha0 = alpha`): the gas space lies in the impurity's, so an impurity
//! identical to the gas has `Lambda = 0` at every `N`. `N = 1` is
//! [`SonineApproximation::FirstStandard`] and `N = 2` [`SonineApproximation::Second`] of
//! [`super`], reproduced to round-off (`tests/enskog_tracer_sonine_order.rs`); `N` from
//! [`MIN_ORDER`] to [`MAX_ORDER`].
//!
//! # Elements
//! * Lorentz and thermal-force elements: [`crate::diffusion::sonine_order::collision_elements`]
//!   (exact tensor Gauss rules).
//! * Non-local elements `N^n_i`, `N^T_i` (gradient expansion of the partner's `f^(0)` and of the
//!   midpoint contact value; definitions in `enskog_tracer_collision_elements.md`): tensor
//!   Gauss-Hermite rule in the centre-of-mass velocity `W` and the transverse relative velocity,
//!   Gauss-Legendre (60 nodes on `[0, 10 sqrt(1+x)]`) in `g_d = s.g > 0`.
//! * Gaussian moments (sources, Fokker-Planck term, flux): Gauss-Legendre quadrature of the
//!   `c^2 ~ Gamma(3/2)` law.
//!
//! The zeroth-order state (`chi_I(phi)`, `a0`, `a2`, `xi^2`, contact values, equation of state)
//! is that of [`super::first_order_solution`]. Reduced units as [`super`]: gas `m = sigma = T = 1`.
//! Cost: the non-local cubature has `60 (N + 6)^5` nodes (about 0.05 s at `N = 2`, 1 s at
//! `N = 6`).

#![allow(clippy::needless_range_loop)] // index-heavy small linear algebra

use super::{
    EnskogSonine, EnskogTracerDiffusion, MarginalSearch, first_order_solution, solve,
    temperature_ratio_white_noise_state,
};
use crate::diffusion::SonineApproximation;
use crate::diffusion::sonine_order::{
    MAXP, check_order, collision_elements, gauss_hermite_normal, sonine_all,
};
use crate::error::Result;
use crate::gas::transport::CumulantCorrection;
use granseg_core::numerics::{gauss_legendre, integrate};
use granseg_core::{CoreError, Dimension, Mechanics};
use std::f64::consts::PI;

/// The supported orders `N`: those of the dilute solver.
pub use crate::diffusion::sonine_order::{MAX_ORDER, MIN_ORDER};

const D: f64 = 3.0;
const M: f64 = 1.5;

/// `S_k^(m)(y)` (zero for `k < 0`).
fn sonine(m: f64, k: i64, y: f64) -> f64 {
    if k < 0 {
        return 0.0;
    }
    let mut s = [0.0; MAXP + 2];
    sonine_all(m, y, k as usize + 1, &mut s);
    s[k as usize]
}

/// `S_k^(m)`, its first and second derivative (`S_k^(m)' = -S_(k-1)^(m+1)`).
fn sonine_d(m: f64, k: usize, y: f64) -> (f64, f64, f64) {
    let k = k as i64;
    (
        sonine(m, k, y),
        -sonine(m + 1.0, k - 1, y),
        sonine(m + 2.0, k - 2, y),
    )
}

/// The cumulant polynomial `S2(c^2) = S_2^(d/2-1)(c^2)` and its derivative.
fn s2(c: f64) -> f64 {
    c * c / 2.0 - (D + 2.0) * c / 2.0 + D * (D + 2.0) / 8.0
}

fn ds2(c: f64) -> f64 {
    c - (D + 2.0) / 2.0
}

/// Non-local elements `[i][piece]` on `psi_i = V0 S_i(c0^2)`, `i <= order`: pieces
/// `[Maxwellian, a0 S2(c0^2), a2 S2(c^2)]` of `N^n` and `[Maxwellian, a0, a2]` of `tau` for `N^T`.
fn nonlocal_sonine(x: f64, beta: f64, order: usize) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let k = x / (1.0 + x);
    let u = 1.0 + x;
    let (zh, wh) = gauss_hermite_normal(order + 6);
    let (zl, wl) = gauss_legendre(60);
    let gmax = 10.0 * u.sqrt();
    let n = order + 1;
    let mut nn = vec![[0.0; 3]; n];
    let mut nt = vec![[0.0; 3]; n];
    let (sk, su) = (k.sqrt(), u.sqrt());
    let (mut p0, mut p1) = ([0.0; MAXP + 2], [0.0; MAXP + 2]);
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
                            let (s20, s2g) = (s2(c0), s2(c));
                            let tau0 = c - D / 2.0;
                            let tau_a2 = (c - D / 2.0) * s2g - c * ds2(c);
                            let kern = wt * gd / D;
                            sonine_all(M, c0, n, &mut p0);
                            sonine_all(M, c0p, n, &mut p1);
                            for i in 0..n {
                                let b = kern * (v0p[2] * p1[i] - v0[2] * p0[i]);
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

/// `E[h(y)]`, `y = c^2 ~ Gamma(3/2, 1)`.
fn gamma_mean(h: impl Fn(f64) -> f64) -> f64 {
    // y = t^2: y^(1/2) e^(-y) dy = 2 t^2 e^(-t^2) dt (smooth at 0); Gamma(3/2) = sqrt(pi)/2
    integrate(|t| 2.0 * t * t * (-t * t).exp() * h(t * t), 0.0, 10.0, 240) / (0.5 * PI.sqrt())
}

/// One species' first-order problem at order `N` in residual form `sum_j M_ij A_j + src_i = 0`.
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

/// The state of one species in [`blocks`].
struct Species {
    /// `x = chi/mu` (1 for the gas).
    x: f64,
    /// `(1 + alpha0)/(1 + mu)`.
    beta: f64,
    /// `K = n sigma_bar^2 Omega_d g0`.
    k0: f64,
    /// `sigma_bar = (1 + omega)/2`.
    sbar: f64,
    /// Own cumulant (`a0`, or `a2` for the gas).
    a0: f64,
    /// `d ln g0/d ln phi`.
    dlng0: f64,
    /// `d ln chi/d ln phi`.
    dlnchi: f64,
    /// `chi d a0/d chi`.
    chi_da0: f64,
}

/// Shared state: gas cumulant, noise, equation of state.
struct State {
    a2: f64,
    xi2: f64,
    p_star: f64,
    phi_dp_star: f64,
}

fn blocks(order: usize, sp: &Species, st: &State) -> Result<Blocks> {
    let n = order + 1;
    let el = collision_elements(Dimension::Three, sp.x, sp.beta, order)?;
    let sq = ((1.0 + sp.x) / (2.0 * PI)).sqrt();
    let (nn, nt) = nonlocal_sonine(sp.x, sp.beta, order);
    let (x, a0, a2) = (sp.x, sp.a0, st.a2);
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
                let (_, dp, ddp) = sonine_d(M, i, y);
                sonine(M, j as i64, y) * 2.0 * y * ((D + 2.0) * dp + 2.0 * y * ddp)
            }) / D;
            mm[i][j] = sp.k0 * sq / D * rl + 0.5 * st.xi2 * fp;
            tt[i][j] = sp.k0 * sq / D * rt;
        }
        let w0 = |y: f64| 1.0 + a0 * s2(y);
        let si = |y: f64| sonine(M, i as i64, y);
        let mi = gamma_mean(|y| 2.0 * y * si(y) * w0(y));
        let mt = gamma_mean(|y| {
            let (s, ds, _) = sonine_d(M, i, y);
            2.0 * y * (s + y * ds) * w0(y)
        });
        let ma = gamma_mean(|y| 2.0 * y * si(y) * s2(y));
        let di = gamma_mean(|y| {
            let (s, ds, _) = sonine_d(M, i, y);
            (D * s + 2.0 * y * ds) * w0(y)
        });
        let nni = nn[i][0] + a0 * nn[i][1] + a2 * nn[i][2];
        let nti = nt[i][0] + a0 * nt[i][1] + a2 * nt[i][2];
        let pp = st.p_star + st.phi_dp_star;
        src[0][i] = -x * mi / D;
        src[1][i] = -(x * mt * sp.dlnchi + x * ma * sp.chi_da0 * sp.dlnchi - pp * di) / D
            + sp.sbar * sp.k0 * nni * (1.0 + 0.5 * sp.dlng0);
        src[2][i] = -(x * mt - st.p_star * di) / D + sp.sbar * sp.k0 * nti;
        flux[i] = gamma_mean(|y| 2.0 * y * si(y)) / D;
    }
    Ok(Blocks {
        m: mm,
        t: tt,
        src,
        flux,
    })
}

fn singular(mech: &Mechanics, phi: f64, order: usize) -> crate::TheoryError {
    crate::TheoryError::NoSolution {
        what: format!("Enskog-Lorentz first-order solution at Sonine order N = {order}"),
        reason: format!(
            "singular collision matrix (alpha = {}, alpha0 = {}, mu = {}, omega = {}, phi = {phi})",
            mech.alpha, mech.impurity.alpha0, mech.impurity.mu, mech.impurity.omega
        ),
    }
}

/// Case I tracer diffusion coefficients and `Lambda` (`chi = chi_I(phi)`) at Sonine order `N`:
/// the same quantities, units and sign conventions as [`super::diffusion_coefficients`], from
/// the raw mass-flux coefficients `(J_n0, J_n, J_T)` of the order-`N` solution.
///
/// Errors: `d != 3` (the non-local cubature is written for spheres), `order` outside
/// `[MIN_ORDER, MAX_ORDER]`, `phi` outside `(0, 0.5)`, invalid mechanics (each named);
/// a singular collision matrix ([`crate::TheoryError::NoSolution`]).
pub fn diffusion_coefficients(
    mech: &Mechanics,
    phi: f64,
    order: usize,
) -> Result<EnskogTracerDiffusion> {
    const FS: CumulantCorrection = CumulantCorrection::FirstSonine;
    mech.validate()?;
    if mech.d != Dimension::Three {
        return Err(CoreError::out_of_range(
            "d",
            mech.d.get(),
            "3 (the arbitrary-order Enskog solution is written for spheres; disks have the \
             levels first, modified and second)",
        )
        .into());
    }
    check_order(order)?;
    let ratio = temperature_ratio_white_noise_state(mech, phi, FS)?;
    // state quantities (chi, a0, a2, xi^2, EOS, contact values) of the closed-form code
    let sol = first_order_solution(
        mech,
        phi,
        ratio,
        EnskogSonine::Tracer(SonineApproximation::Second),
        FS,
    )?;
    let ds = sol.gas;
    let n_dens = 6.0 * phi / PI;
    let omega_d = 4.0 * PI;
    let imp = mech.impurity;
    let st = State {
        a2: sol.a2,
        xi2: sol.xi2,
        p_star: ds.p_star,
        phi_dp_star: ds.phi_dp_star,
    };
    // the gas: x = 1, beta = (1 + alpha)/2, own cumulant a2, sigma_bar = 1, g0 = g, chi fixed
    let gas = Species {
        x: 1.0,
        beta: 0.5 * (1.0 + mech.alpha),
        k0: n_dens * omega_d * ds.g,
        sbar: 1.0,
        a0: sol.a2,
        dlng0: ds.dlng,
        dlnchi: 0.0,
        chi_da0: 0.0,
    };
    let gb = blocks(order, &gas, &st)?;
    // gas rows and columns 1..N: sum_l (M + T)_il b_l + src_i = 0
    let ng = order;
    let mut gm = vec![vec![0.0; ng]; ng];
    for i in 0..ng {
        for l in 0..ng {
            gm[i][l] = gb.m[i + 1][l + 1] + gb.t[i + 1][l + 1];
        }
    }
    let mut b = [vec![0.0; order + 1], vec![0.0; order + 1]];
    for (q, k) in [1usize, 2].into_iter().enumerate() {
        // the gas's grad ln n source is the impurity's grad ln n0 plus grad ln n parts
        let r: Vec<f64> = (0..ng)
            .map(|i| {
                if k == 1 {
                    -(gb.src[0][i + 1] + gb.src[1][i + 1])
                } else {
                    -gb.src[k][i + 1]
                }
            })
            .collect();
        let s = solve(gm.clone(), r).ok_or_else(|| singular(mech, phi, order))?;
        b[q][1..].copy_from_slice(&s);
    }
    let sbar = 0.5 * (1.0 + imp.omega);
    let impurity = Species {
        x: sol.x,
        beta: (1.0 + imp.alpha0) / (1.0 + imp.mu),
        k0: n_dens * sbar * sbar * omega_d * ds.g0,
        sbar,
        a0: sol.a0,
        dlng0: ds.dlng0,
        dlnchi: ratio.dlnchi_dlnphi,
        chi_da0: sol.da0_dchi * ratio.chi,
    };
    let ib = blocks(order, &impurity, &st)?;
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
        let a = solve(ib.m.clone(), r).ok_or_else(|| singular(mech, phi, order))?;
        j[k] = imp.mu * sol.x * (0..n).map(|q| a[q] * ib.flux[q]).sum::<f64>();
    }
    super::coefficients_from_mass_flux(mech, phi, &sol, ratio, j)
}

/// Case I `Lambda(Xi, chi_I(phi), phi)` at Sonine order `N` ([`diffusion_coefficients`]).
///
/// Errors: as [`diffusion_coefficients`].
pub fn thermal_diffusion_factor(mech: &Mechanics, phi: f64, order: usize) -> Result<f64> {
    Ok(diffusion_coefficients(mech, phi, order)?.lambda)
}

/// All marginal mass ratios (`Lambda = 0`) at `(alpha, alpha0, omega, phi)`, spheres, Case I,
/// at Sonine order `N`: the scan and Brent refinement of [`super::marginal_mass_ratios`] on
/// [`thermal_diffusion_factor`]. About `scan_points + 20` evaluations per root.
///
/// Errors: as [`diffusion_coefficients`] and [`super::marginal_mass_ratios`].
pub fn marginal_mass_ratios(
    alpha: f64,
    alpha0: f64,
    omega: f64,
    phi: f64,
    order: usize,
    search: MarginalSearch,
) -> Result<Vec<f64>> {
    check_order(order)?;
    super::mass_ratio_roots(
        Dimension::Three,
        alpha,
        alpha0,
        omega,
        phi,
        search,
        &|m: &Mechanics| thermal_diffusion_factor(m, phi, order),
    )
}
