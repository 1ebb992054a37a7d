//! The one place where `granseg theory` calls the theory crate's impurity, diffusion and
//! shear modules (thin adapters; no formulas here). Errors are passed on as text and shown
//! as empty cells with a warning.

use granseg_core::{Dimension, Mechanics};
use granseg_theory::diffusion::enskog;
use granseg_theory::diffusion::{self, SonineApproximation, TracerOptions, sonine_order};
use granseg_theory::gas::transport::CumulantCorrection;
use granseg_theory::{impurity, shear};

/// A theory value or the reason it could not be computed.
pub type R<T = f64> = Result<T, String>;

/// Sonine level of the tracer diffusion coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Standard first Sonine.
    First,
    /// Modified first Sonine.
    Modified,
    /// Second Sonine.
    Second,
    /// Galerkin solution on the Sonine polynomials up to order `N` (elements by cubature;
    /// dilute [`sonine_order`], Enskog spheres [`enskog::sonine_order`]; `N = 1` is `First`,
    /// `N = 2` is `Second`).
    Order(usize),
}

/// Column suffixes of [`Level::Order`], `N = 1..=10`.
const ORDER_NAMES: [&str; sonine_order::MAX_ORDER] =
    ["N1", "N2", "N3", "N4", "N5", "N6", "N7", "N8", "N9", "N10"];

impl Level {
    /// Column suffix.
    pub fn name(self) -> &'static str {
        match self {
            Level::First => "first",
            Level::Modified => "modified",
            Level::Second => "second",
            Level::Order(n) => ORDER_NAMES.get(n.wrapping_sub(1)).copied().unwrap_or("N?"),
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

/// The impurity's zeroth-order state at `chi` in the white-noise heated gas:
/// `(a0, zeta0* with cumulants, zeta0* Maxwellian)` ([`impurity::zeroth_order`],
/// [`impurity::cooling_rate_maxwellian`]).
pub fn zeta0(m: &Mechanics, chi: f64) -> R<[f64; 3]> {
    let z = impurity::zeroth_order(m, chi, CumulantCorrection::FirstSonine).map_err(s)?;
    let zm = impurity::cooling_rate_maxwellian(m, chi).map_err(s)?;
    Ok([z.a0, z.zeta0, zm])
}

/// Temperature ratio from the given source at volume fraction `phi`: Case I
/// [`impurity::temperature_ratio_white_noise`] (cumulants kept; Enskog
/// [`enskog::temperature_ratio_white_noise`] for `phi > 0`), Case II
/// [`shear::temperature_ratio`], HCS [`impurity::temperature_ratio_hcs`] (dilute only).
pub fn chi_at(m: &Mechanics, source: ChiSource, phi: f64) -> R {
    if phi > 0.0 {
        return match source {
            ChiSource::I => {
                enskog::temperature_ratio_white_noise(m, phi, CumulantCorrection::FirstSonine)
                    .map_err(s)
            }
            _ => Err(dilute_only(source.name())),
        };
    }
    chi(m, source)
}

fn dilute_only(case: &str) -> String {
    format!("case {case} is implemented for the dilute gas only (phi = 0)")
}

/// Dilute temperature ratio from the given source (see [`chi_at`]).
pub fn chi(m: &Mechanics, source: ChiSource) -> R {
    match source {
        ChiSource::I => {
            impurity::temperature_ratio_white_noise(m, CumulantCorrection::FirstSonine).map_err(s)
        }
        ChiSource::II => shear::temperature_ratio(m).map_err(s),
        ChiSource::Hcs => impurity::temperature_ratio_hcs(m).map_err(s),
    }
}

/// The closed-form level, or `Err(N)` for a Galerkin order.
fn options(level: Level) -> Result<TracerOptions, usize> {
    Ok(TracerOptions::new(match level {
        Level::First => SonineApproximation::FirstStandard,
        Level::Modified => SonineApproximation::FirstModified,
        Level::Second => SonineApproximation::Second,
        Level::Order(n) => return Err(n),
    }))
}

/// The reduced tracer diffusion coefficients `(D0*, D_p*, D_T*)` at temperature ratio `chi`
/// ([`diffusion::tracer_diffusion`]; [`sonine_order::tracer_diffusion`] at an order `N`).
pub fn diffusion(m: &Mechanics, chi: f64, level: Level) -> R<[f64; 3]> {
    let t = match options(level) {
        Ok(o) => diffusion::tracer_diffusion(m, chi, o),
        Err(n) => sonine_order::tracer_diffusion(m, chi, CumulantCorrection::FirstSonine, n),
    }
    .map_err(s)?;
    Ok([t.d0, t.dp, t.dt])
}

/// Enskog (`phi > 0`) Case I tracer diffusion `(D0*, Dp*, DT*, Lambda)` with `chi_I(phi)`
/// ([`enskog::diffusion_coefficients`]; [`enskog::sonine_order::diffusion_coefficients`] at an
/// order `N`, spheres).
pub fn diffusion_dense(m: &Mechanics, phi: f64, level: Level) -> R<[f64; 4]> {
    let t = match options(level) {
        Ok(o) => enskog::diffusion_coefficients(m, phi, o.sonine, CumulantCorrection::FirstSonine),
        Err(n) => enskog::sonine_order::diffusion_coefficients(m, phi, n),
    }
    .map_err(s)?;
    Ok([t.d0, t.dp, t.dt, t.lambda])
}

/// The thermal diffusion factor `Lambda` at temperature ratio `chi`
/// ([`diffusion::thermal_diffusion_factor`]; [`sonine_order::thermal_diffusion_factor`] at an
/// order `N`).
pub fn thermal_diffusion_factor(m: &Mechanics, chi: f64, level: Level) -> R {
    match options(level) {
        Ok(o) => diffusion::thermal_diffusion_factor(m, chi, o),
        Err(n) => sonine_order::thermal_diffusion_factor(m, chi, n),
    }
    .map_err(s)
}

/// The mass ratios `mu` on the marginal curve `Lambda = 0` for each `omega`, `mu` scanned in
/// `[MU_MIN, MU_MAX]` of [`diffusion`]: dilute [`diffusion::marginal_curve`] with the
/// temperature ratio of `source`; Enskog (`phi > 0`, Case I only)
/// [`enskog::marginal_mass_ratios`] over the same range.
#[allow(clippy::too_many_arguments)]
pub fn marginal(
    d: Dimension,
    alpha: f64,
    alpha0: f64,
    omegas: &[f64],
    source: ChiSource,
    level: Level,
    phi: f64,
) -> R<Vec<(f64, Vec<f64>)>> {
    if phi > 0.0 {
        if source != ChiSource::I {
            return Err(dilute_only(source.name()));
        }
        let search = enskog::MarginalSearch {
            mu_min: diffusion::MU_MIN,
            mu_max: diffusion::MU_MAX,
            scan_points: diffusion::MU_SCAN_INTERVALS,
        };
        return omegas
            .iter()
            .map(|&omega| {
                match options(level) {
                    Ok(o) => enskog::marginal_mass_ratios(
                        d,
                        alpha,
                        alpha0,
                        omega,
                        phi,
                        o.sonine,
                        CumulantCorrection::FirstSonine,
                        search,
                    ),
                    Err(n) => enskog::sonine_order::marginal_mass_ratios(
                        alpha, alpha0, omega, phi, n, search,
                    ),
                }
                .map(|mus| (omega, mus))
                .map_err(s)
            })
            .collect();
    }
    let chi = move |m: &Mechanics| -> granseg_theory::Result<f64> {
        match source {
            ChiSource::I => {
                impurity::temperature_ratio_white_noise(m, CumulantCorrection::FirstSonine)
            }
            ChiSource::II => shear::temperature_ratio(m),
            ChiSource::Hcs => impurity::temperature_ratio_hcs(m),
        }
    };
    let curve = match options(level) {
        Ok(o) => diffusion::marginal_curve(d, alpha, alpha0, omegas, o, &chi),
        Err(n) => sonine_order::marginal_curve(d, alpha, alpha0, omegas, n, &chi),
    }
    .map_err(s)?;
    Ok(curve.into_iter().map(|p| (p.omega, p.mu)).collect())
}

fn s(e: granseg_theory::TheoryError) -> String {
    e.to_string()
}
