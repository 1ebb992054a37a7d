//! The bulk window: the cells of the slab far enough from both walls that the
//! boundary (Knudsen) layers are left out, where the hydrodynamic theory of
//! PHYSICS.md section 2 applies.
//!
//! The default margin is a number of *local* mean free paths at each wall,
//! `l(n_wall) = 1/(sqrt(2) pi n sigma^2)` for spheres (general `d`:
//! [`granseg_theory::gas::units::mean_free_path`], the elastic dilute
//! Maxwellian value), with `n_wall` the block-mean density of the cell next to
//! that wall. The window keeps the cells whose centres lie in
//! `[-h/2 + k l_-, h/2 - k l_+]`. An absolute distance can be given instead.
//! Reduced units `m = sigma = 1`.

use crate::error::{AnalysisError, Result};
use crate::profile::{ProfileSeries, field};
use granseg_core::Dimension;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Fewest cells a bulk window may have (a quadratic fit with one degree of freedom).
pub const MIN_BULK_CELLS: usize = 4;

/// How wide the boundary layers left out of the bulk are.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum BulkWindowSpec {
    /// Leave out `k` local mean free paths next to each wall (`k >= 0`).
    MeanFreePaths(f64),
    /// Leave out this distance (units of `sigma`) next to each wall (`>= 0`).
    Distance(f64),
}

impl Default for BulkWindowSpec {
    /// Four local mean free paths from each wall.
    fn default() -> Self {
        BulkWindowSpec::MeanFreePaths(4.0)
    }
}

impl BulkWindowSpec {
    /// Check that the margin is finite and non-negative.
    pub fn validate(&self) -> Result<()> {
        let (name, v) = match *self {
            BulkWindowSpec::MeanFreePaths(k) => ("bulk_window.mean_free_paths", k),
            BulkWindowSpec::Distance(d) => ("bulk_window.distance", d),
        };
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(AnalysisError::out_of_range(name, v, "finite and >= 0"))
        }
    }
}

/// A resolved bulk window: a contiguous range of cells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BulkWindow {
    /// Lower edge of the window (cells with centre `>= y_min` are inside).
    pub y_min: f64,
    /// Upper edge of the window (cells with centre `<= y_max` are inside).
    pub y_max: f64,
    /// First cell inside.
    pub first: usize,
    /// One past the last cell inside.
    pub end: usize,
    /// Distance left out next to the lower wall.
    pub margin_lower: f64,
    /// Distance left out next to the upper wall.
    pub margin_upper: f64,
}

impl BulkWindow {
    /// Resolve `spec` on the profiles of `series` (dimension `d` for the mean
    /// free path). Error if fewer than [`MIN_BULK_CELLS`] cells remain.
    pub fn resolve(series: &ProfileSeries, spec: BulkWindowSpec, d: Dimension) -> Result<Self> {
        spec.validate()?;
        let nc = series.n_cells();
        if nc == 0 {
            return Err(AnalysisError::too_few(
                "cells in the profile",
                0,
                MIN_BULK_CELLS,
            ));
        }
        let (lo, hi) = match spec {
            BulkWindowSpec::Distance(x) => (x, x),
            BulkWindowSpec::MeanFreePaths(k) => {
                let n = series.mean_profile(field::N)?;
                let mfp = |i: usize| {
                    let v = n[i].value;
                    if v.is_finite() && v > 0.0 {
                        Ok(granseg_theory::gas::units::mean_free_path(d, v, 1.0))
                    } else {
                        Err(AnalysisError::out_of_range(
                            &format!("mean density n in wall cell {i}"),
                            v,
                            "finite and > 0 (for the local mean free path)",
                        ))
                    }
                };
                (k * mfp(0)?, k * mfp(nc - 1)?)
            }
        };
        Self::from_margins(series, lo, hi)
    }

    /// The window leaving out `lower` and `upper` (distances) next to the walls.
    pub fn from_margins(series: &ProfileSeries, lower: f64, upper: f64) -> Result<Self> {
        let h = series.h;
        let (y_min, y_max) = (-0.5 * h + lower, 0.5 * h - upper);
        let inside: Vec<usize> = (0..series.n_cells())
            .filter(|&i| series.y[i] >= y_min && series.y[i] <= y_max)
            .collect();
        if inside.len() < MIN_BULK_CELLS {
            return Err(AnalysisError::TooFew {
                what: format!(
                    "cells in the bulk window [{y_min:.3}, {y_max:.3}] (margins {lower:.3} and \
                     {upper:.3} from the walls of a slab of width h = {h}; use a wider slab, \
                     more cells or a smaller bulk_window)"
                ),
                got: inside.len(),
                need: MIN_BULK_CELLS,
            });
        }
        Ok(BulkWindow {
            y_min,
            y_max,
            first: inside[0],
            end: inside[inside.len() - 1] + 1,
            margin_lower: lower,
            margin_upper: upper,
        })
    }

    /// The whole slab (every cell).
    pub fn all(series: &ProfileSeries) -> Result<Self> {
        Self::from_margins(series, 0.0, 0.0)
    }

    /// The cells inside.
    pub fn cells(&self) -> Range<usize> {
        self.first..self.end
    }

    /// Number of cells inside.
    pub fn len(&self) -> usize {
        self.end - self.first
    }

    /// Whether the window is empty (never, for a resolved window).
    pub fn is_empty(&self) -> bool {
        self.end == self.first
    }

    /// Cut into `parts` contiguous sub-windows of (nearly) equal cell counts,
    /// each with at least 3 cells (a line fit with one degree of freedom).
    pub fn split(&self, parts: usize, series: &ProfileSeries) -> Result<Vec<BulkWindow>> {
        if parts == 0 {
            return Err(AnalysisError::out_of_range("sub_windows", parts, ">= 1"));
        }
        if self.len() < 3 * parts {
            return Err(AnalysisError::too_few(
                &format!("cells in the bulk window for {parts} sub-windows of 3 cells"),
                self.len(),
                3 * parts,
            ));
        }
        Ok((0..parts)
            .map(|p| {
                let first = self.first + p * self.len() / parts;
                let end = self.first + (p + 1) * self.len() / parts;
                let dy = |i: usize| {
                    if i + 1 < series.n_cells() {
                        0.5 * (series.y[i + 1] - series.y[i])
                    } else {
                        0.5 * series.h - series.y[i]
                    }
                };
                BulkWindow {
                    y_min: if p == 0 {
                        self.y_min
                    } else {
                        series.y[first] - dy(first - 1)
                    },
                    y_max: if p + 1 == parts {
                        self.y_max
                    } else {
                        series.y[end - 1] + dy(end - 1)
                    },
                    first,
                    end,
                    margin_lower: self.margin_lower,
                    margin_upper: self.margin_upper,
                }
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::BlockProfile;

    fn uniform(nc: usize, h: f64, n: f64) -> ProfileSeries {
        let y = (0..nc)
            .map(|i| -0.5 * h + (i as f64 + 0.5) * h / nc as f64)
            .collect();
        let mut b = BlockProfile {
            duration: 1.0,
            ..Default::default()
        };
        b.fields.insert(field::N.into(), vec![n; nc]);
        ProfileSeries {
            y,
            h,
            blocks: vec![b.clone(), b],
        }
    }

    #[test]
    fn mean_free_path_margin() {
        // n = 0.1, spheres: l = 1/(sqrt 2 pi 0.1) = 2.2508; 2 l = 4.5016 from each wall.
        let s = uniform(40, 40.0, 0.1);
        let w =
            BulkWindow::resolve(&s, BulkWindowSpec::MeanFreePaths(2.0), Dimension::Three).unwrap();
        let l = 1.0 / (2f64.sqrt() * std::f64::consts::PI * 0.1);
        assert!((w.margin_lower - 2.0 * l).abs() < 1e-12);
        // centres -19.5, -18.5, ...: first inside >= -15.498 is -14.5 (cell 5)
        assert_eq!(w.cells(), 5..35);
        let parts = w.split(3, &s).unwrap();
        assert_eq!(parts.iter().map(|p| p.len()).sum::<usize>(), 30);
        assert_eq!(parts[1].first, 15);
    }

    #[test]
    fn too_narrow_window_is_an_error_naming_the_margins() {
        let s = uniform(10, 10.0, 0.1);
        let e = BulkWindow::resolve(&s, BulkWindowSpec::MeanFreePaths(2.0), Dimension::Three)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bulk window") && e.contains("need at least 4"),
            "{e}"
        );
        assert!(BulkWindowSpec::Distance(-1.0).validate().is_err());
    }
}
