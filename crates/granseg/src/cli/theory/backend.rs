//! The one place where `granseg theory` calls the theory crate's impurity, diffusion and
//! shear modules (thin adapters; no formulas here). Quantities whose module is not
//! available yet return an error that the tables show as an empty cell.

use granseg_core::{Dimension, Mechanics};
use granseg_theory::shear;

/// A theory value or the reason it could not be computed.
pub type R<T = f64> = Result<T, String>;

fn missing<T>(what: &str) -> R<T> {
    Err(format!("{what} is not available yet in granseg-theory"))
}

/// Sonine level of the tracer diffusion coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Standard first Sonine.
    First,
    /// Modified first Sonine.
    Modified,
    /// Second Sonine.
    Second,
}

impl Level {
    /// Column suffix.
    pub fn name(self) -> &'static str {
        match self {
            Level::First => "first",
            Level::Modified => "modified",
            Level::Second => "second",
        }
    }
}

/// Source of the temperature ratio.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChiSource {
    /// Case I: `chi zeta0 = mu zeta`.
    I,
    /// Case II: Grad, sheared gas.
    II,
    /// Homogeneous cooling state.
    Hcs,
}

impl ChiSource {
    /// Name in the `case` column.
    pub fn name(self) -> &'static str {
        match self {
            ChiSource::I => "I",
            ChiSource::II => "II",
            ChiSource::Hcs => "hcs",
        }
    }
}

/// Simple shear flow of the gas: `(a*, P_xx/p, P_yy/p, P_zz/p, P_xy/p, eta*, zeta*)`.
#[derive(Debug, Clone, Copy)]
pub struct Shear {
    /// Reduced shear rate.
    pub a_star: f64,
    /// Reduced pressure tensor, `P_zz` absent for disks.
    pub p: [Option<f64>; 4],
    /// Non-Newtonian shear viscosity.
    pub eta_star: f64,
    /// Cooling rate used.
    pub zeta_star: f64,
}

/// Grad's Case II reduced thermal conductivity `lambda*` of the sheared gas
/// ([`granseg_theory::shear::thermal_conductivity`]).
pub fn grad_thermal_conductivity(d: Dimension, alpha: f64) -> R {
    shear::thermal_conductivity(d, alpha).map_err(|e| e.to_string())
}

/// Steady simple shear flow of the gas (Grad; [`shear::SimpleShearState`]).
pub fn shear(d: Dimension, alpha: f64) -> R<Shear> {
    let s = shear::SimpleShearState::new(d, alpha).map_err(|e| e.to_string())?;
    Ok(Shear {
        a_star: s.shear_rate,
        p: [Some(s.p_xx), Some(s.p_yy), s.p_zz, Some(s.p_xy)],
        eta_star: s.viscosity,
        zeta_star: s.rates.zeta,
    })
}

/// Reduced impurity cooling rate `zeta0*` at temperature ratio `chi`.
pub fn zeta0(m: &Mechanics, chi: f64) -> R {
    let _ = (m, chi);
    missing("the impurity cooling rate zeta0")
}

/// Temperature ratio from the given source.
pub fn chi(m: &Mechanics, source: ChiSource) -> R {
    let _ = m;
    match source {
        ChiSource::I => missing("chi_I"),
        ChiSource::II => shear::temperature_ratio(m).map_err(|e| e.to_string()),
        ChiSource::Hcs => missing("chi_HCS"),
    }
}

/// The reduced tracer diffusion coefficients `(D*, D_p*, D_T*)` at temperature ratio `chi`.
pub fn diffusion(m: &Mechanics, chi: f64, level: Level) -> R<[f64; 3]> {
    let _ = (m, chi, level);
    missing("the tracer diffusion coefficients")
}

/// The thermal diffusion factor `Lambda` at temperature ratio `chi`.
pub fn thermal_diffusion_factor(m: &Mechanics, chi: f64, level: Level) -> R {
    let _ = (m, chi, level);
    missing("the thermal diffusion factor Lambda")
}

/// The mass ratio `mu` on the marginal curve `Lambda = 0` at `(d, alpha, alpha0, omega)`,
/// searched in `[mu_min, mu_max]`, with the temperature ratio of `source`.
pub fn marginal_mu(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omega: f64,
    source: ChiSource,
    level: Level,
    mu_range: (f64, f64),
) -> R {
    let _ = (d, alpha, alpha0, omega, source, level, mu_range);
    missing("the marginal segregation curve")
}
