//! Case II: finding the wall speeds `U+ = -U- = U` of the sheared steady state
//! with uniform heat flux. The controller is shared with the MD engine and
//! lives in [`granseg_analysis::shear_control`] (criterion, phases, settings;
//! derivation in `docs/derivations/dsmc_shear_control.md`); this module
//! re-exports it under its DSMC path. The DSMC engine feeds it the bulk
//! balance of every monitor profile (`Engine::process_monitor`) with the
//! settings of `[drive]` (`feedback_gain`, `bulk_margin`, `hold_time`,
//! `balance_tol`). Reduced units `m = sigma = 1`, `T- = 1`.

pub use granseg_analysis::shear_control::*;
