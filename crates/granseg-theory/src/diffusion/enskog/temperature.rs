//! The impurity's zeroth order in the white-noise heated Enskog gas: cooling rate and the Case I
//! temperature ratio `chi_I(phi)` with its density derivative.
//!
//! In a uniform state the Enskog-Lorentz operator is the Boltzmann-Lorentz one times the
//! impurity-gas contact value `g0(phi, omega)` ([`crate::gas::contact::impurity_contact_value`],
//! BMCSL / Jenkins-Mancini in the tracer limit) and the gas operator is the Boltzmann one times
//! `g(phi)` (Carnahan-Starling / Henderson). Hence, in units of the dilute `nu0 = nT/eta0`,
//! `zeta0 = g0 zeta0_B(chi)` and `zeta = g zeta_B`, and the Case I condition (same white-noise
//! covariance for both species, `m xi^2 = T zeta`, `m0 xi^2 = T0 zeta0`) `chi zeta0 = mu zeta`
//! becomes
//! $$ \frac{g_0(\phi,\omega)}{g(\phi)}\,\chi\,\zeta^*_{0,B}(\chi) = \mu\,\zeta^*_B, $$
//! with the dilute reduced rates of [`crate::impurity::cooling_rate`] and
//! [`crate::gas::cooling::cooling_rate`]. It reduces to the dilute condition as `phi -> 0`
//! (`g0/g -> 1`) and gives `chi = 1` at every `phi` for an impurity identical to the gas
//! (`g0 = g` at `omega = 1`). The impurity cumulant `a0` solves a fourth-moment balance from
//! which `g0` cancels, so at a given `chi` it is the dilute one. Derivation:
//! `docs/derivations/enskog_tracer_temperature_ratio.md`.

use crate::error::Result;
use crate::gas::contact::{
    check_volume_fraction, compressibility_factor, contact_value, contact_value_log_derivative,
    impurity_contact_value,
};
use crate::gas::cooling::{a2_white_noise, cooling_rate as gas_cooling_rate};
use crate::gas::transport::CumulantCorrection;
use crate::impurity::{a0_raw, zeta0_raw};
use granseg_core::numerics::brent;
use granseg_core::{CoreError, Dimension, Mechanics};

/// Number density `n = phi / V_d(1)` of the gas of unit diameter.
pub(crate) fn number_density(d: Dimension, phi: f64) -> f64 {
    phi / d.particle_volume(1.0)
}

/// `d ln g0/d ln phi` of the tracer-limit impurity-gas contact value
/// ([`crate::gas::contact::impurity_contact_value`]), `R = omega/(1+omega)`, `e = 1 - phi`:
/// 3-D `phi g0' = phi [1/e^2 + 3R (1/e^2 + 2 phi/e^3) + 2R^2 (2 phi/e^3 + 3 phi^2/e^4)]`,
/// 2-D `phi g0' = phi [1/e^2 + (9/8) R (1/e^2 + 2 phi/e^3)]`, divided by `g0`.
///
/// Errors: `phi` outside the range of [`check_volume_fraction`]; `omega` not positive.
pub fn impurity_contact_value_log_derivative(d: Dimension, phi: f64, omega: f64) -> Result<f64> {
    let g0 = impurity_contact_value(d, phi, omega)?;
    let r = omega / (1.0 + omega);
    let e = 1.0 - phi;
    let dg = match d {
        Dimension::Two => 1.0 / (e * e) + 9.0 / 8.0 * r * (1.0 / (e * e) + 2.0 * phi / e.powi(3)),
        Dimension::Three => {
            1.0 / (e * e)
                + 3.0 * r * (1.0 / (e * e) + 2.0 * phi / e.powi(3))
                + 2.0 * r * r * (2.0 * phi / e.powi(3) + 3.0 * phi * phi / e.powi(4))
        }
    };
    Ok(phi * dg / g0)
}

/// Contact values and equation of state of the dense gas at `phi` with their logarithmic
/// density derivatives.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DenseGas {
    /// Solid volume fraction `phi`.
    pub phi: f64,
    /// Gas contact value `g(phi)`.
    pub g: f64,
    /// `d ln g/d ln phi`.
    pub dlng: f64,
    /// Impurity-gas contact value `g0(phi, omega)`.
    pub g0: f64,
    /// `d ln g0/d ln phi`.
    pub dlng0: f64,
    /// Compressibility factor `p* = p/(nT) = 1 + 2^(d-2)(1+alpha) phi g`.
    pub p_star: f64,
    /// `phi dp*/dphi = (p* - 1)(1 + d ln g/d ln phi)`.
    pub phi_dp_star: f64,
}

impl DenseGas {
    /// The dense-gas quantities at `(d, alpha, phi, omega)`.
    ///
    /// Errors: `phi` outside `(0, 0.5)` (spheres) or `(0, 0.65)` (disks), named in the message
    /// ([`check_volume_fraction`]); `alpha`, `omega` invalid.
    pub fn new(d: Dimension, alpha: f64, phi: f64, omega: f64) -> Result<DenseGas> {
        check_volume_fraction(d, phi)?;
        let g = contact_value(d, phi)?;
        let dlng = contact_value_log_derivative(d, phi)?;
        let p_star = compressibility_factor(d, alpha, phi)?;
        Ok(DenseGas {
            phi,
            g,
            dlng,
            g0: impurity_contact_value(d, phi, omega)?,
            dlng0: impurity_contact_value_log_derivative(d, phi, omega)?,
            p_star,
            phi_dp_star: (p_star - 1.0) * (1.0 + dlng),
        })
    }
}

/// Reduced Enskog impurity cooling rate `zeta0/nu`, `nu = p/eta0` with the Enskog pressure
/// `p = n T p*`: the homogeneous Enskog-Lorentz operator is `g0` times the Boltzmann-Lorentz one,
/// so `zeta0* = (g0/p*) zeta0*_B(chi; a2, a0)` with the dilute value of
/// [`crate::impurity::cooling_rate`] (Garzo and Dufty 1999 with Maxwellians:
/// `sqrt2 (d+2)/(4d) ((1+omega)/2)^(d-1) beta sqrt(1+chi/mu) [2 - beta(1 + mu/chi)]`, plus the
/// linear cumulant terms). The impurity cumulant `a0` at a given `chi` does not depend on `phi`
/// (`g0` cancels from its fourth-moment balance): use [`crate::impurity::fourth_cumulant`].
///
/// Errors: `phi` outside its range (named), invalid mechanics, `chi` not positive, `|a2|`,
/// `|a0|` not below 1.
pub fn impurity_cooling_rate(
    mech: &Mechanics,
    phi: f64,
    chi: f64,
    a2: f64,
    a0: f64,
) -> Result<f64> {
    mech.validate()?;
    let dg = DenseGas::new(mech.d, mech.alpha, phi, mech.impurity.omega)?;
    Ok(dg.g0 / dg.p_star * crate::impurity::cooling_rate(mech, chi, a2, a0)?)
}

/// The temperature ratio and its logarithmic density derivative `d ln chi/d ln phi` (needed by
/// the first-order Chapman-Enskog solution, where `chi` depends on position through the gas
/// density).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TemperatureRatio {
    /// `chi = T0/T`.
    pub chi: f64,
    /// `d ln chi/d ln phi` at fixed mechanics.
    pub dlnchi_dlnphi: f64,
}

/// `h(chi) = chi zeta0*_B(chi; a2, a0(chi))` (dilute units; `a0 = a2 = 0` for Maxwellians).
fn chi_zeta0(mech: &Mechanics, chi: f64, cumulants: CumulantCorrection) -> f64 {
    match cumulants {
        CumulantCorrection::Maxwellian => chi * zeta0_raw(mech, chi, 0.0, 0.0),
        CumulantCorrection::FirstSonine => {
            let a2 = a2_white_noise(mech.d, mech.alpha);
            chi * zeta0_raw(mech, chi, a2, a0_raw(mech, chi, a2))
        }
    }
}

/// Case I temperature ratio `chi_I(phi)` of the impurity in the white-noise heated Enskog gas:
/// root of `((1+omega)/2)^(d-1) g0(phi, omega) E2(chi) = g(phi) E2^id` (module doc), with
/// `a2` and `a0(chi)` kept linearly for [`CumulantCorrection::FirstSonine`].
///
/// Root search: the Maxwellian residual vanishes at `chi1 = beta mu/(2 - beta)` only if the gas is
/// elastic and is increasing above it, so `[chi1, 2^k max(2 chi1, 1)]` brackets the Maxwellian
/// root; with cumulants the bracket `[chi_M/q, chi_M q]`, `q = 1.1^(2^k)`, is widened around it until
/// the residual changes sign, then Brent's method. Errors (never a wrong root) if no bracket is
/// found; `phi` outside its range is an error naming `phi` and the range.
pub fn temperature_ratio_white_noise(
    mech: &Mechanics,
    phi: f64,
    cumulants: CumulantCorrection,
) -> Result<f64> {
    Ok(temperature_ratio_white_noise_state(mech, phi, cumulants)?.chi)
}

/// [`temperature_ratio_white_noise`] together with `d ln chi_I/d ln phi`, from implicit
/// differentiation of the Case I condition:
/// `d ln chi/d ln phi = -(L0 - L) E2/(chi dE2/dchi)`, `L0 = d ln g0/d ln phi`, `L = d ln g/d ln phi`
/// (`dE2/dchi`, including `a0(chi)`, by a central difference of step `1e-6 chi`). Zero for an
/// impurity identical to the gas (`L0 = L`) and as `phi -> 0`.
///
/// Errors: as [`temperature_ratio_white_noise`].
pub fn temperature_ratio_white_noise_state(
    mech: &Mechanics,
    phi: f64,
    cumulants: CumulantCorrection,
) -> Result<TemperatureRatio> {
    mech.validate()?;
    let imp = mech.impurity;
    let dg = DenseGas::new(mech.d, mech.alpha, phi, imp.omega)?;
    let g_ratio = dg.g0 / dg.g;
    let a2 = match cumulants {
        CumulantCorrection::Maxwellian => 0.0,
        CumulantCorrection::FirstSonine => a2_white_noise(mech.d, mech.alpha),
    };
    let mu_zeta = imp.mu * gas_cooling_rate(mech.d, mech.alpha, a2);
    let mu_zeta_m = imp.mu * gas_cooling_rate(mech.d, mech.alpha, 0.0);
    let what = "chi_I of the Enskog gas ((g0/g) chi zeta0*(chi) = mu zeta*)";
    // Maxwellian root: chi zeta0* < 0 below chi1 = beta mu/(2 - beta), increasing above
    let fm = |chi: f64| g_ratio * chi_zeta0(mech, chi, CumulantCorrection::Maxwellian) - mu_zeta_m;
    let beta = (1.0 + imp.alpha0) / (1.0 + imp.mu);
    let chi1 = beta * imp.mu / (2.0 - beta);
    let chi_m = if fm(chi1) >= 0.0 {
        chi1
    } else {
        let mut hi = (2.0 * chi1).max(1.0);
        let mut k = 0;
        while fm(hi) <= 0.0 {
            hi *= 2.0;
            k += 1;
            if k > 200 || !hi.is_finite() {
                return Err(CoreError::RootNotFound {
                    what: what.into(),
                    reason: format!("no upper bracket up to chi = {hi:e}"),
                }
                .into());
            }
        }
        brent(what, fm, chi1, hi, 1e-15 * hi)?
    };
    let chi = match cumulants {
        CumulantCorrection::Maxwellian => chi_m,
        CumulantCorrection::FirstSonine => {
            let f = |chi: f64| g_ratio * chi_zeta0(mech, chi, cumulants) - mu_zeta;
            bracket_around(what, f, chi_m)?
        }
    };
    // implicit derivative of (g0/g) h(chi) = mu zeta*
    let h = |c: f64| chi_zeta0(mech, c, cumulants);
    let dc = 1e-6 * chi;
    let dh = (h(chi + dc) - h(chi - dc)) / (2.0 * dc);
    let dln = -(dg.dlng0 - dg.dlng) * h(chi) / (chi * dh);
    Ok(TemperatureRatio {
        chi,
        dlnchi_dlnphi: dln,
    })
}

/// Brent root of `f` in a bracket `[x0/q, x0 q]` widened (`q = 1.1, 1.21, 1.4641, ...`) around
/// the starting point `x0` until `f` changes sign.
pub(crate) fn bracket_around(what: &str, f: impl Fn(f64) -> f64, x0: f64) -> Result<f64> {
    let f0 = f(x0);
    if f0 == 0.0 {
        return Ok(x0);
    }
    let mut q = 1.1f64;
    for _ in 0..10 {
        let (lo, hi) = (x0 / q, x0 * q);
        let (flo, fhi) = (f(lo), f(hi));
        if flo.is_finite() && f0.is_finite() && flo.signum() != f0.signum() {
            return Ok(brent(what, &f, lo, x0, 1e-15 * x0)?);
        }
        if fhi.is_finite() && f0.is_finite() && fhi.signum() != f0.signum() {
            return Ok(brent(what, &f, x0, hi, 1e-15 * hi)?);
        }
        q *= q;
    }
    Err(CoreError::RootNotFound {
        what: what.into(),
        reason: format!("no sign change near the Maxwellian root {x0}"),
    }
    .into())
}
