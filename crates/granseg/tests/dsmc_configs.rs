//! The config corpus of `granseg dsmc`: every bad config in `configs/bad/`
//! exits with code 2 and a message containing each line of its `.expected`
//! sidecar (the key, the value, what is allowed), never a panic; every good
//! config in `configs/good/` and the example configs at the repo root parse
//! and validate, and their effective config is a fixed point.

use std::path::{Path, PathBuf};
use std::process::Command;

fn granseg() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granseg"))
}

fn corpus(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/configs")
        .join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn bad_configs_exit_2_with_the_expected_message() {
    let bad = corpus("bad");
    assert!(bad.len() >= 30, "corpus too small: {}", bad.len());
    let mut failures = Vec::new();
    for path in &bad {
        let expected = std::fs::read_to_string(path.with_extension("expected"))
            .unwrap_or_else(|_| panic!("{} has no .expected sidecar", path.display()));
        let out = granseg()
            .args(["dsmc", "check"])
            .arg(path)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let name = path.file_name().unwrap().to_string_lossy();
        if out.status.code() != Some(2) {
            failures.push(format!(
                "{name}: exit {:?}, stderr: {stderr}",
                out.status.code()
            ));
        }
        if stderr.contains("panicked") {
            failures.push(format!("{name}: panic: {stderr}"));
        }
        for frag in expected.lines().filter(|l| !l.trim().is_empty()) {
            if !stderr.contains(frag) {
                failures.push(format!("{name}: message lacks `{frag}`: {stderr}"));
            }
        }
        // `run` rejects it the same way, before creating anything.
        let tmp = std::env::temp_dir().join(format!("granseg-bad-{}-{name}", std::process::id()));
        let out = granseg()
            .args(["dsmc", "run", "--quiet", "--out"])
            .arg(&tmp)
            .arg(path)
            .output()
            .unwrap();
        if out.status.code() != Some(2) || tmp.join("checkpoint.json").exists() {
            failures.push(format!("{name}: `run` exit {:?}", out.status.code()));
        }
        let _ = std::fs::remove_dir_all(&tmp);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn good_configs_validate_and_their_effective_config_is_a_fixed_point() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut good = corpus("good");
    for f in ["case1.toml", "case2.toml", "fourier.toml"] {
        good.push(root.join(f));
    }
    let tmp = std::env::temp_dir().join(format!("granseg-good-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for path in &good {
        let out = granseg()
            .args(["dsmc", "check"])
            .arg(path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let eff = tmp.join("eff.toml");
        std::fs::write(&eff, &out.stdout).unwrap();
        let again = granseg()
            .args(["dsmc", "check"])
            .arg(&eff)
            .output()
            .unwrap();
        assert!(
            again.status.success(),
            "{}",
            String::from_utf8_lossy(&again.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&again.stdout),
            String::from_utf8_lossy(&out.stdout),
            "{}: effective config is not a fixed point",
            path.display()
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn under_resolution_warns_but_runs() {
    let tmp = std::env::temp_dir().join(format!("granseg-warn-{}.toml", std::process::id()));
    std::fs::write(
        &tmp,
        "version = 1\n[system]\nd = 3\nparticles = 150\nh = 20.0\n[numerics]\ndt = 0.3\ncells = 10\n",
    )
    .unwrap();
    let out = granseg()
        .args(["dsmc", "check"])
        .arg(&tmp)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    for frag in [
        "warning: numerics.cells = 10",
        "exceeds one mean free path",
        "warning: numerics.dt = 0.3",
        "a fifth of the mean free time",
        "particles per cell",
    ] {
        assert!(stderr.contains(frag), "lacks `{frag}`: {stderr}");
    }
    std::fs::remove_file(&tmp).unwrap();
}
