//! Steady simple (uniform) shear flow of the dilute granular gas in Grad's approximation.
//!
//! Flow `u_x = a y` (shear rate `a = du_x/dy`), uniform density and temperature, no
//! thermostat: the viscous heating balances the collisional cooling, `-a P_xy = (d/2) p zeta`.
//! The exact pressure-tensor balance of the Boltzmann equation,
//! `a (delta_ix P_yj + delta_jx P_yi) = int m V_i V_j J[f, f]`, is closed with the Grad
//! production term linear in `Pi = P - p I` ([`super::moments`]),
//! `int m V_i V_j J = -p nu (zeta* delta_ij + nu_eta* Pi_ij/p)`. With `P*_ij = P_ij/p`,
//! `a* = a/nu`, `zeta* = (d+2)(1-alpha^2)/(4d)` and `nu_eta* = (1+alpha)(2d+3-3 alpha)/(4d)`:
//! $$ P^*_{yy} = P^*_{zz} = 1 - \frac{\zeta^*}{\nu_\eta^*} = \frac{d+1+(d-1)\alpha}{2d+3-3\alpha},
//!    \qquad P^*_{xx} = 1 + (d-1)\frac{\zeta^*}{\nu_\eta^*}, $$
//! $$ P^*_{xy} = -\frac{a^* P^*_{yy}}{\nu_\eta^*},\qquad
//!    a^* = \nu_\eta^*\sqrt{\frac{d\,\zeta^*}{2(\nu_\eta^*-\zeta^*)}},\qquad
//!    \eta^* = -\frac{P^*_{xy}}{a^*} = \frac{P^*_{yy}}{\nu_\eta^*}. $$
//!
//! **Which `nu`**: `nu = p/eta0` with `p = nT` and `eta0` the elastic first-Sonine shear
//! viscosity at the local temperature ([`crate::gas::units::eta0`]); `eta* = eta/eta0`.
//! Elastic limit: `a* -> 0`, `P*_ij -> delta_ij`, `eta* -> 1` (Fourier flow). Grad's linear
//! theory gives `P*_zz = P*_yy` exactly (simulations show `P*_zz > P*_yy`) and ignores the
//! large fourth cumulant of the sheared state (PHYSICS.md section 7).
//!
//! Derivation: `docs/derivations/shear_simple_shear.md`. Source of the method: Garzo, PRE 66,
//! 021308 (2002); Vega Reyes, Santos and Garzo, PRL 104, 028001 (2010).

use super::moments::GasGradRates;
use crate::error::Result;
use granseg_core::Dimension;
use serde::{Deserialize, Serialize};

/// The reduced steady simple-shear state of the gas (Grad, linear collision moments).
/// Pressures in units of `p = nT`, rates in units of `nu = p/eta0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimpleShearState {
    /// Spatial dimension.
    pub d: Dimension,
    /// Gas-gas coefficient of normal restitution.
    pub alpha: f64,
    /// Reduced shear rate `a* = (du_x/dy)/nu`, fixed by `-a* P*_xy = (d/2) zeta*`.
    pub shear_rate: f64,
    /// `P*_xx = P_xx/p` (flow direction).
    pub p_xx: f64,
    /// `P*_yy = P_yy/p` (gradient direction).
    pub p_yy: f64,
    /// `P*_zz = P_zz/p` (vorticity direction, `d = 3` only; equals `P*_yy` in Grad's theory).
    pub p_zz: Option<f64>,
    /// `P*_xy = P_xy/p` (negative for `a* > 0`).
    pub p_xy: f64,
    /// Non-Newtonian shear viscosity `eta* = eta/eta0 = -P*_xy/a*` (limit 1 at `alpha = 1`).
    pub viscosity: f64,
    /// The collision rates used.
    pub rates: GasGradRates,
}

impl SimpleShearState {
    /// Solve Grad's steady simple-shear equations at `(d, alpha)` (closed form in the module
    /// doc). Errors: `alpha` outside `(0, 1]`.
    pub fn new(d: Dimension, alpha: f64) -> Result<Self> {
        let rates = GasGradRates::new(d, alpha)?;
        let x = d.f();
        let (z, b) = (rates.zeta, rates.nu_eta);
        let p_yy = 1.0 - z / b;
        let p_xx = 1.0 + (x - 1.0) * z / b;
        let shear_rate = b * (x * z / (2.0 * (b - z))).sqrt();
        let p_xy = -shear_rate * p_yy / b;
        Ok(SimpleShearState {
            d,
            alpha,
            shear_rate,
            p_xx,
            p_yy,
            p_zz: (d == Dimension::Three).then_some(p_yy),
            p_xy,
            viscosity: p_yy / b,
            rates,
        })
    }

    /// Traceless reduced pressure tensor `pi_ij = P*_ij - delta_ij` as a 3x3 array (for
    /// `d = 2` the third row and column are zero).
    pub fn traceless_pressure(&self) -> [[f64; 3]; 3] {
        let zz = self.p_zz.map_or(0.0, |p| p - 1.0);
        [
            [self.p_xx - 1.0, self.p_xy, 0.0],
            [self.p_xy, self.p_yy - 1.0, 0.0],
            [0.0, 0.0, zz],
        ]
    }

    /// Largest absolute residual of Grad's equations at this state: the `d(d+1)/2`
    /// pressure-tensor balances `a*(delta_ix P*_yj + delta_jx P*_yi) + zeta* delta_ij +
    /// nu_eta* pi_ij = 0`, the trace `P*_xx + P*_yy (+ P*_zz) - d = 0` and the energy balance
    /// `a* P*_xy + (d/2) zeta* = 0`. Zero up to rounding for a solved state.
    pub fn residual(&self) -> f64 {
        let n = self.d.get() as usize;
        let pi = self.traceless_pressure();
        let a = self.shear_rate;
        let mut pstar = pi;
        for (i, row) in pstar.iter_mut().enumerate().take(n) {
            row[i] += 1.0;
        }
        let kd = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        let mut worst = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                // velocity gradient d_l u_k = a delta_kx delta_ly
                let stream = a * (kd(i, 0) * pstar[1][j] + kd(j, 0) * pstar[1][i]);
                let coll = -self.rates.zeta * kd(i, j) - self.rates.nu_eta * pi[i][j];
                worst = worst.max((stream - coll).abs());
            }
        }
        let trace: f64 = (0..n).map(|i| pstar[i][i]).sum();
        worst = worst.max((trace - self.d.f()).abs());
        worst.max((a * self.p_xy + 0.5 * self.d.f() * self.rates.zeta).abs())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_limit_is_equilibrium() {
        for d in [Dimension::Two, Dimension::Three] {
            let s = SimpleShearState::new(d, 1.0).unwrap();
            assert_eq!(s.shear_rate, 0.0);
            assert_eq!(s.p_xx, 1.0);
            assert_eq!(s.p_yy, 1.0);
            assert!((s.viscosity - 1.0).abs() < 1e-15);
            assert_eq!(s.residual(), 0.0);
        }
    }

    #[test]
    fn residual_vanishes() {
        for d in [Dimension::Two, Dimension::Three] {
            for alpha in [0.2, 0.5, 0.8, 0.95] {
                let s = SimpleShearState::new(d, alpha).unwrap();
                assert!(s.residual() < 1e-14, "{d} {alpha} {}", s.residual());
            }
        }
    }
}
