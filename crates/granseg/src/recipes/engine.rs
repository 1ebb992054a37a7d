//! The engine-agnostic interface of the sweep runner.
//!
//! An [`Engine`] takes an effective run config (a TOML table in the engine's own format)
//! and a run directory, runs the simulation into it and returns the run's summary (the
//! JSON of `summary.json`). DSMC and MD plug in through [`engine_for`]; tests use
//! [`FnEngine`]. [`Measurement`]s are read from a summary by [`measurement`].

use std::path::Path;

/// Engine names a recipe may use.
pub const ENGINES: &[&str] = &["dsmc", "md"];

/// A simulation engine.
pub trait Engine: Send + Sync {
    /// The engine's name (`dsmc`, `md`), part of the run identity.
    fn name(&self) -> &str;
    /// Run `config` into the (existing, empty or partially filled) directory `dir` and
    /// return the summary. A partially filled `dir` holds an interrupted run: the engine
    /// may resume it.
    fn run(&self, config: &toml::Table, dir: &Path) -> anyhow::Result<serde_json::Value>;
    /// Relative cost of a run (for the ETA); default: particles x sampled time if the
    /// config has them, else 1.
    fn cost(&self, config: &toml::Table) -> f64 {
        default_cost(config)
    }
}

/// Cost estimate from a config: gas particles (+ impurities) x (transient + sampled time).
pub fn default_cost(config: &toml::Table) -> f64 {
    let get = |a: &str, b: &str| -> Option<f64> {
        config.get(a).and_then(|t| t.get(b)).and_then(super::as_f64)
    };
    let n = get("system", "particles").unwrap_or(1.0);
    let n0: f64 = config
        .get("impurity")
        .and_then(|v| v.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|s| s.get("particles").and_then(super::as_f64))
                .sum()
        })
        .unwrap_or(0.0);
    let blocks = get("sampling", "blocks").unwrap_or(20.0);
    let block_time = get("sampling", "block_time").unwrap_or(50.0);
    let transient = get("sampling", "transient_min").unwrap_or(200.0);
    (n + n0) * (blocks * block_time + transient)
}

/// An engine made of a function (tests, custom sweeps).
pub struct FnEngine<F> {
    name: String,
    f: F,
}

impl<F> FnEngine<F>
where
    F: Fn(&toml::Table, &Path) -> anyhow::Result<serde_json::Value> + Send + Sync,
{
    /// Wrap `f` as the engine `name`.
    pub fn new(name: impl Into<String>, f: F) -> Self {
        FnEngine {
            name: name.into(),
            f,
        }
    }
}

impl<F> Engine for FnEngine<F>
where
    F: Fn(&toml::Table, &Path) -> anyhow::Result<serde_json::Value> + Send + Sync,
{
    fn name(&self) -> &str {
        &self.name
    }
    fn run(&self, config: &toml::Table, dir: &Path) -> anyhow::Result<serde_json::Value> {
        (self.f)(config, dir)
    }
}

/// An engine that is not wired into `granseg` yet: every run fails with a clear message.
pub struct Unwired(pub &'static str);

impl Engine for Unwired {
    fn name(&self) -> &str {
        self.0
    }
    fn run(&self, _config: &toml::Table, _dir: &Path) -> anyhow::Result<serde_json::Value> {
        anyhow::bail!(
            "the {} engine is not wired into `granseg reproduce` yet (its run driver is being written)",
            self.0
        )
    }
}

/// The engine of a name (`dsmc`, `md`).
pub fn engine_for(name: &str) -> Option<Box<dyn Engine>> {
    match name {
        "dsmc" => Some(Box::new(Unwired("dsmc"))),
        "md" => Some(Box::new(Unwired("md"))),
        _ => None,
    }
}

/// A measured value with its error bar (one standard deviation).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measurement {
    /// Value.
    pub value: f64,
    /// Error (one standard deviation).
    pub error: f64,
}

fn as_measurement(v: &serde_json::Value) -> Option<Measurement> {
    match v {
        serde_json::Value::Number(n) => Some(Measurement {
            value: n.as_f64()?,
            error: 0.0,
        }),
        serde_json::Value::Object(o) => {
            let value = o
                .get("value")
                .or_else(|| o.get("mean"))
                .and_then(|x| x.as_f64())?;
            let error = o
                .get("error")
                .or_else(|| o.get("err"))
                .or_else(|| o.get("std_error"))
                .and_then(|x| x.as_f64())
                .unwrap_or(f64::NAN);
            Some(Measurement { value, error })
        }
        _ => None,
    }
}

/// Read `quantity` from a run summary: for impurity quantities (`species = Some(i)`) from
/// the i-th entry of `impurities` (or `species`), else from the top level, looking inside
/// `measured` too. A value is a number or `{ "value": v, "error": e }`.
pub fn measurement(
    summary: &serde_json::Value,
    quantity: &str,
    species: Option<usize>,
) -> Option<Measurement> {
    let scope: &serde_json::Value = match species {
        Some(i) => ["impurities", "species", "impurity"]
            .iter()
            .find_map(|k| summary.get(*k).and_then(|a| a.get(i)))?,
        None => summary,
    };
    let direct = scope.get(quantity).and_then(as_measurement);
    direct.or_else(|| {
        scope
            .get("measured")
            .and_then(|m| m.get(quantity))
            .and_then(as_measurement)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measurements_from_summaries() {
        let s = serde_json::json!({
            "lambda_star": {"value": 0.9, "error": 0.01},
            "impurities": [{"chi": {"value": 1.1, "error": 0.02}}, {"measured": {"chi": 0.8}}]
        });
        assert_eq!(measurement(&s, "lambda_star", None).unwrap().value, 0.9);
        assert_eq!(measurement(&s, "chi", Some(0)).unwrap().error, 0.02);
        assert_eq!(measurement(&s, "chi", Some(1)).unwrap().value, 0.8);
        assert!(measurement(&s, "chi", Some(2)).is_none());
    }
}
