#![allow(clippy::needless_range_loop)]
//! Bad configurations: each gives an error naming the key, the value and what is allowed.

use granseg_dsmc::{Dsmc, DsmcConfig};

const GOOD: &str = r#"
version = 1
[system]
d = 3
particles = 20000
h = 20.0
temperature_ratio = 2.0
alpha = 0.9

[[impurity]]
mu = 2.0
omega = 1.0
alpha0 = 0.9
particles = 5000

[walls.lower]
kind = "thermal"
[walls.upper]
kind = "thermal"

[drive]
kind = "case_i"

[numerics]
dt = 0.05
cells = 60
"#;

#[test]
fn good_config_parses_validates_and_round_trips() {
    let c = DsmcConfig::from_toml(GOOD).unwrap();
    let d = c.validate().unwrap();
    assert_eq!(d.cells, 60);
    assert!(c.warnings().is_empty(), "{:?}", c.warnings());
    let text = toml::to_string(&c).unwrap();
    assert_eq!(DsmcConfig::from_toml(&text).unwrap(), c);
    assert!(Dsmc::new(&c, 1).is_ok());
}

/// (replace this, by that, expected fragments of the message)
const BAD: &[(&str, &str, &[&str])] = &[
    (
        "particles = 20000",
        "particles = 0",
        &["system.particles = 0", "from 2"],
    ),
    ("particles = 20000", "particles = -5", &["particles"]),
    (
        "alpha = 0.9",
        "alpha = 1.5",
        &["system.alpha = 1.5", "(0, 1]"],
    ),
    (
        "alpha = 0.9",
        "alpha = 0.0",
        &["system.alpha = 0", "(0, 1]"],
    ),
    (
        "alpha0 = 0.9",
        "alpha0 = -0.1",
        &["impurity[0].alpha0 = -0.1", "(0, 1]"],
    ),
    ("mu = 2.0", "mu = 0.0", &["impurity[0].mu = 0", "> 0"]),
    ("omega = 1.0", "omega = nan", &["impurity[0].omega = NaN"]),
    (
        "particles = 5000",
        "particles = 0",
        &["impurity[0].particles = 0", "from 1 to system.particles"],
    ),
    (
        "particles = 5000",
        "particles = 30000",
        &["impurity[0].particles = 30000"],
    ),
    (
        "h = 20.0",
        "h = 2.0",
        &["system.h = 2 mean free paths", "larger than 3"],
    ),
    ("h = 20.0", "h = -1.0", &["system.h = -1"]),
    (
        "cells = 60",
        "cells = 20000",
        &["system.particles = 20000", "at least 2 per cell"],
    ),
    ("cells = 60", "cells = 0", &["numerics.cells = 0"]),
    ("dt = 0.05", "dt = 0.0", &["numerics.dt = 0"]),
    (
        "temperature_ratio = 2.0",
        "temperature_ratio = -2.0",
        &["system.temperature_ratio = -2"],
    ),
    (
        "d = 3",
        "d = 4",
        &["system.d = 4", "2 (disks) or 3 (spheres)"],
    ),
    ("version = 1", "version = 2", &["version = 2"]),
    (
        "kind = \"case_i\"",
        "kind = \"case_ii\"\n[walls.lower]\nvelocity = 1.0",
        &["duplicate", "lower"],
    ),
    (
        "kind = \"case_i\"",
        "kind = \"elastic\"",
        &["system.alpha = 0.9", "elastic"],
    ),
    (
        "kind = \"case_i\"",
        "kind = \"case_iii\"",
        &["unknown variant", "case_iii"],
    ),
    (
        "dt = 0.05",
        "dt = 0.05\ntimestep = 3",
        &["unknown field", "timestep"],
    ),
    (
        "alpha = 0.9",
        "alpha = 0.9\nalpah0 = 1",
        &["unknown field", "alpah0"],
    ),
];

#[test]
fn bad_configs_name_key_value_and_range() {
    for (from, to, want) in BAD {
        assert!(GOOD.contains(from), "{from}");
        let text = GOOD.replacen(from, to, 1);
        let msg = match DsmcConfig::from_toml(&text) {
            Err(e) => e,
            Ok(c) => match Dsmc::new(&c, 1) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted: {to}"),
            },
        };
        for w in *want {
            assert!(msg.contains(w), "for {to:?}: message {msg:?} lacks {w:?}");
        }
    }
}

#[test]
fn case_ii_rejects_given_wall_speed() {
    let mut c = DsmcConfig::from_toml(GOOD).unwrap();
    c.drive.kind = granseg_dsmc::config::DriveKind::CaseIi;
    c.walls.upper.velocity = Some(2.0);
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("walls.upper.velocity = 2") && e.contains("case_ii"),
        "{e}"
    );
}

#[test]
fn under_resolution_warns() {
    let mut c = DsmcConfig::from_toml(GOOD).unwrap();
    c.numerics.cells = Some(10);
    c.numerics.dt = Some(0.5);
    let w = c.warnings().join("\n");
    assert!(
        w.contains("exceeds one mean free path") && w.contains("fifth of the mean free time"),
        "{w}"
    );
}
