//! `granseg md run` end to end: run directory, summary, resume, input errors (exit 2).

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_granseg"))
}

const CONFIG: &str = r#"
[system]
d = 2
n = 300
phi = 0.1
alpha = 0.9
seed = 5

[[impurity]]
mu = 2.0
omega = 1.0
alpha0 = 0.9
number = 10

[drive]
kind = "white_noise"

[sampling]
slabs = 4
transient = 5
block_time = 5
blocks = 2
"#;

#[test]
fn md_run_writes_a_run_directory_and_rejects_bad_input() {
    let dir = std::env::temp_dir().join(format!("granseg-md-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("box.toml");
    std::fs::write(&cfg, CONFIG).unwrap();
    let out = dir.join("run");
    let st = bin()
        .args(["md", "run"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(st.success());
    for f in [
        "config.toml",
        "checkpoint.json",
        "blocks.json",
        "profiles.csv",
        "summary.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["finished"], true);
    assert!(summary["counters"]["collisions"].as_u64().unwrap() > 0);
    // a second run into the same directory is refused (exit 2)
    let st = bin()
        .args(["md", "run"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(2));
    // bad value and unknown key: exit 2 with the key named
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        CONFIG.replace("alpha = 0.9\nseed", "alpha = 1.5\nseed"),
    )
    .unwrap();
    let o = bin().args(["md", "check"]).arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("system.alpha = 1.5"));
    std::fs::write(&bad, CONFIG.replace("slabs = 4", "slab = 4")).unwrap();
    let o = bin().args(["md", "check"]).arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("slab"));
    std::fs::remove_dir_all(&dir).unwrap();
}
