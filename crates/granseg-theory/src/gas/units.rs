//! Reduced units of the kinetic theory.
//!
//! Elastic first-Sonine shear viscosity (PHYSICS.md section 3):
//! $$ \eta_0 = \frac{(d+2)\,\Gamma(d/2)}{8\,\pi^{(d-1)/2}}\,\sigma^{1-d}\sqrt{mT} $$
//! effective collision frequency `nu = p/eta0` (dilute `p = nT`), and the elastic
//! thermal conductivity `lambda0 = d(d+2)/(2(d-1)) eta0/m`.

use granseg_core::Dimension;
use granseg_core::numerics::gamma;
use std::f64::consts::PI;

/// `eta0(d, m, sigma, T)`, the elastic first-Sonine shear viscosity.
pub fn eta0(d: Dimension, m: f64, sigma: f64, t: f64) -> f64 {
    let x = d.f();
    (x + 2.0) * gamma(x / 2.0) / (8.0 * PI.powf((x - 1.0) / 2.0))
        * sigma.powf(1.0 - x)
        * (m * t).sqrt()
}

/// `lambda0 = d(d+2)/(2(d-1)) eta0/m`, the elastic first-Sonine thermal conductivity.
pub fn lambda0(d: Dimension, m: f64, sigma: f64, t: f64) -> f64 {
    let x = d.f();
    x * (x + 2.0) / (2.0 * (x - 1.0)) * eta0(d, m, sigma, t) / m
}

/// `nu = p/eta0` for the dilute gas (`p = nT`), gas mass `m` and diameter `sigma`.
pub fn nu_dilute(d: Dimension, n: f64, t: f64, m: f64, sigma: f64) -> f64 {
    n * t / eta0(d, m, sigma, t)
}

/// Mean free path of the elastic dilute hard-sphere gas (Chapman-Enskog zeroth order,
/// Maxwellian): `l = 1/(sqrt(2) Omega_d/(2 pi^{1/2}) Gamma(d/2)... )`; in practice
/// `l = v_mean / nu_c` with `nu_c` the Maxwellian collision frequency
/// `nu_c = (2 pi^{(d-1)/2}/Gamma(d/2)) n sigma^{d-1} sqrt(T/m)` and the mean speed
/// `v_mean = sqrt(2T/m) Gamma((d+1)/2)/Gamma(d/2)`. For spheres this is `1/(sqrt(2) pi n sigma^2)`.
pub fn mean_free_path(d: Dimension, n: f64, sigma: f64) -> f64 {
    let x = d.f();
    let nu_c_over_sqrt_t_m =
        2.0 * PI.powf((x - 1.0) / 2.0) / gamma(x / 2.0) * n * sigma.powf(x - 1.0);
    let vmean_over_sqrt_t_m = 2f64.sqrt() * gamma((x + 1.0) / 2.0) / gamma(x / 2.0);
    vmean_over_sqrt_t_m / nu_c_over_sqrt_t_m
}

/// Maxwellian collision frequency per particle (elastic dilute gas):
/// `nu_c = (2 pi^{(d-1)/2}/Gamma(d/2)) n sigma^{d-1} sqrt(T/m)`;
/// for spheres `4 sqrt(pi) n sigma^2 sqrt(T/m)`.
pub fn collision_frequency(d: Dimension, n: f64, t: f64, m: f64, sigma: f64) -> f64 {
    let x = d.f();
    2.0 * PI.powf((x - 1.0) / 2.0) / gamma(x / 2.0) * n * sigma.powf(x - 1.0) * (t / m).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_values() {
        // eta0 = 5/(16 sqrt(pi)) sqrt(mT)/sigma^2 for hard spheres
        let e = eta0(Dimension::Three, 1.0, 1.0, 1.0);
        assert!((e - 5.0 / (16.0 * PI.sqrt())).abs() < 1e-14);
        let l = mean_free_path(Dimension::Three, 1.0, 1.0);
        assert!((l - 1.0 / (2f64.sqrt() * PI)).abs() < 1e-14);
        // disks: eta0 = 1/(2 sqrt(pi)) sqrt(mT)/sigma
        let e2 = eta0(Dimension::Two, 1.0, 1.0, 1.0);
        assert!((e2 - 0.5 / PI.sqrt()).abs() < 1e-14);
    }
}
