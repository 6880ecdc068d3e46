//! `ksurv.Defence`: the result of `Problem.defend`, holding the JSON `ksurv defend` prints, the
//! defended problem and the attacker's plan on it.

use crate::plan::{json_value, without_timings, Plan};
use crate::problem::Problem;
use ksurv::defend::DefenceReport;
use pyo3::prelude::*;

/// A defence: the chosen sites, the defended problem and the attacker's best answer to it.
///
/// Made by :meth:`Problem.defend`; the class has no public constructor. :attr:`plan` is the
/// plan :meth:`Problem.plan` makes on :attr:`problem` with the attacker's seed (and
/// ``attacker_time_limit``), so anyone can check it; :meth:`to_json` is what ``ksurv defend``
/// prints. A defence is a value: it pickles and copies, and compares with ``==`` (equal
/// problems, the same sites and figures, the timings aside).
///
/// Examples
/// --------
/// >>> import ksurv
/// >>> problem = ksurv.Problem.graph([[0, 0], [1, 1], [1, -1], [2, 0]],
/// ...                               [(0, 1), (1, 3), (0, 2), (2, 3)], start=0, goal=3,
/// ...                               robots=1, radius=0.5, p=0.0)
/// >>> d = problem.defend(budget=1, p=0.5, lethality={"profile": "step", "radius": 0.5})
/// >>> d
/// <ksurv.Defence budget = 1, 1 site, attacker = 1.000000 (undefended 1.000000, optimal)>
/// >>> sorted(d.baselines)
/// ['plan-routes', 'random', 'shortest-path']
#[pyclass(frozen, module = "ksurv")]
pub struct Defence {
    /// The defended problem.
    problem: Py<Problem>,
    /// The attacker's plan on it.
    plan: Py<Plan>,
    report: DefenceReport,
}

impl Defence {
    /// A defence of the defended `problem`, the attacker's `paths` on it and the report.
    pub(crate) fn new(
        py: Python<'_>,
        problem: Py<Problem>,
        paths: Vec<Vec<u32>>,
        report: DefenceReport,
    ) -> PyResult<Defence> {
        let plan = Plan {
            problem: problem.clone_ref(py),
            paths,
            report: report.attacker.clone(),
        };
        Ok(Defence {
            problem,
            plan: Py::new(py, plan)?,
            report,
        })
    }
}

/// A defence report without its wall-clock fields (the phases' `ms`, its own and the
/// attacker's), what `==` compares.
fn without_ms(report: &DefenceReport) -> DefenceReport {
    let mut r = report.clone();
    r.method.phases.iter_mut().for_each(|p| p.ms = 0.0);
    r.attacker = without_timings(&r.attacker);
    r
}

#[pymethods]
impl Defence {
    /// int: The budget asked for (most hazards placed).
    #[getter]
    fn budget(&self) -> usize {
        self.report.budget
    }

    /// list: The chosen sites in the map's notation (cells ``[x, y]`` on grids, ids on
    /// graphs, world metres on ROS maps, ``[lon, lat]`` on OSM maps), ascending by vertex id.
    #[getter]
    fn sites<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.report.sites).expect("JSON values serialise");
        json_value(py, &text)
    }

    /// list of int: The chosen sites as vertex ids, ascending.
    #[getter]
    fn vertices(&self) -> PyResult<Vec<u32>> {
        let map = &self.problem.get().inner.map;
        self.report
            .sites
            .iter()
            .map(|v| {
                map.resolve_vertex(v)
                    .map_err(pyo3::exceptions::PyValueError::new_err)
            })
            .collect()
    }

    /// float: The attacker's Survive_k against the defence (:attr:`plan`'s survivability).
    #[getter]
    fn attacker_survivability(&self) -> f64 {
        self.report.attacker_survivability
    }

    /// float or None: The complete search's proven bound on the attacker's optimum against the
    /// defence (equal to :attr:`attacker_survivability` where it proved the optimum), or
    /// ``None``.
    #[getter]
    fn attacker_upper_bound(&self) -> Option<f64> {
        self.report.attacker_upper_bound
    }

    /// float: The attacker's Survive_k on the problem without the defence.
    #[getter]
    fn undefended_survivability(&self) -> f64 {
        self.report.undefended_survivability
    }

    /// bool: ``True`` only when both the placement and the attacker's answer are proven
    /// optimal (the exhaustive search over placements, each against the complete search).
    #[getter]
    fn optimal(&self) -> bool {
        self.report.optimal
    }

    /// bool: Did ``time_limit`` (or an interrupt of a phase) cut the search short?
    #[getter]
    fn stopped_early(&self) -> bool {
        self.report.method.stopped_early
    }

    /// dict: The baselines judged by the same attacker, ``{"random", "shortest-path",
    /// "plan-routes"}``, each ``{"sites", "attacker_survivability", "attacker_upper_bound"}``
    /// (the random one with each draw's value, ``"draws"``).
    #[getter]
    fn baselines<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.report.baselines).expect("reports serialise");
        json_value(py, &text)
    }

    /// Problem: The defended problem: the problem with one hazard at each chosen site
    /// appended to its traps.
    #[getter]
    fn problem(&self, py: Python<'_>) -> Py<Problem> {
        self.problem.clone_ref(py)
    }

    /// Plan: The attacker's plan on the defended problem, as :meth:`Problem.plan` makes it.
    #[getter]
    fn plan(&self, py: Python<'_>) -> Py<Plan> {
        self.plan.clone_ref(py)
    }

    /// The defence as ``ksurv defend`` prints it.
    ///
    /// Returns
    /// -------
    /// str
    ///     Pretty-printed JSON with a trailing newline: ``budget``, ``sites``, ``attacker``
    ///     (the plan's JSON), ``attacker_survivability``, ``attacker_upper_bound``,
    ///     ``undefended_survivability``, ``baselines``, ``optimal`` and ``method``; only the
    ///     phases' ``ms`` differ between two runs.
    ///
    /// Raises
    /// ------
    /// None
    ///     It does not fail.
    ///
    /// Examples
    /// --------
    /// >>> import json, ksurv
    /// >>> problem = ksurv.Problem.graph([[0, 0], [1, 1], [1, -1], [2, 0]],
    /// ...                               [(0, 1), (1, 3), (0, 2), (2, 3)], start=0, goal=3,
    /// ...                               robots=1, radius=0.5, p=0.0)
    /// >>> d = problem.defend(budget=2, p=0.5, lethality={"profile": "step", "radius": 0.5})
    /// >>> json.loads(d.to_json())["attacker"] == json.loads(d.plan.to_json())
    /// True
    #[pyo3(text_signature = "($self)")]
    fn to_json(&self) -> String {
        self.report.to_json()
    }

    /// The defence as ``ksurv defend`` prints it, as Python dicts and lists.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``json.loads(self.to_json())``.
    ///
    /// Raises
    /// ------
    /// None
    ///     It does not fail.
    ///
    /// Examples
    /// --------
    /// >>> import ksurv
    /// >>> problem = ksurv.Problem.graph([[0, 0], [1, 1], [1, -1], [2, 0]],
    /// ...                               [(0, 1), (1, 3), (0, 2), (2, 3)], start=0, goal=3,
    /// ...                               robots=1, radius=0.5, p=0.0)
    /// >>> d = problem.defend(budget=2, p=0.5, lethality={"profile": "step", "radius": 0.5})
    /// >>> report = d.to_dict()
    /// >>> report["method"]["name"], report["sites"], report["attacker"]["survivability"]
    /// ('defence', [1, 2], 0.5)
    #[pyo3(text_signature = "($self)")]
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_value(py, &self.report.to_json())
    }

    /// Pickles as its defended problem, the attacker's paths and its report.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let paths = &self.plan.get().paths;
        crate::pickle::reduce_result(py, "defence", &self.problem, paths, self.report.to_json())
    }

    /// Defences are equal when their defended problems, the attacker's paths and the figures
    /// are (the timings aside).
    fn __eq__(&self, py: Python<'_>, other: &Defence) -> PyResult<bool> {
        Ok(self.plan.get().paths == other.plan.get().paths
            && without_ms(&self.report) == without_ms(&other.report)
            && self.problem.get().same(py, other.problem.get())?)
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        let n = r.sites.len();
        format!(
            "<ksurv.Defence budget = {}, {n} site{}, attacker = {:.6} (undefended {:.6}{})>",
            r.budget,
            if n == 1 { "" } else { "s" },
            r.attacker_survivability,
            r.undefended_survivability,
            if r.optimal { ", optimal" } else { "" }
        )
    }
}
