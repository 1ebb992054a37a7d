//! Particles in structure-of-arrays form (positions `y`, velocities
//! `[f64; D]`), kept sorted by cell with a counting sort after every free
//! flight. The sort is parallel over fixed cell blocks and deterministic:
//! within a cell, particles keep their order grouped by source block, so the
//! result does not depend on the number of threads.

use granseg_core::rng::{Rng, stream};
use rand::RngExt;
use rand_distr::StandardNormal;
use rayon::prelude::*;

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
        Grid {
            cells,
            half_h: 0.5 * h,
            inv_dy: cells as f64 / h,
            block_start,
            block_of_cell,
        }
    }

    pub fn blocks(&self) -> usize {
        self.block_start.len() - 1
    }

    /// Cell of position `y` (clamped to the grid).
    #[inline(always)]
    pub fn cell_of(&self, y: f64) -> usize {
        let c = ((y + self.half_h) * self.inv_dy) as usize; // saturating cast: negatives -> 0
        c.min(self.cells - 1)
    }
}

/// One set of particles (the gas, or one impurity species).
#[derive(Debug, Clone)]
pub(crate) struct Particles<const D: usize> {
    pub y: Vec<f64>,
    pub v: Vec<[f64; D]>,
    y2: Vec<f64>,
    v2: Vec<[f64; D]>,
    cell: Vec<u32>,
    cell2: Vec<u32>,
    /// `off[c]..off[c+1]` are the particles of cell `c`.
    pub off: Vec<usize>,
    /// Particle mass (gas 1, impurity `mu`).
    pub mass: f64,
    counts: Vec<u32>,
    counts2: Vec<u32>,
    leavers: Vec<Vec<Vec<u32>>>,
    leavers2: Vec<Vec<Vec<u32>>>,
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

/// Free flight of the particles of one block (`y`, `v`, global index of the
/// first one `base`), with their new cells, the histogram `cnt` (all cells) and
/// the leavers `lv[destination block]` (global indices). Returns the wall hits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn stream_block<const D: usize>(
    grid: &Grid,
    b: usize,
    base: usize,
    y: &mut [f64],
    v: &mut [[f64; D]],
    cell: &mut [u32],
    cnt: &mut [u32],
    lv: &mut [Vec<u32>],
    dt: f64,
    walls: &[Wall; 2],
    mass: f64,
    key: StreamKey,
) -> u64 {
    cnt.fill(0);
    for l in lv.iter_mut() {
        l.clear();
    }
    let (c0, c1) = (grid.block_start[b], grid.block_start[b + 1]);
    let half_h = grid.half_h;
    let (inv_dy, last) = (grid.inv_dy, grid.cells - 1);
    let mut rng: Option<Rng> = None;
    let mut hits = 0u64;
    let cnt = &mut cnt[..grid.cells];
    for (i, ((yi, vi), ci)) in y
        .iter_mut()
        .zip(v.iter_mut())
        .zip(cell.iter_mut())
        .enumerate()
    {
        let yn = *yi + vi[1] * dt;
        if yn <= half_h && yn >= -half_h {
            *yi = yn;
        } else {
            hits += wall_flight(yi, vi, dt, half_h, walls, mass, &mut rng, key) as u64;
        }
        let c = (((*yi + half_h) * inv_dy) as usize).min(last);
        *ci = c as u32;
        cnt[c] += 1;
        if c < c0 || c >= c1 {
            lv[grid.block_of_cell[c] as usize].push((base + i) as u32);
        }
    }
    hits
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

/// Outputs of the fused pass for one block: where the block's particles are
/// scattered (`y`, `v`) and where their next free flight is recorded.
pub(crate) struct BlockOut<'a, const D: usize> {
    pub y: &'a mut [f64],
    pub v: &'a mut [[f64; D]],
    pub cell: &'a mut [u32],
    pub counts: &'a mut [u32],
    pub leavers: &'a mut [Vec<u32>],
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
        Particles::from_sorted(ys, vs, off, mass, grid)
    }

    /// Particles already sorted by cell with offsets `off`.
    pub fn from_sorted(
        y: Vec<f64>,
        v: Vec<[f64; D]>,
        off: Vec<usize>,
        mass: f64,
        grid: &Grid,
    ) -> Self {
        let n = y.len();
        let nb = grid.blocks();
        Particles {
            y,
            v,
            y2: vec![0.0; n],
            v2: vec![[0.0; D]; n],
            cell: vec![0; n],
            cell2: vec![0; n],
            off,
            mass,
            counts: vec![0; nb * grid.cells],
            counts2: vec![0; nb * grid.cells],
            leavers: vec![vec![Vec::new(); nb]; nb],
            leavers2: vec![vec![Vec::new(); nb]; nb],
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Particle index bounds of the cell blocks.
    pub fn block_bounds(&self, grid: &Grid) -> Vec<usize> {
        grid.block_start.iter().map(|&c| self.off[c]).collect()
    }

    /// Bytes held by the arrays (capacity).
    pub fn bytes(&self) -> usize {
        let lv =
            |l: &Vec<Vec<Vec<u32>>>| l.iter().flatten().map(|x| x.capacity() * 4).sum::<usize>();
        self.y.capacity() * 8
            + self.y2.capacity() * 8
            + (self.v.capacity() + self.v2.capacity()) * 8 * D
            + (self.cell.capacity() + self.cell2.capacity()) * 4
            + lv(&self.leavers)
            + lv(&self.leavers2)
            + (self.counts.capacity() + self.counts2.capacity()) * 4
            + self.off.capacity() * 8
    }

    /// Free flight of all particles in place (parallel over blocks) with the
    /// cell histogram and leaver lists for the next sort. Streams for thermal
    /// re-emission: `(seed, step, block, 1000 + set)`. Returns the wall hits.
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
        let nc = grid.cells;
        let bounds = self.block_bounds(grid);
        let mass = self.mass;
        let ys = split_at_bounds(&mut self.y, &bounds);
        let vs = split_at_bounds(&mut self.v, &bounds);
        let cs = split_at_bounds(&mut self.cell, &bounds);
        let counts: Vec<&mut [u32]> = self.counts.chunks_mut(nc).collect();
        let leavers: Vec<&mut Vec<Vec<u32>>> = self.leavers.iter_mut().collect();
        let hits: Vec<u64> = ys
            .into_par_iter()
            .zip(vs)
            .zip(cs)
            .zip(counts)
            .zip(leavers)
            .enumerate()
            .map(|(b, ((((y, v), cell), cnt), lv))| {
                let key = (seed, step, b as u64, 1000 + set);
                stream_block(
                    grid, b, bounds[b], y, v, cell, cnt, lv, dt, walls, mass, key,
                )
            })
            .collect();
        hits.iter().sum()
    }

    /// Recompute the cells, histogram and leavers of already streamed
    /// particles (after restoring a checkpoint): no random numbers are used.
    pub fn recount(&mut self, grid: &Grid) {
        let nc = grid.cells;
        let bounds = self.block_bounds(grid);
        for b in 0..grid.blocks() {
            let (c0, c1) = (grid.block_start[b], grid.block_start[b + 1]);
            let cnt = &mut self.counts[b * nc..(b + 1) * nc];
            cnt.fill(0);
            for l in self.leavers[b].iter_mut() {
                l.clear();
            }
            for i in bounds[b]..bounds[b + 1] {
                let c = grid.cell_of(self.y[i]);
                self.cell[i] = c as u32;
                cnt[c] += 1;
                if c < c0 || c >= c1 {
                    self.leavers[b][grid.block_of_cell[c] as usize].push(i as u32);
                }
            }
        }
    }

    /// The counting-sort plan from the histogram of the last free flight.
    pub fn plan(&self, grid: &Grid) -> SortPlan {
        let nc = grid.cells;
        let nb = grid.blocks();
        let mut new_off = vec![0usize; nc + 1];
        for c in 0..nc {
            let mut s = 0usize;
            for b in 0..nb {
                s += self.counts[b * nc + c] as usize;
            }
            new_off[c + 1] = new_off[c] + s;
        }
        let mut start = vec![0u32; nb * nc];
        for c in 0..nc {
            let mut pos = new_off[c];
            for b in 0..nb {
                start[b * nc + c] = pos as u32;
                pos += self.counts[b * nc + c] as usize;
            }
        }
        let new_bounds: Vec<usize> = grid.block_start.iter().map(|&c| new_off[c]).collect();
        SortPlan {
            new_off,
            start,
            new_bounds,
            old_bounds: self.block_bounds(grid),
        }
    }

    /// Sources of the scatter (shared) and the per-block outputs of the fused pass.
    pub fn fused_parts(
        &mut self,
        grid: &Grid,
        plan: &SortPlan,
    ) -> (ScatterSrc<'_, D>, Vec<BlockOut<'_, D>>) {
        let nc = grid.cells;
        let y2 = split_at_bounds(&mut self.y2, &plan.new_bounds);
        let v2 = split_at_bounds(&mut self.v2, &plan.new_bounds);
        let c2 = split_at_bounds(&mut self.cell2, &plan.new_bounds);
        let outs = y2
            .into_iter()
            .zip(v2)
            .zip(c2)
            .zip(self.counts2.chunks_mut(nc))
            .zip(self.leavers2.iter_mut())
            .map(|((((y, v), cell), counts), leavers)| BlockOut {
                y,
                v,
                cell,
                counts,
                leavers,
            })
            .collect();
        (
            ScatterSrc {
                y: &self.y,
                v: &self.v,
                cell: &self.cell,
                leavers: &self.leavers,
            },
            outs,
        )
    }

    /// After the fused pass: the second buffers become the particles.
    pub fn finish(&mut self, plan: SortPlan) {
        std::mem::swap(&mut self.y, &mut self.y2);
        std::mem::swap(&mut self.v, &mut self.v2);
        std::mem::swap(&mut self.cell, &mut self.cell2);
        std::mem::swap(&mut self.counts, &mut self.counts2);
        std::mem::swap(&mut self.leavers, &mut self.leavers2);
        self.off = plan.new_off;
    }
}

/// The counting-sort plan of one step.
#[derive(Debug, Clone)]
pub(crate) struct SortPlan {
    /// New cell offsets.
    pub new_off: Vec<usize>,
    /// First slot of (source block, cell), `blocks x cells`.
    start: Vec<u32>,
    /// New particle bounds of the blocks.
    pub new_bounds: Vec<usize>,
    /// Old particle bounds of the blocks.
    old_bounds: Vec<usize>,
}

/// Read-only view of the streamed particles for the scatter.
pub(crate) struct ScatterSrc<'a, const D: usize> {
    y: &'a [f64],
    v: &'a [[f64; D]],
    cell: &'a [u32],
    leavers: &'a [Vec<Vec<u32>>],
}

impl<const D: usize> ScatterSrc<'_, D> {
    /// Scatter the particles whose new cell is in destination block `bd` into
    /// `oy`, `ov` (that block's part of the output): stayers of source block
    /// `bd` in order, then the leavers of the other source blocks.
    pub fn scatter_block(
        &self,
        grid: &Grid,
        plan: &SortPlan,
        bd: usize,
        oy: &mut [f64],
        ov: &mut [[f64; D]],
    ) {
        let nc = grid.cells;
        let nb = grid.blocks();
        let (c0, c1) = (grid.block_start[bd], grid.block_start[bd + 1]);
        let ncb = c1 - c0;
        let base = plan.new_off[c0] as u32;
        let mut cur = vec![0u32; nb * ncb];
        for b in 0..nb {
            for c in c0..c1 {
                cur[b * ncb + c - c0] = plan.start[b * nc + c] - base;
            }
        }
        let (y, v, cell) = (self.y, self.v, self.cell);
        {
            let cur = &mut cur[bd * ncb..(bd + 1) * ncb];
            let r = plan.old_bounds[bd]..plan.old_bounds[bd + 1];
            for ((yi, vi), &ci) in y[r.clone()].iter().zip(&v[r.clone()]).zip(&cell[r]) {
                let c = (ci as usize).wrapping_sub(c0);
                if c < ncb {
                    let p = &mut cur[c];
                    let k = *p as usize;
                    oy[k] = *yi;
                    ov[k] = *vi;
                    *p += 1;
                }
            }
        }
        for (b, lv) in self.leavers.iter().enumerate() {
            if b == bd {
                continue;
            }
            let cur = &mut cur[b * ncb..(b + 1) * ncb];
            for &i in &lv[bd] {
                let i = i as usize;
                let c = cell[i] as usize;
                let p = &mut cur[c - c0];
                oy[*p as usize] = y[i];
                ov[*p as usize] = v[i];
                *p += 1;
            }
        }
    }
}
