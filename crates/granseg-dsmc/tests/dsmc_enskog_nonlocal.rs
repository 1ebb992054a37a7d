//! The non-local impurity-gas collision step of the Enskog DSMC against the
//! closed form of the Enskog-Lorentz operator (independent: a hand expansion,
//! `docs/derivations/dsmc_enskog.md` section 8), on frozen states built
//! through the checkpoint API: one collision step of impurities in a gas with
//! imposed linear density and temperature profiles, or in a uniform heated
//! gas. Checks the partner displacement (sign, `sigma_bar = (1 + omega)/2`),
//! the contact value at the midpoint and the absence of a spurious force from
//! the order in which cells are processed.
//!
//! Mean velocity change per impurity and unit time (Maxwellian gas at `n(y)`,
//! `T(y)`, impurities Maxwellian at `T0`, mass `mu`, `beta = (1 + alpha0)/(1 + mu)`):
//!
//!     a = (beta/2) sigma_bar^(d-1) Int ds s_y n(y - sigma_bar s_y) g0(y - sigma_bar s_y/2) (T0/mu + T(y - sigma_bar s_y))
//!       = -(beta/2) sigma_bar^d (Omega_d/d) [n' g0 (T0/mu + T) + n g0' (T0/mu + T)/2 + n g0 T']
//!
//! to first order (exact for linear profiles up to the curvature of `g0(n)`,
//! which cancels for impurities placed symmetrically about `y = 0`).

use granseg_core::Dimension;
use granseg_core::rng::stream;
use granseg_dsmc::DsmcConfig;
use granseg_dsmc::config::{DriveKind, ImpuritySpecies, WallKind, XiSource};
use granseg_dsmc::engine::ParticleState;
use granseg_dsmc::enskog::{EnskogOptions, EnskogSlab, density_for_volume_fraction};
use granseg_theory::gas::contact::impurity_contact_value;
use rand::RngExt;
use rand_distr::StandardNormal;

/// A frozen-state experiment: gas of mean volume fraction `phi` in a slab of
/// `h` sigma (`cells` cells), `n(y) = n (1 + eps_n y)`, `T(y) = 1 + eps_t y`;
/// impurities `(mu, omega, alpha0)` Maxwellian at `t0`, uniform in `|y| < y0`.
struct Frozen {
    phi: f64,
    h: f64,
    cells: usize,
    gas: usize,
    eps_n: f64,
    eps_t: f64,
    alpha: f64,
    mu: f64,
    omega: f64,
    alpha0: f64,
    t0: f64,
    impurities: usize,
    y0: f64,
    /// Case I kick variance per step `xi^2 dt` (0: no kicks).
    kick: f64,
    periodic: bool,
    /// Time step in dilute mean free times.
    dt: f64,
}

impl Frozen {
    fn config(&self) -> DsmcConfig {
        let mut c = DsmcConfig::new(3, self.gas as u64, 10.0);
        c.system.h = None;
        c.system.h_sigma = Some(self.h);
        c.system.density = Some(density_for_volume_fraction(3, self.phi));
        c.system.alpha = self.alpha;
        c.walls.lower.kind = WallKind::Specular;
        c.walls.upper.kind = WallKind::Specular;
        c.drive.kind = if self.kick > 0.0 {
            DriveKind::CaseI
        } else {
            DriveKind::None
        };
        c.drive.xi = XiSource::Measured;
        c.numerics.cells = Some(self.cells);
        c.numerics.dt = Some(self.dt);
        c.impurities.push(ImpuritySpecies {
            name: None,
            mu: self.mu,
            omega: self.omega,
            alpha0: self.alpha0,
            particles: self.impurities as u64,
        });
        c
    }

    /// Rates of change per impurity and unit time of `V0_y` and of
    /// `V0_y P_1(c0^2)`, `c0^2 = V0^2/(2 T0/mu)`, `P_1 = c0^2 - 5/2`, after
    /// `steps` steps from a fresh frozen state (replica `rep`).
    fn acceleration(&self, steps: u64, rep: u64) -> [f64; 2] {
        let cfg = self.config();
        let opts = EnskogOptions {
            periodic: self.periodic,
        };
        let sim = EnskogSlab::<3>::new(&cfg, opts, 1000 + rep).unwrap();
        let dt = sim.derived().dt;
        let mut st = sim.state();
        let half = 0.5 * self.h;
        let dy = self.h / self.cells as f64;
        let cell_of =
            |y: f64| (((y + half) * (self.cells as f64 / self.h)) as usize).min(self.cells - 1);
        let mut rng = stream(77, rep, 0, 0);
        // gas: rejection from n(y) ~ 1 + eps_n y, Maxwellian at T(y)
        let top = 1.0 + self.eps_n.abs() * half;
        let mut gas: Vec<(usize, f64, [f64; 3])> = Vec::with_capacity(self.gas);
        while gas.len() < self.gas {
            let y = self.h * (rng.random::<f64>() - 0.5);
            if rng.random::<f64>() * top > 1.0 + self.eps_n * y {
                continue;
            }
            let s = (1.0 + self.eps_t * y).sqrt();
            let v: [f64; 3] = std::array::from_fn(|_| s * rng.sample::<f64, _>(StandardNormal));
            gas.push((cell_of(y), y, v));
        }
        gas.sort_by_key(|p| p.0);
        let pack = |set: &[(usize, f64, [f64; 3])]| {
            let mut off = vec![0usize; self.cells + 1];
            for p in set {
                off[p.0 + 1] += 1;
            }
            for c in 0..self.cells {
                off[c + 1] += off[c];
            }
            ParticleState {
                off,
                y: set.iter().map(|p| p.1).collect(),
                v: set.iter().flat_map(|p| p.2).collect(),
            }
        };
        st.gas = pack(&gas);
        let s0 = (self.t0 / self.mu).sqrt();
        let mut imp: Vec<(usize, f64, [f64; 3])> = (0..self.impurities)
            .map(|_| {
                let y = self.y0 * (2.0 * rng.random::<f64>() - 1.0);
                let v: [f64; 3] =
                    std::array::from_fn(|_| s0 * rng.sample::<f64, _>(StandardNormal));
                (cell_of(y), y, v)
            })
            .collect();
        imp.sort_by_key(|p| p.0);
        st.impurities[0] = pack(&imp);
        // expected counts per cell (the local density of the contact value),
        // kicks of variance `kick` per step, majorants far above any |g|
        for c in 0..self.cells {
            let yc = -half + (c as f64 + 0.5) * dy;
            let n = self.gas as f64 * dy / self.h * (1.0 + self.eps_n * yc);
            st.ema[0][c] = n;
            st.ema[1][c] = n;
            st.ema[2][c] = self.kick * 3.0 * n / 2.0;
        }
        st.gmax.iter_mut().for_each(|g| *g = 20.0);
        st.gmax0.iter_mut().for_each(|g| *g = 20.0);
        st.step = 0;
        let x0 = self.t0 / self.mu;
        let moments = |v: &[f64]| {
            let c2 = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / (2.0 * x0);
            [v[1], v[1] * (c2 - 2.5)]
        };
        let sum = |vs: &mut dyn Iterator<Item = [f64; 2]>| {
            vs.fold([0.0, 0.0], |a, m| [a[0] + m[0], a[1] + m[1]])
        };
        let m0 = sum(&mut imp.iter().map(|p| moments(&p.2)));
        let mut e = EnskogSlab::<3>::from_state(st).unwrap();
        e.advance(steps);
        let m1 = sum(&mut e.state().impurities[0].v.chunks(3).map(moments));
        let norm = self.impurities as f64 * steps as f64 * dt;
        [(m1[0] - m0[0]) / norm, (m1[1] - m0[1]) / norm]
    }

    /// Replica means and standard errors of [`Self::acceleration`].
    fn mean_acceleration(&self, steps: u64, reps: u64) -> [(f64, f64); 2] {
        let a: Vec<[f64; 2]> = (0..reps).map(|r| self.acceleration(steps, r)).collect();
        std::array::from_fn(|q| {
            let m = a.iter().map(|x| x[q]).sum::<f64>() / reps as f64;
            let v = a.iter().map(|x| (x[q] - m).powi(2)).sum::<f64>() / (reps as f64 - 1.0);
            (m, (v / reps as f64).sqrt())
        })
    }

    /// The closed forms at `y = 0`: the momentum rate (header) and the
    /// energy-weighted one, `sigma_bar^d n Omega_d g0 [N^n_1 (1 + L0/2) eps_n + N^T_1 eps_T]`
    /// with the Maxwellian elements of `docs/derivations/enskog_tracer_collision_elements.md`
    /// (section 3, generated independently by sympy):
    /// `N^n_1 = -(1/4) beta (beta (1+x) - 2x)(beta (1+x) - x)/x`,
    /// `N^T_1 = -(1/4) beta^2 (2 beta (1+x) - 3x)/x` (`d = 3`, `x = T0/(mu T)`).
    fn theory(&self) -> [f64; 2] {
        let n = density_for_volume_fraction(3, self.phi);
        let sb = 0.5 * (1.0 + self.omega);
        let beta = (1.0 + self.alpha0) / (1.0 + self.mu);
        let g0 = impurity_contact_value(Dimension::Three, self.phi, self.omega).unwrap();
        let dphi = 1e-5;
        let dg0 = (impurity_contact_value(Dimension::Three, self.phi + dphi, self.omega).unwrap()
            - impurity_contact_value(Dimension::Three, self.phi - dphi, self.omega).unwrap())
            / (2.0 * dphi);
        let g0p = dg0 * self.phi * self.eps_n;
        let (np, tp) = (n * self.eps_n, self.eps_t);
        let tt = self.t0 / self.mu + 1.0;
        let omega_d_over_d = 4.0 * std::f64::consts::PI / 3.0;
        let a0 = -0.5
            * beta
            * sb.powi(3)
            * omega_d_over_d
            * (np * g0 * tt + 0.5 * n * g0p * tt + n * g0 * tp);
        let x = self.t0 / self.mu;
        let b1 = beta * (1.0 + x);
        let nn1 = -0.25 * beta * (b1 - 2.0 * x) * (b1 - x) / x;
        let nt1 = -0.25 * beta * beta * (2.0 * b1 - 3.0 * x) / x;
        let l0 = dg0 * self.phi / g0;
        let a1 = sb.powi(3)
            * n
            * 4.0
            * std::f64::consts::PI
            * g0
            * (nn1 * (1.0 + 0.5 * l0) * self.eps_n + nt1 * self.eps_t);
        [a0, a1]
    }
}

#[allow(clippy::too_many_arguments)]
fn gradient_case(
    eps_n: f64,
    eps_t: f64,
    omega: f64,
    mu: f64,
    reps: u64,
    impurities: usize,
    dt: f64,
) {
    let f = Frozen {
        phi: 0.1,
        h: 20.0,
        cells: 100,
        gas: 100000,
        eps_n,
        eps_t,
        alpha: 1.0,
        mu,
        omega,
        alpha0: 0.8,
        t0: 1.0,
        impurities,
        y0: 2.0,
        kick: 0.0,
        periodic: false,
        dt,
    };
    let r = f.mean_acceleration(1, reps);
    let th = f.theory();
    for (q, name) in ["V0_y", "V0_y P_1"].iter().enumerate() {
        let ((a, e), t) = (r[q], th[q]);
        println!(
            "gradient eps_n = {eps_n}, eps_T = {eps_t}, omega = {omega}, mu = {mu}: rate of {name}: DSMC {a:+.5} +- {e:.5}, Enskog-Lorentz closed form {t:+.5} (ratio {:.4} +- {:.4})",
            a / t,
            e / t.abs()
        );
        assert!((a - t).abs() < 4.0 * e, "{name}: {a} +- {e}, theory {t}");
    }
}

/// Density gradient, large impurity (`omega = 2`: `sigma_bar = 1.5`, partner
/// and midpoint at 1.5 and 0.75 sigma): the force of the partner-density and
/// contact-value gradients.
#[test]
fn impurity_force_in_a_density_gradient_is_the_enskog_lorentz_one() {
    gradient_case(0.08, 0.0, 2.0, 1.2, 20, 100000, 0.05);
}

/// Temperature gradient, large impurity (`omega = 2`): the partner-temperature
/// gradient term.
#[test]
fn impurity_force_in_a_temperature_gradient_is_the_enskog_lorentz_one() {
    gradient_case(0.0, 0.08, 2.0, 1.2, 20, 100000, 0.05);
}

/// High-statistics version of the two gradient tests at a smaller step
/// (dt = 0.02 dilute mean free times: the O(dt) relaxation of the moments
/// acquired within the step is 2.5 times smaller); `NONLOCAL_REPS` replicas
/// (default 120).
#[test]
#[ignore]
fn impurity_nonlocal_moments_long() {
    let reps = std::env::var("NONLOCAL_REPS").map_or(120, |v| v.parse().unwrap());
    gradient_case(0.08, 0.0, 2.0, 1.2, reps, 100000, 0.02);
    gradient_case(0.0, 0.08, 2.0, 1.2, reps, 100000, 0.02);
}

/// Uniform heated gas, periodic (no wall, no gradient): the impurities feel no
/// mean force, whatever the order of the cells. With the Case I kicks applied
/// cell by cell between the collisions of the cells (the scheme before this
/// test), the partners of the cells already processed were kicked and the
/// others not: a force `(beta/2) sigma_bar^(d-1) n g0 pi xi^2 dt` towards the
/// sweep direction, here about 0.07 (10 error bars). Two steps (one upward,
/// one downward sweep) so that the order bias of inelastic collisions, of
/// order (collision rate x dt), cancels as well.
#[test]
fn no_force_on_impurities_in_a_uniform_heated_gas() {
    let f = Frozen {
        phi: 0.1,
        h: 10.0,
        cells: 50,
        gas: 100000,
        eps_n: 0.0,
        eps_t: 0.0,
        alpha: 0.8,
        mu: 1.0,
        omega: 1.0,
        alpha0: 0.8,
        t0: 1.0,
        impurities: 100000,
        y0: 5.0,
        kick: 0.2,
        periodic: true,
        dt: 0.1,
    };
    let n = density_for_volume_fraction(3, f.phi);
    let g0 = impurity_contact_value(Dimension::Three, f.phi, 1.0).unwrap();
    let old_bias = 0.5 * 0.9 * n * g0 * std::f64::consts::PI * f.kick;
    let (a, e) = f.mean_acceleration(2, 10)[0];
    println!(
        "uniform heated gas: a = {a:+.5} +- {e:.5} (bias of the interleaved kicks: {old_bias:.4})"
    );
    assert!(e < old_bias / 5.0, "too noisy to see the kick-order bias");
    assert!(a.abs() < 4.0 * e, "a = {a} +- {e}");
}
