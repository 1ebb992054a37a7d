//! Integration tests of `granseg theory`: run the built binary, check exit codes,
//! error messages, and that CSV/JSON output parses with the documented column names.

use std::process::{Command, Output};

fn granseg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_granseg"))
        .args(args)
        .output()
        .expect("the granseg binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Parse CSV output into (header, rows).
fn csv(o: &Output) -> (Vec<String>, Vec<Vec<String>>) {
    let text = stdout(o);
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(str::to_string)
        .collect::<Vec<_>>();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .collect::<Vec<_>>();
    for r in &rows {
        assert_eq!(r.len(), header.len(), "ragged CSV:\n{text}");
    }
    (header, rows)
}

fn json(o: &Output) -> Vec<serde_json::Map<String, serde_json::Value>> {
    let v: serde_json::Value = serde_json::from_str(&stdout(o))
        .unwrap_or_else(|e| panic!("invalid JSON ({e}):\n{}", stdout(o)));
    v.as_array()
        .expect("a JSON array")
        .iter()
        .map(|r| r.as_object().expect("records are objects").clone())
        .collect()
}

/// Assert an input error: exit code 2, a message with all the `needles`, no panic.
fn assert_input_error(args: &[&str], needles: &[&str]) {
    let o = granseg(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: stderr:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' not in stderr:\n{err}");
    }
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{args:?} panicked:\n{err}"
    );
}

#[test]
fn help_lists_every_quantity() {
    let o = granseg(&["theory", "--help"]);
    assert!(o.status.success());
    let h = stdout(&o);
    for q in [
        "paper",
        "zeta",
        "a2",
        "eta",
        "lambda",
        "mu-coefficient",
        "shear",
        "zeta0",
        "chi",
        "diffusion",
        "lambda-factor",
        "marginal",
    ] {
        assert!(
            h.lines().any(|l| l.trim_start().starts_with(q)),
            "{q} missing in help:\n{h}"
        );
    }
}

#[test]
fn zeta_csv_has_inputs_and_results() {
    let o = granseg(&[
        "theory", "zeta", "--dim", "2,3", "--alpha", "0.5:1:6", "--format", "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&o);
    assert_eq!(
        h,
        [
            "d",
            "alpha",
            "state",
            "a2",
            "zeta_star",
            "zeta_star_maxwell"
        ]
    );
    assert_eq!(rows.len(), 12);
    // elastic rows: zeta* = 0 exactly
    for r in rows.iter().filter(|r| r[1] == "1") {
        assert_eq!(r[4].parse::<f64>().unwrap(), 0.0);
    }
}

#[test]
fn a2_json_records() {
    let o = granseg(&[
        "theory", "a2", "--state", "hcs", "--alpha", "0.5,0.9", "--format", "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recs = json(&o);
    assert_eq!(recs.len(), 2);
    for r in &recs {
        assert_eq!(r["d"], 3);
        assert_eq!(r["state"], "hcs");
        assert!(r["a2"].is_f64());
    }
    // HCS, d = 3, alpha = 0.5: 16(0.5)(0.5)/(9 + 72 - 0.5*17 + 30*0.25*0.5) = 4/76.25
    let a2 = recs[0]["a2"].as_f64().unwrap();
    assert!((a2 - 4.0 / 76.25).abs() < 1e-14, "{a2}");
}

#[test]
fn ns_coefficients_are_elastic_at_alpha_one() {
    for (q, col) in [
        ("eta", "eta_star"),
        ("lambda", "lambda_star_I"),
        ("mu-coefficient", "mu_star"),
    ] {
        let o = granseg(&[
            "theory", q, "--dim", "2,3", "--alpha", "1", "--format", "json",
        ]);
        assert!(o.status.success(), "{q}: {}", stderr(&o));
        for r in json(&o) {
            let x = r[col]
                .as_f64()
                .unwrap_or_else(|| panic!("{q}: {col} missing: {r:?}"));
            let want = if col == "mu_star" { 0.0 } else { 1.0 };
            assert!((x - want).abs() < 1e-14, "{q} {col} = {x}");
        }
    }
}

#[test]
fn aligned_table_is_aligned() {
    let o = granseg(&["theory", "zeta", "--alpha", "0.5,0.75,1"]);
    assert!(o.status.success());
    let text = stdout(&o);
    let lines: Vec<&str> = text.lines().collect();
    // title, "with d = 3, state = white_noise", header, rule, 3 rows
    assert!(lines[1].starts_with("with d = 3"), "{text}");
    let r = lines
        .iter()
        .position(|l| !l.is_empty() && l.chars().all(|c| c == '-' || c == ' '))
        .expect("a rule line");
    let rule = lines[r];
    assert_eq!(lines[r - 1].len(), rule.len(), "{text}");
    assert!(lines[r - 1].trim_start().starts_with("alpha"), "{text}");
    for row in &lines[r + 1..r + 4] {
        assert_eq!(row.len(), rule.len(), "{text}");
    }
}

#[test]
fn bad_restitution_names_parameter_value_and_range() {
    assert_input_error(
        &["theory", "zeta", "--alpha", "1.2"],
        &["alpha", "1.2", "(0, 1]"],
    );
    assert_input_error(&["theory", "a2", "--alpha", "0"], &["alpha = 0", "(0, 1]"]);
    assert_input_error(
        &["theory", "chi", "--alpha0", "-0.5"],
        &["alpha0 = -0.5", "(0, 1]"],
    );
}

#[test]
fn bad_mass_and_diameter_ratios() {
    assert_input_error(
        &["theory", "chi", "--mu", "0"],
        &["mu = 0", "finite and > 0"],
    );
    assert_input_error(
        &["theory", "chi", "--omega", "inf"],
        &["omega = inf", "finite and > 0"],
    );
    assert_input_error(
        &["theory", "lambda-factor", "--mu", "nan"],
        &["mu = NaN", "finite and > 0"],
    );
}

#[test]
fn bad_dimension() {
    assert_input_error(
        &["theory", "zeta", "--dim", "4"],
        &["dim = 4", "2 (disks) or 3 (spheres)"],
    );
}

#[test]
fn bad_ranges() {
    assert_input_error(
        &["theory", "chi", "--mu", "8:0.125:log:5"],
        &["--mu", "8:0.125:log:5", "reversed"],
    );
    assert_input_error(
        &["theory", "zeta", "--alpha", "0.5:1:0"],
        &["--alpha", "empty"],
    );
    assert_input_error(&["theory", "zeta", "--alpha", "0.5:0.5:3"], &["empty"]);
    assert_input_error(&["theory", "zeta", "--alpha", "0.5:1"], &["a:b:n"]);
    assert_input_error(
        &["theory", "zeta", "--alpha", "0.5:1:x"],
        &["number of points"],
    );
    assert_input_error(
        &["theory", "zeta", "--alpha", "abc"],
        &["'abc' is not a number"],
    );
    assert_input_error(&["theory", "zeta", "--alpha", ""], &["empty value"]);
    assert_input_error(&["theory", "chi", "--mu", "-1:2:log:3"], &["log"]);
    assert_input_error(&["theory", "chi", "--mu", "1,,2"], &["empty item"]);
}

#[test]
fn clap_errors_exit_two() {
    assert_input_error(&["theory", "no-such-quantity"], &["no-such-quantity"]);
    assert_input_error(&["theory", "chi", "--case", "III"], &["III"]);
    assert_input_error(&["theory", "zeta", "--format", "xml"], &["xml"]);
}

#[test]
fn paper_is_the_default_and_parses_as_json() {
    let o = granseg(&["theory"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("lambda_star_II"), "{}", stdout(&o));
    let o = granseg(&["theory", "paper", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("paper JSON");
    let t1 = v["temperature_ratio_and_thermal_diffusion"]
        .as_array()
        .unwrap();
    assert_eq!(t1.len(), 14, "7 mass ratios x 2 cases");
    for key in [
        "d",
        "alpha",
        "alpha0",
        "mu",
        "omega",
        "case",
        "chi",
        "Lambda_first",
        "Lambda_modified",
        "Lambda_second",
    ] {
        assert!(t1[0].get(key).is_some(), "{key} missing: {}", t1[0]);
    }
    let t2 = v["thermal_conductivity"].as_array().unwrap();
    assert_eq!(t2.len(), 6, "alpha = 0.5, 0.6, ..., 1");
    let last = &t2[5];
    assert_eq!(last["alpha"], 1.0);
    for key in ["lambda_star_I", "lambda_star_II"] {
        assert!(
            (last[key].as_f64().unwrap() - 1.0).abs() < 1e-12,
            "{key}: {last}"
        );
    }
}

#[test]
fn identical_impurity_has_chi_one() {
    let o = granseg(&[
        "theory", "chi", "--case", "II", "--dim", "2,3", "--alpha", "0.5:1:3", "--format", "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&o);
    let j = h.iter().position(|c| c == "chi_II").expect("chi_II column");
    assert_eq!(rows.len(), 6);
    for r in rows {
        let chi: f64 = r[j].parse().unwrap();
        assert!((chi - 1.0).abs() < 1e-10, "chi_II = {chi} in {r:?}");
    }
}

/// The exact identity of PHYSICS.md section 4 through the CLI: an impurity identical to the
/// gas has chi = 1 in every case and Lambda = 0 at every Sonine level.
#[test]
fn identical_impurity_has_zero_lambda_at_every_level() {
    let o = granseg(&[
        "theory",
        "lambda-factor",
        "--case",
        "all",
        "--dim",
        "2,3",
        "--alpha",
        "0.5,0.9",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recs = json(&o);
    assert_eq!(recs.len(), 2 * 2 * 3, "dims x alphas x cases");
    for r in recs {
        let chi = r["chi"].as_f64().unwrap_or_else(|| panic!("chi: {r:?}"));
        assert!((chi - 1.0).abs() < 1e-10, "{r:?}");
        for level in ["first", "modified", "second"] {
            let l = r[&format!("Lambda_{level}")].as_f64().unwrap();
            assert!(l.abs() < 1e-10, "Lambda_{level} = {l}: {r:?}");
        }
    }
}

/// Signs reported in the seed (PHYSICS.md section 4): d = 3, alpha = alpha0 = 0.9,
/// omega = 1, Case II: mu = 2 goes to the cold wall (Lambda > 0), mu = 1/2 to the hot one.
#[test]
fn seed_signs_of_lambda_in_case_ii() {
    let o = granseg(&[
        "theory",
        "lambda-factor",
        "--case",
        "II",
        "--mu",
        "1/2,2",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&o);
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    for r in rows {
        let mu: f64 = r[col("mu")].parse().unwrap();
        for level in ["first", "modified", "second"] {
            let l: f64 = r[col(&format!("Lambda_{level}"))].parse().unwrap();
            assert_eq!(l > 0.0, mu > 1.0, "mu = {mu}: Lambda_{level} = {l}");
        }
    }
}

#[test]
fn diffusion_and_zeta0_columns() {
    let o = granseg(&[
        "theory",
        "diffusion",
        "--mu",
        "2",
        "--sonine",
        "second",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&o);
    assert_eq!(
        h,
        [
            "d",
            "alpha",
            "alpha0",
            "mu",
            "omega",
            "phi",
            "case",
            "chi",
            "D0_star_second",
            "Dp_star_second",
            "DT_star_second"
        ]
    );
    let d0: f64 = rows[0][8].parse().unwrap();
    assert!(d0 > 0.0);
    let o = granseg(&["theory", "zeta0", "--chi", "0.5:2:4", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recs = json(&o);
    assert_eq!(recs.len(), 4);
    // identical impurity at chi = 1: zeta0* = zeta* of the gas (white noise)
    let gas = granseg(&["theory", "zeta", "--format", "json"]);
    let zeta = json(&gas)[0]["zeta_star"].as_f64().unwrap();
    let at_one = recs.iter().find(|r| r["chi"] == 1.0).unwrap();
    let z0 = at_one["zeta0_star"].as_f64().unwrap();
    assert!((z0 - zeta).abs() < 1e-12, "zeta0* = {z0}, zeta* = {zeta}");
}

#[test]
fn marginal_curve_rows() {
    let o = granseg(&[
        "theory", "marginal", "--alpha", "0.8", "--omega", "0.5,2", "--sonine", "second",
        "--format", "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recs = json(&o);
    assert!(!recs.is_empty());
    for r in &recs {
        for key in [
            "d", "alpha", "alpha0", "phi", "case", "sonine", "omega", "root", "mu",
        ] {
            assert!(r.contains_key(key), "{key} missing: {r:?}");
        }
        assert_eq!(r["sonine"], "second");
        if let Some(mu) = r["mu"].as_f64() {
            assert!((1.0 / 20.0..=20.0).contains(&mu), "{r:?}");
        }
    }
    // the root really is a zero of Lambda: evaluate Lambda there through the CLI
    let r = recs.iter().find(|r| r["mu"].is_f64()).expect("a root");
    let mu = r["mu"].as_f64().unwrap().to_string();
    let omega = r["omega"].as_f64().unwrap().to_string();
    let o = granseg(&[
        "theory",
        "lambda-factor",
        "--alpha",
        "0.8",
        "--mu",
        &mu,
        "--omega",
        &omega,
        "--sonine",
        "second",
        "--format",
        "json",
    ]);
    let l = json(&o)[0]["Lambda_second"].as_f64().unwrap();
    assert!(l.abs() < 1e-8, "Lambda at the marginal mu = {l}");
}

/// The Enskog gas (phi > 0) through the CLI: Case I only, identical impurity exact, bad phi
/// is an input error naming the range.
#[test]
fn dense_gas_case_i() {
    let o = granseg(&[
        "theory",
        "lambda-factor",
        "--phi",
        "0.1,0.2",
        "--alpha",
        "0.8",
        "--dim",
        "2,3",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let recs = json(&o);
    assert_eq!(recs.len(), 4);
    for r in recs {
        assert!((r["chi"].as_f64().unwrap() - 1.0).abs() < 1e-10, "{r:?}");
        for level in ["first", "modified", "second"] {
            let l = r[&format!("Lambda_{level}")].as_f64().unwrap();
            assert!(l.abs() < 1e-10, "Lambda_{level} = {l}: {r:?}");
        }
    }
    // Case II has no Enskog theory: empty cells and a warning, not a failure
    let o = granseg(&[
        "theory", "chi", "--case", "II", "--phi", "0.1", "--format", "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("dilute gas only"), "{}", stderr(&o));
    let (_, rows) = csv(&o);
    assert_eq!(rows[0].last().unwrap(), "");
    assert_input_error(
        &["theory", "chi", "--phi", "0.7"],
        &["phi = 0.7", "(0, 0.5)"],
    );
    assert_input_error(&["theory", "chi", "--phi", "-0.1"], &["phi = -0.1"]);
    assert_input_error(
        &["theory", "lambda-factor", "--phi", "0.1", "--chi", "1.1"],
        &["--chi", "--phi"],
    );
}

#[test]
fn arbitrary_sonine_order_reproduces_the_closed_form_levels() {
    // --order N: the Galerkin solver with collision elements by Gauss cubature; N = 1 and 2
    // must give the closed-form first and second Sonine levels (independent implementations).
    let common = [
        "--format",
        "json",
        "--mu",
        "0.125,0.5,2,8",
        "--omega",
        "1,2",
    ];
    let by_order = json(&granseg(
        &[
            &["theory", "lambda-factor", "--order", "1,2,4"],
            &common[..],
        ]
        .concat(),
    ));
    let by_level = json(&granseg(
        &[&["theory", "lambda-factor", "--sonine", "all"], &common[..]].concat(),
    ));
    assert_eq!(by_order.len(), 8);
    for (a, b) in by_order.iter().zip(&by_level) {
        for (n, l) in [
            ("Lambda_N1", "Lambda_first"),
            ("Lambda_N2", "Lambda_second"),
        ] {
            let (x, y) = (a[n].as_f64().unwrap(), b[l].as_f64().unwrap());
            assert!(
                (x - y).abs() < 1e-9 * (1.0 + y.abs()),
                "{n}: {x} vs {l}: {y}"
            );
        }
        assert!(a["Lambda_N4"].as_f64().unwrap().is_finite());
    }
    // the marginal curve at N = 2 is the second-Sonine curve
    let m = |s: &[&str]| {
        json(&granseg(
            &[
                &["theory", "marginal", "--alpha", "0.8", "--omega", "0.5,2"],
                s,
                &["--format", "json"],
            ]
            .concat(),
        ))
    };
    let (a, b) = (m(&["--order", "2"]), m(&["--sonine", "second"]));
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(&b) {
        let (x, y) = (p["mu"].as_f64().unwrap(), q["mu"].as_f64().unwrap());
        assert!((x - y).abs() < 1e-8 * y, "marginal mu {x} vs {y}");
    }
    assert_input_error(
        &["theory", "lambda-factor", "--order", "11"],
        &["--order", "1 to 10"],
    );
    assert_input_error(
        &["theory", "lambda-factor", "--order", "2.5"],
        &["--order", "integers"],
    );
    assert_input_error(
        &[
            "theory", "marginal", "--order", "3", "--phi", "0.1", "--dim", "2",
        ],
        &["--order", "d = 2", "spheres"],
    );
    // Enskog (phi > 0, spheres): N = 1 and 2 are the closed-form first and second levels
    let dense = [
        "--format",
        "json",
        "--phi",
        "0.1",
        "--alpha",
        "0.8",
        "--mu",
        "0.86,1.86",
    ];
    let e_order = json(&granseg(
        &[&["theory", "lambda-factor", "--order", "1,2"], &dense[..]].concat(),
    ));
    let e_level = json(&granseg(
        &[&["theory", "lambda-factor", "--sonine", "all"], &dense[..]].concat(),
    ));
    assert_eq!(e_order.len(), 2);
    for (a, b) in e_order.iter().zip(&e_level) {
        for (n, l) in [
            ("Lambda_N1", "Lambda_first"),
            ("Lambda_N2", "Lambda_second"),
        ] {
            let (x, y) = (a[n].as_f64().unwrap(), b[l].as_f64().unwrap());
            assert!((x - y).abs() < 1e-9, "phi = 0.1, {n}: {x} vs {l}: {y}");
        }
    }
    assert_input_error(
        &["theory", "diffusion", "--order", "3", "--sonine", "first"],
        &["--sonine"],
    );
}
