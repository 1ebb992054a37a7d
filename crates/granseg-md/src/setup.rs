//! Setup of an MD run, in the TOML style of the DSMC solver (tables
//! `[system]`, `[[impurity]]`, `[walls.lower]`, `[walls.upper]`, `[drive]`,
//! `[numerics]`, `[sampling]`; unknown keys are errors).
//!
//! Reduced units: gas mass `m = 1`, gas diameter `sigma = 1`, lower-wall
//! temperature `T- = 1` (for periodic boxes the initial temperature sets the
//! unit). Coordinates: `x` (index 0) is the direction of wall motion, `y`
//! (index 1) is normal to the walls, `z` (index 2, spheres) is periodic.
//! Walls act on particle centres: a centre reflects at `y = -h/2` and
//! `y = +h/2` (the DSMC convention, so profiles are directly comparable).

use crate::error::{MdError, Result, non_negative, positive};
use serde::{Deserialize, Serialize};

/// The whole setup of an MD run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setup {
    /// Config format version (optional; only 1 exists).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub version: Option<u32>,
    /// Gas, box and restitution.
    pub system: SystemSpec,
    /// Impurity species (real particles at small concentration).
    #[serde(default)]
    pub impurity: Vec<ImpuritySpec>,
    /// Walls at `y = +-h/2`; absent means a fully periodic box.
    #[serde(default)]
    pub walls: Option<Walls>,
    /// Energy input: none (free cooling, or walls only), the white-noise
    /// thermostat (Case I) or sheared thermal walls (Case II).
    #[serde(default)]
    pub drive: Drive,
    /// Numerical parameters.
    #[serde(default)]
    pub numerics: Numerics,
    /// Slab sampling.
    #[serde(default)]
    pub sampling: Sampling,
}

/// `[system]`: dimension, gas particles, packing fraction, box, restitution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// Spatial dimension, 2 (disks) or 3 (spheres).
    pub d: u32,
    /// Number of gas particles (key `n` or `particles`).
    #[serde(alias = "particles")]
    pub n: usize,
    /// Solid volume (area) fraction of all particles, `phi = sum_i v_i / V`.
    pub phi: f64,
    /// Gas-gas coefficient of normal restitution in `(0, 1]`.
    pub alpha: f64,
    /// Slab width `h` (distance between the walls, along y). Absent: a cube
    /// (square) of volume `V = sum_i v_i / phi`. Present: `L_y = h` and the
    /// periodic lengths `L_x = L_z = (V/h)^{1/(d-1)}`.
    #[serde(default)]
    pub h: Option<f64>,
    /// Impurity-impurity restitution; absent means impurities do not collide
    /// with each other (the tracer limit), present means they collide with it.
    #[serde(default)]
    pub alpha_impurity_impurity: Option<f64>,
    /// Initial temperature of all species (default 1); between two thermal
    /// walls the start interpolates linearly between the wall temperatures instead.
    #[serde(default = "one")]
    pub temperature: f64,
    /// Master seed of the random streams.
    #[serde(default)]
    pub seed: u64,
}

fn one() -> f64 {
    1.0
}

/// `[[impurity]]`: one impurity species.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpuritySpec {
    /// Mass ratio `mu = m0/m > 0`.
    pub mu: f64,
    /// Diameter ratio `omega = sigma0/sigma > 0`.
    pub omega: f64,
    /// Impurity-gas restitution in `(0, 1]`.
    pub alpha0: f64,
    /// Number of impurity particles of this species (key `number` or `particles`).
    #[serde(alias = "particles")]
    pub number: usize,
}

/// `[walls.lower]` and `[walls.upper]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Walls {
    /// The wall at `y = -h/2`.
    pub lower: Wall,
    /// The wall at `y = +h/2`.
    pub upper: Wall,
}

/// Kind of wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    /// Diffuse re-emission with full accommodation: normal velocity from the
    /// flux-weighted (Rayleigh) law `P(v_n) ~ v_n exp(-m v_n^2/(2T))`,
    /// tangential components Maxwellian at `T`, shifted by the wall speed along x.
    Thermal,
    /// Specular reflection `v_y -> -v_y`.
    Specular,
}

/// One wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Thermal or specular.
    pub kind: WallKind,
    /// Wall temperature (thermal walls), `> 0`.
    #[serde(default = "one")]
    pub temperature: f64,
    /// Wall speed along x, `U`.
    #[serde(default)]
    pub velocity: f64,
}

/// Kind of bulk drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DriveKind {
    /// No bulk drive (free cooling in a box, or driving by the walls: Case II).
    #[default]
    None,
    /// White-noise thermostat (Case I): Gaussian velocity kicks
    /// `dv = xi sqrt(dt_kick) N(0, 1)` per component, same `xi^2` for all species.
    WhiteNoise,
    /// Case II: sheared thermal walls, `U- = -U`, `U+ = +U` along x, no bulk
    /// drive. `U` is `drive.wall_speed` if given; otherwise (inelastic gas) it
    /// is found during the transient by the Case II controller shared with the
    /// DSMC solver ([`granseg_analysis::shear_control`]): coarse feedback on
    /// the bulk ratio `R` of viscous heating to gas-gas dissipation, then holds
    /// at fixed `U` with secant steps until the measured heat flux is uniform
    /// in the bulk, `|q_y(top) - q_y(bottom)| <= drive.balance_tol` times the
    /// bulk dissipation. Sampling starts once the search is finished and the
    /// slab has relaxed at the final speed. Elastic gas without
    /// `drive.wall_speed`: `U = 0`.
    CaseIi,
}

/// How `xi^2` is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Xi2Rule {
    /// Local balance (default): in every slab `m xi^2 = 2 Q/(d n)`, with `Q`
    /// the measured gas-gas energy loss per unit volume and time (running
    /// average over `drive.balance_time`), i.e. `m xi^2 = T zeta` locally.
    #[default]
    LocalBalance,
    /// A fixed, uniform `xi^2` (`drive.xi2`).
    Fixed,
}

/// `[drive]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// `none` or `white_noise`.
    #[serde(default)]
    pub kind: DriveKind,
    /// `local_balance` or `fixed`.
    #[serde(default)]
    pub rule: Xi2Rule,
    /// `xi^2` for the `fixed` rule (velocity variance per unit time per component).
    #[serde(default)]
    pub xi2: f64,
    /// Interval between kicks in units of the initial Enskog mean free time
    /// `1/nu_E` (default 0.1).
    #[serde(default = "default_kick")]
    pub kick_interval: f64,
    /// Averaging time of the local balance in units of the initial mean free time
    /// (default 20).
    #[serde(default = "default_balance")]
    pub balance_time: f64,
    /// Remove the mass-weighted mean kick in every slab (keeps the total
    /// momentum fixed; default true for periodic boxes, false with walls).
    #[serde(default)]
    pub remove_drift: Option<bool>,
    /// Case II: the wall speed `U = U+ = -U-` (given: no feedback).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_speed: Option<f64>,
    /// Case II feedback: starting `U` (default: the Navier-Stokes simple-shear
    /// estimate `U = 0.65 a* nu h`, `a* = sqrt(d zeta*_M/2)`, `nu` at the mean
    /// density and `T = max(2, T+)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_wall_speed: Option<f64>,
    /// Case II: exponent `g` in `(0, 2]` of the coarse feedback
    /// `U <- U R^(-g/2)`, `R` = bulk heating over bulk dissipation (default 0.5).
    #[serde(default = "default_gain")]
    pub feedback_gain: f64,
    /// Case II: the bulk window of the controller leaves out this many dilute
    /// mean free paths (at the mean density) next to each wall (default 3).
    #[serde(default = "default_bulk_margin")]
    pub bulk_margin: f64,
    /// Case II: length of one hold of the wall-speed search, in initial mean
    /// free times (default: four thermal diffusion times `h^2/(pi^2 kappa)` at
    /// `T-` and the mean density, and at least 12 monitor intervals;
    /// [`granseg_analysis::shear_control`]). The DSMC key of the same name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_time: Option<f64>,
    /// Case II: the search stops when the heat flux measured in a hold is
    /// uniform in the bulk, `|q_y(top) - q_y(bottom)| <= balance_tol` times the
    /// bulk dissipation (or within two error bars, if the statistics allow no
    /// better); default 0.002. The DSMC key of the same name.
    #[serde(default = "default_balance_tol")]
    pub balance_tol: f64,
}

fn default_balance_tol() -> f64 {
    0.002
}

fn default_gain() -> f64 {
    0.5
}
fn default_bulk_margin() -> f64 {
    3.0
}

fn default_kick() -> f64 {
    0.1
}
fn default_balance() -> f64 {
    20.0
}

impl Default for Drive {
    fn default() -> Self {
        Drive {
            kind: DriveKind::None,
            rule: Xi2Rule::LocalBalance,
            xi2: 0.0,
            kick_interval: default_kick(),
            balance_time: default_balance(),
            remove_drift: None,
            wall_speed: None,
            initial_wall_speed: None,
            feedback_gain: default_gain(),
            bulk_margin: default_bulk_margin(),
            hold_time: None,
            balance_tol: default_balance_tol(),
        }
    }
}

/// `[numerics]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Numerics {
    /// TC model (Luding and McNamara 1998): a collision of a particle whose
    /// previous collision happened less than `t_c` ago is elastic. In units of
    /// the initial Enskog mean free time (default 1e-5; 0 disables it).
    #[serde(default = "default_tc")]
    pub t_c: f64,
    /// Minimum cell side in units of the largest contact distance (>= 1).
    /// Absent: `0.6 (V/N)^{1/d}` (about 4.6 cells per particle in 3-D), at
    /// least the largest contact distance (the fastest choice in the
    /// benchmark at phi = 0.1).
    #[serde(default)]
    pub cell_size: Option<f64>,
    /// Runaway detector: stop when the measured collision rate per particle
    /// exceeds this multiple of the Enskog estimate at the current temperature
    /// (default 100).
    #[serde(default = "default_rate")]
    pub max_rate_factor: f64,
}

fn default_tc() -> f64 {
    1e-5
}
fn default_rate() -> f64 {
    100.0
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            t_c: default_tc(),
            cell_size: None,
            max_rate_factor: default_rate(),
        }
    }
}

/// `[sampling]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// Number of slabs (bins) along y.
    #[serde(default = "default_slabs")]
    pub slabs: usize,
    /// Interval between snapshots of the kinetic fields, in units of the
    /// initial mean free time (default 0.5).
    #[serde(default = "default_snap")]
    pub interval: f64,
    /// Minimum transient before sampling, in initial mean free times
    /// (default 200; key `transient` or `transient_min`). `granseg md run`
    /// starts sampling at the first steady monitor interval after it.
    #[serde(default = "default_transient", alias = "transient_min")]
    pub transient: f64,
    /// Longest transient, in initial mean free times (default 2000): sampling
    /// starts then even if the steady-state test has not passed (recorded).
    #[serde(default = "default_transient_max")]
    pub transient_max: f64,
    /// Steady-state test: the mean gas energy of the last three monitor
    /// intervals differs from that of the three before by less than this
    /// (relative), and so do the Case II feedback wall speeds (default 0.005).
    #[serde(default = "default_steady_tol")]
    pub steady_tol: f64,
    /// Monitor interval of the transient (steady-state test, Case II
    /// feedback), in initial mean free times (default 5).
    #[serde(default = "default_monitor")]
    pub monitor_interval: f64,
    /// Duration of one sampling block, in initial mean free times (default 100).
    #[serde(default = "default_block")]
    pub block_time: f64,
    /// Number of sampling blocks (default 10).
    #[serde(default = "default_blocks")]
    pub blocks: usize,
}

fn default_transient() -> f64 {
    200.0
}
fn default_transient_max() -> f64 {
    2000.0
}
fn default_steady_tol() -> f64 {
    0.005
}
fn default_monitor() -> f64 {
    5.0
}
fn default_block() -> f64 {
    100.0
}
fn default_blocks() -> usize {
    10
}

fn default_slabs() -> usize {
    1
}
fn default_snap() -> f64 {
    0.5
}

impl Default for Sampling {
    fn default() -> Self {
        Sampling {
            slabs: default_slabs(),
            interval: default_snap(),
            transient: default_transient(),
            transient_max: default_transient_max(),
            steady_tol: default_steady_tol(),
            monitor_interval: default_monitor(),
            block_time: default_block(),
            blocks: default_blocks(),
        }
    }
}

impl Setup {
    /// A periodic box of `n` gas particles (no impurities, no drive).
    pub fn periodic(d: u32, n: usize, phi: f64, alpha: f64, seed: u64) -> Self {
        Setup {
            version: None,
            system: SystemSpec {
                d,
                n,
                phi,
                alpha,
                h: None,
                alpha_impurity_impurity: None,
                temperature: 1.0,
                seed,
            },
            impurity: Vec::new(),
            walls: None,
            drive: Drive::default(),
            numerics: Numerics::default(),
            sampling: Sampling::default(),
        }
    }

    /// Total number of particles (gas plus impurities).
    pub fn total_particles(&self) -> usize {
        self.system.n + self.impurity.iter().map(|s| s.number).sum::<usize>()
    }

    /// Check every parameter; errors name the key and the valid range.
    pub fn validate(&self) -> Result<()> {
        if let Some(v) = self.version
            && v != 1
        {
            return Err(MdError::out_of_range("version", v, "1"));
        }
        let s = &self.system;
        if s.d != 2 && s.d != 3 {
            return Err(MdError::out_of_range(
                "system.d",
                s.d,
                "2 (disks) or 3 (spheres)",
            ));
        }
        if s.n < 2 {
            return Err(MdError::out_of_range("system.n", s.n, ">= 2"));
        }
        if !(s.phi.is_finite() && s.phi > 0.0 && s.phi < 0.5) {
            return Err(MdError::out_of_range(
                "system.phi",
                s.phi,
                "in (0, 0.5) (the lattice initialiser's range)",
            ));
        }
        restitution("system.alpha", s.alpha)?;
        if let Some(a) = s.alpha_impurity_impurity {
            restitution("system.alpha_impurity_impurity", a)?;
        }
        if let Some(h) = s.h {
            positive("system.h", h)?;
        }
        positive("system.temperature", s.temperature)?;
        for (k, imp) in self.impurity.iter().enumerate() {
            positive(&format!("impurity[{k}].mu"), imp.mu)?;
            positive(&format!("impurity[{k}].omega"), imp.omega)?;
            restitution(&format!("impurity[{k}].alpha0"), imp.alpha0)?;
        }
        if self.impurity.len() > 200 {
            return Err(MdError::out_of_range(
                "impurity (number of species)",
                self.impurity.len(),
                "<= 200",
            ));
        }
        if let Some(w) = &self.walls {
            if s.h.is_none() {
                return Err(MdError::out_of_range(
                    "system.h",
                    "absent",
                    "required (> 0) when [walls] are given",
                ));
            }
            for (name, wall) in [("walls.lower", &w.lower), ("walls.upper", &w.upper)] {
                positive(&format!("{name}.temperature"), wall.temperature)?;
                if !wall.velocity.is_finite() {
                    return Err(MdError::out_of_range(
                        &format!("{name}.velocity"),
                        wall.velocity,
                        "finite",
                    ));
                }
            }
        }
        let d = &self.drive;
        positive("drive.kick_interval", d.kick_interval)?;
        positive("drive.balance_time", d.balance_time)?;
        if d.kind == DriveKind::WhiteNoise && d.rule == Xi2Rule::Fixed {
            non_negative("drive.xi2", d.xi2)?;
        }
        if d.kind == DriveKind::CaseIi {
            let Some(w) = &self.walls else {
                return Err(MdError::out_of_range(
                    "walls",
                    "absent",
                    "[walls.lower] and [walls.upper] of kind thermal (drive.kind = case_ii)",
                ));
            };
            for (name, wall) in [("walls.lower", &w.lower), ("walls.upper", &w.upper)] {
                if wall.kind != WallKind::Thermal {
                    return Err(MdError::out_of_range(
                        &format!("{name}.kind"),
                        "specular",
                        "thermal (drive.kind = case_ii)",
                    ));
                }
                if wall.velocity != 0.0 {
                    return Err(MdError::out_of_range(
                        &format!("{name}.velocity"),
                        wall.velocity,
                        "0 or absent with drive.kind = case_ii (give drive.wall_speed, or leave it out for the feedback)",
                    ));
                }
            }
            if let Some(u) = d.wall_speed
                && !u.is_finite()
            {
                return Err(MdError::out_of_range("drive.wall_speed", u, "finite"));
            }
            if let Some(u) = d.initial_wall_speed {
                positive("drive.initial_wall_speed", u)?;
            }
            if !(d.feedback_gain.is_finite() && d.feedback_gain > 0.0 && d.feedback_gain <= 2.0) {
                return Err(MdError::out_of_range(
                    "drive.feedback_gain",
                    d.feedback_gain,
                    "in (0, 2]",
                ));
            }
            non_negative("drive.bulk_margin", d.bulk_margin)?;
            if let Some(t) = d.hold_time {
                positive("drive.hold_time", t)?;
            }
            positive("drive.balance_tol", d.balance_tol)?;
        }
        non_negative("numerics.t_c", self.numerics.t_c)?;
        if let Some(c) = self.numerics.cell_size
            && !(c.is_finite() && c >= 1.0)
        {
            return Err(MdError::out_of_range("numerics.cell_size", c, ">= 1"));
        }
        if !(self.numerics.max_rate_factor.is_finite() && self.numerics.max_rate_factor > 1.0) {
            return Err(MdError::out_of_range(
                "numerics.max_rate_factor",
                self.numerics.max_rate_factor,
                "> 1",
            ));
        }
        if self.sampling.slabs == 0 || self.sampling.slabs > 100_000 {
            return Err(MdError::out_of_range(
                "sampling.slabs",
                self.sampling.slabs,
                "in [1, 100000]",
            ));
        }
        positive("sampling.interval", self.sampling.interval)?;
        non_negative("sampling.transient", self.sampling.transient)?;
        if !(self.sampling.transient_max.is_finite()
            && self.sampling.transient_max >= self.sampling.transient)
        {
            return Err(MdError::out_of_range(
                "sampling.transient_max",
                self.sampling.transient_max,
                &format!(
                    "finite and >= sampling.transient = {}",
                    self.sampling.transient
                ),
            ));
        }
        positive("sampling.steady_tol", self.sampling.steady_tol)?;
        positive("sampling.monitor_interval", self.sampling.monitor_interval)?;
        positive("sampling.block_time", self.sampling.block_time)?;
        if self.sampling.blocks < 2 {
            return Err(MdError::out_of_range(
                "sampling.blocks",
                self.sampling.blocks,
                ">= 2 (error bars come from the scatter between blocks)",
            ));
        }
        Ok(())
    }
}

fn restitution(name: &str, a: f64) -> Result<f64> {
    if a.is_finite() && a > 0.0 && a <= 1.0 {
        Ok(a)
    } else {
        Err(MdError::out_of_range(name, a, "in (0, 1]"))
    }
}
