//! Navier-Stokes transport coefficients of the dilute monocomponent granular gas,
//! first Sonine approximation, `d = 2` (disks) and `d = 3` (spheres).
//!
//! Constitutive relations (first order in the gradients):
//! $$ P_{ij} = p\,\delta_{ij} - \eta\Big(\partial_i u_j + \partial_j u_i - \tfrac{2}{d}\delta_{ij}\nabla\cdot u\Big),
//!    \qquad \mathbf q = -\lambda\nabla T - \mu\nabla n. $$
//! Reduced coefficients: `eta* = eta/eta0`, `lambda* = lambda/lambda0`,
//! `mu* = n mu/(T lambda0)`, with the elastic first-Sonine values
//! `eta0 = (d+2) Gamma(d/2)/(8 pi^((d-1)/2)) sigma^(1-d) sqrt(m T)` and
//! `lambda0 = d(d+2)/(2(d-1)) eta0/m` ([`super::units`]); rates are reduced with
//! `nu = p/eta0 = nT/eta0`.
//!
//! Two reference (zeroth-order) states, chosen with [`ReferenceState`].
//!
//! **White-noise heated gas** ([`ReferenceState::WhiteNoise`], Case I of the paper): the gas is
//! heated by a white-noise (stochastic) thermostat, Fokker-Planck term `-(xi^2/2) d^2 f/dv^2`,
//! whose intensity balances the collisional cooling *locally at zeroth order*,
//! `m xi^2(n, T) = T zeta^(0)(n, T)` (Garzo and Montanero 2002, Physica A 313, 336). Then
//! `d_t^(0) T = 0`, the first-order Chapman-Enskog equation is
//! `(L - (xi^2/2) d^2/dv^2) f^(1) = -(d_t^(1) + V.grad) f^(0)`, and the Fokker-Planck term drops
//! out of the pressure-tensor and heat-flux moments (the velocity Laplacian of
//! `V_i V_j - V^2 delta_ij/d` vanishes, that of `(m V^2/2) V` is proportional to `V`, whose
//! first-order moment is zero). Result:
//! $$ \eta^* = \frac{1}{\nu_\eta^*},\qquad
//!    \lambda^* = \frac{d-1}{d}\,\frac{1+2a_2}{\nu_\kappa^*},\qquad
//!    \mu^* = \frac{d-1}{d}\,\frac{a_2}{\nu_\kappa^*}. $$
//!
//! **Homogeneous cooling state** ([`ReferenceState::Hcs`]; Brey, Dufty, Kim and Santos 1998,
//! PRE 58, 4638, in `d` dimensions as in Garzo and Dufty): `d_t^(0) T = -zeta T` adds `zeta` terms,
//! $$ \eta^* = \frac{1}{\nu_\eta^* - \zeta^*/2},\qquad
//!    \lambda^* = \frac{d-1}{d}\,\frac{1+2a_2}{\nu_\kappa^* - 2\zeta^*},\qquad
//!    \mu^* = \frac{\zeta^*\lambda^* + (d-1)a_2/d}{\nu_\kappa^* - 3\zeta^*/2}. $$
//!
//! The collision frequencies (first Sonine trial functions `f_M R_ij`, `f_M S V`, with the
//! linearised collision operator built on `f^(0) = f_M [1 + a2 S2(c^2)]`, linear in `a2`):
//! $$ \nu_\eta^* = \frac{3}{4d}\Big(1-\alpha+\frac{2d}{3}\Big)(1+\alpha)\Big(1-\frac{a_2}{32}\Big), $$
//! $$ \nu_\kappa^* = \frac{1+\alpha}{d}\Big[\frac{d-1}{2} + \frac{3(d+8)(1-\alpha)}{16} +
//!    \frac{4+5d-3(4-d)\alpha}{512}\,a_2\Big]. $$
//! With [`CumulantCorrection::Maxwellian`] `a2 = 0` everywhere (reference distribution,
//! collision frequencies, cooling rate); with [`CumulantCorrection::FirstSonine`] `a2` is the
//! cumulant of the reference state ([`super::cooling::a2`]). Elastic limit: `eta* = lambda* = 1`,
//! `mu* = 0` exactly. Derivation: `docs/derivations/gas_ns_transport.md`; the collision
//! frequencies are checked against an independent cubature of the collision integrals in
//! `tests/gas_collision_integrals.rs`.
//!
//! # First-order (heat-flux) distribution, for the tracer "thermal force"
//!
//! At first Sonine order the part of the gas's first-order distribution that is odd in the
//! peculiar velocity `V = v - u` and carries the heat flux is, for *both* reference states,
//! $$ f^{(1)}_q(\mathbf V) = f_M(V)\,\frac{2m}{(d+2)\,n T^2}
//!    \Big(\frac{m V^2}{2T} - \frac{d+2}{2}\Big)\,\mathbf V\cdot\mathbf q,\qquad
//!    \mathbf q = -\lambda\nabla T - \mu\nabla n, $$
//! `f_M = n (m/(2 pi T))^(d/2) exp(-m V^2/(2T))`. It carries no mass, momentum or energy and
//! its moment `int (m V^2/2) V f` is exactly `q`. In reduced form,
//! `q = -lambda0 [lambda* grad T + mu* (T/n) grad n]`. [`heat_flux_perturbation`] evaluates
//! `f^(1)_q / f_M`.

use super::cooling::{ReferenceState, a2, cooling_rate};
use crate::error::Result;
use granseg_core::Dimension;
use granseg_core::error::check_restitution;

/// Whether the fourth cumulant `a2` of the reference state is kept (linearly) in the
/// Navier-Stokes coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CumulantCorrection {
    /// `a2 = 0`: Maxwellian reference distribution, collision frequencies and cooling rate.
    Maxwellian,
    /// `a2` of the reference state (first Sonine) in `f^(0)`, in `nu_eta*`, `nu_kappa*` and
    /// `zeta*`, linearly.
    FirstSonine,
}

impl CumulantCorrection {
    /// The cumulant used: `0` or `a2(d, alpha, state)`.
    pub fn a2(self, d: Dimension, alpha: f64, state: ReferenceState) -> f64 {
        match self {
            CumulantCorrection::Maxwellian => 0.0,
            CumulantCorrection::FirstSonine => a2(d, alpha, state),
        }
    }
}

/// Reduced collision frequency of the shear viscosity, `nu_eta* = nu_eta/nu`,
/// `nu = nT/eta0`, first Sonine (trial function `f_M m(V_i V_j - V^2 delta_ij/d)`), linear in `a2`:
/// `nu_eta* = 3/(4d) (1 - alpha + 2d/3)(1 + alpha)(1 - a2/32)`.
///
/// Elastic value 1. Source: Garzo and Dufty (1999, d dimensions); derivation
/// `docs/derivations/gas_ns_transport.md`. No validation (building block).
pub fn shear_viscosity_collision_frequency(d: Dimension, alpha: f64, a2: f64) -> f64 {
    let x = d.f();
    3.0 / (4.0 * x) * (1.0 - alpha + 2.0 * x / 3.0) * (1.0 + alpha) * (1.0 - a2 / 32.0)
}

/// Reduced collision frequency of the heat flux, `nu_kappa* = nu_kappa/nu`, `nu = nT/eta0`,
/// first Sonine (trial function `f_M (m V^2/(2T) - (d+2)/2) V`), linear in `a2`:
/// `nu_kappa* = (1+alpha)/d [ (d-1)/2 + 3(d+8)(1-alpha)/16 + (4 + 5d - 3(4-d) alpha) a2/512 ]`.
///
/// Elastic value `(d-1)/d`. Source: Garzo and Dufty (1999), Garzo and Montanero (2002);
/// derivation `docs/derivations/gas_ns_transport.md`. No validation (building block).
pub fn heat_flux_collision_frequency(d: Dimension, alpha: f64, a2: f64) -> f64 {
    let x = d.f();
    (1.0 + alpha) / x
        * ((x - 1.0) / 2.0
            + 3.0 * (x + 8.0) * (1.0 - alpha) / 16.0
            + (4.0 + 5.0 * x - 3.0 * (4.0 - x) * alpha) * a2 / 512.0)
}

/// The reduced Navier-Stokes transport coefficients of the gas at one `(d, alpha)`,
/// together with the cumulant, cooling rate and collision frequencies they were built from.
/// All rates are in units of `nu = nT/eta0`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NsTransport {
    /// Fourth cumulant used (`0` for [`CumulantCorrection::Maxwellian`]).
    pub a2: f64,
    /// Reduced cooling rate `zeta* = (d+2)(1-alpha^2)/(4d) (1 + 3 a2/16)`.
    pub zeta: f64,
    /// Reduced shear-viscosity collision frequency `nu_eta*`.
    pub nu_eta: f64,
    /// Reduced heat-flux collision frequency `nu_kappa*`.
    pub nu_kappa: f64,
    /// Reduced shear viscosity `eta* = eta/eta0`.
    pub eta: f64,
    /// Reduced thermal conductivity `lambda* = lambda/lambda0`.
    pub lambda: f64,
    /// Reduced diffusive heat conductivity `mu* = n mu/(T lambda0)` (coefficient of `-grad n`
    /// in the heat flux).
    pub mu: f64,
}

/// All NS transport coefficients of the dilute gas, first Sonine, for the reference state
/// `state` and cumulant treatment `approx` (formulas in the module doc).
///
/// Errors: `alpha` outside `(0, 1]`.
pub fn ns_transport(
    d: Dimension,
    alpha: f64,
    state: ReferenceState,
    approx: CumulantCorrection,
) -> Result<NsTransport> {
    check_restitution("alpha", alpha)?;
    let x = d.f();
    let a2 = approx.a2(d, alpha, state);
    let zeta = cooling_rate(d, alpha, a2);
    let nu_eta = shear_viscosity_collision_frequency(d, alpha, a2);
    let nu_kappa = heat_flux_collision_frequency(d, alpha, a2);
    let k = (x - 1.0) / x;
    let (eta, lambda, mu) = match state {
        ReferenceState::WhiteNoise => (
            1.0 / nu_eta,
            k * (1.0 + 2.0 * a2) / nu_kappa,
            k * a2 / nu_kappa,
        ),
        ReferenceState::Hcs => {
            let lambda = k * (1.0 + 2.0 * a2) / (nu_kappa - 2.0 * zeta);
            let mu = (zeta * lambda + k * a2) / (nu_kappa - 1.5 * zeta);
            (1.0 / (nu_eta - 0.5 * zeta), lambda, mu)
        }
    };
    Ok(NsTransport {
        a2,
        zeta,
        nu_eta,
        nu_kappa,
        eta,
        lambda,
        mu,
    })
}

/// Reduced shear viscosity `eta* = eta/eta0`, first Sonine:
/// white-noise heated gas (local balance, GM02) `eta* = 1/nu_eta*`;
/// homogeneous cooling state (BDKS98) `eta* = 1/(nu_eta* - zeta*/2)`.
///
/// Errors: `alpha` outside `(0, 1]`.
pub fn shear_viscosity(
    d: Dimension,
    alpha: f64,
    state: ReferenceState,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, state, approx)?.eta)
}

/// Reduced thermal conductivity `lambda* = lambda/lambda0`, `lambda0 = d(d+2)/(2(d-1)) eta0/m`,
/// first Sonine: white-noise heated gas (Case I, GM02) `lambda* = (d-1)/d (1+2a2)/nu_kappa*`;
/// homogeneous cooling state (BDKS98) `lambda* = (d-1)/d (1+2a2)/(nu_kappa* - 2 zeta*)`.
/// The Case I value is the NS line of the paper's Fig. 5.
///
/// Errors: `alpha` outside `(0, 1]`.
pub fn thermal_conductivity(
    d: Dimension,
    alpha: f64,
    state: ReferenceState,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, state, approx)?.lambda)
}

/// Reduced diffusive heat conductivity `mu* = n mu/(T lambda0)`, the coefficient of the
/// density gradient in `q = -lambda grad T - mu grad n`, first Sonine:
/// white-noise heated gas (GM02) `mu* = (d-1)/d a2/nu_kappa*`;
/// homogeneous cooling state (BDKS98) `mu* = (zeta* lambda* + (d-1) a2/d)/(nu_kappa* - 3 zeta*/2)`.
/// Zero in the elastic limit (and, for the heated gas, whenever `a2 = 0`).
///
/// Errors: `alpha` outside `(0, 1]`.
pub fn diffusive_heat_conductivity(
    d: Dimension,
    alpha: f64,
    state: ReferenceState,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, state, approx)?.mu)
}

/// The first-order heat-flux distribution relative to the Maxwellian,
/// `f^(1)_q / f_M = 2m/((d+2) n T^2) (m V^2/(2T) - (d+2)/2) V.q` (first Sonine), for
/// gas mass `m`, density `n`, temperature `t`, squared peculiar velocity `v_sq = V^2` and
/// `v_dot_q = V.q`. See the module doc. No validation (building block).
pub fn heat_flux_perturbation(
    d: Dimension,
    m: f64,
    n: f64,
    t: f64,
    v_sq: f64,
    v_dot_q: f64,
) -> f64 {
    let x = d.f();
    2.0 * m / ((x + 2.0) * n * t * t) * (m * v_sq / (2.0 * t) - (x + 2.0) / 2.0) * v_dot_q
}

#[cfg(test)]
mod tests {
    use super::*;

    const DIMS: [Dimension; 2] = [Dimension::Two, Dimension::Three];
    const STATES: [ReferenceState; 2] = [ReferenceState::WhiteNoise, ReferenceState::Hcs];
    const APPROX: [CumulantCorrection; 2] = [
        CumulantCorrection::Maxwellian,
        CumulantCorrection::FirstSonine,
    ];

    #[test]
    fn elastic_limit_is_exact() {
        for d in DIMS {
            for s in STATES {
                for a in APPROX {
                    let t = ns_transport(d, 1.0, s, a).unwrap();
                    assert_eq!(t.eta, 1.0, "{d} {s:?} {a:?}");
                    assert!(
                        (t.lambda - 1.0).abs() < 1e-15,
                        "{d} {s:?} {a:?} {}",
                        t.lambda
                    );
                    assert_eq!(t.mu, 0.0);
                    assert_eq!(t.zeta, 0.0);
                }
            }
        }
    }

    #[test]
    fn bad_alpha_is_an_error_naming_it() {
        for bad in [0.0, -0.1, 1.5, f64::NAN] {
            let e = thermal_conductivity(
                Dimension::Three,
                bad,
                ReferenceState::WhiteNoise,
                CumulantCorrection::FirstSonine,
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains("alpha") && e.contains("(0, 1]"), "{e}");
        }
    }

    #[test]
    fn heat_flux_perturbation_carries_q() {
        // 1-D radial check of int (m V^2/2) V_x f_M (f1/f_M) = q_x with q along x:
        // reduce to int over |V| using <V_x^2 g(V^2)> = <V^2 g>/d.
        for d in DIMS {
            let x = d.f();
            let (m, n, t, q) = (1.3, 0.7, 2.1, 0.37);
            // radial Maxwellian density of V = |V|: n S_d V^(d-1) (m/(2 pi T))^(d/2) e^{-mV^2/2T}
            let sd = d.solid_angle();
            let pref = n * sd * (m / (2.0 * std::f64::consts::PI * t)).powf(x / 2.0);
            let integrand = |v: f64| {
                let w = pref * v.powf(x - 1.0) * (-m * v * v / (2.0 * t)).exp();
                // V_x q_x averaged over angles: V^2 q/d for the V_x * (V.q) product
                let f1 = heat_flux_perturbation(d, m, n, t, v * v, 1.0) * v * v / x * q;
                w * 0.5 * m * v * v * f1
            };
            let got = granseg_core::numerics::integrate(integrand, 0.0, 20.0, 200);
            assert!((got - q).abs() < 1e-12, "{d}: {got} vs {q}");
        }
    }
}
