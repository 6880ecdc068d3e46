//! One code path from a problem and options to a plan and its report, for every front-end (the
//! CLI's `plan` and `demo`, the Python package, the server's `/api/plan`, the defence's attacker): the heuristic, or the complete search seeded
//! with it, with the time split between the two and the typed `method` and `phases` blocks.

use super::exact::{self, ExactOptions};
use super::generate::Generator;
use super::heuristic::{self, HeuristicOptions};
use crate::eval::{evaluate, Method};
use crate::graph::VertexId;
use crate::problem::Problem;
use crate::progress::Progress;
use crate::report::{ExactMethod, HeuristicMethod, MethodReport, Phase, Report};
use crate::Result;
use std::time::{Duration, Instant};

/// Which planner [`plan_report`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Planner {
    /// The heuristic (paper section V.B, with ksurv's additions); anytime under a time limit.
    #[default]
    Heuristic,
    /// The complete search (section V.A), seeded with the heuristic's plan.
    Exact {
        /// Stop after this many search nodes.
        node_limit: Option<u64>,
    },
}

/// A plan: one path per robot, and its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// One path per robot, in robot order.
    pub paths: Vec<Vec<VertexId>>,
    /// The paths' report, with `method` and `phases`.
    pub report: Report,
}

/// Under a time limit `T`, the complete search's incumbent heuristic gets `T / INCUMBENT_SHARE`
/// and the search what is left (at least a millisecond, so that it bounds the open part).
pub const INCUMBENT_SHARE: f64 = 10.0;

/// Plans `problem` for `k` with `planner` and `opts` (whose `time_limit` covers the whole run),
/// reporting to `progress`.
///
/// Errors: invalid options ([`HeuristicOptions::validate`]), and as [`heuristic::plan`] and
/// [`exact::solve`] do; requests the complete search refuses are refused before the incumbent
/// is planned.
///
/// ```
/// use ksurv::plan::{plan_report, Planner};
/// let problem = ksurv::paper::environment(1, 2, 1);
/// let opts = ksurv::PlanOptions { candidates: 10, ..Default::default() };
/// let out = plan_report(&problem, 1, Planner::Heuristic, &opts, &ksurv::progress::Silent).unwrap();
/// assert_eq!(out.paths.len(), 2);
/// assert!(out.report.survivability > 0.0);
/// ```
pub fn plan_report(
    problem: &Problem,
    k: usize,
    planner: Planner,
    opts: &HeuristicOptions,
    progress: &dyn Progress,
) -> Result<Planned> {
    opts.validate()?;
    match planner {
        Planner::Heuristic => {
            let out = heuristic::plan_with_progress(problem, k, opts, progress)?;
            let mut report = Report::new(problem, k, &out.paths, &out.evaluation);
            let mut method = heuristic_method(opts);
            if let Some(t) = opts.time_limit {
                method.time_limit = Some(t.as_secs_f64());
                method.stopped_early = Some(out.stopped_early);
            }
            report.method = Some(MethodReport::Heuristic(method));
            report.phases = Some(out.phases);
            Ok(Planned {
                paths: out.paths,
                report,
            })
        }
        Planner::Exact { node_limit } => exact_report(problem, k, opts, node_limit, progress),
    }
}

/// The `method` block of the heuristic with these options (without the time limit).
pub fn heuristic_method(o: &HeuristicOptions) -> HeuristicMethod {
    HeuristicMethod {
        candidates: o.candidates,
        generate: o.generate.name().into(),
        improve: o.improve.name().into(),
        local_maxima: o.local_maxima,
        max_routes: o.max_routes,
        name: "heuristic".into(),
        penalty_factor: match o.generate {
            Generator::Penalty { factor } => Some(factor),
            _ => None,
        },
        seed: o.seed,
        select: o.select.name().into(),
        stopped_early: None,
        time_limit: None,
        window: o.window,
    }
}

/// The complete search seeded with the heuristic plan.
fn exact_report(
    problem: &Problem,
    k: usize,
    opts: &HeuristicOptions,
    node_limit: Option<u64>,
    progress: &dyn Progress,
) -> Result<Planned> {
    exact::check(problem, k)?;
    let time_limit = opts.time_limit;
    let start = Instant::now();
    let heuristic = heuristic::plan_with_progress(
        problem,
        k,
        &HeuristicOptions {
            time_limit: time_limit.map(|t| t.div_f64(INCUMBENT_SHARE)),
            ..*opts
        },
        progress,
    )?;
    let heuristic_ms = start.elapsed().as_secs_f64() * 1e3;
    let eo = ExactOptions {
        time_limit: time_limit.map(|t| {
            t.saturating_sub(start.elapsed())
                .max(Duration::from_millis(1))
        }),
        node_limit,
    };
    let out = exact::solve_with_progress(problem, k, &eo, Some(&heuristic.paths), progress)?;
    let ev = evaluate(
        &problem.traps,
        &problem.map.graph,
        &out.paths,
        k,
        Method::Exact,
    )?;
    let mut report = Report::new(problem, k, &out.paths, &ev);
    report.method = Some(MethodReport::Exact(ExactMethod {
        incumbent: heuristic_method(opts),
        name: "exact".into(),
        node_limit,
        nodes: out.nodes,
        stopped_early: !out.optimal,
        time_limit: time_limit.map(|t| t.as_secs_f64()),
    }));
    report.phases = Some(vec![
        Phase {
            name: "heuristic".into(),
            ms: (heuristic_ms * 1e3).round() / 1e3,
            survivability: Some(heuristic.evaluation.survive_k(k)),
        },
        Phase {
            name: "search".into(),
            ms: (out.elapsed.as_secs_f64() * 1e6).round() / 1e3,
            survivability: Some(out.survivability),
        },
    ]);
    report.optimal = out.optimal;
    report.upper_bound = Some(if out.optimal {
        report.survivability
    } else {
        out.upper_bound.max(report.survivability)
    });
    Ok(Planned {
        paths: out.paths,
        report,
    })
}
