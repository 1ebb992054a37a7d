//! The impurity (tracer): cooling rate, fourth cumulant and temperature ratios.
//!
//! The impurity (mass `m0 = mu m`, diameter `sigma0 = omega sigma`, restitution `alpha0`
//! against the gas) obeys the Boltzmann-Lorentz equation in a gas of density `n` and
//! temperature `T`; its temperature is `T0 = chi T`. With Maxwellians at `T0` and `T`
//! (Garzo and Dufty 1999, PRE 60, 5706, tracer limit) the reduced cooling rate is
//! $$ \zeta_0^* = \frac{\zeta_0}{\nu} = \frac{\sqrt2\,(d+2)}{4d}
//!    \Big(\frac{1+\omega}{2}\Big)^{d-1}\beta\,\sqrt{1+\frac{\chi}{\mu}}
//!    \Big[2-\beta\Big(1+\frac{\mu}{\chi}\Big)\Big],\qquad \beta=\frac{1+\alpha_0}{1+\mu}, $$
//! `nu = p/eta0` ([`crate::gas::units`]). The first-Sonine corrections (gas cumulant `a2`,
//! impurity cumulant `a0`, both linear) come from the closed-form collision moments of
//! `docs/derivations/tracer_collision_elements.md`.
//!
//! Temperature ratios:
//! * Case I (white noise with the same acceleration covariance `xi^2` for both species):
//!   `m xi^2 = zeta T`, `m0 xi^2 = zeta0 T0`, hence `chi zeta0*(chi) = mu zeta*`
//!   ([`temperature_ratio_white_noise`]).
//! * Homogeneous cooling state: `zeta0(chi) = zeta` ([`temperature_ratio_hcs`]).
//!
//! Reduced units: `m = sigma = 1`, gas temperature `T = 1`. Derivations:
//! `docs/derivations/tracer_cooling_rate.md`, `docs/derivations/tracer_cumulant.md`,
//! `docs/derivations/tracer_temperature_ratio.md`.

pub(crate) mod elements;

use crate::error::{Result, TheoryError};
use crate::gas::cooling::{a2_white_noise, cooling_rate as gas_cooling_rate};
use crate::gas::transport::CumulantCorrection;
use granseg_core::numerics::brent;
use granseg_core::{CoreError, Dimension, Mechanics};

/// Collision prefactor `P = (sigma_bar/sigma)^(d-1) Omega_d / (sqrt(2 pi) nu)` in reduced
/// units (`n = sigma = T = m = 1`, `nu = 8 pi^((d-1)/2)/((d+2) Gamma(d/2))`), so that a
/// Boltzmann-Lorentz collision integral of polynomials over Maxwellians equals
/// `P sqrt(1 + x) R(x, beta)` with `x = chi/mu` (`docs/derivations/tracer_collision_elements.md`).
/// Equivalently `P = (sigma_bar/sigma)^(d-1) (d+2)/(4 sqrt 2)`.
pub fn collision_prefactor(d: Dimension, omega: f64) -> f64 {
    let x = d.f();
    let sbar = 0.5 * (1.0 + omega);
    sbar.powi(d.get() as i32 - 1) * (x + 2.0) / (4.0 * 2f64.sqrt())
}

/// `x = chi/mu = (T0/m0)/(T/m)` and `beta = (1 + alpha0)/(1 + mu)`, the two combinations the
/// collision integrals depend on.
#[inline]
pub(crate) fn x_beta(mu: f64, alpha0: f64, chi: f64) -> (f64, f64) {
    (chi / mu, (1.0 + alpha0) / (1.0 + mu))
}

/// Scalar collision moments `R` of `V0^2` and `V0^4` (pieces: Maxwellian, impurity
/// cumulant, gas cumulant), without the prefactor `P sqrt(1+x)`.
#[inline]
pub(crate) fn scalar_moments(d: Dimension, x: f64, beta: f64) -> [[f64; 3]; 2] {
    match d {
        Dimension::Two => elements::scalar_d2(x, beta),
        Dimension::Three => elements::scalar_d3(x, beta),
    }
}

/// Closed-form Boltzmann-Lorentz collision elements `R(x, beta)` (the integrals equal
/// `Omega_d sqrt(1+x)/sqrt(2 pi) R` with `n = n0 = 1`, `sigma_bar = 1`, gas `T = m = 1`,
/// `x = chi/mu`, `beta = (1+alpha0)/(1+mu)`; `docs/derivations/tracer_collision_elements.md`).
/// Test functions `psi_i = V0 P_i(c0^2)`, `c0^2 = V0^2/(2x)`, `c^2 = V^2/2`, Sonine polynomials
/// `P_0 = 1`, `P_1 = (d+2)/2 - c^2`, `P_2 = c^4/2 - (d+4)c^2/2 + (d+2)(d+4)/8`, and
/// `S2(c^2) = c^4/2 - (d+2)c^2/2 + d(d+2)/8`; `g = v0 - v`, `v0' = v0 - beta (s.g) s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionElements {
    /// `lorentz[i][j][p]`: `int f0_M(v0) f_M(v) w_p sum_a v0_a P_j(c0^2) [psi_i,a(v0') - psi_i,a(v0)]`
    /// with the collision kernel; `w_0 = 1`, `w_1 = S2(c0^2)` (trial weight), `w_2 = S2(c^2)`
    /// (gas partner).
    pub lorentz: [[[f64; 3]; 3]; 3],
    /// `thermal_force[i][l][p]`: as `lorentz` with the trial `v_a P_l(c^2)` on the gas;
    /// `w_0 = 1`, `w_1 = S2(c0^2)` (impurity partner), `w_2 = S2(c^2)` (gas trial weight).
    pub thermal_force: [[[f64; 3]; 3]; 3],
    /// `scalar[k][p]`: moments of `|v0|^2` (`k = 0`) and `|v0|^4` (`k = 1`),
    /// `w_0 = 1`, `w_1 = S2(c0^2)`, `w_2 = S2(c^2)`.
    pub scalar: [[f64; 3]; 2],
}

/// Evaluate [`CollisionElements`] at `x = chi/mu > 0` and `beta = (1+alpha0)/(1+mu)`.
pub fn collision_elements(d: Dimension, x: f64, beta: f64) -> CollisionElements {
    let mut lorentz = [[[0.0; 3]; 3]; 3];
    let mut thermal_force = [[[0.0; 3]; 3]; 3];
    match d {
        Dimension::Two => elements::vector_d2(x, beta, &mut lorentz, &mut thermal_force),
        Dimension::Three => elements::vector_d3(x, beta, &mut lorentz, &mut thermal_force),
    }
    CollisionElements {
        lorentz,
        thermal_force,
        scalar: scalar_moments(d, x, beta),
    }
}

fn check_chi(chi: f64) -> Result<f64> {
    if chi.is_finite() && chi > 0.0 {
        Ok(chi)
    } else {
        Err(CoreError::out_of_range("chi", chi, "finite and > 0").into())
    }
}

fn check_a(name: &str, a: f64) -> Result<f64> {
    if a.is_finite() && a.abs() < 1.0 {
        Ok(a)
    } else {
        Err(CoreError::out_of_range(name, a, "finite with |value| < 1 (first Sonine)").into())
    }
}

/// Reduced impurity cooling rate with Maxwellian impurity and gas (Garzo and Dufty 1999):
/// `zeta0* = sqrt2 (d+2)/(4d) ((1+omega)/2)^(d-1) beta sqrt(1+chi/mu) [2 - beta (1+mu/chi)]`,
/// `beta = (1+alpha0)/(1+mu)`, `zeta0* = zeta0/nu`, `nu = p/eta0`.
/// `chi = T0/T` must be finite and positive. Derivation: `docs/derivations/tracer_cooling_rate.md`.
pub fn cooling_rate_maxwellian(mech: &Mechanics, chi: f64) -> Result<f64> {
    mech.validate()?;
    check_chi(chi)?;
    Ok(zeta0_maxwellian_raw(mech, chi))
}

#[inline]
pub(crate) fn zeta0_maxwellian_raw(mech: &Mechanics, chi: f64) -> f64 {
    let imp = &mech.impurity;
    let (_, beta) = x_beta(imp.mu, imp.alpha0, chi);
    let dd = mech.d.f();
    2f64.sqrt() * (dd + 2.0) / (4.0 * dd)
        * (0.5 * (1.0 + imp.omega)).powi(mech.d.get() as i32 - 1)
        * beta
        * (1.0 + chi / imp.mu).sqrt()
        * (2.0 - beta * (1.0 + imp.mu / chi))
}

/// Reduced impurity cooling rate to first order in the cumulants:
/// `zeta0* = -(P sqrt(1+x)/(d x)) [R2 + a0 R2_a0 + a2 R2_a2]`, where `R2` is the collision
/// moment of `V0^2` over `f0 = f0_M [1 + a0 S2(c0^2)]` and `f = f_M [1 + a2 S2(c^2)]`
/// (`x = chi/mu`, [`collision_prefactor`] `P`). With `a0 = a2 = 0` it equals
/// [`cooling_rate_maxwellian`]; for an impurity identical to the gas with `a0 = a2` it equals the
/// gas's `zeta* (1 + 3 a2/16)`. Derivation: `docs/derivations/tracer_cooling_rate.md`.
pub fn cooling_rate(mech: &Mechanics, chi: f64, a2: f64, a0: f64) -> Result<f64> {
    mech.validate()?;
    check_chi(chi)?;
    check_a("a2", a2)?;
    check_a("a0", a0)?;
    Ok(zeta0_raw(mech, chi, a2, a0))
}

#[inline]
pub(crate) fn zeta0_raw(mech: &Mechanics, chi: f64, a2: f64, a0: f64) -> f64 {
    let imp = &mech.impurity;
    let (x, beta) = x_beta(imp.mu, imp.alpha0, chi);
    let m = scalar_moments(mech.d, x, beta);
    let p = collision_prefactor(mech.d, imp.omega) * (1.0 + x).sqrt();
    -p / (mech.d.f() * x) * (m[0][0] + a0 * m[0][1] + a2 * m[0][2])
}

/// The impurity's own fourth cumulant `a0` (first Sonine, linear in `a0` and `a2`) in the
/// white-noise heated gas with the local balance `m0 xi^2 = zeta0 T0` at the given `chi`:
/// the steady fourth-moment balance `2 d (d+2) x^2 zeta0* + R4 P sqrt(1+x) = 0`
/// (`x = chi/mu`, `R4` the collision moment of `V0^4`) solved for `a0`:
/// `a0 = -[R4 - 2(d+2) x R2 + a2 (R4_a2 - 2(d+2) x R2_a2)] / [R4_a0 - 2(d+2) x R2_a0]`.
/// Independent of `omega`. For an impurity identical to the gas it reproduces the gas's
/// white-noise `a2` ([`crate::gas::cooling::a2_white_noise`]). Derivation:
/// `docs/derivations/tracer_cumulant.md`.
pub fn fourth_cumulant(mech: &Mechanics, chi: f64, a2: f64) -> Result<f64> {
    mech.validate()?;
    check_chi(chi)?;
    check_a("a2", a2)?;
    let a0 = a0_raw(mech, chi, a2);
    if a0.is_finite() {
        Ok(a0)
    } else {
        Err(TheoryError::NoSolution {
            what: "impurity fourth cumulant a0".into(),
            reason: format!("singular fourth-moment balance at chi = {chi}"),
        })
    }
}

#[inline]
pub(crate) fn a0_raw(mech: &Mechanics, chi: f64, a2: f64) -> f64 {
    let imp = &mech.impurity;
    let (x, beta) = x_beta(imp.mu, imp.alpha0, chi);
    let m = scalar_moments(mech.d, x, beta);
    let c = 2.0 * (mech.d.f() + 2.0) * x;
    let num = m[1][0] - c * m[0][0] + a2 * (m[1][2] - c * m[0][2]);
    let den = m[1][1] - c * m[0][1];
    -num / den
}

/// Zeroth-order state of the impurity in the white-noise heated gas at a given `chi`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ImpurityZerothOrder {
    /// Temperature ratio `chi = T0/T` (input or solved).
    pub chi: f64,
    /// Gas fourth cumulant `a2` (0 with [`CumulantCorrection::Maxwellian`]).
    pub a2: f64,
    /// Impurity fourth cumulant `a0` (0 with [`CumulantCorrection::Maxwellian`]).
    pub a0: f64,
    /// Reduced impurity cooling rate `zeta0* = zeta0/nu`.
    pub zeta0: f64,
    /// Reduced gas cooling rate `zeta* = zeta/nu`.
    pub zeta: f64,
}

/// The impurity's zeroth-order state at a given `chi` in the white-noise heated gas:
/// `a2` from [`crate::gas::cooling::a2_white_noise`], `a0` from [`fourth_cumulant`],
/// `zeta0*` from [`cooling_rate`], `zeta*` from [`crate::gas::cooling::cooling_rate`]; with
/// [`CumulantCorrection::Maxwellian`] both cumulants are 0.
pub fn zeroth_order(
    mech: &Mechanics,
    chi: f64,
    cumulants: CumulantCorrection,
) -> Result<ImpurityZerothOrder> {
    mech.validate()?;
    check_chi(chi)?;
    let z = zeroth_order_raw(mech, chi, cumulants);
    if z.a0.is_finite() && z.zeta0.is_finite() {
        Ok(z)
    } else {
        Err(TheoryError::NoSolution {
            what: "impurity zeroth-order state".into(),
            reason: format!("non-finite cumulant or cooling rate at chi = {chi}"),
        })
    }
}

#[inline]
pub(crate) fn zeroth_order_raw(
    mech: &Mechanics,
    chi: f64,
    cumulants: CumulantCorrection,
) -> ImpurityZerothOrder {
    let a2 = match cumulants {
        CumulantCorrection::Maxwellian => 0.0,
        CumulantCorrection::FirstSonine => a2_white_noise(mech.d, mech.alpha),
    };
    let a0 = match cumulants {
        CumulantCorrection::Maxwellian => 0.0,
        CumulantCorrection::FirstSonine => a0_raw(mech, chi, a2),
    };
    ImpurityZerothOrder {
        chi,
        a2,
        a0,
        zeta0: zeta0_raw(mech, chi, a2, a0),
        zeta: gas_cooling_rate(mech.d, mech.alpha, a2),
    }
}

/// Maxwellian temperature ratio solving `chi zeta0*(chi) = mu zeta* + c` with `c >= 0`
/// (`c = 0` for Case I after multiplying; used internally). Bracket: `zeta0* >= 0` requires
/// `chi >= chi1 = beta mu/(2 - beta)`; on `[chi1, inf)` both `sqrt(1+chi/mu)` and
/// `2 chi - beta (chi + mu)` are positive and increasing, so the root is unique.
fn chi_maxwellian(mech: &Mechanics, hcs: bool) -> Result<f64> {
    let imp = mech.impurity;
    let (_, beta) = x_beta(imp.mu, imp.alpha0, 1.0);
    let zeta = gas_cooling_rate(mech.d, mech.alpha, 0.0);
    let chi1 = beta * imp.mu / (2.0 - beta);
    let f = |chi: f64| {
        let z0 = zeta0_maxwellian_raw(mech, chi);
        if hcs {
            z0 - zeta
        } else {
            chi * z0 - imp.mu * zeta
        }
    };
    let what = if hcs {
        "chi of the homogeneous cooling state (zeta0 = zeta)"
    } else {
        "chi_I (chi zeta0* = mu zeta*)"
    };
    if f(chi1) >= 0.0 {
        // zeta = 0 (elastic gas): the root is chi1 itself
        return Ok(chi1);
    }
    let mut hi = (2.0 * chi1).max(1.0);
    let mut k = 0;
    while f(hi) <= 0.0 {
        hi *= 2.0;
        k += 1;
        if k > 200 || !hi.is_finite() {
            return Err(CoreError::RootNotFound {
                what: what.into(),
                reason: format!("no upper bracket found up to chi = {hi:e}"),
            }
            .into());
        }
    }
    Ok(brent(what, f, chi1, hi, 1e-15 * hi)?)
}

/// Case I temperature ratio `chi_I`: root of `chi zeta0*(chi) = mu zeta*` (same white-noise
/// covariance `xi^2` for gas and impurity, `m xi^2 = zeta T`, `m0 xi^2 = zeta0 T0`).
///
/// With [`CumulantCorrection::Maxwellian`] the root is unique and bracketed on
/// `[chi1, 2^k max(2 chi1, 1)]`, `chi1 = beta mu/(2-beta)` (`zeta0* < 0` below `chi1`, the
/// function is increasing above). With [`CumulantCorrection::FirstSonine`] (`a2` of the gas,
/// `a0(chi)` of the impurity, [`zeroth_order`]) the Maxwellian root is the starting point and
/// a bracket `[chi_M/q, chi_M q]`, `q = 1.25, 1.5625, ...`, is widened until the sign changes
/// (the corrections are a few percent); Brent's method then converges inside it. Errors (never a
/// wrong root) if no bracket is found or if the impurity cumulant at the root is not small
/// (`|a0| >= 0.5`; on a dense grid of the physical range the largest is 0.10). Far from
/// `chi_M` the linear cumulant theory can have spurious roots with `a0` of order 5; the
/// bracket adjacent to `chi_M` never reaches them. Exact checks: `chi_I = 1` for an impurity identical to
/// the gas, and for `alpha = alpha0 = 1`.
pub fn temperature_ratio_white_noise(
    mech: &Mechanics,
    cumulants: CumulantCorrection,
) -> Result<f64> {
    mech.validate()?;
    let chi_m = chi_maxwellian(mech, false)?;
    match cumulants {
        CumulantCorrection::Maxwellian => Ok(chi_m),
        CumulantCorrection::FirstSonine => chi_i_cumulant(mech, chi_m),
    }
}

pub(crate) fn chi_i_cumulant(mech: &Mechanics, chi_m: f64) -> Result<f64> {
    let mu = mech.impurity.mu;
    let a2 = a2_white_noise(mech.d, mech.alpha);
    let zeta = gas_cooling_rate(mech.d, mech.alpha, a2);
    let f = |chi: f64| {
        let a0 = a0_raw(mech, chi, a2);
        chi * zeta0_raw(mech, chi, a2, a0) - mu * zeta
    };
    let what = "chi_I with cumulants (chi zeta0*(chi, a0, a2) = mu zeta*(a2))";
    let f0 = f(chi_m);
    if f0 == 0.0 {
        return Ok(chi_m);
    }
    let mut q = 1.25f64;
    for _ in 0..12 {
        let (lo, hi) = (chi_m / q, chi_m * q);
        let (flo, fhi) = (f(lo), f(hi));
        if flo.is_finite() && fhi.is_finite() {
            let root = if flo < 0.0 && f0 > 0.0 {
                Some(brent(what, f, lo, chi_m, 1e-15 * chi_m)?)
            } else if f0 < 0.0 && fhi > 0.0 {
                Some(brent(what, f, chi_m, hi, 1e-15 * hi)?)
            } else {
                None
            };
            if let Some(chi) = root {
                let a0 = a0_raw(mech, chi, a2);
                if a0.abs() >= 0.5 {
                    return Err(TheoryError::NoSolution {
                        what: what.into(),
                        reason: format!(
                            "impurity cumulant a0 = {a0} at chi = {chi}: outside the first-Sonine (|a0| < 0.5) range"
                        ),
                    });
                }
                return Ok(chi);
            }
        }
        q *= q;
        if q > 1e6 {
            break;
        }
    }
    Err(CoreError::RootNotFound {
        what: what.into(),
        reason: format!(
            "no sign change near the Maxwellian root chi = {chi_m} (alpha = {}, alpha0 = {}, mu = {}, omega = {})",
            mech.alpha, mech.impurity.alpha0, mech.impurity.mu, mech.impurity.omega
        ),
    }
    .into())
}

/// Temperature ratio of the homogeneous cooling state, `zeta0*(chi) = zeta*`, Maxwellian
/// impurity and gas (Garzo and Dufty 1999). Unique root on `[chi1, inf)`,
/// `chi1 = beta mu/(2-beta)` (there `zeta0* = 0 <= zeta*` and `zeta0*` increases). Exact
/// checks: 1 for an impurity identical to the gas and in the elastic limit.
pub fn temperature_ratio_hcs(mech: &Mechanics) -> Result<f64> {
    mech.validate()?;
    chi_maxwellian(mech, true)
}

/// Reduced gas quantities evaluated through the impurity's collision moments for an
/// impurity identical to the gas (`x = 1`, `beta = (1+alpha)/2`, `omega = 1`, `a0 = a2`):
/// the gas cooling rate. Used by tests to check the moments against
/// [`crate::gas::cooling::cooling_rate`].
pub fn gas_cooling_rate_from_moments(d: Dimension, alpha: f64, a2: f64) -> f64 {
    let beta = 0.5 * (1.0 + alpha);
    let m = scalar_moments(d, 1.0, beta);
    -collision_prefactor(d, 1.0) * 2f64.sqrt() / d.f() * (m[0][0] + a2 * (m[0][1] + m[0][2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mech(d: u32, a: f64, a0: f64, mu: f64, om: f64) -> Mechanics {
        Mechanics::new(d, a, a0, mu, om).unwrap()
    }

    #[test]
    fn maxwellian_moment_matches_garzo_dufty() {
        for d in [2, 3] {
            for &(a, a0, mu, om, chi) in &[(0.9, 0.7, 2.5, 1.7, 1.3), (0.6, 0.95, 0.2, 0.5, 0.7)] {
                let m = mech(d, a, a0, mu, om);
                let z1 = cooling_rate_maxwellian(&m, chi).unwrap();
                let z2 = cooling_rate(&m, chi, 0.0, 0.0).unwrap();
                assert!((z1 - z2).abs() < 1e-13 * z1.abs().max(1.0), "{z1} {z2}");
            }
        }
    }

    #[test]
    fn identical_impurity_gas_cooling_rate() {
        for d in [Dimension::Two, Dimension::Three] {
            for alpha in [0.2, 0.5, 0.8, 1.0] {
                let a2 = a2_white_noise(d, alpha);
                let z = gas_cooling_rate(d, alpha, a2);
                let zm = gas_cooling_rate_from_moments(d, alpha, a2);
                assert!((z - zm).abs() < 1e-14, "{z} {zm}");
            }
        }
    }

    #[test]
    fn identical_impurity_cumulant_is_gas_a2_and_chi_is_one() {
        for d in [2, 3] {
            for alpha in [0.2, 0.5, 0.8, 0.95] {
                let m = mech(d, alpha, alpha, 1.0, 1.0);
                let a2 = a2_white_noise(m.d, alpha);
                let a0 = fourth_cumulant(&m, 1.0, a2).unwrap();
                assert!(
                    (a0 - a2).abs() < 1e-14,
                    "d={d} alpha={alpha}: a0={a0} a2={a2}"
                );
                for c in [
                    CumulantCorrection::Maxwellian,
                    CumulantCorrection::FirstSonine,
                ] {
                    let chi = temperature_ratio_white_noise(&m, c).unwrap();
                    assert!((chi - 1.0).abs() < 1e-12, "{chi}");
                }
                let chi = temperature_ratio_hcs(&m).unwrap();
                assert!((chi - 1.0).abs() < 1e-12, "{chi}");
            }
        }
    }

    #[test]
    fn elastic_gives_equipartition() {
        for d in [2, 3] {
            for &(mu, om) in &[(0.05, 0.2), (3.0, 1.0), (20.0, 5.0)] {
                let m = mech(d, 1.0, 1.0, mu, om);
                for c in [
                    CumulantCorrection::Maxwellian,
                    CumulantCorrection::FirstSonine,
                ] {
                    let chi = temperature_ratio_white_noise(&m, c).unwrap();
                    assert!((chi - 1.0).abs() < 1e-12, "{chi}");
                }
                assert!((temperature_ratio_hcs(&m).unwrap() - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn bad_chi_is_an_error() {
        let m = mech(3, 0.9, 0.9, 1.0, 1.0);
        let e = cooling_rate(&m, -1.0, 0.0, 0.0).unwrap_err().to_string();
        assert!(e.contains("chi = -1"), "{e}");
    }
}
