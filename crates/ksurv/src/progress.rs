//! Progress reports and cancellation for long computations.
//!
//! The library prints nothing: the planner and the exact search call a [`Progress`] sink with
//! what they are doing and the best figure so far, and stop (returning their best result, as at
//! a time limit) when the sink answers `false`. The CLI draws the reports; a library user may
//! log them or cancel from another thread.

use std::time::{Duration, Instant};

/// The stage a report comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Candidate generation (paper V.B.1).
    Generation,
    /// Initial selection (V.B.2).
    Selection,
    /// Path replacement (V.B.3).
    Replacement,
    /// Shortening and escapes (V.B.3).
    Improvement,
    /// The complete algorithm's branch and bound (V.A).
    Search,
}

impl Stage {
    /// The stage's name, as the plan output's phases name it.
    ///
    /// ```
    /// assert_eq!(ksurv::progress::Stage::Improvement.name(), "improvement");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            Stage::Generation => "generation",
            Stage::Selection => "selection",
            Stage::Replacement => "replacement",
            Stage::Improvement => "improvement",
            Stage::Search => "search",
        }
    }
}

/// One report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// What is running.
    pub stage: Stage,
    /// How far it is, in `[0, 1]`, when that is known.
    pub fraction: Option<f64>,
    /// The best `Survive_k` so far, once there is a plan.
    pub best: Option<f64>,
    /// The exact search's proven upper bound on the optimum.
    pub bound: Option<f64>,
    /// The team size being planned (the planner plans smaller teams first to seed larger ones).
    pub robots: usize,
}

/// Receives reports; answering `false` asks the computation to stop early.
///
/// Any `Fn(&Update) -> bool + Sync` closure is a sink:
///
/// ```
/// use ksurv::plan::heuristic::{plan_with_progress, HeuristicOptions};
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// let problem = ksurv::paper::environment(1, 3, 1);
/// let calls = AtomicUsize::new(0);
/// let sink = |_: &ksurv::progress::Update| {
///     calls.fetch_add(1, Ordering::Relaxed);
///     true
/// };
/// let opts = HeuristicOptions { candidates: 10, ..Default::default() };
/// plan_with_progress(&problem, 1, &opts, &sink).unwrap();
/// assert!(calls.load(Ordering::Relaxed) > 0);
/// ```
pub trait Progress: Sync {
    /// Handles one report; `false` stops the computation.
    fn update(&self, update: &Update) -> bool;
}

impl<F: Fn(&Update) -> bool + Sync> Progress for F {
    fn update(&self, update: &Update) -> bool {
        self(update)
    }
}

/// The sink that ignores every report and never stops anything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn update(&self, _: &Update) -> bool {
        true
    }
}

/// Rate-limits reports from a hot loop: [`Ticker::due`] is true at most every `every`.
#[derive(Debug, Clone)]
pub struct Ticker {
    last: Instant,
    every: Duration,
}

impl Ticker {
    /// A ticker that is first due after `every`.
    pub fn new(every: Duration) -> Ticker {
        Ticker {
            last: Instant::now(),
            every,
        }
    }

    /// Is a report due (and, if so, restarts the interval)?
    pub fn due(&mut self) -> bool {
        let now = Instant::now();
        if now.duration_since(self.last) >= self.every {
            self.last = now;
            true
        } else {
            false
        }
    }
}

/// When a computation must stop: at an instant, when a progress sink answers `false`, both, or
/// never. One value is passed down a phase's loops, so that every check honours both the time
/// limit and a cancel from the sink (the sink is asked at most every [`Deadline::ASK_EVERY`],
/// with the phase's report).
///
/// ```
/// use ksurv::progress::{Deadline, Stage, Update};
/// use std::time::{Duration, Instant};
/// assert!(!Deadline::never().reached());
/// assert!(Deadline::at(Some(Instant::now())).reached());
/// let no = |_: &Update| false;
/// let report = Update { stage: Stage::Generation, fraction: None, best: None, bound: None, robots: 1 };
/// let d = Deadline::with_sink(None, &no, report);
/// std::thread::sleep(Deadline::ASK_EVERY);
/// assert!(d.reached() && d.cancelled());
/// ```
pub struct Deadline<'a> {
    at: Option<Instant>,
    sink: Option<(&'a dyn Progress, Update)>,
    next_ask: std::cell::Cell<Instant>,
    cancelled: std::cell::Cell<bool>,
}

impl std::fmt::Debug for Deadline<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Deadline")
            .field("at", &self.at)
            .field("sink", &self.sink.is_some())
            .field("cancelled", &self.cancelled.get())
            .finish()
    }
}

impl<'a> Deadline<'a> {
    /// How often [`Deadline::reached`] asks the sink.
    pub const ASK_EVERY: Duration = Duration::from_millis(50);

    /// No limit.
    pub fn never() -> Deadline<'static> {
        Deadline::at(None)
    }

    /// Stops at `at` (if any).
    pub fn at(at: Option<Instant>) -> Deadline<'static> {
        Deadline {
            at,
            sink: None,
            next_ask: std::cell::Cell::new(Instant::now()),
            cancelled: std::cell::Cell::new(false),
        }
    }

    /// Stops at `at` (if any), or once `sink` answers `report` with `false`.
    pub fn with_sink(at: Option<Instant>, sink: &'a dyn Progress, report: Update) -> Deadline<'a> {
        Deadline {
            at,
            sink: Some((sink, report)),
            next_ask: std::cell::Cell::new(Instant::now() + Self::ASK_EVERY),
            cancelled: std::cell::Cell::new(false),
        }
    }

    /// The instant, if any.
    pub fn instant(&self) -> Option<Instant> {
        self.at
    }

    /// Must the computation stop now? (The clock is read on every call.)
    pub fn reached(&self) -> bool {
        if self.cancelled.get() {
            return true;
        }
        let now = Instant::now();
        if self.at.is_some_and(|d| now >= d) {
            return true;
        }
        if let Some((sink, report)) = &self.sink {
            if now >= self.next_ask.get() {
                self.next_ask.set(now + Self::ASK_EVERY);
                if !sink.update(report) {
                    self.cancelled.set(true);
                    return true;
                }
            }
        }
        false
    }

    /// Did the sink ask to stop?
    pub fn cancelled(&self) -> bool {
        self.cancelled.get()
    }

    /// Records a stop the sink asked for elsewhere (a report answered `false`).
    pub fn cancel(&self) {
        self.cancelled.set(true);
    }
}
