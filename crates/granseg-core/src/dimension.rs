//! Spatial dimension: hard disks (`d = 2`) or hard spheres (`d = 3`).
//!
//! Theory code takes the dimension as a runtime value ([`Dimension`]);
//! simulation engines use a const generic `D` for their vectors and convert
//! with [`Dimension::from_const`].

use crate::error::{CoreError, Result};
use serde::{Deserialize, Serialize};

/// The spatial dimension of the system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "u32", into = "u32")]
pub enum Dimension {
    /// Hard disks, `d = 2`.
    Two,
    /// Hard spheres, `d = 3`.
    Three,
}

impl Dimension {
    /// Parse from an integer, with an error naming the parameter `d` otherwise.
    pub fn new(d: u32) -> Result<Self> {
        match d {
            2 => Ok(Dimension::Two),
            3 => Ok(Dimension::Three),
            _ => Err(CoreError::out_of_range("d", d, "2 (disks) or 3 (spheres)")),
        }
    }

    /// The dimension of a const generic vector length `D`.
    pub fn from_const<const D: usize>() -> Result<Self> {
        Self::new(D as u32)
    }

    /// `d` as an integer.
    pub fn get(self) -> u32 {
        match self {
            Dimension::Two => 2,
            Dimension::Three => 3,
        }
    }

    /// `d` as a float, for formulas.
    pub fn f(self) -> f64 {
        self.get() as f64
    }

    /// Total solid angle of the unit sphere in `d` dimensions,
    /// `Omega_d = 2 pi^{d/2} / Gamma(d/2)`: `2 pi` for disks, `4 pi` for spheres.
    pub fn solid_angle(self) -> f64 {
        match self {
            Dimension::Two => 2.0 * std::f64::consts::PI,
            Dimension::Three => 4.0 * std::f64::consts::PI,
        }
    }

    /// Volume of a particle of diameter `sigma`: `pi sigma^2/4` (disk) or
    /// `pi sigma^3/6` (sphere).
    pub fn particle_volume(self, sigma: f64) -> f64 {
        match self {
            Dimension::Two => std::f64::consts::PI * sigma * sigma / 4.0,
            Dimension::Three => std::f64::consts::PI * sigma.powi(3) / 6.0,
        }
    }
}

impl TryFrom<u32> for Dimension {
    type Error = CoreError;
    fn try_from(d: u32) -> Result<Self> {
        Dimension::new(d)
    }
}

impl From<Dimension> for u32 {
    fn from(d: Dimension) -> u32 {
        d.get()
    }
}

impl std::fmt::Display for Dimension {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.get())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solid_angle_matches_gamma_formula() {
        for d in [Dimension::Two, Dimension::Three] {
            let x = d.f();
            let exact = 2.0 * std::f64::consts::PI.powf(x / 2.0) / libm::tgamma(x / 2.0);
            assert!((d.solid_angle() - exact).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_dimension_names_parameter() {
        let e = Dimension::new(4).unwrap_err().to_string();
        assert!(
            e.contains("d = 4") && e.contains("2 (disks) or 3 (spheres)"),
            "{e}"
        );
    }
}
