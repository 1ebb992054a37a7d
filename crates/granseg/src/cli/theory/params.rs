//! Parameter flags of `granseg theory` and the grids of parameter points they span.

use crate::cli::format::{
    Domain, ParamError, Value, cartesian, check_product_size, parse_dims, parse_list,
};
use granseg_core::Mechanics;

/// Flags of the monocomponent gas: dimension and restitution.
#[derive(clap::Args, Debug, Clone)]
pub struct GasFlags {
    /// Spatial dimension: 2 (disks) or 3 (spheres); a list `2,3` is allowed.
    #[arg(long = "dim", short = 'd', value_name = "D", default_value = "3")]
    pub dim: String,
    /// Gas-gas coefficient of normal restitution alpha in (0, 1]: a value, a list
    /// `0.5,0.7`, a range `a:b:n` or `a:b:log:n`.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "0.9",
        allow_hyphen_values = true
    )]
    pub alpha: String,
}

/// Flags of the impurity (tracer) on top of the gas flags.
#[derive(clap::Args, Debug, Clone)]
pub struct ImpurityFlags {
    /// The gas.
    #[command(flatten)]
    pub gas: GasFlags,
    /// Impurity-gas restitution alpha0 in (0, 1] [default: equal to alpha at each point].
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub alpha0: Option<String>,
    /// Mass ratio mu = m0/m > 0 (list or range, e.g. `0.125:8:log:7`).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "1",
        allow_hyphen_values = true
    )]
    pub mu: String,
    /// Diameter ratio omega = sigma0/sigma > 0 (list or range).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "1",
        allow_hyphen_values = true
    )]
    pub omega: String,
}

/// A gas parameter point.
#[derive(Debug, Clone, Copy)]
pub struct GasPoint {
    /// Dimension.
    pub d: granseg_core::Dimension,
    /// Gas restitution.
    pub alpha: f64,
}

impl GasPoint {
    /// Input columns: `d`, `alpha`.
    pub fn columns() -> Vec<String> {
        vec!["d".into(), "alpha".into()]
    }

    /// Input values in the order of [`GasPoint::columns`].
    pub fn values(&self) -> Vec<Value> {
        vec![self.d.get().into(), self.alpha.into()]
    }
}

impl GasFlags {
    /// All gas points (product of the `--dim` and `--alpha` lists).
    pub fn points(&self) -> Result<Vec<GasPoint>, ParamError> {
        let dims = parse_dims(&self.dim)?;
        let alphas = parse_list("alpha", &self.alpha, Domain::Restitution)?;
        check_product_size(&[dims.len(), alphas.len()])?;
        let mut out = Vec::new();
        for &d in &dims {
            let d = granseg_core::Dimension::new(d).map_err(|e| ParamError(e.to_string()))?;
            for &alpha in &alphas {
                out.push(GasPoint { d, alpha });
            }
        }
        Ok(out)
    }
}

/// Input columns of an impurity point: `d, alpha, alpha0, mu, omega`.
pub fn mechanics_columns() -> Vec<String> {
    ["d", "alpha", "alpha0", "mu", "omega"]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// Input values of an impurity point in the order of [`mechanics_columns`].
pub fn mechanics_values(m: &Mechanics) -> Vec<Value> {
    vec![
        m.d.get().into(),
        m.alpha.into(),
        m.impurity.alpha0.into(),
        m.impurity.mu.into(),
        m.impurity.omega.into(),
    ]
}

impl ImpurityFlags {
    /// All parameter points: the Cartesian product of the `d`, `alpha`, `alpha0`,
    /// `omega` and `mu` lists (`mu` varies fastest). Without `--alpha0`,
    /// `alpha0 = alpha` at each point.
    pub fn points(&self) -> Result<Vec<Mechanics>, ParamError> {
        self.points_with_mu(Some(&self.mu))
    }

    /// Like [`ImpurityFlags::points`] but with `mu` left at 1 when `mu` is `None`
    /// (for quantities that solve for `mu`).
    pub fn points_with_mu(&self, mu: Option<&str>) -> Result<Vec<Mechanics>, ParamError> {
        let dims: Vec<f64> = parse_dims(&self.gas.dim)?
            .into_iter()
            .map(f64::from)
            .collect();
        let alphas = parse_list("alpha", &self.gas.alpha, Domain::Restitution)?;
        let alpha0s = match &self.alpha0 {
            Some(s) => parse_list("alpha0", s, Domain::Restitution)?,
            None => vec![f64::NAN],
        };
        let omegas = parse_list("omega", &self.omega, Domain::Positive)?;
        let mus = match mu {
            Some(s) => parse_list("mu", s, Domain::Positive)?,
            None => vec![1.0],
        };
        check_product_size(&[
            dims.len(),
            alphas.len(),
            alpha0s.len(),
            omegas.len(),
            mus.len(),
        ])?;
        cartesian(&[dims, alphas, alpha0s, omegas, mus])
            .into_iter()
            .map(|p| {
                let alpha0 = if p[2].is_nan() { p[1] } else { p[2] };
                Mechanics::new(p[0] as u32, p[1], alpha0, p[4], p[3])
                    .map_err(|e| ParamError(e.to_string()))
            })
            .collect()
    }
}

/// Parse an optional `--chi` list (temperature ratios, finite and > 0).
pub fn chi_list(spec: &Option<String>) -> Result<Option<Vec<f64>>, ParamError> {
    spec.as_ref()
        .map(|s| parse_list("chi", s, Domain::Positive))
        .transpose()
}

/// Parse a `--phi` list: `0` (dilute) or a volume fraction in the Enskog range of every
/// dimension of `dims` (errors name `phi`, the value and the range).
pub fn phi_list(spec: &str, dims: &[granseg_core::Dimension]) -> Result<Vec<f64>, ParamError> {
    let phis = parse_list("phi", spec, Domain::NonNegative)?;
    for &phi in &phis {
        if phi > 0.0 {
            for &d in dims {
                granseg_theory::gas::contact::check_volume_fraction(d, phi)
                    .map_err(|e| ParamError(e.to_string()))?;
            }
        }
    }
    Ok(phis)
}

/// The distinct dimensions of a list of points.
pub fn dims_of(points: &[Mechanics]) -> Vec<granseg_core::Dimension> {
    let mut out: Vec<granseg_core::Dimension> = Vec::new();
    for m in points {
        if !out.contains(&m.d) {
            out.push(m.d);
        }
    }
    out
}
