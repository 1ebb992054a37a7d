//! Figure recipes (`recipes/*.toml`) and the sweep runner with its run cache.
//!
//! A [`Recipe`] is data: the axes of one figure, its theory curves ([`TheoryCurve`]: a
//! quantity evaluated along one parameter with the others fixed) and its simulation
//! series ([`SimulationSeries`]: an engine, a base config in that engine's own format, a
//! grid of separate runs, the impurity species inside each run, the measured quantity and
//! the run sizes per budget). [`expand`] turns a series into effective run configs;
//! [`sweep`] runs them in parallel with a cache keyed by a stable hash of the effective
//! config ([`hash`]); [`theory`] evaluates the theory curves.
//!
//! Format (version 1; every table rejects unknown keys):
//!
//! ```toml
//! version = 1
//! name = "fig2a"
//! title = "..."
//! [x]                       # axes: quantity name, label (Unicode), scale, range, ticks
//! quantity = "mu"
//! label = "μ = m₀/m"
//! scale = "log"
//! range = [0.125, 8.0]
//! [y]
//! quantity = "chi"
//! label = "χ = T₀/T"
//! [[theory]]
//! label = "χ_II (Grad)"
//! quantity = "chi_II"       # see theory::QUANTITIES
//! params = { d = 3, alpha = 0.9, alpha0 = 0.9, omega = 1.0 }
//! vary = { param = "mu", from = 0.125, to = 8.0, points = 61, spacing = "log" }
//! [[simulation]]
//! label = "DSMC"
//! engine = "dsmc"
//! measure = "chi"           # per impurity species (or a gas quantity: lambda_star)
//! x = "mu"                  # the theory parameter on the x axis
//! params = { d = 3, alpha = 0.9, case = "II" }   # theory parameters of every point
//! compare = ["chi_II", "chi_I"]                  # theory values in the report table
//! base = { system = { d = 3, alpha = 0.9 }, drive = { kind = "case_ii" } }
//! species = { template = { omega = 1.0, alpha0 = 0.9 }, vary = { mu = [0.5, 2.0] } }
//! [[simulation.grid]]       # optional: separate runs, cartesian product
//! key = "system.alpha"      # dotted path into the engine config
//! params = ["alpha"]        # theory parameters that take the same value
//! values = [0.7, 0.9]
//! [simulation.budget.quick] # dotted keys into the config (`species.*`: every species)
//! "system.particles" = 20000
//! [[simulation.table]]      # optional: a companion quantity of the same runs, listed in
//! label = "DSMC, T"         # the report's table only
//! measure = "bulk_temperature"
//! ```

pub mod driver;
pub mod engine;
pub mod hash;
pub mod plan;
pub mod sweep;
pub mod theory;

use crate::figures::{Dash, LegendPosition, Marker, Scale};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Errors of recipes and sweeps (all caused by the input: exit code 2 in the CLI).
#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    /// The TOML could not be parsed or has unknown keys.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A value is outside its valid range.
    #[error("{file}: `{key}` = {value}: {expected}")]
    Invalid {
        /// The file.
        file: String,
        /// The key.
        key: String,
        /// The value given.
        value: String,
        /// What is allowed.
        expected: String,
    },
    /// A file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The cause.
        message: String,
    },
}

/// Run-size budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Budget {
    /// Small runs: every recipe in minutes (the README's main command).
    Quick,
    /// Paper-quality error bars.
    Paper,
}

impl Budget {
    /// `quick` or `paper`.
    pub fn name(self) -> &'static str {
        match self {
            Budget::Quick => "quick",
            Budget::Paper => "paper",
        }
    }
}

/// One axis of the recipe's figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// Name of the quantity (a theory parameter or measured quantity), used as CSV column.
    pub quantity: String,
    /// Axis label (Unicode).
    pub label: String,
    /// `linear` (default) or `log`.
    #[serde(default)]
    pub scale: Scale,
    /// Range `[lo, hi]`; automatic if omitted.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// Tick positions; automatic if omitted.
    #[serde(default)]
    pub ticks: Option<Vec<f64>>,
}

/// Spacing of the sample points of a theory curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Equal steps.
    #[default]
    Linear,
    /// Equal ratios (needs `from, to > 0`).
    Log,
}

/// The parameter varied along a theory curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Theory parameter name (`mu`, `omega`, `alpha`, `alpha0`, `phi`).
    pub param: String,
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of points (at least 2).
    pub points: usize,
    /// `linear` (default) or `log`.
    #[serde(default)]
    pub spacing: Spacing,
    /// Other parameters that take the same value (e.g. `alpha0` along `alpha`).
    #[serde(default)]
    pub also: Vec<String>,
}

impl Vary {
    /// The sample points.
    pub fn values(&self) -> Vec<f64> {
        let n = self.points.max(2);
        (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                match self.spacing {
                    Spacing::Linear => self.from + t * (self.to - self.from),
                    Spacing::Log => self.from * (self.to / self.from).powf(t),
                }
            })
            .collect()
    }
}

/// A theory curve of the figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TheoryCurve {
    /// Legend entry.
    pub label: String,
    /// The quantity ([`theory::QUANTITIES`]).
    pub quantity: String,
    /// Fixed parameters (`d`, `alpha`, `alpha0`, `mu`, `omega`, `phi`, `case`).
    #[serde(default)]
    pub params: BTreeMap<String, toml::Value>,
    /// The parameter along the x axis.
    pub vary: Vary,
    /// Dash pattern.
    #[serde(default)]
    pub dash: Dash,
    /// Colour name or `#rrggbb`.
    #[serde(default = "default_color")]
    pub color: String,
    /// For a curve `y(x)` whose x axis is a *result* (e.g. the marginal curve mu(omega)
    /// drawn with omega on x): swap the roles; default false.
    #[serde(default)]
    pub swap_xy: bool,
}

fn default_color() -> String {
    "black".into()
}

/// One axis of the run grid: a config key and its values (one run per value).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxis {
    /// Dotted path into the engine config, e.g. `system.alpha`.
    pub key: String,
    /// Theory parameters that take the same value (e.g. `["alpha"]`).
    #[serde(default)]
    pub params: Vec<String>,
    /// The values.
    pub values: Vec<toml::Value>,
}

/// The impurity species of each run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    /// Fields common to every species (`omega`, `alpha0`, `particles`, ...).
    #[serde(default)]
    pub template: toml::Table,
    /// Species fields varied (cartesian product, keys are also theory parameters:
    /// `mu`, `omega`, `alpha0`).
    #[serde(default)]
    pub vary: BTreeMap<String, Vec<f64>>,
    /// Explicit list of species (tables of fields), appended after the product.
    #[serde(default)]
    pub list: Vec<toml::Table>,
}

/// How a series is turned into figure points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlotKind {
    /// One point per (run, species): x parameter, measured value with error.
    #[default]
    Points,
    /// The bulk profile of one species: `ln T` against `ln(n0/n)` per cell, plus the fit.
    Profile,
    /// Per value of `x`, the value of `along` where the measured quantity changes sign
    /// (linear interpolation between bracketing points; the error from the error bars).
    ZeroCrossing,
}

/// A companion quantity measured on a series' runs and listed in the report's table only
/// (nothing drawn, no CSV rows), after the figure's own rows: e.g. the impurity chi of the
/// Fig. 5 runs, whose figure shows lambda*.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompanionTable {
    /// Series label in the table.
    pub label: String,
    /// Measured quantity (per impurity species, or a gas quantity).
    pub measure: String,
    /// Theory quantities listed beside each value.
    #[serde(default)]
    pub compare: Vec<String>,
}

/// A simulation series of the figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSeries {
    /// Legend entry.
    pub label: String,
    /// `dsmc` or `md`.
    pub engine: String,
    /// Measured quantity (`chi`, `Lambda`, `lambda_star`, ...).
    pub measure: String,
    /// Theory parameter on the x axis (a species field or a grid parameter).
    pub x: String,
    /// For `zero_crossing`: the parameter along which the sign change is sought.
    #[serde(default)]
    pub along: Option<String>,
    /// Points, profile, zero crossing.
    #[serde(default)]
    pub plot: PlotKind,
    /// Theory parameters common to every point (`d`, `alpha`, `case`, `phi`, ...).
    #[serde(default)]
    pub params: BTreeMap<String, toml::Value>,
    /// Theory quantities listed beside each measured value in the report.
    #[serde(default)]
    pub compare: Vec<String>,
    /// Base config, in the engine's own format.
    #[serde(default)]
    pub base: toml::Table,
    /// Separate runs (cartesian product of the axes).
    #[serde(default)]
    pub grid: Vec<GridAxis>,
    /// Impurity species inside every run.
    #[serde(default)]
    pub species: Option<SpeciesSpec>,
    /// Per budget (`quick`, `paper`): dotted-key overrides of the config.
    #[serde(default)]
    pub budget: BTreeMap<String, toml::Table>,
    /// Companion quantities of the same runs, in the report's table only.
    #[serde(default)]
    pub table: Vec<CompanionTable>,
    /// Symbol.
    #[serde(default)]
    pub marker: Marker,
    /// Colour.
    #[serde(default = "default_color")]
    pub color: String,
    /// For `profile` plots: one colour per impurity species, in order (cycled); empty (the
    /// default): every species in `color`.
    #[serde(default)]
    pub colors: Vec<String>,
}

/// A figure recipe; see the module doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// Format version, 1.
    pub version: u32,
    /// Short name (file stem of the outputs).
    pub name: String,
    /// Title of the figure.
    pub title: String,
    /// What the figure should show (from the paper), for the report.
    #[serde(default)]
    pub caption: String,
    /// Horizontal axis.
    pub x: AxisSpec,
    /// Vertical axis.
    pub y: AxisSpec,
    /// Legend placement.
    #[serde(default)]
    pub legend: LegendPosition,
    /// Theory curves.
    #[serde(default)]
    pub theory: Vec<TheoryCurve>,
    /// Simulation series.
    #[serde(default)]
    pub simulation: Vec<SimulationSeries>,
}

impl Recipe {
    /// Parse and validate a recipe; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Recipe, RecipeError> {
        let r: Recipe = toml::from_str(text).map_err(|e| RecipeError::Parse {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        r.validate(file)?;
        Ok(r)
    }

    /// Read and validate a recipe file.
    pub fn load(path: &Path) -> Result<Recipe, RecipeError> {
        let text = std::fs::read_to_string(path).map_err(|e| RecipeError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Recipe::parse(&text, &path.display().to_string())
    }

    /// Check ranges: version, curve points, log ranges, engines, budgets.
    pub fn validate(&self, file: &str) -> Result<(), RecipeError> {
        let bad = |key: String, value: String, expected: &str| RecipeError::Invalid {
            file: file.to_string(),
            key,
            value,
            expected: expected.to_string(),
        };
        if self.version != 1 {
            return Err(bad("version".into(), self.version.to_string(), "must be 1"));
        }
        for (i, c) in self.theory.iter().enumerate() {
            let k = |f: &str| format!("theory[{i}].{f}");
            if c.vary.points < 2 || c.vary.points > 100_000 {
                return Err(bad(
                    k("vary.points"),
                    c.vary.points.to_string(),
                    "between 2 and 100000",
                ));
            }
            if !(c.vary.from.is_finite() && c.vary.to.is_finite()) {
                return Err(bad(
                    k("vary.from/to"),
                    format!("{}, {}", c.vary.from, c.vary.to),
                    "finite numbers",
                ));
            }
            if c.vary.spacing == Spacing::Log && (c.vary.from <= 0.0 || c.vary.to <= 0.0) {
                return Err(bad(
                    k("vary"),
                    format!("from = {}, to = {}", c.vary.from, c.vary.to),
                    "log spacing needs from > 0 and to > 0",
                ));
            }
            if !theory::QUANTITIES.iter().any(|(q, _)| *q == c.quantity) {
                return Err(bad(
                    k("quantity"),
                    c.quantity.clone(),
                    &format!("one of {}", theory::quantity_names()),
                ));
            }
            if crate::figures::Rgb::parse(&c.color).is_none() {
                return Err(bad(k("color"), c.color.clone(), COLOR_HELP));
            }
        }
        for (i, s) in self.simulation.iter().enumerate() {
            let k = |f: &str| format!("simulation[{i}].{f}");
            if !engine::ENGINES.contains(&s.engine.as_str()) {
                return Err(bad(
                    k("engine"),
                    s.engine.clone(),
                    &format!("one of {}", engine::ENGINES.join(", ")),
                ));
            }
            for b in s.budget.keys() {
                if b != "quick" && b != "paper" {
                    return Err(bad(k("budget"), b.clone(), "quick or paper"));
                }
            }
            for (j, g) in s.grid.iter().enumerate() {
                if g.values.is_empty() {
                    return Err(bad(
                        k(&format!("grid[{j}].values")),
                        "[]".into(),
                        "at least one value",
                    ));
                }
            }
            if s.plot == PlotKind::ZeroCrossing && s.along.is_none() {
                return Err(bad(
                    k("along"),
                    "(missing)".into(),
                    "zero_crossing needs `along`, the parameter scanned for the sign change",
                ));
            }
            let companions = s.table.iter().flat_map(|t| t.compare.iter());
            for c in s.compare.iter().chain(companions) {
                if !theory::QUANTITIES.iter().any(|(q, _)| q == c) {
                    return Err(bad(
                        k("compare"),
                        c.clone(),
                        &format!("one of {}", theory::quantity_names()),
                    ));
                }
            }
            if crate::figures::Rgb::parse(&s.color).is_none() {
                return Err(bad(k("color"), s.color.clone(), COLOR_HELP));
            }
            for c in &s.colors {
                if crate::figures::Rgb::parse(c).is_none() {
                    return Err(bad(k("colors"), c.clone(), COLOR_HELP));
                }
            }
        }
        for (name, a) in [("x", &self.x), ("y", &self.y)] {
            if let Some([lo, hi]) = a.range
                && !(lo < hi && (a.scale == Scale::Linear || lo > 0.0))
            {
                return Err(bad(
                    format!("{name}.range"),
                    format!("[{lo}, {hi}]"),
                    "lo < hi (and lo > 0 on a log axis)",
                ));
            }
        }
        Ok(())
    }
}

const COLOR_HELP: &str =
    "black, red, blue, green, orange, purple, grey, cyan, magenta, brown or #rrggbb";

/// One run of a series: its effective config, the theory parameters of each of its
/// points (one per species, or one for a run without species).
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Engine name.
    pub engine: String,
    /// Effective config (base + grid point + species + budget).
    pub config: toml::Table,
    /// Theory parameters of the run's grid point (without species fields).
    pub params: BTreeMap<String, toml::Value>,
    /// Per species (in config order): the species fields that are theory parameters.
    pub species: Vec<BTreeMap<String, toml::Value>>,
    /// Stable identity, [`hash::run_id`].
    pub id: String,
}

/// Set `value` at the dotted path `key` of `t`, creating tables as needed.
pub fn set_dotted(t: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().ok_or("empty key")?;
    let mut cur = t;
    for p in parts {
        let e = cur
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        cur = match e {
            toml::Value::Table(tt) => tt,
            _ => return Err(format!("`{p}` in `{key}` is not a table")),
        };
    }
    cur.insert(last.to_string(), value);
    Ok(())
}

/// Expand a series into its runs for a budget (a budget missing from the recipe means
/// no overrides).
pub fn expand(series: &SimulationSeries, budget: Budget) -> Result<Vec<RunSpec>, String> {
    // Cartesian product of the grid axes.
    let mut points: Vec<Vec<(usize, toml::Value)>> = vec![Vec::new()];
    for (ai, axis) in series.grid.iter().enumerate() {
        let mut next = Vec::new();
        for p in &points {
            for v in &axis.values {
                let mut q = p.clone();
                q.push((ai, v.clone()));
                next.push(q);
            }
        }
        points = next;
    }
    let overrides = series
        .budget
        .get(budget.name())
        .cloned()
        .unwrap_or_default();
    let mut runs = Vec::new();
    for p in points {
        let mut cfg = series.base.clone();
        let mut params = series.params.clone();
        for (ai, v) in &p {
            let axis = &series.grid[*ai];
            set_dotted(&mut cfg, &axis.key, v.clone())?;
            for name in &axis.params {
                params.insert(name.clone(), v.clone());
            }
        }
        // Species.
        let mut species_params = Vec::new();
        if let Some(sp) = &series.species {
            let mut template = sp.template.clone();
            for (k, v) in &overrides {
                if let Some(rest) = k.strip_prefix("species.") {
                    set_dotted(&mut template, rest, v.clone())?;
                }
            }
            let mut combos: Vec<Vec<(String, f64)>> = vec![Vec::new()];
            for (k, vals) in &sp.vary {
                let mut next = Vec::new();
                for c in &combos {
                    for &v in vals {
                        let mut c2 = c.clone();
                        c2.push((k.clone(), v));
                        next.push(c2);
                    }
                }
                combos = next;
            }
            if sp.vary.is_empty() {
                combos.clear();
            }
            let mut list = Vec::new();
            for c in combos {
                let mut s = template.clone();
                for (k, v) in c {
                    s.insert(k, toml::Value::Float(v));
                }
                list.push(s);
            }
            for extra in &sp.list {
                let mut s = template.clone();
                for (k, v) in extra {
                    s.insert(k.clone(), v.clone());
                }
                list.push(s);
            }
            for s in &list {
                let mut sp_params = BTreeMap::new();
                for k in ["mu", "omega", "alpha0"] {
                    if let Some(v) = s.get(k) {
                        sp_params.insert(k.to_string(), v.clone());
                    }
                }
                species_params.push(sp_params);
            }
            cfg.insert(
                "impurity".into(),
                toml::Value::Array(list.into_iter().map(toml::Value::Table).collect()),
            );
        }
        for (k, v) in &overrides {
            if !k.starts_with("species.") {
                set_dotted(&mut cfg, k, v.clone())?;
            }
        }
        let id = hash::run_id(&series.engine, &cfg);
        runs.push(RunSpec {
            engine: series.engine.clone(),
            config: cfg,
            params,
            species: species_params,
            id,
        });
    }
    Ok(runs)
}

/// The numeric value of a theory parameter given in TOML (integer or float).
pub fn as_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The recipes of `dir` (every `*.toml`), sorted by name.
pub fn load_dir(dir: &Path) -> Result<Vec<Recipe>, RecipeError> {
    let rd = std::fs::read_dir(dir).map_err(|e| RecipeError::Io {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut paths: Vec<_> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths.iter().map(|p| Recipe::load(p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: &str = r#"
version = 1
name = "t"
title = "t"
[x]
quantity = "mu"
label = "μ"
scale = "log"
[y]
quantity = "chi"
label = "χ"
[[simulation]]
label = "DSMC"
engine = "dsmc"
measure = "chi"
x = "mu"
params = { d = 3, alpha = 0.9 }
base = { system = { d = 3, alpha = 0.9, particles = 100 } }
species = { template = { omega = 1.0, alpha0 = 0.9, particles = 10 }, vary = { mu = [0.5, 2.0] } }
[[simulation.grid]]
key = "system.temperature_ratio"
values = [2.0, 3.0]
[simulation.budget.quick]
"system.particles" = 1000
"species.particles" = 50
"#;

    #[test]
    fn expand_grid_species_and_budget() {
        let r = Recipe::parse(R, "t.toml").unwrap();
        let runs = expand(&r.simulation[0], Budget::Quick).unwrap();
        assert_eq!(runs.len(), 2);
        let c = &runs[0].config;
        assert_eq!(c["system"]["particles"].as_integer(), Some(1000));
        assert_eq!(c["system"]["temperature_ratio"].as_float(), Some(2.0));
        let imp = c["impurity"].as_array().unwrap();
        assert_eq!(imp.len(), 2);
        assert_eq!(imp[1]["mu"].as_float(), Some(2.0));
        assert_eq!(imp[1]["particles"].as_integer(), Some(50));
        assert_eq!(runs[0].species[1]["mu"].as_float(), Some(2.0));
        assert_ne!(runs[0].id, runs[1].id);
        let paper = expand(&r.simulation[0], Budget::Paper).unwrap();
        assert_eq!(
            paper[0].config["system"]["particles"].as_integer(),
            Some(100)
        );
        assert_ne!(paper[0].id, runs[0].id);
    }

    #[test]
    fn bad_recipes_name_the_key() {
        let e = Recipe::parse(
            &R.replace("engine = \"dsmc\"", "engine = \"lammps\""),
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("simulation[0].engine") && e.contains("lammps"),
            "{e}"
        );
        let e = Recipe::parse(&R.replace("version = 1", "version = 2"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("version"), "{e}");
        let e = Recipe::parse(
            &R.replace("title = \"t\"", "title = \"t\"\ncolour = 1"),
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("colour"), "{e}");
    }
}
