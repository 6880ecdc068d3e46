//! Drawing the library's progress reports (`ksurv::progress`): on a terminal an indicatif
//! spinner on stderr, shown once a run has lasted a second; off a terminal nothing, unless
//! `--progress` asks for plain lines (at most one a second). Every command that reports
//! progress (`plan`, `defend`) draws it here, with its own words for the line.
//!
//! A spinner on the screen is registered while it is shown, so that the signal handler can
//! clear its line ([`clear_all`]) before the process exits: an interrupted run leaves no
//! half-drawn spinner behind the shell's prompt.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ksurv::progress::{Stage, Update};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

/// How long a run goes before its progress is shown.
const QUIET: Duration = Duration::from_secs(1);

/// The spinners on the screen now.
static SHOWN: Mutex<Vec<ProgressBar>> = Mutex::new(Vec::new());

/// Clears every spinner's line; called on SIGINT, SIGTERM and SIGHUP before the process exits.
pub fn clear_all() {
    let mut list = SHOWN.lock().unwrap_or_else(PoisonError::into_inner);
    for bar in list.drain(..) {
        bar.finish_and_clear();
    }
}

fn shown(bar: &ProgressBar, add: bool) {
    let mut list = SHOWN.lock().unwrap_or_else(PoisonError::into_inner);
    list.retain(|b| !b.is_finished());
    if add {
        list.push(bar.clone());
    }
}

/// The line of a report: its words for the stage, how far it is, the best value and the bound.
pub struct Words {
    /// Before the stage (`"defend: "`), or nothing.
    pub prefix: &'static str,
    /// The stage's name.
    pub stage: fn(&Update) -> String,
    /// What the best value is called (`"best"`, `"attacker"`).
    pub best: &'static str,
}

/// `ksurv plan`'s words: the stage and the team's size.
pub const PLAN: Words = Words {
    prefix: "",
    stage: |u| format!("{} (n = {})", u.stage.name(), u.robots),
    best: "best",
};

/// `ksurv defend`'s words: what each stage means in a defence.
pub const DEFEND: Words = Words {
    prefix: "defend: ",
    stage: |u| {
        match u.stage {
            Stage::Generation => "undefended plan and baselines",
            Stage::Selection => "greedy placement",
            Stage::Replacement | Stage::Improvement => "swaps and double oracle",
            Stage::Search => "exhaustive search and certification",
        }
        .into()
    },
    best: "attacker",
};

impl Words {
    /// The progress line of a report.
    pub fn line(&self, u: &Update) -> String {
        let mut msg = format!("{}{}", self.prefix, (self.stage)(u));
        if let Some(f) = u.fraction {
            msg += &format!(" {:.0}%", f * 100.0);
        }
        if let Some(b) = u.best {
            msg += &format!(", {} {b:.6}", self.best);
        }
        if let Some(b) = u.bound {
            msg += &format!(", bound {b:.6}");
        }
        msg
    }
}

/// A progress drawer for one command.
pub struct Reporter {
    words: Words,
    bar: Option<ProgressBar>,
    plain: bool,
    started: Instant,
    shown: AtomicBool,
    last_line: Mutex<Option<Instant>>,
}

impl Reporter {
    /// A spinner when stderr is a terminal; plain lines when `force` and it is not; else
    /// silent. The lines are `ksurv plan`'s ([`PLAN`]).
    pub fn new(force: bool) -> Reporter {
        Reporter::with_words(force, PLAN)
    }

    /// [`Reporter::new`] with the given words for the line.
    pub fn with_words(force: bool, words: Words) -> Reporter {
        let terminal = std::io::stderr().is_terminal();
        let bar = terminal.then(|| {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
            bar.set_style(
                ProgressStyle::with_template("{spinner} {elapsed_precise} {msg}")
                    .expect("a valid template"),
            );
            bar
        });
        Reporter {
            words,
            bar,
            plain: force && !terminal,
            started: Instant::now(),
            shown: AtomicBool::new(false),
            last_line: Mutex::new(None),
        }
    }

    /// Handles one report; never asks to stop.
    pub fn update(&self, u: &Update) -> bool {
        if self.started.elapsed() < QUIET {
            return true;
        }
        let msg = self.words.line(u);
        if let Some(bar) = &self.bar {
            if !self.shown.swap(true, Ordering::Relaxed) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                bar.enable_steady_tick(Duration::from_millis(200));
                shown(bar, true);
            }
            bar.set_message(msg);
        } else if self.plain {
            let mut last = self
                .last_line
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            if last.is_none_or(|t| t.elapsed() >= Duration::from_secs(1)) {
                *last = Some(Instant::now());
                super::output::stderr(&format!("progress: {msg}"));
            }
        }
        true
    }

    /// Removes the spinner.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
            shown(bar, false);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn update(stage: Stage) -> Update {
        Update {
            stage,
            fraction: Some(0.5),
            best: Some(0.25),
            bound: None,
            robots: 5,
        }
    }

    /// The signal handler's [`clear_all`] finishes (and so clears) every spinner on the
    /// screen, and only those; a finished one leaves the list. One test, as the list is shared.
    #[test]
    fn clear_all_clears_the_spinners_shown() {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        let r = Reporter {
            words: DEFEND,
            bar: Some(bar.clone()),
            plain: false,
            started: Instant::now() - QUIET,
            shown: AtomicBool::new(false),
            last_line: Mutex::new(None),
        };
        let len = || SHOWN.lock().unwrap().len();
        assert_eq!(len(), 0);
        r.update(&update(Stage::Selection));
        assert_eq!(len(), 1, "a spinner is registered once shown");
        assert_eq!(
            bar.message(),
            "defend: greedy placement 50%, attacker 0.250000"
        );
        r.finish();
        assert!(bar.is_finished());
        assert_eq!(len(), 0, "a finished spinner leaves the list");

        let other = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        shown(&other, true);
        assert!(!other.is_finished());
        clear_all();
        assert!(other.is_finished(), "clear_all finishes the spinner");
        assert_eq!(len(), 0);
    }

    #[test]
    fn words() {
        let u = update(Stage::Improvement);
        assert_eq!(PLAN.line(&u), "improvement (n = 5) 50%, best 0.250000");
        assert_eq!(
            DEFEND.line(&u),
            "defend: swaps and double oracle 50%, attacker 0.250000"
        );
    }
}
