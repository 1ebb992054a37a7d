//! # granseg-theory
//!
//! (Being written; see ARCHITECTURE.md.)
#![warn(missing_docs)]
