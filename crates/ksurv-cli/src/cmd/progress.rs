//! Drawing the library's progress reports (`ksurv::progress`): on a terminal an indicatif
//! spinner on stderr, shown once a run has lasted a second; off a terminal nothing, unless
//! `--progress` asks for plain lines (at most one a second).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use ksurv::progress::Update;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How long a run goes before its progress is shown.
const QUIET: Duration = Duration::from_secs(1);

/// A progress drawer for one command.
pub struct Reporter {
    bar: Option<ProgressBar>,
    plain: bool,
    started: Instant,
    shown: AtomicBool,
    last_line: Mutex<Option<Instant>>,
}

impl Reporter {
    /// A spinner when stderr is a terminal; plain lines when `force` and it is not; else
    /// silent.
    pub fn new(force: bool) -> Reporter {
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
        let mut msg = format!("{} (n = {})", u.stage.name(), u.robots);
        if let Some(f) = u.fraction {
            msg += &format!(" {:.0}%", f * 100.0);
        }
        if let Some(b) = u.best {
            msg += &format!(", best {b:.6}");
        }
        if let Some(b) = u.bound {
            msg += &format!(", bound {b:.6}");
        }
        if let Some(bar) = &self.bar {
            if !self.shown.swap(true, Ordering::Relaxed) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                bar.enable_steady_tick(Duration::from_millis(200));
            }
            bar.set_message(msg);
        } else if self.plain {
            let mut last = self.last_line.lock().expect("not poisoned");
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
        }
    }
}
