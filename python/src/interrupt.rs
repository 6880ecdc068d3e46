//! Interrupts during long calls (plans, defences, evaluations, samples, loading and building
//! problems, pictures): the call runs on a worker thread while the calling thread waits for it
//! in steps of [`EVERY`], running Python's signal handlers between steps
//! (`Python::check_signals`, with the GIL). A handler's exception (Ctrl-C: `KeyboardInterrupt`)
//! is raised at once; the worker is told to stop through [`Cancel`] (a plan's or a defence's
//! progress sink, a Monte Carlo estimate's flag) and ends at its next progress report or chunk
//! of samples, its result dropped. The other calls (exact evaluations, loads, builds, samples,
//! pictures) have no such check in the library: they run to their end in the background, their
//! result dropped.
//!
//! Forked processes (`multiprocessing` and `ProcessPoolExecutor` on Linux fork by default): the
//! library's parallel loops run in rayon's global thread pool, whose threads a forked child does
//! not have, so that a child's first parallel loop would wait for them forever. In a process
//! other than the one that imported the module, calls run inside a pool of that process's own
//! ([`forked_pool`]).

use ksurv::progress::{Progress, Update};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};
use std::time::Duration;

/// How often the waiting thread looks at Python's signals.
const EVERY: Duration = Duration::from_millis(50);

/// Stack of the worker thread: twice the 8 MiB a Python thread has on Linux, where plans ran
/// before they moved to a worker.
const STACK: usize = 16 << 20;

/// The process that imported the module (whose rayon global pool is its own).
static HOME: OnceLock<u32> = OnceLock::new();

/// Records the importing process; called when the module is imported.
pub fn init() {
    HOME.get_or_init(std::process::id);
}

/// In a process forked from the one that imported the module, the rayon pool the library's
/// parallel loops run in there: one per process, made on its first call (`None` in the
/// importing process, whose global pool serves).
fn forked_pool() -> PyResult<Option<Arc<rayon::ThreadPool>>> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    if HOME.get().is_none_or(|&home| home == pid) {
        return Ok(None);
    }
    let mut slot = POOL.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((owner, pool)) = &*slot {
        if *owner == pid {
            return Ok(Some(pool.clone()));
        }
    }
    // A pool inherited from a parent has no threads here: it is leaked, never dropped (its
    // drop would signal threads that do not exist).
    if let Some(inherited) = slot.take() {
        std::mem::forget(inherited);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("ksurv-rayon-{i}"))
        .stack_size(STACK)
        .build()
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("starting threads: {e}")))?;
    let pool = Arc::new(pool);
    *slot = Some((pid, pool.clone()));
    Ok(Some(pool))
}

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
    let pool = forked_pool()?;
    std::thread::Builder::new()
        .name("ksurv-worker".into())
        .stack_size(STACK)
        .spawn(move || {
            let out = match pool {
                Some(pool) => pool.install(|| work(&sink)),
                None => work(&sink),
            };
            let _ = tx.send(out);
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
