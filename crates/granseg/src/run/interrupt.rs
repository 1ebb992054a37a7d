//! Ctrl-C handling: the handler only sets a flag; the driver checks it between
//! steps, writes a checkpoint and returns cleanly.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static FLAG: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<bool> = OnceLock::new();

/// Install the Ctrl-C (SIGINT/SIGTERM) handler once per process; returns
/// whether a handler is active (installing can fail if another one exists).
pub fn install() -> bool {
    *INSTALLED.get_or_init(|| {
        ctrlc::set_handler(|| {
            if FLAG.swap(true, Ordering::SeqCst) {
                // Second Ctrl-C: the user insists.
                eprintln!("\ninterrupted twice: exiting without checkpoint");
                std::process::exit(130);
            }
        })
        .is_ok()
    })
}

/// Whether Ctrl-C was pressed since the last [`clear`].
pub fn requested() -> bool {
    FLAG.load(Ordering::SeqCst)
}

/// Forget a previous Ctrl-C.
pub fn clear() {
    FLAG.store(false, Ordering::SeqCst);
}
