//! Collisions in one cell: white-noise kicks (Case I), then gas-gas and
//! impurity-gas collisions interleaved in time (one merged majorant Poisson
//! process), see `docs/derivations/dsmc_collisions.md`.
//!
//! * Candidate pairs: rate `R = (1/2) N (N-1) w S g_max / dy` (gas-gas,
//!   `S = beta_d sigma^{d-1}`) and `R_k = N_k N w S_k g0max_k / dy`
//!   (impurity species `k`, `S_k = beta_d sigma_bar^{d-1}`). The number of
//!   candidates in the step is Poisson with mean `(R + sum R_k) dt`; each is
//!   of type `k` with probability `R_k/(R + sum R_k)`, which is exactly the
//!   time-ordered merge of the independent Poisson processes. A candidate is
//!   accepted with probability `|g|/g_max` and the contact direction `s` is
//!   then drawn with density proportional to `|s.g|` (hard spheres).
//! * Repeated collisions within a step are allowed: partners are chosen among
//!   the current velocities. Impurities see the gas exactly as a gas particle
//!   does (same instants), so an impurity identical to the gas is
//!   statistically a gas particle.

use granseg_core::collision::{collide_pair, collide_test_particle};
use granseg_core::rng::Rng;
use rand::{Rng as _, RngExt};
use rand_distr::{Distribution, Poisson, StandardNormal};

/// A stored velocity, `[f64; D]` or `[f32; D]`: the kernels load it into
/// `f64`, compute in `f64` and store the result back (rounded to nearest).
pub(crate) trait Velocity<const D: usize>: Copy {
    /// The velocity in double precision.
    fn get(&self) -> [f64; D];
    /// Store `v`.
    fn set(&mut self, v: &[f64; D]);
}

impl<const D: usize> Velocity<D> for [f64; D] {
    #[inline(always)]
    fn get(&self) -> [f64; D] {
        *self
    }
    #[inline(always)]
    fn set(&mut self, v: &[f64; D]) {
        *self = *v;
    }
}

impl<const D: usize> Velocity<D> for [f32; D] {
    #[inline(always)]
    fn get(&self) -> [f64; D] {
        std::array::from_fn(|k| self[k] as f64)
    }
    #[inline(always)]
    fn set(&mut self, v: &[f64; D]) {
        for k in 0..D {
            self[k] = v[k] as f32;
        }
    }
}

/// The velocities of a set of particles, by index: a slice of stored
/// velocities (`[V]`) or per-component columns ([`Columns`], the Boltzmann
/// and Enskog engines). Loads and stores as [`Velocity`].
pub(crate) trait Velocities<const D: usize> {
    /// Number of particles.
    fn count(&self) -> usize;
    /// Velocity of particle `i` in double precision.
    fn at(&self, i: usize) -> [f64; D];
    /// Store `v` as the velocity of particle `i` (rounded to the stored precision).
    fn put(&mut self, i: usize, v: &[f64; D]);
}

impl<const D: usize, V: Velocity<D>> Velocities<D> for [V] {
    #[inline(always)]
    fn count(&self) -> usize {
        self.len()
    }
    #[inline(always)]
    fn at(&self, i: usize) -> [f64; D] {
        self[i].get()
    }
    #[inline(always)]
    fn put(&mut self, i: usize, v: &[f64; D]) {
        self[i].set(v)
    }
}

/// Velocities stored by component (structure of arrays): `v[k][i]` is
/// component `k` of particle `i`, single precision; all columns have the
/// same length.
pub(crate) struct Columns<'a, const D: usize> {
    /// One column per velocity component.
    pub v: [&'a mut [f32]; D],
}

impl<const D: usize> Velocities<D> for Columns<'_, D> {
    #[inline(always)]
    fn count(&self) -> usize {
        self.v[0].len()
    }
    #[inline(always)]
    fn at(&self, i: usize) -> [f64; D] {
        std::array::from_fn(|k| self.v[k][i] as f64)
    }
    #[inline(always)]
    fn put(&mut self, i: usize, w: &[f64; D]) {
        for k in 0..D {
            self.v[k][i] = w[k] as f32;
        }
    }
}

/// Uniform double in `[0, 1)` from 64 random bits.
#[inline(always)]
pub(crate) fn unit(r: u64) -> f64 {
    (r >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Contact unit vector `s` for relative velocity `g` (`g2 = |g|^2 > 0`), with
/// density proportional to `|s.g|` on the unit sphere (orientation irrelevant
/// to the collision rule).
///
/// d = 3: draw `n` uniform on the sphere (Marsaglia 1972) and take
/// `s = (g_hat - n)/|g_hat - n|`: the elastic image of `s` is uniform, which is
/// the hard-sphere law. d = 2: `s = cos(t) g_hat + sin(t) g_hat_perp` with
/// `sin t` uniform in `[-1, 1]`.
#[inline(always)]
pub(crate) fn contact_direction<const D: usize>(g: &[f64; D], g2: f64, rng: &mut Rng) -> [f64; D] {
    let inv_g = 1.0 / g2.sqrt();
    let mut s = [0.0; D];
    if D == 3 {
        loop {
            let a = 2.0 * unit(rng.next_u64()) - 1.0;
            let b = 2.0 * unit(rng.next_u64()) - 1.0;
            let r2 = a * a + b * b;
            if r2 >= 1.0 {
                continue;
            }
            let f = 2.0 * (1.0 - r2).sqrt();
            let n = [a * f, b * f, 1.0 - 2.0 * r2];
            let mut norm2 = 0.0;
            for k in 0..D {
                s[k] = g[k] * inv_g - n[k];
                norm2 += s[k] * s[k];
            }
            if norm2 < 1e-20 {
                continue;
            }
            let inv = 1.0 / norm2.sqrt();
            for sk in s.iter_mut() {
                *sk *= inv;
            }
            return s;
        }
    } else {
        let st = 2.0 * unit(rng.next_u64()) - 1.0;
        let ct = (1.0 - st * st).max(0.0).sqrt();
        let (gx, gy) = (g[0] * inv_g, g[1] * inv_g);
        s[0] = ct * gx - st * gy;
        s[1] = ct * gy + st * gx;
        s
    }
}

/// d = 3 hard spheres, the same law as [`contact_direction`] without its
/// normalisations: returns `h = (s.g) s` for the contact direction
/// `s = (g_hat - n)/|g_hat - n|`, `n` uniform on the unit sphere (Marsaglia
/// 1972, both coordinates from one 64-bit draw, 32 bits each).
///
/// With `w = g - |g| n`: `|w|^2 = 2 (g^2 - |g| n.g)` and
/// `s.g = (g^2 - |g| n.g)/|w| = |w|/2`, so `(s.g) s = w/2`: one square root
/// (`|g|`) and no division, where normalising `g_hat` and `s` costs two square
/// roots and two divisions in series (`docs/derivations/dsmc_performance.md`).
/// The collision rule in terms of `h` is [`collide_pair_h`].
#[inline(always)]
pub(crate) fn contact_impulse_3d<const D: usize>(g: &[f64; D], g2: f64, rng: &mut Rng) -> [f64; D] {
    debug_assert_eq!(D, 3);
    let gn = g2.sqrt();
    loop {
        let r = rng.next_u64();
        let a = (r >> 32) as f64 * (1.0 / (1u64 << 31) as f64) - 1.0;
        let b = (r & 0xFFFF_FFFF) as f64 * (1.0 / (1u64 << 31) as f64) - 1.0;
        let r2 = a * a + b * b;
        if r2 >= 1.0 {
            continue;
        }
        let f = 2.0 * (1.0 - r2).sqrt();
        let n: [f64; D] = std::array::from_fn(|k| match k {
            0 => a * f,
            1 => b * f,
            _ => 1.0 - 2.0 * r2,
        });
        return std::array::from_fn(|k| 0.5 * (g[k] - gn * n[k]));
    }
}

/// The inelastic hard-sphere rule of [`granseg_core::collision::collide_pair`]
/// (`g = v_i - v_j`, unit contact direction `s`) written with `h = (s.g) s`
/// (from [`contact_impulse_3d`]): `v_i -= m_j (1+alpha)/(m_i+m_j) h`,
/// `v_j += m_i (1+alpha)/(m_i+m_j) h` (only `v_i` if `update_j` is false, the
/// test-particle rule of `collide_test_particle`). Returns the energy lost,
/// `(1-alpha^2) m_i m_j / (2 (m_i+m_j)) |h|^2` (`|h|^2 = (s.g)^2`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn collide_pair_h<const D: usize>(
    vi: &mut [f64; D],
    vj: &mut [f64; D],
    mi: f64,
    mj: f64,
    alpha: f64,
    h: &[f64; D],
    update_j: bool,
) -> f64 {
    let inv_m = 1.0 / (mi + mj);
    let kick = (1.0 + alpha) * inv_m;
    let mut h2 = 0.0;
    for k in 0..D {
        vi[k] -= mj * kick * h[k];
        if update_j {
            vj[k] += mi * kick * h[k];
        }
        h2 += h[k] * h[k];
    }
    (1.0 - alpha * alpha) * 0.5 * mi * mj * inv_m * h2
}

/// [`collide_pair_h`] for equal masses (`m_i = m_j = 1`, both updated) with
/// its coefficients computed once per cell: `kick = (1+alpha)/2`,
/// `loss = (1-alpha^2)/4`; `v_i -= kick h`, `v_j += kick h`, returns
/// `loss |h|^2`. The same operations as `collide_pair_h` with the factors
/// `1` dropped (exact), so the same bits.
#[inline(always)]
fn collide_equal_h<const D: usize>(
    vi: &mut [f64; D],
    vj: &mut [f64; D],
    kick: f64,
    loss: f64,
    h: &[f64; D],
) -> f64 {
    let mut h2 = 0.0;
    for k in 0..D {
        vi[k] -= kick * h[k];
        vj[k] += kick * h[k];
        h2 += h[k] * h[k];
    }
    loss * h2
}

/// Mechanical parameters of an impurity species as the kernel needs them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SpeciesKernel {
    /// `mu = m0/m`.
    pub mass: f64,
    /// `alpha0`.
    pub alpha0: f64,
    /// `S_k = beta_d ((1+omega)/2)^{d-1}`.
    pub cross: f64,
}

/// Per-cell inputs of the collision kernel that do not change in the step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellParams {
    pub dt: f64,
    /// `w/dy`: real density per simulated particle in a cell.
    pub w_over_dy: f64,
    /// Gas-gas cross-section `S = beta_d`.
    pub cross: f64,
    pub alpha: f64,
}

/// Per-cell outputs of one step.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CellOut {
    pub collisions: u64,
    pub candidates: u64,
    pub violations: u64,
    pub dissipated: f64,
    pub injected: f64,
}

/// White-noise kicks `dv = a z` to the gas of a cell, `z ~ N(0,1)` per
/// component, with the cell mean of the kicks removed and `a` scaled by
/// `sqrt(N/(N-1))` so that each particle still gains `(d/2) m xi^2 dt`
/// exactly on average and the cell momentum is conserved. Returns the energy
/// injected. For any [`Velocities`].
pub(crate) fn kick_gas_set<const D: usize, S: Velocities<D> + ?Sized>(
    v: &mut S,
    xi2_dt: f64,
    rng: &mut Rng,
) -> f64 {
    let n = v.count();
    if n < 2 || xi2_dt <= 0.0 {
        return 0.0;
    }
    let a = (xi2_dt * n as f64 / (n as f64 - 1.0)).sqrt();
    let mut e0 = 0.0;
    let mut zs = [0.0; D];
    for i in 0..n {
        let mut w = v.at(i);
        for k in 0..D {
            e0 += w[k] * w[k];
            let z: f64 = rng.sample(StandardNormal);
            zs[k] += z;
            w[k] += a * z;
        }
        v.put(i, &w);
    }
    let mut e1 = 0.0;
    for i in 0..n {
        let mut w = v.at(i);
        for k in 0..D {
            w[k] -= a * zs[k] / n as f64;
        }
        v.put(i, &w);
        // the energy of the stored velocity
        let w = v.at(i);
        for k in 0..D {
            e1 += w[k] * w[k];
        }
    }
    0.5 * (e1 - e0)
}

/// Independent white-noise kicks `dv = sqrt(xi^2 dt) z` to test particles of
/// mass `m0`; returns the energy injected. For any [`Velocities`].
pub(crate) fn kick_test_set<const D: usize, S: Velocities<D> + ?Sized>(
    v: &mut S,
    xi2_dt: f64,
    mass: f64,
    rng: &mut Rng,
) -> f64 {
    if xi2_dt <= 0.0 {
        return 0.0;
    }
    let a = xi2_dt.sqrt();
    let mut de = 0.0;
    for i in 0..v.count() {
        let old = v.at(i);
        let mut w = old;
        for wk in w.iter_mut() {
            let z: f64 = rng.sample(StandardNormal);
            *wk += a * z;
        }
        v.put(i, &w);
        let w = v.at(i);
        for k in 0..D {
            de += w[k] * w[k] - old[k] * old[k];
        }
    }
    0.5 * mass * de
}

/// Unit vectors uniform on the sphere for the d = 3 collisions of
/// [`collide_cell`], drawn ahead of the collisions that use them (Marsaglia
/// 1972 as in [`contact_impulse_3d`], 32 bits per coordinate): a refill makes
/// [`DIRECTIONS`] tries without a branch on the rejection (a point outside the
/// unit disk is written and not marked as kept), so the direction of an accepted
/// collision costs no square root and no unpredictable branch on its path.
/// The directions are independent of everything else and each is used once,
/// in order, so the collisions have the same law as with a direction drawn at
/// each collision; unused ones are dropped at the end of the cell.
struct Directions {
    /// The tries of the last refill by component, `n[k][t]`.
    n: [[f64; DIRECTIONS]; 3],
    /// The kept tries not yet used (bit `t`: try `t`).
    keep: u32,
}

/// Tries per refill of [`Directions`] (about `pi/4` of them are kept).
const DIRECTIONS: usize = 16;

impl Directions {
    fn new() -> Self {
        Directions {
            n: [[0.0; DIRECTIONS]; 3],
            keep: 0,
        }
    }

    /// The next direction: the lowest kept try (a refill, about every 12
    /// directions, out of line: the caller's generator is in memory there,
    /// `Stage` of [`collide_cell`]).
    #[inline(always)]
    fn take(&mut self, rng: &mut Rng) -> [f64; 3] {
        if self.keep == 0 {
            self.refill_from(rng);
        }
        let t = self.keep.trailing_zeros() as usize & (DIRECTIONS - 1);
        self.keep &= self.keep - 1;
        [self.n[0][t], self.n[1][t], self.n[2][t]]
    }

    /// [`Directions::refill`] from [`DIRECTIONS`] words of `rng` until at
    /// least one try is kept.
    #[inline(never)]
    fn refill_from(&mut self, rng: &mut Rng) {
        while self.keep == 0 {
            let mut r = [0u64; DIRECTIONS];
            for w in r.iter_mut() {
                *w = rng.next_u64();
            }
            self.refill(&r);
        }
    }

    /// [`DIRECTIONS`] tries from the words `r` (drawn first), in lanes
    /// (`u 2^-31 - 1` for the 32-bit word `u` is computed as the signed
    /// word `u - 2^31` times `2^-31`, the same value, which converts in
    /// SIMD): every try is written, and the mask `keep` marks those inside
    /// the unit disk (none: [`Directions::refill_from`] draws again), so
    /// that there is no compaction loop; [`Directions::take`] uses them in
    /// order.
    #[inline(always)]
    fn refill(&mut self, r: &[u64; DIRECTIONS]) {
        let scale = 1.0 / (1u64 << 31) as f64;
        let coord = |u: u32| (u ^ 0x8000_0000) as i32 as f64 * scale;
        let mut keep = 0u32;
        for t in 0..DIRECTIONS {
            let a = coord((r[t] >> 32) as u32);
            let b = coord(r[t] as u32);
            let r2 = a * a + b * b;
            let f = 2.0 * (1.0 - r2).max(0.0).sqrt();
            self.n[0][t] = a * f;
            self.n[1][t] = b * f;
            self.n[2][t] = 1.0 - 2.0 * r2;
            keep |= u32::from(r2 < 1.0) << t;
        }
        self.keep = keep;
    }
}

/// `h = (s.g) s = (g - |g| n)/2` of [`contact_impulse_3d`] for a given unit
/// vector `n` (uniform on the sphere).
#[inline(always)]
fn impulse_from_direction<const D: usize>(g: &[f64; D], g2: f64, n: &[f64; 3]) -> [f64; D] {
    impulse_with_norm(g, g2.sqrt(), n)
}

/// [`impulse_from_direction`] with `|g| = gn` given.
#[inline(always)]
fn impulse_with_norm<const D: usize>(g: &[f64; D], gn: f64, n: &[f64; 3]) -> [f64; D] {
    std::array::from_fn(|k| 0.5 * (g[k] - gn * n[k]))
}

/// Two distinct uniform indices in `0..n` (`n >= 2`) from 64 random bits.
#[inline(always)]
fn pair(r: u64, n: usize) -> (usize, usize) {
    let i = (((r >> 32) * n as u64) >> 32) as usize;
    let mut j = (((r & 0xFFFF_FFFF) * (n as u64 - 1)) >> 32) as usize;
    if j >= i {
        j += 1;
    }
    (i, j)
}

/// Two distinct uniform indices `(i, j)` in `0..n` and a uniform `u` in
/// `[0, 1)` from one 64-bit word `r` (`2 <= n <= 2^16`), by successive
/// multiplication: `r n = i 2^64 + f1`, `f1 (n-1) = j' 2^64 + f2`,
/// `j = j' + [j' >= i]`, `u = f2 2^-64` (its top 53 bits).
///
/// The `2^64` words map onto the `n (n-1)` pairs in runs of
/// `2^64/(n(n-1))` words (to one word), so the pair probabilities are
/// uniform to a relative `n (n-1) 2^-64` (the 32-bit halves of [`pair`]:
/// `n 2^-32`), and given the pair, `u` is uniform on a grid of spacing
/// `n (n-1) 2^-64 <= 2^-32` (the resolution of a 32-bit threshold).
#[inline(always)]
fn pair_and_unit(r: u64, n: usize) -> (usize, usize, f64) {
    let a = r as u128 * n as u128;
    let i = (a >> 64) as usize;
    let b = (a as u64) as u128 * (n - 1) as u128;
    let mut j = (b >> 64) as usize;
    if j >= i {
        j += 1;
    }
    (i, j, unit(b as u64))
}

/// Largest cell population for [`pair_and_unit`] (threshold resolution
/// `n (n-1) 2^-64 <= 2^-32`); larger cells draw the pair and the threshold
/// from two words ([`pair`], [`unit`]).
const ONE_WORD_MAX: usize = 1 << 16;

/// Candidates per batch of [`collide_cell`] in d = 3 (d = 2: batches of one,
/// the random words in the order of the sequential loop).
const BATCH: usize = 16;

/// Kind of a gas-gas candidate in [`collide_cell`] (impurity species: `k`).
const GAS: usize = usize::MAX;

/// Collisions of one cell over one step. `gas`: gas velocities of the cell;
/// `imp[k]`: velocities of species `k` in the cell; `gmax`: gas-gas
/// majorant of `|g|` (raised when exceeded, for the next steps); `gmax0[k]`
/// the impurity-gas majorants. `out0[k]` receives the impurity collisions.
///
/// d = 3 with at most [`ONE_WORD_MAX`] gas particles: the candidates in
/// batches of [`BATCH`] ([`batches_3d`], `docs/derivations/dsmc_performance.md`
/// 13 and 15); otherwise one candidate after the other ([`sequential`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn collide_cell<const D: usize>(
    p: &CellParams,
    species: &[SpeciesKernel],
    gas: &mut Columns<'_, D>,
    imp: &mut [Columns<'_, D>],
    gmax: &mut f64,
    gmax0: &mut [f64],
    out: &mut CellOut,
    out0: &mut [CellOut],
    rng: &mut Rng,
) {
    let n = gas.count();
    if n == 0 {
        return;
    }
    let nf = n as f64;
    let rate_g = if n >= 2 {
        0.5 * nf * (nf - 1.0) * p.w_over_dy * p.cross * *gmax
    } else {
        0.0
    };
    let mut total = rate_g;
    let mut rates = Vec::with_capacity(species.len());
    for (k, sp) in species.iter().enumerate() {
        let r = imp[k].count() as f64 * nf * p.w_over_dy * sp.cross * gmax0[k];
        rates.push(r);
        total += r;
    }
    if total.is_nan() || total <= 0.0 {
        return;
    }
    let mean = total * p.dt;
    let ncand = if mean < 1e-300 {
        0
    } else {
        match Poisson::new(mean) {
            Ok(d) => {
                let x: f64 = d.sample(rng);
                x as u64
            }
            Err(_) => mean.round() as u64,
        }
    };
    // the generator and the counters in a local `Stage` (kept in registers;
    // written back at the end)
    let mut st = Stage {
        ncand,
        kinds: Kinds {
            total,
            rate_g,
            rates: &rates,
        },
        g_max: *gmax,
        g_max_new: *gmax,
        alpha: p.alpha,
        kick: (1.0 + p.alpha) * 0.5,
        loss: (1.0 - p.alpha * p.alpha) * 0.5 * 0.5,
        species,
        gmax0,
        // largest violating |g| per species (majorants are raised after the step)
        vmax0: vec![0.0f64; species.len()],
        out: *out,
        out0,
        dirs: Directions::new(),
        rng: rng.clone(),
    };
    if D == 3 && n <= ONE_WORD_MAX {
        let [x, y, z] = &mut gas.v[..] else {
            unreachable!("d = 3")
        };
        batches_3d([&mut **x, &mut **y, &mut **z], imp, &mut st);
    } else {
        sequential(gas, imp, &mut st);
    }
    let (g_max_new, vmax0) = (st.g_max_new, st.vmax0);
    (*rng, *out) = (st.rng, st.out);
    *gmax = g_max_new;
    for (k, m) in vmax0.iter().enumerate() {
        if *m > gmax0[k] {
            gmax0[k] = *m;
        }
    }
}

/// The rates of the merged candidate process of a cell: gas-gas `rate_g`,
/// impurity species `rates[k]`, `total` their sum.
struct Kinds<'a> {
    total: f64,
    rate_g: f64,
    rates: &'a [f64],
}

impl Kinds<'_> {
    /// The kind of the next candidate, [`GAS`] or the species `k`: one word
    /// `u` and `u total` against the cumulative rates (no word without
    /// impurities).
    #[inline(always)]
    fn draw(&self, rng: &mut Rng) -> usize {
        if self.rates.is_empty() {
            return GAS;
        }
        let mut u = unit(rng.next_u64()) * self.total;
        if u < self.rate_g {
            return GAS;
        }
        u -= self.rate_g;
        for (k, r) in self.rates.iter().enumerate() {
            if u < *r {
                return k;
            }
            u -= r;
        }
        self.rates.len() - 1
    }
}

/// The state of the collision stage of one cell (inputs, counters, the
/// direction buffer and a copy of the cell's generator). Used only in
/// functions inlined into [`collide_cell`], so that it lives in registers.
struct Stage<'a> {
    ncand: u64,
    kinds: Kinds<'a>,
    /// The gas-gas majorant of the step and the largest `|g|` seen.
    g_max: f64,
    g_max_new: f64,
    alpha: f64,
    /// Gas-gas coefficients of [`collide_equal_h`].
    kick: f64,
    loss: f64,
    species: &'a [SpeciesKernel],
    gmax0: &'a [f64],
    vmax0: Vec<f64>,
    out: CellOut,
    out0: &'a mut [CellOut],
    dirs: Directions,
    rng: Rng,
}

impl Stage<'_> {
    /// The words of an impurity candidate of species `k` (`nk` of them, `n`
    /// gas particles): impurity and gas partner from the 32-bit halves of
    /// one word, then the threshold word; returns `(i, j, (u g0max_k)^2)`.
    #[inline(always)]
    fn impurity_words(&mut self, k: usize, nk: usize, n: usize) -> (usize, usize, f64) {
        self.out0[k].candidates += 1;
        let r = self.rng.next_u64();
        let i = (((r >> 32) * nk as u64) >> 32) as usize;
        let j = (((r & 0xFFFF_FFFF) * n as u64) >> 32) as usize;
        let lim = unit(self.rng.next_u64()) * self.gmax0[k];
        (i, j, lim * lim)
    }

    /// An impurity candidate of species `k`: impurity `i`, gas partner
    /// velocity `vj`, threshold `lim2 = (u g0max_k)^2`: tested on the current
    /// velocities and collided by the test-particle rule (only the impurity
    /// changes).
    #[inline(always)]
    fn impurity_candidate<const D: usize>(
        &mut self,
        k: usize,
        imps: &mut Columns<'_, D>,
        i: usize,
        vj: [f64; D],
        lim2: f64,
    ) {
        let sp = &self.species[k];
        let vi = imps.at(i);
        let mut g = [0.0; D];
        let mut g2 = 0.0;
        for kk in 0..D {
            g[kk] = vi[kk] - vj[kk];
            g2 += g[kk] * g[kk];
        }
        let gm = self.gmax0[k];
        let o = &mut self.out0[k];
        if g2 > gm * gm {
            o.violations += 1;
            self.vmax0[k] = self.vmax0[k].max(g2.sqrt());
        } else if lim2 >= g2 {
            return;
        }
        let mut a = vi;
        o.dissipated += if D == 3 {
            let h = impulse_from_direction(&g, g2, &self.dirs.take(&mut self.rng));
            let mut b = vj;
            collide_pair_h(&mut a, &mut b, sp.mass, 1.0, sp.alpha0, &h, false)
        } else {
            let s = contact_direction(&g, g2, &mut self.rng);
            collide_test_particle(&mut a, &vj, sp.mass, 1.0, sp.alpha0, &s)
        };
        imps.put(i, &a);
        o.collisions += 1;
    }

    /// An accepted gas-gas candidate with relative velocity `g = vi - vj`
    /// (`|g|^2 = g2`, `|g| = gn`): d = 3 the impulse form with a buffered
    /// direction, d = 2 [`contact_direction`]. Updates `vi`, `vj` and the
    /// counters.
    #[inline(always)]
    fn gas_collision<const D: usize>(
        &mut self,
        vi: &mut [f64; D],
        vj: &mut [f64; D],
        g: &[f64; D],
        g2: f64,
        gn: f64,
    ) {
        self.out.dissipated += if D == 3 {
            let h = impulse_with_norm(g, gn, &self.dirs.take(&mut self.rng));
            collide_equal_h(vi, vj, self.kick, self.loss, &h)
        } else {
            let s = contact_direction(g, g2, &mut self.rng);
            collide_pair(vi, vj, 1.0, 1.0, self.alpha, &s)
        };
        self.out.collisions += 1;
    }
}

/// The candidates one after the other (d = 2, or more than [`ONE_WORD_MAX`]
/// gas particles): kind, pair and threshold from separate words ([`pair`],
/// [`unit`]), the test on the current velocities, the collision.
#[inline(always)]
fn sequential<const D: usize>(
    gas: &mut Columns<'_, D>,
    imp: &mut [Columns<'_, D>],
    st: &mut Stage<'_>,
) {
    let n = gas.count();
    let gm2 = st.g_max * st.g_max;
    for _ in 0..st.ncand {
        let k = st.kinds.draw(&mut st.rng);
        if k != GAS {
            let (i, j, lim2) = st.impurity_words(k, imp[k].count(), n);
            st.impurity_candidate(k, &mut imp[k], i, gas.at(j), lim2);
            continue;
        }
        st.out.candidates += 1;
        let (i, j) = pair(st.rng.next_u64(), n);
        let lim = unit(st.rng.next_u64()) * st.g_max;
        let (mut vi, mut vj) = (gas.at(i), gas.at(j));
        let g: [f64; D] = std::array::from_fn(|k| vi[k] - vj[k]);
        let mut g2 = 0.0;
        for gk in g.iter() {
            g2 += gk * gk;
        }
        if g2 > gm2 {
            st.out.violations += 1;
            st.g_max_new = st.g_max_new.max(g2.sqrt());
        } else if lim * lim >= g2 {
            continue;
        }
        st.gas_collision(&mut vi, &mut vj, &g, g2, g2.sqrt());
        gas.put(i, &vi);
        gas.put(j, &vj);
    }
}

/// d = 3, at most [`ONE_WORD_MAX`] gas particles (columns `v`, one common
/// length `n`): the candidates in batches of [`BATCH`]
/// (`docs/derivations/dsmc_performance.md` 13, 15):
///
/// 1. the random words of every candidate of the batch (kind, pair and
///    acceptance threshold `(u g_max)^2` from one word, [`pair_and_unit`]);
/// 2. for all lanes ([`batch_test`]), `g`, `g^2` and `|g|` from the
///    velocities at the start of the batch, and without branches the bit
///    mask of the candidates that the sequential test would not reject
///    (`g^2 > g_max^2 or (u g_max)^2 < g^2`, or NaN); impurity candidates
///    are always set;
/// 3. the set bits in order: a candidate that is not stale collides with
///    the `g`, `g^2`, `|g|` of (2), a stale one is tested again on the
///    current velocities; a gas-gas collision of `(i, j)` marks the later
///    candidates of the batch that involve `i` or `j` ([`Marks`]) as to
///    visit and stale.
///
/// A candidate whose bit stays clear failed the test on velocities that are
/// still its current ones, so every accept/reject decision is that of the
/// sequential loop with the same random words; only the assignment of the
/// (independent, uniform) words to the candidates differs, which leaves the
/// Markov chain unchanged. (Impurity collisions change only the impurity:
/// test-particle rule.)
#[inline(always)]
fn batches_3d<const D: usize>(v: [&mut [f32]; 3], imp: &mut [Columns<'_, D>], st: &mut Stage<'_>) {
    // one length for the three columns: one bounds check per index
    let [x, y, z] = v;
    let n = x.len();
    let (y, z) = (&mut y[..n], &mut z[..n]);
    let gm2 = st.g_max * st.g_max;
    // per candidate of the batch: kind, the gas pair (0, 0 for an impurity
    // candidate), the impurity pair (impurity, gas partner) and (u g_max)^2
    let mut kind = [GAS; BATCH];
    let (mut gi, mut gj) = ([0u32; BATCH], [0u32; BATCH]);
    let (mut ii, mut ij) = ([0usize; BATCH], [0usize; BATCH]);
    let mut lim2 = [0.0f64; BATCH];
    // (2): g, g^2 and |g| per candidate
    let mut lanes = Lanes::default();
    let mut left = st.ncand;
    while left > 0 {
        let kb = left.min(BATCH as u64) as usize;
        left -= kb as u64;
        // (1) the random words (without impurities in a loop of its own,
        // the generator in registers; `kind` stays GAS)
        let mut imp_mask = 0u32;
        if st.kinds.rates.is_empty() {
            st.out.candidates += kb as u64;
            let mut rng = st.rng.clone();
            for q in 0..kb {
                let (i, j, u) = pair_and_unit(rng.next_u64(), n);
                gi[q] = i as u32;
                gj[q] = j as u32;
                let lim = u * st.g_max;
                lim2[q] = lim * lim;
            }
            st.rng = rng;
        } else {
            for q in 0..kb {
                let k = st.kinds.draw(&mut st.rng);
                kind[q] = k;
                if k == GAS {
                    st.out.candidates += 1;
                    let (i, j, u) = pair_and_unit(st.rng.next_u64(), n);
                    gi[q] = i as u32;
                    gj[q] = j as u32;
                    let lim = u * st.g_max;
                    lim2[q] = lim * lim;
                } else {
                    let (i, j, l2) = st.impurity_words(k, imp[k].count(), n);
                    (ii[q], ij[q], lim2[q]) = (i, j, l2);
                    gi[q] = 0;
                    gj[q] = 0;
                    imp_mask |= 1 << q;
                }
            }
        }
        // (2) the gas-gas tests on the velocities at the start of the batch,
        // over the whole batch (lanes past kb hold valid indices of earlier
        // candidates and are masked out)
        let pass = batch_test([&*x, &*y, &*z], &gi, &gj, &lim2, gm2, &mut lanes);
        let valid = (1u32 << kb) - 1;
        let mut todo = (pass | imp_mask) & valid;
        // candidates whose particles may have changed since (2): tested again
        let mut stale = imp_mask;
        let marks = Marks::new(&gi, &gj);
        // (3) the set bits in order
        while todo != 0 {
            let q = todo.trailing_zeros() as usize;
            todo &= todo - 1;
            let k = kind[q];
            if k != GAS {
                let j = ij[q];
                let vj = std::array::from_fn(|c| [&*x, &*y, &*z][c][j] as f64);
                st.impurity_candidate(k, &mut imp[k], ii[q], vj, lim2[q]);
                continue;
            }
            let (i, j) = (gi[q] as usize, gj[q] as usize);
            let mut vi = [x[i] as f64, y[i] as f64, z[i] as f64];
            let mut vj = [x[j] as f64, y[j] as f64, z[j] as f64];
            // g, g^2 and |g| are those of (2) unless the candidate is stale
            let (g, g2, gn) = if stale & (1 << q) != 0 {
                let g: [f64; 3] = std::array::from_fn(|c| vi[c] - vj[c]);
                let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                if g2 > gm2 {
                    st.out.violations += 1;
                    st.g_max_new = st.g_max_new.max(g2.sqrt());
                } else if lim2[q] >= g2 {
                    continue;
                }
                (g, g2, g2.sqrt())
            } else {
                let g2 = lanes.g2[q];
                if g2 > gm2 {
                    st.out.violations += 1;
                    st.g_max_new = st.g_max_new.max(lanes.gn[q]);
                }
                (std::array::from_fn(|c| lanes.g[c][q]), g2, lanes.gn[q])
            };
            st.gas_collision(&mut vi, &mut vj, &g, g2, gn);
            (x[i], y[i], z[i]) = (vi[0] as f32, vi[1] as f32, vi[2] as f32);
            (x[j], y[j], z[j]) = (vj[0] as f32, vj[1] as f32, vj[2] as f32);
            // later candidates of the batch that involve i or j: tested
            // again in (3) on the current velocities whatever (2) said
            let hit = marks.hits(i as u32, j as u32) & valid & (!1u32 << q);
            todo |= hit;
            stale |= hit;
        }
    }
}

/// Step (2) of [`batches_3d`] per lane: `g = v_i - v_j` (by component),
/// `g^2 = (g_x^2 + g_y^2) + g_z^2` and `|g|`, in `f64` from the stored `f32`.
#[derive(Default)]
struct Lanes {
    g: [[f64; BATCH]; 3],
    g2: [f64; BATCH],
    gn: [f64; BATCH],
}

/// Step (2) of [`batches_3d`]: fills `lanes` for the pairs `(gi, gj)` and
/// returns the mask of the lanes that the sequential test would not reject
/// (`g^2 > gm2`, or `lim2 < g^2`, or `g^2` NaN). AVX2: four lanes per
/// register, the twelve `f32` of a register's six components gathered by
/// scalar loads and converted together; the same operations in the same
/// order as the scalar fallback (no FMA), so the same bits.
#[inline(always)]
fn batch_test(
    v: [&[f32]; 3],
    gi: &[u32; BATCH],
    gj: &[u32; BATCH],
    lim2: &[f64; BATCH],
    gm2: f64,
    lanes: &mut Lanes,
) -> u32 {
    #[cfg(target_feature = "avx2")]
    {
        // SAFETY: compiled only for targets with AVX2 (the build's target
        // features), where the AVX2 instructions of `batch_test_avx2` exist.
        unsafe { batch_test_avx2(v, gi, gj, lim2, gm2, lanes) }
    }
    #[cfg(not(target_feature = "avx2"))]
    {
        batch_test_scalar(v, gi, gj, lim2, gm2, lanes)
    }
}

/// Scalar body of [`batch_test`] (the build without AVX2, and the reference
/// of the AVX2 body in the tests).
#[cfg_attr(target_feature = "avx2", allow(dead_code))]
#[inline(always)]
fn batch_test_scalar(
    v: [&[f32]; 3],
    gi: &[u32; BATCH],
    gj: &[u32; BATCH],
    lim2: &[f64; BATCH],
    gm2: f64,
    lanes: &mut Lanes,
) -> u32 {
    let mut pass = 0u32;
    for q in 0..BATCH {
        let (i, j) = (gi[q] as usize, gj[q] as usize);
        let g: [f64; 3] = std::array::from_fn(|c| v[c][i] as f64 - v[c][j] as f64);
        let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        for c in 0..3 {
            lanes.g[c][q] = g[c];
        }
        lanes.g2[q] = g2;
        lanes.gn[q] = g2.sqrt();
        // the complement of the rejection of (3) (NaN: not rejected)
        let p = (g2 > gm2) | (lim2[q] < g2) | g2.is_nan();
        pass |= u32::from(p) << q;
    }
    pass
}

/// AVX2 body of [`batch_test`].
#[cfg(target_feature = "avx2")]
#[target_feature(enable = "avx2")]
#[inline]
fn batch_test_avx2(
    v: [&[f32]; 3],
    gi: &[u32; BATCH],
    gj: &[u32; BATCH],
    lim2: &[f64; BATCH],
    gm2: f64,
    lanes: &mut Lanes,
) -> u32 {
    use std::arch::x86_64::*;
    let gm2v = _mm256_set1_pd(gm2);
    let mut pass = 0u32;
    for c in 0..BATCH / 4 {
        let q = 4 * c;
        let col = |w: &[f32], p: &[u32; BATCH]| {
            _mm256_cvtps_pd(_mm_setr_ps(
                w[p[q] as usize],
                w[p[q + 1] as usize],
                w[p[q + 2] as usize],
                w[p[q + 3] as usize],
            ))
        };
        let g: [__m256d; 3] = std::array::from_fn(|k| _mm256_sub_pd(col(v[k], gi), col(v[k], gj)));
        let g2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(g[0], g[0]), _mm256_mul_pd(g[1], g[1])),
            _mm256_mul_pd(g[2], g[2]),
        );
        let l2 = _mm256_setr_pd(lim2[q], lim2[q + 1], lim2[q + 2], lim2[q + 3]);
        // the complement of the rejection of (3) (NaN: not rejected)
        let p = _mm256_or_pd(
            _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(g2, gm2v),
                _mm256_cmp_pd::<_CMP_LT_OQ>(l2, g2),
            ),
            _mm256_cmp_pd::<_CMP_UNORD_Q>(g2, g2),
        );
        pass |= (_mm256_movemask_pd(p) as u32) << q;
        let store = |dst: &mut [f64; BATCH], x: __m256d| {
            let d = &mut dst[q..q + 4];
            // SAFETY: `d` is four f64 in bounds (sliced above); unaligned store.
            unsafe { _mm256_storeu_pd(d.as_mut_ptr(), x) }
        };
        for (k, gk) in g.iter().enumerate() {
            store(&mut lanes.g[k], *gk);
        }
        store(&mut lanes.g2, g2);
        store(&mut lanes.gn, _mm256_sqrt_pd(g2));
    }
    pass
}

/// The gas indices of the candidates of a batch, for the marking after a
/// gas-gas collision (step 3 of [`batches_3d`]): the lanes whose pair shares
/// a particle with `(i, j)`. AVX2: the 16 indices of each side as `u16`
/// lanes of one register (indices below [`ONE_WORD_MAX`]), four `vpcmpeqw`.
#[derive(Clone, Copy)]
struct Marks {
    #[cfg(target_feature = "avx2")]
    lanes: [std::arch::x86_64::__m256i; 2],
    #[cfg(not(target_feature = "avx2"))]
    lanes: [[u32; BATCH]; 2],
}

impl Marks {
    #[inline(always)]
    fn new(gi: &[u32; BATCH], gj: &[u32; BATCH]) -> Self {
        #[cfg(target_feature = "avx2")]
        {
            // SAFETY: compiled only for targets with AVX2.
            unsafe { Self::new_avx2(gi, gj) }
        }
        #[cfg(not(target_feature = "avx2"))]
        {
            Marks { lanes: [*gi, *gj] }
        }
    }

    #[cfg(target_feature = "avx2")]
    #[target_feature(enable = "avx2")]
    #[inline]
    fn new_avx2(gi: &[u32; BATCH], gj: &[u32; BATCH]) -> Self {
        use std::arch::x86_64::*;
        // u32 -> u16 (all below 2^16): packus works within 128-bit halves,
        // the permutation restores the lane order
        let pack = |p: &[u32; BATCH]| {
            let h = |o: usize| {
                _mm256_setr_epi32(
                    p[o] as i32,
                    p[o + 1] as i32,
                    p[o + 2] as i32,
                    p[o + 3] as i32,
                    p[o + 4] as i32,
                    p[o + 5] as i32,
                    p[o + 6] as i32,
                    p[o + 7] as i32,
                )
            };
            _mm256_permute4x64_epi64::<0b11_01_10_00>(_mm256_packus_epi32(h(0), h(8)))
        };
        Marks {
            lanes: [pack(gi), pack(gj)],
        }
    }

    /// Bit `q` set if candidate `q` involves `i` or `j`.
    #[inline(always)]
    fn hits(&self, i: u32, j: u32) -> u32 {
        #[cfg(target_feature = "avx2")]
        {
            // SAFETY: compiled only for targets with AVX2.
            unsafe { self.hits_avx2(i, j) }
        }
        #[cfg(not(target_feature = "avx2"))]
        {
            hits_scalar(&self.lanes[0], &self.lanes[1], i, j)
        }
    }

    #[cfg(target_feature = "avx2")]
    #[target_feature(enable = "avx2")]
    #[inline]
    fn hits_avx2(&self, i: u32, j: u32) -> u32 {
        use std::arch::x86_64::*;
        let (vi, vj) = (_mm256_set1_epi16(i as i16), _mm256_set1_epi16(j as i16));
        let [a, b] = self.lanes;
        let m = _mm256_or_si256(
            _mm256_or_si256(_mm256_cmpeq_epi16(a, vi), _mm256_cmpeq_epi16(a, vj)),
            _mm256_or_si256(_mm256_cmpeq_epi16(b, vi), _mm256_cmpeq_epi16(b, vj)),
        );
        // 16 lanes of 0 / -1 to bytes (saturating), one bit per lane
        let p = _mm_packs_epi16(_mm256_castsi256_si128(m), _mm256_extracti128_si256::<1>(m));
        _mm_movemask_epi8(p) as u32
    }
}

/// Scalar [`Marks::hits`]: bit `q` set if `(gi[q], gj[q])` contains `i` or `j`
/// (the build without AVX2, and the reference of the AVX2 version in the tests).
#[cfg_attr(target_feature = "avx2", allow(dead_code))]
#[inline(always)]
fn hits_scalar(gi: &[u32; BATCH], gj: &[u32; BATCH], i: u32, j: u32) -> u32 {
    let mut hit = 0u32;
    for q in 0..BATCH {
        let h = (gi[q] == i) | (gi[q] == j) | (gj[q] == i) | (gj[q] == j);
        hit |= u32::from(h) << q;
    }
    hit
}

#[cfg(test)]
mod tests {
    use super::*;
    use granseg_core::rng::stream;

    /// The kernels selected for the batch (AVX2 in the x86-64-v3 build) give
    /// the bits of their scalar references: step (2)'s lanes and pass mask
    /// (including NaN velocities, `g^2` above the majorant and thresholds on
    /// both sides), and the marking's hit masks (indices up to `2^16 - 1`,
    /// repeated indices, `i` or `j` absent).
    #[test]
    fn batch_kernels_equal_their_scalar_references() {
        let mut rng = stream(29, 0, 0, 0);
        let n = 40usize;
        let mut cols: [Vec<f32>; 3] = std::array::from_fn(|_| {
            (0..n)
                .map(|_| (4.0 * unit(rng.next_u64()) - 2.0) as f32)
                .collect()
        });
        cols[1][7] = f32::NAN;
        let v = [&cols[0][..], &cols[1][..], &cols[2][..]];
        for round in 0..2000 {
            let mut gi = [0u32; BATCH];
            let mut gj = [0u32; BATCH];
            let mut lim2 = [0.0f64; BATCH];
            for q in 0..BATCH {
                gi[q] = (rng.next_u64() % n as u64) as u32;
                gj[q] = (rng.next_u64() % n as u64) as u32;
                lim2[q] = 16.0 * unit(rng.next_u64());
            }
            let gm2 = if round % 3 == 0 { 2.0 } else { 48.0 };
            let (mut a, mut b) = (Lanes::default(), Lanes::default());
            let pa = batch_test(v, &gi, &gj, &lim2, gm2, &mut a);
            let pb = batch_test_scalar(v, &gi, &gj, &lim2, gm2, &mut b);
            assert_eq!(pa, pb);
            let bits = |l: &Lanes| {
                let mut x: Vec<u64> = l.g.iter().flatten().map(|y| y.to_bits()).collect();
                x.extend(l.g2.iter().chain(&l.gn).map(|y| y.to_bits()));
                x
            };
            assert_eq!(bits(&a), bits(&b));
            // marking, with indices spread over the u16 range
            let wide = |x: u32| (x * 1637) % (ONE_WORD_MAX as u32);
            let (wi, wj) = (gi.map(wide), gj.map(wide));
            let m = Marks::new(&wi, &wj);
            for (i, j) in [
                (wi[0], wj[5]),
                (wi[3], 65535),
                (65534, 65535),
                (wj[15], wj[15]),
            ] {
                assert_eq!(m.hits(i, j), hits_scalar(&wi, &wj, i, j));
            }
        }
    }

    /// `pair_and_unit`: distinct indices in range (also at the extreme words
    /// and `n = 2^16`); for `n = 5` the 20 ordered pairs equally likely
    /// (chi-square, 19 degrees of freedom, below 19 + 6 sqrt(38)) and `u`
    /// uniform given the pair (mean 1/2 and mean square 1/3 per pair, to 5
    /// standard errors), 2e6 words.
    #[test]
    fn one_word_pair_and_threshold_are_uniform_and_independent() {
        for n in [2usize, 3, 1000, ONE_WORD_MAX] {
            for r in [0, 1, u64::MAX, u64::MAX - 1, 1 << 63] {
                let (i, j, u) = pair_and_unit(r, n);
                assert!(i < n && j < n && i != j && (0.0..1.0).contains(&u));
            }
        }
        let mut rng = stream(13, 0, 0, 0);
        let (n, draws) = (5usize, 2_000_000);
        let mut count = vec![0.0f64; n * n];
        let (mut m1, mut m2) = (vec![0.0f64; n * n], vec![0.0f64; n * n]);
        for _ in 0..draws {
            let (i, j, u) = pair_and_unit(rng.next_u64(), n);
            assert!(i < n && j < n && i != j);
            count[i * n + j] += 1.0;
            m1[i * n + j] += u;
            m2[i * n + j] += u * u;
        }
        let e = draws as f64 / (n * (n - 1)) as f64;
        let mut chi2 = 0.0;
        for i in 0..n {
            for j in (0..n).filter(|&j| j != i) {
                let c = count[i * n + j];
                chi2 += (c - e) * (c - e) / e;
                let (a, b) = (m1[i * n + j] / c, m2[i * n + j] / c);
                assert!(
                    (a - 0.5).abs() < 5.0 * (1.0 / 12.0 / c).sqrt(),
                    "{i} {j} {a}"
                );
                // var(u^2) = 1/5 - 1/9
                assert!(
                    (b - 1.0 / 3.0).abs() < 5.0 * (4.0 / 45.0 / c).sqrt(),
                    "{i} {j} {b}"
                );
            }
        }
        assert!(chi2 < 19.0 + 6.0 * 38f64.sqrt(), "chi2 = {chi2}");
    }

    /// The sequential loop of the collisions of one cell (d = 3), the random
    /// words of each batch of `BATCH` candidates drawn first as in
    /// `collide_cell`, then every candidate tested in order on the current
    /// velocities (no masks).
    #[allow(clippy::too_many_arguments)]
    fn sequential_reference<S: Velocities<3>>(
        p: &CellParams,
        species: &[SpeciesKernel],
        gas: &mut S,
        imp: &mut [S],
        gmax: &mut f64,
        gmax0: &mut [f64],
        out: &mut CellOut,
        out0: &mut [CellOut],
        rng: &mut Rng,
    ) {
        let n = gas.count();
        let nf = n as f64;
        let rate_g = 0.5 * nf * (nf - 1.0) * p.w_over_dy * p.cross * *gmax;
        let rates: Vec<f64> = species
            .iter()
            .enumerate()
            .map(|(k, sp)| imp[k].count() as f64 * nf * p.w_over_dy * sp.cross * gmax0[k])
            .collect();
        let total = rate_g + rates.iter().sum::<f64>();
        let x: f64 = Poisson::new(total * p.dt).unwrap().sample(rng);
        let mut left = x as u64;
        let g_max = *gmax;
        let mut g_max_new = g_max;
        let mut vmax0 = vec![0.0f64; species.len()];
        let mut dirs = Directions::new();
        while left > 0 {
            let kb = left.min(BATCH as u64) as usize;
            left -= kb as u64;
            // (kind, i, j, threshold)
            let mut c = Vec::new();
            for _ in 0..kb {
                let mut kind = GAS;
                if !species.is_empty() {
                    let mut u = unit(rng.next_u64()) * total;
                    if u >= rate_g {
                        u -= rate_g;
                        kind = rates.len() - 1;
                        for (k, r) in rates.iter().enumerate() {
                            if u < *r {
                                kind = k;
                                break;
                            }
                            u -= r;
                        }
                    }
                }
                if kind == GAS {
                    let (i, j, u) = pair_and_unit(rng.next_u64(), n);
                    c.push((kind, i, j, u * g_max));
                } else {
                    let r = rng.next_u64();
                    let i = (((r >> 32) * imp[kind].count() as u64) >> 32) as usize;
                    let j = (((r & 0xFFFF_FFFF) * n as u64) >> 32) as usize;
                    c.push((kind, i, j, unit(rng.next_u64()) * gmax0[kind]));
                }
            }
            for (kind, i, j, lim) in c {
                let (mi, gm, alpha) = if kind == GAS {
                    (1.0, g_max, p.alpha)
                } else {
                    (species[kind].mass, gmax0[kind], species[kind].alpha0)
                };
                let vi = if kind == GAS {
                    gas.at(i)
                } else {
                    imp[kind].at(i)
                };
                let vj = gas.at(j);
                let g: [f64; 3] = std::array::from_fn(|k| vi[k] - vj[k]);
                let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                let o = if kind == GAS {
                    &mut *out
                } else {
                    &mut out0[kind]
                };
                o.candidates += 1;
                if g2 > gm * gm {
                    o.violations += 1;
                    if kind == GAS {
                        g_max_new = g_max_new.max(g2.sqrt());
                    } else {
                        vmax0[kind] = vmax0[kind].max(g2.sqrt());
                    }
                } else if lim * lim >= g2 {
                    continue;
                }
                let h = impulse_from_direction(&g, g2, &dirs.take(rng));
                let (mut a, mut b) = (vi, vj);
                o.dissipated += collide_pair_h(&mut a, &mut b, mi, 1.0, alpha, &h, kind == GAS);
                o.collisions += 1;
                if kind == GAS {
                    gas.put(i, &a);
                    gas.put(j, &b);
                } else {
                    imp[kind].put(i, &a);
                }
            }
        }
        *gmax = g_max_new;
        for (k, m) in vmax0.iter().enumerate() {
            gmax0[k] = gmax0[k].max(*m);
        }
    }

    /// The batched candidate loop of `collide_cell` makes the decisions of
    /// the sequential loop: a plain loop that draws each batch's words in the
    /// same way and then tests every candidate in order on the current
    /// velocities gives the same velocities, counts and majorants to the bit.
    /// Small cells (3-14 gas particles, 1-4 impurities) with many candidates
    /// per step, so that candidates of a batch often share a particle, and
    /// majorants below the largest `|g|` (violations).
    #[test]
    fn batched_candidates_decide_as_the_sequential_loop() {
        let species = [
            SpeciesKernel {
                mass: 2.0,
                alpha0: 0.8,
                cross: 1.3,
            },
            SpeciesKernel {
                mass: 0.5,
                alpha0: 1.0,
                cross: 0.7,
            },
        ];
        let mut checked = 0;
        for t in 0..400u64 {
            let mut rng = stream(11, t, 0, 0);
            let n = 3 + (t % 12) as usize;
            let ns = (t % 3) as usize;
            let p = CellParams {
                dt: 0.3,
                w_over_dy: 4.0,
                cross: 1.0,
                alpha: if t % 2 == 0 { 1.0 } else { 0.9 },
            };
            let mut rv = || -> [f32; 3] {
                std::array::from_fn(|_| (2.0 * unit(rng.next_u64()) - 1.0) as f32)
            };
            let gas0: Vec<[f32; 3]> = (0..n).map(|_| rv()).collect();
            let imp0: Vec<Vec<[f32; 3]>> = (0..ns)
                .map(|k| (0..1 + (t as usize + k) % 4).map(|_| rv()).collect())
                .collect();
            let gmax0_start: Vec<f64> = (0..ns).map(|k| 0.6 + 0.4 * k as f64).collect();
            let sp = &species[..ns];
            // the batched kernel and the reference, on copies of the same cell
            let run = |batched: bool| {
                let mut g: [Vec<f32>; 3] =
                    std::array::from_fn(|k| gas0.iter().map(|v| v[k]).collect());
                let mut im: Vec<[Vec<f32>; 3]> = imp0
                    .iter()
                    .map(|s| std::array::from_fn(|k| s.iter().map(|v| v[k]).collect()))
                    .collect();
                let (mut gm, mut gm0) = (0.8, gmax0_start.clone());
                let (mut out, mut out0) = (CellOut::default(), vec![CellOut::default(); ns]);
                let mut r = stream(12, t, 0, 0);
                {
                    let [g0, g1, g2] = &mut g;
                    let mut gc = Columns { v: [g0, g1, g2] };
                    let mut ic: Vec<Columns<3>> = im
                        .iter_mut()
                        .map(|[a, b, c]| Columns { v: [a, b, c] })
                        .collect();
                    let (gm, gm0, out, out0) = (&mut gm, &mut gm0, &mut out, &mut out0);
                    if batched {
                        collide_cell(&p, sp, &mut gc, &mut ic, gm, gm0, out, out0, &mut r);
                    } else {
                        sequential_reference(&p, sp, &mut gc, &mut ic, gm, gm0, out, out0, &mut r);
                    }
                }
                let counts = |o: &CellOut| {
                    (
                        o.collisions,
                        o.candidates,
                        o.violations,
                        o.dissipated.to_bits(),
                    )
                };
                (
                    g,
                    im,
                    gm.to_bits(),
                    gm0.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                    counts(&out),
                    out0.iter().map(counts).collect::<Vec<_>>(),
                    r.next_u64(),
                )
            };
            let (x, y) = (run(true), run(false));
            assert_eq!(x, y, "case {t}");
            let out = CellOut {
                collisions: (x.4).0,
                ..CellOut::default()
            };
            checked += out.collisions;
        }
        assert!(checked > 10_000, "{checked}");
    }

    /// `collide_pair_h` with `h` from `contact_impulse_3d` is
    /// `collide_pair` / `collide_test_particle` with the normalised contact
    /// direction `s = w/|w|`, `w = 2h` (independent evaluation of the same law).
    #[test]
    fn impulse_form_matches_the_core_collision_rule() {
        let mut rng = stream(5, 0, 0, 0);
        for t in 0..2000 {
            let vi: [f64; 3] = std::array::from_fn(|_| 2.0 * unit(rng.next_u64()) - 1.0);
            let vj: [f64; 3] = std::array::from_fn(|_| 3.0 * unit(rng.next_u64()) - 1.5);
            let (mi, mj, alpha) = if t % 2 == 0 {
                (1.0, 1.0, 0.9)
            } else {
                (2.5, 1.0, 0.7)
            };
            let g: [f64; 3] = std::array::from_fn(|k| vi[k] - vj[k]);
            let g2: f64 = g.iter().map(|x| x * x).sum();
            let h = contact_impulse_3d(&g, g2, &mut rng);
            let hn = h.iter().map(|x| x * x).sum::<f64>().sqrt();
            let s: [f64; 3] = std::array::from_fn(|k| h[k] / hn);
            // h = (s.g) s with s.g >= 0
            let sg: f64 = (0..3).map(|k| s[k] * g[k]).sum();
            assert!((sg - hn).abs() < 1e-12 * g2.sqrt().max(1.0), "{sg} {hn}");
            let (mut a, mut b) = (vi, vj);
            let lost = collide_pair_h(&mut a, &mut b, mi, mj, alpha, &h, true);
            let (mut a2, mut b2) = (vi, vj);
            let lost2 = collide_pair(&mut a2, &mut b2, mi, mj, alpha, &s);
            let (mut a3, mut b3) = (vi, vj);
            let lost3 = collide_pair_h(&mut a3, &mut b3, mi, mj, alpha, &h, false);
            let mut a4 = vi;
            let lost4 = collide_test_particle(&mut a4, &vj, mi, mj, alpha, &s);
            for k in 0..3 {
                assert!((a[k] - a2[k]).abs() < 1e-12 && (b[k] - b2[k]).abs() < 1e-12);
                assert!((a3[k] - a4[k]).abs() < 1e-12 && b3[k] == vj[k]);
            }
            assert!((lost - lost2).abs() < 1e-12 && (lost3 - lost4).abs() < 1e-12);
        }
    }

    /// The buffered directions are unit vectors uniform on the sphere
    /// (`<n_k> = 0`, `<n_k^2> = 1/3`, `<n_x n_y> = 0`, to 5 standard errors),
    /// and the impulse built from them has the hard-sphere law (`cos = s.g_hat`
    /// with mean 2/3 and mean square 1/2, as for `contact_impulse_3d`).
    #[test]
    fn buffered_directions_are_uniform_and_give_the_hard_sphere_law() {
        let mut rng = stream(7, 0, 0, 0);
        let mut dirs = Directions::new();
        let g = [0.3, -1.2, 0.5];
        let g2: f64 = g.iter().map(|x| x * x).sum();
        let gn = g2.sqrt();
        let n = 400_000;
        let (mut m, mut m2, mut mxy) = ([0.0f64; 3], [0.0f64; 3], 0.0);
        let (mut c1, mut c2) = (0.0, 0.0);
        for _ in 0..n {
            let d = dirs.take(&mut rng);
            let norm: f64 = d.iter().map(|x| x * x).sum();
            assert!((norm - 1.0).abs() < 1e-12, "{norm}");
            for k in 0..3 {
                m[k] += d[k];
                m2[k] += d[k] * d[k];
            }
            mxy += d[0] * d[1];
            let h = impulse_from_direction(&g, g2, &d);
            let hn = h.iter().map(|x| x * x).sum::<f64>().sqrt();
            let c = (0..3).map(|k| h[k] * g[k]).sum::<f64>() / (hn * gn);
            c1 += c;
            c2 += c * c;
        }
        let nf = n as f64;
        // var(n_k) = 1/3, var(n_k^2) = 1/5 - 1/9, var(n_x n_y) = 1/15
        for k in 0..3 {
            assert!((m[k] / nf).abs() < 5.0 * (1.0 / 3.0 / nf).sqrt(), "{m:?}");
            let e = 5.0 * ((0.2 - 1.0 / 9.0) / nf).sqrt();
            assert!((m2[k] / nf - 1.0 / 3.0).abs() < e, "{m2:?}");
        }
        assert!((mxy / nf).abs() < 5.0 * (1.0 / 15.0 / nf).sqrt(), "{mxy}");
        assert!(
            (c1 / nf - 2.0 / 3.0).abs() < 5.0 * (1.0f64 / 18.0 / nf).sqrt(),
            "{} {}",
            c1 / nf,
            c2 / nf
        );
        assert!((c2 / nf - 0.5).abs() < 5.0 * (1.0f64 / 12.0 / nf).sqrt());
    }

    /// The contact direction of `contact_impulse_3d` has density proportional
    /// to `|s.g_hat|` on the hemisphere `s.g > 0`: `cos = s.g_hat` is then
    /// distributed as `2 cos d cos` on `[0, 1]`, mean 2/3 and mean square 1/2.
    #[test]
    fn impulse_direction_has_the_hard_sphere_law() {
        let mut rng = stream(6, 0, 0, 0);
        let g = [0.3, -1.2, 0.5];
        let g2: f64 = g.iter().map(|x| x * x).sum();
        let gn = g2.sqrt();
        let n = 400_000;
        let (mut m1, mut m2) = (0.0, 0.0);
        for _ in 0..n {
            let h = contact_impulse_3d(&g, g2, &mut rng);
            let hn = h.iter().map(|x| x * x).sum::<f64>().sqrt();
            let c = (0..3).map(|k| h[k] * g[k]).sum::<f64>() / (hn * gn);
            m1 += c;
            m2 += c * c;
        }
        let (m1, m2) = (m1 / n as f64, m2 / n as f64);
        // standard errors: sqrt(var/n) with var(c) = 1/2 - 4/9, var(c^2) = 1/3 - 1/4
        assert!(
            (m1 - 2.0 / 3.0).abs() < 5.0 * (1.0f64 / 18.0 / n as f64).sqrt(),
            "{m1}"
        );
        assert!(
            (m2 - 0.5).abs() < 5.0 * (1.0f64 / 12.0 / n as f64).sqrt(),
            "{m2}"
        );
    }
}
