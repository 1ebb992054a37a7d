//! Combine independent replicas of one run (same parameters, different seeds) from their
//! self-describing `summary.json` files: every measured quantity `{value, error}` becomes a
//! replica estimate ([`granseg_analysis::replicas::combine`]): the mean over the `R` runs,
//! its error from the scatter between them (`s_R`), the block error the runs predict
//! (`e_B`), their ratio and the `chi^2` of the runs against their own error bars.
//!
//! This is the reduction step of a sweep spread over machines: each replica runs anywhere
//! (`granseg dsmc run`, `granseg md run`, a cluster job), and the run directories are
//! combined afterwards, with no state shared between the runs.
//!
//! Replicas must describe the same system: the same `engine` and the same parameters
//! (`parameters` for DSMC, `setup` for MD), compared after removing every key named
//! `seed`; their seeds must differ (equal seeds give the same trajectory, not a replica).
//! With [`group`], runs are first partitioned by their parameters and every group of two or
//! more is combined.
//!
//! In the combined tree (section `measured` by default), a `{value, error}` object becomes
//! the [`ReplicaEstimate`] of the quantity; any other leaf (a theory value, a flag) is kept
//! when all replicas agree and becomes `{"per_replica": [...]}` when they do not.

use granseg_analysis::replicas::{ReplicaEstimate, combine};
use granseg_analysis::stats::Estimate;
use serde::Serialize;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One run's summary with where it came from.
#[derive(Debug, Clone)]
pub struct RunSummary {
    /// Label (the run directory).
    pub label: String,
    /// The parsed `summary.json`.
    pub json: Value,
}

/// One combined quantity: its path in the summary tree and the replica estimate.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Slash-separated path below the section, e.g. `impurities/0/Lambda/dsmc`.
    pub path: String,
    /// The combination over the replicas.
    pub estimate: ReplicaEstimate,
}

/// The combination of one group of replicas.
#[derive(Debug, Clone)]
pub struct Combined {
    /// Self-describing JSON: version, engine, parameters, replicas (label, seed, status),
    /// the combined tree and notes.
    pub json: Value,
    /// The combined quantities, in tree order.
    pub rows: Vec<Row>,
    /// Warnings and skipped quantities.
    pub notes: Vec<String>,
}

/// Read `<dir>/summary.json` for every directory; the error names the file.
pub fn load(dirs: &[PathBuf]) -> Result<Vec<RunSummary>, String> {
    dirs.iter()
        .map(|d| {
            let f = if d.is_file() {
                d.clone()
            } else {
                d.join("summary.json")
            };
            let text = std::fs::read_to_string(&f)
                .map_err(|e| format!("cannot read {}: {e}", f.display()))?;
            let json: Value = serde_json::from_str(&text)
                .map_err(|e| format!("{} is not valid JSON: {e}", f.display()))?;
            if !json.is_object() {
                return Err(format!(
                    "{} is not a granseg summary (not an object)",
                    f.display()
                ));
            }
            Ok(RunSummary {
                label: label_of(d),
                json,
            })
        })
        .collect()
}

fn label_of(d: &Path) -> String {
    d.display().to_string()
}

/// The parameters that identify the system of a run: `parameters` (DSMC) or `setup` (MD),
/// with every key named `seed` removed.
pub fn identity(s: &Value) -> Value {
    let p = s
        .get("parameters")
        .or_else(|| s.get("setup"))
        .cloned()
        .unwrap_or(Value::Null);
    strip_seed(p)
}

fn strip_seed(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(
            m.into_iter()
                .filter(|(k, _)| k != "seed")
                .map(|(k, v)| (k, strip_seed(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(strip_seed).collect()),
        x => x,
    }
}

/// The first path at which two JSON values differ, with the two values.
fn first_difference(a: &Value, b: &Value, path: &str) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                let p = join(path, k);
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => {
                        if let Some(d) = first_difference(u, v, &p) {
                            return Some(d);
                        }
                    }
                    (u, v) => return Some((p, show(u), show(v))),
                }
            }
            None
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &join(path, &i.to_string()))),
        _ if a == b => None,
        _ => Some((path.to_string(), a.to_string(), b.to_string())),
    }
}

fn show(v: Option<&Value>) -> String {
    v.map_or("(absent)".into(), |v| v.to_string())
}

fn join(path: &str, k: &str) -> String {
    if path.is_empty() {
        k.to_string()
    } else {
        format!("{path}/{k}")
    }
}

/// An estimate object: exactly the keys `value` and `error`, both numbers.
fn as_estimate(v: &Value) -> Option<Estimate> {
    let m = v.as_object()?;
    if m.len() != 2 {
        return None;
    }
    Some(Estimate::new(
        m.get("value")?.as_f64()?,
        m.get("error")?.as_f64()?,
    ))
}

fn is_estimate_like(v: &Value) -> bool {
    v.as_object()
        .is_some_and(|m| m.len() == 2 && m.contains_key("value") && m.contains_key("error"))
}

/// Check that `runs` are replicas of one system (same engine and parameters, distinct
/// seeds) and combine the quantities of `section` (`measured`, `analysis`, ...).
pub fn combine_runs(runs: &[RunSummary], section: &str) -> Result<Combined, String> {
    if runs.len() < 2 {
        return Err(format!(
            "{} run(s) given: replicas need at least 2 run directories",
            runs.len()
        ));
    }
    let first = &runs[0];
    let engine = first.json.get("engine").cloned().unwrap_or(Value::Null);
    let id = identity(&first.json);
    let mut notes = Vec::new();
    let mut seeds: BTreeMap<String, &str> = BTreeMap::new();
    for r in runs {
        let e = r.json.get("engine").cloned().unwrap_or(Value::Null);
        if e != engine {
            return Err(format!(
                "not replicas: engine {} in {} but {} in {}",
                engine, first.label, e, r.label
            ));
        }
        if let Some((p, a, b)) = first_difference(&id, &identity(&r.json), "") {
            return Err(format!(
                "not replicas of one system: parameter {p} is {a} in {} but {b} in {} \
                 (use --group to combine each set of equal parameters separately)",
                first.label, r.label
            ));
        }
        let seed = r
            .json
            .get("seed")
            .map_or("(none)".into(), |s| s.to_string());
        if let Some(other) = seeds.insert(seed.clone(), &r.label) {
            return Err(format!(
                "{} and {} have the same seed {seed}: equal seeds repeat one trajectory, \
                 they are not independent replicas",
                other, r.label
            ));
        }
        match r.json.get("status").and_then(Value::as_str) {
            Some("finished") => {}
            s => notes.push(format!(
                "{}: status {} (not finished), combined anyway",
                r.label,
                s.unwrap_or("unknown")
            )),
        }
    }
    let trees: Vec<&Value> = runs
        .iter()
        .map(|r| r.json.get(section).unwrap_or(&Value::Null))
        .collect();
    if trees.iter().all(|t| t.is_null()) {
        return Err(format!("no run has a section \"{section}\""));
    }
    let mut rows = Vec::new();
    let tree = merge(&trees, "", &mut rows, &mut notes);
    let replicas: Vec<Value> = runs
        .iter()
        .map(|r| {
            json!({
                "run": r.label,
                "seed": r.json.get("seed"),
                "status": r.json.get("status"),
                "granseg_version": r.json.get("granseg_version"),
            })
        })
        .collect();
    let json = json!({
        "granseg_version": env!("CARGO_PKG_VERSION"),
        "kind": "replica_combination",
        "engine": engine,
        "parameters": id,
        "replicas": replicas,
        "section": section,
        "method": "each {value, error} of the section over R replicas: mean; error = replica \
                   standard error sqrt(sum (x_r - mean)^2 / (R (R - 1))); block_error = \
                   sqrt(sum e_r^2)/R; ratio = error/block_error; chi2 = sum ((x_r - mean)/e_r)^2 \
                   with R - 1 degrees of freedom (granseg_analysis::replicas)",
        "quantities": tree,
        "notes": notes,
    });
    Ok(Combined { json, rows, notes })
}

/// Merge the same node of every replica's tree.
fn merge(nodes: &[&Value], path: &str, rows: &mut Vec<Row>, notes: &mut Vec<String>) -> Value {
    if nodes.iter().any(|v| is_estimate_like(v)) {
        let ests: Vec<Option<Estimate>> = nodes.iter().map(|v| as_estimate(v)).collect();
        if ests.iter().all(Option::is_some) {
            let ests: Vec<Estimate> = ests.into_iter().flatten().collect();
            match combine(&ests) {
                Ok(e) => {
                    rows.push(Row {
                        path: path.to_string(),
                        estimate: e,
                    });
                    return serde_json::to_value(e).unwrap_or(Value::Null);
                }
                Err(err) => notes.push(format!("{path}: skipped ({err})")),
            }
        } else {
            notes.push(format!(
                "{path}: skipped (missing or not a number in some replicas)"
            ));
        }
        return Value::Null;
    }
    if nodes.iter().all(|v| v.is_object()) {
        let mut keys: Vec<&String> = Vec::new();
        for v in nodes {
            for k in v.as_object().into_iter().flat_map(|m| m.keys()) {
                if !keys.contains(&k) {
                    keys.push(k);
                }
            }
        }
        let mut out = Map::new();
        for k in keys {
            let sub: Vec<&Value> = nodes
                .iter()
                .map(|v| v.get(k.as_str()).unwrap_or(&Value::Null))
                .collect();
            out.insert(k.clone(), merge(&sub, &join(path, k), rows, notes));
        }
        return Value::Object(out);
    }
    if let Some(n) = nodes[0].as_array().map(Vec::len)
        && nodes
            .iter()
            .all(|v| v.as_array().is_some_and(|a| a.len() == n))
    {
        return Value::Array(
            (0..n)
                .map(|i| {
                    let sub: Vec<&Value> = nodes.iter().map(|v| &v[i]).collect();
                    merge(&sub, &join(path, &i.to_string()), rows, notes)
                })
                .collect(),
        );
    }
    if nodes.iter().all(|v| *v == nodes[0]) {
        nodes[0].clone()
    } else {
        json!({ "per_replica": nodes })
    }
}

/// Partition runs by engine and parameters (seed removed), in the order of first
/// appearance; returns the groups as indices into `runs`.
pub fn group(runs: &[RunSummary]) -> Vec<Vec<usize>> {
    let mut keys: Vec<(Value, Value)> = Vec::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let key = (
            r.json.get("engine").cloned().unwrap_or(Value::Null),
            identity(&r.json),
        );
        match keys.iter().position(|k| *k == key) {
            Some(g) => groups[g].push(i),
            None => {
                keys.push(key);
                groups.push(vec![i]);
            }
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(label: &str, seed: u64, lambda: f64, alpha: f64) -> RunSummary {
        RunSummary {
            label: label.into(),
            json: json!({
                "engine": "dsmc", "seed": seed, "status": "finished",
                "parameters": {"alpha": alpha, "impurities": [{"mu": 2.0}]},
                "measured": {
                    "impurities": [{
                        "Lambda": {"dsmc": {"value": lambda, "error": 0.1},
                                   "theory": {"second_sonine": 0.5},
                                   "uniform_in_bulk": lambda > 0.4}
                    }],
                    "thermal_conductivity_lambda_star": {"dsmc": {"value": 1.0, "error": 0.0}}
                }
            }),
        }
    }

    #[test]
    fn combines_estimates_and_keeps_equal_leaves() {
        let runs = [
            run("a", 1, 0.4, 0.9),
            run("b", 2, 0.5, 0.9),
            run("c", 3, 0.6, 0.9),
        ];
        let c = combine_runs(&runs, "measured").unwrap();
        assert_eq!(c.rows.len(), 1);
        let e = c.rows[0].estimate;
        assert_eq!(c.rows[0].path, "impurities/0/Lambda/dsmc");
        assert_eq!(e.replicas, 3);
        // mean 0.5, scatter 0.1, s_R = 0.1/sqrt(3), e_B = sqrt(3 * 0.01)/3 = 0.1/sqrt(3)
        assert!((e.mean.value - 0.5).abs() < 1e-12);
        assert!((e.mean.error - 0.1 / 3f64.sqrt()).abs() < 1e-12);
        assert!((e.ratio - 1.0).abs() < 1e-9);
        let lam = &c.json["quantities"]["impurities"][0]["Lambda"];
        assert_eq!(lam["theory"]["second_sonine"], json!(0.5));
        assert_eq!(
            lam["uniform_in_bulk"]["per_replica"],
            json!([false, true, true])
        );
        // a zero error cannot be combined: skipped with a note, not a panic
        assert!(c.notes.iter().any(|n| n.contains("thermal_conductivity")));
    }

    #[test]
    fn refuses_runs_that_are_not_replicas() {
        let e =
            combine_runs(&[run("a", 1, 0.4, 0.9), run("b", 2, 0.5, 0.8)], "measured").unwrap_err();
        assert!(
            e.contains("parameter alpha is 0.9 in a but 0.8 in b"),
            "{e}"
        );
        let e =
            combine_runs(&[run("a", 1, 0.4, 0.9), run("b", 1, 0.5, 0.9)], "measured").unwrap_err();
        assert!(e.contains("same seed 1"), "{e}");
        let e = combine_runs(&[run("a", 1, 0.4, 0.9)], "measured").unwrap_err();
        assert!(e.contains("at least 2"), "{e}");
    }

    #[test]
    fn groups_by_parameters_ignoring_seed() {
        let runs = [
            run("a", 1, 0.4, 0.9),
            run("b", 2, 0.5, 0.8),
            run("c", 3, 0.6, 0.9),
        ];
        assert_eq!(group(&runs), vec![vec![0, 2], vec![1]]);
    }

    #[test]
    fn seed_inside_setup_is_ignored() {
        let mk = |s: u64| json!({"setup": {"system": {"seed": s, "alpha": 0.9}}});
        assert_eq!(identity(&mk(1)), identity(&mk(2)));
    }
}
