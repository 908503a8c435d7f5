//! A request to stop every integration in progress, from outside it (the
//! Python package sets it on Ctrl-C, while its call runs on another thread).
//!
//! The request is one flag for the process: every integrator checks it
//! after each accepted step and stops with [`crate::SimErrorKind::Interrupted`]
//! at the time and state reached; the studies check it between their
//! flights and stop with their own error. The `eom` command never sets it
//! (a signal ends the process, `crate::temporaries`).

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every integration in progress (and every one started before
/// [`clear`]) to stop.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Withdraws the request (the caller that made it, once its call has
/// stopped).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop is requested (one relaxed load: cheap enough for every
/// step).
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}
