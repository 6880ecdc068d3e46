//! `Problem.plan`: the heuristic planner or the complete search, with the report `ksurv plan`
//! writes, both from the library's one code path ([`ksurv::plan::plan_report`]), run on the
//! interruptible worker thread. The result, `ksurv.Plan`, is in [`object`].

mod object;

pub use object::Plan;

use crate::args::{self, OPTIONS};
use crate::problem::Problem;
use crate::py_err_at;
use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{HeuristicOptions, DEFAULT_MAX_ROUTES};
use ksurv::plan::improve::{Mode, DEFAULT_WINDOW};
use ksurv::plan::names::DEFAULT_PENALTY_FACTOR;
use ksurv::plan::select::Selector;
use ksurv::plan::{Planned, Planner};
use ksurv::report::Report;
use pyo3::prelude::*;
use std::time::Duration;

/// The options of `Problem.plan` as Python gave them.
pub struct RawOptions<'a, 'py> {
    pub k: Option<&'a Bound<'py, PyAny>>,
    pub seed: Option<&'a Bound<'py, PyAny>>,
    pub candidates: Option<&'a Bound<'py, PyAny>>,
    pub local_maxima: Option<&'a Bound<'py, PyAny>>,
    pub generate: &'a str,
    pub select: &'a str,
    pub improve: &'a str,
    pub method: &'a str,
    pub time_limit: Option<&'a Bound<'py, PyAny>>,
    pub penalty_factor: Option<&'a Bound<'py, PyAny>>,
    pub window: Option<&'a Bound<'py, PyAny>>,
    pub max_routes: Option<&'a Bound<'py, PyAny>>,
    pub node_limit: Option<&'a Bound<'py, PyAny>>,
}

/// A checked plan request.
pub struct Request {
    k: usize,
    opts: HeuristicOptions,
    exact: bool,
    node_limit: Option<u64>,
}

impl Request {
    /// Checks the options; the library checks the rest ([`HeuristicOptions::validate`]).
    pub fn parse(problem: &ksurv::Problem, o: RawOptions<'_, '_>) -> PyResult<Request> {
        let k = args::k_or(o.k, problem.k)?;
        args::check_k(k, problem.n())?;
        let exact = args::choice(
            o.method,
            OPTIONS,
            "method",
            "method",
            &["heuristic", "exact"],
        )? == 1;
        let mut generate: Generator = args::name(o.generate, "generate")?;
        if let Generator::Penalty { factor } = &mut generate {
            *factor = args::opt_float(o.penalty_factor, OPTIONS, "penalty_factor")?
                .unwrap_or(DEFAULT_PENALTY_FACTOR);
        }
        let node_limit = args::opt_uint(o.node_limit, "node_limit")?;
        let time_limit = args::time_limit(o.time_limit, "time_limit")?;
        let seed = args::seed(o.seed, "seed")?;
        let opts = HeuristicOptions {
            generate,
            select: args::name::<Selector>(o.select, "select")?,
            candidates: args::usize_or(o.candidates, "candidates", 100)?,
            local_maxima: args::usize_or(o.local_maxima, "local_maxima", 3)?,
            improve: args::name::<Mode>(o.improve, "improve")?,
            seed,
            window: args::usize_or(o.window, "window", DEFAULT_WINDOW)?,
            max_routes: args::usize_or(o.max_routes, "max_routes", DEFAULT_MAX_ROUTES)?,
            time_limit: time_limit.map(Duration::from_secs_f64),
        };
        opts.validate().map_err(crate::py_err)?;
        Ok(Request {
            k,
            opts,
            exact,
            node_limit,
        })
    }
}

/// Plans without the GIL, on a worker thread; a signal handler's exception (Ctrl-C:
/// `KeyboardInterrupt`) is raised within about 50 ms, and the plan stops at its next progress
/// report ([`crate::interrupt`]).
pub fn run(py: Python<'_>, problem: &Bound<'_, Problem>, r: Request) -> PyResult<Plan> {
    let shared = problem.get().inner.clone();
    let planner = if r.exact {
        Planner::Exact {
            node_limit: r.node_limit,
        }
    } else {
        Planner::Heuristic
    };
    let (k, opts) = (r.k, r.opts);
    let result = crate::interrupt::run(py, move |sink| {
        ksurv::plan::plan_report(&shared, k, planner, &opts, sink)
    })?;
    let file = &problem.get().inner.file;
    let Planned { paths, report } = result.map_err(|e| py_err_at(e, file, "robots"))?;
    Ok(Plan {
        problem: problem.clone().unbind(),
        paths,
        report,
    })
}

/// A report without the phases' wall-clock `ms`, the only part that differs between two runs of
/// the same plan: what `==` compares.
pub(crate) fn without_timings(report: &Report) -> Report {
    let mut r = report.clone();
    if let Some(phases) = &mut r.phases {
        phases.iter_mut().for_each(|p| p.ms = 0.0);
    }
    r
}

/// `json.loads(text)`: a JSON document as Python dicts and lists.
pub(crate) fn json_value<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Problem {
    /// Plans one path per robot maximising Survive_k, as ``ksurv plan`` does.
    ///
    /// The same problem, options and seed give the same plan, bit for bit, as the CLI's.
    /// The plan runs on a worker thread without the GIL; Ctrl-C (``KeyboardInterrupt``) stops
    /// it within about 50 ms.
    ///
    /// Parameters
    /// ----------
    /// k : int, optional
    ///     Overrides the problem's ``k``.
    /// seed : int, default 1
    ///     The seed of the randomised steps.
    /// candidates : int, default 100
    ///     Number ``w`` of candidate paths generated.
    /// local_maxima : int, default 3
    ///     Number ``T`` of local maxima the replacement step climbs to.
    /// generate : str, default "penalty"
    ///     Candidate generator: ``"penalty"`` (the iterative penalty method),
    ///     ``"random-tree"`` (uniform random spanning trees) or ``"k-shortest"`` (Yen's k
    ///     shortest loopless paths).
    /// select : str, default "first-n"
    ///     Initial selection: ``"first-n"`` (the first n generated), ``"random"``,
    ///     ``"remote-clique"``, ``"remote-edge"``, ``"remote-pseudoforest"`` (Frechet
    ///     distance diversity) or ``"survivability"``.
    /// improve : str, default "joint"
    ///     Local search: ``"joint"`` (joint moves of coinciding paths) or ``"paper"`` (the
    ///     paper's Algorithm 1).
    /// method : str, default "heuristic"
    ///     ``"heuristic"``, or ``"exact"``: the complete search seeded with the heuristic plan
    ///     (at most 12 robots), which proves the plan optimal unless stopped.
    /// time_limit : float, optional
    ///     Seconds; past them the best plan so far is returned (``stopped_early``).
    /// penalty_factor : float, default 2.0
    ///     The ``"penalty"`` generator's factor on reused edges.
    /// window : int, default 24
    ///     Longest subpath (in vertices) that shortening replaces in one move.
    /// max_routes : int, default 12
    ///     Most distinct routes the plan uses (1 to 24); past it robots share routes.
    /// node_limit : int, optional
    ///     ``method="exact"``: stop after this many search nodes, with a proven
    ///     ``upper_bound``.
    ///
    /// Returns
    /// -------
    /// Plan
    ///     The paths, their exact survivor distribution and the planner's report.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A bad option (``<options>: NAME: what is wrong``), or a problem beyond a limit
    ///     (``method="exact"`` with more than 12 robots).
    /// TypeError
    ///     A string option that is not a string.
    /// KeyboardInterrupt
    ///     Ctrl-C during the plan.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan(seed=1)
    /// >>> round(plan.survivability, 4), [len(p) for p in plan.paths]
    /// (0.5063, [12, 12])
    /// >>> best = problem.plan(method="exact")
    /// >>> best.optimal, round(best.survivability, 4)
    /// (True, 0.5063)
    #[pyo3(
        signature = (k=None, seed=None, candidates=None, local_maxima=None, generate="penalty", select="first-n", improve="joint", method="heuristic", time_limit=None, *, penalty_factor=None, window=None, max_routes=None, node_limit=None),
        text_signature = "($self, k=None, seed=1, candidates=100, local_maxima=3, generate='penalty', select='first-n', improve='joint', method='heuristic', time_limit=None, *, penalty_factor=2.0, window=24, max_routes=12, node_limit=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        slf: &Bound<'_, Problem>,
        py: Python<'_>,
        k: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        candidates: Option<&Bound<'_, PyAny>>,
        local_maxima: Option<&Bound<'_, PyAny>>,
        generate: &str,
        select: &str,
        improve: &str,
        method: &str,
        time_limit: Option<&Bound<'_, PyAny>>,
        penalty_factor: Option<&Bound<'_, PyAny>>,
        window: Option<&Bound<'_, PyAny>>,
        max_routes: Option<&Bound<'_, PyAny>>,
        node_limit: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Plan> {
        let request = Request::parse(
            &slf.get().inner,
            RawOptions {
                k,
                seed,
                candidates,
                local_maxima,
                generate,
                select,
                improve,
                method,
                time_limit,
                penalty_factor,
                window,
                max_routes,
                node_limit,
            },
        )?;
        run(py, slf, request)
    }
}
