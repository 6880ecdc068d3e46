//! `Problem.defend`: the reverse problem, as `ksurv defend` solves it (the library's
//! [`ksurv::defend::defend`], on the interruptible worker thread). The defence block comes
//! from the problem file, from the call's arguments, or from both (the arguments override the
//! file's fields); the result, `ksurv.Defence`, is in [`object`].

mod object;

pub use object::Defence;

use crate::args::{self, OPTIONS};
use crate::problem::Problem;
use crate::{py_err, value_error};
use ksurv::defend::{DefenceHazard, DefendOptions, SearchMode, Sites};
use ksurv::plan::heuristic::HeuristicOptions;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use std::sync::Arc;
use std::time::Duration;

/// The search modes, as `ksurv defend --search` names them.
const SEARCHES: [&str; 4] = ["auto", "greedy", "double-oracle", "exhaustive"];

/// The defence's arguments as Python gave them.
struct Block<'a, 'py> {
    budget: Option<&'a Bound<'py, PyAny>>,
    sites: Option<&'a Bound<'py, PyAny>>,
    p: Option<&'a Bound<'py, PyAny>>,
    lethality: Option<&'a Bound<'py, PyAny>>,
}

/// A field of the defence that neither the call nor the problem file gives.
fn missing(field: &str, example: &str) -> PyErr {
    value_error(
        OPTIONS,
        field,
        format!("missing: the problem has no defence block, so give {field}={example}"),
    )
}

/// The defence: the problem file's block with the call's fields in its place where given.
fn defence(problem: &Problem, b: Block<'_, '_>) -> PyResult<ksurv::defend::Defence> {
    let file = problem.defence.as_ref();
    let budget = match b.budget.filter(|x| !x.is_none()) {
        Some(x) => args::usize_arg(x, OPTIONS, "budget")?,
        None => file
            .map(|d| d.budget)
            .ok_or_else(|| missing("budget", "B"))?,
    };
    let sites = match b.sites.filter(|x| !x.is_none()) {
        Some(x) => sites(&problem.inner, x)?,
        None => file.map_or(Sites::All, |d| d.sites.clone()),
    };
    let p = match b.p.filter(|x| !x.is_none()) {
        Some(x) => {
            let p = args::float(x, OPTIONS, "p")?;
            if !(0.0..=1.0).contains(&p) {
                return Err(value_error(
                    OPTIONS,
                    "p",
                    format!("probability {p} is outside [0, 1]"),
                ));
            }
            p
        }
        None => file.map(|d| d.hazard.p).ok_or_else(|| missing("p", "P"))?,
    };
    let lethality = match b.lethality.filter(|x| !x.is_none()) {
        Some(x) => crate::inputs::profile_at(x, OPTIONS, "lethality")?,
        None => file
            .map(|d| d.hazard.lethality.clone())
            .ok_or_else(|| missing("lethality", "{\"profile\": \"step\", \"radius\": R}"))?,
    };
    Ok(ksurv::defend::Defence {
        budget,
        sites,
        hazard: DefenceHazard { p, lethality },
    })
}

/// `sites=`: `"all"`, or distinct vertices in the map's notation (as a path's vertices).
fn sites(problem: &ksurv::Problem, obj: &Bound<'_, PyAny>) -> PyResult<Sites> {
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        if s == "all" {
            return Ok(Sites::All);
        }
        return Err(value_error(
            OPTIONS,
            "sites",
            format!(
                "must be \"all\" or a list of vertices, got `{}`",
                ksurv::error::excerpt(&s)
            ),
        ));
    }
    let ids = crate::evaluate::paths::one_path(problem, obj, OPTIONS, "sites")?;
    if ids.is_empty() {
        return Err(value_error(
            OPTIONS,
            "sites",
            "must name at least one site (or be \"all\")",
        ));
    }
    let mut seen = std::collections::HashMap::new();
    for (i, &id) in ids.iter().enumerate() {
        if let Some(j) = seen.insert(id, i) {
            return Err(value_error(
                OPTIONS,
                &format!("sites[{i}]"),
                format!("vertex {id} is already site [{j}]"),
            ));
        }
    }
    Ok(Sites::List(ids))
}

/// `problem` with `k` in place of its own (itself when they agree).
fn with_k(problem: &Arc<ksurv::Problem>, k: usize) -> Arc<ksurv::Problem> {
    if k == problem.k {
        return problem.clone();
    }
    let mut p = (**problem).clone();
    p.k = k;
    Arc::new(p)
}

/// The defended problem as a `Problem`: it pickles as `Problem._defended(problem, sites, p,
/// lethality, k)` and keeps the undefended problem's node labels.
fn defended_object(
    py: Python<'_>,
    original: &Bound<'_, Problem>,
    inner: ksurv::Problem,
    sites: &[u32],
    hazard: &DefenceHazard,
) -> PyResult<Problem> {
    let lethality = ksurv::defend::profile_json(&hazard.lethality).to_string();
    let args = PyTuple::new(
        py,
        [
            original.clone().into_any(),
            sites.to_vec().into_pyobject(py)?.into_any(),
            hazard.p.into_pyobject(py)?.into_any(),
            lethality.into_pyobject(py)?.into_any(),
            inner.k.into_pyobject(py)?.into_any(),
        ],
    )?;
    let recipe = ("_defended", args, pyo3::types::PyDict::new(py))
        .into_pyobject(py)?
        .into_any()
        .unbind();
    let o = original.get();
    Ok(Problem {
        recipe: Some(recipe),
        labels: o.labels.as_ref().map(|l| l.clone_ref(py)),
        ..Problem::bare(inner)
    })
}

#[pymethods]
impl Problem {
    /// Places at most ``budget`` hazards so that the team's best Survive_k is as low as
    /// possible, as ``ksurv defend`` does.
    ///
    /// The defender places hazards of one kind (present with probability ``p``, killing a
    /// robot that passes at distance ``d`` with probability ``lethality(d)``) at candidate
    /// sites. The attacker knows where each hazard is and its ``p``, not which are present,
    /// and answers with its best plan: :meth:`Problem.plan` with ``seed`` (and
    /// ``attacker_time_limit``) on the defended problem. The search is greedy with re-planning,
    /// then swaps and a double oracle; tiny instances are searched exhaustively, which proves
    /// the optimum. Three baselines (random sites, sites along the shortest route, the
    /// undefended plan's most used vertices) are judged by the same attacker. The same problem,
    /// options and seed give the JSON of ``ksurv defend``, the timings aside. The defence runs
    /// on a worker thread without the GIL; Ctrl-C (``KeyboardInterrupt``) stops it within
    /// about 50 ms.
    ///
    /// The defence block is the problem file's (``from_file`` of a file with a ``defence``
    /// block), with the fields given here in its place; a problem without one needs
    /// ``budget``, ``p`` and ``lethality`` (``sites`` is ``"all"`` by default).
    ///
    /// Parameters
    /// ----------
    /// budget : int, optional
    ///     Most hazards placed (at least 1); the file's ``budget`` by default.
    /// sites : "all" or sequence, optional
    ///     Candidate sites: ``"all"`` (every vertex but the robots' starts and goals) or
    ///     distinct vertices in the map's notation (cells ``(x, y)`` on grids, ids or points
    ///     elsewhere, as a path's vertices); the file's, else ``"all"``, by default.
    /// p : float, optional
    ///     Each placed hazard's presence probability, in [0, 1].
    /// lethality : dict, optional
    ///     The placed hazards' lethality profile, as for :meth:`Problem.grid`, e.g.
    ///     ``{"profile": "step", "radius": 3}``.
    /// k : int, optional
    ///     Overrides the problem's ``k``.
    /// seed : int, default 1
    ///     The attacker's seed (``Problem.plan(seed=...)``), also the random baseline's.
    /// time_limit : float, optional
    ///     Anytime budget of the search in seconds: every phase stops at it with the best
    ///     defence so far, and time is kept back for the reported plans.
    /// attacker_time_limit : float, optional
    ///     The attacker's own ``time_limit`` for the plans the result reports (the search's
    ///     re-plans run without it).
    /// node_limit : int, optional
    ///     Node limit of the complete search that certifies the attacker's plans (default
    ///     200000; certification only on maps of at most 400 vertices or with ``time_limit``).
    /// replan : int, default 4
    ///     Sites re-planned against per greedy step.
    /// search : str, default "auto"
    ///     ``"auto"`` (greedy, swaps and the double oracle; exhaustive on tiny instances),
    ///     ``"greedy"``, ``"double-oracle"`` (never exhaustive) or ``"exhaustive"`` (every
    ///     placement against the complete search; refused past 10^6 placements).
    ///
    /// Returns
    /// -------
    /// Defence
    ///     The chosen sites, the defended problem, the attacker's plan against it, the
    ///     undefended value, the baselines, and the JSON ``ksurv defend`` prints.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A bad or missing defence field (``<options>: NAME: ...``, or the file's
    ///     ``FILE: defence...: ...``), a bad option, or a problem beyond a limit (``FILE:
    ///     defence: ...``).
    /// TypeError
    ///     ``search`` is not a string.
    /// KeyboardInterrupt
    ///     Ctrl-C during the defence.
    ///
    /// Examples
    /// --------
    /// Two corridors from vertex 0 to vertex 3; a hazard of p = 0.5 on either middle vertex:
    ///
    /// >>> import ksurv
    /// >>> problem = ksurv.Problem.graph([[0, 0], [1, 1], [1, -1], [2, 0]],
    /// ...                               [(0, 1), (1, 3), (0, 2), (2, 3)], start=0, goal=3,
    /// ...                               robots=1, radius=0.5, p=0.0)
    /// >>> d = problem.defend(budget=2, p=0.5, lethality={"profile": "step", "radius": 0.5})
    /// >>> d.sites, d.attacker_survivability, d.undefended_survivability, d.optimal
    /// ([1, 2], 0.5, 1.0, True)
    /// >>> d.plan.survivability == d.problem.plan().survivability
    /// True
    #[pyo3(
        signature = (budget=None, sites=None, p=None, lethality=None, *, k=None, seed=None, time_limit=None, attacker_time_limit=None, node_limit=None, replan=None, search="auto"),
        text_signature = "($self, budget=None, sites=None, p=None, lethality=None, *, k=None, seed=1, time_limit=None, attacker_time_limit=None, node_limit=None, replan=4, search='auto')"
    )]
    #[allow(clippy::too_many_arguments)]
    fn defend(
        slf: &Bound<'_, Problem>,
        py: Python<'_>,
        budget: Option<&Bound<'_, PyAny>>,
        sites: Option<&Bound<'_, PyAny>>,
        p: Option<&Bound<'_, PyAny>>,
        lethality: Option<&Bound<'_, PyAny>>,
        k: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        time_limit: Option<&Bound<'_, PyAny>>,
        attacker_time_limit: Option<&Bound<'_, PyAny>>,
        node_limit: Option<&Bound<'_, PyAny>>,
        replan: Option<&Bound<'_, PyAny>>,
        search: &str,
    ) -> PyResult<Defence> {
        let this = slf.get();
        let k = args::k_or(k, this.inner.k)?;
        args::check_k(k, this.inner.n())?;
        let block = Block {
            budget,
            sites,
            p,
            lethality,
        };
        let defence = self::defence(this, block)?;
        let search = match args::choice(search, OPTIONS, "search", "search", &SEARCHES)? {
            0 => SearchMode::Auto,
            1 => SearchMode::Greedy,
            2 => SearchMode::DoubleOracle,
            _ => SearchMode::Exhaustive,
        };
        let seconds = |t: Option<f64>| t.map(Duration::from_secs_f64);
        let opts = DefendOptions {
            attacker: HeuristicOptions {
                seed: args::seed(seed, "seed")?,
                time_limit: seconds(args::time_limit(
                    attacker_time_limit,
                    "attacker_time_limit",
                )?),
                ..Default::default()
            },
            time_limit: seconds(args::time_limit(time_limit, "time_limit")?),
            node_limit: args::opt_uint(node_limit, "node_limit")?,
            replan: args::usize_or(replan, "replan", 4)?,
            search,
            ..Default::default()
        };
        let problem = with_k(&this.inner, k);
        let label = problem.file.clone();
        let hazard = defence.hazard.clone();
        let out = crate::interrupt::run(py, move |sink| {
            ksurv::defend::defend(&problem, &defence, &opts, sink)
        })?
        .map_err(|e| match e {
            ksurv::Error::Limit(m) => py_err(ksurv::Error::input(&label, "defence", m)),
            e => py_err(e),
        })?;
        let defended = defended_object(py, slf, out.problem, &out.sites, &hazard)?;
        Defence::new(py, Py::new(py, defended)?, out.paths, out.report)
    }

    /// The defended problem of a pickled defence: ``problem`` (with ``k``) and a hazard of
    /// presence ``p`` and profile ``lethality`` (JSON) at each of ``sites`` (vertex ids).
    #[staticmethod]
    fn _defended(
        py: Python<'_>,
        problem: &Bound<'_, Problem>,
        sites: Vec<u32>,
        p: f64,
        lethality: &str,
        k: usize,
    ) -> PyResult<Problem> {
        let bad = |m: String| pyo3::exceptions::PyValueError::new_err(format!("<pickle>: {m}"));
        let value: serde_json::Value =
            serde_json::from_str(lethality).map_err(|e| bad(e.to_string()))?;
        let lethality =
            ksurv::problem::parse_profile(&value, "<pickle>", "lethality").map_err(py_err)?;
        let hazard = DefenceHazard { p, lethality };
        let base = with_k(&problem.get().inner, k);
        let inner = ksurv::defend::defended(&base, &sites, &hazard).map_err(py_err)?;
        defended_object(py, problem, inner, &sites, &hazard)
    }
}
