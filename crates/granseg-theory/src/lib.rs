//! # granseg-theory
//!
//! Kinetic theory of a granular gas of inelastic hard spheres (`d = 3`) or
//! disks (`d = 2`) and of an impurity (tracer) in it: cooling rates and
//! cumulants, Navier-Stokes (Chapman-Enskog) and Grad transport coefficients,
//! temperature ratios, tracer diffusion coefficients at several Sonine orders,
//! the thermal diffusion factor `Lambda` and marginal segregation curves;
//! Boltzmann (dilute) and Enskog (moderately dense).
//!
//! Reduced units: `m = sigma = 1`; rates are reduced with the effective
//! collision frequency `nu = p/eta0` (see [`gas::units`]); derivations are in
//! `docs/derivations/`.
#![warn(missing_docs)]

pub mod diffusion;
pub mod error;
pub mod gas;
pub mod impurity;
pub mod prediction;
pub mod shear;

pub use error::{Result, TheoryError};
