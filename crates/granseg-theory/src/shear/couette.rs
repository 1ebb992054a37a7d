//! Heat flux of the sheared gas with uniform heat flux (planar Couette "LTu" states, Case II
//! of the paper) from Grad's 13-moment equations: the thermal conductivity `lambda*` (black
//! line of the paper's Fig. 5) and the streamwise heat flux coefficient.
//!
//! Geometry: walls normal to `y`, flow `u_x(y)`, everything uniform in `x` (and `z`),
//! `u_y = 0`. No thermostat; viscous heating balances cooling *locally*,
//! `-P_xy du_x/dy = (d/2) p zeta`, so `dq_y/dy = 0`. Then `P_yy` and `P_xy` are uniform (momentum
//! balance), the local reduced state is the simple shear flow at the same `alpha`
//! ([`super::simple_shear`]: `a* = (du_x/dy)/nu`, `P*_ij` constant, `p` uniform) and `T` is
//! linear in `s` (`ds = nu dy`). Grad's closure gives the third moments
//! `int m V_i V_j V_k f = 2/(d+2) (q_i delta_jk + q_j delta_ik + q_k delta_ij)` and the fourth
//! `int (m/2) V^2 V_i V_k f = (T/(2m)) [(d+2) p delta_ik + (d+4) Pi_ik]`; the heat-flux
//! production is `-nu nu_kappa* q` ([`super::moments`]). The exact steady heat-flux balance,
//! `d_y int (m/2) V^2 V_i V_y f + (du_x/dy) [int m V_x V_y V_i f + delta_ix q_y] = -nu nu_kappa* q_i`,
//! becomes, with `q_i = -(p/(2 m nu)) k_i dT/dy` and `pi = P* - I`,
//! $$ \nu_\kappa^* k_y + \frac{2a^*}{d+2}k_x = (d+2) + (d+4)\pi_{yy},\qquad
//!    \nu_\kappa^* k_x - \frac{(d+4)a^*}{d+2}k_y = -(d+4)\pi_{xy}, $$
//! hence
//! $$ k_y = \frac{(d+2) + (d+4)\pi_{yy} + \frac{2(d+4)a^*\pi_{xy}}{(d+2)\nu_\kappa^*}}
//!    {\nu_\kappa^* + \frac{2(d+4)a^{*2}}{(d+2)^2\nu_\kappa^*}},\qquad
//!    k_x = \frac{d+4}{\nu_\kappa^*}\Big(\frac{a^* k_y}{d+2} - \pi_{xy}\Big), $$
//! and `q_y = -lambda dT/dy`, `q_x = -lambda_x dT/dy` with
//! `lambda* = lambda/lambda0 = (d-1) k_y/(d(d+2))`, `lambda_x* = lambda_x/lambda0 = (d-1) k_x/(d(d+2))`,
//! `lambda0 = d(d+2)/(2(d-1)) eta0/m`. All pressure-tensor balances are those of simple shear
//! because `q_y` and `q_x` are uniform, so the solution is self-consistent at first order in the
//! temperature gradient. Elastic limit: `lambda* = 1`, `lambda_x* = 0`.
//!
//! **Which `nu`**: `nu = p/eta0`, `p = nT`, `eta0` the elastic first-Sonine viscosity at the local
//! temperature; `lambda0` likewise (so `lambda0 ~ sqrt(T)` and `q_y` uniform means `dT/ds` uniform).
//!
//! Derivation: `docs/derivations/shear_couette_heat_flux.md`. Source of the method: Vega Reyes,
//! Santos and Garzo, PRL 104, 028001 (2010) and JFM 719, 431 (2013) (formulas derived here with
//! the linear Grad collision moments; nonlinear `Pi q` terms of the collision integral are
//! neglected).

use super::moments::GasGradRates;
use super::simple_shear::SimpleShearState;
use crate::error::{Result, TheoryError};
use granseg_core::Dimension;
use serde::{Deserialize, Serialize};

/// The first-order heat flux of the LTu Couette state at `(d, alpha)` (Grad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CouetteHeatFlux {
    /// The local simple-shear state (shear rate, pressure tensor).
    pub shear: SimpleShearState,
    /// Heat-flux relaxation rate `nu_kappa*` used.
    pub nu_kappa: f64,
    /// Thermal conductivity `lambda* = lambda/lambda0`, `q_y = -lambda dT/dy`.
    pub thermal_conductivity: f64,
    /// Streamwise coefficient `lambda_x* = lambda_x/lambda0`, `q_x = -lambda_x dT/dy` (same sign
    /// as `lambda*` for `a* > 0`; zero in the elastic limit).
    pub streamwise_conductivity: f64,
}

impl CouetteHeatFlux {
    /// Solve Grad's heat-flux equations in the LTu state (closed form in the module doc).
    /// Errors: `alpha` outside `(0, 1]`.
    pub fn new(d: Dimension, alpha: f64) -> Result<Self> {
        let shear = SimpleShearState::new(d, alpha)?;
        let nu_kappa = GasGradRates::new(d, alpha)?.nu_kappa;
        let x = d.f();
        let a = shear.shear_rate;
        let (pi_yy, pi_xy) = (shear.p_yy - 1.0, shear.p_xy);
        let ky =
            ((x + 2.0) + (x + 4.0) * pi_yy + 2.0 * (x + 4.0) * a * pi_xy / ((x + 2.0) * nu_kappa))
                / (nu_kappa + 2.0 * (x + 4.0) * a * a / ((x + 2.0).powi(2) * nu_kappa));
        let kx = (x + 4.0) / nu_kappa * (a * ky / (x + 2.0) - pi_xy);
        let to_star = (x - 1.0) / (x * (x + 2.0));
        Ok(CouetteHeatFlux {
            shear,
            nu_kappa,
            thermal_conductivity: to_star * ky,
            streamwise_conductivity: to_star * kx,
        })
    }

    /// Largest absolute residual of the two reduced heat-flux balances (module doc) at this
    /// solution, with `k_i = d(d+2)/(d-1) lambda_i*`. Zero up to rounding.
    pub fn residual(&self) -> f64 {
        let x = self.shear.d.f();
        let from_star = x * (x + 2.0) / (x - 1.0);
        let (ky, kx) = (
            from_star * self.thermal_conductivity,
            from_star * self.streamwise_conductivity,
        );
        let a = self.shear.shear_rate;
        let r1 = self.nu_kappa * ky + 2.0 * a / (x + 2.0) * kx
            - (x + 2.0)
            - (x + 4.0) * (self.shear.p_yy - 1.0);
        let r2 = self.nu_kappa * kx - (x + 4.0) * a / (x + 2.0) * ky + (x + 4.0) * self.shear.p_xy;
        r1.abs().max(r2.abs())
    }
}

/// Reduced thermal conductivity `lambda* = lambda/lambda0` of the sheared dilute gas with
/// uniform heat flux (Case II, Grad's 13 moments; black line of the paper's Fig. 5),
/// `q_y = -lambda dT/dy`, `lambda0 = d(d+2)/(2(d-1)) eta0/m`, `nu = p/eta0`. Formula in the
/// module doc; `lambda* = 1` at `alpha = 1`, decreasing with inelasticity.
///
/// Grad's linear theory breaks down at strong inelasticity: for disks its `lambda*` crosses
/// zero near `alpha = 0.27` (spheres: just below `alpha = 0.2`). A non-positive value is
/// returned as an error rather than as a conductivity; [`CouetteHeatFlux::new`] gives the raw
/// Grad numbers.
///
/// Errors: `alpha` outside `(0, 1]`; `lambda* <= 0` (no physical Grad solution).
pub fn thermal_conductivity(d: Dimension, alpha: f64) -> Result<f64> {
    let h = CouetteHeatFlux::new(d, alpha)?;
    if h.thermal_conductivity > 0.0 {
        Ok(h.thermal_conductivity)
    } else {
        Err(TheoryError::NoSolution {
            what: format!("Grad's Case II thermal conductivity (d = {d}, alpha = {alpha})"),
            reason: format!(
                "lambda* = {} <= 0: Grad's linear theory fails at this inelasticity",
                h.thermal_conductivity
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_limit_is_fourier() {
        for d in [Dimension::Two, Dimension::Three] {
            let h = CouetteHeatFlux::new(d, 1.0).unwrap();
            assert!((h.thermal_conductivity - 1.0).abs() < 1e-15);
            assert_eq!(h.streamwise_conductivity, 0.0);
        }
    }

    #[test]
    fn residual_vanishes() {
        for d in [Dimension::Two, Dimension::Three] {
            for alpha in [0.2, 0.5, 0.9] {
                let h = CouetteHeatFlux::new(d, alpha).unwrap();
                assert!(h.residual() < 1e-13, "{d} {alpha}");
            }
        }
    }
}
