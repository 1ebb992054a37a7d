//! Slab sampling along y into [`granseg_analysis::profile::ProfileSeries`].
//!
//! Kinetic fields are time averages over snapshots taken every
//! `sampling.interval`; collisional transfer (the virial part of the pressure
//! tensor and of the heat flux) is accumulated at every collision with the
//! Irving-Kirkwood line rule: a collision between `i` and `j` contributes to
//! every slab the segment from `y_j` to `y_i` crosses, in proportion to the
//! length inside the slab:
//!
//! $$ P^c_{a y} = \frac{1}{V_s \tau}\sum_{\rm coll} \Delta p_{i,a}\, \ell_s,\qquad
//!    q^c_y = \frac{1}{V_s \tau}\sum_{\rm coll} \tfrac12(\Delta E_i - \Delta E_j)\,\ell_s, $$
//!
//! with `ell_s` the signed length of the segment `[y_j, y_i]` inside slab `s`
//! (sign of `y_i - y_j`), `Delta p_i` the momentum gained by `i`, and the
//! dissipated energy assigned to the midpoint (so `(dE_i - dE_j)/2` is what
//! crosses it). Derivation: `docs/derivations/md_collisional_transfer.md`.
//! Kinetic parts: `P^k_{ab} = n m <V_a V_b>`, `q^k_y = n <m V^2 V_y / 2>`,
//! with `V = v - u` and `u` the block-mean flow velocity of the slab.
//! Gas fields use the gas particles (species 0) for the kinetic parts and all
//! collisions for the collisional parts (at tracer concentrations the impurity
//! share is negligible); impurity species `k` gets `n0[k]`, `T0[k]`, `ux0[k]`,
//! `uy0[k]`.

use granseg_analysis::profile::{BlockProfile, ProfileSeries, field};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Accumulators of one sampling block, per slab (plain vectors, serialisable).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SlabSampler {
    /// Spatial dimension.
    pub d: usize,
    /// Number of slabs.
    pub slabs: usize,
    /// Number of species (gas first).
    pub species: usize,
    /// Lower edge of the sampled range along y.
    pub y_lo: f64,
    /// Slab width.
    pub width: f64,
    /// Slab volume (width times the cross-section).
    pub slab_volume: f64,
    /// True if y is periodic (segments wrap).
    pub periodic_y: bool,
    /// Masses of the species.
    pub mass: Vec<f64>,
    /// Snapshot moments per (species, slab): `[N, sum v_a, sum v_a v_b, sum v^2, sum v^2 v_y]`.
    pub moments: Vec<f64>,
    /// Number of snapshots in the block.
    pub snapshots: u64,
    /// Collisional `sum dp_x ell`, `sum dp_y ell`, `sum (dE_i-dE_j)/2 ell` per slab.
    pub collisional: Vec<f64>,
    /// Gas-gas collisions per slab (at the midpoint).
    pub gg_collisions: Vec<f64>,
    /// Gas-gas energy loss per slab (at the midpoint).
    pub gg_loss: Vec<f64>,
    /// Energy injected into gas particles by the thermostat per slab.
    pub injected: Vec<f64>,
    /// Start of the block.
    pub block_start: f64,
}

impl SlabSampler {
    fn m_len(&self) -> usize {
        1 + self.d + self.d * self.d + 2
    }

    /// A new sampler (`slabs` bins on `[y_lo, y_lo + slabs*width)`).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        d: usize,
        slabs: usize,
        y_lo: f64,
        width: f64,
        slab_volume: f64,
        periodic_y: bool,
        mass: Vec<f64>,
        start: f64,
    ) -> Self {
        let species = mass.len();
        let mut s = SlabSampler {
            d,
            slabs,
            species,
            y_lo,
            width,
            slab_volume,
            periodic_y,
            mass,
            moments: Vec::new(),
            snapshots: 0,
            collisional: Vec::new(),
            gg_collisions: Vec::new(),
            gg_loss: Vec::new(),
            injected: Vec::new(),
            block_start: start,
        };
        s.reset(start);
        s
    }

    /// Clear the accumulators and start a block at `start`.
    pub fn reset(&mut self, start: f64) {
        let m = self.m_len();
        self.moments = vec![0.0; self.species * self.slabs * m];
        self.collisional = vec![0.0; 3 * self.slabs];
        self.gg_collisions = vec![0.0; self.slabs];
        self.gg_loss = vec![0.0; self.slabs];
        self.injected = vec![0.0; self.slabs];
        self.snapshots = 0;
        self.block_start = start;
    }

    /// Slab index of height `y` (wrapped if periodic, clamped otherwise).
    #[inline]
    pub fn slab_of(&self, y: f64) -> usize {
        let k = ((y - self.y_lo) / self.width).floor() as i64;
        let n = self.slabs as i64;
        if self.periodic_y {
            k.rem_euclid(n) as usize
        } else {
            k.clamp(0, n - 1) as usize
        }
    }

    /// Add one particle of species `sp` at height `y` with velocity `v` to the current snapshot.
    #[inline]
    pub fn add_particle(&mut self, sp: usize, y: f64, v: &[f64]) {
        let d = self.d;
        let m = self.m_len();
        let k = self.slab_of(y);
        let base = (sp * self.slabs + k) * m;
        let mo = &mut self.moments[base..base + m];
        mo[0] += 1.0;
        let mut v2 = 0.0;
        for a in 0..d {
            mo[1 + a] += v[a];
            v2 += v[a] * v[a];
            for b in 0..d {
                mo[1 + d + a * d + b] += v[a] * v[b];
            }
        }
        mo[1 + d + d * d] += v2;
        mo[2 + d + d * d] += v2 * v[1];
    }

    /// Close a snapshot.
    pub fn end_snapshot(&mut self) {
        self.snapshots += 1;
    }

    /// Record a collision: `yi`, `yj_image` (the partner's height on the same
    /// side, so that `yi - yj_image` is the true separation), the momentum
    /// `dp` gained by `i` (x and y components), the energies gained by `i` and
    /// `j`, and whether it is gas-gas with its energy loss.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn add_collision(
        &mut self,
        yi: f64,
        yj_image: f64,
        dpx: f64,
        dpy: f64,
        dei: f64,
        dej: f64,
        gas_gas: bool,
        loss: f64,
    ) {
        let sign = if yi >= yj_image { 1.0 } else { -1.0 };
        let (a, b) = if yi >= yj_image {
            (yj_image, yi)
        } else {
            (yi, yj_image)
        };
        let de = 0.5 * (dei - dej);
        let k0 = ((a - self.y_lo) / self.width).floor() as i64;
        let k1 = ((b - self.y_lo) / self.width).floor() as i64;
        let n = self.slabs as i64;
        for k in k0..=k1 {
            let lo = self.y_lo + k as f64 * self.width;
            let ell = (b.min(lo + self.width) - a.max(lo)).max(0.0) * sign;
            let kk = if self.periodic_y {
                k.rem_euclid(n)
            } else if k < 0 || k >= n {
                continue;
            } else {
                k
            } as usize;
            self.collisional[3 * kk] += dpx * ell;
            self.collisional[3 * kk + 1] += dpy * ell;
            self.collisional[3 * kk + 2] += de * ell;
        }
        if gas_gas {
            let km = self.slab_of(0.5 * (a + b));
            self.gg_collisions[km] += 1.0;
            self.gg_loss[km] += loss;
        }
    }

    /// Record energy injected into a gas particle at height `y`.
    #[inline]
    pub fn add_injection(&mut self, y: f64, de: f64) {
        let k = self.slab_of(y);
        self.injected[k] += de;
    }

    /// Turn the accumulators into a [`BlockProfile`] for the block ending at `now`.
    pub fn block(&self, now: f64) -> BlockProfile {
        let d = self.d;
        let m = self.m_len();
        let tau = now - self.block_start;
        let ns = self.snapshots.max(1) as f64;
        let vs = self.slab_volume;
        let mut fields: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        for sp in 0..self.species {
            let mass = self.mass[sp];
            let mut n = vec![0.0; self.slabs];
            let mut ux = vec![0.0; self.slabs];
            let mut uy = vec![0.0; self.slabs];
            let mut t = vec![0.0; self.slabs];
            let mut tdiag = vec![vec![0.0; self.slabs]; d];
            let mut pxy = vec![0.0; self.slabs];
            let mut pyy = vec![0.0; self.slabs];
            let mut qy = vec![0.0; self.slabs];
            for k in 0..self.slabs {
                let mo = &self.moments[(sp * self.slabs + k) * m..(sp * self.slabs + k + 1) * m];
                let c = mo[0];
                n[k] = c / (ns * vs);
                if c <= 0.0 {
                    for x in [&mut ux, &mut uy, &mut t, &mut pxy, &mut pyy, &mut qy] {
                        x[k] = f64::NAN;
                    }
                    for x in tdiag.iter_mut() {
                        x[k] = f64::NAN;
                    }
                    continue;
                }
                let u: Vec<f64> = (0..d).map(|a| mo[1 + a] / c).collect();
                // central second moments <V_a V_b> = <v_a v_b> - u_a u_b
                let cov = |a: usize, b: usize| mo[1 + d + a * d + b] / c - u[a] * u[b];
                let mut tr = 0.0;
                for (a, td) in tdiag.iter_mut().enumerate() {
                    td[k] = mass * cov(a, a);
                    tr += cov(a, a);
                }
                t[k] = mass * tr / d as f64;
                ux[k] = u[0];
                uy[k] = u[1];
                pxy[k] = n[k] * mass * cov(0, 1);
                pyy[k] = n[k] * mass * cov(1, 1);
                // <V^2 V_y> from raw moments
                let sv2 = mo[1 + d + d * d] / c;
                let sv2vy = mo[2 + d + d * d] / c;
                let u2: f64 = u.iter().map(|x| x * x).sum();
                let mut uv_vy = 0.0; // <(u.v) v_y>
                for (a, ua) in u.iter().enumerate() {
                    uv_vy += ua * mo[1 + d + a * d + 1] / c;
                }
                let uv: f64 = (0..d).map(|a| u[a] * mo[1 + a] / c).sum();
                let v2vy_c =
                    sv2vy - u[1] * sv2 - 2.0 * uv_vy + 2.0 * u[1] * uv + u2 * u[1] - u2 * u[1];
                qy[k] = 0.5 * n[k] * mass * v2vy_c;
            }
            if sp == 0 {
                if tau > 0.0 {
                    for k in 0..self.slabs {
                        pxy[k] += self.collisional[3 * k] / (vs * tau);
                        pyy[k] += self.collisional[3 * k + 1] / (vs * tau);
                        qy[k] += self.collisional[3 * k + 2] / (vs * tau);
                    }
                }
                let rate = |x: &Vec<f64>| -> Vec<f64> {
                    x.iter()
                        .map(|&c| if tau > 0.0 { c / (vs * tau) } else { f64::NAN })
                        .collect()
                };
                fields.insert(field::N.into(), n);
                fields.insert(field::UX.into(), ux);
                fields.insert(field::UY.into(), uy);
                fields.insert(field::T.into(), t);
                let names = [field::TXX, field::TYY, field::TZZ];
                for (a, td) in tdiag.into_iter().enumerate() {
                    fields.insert(names[a].into(), td);
                }
                fields.insert(field::PXY.into(), pxy);
                fields.insert(field::PYY.into(), pyy);
                fields.insert(field::QY.into(), qy);
                fields.insert(field::COLLISION_RATE.into(), rate(&self.gg_collisions));
                fields.insert(field::DISSIPATION.into(), rate(&self.gg_loss));
                fields.insert(field::INJECTION.into(), rate(&self.injected));
            } else {
                let k = sp - 1;
                fields.insert(field::impurity(k, field::N0), n);
                fields.insert(field::impurity(k, field::T0), t);
                fields.insert(field::impurity(k, field::UX0), ux);
                fields.insert(field::impurity(k, field::UY0), uy);
                let names = [field::T0XX, field::T0YY, field::T0ZZ];
                for (a, td) in tdiag.into_iter().enumerate() {
                    fields.insert(field::impurity(k, names[a]), td);
                }
                fields.insert(field::impurity(k, field::P0XY), pxy);
            }
        }
        BlockProfile {
            duration: tau,
            fields,
        }
    }

    /// An empty series with this sampler's geometry (slab centres, `h`).
    pub fn empty_series(&self) -> ProfileSeries {
        ProfileSeries {
            y: (0..self.slabs)
                .map(|k| self.y_lo + (k as f64 + 0.5) * self.width)
                .collect(),
            h: self.width * self.slabs as f64,
            blocks: Vec::new(),
        }
    }
}
