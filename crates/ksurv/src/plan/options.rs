//! Checking the heuristic planner's options before planning ([`HeuristicOptions::validate`]).

use super::generate::Generator;
use super::heuristic::HeuristicOptions;
use crate::eval::MAX_EXACT_PATHS;
use crate::{Error, Result};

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
