//! Plans are the server's costly work: at most one per slot runs at once (a slot per core by
//! default), a short queue waits behind them, and past it a request is turned away (503 with
//! `Retry-After`). A plan runs on a blocking thread that holds its slot until it really ends,
//! and it stops at its next progress report once its client is gone ([`Cancel`]).

use crate::error::ApiError;
use ksurv::progress::{Progress, Update};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// The plan slots and their queue.
pub struct Slots {
    sem: Arc<Semaphore>,
    /// (running, waiting).
    counts: Arc<Mutex<(usize, usize)>>,
    slots: usize,
    queue: usize,
}

/// A slot held: released when dropped (after the blocking work that owns it has ended).
pub struct Slot {
    _permit: OwnedSemaphorePermit,
    counts: Arc<Mutex<(usize, usize)>>,
}

impl Drop for Slot {
    fn drop(&mut self) {
        lock(&self.counts).0 -= 1;
    }
}

/// A place in the queue: left when dropped (a client that gives up while waiting).
struct Waiting(Arc<Mutex<(usize, usize)>>);

impl Drop for Waiting {
    fn drop(&mut self) {
        lock(&self.0).1 -= 1;
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Slots {
    pub fn new(slots: usize, queue: usize) -> Slots {
        Slots {
            sem: Arc::new(Semaphore::new(slots)),
            counts: Arc::new(Mutex::new((0, 0))),
            slots,
            queue,
        }
    }

    /// (running, waiting, slots, queue).
    pub fn status(&self) -> (usize, usize, usize, usize) {
        let (r, w) = *lock(&self.counts);
        (r, w, self.slots, self.queue)
    }

    /// Waits for a slot, or refuses at once when the slots and the queue are full.
    pub async fn acquire(&self) -> Result<Slot, ApiError> {
        let waiting = {
            let mut c = lock(&self.counts);
            if c.0 + c.1 >= self.slots + self.queue {
                return Err(ApiError::busy(c.0, c.1));
            }
            c.1 += 1;
            Waiting(self.counts.clone())
        };
        let permit = self
            .sem
            .clone()
            .acquire_owned()
            .await
            .map_err(|_| ApiError::busy(0, 0))?;
        {
            let mut c = lock(&self.counts);
            c.0 += 1;
        }
        drop(waiting);
        Ok(Slot {
            _permit: permit,
            counts: self.counts.clone(),
        })
    }
}

/// Where a computation's progress goes.
pub type Sink = Arc<dyn Fn(&Update) + Send + Sync>;

/// Tells a computation to stop: set when its request ends early (the client went away, or the
/// request's timeout fired) or when it runs past the server's limit.
#[derive(Clone)]
pub struct Cancel {
    flag: Arc<AtomicBool>,
    deadline: Instant,
    /// Where progress goes (the event stream of `/api/plan/stream`).
    sink: Option<Sink>,
}

impl Cancel {
    pub fn new(deadline: Instant) -> Cancel {
        Cancel {
            flag: Arc::new(AtomicBool::new(false)),
            deadline,
            sink: None,
        }
    }

    pub fn with_sink(mut self, sink: Sink) -> Cancel {
        self.sink = Some(sink);
        self
    }

    /// A guard that cancels when dropped, unless [`Guard::disarm`]ed: the request's future holds
    /// it, so that a dropped future (a disconnect, a timeout) stops the work.
    pub fn guard(&self) -> Guard {
        Guard(Some(self.flag.clone()))
    }

    pub fn cancelled(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    /// Has the computation run past the server's limit?
    pub fn expired(&self) -> bool {
        Instant::now() >= self.deadline
    }
}

impl Progress for Cancel {
    fn update(&self, update: &Update) -> bool {
        if let Some(s) = &self.sink {
            s(update);
        }
        !(self.cancelled() || self.expired())
    }
}

/// Cancels its computation when dropped.
pub struct Guard(Option<Arc<AtomicBool>>);

impl Guard {
    /// The request ended normally: nothing to cancel.
    pub fn disarm(mut self) {
        self.0 = None;
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        if let Some(f) = &self.0 {
            f.store(true, Ordering::Relaxed);
        }
    }
}
