//! The run directory: where a run's config, checkpoints and results live.

use super::atomic::{write_atomic, write_json_atomic};
use anyhow::{Context, Result};
use granseg_analysis::profile::ProfileSeries;
use std::path::{Path, PathBuf};

/// A run directory and the names of the files in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    /// The directory.
    pub root: PathBuf,
}

impl RunDir {
    /// The directory at `root` (not created).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        RunDir { root: root.into() }
    }

    /// Create the directory for a fresh run. Refuses a directory that already
    /// holds a run (a checkpoint or a summary) unless `force`, so that a run is
    /// never overwritten by accident; the error is an input error.
    pub fn create_fresh(&self, force: bool) -> Result<()> {
        if !force && (self.checkpoint().exists() || self.summary().exists()) {
            return Err(crate::input_error(format!(
                "output directory {} already holds a run: continue it with --resume {}, \
                 choose another --out, or pass --force to overwrite it",
                self.root.display(),
                self.root.display()
            )));
        }
        std::fs::create_dir_all(&self.root)
            .with_context(|| format!("creating run directory {}", self.root.display()))
    }

    /// `config.toml`: the effective configuration.
    pub fn config(&self) -> PathBuf {
        self.root.join("config.toml")
    }
    /// `checkpoint.json`: engine and driver state.
    pub fn checkpoint(&self) -> PathBuf {
        self.root.join("checkpoint.json")
    }
    /// `blocks.json`: all sampling blocks.
    pub fn blocks(&self) -> PathBuf {
        self.root.join("blocks.json")
    }
    /// `profiles.csv`: mean profiles with errors.
    pub fn profiles(&self) -> PathBuf {
        self.root.join("profiles.csv")
    }
    /// `summary.json`: parameters, measured quantities, theory, throughput.
    pub fn summary(&self) -> PathBuf {
        self.root.join("summary.json")
    }

    /// Write `blocks.json` and `profiles.csv` from the sampled blocks.
    pub fn write_profiles(&self, series: &ProfileSeries) -> Result<()> {
        write_json_atomic(&self.blocks(), series)?;
        write_atomic(&self.profiles(), &profiles_csv(series)?)
    }
}

/// `profiles.csv`: a column `y`, then `<field>` and `<field>_err` (block mean
/// and its standard error) for every sampled field, one row per cell. With a
/// single block the errors are empty.
pub fn profiles_csv(series: &ProfileSeries) -> Result<Vec<u8>> {
    let names = series.field_names();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["y".to_string()];
    for n in &names {
        header.push(n.clone());
        header.push(format!("{n}_err"));
    }
    w.write_record(&header)?;
    let means: Vec<Vec<(f64, Option<f64>)>> = names
        .iter()
        .map(|n| {
            (0..series.n_cells())
                .map(|c| {
                    let v = series.cell_samples(n, c)?;
                    let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
                    let err = granseg_analysis::stats::block_mean(&v)
                        .ok()
                        .map(|e| e.error);
                    Ok((mean, err))
                })
                .collect::<Result<Vec<_>, granseg_analysis::AnalysisError>>()
        })
        .collect::<Result<_, _>>()?;
    for c in 0..series.n_cells() {
        let mut row = vec![format!("{}", series.y[c])];
        for m in &means {
            row.push(format!("{}", m[c].0));
            row.push(m[c].1.map(|e| format!("{e}")).unwrap_or_default());
        }
        w.write_record(&row)?;
    }
    w.into_inner().context("writing profiles.csv")
}

/// Read a file to a string with the path in the error.
pub fn read_to_string(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
}
