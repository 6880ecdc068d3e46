//! Checking the planners' options before planning ([`HeuristicOptions::validate`], and
//! [`time_limit`] for every front-end).

use super::generate::Generator;
use super::heuristic::HeuristicOptions;
use crate::eval::MAX_EXACT_PATHS;
use crate::{Error, Result};
use std::time::Duration;

/// Longest time limit accepted, in seconds (about 31 years): beyond it a deadline could
/// overflow the clock.
pub const MAX_TIME_LIMIT_S: f64 = 1e9;

/// A time limit given in seconds, checked: finite, at least the clock's resolution of 1 ns and at
/// most [`MAX_TIME_LIMIT_S`]. Errors name `source` and `field` (a front-end's own names, such as
/// `<flags>` and `--time-limit`).
///
/// ```
/// use ksurv::plan::time_limit;
/// assert_eq!(time_limit(0.5, "<flags>", "--time-limit").unwrap().as_millis(), 500);
/// let e = time_limit(1e-300, "<options>", "time_limit").unwrap_err();
/// assert_eq!(e.to_string(), "<options>: time_limit: 1e-300 is below the clock's resolution of 1e-9 seconds");
/// ```
pub fn time_limit(seconds: f64, source: &str, field: &str) -> Result<Duration> {
    let t = seconds;
    let bad = |m: String| Err(Error::input(source, field, m));
    if !(t.is_finite() && t > 0.0) {
        return bad(format!("{t} must be a positive number of seconds"));
    }
    if t < 1e-9 {
        return bad(format!(
            "{t:e} is below the clock's resolution of 1e-9 seconds"
        ));
    }
    if t > MAX_TIME_LIMIT_S {
        return bad(format!(
            "{t} is over the limit of {MAX_TIME_LIMIT_S:e} seconds"
        ));
    }
    Ok(Duration::from_secs_f64(t))
}

/// The source named in the errors of [`HeuristicOptions::validate`].
const SOURCE: &str = "<options>";

impl HeuristicOptions {
    /// Checks the options a plan needs: a penalty factor above 1, at least one candidate and
    /// one local maximum, and `max_routes` in `1..=`[`MAX_EXACT_PATHS`]. The error names the
    /// field (`generate.factor`, `candidates`, `local_maxima`, `max_routes`).
    /// [`Problem::plan`](crate::Problem::plan) checks them first.
    ///
    /// ```
    /// use ksurv::PlanOptions;
    /// assert!(PlanOptions::default().validate().is_ok());
    /// let e = PlanOptions { candidates: 0, ..Default::default() }.validate().unwrap_err();
    /// assert_eq!(e.to_string(), "<options>: candidates: must be at least 1");
    /// ```
    pub fn validate(&self) -> Result<()> {
        if let Generator::Penalty { factor } = self.generate {
            if !(factor.is_finite() && factor > 1.0) {
                return Err(Error::input(
                    SOURCE,
                    "generate.factor",
                    format!("{factor} must be a number greater than 1"),
                ));
            }
        }
        if self.candidates == 0 {
            return Err(Error::input(SOURCE, "candidates", "must be at least 1"));
        }
        if self.local_maxima == 0 {
            return Err(Error::input(SOURCE, "local_maxima", "must be at least 1"));
        }
        if self.max_routes == 0 || self.max_routes > MAX_EXACT_PATHS {
            return Err(Error::input(
                SOURCE,
                "max_routes",
                format!("{} is outside 1..={MAX_EXACT_PATHS}", self.max_routes),
            ));
        }
        Ok(())
    }
}
