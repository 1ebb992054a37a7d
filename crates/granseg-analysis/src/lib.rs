//! # granseg-analysis
//!
//! (Being written; see ARCHITECTURE.md.)
#![warn(missing_docs)]
