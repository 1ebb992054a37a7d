//! Gaussian (single-species) moments of the tracer Chapman-Enskog problem: sources,
//! Fokker-Planck matrix, mass-flux and heat-flux moments, generated with sympy from the
//! radial averages `<c^(2n)> = Gamma(d/2 + n)/Gamma(d/2)` (derivation:
//! `docs/derivations/tracer_collision_elements.md`, section "Gaussian moments").
//! Index `[i]` is the Sonine polynomial `P_i` (`P_0 = 1`, `P_1 = (d+2)/2 - c^2`,
//! `P_2 = c^4/2 - (d+4)c^2/2 + (d+2)(d+4)/8`), the last index the weight piece
//! (`0`: Maxwellian, `1`: coefficient of a cumulant `S2(c^2)` weight).
#![allow(clippy::excessive_precision)]

/// Gaussian moments of one dimension (all numbers exact rationals; see the module doc
/// of [`super`] and `docs/derivations/tracer_collision_elements.md`).
pub struct GaussianMoments {
    /// `sum_a int psi_i^a V_a f0 / x` (density-gradient source over `x`).
    pub src_n0: [[f64; 2]; 3],
    /// `sum_a int psi_i^a V_a T d_T f0 / x` (temperature-gradient source over `x`).
    pub src_t: [[f64; 2]; 3],
    /// `sum_a int psi_i^a (T/m) d_{V_a} f0` (pressure-gradient source).
    pub src_p: [[f64; 2]; 3],
    /// `sum_a int (f0 V_a P_j) lap_V (V_a P_i)` (Fokker-Planck, `[i][j][piece]`).
    pub fp: [[[f64; 2]; 3]; 3],
    /// `(1/d) int V^2 f0 P_j / x` (mass-flux moment).
    pub flux: [[f64; 2]; 3],
    /// `<c^2 S2 P_1>/<c^2>`: shift that keeps the modified heat-flux trial function massless.
    pub eps: f64,
    /// `int (V^2/2) V^2 f P_l` of the gas (heat-flux moment, `x = 1`).
    pub heat: [[f64; 2]; 3],
}

/// Gaussian moments for d = 2 (see tracer_collision_elements.md).
pub(crate) const MOMENTS_D2: GaussianMoments = GaussianMoments {
    src_n0: [[2.0, 0.0], [0.0, -4.0], [0.0, 6.0]],
    src_t: [[2.0, 0.0], [-4.0, -8.0], [0.0, 30.0]],
    src_p: [[-2.0, 0.0], [0.0, 0.0], [0.0, -6.0]],
    fp: [
        [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]],
        [[-8.0, 0.0], [0.0, 16.0], [0.0, -24.0]],
        [[0.0, 24.0], [-24.0, -120.0], [0.0, 216.0]],
    ],
    flux: [[1.0, 0.0], [0.0, -2.0], [0.0, 3.0]],
    eps: -2.0,
    heat: [[4.0, 4.0], [-4.0, -28.0], [0.0, 48.0]],
};
/// Gaussian moments for d = 3 (see tracer_collision_elements.md).
pub(crate) const MOMENTS_D3: GaussianMoments = GaussianMoments {
    src_n0: [[3.0, 0.0], [0.0, (-15.0 / 2.0)], [0.0, (105.0 / 8.0)]],
    src_t: [[3.0, 0.0], [(-15.0 / 2.0), -15.0], [0.0, (525.0 / 8.0)]],
    src_p: [[-3.0, 0.0], [0.0, 0.0], [0.0, (-105.0 / 8.0)]],
    fp: [
        [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]],
        [[-15.0, 0.0], [0.0, (75.0 / 2.0)], [0.0, (-525.0 / 8.0)]],
        [
            [0.0, (105.0 / 2.0)],
            [(-105.0 / 2.0), (-1155.0 / 4.0)],
            [0.0, (2205.0 / 4.0)],
        ],
    ],
    flux: [[1.0, 0.0], [0.0, (-5.0 / 2.0)], [0.0, (35.0 / 8.0)]],
    eps: (-5.0 / 2.0),
    heat: [
        [(15.0 / 2.0), (15.0 / 2.0)],
        [(-15.0 / 2.0), -60.0],
        [0.0, (1785.0 / 16.0)],
    ],
};
