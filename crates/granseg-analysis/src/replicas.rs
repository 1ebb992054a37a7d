//! Replica statistics: one quantity measured in `R` independent runs of the
//! same system (different seeds), combined into a mean whose error bar comes
//! from the scatter between the runs, set beside the block error bars the
//! runs report themselves.
//!
//! With values `x_r` and block errors `e_r` (`r = 1..R`, `R >= 2`):
//!
//! * replica mean `xbar = (1/R) sum x_r`, replica standard error
//!   `s_R = sqrt( sum (x_r - xbar)^2 / (R) )` (independent runs: no
//!   autocorrelation can hide in it);
//! * the block error the runs predict for `xbar`: `e_B = sqrt(sum e_r^2)/R`;
//! * `ratio = s_R/e_B` (about 1 if the blocks of a run are independent; well
//!   above 1 if the blocks are correlated, for example by a density profile
//!   that relaxes more slowly than a block);
//! * `chi2 = sum (x_r - xbar)^2/e_r^2` with `R-1` degrees of freedom: the
//!   consistency of the runs with their own error bars.
//!
//! `s_R` from `R` replicas is itself uncertain by a relative `1/sqrt(2(R-1))`
//! (58% for `R = 4`, 35% for `R = 5`... use enough replicas before concluding).
//! The values are whatever the caller measured (for example `Lambda` or `chi`
//! from [`crate::measure`]); units are those of the quantity.

use crate::error::{AnalysisError, Result};
use crate::stats::Estimate;
use serde::{Deserialize, Serialize};

/// A quantity combined over independent replicas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReplicaEstimate {
    /// Number of replicas `R`.
    pub replicas: usize,
    /// Replica mean with the replica standard error `s_R`.
    pub mean: Estimate,
    /// Standard deviation of one replica, `sqrt(sum (x_r - xbar)^2/(R-1))`.
    pub scatter: f64,
    /// Block error of the mean predicted by the runs, `e_B = sqrt(sum e_r^2)/R`.
    pub block_error: f64,
    /// `s_R / e_B` (1 for independent blocks).
    pub ratio: f64,
    /// `sum (x_r - xbar)^2 / e_r^2`, to compare with `R - 1` degrees of freedom.
    pub chi2: f64,
    /// Relative uncertainty of `s_R` itself, `1/sqrt(2(R-1))`.
    pub error_of_error: f64,
}

/// Combine the estimates `values` (value and block error of each replica) of
/// one quantity. Needs `R >= 2` finite values with finite, positive errors.
pub fn combine(values: &[Estimate]) -> Result<ReplicaEstimate> {
    let r = values.len();
    if r < 2 {
        return Err(AnalysisError::TooFew {
            what: "replicas for a replica error bar".into(),
            got: r,
            need: 2,
        });
    }
    for (i, v) in values.iter().enumerate() {
        if !v.value.is_finite() {
            return Err(AnalysisError::out_of_range(
                &format!("value of replica {i}"),
                v.value,
                "finite",
            ));
        }
        if !(v.error.is_finite() && v.error > 0.0) {
            return Err(AnalysisError::out_of_range(
                &format!("block error of replica {i}"),
                v.error,
                "finite and > 0",
            ));
        }
    }
    let rf = r as f64;
    let mean = values.iter().map(|v| v.value).sum::<f64>() / rf;
    let ss = values.iter().map(|v| (v.value - mean).powi(2)).sum::<f64>();
    let scatter = (ss / (rf - 1.0)).sqrt();
    let s_r = scatter / rf.sqrt();
    let block_error = values.iter().map(|v| v.error * v.error).sum::<f64>().sqrt() / rf;
    let chi2 = values
        .iter()
        .map(|v| ((v.value - mean) / v.error).powi(2))
        .sum::<f64>();
    Ok(ReplicaEstimate {
        replicas: r,
        mean: Estimate::new(mean, s_r),
        scatter,
        block_error,
        ratio: s_r / block_error,
        chi2,
        error_of_error: 1.0 / (2.0 * (rf - 1.0)).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_example() {
        // x = 1, 2, 3, 6: mean 3, ss = 4 + 1 + 0 + 9 = 14, scatter sqrt(14/3).
        let v: Vec<Estimate> = [1.0, 2.0, 3.0, 6.0]
            .iter()
            .map(|&x| Estimate::new(x, 0.5))
            .collect();
        let c = combine(&v).unwrap();
        assert_eq!(c.replicas, 4);
        assert!((c.mean.value - 3.0).abs() < 1e-15);
        assert!((c.scatter - (14.0f64 / 3.0).sqrt()).abs() < 1e-14);
        assert!((c.mean.error - (14.0f64 / 12.0).sqrt()).abs() < 1e-14);
        assert!((c.block_error - 0.25).abs() < 1e-15);
        assert!((c.chi2 - 56.0).abs() < 1e-12);
        assert!((c.ratio - (14.0f64 / 12.0).sqrt() / 0.25).abs() < 1e-13);
        assert!((c.error_of_error - 1.0 / 6.0f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn gaussian_replicas_have_ratio_near_one() {
        // Independent Gaussian replicas with the stated error: s_R/e_B -> 1
        // (averaged over many sets of 8 replicas).
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = granseg_core::rng::stream(7, 0, 0, 0);
        let (sets, r, sigma) = (4000, 8, 0.3);
        let mut mean_ratio2 = 0.0;
        for _ in 0..sets {
            let v: Vec<Estimate> = (0..r)
                .map(|_| {
                    let g: f64 = StandardNormal.sample(&mut rng);
                    Estimate::new(1.0 + sigma * g, sigma)
                })
                .collect();
            mean_ratio2 += combine(&v).unwrap().ratio.powi(2) / sets as f64;
        }
        // E[s_R^2] = sigma^2/R = e_B^2 exactly; 4000 sets: relative error ~ 0.01.
        assert!(
            (mean_ratio2 - 1.0).abs() < 0.04,
            "<ratio^2> = {mean_ratio2}"
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        let one = [Estimate::new(1.0, 0.1)];
        let e = combine(&one).unwrap_err().to_string();
        assert!(e.contains("replicas") && e.contains("got 1"), "{e}");
        let zero = [Estimate::new(1.0, 0.1), Estimate::new(1.0, 0.0)];
        let e = combine(&zero).unwrap_err().to_string();
        assert!(
            e.contains("block error of replica 1") && e.contains("> 0"),
            "{e}"
        );
        let nan = [Estimate::new(f64::NAN, 0.1), Estimate::new(1.0, 0.1)];
        assert!(combine(&nan).is_err());
    }
}
