//! # granseg-analysis
//!
//! Analysis shared by DSMC and MD: cell profiles sampled in blocks, block
//! averages with error bars, the bulk window, weighted fits, and the measured
//! quantities of the paper (thermal diffusion factor `Lambda`, temperature
//! ratio `chi`, reduced thermal conductivity `lambda*`, reduced shear rate `a*`).
//!
//! The contract between a simulation and this crate is [`profile::ProfileSeries`]:
//! per-cell time averages of named fields ([`profile::field`]), one set per
//! sampling block. Every derived quantity is computed per block and its error
//! bar comes from the scatter between blocks ([`stats`]).
//!
//! * [`stats`]: [`Estimate`], block mean and standard error, blocking test, drift;
//! * [`fit`]: weighted linear least squares (lines, polynomials) with errors and chi^2;
//! * [`window`]: the bulk window leaving out boundary layers;
//! * [`measure`]: `Lambda`, `chi`, `a*`, `lambda*`, linearity of `T(s)`,
//!   uniformity of `q_y` and `P_yy`, and [`analyze`] doing all of them;
//! * [`shear_control`]: the Case II wall-speed controller of both engines
//!   (bulk energy balance, coarse feedback, holds and secant steps);
//! * [`monitor`]: the transient monitor's records and steady-state result.
//!
//! Reduced units: `m = sigma = 1`; in slabs `T- = 1`.
#![warn(missing_docs)]

pub mod error;
pub mod fit;
pub mod measure;
pub mod monitor;
pub mod profile;
pub mod replicas;
pub mod shear_control;
pub mod stats;
pub mod window;

pub use error::{AnalysisError, Result};
pub use measure::{AnalysisOptions, PressureModel, SlabAnalysis, SlabGas, analyze};
pub use stats::Estimate;
pub use window::{BulkWindow, BulkWindowSpec};
