//! `granseg dsmc run` with `system.collision_model = "enskog"`: a small Case I
//! slab at phi = 0.1 end to end (run directory, summary with the Enskog theory
//! and the collisional transfer), interrupt + resume giving bit-identical
//! blocks (also with another thread count), and the warning of an
//! under-resolved non-local step. The bad Enskog configs are in the corpus
//! (`configs/bad/enskog_*.toml`, checked by `dsmc_configs.rs`).

mod common;

use common::{granseg, ok, summary};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn config() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/configs/good/enskog_small.toml")
}

fn tmpdir(tag: &str) -> PathBuf {
    common::tmpdir("enskog", tag)
}

fn run(args: &[&str], extra: &[&Path]) -> std::process::Output {
    ok(common::dsmc_run(args, extra))
}

fn est(v: &Value) -> (f64, f64) {
    (v["value"].as_f64().unwrap(), v["error"].as_f64().unwrap())
}

#[test]
fn enskog_run_end_to_end_and_resume_is_bit_identical() {
    let cfg = config();
    let a = tmpdir("a");
    let b = tmpdir("b");
    run(&["--threads", "1", "--out"], &[&a, &cfg]);
    common::assert_run_files(&a);
    let cp: Value =
        serde_json::from_slice(&std::fs::read(a.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(cp["engine"], "dsmc-enskog");
    let csv = std::fs::read_to_string(a.join("profiles.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for f in [
        "pyy_kinetic",
        "pyy_collisional_err",
        "qy_collisional",
        "chi",
        "n0[0]",
    ] {
        assert!(header.split(',').any(|h| h == f), "{f} not in {header}");
    }
    let s = summary(&a);
    assert_eq!(s["engine"], "dsmc");
    let p = &s["parameters"];
    assert_eq!(p["collision_model"], "enskog");
    assert!((p["volume_fraction_phi"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    // The Enskog theory at phi = 0.1 beside the measurement.
    let imp = &s["measured"]["impurities"][0];
    assert!(imp["chi"]["theory"]["chi_I"].is_number(), "{imp}");
    assert!(
        imp["Lambda"]["theory"]["second_sonine"].is_number(),
        "{imp}"
    );
    let (chi, chi_err) = est(&imp["chi"]["dsmc"]);
    assert!(chi.is_finite() && chi_err > 0.0);
    // Collisional transfer: the total P_yy against the Enskog equation of state
    // with the Carnahan-Starling contact value, cell by cell (an independent
    // formula, granseg_theory::gas::contact), and the collisional/kinetic ratio.
    let c = &s["measured"]["collisional_transfer"];
    let (r, re) = est(&c["Pyy_over_enskog_eos"]);
    assert!(re > 0.0 && (r - 1.0).abs() < 4.0 * re + 0.01, "{c}");
    let (ck, cke) = est(&c["collisional_over_kinetic"]["dsmc"]);
    let th = c["collisional_over_kinetic"]["theory"].as_f64().unwrap();
    assert!(
        (ck - th).abs() < 4.0 * cke + 0.02 * th,
        "{ck} +- {cke} vs {th}"
    );
    assert!(
        s["run"]["counters"]["impurity_collisions"]
            .as_u64()
            .unwrap()
            > 0
    );

    // Interrupted in the transient (800 steps: transient_max = 40 mean free
    // times), then inside the sampling blocks, resumed with two threads: the
    // same blocks, bit for bit.
    run(
        &["--threads", "2", "--interrupt-after-steps", "500", "--out"],
        &[&b, &cfg],
    );
    assert!(b.join("checkpoint.json").exists() && !b.join("summary.json").exists());
    run(&["--interrupt-after-steps", "500", "--resume"], &[&b]);
    assert!(!b.join("summary.json").exists());
    let cp: Value =
        serde_json::from_slice(&std::fs::read(b.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(
        cp["driver"]["phase"], "sampling",
        "not interrupted inside the blocks"
    );
    run(&["--threads", "2", "--resume"], &[&b]);
    common::assert_same_run(&a, &b, 3);
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn wide_cells_warn_that_the_non_local_step_is_under_resolved() {
    let text = std::fs::read_to_string(config())
        .unwrap()
        .replace("[sampling]", "[numerics]\ncells = 4\n\n[sampling]");
    let tmp = std::env::temp_dir().join(format!("granseg-enskog-wide-{}.toml", std::process::id()));
    std::fs::write(&tmp, text).unwrap();
    let out = granseg()
        .args(["dsmc", "check"])
        .arg(&tmp)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: numerics.cells = 4")
            && stderr.contains("exceeds a particle diameter")
            && stderr.contains("under-resolved"),
        "{stderr}"
    );
    std::fs::remove_file(&tmp).unwrap();
}

#[test]
fn phi_and_density_give_the_same_run() {
    // system.phi with h (dilute mean free paths) is the same gas as
    // system.density with h_sigma = h lambda(n): same effective cells and numbers.
    let base = std::fs::read_to_string(config()).unwrap();
    let n = 0.1 / (std::f64::consts::PI / 6.0);
    let lam = 1.0 / (2f64.sqrt() * std::f64::consts::PI * n);
    let dens = base.replace(
        "h = 8.0\nphi = 0.1",
        &format!("h_sigma = {}\ndensity = {n}", 8.0 * lam),
    );
    assert_ne!(dens, base);
    let tmp = std::env::temp_dir().join(format!("granseg-enskog-dens-{}.toml", std::process::id()));
    std::fs::write(&tmp, dens).unwrap();
    let (a, b) = (tmpdir("phi"), tmpdir("dens"));
    let short = ["--interrupt-after-steps", "300", "--out"];
    run(&short, &[&a, &config()]);
    run(&short, &[&b, &tmp]);
    let state = |d: &Path| -> Value {
        let cp: Value =
            serde_json::from_slice(&std::fs::read(d.join("checkpoint.json")).unwrap()).unwrap();
        cp["state"]["gas"].clone()
    };
    assert_eq!(state(&a), state(&b));
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
    std::fs::remove_file(&tmp).unwrap();
}
