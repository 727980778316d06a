//! Long work from Python: run off the interpreter (the GIL released, so other Python threads go on), on a
//! worker thread, while the calling thread polls Python's signal handlers, so that Ctrl-C
//! (KeyboardInterrupt) raises the work's cancel flag within a poll period, and the work's progress reaches a
//! Python callback.
//!
//! The worker threads are kept and reused: a plan on a thread made for it ran 5-10% slower than on a warm
//! one (paper-2..4, `cargo run --release -p clamber --example plan_timing` with and without `THREAD=1`),
//! which is what planning from Python cost before (`python/bench/overhead.py`, docs/python.md).

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

/// How often the calling thread looks at Python's signals and the progress while the work runs.
pub const POLL: Duration = Duration::from_millis(25);

/// Idle workers kept at most; a worker beyond them ends when its work does.
const MAX_IDLE: usize = 8;

type Task = Box<dyn FnOnce() + Send>;

/// The idle workers, each by the sender of its task queue.
static IDLE: Mutex<Vec<mpsc::Sender<Task>>> = Mutex::new(Vec::new());

/// Runs `task` on an idle worker, or on a new one.
fn submit(task: Task) -> std::io::Result<()> {
    let idle = IDLE.lock().unwrap_or_else(|e| e.into_inner()).pop();
    let task = match idle {
        Some(worker) => match worker.send(task) {
            Ok(()) => return Ok(()),
            Err(mpsc::SendError(task)) => task,
        },
        None => task,
    };
    let (queue, tasks) = mpsc::channel::<Task>();
    let me = queue.clone();
    queue.send(task).expect("the receiver is alive");
    std::thread::Builder::new().name("clamber-worker".into()).spawn(move || {
        for task in tasks {
            task();
            let mut idle = IDLE.lock().unwrap_or_else(|e| e.into_inner());
            if idle.len() >= MAX_IDLE {
                break;
            }
            idle.push(me.clone());
        }
    })?;
    Ok(())
}

/// What stopped the waiting early.
pub enum Interruption {
    /// A signal handler raised (KeyboardInterrupt for Ctrl-C), or a progress callback raised.
    Raised(PyErr),
    /// A progress callback returned `False`.
    Declined,
}

/// Whether Ctrl-C interrupted the work (the caller then raises `Cancelled`); a progress callback's own error
/// is raised as it was, and a callback that declined is no error.
pub fn ctrl_c(py: Python<'_>, interruption: Option<Interruption>) -> PyResult<bool> {
    match interruption {
        Some(Interruption::Raised(e)) if e.is_instance_of::<pyo3::exceptions::PyKeyboardInterrupt>(py) => Ok(true),
        Some(Interruption::Raised(e)) => Err(e),
        Some(Interruption::Declined) | None => Ok(false),
    }
}

/// Whether a progress callback's answer asks to stop: `False` (not merely falsy: `None`, the answer of a
/// callback that returns nothing, goes on).
pub fn declined(py: Python<'_>, answer: &Py<PyAny>) -> bool {
    answer.bind(py).is(pyo3::types::PyBool::new(py, false))
}

/// Runs `work` on a worker thread with the GIL released, calling `tick` about every [`POLL`] (with the GIL)
/// until it ends. A signal, a `tick` that raises or one that returns `Ok(false)` raises `cancel`, which
/// `work` is to watch; the work is always waited for, and its result comes back with what interrupted it.
/// A panic of the work becomes a `ClamberError`, never a Rust panic in Python.
pub fn run<T: Send + 'static>(
    py: Python<'_>,
    cancel: &Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send + 'static,
    tick: &mut (dyn FnMut(Python<'_>) -> PyResult<bool> + Send),
) -> PyResult<(T, Option<Interruption>)> {
    let (done, finished) = mpsc::channel();
    submit(Box::new(move || {
        let _ = done.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
    }))
    .map_err(|e| crate::errors::raise("ClamberError", format!("cannot start a worker thread: {e}"), &[]))?;
    let (outcome, interruption) = py.detach(move || {
        let mut interruption = None;
        loop {
            match finished.recv_timeout(POLL) {
                Ok(outcome) => return (Some(outcome), interruption),
                Err(mpsc::RecvTimeoutError::Disconnected) => return (None, interruption),
                Err(mpsc::RecvTimeoutError::Timeout) if interruption.is_some() => {}
                Err(mpsc::RecvTimeoutError::Timeout) => {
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
            }
        }
    });
    match outcome {
        Some(Ok(out)) => Ok((out, interruption)),
        Some(Err(panic)) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Err(crate::errors::raise("ClamberError", format!("internal error (please report it): {what}"), &[]))
        }
        None => Err(crate::errors::raise("ClamberError", "internal error: the worker thread ended", &[])),
    }
}
