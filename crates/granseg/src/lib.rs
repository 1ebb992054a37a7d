//! # granseg (binary crate library part)
//!
//! The command line of granseg as a library, so that integration tests can
//! call it: subcommands ([`cli`]), run directories, progress and checkpoints
//! ([`run`]), figures ([`figures`]), reports ([`report`]) and the figure
//! recipes and sweeps ([`recipes`]).
//!
//! Errors caused by the user's input are wrapped in [`InputError`] and exit
//! with code 2; other failures exit with 1.

pub mod cli;
pub mod figures;
pub mod recipes;
pub mod report;
pub mod run;

/// An error caused by the user's input (bad parameter, bad config): exit code 2.
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Wrap any displayable error as an [`InputError`] (exit code 2).
pub fn input_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(InputError(e.to_string()))
}

/// Exit code of an error: 2 for input errors, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<InputError>().is_some() {
        2
    } else {
        1
    }
}
