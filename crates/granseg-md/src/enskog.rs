//! Equilibrium hard-sphere/disk reference values used by the engine for time
//! scales and by the runaway detector (not a kinetic theory).
//!
//! * Contact value of the pair correlation: Carnahan-Starling for spheres,
//!   `g(phi) = (1 - phi/2)/(1 - phi)^3`; Henderson for disks,
//!   `g(phi) = (1 - 7 phi/16)/(1 - phi)^2`.
//! * Enskog collision frequency per particle (reduced units `m = sigma = 1`):
//!   `nu_E = g(phi) (2 pi^{(d-1)/2}/Gamma(d/2)) n sigma^{d-1} sqrt(T/m)`,
//!   i.e. `4 sqrt(pi) g n sqrt(T)` for spheres and `2 sqrt(pi) g n sqrt(T)` for disks.
//!   This is exact in equilibrium given `g` (the collision rate is the contact
//!   density times the mean approach speed of Maxwellian pairs).

use std::f64::consts::PI;

/// Contact value `g(phi)`: Carnahan-Starling (`d = 3`) or Henderson (`d = 2`).
pub fn contact_value(d: usize, phi: f64) -> f64 {
    if d == 2 {
        (1.0 - 7.0 * phi / 16.0) / (1.0 - phi).powi(2)
    } else {
        (1.0 - 0.5 * phi) / (1.0 - phi).powi(3)
    }
}

/// Boltzmann (dilute) collision frequency per particle of a monodisperse gas:
/// `4 sqrt(pi) n sigma^2 sqrt(T/m)` (spheres), `2 sqrt(pi) n sigma sqrt(T/m)` (disks).
pub fn boltzmann_collision_frequency(d: usize, n: f64, t: f64, m: f64, sigma: f64) -> f64 {
    let pref = if d == 2 {
        2.0 * PI.sqrt()
    } else {
        4.0 * PI.sqrt()
    };
    pref * n * sigma.powi(d as i32 - 1) * (t / m).sqrt()
}

/// Enskog collision frequency per particle, `g(phi)` times the Boltzmann value.
pub fn enskog_collision_frequency(d: usize, n: f64, t: f64, phi: f64) -> f64 {
    contact_value(d, phi) * boltzmann_collision_frequency(d, n, t, 1.0, 1.0)
}

/// Volume of a particle of diameter `sigma`: `pi sigma^2/4` (disk), `pi sigma^3/6` (sphere).
pub fn particle_volume(d: usize, sigma: f64) -> f64 {
    if d == 2 {
        PI * sigma * sigma / 4.0
    } else {
        PI * sigma.powi(3) / 6.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn dilute_limits() {
        assert_eq!(contact_value(3, 0.0), 1.0);
        assert_eq!(contact_value(2, 0.0), 1.0);
        // CS compressibility factor at phi = 0.3: (1+phi+phi^2-phi^3)/(1-phi)^3
        let phi: f64 = 0.3;
        let z = 1.0 + 4.0 * phi * contact_value(3, phi);
        let cs = (1.0 + phi + phi * phi - phi.powi(3)) / (1.0 - phi).powi(3);
        assert!((z - cs).abs() < 1e-12);
    }
}
