//! The DSMC engine for a slab, generic over the dimension `D` of velocities.
//!
//! One step of length `dt`:
//! 1. free flight of every particle along y (walls handled, several hits per
//!    step allowed), then counting sort by cell (gas and each impurity species);
//! 2. in each cell, independently and in parallel over fixed cell blocks, with
//!    the random stream `(seed, step, cell, 1)`: white-noise kicks (Case I),
//!    then the interleaved gas-gas and impurity-gas collisions
//!    ([`crate::collide`]), then (on sampling steps) the moments.
//!
//! Results depend on the seed, the config and the step count only, never on
//! the number of threads.

use crate::collide::{
    CellOut, CellParams, Columns, SpeciesKernel, Velocities, collide_cell, kick_gas_set,
    kick_test_set,
};
use crate::config::{Derived, DriveKind, DsmcConfig, WallKind, XiSource};
use crate::error::{DsmcError, Result};
use crate::particles::{BlockView, Grid, Particles, Wall, split_at_bounds};
use crate::schedule::{PassStats, run_balanced};
use crate::shear_control::{self, ControlSettings, ShearController};
use crate::sums::{self, FieldScale, Sums, add_imp_moments, gas_stride, imp_stride, rate_stride};
use crate::units;
use granseg_analysis::profile::{BlockProfile, ProfileSeries};
use granseg_core::rng::stream;
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Cumulative counters of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Totals {
    /// Gas-gas collisions.
    pub collisions: u64,
    /// Gas-gas candidate pairs.
    pub candidates: u64,
    /// Gas-gas candidates whose `|g|` exceeded the majorant (accepted, majorant raised).
    pub violations: u64,
    /// Impurity-gas collisions (all species).
    pub impurity_collisions: u64,
    /// Impurity-gas candidates whose `|g|` exceeded the majorant.
    pub impurity_violations: u64,
    /// Particle moves (gas and impurities).
    pub moves: u64,
    /// Wall hits (gas and impurities).
    pub wall_hits: u64,
}

/// The transient monitor records and the steady-state result, shared with the MD engine
/// (`granseg_analysis::monitor`).
pub use granseg_analysis::monitor::{MonitorRecord, SteadyState};

/// Positions and velocities of one particle set (velocities flattened, `D` per particle).
/// Between steps the particles have already made the next free flight and are
/// sorted by the cells they now occupy (offsets `off`), in the order the next
/// step's collision stage sees them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ParticleState {
    /// Cell offsets of the stored order (`cells + 1` values).
    pub off: Vec<usize>,
    /// Positions along y (after the next free flight).
    pub y: Vec<f64>,
    /// Velocities, `D` components per particle.
    pub v: Vec<f64>,
}

/// Everything needed to continue a run bit-identically (random streams are
/// derived from `(seed, step, cell)`, so no generator state is stored).
/// Serialise it with any serde format that round-trips `f64` exactly (this
/// crate enables `serde_json/float_roundtrip`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DsmcState {
    /// The configuration.
    pub config: DsmcConfig,
    /// Master seed.
    pub seed: u64,
    /// Steps done.
    pub step: u64,
    /// The gas.
    pub gas: ParticleState,
    /// Impurity species.
    pub impurities: Vec<ParticleState>,
    /// Wall speeds `[U-, U+]`.
    pub wall_speeds: [f64; 2],
    /// Gas-gas majorants per cell.
    pub gmax: Vec<f64>,
    /// Impurity-gas majorants, `cells x species`.
    pub gmax0: Vec<f64>,
    /// Running averages per cell: gas count, dissipated energy per step, thermal energy.
    pub ema: [Vec<f64>; 3],
    /// Monitor accumulators.
    pub monitor: Sums,
    /// Sampling accumulators.
    pub sampler: Sums,
    /// Sampling on.
    pub sampling: bool,
    /// Case II wall speeds frozen.
    pub frozen: bool,
    /// Case II wall-speed controller (`None` for other drives).
    #[serde(default)]
    pub shear: Option<ShearController>,
    /// Monitor history.
    pub history: Vec<MonitorRecord>,
    /// Counters.
    pub totals: Totals,
}

/// The DSMC engine with `D`-component velocities (`D = 2` disks, `D = 3` spheres).
#[derive(Debug, Clone)]
pub struct Engine<const D: usize> {
    cfg: DsmcConfig,
    dv: Derived,
    seed: u64,
    grid: Grid,
    gas: Particles<D>,
    imp: Vec<Particles<D>>,
    species: Vec<SpeciesKernel>,
    masses: Vec<f64>,
    walls: [Wall; 2],
    step: u64,
    gmax: Vec<f64>,
    gmax0: Vec<f64>,
    ema_n: Vec<f64>,
    ema_diss: Vec<f64>,
    ema_e: Vec<f64>,
    monitor: Sums,
    sampler: Sums,
    sampling: bool,
    frozen: bool,
    shear: Option<ShearController>,
    history: Vec<MonitorRecord>,
    totals: Totals,
    monitor_steps: u64,
    /// Measured seconds of each cell block's task in the last step: the
    /// cost-balanced segments of the next step ([`crate::schedule`]); affects
    /// only which thread runs a block, never the results.
    block_cost: Vec<f64>,
    /// Busy and wall time of the block passes (parallel efficiency).
    pass_stats: PassStats,
}

const PURPOSE_CELL: u64 = 1;
const PURPOSE_INIT: u64 = 7;

struct BlockSlices<'a, const D: usize> {
    b: usize,
    gas: BlockView<'a, D>,
    imp: Vec<BlockView<'a, D>>,
    gmax: &'a mut [f64],
    gmax0: &'a mut [f64],
    ema_n: &'a mut [f64],
    ema_diss: &'a mut [f64],
    ema_e: &'a mut [f64],
    mon_gas: &'a mut [f64],
    mon_imp: &'a mut [f64],
    mon_rates: &'a mut [f64],
    smp_gas: &'a mut [f64],
    smp_imp: &'a mut [f64],
    smp_rates: &'a mut [f64],
}

#[derive(Default, Clone, Copy)]
struct BlockTotals {
    gas: CellOut,
    imp: CellOut,
}

impl<const D: usize> Engine<D> {
    /// A new run from a validated config and a master seed; initial state:
    /// uniform density, Maxwellian velocities at the temperature interpolated
    /// linearly between the walls, flow velocity linear between the wall speeds.
    pub fn new(cfg: &DsmcConfig, seed: u64) -> Result<Self> {
        let dv = cfg.validate()?;
        if dv.d != D {
            return Err(DsmcError::invalid(
                "system.d",
                dv.d,
                format!("{D} for this engine"),
            ));
        }
        let grid = Grid::new(dv.cells, dv.h, dv.cell_blocks);
        let grid_blocks = grid.blocks();
        let t_lo = 1.0;
        let t_hi = dv.t_upper;
        let therm =
            cfg.walls.lower.kind == WallKind::Thermal && cfg.walls.upper.kind == WallKind::Thermal;
        let u_case2 = if cfg.drive.kind == DriveKind::CaseIi {
            if cfg.system.alpha >= 1.0 {
                0.0
            } else {
                cfg.drive
                    .initial_wall_speed
                    .unwrap_or_else(|| initial_wall_speed(&dv, cfg.system.alpha))
            }
        } else {
            0.0
        };
        let walls = [
            Wall {
                kind: cfg.walls.lower.kind,
                temperature: t_lo,
                velocity: if cfg.drive.kind == DriveKind::CaseIi {
                    -u_case2
                } else {
                    cfg.walls.lower.velocity.unwrap_or(0.0)
                },
            },
            Wall {
                kind: cfg.walls.upper.kind,
                temperature: t_hi,
                velocity: if cfg.drive.kind == DriveKind::CaseIi {
                    u_case2
                } else {
                    cfg.walls.upper.velocity.unwrap_or(0.0)
                },
            },
        ];
        let t_of = |y: f64| {
            let x = (y + 0.5 * dv.h) / dv.h;
            if therm {
                t_lo + (t_hi - t_lo) * x
            } else {
                0.5 * (t_lo + t_hi)
            }
        };
        let u_of = |y: f64| {
            let x = (y + 0.5 * dv.h) / dv.h;
            walls[0].velocity + (walls[1].velocity - walls[0].velocity) * x
        };
        let make = |set: u64, n: usize, mass: f64| {
            let mut rng = stream(seed, u64::MAX, set, PURPOSE_INIT);
            let mut y = Vec::with_capacity(n);
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                let yi = dv.h * (rng.random::<f64>() - 0.5);
                let s = (t_of(yi) / mass).sqrt();
                let mut vi = [0.0; D];
                for vk in vi.iter_mut() {
                    let z: f64 = rng.sample(StandardNormal);
                    *vk = s * z;
                }
                vi[0] += u_of(yi);
                y.push(yi);
                v.push(vi);
            }
            Particles::new(y, v, mass, &grid)
        };
        let mut gas = make(0, dv.n_gas, 1.0);
        let mut imp = Vec::new();
        let mut species = Vec::new();
        let mut masses = Vec::new();
        for (k, s) in cfg.impurities.iter().enumerate() {
            imp.push(make(1 + k as u64, s.particles as usize, s.mu));
            species.push(SpeciesKernel {
                mass: s.mu,
                alpha0: s.alpha0,
                cross: units::cross_section(D, 0.5 * (1.0 + s.omega)),
            });
            masses.push(s.mu);
        }
        let ns = species.len();
        let t_max = t_lo.max(t_hi);
        let gmax = vec![3.0 * (2.0 * t_max).sqrt(); dv.cells];
        let mut gmax0 = vec![0.0; dv.cells * ns];
        for c in 0..dv.cells {
            for (k, sp) in species.iter().enumerate() {
                gmax0[c * ns + k] = 3.0 * (2.0 * t_max * 0.5 * (1.0 + 1.0 / sp.mass)).sqrt();
            }
        }
        let mut ema_n = vec![0.0; dv.cells];
        let mut ema_e = vec![0.0; dv.cells];
        for c in 0..dv.cells {
            let v = gas.cell_velocities(c);
            ema_n[c] = v.len() as f64;
            ema_e[c] = thermal_energy(&v[..]);
        }
        let mft = dv.mean_free_time;
        let monitor_steps =
            ((cfg.numerics.monitor_interval.unwrap_or(5.0) * mft / dv.dt).round() as u64).max(1);
        // free flight of step 0 (each step ends with the next free flight)
        let mut wall_hits = gas.prestream(&grid, dv.dt, &walls, seed, 0, 0);
        for (k, p) in imp.iter_mut().enumerate() {
            wall_hits += p.prestream(&grid, dv.dt, &walls, seed, 0, 1 + k as u64);
        }
        Ok(Engine {
            cfg: cfg.clone(),
            dv,
            seed,
            grid,
            gas,
            imp,
            species,
            masses,
            walls,
            step: 0,
            gmax,
            gmax0,
            ema_n,
            ema_diss: vec![0.0; dv.cells],
            ema_e,
            monitor: Sums::new(D, dv.cells, ns),
            sampler: Sums::new(D, dv.cells, ns),
            sampling: false,
            frozen: cfg.drive.kind != DriveKind::CaseIi || cfg.system.alpha >= 1.0,
            shear: shear_controller(cfg, &dv, u_case2),
            history: Vec::new(),
            totals: Totals {
                wall_hits,
                ..Totals::default()
            },
            monitor_steps,
            block_cost: vec![0.0; grid_blocks],
            pass_stats: PassStats::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DsmcConfig {
        &self.cfg
    }
    /// Derived quantities (density, `h`, mean free path and time, `dt`, cells, weight).
    pub fn derived(&self) -> &Derived {
        &self.dv
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Simulated time `step * dt` (reduced units).
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dv.dt
    }
    /// Time step (reduced units).
    pub fn dt(&self) -> f64 {
        self.dv.dt
    }
    /// Steps per mean free time (rounded up).
    pub fn steps_per_mean_free_time(&self) -> u64 {
        (self.dv.mean_free_time / self.dv.dt).ceil() as u64
    }
    /// Counters.
    pub fn totals(&self) -> Totals {
        self.totals
    }
    /// Busy and wall time of the parallel block passes since the start (or
    /// the restore): `efficiency()` is the fraction of the threads' time spent
    /// working, the rest is waiting at the end of a step.
    pub fn pass_stats(&self) -> PassStats {
        self.pass_stats
    }
    /// Wall speeds `[U-, U+]` (Case II: the current feedback values).
    pub fn wall_speeds(&self) -> [f64; 2] {
        [self.walls[0].velocity, self.walls[1].velocity]
    }
    /// Monitor history (energy, wall speed, heating ratio per interval).
    pub fn monitor_history(&self) -> &[MonitorRecord] {
        &self.history
    }
    /// Gas positions and velocities (a copy, sorted by cell).
    pub fn gas(&self) -> (Vec<f64>, Vec<[f64; D]>) {
        let (y, v, _) = self.gas.sorted(&self.grid);
        (y, v)
    }
    /// Positions and velocities of impurity species `k` (a copy, sorted by cell).
    pub fn impurity(&self, k: usize) -> Option<(Vec<f64>, Vec<[f64; D]>)> {
        self.imp.get(k).map(|p| {
            let (y, v, _) = p.sorted(&self.grid);
            (y, v)
        })
    }
    /// Heap bytes held by particle arrays and per-cell state, per particle (gas + impurities).
    pub fn bytes_per_particle(&self) -> f64 {
        let mut b = self.gas.bytes();
        for p in &self.imp {
            b += p.bytes();
        }
        b += 8 * (self.gmax.len() + self.gmax0.len() + 3 * self.ema_n.len());
        b += 8 * (self.monitor.gas.len() + self.monitor.imp.len() + self.monitor.rates.len()) * 2;
        let n = self.gas.len() + self.imp.iter().map(|p| p.len()).sum::<usize>();
        b as f64 / n as f64
    }

    /// Advance `n` steps.
    pub fn advance(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// One time step (free flight, sort, kicks and collisions, sampling, monitor).
    pub fn step(&mut self) {
        let step = self.step;
        // The particles made their free flight at the end of the previous step
        // (or in `new`); place those that changed cell, collide cell by cell
        // and stream them again.
        self.gas.prepare();
        self.totals.moves += self.gas.len() as u64;
        for p in self.imp.iter_mut() {
            p.prepare();
            self.totals.moves += p.len() as u64;
        }
        let sample_now = step.is_multiple_of(self.cfg.sampling.sample_every);
        let (bt, hits) = self.fused_pass(sample_now);
        self.totals.wall_hits += hits;
        self.gas.swap_lists();
        for p in self.imp.iter_mut() {
            p.swap_lists();
        }
        self.totals.collisions += bt.gas.collisions;
        self.totals.candidates += bt.gas.candidates;
        self.totals.violations += bt.gas.violations;
        self.totals.impurity_collisions += bt.imp.collisions;
        self.totals.impurity_violations += bt.imp.violations;
        self.monitor.steps += 1;
        if sample_now {
            self.monitor.samples += 2;
        }
        if self.sampling {
            self.sampler.steps += 1;
            if sample_now {
                self.sampler.samples += 2;
            }
        }
        self.step += 1;
        if self.monitor.steps >= self.monitor_steps {
            self.process_monitor();
        }
    }

    fn fused_pass(&mut self, sample_now: bool) -> (BlockTotals, u64) {
        let ns = self.species.len();
        let nb = self.grid.blocks();
        let gs = gas_stride(D);
        let is = imp_stride(D);
        let rs = rate_stride(ns);
        let cb: Vec<usize> = self.grid.block_start.clone();
        let scaled = |m: usize| cb.iter().map(|&c| c * m).collect::<Vec<usize>>();
        let mut gviews = self.gas.blocks_mut(&self.grid).into_iter();
        let mut iviews: Vec<_> = self
            .imp
            .iter_mut()
            .map(|p| p.blocks_mut(&self.grid).into_iter())
            .collect();
        let mut gmax = split_at_bounds(&mut self.gmax, &cb).into_iter();
        let mut gmax0 = split_at_bounds(&mut self.gmax0, &scaled(ns)).into_iter();
        let mut ema_n = split_at_bounds(&mut self.ema_n, &cb).into_iter();
        let mut ema_diss = split_at_bounds(&mut self.ema_diss, &cb).into_iter();
        let mut ema_e = split_at_bounds(&mut self.ema_e, &cb).into_iter();
        let mut mon_gas = split_at_bounds(&mut self.monitor.gas, &scaled(gs)).into_iter();
        let mut mon_imp = split_at_bounds(&mut self.monitor.imp, &scaled(ns * is)).into_iter();
        let mut mon_rates = split_at_bounds(&mut self.monitor.rates, &scaled(rs)).into_iter();
        let mut smp_gas = split_at_bounds(&mut self.sampler.gas, &scaled(gs)).into_iter();
        let mut smp_imp = split_at_bounds(&mut self.sampler.imp, &scaled(ns * is)).into_iter();
        let mut smp_rates = split_at_bounds(&mut self.sampler.rates, &scaled(rs)).into_iter();
        let mut work = Vec::with_capacity(nb);
        for b in 0..nb {
            work.push(BlockSlices {
                b,
                gas: gviews.next().expect("one view per block"),
                imp: iviews
                    .iter_mut()
                    .map(|it| it.next().expect("one view per block"))
                    .collect(),
                gmax: gmax.next().unwrap_or_default(),
                gmax0: gmax0.next().unwrap_or_default(),
                ema_n: ema_n.next().unwrap_or_default(),
                ema_diss: ema_diss.next().unwrap_or_default(),
                ema_e: ema_e.next().unwrap_or_default(),
                mon_gas: mon_gas.next().unwrap_or_default(),
                mon_imp: mon_imp.next().unwrap_or_default(),
                mon_rates: mon_rates.next().unwrap_or_default(),
                smp_gas: smp_gas.next().unwrap_or_default(),
                smp_imp: smp_imp.next().unwrap_or_default(),
                smp_rates: smp_rates.next().unwrap_or_default(),
            });
        }
        let ctx = StepCtx {
            seed: self.seed,
            step: self.step,
            d: D,
            params: CellParams {
                dt: self.dv.dt,
                w_over_dy: self.dv.weight / self.dv.dy,
                cross: units::cross_section(D, 1.0),
                alpha: self.cfg.system.alpha,
            },
            case_i: self.cfg.drive.kind == DriveKind::CaseI,
            xi: self.cfg.drive.xi,
            zeta_star: self
                .cfg
                .drive
                .zeta_star
                .unwrap_or_else(|| units::maxwellian_zeta_star(D, self.cfg.system.alpha)),
            eps: (self.dv.dt / (self.cfg.drive.relax_time * self.dv.mean_free_time)).min(1.0),
            sample_now,
            sampling: self.sampling,
        };
        let species = &self.species;
        let grid = &self.grid;
        let walls = &self.walls;
        let masses = &self.masses;
        let (seed, next, dt) = (self.seed, self.step + 1, self.dv.dt);
        // cost-balanced contiguous segments, one per thread: the order decides only which
        // thread runs a block (every block writes its own slices and lists); walked
        // backwards on odd steps, so that each thread starts on the blocks it ended with
        let reverse = self.step % 2 == 1;
        let results: Vec<(BlockTotals, u64)> = run_balanced(
            work,
            &mut self.block_cost,
            &mut self.pass_stats,
            reverse,
            |mut w| {
                let b = w.b as u64;
                // place the particles that changed cell in the last free flight
                w.gas.fill();
                for o in w.imp.iter_mut() {
                    o.fill();
                }
                let tot = process_block(&ctx, species, &grid.block_start, &mut w);
                // free flight of the next step while the block is in cache
                let key = (seed, next, b, 1000);
                let mut hits = w.gas.flight(grid, dt, walls, 1.0, key);
                for (k, o) in w.imp.iter_mut().enumerate() {
                    let key = (seed, next, b, 1001 + k as u64);
                    hits += o.flight(grid, dt, walls, masses[k], key);
                }
                (tot, hits)
            },
        );
        let mut hits = 0;
        let mut t = BlockTotals::default();
        for (r, h) in results {
            hits += h;
            t.gas.collisions += r.gas.collisions;
            t.gas.candidates += r.gas.candidates;
            t.gas.violations += r.gas.violations;
            t.imp.collisions += r.imp.collisions;
            t.imp.violations += r.imp.violations;
        }
        (t, hits)
    }

    fn scale(&self) -> FieldScale {
        FieldScale {
            d: D,
            cells: self.dv.cells,
            dy: self.dv.dy,
            weight: self.dv.weight,
            dt: self.dv.dt,
        }
    }

    fn process_monitor(&mut self) {
        let prof = sums::to_block(&self.monitor, &self.scale(), &self.masses);
        let gs = gas_stride(D);
        let (mut e, mut cnt) = (0.0, 0.0);
        for c in 0..self.dv.cells {
            let g = &self.monitor.gas[c * gs..(c + 1) * gs];
            cnt += g[0];
            e += 0.5 * (0..D).map(|k| g[1 + D + k]).sum::<f64>();
        }
        let energy = if cnt > 0.0 { e / cnt } else { 0.0 };
        let mut ratio = 0.0;
        if self.cfg.drive.kind == DriveKind::CaseIi {
            let bal = shear_control::bulk_balance(
                &prof,
                &self.ys(),
                self.dv.h,
                self.cfg.drive.bulk_margin * self.dv.mean_free_path,
            );
            ratio = bal.map_or(f64::NAN, |b| b.ratio());
            let time = self.time();
            if let Some(c) = self.shear.as_mut() {
                let un = c.update(time, bal);
                self.walls[1].velocity = un;
                self.walls[0].velocity = -un;
                self.frozen = c.is_frozen();
            }
        }
        self.history.push(MonitorRecord {
            time: self.time(),
            energy,
            wall_speed: self.walls[1].velocity,
            heating_ratio: if ratio.is_finite() { ratio } else { 0.0 },
        });
        self.monitor.clear();
    }

    fn ys(&self) -> Vec<f64> {
        (0..self.dv.cells)
            .map(|c| -0.5 * self.dv.h + (c as f64 + 0.5) * self.dv.dy)
            .collect()
    }

    /// Steady-state test on the monitor history: the mean energy of the last
    /// three intervals differs from that of the three before by less than
    /// `sampling.steady_tol` (relative), Case II wall speeds changed by less
    /// than that over the last three intervals, and the minimum transient has
    /// passed. `timed_out` (and `steady`) once `sampling.transient_max` is reached.
    pub fn steady_state(&self) -> SteadyState {
        let tmft = self.time() / self.dv.mean_free_time;
        let tol = self.cfg.sampling.steady_tol;
        let tmin = self
            .cfg
            .sampling
            .transient_min
            .unwrap_or_else(|| default_transient(&self.dv));
        let h = &self.history;
        let (mut de, mut du) = (f64::INFINITY, 0.0);
        if h.len() >= 6 {
            let m = h.len();
            let a: f64 = h[m - 3..].iter().map(|r| r.energy).sum::<f64>() / 3.0;
            let b: f64 = h[m - 6..m - 3].iter().map(|r| r.energy).sum::<f64>() / 3.0;
            de = ((a - b) / a).abs();
            if self.cfg.drive.kind == DriveKind::CaseIi && self.cfg.system.alpha < 1.0 {
                let u1 = h[m - 1].wall_speed;
                let u0 = h[m - 4].wall_speed;
                du = ((u1 - u0) / u1).abs();
            }
        }
        let timed_out = tmft >= self.cfg.sampling.transient_max;
        // Case II: the wall-speed search must have finished and the slab
        // relaxed at the final speed (crate::shear_control).
        let settled = self
            .shear
            .as_ref()
            .is_none_or(|c| c.is_frozen() && self.time() >= c.ready_time);
        SteadyState {
            steady: timed_out || (tmft >= tmin && de < tol && settled),
            energy_change: de,
            wall_speed_change: du,
            time_mft: tmft,
            timed_out,
        }
    }

    /// Advance in monitor intervals until [`Self::steady_state`] says steady.
    pub fn equilibrate(&mut self) -> SteadyState {
        loop {
            let st = self.steady_state();
            if st.steady {
                return st;
            }
            let left = self.monitor_steps - self.monitor.steps;
            self.advance(left.max(1));
        }
    }

    /// Start sampling: freeze the Case II wall speeds and reset the block accumulators.
    /// Case II: if the search has not finished, the speed is frozen where it
    /// stands ([`ShearController::freeze`]).
    pub fn start_sampling(&mut self) {
        self.sampling = true;
        if !self.frozen {
            let time = self.time();
            if let Some(c) = self.shear.as_mut() {
                let u = c.freeze(time);
                self.walls[1].velocity = u;
                self.walls[0].velocity = -u;
            }
        }
        self.frozen = true;
        self.sampler.clear();
    }

    /// The Case II wall-speed controller (its phases, holds and the measured
    /// bulk balance of every monitor interval); `None` for other drives.
    pub fn shear_control(&self) -> Option<&ShearController> {
        self.shear.as_ref()
    }

    /// Case II: set `U+ = -U- = u` and stop the wall-speed search (for
    /// response measurements and restarts from a known speed); the monitor
    /// keeps recording the bulk balance. No effect for other drives.
    pub fn hold_wall_speed(&mut self, u: f64) {
        if self.cfg.drive.kind != DriveKind::CaseIi {
            return;
        }
        let time = self.time();
        if let Some(c) = self.shear.as_mut() {
            c.hold_at(u, time);
        }
        self.walls[1].velocity = u;
        self.walls[0].velocity = -u;
        self.frozen = true;
    }

    /// Stop accumulating (the current block is kept until taken).
    pub fn stop_sampling(&mut self) {
        self.sampling = false;
    }

    /// Whether sampling is on.
    pub fn is_sampling(&self) -> bool {
        self.sampling
    }

    /// Steps accumulated in the current block.
    pub fn block_steps(&self) -> u64 {
        self.sampler.steps
    }

    /// Steps per sampling block (`sampling.block_time`).
    pub fn steps_per_block(&self) -> u64 {
        ((self.cfg.sampling.block_time * self.dv.mean_free_time / self.dv.dt).round() as u64).max(1)
    }

    /// Close the current block: time averages of all fields per cell since the
    /// last call (or [`Self::start_sampling`]); resets the accumulators.
    pub fn take_block(&mut self) -> BlockProfile {
        let b = sums::to_block(&self.sampler, &self.scale(), &self.masses);
        self.sampler.clear();
        b
    }

    /// Advance one full block (`sampling.block_time`) and return it (starts sampling if off).
    pub fn sample_block(&mut self) -> BlockProfile {
        if !self.sampling {
            self.start_sampling();
        }
        let left = self.steps_per_block().saturating_sub(self.sampler.steps);
        self.advance(left);
        self.take_block()
    }

    /// An empty profile series with this run's cell centres and `h`.
    pub fn empty_series(&self) -> ProfileSeries {
        ProfileSeries {
            y: self.ys(),
            h: self.dv.h,
            blocks: Vec::new(),
        }
    }

    /// Equilibrate, then sample `sampling.blocks` blocks.
    pub fn run(&mut self) -> ProfileSeries {
        self.equilibrate();
        let mut s = self.empty_series();
        self.start_sampling();
        for _ in 0..self.cfg.sampling.blocks {
            s.blocks.push(self.sample_block());
        }
        s
    }

    /// The complete state for a checkpoint.
    pub fn state(&self) -> DsmcState {
        let ps = |p: &Particles<D>| {
            let (y, v, off) = p.sorted(&self.grid);
            ParticleState {
                off,
                y,
                v: v.iter().flat_map(|v| v.iter().copied()).collect(),
            }
        };
        DsmcState {
            config: self.cfg.clone(),
            seed: self.seed,
            step: self.step,
            gas: ps(&self.gas),
            impurities: self.imp.iter().map(ps).collect(),
            wall_speeds: self.wall_speeds(),
            gmax: self.gmax.clone(),
            gmax0: self.gmax0.clone(),
            ema: [
                self.ema_n.clone(),
                self.ema_diss.clone(),
                self.ema_e.clone(),
            ],
            monitor: self.monitor.clone(),
            sampler: self.sampler.clone(),
            sampling: self.sampling,
            frozen: self.frozen,
            shear: self.shear.clone(),
            history: self.history.clone(),
            totals: self.totals,
        }
    }

    /// Restore from a checkpointed state (continues bit-identically).
    pub fn from_state(st: DsmcState) -> Result<Self> {
        let mut e = Engine::<D>::new(&st.config, st.seed)?;
        let load =
            |p: &ParticleState, mass: f64, grid: &Grid, what: &str| -> Result<Particles<D>> {
                if p.v.len() != p.y.len() * D {
                    return Err(DsmcError::State(format!(
                        "{what}: {} positions but {} velocity components",
                        p.y.len(),
                        p.v.len()
                    )));
                }
                let v: Vec<[f64; D]> =
                    p.v.chunks(D)
                        .map(|c| std::array::from_fn(|k| c[k]))
                        .collect();
                let n = p.y.len();
                let off_ok = p.off.len() == grid.cells + 1
                    && p.off[0] == 0
                    && p.off[grid.cells] == n
                    && p.off.windows(2).all(|w| w[0] <= w[1]);
                if !off_ok {
                    return Err(DsmcError::State(format!("{what}: bad cell offsets")));
                }
                if p.y.iter().chain(p.v.iter()).any(|x| !x.is_finite()) {
                    return Err(DsmcError::State(format!(
                        "{what}: non-finite position or velocity"
                    )));
                }
                Ok(Particles::from_sorted(&p.y, &v, &p.off, mass, grid))
            };
        if st.gas.y.len() != e.gas.len() || st.impurities.len() != e.imp.len() {
            return Err(DsmcError::State(
                "particle counts differ from the config".into(),
            ));
        }
        e.gas = load(&st.gas, 1.0, &e.grid, "gas")?;
        for (k, p) in st.impurities.iter().enumerate() {
            e.imp[k] = load(p, e.masses[k], &e.grid, "impurity")?;
        }
        let check = DsmcError::check_state_len;
        check(st.gmax.len(), e.gmax.len(), "gmax")?;
        check(st.gmax0.len(), e.gmax0.len(), "gmax0")?;
        for a in &st.ema {
            check(a.len(), e.ema_n.len(), "ema")?;
        }
        check(st.monitor.gas.len(), e.monitor.gas.len(), "monitor")?;
        check(st.monitor.imp.len(), e.monitor.imp.len(), "monitor.imp")?;
        check(st.sampler.gas.len(), e.sampler.gas.len(), "sampler")?;
        check(st.sampler.imp.len(), e.sampler.imp.len(), "sampler.imp")?;
        e.step = st.step;
        e.walls[0].velocity = st.wall_speeds[0];
        e.walls[1].velocity = st.wall_speeds[1];
        e.gmax = st.gmax;
        e.gmax0 = st.gmax0;
        let [a, b, c] = st.ema;
        e.ema_n = a;
        e.ema_diss = b;
        e.ema_e = c;
        e.monitor = st.monitor;
        e.sampler = st.sampler;
        e.sampling = st.sampling;
        e.frozen = st.frozen;
        if st.shear.is_some() || st.frozen {
            e.shear = st.shear;
        }
        e.history = st.history;
        e.totals = st.totals;
        Ok(e)
    }
}

struct StepCtx {
    seed: u64,
    step: u64,
    d: usize,
    params: CellParams,
    case_i: bool,
    xi: XiSource,
    zeta_star: f64,
    eps: f64,
    sample_now: bool,
    sampling: bool,
}

fn thermal_energy<const D: usize, S: Velocities<D> + ?Sized>(v: &S) -> f64 {
    if v.count() == 0 {
        return 0.0;
    }
    let mut s = [0.0; D];
    let mut s2 = 0.0;
    for i in 0..v.count() {
        let vi = v.at(i);
        for k in 0..D {
            s[k] += vi[k];
            s2 += vi[k] * vi[k];
        }
    }
    let n = v.count() as f64;
    0.5 * (s2 - s.iter().map(|x| x * x).sum::<f64>() / n)
}

#[allow(clippy::too_many_arguments)]
fn process_block<const D: usize>(
    ctx: &StepCtx,
    species: &[SpeciesKernel],
    block_start: &[usize],
    w: &mut BlockSlices<'_, D>,
) -> BlockTotals {
    let ns = species.len();
    let gs = gas_stride(D);
    let is = imp_stride(D);
    let rs = rate_stride(ns);
    let (c0, c1) = (block_start[w.b], block_start[w.b + 1]);
    let mut tot = BlockTotals::default();
    let mut out0 = vec![CellOut::default(); ns];
    let mut inj0 = vec![0.0; ns];
    let mut gtmp = vec![0.0; gs];
    let mut itmp = vec![0.0; is];
    for c in c0..c1 {
        let lc = c - c0;
        let mut gas = w.gas.cell_mut(c);
        let mut imps: Vec<Columns<'_, D>> = w.imp.iter_mut().map(|o| o.cell_mut(c)).collect();
        let mut rng = stream(ctx.seed, ctx.step, c as u64, PURPOSE_CELL);
        let mut out = CellOut::default();
        out0.iter_mut().for_each(|o| *o = CellOut::default());
        inj0.iter_mut().for_each(|x| *x = 0.0);
        // Moments are sampled at both ends of the free flight (here: where the
        // flight ended; after the collisions: where the next one starts), the
        // trapezoidal rule for the time average over the flight. Sampling only
        // at one end biases the fluxes by O(dt), e.g. q_y by (5/4) p dt dT/dy
        // (docs/derivations/dsmc_collisions.md, section 6).
        if ctx.sample_now {
            let o = lc * ns * is..(lc + 1) * ns * is;
            add_samples(
                &gas,
                &imps,
                &mut w.mon_gas[lc * gs..(lc + 1) * gs],
                &mut w.mon_imp[o.clone()],
                ctx.sampling
                    .then_some((&mut w.smp_gas[lc * gs..(lc + 1) * gs], &mut w.smp_imp[o])),
                &mut gtmp,
                &mut itmp,
            );
        }
        if ctx.case_i {
            let en = w.ema_n[lc];
            let xi2 = if en > 0.0 {
                match ctx.xi {
                    XiSource::Measured => {
                        2.0 * w.ema_diss[lc] / (ctx.d as f64 * en * ctx.params.dt)
                    }
                    XiSource::Theory => {
                        let n = en * ctx.params.w_over_dy;
                        let t = 2.0 * w.ema_e[lc] / (ctx.d as f64 * en);
                        t * ctx.zeta_star * units::nu(ctx.d, n, t)
                    }
                }
            } else {
                0.0
            };
            let x = xi2.max(0.0) * ctx.params.dt;
            out.injected = kick_gas_set(&mut gas, x, &mut rng);
            for (k, v) in imps.iter_mut().enumerate() {
                inj0[k] = kick_test_set(v, x, species[k].mass, &mut rng);
            }
        }
        collide_cell(
            &ctx.params,
            species,
            &mut gas,
            &mut imps,
            &mut w.gmax[lc],
            &mut w.gmax0[lc * ns..(lc + 1) * ns],
            &mut out,
            &mut out0,
            &mut rng,
        );
        if ctx.case_i {
            let e = ctx.eps;
            w.ema_n[lc] += e * (gas.count() as f64 - w.ema_n[lc]);
            w.ema_diss[lc] += e * (out.dissipated - w.ema_diss[lc]);
            if ctx.xi == XiSource::Theory {
                w.ema_e[lc] += e * (thermal_energy(&gas) - w.ema_e[lc]);
            }
        }
        let add_rates = |r: &mut [f64]| {
            r[0] += out.collisions as f64;
            r[1] += out.dissipated;
            r[2] += out.injected;
            for k in 0..ns {
                r[3 + 3 * k] += out0[k].collisions as f64;
                r[4 + 3 * k] += out0[k].dissipated;
                r[5 + 3 * k] += inj0[k];
            }
        };
        add_rates(&mut w.mon_rates[lc * rs..(lc + 1) * rs]);
        if ctx.sampling {
            add_rates(&mut w.smp_rates[lc * rs..(lc + 1) * rs]);
        }
        if ctx.sample_now {
            let o = lc * ns * is..(lc + 1) * ns * is;
            add_samples(
                &gas,
                &imps,
                &mut w.mon_gas[lc * gs..(lc + 1) * gs],
                &mut w.mon_imp[o.clone()],
                ctx.sampling
                    .then_some((&mut w.smp_gas[lc * gs..(lc + 1) * gs], &mut w.smp_imp[o])),
                &mut gtmp,
                &mut itmp,
            );
        }
        tot.gas.collisions += out.collisions;
        tot.gas.candidates += out.candidates;
        tot.gas.violations += out.violations;
        for o in &out0 {
            tot.imp.collisions += o.collisions;
            tot.imp.violations += o.violations;
        }
    }
    tot
}

/// Add the moments of a cell's gas and impurities to the monitor sums and,
/// when sampling, to the block sums.
fn add_samples<const D: usize>(
    gas: &Columns<'_, D>,
    imps: &[Columns<'_, D>],
    mon_gas: &mut [f64],
    mon_imp: &mut [f64],
    smp: Option<(&mut [f64], &mut [f64])>,
    gtmp: &mut [f64],
    itmp: &mut [f64],
) {
    let is = imp_stride(D);
    gtmp.fill(0.0);
    sums::add_gas_moments_columns(gas, gtmp);
    for (a, b) in mon_gas.iter_mut().zip(gtmp.iter()) {
        *a += b;
    }
    let (mut sg, mut si) = match smp {
        Some((g, i)) => (Some(g), Some(i)),
        None => (None, None),
    };
    if let Some(sg) = sg.as_mut() {
        for (a, b) in sg.iter_mut().zip(gtmp.iter()) {
            *a += b;
        }
    }
    for (k, v) in imps.iter().enumerate() {
        itmp.fill(0.0);
        add_imp_moments(v, itmp);
        for (a, b) in mon_imp[k * is..(k + 1) * is].iter_mut().zip(itmp.iter()) {
            *a += b;
        }
        if let Some(si) = si.as_mut() {
            for (a, b) in si[k * is..(k + 1) * is].iter_mut().zip(itmp.iter()) {
                *a += b;
            }
        }
    }
}

/// Case II initial guess of `U+ = -U-`: Navier-Stokes simple shear with local
/// balance, `eta0 a^2 = (d/2) p zeta` gives `a* = a/nu = sqrt(d zeta*/2)`;
/// `U+ - U- = 1.2 a* nu h` (the factor allows for wall slip), with `nu` at the
/// mean density and the mean wall temperature `(T- + T+)/2`. The search of
/// [`crate::shear_control`] corrects it (it is within about 5% at alpha = 0.9).
fn initial_wall_speed(dv: &Derived, alpha: f64) -> f64 {
    let a_star = (dv.d as f64 * units::maxwellian_zeta_star(dv.d, alpha) / 2.0).sqrt();
    let t = 0.5 * (1.0 + dv.t_upper);
    0.5 * 1.2 * a_star * units::nu(dv.d, dv.density, t) * dv.h
}

/// The Case II controller of a config (`None` for other drives and for
/// `alpha = 1`, where the state is Fourier flow with walls at rest).
fn shear_controller(cfg: &DsmcConfig, dv: &Derived, u0: f64) -> Option<ShearController> {
    if cfg.drive.kind != DriveKind::CaseIi || cfg.system.alpha >= 1.0 {
        return None;
    }
    let mft = dv.mean_free_time;
    let tau = thermal_diffusion_time(dv) * mft;
    let settings = ControlSettings {
        gain: cfg.drive.feedback_gain,
        relax_time: tau,
        hold_time: cfg.drive.hold_time.map_or(
            (4.0 * tau).max(12.0 * cfg.numerics.monitor_interval.unwrap_or(5.0) * mft),
            |t| t * mft,
        ),
        tol: cfg.drive.balance_tol,
    };
    Some(ShearController::new(settings, u0, 0.0))
}

/// The slowest thermal diffusion time `h^2/(pi^2 kappa)`, `kappa = lambda0/(n d/2)`,
/// at `T-` and the mean density, in mean free times.
fn thermal_diffusion_time(dv: &Derived) -> f64 {
    let kappa = units::lambda0(dv.d, 1.0) / (dv.density * dv.d as f64 / 2.0);
    dv.h * dv.h / (std::f64::consts::PI.powi(2) * kappa) / dv.mean_free_time
}

/// Three thermal diffusion times `h^2/(pi^2 kappa)`, `kappa = lambda0/(n d/2)`,
/// at `T-` and the mean density, in mean free times (and at least 50).
fn default_transient(dv: &Derived) -> f64 {
    (3.0 * thermal_diffusion_time(dv)).max(50.0)
}
