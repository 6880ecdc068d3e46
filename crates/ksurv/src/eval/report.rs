//! One code path from given paths to their report, for `ksurv eval`, `ksurv render`
//! and the server's `/api/eval`: the method, and Monte Carlo under a time limit with the samples
//! drawn so far recorded in the report's `method` block.

use super::{
    evaluate, exact_auto, forbids, inclusion_exclusion, monte_carlo, Evaluation, Evaluator, Method,
    FALLBACK_SAMPLES, FALLBACK_SEED,
};
use crate::graph::VertexId;
use crate::problem::Problem;
use crate::report::{EvalMethod, MethodReport, MonteCarloMethod, Report};
use crate::{Error, Result};
use std::time::{Duration, Instant};

/// An evaluation of given paths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalRequest {
    /// The method; Monte Carlo carries its samples and seed.
    pub method: Method,
    /// Stop after this long (counted from the call) and report what was reached: Monte Carlo
    /// reports the samples drawn; the default method runs an exact evaluator only when its
    /// estimated time fits, and otherwise its Monte Carlo fallback until the limit.
    /// Inclusion–exclusion refuses a time limit.
    pub time_limit: Option<Duration>,
    /// Monte Carlo without a time limit: fail ([`Error::Limit`]) rather than draw samples past
    /// this instant (a server's bound on a request). The report is unchanged when it finishes.
    pub give_up: Option<Instant>,
}

/// The report of `paths` on `problem` for `k`. Under a time limit the report has a `method`
/// block: for Monte Carlo (asked for, or the default method's fallback) the samples drawn,
/// those asked for, and whether it stopped early; for an exact evaluation `name: "exact"`.
///
/// Errors: as [`evaluate`]; inclusion–exclusion is refused past its term limit before
/// anything is computed.
///
/// ```
/// use ksurv::eval::{report::{evaluate_report, EvalRequest}, Method};
/// let problem = ksurv::paper::environment(1, 2, 1);
/// let paths = problem.plan(&Default::default()).unwrap().paths;
/// let req = EvalRequest { method: Method::Exact, time_limit: None, give_up: None };
/// let r = evaluate_report(&problem, &paths, 1, &req).unwrap();
/// assert!(r.survivability > 0.0 && r.method.is_none());
/// ```
pub fn evaluate_report(
    problem: &Problem,
    paths: &[Vec<VertexId>],
    k: usize,
    req: &EvalRequest,
) -> Result<Report> {
    if matches!(req.method, Method::InclusionExclusion) {
        inclusion_exclusion::check(paths.len())?;
    }
    let (g, traps) = (&problem.map.graph, &problem.traps);
    let start = Instant::now();
    match (req.method, req.time_limit) {
        (Method::MonteCarlo { samples, seed }, None) if req.give_up.is_some() => {
            let fs = forbids(traps, g, paths);
            let est = monte_carlo::estimate_until(traps, &fs, samples, seed, req.give_up)?;
            if est.samples < samples {
                return Err(Error::Limit(format!(
                    "the Monte Carlo evaluation ran past its deadline after {} of {samples} samples; give it a time limit",
                    est.samples
                )));
            }
            let ev = Evaluation {
                survival: fs.iter().map(|f| traps.survival(f)).collect(),
                confidence_interval: Some(est.wilson(k)),
                distribution: est.distribution(),
                evaluator: Evaluator::MonteCarlo,
            };
            Ok(Report::new(problem, k, paths, &ev))
        }
        (Method::MonteCarlo { samples, seed }, Some(t)) => {
            let deadline = start + t;
            let fs = forbids(traps, g, paths);
            let est = monte_carlo::estimate_until(traps, &fs, samples, seed, Some(deadline))?;
            let ev = Evaluation {
                survival: fs.iter().map(|f| traps.survival(f)).collect(),
                confidence_interval: Some(est.wilson(k)),
                distribution: est.distribution(),
                evaluator: Evaluator::MonteCarlo,
            };
            let mut report = Report::new(problem, k, paths, &ev);
            report.method = Some(MethodReport::MonteCarlo(MonteCarloMethod {
                name: "monte-carlo".into(),
                samples: est.samples,
                samples_requested: samples,
                seed,
                stopped_early: est.samples < samples,
                time_limit: t.as_secs_f64(),
            }));
            Ok(report)
        }
        (Method::Exact, Some(t)) => {
            let fs = forbids(traps, g, paths);
            let (distribution, confidence_interval, evaluator, drawn) =
                exact_auto(traps, g, paths, &fs, k, Some(start + t))?;
            let ev = Evaluation {
                survival: fs.iter().map(|f| traps.survival(f)).collect(),
                confidence_interval,
                distribution,
                evaluator,
            };
            let mut report = Report::new(problem, k, paths, &ev);
            report.method = Some(match drawn {
                Some(drawn) => MethodReport::MonteCarlo(MonteCarloMethod {
                    name: "monte-carlo".into(),
                    samples: drawn,
                    samples_requested: FALLBACK_SAMPLES,
                    seed: FALLBACK_SEED,
                    stopped_early: drawn < FALLBACK_SAMPLES,
                    time_limit: t.as_secs_f64(),
                }),
                None => MethodReport::Evaluation(EvalMethod {
                    name: "exact".into(),
                    stopped_early: false,
                    time_limit: t.as_secs_f64(),
                }),
            });
            Ok(report)
        }
        (Method::InclusionExclusion, Some(_)) => Err(Error::input(
            "<request>",
            "time_limit",
            "applies to the exact and Monte Carlo methods, not inclusion-exclusion (which is refused past its term limit instead)",
        )),
        (method, None) => {
            let ev = evaluate(traps, g, paths, k, method)?;
            Ok(Report::new(problem, k, paths, &ev))
        }
    }
}
