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

/// `system.phi` and `system.collision_model`: the density follows the
/// module-doc table, `phi` and `density` exclude each other, `phi` lies in
/// `(0, 0.5)` for spheres and `(0, 0.65)` for disks, and an Enskog run needs a
/// physical density and a drive it supports.
#[test]
fn volume_fraction_and_collision_model() {
    use granseg_dsmc::config::CollisionModel;
    use granseg_dsmc::enskog::{particle_volume, validate};
    use granseg_dsmc::units::mean_free_path;
    let with = |extra: &str| {
        let t = GOOD.replacen(
            "alpha = 0.9\n",
            &format!("alpha = 0.9\ncollision_model = \"enskog\"\n{extra}\n"),
            1,
        );
        DsmcConfig::from_toml(&t).unwrap()
    };
    // h in (dilute) mean free paths at the density of phi.
    let c = with("phi = 0.1");
    assert_eq!(c.system.collision_model, CollisionModel::Enskog);
    let dv = c.validate().unwrap();
    let n = 0.1 / particle_volume(3);
    assert!((dv.density - n).abs() < 1e-12 * n);
    assert!((dv.h - 20.0 * mean_free_path(3, n)).abs() < 1e-9);
    assert!((c.volume_fraction().unwrap() - 0.1).abs() < 1e-15);
    // The physical form is what the Enskog engine takes, with the same numbers.
    let p = c.with_physical_density().unwrap();
    let (dp, phi) = validate(&p).unwrap();
    assert!((phi - 0.1).abs() < 1e-12);
    assert_eq!((dp.cells, dp.h, dp.density), (dv.cells, dv.h, dv.density));
    // h_sigma with phi.
    let c = with("phi = 0.2").clone();
    let mut c2 = c.clone();
    c2.system.h = None;
    c2.system.h_sigma = Some(25.0);
    let dv = c2.validate().unwrap();
    assert!((dv.h - 25.0).abs() < 1e-15);
    assert!((dv.density - 0.2 / particle_volume(3)).abs() < 1e-12);
    // Errors: key, value, range.
    let bad: &[(&str, &[&str])] = &[
        ("phi = 0.5", &["system.phi = 0.5", "(0, 0.5)", "d = 3"]),
        ("phi = 0.0", &["system.phi = 0", "(0, 0.5)"]),
        ("phi = -0.1", &["system.phi = -0.1"]),
        ("phi = nan", &["system.phi = NaN"]),
        ("", &["system.phi = none", "enskog"]),
    ];
    for (extra, want) in bad {
        let e = with(extra).validate().unwrap_err().to_string();
        for w in *want {
            assert!(e.contains(w), "{extra}: {e} lacks {w}");
        }
    }
    let mut c = with("phi = 0.1");
    c.system.d = 2;
    assert!(c.validate().is_ok());
    c.system.phi = Some(0.7);
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("system.phi = 0.7") && e.contains("(0, 0.65)") && e.contains("d = 2"),
        "{e}"
    );
    let mut c = with("phi = 0.1");
    c.system.h = None;
    c.system.h_sigma = Some(20.0);
    c.system.density = Some(1.2);
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("system.phi = 0.1") && e.contains("density"),
        "{e}"
    );
    c.system.phi = None;
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("system.density = 1.2") && e.contains("phi = 0.628"),
        "{e}"
    );
    let mut c = with("phi = 0.1");
    c.drive.kind = granseg_dsmc::config::DriveKind::CaseIi;
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("drive.kind") && e.contains("enskog"), "{e}");
    // The Boltzmann model accepts phi (it only sets the density unit) and warns.
    let mut c = with("phi = 0.1");
    c.system.collision_model = CollisionModel::Boltzmann;
    assert!(c.validate().is_ok());
    assert!(
        c.warnings().join("\n").contains("no excluded volume"),
        "{:?}",
        c.warnings()
    );
    // Unknown keys are still rejected, and the model name is checked.
    let t = GOOD.replacen(
        "alpha = 0.9\n",
        "alpha = 0.9\ncollision_model = \"bgk\"\n",
        1,
    );
    let e = DsmcConfig::from_toml(&t).unwrap_err();
    assert!(e.contains("unknown variant") && e.contains("bgk"), "{e}");
    let t = GOOD.replacen("alpha = 0.9\n", "alpha = 0.9\nvolume_fraction = 0.1\n", 1);
    assert!(
        DsmcConfig::from_toml(&t)
            .unwrap_err()
            .contains("volume_fraction")
    );
}

/// `EnskogProposal` from its config name (environment switches): the same
/// names as `numerics.enskog_proposal` in a TOML config, and an error naming
/// the key and the valid names otherwise.
#[test]
fn enskog_proposal_parses_its_config_names() {
    use granseg_dsmc::config::EnskogProposal;
    for name in ["auto", "uniform", "binned", "split"] {
        let p: EnskogProposal = name.parse().unwrap();
        let toml_value: EnskogProposal = toml::from_str::<toml::Table>(&format!("p = \"{name}\""))
            .unwrap()
            .get("p")
            .unwrap()
            .clone()
            .try_into()
            .unwrap();
        assert_eq!(p, toml_value, "{name}");
    }
    let e = "Binned".parse::<EnskogProposal>().unwrap_err().to_string();
    assert!(
        e.contains("numerics.enskog_proposal") && e.contains("\"split\""),
        "{e}"
    );
}
