//! End-to-end test of `granseg reproduce`'s machinery on one small recipe: theory curves,
//! a sweep through the run cache with a stand-in engine (a function returning a summary
//! with known numbers), figures, CSV and reports. Checks that the SVG is well-formed XML,
//! the PNG has a valid signature and IHDR with the figure's size, the CSV columns are the
//! recipe's, the report's numbers are those of the run summaries, and a rerun is served
//! from the cache.

use granseg::recipes::driver::{ReproduceOptions, reproduce};
use granseg::recipes::engine::{Engine, FnEngine};
use granseg::recipes::{Budget, Recipe};
use granseg::report::{csv_columns, fmt_num};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

const RECIPE: &str = r#"
version = 1
name = "mini"
title = "χ vs μ (test)"
[x]
quantity = "mu"
label = "μ = m₀/m"
scale = "log"
[y]
quantity = "chi"
label = "χ = T₀/T"
[[theory]]
label = "χ_II (Grad)"
quantity = "chi_II"
params = { d = 3, alpha = 0.9, alpha0 = 0.9, omega = 1.0 }
vary = { param = "mu", from = 0.5, to = 2.0, points = 9, spacing = "log" }
[[simulation]]
label = "stand-in engine"
engine = "dsmc"
measure = "chi"
x = "mu"
params = { d = 3, alpha = 0.9, case = "II" }
compare = ["chi_II"]
base = { system = { d = 3, particles = 1000, alpha = 0.9 }, drive = { kind = "case_ii" } }
species = { template = { omega = 1.0, alpha0 = 0.9, particles = 100 }, vary = { mu = [0.5, 2.0] } }
[simulation.budget.quick]
"system.particles" = 500
"#;

/// The stand-in engine's chi for an impurity of mass ratio `mu` (any known function).
fn fake_chi(mu: f64) -> (f64, f64) {
    (1.0 + 0.1 * mu.ln(), 0.01 + 0.001 * mu)
}

static CALLS: AtomicUsize = AtomicUsize::new(0);

fn engines() -> BTreeMap<String, Box<dyn Engine>> {
    let mut m: BTreeMap<String, Box<dyn Engine>> = BTreeMap::new();
    m.insert(
        "dsmc".into(),
        Box::new(FnEngine::new("dsmc", |cfg: &toml::Table, _dir: &Path| {
            CALLS.fetch_add(1, Ordering::SeqCst);
            let imps: Vec<serde_json::Value> = cfg["impurity"]
                .as_array()
                .unwrap()
                .iter()
                .map(|s| {
                    let (v, e) = fake_chi(s["mu"].as_float().unwrap());
                    serde_json::json!({ "chi": { "value": v, "error": e } })
                })
                .collect();
            Ok(serde_json::json!({ "impurities": imps }))
        })),
    );
    m
}

/// Minimal XML well-formedness: every tag closed in order, one root, no stray `<`.
fn check_xml(s: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = s.trim_start();
    if let Some(r) = rest.strip_prefix("<?xml") {
        rest = &r[r.find("?>").expect("unterminated XML declaration") + 2..];
    }
    let mut roots = 0;
    while let Some(i) = rest.find('<') {
        let text = &rest[..i];
        assert!(
            !text.contains('>') || stack.is_empty() && text.trim().is_empty(),
            "stray '>' in text {text:?}"
        );
        let end = rest[i..].find('>').expect("unterminated tag") + i;
        let tag = &rest[i + 1..end];
        assert!(!tag.contains('<'), "'<' inside tag {tag:?}");
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().expect("closing tag without opening");
            assert_eq!(open, name.trim(), "mismatched closing tag");
        } else if tag.starts_with('!') || tag.starts_with('?') {
        } else {
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &rest[end + 1..];
    }
    assert!(stack.is_empty(), "unclosed tags {stack:?}");
    assert_eq!(roots, 1, "exactly one root element");
}

/// PNG signature, IHDR chunk with the expected size and a valid CRC, IEND at the end.
fn check_png(b: &[u8], w: u32, h: u32) {
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&b[12..16], b"IHDR");
    let be = |o: usize| u32::from_be_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    assert_eq!(be(8), 13, "IHDR length");
    assert_eq!((be(16), be(20)), (w, h), "PNG size");
    // CRC-32 (ISO-HDLC) over chunk type + data.
    let mut crc = 0xffff_ffffu32;
    for &x in &b[12..29] {
        crc ^= x as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    assert_eq!(!crc, be(29), "IHDR CRC");
    assert_eq!(&b[b.len() - 8..b.len() - 4], b"IEND");
}

#[test]
fn small_recipe_end_to_end() {
    let recipe = Recipe::parse(RECIPE, "mini.toml").unwrap();
    let out = std::env::temp_dir().join(format!("granseg-reproduce-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ReproduceOptions {
        budget: Budget::Quick,
        jobs: 2,
        out: out.clone(),
        cache: out.join("runs"),
        theory_only: false,
        quiet: true,
        command: "test".into(),
    };
    let rep = reproduce(std::slice::from_ref(&recipe), &engines(), &opts).unwrap();
    assert_eq!(
        CALLS.load(Ordering::SeqCst),
        1,
        "one run (two species in one gas)"
    );
    let (fd, files) = &rep.figures[0];

    // SVG: well-formed, with the labels.
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    check_xml(&svg);
    assert!(svg.contains("χ_II (Grad)") && svg.contains("stand-in engine"));
    // PNG.
    check_png(
        &std::fs::read(&files.png).unwrap(),
        fd.figure.size.0,
        fd.figure.size.1,
    );

    // CSV: the recipe's columns; the simulation rows carry the summary numbers.
    let mut rdr = csv::Reader::from_path(&files.csv).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, csv_columns(&recipe));
    assert_eq!(&header[2..5], ["mu", "chi", "chi_err"]);
    let mut sim_rows = 0;
    let mut theory_rows = 0;
    for r in rdr.records() {
        let r = r.unwrap();
        let x: f64 = r[2].parse().unwrap();
        let y: f64 = r[3].parse().unwrap();
        match &r[1] {
            "simulation" => {
                let (v, e) = fake_chi(x);
                assert_eq!(y, v);
                assert_eq!(r[4].parse::<f64>().unwrap(), e);
                sim_rows += 1;
            }
            "theory" => {
                // Independent of the report: the theory crate's chi_II at the same point.
                let mech = granseg_core::Mechanics::new(3, 0.9, 0.9, x, 1.0).unwrap();
                let chi = granseg_theory::shear::impurity::temperature_ratio(&mech).unwrap();
                assert!((y - chi).abs() <= 1e-12 * chi, "{y} vs {chi}");
                theory_rows += 1;
            }
            k => panic!("unknown kind {k}"),
        }
    }
    assert_eq!((sim_rows, theory_rows), (2, 9));

    // Report: the table's numbers are the summaries', in both report files.
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    let html = std::fs::read_to_string(&rep.report_html).unwrap();
    assert_eq!(fd.table.len(), 2);
    for row in &fd.table {
        let m = row.sim.as_ref().unwrap();
        let mu = if row.params.contains("mu = 1/2") {
            0.5
        } else {
            2.0
        };
        assert_eq!((m.value, m.error), fake_chi(mu));
        let cell = format!("{} ± {}", fmt_num(m.value), fmt_num(m.error));
        assert!(md.contains(&cell), "report.md lacks {cell}");
        assert!(html.contains(&cell), "report.html lacks {cell}");
        let t = row.theory[0].theory.as_ref().unwrap();
        let dev = format!("{:+.1}", 100.0 * (m.value - t) / t);
        assert!(md.contains(&dev), "report.md lacks the deviation {dev}");
    }
    assert!(html.contains("data:image/png;base64,") && !html.contains("src=\"mini.png\""));

    // Rerun: served from the cache, same numbers.
    let rep2 = reproduce(std::slice::from_ref(&recipe), &engines(), &opts).unwrap();
    assert_eq!(CALLS.load(Ordering::SeqCst), 1, "rerun must not run again");
    assert!(rep2.outcomes.values().all(|o| o.cached));
    assert_eq!(rep2.figures[0].0.table, fd.table);
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn builtin_recipes_parse_and_expand() {
    let all = granseg::recipes::driver::builtin_recipes().unwrap();
    let names: Vec<&str> = all.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        ["fig2a", "fig2b", "fig3", "fig4", "fig5", "lambda_dilute"]
    );
    for b in [Budget::Quick, Budget::Paper] {
        let runs = granseg::recipes::driver::all_runs(&all, b).unwrap();
        assert!(runs.len() >= 20, "{}", runs.len());
    }
    // The repository's recipes/ are the built-in ones.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recipes");
    let from_dir = granseg::recipes::load_dir(&dir).unwrap();
    assert_eq!(from_dir, all);
}

const DSMC_RECIPE: &str = r#"
version = 1
name = "mini_dsmc"
title = "χ vs μ (short DSMC)"
[x]
quantity = "mu"
label = "μ"
scale = "log"
[y]
quantity = "chi"
label = "χ"
[[theory]]
label = "χ_II (Grad)"
quantity = "chi_II"
params = { d = 3, alpha = 0.9, alpha0 = 0.9, omega = 1.0 }
vary = { param = "mu", from = 0.5, to = 2.0, points = 5, spacing = "log" }
[[simulation]]
label = "DSMC"
engine = "dsmc"
measure = "chi"
x = "mu"
params = { d = 3, alpha = 0.9, case = "II" }
compare = ["chi_II"]
[simulation.base]
system = { d = 3, particles = 3000, h = 12.0, temperature_ratio = 2.0, alpha = 0.9 }
drive = { kind = "case_ii" }
sampling = { blocks = 3, block_time = 5.0, transient_min = 10.0, transient_max = 20.0 }
[simulation.species]
template = { omega = 1.0, alpha0 = 0.9, particles = 500 }
vary = { mu = [0.5, 2.0] }
"#;

/// A very short real DSMC run through `granseg dsmc run` (the binary under test): the
/// report's numbers are those of the run's own `summary.json`.
#[test]
fn short_dsmc_recipe_end_to_end() {
    let recipe = Recipe::parse(DSMC_RECIPE, "mini_dsmc.toml").unwrap();
    let out = std::env::temp_dir().join(format!("granseg-reproduce-dsmc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = ReproduceOptions {
        budget: Budget::Quick,
        jobs: 1,
        out: out.clone(),
        cache: out.join("runs"),
        theory_only: false,
        quiet: true,
        command: "test".into(),
    };
    let engines = granseg::recipes::engine::engines(env!("CARGO_BIN_EXE_granseg").into(), Some(1));
    let rep = reproduce(std::slice::from_ref(&recipe), &engines, &opts).unwrap();
    assert_eq!(rep.outcomes.len(), 1);
    let o = rep.outcomes.values().next().unwrap();
    assert!(o.summary.is_ok(), "{:?}", o.summary);
    let (fd, files) = &rep.figures[0];
    check_xml(&std::fs::read_to_string(&files.svg).unwrap());
    check_png(
        &std::fs::read(&files.png).unwrap(),
        fd.figure.size.0,
        fd.figure.size.1,
    );
    // The run's own summary, read from its directory.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.dir.join("summary.json")).unwrap())
            .unwrap();
    let md = std::fs::read_to_string(&rep.report_md).unwrap();
    assert_eq!(fd.table.len(), 2);
    for (k, row) in fd.table.iter().enumerate() {
        let chi = &summary["measured"]["impurities"][k]["chi"]["dsmc"];
        let m = row.sim.as_ref().unwrap();
        assert_eq!(m.value, chi["value"].as_f64().unwrap());
        assert_eq!(m.error, chi["error"].as_f64().unwrap());
        let cell = format!("{} ± {}", fmt_num(m.value), fmt_num(m.error));
        assert!(md.contains(&cell), "report.md lacks {cell}");
    }
    let mut rdr = csv::Reader::from_path(&files.csv).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header, csv_columns(&recipe));
    std::fs::remove_dir_all(&out).ok();
}
