//! Cooling rate and fourth cumulant of the gas (first Sonine approximation).
//!
//! The distribution is `f = f_M [1 + a2 S2(c^2)]`, `S2(x) = x^2/2 - (d+2)x/2 + d(d+2)/8`,
//! `c = v/sqrt(2T/m)`. The reduced cooling rate (`zeta* = zeta/nu`, `nu = p/eta0`) is
//! $$ \zeta^* = \frac{d+2}{4d}(1-\alpha^2)\left(1+\tfrac{3}{16}a_2\right). $$
//! `a2` for the homogeneous cooling state and for the white-noise heated state
//! (van Noije and Ernst 1998; PHYSICS.md section 4). Derivation:
//! `docs/derivations/gas_cooling_rate.md`.

use granseg_core::Dimension;

/// Which homogeneous reference state fixes the cumulant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceState {
    /// Free cooling (homogeneous cooling state).
    Hcs,
    /// Steady state heated by a white-noise (stochastic) thermostat.
    WhiteNoise,
}

/// Fourth cumulant of the homogeneous cooling state, first Sonine:
/// `a2 = 16(1-alpha)(1-2 alpha^2) / (9 + 24 d - alpha(41 - 8 d) + 30 alpha^2 (1-alpha))`.
pub fn a2_hcs(d: Dimension, alpha: f64) -> f64 {
    let x = d.f();
    16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (9.0 + 24.0 * x - alpha * (41.0 - 8.0 * x) + 30.0 * alpha * alpha * (1.0 - alpha))
}

/// Fourth cumulant of the white-noise heated steady state, first Sonine:
/// `a2 = 16(1-alpha)(1-2 alpha^2) / (73 + 56 d - 24 alpha d - 105 alpha + 30(1-alpha) alpha^2)`.
pub fn a2_white_noise(d: Dimension, alpha: f64) -> f64 {
    let x = d.f();
    16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha * alpha)
        / (73.0 + 56.0 * x - 24.0 * alpha * x - 105.0 * alpha
            + 30.0 * (1.0 - alpha) * alpha * alpha)
}

/// The cumulant of a reference state.
pub fn a2(d: Dimension, alpha: f64, state: ReferenceState) -> f64 {
    match state {
        ReferenceState::Hcs => a2_hcs(d, alpha),
        ReferenceState::WhiteNoise => a2_white_noise(d, alpha),
    }
}

/// Reduced cooling rate `zeta* = zeta/nu = (d+2)(1-alpha^2)/(4d) (1 + 3 a2/16)`.
pub fn cooling_rate(d: Dimension, alpha: f64, a2: f64) -> f64 {
    let x = d.f();
    (x + 2.0) * (1.0 - alpha * alpha) / (4.0 * x) * (1.0 + 3.0 * a2 / 16.0)
}
