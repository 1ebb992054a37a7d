//! `granseg dsmc run`: run directory, summary, refusal to overwrite, and
//! interrupt + resume giving the same numbers as an uninterrupted run (also
//! with a different thread count).

mod common;

use common::{granseg, ok, summary};
use std::path::{Path, PathBuf};
use std::process::Command;

fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/configs/good")
        .join(name)
}

fn tmpdir(tag: &str) -> PathBuf {
    common::tmpdir("run", tag)
}

fn run(args: &[&str], extra: &[&Path]) -> std::process::Output {
    common::dsmc_run(args, extra)
}

#[test]
fn interrupted_then_resumed_equals_uninterrupted() {
    let cfg = config("case1_small.toml");
    let a = tmpdir("a");
    let b = tmpdir("b");
    ok(run(&["--threads", "1", "--out"], &[&a, &cfg]));
    // Interrupt inside the transient (400 steps), then inside the sampling
    // blocks, then let it finish; with two threads.
    let out = ok(run(
        &["--threads", "2", "--interrupt-after-steps", "150", "--out"],
        &[&b, &cfg],
    ));
    let _ = out;
    assert!(b.join("checkpoint.json").exists() && !b.join("summary.json").exists());
    ok(run(&["--interrupt-after-steps", "420", "--resume"], &[&b]));
    assert!(!b.join("summary.json").exists());
    ok(run(&["--threads", "2", "--resume"], &[&b]));
    common::assert_same_run(&a, &b, 3);
    for d in [a, b] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn run_directory_holds_config_profiles_summary_and_checkpoint() {
    let cfg = config("case2_small.toml");
    let d = tmpdir("layout");
    ok(run(&["--seed", "7", "--out"], &[&d, &cfg]));
    common::assert_run_files(&d);
    // The effective config records the seed and re-validates.
    let eff = std::fs::read_to_string(d.join("config.toml")).unwrap();
    assert!(eff.contains("seed = 7"), "{eff}");
    ok(granseg()
        .args(["dsmc", "check"])
        .arg(d.join("config.toml"))
        .output()
        .unwrap());
    // profiles.csv: y, then each field with its error.
    let csv = std::fs::read_to_string(d.join("profiles.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[0], "y");
    for f in [
        "n",
        "n_err",
        "T",
        "T_err",
        "qy",
        "qy_err",
        "n0[0]",
        "T0[0]_err",
    ] {
        assert!(header.contains(&f), "{f} not in {header:?}");
    }
    assert_eq!(csv.lines().count(), 1 + 24);
    let s = summary(&d);
    assert_eq!(s["seed"], 7);
    assert_eq!(s["engine"], "dsmc");
    assert!(s["granseg_version"].is_string());
    assert!(s["warnings"].is_array());
    // Case II: the wall speeds were found by feedback and are antisymmetric.
    let w = &s["wall_speeds"];
    assert_eq!(w["found_by_feedback"], true);
    let (lo, up) = (w["lower"].as_f64().unwrap(), w["upper"].as_f64().unwrap());
    assert!(up > 0.0 && lo == -up, "{w}");
    // Measured values with errors, the theory beside them.
    let imp = &s["measured"]["impurities"][0];
    for q in ["Lambda", "chi"] {
        let e = &imp[q]["dsmc"];
        assert!(e["value"].as_f64().unwrap().is_finite(), "{q}: {e}");
        assert!(e["error"].as_f64().unwrap() > 0.0, "{q}: {e}");
    }
    assert!(imp["chi"]["theory"]["chi_II"].is_number(), "{imp}");
    // Case II: the anisotropy estimate Lambda_2nd / P0*_yy beside the isotropic levels
    let th = &imp["Lambda"]["theory"];
    let (l2, p0) = (
        th["second_sonine"].as_f64().unwrap(),
        th["impurity_normal_stress_P0yy_grad"].as_f64().unwrap(),
    );
    assert!(
        (th["second_sonine_over_P0yy"].as_f64().unwrap() - l2 / p0).abs() < 1e-12,
        "{th}"
    );
    assert!(
        s["measured"]["shear_rate_a_star"]["dsmc"]["value"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    let r = &s["run"];
    assert!(
        r["collisions"].as_u64().unwrap() > 0 && r["collisions_per_second"].as_f64().unwrap() > 0.0
    );
    // A second run into the same directory is refused (input error) unless --force.
    let out = run(&["--out"], &[&d, &cfg]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn resume_of_a_directory_without_checkpoint_is_an_input_error() {
    let d = tmpdir("empty");
    std::fs::create_dir_all(&d).unwrap();
    let out = run(&["--resume"], &[&d]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no checkpoint.json"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn ctrl_c_writes_a_checkpoint_and_the_run_resumes() {
    let cfg = config("case1_small.toml");
    let d = tmpdir("sigint");
    let child = granseg()
        .args(["dsmc", "run", "--quiet", "--out"])
        .arg(&d)
        .arg(&cfg)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // config.toml is written after the handler is installed.
    let t0 = std::time::Instant::now();
    while !d.join("config.toml").exists() && t0.elapsed().as_secs() < 30 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    if d.join("summary.json").exists() {
        // The run was faster than the signal: nothing to resume.
        std::fs::remove_dir_all(&d).unwrap();
        return;
    }
    assert!(
        stderr.contains("interrupted at step") && stderr.contains("--resume"),
        "{stderr}"
    );
    assert!(d.join("checkpoint.json").exists());
    ok(run(&["--resume"], &[&d]));
    assert!(d.join("summary.json").exists());
    assert_eq!(summary(&d)["run"]["sessions"], 2);
    std::fs::remove_dir_all(&d).unwrap();
}
