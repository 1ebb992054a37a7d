//! Synthetic slab profiles with known answers: the analysis must recover the
//! exact values without noise and quote honest error bars with noise of known
//! size.
//!
//! Construction (d = 3, dilute, reduced units m = sigma = 1): uniform pressure
//! `p`, `T = T_- + b s` linear in the scaled coordinate `s` with
//! `ds = nu dy`, `nu = p/eta0(T)`, `eta0 = C sqrt(T)`, `C = 5/(16 sqrt(pi))`.
//! Then `dy = (C/p) sqrt(T) ds`, so that
//! `y + h/2 = (2C/(3bp)) (T^{3/2} - T_-^{3/2})`. Fields: `n = p/T`,
//! `n0 = A n T^{-Lambda}`, `T0 = chi T`, `U_x = a* s`, `P_yy = p`,
//! `q_y = -lambda* lambda0(T) nu b = -(15/4) lambda* p b` (uniform), since
//! `lambda0 nu = (d(d+2)/(2(d-1))) p = (15/4) p` for d = 3.

use granseg_analysis::measure::{
    self, field_uniformity, reduced_shear_rate, reduced_thermal_conductivity, temperature_profile,
    temperature_ratio, thermal_diffusion_factor,
};
use granseg_analysis::profile::{BlockProfile, ProfileSeries, field};
use granseg_analysis::{AnalysisOptions, BulkWindow, BulkWindowSpec, SlabGas, analyze};
use granseg_core::Dimension;
use granseg_core::rng::stream;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::PI;

const C: f64 = 5.0 / (16.0 * 1.772_453_850_905_516); // 5/(16 sqrt(pi))

struct Truth {
    p: f64,
    b: f64,
    lambda: f64,
    chi: f64,
    a_star: f64,
    lambda_star: f64,
    /// Relative Gaussian noise added to every field value of every block.
    noise: f64,
    /// Extra curvature: T -> T + kappa s^2 (0 for the exact LTu form).
    kappa: f64,
}

impl Default for Truth {
    fn default() -> Self {
        Truth {
            p: 0.1,
            b: 0.02,
            lambda: 0.3,
            chi: 1.2,
            a_star: 0.5,
            lambda_star: 1.1,
            noise: 0.0,
            kappa: 0.0,
        }
    }
}

/// Slab width for `T` from 1 to `T_+` at the given `p`, `b`.
fn width(t: &Truth, t_plus: f64) -> f64 {
    2.0 * C / (3.0 * t.b * t.p) * (t_plus.powf(1.5) - 1.0)
}

fn synthetic(t: &Truth, nc: usize, blocks: usize, seed: u64) -> ProfileSeries {
    let h = width(t, 2.0);
    let y: Vec<f64> = (0..nc)
        .map(|i| -0.5 * h + (i as f64 + 0.5) * h / nc as f64)
        .collect();
    let temp: Vec<f64> = y
        .iter()
        .map(|yy| (1.0 + 1.5 * t.b * t.p * (yy + 0.5 * h) / C).powf(2.0 / 3.0))
        .collect();
    let s: Vec<f64> = temp.iter().map(|tt| (tt - 1.0) / t.b).collect();
    let lambda0_nu = 15.0 / 4.0 * t.p; // d(d+2)/(2(d-1)) p for d = 3
    let mut rng = stream(seed, 1, 2, 3);
    let mut series = ProfileSeries {
        y: y.clone(),
        h,
        blocks: Vec::new(),
    };
    for _ in 0..blocks {
        let mut noisy = |v: f64| {
            let g: f64 = StandardNormal.sample(&mut rng);
            v * (1.0 + t.noise * g)
        };
        let tt: Vec<f64> = temp
            .iter()
            .zip(&s)
            .map(|(a, s)| a + t.kappa * s * s)
            .collect();
        let mut blk = BlockProfile {
            duration: 1.0,
            ..Default::default()
        };
        let mut put = |name: &str, v: Vec<f64>| {
            blk.fields.insert(name.to_string(), v);
        };
        let n: Vec<f64> = tt.iter().map(|a| noisy(t.p / a)).collect();
        let tn: Vec<f64> = tt.iter().map(|a| noisy(*a)).collect();
        put(
            field::N0,
            tt.iter()
                .map(|a| noisy(0.01 * t.p / a * a.powf(-t.lambda)))
                .collect(),
        );
        put(field::T0, tt.iter().map(|a| noisy(t.chi * a)).collect());
        put(
            field::UX,
            s.iter()
                .map(|s| t.a_star * s + 0.3 * noisy(1.0) - 0.3)
                .collect(),
        );
        put(field::PYY, tt.iter().map(|_| noisy(t.p)).collect());
        put(
            field::QY,
            tt.iter()
                .map(|_| noisy(-t.lambda_star * lambda0_nu * t.b))
                .collect(),
        );
        put(field::N, n);
        put(field::T, tn);
        series.blocks.push(blk);
    }
    series
}

fn gas() -> SlabGas {
    SlabGas::dilute(Dimension::Three)
}

#[test]
fn exact_profiles_give_exact_answers() {
    let t = Truth::default();
    let s = synthetic(&t, 400, 3, 1);
    s.validate().unwrap();
    let w = BulkWindow::resolve(&s, BulkWindowSpec::MeanFreePaths(3.0), Dimension::Three).unwrap();
    let l = thermal_diffusion_factor(&s, &w, 0, 2).unwrap();
    assert!((l.lambda.value - t.lambda).abs() < 1e-12, "{:?}", l.lambda);
    let chi = temperature_ratio(&s, &w, 0).unwrap();
    assert!((chi.chi.value - t.chi).abs() < 1e-12);
    // s is integrated numerically (trapezoid, 400 cells): O(dy^2) errors only.
    let tp = temperature_profile(&s, &gas(), &w).unwrap();
    assert!(
        (tp.fit.slope.value / t.b - 1.0).abs() < 1e-5,
        "{:?}",
        tp.fit.slope
    );
    assert!(tp.relative_curvature.unwrap().value.abs() < 1e-4);
    let a = reduced_shear_rate(&s, &gas(), &w).unwrap();
    assert!(
        (a.slope.value / t.a_star - 1.0).abs() < 1e-5,
        "{:?}",
        a.slope
    );
    let ls = reduced_thermal_conductivity(&s, &gas(), &w).unwrap();
    assert!((ls.value / t.lambda_star - 1.0).abs() < 1e-5, "{ls:?}");
    let q = field_uniformity(&s, &w, field::QY).unwrap();
    assert!(q.slope.value.abs() < 1e-15, "{:?}", q.slope);
}

#[test]
fn identical_impurity_gives_zero_lambda_and_unit_chi() {
    let t = Truth {
        lambda: 0.0,
        chi: 1.0,
        ..Default::default()
    };
    let s = synthetic(&t, 100, 2, 2);
    let r = analyze(&s, &AnalysisOptions::dilute(Dimension::Three)).unwrap();
    let imp = &r.impurities[0];
    assert!(imp.thermal_diffusion.as_ref().unwrap().lambda.value.abs() < 1e-12);
    assert!((imp.temperature_ratio.unwrap().chi.value - 1.0).abs() < 1e-12);
}

#[test]
fn noisy_profiles_give_honest_error_bars() {
    // 60 independent "runs" of 16 blocks with 2% noise: the scatter of the
    // estimates across runs must match the quoted error bars, and the mean
    // estimate must agree with the truth.
    let t = Truth {
        noise: 0.02,
        ..Default::default()
    };
    let opt = AnalysisOptions {
        window: BulkWindowSpec::MeanFreePaths(3.0),
        ..AnalysisOptions::dilute(Dimension::Three)
    };
    let mut lam = Vec::new();
    let mut lam_err = 0.0;
    let mut chi = Vec::new();
    let mut chi_err = 0.0;
    let mut lstar = Vec::new();
    let mut lstar_err = 0.0;
    let mut uniform = 0;
    for run in 0..60 {
        let s = synthetic(&t, 60, 16, 100 + run);
        let r = analyze(&s, &opt).unwrap();
        let td = r.impurities[0].thermal_diffusion.as_ref().unwrap();
        lam.push(td.lambda.value);
        lam_err += td.lambda.error / 60.0;
        uniform += usize::from(td.uniform);
        let c = r.impurities[0].temperature_ratio.unwrap().chi;
        chi.push(c.value);
        chi_err += c.error / 60.0;
        let l = r.thermal_conductivity.unwrap();
        lstar.push(l.value);
        lstar_err += l.error / 60.0;
    }
    for (name, v, quoted, truth) in [
        ("Lambda", &lam, lam_err, t.lambda),
        ("chi", &chi, chi_err, t.chi),
        ("lambda*", &lstar, lstar_err, t.lambda_star),
    ] {
        let e = granseg_analysis::stats::block_mean(v).unwrap();
        let spread = e.error * (v.len() as f64).sqrt();
        // quoted errors from 16 blocks scatter by ~18% run to run; averaged over 60 runs
        // and compared with a spread known to ~9%: agreement within 25%.
        assert!(
            (spread / quoted - 1.0).abs() < 0.25,
            "{name}: spread {spread}, quoted {quoted}"
        );
        // the estimator may carry a bias of order noise^2 (ln of noisy values): small.
        assert!(
            (e.value - truth).abs() < 4.0 * e.error + 0.1 * quoted,
            "{name}: {e} vs {truth}"
        );
    }
    // Lambda is uniform by construction: the 3-sigma test fails rarely.
    assert!(uniform >= 57, "uniform in {uniform}/60 runs");
}

#[test]
fn curved_temperature_profile_is_flagged() {
    let t = Truth {
        noise: 0.002,
        kappa: 2e-4,
        ..Default::default()
    };
    let s = synthetic(&t, 80, 20, 5);
    let w = BulkWindow::resolve(&s, BulkWindowSpec::MeanFreePaths(3.0), Dimension::Three).unwrap();
    let tp = temperature_profile(&s, &gas(), &w).unwrap();
    assert!(!tp.linear, "{:?}", tp.curvature);
    let straight = synthetic(
        &Truth {
            noise: 0.002,
            ..Default::default()
        },
        80,
        20,
        5,
    );
    assert!(temperature_profile(&straight, &gas(), &w).unwrap().linear);
}

#[test]
fn chi_bent_towards_the_walls_is_flagged() {
    // T0/T = chi (1 - 0.04 (y/(h/2))^2): symmetric about the slab centre, 4% lower at the walls
    let t = Truth {
        noise: 0.002,
        ..Default::default()
    };
    let mut s = synthetic(&t, 80, 20, 11);
    let (h, y) = (s.h, s.y.clone());
    let w = BulkWindow::resolve(&s, BulkWindowSpec::MeanFreePaths(3.0), Dimension::Three).unwrap();
    let flat = temperature_ratio(&s, &w, 0).unwrap();
    assert!(flat.uniform, "{:?} {:?}", flat.slope, flat.curvature);
    assert!(flat.relative_curvature.value.abs() < 3.0 * flat.relative_curvature.error);
    for blk in &mut s.blocks {
        let t0 = blk.fields.get_mut(field::T0).unwrap();
        for (v, yy) in t0.iter_mut().zip(&y) {
            *v *= 1.0 - 0.04 * (yy / (0.5 * h)).powi(2);
        }
    }
    let bent = temperature_ratio(&s, &w, 0).unwrap();
    assert!(!bent.uniform, "{:?}", bent.curvature);
    // expected change from the centre to the window ends: -0.04 (L/h)^2
    let (a, b) = (y[w.first], y[w.end - 1]);
    let want = -0.04 * ((b - a) / h).powi(2);
    let got = bent.relative_curvature;
    assert!(
        (got.value - want).abs() < 3.0 * got.error + 1e-3,
        "{got:?} vs {want}"
    );
    let r = analyze(&s, &AnalysisOptions::dilute(Dimension::Three)).unwrap();
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("chi of impurity 0 is not uniform")),
        "{:?}",
        r.notes
    );
}

#[test]
fn non_uniform_lambda_and_heat_flux_are_flagged() {
    let t = Truth {
        noise: 0.005,
        ..Default::default()
    };
    let mut s = synthetic(&t, 80, 20, 9);
    // Lambda = 0.3 in the lower half, 0.8 in the upper half (n0 continuous).
    let nc = s.n_cells();
    for blk in &mut s.blocks {
        let temp = blk.fields[field::T].clone();
        let tm = temp[nc / 2];
        let n0 = blk.fields.get_mut(field::N0).unwrap();
        for i in nc / 2..nc {
            n0[i] *= (temp[i] / tm).powf(-0.5);
        }
        let q = blk.fields.get_mut(field::QY).unwrap();
        for (i, v) in q.iter_mut().enumerate() {
            *v *= 1.0 + 0.2 * i as f64 / nc as f64;
        }
    }
    let r = analyze(&s, &AnalysisOptions::dilute(Dimension::Three)).unwrap();
    let td = r.impurities[0].thermal_diffusion.as_ref().unwrap();
    assert!(!td.uniform, "{:?}", td.differences);
    assert!(!r.heat_flux.as_ref().unwrap().uniform);
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("Lambda of impurity 0 differs")),
        "{:?}",
        r.notes
    );
}

#[test]
fn missing_fields_become_notes_not_failures() {
    let mut s = synthetic(&Truth::default(), 50, 3, 4);
    for b in &mut s.blocks {
        b.fields.remove(field::QY);
    }
    let r = analyze(&s, &AnalysisOptions::dilute(Dimension::Three)).unwrap();
    assert!(r.thermal_conductivity.is_none() && r.heat_flux.is_none());
    assert!(r.notes.iter().any(|n| n.contains("`qy`")), "{:?}", r.notes);
    assert!(r.impurities[0].thermal_diffusion.is_some());
}

#[test]
fn one_block_is_an_error_naming_blocks() {
    let s = synthetic(&Truth::default(), 50, 1, 4);
    let e = analyze(&s, &AnalysisOptions::dilute(Dimension::Three))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sampling blocks") && e.contains("need at least 2"),
        "{e}"
    );
}

#[test]
fn scaled_coordinate_integrates_nu() {
    let y = [0.0, 1.0, 3.0];
    let nu = [1.0, 2.0, 4.0];
    assert_eq!(measure::scaled_coordinate(&y, &nu), vec![0.0, 1.5, 7.5]);
    let _ = PI;
}
