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

/// Cost of an Enskog DSMC particle-mean-free-time relative to a Boltzmann one (measured
/// in the fig4 quick run: about 2.8e5 particle-mean-free-times per CPU second against
/// about 2.4e6 for the Boltzmann engine).
pub const ENSKOG_COST_FACTOR: f64 = 8.5;

/// Cost estimate from a config: gas particles (+ impurities) x (transient + sampled time),
/// times [`ENSKOG_COST_FACTOR`] when `system.collision_model = "enskog"`.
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
    let enskog = config
        .get("system")
        .and_then(|t| t.get("collision_model"))
        .and_then(|v| v.as_str())
        == Some("enskog");
    let factor = if enskog { ENSKOG_COST_FACTOR } else { 1.0 };
    factor * (n + n0) * (blocks * block_time + transient)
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

/// An engine run as a child process of the `granseg` binary: `granseg <engine> run
/// <dir>/input.toml --out <dir> --force --quiet [--threads N]`, or `granseg <engine> run
/// --resume <dir>` when the directory holds the checkpoint of an interrupted run. The
/// child's stderr goes to `<dir>/engine.log`; the summary is the child's `summary.json`.
/// A separate process per run keeps runs independent (memory, threads, Ctrl-C: the child
/// writes its checkpoint and the next sweep resumes it).
pub struct Subprocess {
    /// `dsmc` or `md`.
    pub engine: &'static str,
    /// The `granseg` executable.
    pub exe: std::path::PathBuf,
    /// Worker threads per run (`None`: the engine's default, all cores).
    pub threads: Option<usize>,
}

impl Engine for Subprocess {
    fn name(&self) -> &str {
        self.engine
    }
    fn run(&self, config: &toml::Table, dir: &Path) -> anyhow::Result<serde_json::Value> {
        use anyhow::Context;
        let mut cfg = config.clone();
        cfg.entry("version").or_insert(toml::Value::Integer(1));
        let input = dir.join("input.toml");
        super::sweep::write_atomic(&input, toml::to_string(&cfg)?.as_bytes())?;
        let log_path = dir.join("engine.log");
        let log = std::fs::File::create(&log_path)
            .with_context(|| format!("creating {}", log_path.display()))?;
        let mut cmd = std::process::Command::new(&self.exe);
        cmd.arg(self.engine).arg("run");
        if dir.join("checkpoint.json").exists() && !dir.join("summary.json").exists() {
            cmd.arg("--resume").arg(dir);
        } else {
            cmd.arg(&input).arg("--out").arg(dir).arg("--force");
        }
        cmd.arg("--quiet");
        if let Some(t) = self.threads {
            cmd.arg("--threads").arg(t.to_string());
        }
        cmd.stdout(std::process::Stdio::null()).stderr(log);
        let status = cmd
            .status()
            .with_context(|| format!("starting {}", self.exe.display()))?;
        if !status.success() {
            let text = std::fs::read_to_string(&log_path).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(4).collect();
            let tail: Vec<&str> = tail.into_iter().rev().collect();
            anyhow::bail!(
                "`granseg {} run` exited with {status}: {} (log: {})",
                self.engine,
                tail.join(" | "),
                log_path.display()
            );
        }
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
    }
}

/// Cost of an MD particle-mean-free-time relative to a DSMC one (measured: at
/// phi = 0.005 the MD events per collision are dominated by cell crossings; the
/// fig5 quick runs did 1.3e5 MD particle-mean-free-times per CPU second against
/// about 2e6 for DSMC).
pub const MD_COST_FACTOR: f64 = 15.0;

/// An engine whose [`Engine::cost`] is `factor` times that of the wrapped one.
pub struct Scaled<E> {
    /// The engine.
    pub inner: E,
    /// Cost factor.
    pub factor: f64,
}

impl<E: Engine> Engine for Scaled<E> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn run(&self, config: &toml::Table, dir: &Path) -> anyhow::Result<serde_json::Value> {
        self.inner.run(config, dir)
    }
    fn cost(&self, config: &toml::Table) -> f64 {
        self.factor * self.inner.cost(config)
    }
}

/// The engines by name for `granseg reproduce` / `granseg sweep`: DSMC and MD as child
/// processes of `exe` (`granseg dsmc run`, `granseg md run`; recipes give each engine's
/// config in its own format, and both summaries keep measurements under
/// `measured.<quantity>.<engine>`), with `threads` threads per run (MD is serial and
/// accepts the flag).
pub fn engines(
    exe: std::path::PathBuf,
    threads: Option<usize>,
) -> std::collections::BTreeMap<String, Box<dyn Engine>> {
    let mut m: std::collections::BTreeMap<String, Box<dyn Engine>> = Default::default();
    m.insert(
        "dsmc".into(),
        Box::new(Subprocess {
            engine: "dsmc",
            exe: exe.clone(),
            threads,
        }),
    );
    m.insert(
        "md".into(),
        Box::new(Scaled {
            inner: Subprocess {
                engine: "md",
                exe,
                threads,
            },
            factor: MD_COST_FACTOR,
        }),
    );
    m
}

/// The engine of a name (`dsmc`, `md`) for cost estimates and plans (runs nothing).
pub fn engine_for(name: &str) -> Option<Box<dyn Engine>> {
    match name {
        "dsmc" => Some(Box::new(Unwired("dsmc"))),
        "md" => Some(Box::new(Scaled {
            inner: Unwired("md"),
            factor: MD_COST_FACTOR,
        })),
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

/// Where the `granseg dsmc run` summary keeps a gas quantity (`measured.<key>.dsmc`).
fn gas_key(quantity: &str) -> &str {
    match quantity {
        "lambda_star" => "thermal_conductivity_lambda_star",
        "a_star" => "shear_rate_a_star",
        q => q,
    }
}

/// Gas quantities (one per run, whatever impurity species the run carries):
/// `lambda_star`, `a_star` and the bulk density and temperature.
pub const GAS_QUANTITIES: &[&str] = &["lambda_star", "a_star", "bulk_density", "bulk_temperature"];

/// Whether `quantity` is measured on the gas ([`GAS_QUANTITIES`]) rather than per
/// impurity species.
pub fn is_gas_quantity(quantity: &str) -> bool {
    GAS_QUANTITIES.contains(&quantity)
}

/// A measurement at `v`: a number, `{value, error}`, or the simulation entry of a
/// `{dsmc|md: {value, error}, theory: ...}` record.
fn find_measurement(v: &serde_json::Value) -> Option<Measurement> {
    as_measurement(v).or_else(|| {
        ["dsmc", "md", "simulation"]
            .iter()
            .find_map(|k| v.get(*k).and_then(as_measurement))
    })
}

/// Read `quantity` from a run summary. Impurity quantities (`species = Some(i)`) come from
/// the i-th entry of `measured.impurities` (or a top-level `impurities`/`species` array),
/// gas quantities from `measured` (`lambda_star` is `thermal_conductivity_lambda_star`,
/// `a_star` is `shear_rate_a_star`) or the top level. A value is a number,
/// `{ "value": v, "error": e }`, or such a record under `dsmc`/`md`.
pub fn measurement(
    summary: &serde_json::Value,
    quantity: &str,
    species: Option<usize>,
) -> Option<Measurement> {
    let measured = summary.get("measured");
    match species {
        Some(i) => {
            let scope = measured
                .and_then(|m| m.get("impurities"))
                .and_then(|a| a.get(i))
                .or_else(|| {
                    ["impurities", "species", "impurity"]
                        .iter()
                        .find_map(|k| summary.get(*k).and_then(|a| a.get(i)))
                })?;
            scope.get(quantity).and_then(find_measurement).or_else(|| {
                scope
                    .get("measured")
                    .and_then(|m| m.get(quantity))
                    .and_then(find_measurement)
            })
        }
        None => {
            let key = gas_key(quantity);
            measured
                .and_then(|m| m.get(key).or_else(|| m.get(quantity)))
                .and_then(find_measurement)
                .or_else(|| summary.get(quantity).and_then(find_measurement))
        }
    }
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
        // The layout of `granseg dsmc run`'s summary.json.
        let s = serde_json::json!({ "measured": {
            "impurities": [{ "Lambda": { "dsmc": { "value": 0.1, "error": 0.02 }, "theory": null },
                             "chi": { "dsmc": { "value": 1.2, "error": 0.01 } } }],
            "thermal_conductivity_lambda_star": { "dsmc": { "value": 0.8, "error": 0.03 }, "theory": 0.9 }
        }});
        assert_eq!(measurement(&s, "Lambda", Some(0)).unwrap().value, 0.1);
        assert_eq!(measurement(&s, "chi", Some(0)).unwrap().error, 0.01);
        assert_eq!(measurement(&s, "lambda_star", None).unwrap().value, 0.8);
    }
}
