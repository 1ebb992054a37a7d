//! The DSMC configuration: TOML tables `[system]`, `[[impurity]]`,
//! `[walls.lower]`, `[walls.upper]`, `[drive]`, `[numerics]`, `[sampling]`.
//!
//! Reduced units: gas mass `m = 1`, diameter `sigma = 1`, lower-wall
//! temperature `T- = 1`. Lengths given "in mean free paths" and times "in mean
//! free times" refer to the equilibrium hard-sphere values at the mean density
//! and at `T- = 1` ([`crate::units`]). Unknown keys are rejected
//! (`deny_unknown_fields`); [`DsmcConfig::validate`] names the key, the value
//! and the allowed range; [`DsmcConfig::warnings`] lists under-resolution.
//!
//! **Collision model and density.** `system.collision_model` chooses the
//! kinetic equation: `"boltzmann"` (default, [`crate::engine`]) or `"enskog"`
//! (moderately dense gas, non-local collisions, [`crate::enskog`]). The gas
//! density is given in one of three ways:
//!
//! | keys | density `n` (`sigma^-d`) | width `h` (`sigma`) |
//! | --- | --- | --- |
//! | `h` | `1/(sqrt(2) S_d)` (unit mean free path) | `h` |
//! | `h`, `phi` | `phi / V_d` | `h lambda(n)`, `lambda = 1/(sqrt(2) S_d n)` |
//! | `h_sigma`, `density` | `density` | `h_sigma` |
//! | `h_sigma`, `phi` | `phi / V_d` | `h_sigma` |
//!
//! with `V_d = pi sigma^3/6` (`d = 3`), `pi sigma^2/4` (`d = 2`) the particle
//! volume, so `phi = n V_d` is the solid volume fraction, and `S_d` the
//! cross-section of [`crate::units`] (`lambda` is always the *dilute* mean
//! free path; the Enskog one is `lambda/chi(phi)`). `phi` and `density`
//! exclude each other. `phi` must lie in `(0, 0.5)` for spheres and
//! `(0, 0.65)` for disks
//! ([`granseg_theory::gas::contact::max_volume_fraction`]; below freezing,
//! resp. the fluid-hexatic transition). An Enskog run needs a physical
//! density (`phi` or `density`, then with `phi = density V_d` in that range)
//! and a drive `none`, `elastic` or `case_i`.

use crate::error::{DsmcError, Result};
use crate::units;
use serde::{Deserialize, Serialize};

/// The complete configuration of a DSMC run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DsmcConfig {
    /// Format version of the config file; must be 1 when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<u32>,
    /// The gas and the slab.
    pub system: SystemConfig,
    /// Impurity (test-particle) species, TOML `[[impurity]]`.
    #[serde(default, rename = "impurity", skip_serializing_if = "Vec::is_empty")]
    pub impurities: Vec<ImpuritySpecies>,
    /// The two walls.
    #[serde(default)]
    pub walls: WallsConfig,
    /// Energy input: none/elastic, Case I thermostat, Case II shear.
    #[serde(default)]
    pub drive: DriveConfig,
    /// Time step, cells, parallel blocks.
    #[serde(default)]
    pub numerics: NumericsConfig,
    /// Steady-state detection and sampling blocks.
    #[serde(default)]
    pub sampling: SamplingConfig,
}

/// `[system]`: the gas and the slab geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemConfig {
    /// Spatial dimension, 2 (disks) or 3 (spheres).
    pub d: u32,
    /// Number of simulated gas particles.
    pub particles: u64,
    /// Slab width in mean free paths at the mean density (the usual choice).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h: Option<f64>,
    /// Slab width in gas diameters (absolute; needs `density`; excludes `h`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h_sigma: Option<f64>,
    /// Mean number density in `sigma^-d` (with `h_sigma`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Upper to lower wall temperature ratio `T+/T-` (`T- = 1`).
    #[serde(default = "one")]
    pub temperature_ratio: f64,
    /// Gas-gas coefficient of normal restitution `alpha` in (0, 1].
    #[serde(default = "one")]
    pub alpha: f64,
    /// Kinetic equation solved: `"boltzmann"` (default) or `"enskog"`.
    #[serde(default)]
    pub collision_model: CollisionModel,
    /// Solid volume fraction `phi = n V_d` (`V_3 = pi/6`, `V_2 = pi/4`), in
    /// `(0, 0.5)` for `d = 3`, `(0, 0.65)` for `d = 2`; gives the density
    /// instead of `density` (with `h` in mean free paths at that density, or
    /// with `h_sigma`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
}

/// `system.collision_model`: the kinetic equation the DSMC solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum CollisionModel {
    /// Inelastic Boltzmann equation (dilute gas, local collisions; [`crate::engine`]).
    #[default]
    Boltzmann,
    /// Inelastic Enskog equation (moderately dense gas: partner at contact
    /// distance, rate times the contact value `chi(phi)`; [`crate::enskog`]).
    Enskog,
}

/// `numerics.enskog_proposal`: how the Enskog engine proposes the contact
/// direction of a candidate whose partner cell depends on it
/// (`docs/derivations/dsmc_enskog.md` sections 2, 9 and 14). All sample the
/// same Enskog kernel exactly; they differ in the candidates per collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EnskogProposal {
    /// Contact direction uniform on the sphere, majorant `chi_max N_max g_max`
    /// over the cells within `sigma` (session 3; mean acceptance at most
    /// `<g>/(4 g_max)`), gas and impurity candidates.
    Uniform,
    /// d = 3 (the default in sessions 5-8): the partner displacement
    /// `sigma s_y` from bins of the cell width with a majorant per (cell, bin)
    /// and the azimuthal bound `M'(s_y)`, the azimuth drawn given `g` (about
    /// 1.5-2.5 times fewer candidates per collision); interior candidates in
    /// impulse form. For d = 2 the same as [`EnskogProposal::Uniform`]. Checks
    /// against the uniform proposal: `docs/derivations/enskog_dsmc_validation.md` 7.8.
    Binned,
    /// The default: [`EnskogProposal::Split`] at every cell width (until
    /// session 9 [`EnskogProposal::Binned`] for cells wider than two
    /// diameters, where split is now the faster, `dsmc_enskog.md` 14.8).
    #[default]
    Auto,
    /// d = 2 and 3 (session 9): the gas-gas kernel split
    /// between the two partners in proportion to their own speeds along the
    /// contact direction, `(-s.g)_+ <= (-s.v_i)_+ + (s.v_j)_+`: each particle
    /// proposes contact directions with density `(-s.v_i)_+` (its own share),
    /// its partner's share is proposed by the partner; no bound on `|g|` nor on
    /// the direction (`dsmc_enskog.md` section 14). Impurity candidates as with
    /// `binned` (d = 3) or `uniform` (d = 2).
    Split,
}

/// The config names (`"auto"`, `"uniform"`, `"binned"`, `"split"`), as in
/// `numerics.enskog_proposal`: for environment switches and command lines.
impl std::str::FromStr for EnskogProposal {
    type Err = DsmcError;
    fn from_str(s: &str) -> Result<Self> {
        use serde::de::IntoDeserializer;
        let de: serde::de::value::StrDeserializer<'_, serde::de::value::Error> =
            s.into_deserializer();
        Self::deserialize(de).map_err(|_| {
            DsmcError::invalid(
                "numerics.enskog_proposal",
                s,
                "one of \"auto\", \"uniform\", \"binned\", \"split\"",
            )
        })
    }
}

/// `[[impurity]]`: one species of test particles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpuritySpecies {
    /// Optional label (for output only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Mass ratio `mu = m0/m > 0`.
    pub mu: f64,
    /// Diameter ratio `omega = sigma0/sigma > 0`.
    pub omega: f64,
    /// Impurity-gas restitution `alpha0` in (0, 1].
    pub alpha0: f64,
    /// Number of simulated impurities (1 to the number of gas particles).
    pub particles: u64,
}

/// Kind of wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    /// Diffuse re-emission with full accommodation (flux-weighted Maxwellian).
    #[default]
    Thermal,
    /// Specular reflection `v_y -> -v_y` (tests, homogeneous states).
    Specular,
}

/// `[walls.lower]` or `[walls.upper]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    /// Thermal (default) or specular.
    #[serde(default)]
    pub kind: WallKind,
    /// Wall velocity along x (thermal walls; Case II finds it itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
}

/// `[walls]`: lower wall at `y = -h/2` (temperature `T- = 1`), upper wall at
/// `y = +h/2` (temperature `T+ = temperature_ratio`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WallsConfig {
    /// The wall at `y = -h/2`.
    #[serde(default)]
    pub lower: WallConfig,
    /// The wall at `y = +h/2`.
    #[serde(default)]
    pub upper: WallConfig,
}

/// Kind of energy input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DriveKind {
    /// No bulk forcing: walls only (Fourier flow if the walls are at rest,
    /// Couette flow if they move).
    #[default]
    None,
    /// As `none`, but checks `alpha = alpha0 = 1` (elastic Fourier/Couette).
    Elastic,
    /// Case I: white-noise thermostat with `xi^2(y)` balancing cooling locally.
    CaseI,
    /// Case II: no thermostat; antisymmetric wall speeds found by feedback so
    /// that viscous heating balances cooling in the bulk (uniform heat flux).
    CaseIi,
}

/// How Case I chooses the noise intensity `xi^2` of each cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum XiSource {
    /// `(d/2) n m xi^2 = ` measured dissipation rate per volume of the cell
    /// (running average): exact local balance, no theory (default).
    #[default]
    Measured,
    /// `m xi^2 = T zeta(n, T)`, `zeta = zeta* nu`, with the Maxwellian
    /// `zeta* = (d+2)(1-alpha^2)/(4d)`, or `drive.zeta_star` when given.
    Theory,
}

/// `[drive]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveConfig {
    /// none (default), elastic, case_i, case_ii.
    #[serde(default)]
    pub kind: DriveKind,
    /// Case I: source of `xi^2` (measured, default; or theory).
    #[serde(default)]
    pub xi: XiSource,
    /// Case I with `xi = "theory"`: reduced cooling rate `zeta* = zeta/nu` to
    /// use (for example with its Sonine correction); Maxwellian if omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta_star: Option<f64>,
    /// Case I: time constant of the running averages per cell, mean free times.
    #[serde(default = "default_relax_time")]
    pub relax_time: f64,
    /// Case II: initial guess of `U+ = -U-` (reduced, `sqrt(T-/m)`); estimated if omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_wall_speed: Option<f64>,
    /// Case II: feedback exponent `g` in `U <- U R^(-g/2)`, `R` = bulk heating/cooling, in (0, 1].
    #[serde(default = "default_gain")]
    pub feedback_gain: f64,
    /// Case II: bulk window of the feedback, leaving out this many mean free
    /// paths (at the mean density) next to each wall (default 3).
    #[serde(default = "default_bulk_margin")]
    pub bulk_margin: f64,
    /// Case II: length of one hold of the wall-speed search, mean free times
    /// (default: four thermal diffusion times `h^2/(pi^2 kappa)` at `T-`, and
    /// at least 12 monitor intervals;
    /// `crate::shear_control`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_time: Option<f64>,
    /// Case II: the search stops when the heat flux measured in a hold is
    /// uniform in the bulk, `|q_y(top) - q_y(bottom)| <= balance_tol` times the
    /// bulk dissipation (or within two error bars, if the statistics allow no
    /// better); default 0.002 (`crate::shear_control`).
    #[serde(default = "default_balance_tol")]
    pub balance_tol: f64,
}

impl Default for DriveConfig {
    fn default() -> Self {
        DriveConfig {
            kind: DriveKind::None,
            xi: XiSource::Measured,
            zeta_star: None,
            relax_time: default_relax_time(),
            initial_wall_speed: None,
            feedback_gain: default_gain(),
            bulk_margin: default_bulk_margin(),
            hold_time: None,
            balance_tol: default_balance_tol(),
        }
    }
}

/// `[numerics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct NumericsConfig {
    /// Time step in mean free times (default 0.05).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Number of cells along y (default: cell width a third of a mean free path).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells: Option<usize>,
    /// Number of cell blocks (units of parallel work; results depend on it,
    /// not on the thread count). Default `min(cells, 16)` (fewer block
    /// boundaries, fewer leavers through the block lists:
    /// `docs/derivations/dsmc_performance.md` section 9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_blocks: Option<usize>,
    /// Interval of the internal monitor (steady state, Case II feedback), mean free times (default 5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub monitor_interval: Option<f64>,
    /// Enskog engine only: the candidate proposal (default `auto`: `split`; `binned` is `uniform` for d = 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enskog_proposal: Option<EnskogProposal>,
}

/// `[sampling]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplingConfig {
    /// Accumulate moments every this many steps (rates are counted every step).
    #[serde(default = "default_sample_every")]
    pub sample_every: u64,
    /// Length of one sampling block, mean free times.
    #[serde(default = "default_block_time")]
    pub block_time: f64,
    /// Number of sampling blocks.
    #[serde(default = "default_blocks")]
    pub blocks: usize,
    /// Minimum transient before sampling, mean free times (default: three
    /// thermal diffusion times `h^2/(pi^2 kappa)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transient_min: Option<f64>,
    /// Maximum transient, mean free times (sampling starts then even if not steady).
    #[serde(default = "default_transient_max")]
    pub transient_max: f64,
    /// Relative tolerance of the steady-state test (energy, Case II wall speed).
    #[serde(default = "default_steady_tol")]
    pub steady_tol: f64,
}

impl Default for SamplingConfig {
    fn default() -> Self {
        SamplingConfig {
            sample_every: default_sample_every(),
            block_time: default_block_time(),
            blocks: default_blocks(),
            transient_min: None,
            transient_max: default_transient_max(),
            steady_tol: default_steady_tol(),
        }
    }
}

fn one() -> f64 {
    1.0
}
fn default_relax_time() -> f64 {
    10.0
}
fn default_gain() -> f64 {
    0.5
}
fn default_bulk_margin() -> f64 {
    3.0
}
fn default_balance_tol() -> f64 {
    0.002
}
fn default_sample_every() -> u64 {
    1
}
fn default_block_time() -> f64 {
    50.0
}
fn default_blocks() -> usize {
    20
}
fn default_transient_max() -> f64 {
    20000.0
}
fn default_steady_tol() -> f64 {
    0.005
}

/// Default time step, mean free times.
pub const DEFAULT_DT: f64 = 0.05;
/// Default cell width, mean free paths.
pub const DEFAULT_CELL_WIDTH: f64 = 1.0 / 3.0;
/// Smallest allowed slab width, mean free paths.
pub const MIN_H: f64 = 3.0;

/// Quantities derived from a validated configuration (reduced units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derived {
    /// Dimension.
    pub d: usize,
    /// Gas particles.
    pub n_gas: usize,
    /// Mean number density `n_mean` (sigma^-d).
    pub density: f64,
    /// Slab width `h` in sigma.
    pub h: f64,
    /// Mean free path at `n_mean` (sigma).
    pub mean_free_path: f64,
    /// Mean free time at `n_mean`, `T = 1`.
    pub mean_free_time: f64,
    /// Time step (reduced time units).
    pub dt: f64,
    /// Number of cells.
    pub cells: usize,
    /// Cell width `h/cells`.
    pub dy: f64,
    /// Cell blocks.
    pub cell_blocks: usize,
    /// Real particles per simulated particle and unit cross-section area,
    /// `w = n_mean h / N`; cell density is `N_c w/dy`.
    pub weight: f64,
    /// Upper wall temperature `T+` (`T- = 1`).
    pub t_upper: f64,
}

impl DsmcConfig {
    /// A minimal config: `d`, gas particles, `h` in mean free paths; everything else default.
    pub fn new(d: u32, particles: u64, h: f64) -> Self {
        DsmcConfig {
            version: None,
            system: SystemConfig {
                d,
                particles,
                h: Some(h),
                h_sigma: None,
                density: None,
                temperature_ratio: 1.0,
                alpha: 1.0,
                collision_model: CollisionModel::Boltzmann,
                phi: None,
            },
            impurities: Vec::new(),
            walls: WallsConfig::default(),
            drive: DriveConfig::default(),
            numerics: NumericsConfig::default(),
            sampling: SamplingConfig::default(),
        }
    }

    /// Parse from TOML text (errors name the unknown or malformed key).
    pub fn from_toml(text: &str) -> std::result::Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }

    /// Check every value; the first problem found is returned, naming the key,
    /// the value and the allowed range.
    pub fn validate(&self) -> Result<Derived> {
        let s = &self.system;
        if let Some(v) = self.version
            && v != 1
        {
            return Err(DsmcError::invalid("version", v, "1"));
        }
        if s.d != 2 && s.d != 3 {
            return Err(DsmcError::invalid(
                "system.d",
                s.d,
                "2 (disks) or 3 (spheres)",
            ));
        }
        let d = s.d as usize;
        if s.particles < 2 || s.particles > u32::MAX as u64 / 2 {
            return Err(DsmcError::invalid(
                "system.particles",
                s.particles,
                "an integer from 2 to 2147483647",
            ));
        }
        check_restitution("system.alpha", s.alpha)?;
        check_pos("system.temperature_ratio", s.temperature_ratio)?;
        let (density, h) = self.density_and_width()?;
        let lam = units::mean_free_path(d, density);
        if h / lam <= MIN_H {
            return Err(DsmcError::invalid(
                "system.h",
                format!("{} mean free paths", h / lam),
                format!(
                    "larger than {MIN_H} mean free paths (a slab of a few mean free paths has no bulk)"
                ),
            ));
        }
        let n_gas = s.particles as usize;
        for (k, imp) in self.impurities.iter().enumerate() {
            check_pos(&format!("impurity[{k}].mu"), imp.mu)?;
            check_pos(&format!("impurity[{k}].omega"), imp.omega)?;
            check_restitution(&format!("impurity[{k}].alpha0"), imp.alpha0)?;
            if imp.particles < 1 || imp.particles > s.particles {
                return Err(DsmcError::invalid(
                    format!("impurity[{k}].particles"),
                    imp.particles,
                    format!("an integer from 1 to system.particles = {}", s.particles),
                ));
            }
        }
        let tau = units::mean_free_time(d, density, 1.0);
        let dt_mft = self.numerics.dt.unwrap_or(DEFAULT_DT);
        if !(dt_mft.is_finite() && dt_mft > 0.0 && dt_mft <= 10.0) {
            return Err(DsmcError::invalid(
                "numerics.dt",
                dt_mft,
                "in (0, 10] mean free times",
            ));
        }
        let cells = self
            .numerics
            .cells
            .unwrap_or(((h / lam) / DEFAULT_CELL_WIDTH).ceil() as usize);
        if cells == 0 || cells > 1_000_000 {
            return Err(DsmcError::invalid(
                "numerics.cells",
                cells,
                "an integer from 1 to 1000000",
            ));
        }
        if (n_gas as f64) < 2.0 * cells as f64 {
            return Err(DsmcError::invalid(
                "system.particles",
                n_gas,
                format!(
                    "at least 2 per cell on average, i.e. >= {} for numerics.cells = {cells}",
                    2 * cells
                ),
            ));
        }
        let cell_blocks = self.numerics.cell_blocks.unwrap_or(cells.min(16));
        if cell_blocks == 0 || cell_blocks > cells || cell_blocks > 65535 {
            return Err(DsmcError::invalid(
                "numerics.cell_blocks",
                cell_blocks,
                format!("an integer from 1 to numerics.cells = {cells} (and <= 65535)"),
            ));
        }
        if let Some(mi) = self.numerics.monitor_interval {
            check_pos("numerics.monitor_interval", mi)?;
        }
        let dr = &self.drive;
        check_pos("drive.relax_time", dr.relax_time)?;
        if !(dr.feedback_gain > 0.0 && dr.feedback_gain <= 1.0) {
            return Err(DsmcError::invalid(
                "drive.feedback_gain",
                dr.feedback_gain,
                "in (0, 1]",
            ));
        }
        // The feedback window only matters for Case II; other drives ignore it.
        let margin_used = dr.kind == DriveKind::CaseIi;
        if !(dr.bulk_margin >= 0.0 && (!margin_used || 2.0 * dr.bulk_margin * lam < 0.9 * h)) {
            return Err(DsmcError::invalid(
                "drive.bulk_margin",
                dr.bulk_margin,
                format!(
                    "in [0, {:.3}) mean free paths (less than 0.45 h)",
                    0.45 * h / lam
                ),
            ));
        }
        if let Some(t) = dr.hold_time {
            check_pos("drive.hold_time", t)?;
        }
        check_pos("drive.balance_tol", dr.balance_tol)?;
        if let Some(z) = dr.zeta_star
            && !(z.is_finite() && z >= 0.0)
        {
            return Err(DsmcError::invalid("drive.zeta_star", z, "finite and >= 0"));
        }
        if let Some(u) = dr.initial_wall_speed
            && !(u.is_finite() && u >= 0.0)
        {
            return Err(DsmcError::invalid(
                "drive.initial_wall_speed",
                u,
                "finite and >= 0",
            ));
        }
        for (name, w) in [("lower", &self.walls.lower), ("upper", &self.walls.upper)] {
            if let Some(u) = w.velocity {
                if !u.is_finite() {
                    return Err(DsmcError::invalid(
                        format!("walls.{name}.velocity"),
                        u,
                        "finite",
                    ));
                }
                if dr.kind == DriveKind::CaseIi {
                    return Err(DsmcError::invalid(
                        format!("walls.{name}.velocity"),
                        u,
                        "omitted for drive.kind = \"case_ii\" (the wall speeds are found by feedback; use drive.initial_wall_speed)",
                    ));
                }
            }
        }
        match dr.kind {
            DriveKind::Elastic => {
                if s.alpha != 1.0 {
                    return Err(DsmcError::invalid(
                        "system.alpha",
                        s.alpha,
                        "1 for drive.kind = \"elastic\"",
                    ));
                }
                for (k, imp) in self.impurities.iter().enumerate() {
                    if imp.alpha0 != 1.0 {
                        return Err(DsmcError::invalid(
                            format!("impurity[{k}].alpha0"),
                            imp.alpha0,
                            "1 for drive.kind = \"elastic\"",
                        ));
                    }
                }
            }
            DriveKind::CaseIi
                if self.walls.lower.kind != WallKind::Thermal
                    || self.walls.upper.kind != WallKind::Thermal =>
            {
                return Err(DsmcError::invalid(
                    "walls.lower.kind/walls.upper.kind",
                    format!("{:?}/{:?}", self.walls.lower.kind, self.walls.upper.kind),
                    "thermal for drive.kind = \"case_ii\" (shear needs moving thermal walls)",
                ));
            }
            _ => {}
        }
        if s.collision_model == CollisionModel::Enskog {
            if dr.kind == DriveKind::CaseIi {
                return Err(DsmcError::invalid(
                    "drive.kind",
                    "\"case_ii\"",
                    "none, elastic or case_i for system.collision_model = \"enskog\"",
                ));
            }
            if dr.kind == DriveKind::CaseI && dr.xi == XiSource::Theory {
                return Err(DsmcError::invalid(
                    "drive.xi",
                    "\"theory\"",
                    "\"measured\" for system.collision_model = \"enskog\" (the dilute zeta* does not apply)",
                ));
            }
        }
        let sm = &self.sampling;
        if sm.sample_every == 0 {
            return Err(DsmcError::invalid(
                "sampling.sample_every",
                0,
                "an integer >= 1",
            ));
        }
        check_pos("sampling.block_time", sm.block_time)?;
        if sm.blocks == 0 {
            return Err(DsmcError::invalid("sampling.blocks", 0, "an integer >= 1"));
        }
        if let Some(t) = sm.transient_min
            && !(t.is_finite() && t >= 0.0)
        {
            return Err(DsmcError::invalid(
                "sampling.transient_min",
                t,
                "finite and >= 0 mean free times",
            ));
        }
        check_pos("sampling.transient_max", sm.transient_max)?;
        check_pos("sampling.steady_tol", sm.steady_tol)?;
        Ok(Derived {
            d,
            n_gas,
            density,
            h,
            mean_free_path: lam,
            mean_free_time: tau,
            dt: dt_mft * tau,
            cells,
            dy: h / cells as f64,
            cell_blocks,
            weight: density * h / n_gas as f64,
            t_upper: s.temperature_ratio,
        })
    }

    /// Under-resolution and other non-fatal problems (empty if fine or invalid).
    pub fn warnings(&self) -> Vec<String> {
        let Ok(dv) = self.validate() else {
            return Vec::new();
        };
        let mut w = Vec::new();
        let dy_mfp = dv.dy / dv.mean_free_path;
        if dy_mfp > 1.0 {
            w.push(format!(
                "numerics.cells = {}: cell width {dy_mfp:.3} mean free paths exceeds one mean free path (under-resolved)",
                dv.cells
            ));
        }
        let dt_mft = dv.dt / dv.mean_free_time;
        if dt_mft > 0.2 {
            w.push(format!(
                "numerics.dt = {dt_mft}: above a fifth of the mean free time (time-step bias)"
            ));
        }
        let ppc = dv.n_gas as f64 / dv.cells as f64;
        if ppc < 20.0 {
            w.push(format!(
                "system.particles = {}: only {ppc:.1} particles per cell on average (fluctuation bias; >= 20 recommended)",
                dv.n_gas
            ));
        }
        for (name, wall) in [("lower", &self.walls.lower), ("upper", &self.walls.upper)] {
            if wall.kind == WallKind::Specular && wall.velocity.unwrap_or(0.0) != 0.0 {
                w.push(format!(
                    "walls.{name}.velocity is ignored by a specular wall"
                ));
            }
            if self.drive.kind == DriveKind::CaseI && wall.velocity.unwrap_or(0.0) != 0.0 {
                w.push(format!("walls.{name}.velocity != 0 with drive.kind = \"case_i\" (Case I has walls at rest)"));
            }
        }
        if self.system.collision_model == CollisionModel::Boltzmann
            && let Some(phi) = self.system.phi
            && phi > 0.01
        {
            w.push(format!(
                "system.phi = {phi} with system.collision_model = \"boltzmann\": the Boltzmann \
                 equation has no excluded volume (phi only sets the density unit); use \
                 collision_model = \"enskog\" for a dense gas"
            ));
        }
        if self.drive.kind != DriveKind::CaseI && self.drive.zeta_star.is_some() {
            w.push(
                "drive.zeta_star is used only by drive.kind = \"case_i\" with xi = \"theory\""
                    .into(),
            );
        }
        w
    }
}

impl DsmcConfig {
    /// Mean number density `n` (`sigma^-d`) and slab width `h` (`sigma`) from
    /// `h`, `h_sigma`, `density`, `phi` (table in the module doc); checks the
    /// combination, the signs and the volume-fraction range.
    fn density_and_width(&self) -> Result<(f64, f64)> {
        let s = &self.system;
        let d = s.d as usize;
        let enskog = s.collision_model == CollisionModel::Enskog;
        if let (Some(n), Some(phi)) = (s.density, s.phi) {
            return Err(DsmcError::invalid(
                "system.phi",
                format!("{phi} (with system.density = {n})"),
                "given without system.density (phi = density V_d: give one of them)",
            ));
        }
        if let Some(phi) = s.phi {
            check_volume_fraction("system.phi", d, phi, phi)?;
        }
        let n_phi = s
            .phi
            .map(|phi| crate::enskog::density_for_volume_fraction(d, phi));
        let (density, h) = match (s.h, s.h_sigma, s.density, n_phi) {
            (Some(h), None, None, None) => {
                if enskog {
                    return Err(DsmcError::invalid(
                        "system.phi",
                        "none",
                        "given (or system.h_sigma with system.density) for system.collision_model = \"enskog\": the Enskog gas has a physical density",
                    ));
                }
                check_pos("system.h", h)?;
                (units::density_for_mean_free_path(d, 1.0), h)
            }
            (Some(h), None, None, Some(n)) => {
                check_pos("system.h", h)?;
                (n, h * units::mean_free_path(d, n))
            }
            (None, Some(hs), Some(n), None) => {
                check_pos("system.h_sigma", hs)?;
                check_pos("system.density", n)?;
                if enskog {
                    let phi = crate::enskog::volume_fraction(d, n);
                    check_volume_fraction("system.density", d, n, phi)?;
                }
                (n, hs)
            }
            (None, Some(hs), None, Some(n)) => {
                check_pos("system.h_sigma", hs)?;
                (n, hs)
            }
            _ => {
                return Err(DsmcError::invalid(
                    "system.h",
                    format!(
                        "{:?} (h_sigma = {:?}, density = {:?}, phi = {:?})",
                        s.h, s.h_sigma, s.density, s.phi
                    ),
                    "either h (in mean free paths) alone or with phi, or h_sigma (in sigma) with density or phi",
                ));
            }
        };
        Ok((density, h))
    }

    /// Solid volume fraction `phi = n V_d` of the mean density, if the config
    /// gives a physical density (`phi` or `density`); `None` for `h` alone.
    pub fn volume_fraction(&self) -> Option<f64> {
        let d = self.system.d as usize;
        self.system.phi.or_else(|| {
            self.system
                .density
                .map(|n| crate::enskog::volume_fraction(d, n))
        })
    }

    /// The same run with the slab width and the density in absolute units:
    /// `h_sigma` and `density` set from the validated values, `h` and `phi`
    /// removed, and `numerics.cells` fixed to the validated number (so that
    /// the round trip through `sigma` cannot change the default cell count).
    /// This is the form [`crate::enskog::EnskogRun::new`] takes.
    pub fn with_physical_density(&self) -> Result<DsmcConfig> {
        let dv = self.validate()?;
        let mut c = self.clone();
        c.system.h = None;
        c.system.phi = None;
        c.system.h_sigma = Some(dv.h);
        c.system.density = Some(dv.density);
        c.numerics.cells = Some(dv.cells);
        c.numerics.cell_blocks = Some(dv.cell_blocks);
        Ok(c)
    }
}

/// `phi` (derived from `key`'s `value`) in `(0, max)` of the dimension.
fn check_volume_fraction(key: &str, d: usize, value: f64, phi: f64) -> Result<()> {
    let dim = if d == 2 {
        granseg_core::Dimension::Two
    } else {
        granseg_core::Dimension::Three
    };
    let max = granseg_theory::gas::contact::max_volume_fraction(dim);
    if phi.is_finite() && phi > 0.0 && phi < max {
        return Ok(());
    }
    let what = if d == 2 { "disks" } else { "spheres" };
    if key == "system.phi" {
        Err(DsmcError::invalid(
            key,
            value,
            format!("in (0, {max}) for {what} (d = {d})"),
        ))
    } else {
        Err(DsmcError::invalid(
            key,
            format!("{value} (phi = {phi})"),
            format!(
                "in (0, {}) for {what} (d = {d}): phi = density V_d in (0, {max})",
                crate::enskog::density_for_volume_fraction(d, max)
            ),
        ))
    }
}

fn check_pos(key: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(DsmcError::invalid(key, v, "finite and > 0"))
    }
}

fn check_restitution(key: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(DsmcError::invalid(key, v, "in (0, 1]"))
    }
}
