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
//! bar comes from the scatter between blocks.
#![warn(missing_docs)]

pub mod profile;
