//! Speed of the theory: temperature ratios, the thermal diffusion factor at second
//! Sonine order and a 200-point marginal curve (issue 2 targets: one Lambda point
//! < 10 us, a 200-point marginal curve < 100 ms).
//!
//! Run with `cargo bench -p granseg-theory`. Parameter points are fixed (no randomness).

use divan::{Bencher, black_box};
use granseg_core::Mechanics;
use granseg_theory::shear;

fn main() {
    divan::main();
}

/// The paper's point `d = 3, alpha = alpha0 = 0.9, omega = 1` at mass ratio `mu`.
fn paper_point(mu: f64) -> Mechanics {
    Mechanics::new(3, 0.9, 0.9, mu, 1.0).expect("valid parameters")
}

/// chi_II (Grad, impurity in simple shear): bracketing scan + Brent in ln chi.
#[divan::bench(args = [0.125, 2.0, 8.0])]
fn chi_ii(b: Bencher, mu: f64) {
    let m = paper_point(mu);
    b.bench(|| shear::temperature_ratio(black_box(&m)).expect("chi_II"));
}

/// Grad's Case II thermal conductivity (closed form).
#[divan::bench]
fn lambda_star_grad(b: Bencher) {
    b.bench(|| shear::thermal_conductivity(granseg_core::Dimension::Three, black_box(0.7)));
}
