//! Small numerical tools: Brent's bracketing root finder, bracket scanning,
//! Gauss-Legendre quadrature and the gamma function.

use crate::error::{CoreError, Result};

/// Gamma function `Gamma(x)` (from `libm::tgamma`).
pub fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

/// Brent's method (Brent 1973, ch. 4) for a root of `f` in `[a, b]`, where
/// `f(a)` and `f(b)` must have opposite signs (or one be zero).
///
/// Converges to `|b - a| < 2 eps |b| + tol`. Returns an error naming `what`
/// if the interval does not bracket a root, if `f` returns a non-finite value,
/// or if 200 iterations do not suffice. Never returns an unchecked value.
pub fn brent(what: &str, mut f: impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> Result<f64> {
    let fail = |reason: String| CoreError::RootNotFound {
        what: what.to_string(),
        reason,
    };
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !fa.is_finite() || !fb.is_finite() {
        return Err(fail(format!(
            "non-finite function value at the bracket [{a}, {b}]"
        )));
    }
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(fail(format!(
            "no sign change on [{a}, {b}] (f = {fa:e}, {fb:e})"
        )));
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol1 = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol;
        let xm = 0.5 * (c - b);
        if xm.abs() <= tol1 || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * xm * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * xm * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            let min1 = 3.0 * xm * q - (tol1 * q).abs();
            let min2 = (e * q).abs();
            if 2.0 * p < min1.min(min2) {
                e = d;
                d = p / q;
            } else {
                d = xm;
                e = d;
            }
        } else {
            d = xm;
            e = d;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol1 { d } else { tol1.copysign(xm) };
        fb = f(b);
        if !fb.is_finite() {
            return Err(fail(format!("non-finite function value at {b}")));
        }
    }
    Err(fail("no convergence in 200 iterations".to_string()))
}

/// Scan `[a, b]` on `n` equal (or, with `log = true`, geometric) sub-intervals
/// and return every sub-interval on which `f` changes sign.
pub fn sign_changes(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    n: usize,
    log: bool,
) -> Vec<(f64, f64)> {
    let x = |i: usize| {
        let t = i as f64 / n as f64;
        if log {
            a * (b / a).powf(t)
        } else {
            a + (b - a) * t
        }
    };
    let mut out = Vec::new();
    let mut x0 = x(0);
    let mut f0 = f(x0);
    for i in 1..=n {
        let x1 = x(i);
        let f1 = f(x1);
        // An exact zero at a node is reported once: by the interval that starts at it
        // (or, at the last node, by the interval that ends at it).
        let change = if f0 == 0.0 {
            true
        } else if f1 == 0.0 {
            i == n
        } else {
            f0.signum() != f1.signum()
        };
        if f0.is_finite() && f1.is_finite() && change {
            out.push((x0, x1));
        }
        x0 = x1;
        f0 = f1;
    }
    out
}

/// Nodes and weights of the `n`-point Gauss-Legendre rule on `[-1, 1]`
/// (Newton iteration on the Legendre recurrence; exact for polynomials of
/// degree `2n - 1`).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, 0.0);
            for j in 0..n {
                let p2 = p1;
                p1 = p0;
                p0 = ((2 * j + 1) as f64 * z * p1 - j as f64 * p2) / (j + 1) as f64;
            }
            dp = n as f64 * (z * p0 - p1) / (z * z - 1.0);
            let dz = p0 / dp;
            z -= dz;
            if dz.abs() < 1e-15 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        w[n - 1 - i] = w[i];
    }
    (x, w)
}

/// Integrate `f` over `[a, b]` with the `n`-point Gauss-Legendre rule.
pub fn integrate(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let (x, w) = gauss_legendre(n);
    let (h, m) = (0.5 * (b - a), 0.5 * (b + a));
    x.iter()
        .zip(&w)
        .map(|(xi, wi)| wi * f(m + h * xi))
        .sum::<f64>()
        * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_cubic_root_and_reports_bad_bracket() {
        let r = brent("x^3-2", |x| x * x * x - 2.0, 0.0, 3.0, 1e-14).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-12);
        let e = brent("x^2+1", |x| x * x + 1.0, -1.0, 1.0, 1e-12).unwrap_err();
        assert!(e.to_string().contains("x^2+1"));
    }

    #[test]
    fn sign_changes_report_a_root_on_a_node_once() {
        // root exactly on the node x = 1 of the geometric grid 1/4, 1/2, 1, 2, 4
        let b = sign_changes(|x| x - 1.0, 0.25, 4.0, 4, true);
        assert_eq!(b.len(), 1, "{b:?}");
        assert_eq!(b[0].0, 1.0);
        // root on the last node
        let b = sign_changes(|x| x - 4.0, 0.25, 4.0, 4, true);
        assert_eq!(b.len(), 1, "{b:?}");
        // two ordinary sign changes
        let b = sign_changes(|x| (x - 0.3) * (x - 3.0), 0.25, 4.0, 4, true);
        assert_eq!(b.len(), 2, "{b:?}");
    }

    #[test]
    fn gauss_legendre_exact_for_polynomials() {
        let v = integrate(|x| x.powi(9) + 3.0 * x.powi(4), -1.0, 2.0, 6);
        let exact = (2f64.powi(10) - 1.0) / 10.0 + 3.0 * (2f64.powi(5) + 1.0) / 5.0;
        assert!((v - exact).abs() < 1e-11, "{v} {exact}");
    }
}
