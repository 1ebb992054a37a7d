//! DSMC of the inelastic **Enskog** equation in the slab (Montanero and Santos
//! 1996, "Monte Carlo simulation method for the Enskog equation", Phys. Fluids
//! 8, 1981), resolved along y only; derivation in `docs/derivations/dsmc_enskog.md`.
//!
//! Reduced units `m = sigma = 1`, `T- = 1`. The gas has a physical number
//! density: the config must give `system.h_sigma` and `system.density`
//! (`n` in `sigma^-d`), the solid volume fraction is
//! `phi = n pi sigma^3/6` (`d = 3`) or `n pi sigma^2/4` (`d = 2`), valid in
//! `(0, 0.5)` for spheres and `(0, 0.65)` for disks
//! ([`granseg_theory::gas::contact::check_volume_fraction`]).
//!
//! One step of length `dt`:
//! 1. free flight (walls as in the Boltzmann engine, or periodic in y with
//!    [`EnskogOptions::periodic`]) in the Boltzmann engine's in-place cell
//!    storage (`f32` columns, only the cell leavers move), then the interior
//!    particles of each cell first (`dsmc_enskog.md` section 10);
//! 2. Case I kicks of every cell, then cell by cell (sequentially, upwards on
//!    even and downwards on odd steps, random stream `(seed, step, cell, 1)`,
//!    so the result never depends on the number of threads; the order is
//!    explained in `dsmc_enskog.md` section 8) gas-gas and impurity-gas
//!    candidates interleaved in time (one merged majorant Poisson process). A candidate picks a particle `i` of the cell
//!    and a direction `s` uniform on the unit sphere; the partner `j` is drawn
//!    from the cell containing `y_i - sigma_ij s_y` (none if that point lies
//!    beyond a wall). It is accepted with probability
//!    `chi(y_i - sigma_ij s_y/2) N_j max(0, -s.g) / (chi_max N_max g_max)`,
//!    `chi` the contact value (Carnahan-Starling / Henderson for gas-gas,
//!    BMCSL / Jenkins-Mancini tracer limit for impurity-gas,
//!    [`granseg_theory::gas::contact`]) at the locally measured volume
//!    fraction (running average of the cell count), `N_j` the partner cell's
//!    count, and the majorants taken over the cells within `sigma_ij` of the
//!    cell. Candidate rates: `R = (1/2) N_c Omega_d sigma^{d-1} (w/dy) chi_max
//!    N_max g_max` (gas-gas, both velocities change), `R_k = N_k Omega_d
//!    sigma_k^{d-1} (w/dy) chi0_max N_max g0_max` (impurity `k`, only the
//!    impurity changes), `Omega_d = 4 pi` (`d = 3`), `2 pi` (`d = 2`).
//!    This is the uniform proposal; the default for the gas-gas candidates
//!    is the split proposal
//!    ([`EnskogProposal::Split`], `dsmc_enskog.md` section 14; the binned
//!    proposal, section 9, is an option): each particle proposes its own share `(-s.v_i)_+/((-s.v_i)_+
//!    + (s.v_j)_+)` of the kernel, the contact direction drawn with density
//!    `(-s.v_i)_+` before the partner, and the partner's share is proposed
//!    by the partner (rate `n_c beta_d (w/dy) B C`, no factor 1/2, `C` a
//!    speed bound of the cell, `B` a bound of `N_j chi(mid)`); impurity
//!    candidates are binned (`d = 3`, section 9) or uniform (`d = 2`).
//! 3. collisional transfer: the momentum `dp_i` and energy
//!    `(dE_i - dE_j)/2` gained by `i` cross every plane between `y_j` and
//!    `y_i`; each cell receives `sign(y_i - y_j) X L_cell` (`L_cell` the
//!    overlap of the segment with the cell), which, scaled by `w/(dy t)`, is
//!    the collisional part of `P_yy`, `P_xy`, `q_y` averaged over the cell.
//!
//! Block profiles carry the fields of [`granseg_analysis::profile::field`]
//! with `pyy`, `pxy`, `qy` the totals (kinetic plus collisional) and the
//! parts in [`field_enskog`].

use crate::collide::{
    Columns, SpeciesKernel, Velocities, collide_pair_h, contact_direction, contact_impulse_3d,
    kick_gas_set, kick_test_set, unit,
};
use crate::config::{Derived, DriveKind, DsmcConfig, EnskogProposal, WallKind, XiSource};
use crate::engine::{MonitorRecord, ParticleState, SteadyState};
use crate::error::{DsmcError, Result};
use crate::particles::{Grid, Particles, Real, Wall};
use crate::sums::{
    self, FieldScale, Sums, add_gas_moments, add_imp_moments, gas_stride, imp_stride, rate_stride,
};
use crate::units;
use granseg_analysis::profile::{BlockProfile, ProfileSeries, field};
use granseg_core::Dimension;
use granseg_core::collision::{collide_pair, collide_test_particle};
use granseg_core::rng::{Rng, stream};
use granseg_theory::gas::contact;
use rand::{Rng as _, RngExt};
use rand_distr::{Distribution, Poisson, StandardNormal};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Names of the extra fields of an Enskog block profile.
pub mod field_enskog {
    /// Kinetic part of `P_yy`, `n T_yy`.
    pub const PYY_KINETIC: &str = "pyy_kinetic";
    /// Collisional-transfer part of `P_yy`.
    pub const PYY_COLLISIONAL: &str = "pyy_collisional";
    /// Collisional-transfer part of `P_xy`.
    pub const PXY_COLLISIONAL: &str = "pxy_collisional";
    /// Collisional-transfer part of `q_y`.
    pub const QY_COLLISIONAL: &str = "qy_collisional";
    /// Gas-gas contact value used in the cell (time average), `chi(phi_local)`.
    pub const CHI: &str = "chi";
}

/// Options of the Enskog engine that the Boltzmann config does not have.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct EnskogOptions {
    /// Periodic in y (homogeneous tests): the walls are ignored, free flight
    /// and partner positions wrap around `h`.
    #[serde(default)]
    pub periodic: bool,
}

/// Volume of one particle, `V_d = pi sigma^3/6` (`d = 3`) or `pi sigma^2/4` (`d = 2`).
pub fn particle_volume(d: usize) -> f64 {
    if d == 3 { PI / 6.0 } else { PI / 4.0 }
}

/// Solid volume fraction `phi = n V_d` of number density `n` (`sigma^-d`).
pub fn volume_fraction(d: usize, n: f64) -> f64 {
    n * particle_volume(d)
}

/// Number density `n = phi / V_d` of volume fraction `phi`.
pub fn density_for_volume_fraction(d: usize, phi: f64) -> f64 {
    phi / particle_volume(d)
}

fn dimension(d: usize) -> Dimension {
    if d == 3 {
        Dimension::Three
    } else {
        Dimension::Two
    }
}

/// Validate an Enskog run: the config must be valid, give the physical
/// density (`system.h_sigma` and `system.density`) with `phi` in the range of
/// [`contact::check_volume_fraction`], and `h > 2 sigma_max`. Returns the
/// derived quantities and `phi`.
pub fn validate(cfg: &DsmcConfig) -> Result<(Derived, f64)> {
    let dv = cfg.validate()?;
    let Some(n) = cfg.system.density else {
        return Err(DsmcError::invalid(
            "system.density",
            "none",
            "given (with system.h_sigma) for an Enskog run: the volume fraction phi = n V_d is physical",
        ));
    };
    let d = dv.d;
    let phi = volume_fraction(d, n);
    let dim = dimension(d);
    if contact::check_volume_fraction(dim, phi).is_err() {
        let max = contact::max_volume_fraction(dim);
        return Err(DsmcError::invalid(
            "phi (system.density x V_d)",
            format!("{phi} (system.density = {n})"),
            format!(
                "in (0, {max}) for d = {d} (system.density in (0, {}))",
                density_for_volume_fraction(d, max)
            ),
        ));
    }
    let smax = cfg
        .impurities
        .iter()
        .map(|s| 0.5 * (1.0 + s.omega))
        .fold(1.0f64, f64::max);
    if dv.h <= 2.0 * smax {
        return Err(DsmcError::invalid(
            "system.h_sigma",
            dv.h,
            format!(
                "larger than twice the largest contact distance ({})",
                2.0 * smax
            ),
        ));
    }
    Ok((dv, phi))
}

/// Warnings of an Enskog run: those of [`DsmcConfig::warnings`] plus the
/// resolution of the non-local step. The partner sits `sigma` away; with
/// cells wider than `sigma` the partner is mostly drawn from the particle's
/// own cell and the density variation over `sigma` is lost (the non-local
/// step is under-resolved). A cell much narrower than `sigma` (`< sigma/8`)
/// holds few particles and makes the local density, hence the contact value,
/// noisy; both are reported.
pub fn warnings(cfg: &DsmcConfig) -> Vec<String> {
    let mut w = cfg.warnings();
    let Ok((dv, _)) = validate(cfg) else {
        return w;
    };
    if dv.dy > 1.0 {
        w.push(format!(
            "numerics.cells = {}: cell width {:.3} sigma exceeds a particle diameter: the non-local Enskog step is under-resolved",
            dv.cells, dv.dy
        ));
    }
    if dv.dy < 0.125 {
        w.push(format!(
            "numerics.cells = {}: cell width {:.3} sigma is below sigma/8: few particles per cell make the local contact value noisy",
            dv.cells, dv.dy
        ));
    }
    w
}

/// Counters of an Enskog run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct EnskogTotals {
    /// Gas-gas collisions.
    pub collisions: u64,
    /// Gas-gas candidates.
    pub candidates: u64,
    /// Gas-gas candidates above the majorant (majorant raised).
    pub violations: u64,
    /// Gas-gas candidates whose partner point was beyond a wall.
    pub beyond_wall: u64,
    /// Impurity-gas collisions (all species).
    pub impurity_collisions: u64,
    /// Impurity-gas candidates.
    pub impurity_candidates: u64,
    /// Split proposal: gas-gas candidates past stage 1 (the speed test), each
    /// with a direction and a partner drawn (`dsmc_enskog.md` section 14).
    #[serde(default)]
    pub split_directed: u64,
}

/// One particle set in the in-place cell storage of the Boltzmann engine
/// ([`Particles`]: `f32` positions and velocity columns, each cell a region
/// of slots, only the cell leavers moved after a free flight). Within each
/// cell the particles whose whole contact range `[y - reach, y + reach]` lies
/// inside the cell ("interior", the first `n_in[c]` of the cell) come first,
/// the others after them ([`Set::partition`], after every free flight).
#[derive(Debug, Clone, Default)]
struct Set<const D: usize> {
    p: Particles<D>,
    /// Interior particles per cell (the first ones of the cell).
    n_in: Vec<u32>,
    /// Interior interval of each cell ([`Set::interior_bounds`] for the
    /// contact distance with a gas particle, `1` gas, `sigma_k` impurity `k`).
    bounds: Vec<(f64, f64)>,
}

impl<const D: usize> Set<D> {
    /// A set at positions `y` with velocities `v` (stored rounded to `f32`),
    /// sorted by cell and partitioned. The cells are those of the rounded
    /// positions (the storage decides membership on the stored values).
    fn new(y: Vec<f64>, v: Vec<[f64; D]>, mass: f64, reach: f64, grid: &Grid) -> Self {
        let y = y.into_iter().map(|x| x as Real as f64).collect();
        Set::from_particles(Particles::new(y, v, mass, grid), reach, grid)
    }

    fn from_particles(p: Particles<D>, reach: f64, grid: &Grid) -> Self {
        let mut s = Set {
            p,
            n_in: vec![0; grid.cells],
            bounds: Self::interior_bounds(grid, reach),
        };
        s.partition();
        s
    }

    /// The interval `[ilo, ihi]` of positions in cell `c` that are interior:
    /// every partner point `y - reach s_y` and midpoint lies in `c` (so the
    /// partner cell does not depend on the contact direction). Cell `c` is
    /// `[lo, lo + dy)`; a guard of `1e-9 dy` keeps rounding from letting
    /// `y +- reach` fall into a neighbour under `cell_of`. Empty (`ilo > ihi`)
    /// if `2 reach` exceeds the cell.
    fn interior_bounds(grid: &Grid, reach: f64) -> Vec<(f64, f64)> {
        let dy = 1.0 / grid.inv_dy;
        let guard = 1e-9 * dy;
        (0..grid.cells)
            .map(|c| {
                let lo = -grid.half_h + c as f64 * dy;
                (lo + guard + reach, lo + dy - guard - reach)
            })
            .collect()
    }

    /// Interior particles first within each cell, in place: the first
    /// non-interior slot from the front is exchanged with the last interior
    /// slot from the back until they meet (a no-op on a partitioned cell, so
    /// a restored state keeps its order). Skipped (all counts 0) when no
    /// position can be interior (`2 reach` wider than a cell).
    fn partition(&mut self) {
        let cells = self.bounds.len();
        self.n_in.resize(cells, 0);
        if self.bounds.first().is_none_or(|&(a, b)| a > b) {
            self.n_in.fill(0);
            return;
        }
        let s = self.p.slots_mut();
        let (y, mut v) = (s.y, s.v);
        for c in 0..cells {
            let (a, b) = self.bounds[c];
            let inside = |x: Real| {
                let x = x as f64;
                (x >= a) & (x <= b)
            };
            let s0 = s.base[c];
            let (mut lo, mut hi) = (s0, s0 + s.count[c] as usize);
            loop {
                while lo < hi && inside(y[lo]) {
                    lo += 1;
                }
                while lo < hi && !inside(y[hi - 1]) {
                    hi -= 1;
                }
                if lo >= hi {
                    break;
                }
                hi -= 1;
                y.swap(lo, hi);
                for col in v.iter_mut() {
                    col.swap(lo, hi);
                }
                lo += 1;
            }
            self.n_in[c] = (lo - s0) as u32;
        }
    }

    /// Positions, velocities and cell offsets in cell order (as stored).
    fn sorted(&self) -> (Vec<f64>, Vec<[f64; D]>, Vec<usize>) {
        let (y, v, base, count) = self.p.slots();
        let n = self.p.len();
        let (mut ys, mut vs, mut off) = (Vec::with_capacity(n), Vec::with_capacity(n), vec![0]);
        for c in 0..count.len() {
            for i in base[c]..base[c] + count[c] as usize {
                ys.push(y[i] as f64);
                vs.push(std::array::from_fn(|k| v[k][i] as f64));
            }
            off.push(ys.len());
        }
        (ys, vs, off)
    }
}

/// The Enskog DSMC engine with `D`-component velocities (`D = 2` disks, `D = 3` spheres).
#[derive(Debug, Clone)]
pub struct EnskogSlab<const D: usize> {
    cfg: DsmcConfig,
    opts: EnskogOptions,
    dv: Derived,
    phi: f64,
    seed: u64,
    grid: Grid,
    walls: [Wall; 2],
    gas: Set<D>,
    imp: Vec<Set<D>>,
    species: Vec<SpeciesKernel>,
    /// Contact distances `sigma_k = (1 + omega_k)/2`.
    sigma0: Vec<f64>,
    omega: Vec<f64>,
    masses: Vec<f64>,
    step: u64,
    gmax: Vec<f64>,
    gmax0: Vec<f64>,
    /// Running average of the gas count per cell (local density for `chi`).
    n_avg: Vec<f64>,
    ema_n: Vec<f64>,
    ema_diss: Vec<f64>,
    sampler: Sums,
    /// Collisional transfer sums per cell: `P_yy`, `P_xy`, `q_y`, `chi` (per step).
    coll: Vec<f64>,
    sampling: bool,
    totals: EnskogTotals,
    /// Monitor: summed mean kinetic energy per gas particle, samples, steps in the interval.
    mon_energy: f64,
    mon_samples: u64,
    mon_steps: u64,
    monitor_steps: u64,
    history: Vec<MonitorRecord>,
    /// Partner-displacement proposals (d = 3) of the gas and of each impurity species.
    bins_gas: PartnerBins,
    bins_imp: Vec<PartnerBins>,
}

/// Everything needed to continue an Enskog run bit-identically (random
/// streams are derived from `(seed, step, cell)`, so no generator state is
/// stored). Serialise it with a serde format that round-trips `f64` exactly
/// (this crate enables `serde_json/float_roundtrip`).
///
/// Between steps the particles are sorted by the cells of the last collision
/// stage (offsets `off`, in their storage order) and have NOT yet made the
/// next free flight (unlike [`crate::engine::DsmcState`], whose particles
/// have). Positions and velocities are stored in single precision
/// (`dsmc_enskog.md` section 10.1): a state written by this version holds
/// `f32`-exact values and restores bit-identically; a state with other
/// values (written by the `f64` storage before) restores with its values
/// rounded to `f32`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnskogState {
    /// The configuration.
    pub config: DsmcConfig,
    /// The Enskog options.
    pub options: EnskogOptions,
    /// Master seed.
    pub seed: u64,
    /// Steps done.
    pub step: u64,
    /// The gas (cell offsets, positions, velocities `D` per particle).
    pub gas: ParticleState,
    /// Impurity species.
    pub impurities: Vec<ParticleState>,
    /// Gas-gas majorants of `|g|` per cell.
    pub gmax: Vec<f64>,
    /// Impurity-gas majorants, `cells x species`.
    pub gmax0: Vec<f64>,
    /// Running averages per cell: gas count for the contact value, gas count
    /// and dissipated energy per step for the Case I kicks.
    pub ema: [Vec<f64>; 3],
    /// Sampling accumulators (moments and rates).
    pub sampler: Sums,
    /// Collisional-transfer accumulators, `cells x 4`.
    pub collisional: Vec<f64>,
    /// Sampling on.
    pub sampling: bool,
    /// Monitor accumulators: energy sum, samples, steps of the open interval.
    pub monitor: (f64, u64, u64),
    /// Monitor history (energy per gas particle per interval).
    pub history: Vec<MonitorRecord>,
    /// Counters.
    pub totals: EnskogTotals,
}

/// Candidates drawn and pre-tested together (`dsmc_enskog.md` 11.2).
const BATCH: usize = 16;

/// The velocity-independent draws of one candidate of a batch.
#[derive(Debug, Clone, Copy, Default)]
struct Candidate {
    /// Kind (gas interior, gas boundary, impurity `k` interior/boundary).
    kind: usize,
    /// First particle within the kind.
    li: usize,
    /// Partner word (low 32 bits: `j`; high 32 bits: the acceptance uniform).
    r: u64,
    /// Binned gas boundary candidates: first particle (slot), partner slot
    /// (`usize::MAX`: none, the candidate is void), partner displacement `u`,
    /// `y_i`, possible partners `N_j`, bin entry `c * bins + bin`, the
    /// acceptance variable `x = U den` and the factors `k = N_j chi^`, `kb2 =
    /// k^2 (1 - t^2)/pi^2` of [`envelope_pretest`].
    i: usize,
    j: usize,
    u: f64,
    yi: f64,
    nj: usize,
    cb: usize,
    x: f64,
    k: f64,
    kb2: f64,
}

const PURPOSE_CELL: u64 = 1;
const PURPOSE_INIT: u64 = 7;
const PURPOSE_PLACE: u64 = 11;

/// A unit vector uniform on the sphere (`D = 3`, Marsaglia 1972) or circle (`D = 2`).
#[inline(always)]
fn uniform_direction<const D: usize>(rng: &mut Rng) -> [f64; D] {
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
            s[0] = a * f;
            s[1] = b * f;
            s[2] = 1.0 - 2.0 * r2;
            return s;
        }
    } else {
        let t = 2.0 * PI * unit(rng.next_u64());
        s[0] = t.cos();
        s[1] = t.sin();
        s
    }
}

/// `M'(t) = sqrt(t^2 + (1 - t^2)/pi^2)`: for a unit contact direction `s`
/// with `s_y = t` and azimuth `phi` uniform, and any relative velocity `g`,
/// `H = (-t g_y)_+ + sqrt(1 - t^2) |g_perp|/pi <= |g| M'(|t|)` (Cauchy-Schwarz),
/// and `H` bounds the azimuthal mean of `(-s.g)_+` (`dsmc_enskog.md` section 9).
/// Increasing in `|t|`, `M'(0) = 1/pi`, `M'(1) = 1`.
#[inline]
fn azimuthal_bound(t: f64) -> f64 {
    let ip2 = 1.0 / (PI * PI);
    (t * t * (1.0 - ip2) + ip2).sqrt()
}

/// `F(A, b) = (1/2pi) Int_0^{2pi} (A - b cos phi)_+ dphi` for `b >= 0`: `A`
/// if `A >= b`, `0` if `A <= -b`, otherwise `(A (pi - th) + b sin th)/pi` with
/// `cos th = A/b` (the integrand is positive for `phi` in `(th, 2 pi - th)`).
/// For `s_y = t`, `A = -t g_y`, `b = sqrt(1 - t^2) |g_perp|` it is the exact
/// azimuthal mean of `(-s.g)_+` (`dsmc_enskog.md` section 11.3);
/// `A_+ <= F <= A_+ + b/pi`.
#[inline]
fn azimuthal_mean(a: f64, b: f64) -> f64 {
    if a >= b {
        return a.max(0.0);
    }
    if a <= -b {
        return 0.0;
    }
    let c = a / b;
    (a * (PI - c.acos()) + b * (1.0 - c * c).max(0.0).sqrt()) * std::f64::consts::FRAC_1_PI
}

/// Upper bounds of `max_g F/|g|` (the azimuthal mean [`azimuthal_mean`] for
/// the worst direction of `g`) over intervals of the polar angle `a` of the
/// contact direction, `t = cos a`, tabulated once: entry `k` bounds `[k da,
/// (k + 1) da]`, `da = (pi/2)/AZ_TABLE`. With `g_hat = -(sin b cos p0, cos b,
/// sin b sin p0)`, `F/|g| = G(a, b) = E_phi[(cos a cos b + sin a sin b cos
/// phi)_+]`, whose partial derivatives in `a` and `b` are at most 1 in size
/// (the bracket is the dot product of two unit vectors, each moving at unit
/// speed in its angle; `(.)_+` is 1-Lipschitz). So the largest `G` over the
/// grid of step `db` in `b` on `[0, pi]` at the two ends of the `a` interval,
/// plus `da + db`, bounds `G` on the interval; capped by [`azimuthal_bound`]
/// (`F <= H <= M' |g|`). `dsmc_enskog.md` section 11.3.
fn azimuthal_table() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let nb = 2 * AZ_TABLE;
        let db = PI / nb as f64;
        let da = 0.5 * PI / AZ_TABLE as f64;
        let node: Vec<f64> = (0..=AZ_TABLE)
            .map(|k| {
                let a = k as f64 * da;
                (0..=nb)
                    .map(|m| {
                        let b = m as f64 * db;
                        azimuthal_mean(a.cos() * b.cos(), a.sin() * b.sin())
                    })
                    .fold(0.0, f64::max)
            })
            .collect();
        (0..AZ_TABLE)
            .map(|k| {
                let m = node[k].max(node[k + 1]) + da + db;
                m.min(azimuthal_bound((k as f64 * da).cos()))
            })
            .collect()
    })
}

/// Intervals of the polar angle in [`azimuthal_table`].
const AZ_TABLE: usize = 1024;

/// An upper bound `M''` of `max_g F/|g|` for `|t|` in `[t0, t1]`, `0 <= t0 <=
/// t1 <= 1` ([`azimuthal_table`]).
fn azimuthal_bound_tight(t0: f64, t1: f64) -> f64 {
    let tab = azimuthal_table();
    let da = 0.5 * PI / AZ_TABLE as f64;
    // polar angles acos(t1) <= a <= acos(t0)
    let k0 = ((t1.min(1.0).acos() / da).floor() as usize).min(AZ_TABLE - 1);
    let k1 = ((t0.max(0.0).acos() / da).ceil() as usize).clamp(k0 + 1, AZ_TABLE);
    tab[k0..k1]
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .min(azimuthal_bound(t1))
}

/// Proposal of the partner displacement `u = sigma_ij s_y` of the particles of
/// a cell that are not interior (d = 3; `dsmc_enskog.md` section 9). The range
/// `[-sigma_ij, sigma_ij]` is cut into bins at the multiples of `dy`: for a
/// particle in cell `c` and `u` in the bin `[k dy, (k + 1) dy)` the partner
/// point `y - u` lies in cell `c - k - 1` or `c - k` and the midpoint
/// `y - u/2` within `c - (k + 1)/2 - 1 .. c + 1 - k/2 + 1`, whatever `y` in the
/// cell. The bin's majorant is `N^ chi^ M'(t_max)`: the largest count of the
/// two partner cells, the largest contact value over the midpoint cells (one
/// cell of margin each side), and [`azimuthal_bound_tight`] over the `|t|` of
/// the bin. A bin is drawn with probability proportional to
/// `(width/sigma_ij) N^ chi^ M'` (Walker's alias table per cell), `u`
/// uniformly inside it.
#[derive(Debug, Clone, Default)]
struct PartnerBins {
    /// Lower edge and width of each bin (in `u`, the same for every cell).
    lo: Vec<f64>,
    width: Vec<f64>,
    /// `k` of each bin (partner cells `c - k - 1`, `c - k`).
    k: Vec<i64>,
    /// [`azimuthal_bound_tight`] over the `|t|` of each bin.
    mbound: Vec<f64>,
    /// Contact distance `sigma_ij`.
    sigma: f64,
    /// `cells x bins`: the majorant `N^ chi^ M'` of the bin.
    major: Vec<f64>,
    /// `cells x bins`: `chi^` of the bin (the pre-test [`envelope_pretest`]).
    chi: Vec<f64>,
    /// `cells x bins`: alias table (probability of keeping the column, alias),
    /// and `1/p`, `1/(1 - p)` (0 where infinite) for the position in the bin.
    prob: Vec<f64>,
    alias: Vec<u32>,
    inv_keep: Vec<f64>,
    inv_alias: Vec<f64>,
    /// Per cell: `sum_bins (width/sigma) N^ chi^ M'`.
    total: Vec<f64>,
}

impl PartnerBins {
    fn new(sigma: f64, dy: f64) -> Self {
        let kk = (sigma / dy).ceil() as i64;
        let mut b = PartnerBins {
            sigma,
            ..PartnerBins::default()
        };
        for k in -kk..kk {
            let lo = (k as f64 * dy).max(-sigma);
            let hi = ((k + 1) as f64 * dy).min(sigma);
            if hi <= lo {
                continue;
            }
            b.lo.push(lo);
            b.width.push(hi - lo);
            b.k.push(k);
            let (tl, th) = if lo >= 0.0 {
                (lo, hi)
            } else if hi <= 0.0 {
                (-hi, -lo)
            } else {
                (0.0, (-lo).max(hi))
            };
            b.mbound.push(azimuthal_bound_tight(tl / sigma, th / sigma));
        }
        b
    }

    /// The majorants and alias tables of this step from the cell counts and
    /// contact values (`chi[c]`; cells beyond a wall have no partners).
    fn build(&mut self, counts: &[usize], chi: &[f64], periodic: bool) {
        let cells = counts.len();
        let nb = self.lo.len();
        self.major.resize(cells * nb, 0.0);
        self.chi.resize(cells * nb, 0.0);
        self.prob.resize(cells * nb, 0.0);
        self.alias.resize(cells * nb, 0);
        self.inv_keep.resize(cells * nb, 0.0);
        self.inv_alias.resize(cells * nb, 0.0);
        self.total.resize(cells, 0.0);
        // counts and contact values padded by `pad` cells each side (wrapped
        // if periodic, else 0: a cell beyond a wall has no partners, and 0 is
        // below every contact value), so the maxima below read without
        // branches (the same maxima as over the cells inside, bit-identical)
        let pad = self
            .k
            .iter()
            .map(|k| k.unsigned_abs() as usize)
            .max()
            .unwrap_or(0)
            + 4;
        let padded = |x: usize| -> Option<usize> {
            let c = x as i64 - pad as i64;
            if periodic {
                Some(c.rem_euclid(cells as i64) as usize)
            } else if c < 0 || c >= cells as i64 {
                None
            } else {
                Some(c as usize)
            }
        };
        let pn: Vec<usize> = (0..cells + 2 * pad)
            .map(|x| padded(x).map_or(0, |c| counts[c]))
            .collect();
        let pchi: Vec<f64> = (0..cells + 2 * pad)
            .map(|x| padded(x).map_or(0.0, |c| chi[c]))
            .collect();
        let mut w = vec![0.0; nb];
        let mut small: Vec<usize> = Vec::with_capacity(nb);
        let mut large: Vec<usize> = Vec::with_capacity(nb);
        for c in 0..cells {
            let ci = (c + pad) as i64;
            let mut tot = 0.0;
            for b in 0..nb {
                let k = self.k[b];
                let p0 = (ci - k - 1) as usize;
                let nmax = pn[p0].max(pn[p0 + 1]);
                let mut chimax = 0.0f64;
                if nmax > 0 {
                    let lo = (ci + (-(k + 1)).div_euclid(2) - 1) as usize;
                    let hi = (ci + (2 - k).div_euclid(2) + 1) as usize;
                    for &x in &pchi[lo..=hi] {
                        chimax = chimax.max(x);
                    }
                }
                let m = nmax as f64 * chimax * self.mbound[b];
                self.major[c * nb + b] = m;
                self.chi[c * nb + b] = chimax;
                w[b] = self.width[b] / self.sigma * m;
                tot += w[b];
            }
            self.total[c] = tot;
            // Walker/Vose alias table of the weights w
            let (prob, alias) = (
                &mut self.prob[c * nb..(c + 1) * nb],
                &mut self.alias[c * nb..(c + 1) * nb],
            );
            if tot <= 0.0 {
                prob.fill(1.0);
                for (b, a) in alias.iter_mut().enumerate() {
                    *a = b as u32;
                }
                continue;
            }
            small.clear();
            large.clear();
            for b in 0..nb {
                w[b] *= nb as f64 / tot;
                if w[b] < 1.0 {
                    small.push(b);
                } else {
                    large.push(b);
                }
            }
            while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
                small.pop();
                prob[s] = w[s];
                alias[s] = l as u32;
                w[l] -= 1.0 - w[s];
                if w[l] < 1.0 {
                    large.pop();
                    small.push(l);
                }
            }
            for &b in small.iter().chain(large.iter()) {
                prob[b] = 1.0;
                alias[b] = b as u32;
            }
        }
        for ((p, ik), ia) in self
            .prob
            .iter()
            .zip(self.inv_keep.iter_mut())
            .zip(self.inv_alias.iter_mut())
        {
            *ik = if *p > 0.0 { 1.0 / p } else { 0.0 };
            *ia = if *p < 1.0 { 1.0 / (1.0 - p) } else { 0.0 };
        }
    }

    /// Draw a bin of cell `c` and `u` uniform in it from 64 random bits: the
    /// column `q` from the high 32 (multiply-shift), the uniform `f` of the
    /// alias decision from the low 32; given the decision, `f/p` or
    /// `(f - p)/(1 - p)` is uniform and places `u` in the bin.
    #[inline(always)]
    fn sample(&self, c: usize, r: u64) -> (usize, f64) {
        let nb = self.lo.len();
        self.pick(c, (((r >> 32) * nb as u64) >> 32) as usize, half_unit(r))
    }

    /// [`PartnerBins::sample`] from 32 random bits `w` (`dsmc_enskog.md`
    /// 13.2): `w nb = q 2^32 + m`, the column `q` (as the multiply-shift of
    /// `sample`) and the alias uniform `f = m 2^-32`, which given `q` is
    /// uniform on a grid of spacing `nb 2^-32` (`1e-8` for the 40 bins at phi
    /// = 0.2 in the benchmark): the alias decisions and positions in the bin
    /// have that resolution, against `2^-32` for `sample`.
    #[inline(always)]
    fn sample32(&self, c: usize, w: u64) -> (usize, f64) {
        let nb = self.lo.len();
        let t = (w & 0xFFFF_FFFF) * nb as u64;
        self.pick(c, (t >> 32) as usize, half_unit(t))
    }

    /// The bin of column `q` of cell `c`'s alias table for the alias uniform
    /// `f`, and `u` in it.
    #[inline(always)]
    fn pick(&self, c: usize, q: usize, f: f64) -> (usize, f64) {
        let nb = self.lo.len();
        let e = c * nb + q;
        let (p, alias, ik, ia) = (
            self.prob[e],
            self.alias[e] as usize,
            self.inv_keep[e],
            self.inv_alias[e],
        );
        // both outcomes loaded, then selected (no branch on the random decision)
        let keep = f < p;
        let b = if keep { q } else { alias };
        let frac = (f - if keep { 0.0 } else { p }) * if keep { ik } else { ia };
        (b, self.lo[b] + frac.min(1.0) * self.width[b])
    }
}

/// A gas partner drawn uniformly among the gas particles of cell `cj`, from
/// the low 32 bits of `r` (multiply-shift, `jl = (r_lo n_j) >> 32`), leaving
/// out slot `skip` (the first particle of the candidate when it is itself a
/// gas particle of `cj`; `None` for an impurity or another cell); cell `cj`
/// holds slots `base[cj]..base[cj] + count[cj]`. Returns `(j, n_j)`, `n_j` the
/// number of possible partners, or `None` if there is none.
#[inline]
fn gas_partner(
    base: &[usize],
    count: &[u32],
    cj: usize,
    skip: Option<usize>,
    r: u64,
) -> Option<(usize, usize)> {
    let nj = count[cj] as usize - usize::from(skip.is_some());
    if nj == 0 {
        return None;
    }
    let j0 = base[cj] + (((r & 0xFFFF_FFFF) * nj as u64) >> 32) as usize;
    Some(match skip {
        Some(i) if j0 >= i => (j0 + 1, nj),
        _ => (j0, nj),
    })
}

/// Whether a binned boundary candidate may be accepted (`dsmc_enskog.md`
/// 12.2): `false` only if `x >= k H`, `H = (-t g_y)_+ + sqrt(1 - t^2)
/// |g_perp|/pi` the envelope's azimuthal mean, `k = N_j chi^` (`chi^ >=
/// chi(mid)`), so `k H >= chi(mid) N_j H >= chi(mid) N_j F`: a rejection that
/// every accept path of [`boundary_contact`] would make with the same `x`.
/// Without square roots or branches: with `d = x - k A_+`, may accept iff `d <
/// 0` or `d^2 < kb2 |g_perp|^2`, `kb2 = k^2 (1 - t^2)/pi^2`.
#[inline(always)]
fn envelope_pretest(x: f64, k: f64, kb2: f64, t: f64, g: &[f64; 3]) -> bool {
    let d = x - k * (-t * g[1]).max(0.0);
    (d < 0.0) | (d * d < kb2 * (g[0] * g[0] + g[2] * g[2]))
}

/// `k^2 (1 - t^2)/pi^2` of [`envelope_pretest`].
#[inline(always)]
fn envelope_kb2(k: f64, t: f64) -> f64 {
    k * k * (1.0 - t * t).max(0.0) * (std::f64::consts::FRAC_1_PI * std::f64::consts::FRAC_1_PI)
}

/// The d = 3 boundary candidate after its partner is drawn (`dsmc_enskog.md`
/// sections 9.3, 11.3 and 12.2): `g = v_i - v_j`, `t = s_y` (the drawn
/// displacement over `sigma_ij`), `num_chi_nj = chi(mid) N_j`, `x = U den`
/// with `U` uniform and `den = g_max N^ chi^ M''` of the bin. Accept with `chi
/// N_j F/den` (`x < chi N_j F`), `F(A, b)` the exact azimuthal mean of `(-s.g)_+
/// = (A - b cos phi)_+` ([`azimuthal_mean`], `A = -t g_y`, `b = sqrt(1-t^2)
/// |g_perp|`), in one of two exact ways (the caller may have rejected with
/// [`envelope_pretest`], which rejects only where both ways reject). If `chi
/// N_j H` is at most `den` (`H = A_+ + b/pi >= F`; nearly always, and always
/// when `M'' = M'` and `|g| <= g_max`): accept with `chi N_j H/den`, draw the
/// azimuth `phi` of `s_perp` about `g_perp` from the envelope `A_+ + b (-cos
/// phi)_+` (uniform with weight `A_+`, `sin phi` uniform on the left half
/// circle with weight `b/pi`) and accept with `(A - b cos phi)_+ / envelope`
/// (probability `F/H`) once. Otherwise (`M''` of the bin below `H/|g|`, or
/// `|g| > g_max`): accept with `chi N_j F/den` (tested against `A_+ <= F`
/// first, the arc cosine only in between), then repeat the envelope draw until
/// accepted (density `(A - b cos phi)_+/(2 pi F)`). Either way the accepted
/// `(t, phi)` have the rate density `chi N_j (-s.g)_+/den` of the Enskog
/// kernel. Returns `h = (s.g) s` if accepted.
#[inline(always)]
fn boundary_contact<const D: usize>(
    g: &[f64; 3],
    t: f64,
    num_chi_nj: f64,
    x: f64,
    den: f64,
    rng: &mut Rng,
) -> Option<[f64; D]> {
    let rho = (1.0 - t * t).max(0.0).sqrt();
    let gp = (g[0] * g[0] + g[2] * g[2]).sqrt();
    let a = -t * g[1];
    let b = rho * gp;
    let ap = a.max(0.0);
    let hh = ap + b * std::f64::consts::FRAC_1_PI;
    if x >= num_chi_nj * hh {
        return None;
    }
    // chi N_j H <= den (nearly always): accept with chi N_j H/den (done),
    // then phi from the envelope in one try, so F/H; otherwise with chi N_j
    // F/den (A_+ <= F <= H: the arc cosine only in between), then phi until
    // accepted
    let once = num_chi_nj * hh <= den;
    if !once && x >= num_chi_nj * ap && x >= num_chi_nj * azimuthal_mean(a, b) {
        return None;
    }
    let (cphi, sphi, val) = loop {
        let r = rng.next_u64();
        let (cphi, sphi) = if half_unit(r >> 32) * hh < ap {
            loop {
                let r = rng.next_u64();
                let x = 2.0 * half_unit(r >> 32) - 1.0;
                let y = 2.0 * half_unit(r & 0xFFFF_FFFF) - 1.0;
                let q = x * x + y * y;
                if q < 1.0 && q > 1e-12 {
                    let inv = 1.0 / q.sqrt();
                    break (x * inv, y * inv);
                }
            }
        } else {
            let sp = 2.0 * half_unit(r & 0xFFFF_FFFF) - 1.0;
            (-(1.0 - sp * sp).max(0.0).sqrt(), sp)
        };
        let val = a - b * cphi;
        let env = ap + b * (-cphi).max(0.0);
        if val > 0.0 && unit(rng.next_u64()) * env < val {
            break (cphi, sphi, val);
        }
        if once {
            return None;
        }
    };
    // s = (rho (cos phi e1 + sin phi e2), t), e1 = g_perp/|g_perp|, e2 normal to e1 and y
    let (e1x, e1z) = if gp > 0.0 {
        (g[0] / gp, g[2] / gp)
    } else {
        (1.0, 0.0)
    };
    let s = [
        rho * (cphi * e1x - sphi * e1z),
        t,
        rho * (cphi * e1z + sphi * e1x),
    ];
    // s.g = -val
    // the (x, y, z) impulse in the stored components (D = 3 for the binned proposal)
    let mut h = [0.0; D];
    h[0] = -val * s[0];
    h[1] = -val * s[1];
    h[D - 1] = -val * s[2];
    Some(h)
}

/// The contact of an interior candidate: `h = (s.g) s` and `s_y` for `s`
/// with density proportional to `|s.g|` (hard spheres), `s` the unit vector
/// from `j` to `i` (`s.g < 0`). d = 3: [`contact_impulse_3d`] (`h` without
/// normalisations; `s = -h/|h|`, so `s_y = -h_y/|h|`); d = 2:
/// [`contact_direction`].
#[inline(always)]
fn interior_impulse<const D: usize>(g: &[f64; D], g2: f64, rng: &mut Rng) -> ([f64; D], f64) {
    if D == 3 {
        let h = contact_impulse_3d(g, g2, rng);
        let hn = h.iter().map(|x| x * x).sum::<f64>().sqrt();
        let sy = if hn > 0.0 { -h[1] / hn } else { 0.0 };
        (h, sy)
    } else {
        let s = contact_direction(g, g2, rng);
        let sg: f64 = s.iter().zip(g).map(|(a, b)| a * b).sum();
        (s.map(|x| sg * x), -s[1])
    }
}

/// Cell of position `y` in the slab of width `h` (wrapped if periodic); `None`
/// beyond a wall.
#[inline(always)]
fn cell_at(grid: &Grid, h: f64, periodic: bool, y: f64) -> Option<usize> {
    let (c, inside) = cell_in_slab(grid, h, periodic, y);
    inside.then_some(c)
}

/// [`cell_at`] without branches: the cell of `y` (wrapped if periodic, else
/// clamped to the grid) and whether `y` lies inside the slab.
#[inline(always)]
fn cell_in_slab(grid: &Grid, h: f64, periodic: bool, y: f64) -> (usize, bool) {
    let half = 0.5 * h;
    if periodic {
        let yy = y - h * ((y + half) / h).floor();
        (grid.cell_of(yy), true)
    } else {
        (grid.cell_of(y), !(y < -half || y > half))
    }
}

/// Step (1) of a batch (`dsmc_enskog.md` 11.2, 12.3, 13.2) in a cell whose
/// candidates are all binned gas boundary candidates (no interior particles,
/// no impurity candidates), in a function of its own so that its tables stay
/// in registers: two random words per candidate (first particle and bin;
/// partner word) where the general loop of `collide_all` draws three (kind
/// uniform, which also draws the first particle; partner word; bin word).
struct BoundaryDraw<'a> {
    /// Cell, the boundary particles (slots `split..split + n_b`), `g_max`.
    c: usize,
    split: usize,
    n_b: usize,
    gm: f64,
    y: &'a [Real],
    base: &'a [usize],
    count: &'a [u32],
    bins: &'a PartnerBins,
    grid: &'a Grid,
    h: f64,
    periodic: bool,
}

impl BoundaryDraw<'_> {
    /// Fills `batch` (one candidate per entry); returns the number of
    /// candidates whose partner point is beyond a wall.
    #[inline(never)]
    fn fill(&self, rng: &mut Rng, batch: &mut [Candidate]) -> u64 {
        let mut beyond = 0;
        let nb = self.bins.lo.len();
        // two loops (the random draws, then the partner geometry): shorter
        // dependency chains per loop body, so more candidates overlap
        for bc in batch.iter_mut() {
            // two words per candidate (`dsmc_enskog.md` 13.2): the first
            // particle from the high 32 bits of the first (multiply-shift,
            // uniform on the `n_b` boundary particles), the bin and `u` from
            // its low 32 bits; the partner word
            let a = rng.next_u64();
            let li = (((a >> 32) * self.n_b as u64) >> 32) as usize;
            let r = rng.next_u64();
            let (bin, u) = self.bins.sample32(self.c, a);
            bc.kind = 1;
            bc.li = li;
            bc.r = r;
            bc.i = self.split + li;
            bc.u = u;
            bc.cb = self.c * nb + bin;
        }
        for bc in batch.iter_mut() {
            let (i, u, r, cb) = (bc.i, bc.u, bc.r, bc.cb);
            let yi = self.y[i] as f64;
            bc.yi = yi;
            bc.j = usize::MAX;
            let Some(cj) = cell_at(self.grid, self.h, self.periodic, yi - u) else {
                beyond += 1;
                continue;
            };
            if let Some((j, nj)) =
                gas_partner(self.base, self.count, cj, (cj == self.c).then_some(i), r)
            {
                bc.j = j;
                bc.nj = nj;
                bc.x = half_unit(r >> 32) * self.bins.major[cb] * self.gm;
                bc.k = nj as f64 * self.bins.chi[cb];
                bc.kb2 = envelope_kb2(bc.k, u);
            }
        }
        beyond
    }
}

/// The collision of two gas particles and its collisional transfer
/// (`dsmc_enskog.md` section 3), shared by every candidate kind.
struct GasPair<'a> {
    y: &'a [Real],
    h: f64,
    half: f64,
    periodic: bool,
    alpha: f64,
    sampling: bool,
    dy: f64,
    cells: usize,
}

impl GasPair<'_> {
    /// Collides `i` and `j` (`hv` the contact direction `s` from `j` to `i` if
    /// `is_unit`, else `h = (s.g) s`; the partner point at `y_i - sy`) and,
    /// when sampling, adds the collisional transfer to `coll`. Returns the
    /// energy dissipated.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn collide<const D: usize>(
        &self,
        gv: &mut Columns<'_, D>,
        coll: &mut [f64],
        i: usize,
        j: usize,
        hv: &[f64; D],
        sy: f64,
        is_unit: bool,
    ) -> f64 {
        let (vi, vj) = (gv.at(i), gv.at(j));
        let yi = self.y[i] as f64;
        let yj = yi - sy;
        let (mut a, mut b) = (vi, vj);
        let diss = if is_unit {
            collide_pair(&mut a, &mut b, 1.0, 1.0, self.alpha, hv)
        } else {
            collide_pair_h(&mut a, &mut b, 1.0, 1.0, self.alpha, hv, true)
        };
        gv.put(i, &a);
        gv.put(j, &b);
        if self.sampling {
            let (mut ei, mut ej) = (0.0, 0.0);
            for k in 0..D {
                ei += a[k] * a[k] - vi[k] * vi[k];
                ej += b[k] * b[k] - vj[k] * vj[k];
            }
            let de = 0.25 * (ei - ej);
            let x = [a[1] - vi[1], a[0] - vi[0], de];
            let (dy, cells, h, half) = (self.dy, self.cells, self.h, self.half);
            add_segment(coll, yj, yi, &x, dy, cells, h, half, self.periodic);
        }
        diss
    }
}

/// What the gas collisions of a cell change, with the geometry of
/// [`GasPair`]: the cell's random stream, the gas velocities, the
/// collisional-transfer sums and the energy dissipated.
struct CellGas<'a, 'c, const D: usize> {
    rng: &'a mut Rng,
    gv: &'a mut Columns<'c, D>,
    pair: &'a GasPair<'a>,
    coll: &'a mut [f64],
    dissipated: &'a mut f64,
}

/// The candidates of a cell whose only kind is the uniform proposal's gas
/// boundary candidate (section 2; no interior particles, no impurity
/// candidates), in a function of its own (`dsmc_enskog.md` 12.4): the same
/// words in the same order as the sequential loop of `collide_all` (kind
/// uniform, which also draws the first particle; partner word; direction).
struct UniformDraw<'a> {
    c: usize,
    total: f64,
    scale: f64,
    split: usize,
    n_b: usize,
    gm: f64,
    /// `chi_max N_max` over the cells within `sigma`.
    den: f64,
    cells: GasCells<'a>,
}

/// Counters of [`UniformDraw::run`] and [`SplitDraw`].
#[derive(Debug, Default)]
struct DrawTally {
    collisions: u64,
    /// Candidates above their majorant (uniform: `|s.g| > g_max`; split:
    /// `|v_i| > C`, stage 1 accepted with probability 1).
    violations: u64,
    beyond: u64,
    /// Largest `|s.g|` above `g_max` (uniform).
    viol: f64,
    /// Candidates past stage 1 (split).
    directed: u64,
}

/// The gas of the cells as the candidates of a cell see it: slots
/// `base[c]..base[c] + count[c]`, contact values, the grid.
#[derive(Clone, Copy)]
struct GasCells<'a> {
    base: &'a [usize],
    count: &'a [u32],
    chi: &'a [f64],
    grid: &'a Grid,
}

impl UniformDraw<'_> {
    /// Runs `ncand` candidates; the dissipated energy is added to
    /// `dissipated` collision by collision.
    #[inline(never)]
    fn run<const D: usize>(&self, ncand: u64, out: &mut CellGas<'_, '_, D>) -> DrawTally {
        let CellGas {
            rng,
            gv,
            pair,
            coll,
            dissipated,
        } = out;
        let mut t = DrawTally::default();
        let last = self.n_b.saturating_sub(1);
        let (c, gm) = (self.c, self.gm);
        for _ in 0..ncand {
            let mut u = unit(rng.next_u64()) * self.total;
            // the kind loop of the general path
            if u >= self.total {
                u -= self.total;
            }
            let li = ((u * self.scale) as i64 as usize).min(last);
            let r = rng.next_u64();
            let s: [f64; D] = uniform_direction(rng);
            let i = self.split + li;
            let yi = pair.y[i] as f64;
            let Some(cj) = cell_at(self.cells.grid, pair.h, pair.periodic, yi - s[1]) else {
                t.beyond += 1;
                continue;
            };
            let Some((j, nj)) = gas_partner(
                self.cells.base,
                self.cells.count,
                cj,
                (cj == c).then_some(i),
                r,
            ) else {
                continue;
            };
            let (vi, vj) = (gv.at(i), gv.at(j));
            let mut sg = 0.0;
            for k in 0..D {
                sg += s[k] * (vi[k] - vj[k]);
            }
            if sg >= 0.0 {
                continue;
            }
            let cm = cell_at(self.cells.grid, pair.h, pair.periodic, yi - 0.5 * s[1]).unwrap_or(c);
            let num = self.cells.chi[cm] * nj as f64;
            let lim = half_unit(r >> 32) * self.den * gm;
            if -sg > gm {
                t.violations += 1;
                t.viol = t.viol.max(-sg);
                if lim >= num * gm {
                    continue;
                }
            } else if lim >= num * (-sg) {
                continue;
            }
            **dissipated += pair.collide(gv, coll, i, j, &s, s[1], true);
            t.collisions += 1;
        }
        t
    }
}

/// Margin of the speed bound of the split proposal: `C^2 = SPLIT_MARGIN2 x
/// max |v|^2` over the cell's gas at its turn, so that a collision of the
/// cell's turn rarely raises a speed above `C` (counted as a violation, the
/// stage-1 acceptance then taken as 1; `dsmc_enskog.md` 14.3).
const SPLIT_MARGIN2: f64 = 1.1;

/// A contact direction `s` (the unit vector from the partner to the particle)
/// with density `(-s.v_hat)_+ / beta_d` for the particle's velocity `v` (`vn =
/// |v| > 0`), `beta_3 = pi`, `beta_2 = 2` (`dsmc_enskog.md` 14.2), returned
/// as `m` with `s = -m/|m|`: d = 3, `m = v + |v| n` with `n` uniform on the
/// sphere (the point `v_hat + n` of the unit sphere about `v_hat`, which
/// passes through the origin, seen from the origin: the cosine law about
/// `v_hat`); d = 2, `m = sqrt(1 - w^2) v + w v_perp` with `w` uniform on `[-1,
/// 1]` (`sin` of the angle to `v_hat` uniform); with `|m|^2 > 0`.
#[inline(always)]
fn split_direction<const D: usize>(v: &[f64; D], vn: f64, rng: &mut Rng) -> ([f64; D], f64) {
    let mut m = [0.0; D];
    if D == 3 {
        loop {
            let r = rng.next_u64();
            let a = 2.0 * half_unit(r >> 32) - 1.0;
            let b = 2.0 * half_unit(r & 0xFFFF_FFFF) - 1.0;
            let q = a * a + b * b;
            if q >= 1.0 {
                continue;
            }
            let f = 2.0 * (1.0 - q).sqrt() * vn;
            let n = [a * f, b * f, (1.0 - 2.0 * q) * vn];
            let mut m2 = 0.0;
            for k in 0..D {
                m[k] = v[k] + n[k];
                m2 += m[k] * m[k];
            }
            if m2 < 1e-24 * vn * vn {
                continue;
            }
            return (m, m2);
        }
    } else {
        let w = 2.0 * half_unit(rng.next_u64() & 0xFFFF_FFFF) - 1.0;
        let cw = (1.0 - w * w).max(0.0).sqrt();
        m[0] = cw * v[0] - w * v[1];
        m[1] = cw * v[1] + w * v[0];
        (m, norm2(&m))
    }
}

/// A directed candidate of the split proposal as [`SplitDraw::finish`]
/// takes it: the direction `m` (`s = -m/|m|`), `|m|^2`, `s_y`, and, if it
/// passed the velocity test on the current velocities, `(-s.g)/|m| = |m|
/// (-s.g)/|m|^2` (the impulse `h = (s.g) s` is `m` times it), else `None`.
struct Directed<const D: usize> {
    m: [f64; D],
    m2: f64,
    sy: f64,
    tested: Option<f64>,
}

/// `|m|^2`.
#[inline(always)]
fn norm2<const D: usize>(m: &[f64; D]) -> f64 {
    m.iter().map(|x| x * x).sum()
}

/// Stage 1 of a split candidate: accept with `|v_i|/C` (`x1 C < |v_i|`, in
/// squares), or always if `|v_i| > C` (a violation, counted by the caller).
#[inline(always)]
fn split_stage1(v2: f64, x1: f64, c2: f64) -> bool {
    (v2 > c2) | (x1 * x1 * c2 < v2)
}

/// The bound `B_c = max_k N(c + k) max_m chi(c + m)` of the split proposal
/// for every cell `c`, `k` over the partner cells within `r` cells (`r =
/// ceil(sigma/dy)`), `m` from `floor(k/2) - 1` to `floor(k/2) + 2`: the cells
/// that can hold the midpoint of a particle of `c` and a partner point in `c +
/// k` (`[lo_c + k dy/2, lo_c + (k/2 + 3/2) dy)`, one cell of margin each
/// side). Cells beyond a wall count 0 (wrapped if periodic). So `N_j chi(mid)
/// <= B_c` for every candidate of `c`.
fn split_pair_bound(count: &[usize], chi: &[f64], r: isize, periodic: bool) -> Vec<f64> {
    let cells = count.len() as isize;
    let at = |c: isize| -> Option<usize> {
        if periodic {
            Some(c.rem_euclid(cells) as usize)
        } else {
            (0..cells).contains(&c).then_some(c as usize)
        }
    };
    (0..cells)
        .map(|c| {
            let mut b = 0.0f64;
            for k in -r..=r {
                let Some(cp) = at(c + k) else { continue };
                let h = k.div_euclid(2);
                let mut cm = 0.0f64;
                for m in h - 1..=h + 2 {
                    if let Some(q) = at(c + m) {
                        cm = cm.max(chi[q]);
                    }
                }
                b = b.max(count[cp] as f64 * cm);
            }
            b
        })
        .collect()
}

/// Candidates of the split proposal whose stage 1 is tested together.
const SPLIT_BATCH: usize = 16;

/// The gas-gas candidates of the split proposal in cell `c`
/// (`dsmc_enskog.md` section 14). With `c_k = v_k` (the gas at rest on
/// average, a fixed frame for every pair), `(-s.g)_+ <= e = (-s.v_i)_+ +
/// (s.v_j)_+`: the share `theta_i = (-s.v_i)_+/e` of the kernel is proposed by
/// `i`, the share `theta_j` by `j` (as the first particle of its own cell,
/// with `-s`), and `theta_i + theta_j = 1`. A candidate: `i` uniform among the
/// cell's `n_c` gas particles (rate `n_c beta_d (w/dy) B C`, no factor 1/2);
/// accepted with `|v_i|/C` (stage 1, on `i` alone); `s` with density
/// `(-s.v_hat_i)_+/beta_d` ([`split_direction`]); `j` uniform among the `N_j`
/// gas particles of the cell of `y_i - sigma s_y` (none beyond a wall),
/// accepted with `N_j chi(y_i - sigma s_y/2)/B`, then with `(-s.g)_+/e` (stage
/// 2). The accepted `(j, s)` have the rate density `(w/dy) chi (-s.g)_+
/// theta_i`, `i`'s share of the Enskog kernel.
struct SplitDraw<'a> {
    c: usize,
    /// First slot and number of the cell's gas particles.
    g0: usize,
    n_c: usize,
    /// The speed bound `C^2` (squared) of the cell's gas, fixed at its turn
    /// (the candidate count was drawn with it).
    c2: f64,
    /// `B = max_k N(c + k) chi^(k)` over the partner cells within `sigma`,
    /// `chi^(k)` the largest contact value over the midpoint cells of the
    /// partner cell `c + k` ([`split_pair_bound`]).
    bound: f64,
    /// The speed bounds `C^2` of every cell (for cells whose turn is later:
    /// raised when a collision gives one of their particles a larger speed).
    c2cell: &'a [std::cell::Cell<f64>],
    cells: GasCells<'a>,
}

impl SplitDraw<'_> {
    /// `C^2 = SPLIT_MARGIN2 max |v|^2` over the cell's gas (current velocities).
    fn speed_bound<const D: usize>(gv: &Columns<'_, D>, a: usize, b: usize) -> f64 {
        // sixteen lanes of partial maxima (vectorised: two independent
        // chains of eight; a compare and select, the velocities being
        // finite), then the lanes
        let mut lanes = [0.0f32; 16];
        let (x, y, z) = (&gv.v[0][a..b], &gv.v[1][a..b], &gv.v[D - 1][a..b]);
        let zf = if D == 3 { 1.0f32 } else { 0.0 };
        let (xc, yc, zc) = (x.chunks_exact(16), y.chunks_exact(16), z.chunks_exact(16));
        let tail = (xc.remainder(), yc.remainder(), zc.remainder());
        for ((xs, ys), zs) in xc.zip(yc).zip(zc) {
            for k in 0..16 {
                let v2 = xs[k] * xs[k] + ys[k] * ys[k] + zf * zs[k] * zs[k];
                lanes[k] = if v2 > lanes[k] { v2 } else { lanes[k] };
            }
        }
        let mut m = lanes.iter().copied().fold(0.0f32, f32::max);
        for k in 0..tail.0.len() {
            m = m.max(tail.0[k] * tail.0[k] + tail.1[k] * tail.1[k] + zf * tail.2[k] * tail.2[k]);
        }
        // f32 sum of squares: relative rounding below 1e-6, inside the margin
        SPLIT_MARGIN2 * m as f64
    }

    /// One candidate with first particle `i` and stage-1 uniform `x1`;
    /// returns the pair if it collided. Not inlined: in [`SplitDraw::run`]
    /// it is the rare redo path, and `run` stays as fast as before the
    /// partner step was shared with it (measured).
    #[inline(never)]
    fn one<const D: usize>(
        &self,
        i: usize,
        x1: f64,
        out: &mut CellGas<'_, '_, D>,
        t: &mut DrawTally,
    ) -> Option<(usize, usize)> {
        let vi = out.gv.at(i);
        let v2 = norm2(&vi);
        if !split_stage1(v2, x1, self.c2) || v2 <= 0.0 {
            return None;
        }
        t.violations += u64::from(v2 > self.c2);
        t.directed += 1;
        // s = -m/|m|; the tests below are homogeneous in |m|
        let (m, m2) = split_direction(&vi, v2.sqrt(), out.rng);
        let sy = -m[1] / m2.sqrt();
        let yi = out.pair.y[i] as f64;
        let (cj, inside) = self.cell_valid(out.pair, yi - sy);
        if !inside {
            t.beyond += 1;
            return None;
        }
        let r = out.rng.next_u64();
        let last = out.gv.v[0].len() - 1;
        let (j, pass) = self.partner(out.pair, i, yi, sy, cj, r, last);
        if !pass {
            return None;
        }
        let dir = Directed {
            m,
            m2,
            sy,
            tested: None,
        };
        self.finish(i, j, cj, &dir, r, out, t)
    }

    /// The partner of a directed candidate of `i` (at `yi`, `s_y = sy`) in
    /// cell `cj`, from the partner word `r`: `j` uniform among the `N_j` gas
    /// particles of `cj` other than `i`, from the low 32 bits of `r`
    /// (multiply-shift); the rest of that product, uniform on `[0, 1)` given
    /// `j` up to `N_j 2^-32` (as the bins of section 13.2), tests `N_j
    /// chi(mid)/B` before `j`'s velocity is read. Returns `j` (a valid slot,
    /// at most `last`, even if `N_j = 0`, when the test fails) and whether the
    /// test passed.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn partner(
        &self,
        pair: &GasPair<'_>,
        i: usize,
        yi: f64,
        sy: f64,
        cj: usize,
        r: u64,
        last: usize,
    ) -> (usize, bool) {
        let same = cj == self.c;
        let nj = (self.cells.count[cj] as usize).saturating_sub(usize::from(same));
        let prod = (r & 0xFFFF_FFFF) * nj as u64;
        let cm = self.cell_valid(pair, yi - 0.5 * sy).0;
        let pass = half_unit(prod) * self.bound < nj as f64 * self.cells.chi[cm];
        let j0 = self.cells.base[cj] + (prod >> 32) as usize;
        ((j0 + usize::from(same & (j0 >= i))).min(last), pass)
    }

    /// [`cell_in_slab`] of `y` in the slab of `pair`.
    #[inline(always)]
    fn cell_valid(&self, pair: &GasPair<'_>, y: f64) -> (usize, bool) {
        cell_in_slab(self.cells.grid, pair.h, pair.periodic, y)
    }

    /// The velocity test of a directed candidate (the `N_j chi(mid)/B` test
    /// passed): with `v_i`, `v_j`, the direction `m` (`s = -m/|m|`) and the
    /// partner word `r`, accept with `(-s.g)_+/e`, `x = U |m| e < |m| (-s.g)`.
    /// Returns whether it passes and `|m| (-s.g)`.
    #[inline(always)]
    fn velocity_test<const D: usize>(
        vi: &[f64; D],
        vj: &[f64; D],
        m: &[f64; D],
        r: u64,
    ) -> (bool, f64) {
        let (mut si, mut sj) = (0.0, 0.0);
        for k in 0..D {
            si += m[k] * vi[k];
            sj -= m[k] * vj[k];
        }
        let sg = si + sj;
        let x = half_unit(r >> 32) * (si + sj.max(0.0));
        ((sg > 0.0) & (x < sg), sg)
    }

    /// `ncand` candidates (a cell without impurity candidates), in batches of
    /// [`SPLIT_BATCH`] (`dsmc_enskog.md` 14.4): 32 random bits per candidate
    /// for `i` (multiply-shift) and `x1` (the rest of the product); stage 1
    /// of the batch on the velocities at its start; for those that pass, the
    /// direction, the partner and the stage-2 pre-test, without branches, into
    /// a bit mask; then in order: a candidate whose `i` collided earlier in the
    /// batch is done again from the start ([`SplitDraw::one`], fresh words: the
    /// decision to redo does not depend on its own draws), one whose `j`
    /// collided is tested again on the current velocities, the others keep
    /// their mask bit. The decisions are those of the candidates one by one.
    #[inline(never)]
    fn run<const D: usize>(&self, ncand: u64, out: &mut CellGas<'_, '_, D>) -> DrawTally {
        let mut t = DrawTally::default();
        // first particles and partners as u32 slots (u32::MAX: no partner),
        // compared in lanes by the marking
        let mut idx = [u32::MAX; SPLIT_BATCH];
        let mut jj = [u32::MAX; SPLIT_BATCH];
        let mut x1 = [0.0f64; SPLIT_BATCH];
        let mut v2s = [0.0f64; SPLIT_BATCH];
        let mut mm = [[0.0f64; D]; SPLIT_BATCH];
        let mut vv = [[0.0f64; D]; SPLIT_BATCH];
        let mut vn = [0.0f64; SPLIT_BATCH];
        let mut dl = [0usize; SPLIT_BATCH];
        let mut rr = [0u64; SPLIT_BATCH];
        let mut ccj = [0usize; SPLIT_BATCH];
        let mut sys = [0.0f64; SPLIT_BATCH];
        let mut hfs = [0.0f64; SPLIT_BATCH];
        let mut m2s = [0.0f64; SPLIT_BATCH];
        let last = out.gv.v[0].len() - 1;
        let mut left = ncand;
        while left > 0 {
            let kb = left.min(SPLIT_BATCH as u64) as usize;
            left -= kb as u64;
            let mut pass1 = 0u32;
            let mut a = 0u64;
            for q in 0..kb {
                // 32 bits per candidate: i = (w n_c) >> 32 (multiply-shift)
                // and x1 from the rest of the product, uniform on [0, 1)
                // given i up to n_c 2^-32 (as the bins of section 13.2)
                if q % 2 == 0 {
                    a = out.rng.next_u64();
                }
                let w = if q % 2 == 0 { a >> 32 } else { a & 0xFFFF_FFFF };
                let prod = w * self.n_c as u64;
                let i = self.g0 + (prod >> 32) as usize;
                let v2 = norm2(&out.gv.at(i));
                idx[q] = i as u32;
                x1[q] = half_unit(prod);
                v2s[q] = v2;
                jj[q] = u32::MAX;
                pass1 |= u32::from(split_stage1(v2, x1[q], self.c2) & (v2 > 0.0)) << q;
            }
            // stage 2 of the candidates past stage 1, on the batch-start
            // velocities, in passes over them (short loop bodies whose
            // chains overlap): |v_i|; the direction; the partner and the
            // N_j chi(mid)/B test; the velocity test
            let mut nd = 0;
            let mut bits = pass1;
            while bits != 0 {
                let q = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                dl[nd] = q;
                nd += 1;
            }
            for &q in &dl[..nd] {
                t.violations += u64::from(v2s[q] > self.c2);
                vv[q] = out.gv.at(idx[q] as usize);
                vn[q] = v2s[q].sqrt();
            }
            t.directed += nd as u64;
            for &q in &dl[..nd] {
                (mm[q], m2s[q]) = split_direction(&vv[q], vn[q], out.rng);
            }
            let mut okm = 0u32;
            for &q in &dl[..nd] {
                let i = idx[q] as usize;
                let sy = -mm[q][1] / m2s[q].sqrt();
                let yi = out.pair.y[i] as f64;
                let (cj, inside) = self.cell_valid(out.pair, yi - sy);
                t.beyond += u64::from(!inside);
                let r = out.rng.next_u64();
                let (j, ntest) = self.partner(out.pair, i, yi, sy, cj, r, last);
                let ok = inside & ntest;
                rr[q] = r;
                ccj[q] = cj;
                sys[q] = sy;
                jj[q] = if ok { j as u32 } else { u32::MAX };
                okm |= u32::from(ok) << q;
            }
            let mut todo = 0u32;
            let mut bits = okm;
            while bits != 0 {
                let q = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let (vi, vj) = (vv[q], out.gv.at(jj[q] as usize));
                let (pass, sg) = Self::velocity_test(&vi, &vj, &mm[q], rr[q]);
                todo |= u32::from(pass) << q;
                hfs[q] = sg / m2s[q];
            }
            // todo: to be finished; retest: its velocities changed since
            // the test above (a partner of an earlier collision of the batch)
            let (mut redo, mut retest) = (0u32, 0u32);
            while (todo | redo) != 0 {
                let q = (todo | redo).trailing_zeros() as usize;
                let bit = 1u32 << q;
                let hit = if redo & bit != 0 {
                    redo &= !bit;
                    todo &= !bit;
                    self.one(idx[q] as usize, x1[q], out, &mut t)
                } else {
                    todo &= !bit;
                    let (i, j) = (idx[q] as usize, jj[q] as usize);
                    let dir = Directed {
                        m: mm[q],
                        m2: m2s[q],
                        sy: sys[q],
                        tested: (retest & bit == 0).then_some(hfs[q]),
                    };
                    self.finish(i, j, ccj[q], &dir, rr[q], out, &mut t)
                };
                if let Some((i, j)) = hit {
                    // the later candidates of the batch with i or j as first
                    // particle (redo) or partner (test again): the whole
                    // batch compared at once (u32 lanes), masked to q+1..kb
                    let (i, j) = (i as u32, j as u32);
                    let (mut ri, mut rj) = (0u32, 0u32);
                    for q2 in 0..SPLIT_BATCH {
                        ri |= u32::from((idx[q2] == i) | (idx[q2] == j)) << q2;
                        rj |= u32::from((jj[q2] == i) | (jj[q2] == j)) << q2;
                    }
                    let later = !((2u32 << q) - 1) & ((1u32 << kb) - 1);
                    redo |= ri & later;
                    todo |= rj & !ri & later;
                    retest |= rj & !ri & later;
                }
            }
        }
        t
    }

    /// The end of a directed candidate (`i`, its direction, partner `j` in
    /// cell `cj` past the `N_j chi(mid)/B` test, partner word `r`), on the current
    /// velocities: the velocity test (unless `dir` carries it), the collision.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn finish<const D: usize>(
        &self,
        i: usize,
        j: usize,
        cj: usize,
        dir: &Directed<D>,
        r: u64,
        out: &mut CellGas<'_, '_, D>,
        t: &mut DrawTally,
    ) -> Option<(usize, usize)> {
        let m = &dir.m;
        // h = (s.g) s = f m, f = |m| (-s.g)/|m|^2; the partner point at y_i - s_y
        let f = match dir.tested {
            Some(f) => f,
            None => {
                let (vi, vj) = (out.gv.at(i), out.gv.at(j));
                let (pass, sg) = Self::velocity_test(&vi, &vj, m, r);
                if !pass {
                    return None;
                }
                sg / dir.m2
            }
        };
        let hv = m.map(|x| x * f);
        *out.dissipated += out.pair.collide(out.gv, out.coll, i, j, &hv, dir.sy, false);
        t.collisions += 1;
        // the partner's cell `cj` (its turn may be later) keeps its speed bound
        let vj = out.gv.at(j);
        let b = SPLIT_MARGIN2 * norm2(&vj);
        let cell = &self.c2cell[cj];
        cell.set(cell.get().max(b));
        Some((i, j))
    }
}

/// Step (2) of a batch: bit `q` set if candidate `q` may be accepted on the
/// current velocities ([`envelope_pretest`]) or has `|g| > g_max` (to be
/// counted); void candidates and those of other kinds are left clear.
#[inline(never)]
fn pretest_mask<const D: usize>(batch: &[Candidate], v: &Columns<'_, D>, gm: f64) -> u32 {
    let mut todo = 0u32;
    // the columns sliced to one length: one bounds check per particle
    let n = v.v[0].len();
    let (c0, c1, c2) = (&v.v[0][..n], &v.v[1][..n], &v.v[D - 1][..n]);
    for (q, bc) in batch.iter().enumerate() {
        if bc.j == usize::MAX {
            continue;
        }
        let (i, j) = (bc.i, bc.j);
        let g = [
            c0[i] as f64 - c0[j] as f64,
            c1[i] as f64 - c1[j] as f64,
            c2[i] as f64 - c2[j] as f64,
        ];
        let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        let pass = envelope_pretest(bc.x, bc.k, bc.kb2, bc.u, &g) | (g2 > gm * gm);
        todo |= u32::from(pass) << q;
    }
    todo
}

/// Uniform double in `[0, 1)` from 32 random bits (the low 32 bits of `r`).
#[inline(always)]
fn half_unit(r: u64) -> f64 {
    (r & 0xFFFF_FFFF) as f64 * (1.0 / (1u64 << 32) as f64)
}

/// The candidate proposal a run uses: the config's, with
/// [`EnskogProposal::Auto`] (the default) resolved to split at every cell
/// width (until session 9 binned for cells wider than `2 sigma`, where split
/// is now the faster, `dsmc_enskog.md` 14.8).
pub fn resolved_proposal(p: Option<EnskogProposal>) -> EnskogProposal {
    match p.unwrap_or_default() {
        EnskogProposal::Auto => EnskogProposal::Split,
        q => q,
    }
}

/// The contact distance that makes a gas particle interior to its cell
/// ([`Set`]): `sigma = 1`, or infinite (no interior particles, no partition
/// after the flight) under the split proposal, whose gas candidates do not
/// use the interior particles.
fn gas_reach(cfg: &DsmcConfig) -> f64 {
    if resolved_proposal(cfg.numerics.enskog_proposal) == EnskogProposal::Split {
        f64::INFINITY
    } else {
        1.0
    }
}

/// Total solid angle `Omega_d`: `4 pi` (`d = 3`), `2 pi` (`d = 2`).
fn solid_angle(d: usize) -> f64 {
    if d == 3 { 4.0 * PI } else { 2.0 * PI }
}

impl<const D: usize> EnskogSlab<D> {
    /// A new run (validated by [`validate`]); initial state as in the
    /// Boltzmann engine: uniform density, Maxwellian at the temperature
    /// interpolated between thermal walls (or their mean), walls at rest
    /// unless their velocity is given. Case II is not supported (error).
    pub fn new(cfg: &DsmcConfig, opts: EnskogOptions, seed: u64) -> Result<Self> {
        let (dv, phi) = validate(cfg)?;
        if dv.d != D {
            return Err(DsmcError::invalid(
                "system.d",
                dv.d,
                format!("{D} for this engine"),
            ));
        }
        if cfg.drive.kind == DriveKind::CaseIi {
            return Err(DsmcError::invalid(
                "drive.kind",
                "case_ii",
                "none, elastic or case_i for the Enskog engine",
            ));
        }
        if cfg.drive.kind == DriveKind::CaseI && cfg.drive.xi == XiSource::Theory {
            return Err(DsmcError::invalid(
                "drive.xi",
                "theory",
                "measured for the Enskog engine (the dilute zeta* does not apply)",
            ));
        }
        let grid = Grid::new(dv.cells, dv.h, dv.cell_blocks);
        let t_hi = dv.t_upper;
        let therm = !opts.periodic
            && cfg.walls.lower.kind == WallKind::Thermal
            && cfg.walls.upper.kind == WallKind::Thermal;
        let walls = [
            Wall {
                kind: cfg.walls.lower.kind,
                temperature: 1.0,
                velocity: cfg.walls.lower.velocity.unwrap_or(0.0),
            },
            Wall {
                kind: cfg.walls.upper.kind,
                temperature: t_hi,
                velocity: cfg.walls.upper.velocity.unwrap_or(0.0),
            },
        ];
        let h = dv.h;
        let t_of = |y: f64| {
            let x = (y + 0.5 * h) / h;
            if therm {
                1.0 + (t_hi - 1.0) * x
            } else {
                0.5 * (1.0 + t_hi)
            }
        };
        let make = |set: u64, n: usize, mass: f64, reach: f64| {
            let mut rng = stream(seed, u64::MAX, set, PURPOSE_INIT);
            let mut y = Vec::with_capacity(n);
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                let yi = h * (rng.random::<f64>() - 0.5);
                let s = (t_of(yi) / mass).sqrt();
                let mut vi = [0.0; D];
                for vk in vi.iter_mut() {
                    let z: f64 = rng.sample(StandardNormal);
                    *vk = s * z;
                }
                y.push(yi);
                v.push(vi);
            }
            Set::new(y, v, mass, reach, &grid)
        };
        let gas = make(0, dv.n_gas, 1.0, gas_reach(cfg));
        let mut imp = Vec::new();
        let mut species = Vec::new();
        let (mut sigma0, mut omega, mut masses) = (Vec::new(), Vec::new(), Vec::new());
        for (k, s) in cfg.impurities.iter().enumerate() {
            imp.push(make(
                1 + k as u64,
                s.particles as usize,
                s.mu,
                0.5 * (1.0 + s.omega),
            ));
            species.push(SpeciesKernel {
                mass: s.mu,
                alpha0: s.alpha0,
                cross: units::cross_section(D, 0.5 * (1.0 + s.omega)),
            });
            sigma0.push(0.5 * (1.0 + s.omega));
            omega.push(s.omega);
            masses.push(s.mu);
        }
        let ns = species.len();
        let t_max = t_hi.max(1.0);
        let gmax = vec![3.0 * (2.0 * t_max).sqrt(); dv.cells];
        let mut gmax0 = vec![0.0; dv.cells * ns];
        for c in 0..dv.cells {
            for (k, sp) in species.iter().enumerate() {
                gmax0[c * ns + k] = 3.0 * (2.0 * t_max * 0.5 * (1.0 + 1.0 / sp.mass)).sqrt();
            }
        }
        let counts: Vec<f64> = gas.p.slots().3.iter().map(|&n| n as f64).collect();
        Ok(EnskogSlab {
            cfg: cfg.clone(),
            opts,
            dv,
            phi,
            seed,
            grid,
            walls,
            gas,
            imp,
            species,
            sigma0,
            omega,
            masses,
            step: 0,
            gmax,
            gmax0,
            n_avg: counts.clone(),
            ema_n: counts,
            ema_diss: vec![0.0; dv.cells],
            sampler: Sums::new(D, dv.cells, ns),
            coll: vec![0.0; dv.cells * 4],
            sampling: false,
            totals: EnskogTotals::default(),
            mon_energy: 0.0,
            mon_samples: 0,
            mon_steps: 0,
            monitor_steps: ((cfg.numerics.monitor_interval.unwrap_or(5.0) * dv.mean_free_time
                / dv.dt)
                .round() as u64)
                .max(1),
            history: Vec::new(),
            bins_gas: PartnerBins::new(1.0, dv.dy),
            bins_imp: cfg
                .impurities
                .iter()
                .map(|s| PartnerBins::new(0.5 * (1.0 + s.omega), dv.dy))
                .collect(),
        })
    }

    /// The complete state for a checkpoint ([`EnskogState`]).
    pub fn state(&self) -> EnskogState {
        let ps = |p: &Set<D>| {
            let (y, v, off) = p.sorted();
            ParticleState {
                off,
                y,
                v: v.iter().flat_map(|v| v.iter().copied()).collect(),
            }
        };
        EnskogState {
            config: self.cfg.clone(),
            options: self.opts,
            seed: self.seed,
            step: self.step,
            gas: ps(&self.gas),
            impurities: self.imp.iter().map(ps).collect(),
            gmax: self.gmax.clone(),
            gmax0: self.gmax0.clone(),
            ema: [
                self.n_avg.clone(),
                self.ema_n.clone(),
                self.ema_diss.clone(),
            ],
            sampler: self.sampler.clone(),
            collisional: self.coll.clone(),
            sampling: self.sampling,
            monitor: (self.mon_energy, self.mon_samples, self.mon_steps),
            history: self.history.clone(),
            totals: self.totals,
        }
    }

    /// Restore from a checkpoint (continues bit-identically). Errors
    /// ([`DsmcError::State`]) if the state does not fit its own config
    /// (particle counts, cell offsets, array lengths, non-finite values).
    pub fn from_state(st: EnskogState) -> Result<Self> {
        let mut e = EnskogSlab::<D>::new(&st.config, st.options, st.seed)?;
        let cells = e.dv.cells;
        let grid = e.grid.clone();
        let load = |p: &ParticleState,
                    n_expected: usize,
                    mass: f64,
                    reach: f64,
                    what: &str|
         -> Result<Set<D>> {
            let n = p.y.len();
            if n != n_expected {
                return Err(DsmcError::State(format!(
                    "{what}: {n} particles, the config gives {n_expected}"
                )));
            }
            if p.v.len() != n * D {
                return Err(DsmcError::State(format!(
                    "{what}: {n} positions but {} velocity components",
                    p.v.len()
                )));
            }
            let off_ok = p.off.len() == cells + 1
                && p.off[0] == 0
                && p.off[cells] == n
                && p.off.windows(2).all(|w| w[0] <= w[1]);
            if !off_ok {
                return Err(DsmcError::State(format!("{what}: bad cell offsets")));
            }
            if p.y.iter().chain(p.v.iter()).any(|x| !x.is_finite()) {
                return Err(DsmcError::State(format!(
                    "{what}: non-finite position or velocity"
                )));
            }
            let v: Vec<[f64; D]> =
                p.v.chunks(D)
                    .map(|c| std::array::from_fn(|k| c[k]))
                    .collect();
            // stored rounded to `f32` (exact for a state written by this
            // version; a state of the `f64` storage before session 5
            // continues from its rounded values)
            let p = Particles::from_sorted(&p.y, &v, &p.off, mass, &grid);
            Ok(Set::from_particles(p, reach, &grid))
        };
        if st.impurities.len() != e.imp.len() {
            return Err(DsmcError::State(format!(
                "{} impurity species in the state, {} in the config",
                st.impurities.len(),
                e.imp.len()
            )));
        }
        let reach = gas_reach(&e.cfg);
        e.gas = load(&st.gas, e.gas.p.len(), 1.0, reach, "gas")?;
        for (k, p) in st.impurities.iter().enumerate() {
            e.imp[k] = load(p, e.imp[k].p.len(), e.masses[k], e.sigma0[k], "impurity")?;
        }
        let check = DsmcError::check_state_len;
        check(st.gmax.len(), e.gmax.len(), "gmax")?;
        check(st.gmax0.len(), e.gmax0.len(), "gmax0")?;
        for a in &st.ema {
            check(a.len(), cells, "ema")?;
        }
        check(st.sampler.gas.len(), e.sampler.gas.len(), "sampler.gas")?;
        check(st.sampler.imp.len(), e.sampler.imp.len(), "sampler.imp")?;
        check(
            st.sampler.rates.len(),
            e.sampler.rates.len(),
            "sampler.rates",
        )?;
        check(st.collisional.len(), e.coll.len(), "collisional")?;
        e.step = st.step;
        e.gmax = st.gmax;
        e.gmax0 = st.gmax0;
        let [a, b, c] = st.ema;
        e.n_avg = a;
        e.ema_n = b;
        e.ema_diss = c;
        e.sampler = st.sampler;
        e.coll = st.collisional;
        e.sampling = st.sampling;
        (e.mon_energy, e.mon_samples, e.mon_steps) = st.monitor;
        e.history = st.history;
        e.totals = st.totals;
        Ok(e)
    }

    /// Re-place every impurity on a gas particle: species `k`'s particles take
    /// the position of a gas particle drawn uniformly (random stream
    /// `(seed, step, 1 + k, 11)`) and its velocity divided by `sqrt(mu_k)`,
    /// so that `n0/n` is uniform and `T0 = T` locally (`Lambda = 0`,
    /// `chi = 1` start). Used after the gas transient: the impurity profile
    /// then relaxes from `n0 ~ n` (a deviation of order `Lambda Delta ln T`)
    /// instead of from a uniform `n0` (order `Delta ln T`), which is slow for
    /// slowly diffusing (heavy or large) impurities, relaxation time
    /// `h^2/(pi^2 D0)`. Tracer limit: the gas is not affected. Large heavy
    /// impurities still need long transients (about 100 mean free times at
    /// `h = 12`, `omega = 2`, `phi = 0.1`), and their residual bias is not
    /// only towards `Lambda = 0` (`docs/derivations/enskog_dsmc_validation.md`
    /// section 7.3).
    pub fn place_impurities_on_gas(&mut self) {
        let n = self.gas.p.len();
        if n == 0 {
            return;
        }
        let (gy, gv, _) = self.gas.sorted();
        for k in 0..self.imp.len() {
            let mut rng = stream(self.seed, self.step, 1 + k as u64, PURPOSE_PLACE);
            let f = 1.0 / self.masses[k].sqrt();
            let m = self.imp[k].p.len();
            let (mut y, mut v) = (Vec::with_capacity(m), Vec::with_capacity(m));
            for _ in 0..m {
                let j = (((rng.next_u64() >> 32) * n as u64) >> 32) as usize;
                y.push(gy[j]);
                v.push(gv[j].map(|x| x * f));
            }
            self.imp[k] = Set::new(y, v, self.masses[k], self.sigma0[k], &self.grid);
        }
    }

    /// Monitor history (mean kinetic energy per gas particle, `<|v|^2>/2`,
    /// per `numerics.monitor_interval` dilute mean free times).
    pub fn monitor_history(&self) -> &[MonitorRecord] {
        &self.history
    }

    /// Steady-state test as [`crate::engine::Engine::steady_state`]: the mean
    /// energy of the last three monitor intervals differs from that of the
    /// three before by less than `sampling.steady_tol` (relative) and the
    /// minimum transient (`sampling.transient_min`, default three diffusive
    /// times `h^2/(pi^2 kappa)` with the dilute conductivity, at least 50
    /// mean free times) has passed; `timed_out` (and `steady`) once
    /// `sampling.transient_max` is reached.
    pub fn steady_state(&self) -> SteadyState {
        let tmft = self.time() / self.dv.mean_free_time;
        let tol = self.cfg.sampling.steady_tol;
        let tmin = self
            .cfg
            .sampling
            .transient_min
            .unwrap_or_else(|| default_transient(&self.dv));
        let h = &self.history;
        let mut de = f64::INFINITY;
        if h.len() >= 6 {
            let m = h.len();
            let a: f64 = h[m - 3..].iter().map(|r| r.energy).sum::<f64>() / 3.0;
            let b: f64 = h[m - 6..m - 3].iter().map(|r| r.energy).sum::<f64>() / 3.0;
            de = ((a - b) / a).abs();
        }
        let timed_out = tmft >= self.cfg.sampling.transient_max;
        SteadyState {
            steady: timed_out || (tmft >= tmin && de < tol),
            energy_change: de,
            wall_speed_change: 0.0,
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
            let left = self.monitor_steps.saturating_sub(self.mon_steps);
            self.advance(left.max(1));
        }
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

    /// An empty profile series with this run's cell centres and `h`.
    pub fn empty_series(&self) -> ProfileSeries {
        ProfileSeries {
            y: self.cell_centres(),
            h: self.dv.h,
            blocks: Vec::new(),
        }
    }

    /// Equilibrate ([`Self::equilibrate`]), then sample `sampling.blocks` blocks.
    pub fn run(&mut self) -> ProfileSeries {
        self.equilibrate();
        let mut s = self.empty_series();
        self.start_sampling();
        for _ in 0..self.cfg.sampling.blocks {
            s.blocks.push(self.sample_block());
        }
        s
    }

    fn monitor_tick(&mut self) {
        self.mon_steps += 1;
        // about 8 energy samples per monitor interval (an O(N) pass each)
        let every = (self.monitor_steps / 8).max(1);
        if self.mon_steps.is_multiple_of(every) {
            let n = self.gas.p.len();
            if n > 0 {
                let (_, v, base, count) = self.gas.p.slots();
                let mut e = 0.0;
                for c in 0..count.len() {
                    for i in base[c]..base[c] + count[c] as usize {
                        e += v.iter().map(|col| (col[i] as f64).powi(2)).sum::<f64>();
                    }
                }
                self.mon_energy += 0.5 * e / n as f64;
                self.mon_samples += 1;
            }
        }
        if self.mon_steps >= self.monitor_steps {
            let energy = if self.mon_samples > 0 {
                self.mon_energy / self.mon_samples as f64
            } else {
                0.0
            };
            self.history.push(MonitorRecord {
                time: self.time(),
                energy,
                wall_speed: self.walls[1].velocity,
                heating_ratio: 0.0,
            });
            self.mon_energy = 0.0;
            self.mon_samples = 0;
            self.mon_steps = 0;
        }
    }

    /// The configuration.
    pub fn config(&self) -> &DsmcConfig {
        &self.cfg
    }
    /// The Enskog options.
    pub fn options(&self) -> EnskogOptions {
        self.opts
    }
    /// Derived quantities (density, `h`, dilute mean free path and time, `dt`, cells, weight).
    pub fn derived(&self) -> &Derived {
        &self.dv
    }
    /// Mean volume fraction `phi = n V_d`.
    pub fn volume_fraction(&self) -> f64 {
        self.phi
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.step
    }
    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dv.dt
    }
    /// Counters.
    pub fn totals(&self) -> EnskogTotals {
        self.totals
    }
    /// Gas positions and velocities (a copy, in cell order).
    pub fn gas(&self) -> (Vec<f64>, Vec<[f64; D]>) {
        let (y, v, _) = self.gas.sorted();
        (y, v)
    }

    /// Heap bytes held by the gas storage (cell regions of `f32` columns with
    /// their slack, leaver lists, interior counts).
    fn bytes(&self) -> usize {
        self.gas.p.bytes() + self.gas.n_in.capacity() * 4 + self.gas.bounds.capacity() * 16
    }

    /// Advance `n` steps.
    pub fn advance(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Free flight of a set (walls, or periodic in y), the leavers moved to
    /// their new cells in place ([`Particles::flight_serial`]), then the
    /// interior particles first in each cell ([`Set::partition`]). Periodic:
    /// the flight `y + v_y dt`, wrapped into the slab, is done here (in
    /// double precision, stored rounded and kept between the walls rounded
    /// inwards to `f32`), and the storage only moves the leavers (a flight
    /// of duration 0).
    fn stream_set(&self, set: &mut Set<D>, key: u64) {
        let mut dt = self.dv.dt;
        if self.opts.periodic {
            let (h, half) = (self.dv.h, 0.5 * self.dv.h);
            let hh = {
                let x = half as Real;
                if x as f64 > half { x.next_down() } else { x }
            };
            let s = set.p.slots_mut();
            for c in 0..s.count.len() {
                for i in s.base[c]..s.base[c] + s.count[c] as usize {
                    let mut yn = s.y[i] as f64 + s.v[1][i] as f64 * dt;
                    yn -= h * ((yn + half) / h).floor();
                    s.y[i] = (yn as Real).clamp(-hh, hh);
                }
            }
            dt = 0.0;
        }
        set.p
            .flight_serial(&self.grid, dt, &self.walls, self.seed, self.step, key);
        set.partition();
    }

    /// Local contact values per cell from the running average of the count.
    fn contact_values(&self) -> (Vec<f64>, Vec<f64>) {
        let dim = dimension(D);
        let ns = self.species.len();
        let scale = self.dv.weight / self.dv.dy * particle_volume(D);
        let pmax = contact::max_volume_fraction(dim) * (1.0 - 1e-9);
        let mut chi = Vec::with_capacity(self.dv.cells);
        let mut chi0 = Vec::with_capacity(self.dv.cells * ns);
        for c in 0..self.dv.cells {
            let phi = (self.n_avg[c] * scale).min(pmax);
            if phi <= 0.0 {
                chi.push(1.0);
                chi0.extend(std::iter::repeat_n(1.0, ns));
                continue;
            }
            chi.push(contact::contact_value(dim, phi).unwrap_or(1.0));
            for k in 0..ns {
                chi0.push(contact::impurity_contact_value(dim, phi, self.omega[k]).unwrap_or(1.0));
            }
        }
        (chi, chi0)
    }

    /// Cell of position `y` (wrapped if periodic); `None` beyond a wall.
    #[inline(always)]
    fn cell_at(&self, y: f64) -> Option<usize> {
        cell_at(&self.grid, self.dv.h, self.opts.periodic, y)
    }

    /// One step: free flight, sort, kicks and non-local collisions cell by cell, sampling.
    pub fn step(&mut self) {
        let mut gas = std::mem::take(&mut self.gas);
        if self.step > 0 {
            self.stream_set(&mut gas, 0);
        }
        let mut imp = std::mem::take(&mut self.imp);
        if self.step > 0 {
            for (k, p) in imp.iter_mut().enumerate() {
                self.stream_set(p, 1 + k as u64);
            }
        }
        self.collide_all(&mut gas, &mut imp);
        self.gas = gas;
        self.imp = imp;
        self.step += 1;
        self.monitor_tick();
    }

    fn collide_all(&mut self, gas: &mut Set<D>, imp: &mut [Set<D>]) {
        let cells = self.dv.cells;
        let ns = self.species.len();
        let dt = self.dv.dt;
        let dy = self.dv.dy;
        let w_dy = self.dv.weight / dy;
        let eps = (dt / (self.cfg.drive.relax_time * self.dv.mean_free_time)).min(1.0);
        // local density average (for the contact value)
        let gcount0: Vec<usize> = gas.p.slots().3.iter().map(|&n| n as usize).collect();
        for c in 0..cells {
            let n = gcount0[c] as f64;
            self.n_avg[c] += eps * (n - self.n_avg[c]);
        }
        let (chi, chi0) = self.contact_values();
        let count = |c: usize| gcount0[c];
        // majorants of N and chi over the cells within reach
        let reach = |sig: f64| (sig / dy).ceil() as isize;
        let window_max = |c: usize, r: isize, f: &dyn Fn(usize) -> f64| {
            let mut m = 0.0f64;
            for o in -r..=r {
                let cc = c as isize + o;
                let cc = if self.opts.periodic {
                    cc.rem_euclid(cells as isize) as usize
                } else if cc < 0 || cc >= cells as isize {
                    continue;
                } else {
                    cc as usize
                };
                m = m.max(f(cc));
            }
            m
        };
        let proposal = resolved_proposal(self.cfg.numerics.enskog_proposal);
        // the gas-gas candidates of the split proposal (section 14); impurity
        // candidates (and the gas otherwise) binned for d = 3 unless uniform
        let split = proposal == EnskogProposal::Split;
        let binned = D == 3 && proposal != EnskogProposal::Uniform;
        let binned_gas = binned && !split;
        // the uniform proposal's majorants over the cells within sigma (its
        // gas candidates only)
        let uniform_gas = !binned_gas && !split;
        let gas_window = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
            if uniform_gas {
                (0..cells).map(|c| window_max(c, reach(1.0), f)).collect()
            } else {
                Vec::new()
            }
        };
        let nmax = gas_window(&|cc| count(cc) as f64);
        let chimax = gas_window(&|cc| chi[cc]);
        // the split proposal's bound per cell (N and chi jointly over the
        // partner cells within sigma and their midpoint cells)
        let split_bound: Vec<f64> = if split {
            split_pair_bound(&gcount0, &chi, reach(1.0), self.opts.periodic)
        } else {
            Vec::new()
        };
        let mut nmax0 = vec![0.0; cells * ns];
        let mut chimax0 = vec![0.0; cells * ns];
        for k in 0..ns {
            if binned {
                break;
            }
            let r = reach(self.sigma0[k]);
            for c in 0..cells {
                nmax0[c * ns + k] = window_max(c, r, &|cc| count(cc) as f64);
                chimax0[c * ns + k] = window_max(c, r, &|cc| chi0[cc * ns + k]);
            }
        }
        let mut bins_gas = std::mem::take(&mut self.bins_gas);
        let mut bins_imp = std::mem::take(&mut self.bins_imp);
        if binned {
            let counts: Vec<usize> = (0..cells).map(count).collect();
            if binned_gas {
                bins_gas.build(&counts, &chi, self.opts.periodic);
            }
            let mut chik = vec![0.0; cells];
            for (k, bk) in bins_imp.iter_mut().enumerate() {
                for c in 0..cells {
                    chik[c] = chi0[c * ns + k];
                }
                bk.build(&counts, &chik, self.opts.periodic);
            }
        }
        let omega_d = solid_angle(D);
        let cross_g = omega_d; // sigma = 1
        // total cross section over sigma^{d-1}: Int ds Theta(-s.g)(-s.g) = beta_d g
        let beta = if D == 3 { PI } else { 2.0 };
        let beta0: Vec<f64> = self
            .sigma0
            .iter()
            .map(|s| beta * s.powi(D as i32 - 1))
            .collect();
        let cross0: Vec<f64> = self
            .sigma0
            .iter()
            .map(|s| omega_d * s.powi(D as i32 - 1))
            .collect();
        let alpha = self.cfg.system.alpha;
        let case_i = self.cfg.drive.kind == DriveKind::CaseI;
        let sample_now = self.step.is_multiple_of(self.cfg.sampling.sample_every);
        let rs = rate_stride(ns);
        let mut rates = vec![0.0; cells * rs];
        let mut viol_g = vec![0.0f64; cells];
        let mut viol_0 = vec![0.0f64; cells * ns];
        let (h, half) = (self.dv.h, 0.5 * self.dv.h);
        let periodic = self.opts.periodic;
        let mut coll = std::mem::take(&mut self.coll);
        let sampling = self.sampling;
        // Moments are sampled at both ends of the free flight (before the
        // kicks and collisions, and after them), the trapezoidal rule for the
        // time average over the flight (a one-ended sample biases fluxes by O(dt)).
        if sampling && sample_now {
            add_moments(&mut self.sampler, gas, imp);
        }
        // The storage as slots (cell `c`: `base[c]..base[c] + count[c]`,
        // interior particles first, `n_in[c]` of them), velocities loaded into
        // `f64` and stored rounded once per collision.
        let (gy, mut gv, gbase, gcount, g_in) = {
            let Set { p, n_in, .. } = gas;
            let s = p.slots_mut();
            let y: &[Real] = s.y;
            (y, Columns { v: s.v }, s.base, s.count, &n_in[..])
        };
        let mut isets: Vec<_> = imp
            .iter_mut()
            .map(|set| {
                let Set { p, n_in, .. } = set;
                let s = p.slots_mut();
                let y: &[Real] = s.y;
                (y, Columns { v: s.v }, s.base, s.count, &n_in[..])
            })
            .collect();
        // One random stream per cell, `(seed, step, cell, 1)`, used first by the
        // cell's Case I kicks, then by its collisions.
        let mut rngs: Vec<Rng> = (0..cells)
            .map(|c| stream(self.seed, self.step, c as u64, PURPOSE_CELL))
            .collect();
        // Case I kicks of EVERY cell before any collision: a candidate of cell
        // c draws partners from cells c +- sigma/dy, and with kicks interleaved
        // cell by cell the partners of one side would be kicked and those of the
        // other not (a spurious temperature step of xi^2 dt across the particle,
        // felt only by the first particle of a pair: impurities always, gas
        // particles half the time; an identical impurity then drifts to the hot
        // wall, `dsmc_enskog.md` section 8).
        if case_i {
            for c in 0..cells {
                let rng = &mut rngs[c];
                let (g0, g1) = (gbase[c], gbase[c] + gcount[c] as usize);
                let en = self.ema_n[c];
                let xi2 = if en > 0.0 {
                    2.0 * self.ema_diss[c] / (D as f64 * en * dt)
                } else {
                    0.0
                };
                let x = xi2.max(0.0) * dt;
                let mut cv = Columns {
                    v: gv.v.each_mut().map(|col| &mut col[g0..g1]),
                };
                rates[c * rs + 2] += kick_gas_set(&mut cv, x, rng);
                for (k, (_, iv, ib, ic, _)) in isets.iter_mut().enumerate() {
                    let (a, b) = (ib[c], ib[c] + ic[c] as usize);
                    let mut cv = Columns {
                        v: iv.v.each_mut().map(|col| &mut col[a..b]),
                    };
                    rates[c * rs + 5 + 3 * k] +=
                        kick_test_set(&mut cv, x, species_mass(&self.species, k), rng);
                }
            }
        }
        // Cells are swept upwards on even steps and downwards on odd ones: the
        // partners of a candidate in the cells already swept have collided in
        // this step and the others not, a bias of order (collision rate x dt)
        // whose direction then alternates and cancels to first order in dt.
        let upwards = self.step.is_multiple_of(2);
        // Partners come from the cells within the largest contact distance:
        // read each cell's gas sequentially just before it enters that window
        // (`ahead` cells before its own turn), so the random partner accesses
        // hit the cache instead of memory (`dsmc_enskog.md` section 9).
        let smax = self.sigma0.iter().copied().fold(1.0f64, f64::max);
        let ahead = ((smax / dy).ceil() as usize + 1).min(cells);
        let sweep = |ci: usize| if upwards { ci } else { cells - 1 - ci };
        let mut touched_sum = 0.0;
        let mut batch = [Candidate::default(); BATCH];
        // (Only the velocities: the positions of a partner are never read,
        // those of the cell's own particles are read one cell ahead,
        // `dsmc_enskog.md` 13.3.)
        // split proposal: the read-ahead reads every velocity of the cell
        // and keeps its speed bound C^2, raised after every collision of one
        // of its particles until its turn (a partner of earlier cells)
        let c2cell = vec![std::cell::Cell::new(0.0f64); if split { cells } else { 0 }];
        let read_ahead = |c: usize, gv: &Columns<'_, D>, c2cell: &[std::cell::Cell<f64>]| {
            if split {
                let (a, b) = (gbase[c], gbase[c] + gcount[c] as usize);
                c2cell[c].set(SplitDraw::speed_bound(gv, a, b));
                0.0
            } else {
                touch_cell(gv, gbase, gcount, c)
            }
        };
        for ci in 0..ahead {
            touched_sum += read_ahead(sweep(ci), &gv, &c2cell);
        }
        touched_sum += touch_positions(gy, gbase, gcount, sweep(0));
        let gas_cells = GasCells {
            base: gbase,
            count: gcount,
            chi: &chi,
            grid: &self.grid,
        };
        // per-cell candidate kinds (buffers reused from cell to cell)
        let (mut kinds, mut kind_n, mut kind_scale) = (Vec::new(), Vec::new(), Vec::new());
        for ci in 0..cells {
            let c = sweep(ci);
            if ci + ahead < cells {
                touched_sum += read_ahead(sweep(ci + ahead), &gv, &c2cell);
            }
            if ci + 1 < cells {
                touched_sum += touch_positions(gy, gbase, gcount, sweep(ci + 1));
            }
            let rng = &mut rngs[c];
            let (g0, g1) = (gbase[c], gbase[c] + gcount[c] as usize);
            let n_c = g1 - g0;
            let (gm, gsplit) = (self.gmax[c], g0 + g_in[c] as usize);
            let (n_a, n_b) = (gsplit - g0, g1 - gsplit);
            // candidate rates: [gas interior, gas other, (species k interior, other)...]
            kinds.clear();
            kinds.resize(2 + 2 * ns, 0.0);
            // split proposal: the speed bound C^2 of the cell's gas
            let c2 = if split { c2cell[c].get() } else { 0.0 };
            if n_c >= 2 && !split {
                kinds[0] = 0.5 * n_a as f64 * beta * w_dy * (n_c - 1) as f64 * chi[c] * gm;
            }
            if n_c >= 1 {
                kinds[1] = if split {
                    n_c as f64 * beta * w_dy * split_bound[c] * c2.sqrt()
                } else if binned_gas {
                    0.5 * n_b as f64 * 2.0 * PI * w_dy * bins_gas.total[c] * gm
                } else {
                    0.5 * n_b as f64 * cross_g * w_dy * nmax[c] * chimax[c] * gm
                };
            }
            for k in 0..ns {
                let (_, _, ib, ic, i_in) = &isets[k];
                let (a0, a1, asp) = (ib[c], ib[c] + ic[c] as usize, ib[c] + i_in[c] as usize);
                let g0k = self.gmax0[c * ns + k];
                kinds[2 + 2 * k] =
                    (asp - a0) as f64 * beta0[k] * w_dy * n_c as f64 * chi0[c * ns + k] * g0k;
                kinds[3 + 2 * k] = if binned {
                    (a1 - asp) as f64
                        * 2.0
                        * PI
                        * self.sigma0[k].powi(2)
                        * w_dy
                        * bins_imp[k].total[c]
                        * g0k
                } else {
                    (a1 - asp) as f64
                        * cross0[k]
                        * w_dy
                        * nmax0[c * ns + k]
                        * chimax0[c * ns + k]
                        * g0k
                };
            }
            let total: f64 = kinds.iter().sum();
            // particles each kind draws from, and the factor that maps the
            // kind's share of the kind uniform to a particle (below)
            kind_n.clear();
            kind_n.extend(if split { [0, n_c] } else { [n_a, n_b] });
            for (_, _, _, ic, i_in) in &isets {
                let n_in = i_in[c] as usize;
                kind_n.extend([n_in, ic[c] as usize - n_in]);
            }
            kind_scale.clear();
            kind_scale.extend(
                kinds
                    .iter()
                    .zip(&kind_n)
                    .map(|(&r, &n)| if r > 0.0 { n as f64 / r } else { 0.0 }),
            );
            // the kind of a kind uniform rounded up to `total` (a kind with candidates)
            let last_kind = kinds.iter().rposition(|&r| r > 0.0).unwrap_or(0);
            let mut dissipated = 0.0;
            if total > 0.0 && total.is_finite() {
                let mean = total * dt;
                let ncand = match Poisson::new(mean) {
                    Ok(d) => {
                        let x: f64 = d.sample(rng);
                        x as u64
                    }
                    Err(_) => mean.round() as u64,
                };
                // The candidates (`dsmc_enskog.md` 11.2, 12.1). Binned gas
                // boundary and binned impurity candidates are gathered in
                // batches of up to `BATCH` consecutive candidates: (1) the
                // velocity-independent draws (kind, first particle, partner
                // word; for a gas boundary candidate also the bin, `u`, the
                // partner cell and `j`: positions, counts and tables do not
                // change during the cell's collisions); (2) for the gas
                // boundary candidates, the pre-test on the velocities at the
                // start of the batch, without branches; (3) every candidate of
                // the batch in order: a gas boundary candidate that failed (2)
                // is rejected unless its `i` or `j` collided earlier in the
                // batch (then it is tested again on the current velocities).
                // Every other candidate (interior, uniform proposal, d = 2)
                // first completes the pending batch, then is tested on its own
                // (sequential loop). The decisions are those of the sequential
                // loop; only the assignment of the random words differs (the
                // uniform proposal's words are in the order of the sequential
                // loop).
                let nb_gas = bins_gas.lo.len();
                // the pending batch: `kb` candidates, `todo` those to test in (3)
                let mut kb = 0usize;
                let mut todo = 0u32;
                let pair = GasPair {
                    y: gy,
                    h,
                    half,
                    periodic,
                    alpha,
                    sampling,
                    dy,
                    cells,
                };
                // the cell's gas state for the draws in functions of their own
                macro_rules! cell_gas {
                    () => {
                        CellGas {
                            rng: &mut *rng,
                            gv: &mut gv,
                            pair: &pair,
                            coll: &mut coll,
                            dissipated: &mut dissipated,
                        }
                    };
                }
                // gas collision of the pair (i, j): (i, j, s or h = (s.g) s,
                // s_y, whether s), s the unit vector from j to i
                macro_rules! collide_gas {
                    ($i:expr, $j:expr, $hv:expr, $sy:expr, $is_unit:expr) => {{
                        dissipated += pair.collide(&mut gv, &mut coll, $i, $j, &$hv, $sy, $is_unit);
                        self.totals.collisions += 1;
                        rates[c * rs] += 1.0;
                    }};
                }
                // an impurity candidate of kind `$kind` (species `(kind - 2)/2`,
                // interior if `kind` is even)
                macro_rules! impurity {
                    ($kind:expr, $li:expr, $r:expr) => {
                        'imp: {
                            let (kind, li, r) = ($kind, $li, $r);
                            let k = (kind - 2) / 2;
                            let interior = (kind - 2).is_multiple_of(2);
                            self.totals.impurity_candidates += 1;
                            let (iy, iv, ib, _, i_in) = &mut isets[k];
                            let (a0, asp) = (ib[c], ib[c] + i_in[c] as usize);
                            let gmk = self.gmax0[c * ns + k];
                            let (i, j, hv, is_unit) = if interior {
                                let i = a0 + li;
                                let j = g0 + (((r & 0xFFFF_FFFF) * n_c as u64) >> 32) as usize;
                                let (vi, vj) = (iv.at(i), gv.at(j));
                                let mut g = [0.0; D];
                                let mut g2 = 0.0;
                                for kk in 0..D {
                                    g[kk] = vi[kk] - vj[kk];
                                    g2 += g[kk] * g[kk];
                                }
                                let lim = half_unit(r >> 32) * gmk;
                                if g2 > gmk * gmk {
                                    viol_0[c * ns + k] = viol_0[c * ns + k].max(g2.sqrt());
                                } else if lim * lim >= g2 {
                                    break 'imp;
                                }
                                if binned {
                                    (i, j, interior_impulse(&g, g2, rng).0, false)
                                } else {
                                    let mut s = contact_direction(&g, g2, rng);
                                    for x in s.iter_mut() {
                                        *x = -*x;
                                    }
                                    (i, j, s, true)
                                }
                            } else if binned {
                                let i = asp + li;
                                let bk = &bins_imp[k];
                                let (bin, u) = bk.sample(c, rng.next_u64());
                                let yi = iy[i] as f64;
                                let Some(cj) = self.cell_at(yi - u) else {
                                    break 'imp;
                                };
                                let Some((j, nj)) = gas_partner(gbase, gcount, cj, None, r) else {
                                    break 'imp;
                                };
                                let (vi, vj) = (iv.at(i), gv.at(j));
                                let g = [vi[0] - vj[0], vi[1] - vj[1], vi[D - 1] - vj[D - 1]];
                                let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                                if g2 > gmk * gmk {
                                    viol_0[c * ns + k] = viol_0[c * ns + k].max(g2.sqrt());
                                }
                                let cb = c * bk.lo.len() + bin;
                                let den = bk.major[cb] * gmk;
                                let x = half_unit(r >> 32) * den;
                                let t = u / bk.sigma;
                                let kk = nj as f64 * bk.chi[cb];
                                if !envelope_pretest(x, kk, envelope_kb2(kk, t), t, &g) {
                                    break 'imp;
                                }
                                let cm = self.cell_at(yi - 0.5 * u).unwrap_or(c);
                                let num = chi0[cm * ns + k] * nj as f64;
                                let Some(hv) = boundary_contact::<D>(&g, t, num, x, den, rng)
                                else {
                                    break 'imp;
                                };
                                (i, j, hv, false)
                            } else {
                                let s: [f64; D] = uniform_direction(rng);
                                let i = asp + li;
                                let yi = iy[i] as f64;
                                let sk = self.sigma0[k];
                                let Some(cj) = self.cell_at(yi - sk * s[1]) else {
                                    break 'imp;
                                };
                                let Some((j, nj)) = gas_partner(gbase, gcount, cj, None, r) else {
                                    break 'imp;
                                };
                                let (vi, vj) = (iv.at(i), gv.at(j));
                                let mut sg = 0.0;
                                for kk in 0..D {
                                    sg += s[kk] * (vi[kk] - vj[kk]);
                                }
                                if sg >= 0.0 {
                                    break 'imp;
                                }
                                let cm = self.cell_at(yi - 0.5 * sk * s[1]).unwrap_or(c);
                                let num = chi0[cm * ns + k] * nj as f64;
                                let den = chimax0[c * ns + k] * nmax0[c * ns + k];
                                let lim = half_unit(r >> 32) * den * gmk;
                                if -sg > gmk {
                                    viol_0[c * ns + k] = viol_0[c * ns + k].max(-sg);
                                    if lim >= num * gmk {
                                        break 'imp;
                                    }
                                } else if lim >= num * (-sg) {
                                    break 'imp;
                                }
                                (i, j, s, true)
                            };
                            let mut a = iv.at(i);
                            let mut b = gv.at(j);
                            let sp = &self.species[k];
                            rates[c * rs + 4 + 3 * k] += if is_unit {
                                collide_test_particle(&mut a, &b, sp.mass, 1.0, sp.alpha0, &hv)
                            } else {
                                collide_pair_h(&mut a, &mut b, sp.mass, 1.0, sp.alpha0, &hv, false)
                            };
                            iv.put(i, &a);
                            self.totals.impurity_collisions += 1;
                            rates[c * rs + 3 + 3 * k] += 1.0;
                        }
                    };
                }
                // steps (2) and (3) of the pending batch of `kb` candidates (the
                // caller empties it)
                macro_rules! flush {
                    () => {{
                        todo |= pretest_mask(&batch[..kb], &gv, gm);
                        while todo != 0 {
                            let q = todo.trailing_zeros() as usize;
                            todo &= todo - 1;
                            let bc = batch[q];
                            if bc.kind != 1 {
                                impurity!(bc.kind, bc.li, bc.r);
                                continue;
                            }
                            let (i, j, u, yi, nj, cb) = (bc.i, bc.j, bc.u, bc.yi, bc.nj, bc.cb);
                            // passed the pre-test of (2) or collided since: test
                            // on the current velocities
                            let (vi, vj) = (gv.at(i), gv.at(j));
                            let g = [vi[0] - vj[0], vi[1] - vj[1], vi[D - 1] - vj[D - 1]];
                            let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
                            if g2 > gm * gm {
                                self.totals.violations += 1;
                                viol_g[c] = viol_g[c].max(g2.sqrt());
                            }
                            // the pre-test again (the velocities may have
                            // changed since (2)), without the midpoint cell
                            if !envelope_pretest(bc.x, bc.k, bc.kb2, u, &g) {
                                continue;
                            }
                            let cm = self.cell_at(yi - 0.5 * u).unwrap_or(c);
                            let num = chi[cm] * nj as f64;
                            let den = bins_gas.major[cb] * gm;
                            let Some(hv) = boundary_contact::<D>(&g, u, num, bc.x, den, rng) else {
                                continue;
                            };
                            collide_gas!(i, j, hv, u, false);
                            // gas boundary candidates later in the batch that
                            // involve i or j: tested in (3) whatever (2) said
                            for (q2, b2) in batch[..kb].iter().enumerate().skip(q + 1) {
                                let hit = (b2.i == i) | (b2.i == j) | (b2.j == i) | (b2.j == j);
                                if b2.j != usize::MAX && hit {
                                    todo |= 1 << q2;
                                }
                            }
                        }
                    }};
                }
                // only binned gas boundary candidates: step (1) by BoundaryDraw
                let only_boundary =
                    binned_gas && kinds.iter().enumerate().all(|(q, &r)| q == 1 || r == 0.0);
                let draw = BoundaryDraw {
                    c,
                    split: gsplit,
                    n_b,
                    gm,
                    y: gy,
                    base: gbase,
                    count: gcount,
                    bins: &bins_gas,
                    grid: &self.grid,
                    h,
                    periodic,
                };
                // uniform proposal, only gas boundary candidates: the
                // sequential loop in UniformDraw::run
                let only_uniform =
                    !binned && !split && kinds.iter().enumerate().all(|(q, &r)| q == 1 || r == 0.0);
                if only_uniform {
                    let run = UniformDraw {
                        c,
                        total,
                        scale: kind_scale[1],
                        split: gsplit,
                        n_b,
                        gm,
                        den: chimax[c] * nmax[c],
                        cells: gas_cells,
                    };
                    let mut out = cell_gas!();
                    let t = run.run(ncand, &mut out);
                    self.totals.candidates += ncand;
                    self.totals.collisions += t.collisions;
                    self.totals.violations += t.violations;
                    self.totals.beyond_wall += t.beyond;
                    rates[c * rs] += t.collisions as f64;
                    viol_g[c] = viol_g[c].max(t.viol);
                }
                let split_draw = SplitDraw {
                    c,
                    g0,
                    n_c,
                    c2,
                    bound: split_bound.get(c).copied().unwrap_or(0.0),
                    c2cell: &c2cell,
                    cells: gas_cells,
                };
                let mut st = DrawTally::default();
                let only_split =
                    split && kinds.iter().enumerate().all(|(q, &r)| q == 1 || r == 0.0);
                if only_split {
                    let mut out = cell_gas!();
                    st = split_draw.run(ncand, &mut out);
                    self.totals.candidates += ncand;
                }
                let mut left = if only_boundary { ncand } else { 0 };
                while left > 0 {
                    kb = left.min(BATCH as u64) as usize;
                    left -= kb as u64;
                    self.totals.candidates += kb as u64;
                    self.totals.beyond_wall += draw.fill(rng, &mut batch[..kb]);
                    flush!();
                    kb = 0;
                }
                for _ in 0..if only_boundary || only_uniform || only_split {
                    0
                } else {
                    ncand
                } {
                    let mut u = unit(rng.next_u64()) * total;
                    let mut kind = last_kind;
                    for (qq, r) in kinds.iter().enumerate() {
                        if u < *r {
                            kind = qq;
                            break;
                        }
                        u -= r;
                    }
                    // given the kind, u is uniform in [0, kinds[kind]): it also
                    // draws the first particle, uniformly among the kind's
                    // kind_n (one random word less per candidate)
                    let li = ((u * kind_scale[kind]) as i64 as usize)
                        .min(kind_n[kind].saturating_sub(1));
                    let r = rng.next_u64();
                    if kind < 2 {
                        self.totals.candidates += 1;
                    }
                    if split && kind == 1 {
                        if kb > 0 {
                            flush!();
                            kb = 0;
                        }
                        let i = g0 + li;
                        let x1 = half_unit(r);
                        let mut out = cell_gas!();
                        split_draw.one(i, x1, &mut out, &mut st);
                        continue;
                    }
                    if binned && kind != 0 {
                        // (1): into the batch
                        let bc = &mut batch[kb];
                        bc.kind = kind;
                        bc.li = li;
                        bc.r = r;
                        bc.j = usize::MAX;
                        if kind != 1 {
                            todo |= 1 << kb;
                        } else {
                            let i = gsplit + li;
                            let (bin, u) = bins_gas.sample(c, rng.next_u64());
                            let yi = gy[i] as f64;
                            bc.i = i;
                            bc.u = u;
                            bc.yi = yi;
                            bc.cb = c * nb_gas + bin;
                            if let Some(cj) = self.cell_at(yi - u) {
                                if let Some((j, nj)) =
                                    gas_partner(gbase, gcount, cj, (cj == c).then_some(i), r)
                                {
                                    bc.j = j;
                                    bc.nj = nj;
                                    let cb = bc.cb;
                                    bc.x = half_unit(r >> 32) * bins_gas.major[cb] * gm;
                                    bc.k = nj as f64 * bins_gas.chi[cb];
                                    bc.kb2 = envelope_kb2(bc.k, u);
                                }
                            } else {
                                self.totals.beyond_wall += 1;
                            }
                        }
                        kb += 1;
                        if kb == BATCH {
                            flush!();
                            kb = 0;
                        }
                        continue;
                    }
                    // the sequential loop: complete the pending batch first
                    if kb > 0 {
                        flush!();
                        kb = 0;
                    }
                    if kind >= 2 {
                        impurity!(kind, li, r);
                    } else if kind == 0 {
                        // interior: the partner is in c whatever s; draw j,
                        // accept with |g|/g_max, then s with density ~ |s.g|
                        let i = g0 + li;
                        let Some((j, _)) = gas_partner(gbase, gcount, c, Some(i), r) else {
                            continue;
                        };
                        let (vi, vj) = (gv.at(i), gv.at(j));
                        let mut g = [0.0; D];
                        let mut g2 = 0.0;
                        for k in 0..D {
                            g[k] = vi[k] - vj[k];
                            g2 += g[k] * g[k];
                        }
                        let lim = half_unit(r >> 32) * gm;
                        if g2 > gm * gm {
                            self.totals.violations += 1;
                            viol_g[c] = viol_g[c].max(g2.sqrt());
                        } else if lim * lim >= g2 {
                            continue;
                        }
                        if binned {
                            let (hv, sy) = interior_impulse(&g, g2, rng);
                            collide_gas!(i, j, hv, sy, false);
                        } else {
                            let mut s = contact_direction(&g, g2, rng);
                            for x in s.iter_mut() {
                                *x = -*x;
                            }
                            collide_gas!(i, j, s, s[1], true);
                        }
                    } else {
                        // uniform proposal
                        let s: [f64; D] = uniform_direction(rng);
                        let i = gsplit + li;
                        let yi = gy[i] as f64;
                        let Some(cj) = self.cell_at(yi - s[1]) else {
                            self.totals.beyond_wall += 1;
                            continue;
                        };
                        let Some((j, nj)) =
                            gas_partner(gbase, gcount, cj, (cj == c).then_some(i), r)
                        else {
                            continue;
                        };
                        let (vi, vj) = (gv.at(i), gv.at(j));
                        let mut sg = 0.0;
                        for k in 0..D {
                            sg += s[k] * (vi[k] - vj[k]);
                        }
                        if sg >= 0.0 {
                            continue;
                        }
                        let cm = self.cell_at(yi - 0.5 * s[1]).unwrap_or(c);
                        let num = chi[cm] * nj as f64;
                        let den = chimax[c] * nmax[c];
                        let lim = half_unit(r >> 32) * den * gm;
                        if -sg > gm {
                            self.totals.violations += 1;
                            viol_g[c] = viol_g[c].max(-sg);
                            if lim >= num * gm {
                                continue;
                            }
                        } else if lim >= num * (-sg) {
                            continue;
                        }
                        collide_gas!(i, j, s, s[1], true);
                    }
                }
                if kb > 0 {
                    flush!();
                }
                self.totals.collisions += st.collisions;
                self.totals.violations += st.violations;
                self.totals.beyond_wall += st.beyond;
                self.totals.split_directed += st.directed;
                rates[c * rs] += st.collisions as f64;
            }
            rates[c * rs + 1] += dissipated;
            if case_i {
                self.ema_n[c] += eps * (n_c as f64 - self.ema_n[c]);
                self.ema_diss[c] += eps * (dissipated - self.ema_diss[c]);
            }
        }
        for c in 0..cells {
            if viol_g[c] > self.gmax[c] {
                self.gmax[c] = viol_g[c];
            }
            for k in 0..ns {
                if viol_0[c * ns + k] > self.gmax0[c * ns + k] {
                    self.gmax0[c * ns + k] = viol_0[c * ns + k];
                }
            }
        }
        if sampling {
            self.sampler.steps += 1;
            for (a, b) in self.sampler.rates.iter_mut().zip(&rates) {
                *a += b;
            }
            for c in 0..cells {
                coll[c * 4 + 3] += chi[c];
            }
            if sample_now {
                add_moments(&mut self.sampler, gas, imp);
            }
        }
        std::hint::black_box(touched_sum);
        self.coll = coll;
        self.bins_gas = bins_gas;
        self.bins_imp = bins_imp;
    }

    /// Start sampling (resets the block accumulators).
    pub fn start_sampling(&mut self) {
        self.sampling = true;
        self.sampler.clear();
        self.coll.fill(0.0);
    }

    /// Steps per sampling block (`sampling.block_time` dilute mean free times).
    pub fn steps_per_block(&self) -> u64 {
        ((self.cfg.sampling.block_time * self.dv.mean_free_time / self.dv.dt).round() as u64).max(1)
    }

    /// Close the current block: time averages per cell of the fields of
    /// [`granseg_analysis::profile::field`] (with `pyy`, `pxy`, `qy` kinetic
    /// plus collisional) and of [`field_enskog`]; resets the accumulators.
    pub fn take_block(&mut self) -> BlockProfile {
        let sc = FieldScale {
            d: D,
            cells: self.dv.cells,
            dy: self.dv.dy,
            weight: self.dv.weight,
            dt: self.dv.dt,
        };
        let mut b = sums::to_block(&self.sampler, &sc, &self.masses);
        let duration = self.sampler.steps as f64 * self.dv.dt;
        let scale = if duration > 0.0 {
            self.dv.weight / (self.dv.dy * duration)
        } else {
            0.0
        };
        let steps = self.sampler.steps.max(1) as f64;
        let cells = self.dv.cells;
        let col = |q: usize| {
            (0..cells)
                .map(|c| self.coll[c * 4 + q] * scale)
                .collect::<Vec<f64>>()
        };
        let (pyy_c, pxy_c, qy_c) = (col(0), col(1), col(2));
        let chi: Vec<f64> = (0..cells).map(|c| self.coll[c * 4 + 3] / steps).collect();
        let add =
            |f: &mut std::collections::BTreeMap<String, Vec<f64>>, name: &str, extra: &[f64]| {
                if let Some(v) = f.get_mut(name) {
                    for (a, b) in v.iter_mut().zip(extra) {
                        *a += b;
                    }
                }
            };
        if let Some(p) = b.fields.get(field::PYY).cloned() {
            b.fields.insert(field_enskog::PYY_KINETIC.into(), p);
        }
        add(&mut b.fields, field::PYY, &pyy_c);
        add(&mut b.fields, field::PXY, &pxy_c);
        add(&mut b.fields, field::QY, &qy_c);
        b.fields.insert(field_enskog::PYY_COLLISIONAL.into(), pyy_c);
        b.fields.insert(field_enskog::PXY_COLLISIONAL.into(), pxy_c);
        b.fields.insert(field_enskog::QY_COLLISIONAL.into(), qy_c);
        b.fields.insert(field_enskog::CHI.into(), chi);
        self.sampler.clear();
        self.coll.fill(0.0);
        b
    }

    /// Advance one full block and return it (starts sampling if off).
    pub fn sample_block(&mut self) -> BlockProfile {
        if !self.sampling {
            self.start_sampling();
        }
        let left = self.steps_per_block().saturating_sub(self.sampler.steps);
        self.advance(left);
        self.take_block()
    }

    /// Cell centres.
    pub fn cell_centres(&self) -> Vec<f64> {
        (0..self.dv.cells)
            .map(|c| -0.5 * self.dv.h + (c as f64 + 0.5) * self.dv.dy)
            .collect()
    }

    /// Advance `transient` dilute mean free times, then sample `blocks` blocks.
    pub fn run_blocks(&mut self, transient: f64, blocks: usize) -> ProfileSeries {
        let n = (transient * self.dv.mean_free_time / self.dv.dt).round() as u64;
        self.advance(n);
        let mut s = ProfileSeries {
            y: self.cell_centres(),
            h: self.dv.h,
            blocks: Vec::new(),
        };
        self.start_sampling();
        for _ in 0..blocks {
            s.blocks.push(self.sample_block());
        }
        s
    }
}

/// Minimum transient in dilute mean free times: three diffusive times
/// `h^2/(pi^2 kappa)`, `kappa` the dilute conductivity over the heat capacity
/// per volume `n d/2` at `T- = 1`, at least 50 (as the Boltzmann engine).
fn default_transient(dv: &Derived) -> f64 {
    let kappa = units::lambda0(dv.d, 1.0) / (dv.density * dv.d as f64 / 2.0);
    let t = dv.h * dv.h / (PI.powi(2) * kappa);
    (3.0 * t / dv.mean_free_time).max(50.0)
}

fn species_mass(sp: &[SpeciesKernel], k: usize) -> f64 {
    sp[k].mass
}

/// Read the velocities of the gas in cell `c` sequentially, one value per
/// cache line (brings them into the cache ahead of the random partner
/// accesses); the returned sum only keeps the reads from being optimised away.
#[inline]
fn touch_cell<const D: usize>(v: &Columns<'_, D>, base: &[usize], count: &[u32], c: usize) -> f64 {
    let (a, b) = (base[c], base[c] + count[c] as usize);
    // one value per cache line (the hardware prefetcher streams the rest)
    let line = 64 / size_of::<Real>();
    let mut t = 0.0f32;
    for col in &v.v {
        for x in col[a..b].iter().step_by(line) {
            t += x;
        }
    }
    t as f64
}

/// [`touch_cell`] for the positions of the gas in cell `c`.
#[inline]
fn touch_positions(y: &[Real], base: &[usize], count: &[u32], c: usize) -> f64 {
    let (a, b) = (base[c], base[c] + count[c] as usize);
    let line = 64 / size_of::<Real>();
    y[a..b].iter().step_by(line).sum::<f32>() as f64
}

/// Add the moments of every cell (gas and impurities) to the sampler.
fn add_moments<const D: usize>(sampler: &mut Sums, gas: &mut Set<D>, imp: &mut [Set<D>]) {
    let ns = imp.len();
    let gs = gas_stride(D);
    let is = imp_stride(D);
    sampler.samples += 1;
    let cells = gas.n_in.len();
    let g = gas.p.slots_mut();
    let mut gv = Columns { v: g.v };
    let mut iv: Vec<_> = imp
        .iter_mut()
        .map(|p| {
            let s = p.p.slots_mut();
            (Columns { v: s.v }, s.base, s.count)
        })
        .collect();
    for c in 0..cells {
        let (a, b) = (g.base[c], g.base[c] + g.count[c] as usize);
        let cv = Columns {
            v: gv.v.each_mut().map(|col| &mut col[a..b]),
        };
        add_gas_moments(&cv, &mut sampler.gas[c * gs..(c + 1) * gs]);
        for (k, (v, base, count)) in iv.iter_mut().enumerate() {
            let (a, b) = (base[c], base[c] + count[c] as usize);
            let cv = Columns {
                v: v.v.each_mut().map(|col| &mut col[a..b]),
            };
            let o = (c * ns + k) * is;
            add_imp_moments(&cv, &mut sampler.imp[o..o + is]);
        }
    }
}

/// Add `sign(y_i - y_j) x L_cell` to every cell overlapped by the segment
/// between `yj` and `yi` (wrapped around `h` if periodic).
#[allow(clippy::too_many_arguments)]
#[inline]
fn add_segment(
    coll: &mut [f64],
    yj: f64,
    yi: f64,
    x: &[f64; 3],
    dy: f64,
    cells: usize,
    h: f64,
    half: f64,
    periodic: bool,
) {
    let sign = if yi >= yj { 1.0 } else { -1.0 };
    let (lo, hi) = if yi >= yj { (yj, yi) } else { (yi, yj) };
    let mut add_piece = |lo: f64, hi: f64| {
        let lo = lo.max(-half);
        let hi = hi.min(half);
        if hi <= lo {
            return;
        }
        let c0 = (((lo + half) / dy) as usize).min(cells - 1);
        let c1 = (((hi + half) / dy) as usize).min(cells - 1);
        for c in c0..=c1 {
            let a = -half + c as f64 * dy;
            let l = (hi.min(a + dy) - lo.max(a)).max(0.0);
            for q in 0..3 {
                coll[c * 4 + q] += sign * x[q] * l;
            }
        }
    };
    add_piece(lo, hi);
    if periodic {
        if lo < -half {
            add_piece(lo + h, hi + h);
        }
        if hi > half {
            add_piece(lo - h, hi - h);
        }
    }
}

/// The Enskog version of the issue-3 benchmark ([`crate::bench::fourier_config`]):
/// elastic Fourier flow, d = 3, `T+/T- = 2`, the same number of particles and
/// cells (200), and the same problem in the units of the **dense** gas: `h` =
/// 30 and `dt` = 0.07 Enskog mean free paths and times, `lambda_E = lambda/chi`
/// and `tau_E = tau/chi` (`lambda`, `tau` the dilute values at density `n`,
/// `chi` the Carnahan-Starling contact value at `phi`). So each particle makes
/// the same number of collisions per step (about `0.07/2` pairs) as in the
/// Boltzmann benchmark, the per-particle work of a step is shared by the same
/// number of collisions, and each cell holds the same number of particles;
/// `h_sigma = 30 lambda/chi`, `numerics.dt = 0.07/chi` (in dilute mean free
/// times, the config's unit). `docs/derivations/dsmc_enskog.md` section 9.
pub fn bench_config(particles: u64, phi: f64) -> DsmcConfig {
    bench_config_with(particles, phi, EnskogProposal::default())
}

/// [`bench_config`] with the given candidate proposal.
pub fn bench_config_with(particles: u64, phi: f64, proposal: EnskogProposal) -> DsmcConfig {
    let mut c = crate::bench::fourier_config(particles);
    let n = density_for_volume_fraction(3, phi);
    let chi = contact::contact_value(Dimension::Three, phi).unwrap_or(1.0);
    c.system.h = None;
    c.system.h_sigma = Some(30.0 * units::mean_free_path(3, n) / chi);
    c.system.density = Some(n);
    c.numerics.dt = Some(0.07 / chi);
    c.numerics.enskog_proposal = Some(proposal);
    c
}

/// Run the Enskog benchmark ([`bench_config`], binned proposal; one thread:
/// the Enskog step is sequential): `warmup` steps untimed, then `steps`
/// timed. Fields as in [`crate::bench::BenchResult`] (`threads = 1`); CPU
/// time from the thread scheduler statistics as in [`crate::bench::run`].
pub fn bench_run(
    particles: u64,
    phi: f64,
    warmup: u64,
    steps: u64,
    seed: u64,
) -> Result<crate::bench::BenchResult> {
    bench_run_config(&bench_config(particles, phi), warmup, steps, seed)
}

/// [`bench_run`] on a given Enskog config (d = 3).
pub fn bench_run_config(
    cfg: &DsmcConfig,
    warmup: u64,
    steps: u64,
    seed: u64,
) -> Result<crate::bench::BenchResult> {
    let particles = cfg.system.particles;
    let mut sim = EnskogSlab::<3>::new(cfg, EnskogOptions::default(), seed)?;
    sim.advance(warmup);
    let t0 = sim.totals();
    let c0 = crate::bench::cpu_seconds();
    let s0 = crate::bench::thread_cpu_ns();
    let start = std::time::Instant::now();
    sim.advance(steps);
    let seconds = start.elapsed().as_secs_f64();
    let cpu = match (s0, crate::bench::thread_cpu_ns()) {
        (Some(a), Some(b)) => crate::bench::cpu_seconds_between(&a, &b),
        _ => crate::bench::cpu_seconds() - c0,
    }
    .max(1e-9);
    let t1 = sim.totals();
    let coll = (t1.collisions - t0.collisions) as f64;
    let cand = (t1.candidates - t0.candidates) as f64;
    let moves = (steps * particles) as f64;
    let bytes = sim.bytes();
    Ok(crate::bench::BenchResult {
        particles,
        threads: 1,
        steps,
        seconds,
        collisions_per_s: coll / seconds,
        moves_per_s: moves / seconds,
        collisions_per_s_per_core: coll / seconds,
        cpu_seconds: cpu,
        collisions_per_cpu_s: coll / cpu,
        moves_per_cpu_s: moves / cpu,
        acceptance: coll / cand.max(1.0),
        bytes_per_particle: bytes as f64 / particles as f64,
    })
}

/// An Enskog run of either dimension (the config's `system.d` chooses), for
/// drivers that do not want the const generic.
#[derive(Debug, Clone)]
pub enum EnskogRun {
    /// Hard disks.
    Disks(EnskogSlab<2>),
    /// Hard spheres.
    Spheres(EnskogSlab<3>),
}

macro_rules! both_enskog {
    ($self:ident, $e:ident => $body:expr) => {
        match $self {
            EnskogRun::Disks($e) => $body,
            EnskogRun::Spheres($e) => $body,
        }
    };
}

impl EnskogRun {
    /// A new run (validated by [`validate`]).
    pub fn new(cfg: &DsmcConfig, opts: EnskogOptions, seed: u64) -> Result<Self> {
        match cfg.system.d {
            2 => Ok(EnskogRun::Disks(EnskogSlab::new(cfg, opts, seed)?)),
            _ => Ok(EnskogRun::Spheres(EnskogSlab::new(cfg, opts, seed)?)),
        }
    }
    /// Mean volume fraction.
    pub fn volume_fraction(&self) -> f64 {
        both_enskog!(self, e => e.volume_fraction())
    }
    /// Derived quantities.
    pub fn derived(&self) -> &Derived {
        both_enskog!(self, e => e.derived())
    }
    /// Counters.
    pub fn totals(&self) -> EnskogTotals {
        both_enskog!(self, e => e.totals())
    }
    /// Simulated time.
    pub fn time(&self) -> f64 {
        both_enskog!(self, e => e.time())
    }
    /// `n` steps.
    pub fn advance(&mut self, n: u64) {
        both_enskog!(self, e => e.advance(n))
    }
    /// Start sampling.
    pub fn start_sampling(&mut self) {
        both_enskog!(self, e => e.start_sampling())
    }
    /// Close the current block.
    pub fn take_block(&mut self) -> BlockProfile {
        both_enskog!(self, e => e.take_block())
    }
    /// Run one full block and return it.
    pub fn sample_block(&mut self) -> BlockProfile {
        both_enskog!(self, e => e.sample_block())
    }
    /// Advance `transient` dilute mean free times, then sample `blocks` blocks.
    pub fn run_blocks(&mut self, transient: f64, blocks: usize) -> ProfileSeries {
        both_enskog!(self, e => e.run_blocks(transient, blocks))
    }
    /// Re-place the impurities on gas particles ([`EnskogSlab::place_impurities_on_gas`]).
    pub fn place_impurities_on_gas(&mut self) {
        both_enskog!(self, e => e.place_impurities_on_gas())
    }
    /// The configuration.
    pub fn config(&self) -> &DsmcConfig {
        both_enskog!(self, e => e.config())
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        both_enskog!(self, e => e.step_count())
    }
    /// Steps per sampling block.
    pub fn steps_per_block(&self) -> u64 {
        both_enskog!(self, e => e.steps_per_block())
    }
    /// Steps accumulated in the current block.
    pub fn block_steps(&self) -> u64 {
        both_enskog!(self, e => e.block_steps())
    }
    /// Whether sampling is on.
    pub fn is_sampling(&self) -> bool {
        both_enskog!(self, e => e.is_sampling())
    }
    /// Stop accumulating.
    pub fn stop_sampling(&mut self) {
        both_enskog!(self, e => e.stop_sampling())
    }
    /// Steady-state test ([`EnskogSlab::steady_state`]).
    pub fn steady_state(&self) -> SteadyState {
        both_enskog!(self, e => e.steady_state())
    }
    /// Advance until steady ([`EnskogSlab::equilibrate`]).
    pub fn equilibrate(&mut self) -> SteadyState {
        both_enskog!(self, e => e.equilibrate())
    }
    /// Monitor history.
    pub fn monitor_history(&self) -> &[MonitorRecord] {
        both_enskog!(self, e => e.monitor_history())
    }
    /// An empty profile series with the cell centres and `h`.
    pub fn empty_series(&self) -> ProfileSeries {
        both_enskog!(self, e => e.empty_series())
    }
    /// Equilibrate, then sample `sampling.blocks` blocks.
    pub fn run(&mut self) -> ProfileSeries {
        both_enskog!(self, e => e.run())
    }
    /// The complete state for a checkpoint.
    pub fn state(&self) -> EnskogState {
        both_enskog!(self, e => e.state())
    }
    /// Restore from a checkpoint; the dimension is the state's `config.system.d`.
    pub fn from_state(st: EnskogState) -> Result<Self> {
        match st.config.system.d {
            2 => Ok(EnskogRun::Disks(EnskogSlab::from_state(st)?)),
            _ => Ok(EnskogRun::Spheres(EnskogSlab::from_state(st)?)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`split_direction`]: `s = -m/|m|` has the density `(-s.v_hat)_+/beta_d`.
    /// d = 3: `c = -s.v_hat` has density `2 c` on `[0, 1]`, so `c^2` is uniform
    /// (ten bins within 5 binomial errors), `<c> = 2/3`; the azimuth about
    /// `v_hat` is uniform (`<s.e1> = <s.e2> = 0`, `<(s.e1)^2> = <(s.e2)^2> =
    /// 1/4`). d = 2: the angle `psi` to `-v_hat` has density `cos(psi)/2`, so
    /// `sin(psi)` is uniform on `[-1, 1]`, `<cos psi> = pi/4`. Independent of
    /// the construction: moments of the law, for a velocity of any length.
    #[test]
    fn split_direction_follows_the_cosine_law() {
        let n = 400_000;
        let tol = |var: f64| 5.0 * (var / n as f64).sqrt();
        let mut rng = granseg_core::rng::stream(3, 1, 2, 9);
        // d = 3, a velocity along no axis
        let v: [f64; 3] = [0.3, -1.7, 0.9];
        let vn = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let vh = v.map(|x| x / vn);
        // e1, e2 normal to v_hat
        let e1 = {
            let a: [f64; 3] = [vh[1], -vh[0], 0.0];
            let l = (a[0] * a[0] + a[1] * a[1]).sqrt();
            a.map(|x| x / l)
        };
        let e2 = [
            vh[1] * e1[2] - vh[2] * e1[1],
            vh[2] * e1[0] - vh[0] * e1[2],
            vh[0] * e1[1] - vh[1] * e1[0],
        ];
        let (mut sc, mut s1, mut s2, mut s11, mut s22) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let mut bins = [0usize; 10];
        for _ in 0..n {
            let (m, _) = split_direction(&v, vn, &mut rng);
            let l = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
            let s = m.map(|x| -x / l);
            let dot = |a: &[f64; 3]| s[0] * a[0] + s[1] * a[1] + s[2] * a[2];
            let c = -dot(&vh);
            assert!(c >= -1e-12, "a receding direction: {c}");
            sc += c;
            let (a, b) = (dot(&e1), dot(&e2));
            s1 += a;
            s2 += b;
            s11 += a * a;
            s22 += b * b;
            bins[((c * c * 10.0) as usize).min(9)] += 1;
        }
        let nf = n as f64;
        assert!(
            (sc / nf - 2.0 / 3.0).abs() < tol(1.0 / 2.0 - 4.0 / 9.0),
            "<c>"
        );
        for (x, var) in [(s1 / nf, 0.25), (s2 / nf, 0.25)] {
            assert!(x.abs() < tol(var), "azimuth mean {x}");
        }
        // <(s.e1)^2> = (1 - <c^2>)/2 = 1/4, variance below 1/16
        for x in [s11 / nf, s22 / nf] {
            assert!(
                (x - 0.25).abs() < tol(1.0 / 16.0),
                "azimuth second moment {x}"
            );
        }
        for (k, &b) in bins.iter().enumerate() {
            let p = 0.1;
            let err = (nf * p * (1.0 - p)).sqrt();
            assert!((b as f64 - nf * p).abs() < 5.0 * err, "bin {k}: {b}");
        }
        // d = 2
        let v2: [f64; 2] = [-0.8, 0.45];
        let vn2 = (v2[0] * v2[0] + v2[1] * v2[1]).sqrt();
        let vh2 = v2.map(|x| x / vn2);
        let (mut cs, mut bins2) = (0.0, [0usize; 10]);
        for _ in 0..n {
            let (m, _) = split_direction(&v2, vn2, &mut rng);
            let l = (m[0] * m[0] + m[1] * m[1]).sqrt();
            let s = m.map(|x| -x / l);
            let c = -(s[0] * vh2[0] + s[1] * vh2[1]);
            let sn = -(s[0] * -vh2[1] + s[1] * vh2[0]);
            assert!(c >= -1e-12, "a receding direction: {c}");
            cs += c;
            bins2[(((sn + 1.0) * 5.0) as usize).min(9)] += 1;
        }
        // <cos^2 psi> = <1 - sin^2 psi> = 2/3
        let var = 2.0 / 3.0 - (PI / 4.0).powi(2);
        assert!((cs / nf - PI / 4.0).abs() < tol(var), "<cos psi>");
        for (k, &b) in bins2.iter().enumerate() {
            let err = (nf * 0.1 * 0.9).sqrt();
            assert!(
                (b as f64 - nf * 0.1).abs() < 5.0 * err,
                "d = 2 bin {k}: {b}"
            );
        }
    }

    /// [`split_pair_bound`] bounds `N_j chi(mid)` for every candidate: random
    /// positions in a cell and partner displacements `|t| <= 1` (the partner
    /// and midpoint cells from [`Grid::cell_of`], as the engine), slab and
    /// periodic, against random counts and contact values.
    #[test]
    fn split_pair_bound_bounds_every_candidate() {
        let mut rng = granseg_core::rng::stream(5, 0, 0, 3);
        for &(cells, h, periodic) in &[(40usize, 10.0, false), (37, 6.3, true), (9, 20.0, false)] {
            let grid = Grid::new(cells, h, 1);
            let dy = h / cells as f64;
            let count: Vec<usize> = (0..cells).map(|_| (rng.next_u64() % 50) as usize).collect();
            let chi: Vec<f64> = (0..cells)
                .map(|_| 1.0 + unit(rng.next_u64()) * 3.0)
                .collect();
            let b = split_pair_bound(&count, &chi, (1.0 / dy).ceil() as isize, periodic);
            for _ in 0..20_000 {
                let c = (rng.next_u64() % cells as u64) as usize;
                let y = -0.5 * h + (c as f64 + unit(rng.next_u64())) * dy;
                if grid.cell_of(y) != c {
                    continue;
                }
                let t = 2.0 * unit(rng.next_u64()) - 1.0;
                let wrap = |x: f64| {
                    if periodic {
                        x - h * ((x + 0.5 * h) / h).floor()
                    } else {
                        x
                    }
                };
                let (p, mid) = (wrap(y - t), wrap(y - 0.5 * t));
                if !periodic && p.abs() > 0.5 * h {
                    continue;
                }
                let v = count[grid.cell_of(p)] as f64 * chi[grid.cell_of(mid)];
                assert!(v <= b[c], "cell {c}, t = {t}: {v} > {}", b[c]);
            }
        }
    }

    /// [`azimuthal_mean`] against the midpoint rule of `(A - b cos phi)_+`
    /// (an independent quadrature), and its squeeze `A_+ <= F <= A_+ + b/pi`.
    #[test]
    fn azimuthal_mean_is_the_mean_over_the_azimuth() {
        let n = 200_000;
        for &(a, b) in &[
            (0.3, 1.0),
            (-0.3, 1.0),
            (0.0, 2.0),
            (-0.999, 1.0),
            (0.999, 1.0),
            (1.5, 1.0),
            (-1.5, 1.0),
            (0.7, 0.0),
            (-0.2, 0.0),
        ] {
            let q: f64 = (0..n)
                .map(|k| {
                    let phi = 2.0 * PI * (k as f64 + 0.5) / n as f64;
                    (a - b * phi.cos()).max(0.0)
                })
                .sum::<f64>()
                / n as f64;
            let f = azimuthal_mean(a, b);
            assert!((f - q).abs() < 1e-9, "a = {a}, b = {b}: {f} against {q}");
            let ap = f64::max(a, 0.0);
            assert!(f >= ap - 1e-15 && f <= ap + b / PI + 1e-15);
        }
    }

    /// The tabulated `M''` bounds the azimuthal mean for every direction of
    /// `g` (random directions and `|t|`, the exact [`azimuthal_mean`]), stays
    /// below `M'`, and is tighter than `M'` on average (`dsmc_enskog.md`
    /// 11.3: mean over `t` 0.554 against 0.597, plus the grid margin).
    #[test]
    fn tight_azimuthal_bound_bounds_the_azimuthal_mean() {
        let mut rng = stream(5, 0, 0, 0);
        for _ in 0..200_000 {
            let t0 = unit(rng.next_u64());
            let t1 = (t0 + 0.05 * unit(rng.next_u64())).min(1.0);
            let t = t0 + (t1 - t0) * unit(rng.next_u64());
            let g: [f64; 3] = uniform_direction(&mut rng);
            let (a, b) = (
                -t * g[1],
                (1.0 - t * t).sqrt() * (g[0] * g[0] + g[2] * g[2]).sqrt(),
            );
            let m = azimuthal_bound_tight(t0, t1);
            assert!(azimuthal_mean(a, b) <= m, "t = {t} in [{t0}, {t1}]");
            assert!(m <= azimuthal_bound(t1) + 1e-15);
        }
        let n = 1000;
        let mean: f64 = (0..n)
            .map(|k| azimuthal_bound_tight(k as f64 / n as f64, (k + 1) as f64 / n as f64))
            .sum::<f64>()
            / n as f64;
        println!("mean M'' over t: {mean}");
        assert!(mean < 0.565 && mean > 0.553, "mean M'' = {mean}");
    }
}
