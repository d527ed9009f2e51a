//! Interruption requests (Ctrl-C, `kill`): the binary's signal handler records the signal here,
//! and the render loop, which polls it between pixels, abandons its current pass so the samples
//! of the passes already done can be written. The library installs no handler itself.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static SIGNAL: AtomicI32 = AtomicI32::new(0);
static KEEPS_WORK: AtomicBool = AtomicBool::new(false);

/// The signal that asked the work to stop, if one did.
pub fn requested() -> Option<i32> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// Asks the work in progress to stop (`signal` > 0 names the cause).
pub fn request(signal: i32) {
    SIGNAL.store(signal.max(1), Ordering::Relaxed);
}

/// Whether the command now running writes what it finished when interrupted (a render);
/// otherwise a signal ends the process at once.
pub fn keeps_work() -> bool {
    KEEPS_WORK.load(Ordering::Relaxed)
}

/// Declares that the running command keeps its finished work when interrupted.
pub fn set_keeps_work(keeps: bool) {
    KEEPS_WORK.store(keeps, Ordering::Relaxed);
}

/// The conventional name of a signal number, for messages.
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        2 => "SIGINT",
        15 => "SIGTERM",
        1 => "SIGHUP",
        3 => "SIGQUIT",
        _ => "a signal",
    }
}
