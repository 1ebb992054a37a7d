//! Cell profiles along `y`, sampled in blocks.
//!
//! A simulation accumulates, for each sampling block, the time average of
//! every field in every cell along `y`, and pushes it as one
//! [`BlockProfile`] into a [`ProfileSeries`]. Field names are the constants of
//! [`field`]; impurity species `k` uses [`field::impurity`]`(k, name)`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Names of the sampled fields (reduced units `m = sigma = 1`).
pub mod field {
    /// Gas number density `n`.
    pub const N: &str = "n";
    /// Gas flow velocity along x, `U_x`.
    pub const UX: &str = "ux";
    /// Gas flow velocity along y, `U_y`.
    pub const UY: &str = "uy";
    /// Gas temperature `T` (kinetic, `(d/2) n T = sum m V^2/2`).
    pub const T: &str = "T";
    /// Diagonal kinetic temperatures `T_xx = m <V_x^2>` etc.
    pub const TXX: &str = "Txx";
    /// `T_yy = m <V_y^2>`.
    pub const TYY: &str = "Tyy";
    /// `T_zz = m <V_z^2>` (spheres only).
    pub const TZZ: &str = "Tzz";
    /// Shear stress `P_xy` (kinetic plus collisional, where sampled).
    pub const PXY: &str = "Pxy";
    /// Normal stress `P_yy` (kinetic plus collisional, where sampled).
    pub const PYY: &str = "Pyy";
    /// Heat flux along y, `q_y` (kinetic plus collisional, where sampled).
    pub const QY: &str = "qy";
    /// Gas-gas collisions per unit volume and time.
    pub const COLLISION_RATE: &str = "collision_rate";
    /// Energy dissipated in gas-gas collisions per unit volume and time.
    pub const DISSIPATION: &str = "dissipation";
    /// Energy injected by the thermostat into the gas per unit volume and time.
    pub const INJECTION: &str = "injection";
    /// Impurity density `n0`.
    pub const N0: &str = "n0";
    /// Impurity temperature `T0`.
    pub const T0: &str = "T0";
    /// Impurity flow velocity along x.
    pub const UX0: &str = "ux0";
    /// Impurity flow velocity along y.
    pub const UY0: &str = "uy0";
    /// Impurity kinetic temperatures `T0_xx = m0 <V0_x^2>` (`V0 = v - U0`), and so on;
    /// `T0 = sum_k T0_kk/d`.
    pub const T0XX: &str = "T0xx";
    /// `T0_yy = m0 <V0_y^2>`; `T0_yy/T0` is the impurity's reduced normal stress
    /// `P0*_yy` of the sheared state (Grad: `granseg_theory::shear::impurity`).
    pub const T0YY: &str = "T0yy";
    /// `T0_zz = m0 <V0_z^2>` (spheres only).
    pub const T0ZZ: &str = "T0zz";
    /// Impurity kinetic shear stress `P0_xy = n0 m0 <V0_x V0_y>`.
    pub const P0XY: &str = "P0xy";

    /// Name of field `name` for impurity species `k` (for example `"n0[1]"`).
    pub fn impurity(k: usize, name: &str) -> String {
        format!("{name}[{k}]")
    }
}

/// One sampling block: time averages of each field in each cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct BlockProfile {
    /// Simulated time covered by the block.
    pub duration: f64,
    /// Field name -> value in each cell (same length as [`ProfileSeries::y`]).
    pub fields: BTreeMap<String, Vec<f64>>,
}

/// All sampling blocks of a run, with the cell geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ProfileSeries {
    /// Cell centres along y (walls at `y = -h/2` and `+h/2`).
    pub y: Vec<f64>,
    /// Slab width `h`.
    pub h: f64,
    /// The blocks, in time order.
    pub blocks: Vec<BlockProfile>,
}

use crate::error::{AnalysisError, Result};
use crate::stats::{Estimate, Jackknife, block_mean, jackknife};

impl BlockProfile {
    /// The values of field `name` in each cell, if sampled.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.fields.get(name).map(|v| v.as_slice())
    }

    /// The values of field `name`, or an error naming the missing field.
    pub fn field(&self, name: &str) -> Result<&[f64]> {
        self.get(name).ok_or_else(|| AnalysisError::MissingField {
            name: name.to_string(),
            available: self.fields.keys().cloned().collect::<Vec<_>>().join(", "),
        })
    }
}

impl ProfileSeries {
    /// Number of cells along y.
    pub fn n_cells(&self) -> usize {
        self.y.len()
    }

    /// Number of sampling blocks.
    pub fn n_blocks(&self) -> usize {
        self.blocks.len()
    }

    /// Names of the fields sampled in the first block (sorted).
    pub fn field_names(&self) -> Vec<String> {
        self.blocks
            .first()
            .map(|b| b.fields.keys().cloned().collect())
            .unwrap_or_default()
    }

    /// Whether field `name` is sampled.
    pub fn has_field(&self, name: &str) -> bool {
        self.blocks
            .first()
            .is_some_and(|b| b.fields.contains_key(name))
    }

    /// Check the contract: at least one cell, `h > 0`, cell centres strictly
    /// increasing inside `(-h/2, h/2)`, every block has the same fields as the
    /// first, each with one value per cell.
    pub fn validate(&self) -> Result<()> {
        if self.y.is_empty() {
            return Err(AnalysisError::too_few("cells in the profile", 0, 1));
        }
        if !(self.h.is_finite() && self.h > 0.0) {
            return Err(AnalysisError::out_of_range("h", self.h, "finite and > 0"));
        }
        for (i, &y) in self.y.iter().enumerate() {
            let inside = y.is_finite() && y.abs() < 0.5 * self.h;
            let increasing = i == 0 || y > self.y[i - 1];
            if !inside || !increasing {
                return Err(AnalysisError::out_of_range(
                    &format!("cell centre y[{i}]"),
                    y,
                    "strictly increasing inside (-h/2, h/2)",
                ));
            }
        }
        let names = self.field_names();
        for (b, block) in self.blocks.iter().enumerate() {
            let these: Vec<String> = block.fields.keys().cloned().collect();
            if these != names {
                return Err(AnalysisError::out_of_range(
                    &format!("fields of block {b}"),
                    these.join(", "),
                    &format!("the fields of block 0: {}", names.join(", ")),
                ));
            }
            for (name, v) in &block.fields {
                if v.len() != self.y.len() {
                    return Err(AnalysisError::LengthMismatch {
                        what: format!("field `{name}` of block {b}"),
                        got: v.len(),
                        expected: self.y.len(),
                    });
                }
            }
        }
        Ok(())
    }

    /// The values of field `name` in `cell`, one per block.
    pub fn cell_samples(&self, name: &str, cell: usize) -> Result<Vec<f64>> {
        self.blocks
            .iter()
            .map(|b| {
                b.field(name)?
                    .get(cell)
                    .copied()
                    .ok_or_else(|| AnalysisError::LengthMismatch {
                        what: format!("field `{name}`"),
                        got: cell,
                        expected: self.y.len(),
                    })
            })
            .collect()
    }

    /// Per-cell block mean and standard error of field `name`.
    pub fn mean_profile(&self, name: &str) -> Result<Vec<Estimate>> {
        self.derived_profile(|b| Ok(b.field(name)?.to_vec()))
    }

    /// Mean profiles of every sampled field.
    pub fn mean_profiles(&self) -> Result<BTreeMap<String, Vec<Estimate>>> {
        self.field_names()
            .into_iter()
            .map(|n| Ok((n.clone(), self.mean_profile(&n)?)))
            .collect()
    }

    /// Per-cell block mean and standard error of a quantity derived from each
    /// block (for example `ln(n0/n)`): `f` maps a block to one value per cell.
    pub fn derived_profile(
        &self,
        f: impl Fn(&BlockProfile) -> Result<Vec<f64>>,
    ) -> Result<Vec<Estimate>> {
        let per_block = self.blocks.iter().map(f).collect::<Result<Vec<_>>>()?;
        cellwise(&per_block, self.y.len(), block_mean)
    }

    /// Name under which field `name` of impurity species `k` is stored:
    /// [`field::impurity`]`(k, name)`, or the bare `name` for `k = 0` when the
    /// engine samples a single species without index.
    pub fn impurity_field(&self, k: usize, name: &str) -> String {
        let indexed = field::impurity(k, name);
        if k == 0 && !self.has_field(&indexed) && self.has_field(name) {
            name.to_string()
        } else {
            indexed
        }
    }

    /// Indices `k` of the impurity species with a sampled density
    /// (`n0[k]`, or bare `n0` for a single species).
    pub fn impurity_species(&self) -> Vec<usize> {
        let mut k = 0;
        let mut out = Vec::new();
        while self.has_field(&self.impurity_field(k, field::N0)) {
            out.push(k);
            k += 1;
        }
        out
    }
}

/// Apply `stat` cell by cell to per-block values `per_block[b][cell]`.
pub(crate) fn cellwise<T>(
    per_block: &[Vec<f64>],
    n_cells: usize,
    stat: impl Fn(&[f64]) -> Result<T>,
) -> Result<Vec<T>> {
    (0..n_cells)
        .map(|c| {
            let samples: Vec<f64> = per_block
                .iter()
                .enumerate()
                .map(|(b, v)| {
                    v.get(c)
                        .copied()
                        .ok_or_else(|| AnalysisError::LengthMismatch {
                            what: format!("derived profile of block {b}"),
                            got: v.len(),
                            expected: n_cells,
                        })
                })
                .collect::<Result<_>>()?;
            stat(&samples)
        })
        .collect()
}

impl ProfileSeries {
    /// Duration-weighted mean of the blocks, leaving out block `exclude` if
    /// given (equal weights if the durations do not sum to a positive value).
    pub fn mean_block(&self, exclude: Option<usize>) -> Result<BlockProfile> {
        let use_dur = self.blocks.iter().map(|b| b.duration).sum::<f64>() > 0.0
            && self
                .blocks
                .iter()
                .all(|b| b.duration.is_finite() && b.duration >= 0.0);
        let weight = |b: &BlockProfile| if use_dur { b.duration } else { 1.0 };
        let mut fields: BTreeMap<String, Vec<f64>> = BTreeMap::new();
        let mut total = 0.0;
        for (i, b) in self.blocks.iter().enumerate() {
            if Some(i) == exclude {
                continue;
            }
            let w = weight(b);
            total += w;
            for (name, v) in &b.fields {
                let acc = fields
                    .entry(name.clone())
                    .or_insert_with(|| vec![0.0; v.len()]);
                for (a, x) in acc.iter_mut().zip(v) {
                    *a += w * x;
                }
            }
        }
        if total.is_nan() || total <= 0.0 {
            return Err(AnalysisError::too_few(
                "blocks with positive duration in the mean",
                0,
                1,
            ));
        }
        for v in fields.values_mut() {
            v.iter_mut().for_each(|a| *a /= total);
        }
        Ok(BlockProfile {
            duration: total,
            fields,
        })
    }

    /// Jackknife over blocks of a function `theta` of the mean profiles that
    /// returns several values (each gets its own [`Jackknife`]). `theta`
    /// receives the mean block and a label of the sample for error messages.
    /// Needs at least 2 blocks.
    pub fn jackknife(
        &self,
        theta: impl Fn(&BlockProfile, &str) -> Result<Vec<f64>>,
    ) -> Result<Vec<Jackknife>> {
        if self.n_blocks() < 2 {
            return Err(AnalysisError::too_few(
                "sampling blocks (error bars come from the scatter between blocks)",
                self.n_blocks(),
                2,
            ));
        }
        let full = theta(&self.mean_block(None)?, "mean of all blocks")?;
        let loo = (0..self.n_blocks())
            .map(|b| {
                theta(
                    &self.mean_block(Some(b))?,
                    &format!("mean without block {b}"),
                )
            })
            .collect::<Result<Vec<_>>>()?;
        (0..full.len())
            .map(|k| {
                let l: Vec<f64> = loo.iter().map(|v| v[k]).collect();
                jackknife(full[k], &l)
            })
            .collect()
    }
}
