//! Kinetic-theory scales of a dilute gas of hard spheres (`d = 3`) or disks
//! (`d = 2`) in reduced units `m = sigma = 1` (`k_B = 1`).
//!
//! * Total cross-section (collision "area" per unit relative speed):
//!   `S_d = beta_d sigma^{d-1}`, `beta_d = pi^{(d-1)/2}/Gamma((d+1)/2)`:
//!   `pi sigma^2` for spheres, `2 sigma` for disks
//!   (`docs/derivations/dsmc_collisions.md`).
//! * Equilibrium mean free path `lambda = 1/(sqrt(2) S_d n)` and mean speed
//!   `vbar = sqrt(8T/(pi m))` (d = 3), `sqrt(pi T/(2m))` (d = 2); mean free time
//!   `tau = lambda/vbar` (Chapman and Cowling 1970, ch. 5).
//! * Elastic shear viscosity (first Sonine)
//!   `eta0 = (d+2) Gamma(d/2)/(8 pi^{(d-1)/2}) sigma^{1-d} sqrt(m T)`,
//!   `nu = n T/eta0` (PHYSICS.md section 3).

use std::f64::consts::PI;

/// `beta_d = pi^{(d-1)/2}/Gamma((d+1)/2)`: `pi` (d = 3) or `2` (d = 2).
pub fn beta(d: usize) -> f64 {
    if d == 3 { PI } else { 2.0 }
}

/// Collision cross-section `S = beta_d sigma^{d-1}` for contact distance `sigma`.
pub fn cross_section(d: usize, sigma: f64) -> f64 {
    beta(d) * sigma.powi(d as i32 - 1)
}

/// Mean speed of a Maxwellian at temperature `t`, mass `m`:
/// `sqrt(8T/(pi m))` (d = 3) or `sqrt(pi T/(2m))` (d = 2).
pub fn mean_speed(d: usize, t: f64, m: f64) -> f64 {
    if d == 3 {
        (8.0 * t / (PI * m)).sqrt()
    } else {
        (PI * t / (2.0 * m)).sqrt()
    }
}

/// Equilibrium hard-sphere mean free path `lambda = 1/(sqrt(2) S_d n)` (sigma = 1).
pub fn mean_free_path(d: usize, n: f64) -> f64 {
    1.0 / (2f64.sqrt() * beta(d) * n)
}

/// Inverse of [`mean_free_path`]: the density with mean free path `lambda`.
pub fn density_for_mean_free_path(d: usize, lambda: f64) -> f64 {
    1.0 / (2f64.sqrt() * beta(d) * lambda)
}

/// Mean free time `tau = lambda/vbar` at density `n`, temperature `t` (m = 1).
pub fn mean_free_time(d: usize, n: f64, t: f64) -> f64 {
    mean_free_path(d, n) / mean_speed(d, t, 1.0)
}

/// Elastic shear viscosity `eta0 = (d+2) Gamma(d/2)/(8 pi^{(d-1)/2}) sqrt(T)`
/// (m = sigma = 1): `5/(16 sqrt(pi)) sqrt(T)` (d = 3), `1/(2 sqrt(pi)) sqrt(T)` (d = 2).
pub fn eta0(d: usize, t: f64) -> f64 {
    let c = if d == 3 {
        5.0 / (16.0 * PI.sqrt())
    } else {
        1.0 / (2.0 * PI.sqrt())
    };
    c * t.max(0.0).sqrt()
}

/// Elastic thermal conductivity, first Sonine,
/// `lambda0 = d(d+2)/(2(d-1)) eta0/m` (PHYSICS.md section 3):
/// `75/(64 sqrt(pi)) sqrt(T)` for spheres.
pub fn lambda0(d: usize, t: f64) -> f64 {
    let df = d as f64;
    df * (df + 2.0) / (2.0 * (df - 1.0)) * eta0(d, t)
}

/// Effective collision frequency `nu = p/eta0 = n T/eta0(T)` (dilute gas).
pub fn nu(d: usize, n: f64, t: f64) -> f64 {
    n * t / eta0(d, t).max(1e-300)
}

/// Maxwellian reduced cooling rate `zeta* = (d+2)(1-alpha^2)/(4d)` (PHYSICS.md section 3).
pub fn maxwellian_zeta_star(d: usize, alpha: f64) -> f64 {
    let df = d as f64;
    (df + 2.0) * (1.0 - alpha * alpha) / (4.0 * df)
}

/// First-Sonine cumulant of the white-noise heated gas (PHYSICS.md section 4):
/// `a2 = 16(1-a)(1-2a^2)/(73 + 56d - 24 a d - 105 a + 30(1-a)a^2)`.
pub fn a2_white_noise(d: usize, alpha: f64) -> f64 {
    let df = d as f64;
    let a = alpha;
    16.0 * (1.0 - a) * (1.0 - 2.0 * a * a)
        / (73.0 + 56.0 * df - 24.0 * a * df - 105.0 * a + 30.0 * (1.0 - a) * a * a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spheres_lambda0_matches_chapman_cowling() {
        // 75/(64 sqrt(pi)) for T = 1.
        assert!((lambda0(3, 1.0) - 75.0 / (64.0 * PI.sqrt())).abs() < 1e-14);
        // nu = (4/5) x collision frequency 4 n sqrt(pi T) for spheres.
        let n = 0.3;
        let coll = 2f64.sqrt() * PI * n * mean_speed(3, 1.0, 1.0);
        assert!((nu(3, n, 1.0) - 0.8 * coll).abs() < 1e-12);
    }
}
