//! The monocomponent granular gas (smooth inelastic hard disks, `d = 2`, or spheres,
//! `d = 3`, restitution `alpha`): units ([`units`]), cooling rate and fourth cumulant of the
//! homogeneous states ([`cooling`]), Navier-Stokes transport coefficients of the dilute gas
//! ([`transport`]; the first-order heat-flux distribution used by the tracer "thermal force" is
//! documented there), and the moderately dense (Enskog) gas: contact values of the pair
//! correlation and equation of state ([`contact`]) and the Enskog cooling rate and cumulant of
//! the homogeneous states ([`enskog`]), and the NS transport coefficients of the heated
//! Enskog gas ([`enskog_transport`]).
//!
//! Reduced units: `m = sigma = 1`; rates in units of `nu = p/eta0` (see each module for which
//! `p`). Derivations: `docs/derivations/gas_*.md`.

pub mod contact;
pub mod cooling;
pub mod enskog;
pub mod enskog_transport;
pub mod transport;
pub mod units;
