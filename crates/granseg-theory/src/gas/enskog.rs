//! Homogeneous states of the moderately dense (Enskog) granular gas: cooling rate and fourth
//! cumulant of the white-noise heated state and of the homogeneous cooling state.
//!
//! For a spatially uniform state both contact values in the Enskog operator equal `g(phi)` and
//! both distributions are evaluated at the same point, so the homogeneous Enskog operator is
//! `g(phi)` times the Boltzmann one, `J_E[f, f] = g J_B[f, f]`. Every collisional moment is then
//! `g` times its dilute value, and
//!
//! * the cooling rate is `zeta_E = g zeta_B`;
//! * the fourth cumulant is *independent of `phi`*: the `a2` equation of the white-noise state,
//!   `mu_4 = (d+2) mu_2` (`mu_p = -int c^p J`), and that of the HCS,
//!   `mu_4 = (d+2)(1+a2) mu_2`, are homogeneous of degree one in the collision operator, so the
//!   factor `g` cancels ([`super::cooling::a2_white_noise`], [`super::cooling::a2_hcs`]).
//!
//! Units. With the Enskog pressure `p = n T p*`, `p* = 1 + 2^(d-2)(1+alpha) phi g`
//! ([`super::contact::compressibility_factor`]), PHYSICS.md reduces rates with `nu = p/eta0`:
//! $$ \frac{\zeta}{\nu} = \frac{g}{p^*}\,\frac{d+2}{4d}(1-\alpha^2)\Big(1+\frac{3}{16}a_2\Big)
//!    \qquad(\text{[`cooling_rate`]}), $$
//! while the Enskog literature (Garzo and Dufty 1999; Garzo and Montanero 2002) reduces with the
//! dilute `nu0 = nT/eta0`, `zeta/nu0 = g (d+2)(1-alpha^2)/(4d) (1 + 3a2/16)`
//! ([`cooling_rate_dilute_units`]). Both reduce to [`super::cooling::cooling_rate`] as
//! `phi -> 0`. The white-noise intensity that balances cooling is `m xi^2 = T zeta`.
//! Derivation: `docs/derivations/gas_enskog_homogeneous.md`.

use super::contact::{compressibility_factor, contact_value};
use super::cooling::{self, ReferenceState};
use crate::error::Result;
use granseg_core::Dimension;
use granseg_core::error::check_restitution;

/// Fourth cumulant `a2` of the dense gas in the reference state `state` (first Sonine):
/// equal to the dilute value for every `phi` (see the module doc).
///
/// Errors: `alpha` outside `(0, 1]`; `phi` outside the range of
/// [`super::contact::check_volume_fraction`].
pub fn a2(d: Dimension, alpha: f64, phi: f64, state: ReferenceState) -> Result<f64> {
    check_restitution("alpha", alpha)?;
    contact_value(d, phi)?;
    Ok(cooling::a2(d, alpha, state))
}

/// Reduced Enskog cooling rate in units of `nu = p/eta0` with the Enskog pressure:
/// `zeta/nu = (g/p*) (d+2)(1-alpha^2)/(4d) (1 + 3 a2/16)`, `p* = 1 + 2^(d-2)(1+alpha) phi g`.
///
/// Errors: `alpha` outside `(0, 1]`; `phi` outside the range of
/// [`super::contact::check_volume_fraction`].
pub fn cooling_rate(d: Dimension, alpha: f64, phi: f64, a2: f64) -> Result<f64> {
    let p_star = compressibility_factor(d, alpha, phi)?;
    Ok(cooling_rate_dilute_units(d, alpha, phi, a2)? / p_star)
}

/// Reduced Enskog cooling rate in units of the dilute `nu0 = nT/eta0`:
/// `zeta/nu0 = g(phi) (d+2)(1-alpha^2)/(4d) (1 + 3 a2/16)`.
///
/// Errors: `alpha` outside `(0, 1]`; `phi` outside the range of
/// [`super::contact::check_volume_fraction`].
pub fn cooling_rate_dilute_units(d: Dimension, alpha: f64, phi: f64, a2: f64) -> Result<f64> {
    check_restitution("alpha", alpha)?;
    let g = contact_value(d, phi)?;
    Ok(g * cooling::cooling_rate(d, alpha, a2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dilute_limit_to_round_off() {
        for d in [Dimension::Two, Dimension::Three] {
            for alpha in [0.3, 0.8, 1.0] {
                for state in [ReferenceState::WhiteNoise, ReferenceState::Hcs] {
                    let a = cooling::a2(d, alpha, state);
                    assert_eq!(a2(d, alpha, 1e-3, state).unwrap(), a);
                    let z = cooling::cooling_rate(d, alpha, a);
                    let ze = cooling_rate(d, alpha, 1e-15, a).unwrap();
                    assert!(
                        (ze - z).abs() <= 1e-14 * z.abs().max(1e-300),
                        "{d} {alpha}: {ze} {z}"
                    );
                }
            }
        }
    }
}
