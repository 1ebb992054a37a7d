//! Collision elements of the Enskog-Lorentz first-order problem in the sign and normalisation
//! convention of this module, assembled from
//!
//! * the closed-form Boltzmann-Lorentz elements of the tracer theory
//!   ([`crate::impurity::collision_elements`]: Lorentz matrix, thermal force, energy
//!   moments; `docs/derivations/tracer_collision_elements.md`), and
//! * the new closed-form *nonlocal* elements of the gradient expansion of the Enskog-Lorentz
//!   operator (`elements_gen.rs`, generated with sympy by exact Gaussian integration;
//!   `docs/derivations/enskog_tracer_collision_elements.md`).
//!
//! Units: gas `m = T = 1`, impurity mass `mu`, temperature `chi`; `x = chi/mu`,
//! `beta = (1 + alpha0)/(1 + mu)`. Normalised Gaussians for the impurity (variance `x` per
//! component) and the gas (variance 1), `c0^2 = V0^2/(2x)`, `c^2 = V^2/2`; `E[.]` is the
//! expectation over both with the collision kernel `Theta(s.g)(s.g)` at a fixed contact direction
//! `s` (the integrals are rotation invariant; the solid angle `Omega_d` is applied by the caller),
//! `g = V0 - V`, `V0' = V0 - beta (s.g) s`. Test functions `psi_i = V0 P_i(c0^2)` with
//! `P_0 = 1`, `P_1 = c^2 - (d+2)/2` (note: the opposite sign of the tracer module's `P_1`),
//! `P_2 = c^4/2 - (d+4)c^2/2 + (d+2)(d+4)/8`; `S2(c^2) = c^4/2 - (d+2)c^2/2 + d(d+2)/8`.
//! Pieces `[0]` Maxwellian, `[1]` coefficient of the impurity cumulant `a0`, `[2]` of the gas
//! cumulant `a2`. Independent Monte Carlo check of every element: `tests/enskog_tracer_elements.rs`.

#![allow(clippy::needless_range_loop)] // index-heavy small linear algebra

use crate::impurity;
use granseg_core::Dimension;

#[path = "elements_gen.rs"]
mod generated;

/// The new nonlocal elements of the Enskog-Lorentz gradient expansion at one `(x, beta)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NonlocalElements {
    /// `N^n_i = (1/d) E[(psi_i(V0') - psi_i(V0)).s w]`, `w = 1`, `S2(c0^2)`, `S2(c^2)`: the
    /// partner-density gradient (and midpoint contact-value gradient) source.
    pub nonlocal_n: [[f64; 3]; 3],
    /// `N^T_i = (1/d) E[(psi_i(V0') - psi_i(V0)).s tau]`, `tau = T d ln f/dT` of the gas:
    /// `c^2 - d/2`, `(c^2 - d/2) S2(c0^2)`, `(c^2 - d/2) S2(c^2) - c^2 S2'(c^2)`.
    pub nonlocal_t: [[f64; 3]; 3],
}

/// The nonlocal elements for dimension `d` at `x = chi/mu`, `beta = (1+alpha0)/(1+mu)`
/// (closed forms, rational in `x` and `beta`).
pub fn nonlocal_elements(d: Dimension, x: f64, beta: f64) -> NonlocalElements {
    match d {
        Dimension::Two => generated::nonlocal_d2(x, beta),
        Dimension::Three => generated::nonlocal_d3(x, beta),
    }
}

/// All collision elements at one `(x, beta)` in this module's convention.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CollisionElements {
    /// Lorentz matrix `L_ij = -(1/d) E[(psi_i(V0') - psi_i(V0)).V0 P_j(c0^2) w]`,
    /// `w = 1`, `S2(c0^2)` (trial weight), `S2(c^2)` (gas partner).
    pub lorentz: [[[f64; 3]; 3]; 3],
    /// Thermal-force matrix `T_ij = (1/d) E[(psi_i(V0') - psi_i(V0)).V P_j(c^2) w]`,
    /// `w = 1`, `S2(c0^2)` (impurity zeroth order), `S2(c^2)` (gas trial weight).
    pub thermal: [[[f64; 3]; 3]; 3],
    /// Nonlocal density elements ([`NonlocalElements::nonlocal_n`]).
    pub nonlocal_n: [[f64; 3]; 3],
    /// Nonlocal temperature elements ([`NonlocalElements::nonlocal_t`]).
    pub nonlocal_t: [[f64; 3]; 3],
    /// Energy element `E[V0'^2 - V0^2]` with weights `1`, `S2(c0^2)`, `S2(c^2)`.
    pub energy2: [f64; 3],
    /// Fourth-moment element `E[V0'^4 - V0^4]` with the same weights.
    pub energy4: [f64; 3],
}

/// Sign relating this module's `P_i` to the tracer module's (`P_1` opposite).
const SIGN: [f64; 3] = [1.0, -1.0, 1.0];

/// All collision elements at `x = chi/mu`, `beta = (1+alpha0)/(1+mu)`: the tracer module's
/// `R(x, beta)` times `sqrt((1+x)/(2 pi))` (its integrals are `Omega_d sqrt(1+x)/sqrt(2 pi) R`),
/// with the factor `-1/d` (Lorentz), `1/d` (thermal force) and the sign of `P_1`, plus
/// [`nonlocal_elements`].
pub fn collision_elements(d: Dimension, x: f64, beta: f64) -> CollisionElements {
    let tr = impurity::collision_elements(d, x, beta);
    let (lor, tf, sc) = (tr.lorentz, tr.thermal_force, tr.scalar);
    let sq = ((1.0 + x) / (2.0 * std::f64::consts::PI)).sqrt();
    let df = d.f();
    let nl = nonlocal_elements(d, x, beta);
    let mut e = CollisionElements {
        nonlocal_n: nl.nonlocal_n,
        nonlocal_t: nl.nonlocal_t,
        ..Default::default()
    };
    for i in 0..3 {
        for j in 0..3 {
            let s = SIGN[i] * SIGN[j] * sq / df;
            for p in 0..3 {
                e.lorentz[i][j][p] = -s * lor[i][j][p];
                e.thermal[i][j][p] = s * tf[i][j][p];
            }
        }
    }
    for p in 0..3 {
        e.energy2[p] = sq * sc[0][p];
        e.energy4[p] = sq * sc[1][p];
    }
    e
}

/// Radial Gaussian moments over `c0^2 ~ Gamma(d/2)` in this module's convention,
/// `[index][weight]` with weight `1` or `S2(c0^2)`, converted from the tracer module's
/// [`crate::diffusion`] Gaussian moments (sign of `P_1`, factor `1/d` on the Fokker-Planck
/// matrix).
#[derive(Debug, Clone, Copy)]
pub(crate) struct KineticMoments {
    /// `E0[2 c0^2 P_i w]`.
    pub m_n: [[f64; 2]; 3],
    /// `E0[2 c0^2 P_i (c0^2 - d/2)]` and `E0[2 c0^2 P_i ((c0^2 - d/2) S2 - c0^2 S2')]`
    /// (`= E0[2 c0^2 (c0^2 P_i)' w]` by parts).
    pub m_t: [[f64; 2]; 3],
    /// `E0[(d P_i + 2 c0^2 P_i') w]` (velocity divergence of `psi_i`).
    pub div: [[f64; 2]; 3],
    /// `(1/d) E0[w P_j 2 c0^2 ((d+2) P_i' + 2 c0^2 P_i'')]` (Fokker-Planck), `[i][j][w]`.
    pub fp: [[[f64; 2]; 3]; 3],
    /// `(1/d) E0[2 c0^2 P_j w]` (mass flux of trial function `j`).
    pub flux: [[f64; 2]; 3],
}

/// The radial moments for dimension `d`.
pub(crate) fn kinetic_moments(d: Dimension) -> KineticMoments {
    let g = super::super::gaussian(d);
    let df = d.f();
    let mut k = KineticMoments {
        m_n: [[0.0; 2]; 3],
        m_t: [[0.0; 2]; 3],
        div: [[0.0; 2]; 3],
        fp: [[[0.0; 2]; 3]; 3],
        flux: [[0.0; 2]; 3],
    };
    for i in 0..3 {
        for w in 0..2 {
            k.m_n[i][w] = SIGN[i] * g.src_n0[i][w];
            k.m_t[i][w] = SIGN[i] * g.src_t[i][w];
            k.div[i][w] = -SIGN[i] * g.src_p[i][w];
            k.flux[i][w] = SIGN[i] * g.flux[i][w];
            for j in 0..3 {
                k.fp[i][j][w] = SIGN[i] * SIGN[j] * g.fp[i][j][w] / df;
            }
        }
    }
    k
}
