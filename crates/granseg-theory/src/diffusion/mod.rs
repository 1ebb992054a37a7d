//! Navier-Stokes tracer diffusion of an impurity in the dilute white-noise heated granular
//! gas, the thermal diffusion factor `Lambda` and the marginal segregation curve `Lambda = 0`.
//!
//! # Model (Garzo and Vega Reyes 2012, PRE 85, 021308, dilute limit; derivation in
//! `docs/derivations/tracer_diffusion.md`)
//!
//! The impurity distribution obeys the Boltzmann-Lorentz equation with the white-noise
//! Fokker-Planck term `-(xi^2/2) lap_v f0`. Zeroth order: `f0^(0) = n0 f0_M [1 + a0 S2(c0^2)]`
//! at `T0 = chi T` with the local balance `m0 xi^2 = zeta0 T0` (so `d_t^(0) = 0`). First order,
//! vector part (`V = v - u`):
//! $$ -\tfrac{\xi^2}{2}\nabla_V^2 f_0^{(1)} - J_0[f_0^{(1)}, f^{(0)}]
//!    = -\Big(\mathbf V\cdot\nabla + \tfrac{\nabla p}{\rho}\cdot\partial_{\mathbf V}\Big) f_0^{(0)} +
//!    J_0[f_0^{(0)}, f^{(1)}], $$
//! where the last term is the "thermal force" of the gas's heat-flux distribution `f^(1)`.
//! The unknown is expanded as `f0^(1) = w0 f0_M V . sum_j c_j P_j(c0^2)`
//! (`P_0 = 1`, `P_1 = (d+2)/2 - c0^2`, `P_2` the next Sonine polynomial) and projected on
//! `V P_i` (Galerkin). The gas's `f^(1) = w f_M V . sum_l b_l P_l(c^2)` is obtained *at the
//! same Sonine order from the same collision elements* evaluated for an impurity identical to
//! the gas; at first Sonine it coincides with [`crate::gas::transport`] (`lambda*`, `mu*`,
//! checked in the tests). This is what makes `Lambda = 0` exact for an impurity identical to
//! the gas at every level (PHYSICS.md section 7).
//!
//! Levels ([`SonineApproximation`]): standard first Sonine (`P_0, P_1`, Maxwellian weight
//! `w0 = 1`; gas `P_1`), modified first Sonine (weight `w0 = 1 + a0 S2`, `w = 1 + a2 S2`, i.e.
//! expanded around the reference distribution including its cumulant), second Sonine
//! (`P_0, P_1, P_2`; gas `P_1, P_2`; Maxwellian weight). The reference state keeps the
//! cumulants `a2`, `a0` linearly ([`CumulantCorrection::FirstSonine`]) or drops them
//! ([`CumulantCorrection::Maxwellian`]).
//!
//! # Mass flux and `Lambda`
//!
//! With `x0 = n0/n` and reduced coefficients `D* = m nu D / T` (`nu = p/eta0`):
//! $$ \mathbf j_0 = -m_0 n_0\big[D_0\nabla\ln x_0 + D_p\nabla\ln p + D_T\nabla\ln T\big]. $$
//! In the bulk of the slab (`j0 = 0`, uniform pressure) `Lambda = -(d ln x0/dy)/(d ln T/dy)
//! = D_T/D_0`.
//!
//! # Enskog extension (issue 4)
//!
//! [`TracerOptions::phi`] is the volume fraction; only `phi = 0` is implemented here (the
//! Enskog-Lorentz version lives in [`enskog`], built on the same elements). The Enskog
//! version multiplies the collision elements by the contact value `chi_0(phi)`, adds the
//! collisional-transfer contributions to the sources and uses the dense equation of state in
//! the uniform-pressure condition; the element/source structure (`ElementSet`-like
//! assembly in this module) is where those terms go.

pub mod enskog;
mod moments;
pub mod sonine_order;

use crate::error::{Result, TheoryError};
use crate::gas::cooling::{a2_white_noise, cooling_rate as gas_cooling_rate};
use crate::gas::transport::CumulantCorrection;
use crate::impurity::{
    ImpurityZerothOrder, collision_prefactor, elements, temperature_ratio_white_noise, x_beta,
    zeroth_order_raw,
};
use granseg_core::error::check_restitution;
use granseg_core::numerics::{brent, sign_changes};
use granseg_core::{CoreError, Dimension, Impurity, Mechanics};
pub use moments::GaussianMoments;
use moments::{MOMENTS_D2, MOMENTS_D3};

/// Sonine approximation of the first-order distributions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SonineApproximation {
    /// Standard first Sonine: impurity `f0_M V (c_0 + c_1 P_1)`, gas `f_M V b_1 P_1`
    /// (Chapman and Cowling's first approximation to thermal diffusion).
    FirstStandard,
    /// Modified first Sonine: as [`Self::FirstStandard`] but with the Maxwellian weights
    /// replaced by the reference distributions `f0_M (1 + a0 S2)`, `f_M (1 + a2 S2)` (the gas
    /// polynomial shifted, `P_1 - eps a2`, to keep `int V f^(1) = 0`).
    FirstModified,
    /// Second Sonine: one more polynomial, impurity `f0_M V (c_0 + c_1 P_1 + c_2 P_2)`, gas
    /// `f_M V (b_1 P_1 + b_2 P_2)`.
    Second,
}

impl SonineApproximation {
    /// All levels, in order.
    pub const ALL: [SonineApproximation; 3] = [
        SonineApproximation::FirstStandard,
        SonineApproximation::FirstModified,
        SonineApproximation::Second,
    ];
    fn n_impurity(self) -> usize {
        match self {
            SonineApproximation::Second => 3,
            _ => 2,
        }
    }
    fn n_gas(self) -> usize {
        self.n_impurity() - 1
    }
    fn modified(self) -> bool {
        self == SonineApproximation::FirstModified
    }
}

/// Options of the tracer Chapman-Enskog solution.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TracerOptions {
    /// Sonine level.
    pub sonine: SonineApproximation,
    /// Whether the cumulants `a2` (gas) and `a0` (impurity) of the reference state are kept.
    pub cumulants: CumulantCorrection,
    /// Solid volume fraction; must be 0 (dilute) until the Enskog extension exists.
    pub phi: f64,
}

impl TracerOptions {
    /// Dilute, cumulants kept (first Sonine), at the given level.
    pub fn new(sonine: SonineApproximation) -> Self {
        TracerOptions {
            sonine,
            cumulants: CumulantCorrection::FirstSonine,
            phi: 0.0,
        }
    }
    /// Check `phi` (only the dilute limit `phi = 0` is implemented).
    pub fn validate(&self) -> Result<()> {
        if self.phi == 0.0 {
            Ok(())
        } else {
            Err(CoreError::out_of_range(
                "phi",
                self.phi,
                "0 (dilute; the Enskog tracer theory is not implemented yet)",
            )
            .into())
        }
    }
}

impl Default for TracerOptions {
    fn default() -> Self {
        TracerOptions::new(SonineApproximation::Second)
    }
}

/// Assembled Galerkin quantities at one `(x, beta)` (reduced by `nu`).
#[derive(Debug, Clone, Copy, Default)]
struct ElementSet {
    /// `-<psi_i, J0[trial_j, f^(0)]> + <psi_i, FP trial_j>`.
    m: [[f64; 3]; 3],
    /// `<psi_i, J0[f0^(0), gas trial_l]>` (thermal force).
    tf: [[f64; 3]; 3],
    src_n0: [f64; 3],
    src_t: [f64; 3],
    src_p: [f64; 3],
    flux: [f64; 3],
}

/// The Gaussian moments (sources, Fokker-Planck matrix, flux and heat-flux moments) of
/// dimension `d`; in reduced units (`T = m = 1`) the `src_n0`, `src_t` and `flux` entries are
/// multiplied by `x = chi/mu`, the Fokker-Planck ones by `-(xi^2/nu)/2 = -zeta0* x/2`.
pub fn gaussian_moments(d: Dimension) -> &'static GaussianMoments {
    gaussian(d)
}

fn gaussian(d: Dimension) -> &'static GaussianMoments {
    match d {
        Dimension::Two => &MOMENTS_D2,
        Dimension::Three => &MOMENTS_D3,
    }
}

#[allow(clippy::too_many_arguments)]
fn element_set(
    d: Dimension,
    x: f64,
    beta: f64,
    pref: f64,
    a0: f64,
    a2: f64,
    zeta0: f64,
    modified: bool,
    n: usize,
) -> ElementSet {
    let mut lor = [[[0.0; 3]; 3]; 3];
    let mut tf = [[[0.0; 3]; 3]; 3];
    match d {
        Dimension::Two => elements::vector_partial_d2(x, beta, n, modified, &mut lor, &mut tf),
        Dimension::Three => elements::vector_partial_d3(x, beta, n, modified, &mut lor, &mut tf),
    }
    let g = gaussian(d);
    let (w, wg) = if modified { (a0, a2) } else { (0.0, 0.0) };
    let s = pref * (1.0 + x).sqrt();
    let xi2 = zeta0 * x; // xi^2/nu in units T/m
    let mut e = ElementSet::default();
    for i in 0..3 {
        for j in 0..3 {
            let l = &lor[i][j];
            let fp = &g.fp[i][j];
            e.m[i][j] = -s * (l[0] + w * l[1] + a2 * l[2]) - 0.5 * xi2 * (fp[0] + w * fp[1]);
            let t = &tf[i][j];
            e.tf[i][j] = s * (t[0] + a0 * t[1] + wg * t[2]);
        }
        e.src_n0[i] = x * (g.src_n0[i][0] + a0 * g.src_n0[i][1]);
        e.src_t[i] = x * (g.src_t[i][0] + a0 * g.src_t[i][1]);
        e.src_p[i] = g.src_p[i][0] + a0 * g.src_p[i][1];
        e.flux[i] = x * (g.flux[i][0] + w * g.flux[i][1]);
    }
    e
}

/// Solve the `n x n` system `a c = r` for `k` right-hand sides (Gaussian elimination with
/// partial pivoting); `None` if singular or non-finite.
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
fn solve(mut a: [[f64; 3]; 3], mut r: [[f64; 3]; 3], n: usize, k: usize) -> Option<[[f64; 3]; 3]> {
    for col in 0..n {
        let mut piv = col;
        for row in col + 1..n {
            if a[row][col].abs() > a[piv][col].abs() {
                piv = row;
            }
        }
        if !a[piv][col].is_finite() || a[piv][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, piv);
        for rr in r.iter_mut().take(k) {
            rr.swap(col, piv);
        }
        for row in col + 1..n {
            let f = a[row][col] / a[col][col];
            for c in col..n {
                a[row][c] -= f * a[col][c];
            }
            for rr in r.iter_mut().take(k) {
                rr[row] -= f * rr[col];
            }
        }
    }
    let mut out = [[0.0; 3]; 3];
    for (rr, o) in r.iter().zip(out.iter_mut()).take(k) {
        for row in (0..n).rev() {
            let mut v = rr[row];
            for c in row + 1..n {
                v -= a[row][c] * o[c];
            }
            o[row] = v / a[row][row];
            if !o[row].is_finite() {
                return None;
            }
        }
    }
    Some(out)
}

/// The gas's first-order heat-flux distribution at a Sonine level, computed from the tracer
/// collision elements for an impurity identical to the gas:
/// `f^(1) = w f_M V . sum_l [g_T,l grad ln T + g_n,l grad ln n] P_l(c^2)` (coefficients reduced by
/// `1/nu`), and the implied reduced conductivities `lambda* = lambda/lambda0`,
/// `mu* = n mu/(T lambda0)` of `q = -lambda grad T - mu grad n`:
/// `lambda* = -(2(d-1)/(d^2(d+2))) sum_l g_T,l int (V^2/2) V^2 w f_M P_l`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GasHeatFlux {
    /// Dimension.
    pub d: Dimension,
    /// Gas restitution.
    pub alpha: f64,
    /// Options used.
    pub options: TracerOptions,
    /// Gas cumulant `a2` used (0 if Maxwellian).
    pub a2: f64,
    /// Reduced gas cooling rate `zeta*`.
    pub zeta: f64,
    /// Reduced thermal conductivity `lambda*` at this level.
    pub lambda: f64,
    /// Reduced density-gradient coefficient `mu*` at this level.
    pub mu: f64,
    coef_t: [f64; 3],
    coef_n: [f64; 3],
}

/// Build [`GasHeatFlux`] for a gas of restitution `alpha` (see the type's doc). Errors for
/// `alpha` outside `(0, 1]`, `phi != 0`, or a singular Galerkin system.
#[allow(clippy::needless_range_loop)]
pub fn gas_heat_flux(d: Dimension, alpha: f64, options: TracerOptions) -> Result<GasHeatFlux> {
    check_restitution("alpha", alpha)?;
    options.validate()?;
    let a2 = match options.cumulants {
        CumulantCorrection::Maxwellian => 0.0,
        CumulantCorrection::FirstSonine => a2_white_noise(d, alpha),
    };
    let zeta = gas_cooling_rate(d, alpha, a2);
    let beta = 0.5 * (1.0 + alpha);
    let modified = options.sonine.modified();
    let e = element_set(
        d,
        1.0,
        beta,
        collision_prefactor(d, 1.0),
        a2,
        a2,
        zeta,
        modified,
        options.sonine.n_impurity(),
    );
    let g = gaussian(d);
    let kg = options.sonine.n_gas();
    let eps = if modified { g.eps * a2 } else { 0.0 };
    let mut a = [[0.0; 3]; 3];
    let mut r = [[0.0; 3]; 3];
    for k in 0..kg {
        for l in 0..kg {
            let col = |j: usize| e.m[k + 1][j] - e.tf[k + 1][j];
            a[k][l] = col(l + 1) - if l == 0 { eps * col(0) } else { 0.0 };
        }
        r[0][k] = -(e.src_t[k + 1] + e.src_p[k + 1]);
        r[1][k] = -(e.src_n0[k + 1] + e.src_p[k + 1]);
    }
    let sol = solve(a, r, kg, 2).ok_or_else(|| TheoryError::NoSolution {
        what: "gas heat-flux distribution".into(),
        reason: format!("singular Galerkin system at alpha = {alpha}"),
    })?;
    let mut coef_t = [0.0; 3];
    let mut coef_n = [0.0; 3];
    coef_t[1..=kg].copy_from_slice(&sol[0][..kg]);
    coef_n[1..=kg].copy_from_slice(&sol[1][..kg]);
    coef_t[0] = -eps * coef_t[1];
    coef_n[0] = -eps * coef_n[1];
    let w = if modified { a2 } else { 0.0 };
    let dd = d.f();
    let fac = -2.0 * (dd - 1.0) / (dd * dd * (dd + 2.0));
    let heat = |c: &[f64; 3]| -> f64 {
        (0..3)
            .map(|l| c[l] * (g.heat[l][0] + w * g.heat[l][1]))
            .sum::<f64>()
    };
    Ok(GasHeatFlux {
        d,
        alpha,
        options,
        a2,
        zeta,
        lambda: fac * heat(&coef_t),
        mu: fac * heat(&coef_n),
        coef_t,
        coef_n,
    })
}

/// The three reduced Navier-Stokes tracer diffusion coefficients (`D* = m nu D/T`) of
/// `j0 = -m0 n0 [D0 grad ln x0 + Dp grad ln p + DT grad ln T]`, `x0 = n0/n`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TracerDiffusion {
    /// Tracer diffusion coefficient `D0*` (gradient of `ln x0`).
    pub d0: f64,
    /// Pressure diffusion coefficient `Dp*` (gradient of `ln p`).
    pub dp: f64,
    /// Thermal diffusion coefficient `DT*` (gradient of `ln T`).
    pub dt: f64,
    /// The zeroth-order state used (`chi`, `a2`, `a0`, `zeta0*`, `zeta*`).
    pub zeroth: ImpurityZerothOrder,
}

impl TracerDiffusion {
    /// `Lambda = DT/D0 = -(d ln x0/dy)/(d ln T/dy)` at zero impurity flux and uniform
    /// pressure (the bulk of the slab; PHYSICS.md section 3, seed Eq. 4).
    pub fn thermal_diffusion_factor(&self) -> f64 {
        self.dt / self.d0
    }
    /// The same coefficients in the basis `(grad ln n0, grad ln p, grad ln T)` (dilute,
    /// `grad ln n = grad ln p - grad ln T`): `(D0, Dp - D0, DT + D0)`.
    pub fn n0_basis(&self) -> (f64, f64, f64) {
        (self.d0, self.dp - self.d0, self.dt + self.d0)
    }
}

/// Tracer diffusion coefficients for a given temperature ratio `chi = T0/T` (an input: Case I
/// uses `chi_I`, Case II the Grad `chi_II`, or a measured value), see the module doc.
/// Errors: invalid mechanics, `chi` not finite and positive, `phi != 0`, singular systems.
pub fn tracer_diffusion(
    mech: &Mechanics,
    chi: f64,
    options: TracerOptions,
) -> Result<TracerDiffusion> {
    mech.validate()?;
    let gas = gas_heat_flux(mech.d, mech.alpha, options)?;
    tracer_diffusion_with_gas(&gas, &mech.impurity, chi)
}

/// As [`tracer_diffusion`], reusing a precomputed gas heat-flux distribution (fast path for
/// scans at fixed `d`, `alpha` and options).
pub fn tracer_diffusion_with_gas(
    gas: &GasHeatFlux,
    impurity: &Impurity,
    chi: f64,
) -> Result<TracerDiffusion> {
    impurity.validate()?;
    if !(chi.is_finite() && chi > 0.0) {
        return Err(CoreError::out_of_range("chi", chi, "finite and > 0").into());
    }
    let mech = Mechanics {
        d: gas.d,
        alpha: gas.alpha,
        impurity: *impurity,
    };
    let z = zeroth_order_raw(&mech, chi, gas.options.cumulants);
    let out = diffusion_raw(gas, &mech, z);
    match out {
        Some(t) if t.d0.is_finite() && t.dp.is_finite() && t.dt.is_finite() && t.d0 > 0.0 => Ok(t),
        _ => Err(TheoryError::NoSolution {
            what: "tracer diffusion coefficients".into(),
            reason: format!(
                "singular or non-physical Galerkin system (alpha = {}, alpha0 = {}, mu = {}, omega = {}, chi = {chi})",
                gas.alpha, impurity.alpha0, impurity.mu, impurity.omega
            ),
        }),
    }
}

#[allow(clippy::needless_range_loop)]
fn diffusion_raw(
    gas: &GasHeatFlux,
    mech: &Mechanics,
    z: ImpurityZerothOrder,
) -> Option<TracerDiffusion> {
    let imp = &mech.impurity;
    let (x, beta) = x_beta(imp.mu, imp.alpha0, z.chi);
    let sonine = gas.options.sonine;
    let e = element_set(
        mech.d,
        x,
        beta,
        collision_prefactor(mech.d, imp.omega),
        z.a0,
        z.a2,
        z.zeta0,
        sonine.modified(),
        sonine.n_impurity(),
    );
    let k = sonine.n_impurity();
    let mut r = [[0.0; 3]; 3];
    for i in 0..k {
        let mut tf_t = 0.0;
        let mut tf_n = 0.0;
        for l in 0..3 {
            tf_t += e.tf[i][l] * gas.coef_t[l];
            tf_n += e.tf[i][l] * gas.coef_n[l];
        }
        r[0][i] = -e.src_n0[i];
        r[1][i] = -e.src_t[i] + tf_t - tf_n;
        r[2][i] = -e.src_p[i] + tf_n;
    }
    let c = solve(e.m, r, k, 3)?;
    let dcoef = |cc: &[f64; 3]| -> f64 { -(0..k).map(|j| cc[j] * e.flux[j]).sum::<f64>() };
    let (dn0, dt, dp) = (dcoef(&c[0]), dcoef(&c[1]), dcoef(&c[2]));
    Some(TracerDiffusion {
        d0: dn0,
        dp: dp + dn0,
        dt: dt - dn0,
        zeroth: z,
    })
}

/// Thermal diffusion factor `Lambda(Xi, chi) = DT*/D0*` for a given `chi` ([`tracer_diffusion`]).
/// `Lambda > 0`: the impurity accumulates at the cold wall.
pub fn thermal_diffusion_factor(mech: &Mechanics, chi: f64, options: TracerOptions) -> Result<f64> {
    Ok(tracer_diffusion(mech, chi, options)?.thermal_diffusion_factor())
}

/// A Case I prediction: `chi_I` and `Lambda(chi_I)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CaseIPrediction {
    /// `chi_I` from `chi zeta0* = mu zeta*` ([`temperature_ratio_white_noise`]).
    pub chi: f64,
    /// `Lambda(Xi, chi_I)`.
    pub lambda: f64,
}

/// Case I convenience: `chi = chi_I` ([`temperature_ratio_white_noise`] with the same cumulant
/// treatment as `options`) and `Lambda(Xi, chi_I)`.
pub fn thermal_diffusion_factor_case_i(
    mech: &Mechanics,
    options: TracerOptions,
) -> Result<CaseIPrediction> {
    let chi = temperature_ratio_white_noise(mech, options.cumulants)?;
    Ok(CaseIPrediction {
        chi,
        lambda: thermal_diffusion_factor(mech, chi, options)?,
    })
}

/// Roots `mu` of `Lambda = 0` at one `omega` of a marginal curve (empty when there is none in
/// the scanned range).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MarginalPoint {
    /// Diameter ratio `omega`.
    pub omega: f64,
    /// All roots `mu` in `[MU_MIN, MU_MAX]`, increasing.
    pub mu: Vec<f64>,
}

/// Lower end of the `mu` scan of [`marginal_curve`].
pub const MU_MIN: f64 = 1.0 / 20.0;
/// Upper end of the `mu` scan of [`marginal_curve`].
pub const MU_MAX: f64 = 20.0;
/// Number of geometric sub-intervals of the `mu` scan.
pub const MU_SCAN_INTERVALS: usize = 40;

/// Marginal segregation curve `Lambda(alpha, alpha0, mu, omega; chi(mu, omega)) = 0` in the
/// `(omega, mu)` plane: for each `omega`, `Lambda` is scanned on [`MU_SCAN_INTERVALS`]
/// geometric sub-intervals of `[MU_MIN, MU_MAX]`; each sign change is refined with Brent's
/// method (`granseg_core::numerics::brent`, relative tolerance `1e-12`). `chi` gives the
/// temperature ratio for each mechanics (Case I: [`temperature_ratio_white_noise`], Case II:
/// Grad's `chi_II`); its errors are propagated. Roots closer than the scan resolution (a
/// double root touching zero) can be missed; none is ever reported without a bracketing sign
/// change.
pub fn marginal_curve(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omegas: &[f64],
    options: TracerOptions,
    chi: &dyn Fn(&Mechanics) -> Result<f64>,
) -> Result<Vec<MarginalPoint>> {
    check_restitution("alpha", alpha)?;
    check_restitution("alpha0", alpha0)?;
    let gas = gas_heat_flux(d, alpha, options)?;
    marginal_roots(d, alpha, alpha0, omegas, &|m: &Mechanics| {
        let c = chi(m)?;
        Ok(tracer_diffusion_with_gas(&gas, &m.impurity, c)?.thermal_diffusion_factor())
    })
}

/// The roots `mu` of `lambda(mechanics(mu, omega)) = 0` for each `omega`: the scan and
/// refinement of [`marginal_curve`] (geometric scan of `[MU_MIN, MU_MAX]` on
/// [`MU_SCAN_INTERVALS`] sub-intervals, Brent to a relative `1e-12`), for any `Lambda` model
/// (e.g. [`sonine_order::marginal_curve`] at an arbitrary Sonine order). Errors of `lambda`
/// are propagated.
pub fn marginal_roots(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omegas: &[f64],
    lambda: &dyn Fn(&Mechanics) -> Result<f64>,
) -> Result<Vec<MarginalPoint>> {
    check_restitution("alpha", alpha)?;
    check_restitution("alpha0", alpha0)?;
    if omegas.is_empty() {
        return Err(CoreError::out_of_range("omega list", "[]", "a non-empty list").into());
    }
    let mut out = Vec::with_capacity(omegas.len());
    for &omega in omegas {
        let lam = |mu: f64| -> Result<f64> {
            let imp = Impurity::new(mu, omega, alpha0)?;
            lambda(&Mechanics {
                d,
                alpha,
                impurity: imp,
            })
        };
        Impurity::new(1.0, omega, alpha0)?;
        let mut err: Option<TheoryError> = None;
        let brackets = sign_changes(
            |mu| match lam(mu) {
                Ok(v) => v,
                Err(e) => {
                    err.get_or_insert(e);
                    f64::NAN
                }
            },
            MU_MIN,
            MU_MAX,
            MU_SCAN_INTERVALS,
            true,
        );
        if let Some(e) = err {
            return Err(e);
        }
        let mut mus = Vec::new();
        for (lo, hi) in brackets {
            let mut ierr: Option<TheoryError> = None;
            let root = brent(
                "mu on the marginal curve (Lambda = 0)",
                |mu| match lam(mu) {
                    Ok(v) => v,
                    Err(e) => {
                        ierr.get_or_insert(e);
                        f64::NAN
                    }
                },
                lo,
                hi,
                1e-12 * hi,
            );
            if let Some(e) = ierr {
                return Err(e);
            }
            mus.push(root?);
        }
        out.push(MarginalPoint { omega, mu: mus });
    }
    Ok(out)
}

/// Case I marginal curve: [`marginal_curve`] with `chi = chi_I`
/// ([`temperature_ratio_white_noise`], same cumulant treatment as `options`).
pub fn marginal_curve_case_i(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omegas: &[f64],
    options: TracerOptions,
) -> Result<Vec<MarginalPoint>> {
    let c = options.cumulants;
    marginal_curve(d, alpha, alpha0, omegas, options, &move |m: &Mechanics| {
        temperature_ratio_white_noise(m, c)
    })
}
