//! SIGINT and SIGTERM during `simulate` or `track`: the run stops at its next step (or
//! between two output files), the staging folder is removed and `--out` keeps the previous
//! run. A second signal ends the process at once, except while the outputs are being moved
//! into `--out` ([`hold`]): that takes moments, and cut half-way it would leave a mix.

use super::args::{CliError, ErrorKind};
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);
static HELD: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    // Only async-signal-safe work here: atomics, or _exit on the second signal.
    if REQUESTED.swap(true, Ordering::SeqCst) && !HELD.load(Ordering::SeqCst) {
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(130) };
    }
}

/// Installs the handlers (idempotent).
pub fn install() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler only touches an atomic and calls _exit.
        unsafe {
            libc::signal(sig, handler);
        }
    }
}

/// While alive, a second signal does not end the process (see the module doc).
pub struct Hold(());

/// Holds off the second signal's exit until the [`Hold`] is dropped.
pub fn hold() -> Hold {
    HELD.store(true, Ordering::SeqCst);
    Hold(())
}

impl Drop for Hold {
    fn drop(&mut self) {
        HELD.store(false, Ordering::SeqCst);
    }
}

/// Whether a signal asked the run to stop.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// The error of an interrupted run (exit code 130, as a shell reports SIGINT).
pub fn error(out: &std::path::Path) -> CliError {
    CliError::new(
        ErrorKind::Interrupted,
        format!("interrupted; `{}` is left as it was", out.display()),
    )
}

/// `Err` if a signal asked the run to stop.
pub fn check(out: &std::path::Path) -> Result<(), CliError> {
    if requested() { Err(error(out)) } else { Ok(()) }
}
