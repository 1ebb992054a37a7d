//! Navier-Stokes transport coefficients of the moderately dense (Enskog) granular gas heated by
//! a white-noise thermostat that balances cooling locally at zeroth order
//! (`m xi^2 = T zeta^(0)`, Garzo and Montanero 2002), first Sonine, `d = 2` and `3`.
//!
//! Constitutive relations: `P_ij = p delta_ij - eta (d_i u_j + d_j u_i - (2/d) delta_ij div u)
//! - gamma delta_ij div u`, `q = -lambda grad T - mu grad n`, with kinetic and collisional-transfer
//! parts. Reduced coefficients use the *dilute elastic* values: `eta* = eta/eta0`,
//! `gamma* = gamma/eta0`, `lambda* = lambda/lambda0`, `mu* = n mu/(T lambda0)`
//! ([`super::units`]); the collision frequencies `nu_eta*`, `nu_kappa*` are the dilute ones
//! ([`super::transport`]) in units of `nu0 = nT/eta0`, multiplied here by the contact value `g`.
//! Notation: `g = g(phi)` ([`super::contact::contact_value`]), `L = d ln g/d ln phi`,
//! `a2` = white-noise cumulant (phi-independent, [`super::enskog`]) or 0.
//!
//! $$ \eta_k^* = \frac{1 - \frac{2^{d-2}}{d+2}(1+\alpha)(1-3\alpha)\phi g}{g\,\nu_\eta^*},\qquad
//!    \eta^* = \eta_k^*\Big[1 + \frac{2^{d-1}}{d+2}(1+\alpha)\phi g\Big] + \frac{d}{d+2}\gamma^*,\qquad
//!    \gamma^* = \frac{2^{2d+1}}{\pi(d+2)}\phi^2 g (1+\alpha)\Big(1-\frac{a_2}{16}\Big), $$
//! $$ \lambda_k^* = \frac{d-1}{d}\,\frac{1 + 2a_2 + \frac{3\cdot 2^{d-3}}{d+2}(1+\alpha)^2\phi g
//!    \,[2\alpha - 1 + a_2(1+\alpha)]}{g\,\nu_\kappa^*},\qquad
//!    \lambda^* = \lambda_k^*\Big[1 + \frac{3\cdot 2^{d-2}}{d+2}(1+\alpha)\phi g\Big] +
//!    \frac{2^{2d+1}(d-1)}{\pi(d+2)^2}\phi^2 g(1+\alpha)\Big(1+\frac{7}{16}a_2\Big), $$
//! $$ \mu_k^* = \frac{d-1}{d}\,\frac{a_2 + \big(1+\tfrac{L}{2}\big)(1+\alpha)\phi g\,
//!    \frac{2^{d-3}}{d+2}\big[a_2\,(2d+10-3\alpha(1-\alpha)) - 6\alpha(1-\alpha)\big]}{g\,\nu_\kappa^*},
//!    \qquad \mu^* = \mu_k^*\Big[1 + \frac{3\cdot 2^{d-2}}{d+2}(1+\alpha)\phi g\Big]. $$
//!
//! The structure (kinetic part times `1 + collisional transfer of f^(1)`, plus a `phi^2` part from
//! the gradient of `f^(0) f^(0)` across the pair) is that of Garzo and Dufty (1999) with the
//! `zeta` terms of the HCS removed by the local thermostat balance. As `phi -> 0` every
//! coefficient tends to the dilute heated one of [`super::transport`]; at `alpha = 1` they are the
//! elastic Enskog values (spheres: `eta* = (1/g)(1 + 2y/5)^2 + (48/(25 pi)) y^2/g`,
//! `lambda* = (1/g)(1 + 3y/5)^2 + (32/(25 pi)) y^2/g`, `y = 4 phi g`, Chapman and Cowling 16.5 with
//! first-Sonine `eta0`, `lambda0`). Derivation: `docs/derivations/gas_enskog_transport.md`; every
//! collisional integral is checked against an independent cubature in
//! `tests/gas_collision_integrals.rs`. Only the white-noise heated state is implemented.
//!
//! **First-order distribution.** In the Enskog gas `f^(1)` carries only the *kinetic* fluxes: its
//! heat-flux part has the dilute form of [`super::transport`] with `q` replaced by the kinetic heat
//! flux, `f^(1)_q = f_M (2m/((d+2) n T^2)) (m V^2/(2T) - (d+2)/2) V.q_k`,
//! `q_k = -lambda0 [lambda_k* grad T + mu_k* (T/n) grad n]` ([`EnskogNsTransport::lambda_k`],
//! [`EnskogNsTransport::mu_k`]); use this (not the total `lambda*`, `mu*`) for the thermal force
//! on an impurity in the Enskog-Lorentz equation.

use super::contact::{compressibility_factor, contact_value, contact_value_log_derivative};
use super::cooling::{ReferenceState, cooling_rate};
use super::transport::{
    CumulantCorrection, heat_flux_collision_frequency, shear_viscosity_collision_frequency,
};
use crate::error::Result;
use granseg_core::Dimension;
use granseg_core::error::check_restitution;
use std::f64::consts::PI;

/// Reduced NS transport coefficients of the white-noise heated Enskog gas at one
/// `(d, alpha, phi)`, with their kinetic parts and the quantities they were built from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnskogNsTransport {
    /// Fourth cumulant used (`0` for [`CumulantCorrection::Maxwellian`]).
    pub a2: f64,
    /// Contact value `g(phi)`.
    pub g: f64,
    /// Compressibility factor `p* = p/(nT)`.
    pub p_star: f64,
    /// Cooling rate in units of `nu0 = nT/eta0`: `g zeta*_dilute`.
    pub zeta: f64,
    /// Kinetic part of the shear viscosity, `eta_k/eta0`.
    pub eta_k: f64,
    /// Shear viscosity `eta/eta0`.
    pub eta: f64,
    /// Bulk viscosity `gamma/eta0` (purely collisional).
    pub bulk_viscosity: f64,
    /// Kinetic part of the thermal conductivity, `lambda_k/lambda0`.
    pub lambda_k: f64,
    /// Thermal conductivity `lambda/lambda0`.
    pub lambda: f64,
    /// Kinetic part of the diffusive heat conductivity, `n mu_k/(T lambda0)`.
    pub mu_k: f64,
    /// Diffusive heat conductivity `n mu/(T lambda0)`.
    pub mu: f64,
}

/// All NS coefficients of the white-noise heated Enskog gas (formulas in the module doc).
///
/// Errors: `alpha` outside `(0, 1]`; `phi` outside the range of
/// [`super::contact::check_volume_fraction`].
pub fn ns_transport(
    d: Dimension,
    alpha: f64,
    phi: f64,
    approx: CumulantCorrection,
) -> Result<EnskogNsTransport> {
    check_restitution("alpha", alpha)?;
    let g = contact_value(d, phi)?;
    let l = contact_value_log_derivative(d, phi)?;
    let p_star = compressibility_factor(d, alpha, phi)?;
    let x = d.f();
    let a2 = approx.a2(d, alpha, ReferenceState::WhiteNoise);
    let nu_eta = g * shear_viscosity_collision_frequency(d, alpha, a2);
    let nu_kappa = g * heat_flux_collision_frequency(d, alpha, a2);
    let pg = phi * g * (1.0 + alpha);
    let two = |k: i32| 2f64.powi(k);
    let di = d.get() as i32;
    let eta_k = (1.0 - two(di - 2) / (x + 2.0) * (1.0 - 3.0 * alpha) * pg) / nu_eta;
    let bulk = two(2 * di + 1) / (PI * (x + 2.0)) * phi * pg * (1.0 - a2 / 16.0);
    let eta = eta_k * (1.0 + two(di - 1) / (x + 2.0) * pg) + x / (x + 2.0) * bulk;
    let k = (x - 1.0) / x;
    let transfer_q = 1.0 + 3.0 * two(di - 2) / (x + 2.0) * pg;
    let lambda_k = k
        * (1.0
            + 2.0 * a2
            + 3.0 * two(di - 3) / (x + 2.0)
                * (1.0 + alpha)
                * pg
                * (2.0 * alpha - 1.0 + a2 * (1.0 + alpha)))
        / nu_kappa;
    let lambda = lambda_k * transfer_q
        + two(2 * di + 1) * (x - 1.0) / (PI * (x + 2.0) * (x + 2.0))
            * phi
            * pg
            * (1.0 + 7.0 * a2 / 16.0);
    let am = alpha * (1.0 - alpha);
    let mu_k = k
        * (a2
            + (1.0 + 0.5 * l) * pg * two(di - 3) / (x + 2.0)
                * (a2 * (2.0 * x + 10.0 - 3.0 * am) - 6.0 * am))
        / nu_kappa;
    Ok(EnskogNsTransport {
        a2,
        g,
        p_star,
        zeta: g * cooling_rate(d, alpha, a2),
        eta_k,
        eta,
        bulk_viscosity: bulk,
        lambda_k,
        lambda,
        mu_k,
        mu: mu_k * transfer_q,
    })
}

/// Shear viscosity `eta/eta0` of the white-noise heated Enskog gas (module doc).
///
/// Errors: as [`ns_transport`].
pub fn shear_viscosity(
    d: Dimension,
    alpha: f64,
    phi: f64,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, phi, approx)?.eta)
}

/// Bulk viscosity `gamma/eta0 = 2^(2d+1)/(pi(d+2)) phi^2 g (1+alpha)(1 - a2/16)` of the Enskog gas.
///
/// Errors: as [`ns_transport`].
pub fn bulk_viscosity(
    d: Dimension,
    alpha: f64,
    phi: f64,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, phi, approx)?.bulk_viscosity)
}

/// Thermal conductivity `lambda/lambda0` of the white-noise heated Enskog gas (module doc).
///
/// Errors: as [`ns_transport`].
pub fn thermal_conductivity(
    d: Dimension,
    alpha: f64,
    phi: f64,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, phi, approx)?.lambda)
}

/// Diffusive heat conductivity `n mu/(T lambda0)` of the white-noise heated Enskog gas
/// (module doc).
///
/// Errors: as [`ns_transport`].
pub fn diffusive_heat_conductivity(
    d: Dimension,
    alpha: f64,
    phi: f64,
    approx: CumulantCorrection,
) -> Result<f64> {
    Ok(ns_transport(d, alpha, phi, approx)?.mu)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gas::transport;

    #[test]
    fn dilute_limit_to_round_off() {
        for d in [Dimension::Two, Dimension::Three] {
            for alpha in [0.3, 0.7, 0.9, 1.0] {
                for a in [
                    CumulantCorrection::Maxwellian,
                    CumulantCorrection::FirstSonine,
                ] {
                    let e = ns_transport(d, alpha, 1e-15, a).unwrap();
                    let b =
                        transport::ns_transport(d, alpha, ReferenceState::WhiteNoise, a).unwrap();
                    for (x, y) in [(e.eta, b.eta), (e.lambda, b.lambda), (e.mu, b.mu)] {
                        assert!(
                            (x - y).abs() <= 1e-13 * (1.0 + y.abs()),
                            "{d} {alpha} {a:?}: {x} {y}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn elastic_enskog_values_for_spheres() {
        // Chapman-Cowling structure with first-Sonine eta0, lambda0
        let d = Dimension::Three;
        for phi in [0.05, 0.1, 0.3] {
            let g = contact_value(d, phi).unwrap();
            let y = 4.0 * phi * g;
            let e = ns_transport(d, 1.0, phi, CumulantCorrection::FirstSonine).unwrap();
            let eta = (1.0 + 0.4 * y).powi(2) / g + 48.0 / (25.0 * PI) * y * y / g;
            let lam = (1.0 + 0.6 * y).powi(2) / g + 32.0 / (25.0 * PI) * y * y / g;
            assert!((e.eta - eta).abs() < 1e-13 * eta, "{phi}: {} {eta}", e.eta);
            assert!(
                (e.lambda - lam).abs() < 1e-13 * lam,
                "{phi}: {} {lam}",
                e.lambda
            );
            assert!(e.mu.abs() < 1e-15);
        }
    }
}
