//! Run directories, atomic output, progress display, checkpoints and resume,
//! shared by `granseg dsmc run` and `granseg md run`.
//!
//! An engine plugs in by implementing [`Simulation`] (a handful of calls: one
//! step, the transient test, start sampling, close a block, counters, a
//! serialisable state). [`driver::drive`] owns the loop: transient until the
//! engine says steady, then the sampling blocks; between any two steps it
//! honours Ctrl-C ([`interrupt`]) by writing a checkpoint and returning, and
//! it writes periodic checkpoints. Every decision of the loop is a function of
//! the engine state, so a run interrupted and resumed from its checkpoint
//! gives the same numbers as an uninterrupted one (the engine's state must
//! continue bit-identically). All files are written atomically
//! ([`atomic::write_atomic`]): temporary file in the same directory, fsync,
//! rename, fsync of the directory.
//!
//! Run directory layout ([`dir::RunDir`]):
//!
//! | file | content |
//! | --- | --- |
//! | `config.toml` | the effective config (defaults filled in, seed recorded) |
//! | `checkpoint.json` | engine state + driver state (phase, blocks so far, wall time) |
//! | `blocks.json` | all sampling blocks ([`granseg_analysis::profile::ProfileSeries`]) |
//! | `profiles.csv` | `y`, then for each field its block mean and standard error |
//! | `summary.json` | parameters, seed, version, measured quantities with errors, theory beside them, throughput |

pub mod atomic;
pub mod dir;
pub mod driver;
pub mod interrupt;
pub mod progress;

pub use atomic::{write_atomic, write_json_atomic};
pub use dir::RunDir;
pub use driver::{
    Checkpoint, DriverState, Outcome, Phase, RunControl, RunStats, Simulation, drive,
};
