//! Long work from Python: run off the interpreter (the GIL released, so other Python threads go on), on a
//! thread of its own, while the calling thread polls Python's signal handlers, so that Ctrl-C
//! (KeyboardInterrupt) raises the work's cancel flag within a poll period, and the work's progress reaches a
//! Python callback.

use pyo3::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How often the calling thread looks at Python's signals and the progress while the work runs.
pub const POLL: Duration = Duration::from_millis(25);

/// What stopped the waiting early.
pub enum Interruption {
    /// A signal handler raised (KeyboardInterrupt for Ctrl-C), or a progress callback raised.
    Raised(PyErr),
    /// A progress callback returned `False`.
    Declined,
}

/// Runs `work` on a thread of its own with the GIL released, calling `tick` about every [`POLL`] (with the
/// GIL) until it ends. A signal, a `tick` that raises or one that returns `Ok(false)` raises `cancel`, which
/// `work` is to watch; the work is always waited for, and its result comes back with what interrupted it.
/// A panic of the work becomes a `ClamberError`, never a Rust panic in Python.
pub fn run<T: Send>(
    py: Python<'_>,
    cancel: &Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send,
    tick: &mut (dyn FnMut(Python<'_>) -> PyResult<bool> + Send),
) -> PyResult<(T, Option<Interruption>)> {
    let (joined, interruption) = py.detach(|| {
        std::thread::scope(|s| {
            let (done, finished) = std::sync::mpsc::channel::<()>();
            let worker = s.spawn(move || {
                let out = work();
                drop(done);
                out
            });
            let mut interruption = None;
            // The sender is dropped when the work ends, which wakes the wait at once.
            while let Err(std::sync::mpsc::RecvTimeoutError::Timeout) = finished.recv_timeout(POLL) {
                if interruption.is_some() {
                    continue;
                }
                let seen = Python::attach(|py| match py.check_signals() {
                    Err(e) => Some(Interruption::Raised(e)),
                    Ok(()) => match tick(py) {
                        Err(e) => Some(Interruption::Raised(e)),
                        Ok(false) => Some(Interruption::Declined),
                        Ok(true) => None,
                    },
                });
                if seen.is_some() {
                    cancel.store(true, Ordering::Relaxed);
                    interruption = seen;
                }
            }
            (worker.join(), interruption)
        })
    });
    match joined {
        Ok(out) => Ok((out, interruption)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Err(crate::errors::raise("ClamberError", format!("internal error (please report it): {what}"), &[]))
        }
    }
}
