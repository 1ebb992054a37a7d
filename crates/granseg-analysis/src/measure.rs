//! The measured quantities of the paper, from sampled slab profiles.
//!
//! **Error bars.** The sampling blocks give the statistics. Quantities linear
//! in the sampled fields (bulk means, slopes of a field against `y` with fixed
//! weights) are the block mean with its standard error. Nonlinear quantities
//! (logarithms, ratios, fits against a sampled abscissa such as `ln T` or `s`)
//! are computed on the mean profiles and their errors come from the jackknife
//! over blocks ([`crate::stats::jackknife`]), which also removes their `O(1/N)`
//! bias. Fitting each block separately and averaging the slopes would not do:
//! the noise of one block's `ln T` biases its slope low (errors in the
//! abscissa, attenuation by `var(noise)/var(ln T)`), a bias that more blocks
//! do not reduce (see the test `noisy_profiles_give_honest_error_bars`).
//! Fits are weighted with the per-cell errors of the fitted variable on the
//! mean profile (jackknife errors; equal weights if any is zero, as for
//! noise-free data); the errors of the abscissa are neglected in the weights
//! only. Reduced units `m = sigma = 1`.
//!
//! * Thermal diffusion factor (seed Eq. 4), the slope of `-ln(n0/n)` against
//!   `ln T` in the bulk:
//!   $$ \Lambda = -\frac{d\ln(n_0/n)/dy}{d\ln T/dy} ,$$
//!   with a uniformity check: the bulk window is cut into sub-windows, `Lambda`
//!   is fitted in each, and the differences of adjacent sub-window values must
//!   be consistent with zero ([`crate::stats::Z_SIGNIFICANT`]).
//! * Temperature ratio `chi = T0/T`, the density-weighted bulk mean
//!   `chi = sum_i n0_i T0_i / sum_i n0_i T_i` (the impurity kinetic energy in
//!   the bulk over the one it would have at the gas temperature; equal to the
//!   plain mean of `T0/T` when `chi` is uniform, and less noisy where few
//!   impurities sit); uniformity from the slope of `T0/T` against `y`.
//! * Effective collision frequency `nu = p/eta0(T)`, with
//!   `eta0 = `[`granseg_theory::gas::units::eta0`] (`5 sqrt(T)/(16 sqrt(pi))`
//!   for spheres) and `p = nT` (dilute, [`PressureModel::Dilute`]) or the
//!   sampled `P_yy` ([`PressureModel::NormalStress`], for dense gases); the
//!   scaled coordinate `ds = nu dy` is integrated by the trapezoidal rule.
//! * Reduced shear rate `a* = (1/nu) dU_x/dy = dU_x/ds`: slope of `U_x` vs `s`.
//! * Temperature profile: `T` linear in `s` (PHYSICS.md section 2): the slope
//!   `dT/ds` and the curvature `c` of a quadratic fit `T = a + b s + c s^2`
//!   (`s` centred on the window), which must be consistent with zero.
//! * Reduced thermal conductivity
//!   $$ \lambda^* = \frac{-q_y/(dT/dy)}{\lambda_0(T)},\qquad
//!   \frac{dT}{dy} = \nu \frac{dT}{ds}, $$
//!   `lambda0 = `[`granseg_theory::gas::units::lambda0`], with `dT/ds` from the
//!   linear fit and `lambda*` averaged over the bulk cells.
//! * Uniformity of `q_y` and `P_yy`: the slope against `y` in the bulk must be
//!   consistent with zero.

use crate::error::{AnalysisError, Result};
use crate::fit::{LineFit, fit_line, fit_polynomial};
use crate::profile::{BlockProfile, ProfileSeries, field};
use crate::stats::{BlockingCheck, Estimate, Jackknife, Z_SIGNIFICANT, block_mean, blocking_check};
use crate::window::{BulkWindow, BulkWindowSpec};
use granseg_core::Dimension;
use granseg_theory::gas::units;
use serde::{Deserialize, Serialize};

/// Which pressure enters `nu = p/eta0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureModel {
    /// Ideal-gas pressure `p = nT` (Boltzmann, dilute gas).
    #[default]
    Dilute,
    /// The sampled normal stress `P_yy` (kinetic plus collisional transfer),
    /// the hydrostatic pressure of a dense (Enskog) gas in the bulk.
    NormalStress,
}

/// The gas whose profiles are analysed: dimension and pressure model
/// (gas mass and diameter are the units, `m = sigma = 1`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlabGas {
    /// Spatial dimension.
    pub d: Dimension,
    /// Pressure entering `nu = p/eta0`.
    pub pressure: PressureModel,
}

impl SlabGas {
    /// A dilute gas in dimension `d`.
    pub fn dilute(d: Dimension) -> Self {
        SlabGas {
            d,
            pressure: PressureModel::Dilute,
        }
    }

    /// `nu = p/eta0(T)` in every cell of `block` (a block or a mean of blocks,
    /// named by `sample` in error messages), with cell centres `y`.
    pub fn nu(&self, sample: &str, block: &BlockProfile, y: &[f64]) -> Result<Vec<f64>> {
        let n = block.field(field::N)?;
        let t = block.field(field::T)?;
        let pyy = match self.pressure {
            PressureModel::Dilute => None,
            PressureModel::NormalStress => Some(block.field(field::PYY)?),
        };
        (0..y.len())
            .map(|i| {
                let ti = positive("T", t[i], i, y[i], sample)?;
                let p = match pyy {
                    None => positive("n", n[i], i, y[i], sample)? * ti,
                    Some(p) => positive("P_yy", p[i], i, y[i], sample)?,
                };
                Ok(p / units::eta0(self.d, 1.0, 1.0, ti))
            })
            .collect()
    }
}

fn positive(what: &str, v: f64, cell: usize, y: f64, sample: &str) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(AnalysisError::BadValue {
            what: what.to_string(),
            value: v,
            cell,
            y,
            sample: sample.to_string(),
            range: "finite and > 0".into(),
        })
    }
}

/// The scaled coordinate `s(y) = int nu dy` at the cell centres (trapezoidal
/// rule between centres, `s = 0` at the first centre).
pub fn scaled_coordinate(y: &[f64], nu: &[f64]) -> Vec<f64> {
    let mut s = vec![0.0; y.len()];
    for i in 1..y.len() {
        s[i] = s[i - 1] + 0.5 * (nu[i] + nu[i - 1]) * (y[i] - y[i - 1]);
    }
    s
}

/// A straight-line fit of a variable `z` against `x` in a window, with
/// jackknife errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProfileFit {
    /// Slope `dz/dx` (jackknife estimate and error).
    pub slope: Estimate,
    /// Intercept (jackknife estimate and error).
    pub intercept: Estimate,
    /// The weighted fit of the mean profile, with `chi^2` and `dof` from the
    /// per-cell errors of `z`: `chi2/dof` near 1 says the straight line fits.
    pub mean_profile_fit: LineFit,
    /// Blocking test on the jackknife pseudo-values of the slope (`None` with
    /// fewer than 4 blocks).
    pub blocking: Option<BlockingCheck>,
}

/// Maps a (mean) block and its sample label to `(x, z)` in every cell.
type XZ<'a> = dyn Fn(&BlockProfile, &str) -> Result<(Vec<f64>, Vec<f64>)> + 'a;

/// Per-cell errors of `z` on the mean profile in `w` (jackknife), or `None`
/// (equal weights) if any is zero.
fn cell_sigmas(series: &ProfileSeries, w: &BulkWindow, xz: &XZ) -> Result<Option<Vec<f64>>> {
    let jk = series.jackknife(|m, lbl| Ok(xz(m, lbl)?.1[w.cells()].to_vec()))?;
    let sig: Vec<f64> = jk.iter().map(|j| j.estimate.error).collect();
    Ok(if sig.iter().all(|s| *s > 0.0 && s.is_finite()) {
        Some(sig)
    } else {
        None
    })
}

/// Coefficients of the weighted polynomial fit of `z` vs `x` in `w`.
fn coefficients(
    x: &[f64],
    z: &[f64],
    w: &BulkWindow,
    sig: Option<&[f64]>,
    degree: usize,
) -> Result<Vec<f64>> {
    Ok(fit_polynomial(&x[w.cells()], &z[w.cells()], sig, degree)?.coefficients)
}

fn profile_fit(series: &ProfileSeries, w: &BulkWindow, xz: &XZ) -> Result<ProfileFit> {
    let sig = cell_sigmas(series, w, xz)?;
    let jk = series.jackknife(|m, lbl| {
        let (x, z) = xz(m, lbl)?;
        coefficients(&x, &z, w, sig.as_deref(), 1)
    })?;
    let (x, z) = xz(&series.mean_block(None)?, "mean of all blocks")?;
    let mean_profile_fit = fit_line(&x[w.cells()], &z[w.cells()], sig.as_deref())?;
    Ok(ProfileFit {
        slope: jk[1].estimate,
        intercept: jk[0].estimate,
        mean_profile_fit,
        blocking: blocking_check(&jk[1].pseudo_values).ok(),
    })
}

/// Jackknife of `out(q, extent)` over the weighted quadratic fit
/// `z = q0 + q1 (x - x_c) + q2 (x - x_c)^2` in `w`, `x_c` the centre of the
/// window in each block's `x` and `extent` its width there.
fn centred_quadratic(
    series: &ProfileSeries,
    w: &BulkWindow,
    xz: &XZ,
    out: impl Fn(&[f64], f64) -> Vec<f64>,
) -> Result<Vec<Jackknife>> {
    let sig = cell_sigmas(series, w, xz)?;
    series.jackknife(|m, lbl| {
        let (mut x, z) = xz(m, lbl)?;
        let (a, b) = (x[w.first], x[w.end - 1]);
        let c = 0.5 * (a + b);
        x.iter_mut().for_each(|v| *v -= c);
        let q = coefficients(&x, &z, w, sig.as_deref(), 2)?;
        Ok(out(&q, b - a))
    })
}

fn check_blocks(series: &ProfileSeries) -> Result<()> {
    series.validate()?;
    if series.n_blocks() < 2 {
        return Err(AnalysisError::too_few(
            "sampling blocks (error bars come from the scatter between blocks)",
            series.n_blocks(),
            2,
        ));
    }
    Ok(())
}

/// A quantity fitted in one sub-window of the bulk.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SubWindowValue {
    /// The sub-window.
    pub window: BulkWindow,
    /// The value there (jackknife).
    pub value: Estimate,
}

/// The thermal diffusion factor of one impurity species.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThermalDiffusion {
    /// Impurity species index.
    pub species: usize,
    /// `Lambda`, slope of `-ln(n0/n)` vs `ln T` in the bulk window.
    pub lambda: Estimate,
    /// The fit details (intercept, fit of the mean profile, blocking test).
    pub fit: ProfileFit,
    /// `Lambda` in each sub-window.
    pub sub_windows: Vec<SubWindowValue>,
    /// Differences of adjacent sub-window values (upper minus lower), jackknife.
    pub differences: Vec<Estimate>,
    /// Largest `|z|` among `differences` (0 without sub-windows).
    pub max_abs_z: f64,
    /// `max_abs_z <= `[`Z_SIGNIFICANT`]: `Lambda` is uniform in the bulk.
    pub uniform: bool,
}

/// `(ln T, -ln(n0/n))` in every cell of a (mean) block.
fn lambda_xz<'a>(
    series: &'a ProfileSeries,
    k: usize,
) -> impl Fn(&BlockProfile, &str) -> Result<(Vec<f64>, Vec<f64>)> + 'a {
    let n0name = series.impurity_field(k, field::N0);
    move |blk, lbl| {
        let (n, t, n0) = (
            blk.field(field::N)?,
            blk.field(field::T)?,
            blk.field(&n0name)?,
        );
        let mut x = Vec::with_capacity(n.len());
        let mut z = Vec::with_capacity(n.len());
        for i in 0..n.len() {
            let y = series.y[i];
            x.push(positive("T", t[i], i, y, lbl)?.ln());
            let ratio = positive(&n0name, n0[i], i, y, lbl)? / positive("n", n[i], i, y, lbl)?;
            z.push(-ratio.ln());
        }
        Ok((x, z))
    }
}

/// `Lambda` of impurity species `k` in `window`, with the uniformity check on
/// `sub_windows` parts (`>= 2`; 1 skips the check).
pub fn thermal_diffusion_factor(
    series: &ProfileSeries,
    window: &BulkWindow,
    k: usize,
    sub_windows: usize,
) -> Result<ThermalDiffusion> {
    check_blocks(series)?;
    let xz = lambda_xz(series, k);
    let fit = profile_fit(series, window, &xz)?;
    let mut subs = Vec::new();
    let mut differences = Vec::new();
    if sub_windows >= 2 {
        let parts = window.split(sub_windows, series)?;
        let sigs = parts
            .iter()
            .map(|w| cell_sigmas(series, w, &xz))
            .collect::<Result<Vec<_>>>()?;
        let jk = series.jackknife(|m, lbl| {
            let (x, z) = xz(m, lbl)?;
            let l = parts
                .iter()
                .zip(&sigs)
                .map(|(w, s)| Ok(coefficients(&x, &z, w, s.as_deref(), 1)?[1]))
                .collect::<Result<Vec<f64>>>()?;
            let d: Vec<f64> = l.windows(2).map(|p| p[1] - p[0]).collect();
            Ok([l, d].concat())
        })?;
        for (w, j) in parts.iter().zip(&jk) {
            subs.push(SubWindowValue {
                window: *w,
                value: j.estimate,
            });
        }
        differences = jk[parts.len()..].iter().map(|j| j.estimate).collect();
    }
    let max_abs_z = differences
        .iter()
        .map(|d: &Estimate| d.z_score(0.0).abs())
        .fold(0.0, f64::max);
    Ok(ThermalDiffusion {
        species: k,
        lambda: fit.slope,
        fit,
        sub_windows: subs,
        differences,
        max_abs_z,
        uniform: max_abs_z <= Z_SIGNIFICANT,
    })
}

/// The temperature ratio of one impurity species.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TemperatureRatio {
    /// Impurity species index.
    pub species: usize,
    /// `chi = sum n0 T0 / sum n0 T` over the bulk cells (jackknife).
    pub chi: Estimate,
    /// Slope of `T0/T` against `y` in the bulk (weighted fit, jackknife).
    pub slope: Estimate,
    /// Quadratic coefficient `c` of `T0/T = a + b (y - y_c) + c (y - y_c)^2` in the bulk
    /// (`y_c` the window centre; weighted fit, jackknife). An impurity whose energy relaxes
    /// over a length comparable to the bulk window carries the wall temperature inwards, so
    /// `T0/T` bends towards 1 at both ends (`c != 0` with a symmetric profile and no slope).
    pub curvature: Estimate,
    /// `c (L/2)^2/chi`, the relative change of `T0/T` from the centre to the ends of the
    /// window (`L` its width).
    pub relative_curvature: Estimate,
    /// `slope` and `curvature` consistent with zero: `chi` is uniform in the bulk.
    pub uniform: bool,
}

/// `chi = T0/T` of impurity species `k` in `window`.
pub fn temperature_ratio(
    series: &ProfileSeries,
    window: &BulkWindow,
    k: usize,
) -> Result<TemperatureRatio> {
    check_blocks(series)?;
    let (n0name, t0name) = (
        series.impurity_field(k, field::N0),
        series.impurity_field(k, field::T0),
    );
    let ratio = |blk: &BlockProfile, lbl: &str| -> Result<(Vec<f64>, Vec<f64>)> {
        let (t, t0) = (blk.field(field::T)?, blk.field(&t0name)?);
        let r = (0..t.len())
            .map(|i| Ok(t0[i] / positive("T", t[i], i, series.y[i], lbl)?))
            .collect::<Result<Vec<_>>>()?;
        Ok((series.y.clone(), r))
    };
    let chi = impurity_weighted_ratio(series, window, &n0name, &t0name, field::T)?;
    let slope = profile_fit(series, window, &ratio)?.slope;
    let bend = centred_quadratic(series, window, &ratio, |q, extent| {
        vec![q[2], q[2] * 0.25 * extent * extent / q[0]]
    })?;
    let (curvature, relative_curvature) = (bend[0].estimate, bend[1].estimate);
    Ok(TemperatureRatio {
        species: k,
        chi,
        slope,
        curvature,
        relative_curvature,
        uniform: slope.consistent_with_zero() && curvature.consistent_with_zero(),
    })
}

/// The impurity's reduced normal stress `P0*_yy = P0_yy/(n0 T0) = T0_yy/T0` of species
/// `k` in `window`, as `sum n0 T0_yy / sum n0 T0` over the window's cells (kinetic part;
/// `T0_yy = m0 <V0_y^2>`, `V0 = v - U0`), with its jackknife error over the blocks. It is
/// 1 for an isotropic impurity (Case I); in the sheared Case II Grad's moment theory
/// predicts it (`granseg_theory::shear::impurity::ImpurityShearState::p0_yy`).
pub fn impurity_normal_stress(
    series: &ProfileSeries,
    window: &BulkWindow,
    k: usize,
) -> Result<Estimate> {
    check_blocks(series)?;
    let n0name = series.impurity_field(k, field::N0);
    let tyyname = series.impurity_field(k, field::T0YY);
    let t0name = series.impurity_field(k, field::T0);
    impurity_weighted_ratio(series, window, &n0name, &tyyname, &t0name)
}

/// `sum n0 a / sum n0 b` over the cells of `window` (`n0` the impurity density field
/// `n0name`), with its jackknife error over the blocks; an error if the denominator is not
/// positive (no impurity in the window).
fn impurity_weighted_ratio(
    series: &ProfileSeries,
    window: &BulkWindow,
    n0name: &str,
    a: &str,
    b: &str,
) -> Result<Estimate> {
    let jk = series.jackknife(|blk, lbl| {
        let (n0, x, z) = (blk.field(n0name)?, blk.field(a)?, blk.field(b)?);
        let (mut num, mut den) = (0.0, 0.0);
        for i in window.cells() {
            num += n0[i] * x[i];
            den += n0[i] * z[i];
        }
        if den.is_nan() || den <= 0.0 {
            return Err(AnalysisError::BadValue {
                what: format!("bulk sum of {n0name} {b}"),
                value: den,
                cell: window.first,
                y: series.y[window.first],
                sample: lbl.to_string(),
                range: "> 0 (no impurity in the bulk window)".into(),
            });
        }
        Ok(vec![num / den])
    })?;
    Ok(jk[0].estimate)
}

/// The gas temperature profile in the scaled coordinate `s` (`ds = nu dy`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TemperatureProfile {
    /// Linear fit of `T` vs `s` (slope `dT/ds`).
    pub fit: ProfileFit,
    /// Quadratic coefficient `c` of `T = a + b (s - s_c) + c (s - s_c)^2`
    /// (`s_c` the window centre).
    pub curvature: Estimate,
    /// `2 c L_s / b`, the relative change of `dT/ds` across the window
    /// (`L_s` its extent in `s`); `None` if `b = 0`.
    pub relative_curvature: Option<Estimate>,
    /// `curvature` consistent with zero: `T` is linear in `s`.
    pub linear: bool,
}

/// `(s, field)` in every cell of a (mean) block.
fn s_xz<'a>(
    series: &'a ProfileSeries,
    gas: &'a SlabGas,
    name: &'a str,
) -> impl Fn(&BlockProfile, &str) -> Result<(Vec<f64>, Vec<f64>)> + 'a {
    move |blk, lbl| {
        let nu = gas.nu(lbl, blk, &series.y)?;
        Ok((scaled_coordinate(&series.y, &nu), blk.field(name)?.to_vec()))
    }
}

/// `T` against `s` in `window`: slope and linearity.
pub fn temperature_profile(
    series: &ProfileSeries,
    gas: &SlabGas,
    window: &BulkWindow,
) -> Result<TemperatureProfile> {
    check_blocks(series)?;
    let xz = s_xz(series, gas, field::T);
    let fit = profile_fit(series, window, &xz)?;
    let jk = centred_quadratic(series, window, &xz, |q, extent| {
        vec![q[2], 2.0 * q[2] * extent / q[1]]
    })?;
    let curvature = jk[0].estimate;
    let rel = jk[1].estimate;
    Ok(TemperatureProfile {
        fit,
        curvature,
        relative_curvature: (rel.value.is_finite() && rel.error.is_finite()).then_some(rel),
        linear: curvature.consistent_with_zero(),
    })
}

/// Reduced shear rate `a* = dU_x/ds` in `window` (fit of `U_x` vs `s`).
pub fn reduced_shear_rate(
    series: &ProfileSeries,
    gas: &SlabGas,
    window: &BulkWindow,
) -> Result<ProfileFit> {
    check_blocks(series)?;
    profile_fit(series, window, &s_xz(series, gas, field::UX))
}

/// Reduced thermal conductivity `lambda* = -q_y/(nu dT/ds)/lambda0(T)`,
/// averaged over the cells of `window`, `dT/ds` from the weighted linear fit.
pub fn reduced_thermal_conductivity(
    series: &ProfileSeries,
    gas: &SlabGas,
    window: &BulkWindow,
) -> Result<Estimate> {
    check_blocks(series)?;
    let xz = s_xz(series, gas, field::T);
    let sig = cell_sigmas(series, window, &xz)?;
    let jk = series.jackknife(|m, lbl| {
        let (s, t) = xz(m, lbl)?;
        let slope = coefficients(&s, &t, window, sig.as_deref(), 1)?[1];
        if slope == 0.0 || !slope.is_finite() {
            return Err(AnalysisError::BadValue {
                what: "dT/ds in the bulk (lambda* needs a temperature gradient)".into(),
                value: slope,
                cell: window.first,
                y: series.y[window.first],
                sample: lbl.to_string(),
                range: "non-zero".into(),
            });
        }
        let nu = gas.nu(lbl, m, &series.y)?;
        let q = m.field(field::QY)?;
        let sum: f64 = window
            .cells()
            .map(|i| -q[i] / (nu[i] * slope * units::lambda0(gas.d, 1.0, 1.0, t[i])))
            .sum();
        Ok(vec![sum / window.len() as f64])
    })?;
    Ok(jk[0].estimate)
}

/// Uniformity of a field in the bulk (for `q_y` and `P_yy`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldUniformity {
    /// The field name.
    pub field: String,
    /// Bulk mean.
    pub mean: Estimate,
    /// Slope against `y` (weighted fit).
    pub slope: Estimate,
    /// `slope (y_max - y_min)/|mean|`: relative change across the window
    /// (`None` if the mean is zero).
    pub relative_change: Option<Estimate>,
    /// `slope` consistent with zero.
    pub uniform: bool,
}

/// Bulk mean and slope of field `name` in `window`.
pub fn field_uniformity(
    series: &ProfileSeries,
    window: &BulkWindow,
    name: &str,
) -> Result<FieldUniformity> {
    check_blocks(series)?;
    let xz = |b: &BlockProfile, _: &str| Ok((series.y.clone(), b.field(name)?.to_vec()));
    let jk = series.jackknife(|m, _| {
        let v = m.field(name)?;
        Ok(vec![
            v[window.cells()].iter().sum::<f64>() / window.len() as f64,
        ])
    })?;
    let mean = jk[0].estimate;
    let slope = profile_fit(series, window, &xz)?.slope;
    let ly = series.y[window.end - 1] - series.y[window.first];
    let relative_change = (mean.value != 0.0).then(|| {
        Estimate::new(
            slope.value * ly / mean.value.abs(),
            slope.error * ly / mean.value.abs(),
        )
    });
    Ok(FieldUniformity {
        field: name.to_string(),
        mean,
        slope,
        relative_change,
        uniform: slope.consistent_with_zero(),
    })
}

/// One point of the segregation plot (seed Fig. 3): `ln T` and `-ln(n0/n)`
/// per cell, from the mean profiles, with jackknife errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegregationPoint {
    /// Cell centre.
    pub y: f64,
    /// `ln T`.
    pub ln_t: Estimate,
    /// `-ln(n0/n)`.
    pub minus_ln_ratio: Estimate,
}

/// The profile of `-ln(n0/n)` against `ln T` of species `k` in every cell.
pub fn segregation_profile(series: &ProfileSeries, k: usize) -> Result<Vec<SegregationPoint>> {
    check_blocks(series)?;
    let xz = lambda_xz(series, k);
    let jk = series.jackknife(|m, lbl| {
        let (x, z) = xz(m, lbl)?;
        Ok([x, z].concat())
    })?;
    let nc = series.n_cells();
    Ok((0..nc)
        .map(|c| SegregationPoint {
            y: series.y[c],
            ln_t: jk[c].estimate,
            minus_ln_ratio: jk[nc + c].estimate,
        })
        .collect())
}

/// Options of [`analyze`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnalysisOptions {
    /// The gas (dimension, pressure model).
    pub gas: SlabGas,
    /// Boundary layers left out.
    pub window: BulkWindowSpec,
    /// Number of sub-windows of the `Lambda` uniformity check (`>= 2`, or 1 to skip).
    pub sub_windows: usize,
}

impl AnalysisOptions {
    /// Defaults for a dilute gas in dimension `d`: 4 mean free paths, 2 sub-windows.
    pub fn dilute(d: Dimension) -> Self {
        AnalysisOptions {
            gas: SlabGas::dilute(d),
            window: BulkWindowSpec::default(),
            sub_windows: 2,
        }
    }
}

/// The measurements for one impurity species.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpurityAnalysis {
    /// Species index.
    pub species: usize,
    /// Thermal diffusion factor (`None` if it could not be computed; see notes).
    pub thermal_diffusion: Option<ThermalDiffusion>,
    /// Temperature ratio (`None` if it could not be computed; see notes).
    pub temperature_ratio: Option<TemperatureRatio>,
    /// Reduced normal stress `P0*_yy = T0_yy/T0` in the bulk ([`impurity_normal_stress`];
    /// `None` if the profiles lack `T0yy`, as those written before it was sampled).
    #[serde(default)]
    pub normal_stress: Option<Estimate>,
}

/// Everything [`analyze`] measures on a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlabAnalysis {
    /// Number of blocks.
    pub blocks: usize,
    /// The bulk window used.
    pub window: BulkWindow,
    /// Bulk mean gas density.
    pub bulk_density: Option<Estimate>,
    /// Bulk mean gas temperature.
    pub bulk_temperature: Option<Estimate>,
    /// Drift of the bulk temperature over the blocks, per block, relative to
    /// its mean (steady state: consistent with zero).
    pub temperature_drift: Option<Estimate>,
    /// `T` vs `s`.
    pub temperature: Option<TemperatureProfile>,
    /// Reduced shear rate `a*`.
    pub shear_rate: Option<ProfileFit>,
    /// Reduced thermal conductivity `lambda*`.
    pub thermal_conductivity: Option<Estimate>,
    /// Uniformity of `q_y`.
    pub heat_flux: Option<FieldUniformity>,
    /// Uniformity of `P_yy`.
    pub normal_stress: Option<FieldUniformity>,
    /// Per impurity species.
    pub impurities: Vec<ImpurityAnalysis>,
    /// Why some quantity could not be computed, and failed checks.
    pub notes: Vec<String>,
}

/// Measure every quantity the profiles allow; quantities whose fields are
/// missing or whose computation fails are `None` with a note saying why.
/// Fails only if the profiles break the contract or no bulk window exists.
pub fn analyze(series: &ProfileSeries, opt: &AnalysisOptions) -> Result<SlabAnalysis> {
    check_blocks(series)?;
    let window = BulkWindow::resolve(series, opt.window, opt.gas.d)?;
    let mut notes = Vec::new();
    fn keep<T>(notes: &mut Vec<String>, what: &str, r: Result<T>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                notes.push(format!("{what}: {e}"));
                None
            }
        }
    }
    let bulk_mean_of = |name: &str| -> Result<(Estimate, Vec<f64>)> {
        let v: Vec<f64> = series
            .blocks
            .iter()
            .map(|b| Ok(b.field(name)?[window.cells()].iter().sum::<f64>() / window.len() as f64))
            .collect::<Result<_>>()?;
        Ok((block_mean(&v)?, v))
    };
    let bulk_density = keep(
        &mut notes,
        "bulk density",
        bulk_mean_of(field::N).map(|r| r.0),
    );
    let bt = keep(&mut notes, "bulk temperature", bulk_mean_of(field::T));
    let temperature_drift = bt.as_ref().and_then(|(m, v)| {
        let rel: Vec<f64> = v.iter().map(|t| t / m.value).collect();
        crate::stats::drift(&rel).ok()
    });
    let bulk_temperature = bt.map(|r| r.0);
    let temperature = keep(
        &mut notes,
        "temperature profile",
        temperature_profile(series, &opt.gas, &window),
    );
    let shear_rate = keep(
        &mut notes,
        "shear rate a*",
        reduced_shear_rate(series, &opt.gas, &window),
    );
    let thermal_conductivity = keep(
        &mut notes,
        "thermal conductivity lambda*",
        reduced_thermal_conductivity(series, &opt.gas, &window),
    );
    let heat_flux = keep(
        &mut notes,
        "heat flux uniformity",
        field_uniformity(series, &window, field::QY),
    );
    let normal_stress = keep(
        &mut notes,
        "P_yy uniformity",
        field_uniformity(series, &window, field::PYY),
    );
    let mut impurities = Vec::new();
    for k in series.impurity_species() {
        let thermal_diffusion = keep(
            &mut notes,
            &format!("Lambda of impurity {k}"),
            thermal_diffusion_factor(series, &window, k, opt.sub_windows),
        );
        let temperature_ratio = keep(
            &mut notes,
            &format!("chi of impurity {k}"),
            temperature_ratio(series, &window, k),
        );
        let normal_stress = keep(
            &mut notes,
            &format!("P0*_yy of impurity {k}"),
            impurity_normal_stress(series, &window, k),
        );
        impurities.push(ImpurityAnalysis {
            species: k,
            thermal_diffusion,
            temperature_ratio,
            normal_stress,
        });
    }
    if let Some(t) = &temperature
        && !t.linear
    {
        notes.push(format!(
            "check failed: T is not linear in s in the bulk (curvature {})",
            t.curvature
        ));
    }
    for u in [&heat_flux, &normal_stress].into_iter().flatten() {
        if !u.uniform {
            notes.push(format!(
                "check failed: {} is not uniform in the bulk (slope {})",
                u.field, u.slope
            ));
        }
    }
    for imp in &impurities {
        if let Some(l) = &imp.thermal_diffusion {
            if !l.uniform {
                notes.push(format!(
                    "check failed: Lambda of impurity {} differs between sub-windows (max |z| = {:.2})",
                    imp.species, l.max_abs_z
                ));
            }
            if l.fit.blocking.is_some_and(|b| b.correlated) {
                notes.push(format!(
                    "blocks look correlated for Lambda of impurity {}: error bar may be too small",
                    imp.species
                ));
            }
        }
        if let Some(t) = &imp.temperature_ratio
            && !t.uniform
        {
            notes.push(format!(
                "check failed: chi of impurity {} is not uniform in the bulk (slope {} per unit y, \
                 T0/T changes by {:.1}% from the centre to the window ends): the impurity is not \
                 in a local (Navier-Stokes) state across the window; a wider slab or a larger \
                 bulk margin reduces the walls' influence",
                imp.species,
                t.slope,
                100.0 * t.relative_curvature.value
            ));
        }
    }
    if let Some(d) = &temperature_drift
        && !d.consistent_with_zero()
    {
        notes.push(format!(
            "check failed: bulk temperature drifts over the blocks ({d} per block, relative): \
                 transient too short?"
        ));
    }
    Ok(SlabAnalysis {
        blocks: series.n_blocks(),
        window,
        bulk_density,
        bulk_temperature,
        temperature_drift,
        temperature,
        shear_rate,
        thermal_conductivity,
        heat_flux,
        normal_stress,
        impurities,
        notes,
    })
}
