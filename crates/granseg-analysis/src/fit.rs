//! Weighted linear least squares: straight lines and low-degree polynomials,
//! with parameter errors, covariance and chi^2.
//!
//! Model `y = sum_k a_k x^k` (`k = 0..=degree`), minimise
//! $$ \chi^2 = \sum_i \left(\frac{y_i - \sum_k a_k x_i^k}{\sigma_i}\right)^2 . $$
//! With known errors `sigma_i` the parameter covariance is the inverse of the
//! normal matrix `(A^T W A)^{-1}`, `W = diag(1/sigma_i^2)` (Press et al.,
//! Numerical Recipes, sec. 15.4). Without errors (`sigma = None`) all weights
//! are equal and the covariance is scaled by the residual variance
//! `chi^2/(N - degree - 1)`, so the errors are estimated from the scatter.
//!
//! The fit is done in the centred and scaled variable `t = (x - x_mean)/x_scale`
//! for conditioning, and the coefficients and covariance are transformed back.

use crate::error::{AnalysisError, Result};
use crate::stats::Estimate;
use serde::{Deserialize, Serialize};

/// A fitted polynomial `y = sum_k a_k x^k`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolyFit {
    /// Coefficients `a_0, a_1, ...` (of powers of `x`).
    pub coefficients: Vec<f64>,
    /// Covariance matrix of the coefficients.
    pub covariance: Vec<Vec<f64>>,
    /// `chi^2` of the fit (with `sigma = None`: the residual sum of squares).
    pub chi2: f64,
    /// Degrees of freedom `N - degree - 1`.
    pub dof: usize,
    /// Whether the fit used the given errors `sigma_i` (otherwise equal weights
    /// and errors from the residual scatter).
    pub weighted: bool,
}

impl PolyFit {
    /// Coefficient `k` with its error `sqrt(C_kk)`.
    pub fn coefficient(&self, k: usize) -> Estimate {
        Estimate::new(self.coefficients[k], self.covariance[k][k].max(0.0).sqrt())
    }

    /// `chi^2/dof` (NaN when `dof = 0`); about 1 for a good weighted fit.
    pub fn reduced_chi2(&self) -> f64 {
        if self.dof == 0 {
            f64::NAN
        } else {
            self.chi2 / self.dof as f64
        }
    }

    /// The fitted polynomial at `x`.
    pub fn eval(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, a| acc * x + a)
    }
}

/// A fitted straight line `y = intercept + slope x`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    /// Intercept `a_0` with error.
    pub intercept: Estimate,
    /// Slope `a_1` with error.
    pub slope: Estimate,
    /// Covariance of intercept and slope.
    pub covariance: f64,
    /// `chi^2` (with `sigma = None`: the residual sum of squares).
    pub chi2: f64,
    /// Degrees of freedom `N - 2`.
    pub dof: usize,
    /// Whether the given errors were used as weights.
    pub weighted: bool,
}

impl LineFit {
    /// Where the line crosses zero, `x0 = -a/b`, with the delta-method error
    /// `var x0 = (var a + x0^2 var b + 2 x0 cov(a, b))/b^2`; `None` for a zero slope.
    pub fn zero(&self) -> Option<Estimate> {
        let (a, b) = (self.intercept, self.slope);
        if b.value == 0.0 || !b.value.is_finite() {
            return None;
        }
        let x0 = -a.value / b.value;
        let var = (a.error * a.error + x0 * x0 * b.error * b.error + 2.0 * x0 * self.covariance)
            / (b.value * b.value);
        Some(Estimate::new(x0, var.max(0.0).sqrt()))
    }

    /// `chi^2/dof` (NaN when `dof = 0`).
    pub fn reduced_chi2(&self) -> f64 {
        if self.dof == 0 {
            f64::NAN
        } else {
            self.chi2 / self.dof as f64
        }
    }
}

/// Weighted least-squares straight line through `(x_i, y_i +- sigma_i)`.
/// See [`fit_polynomial`].
pub fn fit_line(x: &[f64], y: &[f64], sigma: Option<&[f64]>) -> Result<LineFit> {
    let p = fit_polynomial(x, y, sigma, 1)?;
    Ok(LineFit {
        intercept: p.coefficient(0),
        slope: p.coefficient(1),
        covariance: p.covariance[0][1],
        chi2: p.chi2,
        dof: p.dof,
        weighted: p.weighted,
    })
}

/// Weighted least-squares polynomial of degree `degree` through
/// `(x_i, y_i +- sigma_i)`.
///
/// Needs at least `degree + 2` points (one degree of freedom) when `sigma` is
/// `None` (errors from the residuals), `degree + 1` otherwise; all values
/// finite and every `sigma_i > 0`.
pub fn fit_polynomial(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    degree: usize,
) -> Result<PolyFit> {
    let n = x.len();
    let p = degree + 1;
    if y.len() != n {
        return Err(AnalysisError::LengthMismatch {
            what: "y values of the fit".into(),
            got: y.len(),
            expected: n,
        });
    }
    if let Some(s) = sigma {
        if s.len() != n {
            return Err(AnalysisError::LengthMismatch {
                what: "errors of the fit".into(),
                got: s.len(),
                expected: n,
            });
        }
        if let Some((i, &v)) = s
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            return Err(AnalysisError::out_of_range(
                &format!("error sigma[{i}] of the fit"),
                v,
                "finite and > 0",
            ));
        }
    }
    let need = if sigma.is_some() { p } else { p + 1 };
    if n < need {
        return Err(AnalysisError::too_few("points in the fit", n, need));
    }
    for (name, v) in [("x", x), ("y", y)] {
        if let Some((i, &val)) = v.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(AnalysisError::out_of_range(
                &format!("{name}[{i}] of the fit"),
                val,
                "finite",
            ));
        }
    }
    let w = |i: usize| sigma.map_or(1.0, |s| 1.0 / (s[i] * s[i]));
    // Centre and scale x.
    let wsum: f64 = (0..n).map(w).sum();
    let xm = (0..n).map(|i| w(i) * x[i]).sum::<f64>() / wsum;
    let xs = x.iter().map(|v| (v - xm).abs()).fold(0.0, f64::max);
    if xs == 0.0 && degree > 0 {
        return Err(AnalysisError::SingularFit {
            what: "polynomial fit".into(),
            reason: "all x values are equal".into(),
        });
    }
    let xs = if xs == 0.0 { 1.0 } else { xs };
    // Normal equations in t = (x - xm)/xs.
    let mut a = vec![vec![0.0; p]; p];
    let mut b = vec![0.0; p];
    for i in 0..n {
        let t = (x[i] - xm) / xs;
        let mut pw = vec![1.0; p];
        for k in 1..p {
            pw[k] = pw[k - 1] * t;
        }
        for j in 0..p {
            b[j] += w(i) * pw[j] * y[i];
            for k in 0..p {
                a[j][k] += w(i) * pw[j] * pw[k];
            }
        }
    }
    let cov_t = invert(&a).ok_or_else(|| AnalysisError::SingularFit {
        what: "polynomial fit".into(),
        reason: format!("normal matrix of degree {degree} is singular ({n} points)"),
    })?;
    let coef_t: Vec<f64> = (0..p)
        .map(|j| (0..p).map(|k| cov_t[j][k] * b[k]).sum())
        .collect();
    let eval_t = |t: f64| coef_t.iter().rev().fold(0.0, |acc, c| acc * t + c);
    let chi2: f64 = (0..n)
        .map(|i| w(i) * (y[i] - eval_t((x[i] - xm) / xs)).powi(2))
        .sum();
    let dof = n - p;
    let scale = if sigma.is_some() {
        1.0
    } else {
        chi2 / dof as f64
    };
    // Back to powers of x: a_k = sum_j M[k][j] c_j, with
    // ((x - xm)/xs)^j = sum_k C(j,k) (-xm)^(j-k) x^k / xs^j.
    let m: Vec<Vec<f64>> = (0..p)
        .map(|k| {
            (0..p)
                .map(|j| {
                    if k <= j {
                        binomial(j, k) * (-xm).powi((j - k) as i32) / xs.powi(j as i32)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let coefficients: Vec<f64> = (0..p)
        .map(|k| (0..p).map(|j| m[k][j] * coef_t[j]).sum())
        .collect();
    let mut covariance = vec![vec![0.0; p]; p];
    for r in 0..p {
        for c in 0..p {
            let mut s = 0.0;
            for j in 0..p {
                for l in 0..p {
                    s += m[r][j] * cov_t[j][l] * m[c][l];
                }
            }
            covariance[r][c] = s * scale;
        }
    }
    Ok(PolyFit {
        coefficients,
        covariance,
        chi2,
        dof,
        weighted: sigma.is_some(),
    })
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Inverse of a small symmetric positive matrix by Gauss-Jordan elimination
/// with partial pivoting; `None` if singular.
fn invert(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let p = a.len();
    let mut m: Vec<Vec<f64>> = a
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let mut r = row.clone();
            r.extend((0..p).map(|j| if i == j { 1.0 } else { 0.0 }));
            r
        })
        .collect();
    let norm = a.iter().flatten().fold(0.0f64, |acc, v| acc.max(v.abs()));
    for col in 0..p {
        let piv = (col..p).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col].abs() <= 1e-13 * norm {
            return None;
        }
        m.swap(col, piv);
        let d = m[col][col];
        for v in m[col].iter_mut() {
            *v /= d;
        }
        for r in 0..p {
            if r != col {
                let f = m[r][col];
                if f != 0.0 {
                    let pivot_row = m[col].clone();
                    for (a, b) in m[r].iter_mut().zip(&pivot_row) {
                        *a -= f * b;
                    }
                }
            }
        }
    }
    Some(m.into_iter().map(|r| r[p..].to_vec()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use granseg_core::rng::stream;
    use rand_distr::{Distribution, StandardNormal};

    #[test]
    fn exact_line_is_recovered() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 - 0.5 * v).collect();
        let f = fit_line(&x, &y, None).unwrap();
        assert!((f.slope.value + 0.5).abs() < 1e-13);
        assert!((f.intercept.value - 3.0).abs() < 1e-13);
        assert!(f.chi2 < 1e-24 && f.slope.error < 1e-12);
        assert_eq!(f.dof, 3);
    }

    #[test]
    fn weighted_line_errors_match_closed_form() {
        // Closed form (Numerical Recipes 15.2): S = sum w, Sx, Sxx, Delta = S Sxx - Sx^2,
        // var(slope) = S/Delta, var(intercept) = Sxx/Delta.
        let x = [0.0, 1.0, 2.0, 5.0];
        let s = [0.1, 0.2, 0.1, 0.4];
        let y = [1.0, 1.9, 3.2, 5.8];
        let f = fit_line(&x, &y, Some(&s)).unwrap();
        let w: Vec<f64> = s.iter().map(|v| 1.0 / (v * v)).collect();
        let sw: f64 = w.iter().sum();
        let sx: f64 = w.iter().zip(&x).map(|(a, b)| a * b).sum();
        let sxx: f64 = w.iter().zip(&x).map(|(a, b)| a * b * b).sum();
        let sy: f64 = w.iter().zip(&y).map(|(a, b)| a * b).sum();
        let sxy: f64 = (0..4).map(|i| w[i] * x[i] * y[i]).sum();
        let delta = sw * sxx - sx * sx;
        let slope = (sw * sxy - sx * sy) / delta;
        let icpt = (sxx * sy - sx * sxy) / delta;
        assert!((f.slope.value - slope).abs() < 1e-12);
        assert!((f.intercept.value - icpt).abs() < 1e-12);
        assert!((f.slope.error - (sw / delta).sqrt()).abs() < 1e-12);
        assert!((f.intercept.error - (sxx / delta).sqrt()).abs() < 1e-12);
        assert!((f.covariance + sx / delta).abs() < 1e-12);
    }

    #[test]
    fn slope_errors_are_right_for_known_noise() {
        // Many independent noisy lines: the scatter of the fitted slope must
        // equal the quoted error, and chi^2/dof average to 1.
        let x: Vec<f64> = (0..20).map(|i| i as f64 * 0.5).collect();
        let sig: Vec<f64> = (0..20).map(|i| 0.05 + 0.01 * i as f64).collect();
        let mut rng = stream(3, 0, 0, 0);
        let (mut slopes, mut chi2) = (Vec::new(), 0.0);
        let mut quoted = 0.0;
        for _ in 0..2000 {
            let y: Vec<f64> = (0..20)
                .map(|i| {
                    let g: f64 = StandardNormal.sample(&mut rng);
                    1.0 + 0.3 * x[i] + sig[i] * g
                })
                .collect();
            let f = fit_line(&x, &y, Some(&sig)).unwrap();
            slopes.push(f.slope.value);
            chi2 += f.reduced_chi2();
            quoted = f.slope.error;
        }
        let e = crate::stats::block_mean(&slopes).unwrap();
        let spread = e.error * (slopes.len() as f64).sqrt();
        assert!((spread / quoted - 1.0).abs() < 0.05, "{spread} vs {quoted}");
        assert!((e.value - 0.3).abs() < 4.0 * e.error);
        assert!((chi2 / 2000.0 - 1.0).abs() < 0.03);
    }

    #[test]
    fn quadratic_is_recovered_far_from_origin() {
        let x: Vec<f64> = (0..10).map(|i| 100.0 + i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 - 0.1 * v + 0.003 * v * v).collect();
        let f = fit_polynomial(&x, &y, None, 2).unwrap();
        assert!(
            (f.coefficients[2] - 0.003).abs() < 1e-10,
            "{:?}",
            f.coefficients
        );
        assert!((f.eval(104.5) - (2.0 - 10.45 + 0.003 * 104.5 * 104.5)).abs() < 1e-9);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(fit_line(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], None).is_err());
        assert!(fit_line(&[1.0, 2.0], &[1.0, 2.0], None).is_err());
        assert!(fit_line(&[1.0, 2.0, 3.0], &[1.0, 2.0], None).is_err());
        assert!(fit_line(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0], Some(&[1.0, 0.0, 1.0])).is_err());
        assert!(fit_line(&[1.0, 2.0, f64::NAN], &[1.0, 2.0, 3.0], None).is_err());
    }
}
