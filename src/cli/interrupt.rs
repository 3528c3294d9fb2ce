//! Ctrl-C and SIGTERM: the first asks the run to stop at the end of its step (so that its files
//! are complete), the second ends the process at once.
//!
//! The handler only stores into an atomic flag (or calls `_exit`), which is all a signal handler
//! may safely do; the run polls the flag after every step, and the progress closure says on the
//! terminal that it was seen.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// The flag the handler sets; the first caller's flag is the process's.
static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

extern "C" fn on_signal(_: libc::c_int) {
    if let Some(flag) = FLAG.get()
        && !flag.swap(true, Ordering::SeqCst)
    {
        return;
    }
    // a second signal: quit now, with the conventional code of an interrupt
    // SAFETY: `_exit` is async-signal-safe.
    unsafe { libc::_exit(130) };
}

/// A flag that SIGINT and SIGTERM set. Calling it again returns the same flag.
pub fn stop_flag() -> Arc<AtomicBool> {
    let flag = FLAG.get_or_init(|| Arc::new(AtomicBool::new(false))).clone();
    static INSTALLED: OnceLock<()> = OnceLock::new();
    INSTALLED.get_or_init(|| {
        for signal in [libc::SIGINT, libc::SIGTERM] {
            // SAFETY: the handler only touches an atomic and calls `_exit`.
            unsafe { libc::signal(signal, on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t) };
        }
    });
    flag
}
