//! An impurity (tracer) in the steady simple shear flow of the gas, Grad's method: its
//! pressure tensor and the temperature ratio `chi_II = T0/T` of Case II.
//!
//! The impurity shares the gas's flow `u_x = a y` (no diffusion in the uniform state). Its
//! exact pressure-tensor balance in the tracer limit,
//! `a (delta_ix P0_yj + delta_jx P0_yi) = int m0 V_i V_j J0[f0, f]`, is closed with the Grad
//! production term of [`super::moments`],
//! `-p0 nu (zeta0* delta_ij + nu00* Pi0_ij/p0 + nu01* Pi_ij/p)`, which couples the
//! impurity's traceless pressure tensor `Pi0` and the gas's `Pi` (from
//! [`super::simple_shear`]). With `P0*_ij = P0_ij/p0`, `p0 = n0 T0`, `pi = P* - I` of the gas
//! and `a*` of the gas:
//! $$ P^{0*}_{yy} = P^{0*}_{zz} = 1 - \frac{\zeta_0^* + \nu_{01}^*\pi_{yy}}{\nu_{00}^*},\qquad
//!    P^{0*}_{xy} = -\frac{a^* P^{0*}_{yy} + \nu_{01}^*\pi_{xy}}{\nu_{00}^*},\qquad
//!    P^{0*}_{xx} = d - (d-1)P^{0*}_{yy}, $$
//! and the trace (energy balance of the impurities, no thermostat) fixes `chi`:
//! $$ F(\chi) \equiv -a^* P^{0*}_{xy}(\chi) - \tfrac{d}{2}\,\zeta_0^*(\chi) = 0 . $$
//! `F -> +inf` as `chi -> 0` and `F -> -inf` as `chi -> inf`; the root is bracketed by
//! expansion from `chi = 1`, every sign change on a logarithmic scan of the bracket is
//! counted, and a unique one is refined with Brent's method
//! ([`granseg_core::numerics::brent`]) in `ln chi`. Several roots, no root or an unphysical
//! solution (`P0*_yy <= 0`) are reported as errors, never resolved silently.
//!
//! Exact checks: `mu = omega = 1`, `alpha0 = alpha` gives `chi = 1`, `P0* = P*`; `alpha =
//! alpha0 = 1` gives `chi = 1`; `alpha = 1`, `alpha0 < 1` gives the Maxwellian equilibrium
//! value `chi = mu (1+alpha0)/(1 + 2 mu - alpha0)` (then `a* = 0` and `zeta0* = 0`).
//!
//! Units: rates in the gas's `nu = p/eta0` (dilute, `p = nT`). Derivation:
//! `docs/derivations/shear_impurity.md`. Source: Garzo, "Tracer diffusion in granular shear
//! flows", PRE 66, 021308 (2002) (method; formulas derived here). This `chi_II` is the solid
//! line of the paper's Fig. 2.

use super::moments::ImpurityGradRates;
use super::simple_shear::SimpleShearState;
use crate::error::{Result, TheoryError};
use granseg_core::numerics::{brent, sign_changes};
use granseg_core::{CoreError, Mechanics};
use serde::{Deserialize, Serialize};

/// The impurity's reduced steady state in the sheared gas (Grad): temperature ratio and
/// pressure tensor in units of `p0 = n0 T0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImpurityShearState {
    /// The mechanical parameters `(d, alpha, alpha0, mu, omega)`.
    pub mechanics: Mechanics,
    /// The gas's simple-shear state (same `alpha`, same `d`).
    pub gas: SimpleShearState,
    /// Temperature ratio `chi = T0/T`.
    pub chi: f64,
    /// `P0*_xx = P0_xx/(n0 T0)`.
    pub p0_xx: f64,
    /// `P0*_yy = P0_yy/(n0 T0)`.
    pub p0_yy: f64,
    /// `P0*_zz = P0_zz/(n0 T0)` (`d = 3` only; equals `P0*_yy` in Grad's theory).
    pub p0_zz: Option<f64>,
    /// `P0*_xy = P0_xy/(n0 T0)`.
    pub p0_xy: f64,
    /// The impurity collision rates at this `chi`.
    pub rates: ImpurityGradRates,
}

impl ImpurityShearState {
    /// Solve for `chi_II` and the impurity pressure tensor (module doc).
    ///
    /// Errors: invalid mechanics; no, or more than one, root of the energy balance; an
    /// unphysical solution (`P0*_yy <= 0` or `P0*_xx <= 0`).
    pub fn new(mech: &Mechanics) -> Result<Self> {
        let chi = temperature_ratio(mech)?;
        Self::at(mech, chi)
    }

    /// The impurity pressure tensor from the `yy`, `zz` and `xy` balances at a *given* `chi`
    /// (for instance a simulation's measured one); the energy balance is then satisfied only
    /// if `chi = chi_II` (see [`energy_balance`]).
    ///
    /// Errors: invalid mechanics or `chi`.
    pub fn at(mech: &Mechanics, chi: f64) -> Result<Self> {
        let gas = SimpleShearState::new(mech.d, mech.alpha)?;
        let rates = ImpurityGradRates::new(mech, chi)?;
        let pi_yy = gas.p_yy - 1.0;
        let p0_yy = 1.0 - (rates.zeta0 + rates.nu_01 * pi_yy) / rates.nu_00;
        let p0_xy = -(gas.shear_rate * p0_yy + rates.nu_01 * gas.p_xy) / rates.nu_00;
        let x = mech.d.f();
        Ok(ImpurityShearState {
            mechanics: *mech,
            gas,
            chi,
            p0_xx: x - (x - 1.0) * p0_yy,
            p0_yy,
            p0_zz: gas.p_zz.map(|_| p0_yy),
            p0_xy,
            rates,
        })
    }

    /// Energy balance of the impurity at this state,
    /// `F = -a* P0*_xy - (d/2) zeta0*` (zero at `chi_II`).
    pub fn energy_residual(&self) -> f64 {
        -self.gas.shear_rate * self.p0_xy - 0.5 * self.mechanics.d.f() * self.rates.zeta0
    }

    /// Largest absolute residual of all of Grad's impurity equations at this state: the
    /// `d(d+1)/2` balances `a*(delta_ix P0*_yj + delta_jx P0*_yi) + zeta0* delta_ij +
    /// nu00* pi0_ij + nu01* pi_ij = 0` (this includes the trace, i.e. the energy balance).
    pub fn residual(&self) -> f64 {
        let n = self.mechanics.d.get() as usize;
        let zz0 = self.p0_zz.map_or(0.0, |p| p - 1.0);
        let pi0 = [
            [self.p0_xx - 1.0, self.p0_xy, 0.0],
            [self.p0_xy, self.p0_yy - 1.0, 0.0],
            [0.0, 0.0, zz0],
        ];
        let pi = self.gas.traceless_pressure();
        let a = self.gas.shear_rate;
        let kd = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        let p0 = |i: usize, j: usize| pi0[i][j] + kd(i, j);
        let mut worst = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                let stream = a * (kd(i, 0) * p0(1, j) + kd(j, 0) * p0(1, i));
                let coll = -self.rates.zeta0 * kd(i, j)
                    - self.rates.nu_00 * pi0[i][j]
                    - self.rates.nu_01 * pi[i][j];
                worst = worst.max((stream - coll).abs());
            }
        }
        worst
    }
}

/// The energy-balance function of the impurity, `F(chi) = -a* P0*_xy(chi) - (d/2) zeta0*(chi)`,
/// whose root is `chi_II` (module doc; rates in units of the gas's `nu = p/eta0`).
///
/// Errors: invalid mechanics or `chi`.
pub fn energy_balance(mech: &Mechanics, chi: f64) -> Result<f64> {
    Ok(ImpurityShearState::at(mech, chi)?.energy_residual())
}

/// Temperature ratio `chi_II = T0/T` of an impurity in the steady simple shear flow of the
/// dilute gas, from Grad's method (Case II of the paper, solid line of its Fig. 2): the root of
/// [`energy_balance`], bracketed, checked for uniqueness on a logarithmic scan and refined with
/// Brent's method in `ln chi` to `1e-13`.
///
/// Errors: invalid mechanics (message names the parameter and the valid range); no root, more
/// than one root or an unphysical (`P0*_yy <= 0`) Grad solution.
pub fn temperature_ratio(mech: &Mechanics) -> Result<f64> {
    mech.validate()?;
    let what = "chi_II (impurity energy balance in simple shear, Grad)";
    let f = |ln_chi: f64| energy_balance(mech, ln_chi.exp()).unwrap_or(f64::NAN);
    // Expand a bracket [lo, hi] in ln chi around 0 with F(lo) > 0 > F(hi).
    let fail = |reason: String| -> TheoryError {
        CoreError::RootNotFound {
            what: what.into(),
            reason,
        }
        .into()
    };
    let step = 4f64.ln();
    let mut lo = 0.0f64;
    loop {
        let v = f(lo);
        if !v.is_finite() {
            return Err(fail(format!("F(chi = {:e}) = {v}", lo.exp())));
        }
        if v > 0.0 {
            break;
        }
        lo -= step;
        if lo < -80.0 {
            return Err(fail(format!("F(chi) <= 0 down to chi = {:e}", lo.exp())));
        }
    }
    let mut hi = 0.0f64;
    loop {
        let v = f(hi);
        if !v.is_finite() {
            return Err(fail(format!("F(chi = {:e}) = {v}", hi.exp())));
        }
        if v < 0.0 {
            break;
        }
        hi += step;
        if hi > 80.0 {
            return Err(fail(format!("F(chi) >= 0 up to chi = {:e}", hi.exp())));
        }
    }
    let brackets = sign_changes(f, lo, hi, 96, false);
    if brackets.len() != 1 {
        return Err(fail(format!(
            "{} sign changes of F on chi in [{:e}, {:e}] (expected exactly one)",
            brackets.len(),
            lo.exp(),
            hi.exp()
        )));
    }
    let (a, b) = brackets[0];
    let ln_chi = brent(what, f, a, b, 1e-13)?;
    let chi = ln_chi.exp();
    let state = ImpurityShearState::at(mech, chi)?;
    if !(state.p0_yy > 0.0 && state.p0_xx > 0.0) {
        return Err(TheoryError::NoSolution {
            what: what.into(),
            reason: format!(
                "Grad's solution at chi = {chi} has P0*_yy = {}, P0*_xx = {} (must be > 0)",
                state.p0_yy, state.p0_xx
            ),
        });
    }
    Ok(chi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_impurity_is_a_gas_particle() {
        for d in [2, 3] {
            for alpha in [0.3, 0.7, 0.9] {
                let mech = Mechanics::new(d, alpha, alpha, 1.0, 1.0).unwrap();
                let s = ImpurityShearState::new(&mech).unwrap();
                assert!((s.chi - 1.0).abs() < 1e-12, "{d} {alpha} {}", s.chi);
                assert!((s.p0_xy - s.gas.p_xy).abs() < 1e-11);
                assert!((s.p0_yy - s.gas.p_yy).abs() < 1e-11);
            }
        }
    }

    #[test]
    fn bad_input_names_parameter() {
        let mut mech = Mechanics::new(3, 0.9, 0.9, 1.0, 1.0).unwrap();
        mech.impurity.mu = -2.0;
        let e = temperature_ratio(&mech).unwrap_err().to_string();
        assert!(e.contains("mu = -2"), "{e}");
    }
}
