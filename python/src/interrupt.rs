//! Interrupts during long calls (plans, defences, evaluations, samples, loading and building
//! problems, pictures): the call runs on a worker thread while the calling thread waits for it
//! in steps of [`EVERY`], running Python's signal handlers between steps
//! (`Python::check_signals`, with the GIL). A handler's exception (Ctrl-C: `KeyboardInterrupt`)
//! is raised at once; the worker is told to stop through [`Cancel`] (a plan's or a defence's
//! progress sink, a Monte Carlo estimate's flag) and ends at its next progress report or chunk
//! of samples, its result dropped. The other calls (exact evaluations, loads, builds, samples,
//! pictures) have no such check in the library: they run to their end in the background, their
//! result dropped.

use ksurv::progress::{Progress, Update};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

/// How often the waiting thread looks at Python's signals.
const EVERY: Duration = Duration::from_millis(50);

/// Stack of the worker thread: twice the 8 MiB a Python thread has on Linux, where plans ran
/// before they moved to a worker.
const STACK: usize = 16 << 20;

/// A progress sink that asks the computation to stop once cancelled.
#[derive(Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    /// The flag itself, set once cancelled (for [`ksurv::eval::monte_carlo::estimate_with`]).
    pub fn flag(&self) -> &AtomicBool {
        &self.0
    }
}

impl Progress for Cancel {
    fn update(&self, _: &Update) -> bool {
        !self.0.load(Ordering::Relaxed)
    }
}

/// Runs `work(sink)` on a worker thread without the GIL, raising a signal handler's exception
/// as soon as one is raised (see the module doc).
pub fn run<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&Cancel) -> T + Send + 'static,
) -> PyResult<T> {
    let cancel = Arc::new(Cancel::default());
    let (tx, rx) = channel();
    let sink = cancel.clone();
    std::thread::Builder::new()
        .name("ksurv-worker".into())
        .stack_size(STACK)
        .spawn(move || {
            let _ = tx.send(work(&sink));
        })
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("starting a thread: {e}")))?;
    // Waiting releases the GIL (the receiver behind a mutex, so that the wait may move to a
    // thread without the GIL).
    let rx = std::sync::Mutex::new(rx);
    loop {
        let got = py.detach(|| {
            rx.lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .recv_timeout(EVERY)
        });
        match got {
            Ok(out) => return Ok(out),
            Err(RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.0.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "ksurv's worker thread ended without a result",
                ))
            }
        }
    }
}
