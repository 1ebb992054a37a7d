//! Momentum relaxation of tagged particles (self-diffusion) in the homogeneous
//! elastic Enskog gas, by both partner proposals of the Enskog DSMC (d = 3)
//! (`docs/derivations/enskog_self_diffusion.md`,
//! `docs/derivations/enskog_dsmc_validation.md` section 7.9).
//!
//! Tagged particles without particle identity: an impurity species mechanically
//! identical to the gas (`mu = omega = 1`, `alpha0 = alpha = 1`) in the periodic
//! homogeneous gas of `enskog_homogeneous.rs`, given at `t = 0` a uniform drift
//! `U` along `x` (through the checkpoint API: the state of a fresh run with the
//! gas mean velocity removed and the impurities' mean set to `U e_x`). The
//! impurities are test particles, so the gas stays at rest and
//! `y(t) = <v_x>_0(t)/U` is the normalised velocity autocorrelation function of
//! the Enskog-Lorentz process. Checks:
//!
//! * the initial rate `-dy/dt|_0 = nu_0 (1 + a^2/10 - a^4/280)`, `a^2 = U^2/(T/m
//!   + T/m0)`, with the exact hard-sphere value
//!   `nu_0 = ((1 + alpha0)/2) (8/3) sqrt(2 pi mu_r T) n chi0 sigma_12^2 / m0`
//!   (no Sonine truncation; [`nu0`] checked against a numerical quadrature of the
//!   collision integral with the collision law of `granseg_core`);
//! * the rates of an exponential fit, against an independent Monte Carlo of the
//!   Enskog-Lorentz process (single tracers in an ideal Maxwellian bath, no
//!   cells, no time step) and against the first-Sonine exponential `exp(-nu_0 t)`;
//! * binned against uniform proposal (two-sample test on replica errors);
//! * phi = 1e-4 against the Boltzmann engine (ignored test).

use granseg_core::Dimension;
use granseg_core::collision::collide_test_particle;
use granseg_core::rng::Rng;
use granseg_core::rng::stream;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::{DriveKind, EnskogProposal, ImpuritySpecies, WallKind};
use granseg_dsmc::engine::{Engine, ParticleState};
use granseg_dsmc::enskog::{EnskogOptions, EnskogSlab, density_for_volume_fraction};
use granseg_theory::gas::contact::impurity_contact_value;
use rand::RngExt;
use rand_distr::StandardNormal;
use std::f64::consts::PI;

/// Initial drift of the impurities (gas thermal speed 1): `a^2 = U^2/2 = 0.045`,
/// finite-drift correction of the initial rate `+0.45 %`.
const U: f64 = 0.3;
/// Allowance for the bias of the initial-slope estimator (quadratic fit of
/// `ln y` over `T_SLOPE`) against the exact initial rate: the cubic term of
/// `ln y`; measured on the Lorentz process (`enskog_self_diffusion.md`).
const SLOPE_WINDOW_BIAS: f64 = 0.01;
/// Initial-slope window (reduced time, in units of the dilute mean free time).
const T_SLOPE: f64 = 0.5;
/// Exponential-fit window (dilute mean free times).
const T_EXP: f64 = 2.0;

// ---------------------------------------------------------------- theory

/// Exact initial momentum-relaxation rate of a tracer (mass `m0 = mu`, diameter
/// `omega`, restitution `alpha0`) whose distribution is a Maxwellian at the gas
/// temperature `t` shifted by a small drift, in the Enskog gas of density `n`
/// (mass 1, diameter 1) with impurity-gas contact value `chi0` (d = 3):
/// `d<v0>/dt = -nu_0 U`,
/// `nu_0 = ((1 + alpha0)/2) (8/3) sqrt(2 pi mu_r t) n chi0 sigma_12^2 / m0`,
/// `mu_r = m0/(1 + m0)`, `sigma_12 = (1 + omega)/2`
/// (`docs/derivations/enskog_self_diffusion.md`). Identical particles:
/// `(8/3) sqrt(pi t) n chi`, two thirds of the collision frequency.
fn nu0(n: f64, t: f64, mu: f64, omega: f64, alpha0: f64, chi0: f64) -> f64 {
    let mu_r = mu / (1.0 + mu);
    let s12 = 0.5 * (1.0 + omega);
    0.5 * (1.0 + alpha0) * (8.0 / 3.0) * (2.0 * PI * mu_r * t).sqrt() * n * chi0 * s12 * s12 / mu
}

/// Finite-drift factor of the initial rate: `-d<v0_x>/dt = nu_0 U f(a)`,
/// `f = 1 + a^2/10 - a^4/280 + O(a^6)`, `a^2 = U^2/(t/1 + t/m0)` (the relative
/// velocity is Gaussian with mean `U` and variance `t (1 + 1/m0)` per component).
fn drift_factor(u: f64, t: f64, mu: f64) -> f64 {
    let a2 = u * u / (t * (1.0 + 1.0 / mu));
    1.0 + a2 / 10.0 - a2 * a2 / 280.0
}

/// Gauss-Legendre nodes and weights on `[-1, 1]` (Newton on the recurrence).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// `d<v0_x>/dt` at `t = 0` by quadrature of the Enskog collision integral
/// (density `n`, contact value `chi0`): tracer Maxwellian at `t` shifted by `u e_x`,
/// gas Maxwellian at rest. The relative velocity `g` is Gaussian (mean `u e_x`,
/// variance `t (1 + 1/m0)` per component), integrated in spherical coordinates
/// (Gauss-Legendre in `|g|` on `[0, u + 12 sd]` with `ng` nodes, in the cosine of
/// its angle to `x` with `ng/2` nodes, trapezoid in the azimuth with `ng/2`);
/// for each `g` the contact direction `s` (from the gas particle to the tracer)
/// over the hemisphere `s.g <= 0` around `g` (Gauss-Legendre in the cosine,
/// trapezoid in the azimuth, `ns` nodes each), rate density
/// `n chi0 sigma_12^2 (-s.g)_+`, velocity change from [`collide_test_particle`].
#[allow(clippy::too_many_arguments)]
fn drift_rate_quadrature(
    n: f64,
    t: f64,
    mu: f64,
    omega: f64,
    alpha0: f64,
    chi0: f64,
    u: f64,
    ng: usize,
    ns: usize,
) -> f64 {
    let s12 = 0.5 * (1.0 + omega);
    let sd2 = t * (1.0 + 1.0 / mu);
    let r_max = u + 12.0 * sd2.sqrt();
    let glr = gauss_legendre(ng);
    let gla = gauss_legendre(ng / 2);
    let gls = gauss_legendre(ns);
    let na = ng / 2;
    let mut total = 0.0;
    for &(xr, wr) in &glr {
        let r = 0.5 * r_max * (xr + 1.0);
        for &(c, wc) in &gla {
            let sn = (1.0 - c * c).sqrt();
            for ka in 0..na {
                let ph = 2.0 * PI * (ka as f64 + 0.5) / na as f64;
                let e = [c, sn * ph.cos(), sn * ph.sin()];
                let g = [r * e[0], r * e[1], r * e[2]];
                let d2 = (g[0] - u).powi(2) + g[1] * g[1] + g[2] * g[2];
                let f = (-d2 / (2.0 * sd2)).exp() / (2.0 * PI * sd2).powf(1.5);
                let w = 0.5 * r_max * wr * wc * (2.0 * PI / na as f64) * r * r * f;
                // orthonormal frame (e, e1, e2) around g
                let a = if e[0].abs() < 0.9 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 1.0, 0.0]
                };
                let d = a[0] * e[0] + a[1] * e[1] + a[2] * e[2];
                let mut e1 = [a[0] - d * e[0], a[1] - d * e[1], a[2] - d * e[2]];
                let l1 = (e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]).sqrt();
                e1 = e1.map(|x| x / l1);
                let e2 = [
                    e[1] * e1[2] - e[2] * e1[1],
                    e[2] * e1[0] - e[0] * e1[2],
                    e[0] * e1[1] - e[1] * e1[0],
                ];
                let mut inner = 0.0;
                for &(x, wx) in &gls {
                    // cos(angle of s to g) = (x - 1)/2 in [-1, 0]
                    let cs = 0.5 * (x - 1.0);
                    let ss = (1.0 - cs * cs).sqrt();
                    for ks in 0..ns {
                        let q = 2.0 * PI * (ks as f64 + 0.5) / ns as f64;
                        let (cq, sq) = (q.cos(), q.sin());
                        let s: [f64; 3] =
                            std::array::from_fn(|k| cs * e[k] + ss * (cq * e1[k] + sq * e2[k]));
                        let sg = s[0] * g[0] + s[1] * g[1] + s[2] * g[2];
                        if sg < 0.0 {
                            let mut v0 = g;
                            collide_test_particle(&mut v0, &[0.0; 3], mu, 1.0, alpha0, &s);
                            inner += 0.5 * wx * (2.0 * PI / ns as f64) * (-sg) * (v0[0] - g[0]);
                        }
                    }
                }
                total += w * inner;
            }
        }
    }
    n * chi0 * s12 * s12 * total
}

#[test]
fn initial_rate_closed_form_against_quadrature() {
    // (mu, omega, alpha0, chi0, u): identical elastic particle at the test's
    // drift and at a large drift (tests the a^2/10 - a^4/280 factor), and an
    // inelastic heavy large tracer.
    for &(mu, omega, alpha0, chi0, u) in &[
        (1.0, 1.0, 1.0, 1.0, U),
        (1.0, 1.0, 1.0, 1.7, 0.8),
        (2.5, 1.5, 0.8, 1.3, 0.4),
    ] {
        let (n, t) = (0.7, 1.3);
        let q = drift_rate_quadrature(n, t, mu, omega, alpha0, chi0, u, 32, 8);
        let q2 = drift_rate_quadrature(n, t, mu, omega, alpha0, chi0, u, 48, 12);
        let cf = -nu0(n, t, mu, omega, alpha0, chi0) * u * drift_factor(u, t, mu);
        let a2 = u * u / (t * (1.0 + 1.0 / mu));
        println!(
            "mu = {mu}, omega = {omega}, alpha0 = {alpha0}, u = {u}: quadrature {q:.8} ({q2:.8} on the finer grid), closed form {cf:.8}, ratio {:.7}",
            q2 / cf
        );
        // quadrature error (the two grids) plus the O(a^6) remainder of the series
        let tol = 3.0 * (q - q2).abs() / q2.abs() + a2.powi(3) / 1000.0 + 1e-9;
        assert!((q2 / cf - 1.0).abs() < tol, "ratio {} tol {tol}", q2 / cf);
    }
}

// ---------------------------------------------------- Enskog-Lorentz Monte Carlo

/// Independent Monte Carlo of the Enskog-Lorentz process of identical elastic
/// tracers (mass 1, contact distance 1) in an ideal Maxwellian bath at `T = 1`
/// of collision parameter `n_chi = n chi`: each tracer's velocity jumps by
/// [`collide_test_particle`] at the rate density `n_chi (-s.g)_+` per unit solid
/// angle of `s`; thinning with the per-tracer candidate rate
/// `4 pi n_chi (|v| + 7)` (exact while the bath speed stays below 7, violation
/// probability ~1e-10 per candidate, counted). Tracers start at a Maxwellian
/// shifted by `U e_x`, in antithetic pairs `(c + U e_x, -c + U e_x)` (initial
/// mean exactly `U`). Returns `groups` curves `y(t_k) = <v_x>/U`,
/// `t_k = k dt_s`, `k = 0..=steps`, each from `pairs/groups` pairs.
fn lorentz_curves(
    n_chi: f64,
    u: f64,
    dt_s: f64,
    steps: usize,
    pairs: usize,
    groups: usize,
    seed: u64,
) -> Vec<Vec<f64>> {
    const VCUT: f64 = 7.0;
    let per = pairs / groups;
    let mut violations = 0u64;
    let mut out = Vec::with_capacity(groups);
    for gidx in 0..groups {
        let mut rng: Rng = stream(seed, gidx as u64, 0, 77);
        let mut sums = vec![0.0; steps + 1];
        for _ in 0..per {
            let c: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
            for sign in [1.0, -1.0] {
                let mut v = [sign * c[0] + u, sign * c[1], sign * c[2]];
                let (mut t, mut k) = (0.0, 0usize);
                loop {
                    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    let g_max = speed + VCUT;
                    let lam = 4.0 * PI * n_chi * g_max;
                    let e = -(1.0 - rng.random::<f64>()).ln();
                    t += e / lam;
                    while k <= steps && (k as f64) * dt_s < t {
                        sums[k] += v[0];
                        k += 1;
                    }
                    if k > steps {
                        break;
                    }
                    let vb: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
                    let cz: f64 = 2.0 * rng.random::<f64>() - 1.0;
                    let ph = 2.0 * PI * rng.random::<f64>();
                    let sz = (1.0 - cz * cz).sqrt();
                    let s = [sz * ph.cos(), sz * ph.sin(), cz];
                    let sg = s[0] * (v[0] - vb[0]) + s[1] * (v[1] - vb[1]) + s[2] * (v[2] - vb[2]);
                    if -sg > g_max {
                        violations += 1;
                    }
                    if rng.random::<f64>() * g_max < -sg {
                        collide_test_particle(&mut v, &vb, 1.0, 1.0, 1.0, &s);
                    }
                }
            }
        }
        out.push(sums.iter().map(|s| s / (2.0 * per as f64 * u)).collect());
    }
    assert!(violations < 3, "{violations} majorant violations");
    out
}

/// Green-Kubo self-diffusion coefficient of the Lorentz process of
/// [`lorentz_curves`] at equilibrium (no drift): `D = Int_0^inf <v_x(t) v_x(0)> dt`
/// estimated per tracer by `v(0).(x(t_max) - x(0))/3` (`T = m = 1`), mean and
/// standard error over `tracers` tracers.
fn lorentz_green_kubo(n_chi: f64, t_max: f64, tracers: usize, seed: u64) -> (f64, f64) {
    const VCUT: f64 = 7.0;
    let mut rng: Rng = stream(seed, 0, 0, 78);
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..tracers {
        let v0: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
        let mut v = v0;
        let (mut t, mut dx) = (0.0, [0.0; 3]);
        loop {
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let g_max = speed + VCUT;
            let e = -(1.0 - rng.random::<f64>()).ln() / (4.0 * PI * n_chi * g_max);
            let h = e.min(t_max - t);
            for k in 0..3 {
                dx[k] += v[k] * h;
            }
            t += e;
            if t >= t_max {
                break;
            }
            let vb: [f64; 3] = std::array::from_fn(|_| rng.sample(StandardNormal));
            let cz: f64 = 2.0 * rng.random::<f64>() - 1.0;
            let ph = 2.0 * PI * rng.random::<f64>();
            let sz = (1.0 - cz * cz).sqrt();
            let s = [sz * ph.cos(), sz * ph.sin(), cz];
            let sg = s[0] * (v[0] - vb[0]) + s[1] * (v[1] - vb[1]) + s[2] * (v[2] - vb[2]);
            if rng.random::<f64>() * g_max < -sg {
                collide_test_particle(&mut v, &vb, 1.0, 1.0, 1.0, &s);
            }
        }
        let x = (v0[0] * dx[0] + v0[1] * dx[1] + v0[2] * dx[2]) / 3.0;
        s1 += x;
        s2 += x * x;
    }
    let m = s1 / tracers as f64;
    let var = (s2 / tracers as f64 - m * m) * tracers as f64 / (tracers - 1) as f64;
    (m, (var / tracers as f64).sqrt())
}

// ----------------------------------------------------------- estimators

/// Weighted least-squares rates of `ln y(t_k)` through the origin over
/// `0 < t_k <= t_max` with the fixed weights `exp(-2 nu_ref t)` (the inverse
/// variance of `ln y` for a constant variance of `y` along the first-Sonine
/// curve): `quadratic = false`: `ln y = -nu t` (exponential fit);
/// `true`: `ln y = -nu t + b t^2` (initial slope). `None` if some `y <= 0`.
fn fit_rate(dt_s: f64, y: &[f64], t_max: f64, nu_ref: f64, quadratic: bool) -> Option<f64> {
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, &yk) in y.iter().enumerate().skip(1) {
        let t = k as f64 * dt_s;
        if t > t_max + 1e-9 * dt_s {
            break;
        }
        if yk <= 0.0 {
            return None;
        }
        let w = (-2.0 * nu_ref * t).exp();
        let (a, b, l) = (-t, t * t, yk.ln());
        s11 += w * a * a;
        s12 += w * a * b;
        s22 += w * b * b;
        r1 += w * a * l;
        r2 += w * b * l;
    }
    Some(if quadratic {
        (r1 * s22 - r2 * s12) / (s11 * s22 - s12 * s12)
    } else {
        r1 / s11
    })
}

/// `nu_D = 1/int_0^inf y dt` with the trapezoidal integral up to `t_max` and the
/// exponential tail `y(t_max)/nu_tail`.
fn integral_rate(dt_s: f64, y: &[f64], t_max: f64, nu_tail: f64) -> f64 {
    let k_max = ((t_max / dt_s).round() as usize).min(y.len() - 1);
    let mut s = 0.0;
    for k in 0..k_max {
        s += 0.5 * (y[k] + y[k + 1]) * dt_s;
    }
    1.0 / (s + y[k_max] / nu_tail)
}

/// The estimates `[initial slope, exponential fit, integral]` of a mean curve.
fn estimates(dt_s: f64, y: &[f64], tau: f64, nu_ref: f64) -> Option<[f64; 3]> {
    let s = fit_rate(dt_s, y, T_SLOPE * tau, nu_ref, true)?;
    let e = fit_rate(dt_s, y, T_EXP * tau, nu_ref, false)?;
    Some([s, e, integral_rate(dt_s, y, T_EXP * tau, e)])
}

/// Jackknife over replicas (or groups) of [`estimates`] of the mean curve:
/// values and errors.
fn jackknife(curves: &[Vec<f64>], dt_s: f64, tau: f64, nu_ref: f64) -> ([f64; 3], [f64; 3]) {
    let r = curves.len();
    let k = curves[0].len();
    let total: Vec<f64> = (0..k).map(|i| curves.iter().map(|c| c[i]).sum()).collect();
    let mean: Vec<f64> = total.iter().map(|s| s / r as f64).collect();
    let full = estimates(dt_s, &mean, tau, nu_ref).expect("positive mean curve");
    let loo: Vec<[f64; 3]> = curves
        .iter()
        .map(|c| {
            let m: Vec<f64> = (0..k).map(|i| (total[i] - c[i]) / (r - 1) as f64).collect();
            estimates(dt_s, &m, tau, nu_ref).expect("positive leave-one-out curve")
        })
        .collect();
    let mut err = [0.0; 3];
    for q in 0..3 {
        let m = loo.iter().map(|x| x[q]).sum::<f64>() / r as f64;
        let v = loo.iter().map(|x| (x[q] - m).powi(2)).sum::<f64>();
        err[q] = (v * (r - 1) as f64 / r as f64).sqrt();
    }
    (full, err)
}

// --------------------------------------------------------------- DSMC

/// Homogeneous elastic gas of `enskog_homogeneous.rs` (periodic in y for the
/// Enskog engine; specular walls, which the Boltzmann engine uses) with three
/// species of `imp` identical impurities, species `k` to be drifted along axis
/// `k` (`x`, `y`, `z`; `y` is the slab normal, along which the binned proposal
/// draws the partner displacement `sigma s_y`, `x` and `z` are transverse).
fn config(phi: f64, gas: u64, imp: u64, cells: usize, proposal: EnskogProposal) -> DsmcConfig {
    let mut c = DsmcConfig::new(3, gas, 10.0);
    c.system.h = None;
    let n = density_for_volume_fraction(3, phi);
    // 20 sigma for the dense gas (cells of 0.31 sigma, binned path); 10 mean
    // free paths at phi = 1e-4 (the Boltzmann engine needs more than 3; the
    // cells are then wider than 2 sigma, interior path of the Enskog engine)
    c.system.h_sigma = Some(if phi < 0.01 {
        10.0 / (2f64.sqrt() * PI * n)
    } else {
        20.0
    });
    c.system.density = Some(n);
    c.system.alpha = 1.0;
    c.walls.lower.kind = WallKind::Specular;
    c.walls.upper.kind = WallKind::Specular;
    c.drive.kind = DriveKind::Elastic;
    c.numerics.cells = Some(cells);
    c.numerics.dt = Some(0.04);
    c.numerics.enskog_proposal = Some(proposal);
    for _ in 0..3 {
        c.impurities.push(ImpuritySpecies {
            name: None,
            mu: 1.0,
            omega: 1.0,
            alpha0: 1.0,
            particles: imp,
        });
    }
    c
}

/// Mean velocity of a particle set (3 components per particle).
fn mean_velocity(p: &ParticleState) -> [f64; 3] {
    let n = (p.v.len() / 3) as f64;
    std::array::from_fn(|k| p.v.iter().skip(k).step_by(3).sum::<f64>() / n)
}

/// Remove the mean velocity of `p`, scale its thermal velocities to the
/// temperature 1 and add `shift`.
fn set_moments(p: &mut ParticleState, shift: [f64; 3]) {
    let m = mean_velocity(p);
    let n = (p.v.len() / 3) as f64;
    let e: f64 =
        p.v.chunks(3)
            .map(|v| (0..3).map(|k| (v[k] - m[k]).powi(2)).sum::<f64>())
            .sum::<f64>();
    let f = (3.0 * n / e).sqrt();
    for v in p.v.chunks_mut(3) {
        for k in 0..3 {
            v[k] = (v[k] - m[k]) * f + shift[k];
        }
    }
}

/// The initial state: gas at rest at `T = 1`, impurity species `k` at `T = 1`
/// drifting with `U e_k`.
fn set_initial(gas: &mut ParticleState, imp: &mut [ParticleState]) {
    set_moments(gas, [0.0; 3]);
    for (k, p) in imp.iter_mut().enumerate() {
        let mut shift = [0.0; 3];
        shift[k] = U;
        set_moments(p, shift);
    }
}

/// `y_k = (<v_k>_k - <v_k>_gas)/U` of the three species.
fn drift_ratios(gas: &ParticleState, imp: &[ParticleState]) -> [f64; 3] {
    let g = mean_velocity(gas);
    std::array::from_fn(|k| (mean_velocity(&imp[k])[k] - g[k]) / U)
}

/// Steps (of `0.04 tau`) run before the drift is imposed: the collision
/// majorants `g_max` of a fresh run (`3 sqrt(2 T_max)`, raised on violation)
/// are below the largest relative speeds, and the first steps under-sample the
/// fastest collisions; half a mean free time of equilibrium first
/// (`enskog_dsmc_validation.md` 7.9: no effect was resolved between a fresh
/// start, 2 mean free times and exact majorants from the start).
/// `SELFDIFF_WARMUP` (in mean free times, default 0.5) for the experiment.
fn warmup_steps() -> u64 {
    let w: f64 = std::env::var("SELFDIFF_WARMUP")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.5);
    (w / 0.04).round() as u64
}

/// `SELFDIFF_GMAX`: all majorants set to this value at the drift (experiment).
fn gmax_override() -> Option<f64> {
    std::env::var("SELFDIFF_GMAX")
        .ok()
        .and_then(|s| s.parse().ok())
}

/// `[y_x, y_y, y_z](t_k)` at every step `k = 0..=steps` of one replica of
/// engine `$engine` (`EnskogSlab::<3>` or `Engine::<3>`, built by `$new`):
/// warm-up, the drift set through the checkpoint state, then one state per
/// step. With the Boltzmann engine (specular walls) `y_y` is not a
/// relaxation (the walls reverse `v_y`); only `x` and `z` are used there.
macro_rules! drift_curves {
    ($engine:ty, $new:expr, $steps:expr) => {{
        let mut e: $engine = $new;
        e.advance(warmup_steps());
        let mut st = e.state();
        set_initial(&mut st.gas, &mut st.impurities);
        if let Some(g) = gmax_override() {
            st.gmax.fill(g);
            st.gmax0.fill(g);
        }
        let mut e = <$engine>::from_state(st).unwrap();
        let mut y: [Vec<f64>; 3] = Default::default();
        for k in 0..=$steps {
            if k > 0 {
                e.advance(1);
            }
            let st = e.state();
            let r = drift_ratios(&st.gas, &st.impurities);
            for a in 0..3 {
                y[a].push(r[a]);
            }
        }
        y
    }};
}

fn enskog_curves(cfg: &DsmcConfig, seed: u64, steps: usize) -> [Vec<f64>; 3] {
    drift_curves!(
        EnskogSlab<3>,
        EnskogSlab::<3>::new(cfg, EnskogOptions { periodic: true }, seed).unwrap(),
        steps
    )
}

fn boltzmann_curves(cfg: &DsmcConfig, seed: u64, steps: usize) -> [Vec<f64>; 3] {
    drift_curves!(Engine<3>, Engine::<3>::new(cfg, seed).unwrap(), steps)
}

/// Engine of a series.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Engn {
    Enskog(EnskogProposal),
    Boltzmann,
}

/// Estimates `[initial slope, exponential fit, integral]` and their errors.
#[derive(Clone, Copy, Debug)]
struct Est {
    value: [f64; 3],
    err: [f64; 3],
}

/// The result of a series of replicas: the drift along the transverse axes
/// (`x` and `z` curves averaged per replica) and along the slab normal `y`
/// (`None` for the Boltzmann engine and the Lorentz process).
struct Series {
    label: String,
    replicas: usize,
    /// `nu_0 f(a)` of the series' drift.
    nu_ref: f64,
    xz: Est,
    y: Option<Est>,
}

/// Theory of a state: `(n, chi, nu_0 f(a), tau)` (dilute mean free time `tau`).
fn theory(phi: f64, u: f64) -> (f64, f64, f64, f64) {
    let n = density_for_volume_fraction(3, phi);
    let chi = impurity_contact_value(Dimension::Three, phi, 1.0).unwrap();
    let nu = nu0(n, 1.0, 1.0, 1.0, 1.0, chi) * drift_factor(u, 1.0, 1.0);
    let tau = 1.0 / (4.0 * PI.sqrt() * n);
    (n, chi, nu, tau)
}

fn series(phi: f64, engine: Engn, replicas: usize, gas: u64, cells: usize, seed0: u64) -> Series {
    let (_, _, nu_ref, tau) = theory(phi, U);
    let proposal = match engine {
        Engn::Enskog(p) => p,
        Engn::Boltzmann => EnskogProposal::Uniform,
    };
    let cfg = config(phi, gas, gas, cells, proposal);
    let dt_s = 0.04 * tau;
    let steps = (T_EXP / 0.04).round() as usize;
    let (mut xz, mut yy) = (Vec::new(), Vec::new());
    for r in 0..replicas {
        let seed = seed0 + r as u64;
        let [cx, cy, cz] = match engine {
            Engn::Enskog(_) => enskog_curves(&cfg, seed, steps),
            Engn::Boltzmann => boltzmann_curves(&cfg, seed, steps),
        };
        xz.push(cx.iter().zip(&cz).map(|(a, b)| 0.5 * (a + b)).collect());
        yy.push(cy);
    }
    let est = |c: &[Vec<f64>]| {
        let (value, err) = jackknife(c, dt_s, tau, nu_ref);
        Est { value, err }
    };
    Series {
        label: format!("{engine:?}"),
        replicas,
        nu_ref,
        xz: est(&xz),
        y: (engine != Engn::Boltzmann).then(|| est(&yy)),
    }
}

/// The Lorentz reference at `phi` (`pairs` antithetic pairs in 16 groups).
fn lorentz(phi: f64, u: f64, pairs: usize, seed: u64) -> Series {
    let (n, chi, nu_ref, tau) = theory(phi, u);
    let steps = (T_EXP / 0.04).round() as usize;
    let dt_s = 0.04 * tau;
    let curves = lorentz_curves(n * chi, u, dt_s, steps, pairs, 16, seed);
    let (value, err) = jackknife(&curves, dt_s, tau, nu_ref);
    Series {
        label: format!("Lorentz MC (U = {u})"),
        replicas: pairs * 2,
        nu_ref,
        xz: Est { value, err },
        y: None,
    }
}

/// Table rows (rates in units of the dilute mean free time `tau`, deviations
/// from `nu_0 f(a)` in errors).
fn print_row(phi: f64, s: &Series) {
    let (_, chi, _, tau) = theory(phi, U);
    let nu_ref = s.nu_ref;
    let mut rows = vec![("x, z", s.xz)];
    if let Some(y) = s.y {
        rows.push(("y", y));
    }
    for (axis, e) in rows {
        let dev = |q: usize| (e.value[q] - nu_ref) / e.err[q];
        println!(
            "| {phi} | {} | {axis} | {} | {:.4} +- {:.4} ({:+.1}) | {:.4} +- {:.4} ({:+.1}) | {:.4} +- {:.4} ({:+.1}) | {:.4} (chi {chi:.4}) |",
            s.label,
            s.replicas,
            e.value[0] * tau,
            e.err[0] * tau,
            dev(0),
            e.value[1] * tau,
            e.err[1] * tau,
            dev(1),
            e.value[2] * tau,
            e.err[2] * tau,
            dev(2),
            nu_ref * tau
        );
    }
}

/// `|a - b| < 4 sqrt(ea^2 + eb^2)` for each estimator.
fn assert_est(what: &str, a: &Est, b: &Est) {
    for q in 0..3 {
        let d = a.value[q] - b.value[q];
        let e = (a.err[q].powi(2) + b.err[q].powi(2)).sqrt();
        println!(
            "{what}, estimator {q}: difference {:.3} +- {:.3} % ({:+.2} sigma)",
            100.0 * d / b.value[q],
            100.0 * e / b.value[q],
            d / e
        );
        assert!(d.abs() < 4.0 * e, "{what}, estimator {q}: {d} +- {e}");
    }
}

/// Both drift axes of `a` against the transverse axes of `b` (4 combined errors),
/// and `a`'s `y` against its own `x, z` when present.
fn assert_agree(a: &Series, b: &Series) {
    assert_est(&format!("{} x,z vs {} x,z", a.label, b.label), &a.xz, &b.xz);
    if let Some(y) = &a.y {
        assert_est(&format!("{} y vs {} x,z", a.label, b.label), y, &b.xz);
    }
    if let (Some(ya), Some(yb)) = (&a.y, &b.y) {
        assert_est(&format!("{} y vs {} y", a.label, b.label), ya, yb);
    }
}

fn env_usize(key: &str, default: usize) -> usize {
    std::env::var(key)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// A series of `replicas` of the homogeneous state at `phi` per engine and the
/// Lorentz reference (`pairs` antithetic pairs), timed on stderr.
fn proposal_series(
    phi: f64,
    engines: &[Engn],
    replicas: usize,
    gas: u64,
    cells: usize,
    pairs: usize,
) -> (Vec<Series>, Series) {
    let mut out = Vec::new();
    for (i, &e) in engines.iter().enumerate() {
        let t0 = std::time::Instant::now();
        let seed0 = 1000 * (i as u64 + 1)
            + (phi * 1e4) as u64 * 100_000
            + env_usize("SELFDIFF_SEED", 0) as u64;
        out.push(series(phi, e, replicas, gas, cells, seed0));
        eprintln!(
            "{e:?} phi = {phi}: {replicas} replicas in {:.1?}",
            t0.elapsed()
        );
    }
    let t0 = std::time::Instant::now();
    let l = lorentz(phi, U, pairs, 7 + (phi * 1e4) as u64);
    eprintln!(
        "Lorentz MC phi = {phi}: {pairs} pairs in {:.1?}",
        t0.elapsed()
    );
    println!(
        "| phi | engine | drift axis | replicas (tracers) | nu tau, initial slope (dev. from nu_0 f, sigma) | nu tau, exponential fit | nu_D tau, integral | nu_0 f(a) tau |"
    );
    for s in out.iter().chain(std::iter::once(&l)) {
        print_row(phi, s);
    }
    (out, l)
}

/// The initial slope of every axis of `s` against `nu_0 f(a)`: 4 errors plus
/// [`SLOPE_WINDOW_BIAS`].
fn assert_initial_slope(s: &Series) {
    for e in std::iter::once(&s.xz).chain(s.y.as_ref()) {
        let d = e.value[0] - s.nu_ref;
        assert!(
            d.abs() < 4.0 * e.err[0] + SLOPE_WINDOW_BIAS * s.nu_ref,
            "{}: initial slope {} +- {} against nu_0 f(a) = {}",
            s.label,
            e.value[0],
            e.err[0],
            s.nu_ref
        );
    }
}

/// Fast version (normal suite): phi = 0.1, both proposals, 16 replicas of
/// 2000 gas particles and 3 x 2000 impurities: binned against uniform and each
/// against the Lorentz Monte Carlo (4 combined standard errors, no theory
/// allowance: the Lorentz process is the exact homogeneous Enskog dynamics of
/// the tagged particles), drift along the slab normal against the transverse one.
#[test]
fn self_diffusion_binned_uniform_phi_0_1_fast() {
    let engines = [
        Engn::Enskog(EnskogProposal::Binned),
        Engn::Enskog(EnskogProposal::Uniform),
    ];
    let (s, l) = proposal_series(0.1, &engines, 16, 2000, 64, 60000);
    assert_agree(&s[0], &s[1]);
    assert_agree(&s[0], &l);
    assert_agree(&s[1], &l);
}

/// Full version (ignored): `SELFDIFF_REPLICAS` (default 200) replicas of
/// `SELFDIFF_GAS` (default 20000) gas particles and 3 x as many impurities per
/// proposal at phi = 0.1 and 0.2 (`SELFDIFF_PHI`, comma-separated), the Lorentz
/// reference from `SELFDIFF_PAIRS` (default 4e6) pairs. Binned against uniform
/// and each against the Lorentz process (4 combined errors), the initial slope
/// against `nu_0 f(a)` (4 errors plus [`SLOPE_WINDOW_BIAS`]).
/// `SELFDIFF_PROPOSALS`: a subset of `binned,uniform`; `SELFDIFF_SEED`: an
/// offset of the replica seeds (default 0).
#[test]
#[ignore]
fn self_diffusion_binned_uniform_long() {
    let reps = env_usize("SELFDIFF_REPLICAS", 200);
    let gas = env_usize("SELFDIFF_GAS", 20000) as u64;
    let pairs = env_usize("SELFDIFF_PAIRS", 4_000_000);
    let phis: Vec<f64> = std::env::var("SELFDIFF_PHI")
        .unwrap_or_else(|_| "0.1,0.2".into())
        .split(',')
        .map(|x| {
            x.trim()
                .parse()
                .expect("SELFDIFF_PHI: comma-separated numbers")
        })
        .collect();
    // SELFDIFF_PROPOSALS: comma-separated subset of "binned,uniform" (e.g. the
    // binned one alone after a change of it)
    let engines: Vec<Engn> = std::env::var("SELFDIFF_PROPOSALS")
        .unwrap_or_else(|_| "binned,uniform".into())
        .split(',')
        .map(|x| match x.trim() {
            "binned" => Engn::Enskog(EnskogProposal::Binned),
            "uniform" => Engn::Enskog(EnskogProposal::Uniform),
            other => panic!("SELFDIFF_PROPOSALS: {other:?} is not binned or uniform"),
        })
        .collect();
    for phi in phis {
        let (s, l) = proposal_series(phi, &engines, reps, gas, 64, pairs);
        for x in &s {
            assert_agree(x, &l);
        }
        if s.len() == 2 {
            assert_agree(&s[0], &s[1]);
        }
        for x in s.iter().chain(std::iter::once(&l)) {
            assert_initial_slope(x);
        }
    }
}

/// phi = 1e-4 (ignored): the Enskog engine's two proposals against the
/// Boltzmann engine (transverse drifts, same estimators, 4 combined errors)
/// and the Lorentz process.
#[test]
#[ignore]
fn self_diffusion_dilute_against_boltzmann() {
    let reps = env_usize("SELFDIFF_REPLICAS", 200);
    let gas = env_usize("SELFDIFF_GAS", 20000) as u64;
    let pairs = env_usize("SELFDIFF_PAIRS", 4_000_000);
    let engines = [
        Engn::Enskog(EnskogProposal::Binned),
        Engn::Enskog(EnskogProposal::Uniform),
        Engn::Boltzmann,
    ];
    let (s, l) = proposal_series(1e-4, &engines, reps, gas, 64, pairs);
    assert_agree(&s[0], &s[2]);
    assert_agree(&s[1], &s[2]);
    assert_agree(&s[2], &l);
    for x in s.iter().chain(std::iter::once(&l)) {
        assert_initial_slope(x);
    }
}

/// The Lorentz process alone (ignored): the estimators against `nu_0 f(a)` at
/// drifts `U = 0.1, 0.3, 0.6` (`SELFDIFF_PAIRS` pairs each, default 4e6), phi =
/// 0.1 and 0.2: the window bias of the initial-slope fit and the departure of
/// the exponential fit from the first-Sonine `exp(-nu_0 t)`.
#[test]
#[ignore]
fn lorentz_estimators_against_nu0() {
    let pairs = env_usize("SELFDIFF_PAIRS", 4_000_000);
    for phi in [0.1, 0.2] {
        for u in [0.1, 0.3, 0.6] {
            let t0 = std::time::Instant::now();
            let l = lorentz(phi, u, pairs, 31 + (10.0 * u) as u64);
            eprintln!("Lorentz MC phi = {phi}, U = {u}: {:.1?}", t0.elapsed());
            print_row(phi, &l);
        }
    }
}

/// The Lorentz process against the converged Sonine self-diffusion coefficient
/// of the theory crate (ignored): Green-Kubo `D` of [`lorentz_green_kubo`]
/// (`SELFDIFF_TRACERS`, default 2e6, to `t = 12/nu_0`: the neglected tail is
/// `~exp(-12)`) against `D = D0* T/(m nu)`, `nu = n T/eta0` the dilute unit of
/// `D0*` (`granseg_theory::diffusion::sonine_order`, identical elastic tracer,
/// order 6; orders 5 and 6 differ by 3e-6). Also prints `nu_D/nu_0`.
#[test]
#[ignore]
fn lorentz_green_kubo_against_sonine() {
    use granseg_core::Mechanics;
    use granseg_theory::diffusion::sonine_order::tracer_diffusion_sequence;
    use granseg_theory::gas::transport::CumulantCorrection;
    let tracers = env_usize("SELFDIFF_TRACERS", 2_000_000);
    let mech = Mechanics::new(3, 1.0, 1.0, 1.0, 1.0).unwrap();
    let seq = tracer_diffusion_sequence(&mech, 1.0, CumulantCorrection::Maxwellian, 6).unwrap();
    let d_star = seq[5].d0;
    // n chi = 1: nu = n T/eta0 = 16 sqrt(pi)/5, D = D0*/nu
    let nu = 16.0 * PI.sqrt() / 5.0;
    let d_theory = d_star / nu;
    let nu_0 = nu0(1.0, 1.0, 1.0, 1.0, 1.0, 1.0);
    let t0 = std::time::Instant::now();
    let (d, e) = lorentz_green_kubo(1.0, 12.0 / nu_0, tracers, 5);
    eprintln!("Green-Kubo, {tracers} tracers: {:.1?}", t0.elapsed());
    println!(
        "D: Lorentz MC {d:.6} +- {e:.6}, Sonine order 6 {d_theory:.6} (D0* = {d_star:.6}; order 1 {:.6}), first Sonine 1/nu_0 = {:.6}; nu_D/nu_0: MC {:.5} +- {:.5}, Sonine {:.5}",
        seq[0].d0 / nu,
        1.0 / nu_0,
        1.0 / (d * nu_0),
        e / (d * d * nu_0),
        1.0 / (d_theory * nu_0)
    );
    assert!((d - d_theory).abs() < 4.0 * e + 1e-5 * d_theory);
}
