//! Reports (`report.md`, self-contained `report.html`) comparing theory and simulation.
//!
//! [`build`] turns a recipe and the outcomes of its runs into [`FigureData`]: the
//! [`Figure`] (theory lines, simulation symbols with error bars), the rows of the CSV
//! behind it and the comparison table (parameters, theory values, simulation value with
//! error, deviation in percent and in error bars). [`write_figure`] writes
//! `<name>.svg`, `<name>.png` and `<name>.csv`; [`write_report`] writes `report.md` and
//! `report.html` (PNG embedded as base64: one file, no external references).
//!
//! Deviation of a simulation value `s +- e` from a theory value `t`:
//! `100 (s - t)/|t|` percent and `(s - t)/e` error bars.

pub mod replicas;

/// The theory block of an impurity's `Lambda` in a run's `summary.json` (DSMC and MD): the
/// three Sonine levels at the case's temperature ratio (`chi_used`), and for Case II the
/// anisotropy estimate `Lambda_2nd / P0*_yy` with Grad's `P0*_yy`
/// ([`granseg_theory::prediction::Prediction::lambda_anisotropic`]).
pub fn lambda_theory_json(p: &granseg_theory::prediction::Prediction) -> serde_json::Value {
    let mut v = serde_json::json!({
        "first_sonine": p.lambda.first,
        "modified_first_sonine": p.lambda.modified,
        "second_sonine": p.lambda.second,
        "chi_used": p.chi,
    });
    if let Some(p0) = p.impurity_normal_stress {
        v["impurity_normal_stress_P0yy_grad"] = p0.into();
        v["second_sonine_over_P0yy"] = p.lambda_anisotropic.into();
    }
    v
}

/// The theory block of an impurity's `chi` in a run's `summary.json`.
pub fn chi_theory_json(p: &granseg_theory::prediction::Prediction) -> serde_json::Value {
    serde_json::json!({ "chi_I": p.chi_i, "chi_II": p.chi_ii })
}

use crate::figures::{Axis, DataPoint, Figure, Line, Points, Rgb};
use crate::recipes::engine::{Measurement, measurement};
use crate::recipes::sweep::RunOutcome;
use crate::recipes::{Budget, PlotKind, Recipe, RunSpec, SimulationSeries, as_f64, expand, theory};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A simulation point before plotting: x, theory parameters, measurement, run id.
type RawPoint = (
    f64,
    BTreeMap<String, toml::Value>,
    Result<Measurement, String>,
    String,
);

/// One row of the CSV behind a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvRow {
    /// Legend label of the series.
    pub series: String,
    /// `theory` or `simulation`.
    pub kind: &'static str,
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Error of `y` (empty for theory).
    pub y_err: Option<f64>,
    /// Error of `x` (zero crossings).
    pub x_err: Option<f64>,
    /// Run id (simulation) or empty.
    pub run: String,
}

/// A theory value beside a simulation value.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Theory quantity.
    pub quantity: String,
    /// Its value, or why it is missing.
    pub theory: Result<f64, String>,
}

impl Comparison {
    /// Deviation of `sim` from the theory value: (percent, error bars).
    pub fn deviation(&self, sim: &Measurement) -> Option<(f64, f64)> {
        let t = *self.theory.as_ref().ok()?;
        // A theory value that is zero up to rounding (Lambda of an identical impurity) has
        // no percent deviation.
        let pct = if t.abs() > 1e-12 {
            100.0 * (sim.value - t) / t.abs()
        } else {
            f64::NAN
        };
        let bars = if sim.error > 0.0 {
            (sim.value - t) / sim.error
        } else {
            f64::NAN
        };
        Some((pct, bars))
    }
}

/// One row of a figure's comparison table.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// Series label.
    pub series: String,
    /// The point's parameters (`mu = 2, omega = 1, ...`).
    pub params: String,
    /// The measured quantity.
    pub quantity: String,
    /// The simulation value, or why it is missing.
    pub sim: Result<Measurement, String>,
    /// Theory values beside it.
    pub theory: Vec<Comparison>,
    /// Run id.
    pub run: String,
}

/// Everything drawn and tabulated for one recipe.
#[derive(Debug, Clone)]
pub struct FigureData {
    /// The recipe.
    pub recipe: Recipe,
    /// The figure.
    pub figure: Figure,
    /// The data behind it.
    pub csv: Vec<CsvRow>,
    /// The comparison table.
    pub table: Vec<TableRow>,
    /// Notes (placeholders, failed runs, missing values).
    pub notes: Vec<String>,
}

fn fmt_params(p: &BTreeMap<String, toml::Value>) -> String {
    p.iter()
        .map(|(k, v)| match v {
            toml::Value::String(s) => format!("{k} = {s}"),
            _ => match as_f64(v) {
                Some(x) => format!("{k} = {}", fmt_param(k, x)),
                None => format!("{k} = {v}"),
            },
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Parameters for a figure legend, with the physicist's symbols: `μ = 2, ω = 1, α₀ = 0.9`.
pub fn greek_params(p: &BTreeMap<String, toml::Value>) -> String {
    p.iter()
        .map(|(k, v)| {
            let name = match k.as_str() {
                "mu" => "μ",
                "omega" => "ω",
                "alpha" => "α",
                "alpha0" => "α₀",
                "phi" => "φ",
                other => other,
            };
            match as_f64(v) {
                Some(x) => format!("{name} = {}", fmt_param(k, x)),
                None => match v {
                    toml::Value::String(s) => format!("{name} = {s}"),
                    _ => format!("{name} = {v}"),
                },
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A parameter value: fractions `1/2^k` for `mu` and `omega`, else the shortest decimal.
fn fmt_param(k: &str, x: f64) -> String {
    if k == "mu" || k == "omega" {
        for j in 1..=6 {
            if (x * (1u32 << j) as f64 - 1.0).abs() < 1e-12 {
                return format!("1/{}", 1u32 << j);
            }
        }
    }
    let s = format!("{x}");
    if s.len() > 8 { fmt_num(x) } else { s }
}

/// A number for tables: 4 significant digits, powers of two below one as fractions.
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x.abs() < 1e-12 {
        return "0".into();
    }
    for k in 1..=6 {
        let d = (1u32 << k) as f64;
        if (x * d - 1.0).abs() < 1e-12 {
            return format!("1/{}", 1u32 << k);
        }
    }
    if x == x.round() && x.abs() < 1e6 {
        return format!("{}", x as i64);
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{x:.3e}")
    } else {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    }
}

/// A value with its error bar, `v ± e`: the error to two significant digits and the value
/// to the same decimal place (`1.1047 ± 0.0021`); a missing or zero error falls back to
/// [`fmt_num`] for both.
pub fn fmt_pm(v: f64, e: f64) -> String {
    if !(v.is_finite() && e.is_finite() && e > 0.0) {
        return format!("{} ± {}", fmt_num(v), fmt_num(e));
    }
    let digits = (1 - e.log10().floor() as i32).clamp(0, 12) as usize;
    format!("{v:.digits$} ± {e:.digits$}")
}

/// Theory parameters of a simulation point: the series', the run's, the species'.
fn point_params(
    series: &SimulationSeries,
    run: &RunSpec,
    species: Option<usize>,
) -> BTreeMap<String, toml::Value> {
    let mut p = series.params.clone();
    p.extend(run.params.clone());
    if let Some(i) = species
        && let Some(sp) = run.species.get(i)
    {
        p.extend(sp.clone());
    }
    p
}

/// Build the figure, CSV rows and table of `recipe` from the run outcomes (by run id).
pub fn build(
    recipe: &Recipe,
    budget: Budget,
    outcomes: &BTreeMap<String, RunOutcome>,
) -> FigureData {
    let axis = |a: &crate::recipes::AxisSpec| Axis {
        label: a.label.clone(),
        scale: a.scale,
        range: a.range.map(|[l, h]| (l, h)),
        ticks: a.ticks.clone(),
    };
    let mut fig = Figure::new(recipe.title.clone(), axis(&recipe.x), axis(&recipe.y));
    fig.legend = recipe.legend;
    let mut csv = Vec::new();
    let mut table = Vec::new();
    let mut notes = Vec::new();
    // Theory curves.
    for c in &recipe.theory {
        let mut pts = Vec::new();
        let mut missing: Option<String> = None;
        for x in c.vary.values() {
            let mut p = c.params.clone();
            p.insert(c.vary.param.clone(), toml::Value::Float(x));
            for a in &c.vary.also {
                p.insert(a.clone(), toml::Value::Float(x));
            }
            match theory::value(&c.quantity, &p) {
                Ok(y) if y.is_finite() => {
                    let (px, py) = if c.swap_xy { (y, x) } else { (x, y) };
                    pts.push((px, py));
                    csv.push(CsvRow {
                        series: c.label.clone(),
                        kind: "theory",
                        x: px,
                        y: py,
                        y_err: None,
                        x_err: None,
                        run: String::new(),
                    });
                }
                Ok(_) => pts.push((f64::NAN, f64::NAN)),
                Err(e) => {
                    pts.push((f64::NAN, f64::NAN));
                    if missing.is_none() {
                        missing = Some(e.to_string());
                    }
                }
            }
        }
        if let Some(m) = missing {
            notes.push(format!("Theory curve “{}”: {m}.", c.label));
        }
        if pts.iter().any(|(x, y)| x.is_finite() && y.is_finite()) {
            fig.lines.push(Line {
                label: c.label.clone(),
                points: pts,
                dash: c.dash,
                color: Rgb::parse(&c.color).unwrap_or(Rgb(0, 0, 0)),
            });
        }
    }
    // Simulation series; their companion quantities' rows go after the figure's own.
    let mut companions = Vec::new();
    for s in &recipe.simulation {
        let runs = match expand(s, budget) {
            Ok(r) => r,
            Err(e) => {
                notes.push(format!("Series “{}”: cannot build its runs: {e}.", s.label));
                continue;
            }
        };
        let raw = raw_points(s, &runs, outcomes, &s.measure);
        for c in &s.table {
            for (_, params, m, run) in raw_points(s, &runs, outcomes, &c.measure) {
                companions.push(table_row(
                    &c.label, &c.measure, &c.compare, &params, &m, &run,
                ));
            }
        }
        for run in &runs {
            if let Some(Ok(summary)) = outcomes.get(&run.id).map(|o| &o.summary) {
                for n in run_notes(summary) {
                    let note = format!("Series “{}”, run {}: {n}.", s.label, run.id);
                    if !notes.contains(&note) {
                        notes.push(note);
                    }
                }
            }
        }
        let color = Rgb::parse(&s.color).unwrap_or(Rgb(0, 0, 0));
        match s.plot {
            PlotKind::Profile => {
                // Table: the measured quantity (Lambda) per species, from the summaries.
                for (_, params, m, run) in &raw {
                    table.push(table_row(&s.label, &s.measure, &s.compare, params, m, run));
                }
                // Figure: per run and species, the cells' (ln T, ln(n0/n)) and the bulk fit.
                let markers = [
                    s.marker,
                    open_variant(s.marker),
                    crate::figures::Marker::Triangle,
                    crate::figures::Marker::OpenTriangle,
                ];
                let mut k_all = 0usize;
                for run in &runs {
                    let Some(o) = outcomes.get(&run.id).filter(|o| o.summary.is_ok()) else {
                        continue;
                    };
                    for (k, sp) in run.species.iter().enumerate() {
                        // Only what tells the species apart (the series fixes the rest).
                        let own: BTreeMap<String, toml::Value> = sp
                            .iter()
                            .filter(|(name, v)| {
                                s.params.get(*name) != Some(*v)
                                    && run.species.iter().any(|other| other.get(*name) != Some(*v))
                            })
                            .map(|(name, v)| (name.clone(), v.clone()))
                            .collect();
                        let own = if own.is_empty() { sp.clone() } else { own };
                        let label = format!("{}, {}", s.label, greek_params(&own));
                        match profile_points(&o.dir, k, &s.params) {
                            Ok((pts, fit)) => {
                                for d in &pts {
                                    csv.push(CsvRow {
                                        series: label.clone(),
                                        kind: "simulation",
                                        x: d.x,
                                        y: d.y,
                                        y_err: Some(d.y_err),
                                        x_err: Some(d.x_err),
                                        run: run.id.clone(),
                                    });
                                }
                                let color = s
                                    .colors
                                    .get(k_all % s.colors.len().max(1))
                                    .and_then(|c| Rgb::parse(c))
                                    .unwrap_or(color);
                                fig.points.push(Points {
                                    label: label.clone(),
                                    points: pts,
                                    marker: markers[k_all % markers.len()],
                                    color,
                                });
                                if let Some((lambda, line)) = fit {
                                    let open = markers[k_all % markers.len()] != s.marker;
                                    fig.overlay.push(Line {
                                        label: format!(
                                            "fit, {}: Λ = {}",
                                            greek_params(&own),
                                            fmt_pm(lambda.value, lambda.error)
                                        ),
                                        points: line,
                                        dash: if open {
                                            crate::figures::Dash::Dashed
                                        } else {
                                            crate::figures::Dash::Solid
                                        },
                                        color,
                                    });
                                }
                            }
                            Err(e) => {
                                notes.push(format!("Series “{label}”: no profile drawn ({e})."))
                            }
                        }
                        k_all += 1;
                    }
                }
            }
            PlotKind::Points => {
                let mut pts = Vec::new();
                for (x, params, m, run) in &raw {
                    if let Ok(m) = m {
                        pts.push(DataPoint {
                            x: *x,
                            y: m.value,
                            y_err: m.error,
                            x_err: 0.0,
                        });
                        csv.push(CsvRow {
                            series: s.label.clone(),
                            kind: "simulation",
                            x: *x,
                            y: m.value,
                            y_err: Some(m.error),
                            x_err: None,
                            run: run.clone(),
                        });
                    }
                    table.push(table_row(&s.label, &s.measure, &s.compare, params, m, run));
                }
                if !pts.is_empty() {
                    fig.points.push(Points {
                        label: s.label.clone(),
                        points: pts,
                        marker: s.marker,
                        color,
                    });
                }
            }
            PlotKind::ZeroCrossing => {
                let along = s.along.clone().unwrap_or_default();
                let mut groups: BTreeMap<String, Vec<(f64, f64, Measurement, String)>> =
                    BTreeMap::new();
                let mut base_params: BTreeMap<String, BTreeMap<String, toml::Value>> =
                    BTreeMap::new();
                let mut missing: BTreeMap<String, usize> = BTreeMap::new();
                for (x, params, m, run) in &raw {
                    let key = format!("{x:.12e}");
                    let a = params.get(&along).and_then(as_f64).unwrap_or(f64::NAN);
                    match m {
                        Ok(m) => {
                            groups
                                .entry(key.clone())
                                .or_default()
                                .push((*x, a, *m, run.clone()))
                        }
                        Err(e) => *missing.entry(e.clone()).or_insert(0usize) += 1,
                    }
                    let mut bp = params.clone();
                    bp.remove(&along);
                    base_params.entry(key).or_insert(bp);
                }
                for (why, n) in &missing {
                    notes.push(format!(
                        "Series “{}”: {n} scanned point(s) have no {} ({why}).",
                        s.label, s.measure
                    ));
                }
                let mut pts = Vec::new();
                // In the order of x (the keys sort as strings).
                let mut groups: Vec<_> = groups.into_iter().collect();
                groups.sort_by(|a, b| {
                    let xa = a.1.first().map_or(f64::NAN, |p| p.0);
                    let xb = b.1.first().map_or(f64::NAN, |p| p.0);
                    xa.total_cmp(&xb)
                });
                for (key, mut g) in groups {
                    g.sort_by(|a, b| a.1.total_cmp(&b.1));
                    let x = g.first().map_or(f64::NAN, |p| p.0);
                    let params = base_params.get(&key).cloned().unwrap_or_default();
                    let crossing = zero_crossing(&g.iter().map(|p| (p.1, p.2)).collect::<Vec<_>>());
                    let runs: Vec<String> = g.iter().map(|p| p.3.clone()).collect();
                    let sim = match crossing {
                        Some(c) => {
                            pts.push(DataPoint {
                                x,
                                y: c.value,
                                y_err: c.error,
                                x_err: 0.0,
                            });
                            csv.push(CsvRow {
                                series: s.label.clone(),
                                kind: "simulation",
                                x,
                                y: c.value,
                                y_err: Some(c.error),
                                x_err: None,
                                run: runs.join(" "),
                            });
                            Ok(c)
                        }
                        None => Err(format!(
                            "no sign change of {} in the scanned {along} range",
                            s.measure
                        )),
                    };
                    let theory = compare(&s.compare, &params);
                    table.push(TableRow {
                        series: s.label.clone(),
                        params: fmt_params(&params),
                        quantity: format!("{along} at {} = 0", s.measure),
                        sim,
                        theory,
                        run: runs.join(" "),
                    });
                }
                if !pts.is_empty() {
                    fig.points.push(Points {
                        label: s.label.clone(),
                        points: pts,
                        marker: s.marker,
                        color,
                    });
                }
            }
        }
    }
    table.extend(companions);
    FigureData {
        recipe: recipe.clone(),
        figure: fig,
        csv,
        table,
        notes,
    }
}

/// What a run summary says about the run's own quality: the analysis' failed checks
/// (`analysis.notes`), the engine's `warnings` and `notes`, and the wall speeds a Case II
/// feedback found (PHYSICS.md section 2 asks for them to be reported).
pub fn run_notes(summary: &serde_json::Value) -> Vec<String> {
    let mut out = Vec::new();
    let strings = |v: Option<&serde_json::Value>| -> Vec<String> {
        v.and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|x| x.as_str().map(|s| s.trim_end_matches('.').to_string()))
                    .collect()
            })
            .unwrap_or_default()
    };
    out.extend(strings(
        summary.get("analysis").and_then(|a| a.get("notes")),
    ));
    out.extend(
        strings(summary.get("warnings"))
            .into_iter()
            .map(|w| format!("warning: {w}")),
    );
    out.extend(strings(summary.get("notes")));
    if let Some(w) = summary.get("wall_speeds")
        && w.get("found_by_feedback").and_then(|b| b.as_bool()) == Some(true)
        && let (Some(lo), Some(hi)) = (
            w.get("lower").and_then(|x| x.as_f64()),
            w.get("upper").and_then(|x| x.as_f64()),
        )
    {
        out.push(format!(
            "Case II wall speeds found by feedback: U- = {}, U+ = {} (sqrt(T-/m) units)",
            fmt_num(lo),
            fmt_num(hi)
        ));
    }
    out
}

/// The simulation points of a series' runs for `measure`: one per run for a run without
/// species or a gas quantity, else one per (run, species); x, parameters, measurement or
/// why it is missing, run id.
fn raw_points(
    s: &SimulationSeries,
    runs: &[RunSpec],
    outcomes: &BTreeMap<String, RunOutcome>,
    measure: &str,
) -> Vec<RawPoint> {
    let mut raw = Vec::new();
    for run in runs {
        let outcome = outcomes.get(&run.id);
        let indices: Vec<Option<usize>> =
            if run.species.is_empty() || crate::recipes::engine::is_gas_quantity(measure) {
                vec![None]
            } else {
                (0..run.species.len()).map(Some).collect()
            };
        for idx in indices {
            let params = point_params(s, run, idx);
            let x = params.get(&s.x).and_then(as_f64).unwrap_or(f64::NAN);
            let m = match outcome.map(|o| &o.summary) {
                None => Err("not run".to_string()),
                Some(Err(e)) => Err(format!("run failed: {e}")),
                Some(Ok(summary)) => measurement(summary, measure, idx)
                    .ok_or_else(|| format!("`{measure}` not in the run summary")),
            };
            raw.push((x, params, m, run.id.clone()));
        }
    }
    raw
}

/// The table row of one simulation point: series `label`, the measured quantity, its
/// value and the theory values of `quantities` at the point's parameters.
fn table_row(
    label: &str,
    measure: &str,
    quantities: &[String],
    params: &BTreeMap<String, toml::Value>,
    sim: &Result<Measurement, String>,
    run: &str,
) -> TableRow {
    TableRow {
        series: label.to_string(),
        params: fmt_params(params),
        quantity: measure.to_string(),
        sim: sim.clone(),
        theory: compare(quantities, params),
        run: run.to_string(),
    }
}

/// The theory values of the quantities `quantities` at `params`.
fn compare(quantities: &[String], params: &BTreeMap<String, toml::Value>) -> Vec<Comparison> {
    quantities
        .iter()
        .map(|q| Comparison {
            quantity: q.clone(),
            theory: theory::value(q, params).map_err(|e| e.to_string()),
        })
        .collect()
}

fn open_variant(m: crate::figures::Marker) -> crate::figures::Marker {
    use crate::figures::Marker::*;
    match m {
        Circle => OpenCircle,
        Triangle => OpenTriangle,
        Square => OpenSquare,
        other => other,
    }
}

/// A profile plot's data and bulk fit: `(Lambda with its error, fit line)`.
type ProfilePlot = (Vec<DataPoint>, Option<(Measurement, Vec<(f64, f64)>)>);

/// The bulk fit of impurity species `k` as the run's own `summary.json` reports it (the
/// numbers of the report's table): `Lambda`, the fit `-ln(n0/n) = Lambda ln T + c` and the
/// bulk window's cells `first..end`.
fn summary_fit(dir: &Path, k: usize) -> Option<(Measurement, f64, f64, std::ops::Range<usize>)> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let a = v.get("analysis")?;
    let w = a.get("window")?;
    let first = w.get("first")?.as_u64()? as usize;
    let end = w.get("end")?.as_u64()? as usize;
    let td = a.get("impurities")?.get(k)?.get("thermal_diffusion")?;
    let lambda = Measurement {
        value: td.get("lambda")?.get("value")?.as_f64()?,
        error: td.get("lambda")?.get("error")?.as_f64()?,
    };
    let slope = td.get("fit")?.get("slope")?.get("value")?.as_f64()?;
    let intercept = td.get("fit")?.get("intercept")?.get("value")?.as_f64()?;
    Some((lambda, slope, intercept, first..end))
}

/// The cells' `(ln T, ln(n0/n))` of impurity species `k` of the run in `dir` (from its
/// `blocks.json`, [`granseg_analysis::measure::segregation_profile`], jackknife errors),
/// and the bulk fit `ln(n0/n) = -Lambda ln T - c` over the bulk window: the one of the run's
/// `summary.json` (so the figure shows the table's Lambda), or, for a run directory without
/// an analysed summary, that of [`granseg_analysis::measure::analyze`] with the default
/// dilute options.
pub fn profile_points(
    dir: &Path,
    k: usize,
    params: &BTreeMap<String, toml::Value>,
) -> Result<ProfilePlot, String> {
    use granseg_analysis::measure::{AnalysisOptions, analyze, segregation_profile};
    use granseg_analysis::profile::ProfileSeries;
    let path = dir.join("blocks.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let series: ProfileSeries =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let prof = segregation_profile(&series, k).map_err(|e| e.to_string())?;
    let pts: Vec<DataPoint> = prof
        .iter()
        .map(|p| DataPoint {
            x: p.ln_t.value,
            y: -p.minus_ln_ratio.value,
            y_err: p.minus_ln_ratio.error,
            x_err: p.ln_t.error,
        })
        .collect();
    let fit = summary_fit(dir, k).or_else(|| {
        let d = params.get("d").and_then(as_f64).unwrap_or(3.0) as u32;
        let dim = granseg_core::Dimension::new(d).ok()?;
        let a = analyze(&series, &AnalysisOptions::dilute(dim)).ok()?;
        let td = a.impurities.get(k)?.thermal_diffusion.clone()?;
        Some((
            Measurement {
                value: td.lambda.value,
                error: td.lambda.error,
            },
            td.fit.slope.value,
            td.fit.intercept.value,
            a.window.cells(),
        ))
    });
    let fit = fit.and_then(|(lambda, slope, intercept, cells)| {
        let cells = cells.start.min(prof.len())..cells.end.min(prof.len());
        let (lo, hi) = prof[cells]
            .iter()
            .map(|p| p.ln_t.value)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(x), h.max(x))
            });
        let line = |x: f64| -(intercept + slope * x);
        (lo < hi).then(|| (lambda, vec![(lo, line(lo)), (hi, line(hi))]))
    });
    Ok((pts, fit))
}

/// Where a measured quantity changes sign along a scanned parameter (`points` sorted by the
/// parameter `a`; interpolation variable `u = ln a` when all `a > 0`, else `u = a`).
///
/// Robust to noise crossings: every bracketing pair (neighbours of opposite sign) is a
/// candidate; from its midpoint a weighted straight line `L = c0 + c1 u` is fitted to the points
/// with `|u - u0| <= 1.5` (at least the three nearest), and refitted twice around its own zero
/// `u0`. Of the candidates whose zero stays inside the scan, the one whose local slope is the
/// most significant (`|c1|/err c1`) is the crossing, with the delta-method error of
/// [`granseg_analysis::fit::LineFit::zero`]. A sign flip of one noisy point near zero, or a
/// wiggle where the quantity has saturated, no longer decides the answer (the first bracketing
/// pair did: a noisy quick run put the identical impurity's root at mu = 0.46). Falls back to
/// the linear interpolation between the first bracketing pair,
/// `a* = a1 + (a2 - a1) L1/(L1 - L2)` with the two error bars propagated, when no local fit is
/// possible. `None` when the values never change sign.
pub fn zero_crossing(points: &[(f64, Measurement)]) -> Option<Measurement> {
    let log = points.iter().all(|p| p.0 > 0.0);
    let tr = |a: f64| if log { a.ln() } else { a };
    let inv = |u: f64| if log { u.exp() } else { u };
    let to_measurement = |u: f64, du: f64| {
        let value = inv(u);
        Measurement {
            value,
            error: if log { value * du } else { du },
        }
    };
    let u: Vec<f64> = points.iter().map(|p| tr(p.0)).collect();
    let brackets: Vec<usize> = (0..points.len().saturating_sub(1))
        .filter(|&i| points[i].1.value == 0.0 || points[i].1.value * points[i + 1].1.value < 0.0)
        .collect();
    let first = *brackets.first()?;
    if points[first].1.value == 0.0 {
        return Some(Measurement {
            value: points[first].0,
            error: f64::NAN,
        });
    }
    let (u_lo, u_hi) = (u[0], u[u.len() - 1]);
    // Local weighted line around `centre`: (zero, slope significance).
    let local_fit = |centre: f64| {
        let mut near: Vec<usize> = (0..points.len())
            .filter(|&i| (u[i] - centre).abs() <= 1.5)
            .collect();
        if near.len() < 3 {
            let mut by_distance: Vec<usize> = (0..points.len()).collect();
            by_distance.sort_by(|&i, &j| (u[i] - centre).abs().total_cmp(&(u[j] - centre).abs()));
            near = by_distance.into_iter().take(3).collect();
        }
        let x: Vec<f64> = near.iter().map(|&i| u[i]).collect();
        let y: Vec<f64> = near.iter().map(|&i| points[i].1.value).collect();
        let e: Vec<f64> = near.iter().map(|&i| points[i].1.error).collect();
        let sig = e.iter().all(|v| *v > 0.0 && v.is_finite());
        let f = granseg_analysis::fit::fit_line(&x, &y, sig.then_some(e.as_slice())).ok()?;
        let z = f
            .zero()
            .filter(|z| z.value.is_finite() && z.value >= u_lo && z.value <= u_hi)?;
        Some((z, (f.slope.value / f.slope.error).abs()))
    };
    let best = brackets
        .iter()
        .filter_map(|&i| {
            let mut fit = local_fit(0.5 * (u[i] + u[i + 1]))?;
            for _ in 0..2 {
                fit = local_fit(fit.0.value).unwrap_or(fit);
            }
            Some(fit)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((z, _)) = best {
        return Some(to_measurement(z.value, z.error));
    }
    let (a1, m1) = (points[first].0, points[first].1);
    let (a2, m2) = (points[first + 1].0, points[first + 1].1);
    let (u1, u2) = (tr(a1), tr(a2));
    let den = m1.value - m2.value;
    let uz = u1 + (u2 - u1) * m1.value / den;
    let d1 = -(u2 - u1) * m2.value / (den * den);
    let d2 = (u2 - u1) * m1.value / (den * den);
    let du = ((d1 * m1.error).powi(2) + (d2 * m2.error).powi(2)).sqrt();
    Some(to_measurement(uz, du))
}

/// CSV column names of a recipe's data file: `series, kind, <x quantity>, <y quantity>,
/// <y quantity>_err, <x quantity>_err, run`.
pub fn csv_columns(recipe: &Recipe) -> Vec<String> {
    vec![
        "series".into(),
        "kind".into(),
        recipe.x.quantity.clone(),
        recipe.y.quantity.clone(),
        format!("{}_err", recipe.y.quantity),
        format!("{}_err", recipe.x.quantity),
        "run".into(),
    ]
}

fn csv_text(fd: &FigureData) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record(csv_columns(&fd.recipe));
    let opt = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    for r in &fd.csv {
        let _ = w.write_record([
            r.series.clone(),
            r.kind.to_string(),
            format!("{:e}", r.x),
            format!("{:e}", r.y),
            opt(r.y_err),
            opt(r.x_err),
            r.run.clone(),
        ]);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// Files written for one figure.
#[derive(Debug, Clone)]
pub struct FigureFiles {
    /// `<name>.svg`.
    pub svg: PathBuf,
    /// `<name>.png`.
    pub png: PathBuf,
    /// `<name>.csv`.
    pub csv: PathBuf,
}

/// Write `<name>.svg`, `<name>.png`, `<name>.csv` into `dir`.
pub fn write_figure(fd: &FigureData, dir: &Path) -> anyhow::Result<FigureFiles> {
    std::fs::create_dir_all(dir)?;
    let (svg, png) = crate::figures::write_svg_png(&fd.figure, dir, &fd.recipe.name)?;
    let csv = dir.join(format!("{}.csv", fd.recipe.name));
    crate::recipes::sweep::write_atomic(&csv, csv_text(fd).as_bytes())?;
    Ok(FigureFiles { svg, png, csv })
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = ((b[0] as u32) << 16) | ((b[1] as u32) << 8) | b[2] as u32;
        out.push(T[(n >> 18) as usize & 63] as char);
        out.push(T[(n >> 12) as usize & 63] as char);
        out.push(if c.len() > 1 {
            T[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if c.len() > 2 {
            T[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

/// The cells of a table row: parameters, quantity, simulation, then per theory value
/// "theory", "dev %", "dev σ".
fn row_cells(r: &TableRow) -> Vec<String> {
    let mut cells = vec![r.series.clone(), r.params.clone(), r.quantity.clone()];
    cells.push(match &r.sim {
        Ok(m) => fmt_pm(m.value, m.error),
        Err(e) => format!("({e})"),
    });
    for c in &r.theory {
        match &c.theory {
            Ok(t) => {
                cells.push(fmt_num(*t));
                match r.sim.as_ref().ok().and_then(|m| c.deviation(m)) {
                    Some((p, b)) => {
                        cells.push(if p.is_finite() {
                            format!("{p:+.1}")
                        } else {
                            "–".into()
                        });
                        cells.push(if b.is_finite() {
                            format!("{b:+.1}")
                        } else {
                            "–".into()
                        });
                    }
                    None => {
                        cells.push("–".into());
                        cells.push("–".into());
                    }
                }
            }
            Err(_) => {
                cells.push("n/a".into());
                cells.push("–".into());
                cells.push("–".into());
            }
        }
    }
    cells
}

/// The theory quantities of a row (its table's columns).
fn row_compares(r: &TableRow) -> Vec<&str> {
    r.theory.iter().map(|c| c.quantity.as_str()).collect()
}

/// The table of a figure split into consecutive runs of rows with the same theory
/// columns (e.g. Fig. 5: the lambda* rows, then the companion chi rows), one table each.
pub fn table_groups(table: &[TableRow]) -> Vec<&[TableRow]> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=table.len() {
        if i == table.len() || row_compares(&table[i]) != row_compares(&table[start]) {
            if i > start {
                out.push(&table[start..i]);
            }
            start = i;
        }
    }
    out
}

fn header_cells(rows: &[TableRow]) -> Vec<String> {
    let mut h = vec![
        "series".to_string(),
        "parameters".to_string(),
        "quantity".to_string(),
        "simulation".to_string(),
    ];
    let compares: Vec<String> = rows
        .first()
        .map(|r| r.theory.iter().map(|c| c.quantity.clone()).collect())
        .unwrap_or_default();
    for q in compares {
        h.push(format!("theory {q}"));
        h.push("dev %".into());
        h.push("dev σ".into());
    }
    h
}

/// Header information of a report.
#[derive(Debug, Clone)]
pub struct ReportMeta {
    /// Budget used.
    pub budget: Budget,
    /// Wall time of the whole reproduction, seconds.
    pub wall_seconds: f64,
    /// Runs executed now / taken from the cache / failed.
    pub runs: (usize, usize, usize),
    /// Command line.
    pub command: String,
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Write `report.md` and `report.html` for the figures (whose files are in `dir`).
pub fn write_report(
    figs: &[(FigureData, FigureFiles)],
    meta: &ReportMeta,
    dir: &Path,
) -> anyhow::Result<(PathBuf, PathBuf)> {
    let mut md = String::new();
    let mut html = String::new();
    let head = format!(
        "budget `{}`, wall time {}, runs: {} run now, {} from the cache, {} failed",
        meta.budget.name(),
        crate::recipes::sweep::fmt_duration(meta.wall_seconds),
        meta.runs.0,
        meta.runs.1,
        meta.runs.2
    );
    let _ = writeln!(
        md,
        "# granseg: reproduction report\n\n{head}\n\n`{}`\n",
        meta.command
    );
    let _ = writeln!(
        html,
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>granseg report</title>\n\
         <style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}\
         table{{border-collapse:collapse;font-size:90%}}td,th{{border:1px solid #bbb;padding:2px 6px}}\
         td{{text-align:right}}td:nth-child(-n+3){{text-align:left}}.note{{color:#844}}</style>\n\
         </head><body>\n<h1>granseg: reproduction report</h1>\n<p>{}</p>\n<p><code>{}</code></p>",
        escape_html(&head),
        escape_html(&meta.command)
    );
    let _ = writeln!(
        md,
        "Deviation: `dev % = 100 (sim - theory)/|theory|`, `dev σ = (sim - theory)/error`. \
         Error bars are one standard deviation from the analysis of the run's \
         sampling blocks; in the figures, a bar that is not visible is smaller than its symbol.\n"
    );
    let _ = writeln!(
        html,
        "<p>Deviation: dev % = 100 (sim − theory)/|theory|, dev σ = (sim − theory)/error. \
         Error bars are one standard deviation from the analysis of the run's \
         sampling blocks; in the figures, a bar that is not visible is smaller than its symbol.</p>"
    );
    for (fd, files) in figs {
        let r = &fd.recipe;
        let png_name = files
            .png
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default();
        let _ = writeln!(md, "## {}: {}\n", r.name, r.title);
        if !r.caption.is_empty() {
            let _ = writeln!(md, "{}\n", r.caption);
        }
        let _ = writeln!(md, "![{}]({png_name})\n", r.name);
        let _ = writeln!(
            md,
            "Files: `{}.svg`, `{png_name}`, `{}.csv`.\n",
            r.name, r.name
        );
        let _ = writeln!(
            html,
            "<h2>{}: {}</h2>",
            escape_html(&r.name),
            escape_html(&r.title)
        );
        if !r.caption.is_empty() {
            let _ = writeln!(html, "<p>{}</p>", escape_html(&r.caption));
        }
        let png = std::fs::read(&files.png)?;
        let _ = writeln!(
            html,
            "<img alt=\"{}\" src=\"data:image/png;base64,{}\" width=\"{}\">",
            escape_html(&r.name),
            base64(&png),
            fd.figure.size.0
        );
        for rows in table_groups(&fd.table) {
            let h = header_cells(rows);
            let _ = writeln!(md, "| {} |", h.join(" | "));
            let _ = writeln!(md, "|{}|", vec!["---"; h.len()].join("|"));
            let _ = writeln!(
                html,
                "<table><tr>{}</tr>",
                h.iter()
                    .map(|c| format!("<th>{}</th>", escape_html(c)))
                    .collect::<String>()
            );
            for row in rows {
                let cells = row_cells(row);
                let _ = writeln!(md, "| {} |", cells.join(" | "));
                let _ = writeln!(
                    html,
                    "<tr>{}</tr>",
                    cells
                        .iter()
                        .map(|c| format!("<td>{}</td>", escape_html(c)))
                        .collect::<String>()
                );
            }
            let _ = writeln!(md);
            let _ = writeln!(html, "</table>");
        }
        for n in &fd.notes {
            let _ = writeln!(md, "* {n}");
            let _ = writeln!(html, "<p class=\"note\">{}</p>", escape_html(n));
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(html, "</body></html>");
    let mdp = dir.join("report.md");
    let htp = dir.join("report.html");
    crate::recipes::sweep::write_atomic(&mdp, md.as_bytes())?;
    crate::recipes::sweep::write_atomic(&htp, html.as_bytes())?;
    Ok((mdp, htp))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_rfc4648_vectors() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn zero_crossing_interpolates_in_log() {
        let m = |v: f64| Measurement {
            value: v,
            error: 0.1,
        };
        // L linear in ln a, zero at a = 2.
        let pts: Vec<_> = [0.5f64, 1.0, 4.0, 8.0]
            .iter()
            .map(|&a| (a, m((a / 2.0).ln())))
            .collect();
        let c = zero_crossing(&pts).unwrap();
        assert!((c.value - 2.0).abs() < 1e-12, "{c:?}");
        assert!(c.error > 0.0);
        assert!(zero_crossing(&pts[..2]).is_none());
    }

    #[test]
    fn zero_crossing_ignores_a_noise_crossing() {
        // L = 0.5 ln(a) (zero at a = 1) on the fig4 scan, with one point near zero of the wrong
        // sign at a = 1/2 (a noise crossing within its error bar): the first bracketing pair
        // would give a ~ 0.35; the local line fit stays at 1 within its error.
        let scan = [0.0625f64, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];
        let pts: Vec<_> = scan
            .iter()
            .map(|&a| {
                let v = if a == 0.5 { 0.05 } else { 0.5 * a.ln() };
                (
                    a,
                    Measurement {
                        value: v,
                        error: 0.1,
                    },
                )
            })
            .collect();
        let c = zero_crossing(&pts).unwrap();
        assert!(
            (c.value - 1.0).abs() < 2.0 * c.error && (c.value - 1.0).abs() < 0.3,
            "{c:?}"
        );
        // The exact line through the same scan: exactly 1.
        let exact: Vec<_> = scan
            .iter()
            .map(|&a| {
                (
                    a,
                    Measurement {
                        value: 0.5 * a.ln(),
                        error: 0.1,
                    },
                )
            })
            .collect();
        assert!((zero_crossing(&exact).unwrap().value - 1.0).abs() < 1e-12);
        // A saturating quantity (tanh of ln a, zero at a = 1) with a wiggle of the wrong sign
        // where it has saturated (a = 4): the steep crossing at 1 is taken.
        let sat: Vec<_> = scan
            .iter()
            .map(|&a| {
                let v = if a == 4.0 {
                    -0.05
                } else {
                    0.3 * (2.0 * a.ln()).tanh()
                };
                (
                    a,
                    Measurement {
                        value: v,
                        error: 0.03,
                    },
                )
            })
            .collect();
        let c = zero_crossing(&sat).unwrap();
        assert!((c.value - 1.0).abs() < 0.15, "{c:?}");
    }

    #[test]
    fn values_with_errors() {
        assert_eq!(fmt_pm(1.104_73, 0.002_054), "1.1047 ± 0.0021");
        assert_eq!(fmt_pm(0.283_47, 0.014_16), "0.283 ± 0.014");
        assert_eq!(fmt_pm(-0.2223, 0.021), "-0.222 ± 0.021");
        assert_eq!(fmt_pm(123.4, 15.0), "123 ± 15");
        assert_eq!(fmt_pm(0.5, 0.0), "1/2 ± 0");
    }

    #[test]
    fn numbers() {
        assert_eq!(fmt_num(0.125), "1/8");
        assert_eq!(fmt_num(2.0), "2");
        assert_eq!(fmt_num(1.23456), "1.235");
        assert_eq!(fmt_num(0.0123456), "0.01235");
        assert_eq!(fmt_num(5.2e-16), "0");
        let c = Comparison {
            quantity: "Lambda_second".into(),
            theory: Ok(3.5e-16),
        };
        let (pct, bars) = c
            .deviation(&Measurement {
                value: -0.045,
                error: 0.025,
            })
            .unwrap();
        assert!(pct.is_nan() && (bars + 1.8).abs() < 1e-9);
    }
}
