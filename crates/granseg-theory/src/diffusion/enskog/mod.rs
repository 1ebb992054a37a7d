//! Enskog-Lorentz theory of an impurity (tracer) in the moderately dense granular gas heated by
//! a white-noise thermostat (Case I), `d = 2` and `3`: tracer diffusion coefficients at three
//! Sonine levels, the thermal diffusion factor `Lambda(Xi, chi, phi)` in the bulk of the slab and
//! the marginal segregation curve `Lambda = 0` (the paper's Fig. 4; Garzo and Vega Reyes 2012,
//! PRE 85, 021308, re-derived here).
//!
//! # Kinetic equation
//! The impurity distribution `f0` obeys, with the same noise covariance `xi^2` as the gas
//! (`m xi^2 = T zeta` locally),
//! `d_t f0 + v.grad f0 - (xi^2/2) Lap_v f0 = J_EL[f0, f]`, where the Enskog-Lorentz operator
//! takes the gas partner at `r + sigma_bar s` and the contact value `g0` at the midpoint
//! `r + sigma_bar s/2`:
//! `int psi J_EL = sigma_bar^(d-1) int dv1 dv2 ds Theta(s.g)(s.g) g0(r + sigma_bar s/2)
//! f0(r, v1) f(r + sigma_bar s, v2) [psi(v1') - psi(v1)]`.
//!
//! # First order (Chapman-Enskog)
//! `f0^(1) = f0_M w sum_j P_j(c0^2) V0.A_j` (trial weight `w = 1`, or `1 + a0 S2(c0^2)` for
//! the modified level), projected on `psi_i = V0 P_i(c0^2)`:
//! $$ \sum_j\big[K_0 L_{ij} + F_{ij}\big]A_j = S^{\rm kin}_i + \bar\sigma K_0\big[N^n_i(1+\tfrac12
//!    \partial_{\ln n}\ln g_0)\nabla\ln n + N^T_i\nabla\ln T\big] + K_0\sum_j T_{ij}B_j, $$
//! `K0 = n sigma_bar^(d-1) Omega_d g0`; `L`, `T`, `N^n`, `N^T` are the closed-form elements of
//! [`elements`] (`N`: the gradient expansion of the partner's density/temperature and of `g0`,
//! the collisional-transfer source); `F_ij` is the Fokker-Planck term
//! `-(xi^2/2) int f0^(1) Lap_v psi_i`; `S^kin_i` comes from `-(D_t^(1) + V.grad) f0^(0)` with the
//! dense Euler equations (`grad p` with the Enskog `p`), including `grad chi(phi)` and
//! `grad a0`; `B_j` is the gas's first-order heat-flux distribution `f_M w sum_j P_j(c^2) V.B_j`
//! (the "thermal force"). The mass flux is purely kinetic, `j0 = m0 int V0 f0^(1)`.
//!
//! # Sonine levels ([`SonineApproximation`], the same three as the dilute theory of [`super`])
//! * `FirstStandard`: `f0^(1)` on `{V0, V0 S(c0^2)}` with Maxwellian weight; gas `f^(1)` =
//!   the kinetic heat-flux distribution of [`crate::gas::enskog_transport`] (`lambda_k*`, `mu_k*`).
//! * `FirstModified`: the same two polynomials with the reference weight `1 + a0 S2(c0^2)`; gas
//!   `f^(1)` with weight `1 + a2 S2(c^2)` (orthogonalised to carry no mass), solved here from
//!   the same elements for an impurity identical to the gas.
//! * `Second`: `{V0, V0 S, V0 S^(2)}` (Maxwellian weight); gas `f^(1)` on `{V S, V S^(2)}`,
//!   solved here likewise.
//!
//! At every level the gas's `f^(1)` lies in the impurity's trial space and solves the
//! impurity's projected equations for a mechanically identical impurity, so `Lambda = 0` exactly
//! (round-off) for `mu = omega = 1`, `alpha0 = alpha`, at every `phi`.
//!
//! # Bulk of the slab
//! `j0 = 0` and uniform `p = n T p*(phi)`: `d ln n = -d ln T/(1 + d ln p*/d ln phi)`, and
//! `Lambda = -d ln(n0/n)/d ln T`. With `j0/n0 = J_n0 grad ln n0 + J_n grad ln n + J_T grad ln T`
//! and `r = 1/(1 + d ln p*/d ln phi)`: `-mu D0 = J_n0`, `-mu Dp = r (J_n0 + J_n)`,
//! `-mu DT = J_T - r (J_n0 + J_n)` (times `nu`), and `Lambda = DT/D0 = -[(r J_n - J_T)/J_n0 + r]`.
//!
//! Units: `m = sigma = T = 1` in the elements; reduced coefficients use `nu = p/eta0` with the
//! Enskog pressure. Derivations: `docs/derivations/enskog_tracer_first_order.md`,
//! `docs/derivations/enskog_tracer_collision_elements.md`,
//! `docs/derivations/enskog_tracer_temperature_ratio.md`.

#![allow(clippy::needless_range_loop)] // index-heavy small linear algebra

pub mod elements;
pub mod sonine_order;
mod temperature;

pub use temperature::{
    DenseGas, TemperatureRatio, impurity_contact_value_log_derivative, impurity_cooling_rate,
    temperature_ratio_white_noise, temperature_ratio_white_noise_state,
};

use self::elements::{CollisionElements, collision_elements, kinetic_moments};
use self::temperature::number_density;
use super::SonineApproximation;
use crate::error::{Result, TheoryError};
use crate::gas::cooling::a2_white_noise;
use crate::gas::cooling::cooling_rate as gas_cooling_rate;
use crate::gas::enskog_transport::ns_transport;
use crate::gas::transport::CumulantCorrection;
use crate::gas::units::{eta0, lambda0};
use crate::impurity::a0_raw;
use granseg_core::numerics::{brent, sign_changes};
use granseg_core::{CoreError, Dimension, Impurity, Mechanics};

/// Level of the first-order solution.
///
/// [`EnskogSonine::Tracer`] are the three levels of the dilute theory (PHYSICS.md section 7:
/// the impurity's `V0 S` term is kept together with the gas's thermal force); these are the
/// physical levels and [`EnskogSonine::ALL`].
/// [`EnskogSonine::VelocityOnly`] is the one-polynomial truncation `f0^(1) = f0_M w V0.A_0`,
/// which must then also drop the thermal force (keeping it without the impurity's own `V0 S`
/// term breaks the identical-impurity check). It satisfies `Lambda = 0` for an identical
/// impurity exactly, but its `Lambda` vanishes identically in the dilute limit (the pitfall of
/// PHYSICS.md section 7), so at finite `phi` it only contains the effects of the nonlocal
/// (collisional-transfer) source and of `chi(phi)`; the weight does not change `Lambda` at this
/// level. Provided for comparison (it shows how far a truncation that ignores the heat-flux
/// coupling is from the three consistent levels), not as a prediction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnskogSonine {
    /// One of the dilute module's levels (`{V0, V0 S}` or `{V0, V0 S, V0 S^(2)}` plus thermal force).
    Tracer(SonineApproximation),
    /// `f0^(1) = f0_M V0.A_0` (`modified = false`, Maxwellian weight) or
    /// `f0_M (1 + a0 S2) V0.A_0` (`modified = true`); no thermal force.
    VelocityOnly {
        /// Weight `1 + a0 S2(c0^2)` instead of 1.
        modified: bool,
    },
}

impl From<SonineApproximation> for EnskogSonine {
    fn from(s: SonineApproximation) -> Self {
        EnskogSonine::Tracer(s)
    }
}

impl EnskogSonine {
    /// The three consistent levels of the dilute theory.
    pub const ALL: [EnskogSonine; 3] = [
        EnskogSonine::Tracer(SonineApproximation::FirstStandard),
        EnskogSonine::Tracer(SonineApproximation::FirstModified),
        EnskogSonine::Tracer(SonineApproximation::Second),
    ];

    /// The five levels: velocity-only standard and modified, then the three of [`Self::ALL`].
    pub const ALL_WITH_VELOCITY_ONLY: [EnskogSonine; 5] = [
        EnskogSonine::VelocityOnly { modified: false },
        EnskogSonine::VelocityOnly { modified: true },
        EnskogSonine::Tracer(SonineApproximation::FirstStandard),
        EnskogSonine::Tracer(SonineApproximation::FirstModified),
        EnskogSonine::Tracer(SonineApproximation::Second),
    ];

    fn n_impurity(self) -> usize {
        match self {
            EnskogSonine::Tracer(s) => s.n_impurity(),
            EnskogSonine::VelocityOnly { .. } => 1,
        }
    }

    fn modified(self) -> bool {
        match self {
            EnskogSonine::Tracer(s) => s.modified(),
            EnskogSonine::VelocityOnly { modified } => modified,
        }
    }
}

/// The Enskog-Lorentz tracer diffusion coefficients and the thermal diffusion factor at one
/// state.
///
/// Mass flux in the convention of the dilute theory ([`super::TracerDiffusion`]):
/// `j0 = -m0 n0 [D0 grad ln x0 + Dp grad ln p + DT grad ln T]`, `x0 = n0/n`, reduced
/// `D* = m nu D/T` with `nu = p/eta0` and the Enskog pressure `p = n T p*`. In the bulk of the
/// slab (`j0 = 0`, uniform `p`) `Lambda = DT/D0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EnskogTracerDiffusion {
    /// Dense-gas state (contact values, EOS).
    pub gas: DenseGas,
    /// Temperature ratio used and its density derivative.
    pub ratio: TemperatureRatio,
    /// Gas cumulant `a2`.
    pub a2: f64,
    /// Impurity cumulant `a0`.
    pub a0: f64,
    /// Raw mass-flux coefficients `(J_n0, J_n, J_T)` of
    /// `j0/n0 = J_n0 grad ln n0 + J_n grad ln n + J_T grad ln T` in units `m = sigma = T = 1`,
    /// `n = phi/V_d(1)`.
    pub mass_flux: [f64; 3],
    /// Tracer diffusion coefficient `D0*` (gradient of `ln x0`).
    pub d0: f64,
    /// Pressure diffusion coefficient `Dp*` (gradient of `ln p`).
    pub dp: f64,
    /// Thermal diffusion coefficient `DT*` (gradient of `ln T`).
    pub dt: f64,
    /// Thermal diffusion factor `Lambda = DT*/D0*` in the bulk (uniform pressure, `j0 = 0`).
    pub lambda: f64,
}

/// Gas first-order heat modes `b[j]` on the basis `w P_j(c^2) V` per unit `grad ln n` and
/// `grad ln T` (units `m = sigma = T = 1`).
#[derive(Debug, Clone, Copy)]
struct GasModes {
    b_n: [f64; 3],
    b_t: [f64; 3],
}

/// Everything the first-order solution needs at one state.
struct Setup {
    d: Dimension,
    n: f64,
    dense: DenseGas,
    a2: f64,
    /// `xi^2 = zeta` (gas cooling rate, absolute units).
    xi2: f64,
    /// Collision frequency scale of the gas `K = n Omega_d g`.
    k_gas: f64,
    gas_el: CollisionElements,
}

fn setup(
    d: Dimension,
    alpha: f64,
    phi: f64,
    omega: f64,
    cumulants: CumulantCorrection,
) -> Result<Setup> {
    let dense = DenseGas::new(d, alpha, phi, omega)?;
    let n = number_density(d, phi);
    let a2 = match cumulants {
        CumulantCorrection::Maxwellian => 0.0,
        CumulantCorrection::FirstSonine => a2_white_noise(d, alpha),
    };
    let gas_el = collision_elements(d, 1.0, 0.5 * (1.0 + alpha));
    let k_gas = n * d.solid_angle() * dense.g;
    // xi^2 = zeta (m = T = 1): g zeta*_B nu0, nu0 = n/eta0
    let xi2 = dense.g * gas_cooling_rate(d, alpha, a2) * n / eta0(d, 1.0, 1.0, 1.0);
    Ok(Setup {
        d,
        n,
        dense,
        a2,
        xi2,
        k_gas,
        gas_el,
    })
}

/// Effective matrices for a trial space: `lorentz_eff`, `thermal_eff`, `fp_eff`, `flux_eff`.
struct Effective {
    l: [[f64; 3]; 3],
    t: [[f64; 3]; 3],
    fp: [[f64; 3]; 3],
    flux: [f64; 3],
}

/// Combine pieces: impurity trial weight cumulant `aw` (0 unless modified), partner cumulant
/// `a2`, zeroth-order impurity cumulant `a0`, gas trial weight cumulant `ag` (0 unless modified).
fn effective(d: Dimension, e: &CollisionElements, aw: f64, a2: f64, a0: f64, ag: f64) -> Effective {
    let km = kinetic_moments(d);
    let mut out = Effective {
        l: [[0.0; 3]; 3],
        t: [[0.0; 3]; 3],
        fp: [[0.0; 3]; 3],
        flux: [0.0; 3],
    };
    for i in 0..3 {
        for j in 0..3 {
            let l = &e.lorentz[i][j];
            out.l[i][j] = l[0] + aw * l[1] + a2 * l[2];
            let t = &e.thermal[i][j];
            out.t[i][j] = t[0] + a0 * t[1] + ag * t[2];
            out.fp[i][j] = km.fp[i][j][0] + aw * km.fp[i][j][1];
        }
        out.flux[i] = km.flux[i][0] + aw * km.flux[i][1];
    }
    out
}

/// Solve the small dense system `m a = r` (Gaussian elimination with partial pivoting).
pub(crate) fn solve(mut m: Vec<Vec<f64>>, mut r: Vec<f64>) -> Option<Vec<f64>> {
    let n = r.len();
    for c in 0..n {
        let p = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[p][c] == 0.0 || !m[p][c].is_finite() {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        for k in c + 1..n {
            let f = m[k][c] / m[c][c];
            for j in c..n {
                m[k][j] -= f * m[c][j];
            }
            r[k] -= f * r[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|j| m[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / m[c][c];
    }
    Some(x)
}

/// The gas's own first-order heat-flux distribution at `level`, solved from the identical-impurity
/// elements (`x = 1`, `beta = (1+alpha)/2`, `a0 = a2`, `sigma_bar = 1`, `g0 = g`), on the trial
/// functions `t_j = w (P_j - kappa_j) V`, `kappa_j` such that `int V.t_j = 0`.
fn gas_modes_self_consistent(s: &Setup, level: SonineApproximation) -> Option<GasModes> {
    let d = s.d;
    let km = kinetic_moments(d);
    let a2 = s.a2;
    let aw = if level.modified() { a2 } else { 0.0 };
    let eff = effective(d, &s.gas_el, aw, a2, a2, aw);
    let idx: Vec<usize> = (1..level.n_impurity()).collect();
    let kappa = |j: usize| eff.flux[j] / eff.flux[0];
    let ds = &s.dense;
    let mut m = vec![vec![0.0; idx.len()]; idx.len()];
    let mut rn = vec![0.0; idx.len()];
    let mut rt = vec![0.0; idx.len()];
    for (r, &i) in idx.iter().enumerate() {
        for (c, &j) in idx.iter().enumerate() {
            let op =
                |jj: usize| s.k_gas * (eff.l[i][jj] - eff.t[i][jj]) - 0.5 * s.xi2 * eff.fp[i][jj];
            m[r][c] = op(j) - kappa(j) * op(0);
        }
        let mn = km.m_n[i][0] + a2 * km.m_n[i][1];
        let mt = km.m_t[i][0] + a2 * km.m_t[i][1];
        let dv = km.div[i][0] + a2 * km.div[i][1];
        let nn = s.gas_el.nonlocal_n[i][0]
            + a2 * (s.gas_el.nonlocal_n[i][1] + s.gas_el.nonlocal_n[i][2]);
        let nt = s.gas_el.nonlocal_t[i][0]
            + a2 * (s.gas_el.nonlocal_t[i][1] + s.gas_el.nonlocal_t[i][2]);
        let df = d.f();
        rn[r] =
            -(mn - (ds.p_star + ds.phi_dp_star) * dv) / df + s.k_gas * nn * (1.0 + 0.5 * ds.dlng);
        rt[r] = -(mt - ds.p_star * dv) / df + s.k_gas * nt;
    }
    let bn = solve(m.clone(), rn)?;
    let bt = solve(m, rt)?;
    let mut out = GasModes {
        b_n: [0.0; 3],
        b_t: [0.0; 3],
    };
    for (c, &j) in idx.iter().enumerate() {
        out.b_n[j] += bn[c];
        out.b_t[j] += bt[c];
        out.b_n[0] -= kappa(j) * bn[c];
        out.b_t[0] -= kappa(j) * bt[c];
    }
    Some(out)
}

/// The gas's kinetic heat-flux distribution of [`crate::gas::enskog_transport`]:
/// `b_1 = 2 q_k/((d+2) n)`, `q_k = -lambda0 (lambda_k* grad ln T + mu_k* grad ln n)` (`T = 1`).
fn gas_modes_standard(s: &Setup, alpha: f64, cumulants: CumulantCorrection) -> Result<GasModes> {
    let tr = ns_transport(s.d, alpha, s.dense.phi, cumulants)?;
    let l0 = lambda0(s.d, 1.0, 1.0, 1.0);
    let f = -2.0 * l0 / ((s.d.f() + 2.0) * s.n);
    Ok(GasModes {
        b_n: [0.0, f * tr.mu_k, 0.0],
        b_t: [0.0, f * tr.lambda_k, 0.0],
    })
}

/// Reduced kinetic heat-flux coefficients `(lambda_k*, mu_k*)` of the gas obtained from this
/// module's own first-Sonine solution for an impurity identical to the gas (a consistency check
/// against [`crate::gas::enskog_transport::ns_transport`]; first Sonine = one polynomial `V S`).
///
/// Errors: `phi` outside its range, invalid `alpha`.
pub fn gas_kinetic_heat_coefficients(
    d: Dimension,
    alpha: f64,
    phi: f64,
    cumulants: CumulantCorrection,
) -> Result<(f64, f64)> {
    let s = setup(d, alpha, phi, 1.0, cumulants)?;
    let modes =
        gas_modes_self_consistent(&s, SonineApproximation::FirstStandard).ok_or_else(|| {
            TheoryError::NoSolution {
                what: "gas heat-flux modes".into(),
                reason: "singular collision matrix".into(),
            }
        })?;
    let f = -2.0 * lambda0(d, 1.0, 1.0, 1.0) / ((d.f() + 2.0) * s.n);
    Ok((modes.b_t[1] / f, modes.b_n[1] / f))
}

/// The projected first-order Enskog-Lorentz problem at one state and its solution, piece by
/// piece, for independent checks (`tests/enskog_tracer_residual.rs`: Monte Carlo of the
/// non-local kinetic equation itself).
///
/// Index `[k]` is the gradient: `k = 0` `grad ln n0`, `1` `grad ln n`, `2` `grad ln T`; index
/// `[i]` the test function `psi_i = V0 P_i(c0^2)` (`i = 0, 1, 2`, also rows outside the trial
/// space `i >= n_impurity`, where the Galerkin residual need not vanish). Per unit `n0` and per
/// unit gradient, the `y` component of `int psi_i (...)` for gradients along `y`, units
/// `m = sigma = T = 1`. The equation solved (module doc) is, for `i < n_impurity`,
/// `kinetic + fokker_planck + lorentz + nonlocal + thermal_force = 0`, with
/// `kinetic = S^kin_i = -int psi_i [V0.grad + (grad p/rho).d_V0] f0^(0)/n0`,
/// `fokker_planck = (xi^2/2) int psi_i Lap_V0 f0^(1)/n0`,
/// `lorentz = g0 int psi_i J_BL[f0^(1), f^(0)]/n0 = -K0 sum_j L_ij A_j`,
/// `nonlocal = NL_i` (gradients of the partner's `f^(0)` at `r + sigma_bar s` and of `g0` at the
/// midpoint) and `thermal_force = g0 int psi_i J_BL[f0^(0), f^(1)]/n0 = K0 sum_j T_ij B_j`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FirstOrderSolution {
    /// Dense-gas state (contact values, EOS).
    pub gas: DenseGas,
    /// Temperature ratio and its density derivative.
    pub ratio: TemperatureRatio,
    /// `x = chi/mu` (impurity variance per component, `T = 1`).
    pub x: f64,
    /// Gas cumulant `a2` (independent of `phi` for the white-noise heated Enskog gas).
    pub a2: f64,
    /// Impurity cumulant `a0(chi)`.
    pub a0: f64,
    /// `d a0/d chi` (central difference).
    pub da0_dchi: f64,
    /// Cumulant of the impurity trial weight `w = 1 + aw S2(c0^2)` (`a0` at the modified level, else 0).
    pub impurity_weight_cumulant: f64,
    /// Cumulant of the gas trial weight `w_g = 1 + ag S2(c^2)` (`a2` at the modified level, else 0).
    pub gas_weight_cumulant: f64,
    /// Noise covariance `xi^2 = T zeta/m` (Enskog cooling rate of the gas, absolute units).
    pub xi2: f64,
    /// Number of impurity polynomials (trial functions `w P_j(c0^2) V0`, `j < n_impurity`).
    pub n_impurity: usize,
    /// `A[k][j]`: `f0^(1) = n0 phi0 w sum_j P_j(c0^2) V0.A_j`, `A_j = sum_k A[k][j] grad_k`.
    pub a: [[f64; 3]; 3],
    /// `B[k'][j]`, `k' = 0` `grad ln n`, `1` `grad ln T`: the gas's
    /// `f^(1) = n phi w_g sum_j P_j(c^2) V.B_j` (the `j = 0` entry carries the `kappa` shift).
    pub b: [[f64; 3]; 2],
    /// `S^kin[k][i]`.
    pub kinetic: [[f64; 3]; 3],
    /// Fokker-Planck term `[k][i]`.
    pub fokker_planck: [[f64; 3]; 3],
    /// Local Lorentz term `[k][i]`.
    pub lorentz: [[f64; 3]; 3],
    /// Non-local source `NL[k][i]`.
    pub nonlocal: [[f64; 3]; 3],
    /// Thermal force `[k][i]`.
    pub thermal_force: [[f64; 3]; 3],
    /// Raw mass-flux coefficients `(J_n0, J_n, J_T)` (as [`EnskogTracerDiffusion::mass_flux`]).
    pub mass_flux: [f64; 3],
    /// `mass_flux` split by source, `[k][q]`: the part of `J_k` driven by the kinetic source
    /// (`q = 0`), the non-local source (`1`) and the thermal force (`2`); the parts add up to
    /// `mass_flux[k]` (the system is linear).
    pub mass_flux_parts: [[f64; 3]; 3],
}

/// The first-order problem and its solution at one state ([`FirstOrderSolution`]), with a given
/// temperature ratio; [`diffusion_coefficients_with_ratio`] is built on it.
///
/// Errors: as [`diffusion_coefficients_with_ratio`].
pub fn first_order_solution(
    mech: &Mechanics,
    phi: f64,
    ratio: TemperatureRatio,
    level: impl Into<EnskogSonine>,
    cumulants: CumulantCorrection,
) -> Result<FirstOrderSolution> {
    mech.validate()?;
    if !(ratio.chi.is_finite() && ratio.chi > 0.0) {
        return Err(CoreError::out_of_range("chi", ratio.chi, "finite and > 0").into());
    }
    if !ratio.dlnchi_dlnphi.is_finite() {
        return Err(CoreError::out_of_range("dlnchi_dlnphi", ratio.dlnchi_dlnphi, "finite").into());
    }
    let d = mech.d;
    let imp = mech.impurity;
    let s = setup(d, mech.alpha, phi, imp.omega, cumulants)?;
    let singular = || TheoryError::NoSolution {
        what: "Enskog-Lorentz first-order solution".into(),
        reason: format!(
            "singular collision matrix (alpha = {}, alpha0 = {}, mu = {}, omega = {}, phi = {phi}, chi = {})",
            mech.alpha, imp.alpha0, imp.mu, imp.omega, ratio.chi
        ),
    };
    let level: EnskogSonine = level.into();
    let gas = match level {
        EnskogSonine::Tracer(SonineApproximation::FirstStandard) => {
            gas_modes_standard(&s, mech.alpha, cumulants)?
        }
        EnskogSonine::Tracer(lv) => gas_modes_self_consistent(&s, lv).ok_or_else(singular)?,
        EnskogSonine::VelocityOnly { .. } => GasModes {
            b_n: [0.0; 3],
            b_t: [0.0; 3],
        },
    };
    let chi = ratio.chi;
    let x = chi / imp.mu;
    let beta = (1.0 + imp.alpha0) / (1.0 + imp.mu);
    let e = collision_elements(d, x, beta);
    let a2 = s.a2;
    let (a0, da0_dchi) = match cumulants {
        CumulantCorrection::Maxwellian => (0.0, 0.0),
        CumulantCorrection::FirstSonine => {
            let h = 1e-6 * chi;
            (
                a0_raw(mech, chi, a2),
                (a0_raw(mech, chi + h, a2) - a0_raw(mech, chi - h, a2)) / (2.0 * h),
            )
        }
    };
    let aw = if level.modified() { a0 } else { 0.0 };
    let ag = if level.modified() { a2 } else { 0.0 };
    let eff = effective(d, &e, aw, a2, a0, ag);
    let km = kinetic_moments(d);
    let ds = &s.dense;
    let sbar = imp.contact_ratio();
    let k0 = s.n * sbar.powi(d.get() as i32 - 1) * d.solid_angle() * ds.g0;
    let df = d.f();
    let lchi = ratio.dlnchi_dlnphi;
    let nsz = level.n_impurity();
    let mut kin = [[0.0; 3]; 3];
    let mut nl = [[0.0; 3]; 3];
    let mut tfs = [[0.0; 3]; 3];
    for i in 0..3 {
        let mn = km.m_n[i][0] + a0 * km.m_n[i][1];
        let mt = km.m_t[i][0] + a0 * km.m_t[i][1];
        let dv = km.div[i][0] + a0 * km.div[i][1];
        let nn = e.nonlocal_n[i][0] + a0 * e.nonlocal_n[i][1] + a2 * e.nonlocal_n[i][2];
        let nt = e.nonlocal_t[i][0] + a0 * e.nonlocal_t[i][1] + a2 * e.nonlocal_t[i][2];
        let tf = |b: &[f64; 3]| (0..3).map(|j| eff.t[i][j] * b[j]).sum::<f64>();
        kin[0][i] = -x * mn / df;
        kin[1][i] = -(x * mt * lchi + x * km.m_n[i][1] * da0_dchi * chi * lchi
            - (ds.p_star + ds.phi_dp_star) * dv)
            / df;
        kin[2][i] = -(x * mt - ds.p_star * dv) / df;
        nl[1][i] = sbar * k0 * nn * (1.0 + 0.5 * ds.dlng0);
        nl[2][i] = sbar * k0 * nt;
        tfs[1][i] = k0 * tf(&gas.b_n);
        tfs[2][i] = k0 * tf(&gas.b_t);
    }
    let mut m = vec![vec![0.0; nsz]; nsz];
    for i in 0..nsz {
        for j in 0..nsz {
            m[i][j] = k0 * eff.l[i][j] - 0.5 * s.xi2 * eff.fp[i][j];
        }
    }
    let mut a = [[0.0; 3]; 3];
    for k in 0..3 {
        let rhs: Vec<f64> = (0..nsz).map(|i| kin[k][i] + nl[k][i] + tfs[k][i]).collect();
        let sol = solve(m.clone(), rhs).ok_or_else(singular)?;
        a[k][..nsz].copy_from_slice(&sol);
    }
    let mut lor = [[0.0; 3]; 3];
    let mut fpt = [[0.0; 3]; 3];
    for k in 0..3 {
        for i in 0..3 {
            lor[k][i] = -(0..nsz).map(|j| k0 * eff.l[i][j] * a[k][j]).sum::<f64>();
            fpt[k][i] = (0..nsz)
                .map(|j| 0.5 * s.xi2 * eff.fp[i][j] * a[k][j])
                .sum::<f64>();
        }
    }
    let flux = |k: usize| imp.mu * x * (0..nsz).map(|j| a[k][j] * eff.flux[j]).sum::<f64>();
    let mut parts = [[0.0; 3]; 3];
    for k in 0..3 {
        for (q, src) in [&kin, &nl, &tfs].into_iter().enumerate() {
            let sol = solve(m.clone(), src[k][..nsz].to_vec()).ok_or_else(singular)?;
            parts[k][q] = imp.mu * x * (0..nsz).map(|j| sol[j] * eff.flux[j]).sum::<f64>();
        }
    }
    Ok(FirstOrderSolution {
        gas: *ds,
        ratio,
        x,
        a2,
        a0,
        da0_dchi,
        impurity_weight_cumulant: aw,
        gas_weight_cumulant: ag,
        xi2: s.xi2,
        n_impurity: nsz,
        a,
        b: [gas.b_n, gas.b_t],
        kinetic: kin,
        fokker_planck: fpt,
        lorentz: lor,
        nonlocal: nl,
        thermal_force: tfs,
        mass_flux: [flux(0), flux(1), flux(2)],
        mass_flux_parts: parts,
    })
}

/// Tracer diffusion coefficients and `Lambda` of the Enskog-Lorentz impurity at volume fraction
/// `phi`, with a given temperature ratio (`chi`, `d ln chi/d ln phi`) - for example
/// [`temperature_ratio_white_noise_state`] (Case I) or a Case II `chi_II` with its derivative.
///
/// Errors: `phi` outside `(0, 0.5)` (spheres) / `(0, 0.65)` (disks), named; invalid mechanics or
/// `chi`; a singular collision matrix ([`TheoryError::NoSolution`]).
pub fn diffusion_coefficients_with_ratio(
    mech: &Mechanics,
    phi: f64,
    ratio: TemperatureRatio,
    level: impl Into<EnskogSonine>,
    cumulants: CumulantCorrection,
) -> Result<EnskogTracerDiffusion> {
    let sol = first_order_solution(mech, phi, ratio, level, cumulants)?;
    let j = sol.mass_flux;
    coefficients_from_mass_flux(mech, phi, &sol, ratio, j)
}

/// The reduced coefficients `D0*`, `D_p*`, `D_T*` and `Lambda = D_T*/D0*` from the raw
/// mass-flux coefficients `(J_n0, J_n, J_T)` of a first-order solution (the closed-form levels
/// or [`sonine_order`]): `grad ln n = r (grad ln p - grad ln T)`, `r = p*/(p* + phi dp*/dphi)`,
/// `D0* = -nu J_n0/mu`, `D_p* = -nu r (J_n0 + J_n)/mu`, `D_T* = -nu (J_T - r (J_n0 + J_n))/mu`,
/// `nu = n p*/eta0`. `sol` supplies the state (contact values, EOS, cumulants).
///
/// Errors: a non-finite `Lambda` ([`TheoryError::NoSolution`]).
pub(crate) fn coefficients_from_mass_flux(
    mech: &Mechanics,
    phi: f64,
    sol: &FirstOrderSolution,
    ratio: TemperatureRatio,
    mass_flux: [f64; 3],
) -> Result<EnskogTracerDiffusion> {
    let d = mech.d;
    let imp = mech.impurity;
    let ds = &sol.gas;
    let [j_n0, j_n, j_t] = mass_flux;
    let r = ds.p_star / (ds.p_star + ds.phi_dp_star);
    let nu = number_density(d, phi) * ds.p_star / eta0(d, 1.0, 1.0, 1.0);
    let d0 = -nu * j_n0 / imp.mu;
    let dp = -nu * (j_n0 + j_n) * r / imp.mu;
    let dt = -nu * (j_t - r * (j_n0 + j_n)) / imp.mu;
    let out = EnskogTracerDiffusion {
        gas: *ds,
        ratio,
        a2: sol.a2,
        a0: sol.a0,
        mass_flux,
        d0,
        dp,
        dt,
        lambda: dt / d0,
    };
    if out.lambda.is_finite() {
        Ok(out)
    } else {
        Err(TheoryError::NoSolution {
            what: "Enskog-Lorentz first-order solution".into(),
            reason: format!(
                "Lambda not finite (alpha = {}, alpha0 = {}, mu = {}, omega = {}, phi = {phi}, chi = {})",
                mech.alpha, imp.alpha0, imp.mu, imp.omega, ratio.chi
            ),
        })
    }
}

/// Case I tracer diffusion coefficients and `Lambda` with `chi = chi_I(phi)`
/// ([`temperature_ratio_white_noise_state`]).
///
/// Errors: as [`diffusion_coefficients_with_ratio`] and [`temperature_ratio_white_noise`].
pub fn diffusion_coefficients(
    mech: &Mechanics,
    phi: f64,
    level: impl Into<EnskogSonine>,
    cumulants: CumulantCorrection,
) -> Result<EnskogTracerDiffusion> {
    let ratio = temperature_ratio_white_noise_state(mech, phi, cumulants)?;
    diffusion_coefficients_with_ratio(mech, phi, ratio, level, cumulants)
}

/// Case I thermal diffusion factor `Lambda(Xi, chi_I(phi), phi)` in the bulk of the slab
/// (module doc). `Lambda > 0`: the impurity goes to the cold wall.
///
/// Errors: as [`diffusion_coefficients`].
pub fn thermal_diffusion_factor(
    mech: &Mechanics,
    phi: f64,
    level: impl Into<EnskogSonine>,
    cumulants: CumulantCorrection,
) -> Result<f64> {
    Ok(diffusion_coefficients(mech, phi, level, cumulants)?.lambda)
}

/// Options of the marginal-curve search in `mu`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MarginalSearch {
    /// Smallest `mu` scanned.
    pub mu_min: f64,
    /// Largest `mu` scanned.
    pub mu_max: f64,
    /// Number of geometric sub-intervals of the scan in `ln mu`.
    pub scan_points: usize,
}

impl Default for MarginalSearch {
    fn default() -> Self {
        MarginalSearch {
            mu_min: 1.0 / 64.0,
            mu_max: 64.0,
            scan_points: 48,
        }
    }
}

/// All mass ratios `mu` in `[mu_min, mu_max]` with `Lambda = 0` at `(d, alpha, alpha0, omega, phi)`
/// (Case I, `chi_I`), found by scanning `ln mu` on `scan_points` geometric sub-intervals for sign
/// changes ([`granseg_core::numerics::sign_changes`]; points where `Lambda` cannot be evaluated
/// are skipped) and refining each bracket with Brent's method in `ln mu` to `1e-12`.
/// Ascending order; empty if `Lambda` keeps its sign over the scanned range.
///
/// Errors: invalid parameters (named), `phi` outside its range.
#[allow(clippy::too_many_arguments)]
pub fn marginal_mass_ratios(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omega: f64,
    phi: f64,
    level: impl Into<EnskogSonine>,
    cumulants: CumulantCorrection,
    search: MarginalSearch,
) -> Result<Vec<f64>> {
    let level: EnskogSonine = level.into();
    mass_ratio_roots(d, alpha, alpha0, omega, phi, search, &|m: &Mechanics| {
        thermal_diffusion_factor(m, phi, level, cumulants)
    })
}

/// The roots in `mu` of `lambda(mechanics)` at `(d, alpha, alpha0, omega, phi)`: the scan and
/// Brent refinement described at [`marginal_mass_ratios`] (points where `lambda` fails are
/// skipped). Shared by the closed-form levels and [`sonine_order`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn mass_ratio_roots(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omega: f64,
    phi: f64,
    search: MarginalSearch,
    lambda: &dyn Fn(&Mechanics) -> Result<f64>,
) -> Result<Vec<f64>> {
    Mechanics::new(d.get(), alpha, alpha0, 1.0, omega)?;
    crate::gas::contact::check_volume_fraction(d, phi)?;
    if !(search.mu_min > 0.0 && search.mu_max > search.mu_min && search.mu_max.is_finite()) {
        return Err(CoreError::out_of_range(
            "mu range",
            format!("[{}, {}]", search.mu_min, search.mu_max),
            "0 < mu_min < mu_max finite",
        )
        .into());
    }
    if search.scan_points < 2 {
        return Err(CoreError::out_of_range("scan_points", search.scan_points, ">= 2").into());
    }
    let lam = |lnmu: f64| {
        let mech = Mechanics {
            d,
            alpha,
            impurity: Impurity {
                mu: lnmu.exp(),
                omega,
                alpha0,
            },
        };
        lambda(&mech).unwrap_or(f64::NAN)
    };
    let (l0, l1) = (search.mu_min.ln(), search.mu_max.ln());
    let brackets = sign_changes(lam, l0, l1, search.scan_points, false);
    let mut roots = Vec::new();
    for (a, b) in brackets {
        let r = brent("marginal mu (Lambda = 0)", lam, a, b, 1e-12)?;
        roots.push(r.exp());
    }
    Ok(roots)
}

/// The marginal mass ratio `mu` (`Lambda = 0`) closest to `mu = 1` in `ln mu` at
/// `(d, alpha, alpha0, omega, phi)` - the BNE/RBNE boundary of the paper's Fig. 4 - from
/// [`marginal_mass_ratios`].
///
/// Errors: as [`marginal_mass_ratios`]; [`TheoryError::NoSolution`] if no root lies in the range.
#[allow(clippy::too_many_arguments)]
pub fn marginal_mass_ratio(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omega: f64,
    phi: f64,
    level: impl Into<EnskogSonine>,
    cumulants: CumulantCorrection,
    search: MarginalSearch,
) -> Result<f64> {
    let level: EnskogSonine = level.into();
    let roots = marginal_mass_ratios(d, alpha, alpha0, omega, phi, level, cumulants, search)?;
    roots
        .into_iter()
        .min_by(|a, b| a.ln().abs().total_cmp(&b.ln().abs()))
        .ok_or_else(|| TheoryError::NoSolution {
            what: "marginal mass ratio".into(),
            reason: format!(
                "Lambda does not change sign for mu in [{}, {}] (omega = {omega}, phi = {phi})",
                search.mu_min, search.mu_max
            ),
        })
}

/// One point of the marginal curve: `omega` and the marginal `mu` at each requested level
/// (`None` where no root was found).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MarginalPoint {
    /// Diameter ratio.
    pub omega: f64,
    /// `(level, mu)` in the order of the `levels` argument of [`marginal_curve`].
    pub mu: Vec<(EnskogSonine, Option<f64>)>,
}

/// The marginal curve `Lambda = 0` in the `(omega, mu)` plane at `(d, alpha, alpha0, phi)` for
/// each `omega` of `omegas` and each level of `levels` (for example [`EnskogSonine::ALL`], or
/// `SonineApproximation::ALL` converted), from [`marginal_mass_ratio`].
///
/// Errors: invalid parameters (named); a level without a root at some `omega` is `None`.
#[allow(clippy::too_many_arguments)]
pub fn marginal_curve(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    phi: f64,
    omegas: &[f64],
    levels: &[EnskogSonine],
    cumulants: CumulantCorrection,
    search: MarginalSearch,
) -> Result<Vec<MarginalPoint>> {
    let mut out = Vec::with_capacity(omegas.len());
    for &omega in omegas {
        let mut mu = Vec::with_capacity(levels.len());
        for &level in levels {
            let r =
                match marginal_mass_ratio(d, alpha, alpha0, omega, phi, level, cumulants, search) {
                    Ok(m) => Some(m),
                    Err(TheoryError::NoSolution { .. }) => None,
                    Err(e) => return Err(e),
                };
            mu.push((level, r));
        }
        out.push(MarginalPoint { omega, mu });
    }
    Ok(out)
}
