//! Block averages and their error bars.
//!
//! A run is cut into `N` sampling blocks of equal duration. For a quantity `a`
//! measured once per block (`a_1 ... a_N`), the estimate is the block mean and
//! its standard error,
//! $$ \bar a = \frac1N \sum_b a_b, \qquad
//!    \delta a = \sqrt{\frac{1}{N(N-1)} \sum_b (a_b - \bar a)^2 }, $$
//! which is the error of the mean if the blocks are statistically independent
//! (blocks much longer than the correlation time). The check of that
//! assumption is the blocking test of Flyvbjerg and Petersen (J. Chem. Phys.
//! 91, 461 (1989)): merge adjacent pairs of blocks and recompute the error;
//! for independent blocks it does not change (within its own uncertainty,
//! relative `1/sqrt(2(N'-1))` for `N'` blocks), for correlated blocks it grows.

use crate::error::{AnalysisError, Result};
use serde::{Deserialize, Serialize};

/// Number of standard errors beyond which a difference counts as significant
/// in the consistency checks of this crate (`|z| > 3`).
pub const Z_SIGNIFICANT: f64 = 3.0;

/// A measured value with its one-sigma error bar.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The value (block mean).
    pub value: f64,
    /// Its standard error (one sigma).
    pub error: f64,
}

impl Estimate {
    /// A value with error bar.
    pub fn new(value: f64, error: f64) -> Self {
        Estimate { value, error }
    }

    /// `(value - reference)/error`: the deviation in units of the error bar
    /// (infinite if the error is zero and the values differ, zero if equal).
    pub fn z_score(&self, reference: f64) -> f64 {
        let d = self.value - reference;
        if d == 0.0 { 0.0 } else { d / self.error }
    }

    /// Whether `|value - reference| <= k * error`.
    pub fn agrees_with(&self, reference: f64, k: f64) -> bool {
        self.z_score(reference).abs() <= k
    }

    /// Whether the value is consistent with zero (`|z| <= `[`Z_SIGNIFICANT`]).
    pub fn consistent_with_zero(&self) -> bool {
        self.agrees_with(0.0, Z_SIGNIFICANT)
    }
}

impl std::fmt::Display for Estimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.6} +- {:.6}", self.value, self.error)
    }
}

/// Mean and sample standard deviation (denominator `N-1`) of `samples`.
fn mean_and_std(samples: &[f64]) -> (f64, f64) {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let var = samples.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

fn check_samples(what: &str, samples: &[f64], need: usize) -> Result<()> {
    if samples.len() < need {
        return Err(AnalysisError::too_few(what, samples.len(), need));
    }
    if let Some((b, &v)) = samples.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AnalysisError::out_of_range(
            &format!("{what} of block {b}"),
            v,
            "finite",
        ));
    }
    Ok(())
}

/// Block mean and standard error of the mean, `delta a = s/sqrt(N)` with the
/// sample standard deviation `s` (needs `N >= 2` finite samples).
pub fn block_mean(samples: &[f64]) -> Result<Estimate> {
    check_samples("blocks for an error bar", samples, 2)?;
    let (mean, s) = mean_and_std(samples);
    Ok(Estimate::new(mean, s / (samples.len() as f64).sqrt()))
}

/// Sample standard deviation of the blocks (denominator `N-1`), the typical
/// scatter of one block; used as the per-cell weight `sigma_i` of fits done
/// within one block. Needs `N >= 2` finite samples.
pub fn block_std(samples: &[f64]) -> Result<f64> {
    check_samples("blocks for a standard deviation", samples, 2)?;
    Ok(mean_and_std(samples).1)
}

/// Result of the blocking test: error of the mean from the blocks as they are
/// and from adjacent pairs merged (`N/2` blocks of twice the length).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BlockingCheck {
    /// Number of blocks `N`.
    pub blocks: usize,
    /// Standard error from the `N` blocks.
    pub error: f64,
    /// Standard error from the `N/2` doubled blocks (a trailing odd block is dropped).
    pub error_doubled: f64,
    /// `error_doubled / error`; about 1 for independent blocks.
    pub ratio: f64,
    /// Relative uncertainty of `error_doubled`, `1/sqrt(2(N/2 - 1))`.
    pub ratio_uncertainty: f64,
    /// `ratio > 1 + 2 ratio_uncertainty`: the blocks look correlated and the
    /// error bar is probably too small (use longer blocks).
    pub correlated: bool,
}

/// The blocking test on block values `samples` (needs `N >= 4`).
///
/// With `N' = N/2` doubled blocks the estimate of the error has relative
/// uncertainty `1/sqrt(2(N'-1))`; blocks are flagged as correlated when the
/// doubled-block error exceeds the plain one by more than twice that.
pub fn blocking_check(samples: &[f64]) -> Result<BlockingCheck> {
    check_samples("blocks for the blocking test", samples, 4)?;
    let plain = block_mean(samples)?.error;
    let doubled: Vec<f64> = samples
        .chunks_exact(2)
        .map(|p| 0.5 * (p[0] + p[1]))
        .collect();
    let error_doubled = block_mean(&doubled)?.error;
    let ratio_uncertainty = 1.0 / (2.0 * (doubled.len() as f64 - 1.0)).sqrt();
    let ratio = if plain > 0.0 {
        error_doubled / plain
    } else if error_doubled == 0.0 {
        1.0
    } else {
        f64::INFINITY
    };
    Ok(BlockingCheck {
        blocks: samples.len(),
        error: plain,
        error_doubled,
        ratio,
        ratio_uncertainty,
        correlated: ratio > 1.0 + 2.0 * ratio_uncertainty,
    })
}

/// Drift of block values with time: the least-squares slope of `a_b` against
/// the block index `b` (per block), with its error from the residuals.
/// A steady state has a slope consistent with zero; a significant slope
/// means the transient was too short. Needs `N >= 3`.
pub fn drift(samples: &[f64]) -> Result<Estimate> {
    check_samples("blocks for the drift test", samples, 3)?;
    let x: Vec<f64> = (0..samples.len()).map(|b| b as f64).collect();
    let fit = crate::fit::fit_line(&x, samples, None)?;
    Ok(fit.slope)
}

#[cfg(test)]
mod tests {
    use super::*;
    use granseg_core::rng::stream;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn mean_and_error_of_known_samples() {
        let e = block_mean(&[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(e.value, 2.5);
        // s^2 = (2.25+0.25+0.25+2.25)/3 = 5/3, error = sqrt(5/3/4)
        assert!((e.error - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        assert!(block_mean(&[1.0]).is_err());
        assert!(block_mean(&[1.0, f64::NAN]).is_err());
    }

    #[test]
    fn error_bar_has_the_right_size_for_gaussian_noise() {
        // 4000 blocks of unit-variance noise: error = 1/sqrt(4000) within ~2%.
        let mut rng = stream(7, 0, 0, 0);
        let x: Vec<f64> = (0..4000).map(|_| StandardNormal.sample(&mut rng)).collect();
        let e = block_mean(&x).unwrap();
        let exact = 1.0 / 4000f64.sqrt();
        assert!((e.error / exact - 1.0).abs() < 0.05, "{e}");
        assert!(e.value.abs() < 4.0 * exact);
        let chk = blocking_check(&x).unwrap();
        assert!(!chk.correlated, "{chk:?}");
    }

    #[test]
    fn blocking_detects_correlated_blocks() {
        // AR(1) with coefficient 0.9: correlation time ~ 19 samples, error from
        // single samples is much too small and doubling shows it.
        let mut rng = stream(11, 0, 0, 0);
        let mut a = 0.0;
        let x: Vec<f64> = (0..2000)
            .map(|_| {
                let g: f64 = StandardNormal.sample(&mut rng);
                a = 0.9 * a + g;
                a
            })
            .collect();
        let chk = blocking_check(&x).unwrap();
        assert!(chk.correlated, "{chk:?}");
        assert!(chk.ratio > 1.25, "{chk:?}");
    }

    #[test]
    fn drift_of_a_ramp_is_found() {
        let x: Vec<f64> = (0..10).map(|b| 1.0 + 0.1 * b as f64).collect();
        let d = drift(&x).unwrap();
        assert!((d.value - 0.1).abs() < 1e-12);
        let flat = [1.0, 1.1, 0.9, 1.0, 1.05, 0.95];
        assert!(drift(&flat).unwrap().consistent_with_zero());
    }
}

/// Jackknife over blocks (Quenouille-Tukey; Efron and Tibshirani, An
/// Introduction to the Bootstrap, ch. 11) for a nonlinear function `theta` of
/// block means: `full = theta(mean of all N blocks)`, `leave_one_out[b] =
/// theta(mean without block b)`. Pseudo-values `N full - (N-1) theta_(b)`;
/// their mean is the bias-corrected estimate and their standard error the
/// jackknife error,
/// $$ \delta\theta = \sqrt{\frac{N-1}{N}\sum_b (\theta_{(b)} - \bar\theta_{(\cdot)})^2}. $$
/// For a linear `theta` this is the plain block mean and standard error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Jackknife {
    /// Bias-corrected estimate with its jackknife error.
    pub estimate: Estimate,
    /// `theta` of the mean of all blocks (not bias-corrected).
    pub full: f64,
    /// The pseudo-values, one per block (for the blocking test).
    pub pseudo_values: Vec<f64>,
}

/// Combine `theta(all)` and the leave-one-out values into a [`Jackknife`]
/// (needs `N >= 2`).
pub fn jackknife(full: f64, leave_one_out: &[f64]) -> Result<Jackknife> {
    let n = leave_one_out.len() as f64;
    let pseudo: Vec<f64> = leave_one_out
        .iter()
        .map(|t| n * full - (n - 1.0) * t)
        .collect();
    Ok(Jackknife {
        estimate: block_mean(&pseudo)?,
        full,
        pseudo_values: pseudo,
    })
}
