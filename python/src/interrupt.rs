//! Interrupts during long calls: a progress sink that, at most every [`EVERY`], takes the GIL
//! briefly and runs Python's signal handlers (`Python::check_signals`). A `KeyboardInterrupt`
//! (or any exception a handler raises) is kept and the call is asked to stop; the caller then
//! raises it instead of returning the result.

use ksurv::progress::{Progress, Update};
use pyo3::prelude::*;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often the sink looks at Python's signals.
const EVERY: Duration = Duration::from_millis(50);

/// The sink (see the module doc).
pub struct Interrupts {
    last: Mutex<Instant>,
    raised: Mutex<Option<PyErr>>,
}

impl Interrupts {
    pub fn new() -> Interrupts {
        Interrupts {
            last: Mutex::new(Instant::now()),
            raised: Mutex::new(None),
        }
    }

    /// The exception a signal handler raised, if any.
    pub fn take(&self) -> Option<PyErr> {
        self.raised
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take()
    }
}

impl Progress for Interrupts {
    fn update(&self, _: &Update) -> bool {
        let mut raised = self
            .raised
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if raised.is_some() {
            return false;
        }
        {
            let mut last = self
                .last
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if last.elapsed() < EVERY {
                return true;
            }
            *last = Instant::now();
        }
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => true,
            Err(e) => {
                *raised = Some(e);
                false
            }
        }
    }
}
