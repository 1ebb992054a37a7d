//! Helpers shared by the `granseg dsmc run` integration tests (`dsmc_run.rs`,
//! `dsmc_enskog_run.rs`): the binary, scratch directories, a run that must not
//! panic, and the run's `summary.json`.

#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `granseg` binary under test.
pub fn granseg() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granseg"))
}

/// A fresh (removed if present) scratch directory `granseg-<prefix>-<tag>-<pid>`.
pub fn tmpdir(prefix: &str, tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("granseg-{prefix}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `granseg dsmc run --quiet <args> <extra>`; asserts only that it did not panic.
pub fn dsmc_run(args: &[&str], extra: &[&Path]) -> Output {
    let out = granseg()
        .args(["dsmc", "run", "--quiet"])
        .args(args)
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    out
}

/// `out`, after asserting that the command succeeded (its stderr otherwise).
pub fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The `summary.json` of the run directory `dir`.
pub fn summary(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// The run resumed in `b` (over `sessions` sessions) is the uninterrupted run `a`: the
/// same sampled blocks and profiles to the byte, the same measurements and steps.
pub fn assert_same_run(a: &Path, b: &Path, sessions: u64) {
    assert_eq!(
        std::fs::read(a.join("blocks.json")).unwrap(),
        std::fs::read(b.join("blocks.json")).unwrap(),
        "sampled blocks differ"
    );
    assert_eq!(
        std::fs::read(a.join("profiles.csv")).unwrap(),
        std::fs::read(b.join("profiles.csv")).unwrap()
    );
    let (sa, sb) = (summary(a), summary(b));
    assert_eq!(sa["measured"], sb["measured"]);
    assert_eq!(sa["analysis"], sb["analysis"]);
    assert_eq!(sb["run"]["sessions"], sessions);
    assert_eq!(sa["run"]["steps"], sb["run"]["steps"]);
}

/// The files of a finished run directory are all there.
pub fn assert_run_files(dir: &Path) {
    for f in [
        "config.toml",
        "profiles.csv",
        "summary.json",
        "checkpoint.json",
        "blocks.json",
    ] {
        assert!(dir.join(f).exists(), "{f} missing in {}", dir.display());
    }
}
