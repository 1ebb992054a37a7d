//! `granseg analyse replicas` end to end on real run directories (three small Case I DSMC
//! replicas and one run with other parameters): the combination against the replica values
//! computed here, its JSON, `--group`, input errors (exit 2, the culprit named).

mod common;

use common::{dsmc_run, granseg, ok, summary};
use std::path::Path;

#[test]
fn replicas_of_dsmc_runs_are_combined_and_non_replicas_refused() {
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/configs/good/case1_small.toml");
    let dir = common::tmpdir("analyse", "replicas");
    std::fs::create_dir_all(&dir).unwrap();
    // the fourth run differs in alpha
    let other = dir.join("alpha08.toml");
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(
        &other,
        text.replace("alpha = 0.9\n\n[[impurity]]", "alpha = 0.8\n\n[[impurity]]"),
    )
    .unwrap();
    let mut runs = Vec::new();
    for (name, seed, c) in [
        ("a", "1", &cfg),
        ("b", "2", &cfg),
        ("c", "3", &cfg),
        ("d", "4", &other),
    ] {
        let out = dir.join(name);
        ok(dsmc_run(&["--seed", seed, "--out"], &[&out, c]));
        runs.push(out);
    }
    assert_ne!(
        summary(&runs[3])["parameters"]["alpha"],
        summary(&runs[0])["parameters"]["alpha"]
    );
    let json = dir.join("combined.json");
    let o = ok(granseg()
        .args(["analyse", "replicas"])
        .args(&runs[..3])
        .arg("--out")
        .arg(&json)
        .output()
        .unwrap());
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("3 replicas"), "{table}");
    let c: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(c["kind"], "replica_combination");
    assert_eq!(c["engine"], "dsmc");
    assert_eq!(c["replicas"].as_array().unwrap().len(), 3);
    // the combined chi of species 0: mean and replica standard error of the three values
    let values: Vec<f64> = runs[..3]
        .iter()
        .map(|r| {
            summary(r)["measured"]["impurities"][0]["chi"]["dsmc"]["value"]
                .as_f64()
                .unwrap()
        })
        .collect();
    let mean = values.iter().sum::<f64>() / 3.0;
    let ss: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
    let chi = &c["quantities"]["impurities"][0]["chi"];
    assert!((chi["dsmc"]["mean"]["value"].as_f64().unwrap() - mean).abs() < 1e-12);
    assert!((chi["dsmc"]["mean"]["error"].as_f64().unwrap() - (ss / 6.0).sqrt()).abs() < 1e-12);
    // theory values, equal in every replica, are carried through
    assert_eq!(
        chi["theory"],
        summary(&runs[0])["measured"]["impurities"][0]["chi"]["theory"]
    );
    // a run with other parameters is refused, the parameter named; --group sets it apart
    let o = granseg()
        .args(["analyse", "replicas"])
        .args(&runs)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("alpha") && err.contains("--group"), "{err}");
    let o = ok(granseg()
        .args(["analyse", "replicas", "--group", "--format", "csv"])
        .args(&runs)
        .output()
        .unwrap());
    assert!(String::from_utf8_lossy(&o.stderr).contains("has no replica"));
    // a missing run directory: exit 2, the file named
    let o = granseg()
        .args(["analyse", "replicas"])
        .arg(&runs[0])
        .arg(dir.join("nowhere"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere"));
    let _ = std::fs::remove_dir_all(&dir);
}
