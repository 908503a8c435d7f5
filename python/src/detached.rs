//! Long calls with the interpreter released: the work runs on a thread of
//! its own while the calling thread waits, looking for Python's signals
//! every [`POLL`]. On Ctrl-C (a `KeyboardInterrupt` from
//! `PyErr_CheckSignals`) it requests a stop of every integration
//! (`eom::runtime::interrupt`), waits for the work to stop (the next
//! integration step, or the next flight of a study), withdraws the request
//! and raises the interrupt.
//!
//! The request is one flag for the process: a Ctrl-C stops every eom call
//! in progress, on any Python thread, as it stops the program.

use pyo3::prelude::*;
use std::time::Duration;

/// How often the waiting thread looks for a signal.
pub const POLL: Duration = Duration::from_millis(50);

/// Runs `work` with the interpreter released and answers Ctrl-C; a panic
/// of `work` (a defect) is a `RuntimeError`, never a crash of Python.
pub fn run<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::channel();
            s.spawn(move || {
                let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
                let _ = tx.send(r);
            });
            let mut interrupted: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(result) => {
                        if interrupted.is_some() {
                            eom::runtime::interrupt::clear();
                        }
                        return match (interrupted, result) {
                            (Some(e), _) => Err(e),
                            (None, Ok(v)) => Ok(v),
                            (None, Err(panic)) => Err(defect(panic)),
                        };
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if interrupted.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            eom::runtime::interrupt::request();
                            interrupted = Some(e);
                        }
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(pyo3::exceptions::PyRuntimeError::new_err(
                            "eom: the work stopped without a result",
                        ));
                    }
                }
            }
        })
    })
}

/// The `RuntimeError` of a panic: eom's defect, reported with its message.
fn defect(panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let msg = panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "(no message)".into());
    pyo3::exceptions::PyRuntimeError::new_err(format!("eom: internal error (please report it): {msg}"))
}
