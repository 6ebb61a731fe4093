//! Long calls without the GIL that still honour Ctrl-C.
//!
//! The work runs on a scoped worker thread with the GIL released; the
//! calling (main) thread wakes every [`POLL`] to let Python run its signal
//! handlers. When one raises (`KeyboardInterrupt` for Ctrl-C) the worker's
//! cancel flag is set, the worker stops at its next check, and the
//! exception propagates. A panic on the worker becomes a `RuntimeError`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::prelude::*;

use crate::convert::panic_error;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work(cancel)` without the GIL, polling for signals; see the module docs.
pub(crate) fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&AtomicBool) -> PyResult<T> + Send,
{
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let waiter = std::thread::current();
        let flag = &cancel;
        let worker = scope.spawn(move || {
            let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(flag)));
            // Wakes the waiting thread at once instead of at its next poll.
            waiter.unpark();
            out
        });
        let mut signal: Option<PyErr> = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::park_timeout(POLL));
            if worker.is_finished() {
                break;
            }
            if let Err(e) = py.check_signals() {
                cancel.store(true, Ordering::Relaxed);
                signal = Some(e);
                break;
            }
        }
        let joined = py.detach(|| worker.join());
        if let Some(e) = signal {
            return Err(e);
        }
        match joined {
            Ok(Ok(result)) => result,
            Ok(Err(payload)) | Err(payload) => Err(panic_error(payload.as_ref())),
        }
    })
}
