//! Case II: finding the wall speeds `U+ = -U- = U` of the sheared steady state
//! with uniform heat flux (PHYSICS.md section 2). One controller for both
//! engines: it sees only the monitor profile of each interval (a
//! [`BlockProfile`] with the fields `ux`, `Pxy`, `dissipation`, `qy`), so DSMC
//! (`granseg_dsmc::shear_control` re-exports this module) and MD
//! (`granseg_md::System`) find the same state. Derivation and the tests of the
//! design: `docs/derivations/dsmc_shear_control.md`; the MD use:
//! `docs/derivations/md_case_ii_feedback.md`.
//!
//! **Criterion.** The steady energy balance of the gas in the slab is
//! `dq_y/dy = -P_xy dU_x/dy - D` (`D` the energy dissipated in gas-gas
//! collisions per unit volume and time; `P_xy` is uniform in a steady state).
//! Integrated over the bulk window `[y_a, y_b]`:
//!
//! ```text
//! q_y(y_b) - q_y(y_a) = H - D_w,   H = -int P_xy dU_x,   D_w = int D dy,
//! ```
//!
//! so `q_y` is uniform in the bulk exactly when the bulk viscous heating `H`
//! equals the bulk dissipation `D_w`: `R = H/D_w = 1`. In the LTu class of
//! Couette flows the local balance then holds everywhere in the bulk (the
//! ratio depends on the local reduced shear rate `a*` only, and `a*` is
//! uniform), so `T` is linear in `s`. `R` is measured on the monitor profile
//! of each interval by [`bulk_balance`], with `H` discretised so that it
//! telescopes to `-<P_xy> [U_x(y_b) - U_x(y_a)]` and covers the same interval
//! as `D_w` and the heat-flux difference. `P_xy` and `q_y` are the engine's
//! full fluxes (MD: kinetic plus collisional transfer).
//!
//! **Two measures of the balance.** `R - 1` uses the `P_xy` sampled in the
//! cells. DSMC collides particles anywhere in a cell, so a collision also
//! carries momentum across up to a cell width. This intra-cell transfer adds
//! a stress the kinetic `P_xy` misses, of relative size about
//! `(16/(45 pi)) (dy/l)^2` (Alexander, Garcia and Alder 1998). That is 1-2% at
//! `dy = l/3` and larger on the dense cold side. As a result `H` comes out
//! 1-2% short of the real work. The measured `q_y(y_b) - q_y(y_a)` has no such
//! bias: it is the quantity that must vanish. In a steady state with
//! `dy = l/3` the two differ by `(dq_y/D_w) - (R - 1) = 0.016 +- 0.003`. With
//! cells half as wide the difference is `0.007 +- 0.003`. (MD samples the
//! collisional transfer exactly, so there the two agree in a steady state.)
//!
//! **Controller** ([`ShearController`]), in three phases:
//! 1. *coarse*: every monitor interval `ln U <- ln U - (g/2) ln R`
//!    (`g = drive.feedback_gain`), with the step clamped to
//!    `|d ln U| <= 0.3`. `R` responds to the current state at once, so this
//!    phase works from the first interval. It lasts at least one relaxation
//!    time `tau`, and until `|ln R| < 0.03` on three consecutive intervals (at
//!    most `3 tau`).
//! 2. *holds*: `U` is held fixed for `drive.hold_time` (default `4 tau`). The
//!    first two thirds of the hold are discarded while the slab relaxes
//!    towards the steady state of that `U`. The last third gives
//!    `r_j = <(q_y(y_b) - q_y(y_a))/D_w>` with an error. Next comes a secant
//!    (Newton) step `ln U <- ln U - r_j/S`. The response `S = dr/d ln U` is
//!    taken from the last two holds when their difference is significant.
//!    Otherwise the previous `S` is kept; its initial value is 0.5, measured
//!    at alpha = 0.9 (a 6.2% step in `U` moved `R` by 0.029, a relaxation
//!    time of about 45 mean free times at `h = 20`). `S` is clamped to
//!    `[0.05, 3]` and the step to `|d ln U| <= 0.2`. `S` is small because a
//!    faster wall also heats the gas and so raises the cooling. The old
//!    feedback assumed `S = 2`, about 4 times too large, so it approached the
//!    root slowly and froze about 1% short of it.
//! 3. *frozen*: when `|r_j| <= tol` (`tol = drive.balance_tol`) after a hold
//!    entered by a small step (`S |d ln U| <= 2 max(tol, err_j)`), the
//!    controller freezes at the held `U`, which has already relaxed. A large
//!    step leaves a transient that biases `r_j` towards the previous hold:
//!    measured, 0.005-0.008 too low after a 3% step. When `|r_j| <= 2 err_j`
//!    but `> tol`, the hold was too short to decide; the next hold is twice
//!    as long. After a small step only the first third of a hold is
//!    discarded. **Adaptive hold** (the slab relaxes more slowly than a hold,
//!    as at alpha = 0.6 with the default hold): if `r` still drifts after the
//!    first third of a hold (least-squares change across it larger than
//!    `tol` and than twice its error), the hold is lengthened by half and
//!    continues; if a secant step overshoots (`r` changes sign, both holds
//!    significant, `|r|` not halved) the next holds are twice as long. Hold
//!    lengths stay at most [`MAX_HOLD_SCALE`] times `hold_time`. After [`MAX_HOLDS`] holds the controller
//!    takes the last secant step, freezes, and lets the slab relax for two
//!    thirds of a hold ([`ShearController::ready_time`]).
//!
//! `tau = h^2/(pi^2 kappa)` ([`thermal_diffusion_time`]), the slowest thermal
//! diffusion time at `T- = 1` and the mean density (`kappa = lambda0/(n d/2)`).
//! Reduced units `m = sigma = 1`, `T- = 1`; all times of the controller are in
//! one unit chosen by the engine (DSMC and MD both use reduced time
//! `sigma sqrt(m/T-)`).

use crate::profile::{BlockProfile, field};
use granseg_core::Dimension;
use serde::{Deserialize, Serialize};

/// Holds after which the controller freezes whatever the balance.
pub const MAX_HOLDS: usize = 10;

/// Longest hold, in units of `drive.hold_time` (reached by doubling noisy
/// holds or by lengthening drifting ones).
pub const MAX_HOLD_SCALE: f64 = 8.0;

/// Bulk energy balance of the gas measured on one profile (reduced units,
/// per unit area of the walls).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BulkBalance {
    /// Viscous heating in the window, `H = -sum_c P_xy,c (U_x,c+1 - U_x,c-1)/2`
    /// (cells `c` of the window; `= -int P_xy dU_x` between the window edges).
    pub heating: f64,
    /// Dissipation in the window, `D_w = sum_c D_c dy`.
    pub dissipation: f64,
    /// `q_y(y_b) - q_y(y_a)` across the window, as the least-squares slope of
    /// `q_y` against `y` in the window times its width; `H - D_w` in a steady state.
    pub heat_flux_change: f64,
}

impl BulkBalance {
    /// `R = H/D_w`, bulk heating over bulk cooling (1 in the target state).
    pub fn ratio(&self) -> f64 {
        self.heating / self.dissipation
    }
    /// `(q_y(y_b) - q_y(y_a))/D_w`, the measured heat-flux change relative to
    /// the bulk dissipation (`R - 1` in a steady state).
    pub fn relative_heat_flux_change(&self) -> f64 {
        self.heat_flux_change / self.dissipation
    }
}

/// The energy balance in the bulk window (cells with `|y| <= h/2 - margin`)
/// of a profile with cell centres `y` (uniform spacing); `None` if the window
/// has fewer than 2 cells, a field is missing or the dissipation is not positive.
pub fn bulk_balance(p: &BlockProfile, y: &[f64], h: f64, margin: f64) -> Option<BulkBalance> {
    let ux = p.fields.get(field::UX)?;
    let pxy = p.fields.get(field::PXY)?;
    let dis = p.fields.get(field::DISSIPATION)?;
    let qy = p.fields.get(field::QY)?;
    let n = y.len();
    if n < 2 {
        return None;
    }
    let idx: Vec<usize> = (0..n).filter(|&c| y[c].abs() <= 0.5 * h - margin).collect();
    if idx.len() < 2 {
        return None;
    }
    let (f, e) = (idx[0], idx[idx.len() - 1] + 1);
    let dy = y[1] - y[0];
    let mut heating = 0.0;
    let mut dissipation = 0.0;
    for c in f..e {
        let (lo, hi) = (c.saturating_sub(1), (c + 1).min(n - 1));
        let du = (ux[hi] - ux[lo]) * dy / (y[hi] - y[lo]);
        heating -= pxy[c] * du;
        dissipation += dis[c] * dy;
    }
    // least-squares slope of q_y over the window times its width (less noisy
    // than the difference of the edge cells)
    let m = (e - f) as f64;
    let ym = y[f..e].iter().sum::<f64>() / m;
    let qm = qy[f..e].iter().sum::<f64>() / m;
    let sxy: f64 = (f..e).map(|c| (y[c] - ym) * (qy[c] - qm)).sum();
    let sxx: f64 = (f..e).map(|c| (y[c] - ym).powi(2)).sum();
    (dissipation > 0.0 && heating.is_finite()).then_some(BulkBalance {
        heating,
        dissipation,
        heat_flux_change: sxy / sxx * m * dy,
    })
}

/// Phase of the wall-speed search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlPhase {
    /// Fast multiplicative feedback every monitor interval.
    Coarse,
    /// `U` held fixed; `R` measured near the steady state of that `U`.
    Hold,
    /// Search finished (or stopped); `U` fixed for sampling.
    Frozen,
}

/// The result of one hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HoldResult {
    /// Time at the end of the hold (reduced units).
    pub time: f64,
    /// The held wall speed `U`.
    pub wall_speed: f64,
    /// Mean of `ln R` over the last third of the hold.
    pub log_ratio: f64,
    /// Mean `r = (q_y(y_b) - q_y(y_a))/D_w` over the same intervals (the
    /// quantity the holds drive to zero).
    pub heat_flux_change: f64,
    /// Its error (standard error of the interval values, inflated by
    /// `sqrt(3)` for their correlation).
    pub heat_flux_change_error: f64,
}

/// One monitor interval as the controller saw it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlRecord {
    /// Time at the end of the interval.
    pub time: f64,
    /// Wall speed during the interval.
    pub wall_speed: f64,
    /// The measured bulk balance (`None` if it could not be measured).
    pub balance: Option<BulkBalance>,
    /// Phase during the interval.
    pub phase: ControlPhase,
}

/// Settings of the controller (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlSettings {
    /// Coarse-phase exponent `g` (`drive.feedback_gain`).
    pub gain: f64,
    /// Relaxation time `tau` (reduced time units).
    pub relax_time: f64,
    /// Length of a hold (reduced time units).
    pub hold_time: f64,
    /// Tolerance on `|ln R|` at which the search stops (`drive.balance_tol`).
    pub tol: f64,
}

/// The Case II wall-speed controller (state is checkpointed with the run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShearController {
    /// Settings.
    pub settings: ControlSettings,
    /// Current phase.
    pub phase: ControlPhase,
    /// Current wall speed `U+ = -U-`.
    pub wall_speed: f64,
    /// Time the current phase (or hold) started.
    pub phase_start: f64,
    /// Response `S = d ln R / d ln U` used by the secant steps.
    pub response: f64,
    /// Finished holds.
    pub holds: Vec<HoldResult>,
    /// Every interval seen.
    pub records: Vec<ControlRecord>,
    /// Once frozen: the time from which the slab has relaxed at the final
    /// speed (infinite before; written as `null` in JSON, which cannot hold
    /// an infinity, and read back as infinite).
    #[serde(with = "infinite_as_null")]
    pub ready_time: f64,
    /// Consecutive coarse intervals with `|ln R| < 0.03`.
    calm: usize,
    /// Length of the current hold in units of `settings.hold_time` (doubled,
    /// up to 4, while the holds are too noisy to reach `tol`).
    #[serde(default = "one")]
    hold_scale: f64,
    /// Fraction of the current hold discarded as transient (2/3 after a large
    /// step, 1/3 after a small one).
    #[serde(default = "two_thirds")]
    discard: f64,
}

/// Serde of an `f64` that may be infinite: non-finite values are written as
/// `None` (JSON `null`, what `serde_json` writes for them anyway) and `None`
/// is read as `+inf`.
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_some(x)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

fn one() -> f64 {
    1.0
}

fn two_thirds() -> f64 {
    2.0 / 3.0
}

impl ShearController {
    /// A controller starting at wall speed `u0 > 0` at time `t0`.
    pub fn new(settings: ControlSettings, u0: f64, t0: f64) -> Self {
        ShearController {
            settings,
            phase: ControlPhase::Coarse,
            wall_speed: u0,
            phase_start: t0,
            response: 0.5,
            holds: Vec::new(),
            records: Vec::new(),
            ready_time: f64::INFINITY,
            calm: 0,
            hold_scale: 1.0,
            discard: 2.0 / 3.0,
        }
    }

    /// Whether the search is finished.
    pub fn is_frozen(&self) -> bool {
        self.phase == ControlPhase::Frozen
    }

    /// Time the wall speed was last changed (start of the current phase or hold).
    pub fn last_change(&self) -> f64 {
        self.phase_start
    }

    /// Feed the balance measured over the monitor interval ending at `time`;
    /// returns the wall speed for the next interval.
    pub fn update(&mut self, time: f64, balance: Option<BulkBalance>) -> f64 {
        self.records.push(ControlRecord {
            time,
            wall_speed: self.wall_speed,
            balance,
            phase: self.phase,
        });
        let lr = balance
            .map(|b| b.ratio())
            .filter(|r| r.is_finite() && *r > 0.0)
            .map(f64::ln);
        let s = self.settings;
        match self.phase {
            ControlPhase::Frozen => {}
            ControlPhase::Coarse => {
                let step = match lr {
                    Some(l) => (-0.5 * s.gain * l).clamp(-0.3, 0.3),
                    // no shear heating measurable yet (U = 0, or no bulk): speed up
                    None => 0.3,
                };
                self.wall_speed *= step.exp();
                self.calm = if lr.is_some_and(|l| l.abs() < 0.03) {
                    self.calm + 1
                } else {
                    0
                };
                let elapsed = time - self.phase_start;
                if (elapsed >= s.relax_time && self.calm >= 3) || elapsed >= 3.0 * s.relax_time {
                    self.start_phase(ControlPhase::Hold, time);
                }
            }
            ControlPhase::Hold => {
                let len = s.hold_time * self.hold_scale;
                if time - self.phase_start >= len - 1e-9 * len {
                    self.finish_hold(time);
                }
            }
        }
        self.wall_speed
    }

    fn start_phase(&mut self, phase: ControlPhase, time: f64) {
        self.phase = phase;
        self.phase_start = time;
    }

    /// Intervals of the current hold that count (after the discarded part):
    /// `(time, r, ln R)`.
    fn hold_values(&self) -> Vec<(f64, f64, f64)> {
        let t_keep = self.phase_start + self.discard * self.settings.hold_time * self.hold_scale;
        self.hold_series()
            .into_iter()
            .filter(|x| x.0 > t_keep + 1e-12)
            .collect()
    }

    /// Every interval of the current hold: `(time, r, ln R)`, in time order.
    fn hold_series(&self) -> Vec<(f64, f64, f64)> {
        let mut v: Vec<(f64, f64, f64)> = self
            .records
            .iter()
            .rev()
            .take_while(|r| r.time > self.phase_start)
            .filter_map(|r| r.balance.map(|b| (r.time, b)))
            .filter(|(_, b)| b.ratio() > 0.0 && b.ratio().is_finite())
            .map(|(t, b)| (t, b.relative_heat_flux_change(), b.ratio().ln()))
            .collect();
        v.reverse();
        v
    }

    /// Change of `r` across the kept part of a hold, `slope * (t_last - t_first)`
    /// of the least-squares line of `r` against time, and its error (the
    /// slope's standard error inflated by `sqrt(3)` for the correlation of
    /// the interval values, as for the mean). `None` with fewer than 4 values.
    fn hold_drift(v: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
        if v.len() < 4 {
            return None;
        }
        let m = v.len() as f64;
        let tm = v.iter().map(|x| x.0).sum::<f64>() / m;
        let rm = v.iter().map(|x| x.1).sum::<f64>() / m;
        let sxx: f64 = v.iter().map(|x| (x.0 - tm).powi(2)).sum();
        let sxy: f64 = v.iter().map(|x| (x.0 - tm) * (x.1 - rm)).sum();
        if sxx <= 0.0 {
            return None;
        }
        let slope = sxy / sxx;
        let res: f64 = v
            .iter()
            .map(|x| (x.1 - rm - slope * (x.0 - tm)).powi(2))
            .sum::<f64>()
            / (m - 2.0);
        let span = v[v.len() - 1].0 - v[0].0;
        Some((slope * span, (3.0 * res / sxx).sqrt() * span))
    }

    fn finish_hold(&mut self, time: f64) {
        let v = self.hold_values();
        if v.is_empty() {
            // nothing measured: hold again
            self.phase_start = time;
            return;
        }
        // adaptive hold: r still drifting in the kept part means the slab has
        // not relaxed at this U (relaxation slower than the hold, as at
        // alpha = 0.6): lengthen this hold and the following ones
        let len = self.settings.hold_time * self.hold_scale;
        let late: Vec<(f64, f64, f64)> = self
            .hold_series()
            .into_iter()
            .filter(|x| x.0 > self.phase_start + len / 3.0 + 1e-12)
            .collect();
        if let Some((drift, drift_err)) = Self::hold_drift(&late)
            && drift.abs() > self.settings.tol.max(2.0 * drift_err)
            && self.hold_scale < MAX_HOLD_SCALE
        {
            self.hold_scale = (1.5 * self.hold_scale).min(MAX_HOLD_SCALE);
            return;
        }
        let m = v.len() as f64;
        let mean = v.iter().map(|x| x.1).sum::<f64>() / m;
        let log_ratio = v.iter().map(|x| x.2).sum::<f64>() / m;
        let var = if v.len() > 1 {
            v.iter().map(|x| (x.1 - mean).powi(2)).sum::<f64>() / (m - 1.0)
        } else {
            mean * mean
        };
        let err = (3.0 * var / m).sqrt();
        let x = self.wall_speed.ln();
        // adaptive hold: a secant step that overshoots (the sign of r flips
        // and |r| does not fall by half) means the previous hold had not
        // relaxed (its transient entered the secant): hold twice as long
        if let Some(prev) = self.holds.last() {
            let significant = |r: f64, e: f64| r.abs() > self.settings.tol.max(2.0 * e);
            if mean * prev.heat_flux_change < 0.0
                && significant(mean, err)
                && significant(prev.heat_flux_change, prev.heat_flux_change_error)
                && mean.abs() > 0.5 * prev.heat_flux_change.abs()
            {
                self.hold_scale = (2.0 * self.hold_scale).min(MAX_HOLD_SCALE);
            }
        }
        // the step into this hold, as a change of r (its transient is not
        // fully gone: about 14% of it remains at the end of the hold)
        let step_in = self.holds.last().map_or(f64::INFINITY, |p| {
            self.response * (x - p.wall_speed.ln()).abs()
        });
        if let Some(prev) = self.holds.last() {
            let (dx, dr) = (x - prev.wall_speed.ln(), mean - prev.heat_flux_change);
            let e2 = err * err + prev.heat_flux_change_error.powi(2);
            if dx.abs() > 0.0 && dr.abs() > 3.0 * e2.sqrt() {
                self.response = (dr / dx).clamp(0.05, 3.0);
            }
        }
        self.holds.push(HoldResult {
            time,
            wall_speed: self.wall_speed,
            log_ratio,
            heat_flux_change: mean,
            heat_flux_change_error: err,
        });
        if mean.abs() <= self.settings.tol && step_in <= 2.0 * self.settings.tol.max(err) {
            // the held speed is the answer and the slab has relaxed at it
            self.start_phase(ControlPhase::Frozen, time);
            self.ready_time = time;
            return;
        }
        let step = (-mean / self.response).clamp(-0.2, 0.2);
        self.wall_speed = (x + step).exp();
        let small = |d: f64| self.response * d.abs() <= 2.0 * self.settings.tol.max(err);
        // a small step leaves little transient: discard only a third of the next hold
        self.discard = if small(step) { 1.0 / 3.0 } else { 2.0 / 3.0 };
        if self.holds.len() >= MAX_HOLDS {
            // give up refining: take the last secant step and freeze
            self.start_phase(ControlPhase::Frozen, time);
            self.ready_time = time + 2.0 / 3.0 * self.settings.hold_time;
            return;
        }
        if mean.abs() <= 2.0 * err && step_in <= 2.0 * err {
            // consistent with the target but not within tol: hold longer
            self.hold_scale = (2.0 * self.hold_scale).min(MAX_HOLD_SCALE);
        }
        self.start_phase(ControlPhase::Hold, time);
    }

    /// Stop the search now (sampling starts): keep the current speed if a hold
    /// is under way or finished, else the mean of the last five coarse values.
    pub fn freeze(&mut self, time: f64) -> f64 {
        if self.phase == ControlPhase::Coarse {
            let m = self.records.len().min(5);
            if m > 0 {
                let r = &self.records[self.records.len() - m..];
                self.wall_speed =
                    (r.iter().map(|r| r.wall_speed.ln()).sum::<f64>() / m as f64).exp();
            }
        }
        if self.phase != ControlPhase::Frozen {
            self.start_phase(ControlPhase::Frozen, time);
            self.ready_time = time;
        }
        self.wall_speed
    }

    /// Stop the search and fix the speed at `u` from `time` on (the slab
    /// relaxes for two thirds of a hold before [`Self::ready_time`]).
    pub fn hold_at(&mut self, u: f64, time: f64) {
        self.wall_speed = u;
        self.start_phase(ControlPhase::Frozen, time);
        self.ready_time = time + 2.0 / 3.0 * self.settings.hold_time;
    }
}

/// The slowest thermal diffusion time of the slab, `tau = h^2/(pi^2 kappa)`,
/// with the dilute elastic diffusivity `kappa = lambda0(T)/(n d/2)` at
/// `T = T- = 1` and the mean density `n` (reduced units `m = sigma = 1`;
/// reduced time `sigma sqrt(m/T-)`). `lambda0` is
/// [`granseg_theory::gas::units::lambda0`].
pub fn thermal_diffusion_time(d: Dimension, n: f64, h: f64) -> f64 {
    let kappa = granseg_theory::gas::units::lambda0(d, 1.0, 1.0, 1.0) / (n * d.f() / 2.0);
    h * h / (std::f64::consts::PI.powi(2) * kappa)
}

impl ControlSettings {
    /// The settings both engines use: coarse gain `gain`, relaxation time
    /// `tau` ([`thermal_diffusion_time`]), hold length `hold_time` if given,
    /// else `max(4 tau, 12 monitor_interval)`, and tolerance `tol` on
    /// `|q_y(y_b) - q_y(y_a)|/D_w` (all times in the same unit).
    pub fn standard(
        gain: f64,
        tau: f64,
        monitor_interval: f64,
        hold_time: Option<f64>,
        tol: f64,
    ) -> Self {
        ControlSettings {
            gain,
            relax_time: tau,
            hold_time: hold_time.unwrap_or((4.0 * tau).max(12.0 * monitor_interval)),
            tol,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> ControlSettings {
        ControlSettings {
            gain: 0.5,
            relax_time: 10.0,
            hold_time: 30.0,
            tol: 1e-3,
        }
    }

    /// A plant with instantaneous response `R = (U/U*)^S0` converges to `U*`.
    #[test]
    fn converges_on_a_static_plant() {
        let (u_star, s0) = (6.3, 1.4);
        let mut c = ShearController::new(settings(), 9.0, 0.0);
        let mut t = 0.0;
        for _ in 0..400 {
            t += 5.0;
            let r = (c.wall_speed / u_star).powf(s0);
            let b = BulkBalance {
                heating: r,
                dissipation: 1.0,
                heat_flux_change: r - 1.0,
            };
            c.update(t, Some(b));
            if c.is_frozen() {
                break;
            }
        }
        assert!(c.is_frozen());
        assert!(
            (c.wall_speed / u_star - 1.0).abs() < 1e-3,
            "U = {}",
            c.wall_speed
        );
    }

    /// A profile with exact linear fields gives the telescoped heating.
    #[test]
    fn balance_of_linear_profiles() {
        let n = 20;
        let h = 20.0;
        let y: Vec<f64> = (0..n).map(|c| -10.0 + c as f64 + 0.5).collect();
        let mut p = BlockProfile::default();
        p.fields
            .insert(field::UX.into(), y.iter().map(|y| 0.3 * y).collect());
        p.fields.insert(field::PXY.into(), vec![-0.1; n]);
        p.fields.insert(field::DISSIPATION.into(), vec![0.03; n]);
        p.fields
            .insert(field::QY.into(), y.iter().map(|y| 0.001 * y).collect());
        let b = bulk_balance(&p, &y, h, 4.0).unwrap();
        // window: |y| <= 6 -> centres -5.5 .. 5.5, 12 cells, edges at -6 and 6
        assert!((b.heating - 0.1 * 0.3 * 12.0).abs() < 1e-12);
        assert!((b.dissipation - 0.03 * 12.0).abs() < 1e-12);
        assert!((b.heat_flux_change - 0.001 * 12.0).abs() < 1e-12);
    }
    /// `tau` in mean free times at `h = 20` mean free paths, d = 3: the
    /// value quoted in the derivation (33 mean free times), from the
    /// closed forms `lambda0 = 75/(64 sqrt(pi))`, `l = 1/(sqrt(2) pi n)`,
    /// mean speed `sqrt(8/pi)`.
    #[test]
    fn thermal_diffusion_time_in_mean_free_times() {
        use std::f64::consts::PI;
        let n = 0.01;
        let l = 1.0 / (2f64.sqrt() * PI * n);
        let mft = l / (8.0 / PI).sqrt();
        let tau = thermal_diffusion_time(Dimension::Three, n, 20.0 * l) / mft;
        let kappa = 75.0 / (64.0 * PI.sqrt()) / (1.5 * n);
        let exact = (20.0 * l).powi(2) / (PI * PI * kappa) / mft;
        assert!((tau - exact).abs() < 1e-12 * exact);
        assert!((tau - 33.0).abs() < 1.0, "tau = {tau}");
    }
    /// A controller in its coarse phase (`ready_time` infinite) survives a
    /// JSON round trip (checkpoints), and a frozen one keeps its finite time.
    #[test]
    fn controller_json_round_trip() {
        let mut c = ShearController::new(settings(), 5.0, 0.0);
        c.update(
            5.0,
            Some(BulkBalance {
                heating: 0.9,
                dissipation: 1.0,
                heat_flux_change: -0.1,
            }),
        );
        let j = serde_json::to_string(&c).unwrap();
        assert!(j.contains("\"ready_time\":null"), "{j}");
        let back: ShearController = serde_json::from_str(&j).unwrap();
        assert_eq!(back, c);
        c.hold_at(5.5, 10.0);
        let back: ShearController =
            serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
        assert_eq!(back.ready_time, 10.0 + 20.0);
    }
}

#[cfg(test)]
mod lagged_plant {
    use super::*;

    /// A plant with a lag: `r` relaxes to `S ln(U/U*)` with time constant
    /// `tau_r` (the slab's relaxation after a change of `U`), the measured
    /// `r` carries Gaussian noise of standard deviation `noise` per monitor
    /// interval (2.5 time units), and `ln R = r`. Returns the steady `r` at
    /// the frozen speed (0 is the target), the number of holds and the time.
    fn run(tau_r: f64, noise: f64, seed: u64) -> (f64, usize, f64) {
        let st = ControlSettings {
            gain: 0.5,
            relax_time: 10.0,
            hold_time: 40.0,
            tol: 2e-3,
        };
        let (u_star, s) = (6.3_f64, 0.4);
        let mut c = ShearController::new(st, 9.0, 0.0);
        let mut r = s * (9.0_f64 / u_star).ln();
        let (mut t, dt) = (0.0, 2.5);
        let mut state = seed;
        // Irwin-Hall sum of 12 uniforms from a 64-bit LCG (Knuth's constants)
        let mut gauss = || {
            let mut acc = 0.0;
            for _ in 0..12 {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                acc += (state >> 11) as f64 / (1u64 << 53) as f64;
            }
            acc - 6.0
        };
        for _ in 0..4000 {
            t += dt;
            let target = s * (c.wall_speed / u_star).ln();
            r = target + (r - target) * (-dt / tau_r).exp();
            let rr = r + noise * gauss();
            let b = BulkBalance {
                heating: rr.exp(),
                dissipation: 1.0,
                heat_flux_change: rr,
            };
            c.update(t, Some(b));
            if c.is_frozen() {
                break;
            }
        }
        (s * (c.wall_speed / u_star).ln(), c.holds.len(), t)
    }

    /// With relaxation times from an eighth of the hold to 1.5 holds the
    /// controller freezes within 2.5 tol of the root. Without the adaptive
    /// hold (drift and overshoot rules) all 10 slow cases (`tau_r` = 45,
    /// 60) ran into the 10-hold cap and 6 of them froze beyond 2.5 tol, at
    /// `|r|` up to 0.04 = 20 tol, as the DSMC did at alpha = 0.6 with the
    /// default hold.
    #[test]
    fn converges_on_a_lagged_plant() {
        for tau_r in [5.0, 20.0, 45.0, 60.0] {
            for seed in 1..6 {
                let (r, holds, t) = run(tau_r, 0.004, seed);
                assert!(
                    r.abs() <= 2.5 * 2e-3,
                    "tau_r {tau_r} seed {seed}: r = {r}, {holds} holds, t = {t}"
                );
            }
        }
    }
}
