//! # granseg-md
//!
//! Event-driven molecular dynamics of smooth inelastic hard spheres
//! (`D = 3`) and disks (`D = 2`) with impurities (real particles at small
//! concentration), thermal or specular walls at `y = +-h/2`, a white-noise
//! thermostat (Case I) or sheared thermal walls (Case II), and fully periodic
//! boxes for homogeneous validation runs.
//!
//! * [`setup`]: the configuration (TOML tables `[system]`, `[[impurity]]`,
//!   `[walls.lower]`, `[walls.upper]`, `[drive]`, `[numerics]`, `[sampling]`).
//! * [`system::System`]: the engine (exact pair prediction, cell lists, one
//!   event per particle in an indexed binary heap, delayed updates, TC model,
//!   runaway detection, `validate()`), homogeneous observables and slab
//!   sampling into [`granseg_analysis::profile::ProfileSeries`].
//! * [`sample`]: slab accumulators with kinetic and collisional-transfer parts.
//! * [`enskog`]: equilibrium reference values (contact value, collision frequency).
//! * [`system::State`]: serialisable state for checkpoints and resume.
//!
//! Reduced units: gas mass `m = 1`, gas diameter `sigma = 1`, temperature of
//! the lower wall (or the initial temperature in a periodic box) `T = 1`.
//! The collision law is [`granseg_core::collision::collide_pair`].
#![warn(missing_docs)]
// component loops `for a in 0..D` over several vectors read like the formulas
#![allow(clippy::needless_range_loop)]

pub mod enskog;
pub mod error;
pub mod heap;
pub mod sample;
pub mod setup;
pub mod system;

pub use error::{MdError, Result};
pub use setup::Setup;
pub use system::{Homogeneous, State, System};
