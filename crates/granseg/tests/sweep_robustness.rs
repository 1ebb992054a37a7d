//! Robustness of `granseg reproduce` and the sweep runner: a failing run spoils only its own
//! points (the other figures are drawn and tabulated), an unknown figure name is a clear
//! input error (exit code 2, the valid names listed), and `--from-cache` redraws without
//! simulating anything.

use granseg::recipes::driver::{ReproduceOptions, reproduce};
use granseg::recipes::engine::{Engine, FnEngine};
use granseg::recipes::{Budget, Recipe};
use std::collections::BTreeMap;
use std::path::Path;

/// A recipe `name` with one chi series on the engine `engine` (two species, one run).
fn recipe(name: &str, engine: &str) -> Recipe {
    let text = format!(
        r#"
version = 1
name = "{name}"
title = "{name}"
[x]
quantity = "mu"
label = "μ"
scale = "log"
[y]
quantity = "chi"
label = "χ"
[[theory]]
label = "χ_II"
quantity = "chi_II"
params = {{ d = 3, alpha = 0.9, alpha0 = 0.9, omega = 1.0 }}
vary = {{ param = "mu", from = 0.5, to = 2.0, points = 3, spacing = "log" }}
[[simulation]]
label = "sim"
engine = "{engine}"
measure = "chi"
x = "mu"
params = {{ d = 3, alpha = 0.9, case = "II" }}
compare = ["chi_II"]
base = {{ system = {{ d = 3, particles = 100, alpha = 0.9 }}, tag = "{name}" }}
species = {{ template = {{ omega = 1.0, alpha0 = 0.9 }}, vary = {{ mu = [0.5, 2.0] }} }}
"#
    );
    Recipe::parse(&text, &format!("{name}.toml")).unwrap()
}

#[test]
fn a_failing_run_does_not_stop_the_other_figures() {
    let mut engines: BTreeMap<String, Box<dyn Engine>> = BTreeMap::new();
    engines.insert(
        "dsmc".into(),
        Box::new(FnEngine::new("dsmc", |cfg: &toml::Table, _d: &Path| {
            let n = cfg["impurity"].as_array().map_or(0, |a| a.len());
            let imp: Vec<_> = (0..n)
                .map(|i| serde_json::json!({ "chi": { "value": 1.0 + i as f64, "error": 0.01 } }))
                .collect();
            Ok(serde_json::json!({ "impurities": imp }))
        })),
    );
    engines.insert(
        "md".into(),
        Box::new(FnEngine::new("md", |_c: &toml::Table, _d: &Path| {
            anyhow::bail!("engine exploded on purpose")
        })),
    );
    let out = std::env::temp_dir().join(format!("granseg-robust-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let recipes = [recipe("broken", "md"), recipe("fine", "dsmc")];
    let opts = ReproduceOptions::new(Budget::Quick, 2, out.clone());
    let rep = reproduce(&recipes, &engines, &opts).unwrap();
    assert_eq!(rep.figures.len(), 2);
    let (broken, bf) = &rep.figures[0];
    let (fine, ff) = &rep.figures[1];
    // Both figures are written.
    for f in [bf, ff] {
        assert!(f.svg.exists() && f.png.exists() && f.csv.exists());
    }
    // The failed run's points say why; the other figure has its numbers.
    assert!(broken.table.iter().all(|r| {
        r.sim
            .as_ref()
            .is_err_and(|e| e.contains("engine exploded on purpose"))
    }));
    assert!(fine.table.iter().all(|r| r.sim.is_ok()));
    assert_eq!(
        broken.figure.lines.len(),
        1,
        "the theory line is still drawn"
    );
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    assert!(md.contains("1 failed") && md.contains("engine exploded on purpose"));
    std::fs::remove_dir_all(&out).ok();
}

fn granseg(args: &[&str], cwd: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

#[test]
fn unknown_figure_is_a_clear_input_error() {
    let dir = std::env::temp_dir().join(format!("granseg-unknown-fig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = granseg(&["reproduce", "fig2a", "fig9", "--dry-run"], &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown figure `fig9`"), "{err}");
    let builtin = granseg::recipes::driver::BUILTIN.iter().map(|(n, _)| *n);
    for name in builtin.chain(["all"]) {
        assert!(err.contains(name), "the message lists {name}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn from_cache_redraws_without_simulating() {
    let dir = std::env::temp_dir().join(format!("granseg-from-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let t0 = std::time::Instant::now();
    let out = granseg(&["reproduce", "fig2a", "--from-cache", "--out", "o"], &dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(t0.elapsed().as_secs() < 60, "nothing may be simulated");
    let md = std::fs::read_to_string(dir.join("o/report.md")).unwrap();
    assert!(md.contains("not in the run cache"), "{md}");
    assert!(dir.join("o/fig2a.png").exists());
    // No run directory holds a started simulation.
    for e in std::fs::read_dir(dir.join("o/runs")).unwrap().flatten() {
        assert!(!e.path().join("input.toml").exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}
