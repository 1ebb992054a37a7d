//! The event-driven engine: particles with their own times (delayed
//! updates), cell lists with cell-crossing events, one predicted event per
//! particle in an indexed binary heap, stale pair predictions detected by
//! per-particle event counters.
//!
//! ## Events
//! * **Pair collision** of `i` and `j` at the earliest positive root of
//!   `|r + g t| = sigma_ij` for an approaching pair (`r.g < 0`):
//!   `t = c / (-b + sqrt(b^2 - g^2 c))`, `b = r.g`, `c = r^2 - sigma_ij^2`
//!   (the cancellation-free form of `(-b - sqrt(b^2 - g^2 c))/g^2`). The
//!   velocities change by [`granseg_core::collision::collide_pair`].
//! * **Cell crossing**: the particle leaves its cell through a face; only
//!   the newly adjacent layer of `3^{D-1}` cells is scanned.
//! * **Wall** (`y = -h/2` or `+h/2`, the outer faces of the first and last
//!   cell rows): thermal re-emission or specular reflection.
//! * **Global events** outside the heap: thermostat kicks (all particles are
//!   brought to the kick time, kicked, and all predictions are rebuilt),
//!   snapshots for sampling, and the transient monitor (steady-state test and
//!   the Case II wall-speed controller shared with DSMC,
//!   [`granseg_analysis::shear_control`], see [`System::steady_state`]).
//!
//! ## Correctness of one-event-per-particle scheduling
//! Each particle stores only its earliest pair event (with the partner's event
//! counter at prediction time) and its earliest boundary event. After any
//! velocity change of `i` its whole neighbourhood is rescanned, so the next
//! collision of any pair is stored by whichever member changed velocity last,
//! or one of them has an even earlier event. A stale pair event (partner's
//! counter changed) is popped no earlier than any valid event it hides, and
//! then `i` is rescanned. [`System::validate`] checks exactly this property.
//!
//! ## Inelastic collapse (TC model)
//! Luding and McNamara, Granular Matter 1, 113 (1998): a collision is elastic
//! if either partner collided less than `t_c` before. The fraction of such
//! collisions is counted ([`Counters::tc_elastic`]). A runaway of the event
//! rate beyond `numerics.max_rate_factor` times the Enskog estimate stops the
//! run with [`MdError::Runaway`].

use crate::enskog;
use crate::error::{MdError, Result};
use crate::heap::EventHeap;
use crate::sample::SlabSampler;
use crate::setup::{DriveKind, Setup, WallKind, Xi2Rule};
pub use granseg_analysis::monitor::{MonitorRecord, SteadyState};
use granseg_analysis::profile::BlockProfile;
use granseg_analysis::profile::{ProfileSeries, field};
use granseg_analysis::shear_control::{self, ControlSettings, ShearController};
use granseg_core::Dimension;
use granseg_core::collision::{collide_pair, dot};
use granseg_core::rng::{Rng, stream};
use rand::RngExt as _;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

const NONE: u32 = u32::MAX;
const BND_NONE: u8 = 255;
const TAG_INIT: u64 = 1;
const TAG_WALL: u64 = 2;
const TAG_KICK: u64 = 3;
/// Particles are renumbered in cell order every `SORT_EVERY * N` events (memory locality).
const SORT_EVERY: u64 = 20;

/// State of one particle: position at its own time `t`, velocity, event
/// counter (incremented at every velocity change) and cell index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle<const D: usize> {
    /// Position at time `t`.
    pub r: [f64; D],
    /// Velocity.
    pub v: [f64; D],
    /// The particle's own time (delayed update).
    pub t: f64,
    /// Number of velocity changes so far (invalidates predictions).
    pub count: u32,
    /// Cell index.
    pub cell: u32,
}

/// Predicted events of one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pred {
    pair_t: f64,
    bnd_t: f64,
    partner: u32,
    partner_count: u32,
}

impl Pred {
    const EMPTY: Pred = Pred {
        pair_t: f64::INFINITY,
        bnd_t: f64::INFINITY,
        partner: NONE,
        partner_count: 0,
    };
    #[inline]
    fn key(&self) -> f64 {
        self.pair_t.min(self.bnd_t)
    }
}

/// Event counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    /// All pair collisions.
    pub collisions: u64,
    /// Gas-gas collisions.
    pub gas_gas: u64,
    /// Collisions made elastic by the TC model.
    pub tc_elastic: u64,
    /// Cell crossings.
    pub crossings: u64,
    /// Wall collisions.
    pub wall: u64,
    /// Stale pair events popped and discarded.
    pub stale: u64,
    /// Thermostat kicks (of all particles at once).
    pub kicks: u64,
}

impl Counters {
    /// All events taken from the queue (collisions, crossings, walls, stale).
    pub fn events(&self) -> u64 {
        self.collisions + self.crossings + self.wall + self.stale
    }
}

/// Homogeneous accumulators since the last [`System::reset_observables`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Accum {
    /// Start time.
    pub since: f64,
    /// Collisions of all pairs.
    pub collisions: u64,
    /// Gas-gas collisions.
    pub gas_gas: u64,
    /// TC-elastic collisions.
    pub tc_elastic: u64,
    /// `sum dp_i . r_ij` over collisions (collisional virial).
    pub virial: f64,
    /// Energy lost in gas-gas collisions.
    pub loss_gas_gas: f64,
    /// Energy lost in all collisions.
    pub loss_total: f64,
    /// Energy injected by the thermostat.
    pub injected: f64,
}

/// Homogeneous observables of the whole box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Homogeneous {
    /// Time.
    pub time: f64,
    /// Gas number density `n = N/V`.
    pub n: f64,
    /// Gas temperature `T = sum m V^2/(d N)` (peculiar velocities).
    pub temperature: f64,
    /// Temperature of each impurity species.
    pub impurity_temperature: Vec<f64>,
    /// Fourth cumulant of the gas, `a2 = d/(d+2) <V^4>/<V^2>^2 - 1`.
    pub a2: f64,
    /// Total kinetic energy.
    pub kinetic_energy: f64,
    /// Total momentum.
    pub momentum: Vec<f64>,
    /// Pressure `p = n_tot T_kin + virial/(d V tau)` from the accumulators
    /// (kinetic part at the current time).
    pub pressure: f64,
    /// Collisional virial part `sum dp.r / (d V tau)`.
    pub virial_pressure: f64,
    /// Collisions per particle per unit time, `2 N_coll/(N_tot tau)`.
    pub collision_frequency: f64,
    /// Fraction of collisions made elastic by the TC model.
    pub tc_fraction: f64,
}

/// Per-slab state of the white-noise thermostat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Kicks {
    dt: f64,
    next: f64,
    index: u64,
    rule: Xi2Rule,
    fixed: f64,
    remove_drift: bool,
    weight: f64,
    xi2: Vec<f64>,
    q_avg: Vec<f64>,
    n_avg: Vec<f64>,
    loss: Vec<f64>,
}

/// State of the transient monitor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Monitor {
    /// Monitoring (until sampling starts).
    active: bool,
    /// Intervals closed so far.
    index: u64,
    /// Case II wall speeds found by the controller (not given).
    feedback: bool,
    /// Case II wall speed frozen (sampling started).
    frozen: bool,
    /// The records.
    history: Vec<MonitorRecord>,
    /// Case II wall-speed controller (`Some` iff `feedback`).
    #[serde(default)]
    shear: Option<ShearController>,
}

/// Geometry of the box and the cell grid.
#[derive(Debug, Clone, Copy)]
struct Grid<const D: usize> {
    len: [f64; D],
    lo: [f64; D],
    nc: [usize; D],
    w: [f64; D],
    stride: [usize; D],
    periodic: [bool; D],
}

impl<const D: usize> Grid<D> {
    #[inline]
    fn coords(&self, c: usize) -> [usize; D] {
        let mut x = [0; D];
        for a in 0..D {
            x[a] = (c / self.stride[a]) % self.nc[a];
        }
        x
    }
    #[inline]
    fn cell_of(&self, r: &[f64; D]) -> usize {
        let mut c = 0;
        for a in 0..D {
            let k = ((r[a] - self.lo[a]) / self.w[a]).floor() as i64;
            c += (k.clamp(0, self.nc[a] as i64 - 1) as usize) * self.stride[a];
        }
        c
    }
    fn ncells(&self) -> usize {
        self.nc.iter().product()
    }
}

/// Event-driven MD of inelastic hard spheres (`D = 3`) or disks (`D = 2`).
#[derive(Debug, Clone)]
pub struct System<const D: usize> {
    setup: Setup,
    p: Vec<Particle<D>>,
    pred: Vec<Pred>,
    species: Vec<u8>,
    last: Vec<f64>,
    head: Vec<u32>,
    next: Vec<u32>,
    prev: Vec<u32>,
    heap: EventHeap,
    grid: Grid<D>,
    offsets: Vec<[i32; D]>,
    half_offsets: Vec<[i32; D]>,
    mass: Vec<f64>,
    sigma2: Vec<f64>,
    alpha: Vec<f64>,
    interacts: Vec<bool>,
    nspec: usize,
    now: f64,
    tau0: f64,
    tc: f64,
    volume: f64,
    walls: Option<crate::setup::Walls>,
    kicks: Option<Kicks>,
    monitor: Option<Monitor>,
    sampler: Option<SlabSampler>,
    series: Option<ProfileSeries>,
    snap_dt: f64,
    next_snap: f64,
    counters: Counters,
    acc: Accum,
    wall_events: u64,
    check_every: u64,
    check_events: u64,
    check_time: f64,
    check_coll: u64,
    next_sort: u64,
}

/// Integer offsets `{-1, 0, 1}^D`.
fn all_offsets<const D: usize>() -> Vec<[i32; D]> {
    let mut out = Vec::new();
    let total = 3usize.pow(D as u32);
    for k in 0..total {
        let mut o = [0i32; D];
        let mut x = k;
        for oa in o.iter_mut() {
            *oa = (x % 3) as i32 - 1;
            x /= 3;
        }
        out.push(o);
    }
    out
}

/// The "forward" half of the neighbour offsets: the `(3^D - 1)/2` nonzero
/// offsets whose last nonzero component is `+1`. Every pair of distinct
/// neighbouring cells is related by exactly one of them (the cells are
/// distinct because every periodic side holds at least 3 cells).
fn forward_offsets<const D: usize>() -> Vec<[i32; D]> {
    all_offsets::<D>()
        .into_iter()
        .filter(|o| o.iter().rev().find(|&&x| x != 0) == Some(&1))
        .collect()
}

/// Earliest collision time of two spheres with separation `dr`, relative
/// velocity `g` and contact distance squared `s2` (infinite if none).
#[inline(always)]
fn pair_time<const D: usize>(dr: &[f64; D], g: &[f64; D], s2: f64) -> f64 {
    let b = dot(dr, g);
    if b >= 0.0 {
        return f64::INFINITY;
    }
    let g2 = dot(g, g);
    let c = dot(dr, dr) - s2;
    let disc = b * b - g2 * c;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    if c <= 0.0 {
        return 0.0;
    }
    c / (-b + disc.sqrt())
}

impl<const D: usize> System<D> {
    /// Build a system from a validated setup: lattice start with random
    /// jitter (never overlapping), Maxwellian velocities at
    /// `system.temperature` (between two thermal walls: at the temperature
    /// and flow velocity interpolated linearly in `y` between the walls',
    /// the DSMC start; Case II wall speeds included). Errors if `D` does not match `system.d`, if the
    /// box is too small for the cell lists (each periodic side must hold 3
    /// cells of the largest contact distance) or the packing fraction cannot
    /// be reached by the lattice.
    pub fn new(setup: &Setup) -> Result<Self> {
        setup.validate()?;
        let s = &setup.system;
        if s.d as usize != D {
            return Err(MdError::out_of_range(
                "system.d",
                s.d,
                &format!("{D} for this engine"),
            ));
        }
        // species tables
        let mut mass = vec![1.0];
        let mut diam = vec![1.0];
        for imp in &setup.impurity {
            mass.push(imp.mu);
            diam.push(imp.omega);
        }
        let nspec = mass.len();
        let mut sigma2 = vec![0.0; nspec * nspec];
        let mut alpha = vec![1.0; nspec * nspec];
        let mut interacts = vec![true; nspec * nspec];
        for a in 0..nspec {
            for b in 0..nspec {
                let sg = 0.5 * (diam[a] + diam[b]);
                sigma2[a * nspec + b] = sg * sg;
                alpha[a * nspec + b] = if a == 0 && b == 0 {
                    s.alpha
                } else if a == 0 {
                    setup.impurity[b - 1].alpha0
                } else if b == 0 {
                    setup.impurity[a - 1].alpha0
                } else {
                    match s.alpha_impurity_impurity {
                        Some(x) => x,
                        None => {
                            interacts[a * nspec + b] = false;
                            1.0
                        }
                    }
                };
            }
        }
        let mut sigma_max: f64 = 0.0;
        for k in 0..nspec * nspec {
            if interacts[k] {
                sigma_max = sigma_max.max(sigma2[k].sqrt());
            }
        }
        // species of every particle (gas first), box
        let mut species: Vec<u8> = vec![0; s.n];
        for (k, imp) in setup.impurity.iter().enumerate() {
            species.extend(std::iter::repeat_n((k + 1) as u8, imp.number));
        }
        let ntot = species.len();
        let solid: f64 = species
            .iter()
            .map(|&k| enskog::particle_volume(D, diam[k as usize]))
            .sum();
        let volume = solid / s.phi;
        let mut len = [0.0; D];
        match s.h {
            Some(h) => {
                let lat = (volume / h).powf(1.0 / (D as f64 - 1.0));
                for (a, l) in len.iter_mut().enumerate() {
                    *l = if a == 1 { h } else { lat };
                }
            }
            None => len = [volume.powf(1.0 / D as f64); D],
        }
        let periodic_y = setup.walls.is_none();
        let mut periodic = [true; D];
        periodic[1] = periodic_y;
        // cells: about one particle per cell, at least sigma_max
        let target = match setup.numerics.cell_size {
            Some(c) => c * sigma_max,
            None => (0.6 * (volume / ntot as f64).powf(1.0 / D as f64)).max(sigma_max),
        };
        let mut nc = [1usize; D];
        let mut w = [0.0; D];
        for a in 0..D {
            nc[a] = ((len[a] / target).floor() as usize).max(1);
            if periodic[a] && nc[a] < 3 {
                nc[a] = (len[a] / sigma_max).floor() as usize;
                if nc[a] < 3 {
                    return Err(MdError::out_of_range(
                        "system.n",
                        s.n,
                        &format!(
                            "large enough that every periodic side ({:.3}) holds 3 contact distances ({:.3})",
                            len[a], sigma_max
                        ),
                    ));
                }
            }
            w[a] = len[a] / nc[a] as f64;
        }
        let mut stride = [1usize; D];
        for a in 1..D {
            stride[a] = stride[a - 1] * nc[a - 1];
        }
        let lo = len.map(|l| -0.5 * l);
        let grid = Grid {
            len,
            lo,
            nc,
            w,
            stride,
            periodic,
        };
        // lattice
        let positions = lattice::<D>(&len, &lo, ntot, sigma_max, s.phi, s.seed)?;
        let mut rng = stream(s.seed, TAG_INIT, 1, 0);
        // random species assignment: shuffle the species list
        for k in (1..ntot).rev() {
            let j = rng.random_range(0..=k);
            species.swap(k, j);
        }
        // Case II: the wall speeds (given, or the start of the feedback)
        let mut walls = setup.walls;
        let mut feedback = false;
        if setup.drive.kind == DriveKind::CaseIi
            && let Some(w) = walls.as_mut()
        {
            let u = match setup.drive.wall_speed {
                Some(u) => u,
                None if s.alpha < 1.0 => {
                    feedback = true;
                    setup.drive.initial_wall_speed.unwrap_or_else(|| {
                        initial_wall_speed(D, s.n as f64 / volume, len[1], s.alpha, w)
                    })
                }
                None => 0.0,
            };
            w.lower.velocity = -u;
            w.upper.velocity = u;
        }
        // initial profile between thermal walls: temperature and flow velocity
        // linear in y between the walls' values (the DSMC start); otherwise
        // uniform at system.temperature
        let profile = |y: f64| -> (f64, f64) {
            match walls {
                Some(w)
                    if w.lower.kind == WallKind::Thermal && w.upper.kind == WallKind::Thermal =>
                {
                    let x = ((y - lo[1]) / len[1]).clamp(0.0, 1.0);
                    (
                        w.lower.temperature + x * (w.upper.temperature - w.lower.temperature),
                        w.lower.velocity + x * (w.upper.velocity - w.lower.velocity),
                    )
                }
                _ => (s.temperature, 0.0),
            }
        };
        let mut p = Vec::with_capacity(ntot);
        for (i, r) in positions.into_iter().enumerate() {
            let m = mass[species[i] as usize];
            let (t_init, u_init) = profile(r[1]);
            let sd = (t_init / m).sqrt();
            let mut v = [0.0; D];
            for va in v.iter_mut() {
                let z: f64 = StandardNormal.sample(&mut rng);
                *va = sd * z;
            }
            v[0] += u_init;
            p.push(Particle {
                r,
                v,
                t: 0.0,
                count: 0,
                cell: grid.cell_of(&r) as u32,
            });
        }
        if periodic_y {
            // zero total momentum
            let mt: f64 = species.iter().map(|&k| mass[k as usize]).sum();
            let mut pc = [0.0; D];
            for (q, &k) in p.iter().zip(&species) {
                for a in 0..D {
                    pc[a] += mass[k as usize] * q.v[a];
                }
            }
            for q in p.iter_mut() {
                for a in 0..D {
                    q.v[a] -= pc[a] / mt;
                }
            }
        }
        let ngas = s.n as f64;
        let tau0 = 1.0
            / enskog::enskog_collision_frequency(D, ngas / volume, s.temperature, s.phi)
                .max(1e-300);
        let kicks = if setup.drive.kind == DriveKind::WhiteNoise {
            let nsl = setup.sampling.slabs;
            let dt = setup.drive.kick_interval * tau0;
            Some(Kicks {
                dt,
                next: dt,
                index: 0,
                rule: setup.drive.rule,
                fixed: setup.drive.xi2,
                remove_drift: setup.drive.remove_drift.unwrap_or(periodic_y),
                weight: (dt / (setup.drive.balance_time * tau0)).min(1.0),
                xi2: vec![
                    if setup.drive.rule == Xi2Rule::Fixed {
                        setup.drive.xi2
                    } else {
                        0.0
                    };
                    nsl
                ],
                q_avg: vec![0.0; nsl],
                n_avg: vec![0.0; nsl],
                loss: vec![0.0; nsl],
            })
        } else {
            None
        };
        // Case II: the wall-speed controller shared with DSMC, in reduced time
        let shear = feedback.then(|| {
            let u0 = walls.map_or(0.0, |w| w.upper.velocity);
            let tau = shear_control::thermal_diffusion_time(dim(D), ngas / volume, len[1]);
            let dr = &setup.drive;
            let settings = ControlSettings::standard(
                dr.feedback_gain,
                tau,
                setup.sampling.monitor_interval * tau0,
                dr.hold_time.map(|t| t * tau0),
                dr.balance_tol,
            );
            ShearController::new(settings, u0, 0.0)
        });
        let monitor =
            (setup.walls.is_some() || setup.drive.kind != DriveKind::None).then(|| Monitor {
                active: true,
                index: 0,
                feedback,
                frozen: false,
                history: Vec::new(),
                shear,
            });
        let n = p.len();
        let mut sys = System {
            setup: setup.clone(),
            pred: vec![Pred::EMPTY; n],
            last: vec![-1e300; n],
            head: vec![NONE; grid.ncells()],
            next: vec![NONE; n],
            prev: vec![NONE; n],
            heap: EventHeap::default(),
            grid,
            offsets: all_offsets::<D>(),
            half_offsets: forward_offsets::<D>(),
            mass,
            sigma2,
            alpha,
            interacts,
            nspec,
            now: 0.0,
            tau0,
            tc: setup.numerics.t_c * tau0,
            volume,
            walls,
            kicks,
            monitor,
            sampler: None,
            series: None,
            snap_dt: setup.sampling.interval * tau0,
            next_snap: f64::INFINITY,
            counters: Counters::default(),
            acc: Accum::default(),
            wall_events: 0,
            check_every: (20 * n as u64).max(100_000),
            check_events: 0,
            check_time: 0.0,
            check_coll: 0,
            next_sort: SORT_EVERY * n as u64,
            p,
            species,
        };
        sys.rebuild_cells();
        sys.rebuild_events();
        sys.sort_by_cell();
        sys.next_sort = SORT_EVERY * n as u64;
        if sys.monitor.is_some() {
            sys.sampler = Some(sys.new_sampler());
            sys.next_snap = 0.0;
        }
        Ok(sys)
    }

    /// The setup the system was built from.
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    /// Current simulated time.
    pub fn time(&self) -> f64 {
        self.now
    }

    /// Initial Enskog mean free time `1/nu_E` (the time unit of the
    /// `kick_interval`, `t_c` and sampling-interval settings).
    pub fn mean_free_time(&self) -> f64 {
        self.tau0
    }

    /// Box lengths.
    pub fn box_lengths(&self) -> [f64; D] {
        self.grid.len
    }

    /// Cells per dimension.
    pub fn cells(&self) -> [usize; D] {
        self.grid.nc
    }

    /// Box volume.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Number of particles (gas and impurities).
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// True if there are no particles.
    pub fn is_empty(&self) -> bool {
        self.p.is_empty()
    }

    /// Event counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Homogeneous accumulators.
    pub fn accumulators(&self) -> &Accum {
        &self.acc
    }

    /// Species index of every particle (0 = gas, k >= 1 = impurity `k-1`).
    pub fn species(&self) -> &[u8] {
        &self.species
    }

    /// Mass of species `k`.
    pub fn mass(&self, k: usize) -> f64 {
        self.mass[k]
    }

    /// Current `xi^2` per slab of the thermostat (empty without thermostat).
    pub fn xi2(&self) -> Vec<f64> {
        self.kicks
            .as_ref()
            .map(|k| k.xi2.clone())
            .unwrap_or_default()
    }

    /// Position of particle `i` at the current time (delayed update resolved,
    /// not wrapped into the box).
    pub fn position(&self, i: usize) -> [f64; D] {
        let q = &self.p[i];
        let mut r = q.r;
        for a in 0..D {
            r[a] += q.v[a] * (self.now - q.t);
        }
        r
    }

    /// Velocity of particle `i`.
    pub fn velocity(&self, i: usize) -> [f64; D] {
        self.p[i].v
    }

    /// Overwrite all velocities (for tests and special starts); predictions
    /// are rebuilt.
    pub fn set_velocities(&mut self, f: impl Fn(usize, &[f64; D]) -> [f64; D]) {
        self.advance_all();
        for i in 0..self.p.len() {
            let v = f(i, &self.p[i].v);
            self.p[i].v = v;
            self.p[i].count = self.p[i].count.wrapping_add(1);
        }
        self.rebuild_events();
    }

    /// Change the wall speeds along x (Case II feedback); affects the
    /// re-emissions from now on. Errors without walls or for non-finite speeds.
    pub fn set_wall_velocities(&mut self, lower: f64, upper: f64) -> Result<()> {
        if !lower.is_finite() || !upper.is_finite() {
            return Err(MdError::out_of_range(
                "wall velocity",
                format!("({lower}, {upper})"),
                "finite",
            ));
        }
        let Some(w) = self.walls.as_mut() else {
            return Err(MdError::out_of_range(
                "walls",
                "absent",
                "present to set wall speeds",
            ));
        };
        w.lower.velocity = lower;
        w.upper.velocity = upper;
        Ok(())
    }

    /// Wall speeds `[U-, U+]` along x (0 without walls).
    pub fn wall_speeds(&self) -> [f64; 2] {
        self.walls
            .map_or([0.0, 0.0], |w| [w.lower.velocity, w.upper.velocity])
    }

    /// The records of the transient monitor (empty for a periodic box without drive).
    pub fn monitor_history(&self) -> &[MonitorRecord] {
        self.monitor.as_ref().map_or(&[], |m| &m.history)
    }

    /// Whether the Case II wall speeds are being searched (controller present
    /// and sampling not started; the search may already have converged, see
    /// [`Self::shear_control`]).
    pub fn wall_feedback_active(&self) -> bool {
        self.monitor
            .as_ref()
            .is_some_and(|m| m.feedback && !m.frozen)
    }

    /// Whether the Case II wall speeds were found by feedback.
    pub fn wall_speeds_from_feedback(&self) -> bool {
        self.monitor.as_ref().is_some_and(|m| m.feedback)
    }

    /// Steady-state test on the monitor history (the DSMC solver's test):
    /// the mean energy of the last three monitor intervals differs from that
    /// of the three before by less than `sampling.steady_tol` (relative), the
    /// minimum transient `sampling.transient` has passed and, with the Case II
    /// controller, the wall-speed search is finished and the slab has relaxed
    /// at the final speed ([`ShearController::ready_time`]). `wall_speed_change`
    /// reports the relative change of the mean wall speed between the last two
    /// triples of intervals. `timed_out` (and `steady`) once
    /// `sampling.transient_max` is reached. Without a monitor (periodic box
    /// without drive) only the two times count.
    pub fn steady_state(&self) -> SteadyState {
        let tmft = self.now / self.tau0;
        let sp = &self.setup.sampling;
        let h = self.monitor_history();
        let (mut de, mut du) = (f64::INFINITY, 0.0);
        if self.monitor.is_none() {
            de = 0.0;
        }
        if h.len() >= 6 {
            let m = h.len();
            let mean = |r: &[MonitorRecord], f: fn(&MonitorRecord) -> f64| {
                r.iter().map(f).sum::<f64>() / r.len() as f64
            };
            let a = mean(&h[m - 3..], |r| r.energy);
            let b = mean(&h[m - 6..m - 3], |r| r.energy);
            de = ((a - b) / a).abs();
            if self.wall_speeds_from_feedback() {
                let a = mean(&h[m - 3..], |r| r.wall_speed);
                let b = mean(&h[m - 6..m - 3], |r| r.wall_speed);
                du = ((a - b) / a).abs();
            }
        }
        let settled = self
            .shear_control()
            .is_none_or(|c| c.is_frozen() && self.now >= c.ready_time);
        let timed_out = tmft >= sp.transient_max;
        SteadyState {
            steady: timed_out || (tmft >= sp.transient && de < sp.steady_tol && settled),
            energy_change: de,
            wall_speed_change: du,
            time_mft: tmft,
            timed_out,
        }
    }

    /// The Case II wall-speed controller (its phases, holds and the bulk
    /// balance of every monitor interval; times in reduced units
    /// `sigma sqrt(m/T-)`); `None` when the wall speeds are given or zero.
    pub fn shear_control(&self) -> Option<&ShearController> {
        self.monitor.as_ref().and_then(|m| m.shear.as_ref())
    }

    /// Bytes of memory held per particle (all per-particle and per-cell arrays).
    pub fn bytes_per_particle(&self) -> f64 {
        let n = self.p.len().max(1) as f64;
        let b = self.p.capacity() * std::mem::size_of::<Particle<D>>()
            + self.pred.capacity() * std::mem::size_of::<Pred>()
            + self.species.capacity()
            + self.last.capacity() * 8
            + (self.head.capacity() + self.next.capacity() + self.prev.capacity()) * 4
            + self.heap.bytes();
        b as f64 / n
    }

    fn rebuild_cells(&mut self) {
        self.head.iter_mut().for_each(|h| *h = NONE);
        for i in 0..self.p.len() {
            let c = self.grid.cell_of(&self.p[i].r);
            self.p[i].cell = c as u32;
            self.insert(i, c);
        }
    }

    #[inline]
    fn insert(&mut self, i: usize, c: usize) {
        let h = self.head[c];
        self.next[i] = h;
        self.prev[i] = NONE;
        if h != NONE {
            self.prev[h as usize] = i as u32;
        }
        self.head[c] = i as u32;
    }

    #[inline]
    fn remove(&mut self, i: usize, c: usize) {
        let (pv, nx) = (self.prev[i], self.next[i]);
        if pv != NONE {
            self.next[pv as usize] = nx;
        } else {
            self.head[c] = nx;
        }
        if nx != NONE {
            self.prev[nx as usize] = pv;
        }
    }

    /// Bring every particle to the current time.
    fn advance_all(&mut self) {
        let now = self.now;
        for q in self.p.iter_mut() {
            for a in 0..D {
                q.r[a] += q.v[a] * (now - q.t);
            }
            q.t = now;
        }
    }

    #[inline]
    fn advance(&mut self, i: usize) {
        let now = self.now;
        let q = &mut self.p[i];
        let dt = now - q.t;
        for a in 0..D {
            q.r[a] += q.v[a] * dt;
        }
        q.t = now;
    }

    /// Recompute all predictions and the heap. Every pair is computed once
    /// (partners with a higher index), and the result offered to both members.
    fn rebuild_events(&mut self) {
        self.advance_all();
        for pr in self.pred.iter_mut() {
            pr.pair_t = f64::INFINITY;
            pr.partner = NONE;
        }
        // cell by cell, with the cell coordinates kept by an odometer (no
        // integer divisions per particle)
        let mut cc = [0usize; D];
        for c in 0..self.grid.ncells() {
            let mut i = self.head[c];
            while i != NONE {
                let iu = i as usize;
                self.scan_half(iu, cc);
                let (bt, _) = self.boundary_at(iu, cc);
                self.pred[iu].bnd_t = bt;
                i = self.next[iu];
            }
            for a in 0..D {
                cc[a] += 1;
                if cc[a] < self.grid.nc[a] {
                    break;
                }
                cc[a] = 0;
            }
        }
        self.heap.rebuild(self.pred.iter().map(|p| p.key()));
    }

    /// Scan neighbour cells of `i` (all, or only the layer `o[a] == dir`)
    /// for the earliest collision; `i` must be at the current time.
    #[inline]
    fn scan(&self, i: usize, layer: Option<(usize, i32)>) -> (f64, u32) {
        let pi = &self.p[i];
        let si = self.species[i] as usize * self.nspec;
        let cc = self.grid.coords(pi.cell as usize);
        let mut best = f64::INFINITY;
        let mut partner = NONE;
        'off: for o in &self.offsets {
            if let Some((a, dir)) = layer
                && o[a] != dir
            {
                continue;
            }
            let mut cell = 0usize;
            let mut shift = [0.0; D];
            for a in 0..D {
                let mut k = cc[a] as i64 + o[a] as i64;
                let n = self.grid.nc[a] as i64;
                if k < 0 {
                    if !self.grid.periodic[a] {
                        continue 'off;
                    }
                    k += n;
                    shift[a] = -self.grid.len[a];
                } else if k >= n {
                    if !self.grid.periodic[a] {
                        continue 'off;
                    }
                    k -= n;
                    shift[a] = self.grid.len[a];
                }
                cell += k as usize * self.grid.stride[a];
            }
            let mut j = self.head[cell];
            while j != NONE {
                let ju = j as usize;
                if ju != i {
                    let sj = self.species[ju] as usize;
                    if self.interacts[si + sj] {
                        let pj = &self.p[ju];
                        let dtj = self.now - pj.t;
                        let mut dr = [0.0; D];
                        let mut g = [0.0; D];
                        for a in 0..D {
                            dr[a] = pi.r[a] - (pj.r[a] + pj.v[a] * dtj + shift[a]);
                            g[a] = pi.v[a] - pj.v[a];
                        }
                        let t = pair_time(&dr, &g, self.sigma2[si + sj]);
                        if t < best {
                            best = t;
                            partner = j;
                        }
                    }
                }
                j = self.next[ju];
            }
        }
        (self.now + best, partner)
    }

    /// Rebuild helper: all particles at the current time; each pair is
    /// visited once (`j > i` in the own cell, all `j` in the forward half of
    /// the neighbour cells) and updates the predictions of both `i` and `j`.
    fn scan_half(&mut self, i: usize, cc: [usize; D]) {
        let pi = self.p[i];
        let si = self.species[i] as usize * self.nspec;
        for oi in 0..=self.half_offsets.len() {
            let own = oi == self.half_offsets.len();
            let o = if own {
                [0i32; D]
            } else {
                self.half_offsets[oi]
            };
            let mut cell = 0usize;
            let mut shift = [0.0; D];
            let mut skip = false;
            for a in 0..D {
                let mut k = cc[a] as i64 + o[a] as i64;
                let nc = self.grid.nc[a] as i64;
                if k < 0 {
                    if !self.grid.periodic[a] {
                        skip = true;
                        break;
                    }
                    k += nc;
                    shift[a] = -self.grid.len[a];
                } else if k >= nc {
                    if !self.grid.periodic[a] {
                        skip = true;
                        break;
                    }
                    k -= nc;
                    shift[a] = self.grid.len[a];
                }
                cell += k as usize * self.grid.stride[a];
            }
            if skip {
                continue;
            }
            let mut j = self.head[cell];
            while j != NONE {
                let ju = j as usize;
                j = self.next[ju];
                if own && ju <= i {
                    continue;
                }
                let sj = self.species[ju] as usize;
                if !self.interacts[si + sj] {
                    continue;
                }
                let pj = &self.p[ju];
                let mut dr = [0.0; D];
                let mut g = [0.0; D];
                for a in 0..D {
                    dr[a] = pi.r[a] - (pj.r[a] + shift[a]);
                    g[a] = pi.v[a] - pj.v[a];
                }
                let t = self.now + pair_time(&dr, &g, self.sigma2[si + sj]);
                if t < self.pred[i].pair_t {
                    self.pred[i].pair_t = t;
                    self.pred[i].partner = ju as u32;
                    self.pred[i].partner_count = pj.count;
                }
                if t < self.pred[ju].pair_t {
                    self.pred[ju].pair_t = t;
                    self.pred[ju].partner = i as u32;
                    self.pred[ju].partner_count = pi.count;
                }
            }
        }
    }

    /// Earliest boundary event (cell face or wall) of `i` at the current time.
    #[inline]
    fn boundary(&self, i: usize) -> (f64, u8) {
        self.boundary_at(i, self.grid.coords(self.p[i].cell as usize))
    }

    /// [`Self::boundary`] with the cell coordinates `cc` of `i` given.
    #[inline]
    fn boundary_at(&self, i: usize, cc: [usize; D]) -> (f64, u8) {
        let q = &self.p[i];
        let mut best = f64::INFINITY;
        let mut code = BND_NONE;
        for a in 0..D {
            let v = q.v[a];
            if v > 0.0 {
                let edge = self.grid.lo[a] + (cc[a] + 1) as f64 * self.grid.w[a];
                let t = ((edge - q.r[a]) / v).max(0.0);
                if t < best {
                    best = t;
                    code = (2 * a + 1) as u8;
                }
            } else if v < 0.0 {
                let edge = self.grid.lo[a] + cc[a] as f64 * self.grid.w[a];
                let t = ((edge - q.r[a]) / v).max(0.0);
                if t < best {
                    best = t;
                    code = (2 * a) as u8;
                }
            }
        }
        (self.now + best, code)
    }

    /// Full prediction for `i` (brought to the current time first).
    fn predict(&mut self, i: usize) {
        self.advance(i);
        let (pt, partner) = self.scan(i, None);
        let (bt, _) = self.boundary(i);
        self.pred[i] = Pred {
            pair_t: pt,
            bnd_t: bt,
            partner,
            partner_count: if partner == NONE {
                0
            } else {
                self.p[partner as usize].count
            },
        };
    }

    #[inline]
    fn repredict(&mut self, i: usize) {
        self.predict(i);
        self.heap.update(i as u32, self.pred[i].key());
    }

    fn new_sampler(&self) -> SlabSampler {
        let nsl = self.setup.sampling.slabs;
        let ly = self.grid.len[1];
        let width = ly / nsl as f64;
        let area: f64 = (0..D)
            .filter(|&a| a != 1)
            .map(|a| self.grid.len[a])
            .product();
        SlabSampler::new(
            D,
            nsl,
            self.grid.lo[1],
            width,
            width * area,
            self.grid.periodic[1],
            self.mass.clone(),
            self.now,
        )
    }

    /// Start slab sampling now (the block accumulators are cleared) and end
    /// the transient monitor. Case II: if the wall-speed search has not
    /// finished, the speed is frozen where it stands
    /// ([`ShearController::freeze`]: the held speed, or in the coarse phase
    /// the geometric mean of the last five values), as in the DSMC solver.
    pub fn start_sampling(&mut self) {
        let now = self.now;
        if let Some(m) = self.monitor.as_mut() {
            m.active = false;
            if let Some(c) = m.shear.as_mut()
                && !m.frozen
            {
                let u = c.freeze(now);
                if let Some(w) = self.walls.as_mut() {
                    w.lower.velocity = -u;
                    w.upper.velocity = u;
                }
            }
            m.frozen = true;
        }
        let s = self.new_sampler();
        self.series = Some(s.empty_series());
        self.sampler = Some(s);
        self.next_snap = self.now;
    }

    /// Close the current sampling block and append it to the series.
    pub fn end_block(&mut self) {
        if let (Some(s), Some(series)) = (self.sampler.as_mut(), self.series.as_mut()) {
            series.blocks.push(s.block(self.now));
            s.reset(self.now);
        }
    }

    /// The sampled profile series (blocks closed with [`System::end_block`]).
    pub fn series(&self) -> Option<&ProfileSeries> {
        self.series.as_ref()
    }

    /// Take the sampled series out of the system.
    pub fn take_series(&mut self) -> Option<ProfileSeries> {
        let s = self.series.take();
        if let Some(x) = &self.sampler {
            self.series = Some(x.empty_series());
        }
        s
    }

    /// Reset the homogeneous accumulators (pressure, collision frequency) at the current time.
    pub fn reset_observables(&mut self) {
        self.acc = Accum {
            since: self.now,
            ..Accum::default()
        };
    }

    /// Homogeneous observables at the current time (rates averaged since the
    /// last [`System::reset_observables`]).
    pub fn homogeneous(&self) -> Homogeneous {
        let mut sums = vec![(0.0f64, [0.0f64; D], 0.0f64, 0.0f64); self.nspec]; // (N, sum m v, sum m v^2, sum v^4 m^2)
        let mut ke = 0.0;
        let mut mom = vec![0.0; D];
        for (q, &k) in self.p.iter().zip(&self.species) {
            let m = self.mass[k as usize];
            let e = &mut sums[k as usize];
            e.0 += 1.0;
            for a in 0..D {
                e.1[a] += m * q.v[a];
                mom[a] += m * q.v[a];
            }
            ke += 0.5 * m * dot(&q.v, &q.v);
        }
        let mut temps = vec![0.0; self.nspec];
        let mut a2 = 0.0;
        for k in 0..self.nspec {
            let (c, pm, ..) = sums[k];
            if c == 0.0 {
                continue;
            }
            let m = self.mass[k];
            let u: Vec<f64> = pm.iter().map(|x| x / (m * c)).collect();
            let (mut s2, mut s4) = (0.0, 0.0);
            for (q, &kk) in self.p.iter().zip(&self.species) {
                if kk as usize != k {
                    continue;
                }
                let v2: f64 = (0..D).map(|a| (q.v[a] - u[a]).powi(2)).sum();
                s2 += v2;
                s4 += v2 * v2;
            }
            temps[k] = m * s2 / (D as f64 * c);
            if k == 0 {
                let (m2, m4) = (s2 / c, s4 / c);
                a2 = D as f64 / (D as f64 + 2.0) * m4 / (m2 * m2) - 1.0;
            }
        }
        let ntot = self.p.len() as f64;
        let tau = self.now - self.acc.since;
        let t_all = 2.0 * ke / (D as f64 * ntot);
        let virial_p = if tau > 0.0 {
            self.acc.virial / (D as f64 * self.volume * tau)
        } else {
            f64::NAN
        };
        Homogeneous {
            time: self.now,
            n: sums[0].0 / self.volume,
            temperature: temps[0],
            impurity_temperature: temps[1..].to_vec(),
            a2,
            kinetic_energy: ke,
            momentum: mom,
            pressure: ntot / self.volume * t_all + virial_p,
            virial_pressure: virial_p,
            collision_frequency: if tau > 0.0 {
                2.0 * self.acc.collisions as f64 / (ntot * tau)
            } else {
                f64::NAN
            },
            tc_fraction: if self.acc.collisions > 0 {
                self.acc.tc_elastic as f64 / self.acc.collisions as f64
            } else {
                0.0
            },
        }
    }

    /// Run until simulated time `t_end` (global events included).
    pub fn run_until(&mut self, t_end: f64) -> Result<()> {
        if t_end.is_nan() {
            return Err(MdError::out_of_range("t_end", t_end, "a number"));
        }
        loop {
            let (t_ev, i) = self.heap.top();
            let t_glob = self.next_global();
            if t_end <= t_ev && t_end <= t_glob {
                if t_end > self.now {
                    self.now = t_end;
                }
                return Ok(());
            }
            if t_glob <= t_ev {
                self.global_event(t_glob);
                continue;
            }
            self.now = t_ev;
            self.process(i as usize);
            self.check_events += 1;
            if self.check_events >= self.check_every {
                self.check_runaway()?;
            }
            if self.counters.events() >= self.next_sort {
                self.sort_by_cell();
            }
        }
    }

    /// Process `n` events from the queue (global events are handled as they come).
    pub fn run_events(&mut self, n: u64) -> Result<()> {
        let target = self.counters.events() + n;
        while self.counters.events() < target {
            let t = self.heap.top().0;
            if !t.is_finite() {
                return Err(MdError::Stalled {
                    time: self.now,
                    events: 0,
                });
            }
            let t_glob = self.next_global();
            if t_glob <= t {
                self.global_event(t_glob);
                continue;
            }
            self.now = t;
            let i = self.heap.top().1 as usize;
            self.process(i);
            self.check_events += 1;
            if self.check_events >= self.check_every {
                self.check_runaway()?;
            }
            if self.counters.events() >= self.next_sort {
                self.sort_by_cell();
            }
        }
        Ok(())
    }

    /// Time of the next monitor event (infinite when inactive).
    fn next_monitor(&self) -> f64 {
        match &self.monitor {
            Some(m) if m.active => {
                ((m.index + 1) as f64 * self.setup.sampling.monitor_interval) * self.tau0
            }
            _ => f64::INFINITY,
        }
    }

    /// Time of the earliest global event (kick, snapshot, monitor).
    #[inline]
    fn next_global(&self) -> f64 {
        let t_kick = self.kicks.as_ref().map_or(f64::INFINITY, |k| k.next);
        let t_snap = if self.sampler.is_some() {
            self.next_snap
        } else {
            f64::INFINITY
        };
        t_kick.min(t_snap).min(self.next_monitor())
    }

    /// Process the global event at `t` (kick first, then snapshot, then
    /// monitor when several fall on the same time).
    fn global_event(&mut self, t: f64) {
        self.now = self.now.max(t);
        let t_kick = self.kicks.as_ref().map_or(f64::INFINITY, |k| k.next);
        let t_snap = if self.sampler.is_some() {
            self.next_snap
        } else {
            f64::INFINITY
        };
        if t_kick <= t {
            self.kick();
        } else if t_snap <= t {
            self.snapshot();
        } else {
            self.monitor_event();
        }
    }

    /// Close a monitor interval: record the mean energy and, for Case II, the
    /// bulk energy balance ([`shear_control::bulk_balance`] on the
    /// interval's profile, bulk window `drive.bulk_margin` dilute mean free
    /// paths from each wall); feed it to the wall-speed controller.
    fn monitor_event(&mut self) {
        let Some(mut mon) = self.monitor.take() else {
            return;
        };
        let block = self.sampler.as_mut().map(|smp| {
            let b = smp.block(self.now);
            smp.reset(self.now);
            b
        });
        let (mut energy, mut ratio) = (0.0, 0.0);
        if let Some(b) = &block {
            energy = mean_energy(D, b);
            if self.setup.drive.kind == DriveKind::CaseIi {
                let bal = self.bulk_balance(b);
                let r = bal.map_or(f64::NAN, |b| b.ratio());
                ratio = if r.is_finite() { r } else { 0.0 };
                if let Some(c) = mon.shear.as_mut()
                    && !mon.frozen
                {
                    let u = c.update(self.now, bal);
                    if let Some(w) = self.walls.as_mut() {
                        w.upper.velocity = u;
                        w.lower.velocity = -u;
                    }
                }
            }
        }
        mon.index += 1;
        mon.history.push(MonitorRecord {
            time: self.now,
            energy,
            wall_speed: self.wall_speeds()[1],
            heating_ratio: ratio,
        });
        self.monitor = Some(mon);
    }

    /// The bulk energy balance of a slab profile of this system
    /// ([`shear_control::bulk_balance`]: viscous heating `H`, dissipation
    /// `D_w` and `q_y(y_b) - q_y(y_a)` over the slabs farther than
    /// `drive.bulk_margin` dilute mean free paths, at the mean density, from
    /// both walls), the window of the Case II controller; `None` if it cannot
    /// be measured (no walls, missing fields, no dissipation).
    pub fn bulk_balance(&self, b: &BlockProfile) -> Option<shear_control::BulkBalance> {
        self.walls?;
        shear_control::bulk_balance(
            b,
            &self.slab_centres(),
            self.grid.len[1],
            self.setup.drive.bulk_margin * self.mean_free_path(),
        )
    }

    /// Centres of the sampling slabs along y (`y = 0` midway between the walls).
    fn slab_centres(&self) -> Vec<f64> {
        let ns = self.setup.sampling.slabs;
        (0..ns)
            .map(|k| self.grid.lo[1] + (k as f64 + 0.5) * self.grid.len[1] / ns as f64)
            .collect()
    }

    /// Dilute mean free path `1/(sqrt(2) pi n)` (disks: `1/(2 sqrt(2) n)`) at
    /// the mean gas density.
    fn mean_free_path(&self) -> f64 {
        let n_mean = self.setup.system.n as f64 / self.volume;
        granseg_theory::gas::units::mean_free_path(dim(D), n_mean, 1.0)
    }

    /// Renumber the particles in cell order (neighbours close in memory).
    /// Predictions stay valid: partners are renumbered with them.
    fn sort_by_cell(&mut self) {
        let n = self.p.len();
        self.next_sort = self.counters.events() + SORT_EVERY * n as u64;
        let mut perm: Vec<u32> = (0..n as u32).collect();
        perm.sort_by_key(|&i| self.p[i as usize].cell);
        let mut inv = vec![0u32; n];
        for (new, &old) in perm.iter().enumerate() {
            inv[old as usize] = new as u32;
        }
        self.p = perm.iter().map(|&o| self.p[o as usize]).collect();
        self.species = perm.iter().map(|&o| self.species[o as usize]).collect();
        self.last = perm.iter().map(|&o| self.last[o as usize]).collect();
        self.pred = perm
            .iter()
            .map(|&o| {
                let mut pr = self.pred[o as usize];
                if pr.partner != NONE {
                    pr.partner = inv[pr.partner as usize];
                }
                pr
            })
            .collect();
        self.head.iter_mut().for_each(|h| *h = NONE);
        for i in (0..n).rev() {
            let c = self.p[i].cell as usize;
            self.insert(i, c);
        }
        let keys: Vec<f64> = self.pred.iter().map(|p| p.key()).collect();
        self.heap = EventHeap::build(&keys);
    }

    fn check_runaway(&mut self) -> Result<()> {
        let dt = self.now - self.check_time;
        let events = self.check_events;
        self.check_events = 0;
        let dc = self.counters.collisions - self.check_coll;
        self.check_coll = self.counters.collisions;
        self.check_time = self.now;
        if dt <= 0.0 {
            return Err(MdError::Stalled {
                time: self.now,
                events,
            });
        }
        let ntot = self.p.len() as f64;
        let rate = 2.0 * dc as f64 / (ntot * dt);
        let ke: f64 = self
            .p
            .iter()
            .zip(&self.species)
            .map(|(q, &k)| 0.5 * self.mass[k as usize] * dot(&q.v, &q.v))
            .sum();
        let t = 2.0 * ke / (D as f64 * ntot);
        let reference =
            enskog::enskog_collision_frequency(D, ntot / self.volume, t, self.setup.system.phi);
        let limit = self.setup.numerics.max_rate_factor;
        if rate > limit * reference {
            return Err(MdError::Runaway {
                time: self.now,
                rate,
                reference,
                factor: rate / reference,
                limit,
            });
        }
        Ok(())
    }

    #[inline]
    fn process(&mut self, i: usize) {
        let pr = self.pred[i];
        if pr.bnd_t <= pr.pair_t {
            // the face is recomputed (it is not stored, to save memory)
            self.advance(i);
            let code = self.boundary(i).1;
            if code == BND_NONE {
                // no event at all (particle at rest, no partner): nothing to do
                self.heap.update(i as u32, f64::INFINITY);
                return;
            }
            let code = code as usize;
            let a = code / 2;
            let up = code % 2 == 1;
            let cc = self.grid.coords(self.p[i].cell as usize);
            if !self.grid.periodic[a]
                && ((up && cc[a] + 1 == self.grid.nc[a]) || (!up && cc[a] == 0))
            {
                self.wall(i, up);
            } else {
                self.cross(i, a, up, cc);
            }
        } else {
            let j = pr.partner as usize;
            if self.p[j].count != pr.partner_count {
                self.counters.stale += 1;
                self.repredict(i);
            } else {
                self.collide(i, j);
            }
        }
    }

    fn cross(&mut self, i: usize, a: usize, up: bool, cc: [usize; D]) {
        self.counters.crossings += 1;
        self.advance(i);
        let old = self.p[i].cell as usize;
        self.remove(i, old);
        let n = self.grid.nc[a];
        let (k, face) = if up {
            if cc[a] + 1 == n {
                (0, self.grid.lo[a])
            } else {
                (
                    cc[a] + 1,
                    self.grid.lo[a] + (cc[a] + 1) as f64 * self.grid.w[a],
                )
            }
        } else if cc[a] == 0 {
            (n - 1, self.grid.lo[a] + self.grid.len[a])
        } else {
            (cc[a] - 1, self.grid.lo[a] + cc[a] as f64 * self.grid.w[a])
        };
        self.p[i].r[a] = face;
        let newc = old - cc[a] * self.grid.stride[a] + k * self.grid.stride[a];
        self.p[i].cell = newc as u32;
        self.insert(i, newc);
        let (pt, partner) = self.scan(i, Some((a, if up { 1 } else { -1 })));
        let (bt, _) = self.boundary(i);
        let pr = &mut self.pred[i];
        if pt < pr.pair_t {
            pr.pair_t = pt;
            pr.partner = partner;
            pr.partner_count = self.p[partner as usize].count;
        }
        pr.bnd_t = bt;
        let key = pr.key();
        self.heap.update(i as u32, key);
    }

    fn wall(&mut self, i: usize, upper: bool) {
        self.counters.wall += 1;
        self.advance(i);
        let walls = self.walls.expect("walls exist when y is not periodic");
        let wall = if upper { walls.upper } else { walls.lower };
        let sgn = if upper { -1.0 } else { 1.0 };
        self.p[i].r[1] = if upper {
            self.grid.lo[1] + self.grid.len[1]
        } else {
            self.grid.lo[1]
        };
        let m = self.mass[self.species[i] as usize];
        let v_old = self.p[i].v;
        match wall.kind {
            WallKind::Specular => self.p[i].v[1] = -self.p[i].v[1],
            WallKind::Thermal => {
                let mut rng: Rng = stream(self.setup.system.seed, TAG_WALL, self.wall_events, 0);
                self.wall_events += 1;
                let sd = (wall.temperature / m).sqrt();
                let u: f64 = 1.0 - rng.random::<f64>();
                let vn = sd * (-2.0 * u.ln()).sqrt();
                let mut v = [0.0; D];
                for (a, va) in v.iter_mut().enumerate() {
                    if a == 1 {
                        *va = sgn * vn;
                    } else {
                        let z: f64 = StandardNormal.sample(&mut rng);
                        *va = sd * z + if a == 0 { wall.velocity } else { 0.0 };
                    }
                }
                self.p[i].v = v;
            }
        }
        let _ = v_old;
        self.p[i].count = self.p[i].count.wrapping_add(1);
        self.repredict(i);
    }

    fn collide(&mut self, i: usize, j: usize) {
        self.advance(i);
        self.advance(j);
        let (si, sj) = (self.species[i] as usize, self.species[j] as usize);
        let mut dr = [0.0; D];
        for a in 0..D {
            dr[a] = self.p[i].r[a] - self.p[j].r[a];
            if self.grid.periodic[a] {
                let l = self.grid.len[a];
                if dr[a] > 0.5 * l {
                    dr[a] -= l;
                } else if dr[a] < -0.5 * l {
                    dr[a] += l;
                }
            }
        }
        let norm = dot(&dr, &dr).sqrt();
        let s = dr.map(|x| x / norm);
        let mut alpha = self.alpha[si * self.nspec + sj];
        let now = self.now;
        let mut tc_hit = false;
        if alpha < 1.0
            && self.tc > 0.0
            && (now - self.last[i] < self.tc || now - self.last[j] < self.tc)
        {
            alpha = 1.0;
            tc_hit = true;
        }
        let (mi, mj) = (self.mass[si], self.mass[sj]);
        let vi0 = self.p[i].v;
        let vj0 = self.p[j].v;
        let mut vi = vi0;
        let mut vj = vj0;
        let loss = collide_pair(&mut vi, &mut vj, mi, mj, alpha, &s);
        self.p[i].v = vi;
        self.p[j].v = vj;
        self.p[i].count = self.p[i].count.wrapping_add(1);
        self.p[j].count = self.p[j].count.wrapping_add(1);
        self.last[i] = now;
        self.last[j] = now;
        let mut dp = [0.0; D];
        for a in 0..D {
            dp[a] = mi * (vi[a] - vi0[a]);
        }
        let gg = si == 0 && sj == 0;
        self.counters.collisions += 1;
        self.acc.collisions += 1;
        if gg {
            self.counters.gas_gas += 1;
            self.acc.gas_gas += 1;
            self.acc.loss_gas_gas += loss;
        }
        if tc_hit {
            self.counters.tc_elastic += 1;
            self.acc.tc_elastic += 1;
        }
        self.acc.loss_total += loss;
        self.acc.virial += dot(&dp, &dr);
        if self.sampler.is_some() || self.kicks.is_some() {
            let yi = self.p[i].r[1];
            let yj = yi - dr[1];
            if let Some(smp) = self.sampler.as_mut() {
                let dei = 0.5 * mi * (dot(&vi, &vi) - dot(&vi0, &vi0));
                let dej = 0.5 * mj * (dot(&vj, &vj) - dot(&vj0, &vj0));
                smp.add_collision(yi, yj, dp[0], dp[1], dei, dej, gg, loss);
            }
            if gg && let Some(k) = self.kicks.as_mut() {
                let nsl = k.loss.len();
                let ym = 0.5 * (yi + yj);
                let ks = slab_index(
                    ym,
                    self.grid.lo[1],
                    self.grid.len[1],
                    nsl,
                    self.grid.periodic[1],
                );
                k.loss[ks] += loss;
            }
        }
        self.repredict(i);
        self.repredict(j);
    }

    fn snapshot(&mut self) {
        let now = self.now;
        if let Some(smp) = self.sampler.as_mut() {
            for (q, &k) in self.p.iter().zip(&self.species) {
                let y = q.r[1] + q.v[1] * (now - q.t);
                smp.add_particle(k as usize, y, &q.v);
            }
            smp.end_snapshot();
        }
        self.next_snap = now + self.snap_dt;
    }

    fn kick(&mut self) {
        let Some(mut k) = self.kicks.take() else {
            return;
        };
        self.advance_all();
        let nsl = k.xi2.len();
        let (lo, ly, per) = (self.grid.lo[1], self.grid.len[1], self.grid.periodic[1]);
        let slab_vol = self.volume / nsl as f64;
        // local balance: update the running averages and xi^2
        if k.rule == Xi2Rule::LocalBalance {
            let mut ngas = vec![0.0; nsl];
            for (q, &s) in self.p.iter().zip(&self.species) {
                if s == 0 {
                    ngas[slab_index(q.r[1], lo, ly, nsl, per)] += 1.0;
                }
            }
            let w = k.weight.max(1.0 / (k.index + 1) as f64);
            for s in 0..nsl {
                let q_inst = k.loss[s] / (slab_vol * k.dt);
                let n_inst = ngas[s] / slab_vol;
                k.q_avg[s] = (1.0 - w) * k.q_avg[s] + w * q_inst;
                k.n_avg[s] = (1.0 - w) * k.n_avg[s] + w * n_inst;
                k.xi2[s] = if k.n_avg[s] > 0.0 {
                    2.0 * k.q_avg[s] / (D as f64 * k.n_avg[s])
                } else {
                    0.0
                };
                k.loss[s] = 0.0;
            }
        }
        let mut rng = stream(self.setup.system.seed, TAG_KICK, k.index, 0);
        let n = self.p.len();
        let mut dv = vec![[0.0; D]; n];
        let mut slab = vec![0usize; n];
        for i in 0..n {
            slab[i] = slab_index(self.p[i].r[1], lo, ly, nsl, per);
            let amp = (k.xi2[slab[i]] * k.dt).sqrt();
            for a in 0..D {
                let z: f64 = StandardNormal.sample(&mut rng);
                dv[i][a] = amp * z;
            }
        }
        if k.remove_drift {
            let mut pm = vec![[0.0; D]; nsl];
            let mut mt = vec![0.0; nsl];
            let mut cnt = vec![0.0; nsl];
            for i in 0..n {
                let m = self.mass[self.species[i] as usize];
                for a in 0..D {
                    pm[slab[i]][a] += m * dv[i][a];
                }
                mt[slab[i]] += m;
                cnt[slab[i]] += 1.0;
            }
            for i in 0..n {
                let s = slab[i];
                let c: f64 = cnt[s];
                let scale = if c > 1.0 { (c / (c - 1.0)).sqrt() } else { 0.0 };
                for a in 0..D {
                    dv[i][a] = (dv[i][a] - pm[s][a] / mt[s]) * scale;
                }
            }
        }
        let mut injected = 0.0;
        for i in 0..n {
            let sp = self.species[i] as usize;
            let m = self.mass[sp];
            let v0 = self.p[i].v;
            for a in 0..D {
                self.p[i].v[a] += dv[i][a];
            }
            let de = 0.5 * m * (dot(&self.p[i].v, &self.p[i].v) - dot(&v0, &v0));
            injected += de;
            if sp == 0
                && let Some(smp) = self.sampler.as_mut()
            {
                smp.add_injection(self.p[i].r[1], de);
            }
            self.p[i].count = self.p[i].count.wrapping_add(1);
        }
        self.acc.injected += injected;
        self.counters.kicks += 1;
        k.index += 1;
        k.next += k.dt;
        self.kicks = Some(k);
        self.rebuild_events();
    }

    /// Check the invariants: particles in their cells and cell lists
    /// consistent, particle times not in the future, no overlaps between
    /// interacting particles, heap consistent with the predictions, and no
    /// pair that will collide before both members' scheduled events (the
    /// event queue misses no collision).
    pub fn validate(&self) -> Result<()> {
        let n = self.p.len();
        let tol = 1e-9;
        let mut seen = vec![false; n];
        for c in 0..self.grid.ncells() {
            let mut j = self.head[c];
            let mut prev = NONE;
            while j != NONE {
                let ju = j as usize;
                if seen[ju] {
                    return Err(MdError::Invariant(format!("particle {ju} listed twice")));
                }
                seen[ju] = true;
                if self.p[ju].cell as usize != c {
                    return Err(MdError::Invariant(format!(
                        "particle {ju} in list of cell {c} but records cell {}",
                        self.p[ju].cell
                    )));
                }
                if self.prev[ju] != prev {
                    return Err(MdError::Invariant(format!(
                        "back link of particle {ju} broken"
                    )));
                }
                prev = j;
                j = self.next[ju];
            }
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(MdError::Invariant(format!("particle {i} in no cell list")));
        }
        for i in 0..n {
            let q = &self.p[i];
            if q.t > self.now + tol * (1.0 + self.now.abs()) {
                return Err(MdError::Invariant(format!(
                    "particle {i} time {} after now {}",
                    q.t, self.now
                )));
            }
            let r = self.position(i);
            let cc = self.grid.coords(q.cell as usize);
            for a in 0..D {
                let lo = self.grid.lo[a] + cc[a] as f64 * self.grid.w[a];
                let hi = lo + self.grid.w[a];
                let eps = 1e-7 * self.grid.w[a];
                if r[a] < lo - eps || r[a] > hi + eps {
                    return Err(MdError::Invariant(format!(
                        "particle {i} at r[{a}] = {} outside its cell [{lo}, {hi}]",
                        r[a]
                    )));
                }
            }
            let key = self.heap.key(i as u32);
            if key != self.pred[i].key() {
                return Err(MdError::Invariant(format!(
                    "heap key of particle {i} differs from its prediction"
                )));
            }
            if key < self.now - tol * (1.0 + self.now.abs()) {
                return Err(MdError::Invariant(format!(
                    "event of particle {i} at {key} before now {}",
                    self.now
                )));
            }
        }
        self.heap.check().map_err(MdError::Invariant)?;
        // overlaps and missed collisions
        for i in 0..n {
            let ri = self.position(i);
            let si = self.species[i] as usize * self.nspec;
            let cc = self.grid.coords(self.p[i].cell as usize);
            'off: for o in &self.offsets {
                let mut cell = 0;
                for a in 0..D {
                    let mut k = cc[a] as i64 + o[a] as i64;
                    let nn = self.grid.nc[a] as i64;
                    if k < 0 || k >= nn {
                        if !self.grid.periodic[a] {
                            continue 'off;
                        }
                        k = k.rem_euclid(nn);
                    }
                    cell += k as usize * self.grid.stride[a];
                }
                let mut j = self.head[cell];
                while j != NONE {
                    let ju = j as usize;
                    j = self.next[ju];
                    if ju <= i || !self.interacts[si + self.species[ju] as usize] {
                        continue;
                    }
                    let rj = self.position(ju);
                    let mut dr = [0.0; D];
                    let mut g = [0.0; D];
                    for a in 0..D {
                        dr[a] = ri[a] - rj[a];
                        if self.grid.periodic[a] {
                            let l = self.grid.len[a];
                            dr[a] -= l * (dr[a] / l).round();
                        }
                        g[a] = self.p[i].v[a] - self.p[ju].v[a];
                    }
                    let s2 = self.sigma2[si + self.species[ju] as usize];
                    let d2 = dot(&dr, &dr);
                    if d2 < s2 * (1.0 - 1e-8) {
                        return Err(MdError::Invariant(format!(
                            "particles {i} and {ju} overlap: distance {} < contact {}",
                            d2.sqrt(),
                            s2.sqrt()
                        )));
                    }
                    let t = self.now + pair_time(&dr, &g, s2);
                    let k = self.pred[i].key().min(self.pred[ju].key());
                    if t < k - 1e-7 * (1.0 + t.abs()) {
                        return Err(MdError::Invariant(format!(
                            "collision of {i} and {ju} at t = {t} is missed: their next events are at {k}"
                        )));
                    }
                }
            }
        }
        Ok(())
    }

    /// Fraction of collisions made elastic by the TC model over the whole run.
    pub fn tc_fraction(&self) -> f64 {
        if self.counters.collisions == 0 {
            0.0
        } else {
            self.counters.tc_elastic as f64 / self.counters.collisions as f64
        }
    }
}

/// Finite stand-in for infinite times in serialised states (JSON has no infinity).
fn enc(x: f64) -> f64 {
    if x.is_finite() { x } else { f64::MAX }
}
fn dec(x: f64) -> f64 {
    if x == f64::MAX { f64::INFINITY } else { x }
}

/// Everything needed to continue a run: the setup, all particle data, the
/// predicted events, thermostat, sampler and counters. The heap and the cell
/// lists are rebuilt from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Spatial dimension.
    pub d: usize,
    /// The setup.
    pub setup: Setup,
    /// Current time.
    pub now: f64,
    /// Positions at the particles' own times, flattened `[i*d + a]`.
    pub r: Vec<f64>,
    /// Velocities, flattened.
    pub v: Vec<f64>,
    /// Own times.
    pub t: Vec<f64>,
    /// Event counters.
    pub count: Vec<u32>,
    /// Cell indices.
    pub cell: Vec<u32>,
    /// Species.
    pub species: Vec<u8>,
    /// Times of the last collision (TC model).
    pub last: Vec<f64>,
    /// Predicted pair times (`f64::MAX` for none).
    pub pair_t: Vec<f64>,
    /// Predicted boundary times.
    pub bnd_t: Vec<f64>,
    /// Predicted partners.
    pub partner: Vec<u32>,
    /// Partner counters at prediction.
    pub partner_count: Vec<u32>,
    /// Thermostat state.
    kicks: Option<Kicks>,
    /// Sampler accumulators.
    pub sampler: Option<SlabSampler>,
    /// Sampled blocks.
    pub series: Option<ProfileSeries>,
    /// Next snapshot time.
    pub next_snap: f64,
    /// Counters.
    pub counters: Counters,
    /// Homogeneous accumulators.
    pub acc: Accum,
    /// Thermal-wall events so far (random stream key).
    pub wall_events: u64,
    /// Runaway detector state `(events, time, collisions)`.
    pub check: (u64, f64, u64),
    /// Event count of the next renumbering in cell order.
    pub next_sort: u64,
    /// Current wall speeds `[U-, U+]` (absent in old checkpoints: the setup's).
    #[serde(default)]
    pub wall_speeds: Option<[f64; 2]>,
    /// Transient monitor.
    #[serde(default)]
    monitor: Option<Monitor>,
}

impl<const D: usize> System<D> {
    /// The serialisable state (for checkpoints).
    pub fn state(&self) -> State {
        let mut st = State {
            d: D,
            setup: self.setup.clone(),
            now: self.now,
            r: Vec::with_capacity(D * self.p.len()),
            v: Vec::with_capacity(D * self.p.len()),
            t: self.p.iter().map(|q| q.t).collect(),
            count: self.p.iter().map(|q| q.count).collect(),
            cell: self.p.iter().map(|q| q.cell).collect(),
            species: self.species.clone(),
            last: self.last.clone(),
            pair_t: self.pred.iter().map(|p| enc(p.pair_t)).collect(),
            bnd_t: self.pred.iter().map(|p| enc(p.bnd_t)).collect(),
            partner: self.pred.iter().map(|p| p.partner).collect(),
            partner_count: self.pred.iter().map(|p| p.partner_count).collect(),
            kicks: self.kicks.clone(),
            sampler: self.sampler.clone(),
            series: self.series.clone(),
            next_snap: enc(self.next_snap),
            counters: self.counters,
            acc: self.acc,
            wall_events: self.wall_events,
            check: (self.check_events, self.check_time, self.check_coll),
            next_sort: self.next_sort,
            wall_speeds: self.walls.map(|w| [w.lower.velocity, w.upper.velocity]),
            monitor: self.monitor.clone(),
        };
        for q in &self.p {
            st.r.extend_from_slice(&q.r);
            st.v.extend_from_slice(&q.v);
        }
        st
    }

    /// Rebuild a system from a [`State`]; the run continues as it would have.
    pub fn from_state(st: &State) -> Result<Self> {
        if st.d != D {
            return Err(MdError::Checkpoint(format!(
                "state has d = {}, engine has {D}",
                st.d
            )));
        }
        let mut sys = System::<D>::new(&st.setup)?;
        let n = sys.p.len();
        let ok = [
            st.r.len() == D * n,
            st.v.len() == D * n,
            st.t.len() == n,
            st.count.len() == n,
            st.cell.len() == n,
            st.species.len() == n,
            st.last.len() == n,
            st.pair_t.len() == n,
            st.bnd_t.len() == n,
            st.partner.len() == n,
            st.partner_count.len() == n,
        ];
        if ok.iter().any(|x| !x) {
            return Err(MdError::Checkpoint(format!(
                "array lengths do not match {n} particles"
            )));
        }
        for i in 0..n {
            let q = &mut sys.p[i];
            q.r.copy_from_slice(&st.r[D * i..D * i + D]);
            q.v.copy_from_slice(&st.v[D * i..D * i + D]);
            q.t = st.t[i];
            q.count = st.count[i];
            sys.pred[i] = Pred {
                pair_t: dec(st.pair_t[i]),
                bnd_t: dec(st.bnd_t[i]),
                partner: st.partner[i],
                partner_count: st.partner_count[i],
            };
        }
        sys.species = st.species.clone();
        sys.last = st.last.clone();
        sys.now = st.now;
        sys.kicks = st.kicks.clone();
        sys.sampler = st.sampler.clone();
        sys.series = st.series.clone();
        sys.next_snap = dec(st.next_snap);
        sys.counters = st.counters;
        sys.acc = st.acc;
        sys.wall_events = st.wall_events;
        (sys.check_events, sys.check_time, sys.check_coll) = st.check;
        sys.next_sort = st.next_sort;
        if let Some(m) = &st.monitor {
            let fresh = sys.monitor.as_ref().and_then(|x| x.shear.clone());
            let mut m = m.clone();
            if m.feedback && m.shear.is_none() {
                // checkpoint of the old feedback: restart the search at the stored speed
                m.shear = fresh.map(|mut c| {
                    c.wall_speed = st.wall_speeds.map_or(c.wall_speed, |u| u[1]);
                    c.phase_start = st.now;
                    c
                });
            }
            sys.monitor = Some(m);
        } else {
            sys.monitor = None;
        }
        if let (Some(u), Some(w)) = (st.wall_speeds, sys.walls.as_mut()) {
            w.lower.velocity = u[0];
            w.upper.velocity = u[1];
        }
        let ncell = sys.grid.ncells();
        if st.cell.iter().any(|&c| c as usize >= ncell) {
            return Err(MdError::Checkpoint("cell index out of range".into()));
        }
        sys.head.iter_mut().for_each(|h| *h = NONE);
        for i in 0..n {
            sys.p[i].cell = st.cell[i];
            sys.insert(i, st.cell[i] as usize);
        }
        let keys: Vec<f64> = sys.pred.iter().map(|p| p.key()).collect();
        sys.heap = EventHeap::build(&keys);
        Ok(sys)
    }
}

fn dim(d: usize) -> Dimension {
    if d == 2 {
        Dimension::Two
    } else {
        Dimension::Three
    }
}

/// Mean thermal energy per gas particle of a block, `(d/2) sum n T / sum n`
/// over the slabs with particles.
fn mean_energy(d: usize, b: &BlockProfile) -> f64 {
    let (Some(n), Some(t)) = (b.fields.get(field::N), b.fields.get(field::T)) else {
        return 0.0;
    };
    let (mut sn, mut snt) = (0.0, 0.0);
    for (ni, ti) in n.iter().zip(t) {
        if *ni > 0.0 && ti.is_finite() {
            sn += ni;
            snt += ni * ti;
        }
    }
    if sn > 0.0 {
        0.5 * d as f64 * snt / sn
    } else {
        0.0
    }
}

/// Case II start of the feedback: Navier-Stokes simple shear with local
/// balance, `eta0 a^2 = (d/2) p zeta`, gives `a* = a/nu = sqrt(d zeta*/2)`
/// (Maxwellian `zeta*`); `U+ - U- = 1.3 a* nu h` (the factor allows for wall
/// slip), `nu = n T/eta0(T)` at the mean density `n` and `T = max(2, T+/T-)`
/// in units of the lower wall temperature. The DSMC solver's estimate.
fn initial_wall_speed(d: usize, n: f64, h: f64, alpha: f64, w: &crate::setup::Walls) -> f64 {
    use granseg_theory::gas::{cooling, units};
    let zeta = cooling::cooling_rate(dim(d), alpha, 0.0);
    let a_star = (d as f64 * zeta / 2.0).sqrt();
    let t = 2.0f64.max(w.upper.temperature / w.lower.temperature) * w.lower.temperature;
    let nu = units::nu_dilute(dim(d), n, t, 1.0, 1.0);
    0.5 * 1.3 * a_star * nu * h
}

#[inline]
fn slab_index(y: f64, lo: f64, len: f64, n: usize, periodic: bool) -> usize {
    let k = ((y - lo) / len * n as f64).floor() as i64;
    if periodic {
        k.rem_euclid(n as i64) as usize
    } else {
        k.clamp(0, n as i64 - 1) as usize
    }
}

/// Lattice start: `ntot` of the sites of a rectangular lattice filling the
/// box, chosen at random, each displaced by a random jitter small enough that
/// no two particles overlap (sites at least `sigma_max` apart and jitter at most
/// half the spare distance).
fn lattice<const D: usize>(
    len: &[f64; D],
    lo: &[f64; D],
    ntot: usize,
    sigma_max: f64,
    phi: f64,
    seed: u64,
) -> Result<Vec<[f64; D]>> {
    let vol: f64 = len.iter().product();
    let a0 = (vol / ntot as f64).powf(1.0 / D as f64);
    let mut m = [1usize; D];
    for a in 0..D {
        m[a] = ((len[a] / a0).floor() as usize).max(1);
    }
    while m.iter().product::<usize>() < ntot {
        let mut best = 0;
        for a in 1..D {
            if len[a] / m[a] as f64 > len[best] / m[best] as f64 {
                best = a;
            }
        }
        m[best] += 1;
    }
    let sp: Vec<f64> = (0..D).map(|a| len[a] / m[a] as f64).collect();
    let smin = sp.iter().cloned().fold(f64::INFINITY, f64::min);
    if smin < sigma_max {
        return Err(MdError::Packing {
            n: ntot,
            phi,
            reason: format!(
                "the lattice start needs site spacing >= the largest contact distance {sigma_max:.4}, \
                 but the spacing is {smin:.4}; lower system.phi or change the box shape (system.h)"
            ),
        });
    }
    let nsites: usize = m.iter().product();
    let mut rng = stream(seed, TAG_INIT, 0, 0);
    let mut sites: Vec<usize> = (0..nsites).collect();
    for k in 0..ntot {
        let j = rng.random_range(k..nsites);
        sites.swap(k, j);
    }
    let mut out = Vec::with_capacity(ntot);
    for &s in &sites[..ntot] {
        let mut x = s;
        let mut r = [0.0; D];
        for a in 0..D {
            let ka = x % m[a];
            x /= m[a];
            let jitter = 0.5 * (sp[a] - sigma_max) * 0.999 * (2.0 * rng.random::<f64>() - 1.0);
            r[a] = lo[a] + (ka as f64 + 0.5) * sp[a] + jitter;
        }
        out.push(r);
    }
    Ok(out)
}
