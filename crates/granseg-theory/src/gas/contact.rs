//! Pair correlation at contact and the equation of state of the moderately dense (Enskog)
//! gas of inelastic hard disks (`d = 2`) or spheres (`d = 3`).
//!
//! Solid volume fraction of the gas: `phi = n V_d(sigma)`, `V_2 = pi sigma^2/4`,
//! `V_3 = pi sigma^3/6`.
//!
//! * **Monocomponent contact value** `g(phi)` ([`contact_value`]): Carnahan and Starling (1969)
//!   in 3-D, `g = (1 - phi/2)/(1 - phi)^3`; Henderson (1975) in 2-D,
//!   `g = (1 - 7 phi/16)/(1 - phi)^2`.
//! * **Impurity-gas contact value in the tracer limit** `g0(phi, omega)`
//!   ([`impurity_contact_value`]), `omega = sigma0/sigma`, `R = sigma sigma0/(sigma + sigma0) / sigma
//!   = omega/(1 + omega)`. 3-D: Boublik (1970), Mansoori, Carnahan, Starling and Leland (1971),
//!   `g_ij = 1/(1-phi) + 3 R_ij xi_2/(1-phi)^2 + 2 R_ij^2 xi_2^2/(1-phi)^3` with
//!   `R_ij = sigma_i sigma_j/(sigma_i + sigma_j)`, `xi_2 = (pi/6) sum_k n_k sigma_k^2`; in the tracer
//!   limit `xi_2 = phi/sigma`, so `g0 = 1/(1-phi) + 3 R phi/(1-phi)^2 + 2 R^2 phi^2/(1-phi)^3`.
//!   2-D: Jenkins and Mancini (1987),
//!   `g_ij = 1/(1-phi) + (9/8) R_ij (M1/M2) phi/(1-phi)^2`, `M_l = sum_k n_k sigma_k^l`; tracer limit
//!   `M1/M2 = 1/sigma`, so `g0 = 1/(1-phi) + (9/8) R phi/(1-phi)^2`. At `omega = 1` (`R = 1/2`)
//!   both reduce exactly to the monocomponent `g` (Carnahan-Starling, Henderson).
//! * **Equation of state** ([`compressibility_factor`]): the Enskog pressure of the inelastic gas
//!   `p = n T [1 + 2^(d-2) (1 + alpha) phi g(phi)]` (the collisional transfer of momentum,
//!   reduced by the factor `(1+alpha)/2` relative to the elastic virial term).
//!
//! Valid volume fractions: `0 < phi < 0.5` for spheres (below freezing, 0.494), `0 < phi < 0.65`
//! for disks (below the fluid-hexatic transition near 0.70, where Henderson's form is accurate
//! to about 1%). Derivation and references: `docs/derivations/gas_enskog_homogeneous.md`.

use crate::error::Result;
use granseg_core::Dimension;
use granseg_core::error::{CoreError, check_positive, check_restitution};

/// Upper bound (exclusive) of the volume fraction accepted for dimension `d`:
/// `0.5` for spheres, `0.65` for disks.
pub fn max_volume_fraction(d: Dimension) -> f64 {
    match d {
        Dimension::Two => 0.65,
        Dimension::Three => 0.5,
    }
}

/// Check `phi` in `(0, max_volume_fraction(d))`; the error names `phi`, the value and the range.
pub fn check_volume_fraction(d: Dimension, phi: f64) -> Result<f64> {
    let max = max_volume_fraction(d);
    if phi.is_finite() && phi > 0.0 && phi < max {
        Ok(phi)
    } else {
        let what = match d {
            Dimension::Two => "disks",
            Dimension::Three => "spheres",
        };
        Err(
            CoreError::out_of_range("phi", phi, &format!("in (0, {max}) for {what} (d = {d})"))
                .into(),
        )
    }
}

/// Contact value of the pair correlation of the monocomponent gas:
/// Carnahan-Starling `g = (1 - phi/2)/(1 - phi)^3` (`d = 3`) or Henderson
/// `g = (1 - 7 phi/16)/(1 - phi)^2` (`d = 2`). `g -> 1` as `phi -> 0`.
///
/// Errors: `phi` outside the range of [`check_volume_fraction`].
pub fn contact_value(d: Dimension, phi: f64) -> Result<f64> {
    check_volume_fraction(d, phi)?;
    Ok(contact_value_unchecked(d, phi))
}

pub(crate) fn contact_value_unchecked(d: Dimension, phi: f64) -> f64 {
    match d {
        Dimension::Two => (1.0 - 7.0 * phi / 16.0) / ((1.0 - phi) * (1.0 - phi)),
        Dimension::Three => (1.0 - 0.5 * phi) / (1.0 - phi).powi(3),
    }
}

/// `d ln g / d ln phi = phi g'(phi)/g(phi)`, used by the density derivatives of the Enskog
/// theory, with `g' = (5/2 - phi)/(1-phi)^4` (Carnahan-Starling, `d = 3`) and
/// `g' = (25/16 - 7 phi/16)/(1-phi)^3` (Henderson, `d = 2`).
///
/// Errors: `phi` outside the range of [`check_volume_fraction`].
pub fn contact_value_log_derivative(d: Dimension, phi: f64) -> Result<f64> {
    check_volume_fraction(d, phi)?;
    let g = contact_value_unchecked(d, phi);
    let dg = match d {
        Dimension::Two => (25.0 / 16.0 - 7.0 * phi / 16.0) / (1.0 - phi).powi(3),
        Dimension::Three => (2.5 - phi) / (1.0 - phi).powi(4),
    };
    Ok(phi * dg / g)
}

/// Impurity-gas contact value in the tracer limit, `omega = sigma0/sigma`, `R = omega/(1+omega)`:
/// 3-D (BMCSL) `g0 = 1/(1-phi) + 3 R phi/(1-phi)^2 + 2 R^2 phi^2/(1-phi)^3`;
/// 2-D (Jenkins-Mancini) `g0 = 1/(1-phi) + (9/8) R phi/(1-phi)^2`.
/// Equal to [`contact_value`] at `omega = 1`; `g0 -> 1` as `phi -> 0`.
///
/// Errors: `phi` outside the range of [`check_volume_fraction`]; `omega` not positive and finite.
pub fn impurity_contact_value(d: Dimension, phi: f64, omega: f64) -> Result<f64> {
    check_volume_fraction(d, phi)?;
    check_positive("omega", omega)?;
    let r = omega / (1.0 + omega);
    let e = 1.0 - phi;
    Ok(match d {
        Dimension::Two => 1.0 / e + 9.0 / 8.0 * r * phi / (e * e),
        Dimension::Three => 1.0 / e + 3.0 * r * phi / (e * e) + 2.0 * r * r * phi * phi / e.powi(3),
    })
}

/// Reduced Enskog pressure (compressibility factor) of the inelastic gas,
/// `p* = p/(nT) = 1 + 2^(d-2) (1 + alpha) phi g(phi)`.
///
/// Errors: `alpha` outside `(0, 1]`; `phi` outside the range of [`check_volume_fraction`].
pub fn compressibility_factor(d: Dimension, alpha: f64, phi: f64) -> Result<f64> {
    check_restitution("alpha", alpha)?;
    let g = contact_value(d, phi)?;
    Ok(1.0 + 2f64.powi(d.get() as i32 - 2) * (1.0 + alpha) * phi * g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impurity_value_reduces_to_monocomponent_at_omega_one() {
        for d in [Dimension::Two, Dimension::Three] {
            for phi in [1e-6, 0.05, 0.1, 0.2, 0.3, 0.45] {
                let g = contact_value(d, phi).unwrap();
                let g0 = impurity_contact_value(d, phi, 1.0).unwrap();
                assert!((g - g0).abs() < 1e-14 * g, "{d} {phi}: {g} {g0}");
            }
        }
    }

    #[test]
    fn log_derivative_matches_finite_difference() {
        for d in [Dimension::Two, Dimension::Three] {
            for phi in [0.05, 0.2, 0.4] {
                let h = 1e-6;
                let fd = phi
                    * (contact_value(d, phi + h).unwrap().ln()
                        - contact_value(d, phi - h).unwrap().ln())
                    / (2.0 * h);
                let an = contact_value_log_derivative(d, phi).unwrap();
                assert!((fd - an).abs() < 1e-8, "{d} {phi}: {fd} {an}");
            }
        }
    }

    #[test]
    fn phi_range_errors_name_phi_and_range() {
        for (d, bad) in [
            (Dimension::Three, 0.5),
            (Dimension::Three, 0.0),
            (Dimension::Three, -0.1),
            (Dimension::Two, 0.7),
            (Dimension::Two, f64::NAN),
        ] {
            let e = contact_value(d, bad).unwrap_err().to_string();
            assert!(
                e.contains("phi") && e.contains(&format!("(0, {})", max_volume_fraction(d))),
                "{e}"
            );
        }
        let e = impurity_contact_value(Dimension::Three, 0.1, -1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("omega"), "{e}");
    }

    #[test]
    fn known_values() {
        // Carnahan-Starling at phi = 0.1: (0.95)/(0.9^3)
        let g = contact_value(Dimension::Three, 0.1).unwrap();
        assert!((g - 0.95 / 0.729).abs() < 1e-14);
        // elastic EOS p* = 1 + 4 phi g (spheres), 1 + 2 phi g (disks)
        let p = compressibility_factor(Dimension::Three, 1.0, 0.1).unwrap();
        assert!((p - (1.0 + 0.4 * g)).abs() < 1e-14);
        let g2 = contact_value(Dimension::Two, 0.1).unwrap();
        let p2 = compressibility_factor(Dimension::Two, 1.0, 0.1).unwrap();
        assert!((p2 - (1.0 + 0.2 * g2)).abs() < 1e-14);
    }
}
