//! Every theory value a simulation result wants beside it, in one call.
//!
//! [`predict`] gathers, for one parameter point (the mechanics
//! `Xi = {alpha, alpha0, mu, omega}` in `d` dimensions, the drive [`Case`] and the
//! volume fraction `phi`), the values computed by the other modules of this crate:
//! the gas's cumulant, cooling rate and transport coefficients, the simple-shear
//! state, the three temperature ratios and the thermal diffusion factor at the three
//! Sonine levels with the case's temperature ratio. It is an aggregator: it contains
//! no formula, every number comes from the function named in the field's doc.
//!
//! A failure of one quantity (for example a root finder that finds no physical root)
//! does not hide the others: that field is `None` and the reason is recorded in
//! [`Prediction::failures`]. Only invalid parameters make [`predict`] fail.
//!
//! [`lambda_at_chi`] gives `Lambda` at the three Sonine levels for a measured temperature
//! ratio, so that a simulation's `Lambda` can be compared with the theory both at the
//! theory's `chi` and at its own.
//!
//! Reduced units: `m = sigma = 1`; rates in units of `nu = p/eta0`; transport
//! coefficients relative to their elastic (dilute) first-Sonine values.
//!
//! ```
//! use granseg_core::Mechanics;
//! use granseg_theory::prediction::{Case, predict};
//! let m = Mechanics::new(3, 0.9, 0.9, 2.0, 1.0).unwrap();
//! let p = predict(&m, Case::II, 0.0).unwrap();
//! assert!(p.chi_ii.unwrap() > 1.0 && p.lambda.second.unwrap() > 0.0); // to the cold wall
//! ```

use crate::diffusion::enskog as enskog_tracer;
use crate::diffusion::{self, SonineApproximation, TracerOptions};
use crate::error::{Result, TheoryError};
use crate::gas::contact::check_volume_fraction;
use crate::gas::cooling::{self, ReferenceState};
use crate::gas::transport::{CumulantCorrection, ns_transport};
use crate::gas::{enskog, enskog_transport};
use crate::impurity;
use crate::shear::{self, SimpleShearState};
use granseg_core::Mechanics;
use granseg_core::error::CoreError;
use serde::{Deserialize, Serialize};

/// The steady state the impurity is in (paper, section 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Case {
    /// Case I: white-noise (stochastic) thermostat balancing the cooling locally;
    /// temperature ratio `chi_I` from `chi zeta0 = mu zeta`.
    I,
    /// Case II: sheared gas, viscous heating balancing the cooling locally;
    /// temperature ratio `chi_II` from Grad's method.
    II,
}

impl std::fmt::Display for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Case::I => "I",
            Case::II => "II",
        })
    }
}

/// A value at the three Sonine levels of the tracer diffusion coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SonineLevels {
    /// Standard first Sonine approximation.
    pub first: Option<f64>,
    /// Modified first Sonine approximation.
    pub modified: Option<f64>,
    /// Second Sonine approximation.
    pub second: Option<f64>,
}

/// All theory values for one parameter point; see the module doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// The mechanical parameters (`d`, `alpha`, impurity `mu`, `omega`, `alpha0`).
    pub mechanics: Mechanics,
    /// The drive.
    pub case: Case,
    /// Solid volume fraction (`0`: dilute, Boltzmann).
    pub phi: f64,
    /// Fourth cumulant of the white-noise heated gas, [`cooling::a2_white_noise`] (the same
    /// at every `phi`).
    pub a2: f64,
    /// Fourth cumulant of the homogeneous cooling state, [`cooling::a2_hcs`].
    pub a2_hcs: f64,
    /// Reduced cooling rate `zeta* = zeta/nu`, `nu = p/eta0`, of the heated gas,
    /// [`cooling::cooling_rate`] with [`Prediction::a2`] (Enskog: [`enskog::cooling_rate`]).
    pub zeta_star: f64,
    /// NS shear viscosity `eta* = eta/eta0` of the heated gas, first Sonine with `a2`
    /// ([`crate::gas::transport::ns_transport`]; Enskog: [`enskog_transport::ns_transport`],
    /// kinetic + collisional, reduced with the dilute elastic `eta0`).
    pub eta_star: f64,
    /// NS thermal conductivity `lambda* = lambda/lambda0` of the heated gas (Case I),
    /// first Sonine with `a2`.
    pub lambda_star_ns: f64,
    /// NS density coefficient of the heat flux `mu* = n mu/(T lambda0)` of the heated gas.
    pub mu_star: f64,
    /// Grad's thermal conductivity `lambda*` of the sheared gas with uniform heat flux
    /// (Case II; [`shear::thermal_conductivity`]).
    pub lambda_star_grad: Option<f64>,
    /// Steady simple shear flow of the gas (Grad): reduced shear rate `a*`, pressure
    /// tensor `P_ij/p`, viscosity ([`shear::SimpleShearState::new`]).
    pub shear: Option<SimpleShearState>,
    /// Temperature ratio of Case I, `chi_I zeta0(chi_I) = mu zeta`, cumulants kept
    /// ([`impurity::temperature_ratio_white_noise`]).
    pub chi_i: Option<f64>,
    /// Temperature ratio of Case II (Grad, impurity in simple shear flow;
    /// [`shear::temperature_ratio`]).
    pub chi_ii: Option<f64>,
    /// Temperature ratio of the homogeneous cooling state, `zeta0(chi) = zeta`
    /// ([`impurity::temperature_ratio_hcs`]).
    pub chi_hcs: Option<f64>,
    /// The case's temperature ratio (`chi_i` or `chi_ii`), used in `lambda`.
    pub chi: Option<f64>,
    /// Reduced impurity cooling rate `zeta0* = zeta0/nu` at [`Prediction::chi`], cumulants
    /// kept ([`impurity::zeroth_order`]).
    pub zeta0_star: Option<f64>,
    /// Impurity fourth cumulant `a0` at [`Prediction::chi`] ([`impurity::zeroth_order`]).
    pub a0: Option<f64>,
    /// Thermal diffusion factor `Lambda = DT*/D0*` in the bulk at the three Sonine levels,
    /// with [`Prediction::chi`] (the paper's ansatz; [`diffusion::tracer_diffusion`]).
    pub lambda: SonineLevels,
    /// Reduced tracer diffusion coefficient `D0* = m nu D0/T` (gradient of `ln(n0/n)`).
    pub d0_star: SonineLevels,
    /// Reduced pressure diffusion coefficient `Dp*` (gradient of `ln p`).
    pub dp_star: SonineLevels,
    /// Reduced thermal diffusion coefficient `DT*` (gradient of `ln T`).
    pub dt_star: SonineLevels,
    /// Case II only (dilute): the impurity's reduced normal stress `P0*_yy = T0_yy/T0` in the
    /// sheared gas at `chi_II` (Grad, [`shear::impurity::ImpurityShearState`]).
    #[serde(default)]
    pub impurity_normal_stress: Option<f64>,
    /// Case II only (dilute): `Lambda_2nd / P0*_yy`, the NS thermal force balanced by the
    /// anisotropic impurity normal stress `n0 T0_yy` instead of `n0 T0`
    /// (`docs/derivations/case_ii_heavy_impurity.md`, eq. 4; the `Lambda_theta` term of
    /// eq. 2 left out). An estimate beside the paper's isotropic ansatz, not a solution of a
    /// kinetic equation.
    #[serde(default)]
    pub lambda_anisotropic: Option<f64>,
    /// What could not be computed, and why (one line per failed quantity).
    pub failures: Vec<String>,
}

impl Prediction {
    /// The thermal diffusion factor at the most accurate level available (second
    /// Sonine, else modified first, else first).
    pub fn lambda_best(&self) -> Option<f64> {
        self.lambda
            .second
            .or(self.lambda.modified)
            .or(self.lambda.first)
    }
}

/// Keep a value or record why it failed.
fn keep<T>(failures: &mut Vec<String>, what: &str, r: Result<T>) -> Option<T> {
    match r {
        Ok(x) => Some(x),
        Err(e) => {
            failures.push(format!("{what}: {e}"));
            None
        }
    }
}

/// The dilute Grad theory of the sheared gas has no Enskog version here.
fn dilute_only<T>(what: &str, phi: f64) -> Result<T> {
    Err(TheoryError::NoSolution {
        what: what.to_string(),
        reason: format!(
            "only the dilute (Boltzmann) theory exists for this quantity; phi = {phi} > 0"
        ),
    })
}

/// Put `x` in the slot of `sonine`.
fn slot(l: &mut SonineLevels, sonine: SonineApproximation, x: Option<f64>) {
    match sonine {
        SonineApproximation::FirstStandard => l.first = x,
        SonineApproximation::FirstModified => l.modified = x,
        SonineApproximation::Second => l.second = x,
    }
}

/// Every theory value for the parameter point `(mechanics, case, phi)`.
///
/// `phi = 0`: dilute gas (Boltzmann): [`crate::gas::transport`], [`crate::shear`],
/// [`crate::impurity`], [`crate::diffusion`]. `phi > 0`: moderately dense gas (Enskog):
/// [`crate::gas::enskog_transport`], [`crate::gas::enskog`] (cooling rate in units of
/// `nu = p/eta0` with the Enskog pressure), [`crate::diffusion::enskog`] (Case I: `chi_I(phi)`,
/// tracer diffusion, `Lambda`); the Grad quantities (shear state, `chi_II`, Case II
/// `lambda*`), `chi_HCS` and every Case II impurity value are then recorded as failures
/// (dilute theory only).
///
/// Errors: invalid mechanics (`alpha`, `alpha0` outside `(0, 1]`, `mu`, `omega` not
/// finite and positive) or `phi` outside `[0, phi_max)` (named). A failure of an
/// individual quantity is reported in [`Prediction::failures`] instead.
pub fn predict(mechanics: &Mechanics, case: Case, phi: f64) -> Result<Prediction> {
    mechanics.validate()?;
    let (d, alpha) = (mechanics.d, mechanics.alpha);
    let dense = phi != 0.0;
    if dense {
        check_volume_fraction(d, phi)?;
    }
    let cumulants = CumulantCorrection::FirstSonine;
    let mut failures = Vec::new();
    let (a2, zeta_star, eta_star, lambda_star_ns, mu_star) = if dense {
        let t = enskog_transport::ns_transport(d, alpha, phi, cumulants)?;
        let zeta = enskog::cooling_rate(d, alpha, phi, t.a2)?;
        (t.a2, zeta, t.eta, t.lambda, t.mu)
    } else {
        let t = ns_transport(d, alpha, ReferenceState::WhiteNoise, cumulants)?;
        (t.a2, t.zeta, t.eta, t.lambda, t.mu)
    };
    let lambda_star_grad = keep(
        &mut failures,
        "lambda_star_grad",
        if dense {
            dilute_only("Grad's Case II thermal conductivity", phi)
        } else {
            shear::thermal_conductivity(d, alpha)
        },
    );
    let shear = keep(
        &mut failures,
        "shear",
        if dense {
            dilute_only("simple shear flow (Grad)", phi)
        } else {
            shear::SimpleShearState::new(d, alpha)
        },
    );
    let chi_i = keep(
        &mut failures,
        "chi_i",
        if dense {
            enskog_tracer::temperature_ratio_white_noise(mechanics, phi, cumulants)
        } else {
            impurity::temperature_ratio_white_noise(mechanics, cumulants)
        },
    );
    let chi_ii = keep(
        &mut failures,
        "chi_ii",
        if dense {
            dilute_only("chi_II (Grad)", phi)
        } else {
            shear::temperature_ratio(mechanics)
        },
    );
    let chi_hcs = keep(
        &mut failures,
        "chi_hcs",
        if dense {
            dilute_only("chi_HCS", phi)
        } else {
            impurity::temperature_ratio_hcs(mechanics)
        },
    );
    let chi = match case {
        Case::I => chi_i,
        Case::II => chi_ii,
    };
    let (mut zeta0_star, mut a0) = (None, None);
    let mut lambda = SonineLevels::default();
    let mut d0_star = SonineLevels::default();
    let mut dp_star = SonineLevels::default();
    let mut dt_star = SonineLevels::default();
    if let Some(chi) = chi {
        if dense {
            a0 = keep(
                &mut failures,
                "a0",
                impurity::fourth_cumulant(mechanics, chi, a2),
            );
            if let Some(a0) = a0 {
                zeta0_star = keep(
                    &mut failures,
                    "zeta0",
                    enskog_tracer::impurity_cooling_rate(mechanics, phi, chi, a2, a0),
                );
            }
        } else {
            let z = keep(
                &mut failures,
                "zeta0",
                impurity::zeroth_order(mechanics, chi, cumulants),
            );
            zeta0_star = z.map(|z| z.zeta0);
            a0 = z.map(|z| z.a0);
        }
        for sonine in SonineApproximation::ALL {
            let what = format!("tracer diffusion ({sonine:?})");
            // (D0*, Dp*, DT*, Lambda)
            let t = if dense {
                keep(
                    &mut failures,
                    &what,
                    enskog_tracer::diffusion_coefficients(mechanics, phi, sonine, cumulants),
                )
                .map(|t| (t.d0, t.dp, t.dt, t.lambda))
            } else {
                keep(
                    &mut failures,
                    &what,
                    diffusion::tracer_diffusion(mechanics, chi, TracerOptions::new(sonine)),
                )
                .map(|t| (t.d0, t.dp, t.dt, t.thermal_diffusion_factor()))
            };
            slot(&mut d0_star, sonine, t.map(|t| t.0));
            slot(&mut dp_star, sonine, t.map(|t| t.1));
            slot(&mut dt_star, sonine, t.map(|t| t.2));
            slot(&mut lambda, sonine, t.map(|t| t.3));
        }
    }
    let impurity_normal_stress = match (case, chi) {
        (Case::II, Some(chi)) if !dense => keep(
            &mut failures,
            "impurity_normal_stress",
            shear::impurity::ImpurityShearState::at(mechanics, chi).map(|s| s.p0_yy),
        ),
        _ => None,
    };
    let lambda_anisotropic = match (lambda.second, impurity_normal_stress) {
        (Some(l), Some(p)) if p > 0.0 => Some(l / p),
        _ => None,
    };
    Ok(Prediction {
        mechanics: *mechanics,
        case,
        phi,
        a2,
        a2_hcs: cooling::a2_hcs(d, alpha),
        zeta_star,
        eta_star,
        lambda_star_ns,
        mu_star,
        lambda_star_grad,
        shear,
        chi_i,
        chi_ii,
        chi_hcs,
        chi,
        zeta0_star,
        a0,
        lambda,
        d0_star,
        dp_star,
        dt_star,
        impurity_normal_stress,
        lambda_anisotropic,
        failures,
    })
}

/// The thermal diffusion factor of the dilute gas at the three Sonine levels for a given
/// (for example measured) temperature ratio `chi`, to separate the error of the theory's
/// `chi` from that of its `Lambda(Xi, chi)` ([`diffusion::thermal_diffusion_factor`]).
///
/// Errors: invalid mechanics or `chi` (named); a level that fails is `None`.
pub fn lambda_at_chi(mechanics: &Mechanics, chi: f64) -> Result<SonineLevels> {
    mechanics.validate()?;
    if !(chi.is_finite() && chi > 0.0) {
        return Err(CoreError::out_of_range("chi", chi, "finite and > 0").into());
    }
    let mut out = SonineLevels::default();
    for sonine in SonineApproximation::ALL {
        let l = diffusion::thermal_diffusion_factor(mechanics, chi, TracerOptions::new(sonine));
        slot(&mut out, sonine, l.ok());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_ii_anisotropy_of_an_identical_impurity_is_the_gas_normal_stress() {
        // An impurity identical to the gas has the gas's pressure tensor: P0*_yy (impurity
        // balance at chi_II = 1) equals the gas's P_yy/p from its own simple-shear solution,
        // and Lambda / P0*_yy = 0. Case I carries no anisotropy estimate.
        for d in [2, 3] {
            let m = Mechanics::new(d, 0.9, 0.9, 1.0, 1.0).unwrap();
            let p = predict(&m, Case::II, 0.0).unwrap();
            let gas = p.shear.unwrap();
            let p0 = p.impurity_normal_stress.unwrap();
            assert!(
                (p0 - gas.p_yy).abs() < 1e-9,
                "d = {d}: {p0} vs {}",
                gas.p_yy
            );
            assert!(p.lambda_anisotropic.unwrap().abs() < 1e-9);
            assert!(
                predict(&m, Case::I, 0.0)
                    .unwrap()
                    .impurity_normal_stress
                    .is_none()
            );
        }
        // a heavy impurity is colder along y than on average (P0*_yy < 1): the estimate lies
        // above the isotropic Lambda
        let m = Mechanics::new(3, 0.9, 0.9, 4.0, 1.0).unwrap();
        let p = predict(&m, Case::II, 0.0).unwrap();
        assert!(p.impurity_normal_stress.unwrap() < 1.0);
        assert!(p.lambda_anisotropic.unwrap() > p.lambda.second.unwrap());
    }

    #[test]
    fn elastic_gas_has_elastic_coefficients_and_serialises() {
        let m = Mechanics::new(3, 1.0, 1.0, 1.0, 1.0).unwrap();
        let p = predict(&m, Case::I, 0.0).unwrap();
        assert_eq!(p.zeta_star, 0.0);
        assert!((p.eta_star - 1.0).abs() < 1e-14 && (p.lambda_star_ns - 1.0).abs() < 1e-14);
    }

    #[test]
    fn bad_phi_is_an_error() {
        let m = Mechanics::new(3, 0.9, 0.9, 1.0, 1.0).unwrap();
        for phi in [-0.1, 0.6, f64::NAN] {
            let e = predict(&m, Case::I, phi).unwrap_err().to_string();
            assert!(e.contains("phi = "), "{e}");
        }
    }

    #[test]
    fn dense_case_i_has_lambda_and_records_grad_as_failure() {
        let m = Mechanics::new(3, 0.8, 0.8, 2.0, 1.5).unwrap();
        let p = predict(&m, Case::I, 0.1).unwrap();
        assert!(p.chi_i.is_some() && p.lambda.second.is_some(), "{p:?}");
        assert!(p.chi_ii.is_none() && p.failures.iter().any(|f| f.starts_with("chi_ii")));
        // identical impurity: chi = 1, Lambda = 0 also in the dense gas
        let m = Mechanics::new(3, 0.8, 0.8, 1.0, 1.0).unwrap();
        let p = predict(&m, Case::I, 0.1).unwrap();
        assert!((p.chi.unwrap() - 1.0).abs() < 1e-10);
        for l in [p.lambda.first, p.lambda.modified, p.lambda.second] {
            assert!(l.unwrap().abs() < 1e-10, "{l:?}");
        }
    }

    #[test]
    fn lambda_at_measured_chi_matches_the_case_value_at_the_theory_chi() {
        let m = Mechanics::new(3, 0.9, 0.9, 2.0, 1.0).unwrap();
        let p = predict(&m, Case::II, 0.0).unwrap();
        let l = lambda_at_chi(&m, p.chi.unwrap()).unwrap();
        assert_eq!(l, p.lambda);
    }
}
