//! Per-cell accumulators of moments and rates, and their conversion into the
//! profile fields of [`granseg_analysis::profile::field`].

use crate::collide::{Columns, Velocities};
use granseg_analysis::profile::{BlockProfile, field};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Field names this crate adds to the analysis contract (impurity species
/// `k` as `name[k]`, like [`field::impurity`]).
pub mod extra_field {
    /// Impurity-gas collisions per unit volume and time (species `k`).
    pub const COLLISION_RATE0: &str = "collision_rate0";
    /// Energy dissipated by impurities in impurity-gas collisions per unit volume and time.
    pub const DISSIPATION0: &str = "dissipation0";
    /// Energy injected by the thermostat into the impurities per unit volume and time.
    pub const INJECTION0: &str = "injection0";
}

/// Number of gas sums per cell: count, `sum v_k` (D), `sum v_k^2` (D),
/// `sum v_k v_y` for `k != y` (D-1), `sum |v|^2 v_y`.
pub(crate) fn gas_stride(d: usize) -> usize {
    3 * d + 1
}
/// Impurity sums per cell and species: count, `sum v_k` (D), `sum |v|^2`,
/// `sum v_k^2` (D), `sum v_x v_y`.
pub(crate) fn imp_stride(d: usize) -> usize {
    2 * d + 3
}
/// Rate sums per cell: gas collisions, dissipated, injected; then the same per species.
pub(crate) fn rate_stride(ns: usize) -> usize {
    3 + 3 * ns
}

/// Accumulated sums over a window (sampling block or monitor interval).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Sums {
    /// Gas moment sums, `cells x gas_stride`.
    pub gas: Vec<f64>,
    /// Impurity moment sums, `cells x species x imp_stride`.
    pub imp: Vec<f64>,
    /// Rate sums (simulated collisions and energies), `cells x rate_stride`.
    pub rates: Vec<f64>,
    /// Number of moment samples taken.
    pub samples: u64,
    /// Number of steps covered.
    pub steps: u64,
}

impl Sums {
    pub(crate) fn new(d: usize, cells: usize, ns: usize) -> Self {
        Sums {
            gas: vec![0.0; cells * gas_stride(d)],
            imp: vec![0.0; cells * ns * imp_stride(d)],
            rates: vec![0.0; cells * rate_stride(ns)],
            samples: 0,
            steps: 0,
        }
    }

    pub(crate) fn clear(&mut self) {
        self.gas.fill(0.0);
        self.imp.fill(0.0);
        self.rates.fill(0.0);
        self.samples = 0;
        self.steps = 0;
    }
}

/// Add the moments of gas velocities `v` to `s` (length `gas_stride(D)`),
/// summed in particle order.
#[inline]
pub(crate) fn add_gas_moments<const D: usize, S: Velocities<D> + ?Sized>(v: &S, s: &mut [f64]) {
    add_gas_moments_in::<D, 1, S>(v, s)
}

/// [`add_gas_moments`] with the sums split into `L` interleaved partial sums
/// (particle `i` into lane `i % L`, the remainder into lane 0, lanes added in
/// order at the end): independent accumulation chains, so the loop is not
/// bound by the latency of one addition per particle. `L = 1` is the plain
/// sum in particle order.
#[inline]
pub(crate) fn add_gas_moments_in<const D: usize, const L: usize, S: Velocities<D> + ?Sized>(
    v: &S,
    s: &mut [f64],
) {
    let mut acc = [[0.0f64; L]; 16];
    let n = v.count();
    let add = |acc: &mut [[f64; L]; 16], vi: [f64; D], l: usize| {
        let mut v2 = 0.0;
        for k in 0..D {
            acc[1 + k][l] += vi[k];
            acc[1 + D + k][l] += vi[k] * vi[k];
            v2 += vi[k] * vi[k];
        }
        acc[1 + 2 * D][l] += vi[0] * vi[1];
        if D == 3 {
            acc[2 + 2 * D][l] += vi[D - 1] * vi[1];
        }
        acc[3 * D][l] += v2 * vi[1];
    };
    let full = n - n % L;
    for i in (0..full).step_by(L) {
        for l in 0..L {
            add(&mut acc, v.at(i + l), l);
        }
    }
    for i in full..n {
        add(&mut acc, v.at(i), 0);
    }
    let mut tot = [0.0f64; 16];
    for (t, a) in tot.iter_mut().zip(&acc) {
        *t = a[0];
        for x in &a[1..] {
            *t += x;
        }
    }
    tot[0] = n as f64;
    for (a, b) in s.iter_mut().zip(tot.iter()) {
        *a += b;
    }
}

/// [`add_gas_moments_in`] with `L = 2` for velocities in columns, the same
/// sums bit for bit: for `D = 3` on x86_64 the two partial sums of each
/// moment are the two lanes of an SSE2 register (particles `i`, `i + 1` of
/// each pair), so every lane adds the same products in the same order as the
/// scalar loop, and the lanes are added at the end as there.
#[inline]
pub(crate) fn add_gas_moments_columns<const D: usize>(v: &Columns<'_, D>, s: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if D == 3 {
        // SAFETY: `gas_moments_sse2` needs only SSE2, part of the x86_64 baseline.
        unsafe { gas_moments_sse2([&*v.v[0], &*v.v[1], &*v.v[2]], s) };
        return;
    }
    add_gas_moments_in::<D, 2, _>(v, s)
}

/// The `D = 3` gas moments of [`add_gas_moments_columns`] in SSE2 lanes
/// (`v`: the three velocity columns, of one length).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
fn gas_moments_sse2(v: [&[f32]; 3], s: &mut [f64]) {
    use std::arch::x86_64::*;
    let n = v[0].len();
    let (x, y, z) = (&v[0][..n], &v[1][..n], &v[2][..n]);
    // sums of vx, vy, vz, vx^2, vy^2, vz^2, vx vy, vz vy, |v|^2 vy (lane l:
    // particles i with i % 2 == l, the odd last one in lane 0)
    let mut a = [_mm_setzero_pd(); 9];
    #[inline]
    #[target_feature(enable = "sse2")]
    fn add(a: &mut [__m128d; 9], vx: __m128d, vy: __m128d, vz: __m128d) {
        let (xx, yy, zz) = (_mm_mul_pd(vx, vx), _mm_mul_pd(vy, vy), _mm_mul_pd(vz, vz));
        let v2 = _mm_add_pd(_mm_add_pd(xx, yy), zz);
        a[0] = _mm_add_pd(a[0], vx);
        a[1] = _mm_add_pd(a[1], vy);
        a[2] = _mm_add_pd(a[2], vz);
        a[3] = _mm_add_pd(a[3], xx);
        a[4] = _mm_add_pd(a[4], yy);
        a[5] = _mm_add_pd(a[5], zz);
        a[6] = _mm_add_pd(a[6], _mm_mul_pd(vx, vy));
        a[7] = _mm_add_pd(a[7], _mm_mul_pd(vz, vy));
        a[8] = _mm_add_pd(a[8], _mm_mul_pd(v2, vy));
    }
    let n4 = n - n % 4;
    for ((x4, y4), z4) in x[..n4]
        .chunks_exact(4)
        .zip(y[..n4].chunks_exact(4))
        .zip(z[..n4].chunks_exact(4))
    {
        // SAFETY: each chunk holds 4 `f32` (16 bytes); unaligned loads.
        let (px, py, pz) = unsafe {
            (
                _mm_loadu_ps(x4.as_ptr()),
                _mm_loadu_ps(y4.as_ptr()),
                _mm_loadu_ps(z4.as_ptr()),
            )
        };
        let lo = |p: __m128| _mm_cvtps_pd(p);
        let hi = |p: __m128| _mm_cvtps_pd(_mm_movehl_ps(p, p));
        add(&mut a, lo(px), lo(py), lo(pz));
        add(&mut a, hi(px), hi(py), hi(pz));
    }
    let mut i = n4;
    if n - i >= 2 {
        let p = |c: &[f32]| _mm_set_pd(c[i + 1] as f64, c[i] as f64);
        add(&mut a, p(x), p(y), p(z));
        i += 2;
    }
    // the odd last particle, if any, into lane 0 (scalar, the same operations)
    let last = (i < n).then(|| {
        let (vx, vy, vz) = (x[i] as f64, y[i] as f64, z[i] as f64);
        let (xx, yy, zz) = (vx * vx, vy * vy, vz * vz);
        let v2 = xx + yy + zz;
        [vx, vy, vz, xx, yy, zz, vx * vy, vz * vy, v2 * vy]
    });
    let mut tot = [0.0f64; 10];
    for (m, (t, ak)) in tot[1..].iter_mut().zip(&a).enumerate() {
        let mut l = [0.0f64; 2];
        // SAFETY: `l` holds two `f64` (16 bytes); unaligned store.
        unsafe { _mm_storeu_pd(l.as_mut_ptr(), *ak) };
        if let Some(d) = last {
            l[0] += d[m];
        }
        *t = l[0] + l[1];
    }
    tot[0] = n as f64;
    for (a, b) in s.iter_mut().zip(tot.iter()) {
        *a += b;
    }
}

/// Add the moments of impurity velocities `v` to `s` (length `imp_stride(D)`).
#[inline]
pub(crate) fn add_imp_moments<const D: usize, S: Velocities<D> + ?Sized>(v: &S, s: &mut [f64]) {
    let mut acc = [0.0f64; 9];
    for i in 0..v.count() {
        let vi = v.at(i);
        let mut v2 = 0.0;
        for k in 0..D {
            acc[1 + k] += vi[k];
            v2 += vi[k] * vi[k];
            acc[2 + D + k] += vi[k] * vi[k];
        }
        acc[1 + D] += v2;
        acc[2 + 2 * D] += vi[0] * vi[1];
    }
    acc[0] = v.count() as f64;
    for (a, b) in s.iter_mut().zip(acc.iter()) {
        *a += b;
    }
}

/// Geometry and weights needed to turn sums into fields.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FieldScale {
    pub d: usize,
    pub cells: usize,
    pub dy: f64,
    pub weight: f64,
    pub dt: f64,
}

/// Convert sums into the block profile (time averages of each field per cell).
///
/// With `N` the count and `<.>` averages over all sampled particles of the
/// cell: `n = <N> w/dy`, `U = <v>`, `T_kk = m(<v_k^2> - U_k^2)`,
/// `T = sum_k T_kk/d`, `P_xy = n m(<v_x v_y> - U_x U_y)`, `P_yy = n T_yy`,
/// `q_y = (n m/2)(<v^2 v_y> - U_y <v^2> - 2 U_k <v_k v_y> + 2 U_y U^2)`
/// (kinetic parts; the dilute gas has no collisional transfer), rates per unit
/// volume and time `= sum w/(dy t)`.
pub(crate) fn to_block(s: &Sums, sc: &FieldScale, masses: &[f64]) -> BlockProfile {
    let d = sc.d;
    let nc = sc.cells;
    let ns = masses.len();
    let gs = gas_stride(d);
    let is = imp_stride(d);
    let rs = rate_stride(ns);
    let duration = s.steps as f64 * sc.dt;
    let samples = s.samples.max(1) as f64;
    let vol = sc.dy;
    let rate_scale = if duration > 0.0 {
        sc.weight / (vol * duration)
    } else {
        0.0
    };
    let mut f: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut put = |name: String, c: usize, x: f64| {
        f.entry(name).or_insert_with(|| vec![0.0; nc])[c] = x;
    };
    for c in 0..nc {
        let g = &s.gas[c * gs..(c + 1) * gs];
        let cnt = g[0];
        let n = cnt / samples * sc.weight / vol;
        put(field::N.into(), c, n);
        let (mut u, mut tkk) = ([0.0f64; 3], [0.0f64; 3]);
        let (mut pxy, mut qy) = (0.0, 0.0);
        if cnt > 0.0 {
            for k in 0..d {
                u[k] = g[1 + k] / cnt;
                tkk[k] = g[1 + d + k] / cnt - u[k] * u[k];
            }
            let vxvy = g[1 + 2 * d] / cnt;
            let vzvy = if d == 3 { g[2 + 2 * d] / cnt } else { 0.0 };
            let v2 = (0..d).map(|k| g[1 + d + k]).sum::<f64>() / cnt;
            let v2vy = g[3 * d] / cnt;
            let vyvy = g[1 + d + 1] / cnt;
            let u2 = (0..d).map(|k| u[k] * u[k]).sum::<f64>();
            let ukvkvy = u[0] * vxvy + u[1] * vyvy + if d == 3 { u[2] * vzvy } else { 0.0 };
            pxy = n * (vxvy - u[0] * u[1]);
            qy = 0.5 * n * (v2vy - u[1] * v2 - 2.0 * ukvkvy + 2.0 * u[1] * u2);
        }
        put(field::UX.into(), c, u[0]);
        put(field::UY.into(), c, u[1]);
        put(field::TXX.into(), c, tkk[0]);
        put(field::TYY.into(), c, tkk[1]);
        if d == 3 {
            put(field::TZZ.into(), c, tkk[2]);
        }
        put(field::T.into(), c, tkk.iter().sum::<f64>() / d as f64);
        put(field::PXY.into(), c, pxy);
        put(field::PYY.into(), c, n * tkk[1]);
        put(field::QY.into(), c, qy);
        let r = &s.rates[c * rs..(c + 1) * rs];
        put(field::COLLISION_RATE.into(), c, r[0] * rate_scale);
        put(field::DISSIPATION.into(), c, r[1] * rate_scale);
        put(field::INJECTION.into(), c, r[2] * rate_scale);
        for (k, &m0) in masses.iter().enumerate() {
            let q = &s.imp[(c * ns + k) * is..(c * ns + k + 1) * is];
            let cnt0 = q[0];
            let n0 = cnt0 / samples * sc.weight / vol;
            let (mut u0, mut t0, mut t0kk, mut p0xy) = ([0.0f64; 3], 0.0, [0.0f64; 3], 0.0);
            if cnt0 > 0.0 {
                for kk in 0..d {
                    u0[kk] = q[1 + kk] / cnt0;
                    t0kk[kk] = m0 * (q[2 + d + kk] / cnt0 - u0[kk] * u0[kk]);
                }
                let u2 = (0..d).map(|kk| u0[kk] * u0[kk]).sum::<f64>();
                let v2 = q[1 + d] / cnt0;
                t0 = m0 * (v2 - u2) / d as f64;
                p0xy = n0 * m0 * (q[2 + 2 * d] / cnt0 - u0[0] * u0[1]);
            }
            put(field::impurity(k, field::N0), c, n0);
            put(field::impurity(k, field::T0), c, t0);
            let names = [field::T0XX, field::T0YY, field::T0ZZ];
            for (kk, name) in names.iter().enumerate().take(d) {
                put(field::impurity(k, name), c, t0kk[kk]);
            }
            put(field::impurity(k, field::P0XY), c, p0xy);
            put(field::impurity(k, field::UX0), c, u0[0]);
            put(field::impurity(k, field::UY0), c, u0[1]);
            put(
                field::impurity(k, extra_field::COLLISION_RATE0),
                c,
                r[3 + 3 * k] * rate_scale,
            );
            put(
                field::impurity(k, extra_field::DISSIPATION0),
                c,
                r[4 + 3 * k] * rate_scale,
            );
            put(
                field::impurity(k, extra_field::INJECTION0),
                c,
                r[5 + 3 * k] * rate_scale,
            );
        }
    }
    BlockProfile {
        duration,
        fields: f,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The column moments equal the generic two-lane sums bit for bit, for
    /// every length 0..40 (odd, even, multiples of 4) and d = 2, 3.
    #[test]
    fn column_moments_equal_the_two_lane_sums() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.3) as f32 * 3.0
        };
        for n in 0..40usize {
            let mut c: [Vec<f32>; 3] = std::array::from_fn(|_| (0..n).map(|_| next()).collect());
            let [c0, c1, c2] = &mut c;
            let v3 = Columns::<3> {
                v: [&mut c0[..], &mut c1[..], &mut c2[..]],
            };
            let (mut a, mut b) = (vec![0.5; gas_stride(3)], vec![0.5; gas_stride(3)]);
            add_gas_moments_columns(&v3, &mut a);
            add_gas_moments_in::<3, 2, _>(&v3, &mut b);
            let bits = |s: &[f64]| s.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "d = 3, n = {n}");
            let v2 = Columns::<2> {
                v: [&mut c0[..], &mut c1[..]],
            };
            let (mut a, mut b) = (vec![0.0; gas_stride(2)], vec![0.0; gas_stride(2)]);
            add_gas_moments_columns(&v2, &mut a);
            add_gas_moments_in::<2, 2, _>(&v2, &mut b);
            assert_eq!(bits(&a), bits(&b), "d = 2, n = {n}");
        }
    }
    /// The impurity fields of [`to_block`] from the sums of [`add_imp_moments`] equal
    /// their definitions evaluated directly on the velocities: `T0_kk = m0 <(v_k - U0_k)^2>`,
    /// `T0 = sum_k T0_kk/d`, `P0_xy = n0 m0 <(v_x - U0_x)(v_y - U0_y)>`.
    #[test]
    fn impurity_tensor_fields_match_their_definitions() {
        let m0 = 2.5;
        let v: Vec<[f64; 3]> = (0..7)
            .map(|i| {
                let x = i as f64;
                [
                    0.3 + 0.7 * x.sin(),
                    -0.2 + 0.5 * (1.3 * x).cos(),
                    0.1 * x - 0.4,
                ]
            })
            .collect();
        let sc = FieldScale {
            d: 3,
            cells: 1,
            dy: 0.5,
            weight: 2.0,
            dt: 0.1,
        };
        let mut s = Sums::new(3, 1, 1);
        add_imp_moments(&v[..3], &mut s.imp);
        add_imp_moments(&v[3..], &mut s.imp);
        s.samples = 1;
        s.steps = 1;
        let b = to_block(&s, &sc, &[m0]);
        let n = v.len() as f64;
        let u: [f64; 3] = std::array::from_fn(|k| v.iter().map(|w| w[k]).sum::<f64>() / n);
        let cov =
            |a: usize, c: usize| v.iter().map(|w| (w[a] - u[a]) * (w[c] - u[c])).sum::<f64>() / n;
        let n0 = n * sc.weight / sc.dy;
        let f = |name: &str| b.fields[&field::impurity(0, name)][0];
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * (1.0 + b.abs());
        assert!(close(f(field::N0), n0));
        for (k, name) in [field::T0XX, field::T0YY, field::T0ZZ].iter().enumerate() {
            assert!(close(f(name), m0 * cov(k, k)), "{name}");
        }
        let t0 = m0 * (cov(0, 0) + cov(1, 1) + cov(2, 2)) / 3.0;
        assert!(close(f(field::T0), t0));
        assert!(close(f(field::P0XY), n0 * m0 * cov(0, 1)));
    }
}
