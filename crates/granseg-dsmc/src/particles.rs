//! Particles in structure-of-arrays form (positions `y` and each velocity
//! component in its own single-precision column, so that the free flight
//! reads `y` and `v_y` contiguously and vectorises), stored by cell *in place*: cell `c` owns a fixed region of
//! slots with some slack, its particles fill the first `count[c]` of them.
//!
//! After a free flight only the particles that changed cell (about
//! `<|v_y|> dt / dy`, a quarter at the benchmark resolution) move in memory.
//! Within a block, the up-leavers of cell `c - 1` and the down-leavers of
//! cell `c` (each in ascending slot order) are paired in order and exchange
//! their slots, so each of them moves once. Every other leaver (unpaired,
//! crossing a block boundary, or jumping further than one cell) leaves a hole
//! in its cell and is copied to the list of its destination block. At the
//! start of the next step ([`Particles::fill`]) the arrivals of each cell, in
//! the fixed order (source block, list order), fill its holes in ascending
//! order; extra arrivals are appended, extra holes are closed by moving the
//! last particles of the cell down. A cell that would overflow its region
//! triggers a serial re-layout with the same result. Everything is parallel
//! over fixed cell blocks and deterministic: the order of the particles in a
//! cell does not depend on the number of threads
//! (`docs/derivations/dsmc_performance.md`, sections 2 and 9).

use granseg_core::rng::{Rng, stream};
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use crate::collide::Columns;
use crate::config::WallKind;

/// A wall as the free flight sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wall {
    pub kind: WallKind,
    pub temperature: f64,
    pub velocity: f64,
}

/// Geometry of the cell grid.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    pub cells: usize,
    pub half_h: f64,
    pub inv_dy: f64,
    /// Cell ranges of the blocks: block `b` has cells `block_start[b]..block_start[b+1]`.
    pub block_start: Vec<usize>,
    /// Block of each cell.
    pub block_of_cell: Vec<u16>,
    /// Cell bounds in stored precision (`cells + 1` values): `y_bound[c]` is
    /// the smallest [`Real`] `y` with `cell_of(y) >= c` (`-inf` for `c = 0`,
    /// `+inf` for `c = cells`), so a stored position `y` is in cell `c` iff
    /// `y_bound[c] <= y < y_bound[c + 1]`, exactly as [`Self::cell_of`] decides.
    pub y_bound: Vec<Real>,
}

impl Grid {
    pub fn new(cells: usize, h: f64, blocks: usize) -> Self {
        let block_start: Vec<usize> = (0..=blocks).map(|b| b * cells / blocks).collect();
        let mut block_of_cell = vec![0u16; cells];
        for b in 0..blocks {
            for c in block_start[b]..block_start[b + 1] {
                block_of_cell[c] = b as u16;
            }
        }
        let (half_h, inv_dy) = (0.5 * h, cells as f64 / h);
        let y_bound = (0..=cells)
            .map(|c| cell_lower_bound(c, cells, half_h, inv_dy))
            .collect();
        Grid {
            cells,
            half_h,
            inv_dy,
            block_start,
            block_of_cell,
            y_bound,
        }
    }

    pub fn blocks(&self) -> usize {
        self.block_start.len() - 1
    }

    /// Cell of position `y` (clamped to the grid).
    #[inline(always)]
    pub fn cell_of(&self, y: f64) -> usize {
        cell_index((y + self.half_h) * self.inv_dy, self.cells - 1)
    }
}

/// `floor(t)` clamped to `0..=last` (NaN to 0), through a signed conversion
/// (cheaper than the saturating conversion to `usize`, same result).
#[inline(always)]
fn cell_index(t: f64, last: usize) -> usize {
    (t as i64).clamp(0, last as i64) as usize
}

/// The smallest [`Real`] `y` with `cell_index((y + h/2) / dy) >= c`
/// (`-inf` for `c = 0`, `+inf` for `c >= cells`). The map
/// `y -> (y as f64 + h/2) * (1/dy)` is monotone (each rounded operation is),
/// so the set of such `y` is an upper set; its least element is found by
/// bisection over the ordered bit patterns of [`Real`] between two brackets.
fn cell_lower_bound(c: usize, cells: usize, half_h: f64, inv_dy: f64) -> Real {
    if c == 0 {
        return Real::NEG_INFINITY;
    }
    if c >= cells {
        return Real::INFINITY;
    }
    let inside = |y: Real| (y as f64 + half_h) * inv_dy >= c as f64;
    // order-preserving map of finite floats to integers and back
    let key = |y: Real| {
        let b = y.to_bits() as i32;
        (b ^ (((b >> 31) as u32) >> 1) as i32) as i64
    };
    let from_key = |k: i64| {
        let b = k as i32;
        Real::from_bits((b ^ (((b >> 31) as u32) >> 1) as i32) as u32)
    };
    let (dy, y0) = (1.0 / inv_dy, c as f64 / inv_dy - half_h);
    let mut w = 1e-3 * dy;
    let (mut a, mut b) = ((y0 - w) as Real, (y0 + w) as Real);
    while inside(a) || !inside(b) {
        w *= 2.0;
        (a, b) = ((y0 - w) as Real, (y0 + w) as Real);
    }
    // invariant: !inside(a), inside(b)
    let (mut ka, mut kb) = (key(a), key(b));
    while kb - ka > 1 {
        let m = ka + (kb - ka) / 2;
        if inside(from_key(m)) {
            kb = m;
        } else {
            ka = m;
        }
    }
    from_key(kb)
}

/// Sample the velocity of a particle re-emitted by a thermal wall:
/// normal component from the flux-weighted (Rayleigh) law
/// `|v_y| = sqrt(-2 (T/m) ln u)` pointing into the gas (`sign`), tangential
/// components Maxwellian at `T`, shifted by the wall velocity along x.
#[inline]
pub(crate) fn thermal_reemission<const D: usize>(
    v: &mut [f64; D],
    wall: &Wall,
    mass: f64,
    sign: f64,
    rng: &mut Rng,
) {
    let s = (wall.temperature / mass).sqrt();
    let u: f64 = 1.0 - rng.random::<f64>(); // in (0, 1]
    v[1] = sign * s * (-2.0 * u.ln()).sqrt();
    let z: f64 = rng.sample(StandardNormal);
    v[0] = wall.velocity + s * z;
    for vk in v.iter_mut().skip(2) {
        let z: f64 = rng.sample(StandardNormal);
        *vk = s * z;
    }
}

/// Key of a lazily created random stream `(seed, k1, k2, k3)`.
pub(crate) type StreamKey = (u64, u64, u64, u64);

/// Free flight of one particle over `dt` between walls at `-h/2` (`walls[0]`)
/// and `+h/2` (`walls[1]`), with as many wall hits as happen in the step.
/// The generator for thermal re-emission is created on first use from `key`.
/// Returns the number of wall hits.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn free_flight<const D: usize>(
    y: &mut f64,
    v: &mut [f64; D],
    dt: f64,
    half_h: f64,
    walls: &[Wall; 2],
    mass: f64,
    rng: &mut Option<Rng>,
    key: StreamKey,
) -> u32 {
    let yn = *y + v[1] * dt;
    if yn <= half_h && yn >= -half_h {
        *y = yn;
        return 0;
    }
    let mut hits = 0;
    let mut t = dt;
    let mut yy = *y;
    loop {
        let yn = yy + v[1] * t;
        let (wi, wy, sign) = if yn > half_h {
            (1, half_h, -1.0)
        } else if yn < -half_h {
            (0, -half_h, 1.0)
        } else {
            yy = yn;
            break;
        };
        let th = ((wy - yy) / v[1]).clamp(0.0, t);
        t -= th;
        yy = wy;
        hits += 1;
        match walls[wi].kind {
            WallKind::Specular => v[1] = -v[1],
            WallKind::Thermal => {
                let r = rng.get_or_insert_with(|| stream(key.0, key.1, key.2, key.3));
                thermal_reemission(v, &walls[wi], mass, sign, r);
            }
        }
        if hits > 1000 {
            // pathological v_y ~ 0 at a wall: leave the particle at the wall.
            break;
        }
    }
    *y = yy.clamp(-half_h, half_h);
    hits
}

/// Split `s` into consecutive chunks at the cumulative `bounds`
/// (`bounds[0] = 0`, last = total length used).
pub(crate) fn split_at_bounds<'a, T>(mut s: &'a mut [T], bounds: &[usize]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(bounds.len().saturating_sub(1));
    for w in bounds.windows(2) {
        let (a, rest) = s.split_at_mut(w[1] - w[0]);
        out.push(a);
        s = rest;
    }
    out
}

/// Rank of the stored position `y` relative to a cell `lo <= y < hi` whose
/// neighbours end at `lo2` and `hi2` (`b = [lo, hi, lo2, hi2]`): the number
/// of the four bounds `lo2 <= lo <= hi <= hi2` at or below `y`, i.e. 1 in the
/// next cell down, 2 in the cell, 3 in the next cell up, 0 or 4 further away
/// (0 also for NaN). Branch-free.
#[inline(always)]
fn cell_rank(y: Real, b: [Real; 4]) -> u8 {
    (y >= b[2]) as u8 + (y >= b[0]) as u8 + (y >= b[1]) as u8 + (y >= b[3]) as u8
}

/// The leaver masks of one word of 64 slots (bit `k`: slot `64 w + k`):
/// down (to `c - 1`), up (to `c + 1`), further, and the flights that cross a
/// wall (kept in place by [`flight_words`], done afterwards).
const DOWN: usize = 0;
const UP: usize = 1;
const FAR: usize = 2;
const WALL: usize = 3;

/// The masks of [`cell_rank`] from the four comparisons `y >= lo2`,
/// `y >= lo`, `y >= hi`, `y >= hi2` (bit sets `a`, `b`, `h`, `e` over the
/// same slots; the bounds are ordered, so `b` implies `a`, `h` implies `b`,
/// `e` implies `h`): rank 1 is `a & !b`, rank 3 `h & !e`, rank 0 or 4
/// `!a | e`, restricted to the `valid` slots.
#[inline(always)]
fn rank_words(a: u64, b: u64, h: u64, e: u64, valid: u64) -> [u64; 3] {
    [a & !b, h & !e, (!a | e) & valid]
}

/// Pass 1 of the free flight of a cell, in stored precision: `y + v_y dt`
/// for the flights that stay between the walls `-hh..=hh` (a particle that
/// would cross a wall keeps its position and gets its [`WALL`] bit), and the
/// leaver masks of the new positions (relative to `bounds`, as
/// [`cell_rank`]), one `[u64; 4]` per 64 slots. Returns whether any wall
/// bit is set. On x86_64 four particles per SSE instruction
/// ([`flight_words_sse2`]), elsewhere [`flight_words_scalar`]; the same
/// results bit for bit (the same single-precision operations).
#[inline]
fn flight_words(
    ys: &mut [Real],
    vy: &[Real],
    dtr: Real,
    hh: Real,
    bounds: [Real; 4],
    words: &mut [[u64; 4]],
) -> bool {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: the build enables AVX2 (`cfg(target_feature = "avx2")`, e.g.
    // `-C target-cpu=x86-64-v3` of `.cargo/config.toml`), the only feature
    // `flight_words_avx2` needs.
    unsafe {
        flight_words_avx2(ys, vy, dtr, hh, bounds, words)
    }
    #[cfg(all(target_arch = "x86_64", not(target_feature = "avx2")))]
    // SAFETY: `flight_words_sse2` needs only SSE2, part of the x86_64 baseline.
    unsafe {
        flight_words_sse2(ys, vy, dtr, hh, bounds, words)
    }
    #[cfg(not(target_arch = "x86_64"))]
    flight_words_scalar(ys, vy, dtr, hh, bounds, words)
}

/// One slot of [`flight_words`]: the new stored position and the bits
/// `(y >= lo2, y >= lo, y >= hi, y >= hi2, crosses a wall)`.
#[inline(always)]
fn flight_slot(y: &mut Real, vy: Real, dtr: Real, hh: Real, b: [Real; 4]) -> [u64; 5] {
    let y0 = *y;
    let yn = y0 + vy * dtr;
    let inside = (yn <= hh) & (yn >= -hh);
    let yr = if inside { yn } else { y0 };
    *y = yr;
    [
        (yr >= b[2]) as u64,
        (yr >= b[0]) as u64,
        (yr >= b[1]) as u64,
        (yr >= b[3]) as u64,
        (!inside) as u64,
    ]
}

/// [`flight_words`] one slot at a time.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
fn flight_words_scalar(
    ys: &mut [Real],
    vy: &[Real],
    dtr: Real,
    hh: Real,
    bounds: [Real; 4],
    words: &mut [[u64; 4]],
) -> bool {
    let n = ys.len();
    let mut wall = 0;
    for (w, (y64, v64)) in ys.chunks_mut(64).zip(vy.chunks(64)).enumerate() {
        let mut m = [0u64; 5];
        for (k, (y, &v)) in y64.iter_mut().zip(v64).enumerate() {
            let bits = flight_slot(y, v, dtr, hh, bounds);
            for (mi, bi) in m.iter_mut().zip(bits) {
                *mi |= bi << k;
            }
        }
        let len = (n - 64 * w).min(64);
        let valid = if len == 64 { !0 } else { (1u64 << len) - 1 };
        let [d, u, f] = rank_words(m[0], m[1], m[2], m[3], valid);
        words[w] = [d, u, f, m[4]];
        wall |= m[4];
    }
    wall != 0
}

/// [`flight_words`] with SSE2: per group of 4 slots one multiply and add
/// (`mulps`, `addps`: the scalar operations in the same order), the wall
/// test and the four bound comparisons, their sign masks (`movmskps`)
/// shifted into the words; the last `n % 4` slots as in the scalar version.
#[cfg(target_arch = "x86_64")]
#[cfg_attr(target_feature = "avx2", allow(dead_code))]
#[target_feature(enable = "sse2")]
fn flight_words_sse2(
    ys: &mut [Real],
    vy: &[Real],
    dtr: Real,
    hh: Real,
    bounds: [Real; 4],
    words: &mut [[u64; 4]],
) -> bool {
    use std::arch::x86_64::*;
    let n = ys.len();
    let vy = &vy[..n];
    let (dt4, hh4, nhh4) = (_mm_set1_ps(dtr), _mm_set1_ps(hh), _mm_set1_ps(-hh));
    let [lo, hi, lo2, hi2] = bounds.map(|b| _mm_set1_ps(b));
    let mut wall = 0;
    for (w, (y64, v64)) in ys.chunks_mut(64).zip(vy.chunks(64)).enumerate() {
        let len = y64.len();
        let mut m = [0u64; 5];
        let full = len - len % 4;
        for (g, (y4, v4)) in y64[..full]
            .chunks_exact_mut(4)
            .zip(v64[..full].chunks_exact(4))
            .enumerate()
        {
            // SAFETY: `y4` and `v4` hold 4 `f32` each (16 bytes); unaligned
            // loads and store.
            let (y0, v) = unsafe { (_mm_loadu_ps(y4.as_ptr()), _mm_loadu_ps(v4.as_ptr())) };
            let yn = _mm_add_ps(y0, _mm_mul_ps(v, dt4));
            let inside = _mm_and_ps(_mm_cmple_ps(yn, hh4), _mm_cmpge_ps(yn, nhh4));
            let yr = _mm_or_ps(_mm_and_ps(inside, yn), _mm_andnot_ps(inside, y0));
            // SAFETY: as above.
            unsafe { _mm_storeu_ps(y4.as_mut_ptr(), yr) };
            let sh = 4 * g;
            let bits = |x: __m128| (_mm_movemask_ps(x) as u64) << sh;
            m[0] |= bits(_mm_cmpge_ps(yr, lo2));
            m[1] |= bits(_mm_cmpge_ps(yr, lo));
            m[2] |= bits(_mm_cmpge_ps(yr, hi));
            m[3] |= bits(_mm_cmpge_ps(yr, hi2));
            m[4] |= (!(_mm_movemask_ps(inside) as u64) & 0xF) << sh;
        }
        for (k, (y, &v)) in y64[full..].iter_mut().zip(&v64[full..]).enumerate() {
            let b = flight_slot(y, v, dtr, hh, bounds);
            for (mi, bi) in m.iter_mut().zip(b) {
                *mi |= bi << (full + k);
            }
        }
        let valid = if len == 64 { !0 } else { (1u64 << len) - 1 };
        let [d, u, f] = rank_words(m[0], m[1], m[2], m[3], valid);
        words[w] = [d, u, f, m[4]];
        wall |= m[4];
    }
    wall != 0
}

/// [`flight_words`] with AVX2: per group of 8 slots one multiply and add
/// (`vmulps`, `vaddps`: the scalar single-precision operations in the same
/// order, no FMA), the wall test and the blend, the four bound comparisons,
/// and the rank classes of [`rank_words`] formed in the lanes: down
/// `(y >= lo2) & !(y >= lo)`, up `(y >= hi) & !(y >= hi2)`, further
/// `!(y >= lo2) | (y >= hi2)` (the negation as the unordered "not greater or
/// equal" comparison, so NaN is further, as `!a` of the scalar words). Three
/// sign masks (`vmovmskps`, 8 bits each) and the wall test's are shifted into
/// the words; the wall word is inverted once per word. The last `n % 8`
/// slots as in the scalar version.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
#[target_feature(enable = "avx2")]
fn flight_words_avx2(
    ys: &mut [Real],
    vy: &[Real],
    dtr: Real,
    hh: Real,
    bounds: [Real; 4],
    words: &mut [[u64; 4]],
) -> bool {
    use std::arch::x86_64::*;
    let n = ys.len();
    let vy = &vy[..n];
    let (dt8, hh8, nhh8, nz8) = (
        _mm256_set1_ps(dtr),
        _mm256_set1_ps(hh),
        _mm256_set1_ps(-hh),
        _mm256_set1_ps(-0.0),
    );
    let [lo, hi, lo2, hi2] = bounds.map(|b| _mm256_set1_ps(b));
    let mut wall = 0;
    for (w, (y64, v64)) in ys.chunks_mut(64).zip(vy.chunks(64)).enumerate() {
        let len = y64.len();
        let (mut d, mut u, mut f, mut ins) = (0u64, 0u64, 0u64, 0u64);
        let full = len - len % 8;
        for (g, (y8, v8)) in y64[..full]
            .chunks_exact_mut(8)
            .zip(v64[..full].chunks_exact(8))
            .enumerate()
        {
            // SAFETY: `y8` and `v8` hold 8 `f32` each (32 bytes); unaligned
            // loads and store.
            let (y0, v) = unsafe { (_mm256_loadu_ps(y8.as_ptr()), _mm256_loadu_ps(v8.as_ptr())) };
            let dy = _mm256_mul_ps(v, dt8);
            let yn = _mm256_add_ps(y0, dy);
            let inside = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_LE_OQ>(yn, hh8),
                _mm256_cmp_ps::<_CMP_GE_OQ>(yn, nhh8),
            );
            // `inside ? yn : y0` as `y0 + (inside ? dy : -0)` (`x + -0 = x`
            // for every `x`, and `y0 + dy` is `yn`): the same bits, but not
            // the select of a loaded value that LLVM turns into a masked
            // store (`vmaskmovps`, microcoded on Zen 1: 60% of the kernel)
            let yr = _mm256_add_ps(y0, _mm256_blendv_ps(nz8, dy, inside));
            // SAFETY: as above.
            unsafe { _mm256_storeu_ps(y8.as_mut_ptr(), yr) };
            let a = _mm256_cmp_ps::<_CMP_GE_OQ>(yr, lo2);
            let b = _mm256_cmp_ps::<_CMP_GE_OQ>(yr, lo);
            let h = _mm256_cmp_ps::<_CMP_GE_OQ>(yr, hi);
            let e = _mm256_cmp_ps::<_CMP_GE_OQ>(yr, hi2);
            let na = _mm256_cmp_ps::<_CMP_NGE_UQ>(yr, lo2);
            let sh = 8 * g;
            let bits = |x: __m256| (_mm256_movemask_ps(x) as u32 as u64) << sh;
            d |= bits(_mm256_andnot_ps(b, a));
            u |= bits(_mm256_andnot_ps(e, h));
            f |= bits(_mm256_or_ps(na, e));
            ins |= bits(inside);
        }
        let mut m = [0u64; 5];
        for (k, (y, &v)) in y64[full..].iter_mut().zip(&v64[full..]).enumerate() {
            let b = flight_slot(y, v, dtr, hh, bounds);
            for (mi, bi) in m.iter_mut().zip(b) {
                *mi |= bi << (full + k);
            }
        }
        let valid = if len == 64 { !0 } else { (1u64 << len) - 1 };
        // the slots of the groups of 8, and those of the last `len % 8`
        let head = if full == 64 { !0 } else { (1u64 << full) - 1 };
        let tail = valid & !head;
        let [td, tu, tf] = rank_words(m[0], m[1], m[2], m[3], tail);
        let wl = (!ins & head) | m[4];
        words[w] = [d | td, u | tu, f | tf, wl];
        wall |= wl;
    }
    wall != 0
}

/// Swap the particles at slots `sp + a[k]` and `s0 + b[k]` of the position
/// column `ys` and of the velocity columns `vs` (the exchange of
/// [`BlockView::flight`]). The loop is bound by its loads and stores (two
/// index loads, 4 + 4 column loads and stores per pair, at most two memory
/// operations per cycle on Zen 1), so the columns are cut to one common
/// length (the block's columns are equally long) and held in registers: one
/// bounds check per index covers all columns, and no pointer or length is
/// reloaded after a store (inlined into the flight, 5 of them spilled to the
/// stack and reloaded per pair; through `self`, 8).
#[inline(never)]
fn exchange<const D: usize>(
    ys: &mut [Real],
    vs: &mut [&mut [Real]; D],
    sp: usize,
    s0: usize,
    a: &[u32],
    b: &[u32],
) {
    let len = ys.len();
    let mut cols: [&mut [Real]; D] = vs.each_mut().map(|c| &mut c[..len]);
    for (&a, &b) in a.iter().zip(b) {
        let (i, j) = (sp + a as usize, s0 + b as usize);
        ys.swap(i, j);
        for col in cols.iter_mut() {
            col.swap(i, j);
        }
    }
}

/// Entries written per round by [`push_bits`].
const BIT_ROUND: usize = 16;

/// Write `s + k` for each set bit `k` of `m` (ascending) to `list[at..]` and
/// return the new length. Each round writes [`BIT_ROUND`] entries
/// unconditionally (those past the set bits are garbage beyond the new
/// length), so with the ~7 set bits of a typical word the loop runs once and
/// its exit is predicted, where a loop per set bit mispredicts its exit about
/// once per word. `list` must hold `at + count + BIT_ROUND` entries.
#[inline(always)]
fn push_bits(list: &mut [u32], at: usize, s: u32, mut m: u64) -> usize {
    let n = at + m.count_ones() as usize;
    let mut p = at;
    loop {
        for e in &mut list[p..p + BIT_ROUND] {
            *e = s + m.trailing_zeros();
            m &= m.wrapping_sub(1);
        }
        p += BIT_ROUND;
        if m == 0 {
            break;
        }
    }
    n
}

/// Per-block work buffers of [`BlockView::flight`] (kept between steps to
/// avoid reallocation; only their first entries are meaningful, lengths are
/// kept apart): the leaver masks of the current cell, its leaver slots
/// (down, up, further), and the down, up and further leavers of the previous cell.
#[derive(Debug, Clone, Default)]
pub(crate) struct FlightScratch {
    words: Vec<[u64; 4]>,
    words_prev: Vec<[u64; 4]>,
    dn: Vec<u32>,
    up: Vec<u32>,
    far: Vec<u32>,
    dn_prev: Vec<u32>,
    up_prev: Vec<u32>,
    far_prev: Vec<u32>,
}

/// Make `v` at least `n` long (new entries 0; never shrinks).
#[inline]
fn grow<T: Copy + Default>(v: &mut Vec<T>, n: usize) {
    if v.len() < n {
        v.resize(n, T::default());
    }
}

impl FlightScratch {
    fn bytes(&self) -> usize {
        32 * (self.words.capacity() + self.words_prev.capacity())
            + 4 * [
                &self.dn,
                &self.up,
                &self.far,
                &self.dn_prev,
                &self.up_prev,
                &self.far_prev,
            ]
            .iter()
            .map(|v| v.capacity())
            .sum::<usize>()
    }
}

/// The slow path of [`free_flight`] (a wall is hit during the step).
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn wall_flight<const D: usize>(
    y: &mut f64,
    v: &mut [f64; D],
    dt: f64,
    half_h: f64,
    walls: &[Wall; 2],
    mass: f64,
    rng: &mut Option<Rng>,
    key: StreamKey,
) -> u32 {
    free_flight(y, v, dt, half_h, walls, mass, rng, key)
}

/// Storage precision of positions and velocities (all arithmetic is done in
/// `f64`; see `docs/derivations/dsmc_performance.md` for why single
/// precision storage leaves the physics unchanged).
pub(crate) type Real = f32;

/// A stored velocity.
pub(crate) type Vel<const D: usize> = [Real; D];

/// A particle that left its cell in the last free flight, on its way to `cell`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Leaver<const D: usize> {
    pub y: Real,
    pub v: Vel<D>,
    pub cell: u32,
}

/// Slots reserved for a cell expected to hold `n` particles: 25% slack plus
/// 16 (a cell overflows only after a fluctuation of many standard deviations,
/// or while the density profile is still forming).
fn capacity(n: usize) -> usize {
    n + n / 4 + 16
}

/// One set of particles (the gas, or one impurity species).
#[derive(Debug, Clone)]
pub(crate) struct Particles<const D: usize> {
    /// Positions of the slots.
    y: Vec<Real>,
    /// Velocities of the slots, one column per component (`v[k][slot]`).
    v: [Vec<Real>; D],
    /// Cell `c` owns slots `base[c]..base[c+1]`.
    base: Vec<usize>,
    /// Used slots per cell (holes included between a free flight and [`Self::fill`]).
    count: Vec<u32>,
    /// Per block: cell-relative slots vacated in the last free flight, in cell order.
    holes: Vec<Vec<u32>>,
    /// Per cell: its range in its block's hole list.
    hole_rng: Vec<[u32; 2]>,
    /// Leavers of the last free flight, `[source block][destination block]`, in flight order.
    out: Vec<Vec<Vec<Leaver<D>>>>,
    /// Number of leavers of the last free flight, `[source block][destination cell]`.
    arrivals: Vec<Vec<u32>>,
    /// Per block: work lists of the free flight.
    scratch: Vec<FlightScratch>,
    /// The lists the next free flight writes (swapped with `out`, `arrivals` after it).
    out_next: Vec<Vec<Vec<Leaver<D>>>>,
    arrivals_next: Vec<Vec<u32>>,
    /// Particle mass (gas 1, impurity `mu`).
    pub mass: f64,
    n: usize,
}

/// The part of a particle set owned by one cell block during one step:
/// placing its arrivals, the collision stage and the free flight that follows.
pub(crate) struct BlockView<'a, const D: usize> {
    b: usize,
    prev: &'a [Vec<Vec<Leaver<D>>>],
    c0: usize,
    c1: usize,
    slot0: usize,
    y: &'a mut [Real],
    v: [&'a mut [Real]; D],
    base: &'a [usize],
    count: &'a mut [u32],
    holes: &'a mut Vec<u32>,
    hole_rng: &'a mut [[u32; 2]],
    scratch: &'a mut FlightScratch,
    out: &'a mut Vec<Vec<Leaver<D>>>,
    arrivals: &'a mut Vec<u32>,
}

impl<const D: usize> Particles<D> {
    /// Particles at positions `y` with velocities `v`, sorted by cell now
    /// (stable counting sort, serial). Call [`Self::prestream`] before the first step.
    pub fn new(y: Vec<f64>, v: Vec<[f64; D]>, mass: f64, grid: &Grid) -> Self {
        let n = y.len();
        let mut count = vec![0usize; grid.cells + 1];
        for &yi in &y {
            count[grid.cell_of(yi) + 1] += 1;
        }
        for c in 0..grid.cells {
            count[c + 1] += count[c];
        }
        let off = count.clone();
        let mut cur = count;
        let mut ys = vec![0.0; n];
        let mut vs = vec![[0.0; D]; n];
        for i in 0..n {
            let c = grid.cell_of(y[i]);
            ys[cur[c]] = y[i];
            vs[cur[c]] = v[i];
            cur[c] += 1;
        }
        Particles::from_sorted(&ys, &vs, &off, mass, grid)
    }

    /// Particles already sorted by cell with offsets `off` (`cells + 1` values),
    /// with no pending arrivals (stored rounded to [`Real`]).
    pub fn from_sorted(y: &[f64], v: &[[f64; D]], off: &[usize], mass: f64, grid: &Grid) -> Self {
        let nc = grid.cells;
        let nb = grid.blocks();
        let count: Vec<u32> = off.windows(2).map(|w| (w[1] - w[0]) as u32).collect();
        let base = layout(&count, &count);
        let total = base[nc];
        let mut ys: Vec<Real> = vec![0.0; total];
        let mut vs: [Vec<Real>; D] = std::array::from_fn(|_| vec![0.0; total]);
        for c in 0..nc {
            let m = off[c + 1] - off[c];
            for k in 0..m {
                ys[base[c] + k] = y[off[c] + k] as Real;
                for (col, x) in vs.iter_mut().zip(v[off[c] + k]) {
                    col[base[c] + k] = x as Real;
                }
            }
        }
        Particles {
            y: ys,
            v: vs,
            base,
            count,
            holes: vec![Vec::new(); nb],
            hole_rng: vec![[0, 0]; nc],
            out: vec![vec![Vec::new(); nb]; nb],
            arrivals: vec![vec![0; nc]; nb],
            scratch: vec![FlightScratch::default(); nb],
            out_next: vec![vec![Vec::new(); nb]; nb],
            arrivals_next: vec![vec![0; nc]; nb],
            mass,
            n: y.len(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Velocities of the particles of cell `c` (a copy; only meaningful when no
    /// arrivals are pending, i.e. before the first free flight or after [`Self::fill`]).
    pub fn cell_velocities(&self, c: usize) -> Vec<[f64; D]> {
        (self.base[c]..self.base[c] + self.count[c] as usize)
            .map(|i| std::array::from_fn(|k| self.v[k][i] as f64))
            .collect()
    }

    /// Bytes held by the arrays (capacity).
    pub fn bytes(&self) -> usize {
        let out: usize = self
            .out
            .iter()
            .chain(&self.out_next)
            .flatten()
            .map(|l| l.capacity() * std::mem::size_of::<Leaver<D>>())
            .sum::<usize>()
            + self.scratch.iter().map(|k| k.bytes()).sum::<usize>();
        let holes: usize = self.holes.iter().map(|h| h.capacity() * 4).sum();
        let arr: usize = self
            .arrivals
            .iter()
            .chain(&self.arrivals_next)
            .map(|a| a.capacity() * 4)
            .sum();
        let real = std::mem::size_of::<Real>();
        self.y.capacity() * real
            + self.v.iter().map(|c| c.capacity() * real).sum::<usize>()
            + self.base.capacity() * 8
            + self.count.capacity() * 4
            + self.hole_rng.capacity() * 8
            + out
            + holes
            + arr
    }

    /// Per-block views for one step (arrivals, collisions, next free flight);
    /// call [`Self::prepare`] first and [`Self::swap_lists`] after the flight.
    pub fn blocks_mut(&mut self, grid: &Grid) -> Vec<BlockView<'_, D>> {
        let bounds: Vec<usize> = grid.block_start.iter().map(|&c| self.base[c]).collect();
        let ys = split_at_bounds(&mut self.y, &bounds);
        let mut cols: Vec<_> = self
            .v
            .iter_mut()
            .map(|c| split_at_bounds(c, &bounds).into_iter())
            .collect();
        let vs = (0..grid.blocks()).map(|_| -> [&mut [Real]; D] {
            std::array::from_fn(|k| cols[k].next().expect("one column slice per block"))
        });
        let counts = split_at_bounds(&mut self.count, &grid.block_start);
        let hr = split_at_bounds(&mut self.hole_rng, &grid.block_start);
        let base = &self.base[..];
        let prev = &self.out[..];
        ys.into_iter()
            .zip(vs)
            .zip(counts)
            .zip(hr)
            .zip(self.holes.iter_mut().zip(self.scratch.iter_mut()))
            .zip(self.out_next.iter_mut().zip(self.arrivals_next.iter_mut()))
            .enumerate()
            .map(
                |(b, (((((y, v), count), hole_rng), (holes, scratch)), (out, arrivals)))| {
                    BlockView {
                        b,
                        prev,
                        c0: grid.block_start[b],
                        c1: grid.block_start[b + 1],
                        slot0: bounds[b],
                        y,
                        v,
                        base,
                        count,
                        holes,
                        hole_rng,
                        scratch,
                        out,
                        arrivals,
                    }
                },
            )
            .collect()
    }

    /// Free flight of all particles (parallel over blocks), recording the
    /// leavers. Streams for thermal re-emission: `(seed, step, block, 1000 + set)`.
    /// Returns the wall hits.
    #[allow(clippy::too_many_arguments)]
    pub fn prestream(
        &mut self,
        grid: &Grid,
        dt: f64,
        walls: &[Wall; 2],
        seed: u64,
        step: u64,
        set: u64,
    ) -> u64 {
        self.flight_blocks(grid, dt, walls, (seed, step, set), true)
    }

    /// The free flight of every block (in parallel over the blocks or on the
    /// calling thread; the same result), streams `(seed, step, block, 1000 +
    /// set)`, then the leaver lists become the pending arrivals.
    fn flight_blocks(
        &mut self,
        grid: &Grid,
        dt: f64,
        walls: &[Wall; 2],
        (seed, step, set): (u64, u64, u64),
        parallel: bool,
    ) -> u64 {
        let mass = self.mass;
        let fly = |(b, mut w): (usize, BlockView<'_, D>)| {
            w.flight(grid, dt, walls, mass, (seed, step, b as u64, 1000 + set))
        };
        let views = self.blocks_mut(grid);
        let hits = if parallel {
            views.into_par_iter().enumerate().map(fly).sum()
        } else {
            views.into_iter().enumerate().map(fly).sum()
        };
        self.swap_lists();
        hits
    }

    /// After the free flight: its leaver lists become the pending arrivals.
    pub fn swap_lists(&mut self) {
        std::mem::swap(&mut self.out, &mut self.out_next);
        std::mem::swap(&mut self.arrivals, &mut self.arrivals_next);
    }

    /// Re-layout (serially) if placing the pending arrivals would overflow a cell region.
    pub fn prepare(&mut self) {
        let nc = self.count.len();
        let mut fin: Vec<u32> = self
            .count
            .iter()
            .zip(&self.hole_rng)
            .map(|(&n, r)| n - (r[1] - r[0]))
            .collect();
        for a in &self.arrivals {
            for (f, &x) in fin.iter_mut().zip(a.iter()) {
                *f += x;
            }
        }
        if (0..nc).any(|c| fin[c] as usize > self.base[c + 1] - self.base[c]) {
            self.relayout(&fin);
        }
    }

    /// Place the pending arrivals in their cells (parallel over blocks), no flight.
    pub fn fill(&mut self, grid: &Grid) {
        self.fill_blocks(grid, true);
    }

    /// [`Self::fill`], in parallel over the blocks or on the calling thread.
    fn fill_blocks(&mut self, grid: &Grid, parallel: bool) {
        self.prepare();
        let views = self.blocks_mut(grid);
        if parallel {
            views.into_par_iter().for_each(|mut w| w.fill());
        } else {
            views.into_iter().for_each(|mut w| w.fill());
        }
        for a in self.arrivals.iter_mut() {
            a.fill(0);
        }
        for l in self.out.iter_mut().flatten() {
            l.clear();
        }
    }

    /// New cell regions sized for the counts `fin` (and at least the used slots),
    /// old slots copied cell by cell (cell-relative positions unchanged).
    #[cold]
    fn relayout(&mut self, fin: &[u32]) {
        let need: Vec<u32> = fin
            .iter()
            .zip(&self.count)
            .map(|(&f, &n)| f.max(n))
            .collect();
        let base = layout(fin, &need);
        let total = base[fin.len()];
        let mut ys: Vec<Real> = vec![0.0; total];
        let mut vs: [Vec<Real>; D] = std::array::from_fn(|_| vec![0.0; total]);
        for c in 0..fin.len() {
            let (o, m) = (self.base[c], self.count[c] as usize);
            ys[base[c]..base[c] + m].copy_from_slice(&self.y[o..o + m]);
            for (new, old) in vs.iter_mut().zip(&self.v) {
                new[base[c]..base[c] + m].copy_from_slice(&old[o..o + m]);
            }
        }
        self.y = ys;
        self.v = vs;
        self.base = base;
    }

    /// The particles sorted by cell with offsets (`cells + 1` values), the
    /// pending arrivals placed exactly as the next [`Self::fill`] will place them.
    pub fn sorted(&self, grid: &Grid) -> (Vec<f64>, Vec<[f64; D]>, Vec<usize>) {
        let mut p = self.clone();
        p.fill(grid);
        let mut y = Vec::with_capacity(self.n);
        let mut v = Vec::with_capacity(self.n);
        let mut off = vec![0usize];
        for c in 0..grid.cells {
            let r = p.base[c]..p.base[c] + p.count[c] as usize;
            y.extend(p.y[r.clone()].iter().map(|&x| x as f64));
            v.extend(r.map(|i| -> [f64; D] { std::array::from_fn(|k| p.v[k][i] as f64) }));
            off.push(y.len());
        }
        (y, v, off)
    }
}

/// The storage of a particle set as a caller sees it that reads and writes
/// the particles of any cell (the sequential Enskog collision stage):
/// cell `c`'s particles are at slots `base[c]..base[c] + count[c]` of the
/// position column `y` and of each velocity column `v[k]`.
pub(crate) struct Slots<'a, const D: usize> {
    pub y: &'a mut [Real],
    pub v: [&'a mut [Real]; D],
    pub base: &'a [usize],
    pub count: &'a [u32],
}

/// Read-only [`Slots`]: `(y, v, base, count)`.
pub(crate) type SlotsRef<'a, const D: usize> =
    (&'a [Real], [&'a [Real]; D], &'a [usize], &'a [u32]);

/// An empty set (no cells), a placeholder while a set is borrowed out of its owner.
impl<const D: usize> Default for Particles<D> {
    fn default() -> Self {
        Particles {
            y: Vec::new(),
            v: std::array::from_fn(|_| Vec::new()),
            base: vec![0],
            count: Vec::new(),
            holes: Vec::new(),
            hole_rng: Vec::new(),
            out: Vec::new(),
            arrivals: Vec::new(),
            scratch: Vec::new(),
            out_next: Vec::new(),
            arrivals_next: Vec::new(),
            mass: 1.0,
            n: 0,
        }
    }
}

/// Access for the sequential Enskog engine (`enskog.rs`), which keeps its
/// particles in this storage but collides across cells.
impl<const D: usize> Particles<D> {
    /// The slots, cell regions and counts ([`Slots`]); only meaningful when
    /// no arrivals are pending (after [`Self::fill`] or [`Self::flight_serial`]).
    pub fn slots_mut(&mut self) -> Slots<'_, D> {
        let mut it = self.v.iter_mut();
        Slots {
            y: &mut self.y,
            v: std::array::from_fn(|_| &mut it.next().expect("D columns")[..]),
            base: &self.base,
            count: &self.count,
        }
    }

    /// Read-only [`Self::slots_mut`]: `(y, v, base, count)`.
    pub fn slots(&self) -> SlotsRef<'_, D> {
        (
            &self.y,
            std::array::from_fn(|k| &self.v[k][..]),
            &self.base,
            &self.count,
        )
    }

    /// The free flight of [`Self::prestream`] (block by block, the same
    /// streams `(seed, step, block, 1000 + set)`) followed by [`Self::fill`],
    /// on the calling thread (no rayon): afterwards every particle is in the
    /// region of its cell and no arrivals are pending. Returns the wall hits.
    #[allow(clippy::too_many_arguments)]
    pub fn flight_serial(
        &mut self,
        grid: &Grid,
        dt: f64,
        walls: &[Wall; 2],
        seed: u64,
        step: u64,
        set: u64,
    ) -> u64 {
        let hits = self.flight_blocks(grid, dt, walls, (seed, step, set), false);
        self.fill_blocks(grid, false);
        hits
    }
}

/// Cell regions: `capacity(n[c])` slots per cell, at least `need[c]`.
fn layout(n: &[u32], need: &[u32]) -> Vec<usize> {
    let mut base = Vec::with_capacity(n.len() + 1);
    let mut s = 0usize;
    base.push(0);
    for (&a, &b) in n.iter().zip(need) {
        s += capacity(a as usize).max(b as usize);
        base.push(s);
    }
    base
}

impl<const D: usize> BlockView<'_, D> {
    /// Place the arrivals of this block (lists `prev[source][b]`, in
    /// source-block order): into the holes of their cell in ascending order,
    /// then appended; remaining holes are closed by moving the cell's last
    /// particles down. Requires [`Particles::prepare`].
    pub fn fill(&mut self) {
        self.touch();
        let (c0, slot0, b) = (self.c0, self.slot0, self.b);
        // the columns as local slices of one length (pointers in registers,
        // one bounds check per slot: through `self`, every store to a column
        // would make the compiler reload them)
        let (y, base) = (&mut *self.y, self.base);
        let len = y.len();
        let mut v: [&mut [Real]; D] = self.v.each_mut().map(|c| &mut c[..len]);
        let (count, holes, hole_rng) = (&mut *self.count, &self.holes[..], &mut *self.hole_rng);
        let mut cur: Vec<u32> = hole_rng.iter().map(|r| r[0]).collect();
        for src in self.prev {
            // the lists come in runs of one destination cell (each source
            // cell emits its down-, up- and further-leavers in turn): the
            // cell's next hole, its hole end, its count and its first slot
            // are kept in registers over a run, written back at its end
            // (no store-to-load chain through `cur` and `count` per arrival)
            let mut run = usize::MAX;
            let (mut h, mut h1, mut n, mut s0) = (0u32, 0u32, 0u32, 0usize);
            for e in &src[b] {
                let c = e.cell as usize;
                if c != run {
                    if run != usize::MAX {
                        cur[run - c0] = h;
                        count[run - c0] = n;
                    }
                    run = c;
                    let lc = c - c0;
                    (h, h1, n, s0) = (cur[lc], hole_rng[lc][1], count[lc], base[c] - slot0);
                }
                let s = if h < h1 {
                    h += 1;
                    holes[h as usize - 1]
                } else {
                    n += 1;
                    n - 1
                };
                let i = s0 + s as usize;
                y[i] = e.y;
                for (col, x) in v.iter_mut().zip(e.v) {
                    col[i] = x;
                }
            }
            if run != usize::MAX {
                cur[run - c0] = h;
                count[run - c0] = n;
            }
        }
        for lc in 0..hole_rng.len() {
            let (mut lo, mut hi) = (cur[lc] as usize, hole_rng[lc][1] as usize);
            if lo == hi {
                continue;
            }
            let b0 = base[c0 + lc] - slot0;
            let mut n = count[lc] as usize;
            while lo < hi {
                if holes[hi - 1] as usize == n - 1 {
                    n -= 1;
                    hi -= 1;
                    continue;
                }
                let (from, to) = (b0 + n - 1, b0 + holes[lo] as usize);
                y[to] = y[from];
                for col in v.iter_mut() {
                    col[to] = col[from];
                }
                n -= 1;
                lo += 1;
            }
            count[lc] = n as u32;
        }
        hole_rng.fill([0, 0]);
    }

    /// Read one value per cache line of the used slots, in address order
    /// within each column and the columns side by side (one line of each in
    /// turn, so that all `D + 1` streams are in flight together: +4% on the
    /// step against one column after the other), combined by `xor` (no
    /// floating-point latency chain): the hardware prefetcher then streams
    /// the block into the cache before the scattered accesses of the arrivals
    /// and collisions (`docs/derivations/dsmc_performance.md`, section 16).
    fn touch(&self) {
        let len = self.y.len();
        let cols: [&[Real]; D] = std::array::from_fn(|k| &self.v[k][..len]);
        let mut acc = [0u32; 2];
        for c in self.c0..self.c1 {
            let s0 = self.base[c] - self.slot0;
            let n = self.count[c - self.c0] as usize;
            // the columns side by side (one line of each per step): D + 1
            // streams in flight at once instead of one after the other
            for i in (s0..s0 + n).step_by(64 / size_of::<Real>()) {
                acc[0] ^= self.y[i].to_bits();
                for col in &cols {
                    acc[1] ^= col[i].to_bits();
                }
            }
        }
        std::hint::black_box(acc);
    }

    /// Velocities of the particles of cell `c` (a cell of this block).
    #[inline]
    pub fn cell_mut(&mut self, c: usize) -> Columns<'_, D> {
        let s = self.base[c] - self.slot0;
        let n = self.count[c - self.c0] as usize;
        let mut it = self.v.iter_mut();
        Columns {
            v: std::array::from_fn(|_| &mut it.next().expect("D columns")[s..s + n]),
        }
    }

    /// Free flight over `dt` of the particles of this block.
    ///
    /// A particle that moves to a neighbouring cell of the same block is
    /// exchanged with one moving the other way: the up-leavers of cell `c - 1`
    /// and the down-leavers of cell `c` (each in ascending slot order) are
    /// paired in order and swap slots, so each of them is moved once. The
    /// unpaired ones, those that cross a block boundary and those that jump
    /// more than one cell leave holes (ascending per cell) and are copied to
    /// the lists of their destination blocks, placed by the next
    /// [`Self::fill`]. Thermal re-emission uses the stream `key`, created on
    /// first use. Returns the wall hits.
    pub fn flight(
        &mut self,
        grid: &Grid,
        dt: f64,
        walls: &[Wall; 2],
        mass: f64,
        key: StreamKey,
    ) -> u64 {
        self.holes.clear();
        for l in self.out.iter_mut() {
            l.clear();
        }
        self.arrivals.fill(0);
        let half_h = grid.half_h;
        let mut rng: Option<Rng> = None;
        let mut hits = 0u64;
        let mut k = std::mem::take(self.scratch);
        // counts of the previous cell: down-leavers not paired, up-leavers, further
        let (mut dp0, mut ndp, mut nup, mut nfp) = (0usize, 0usize, 0usize, 0usize);
        // and its number of mask words
        let mut nwp = 0usize;
        // pass 1 in stored precision: the walls rounded inwards, so that a
        // position accepted here is between the walls
        let hh = {
            let x = half_h as Real;
            if x as f64 > half_h { x.next_down() } else { x }
        };
        let dtr = dt as Real;
        for c in self.c0..self.c1 {
            let lc = c - self.c0;
            let s0 = self.base[c] - self.slot0;
            let n = self.count[lc] as usize;
            let ys = &mut self.y[s0..s0 + n];
            // the particle stays iff lo <= y < hi, i.e. cell_of(y) == c; a
            // leaver goes to the next cell down iff lo2 <= y < lo, up iff hi <= y < hi2
            let (lo, hi) = (grid.y_bound[c], grid.y_bound[c + 1]);
            let lo2 = if c > 0 {
                grid.y_bound[c - 1]
            } else {
                Real::NEG_INFINITY
            };
            let hi2 = grid.y_bound.get(c + 2).copied().unwrap_or(Real::INFINITY);
            let bounds = [lo, hi, lo2, hi2];
            // 1. the flights that stay between the walls, `y + v_y dt` in
            //    stored precision, 4 particles per instruction; a particle
            //    that would cross a wall keeps its position here and gets its
            //    wall bit. The leaver masks, 64 slots per word.
            let nw = n.div_ceil(64);
            grow(&mut k.words, nw);
            let vy = &self.v[1][s0..s0 + n];
            let words = &mut k.words[..nw];
            let wall = flight_words(ys, vy, dtr, hh, bounds, words);
            // 2. the wall hits, in slot order (the re-emission stream is drawn in
            //    the same order as a single loop would draw it), in double
            //    precision, and the masks of these slots set again. Only the
            //    flagged particles: the others have already moved in pass 1,
            //    and moving them again would fly a particle near a wall twice
            //    in one step.
            if wall {
                for (w, m) in words.iter_mut().enumerate() {
                    let mut mw = m[WALL];
                    while mw != 0 {
                        let bit = mw & mw.wrapping_neg();
                        mw &= mw - 1;
                        let s = 64 * w + bit.trailing_zeros() as usize;
                        let i = s0 + s;
                        let mut y = ys[s] as f64;
                        let mut v: [f64; D] = std::array::from_fn(|k| self.v[k][i] as f64);
                        hits += wall_flight(&mut y, &mut v, dt, half_h, walls, mass, &mut rng, key)
                            as u64;
                        for (col, x) in self.v.iter_mut().zip(v) {
                            col[i] = x as Real;
                        }
                        ys[s] = y as Real;
                        for x in &mut m[..WALL] {
                            *x &= !bit;
                        }
                        match cell_rank(ys[s], bounds) {
                            1 => m[DOWN] |= bit,
                            3 => m[UP] |= bit,
                            2 => {}
                            _ => m[FAR] |= bit,
                        }
                    }
                }
            }
            // 3. the slots of the leavers down (to c - 1), up (to c + 1) and
            //    further, ascending: one list entry per set bit
            grow(&mut k.dn, n + BIT_ROUND);
            grow(&mut k.up, n + BIT_ROUND);
            let (mut nd, mut nu, mut nf) = (0usize, 0usize, 0usize);
            for (w, m) in k.words[..nw].iter().enumerate() {
                let s = 64 * w as u32;
                nd = push_bits(&mut k.dn, nd, s, m[DOWN]);
                nu = push_bits(&mut k.up, nu, s, m[UP]);
                let mut mf = m[FAR];
                while mf != 0 {
                    grow(&mut k.far, nf + 1);
                    k.far[nf] = s + mf.trailing_zeros();
                    nf += 1;
                    mf &= mf - 1;
                }
            }
            // 4. exchange with the up-leavers of the previous cell, then the
            //    previous cell is complete
            let mut d0 = 0;
            if c > self.c0 {
                let sp = self.base[c - 1] - self.slot0;
                let m = nup.min(nd);
                exchange(self.y, &mut self.v, sp, s0, &k.up_prev[..m], &k.dn[..m]);
                d0 = m;
                self.vacate(
                    grid,
                    c - 1,
                    &k.dn_prev[dp0..ndp],
                    &k.up_prev[m..nup],
                    &k.far_prev[..nfp],
                    &k.words_prev[..nwp],
                );
            }
            std::mem::swap(&mut k.dn, &mut k.dn_prev);
            std::mem::swap(&mut k.up, &mut k.up_prev);
            std::mem::swap(&mut k.far, &mut k.far_prev);
            std::mem::swap(&mut k.words, &mut k.words_prev);
            (dp0, ndp, nup, nfp, nwp) = (d0, nd, nu, nf, nw);
        }
        if self.c1 > self.c0 {
            self.vacate(
                grid,
                self.c1 - 1,
                &k.dn_prev[dp0..ndp],
                &k.up_prev[..nup],
                &k.far_prev[..nfp],
                &k.words_prev[..nwp],
            );
        }
        *self.scratch = k;
        hits
    }

    /// The leavers of cell `c` that stay where they are after the exchanges
    /// of [`Self::flight`] (down-leavers `dn`, up-leavers `up`, those going
    /// further `far`, each ascending): their slots become the cell's holes
    /// (ascending) and they are copied (down, up, then further) to the lists
    /// of their destination blocks. The exchanges pair the lowest slots, so
    /// `dn` and `up` are the tails of the cell's down- and up-lists: every
    /// down-leaver from slot `dn[0]` on, every up-leaver from `up[0]` on. The
    /// holes are therefore the set bits of `DOWN & [s >= dn[0]] | UP & [s >=
    /// up[0]] | FAR` of the cell's mask `words`, listed by [`push_bits`]
    /// from the first word holding one (the sorted union of the three lists
    /// without a merge, whose compare-and-advance chain cost ~8 cycles per
    /// hole). Nothing here depends on the sizes of the cell regions, so a
    /// re-layout (or a restored checkpoint) never changes the order of the
    /// particles.
    #[allow(clippy::too_many_arguments)]
    fn vacate(
        &mut self,
        grid: &Grid,
        c: usize,
        dn: &[u32],
        up: &[u32],
        far: &[u32],
        words: &[[u64; 4]],
    ) {
        let h0 = self.holes.len();
        let total = dn.len() + up.len() + far.len();
        if total > 0 {
            let first = |l: &[u32]| l.first().copied().unwrap_or(u32::MAX);
            let (td, tu, tf) = (first(dn), first(up), first(far));
            // the bits of word `w` (slots `s..s + 64`) at or above slot `t`
            let from = |t: u32, s: u32| {
                if t <= s {
                    !0u64
                } else if t - s >= 64 {
                    0
                } else {
                    !0u64 << (t - s)
                }
            };
            self.holes.resize(h0 + total + BIT_ROUND, 0);
            let mut nh = h0;
            let w0 = (td.min(tu).min(tf) / 64) as usize;
            for (w, m) in words.iter().enumerate().skip(w0) {
                let s = 64 * w as u32;
                let x = (m[DOWN] & from(td, s)) | (m[UP] & from(tu, s)) | m[FAR];
                nh = push_bits(self.holes, nh, s, x);
            }
            debug_assert_eq!(nh, h0 + total);
            self.holes.truncate(h0 + total);
        }
        self.hole_rng[c - self.c0] = [h0 as u32, (h0 + total) as u32];
        if !dn.is_empty() {
            self.emit(grid, c, dn, c - 1);
        }
        if !up.is_empty() {
            self.emit(grid, c, up, c + 1);
        }
        let (half_h, inv_dy, last) = (grid.half_h, grid.inv_dy, grid.cells - 1);
        for &s in far {
            let i = self.base[c] - self.slot0 + s as usize;
            let cn = cell_index((self.y[i] as f64 + half_h) * inv_dy, last);
            self.emit(grid, c, &[s], cn);
        }
    }

    /// Copy the particles of cell `c` at the cell-relative `slots` to the
    /// list of the block of their destination cell `cn`.
    fn emit(&mut self, grid: &Grid, c: usize, slots: &[u32], cn: usize) {
        let s0 = self.base[c] - self.slot0;
        // the columns as local slices (not reloaded through `self` after each
        // store to the list)
        let y = &*self.y;
        let v: [&[Real]; D] = self.v.each_ref().map(|c| &c[..y.len()]);
        // an exact-size iterator: one capacity check for the whole run
        self.out[grid.block_of_cell[cn] as usize].extend(slots.iter().map(|&s| {
            let i = s0 + s as usize;
            Leaver {
                y: y[i],
                v: std::array::from_fn(|k| v[k][i]),
                cell: cn as u32,
            }
        }));
        self.arrivals[cn] += slots.len() as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The leaver masks of pass 1 name the cell of each new stored position
    /// relative to `c` as `cell_of` does (NaN: further), the wall bits mark
    /// the flights that leave `-hh..=hh`, and the selected (AVX2 or SSE2),
    /// SSE2 and scalar versions agree bit for bit (positions and masks), for
    /// every length mod 64.
    #[test]
    fn leaver_masks_agree_with_cell_of() {
        let (cells, h) = (60usize, 17.3f64);
        let g = Grid::new(cells, h, 1);
        let hh = (0.5 * h) as Real;
        let hh = if hh as f64 > 0.5 * h {
            hh.next_down()
        } else {
            hh
        };
        let dtr = 0.37 as Real;
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for c in 0..cells {
            let b = [
                g.y_bound[c],
                g.y_bound[c + 1],
                if c > 0 {
                    g.y_bound[c - 1]
                } else {
                    Real::NEG_INFINITY
                },
                g.y_bound.get(c + 2).copied().unwrap_or(Real::INFINITY),
            ];
            let n = 130 + (c * 7) % 64;
            let mut y0: Vec<Real> = (0..n).map(|_| ((next() - 0.5) * h) as Real).collect();
            let vy: Vec<Real> = (0..n).map(|_| ((next() - 0.5) * 8.0) as Real).collect();
            y0[3] = Real::NAN;
            let nw = n.div_ceil(64);
            let (mut ya, mut yb) = (y0.clone(), y0.clone());
            let (mut wa, mut wb) = (vec![[0u64; 4]; nw], vec![[0u64; 4]; nw]);
            let fa = flight_words(&mut ya, &vy, dtr, hh, b, &mut wa);
            let fb = flight_words_scalar(&mut yb, &vy, dtr, hh, b, &mut wb);
            assert_eq!(fa, fb);
            assert_eq!(wa, wb, "cell {c}");
            let bits = |y: &[Real]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ya), bits(&yb));
            #[cfg(target_arch = "x86_64")]
            {
                // the SSE2 kernel too when the build selects the AVX2 one
                let (mut yc, mut wc) = (y0.clone(), vec![[0u64; 4]; nw]);
                // SAFETY: SSE2 is part of the x86_64 baseline.
                let fc = unsafe { flight_words_sse2(&mut yc, &vy, dtr, hh, b, &mut wc) };
                assert_eq!((fc, &wc), (fb, &wb), "cell {c}");
                assert_eq!(bits(&yc), bits(&yb));
            }
            for s in 0..n {
                let get = |m: usize| (wa[s / 64][m] >> (s % 64)) & 1;
                let yn = y0[s] + vy[s] * dtr;
                let inside = yn <= hh && yn >= -hh;
                assert_eq!(get(WALL), !inside as u64, "{c} {s}");
                let y = if inside { yn } else { y0[s] };
                assert_eq!(ya[s].to_bits(), y.to_bits());
                let want = if y.is_nan() {
                    [0, 0, 1]
                } else {
                    let cn = g.cell_of(y as f64);
                    if cn == c {
                        [0, 0, 0]
                    } else if cn + 1 == c {
                        [1, 0, 0]
                    } else if cn == c + 1 {
                        [0, 1, 0]
                    } else {
                        [0, 0, 1]
                    }
                };
                assert_eq!([get(DOWN), get(UP), get(FAR)], want, "{c} {s} {y}");
            }
            for w in &wa[nw - 1..] {
                let valid = if n % 64 == 0 {
                    !0
                } else {
                    (1u64 << (n % 64)) - 1
                };
                assert!(w.iter().all(|m| m & !valid == 0));
            }
        }
    }

    /// `y_bound` decides cell membership exactly as `cell_of` does, for every
    /// stored position near each bound and for random ones.
    #[test]
    fn stored_precision_cell_bounds_agree_with_cell_of() {
        for &(cells, h) in &[
            (200usize, 30.0 * 0.6f64),
            (24, 8.0),
            (7, 1.0 / 3.0),
            (60, 17.3),
        ] {
            let g = Grid::new(cells, h, 1);
            let check = |y: Real| {
                let c = g.cell_of(y as f64);
                assert!(
                    g.y_bound[c] <= y && y < g.y_bound[c + 1],
                    "{cells} {h} {y} {c}"
                );
            };
            for c in 1..cells {
                let mut y = g.y_bound[c];
                for _ in 0..8 {
                    y = y.next_down();
                }
                for _ in 0..16 {
                    check(y);
                    y = y.next_up();
                }
            }
            let mut x = 0x9E37_79B9_7F4A_7C15u64;
            for _ in 0..20_000 {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (x >> 11) as f64 / (1u64 << 53) as f64;
                check(((u - 0.5) * h) as Real);
            }
            check(-g.half_h as Real);
            check(g.half_h as Real);
        }
    }
}
