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
