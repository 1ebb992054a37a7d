//! Mechanical parameters of the gas and of an impurity (tracer) in it.
//!
//! The gas: smooth inelastic hard spheres or disks of mass `m = 1`, diameter
//! `sigma = 1` and coefficient of normal restitution `alpha` in `(0, 1]`.
//! The impurity: mass ratio `mu = m0/m`, diameter ratio `omega = sigma0/sigma`
//! and impurity-gas restitution `alpha0` in `(0, 1]`.
//! Together they form the set `Xi = {alpha, alpha0, mu, omega}` of the paper
//! (Vega Reyes and Garzo, "Thermal diffusion segregation of an impurity in a
//! driven granular fluid", section 2).

use crate::dimension::Dimension;
use crate::error::{Result, check_positive, check_restitution};
use serde::{Deserialize, Serialize};

/// An impurity species: `mu = m0/m`, `omega = sigma0/sigma`, `alpha0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Impurity {
    /// Mass ratio `mu = m0/m > 0`.
    pub mu: f64,
    /// Diameter ratio `omega = sigma0/sigma > 0`.
    pub omega: f64,
    /// Impurity-gas coefficient of normal restitution, in `(0, 1]`.
    pub alpha0: f64,
}

impl Impurity {
    /// A validated impurity; errors name the offending parameter and range.
    pub fn new(mu: f64, omega: f64, alpha0: f64) -> Result<Self> {
        Ok(Impurity {
            mu: check_positive("mu", mu)?,
            omega: check_positive("omega", omega)?,
            alpha0: check_restitution("alpha0", alpha0)?,
        })
    }

    /// Re-check the fields (for values built by struct literal or deserialised).
    pub fn validate(&self) -> Result<()> {
        Impurity::new(self.mu, self.omega, self.alpha0).map(|_| ())
    }

    /// An impurity mechanically identical to a gas of restitution `alpha`.
    pub fn identical_to_gas(alpha: f64) -> Self {
        Impurity {
            mu: 1.0,
            omega: 1.0,
            alpha0: alpha,
        }
    }

    /// `sigma_bar / sigma = (1 + omega)/2`, the impurity-gas contact distance.
    pub fn contact_ratio(&self) -> f64 {
        0.5 * (1.0 + self.omega)
    }

    /// `M = m / (m + m0) = 1/(1 + mu)`, the gas mass fraction of the pair.
    pub fn gas_mass_fraction(&self) -> f64 {
        1.0 / (1.0 + self.mu)
    }

    /// `M0 = m0 / (m + m0) = mu/(1 + mu)`, the impurity mass fraction of the pair.
    pub fn impurity_mass_fraction(&self) -> f64 {
        self.mu / (1.0 + self.mu)
    }
}

/// The full set of mechanical parameters: dimension, gas restitution and one impurity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mechanics {
    /// Spatial dimension.
    pub d: Dimension,
    /// Gas-gas coefficient of normal restitution, in `(0, 1]`.
    pub alpha: f64,
    /// The impurity.
    pub impurity: Impurity,
}

impl Mechanics {
    /// Validated parameters `(d, alpha, alpha0, mu, omega)`.
    pub fn new(d: u32, alpha: f64, alpha0: f64, mu: f64, omega: f64) -> Result<Self> {
        Ok(Mechanics {
            d: Dimension::new(d)?,
            alpha: check_restitution("alpha", alpha)?,
            impurity: Impurity::new(mu, omega, alpha0)?,
        })
    }

    /// Re-check all fields.
    pub fn validate(&self) -> Result<()> {
        check_restitution("alpha", self.alpha)?;
        self.impurity.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_parameter_and_range() {
        let e = Mechanics::new(3, 1.2, 0.9, 1.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpha = 1.2") && e.contains("(0, 1]"), "{e}");
        let e = Mechanics::new(3, 0.9, 0.9, -1.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("mu = -1"), "{e}");
        let e = Mechanics::new(3, 0.9, 0.9, 1.0, f64::NAN)
            .unwrap_err()
            .to_string();
        assert!(e.contains("omega = NaN"), "{e}");
        let e = Mechanics::new(3, 0.9, 0.0, 1.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpha0 = 0"), "{e}");
    }
}
