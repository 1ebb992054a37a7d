//! Closed-form Enskog-Lorentz collision elements and radial Gaussian moments.
//!
//! Units: gas `m = T = 1`, impurity mass `mu`, temperature `chi`; `x = chi/mu`,
//! `beta = (1 + alpha0)/(1 + mu)`. Normalised Gaussians `phi0` (variance `x` per component) for
//! the impurity and `phi` (variance 1) for the gas, `c0^2 = V0^2/(2x)`, `c^2 = V^2/2`; with the
//! contact direction `s` fixed (rotation invariance), `E[.]` is the expectation over both
//! Gaussians with the kernel `Theta(s.g)(s.g)`, `g = V0 - V`, and `V0' = V0 - beta (s.g) s`.
//! Test functions `psi_i = V0 P_i(c0^2)`, `P_0 = 1`, `P_1 = c^2 - (d+2)/2`,
//! `P_2 = c^4/2 - (d+4)c^2/2 + (d+2)(d+4)/8`; `S2(c^2) = c^4/2 - (d+2)c^2/2 + d(d+2)/8`.
//! Pieces `[0]` Maxwellian, `[1]` coefficient of the impurity cumulant `a0`, `[2]` of the gas
//! cumulant `a2` (see each field). Definitions and derivation:
//! `docs/derivations/enskog_tracer_collision_elements.md`; independent Monte Carlo check in
//! `tests/enskog_tracer_elements.rs`.

use granseg_core::Dimension;

#[path = "elements_gen.rs"]
mod generated;

/// All collision elements at one `(x, beta)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CollisionElements {
    /// Lorentz matrix `L_ij = -(1/d) E[(psi_i(V0') - psi_i(V0)).V0 P_j(c0^2) w]`,
    /// `w = 1`, `S2(c0^2)` (trial weight, `a0`), `S2(c^2)` (gas partner, `a2`).
    pub lorentz: [[[f64; 3]; 3]; 3],
    /// Thermal-force matrix `T_ij = (1/d) E[(psi_i(V0') - psi_i(V0)).V P_j(c^2) w]`,
    /// `w = 1`, `S2(c0^2)` (impurity zeroth order, `a0`), `S2(c^2)` (gas trial weight, `a2`).
    pub thermal: [[[f64; 3]; 3]; 3],
    /// Nonlocal density elements `N^n_i = (1/d) E[(psi_i(V0') - psi_i(V0)).s w]`,
    /// `w = 1`, `S2(c0^2)`, `S2(c^2)`.
    pub nonlocal_n: [[f64; 3]; 3],
    /// Nonlocal temperature elements `N^T_i = (1/d) E[(psi_i(V0') - psi_i(V0)).s tau]`,
    /// `tau = T d ln f/dT` of the gas: `c^2 - d/2`, `(c^2 - d/2) S2(c0^2)`,
    /// `(c^2 - d/2) S2(c^2) - c^2 S2'(c^2)`.
    pub nonlocal_t: [[f64; 3]; 3],
    /// Energy element `E[V0'^2 - V0^2]` with weights `1`, `S2(c0^2)`, `S2(c^2)`.
    pub energy2: [f64; 3],
    /// Fourth-moment element `E[V0'^4 - V0^4]` with the same weights.
    pub energy4: [f64; 3],
}

/// The collision elements for dimension `d` at `x = chi/mu`, `beta = (1+alpha0)/(1+mu)`.
pub fn collision_elements(d: Dimension, x: f64, beta: f64) -> CollisionElements {
    match d {
        Dimension::Two => generated::elements_d2(x, beta),
        Dimension::Three => generated::elements_d3(x, beta),
    }
}

/// Radial Gaussian moments `E0[...]` over `c0^2 ~ Gamma(d/2)`, `[index][weight]` with weight
/// `1` or `S2(c0^2)` (see `docs/derivations/enskog_tracer_first_order.md`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct KineticMoments {
    /// `E0[2 c0^2 P_i w]`.
    pub m_n: [[f64; 2]; 3],
    /// `E0[2 c0^2 P_i (c0^2 - d/2)]` and `E0[2 c0^2 P_i ((c0^2 - d/2) S2 - c0^2 S2')]`.
    pub m_t: [[f64; 2]; 3],
    /// `E0[(d P_i + 2 c0^2 P_i') w]` (velocity divergence of `psi_i`).
    pub div: [[f64; 2]; 3],
    /// `(1/d) E0[w P_j 2 c0^2 ((d+2) P_i' + 2 c0^2 P_i'')]` (Fokker-Planck), `[i][j][w]`.
    pub fp: [[[f64; 2]; 3]; 3],
    /// `(1/d) E0[2 c0^2 P_j w]` (mass flux of trial function `j`).
    pub flux: [[f64; 2]; 3],
}

include!("kinetic_gen.rs");

/// The radial moments for dimension `d`.
pub(crate) fn kinetic_moments(d: Dimension) -> &'static KineticMoments {
    match d {
        Dimension::Two => &KINETIC_D2,
        Dimension::Three => &KINETIC_D3,
    }
}
