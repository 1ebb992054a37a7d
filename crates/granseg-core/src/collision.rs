//! The inelastic hard-sphere collision law, written once for DSMC and MD.
//!
//! For a pair `(i, j)` with relative velocity `g = v_i - v_j` and unit vector
//! `s` from `j` to `i` at contact, the pair approaches when `s.g < 0`; then
//!
//! $$ v_i' = v_i - \frac{m_j}{m_i+m_j}(1+\alpha_{ij})(s\cdot g)\,s,\qquad
//!    v_j' = v_j + \frac{m_i}{m_i+m_j}(1+\alpha_{ij})(s\cdot g)\,s. $$
//!
//! Momentum is conserved and the kinetic energy lost is
//! `(1 - alpha^2) m_i m_j/(2(m_i+m_j)) (s.g)^2` (PHYSICS.md section 1).

/// Dot product of two `D`-vectors.
#[inline(always)]
pub fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

/// Apply the inelastic collision rule to velocities `vi`, `vj` (masses `mi`,
/// `mj`, restitution `alpha`, contact unit vector `s` from `j` to `i`).
///
/// Returns the energy dissipated, `(1 - alpha^2) m_i m_j/(2(m_i+m_j)) (s.g)^2`.
/// The caller guarantees `s.g < 0` (approaching pair); the rule itself is
/// applied regardless.
#[inline(always)]
pub fn collide_pair<const D: usize>(
    vi: &mut [f64; D],
    vj: &mut [f64; D],
    mi: f64,
    mj: f64,
    alpha: f64,
    s: &[f64; D],
) -> f64 {
    let (fi, fj, lost) = normal_kicks(vi, vj, mi, mj, alpha, s);
    for k in 0..D {
        vi[k] -= fi * s[k];
        vj[k] += fj * s[k];
    }
    lost
}

/// Post-collision velocity of particle `i` only (test-particle collisions:
/// an impurity hit by a gas particle whose velocity must not change).
/// Returns the energy the pair would have dissipated.
#[inline(always)]
pub fn collide_test_particle<const D: usize>(
    vi: &mut [f64; D],
    vj: &[f64; D],
    mi: f64,
    mj: f64,
    alpha: f64,
    s: &[f64; D],
) -> f64 {
    let (fi, _, lost) = normal_kicks(vi, vj, mi, mj, alpha, s);
    for k in 0..D {
        vi[k] -= fi * s[k];
    }
    lost
}

/// The velocity changes along `s` of the collision rule and the energy lost:
/// `(m_j (1+alpha) s.g/(m_i+m_j), m_i (1+alpha) s.g/(m_i+m_j),
///   (1-alpha^2) m_i m_j/(2(m_i+m_j)) (s.g)^2)`.
#[inline(always)]
fn normal_kicks<const D: usize>(
    vi: &[f64; D],
    vj: &[f64; D],
    mi: f64,
    mj: f64,
    alpha: f64,
    s: &[f64; D],
) -> (f64, f64, f64) {
    let mut sg = 0.0;
    for k in 0..D {
        sg += s[k] * (vi[k] - vj[k]);
    }
    let inv_m = 1.0 / (mi + mj);
    let kick = (1.0 + alpha) * sg * inv_m;
    (
        mj * kick,
        mi * kick,
        (1.0 - alpha * alpha) * 0.5 * mi * mj * inv_m * sg * sg,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit3(x: f64, y: f64, z: f64) -> [f64; 3] {
        let n = (x * x + y * y + z * z).sqrt().max(1e-9);
        [x / n, y / n, z / n]
    }

    proptest! {
        #[test]
        fn momentum_conserved_and_energy_loss_exact(
            v in prop::array::uniform6(-5.0f64..5.0),
            s in prop::array::uniform3(-1.0f64..1.0),
            mi in 0.05f64..20.0, mj in 0.05f64..20.0, alpha in 0.0f64..=1.0,
        ) {
            prop_assume!(s.iter().map(|x| x * x).sum::<f64>() > 1e-3);
            let s = unit3(s[0], s[1], s[2]);
            let mut vi = [v[0], v[1], v[2]];
            let mut vj = [v[3], v[4], v[5]];
            let p0: Vec<f64> = (0..3).map(|k| mi * vi[k] + mj * vj[k]).collect();
            let e0 = 0.5 * mi * dot(&vi, &vi) + 0.5 * mj * dot(&vj, &vj);
            let g = [vi[0]-vj[0], vi[1]-vj[1], vi[2]-vj[2]];
            let sg = dot(&s, &g);
            let lost = collide_pair(&mut vi, &mut vj, mi, mj, alpha, &s);
            let e1 = 0.5 * mi * dot(&vi, &vi) + 0.5 * mj * dot(&vj, &vj);
            for k in 0..3 {
                prop_assert!((mi * vi[k] + mj * vj[k] - p0[k]).abs() < 1e-9 * (1.0 + p0[k].abs()));
            }
            prop_assert!((e0 - e1 - lost).abs() < 1e-9 * (1.0 + e0));
            let g1 = [vi[0]-vj[0], vi[1]-vj[1], vi[2]-vj[2]];
            // normal relative velocity reversed and scaled by alpha
            prop_assert!((dot(&s, &g1) + alpha * sg).abs() < 1e-9 * (1.0 + sg.abs()));
        }
    }

    #[test]
    fn test_particle_matches_pair_for_i() {
        let s = unit3(0.3, -0.4, 0.5);
        let (mut a, mut b) = ([1.0, 0.2, -0.3], [-0.5, 0.1, 0.7]);
        let mut c = a;
        let e1 = collide_pair(&mut a, &mut b, 2.0, 1.0, 0.8, &s);
        let e2 = collide_test_particle(&mut c, &[-0.5, 0.1, 0.7], 2.0, 1.0, 0.8, &s);
        assert_eq!(a, c);
        assert!((e1 - e2).abs() < 1e-15);
    }
}
