//! # granseg-core
//!
//! The shared vocabulary of granseg: the spatial [`Dimension`], the mechanical
//! parameters of a granular gas and of an impurity in it ([`Mechanics`]), the
//! inelastic hard-sphere [`collision`] law (written once, used by DSMC and MD),
//! reproducible random-number streams ([`rng`]) and small numerical tools
//! ([`numerics`]: Brent's root finder, Gauss-Legendre quadrature, the gamma
//! function).
//!
//! Reduced units everywhere: the gas particle mass `m = 1`, its diameter
//! `sigma = 1`, and (in simulations) the temperature of the lower wall `T- = 1`.
#![warn(missing_docs)]

pub mod collision;
pub mod dimension;
pub mod error;
pub mod mechanics;
pub mod numerics;
pub mod rng;

pub use dimension::Dimension;
pub use error::{CoreError, Result};
pub use mechanics::{Impurity, Mechanics};
