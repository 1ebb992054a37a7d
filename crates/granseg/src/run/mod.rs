//! Run directories, atomic output, progress display, checkpoints and resume
//! (shared by `granseg dsmc run` and `granseg md run`).
