//! Theory values of the recipes: one quantity at one parameter point.
//!
//! An adapter over `granseg-theory`: [`value`] maps a quantity name of a recipe to the
//! theory function that computes it. Parameters (theory names, reduced units `m = sigma = 1`):
//! `d` (2 or 3, default 3), `alpha`, `alpha0` (default `alpha`), `mu` (default 1), `omega`
//! (default 1), `phi` (default 0, dilute), `case` (`"I"` or `"II"`, default `"I"`).
//!
//! A quantity whose theory function does not exist yet gives
//! [`TheoryValueError::Unavailable`]: the figure leaves the curve out and the report says
//! so (placeholders are marked, never faked).

use super::as_f64;
use granseg_core::Dimension;
use std::collections::BTreeMap;

/// The quantities a recipe may name, with their meaning.
pub const QUANTITIES: &[(&str, &str)] = &[
    (
        "chi_I",
        "temperature ratio T0/T of Case I, chi zeta0 = mu zeta (NS thermostat condition)",
    ),
    (
        "chi_II",
        "temperature ratio T0/T of Case II (Grad, impurity in simple shear flow)",
    ),
    (
        "chi_HCS",
        "temperature ratio of the homogeneous cooling state, zeta0 = zeta",
    ),
    (
        "Lambda_first",
        "thermal diffusion factor, standard first Sonine, with chi of `case`",
    ),
    (
        "Lambda_modified",
        "thermal diffusion factor, modified first Sonine, with chi of `case`",
    ),
    (
        "Lambda_second",
        "thermal diffusion factor, second Sonine, with chi of `case`",
    ),
    (
        "Lambda_second_anisotropic",
        "Case II (dilute): second Sonine Lambda over Grad's impurity normal stress P0*_yy \
         (case_ii_heavy_impurity.md, eq. 4)",
    ),
    (
        "P0yy_grad",
        "Case II (dilute): Grad's reduced impurity normal stress P0*_yy = T0_yy/T0 in simple \
         shear (shear_impurity.md); measured as P0yy_reduced",
    ),
    (
        "lambda_star_ns",
        "reduced thermal conductivity lambda/lambda0, NS, Case I (white noise)",
    ),
    (
        "lambda_star_grad",
        "reduced thermal conductivity lambda/lambda0, Grad, Case II (sheared)",
    ),
    (
        "a2",
        "fourth cumulant of the white-noise heated gas, first Sonine",
    ),
    (
        "zeta_star",
        "reduced cooling rate zeta/nu of the heated gas",
    ),
    (
        "eta_star",
        "reduced shear viscosity eta/eta0 of the heated gas, NS",
    ),
    (
        "marginal_mu_first",
        "mu on the marginal curve Lambda = 0 at given omega, first Sonine",
    ),
    (
        "marginal_mu_modified",
        "mu on Lambda = 0 at given omega, modified first Sonine",
    ),
    (
        "marginal_mu_second",
        "mu on Lambda = 0 at given omega, second Sonine",
    ),
];

/// Comma-separated list of the quantity names.
pub fn quantity_names() -> String {
    QUANTITIES
        .iter()
        .map(|(q, _)| *q)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why a theory value is missing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryValueError {
    /// The theory function is not in `granseg-theory` yet (placeholder).
    #[error("{quantity}: not available in granseg-theory yet (placeholder)")]
    Unavailable {
        /// The quantity.
        quantity: String,
    },
    /// A parameter is missing or out of range.
    #[error("{quantity}: parameter `{param}` = {value}: {expected}")]
    BadParam {
        /// The quantity.
        quantity: String,
        /// The parameter.
        param: String,
        /// Its value.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// The theory failed at this point (e.g. no root).
    #[error("{quantity}: {message}")]
    Failed {
        /// The quantity.
        quantity: String,
        /// The theory's message.
        message: String,
    },
}

/// A parameter point (theory names, see the module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Dimension.
    pub d: Dimension,
    /// Gas restitution.
    pub alpha: f64,
    /// Impurity-gas restitution.
    pub alpha0: f64,
    /// Mass ratio `m0/m`.
    pub mu: f64,
    /// Diameter ratio `sigma0/sigma`.
    pub omega: f64,
    /// Solid volume fraction.
    pub phi: f64,
    /// `true` for Case II (sheared), `false` for Case I (thermostat).
    pub case_ii: bool,
}

impl Point {
    /// Read a point from recipe parameters.
    pub fn from_params(
        quantity: &str,
        p: &BTreeMap<String, toml::Value>,
    ) -> Result<Point, TheoryValueError> {
        let bad = |param: &str, value: String, expected: &str| TheoryValueError::BadParam {
            quantity: quantity.to_string(),
            param: param.to_string(),
            value,
            expected: expected.to_string(),
        };
        let num = |k: &str, default: Option<f64>| -> Result<f64, TheoryValueError> {
            match p.get(k) {
                Some(v) => as_f64(v).ok_or_else(|| bad(k, v.to_string(), "a number")),
                None => default.ok_or_else(|| bad(k, "(missing)".into(), "required")),
            }
        };
        let d = num("d", Some(3.0))?;
        let d = Dimension::new(d as u32)
            .map_err(|_| bad("d", d.to_string(), "2 or 3"))
            .and_then(|dim| {
                if d == 2.0 || d == 3.0 {
                    Ok(dim)
                } else {
                    Err(bad("d", d.to_string(), "2 or 3"))
                }
            })?;
        let alpha = num("alpha", None)?;
        let alpha0 = num("alpha0", Some(alpha))?;
        let mu = num("mu", Some(1.0))?;
        let omega = num("omega", Some(1.0))?;
        let phi = num("phi", Some(0.0))?;
        let case_ii = match p.get("case") {
            None => false,
            Some(toml::Value::String(s)) if s == "I" => false,
            Some(toml::Value::String(s)) if s == "II" => true,
            Some(v) => return Err(bad("case", v.to_string(), "\"I\" or \"II\"")),
        };
        Ok(Point {
            d,
            alpha,
            alpha0,
            mu,
            omega,
            phi,
            case_ii,
        })
    }
}

/// The value of `quantity` at the parameters `p`.
pub fn value(quantity: &str, p: &BTreeMap<String, toml::Value>) -> Result<f64, TheoryValueError> {
    let pt = Point::from_params(quantity, p)?;
    value_at(quantity, &pt)
}

fn failed(quantity: &str, e: impl std::fmt::Display) -> TheoryValueError {
    TheoryValueError::Failed {
        quantity: quantity.to_string(),
        message: e.to_string(),
    }
}

fn unavailable(quantity: &str) -> TheoryValueError {
    TheoryValueError::Unavailable {
        quantity: quantity.to_string(),
    }
}

/// The value of `quantity` at the point `pt`.
///
/// Sources: [`granseg_theory::prediction::predict`] for everything it provides; Grad's
/// `chi_II` ([`granseg_theory::shear::impurity::temperature_ratio`]) and Case II `lambda*`
/// ([`granseg_theory::shear::couette::thermal_conductivity`]) directly if the aggregator
/// does not fill them; the Case I marginal curve from
/// [`granseg_theory::diffusion::enskog::marginal_mass_ratio`] (Boltzmann at `phi = 0`,
/// Enskog at `phi > 0`; the root closest to `mu = 1`); the Case II marginal curve by
/// Brent's method ([`granseg_core::numerics::brent`]) in `ln mu` on `Lambda(mu) = 0` (with
/// `chi_II`) at fixed `omega`, bracketed by a scan of `mu` over `[1/64, 64]`.
pub fn value_at(quantity: &str, pt: &Point) -> Result<f64, TheoryValueError> {
    use granseg_theory::prediction::{Case, predict};
    let mech = granseg_core::Mechanics::new(pt.d.get(), pt.alpha, pt.alpha0, pt.mu, pt.omega)
        .map_err(|e| TheoryValueError::BadParam {
            quantity: quantity.to_string(),
            param: "mechanics".into(),
            value: format!(
                "alpha = {}, alpha0 = {}, mu = {}, omega = {}",
                pt.alpha, pt.alpha0, pt.mu, pt.omega
            ),
            expected: e.to_string(),
        })?;
    let case = if pt.case_ii { Case::II } else { Case::I };
    let pred = || {
        predict(&mech, case, pt.phi).map_err(|e| {
            if pt.phi != 0.0 {
                TheoryValueError::Unavailable {
                    quantity: format!("{quantity} at phi = {} ({e})", pt.phi),
                }
            } else {
                failed(quantity, e)
            }
        })
    };
    let opt = |v: Option<f64>, why: &str| -> Result<f64, TheoryValueError> {
        v.ok_or_else(|| {
            let p = pred().ok();
            let reason = p
                .and_then(|p| p.failures.iter().find(|f| f.starts_with(why)).cloned())
                .unwrap_or_default();
            if reason.contains("not implemented") || reason.is_empty() {
                unavailable(quantity)
            } else {
                failed(quantity, reason)
            }
        })
    };
    let sonine = |p: &granseg_theory::prediction::Prediction, level: &str| match level {
        "first" => p.lambda.first,
        "modified" => p.lambda.modified,
        _ => p.lambda.second,
    };
    match quantity {
        "a2" => Ok(pred()?.a2),
        "zeta_star" => Ok(pred()?.zeta_star),
        "eta_star" => Ok(pred()?.eta_star),
        "lambda_star_ns" => Ok(pred()?.lambda_star_ns),
        "lambda_star_grad" => match pred()?.lambda_star_grad {
            Some(v) => Ok(v),
            None if pt.phi == 0.0 => {
                granseg_theory::shear::couette::thermal_conductivity(pt.d, pt.alpha)
                    .map_err(|e| failed(quantity, e))
            }
            None => Err(unavailable(quantity)),
        },
        "chi_I" => opt(pred()?.chi_i, "chi_i"),
        "chi_HCS" => opt(pred()?.chi_hcs, "chi_hcs"),
        "chi_II" => match pred()?.chi_ii {
            Some(v) => Ok(v),
            None if pt.phi == 0.0 => granseg_theory::shear::impurity::temperature_ratio(&mech)
                .map_err(|e| failed(quantity, e)),
            None => Err(unavailable(quantity)),
        },
        "Lambda_first" | "Lambda_modified" | "Lambda_second" => {
            let level = &quantity["Lambda_".len()..];
            let p = pred()?;
            opt(sonine(&p, level), "lambda")
        }
        "Lambda_second_anisotropic" => {
            if !pt.case_ii {
                return Err(failed(
                    quantity,
                    "defined for Case II only (the sheared impurity's anisotropy)",
                ));
            }
            opt(pred()?.lambda_anisotropic, "impurity_normal_stress")
        }
        "P0yy_grad" => {
            if !pt.case_ii {
                return Err(failed(
                    quantity,
                    "defined for Case II only (the sheared impurity's anisotropy)",
                ));
            }
            opt(pred()?.impurity_normal_stress, "impurity_normal_stress")
        }
        "marginal_mu_first" | "marginal_mu_modified" | "marginal_mu_second" => {
            let level = &quantity["marginal_mu_".len()..];
            if pt.case_ii {
                marginal_mu(quantity, pt, level)
            } else {
                use granseg_theory::diffusion::SonineApproximation as S;
                use granseg_theory::diffusion::enskog::{MarginalSearch, marginal_mass_ratio};
                let sonine = match level {
                    "first" => S::FirstStandard,
                    "modified" => S::FirstModified,
                    _ => S::Second,
                };
                marginal_mass_ratio(
                    pt.d,
                    pt.alpha,
                    pt.alpha0,
                    pt.omega,
                    pt.phi,
                    sonine,
                    granseg_theory::gas::transport::CumulantCorrection::FirstSonine,
                    MarginalSearch::default(),
                )
                .map_err(|e| failed(quantity, e))
            }
        }
        _ => Err(TheoryValueError::BadParam {
            quantity: quantity.to_string(),
            param: "quantity".into(),
            value: quantity.to_string(),
            expected: format!("one of {}", quantity_names()),
        }),
    }
}

/// `mu` on the marginal curve `Lambda(mu; omega) = 0` at the point's `omega` (Sonine
/// `level`): a scan of `ln mu` over `[1/64, 64]` (48 steps) for sign changes, then Brent.
/// The trivial root `mu = 1` at `omega = 1, alpha0 = alpha` is a genuine point of the curve.
/// More than one sign change: the one closest to `mu = omega^d` (equal mass density) is taken.
/// Used for Case II only (Case I uses the theory crate's own search).
fn marginal_mu(quantity: &str, pt: &Point, level: &str) -> Result<f64, TheoryValueError> {
    let lambda_at = |ln_mu: f64| -> Result<f64, TheoryValueError> {
        let mut q = *pt;
        q.mu = ln_mu.exp();
        value_at(&format!("Lambda_{level}"), &q)
    };
    // Fail early (and say why) when Lambda is not available at all.
    lambda_at(0.0)?;
    let f = |x: f64| lambda_at(x).unwrap_or(f64::NAN);
    let (lo, hi) = ((1.0f64 / 64.0).ln(), 64f64.ln());
    let brackets = granseg_core::numerics::sign_changes(f, lo, hi, 48, false);
    let target = pt.d.f() * pt.omega.ln();
    let best = brackets
        .iter()
        .min_by(|a, b| {
            let da = (0.5 * (a.0 + a.1) - target).abs();
            let db = (0.5 * (b.0 + b.1) - target).abs();
            da.total_cmp(&db)
        })
        .ok_or_else(|| TheoryValueError::Failed {
            quantity: quantity.to_string(),
            message: format!(
                "no sign change of Lambda for mu in [1/64, 64] at omega = {}",
                pt.omega
            ),
        })?;
    granseg_core::numerics::brent(quantity, f, best.0, best.1, 1e-10)
        .map(f64::exp)
        .map_err(|e| failed(quantity, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(s: &str) -> BTreeMap<String, toml::Value> {
        toml::from_str(s).unwrap()
    }

    #[test]
    fn elastic_gas_and_placeholders() {
        let p = params("d = 3\nalpha = 1.0");
        assert!((value("lambda_star_ns", &p).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(value("zeta_star", &p).unwrap(), 0.0);
        let e = value("alpha_x", &p).unwrap_err().to_string();
        assert!(e.contains("one of"), "{e}");
        let e = value("a2", &params("d = 4\nalpha = 0.9"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("`d`"), "{e}");
        let e = value("chi_I", &params("alpha = 0.9\ncase = 'III'")).unwrap_err();
        assert!(e.to_string().contains("case"), "{e}");
    }

    #[test]
    fn identical_impurity_has_chi_one_in_case_ii() {
        // PHYSICS.md section 4: mu = omega = 1, alpha0 = alpha gives chi = 1.
        let p = params("alpha = 0.8\ncase = 'II'");
        let chi = value("chi_II", &p).unwrap();
        assert!((chi - 1.0).abs() < 1e-9, "{chi}");
        let l = value("lambda_star_grad", &params("alpha = 1.0")).unwrap();
        assert!((l - 1.0).abs() < 1e-9, "{l}");
    }

    #[test]
    fn anisotropic_lambda_is_case_ii_only() {
        // identical impurity: Lambda = 0 whatever its normal stress
        let l = value(
            "Lambda_second_anisotropic",
            &params(
                "alpha = 0.9
case = 'II'",
            ),
        )
        .unwrap();
        assert!(l.abs() < 1e-9, "{l}");
        // heavy sheared impurity: P0*_yy < 1 raises the estimate above the isotropic value
        let p = params(
            "alpha = 0.9
mu = 4.0
case = 'II'",
        );
        let (a, b) = (
            value("Lambda_second_anisotropic", &p).unwrap(),
            value("Lambda_second", &p).unwrap(),
        );
        assert!(a > b && b > 0.0, "{a} vs {b}");
        let e = value(
            "Lambda_second_anisotropic",
            &params(
                "alpha = 0.9
mu = 4.0",
            ),
        )
        .unwrap_err();
        assert!(e.to_string().contains("Case II"), "{e}");
    }

    #[test]
    fn grad_normal_stress_is_one_for_identical_impurity_and_below_one_for_heavy() {
        // the identical impurity has the gas's normal stress, below 1 in shear
        let pg = granseg_theory::shear::simple_shear::SimpleShearState::new(
            Dimension::new(3).unwrap(),
            0.9,
        )
        .unwrap()
        .p_yy;
        let p1 = value("P0yy_grad", &params("alpha = 0.9\ncase = 'II'")).unwrap();
        assert!((p1 - pg).abs() < 1e-9 && p1 < 1.0, "{p1} vs {pg}");
        let p4 = value("P0yy_grad", &params("alpha = 0.9\nmu = 4.0\ncase = 'II'")).unwrap();
        assert!(p4 < p1, "{p4} vs {p1}");
        assert!(value("P0yy_grad", &params("alpha = 0.9")).is_err());
    }
}
