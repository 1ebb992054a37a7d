//! Subcommands of the `granseg` binary, one module each.

pub mod analyse;
pub mod bench;
pub mod dsmc;
pub mod format;
pub mod md;
pub mod reproduce;
pub mod sweep;
pub mod theory;
