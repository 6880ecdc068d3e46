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
