//! `ksurv.Evaluation`: the survivor distribution and figures of given paths, with the report
//! `ksurv eval` writes.

use super::paths::paths_arrays;
use crate::problem::Problem;
use ksurv::report::Report;
use pyo3::prelude::*;

/// The survivor distribution of given paths, as ``ksurv eval`` reports it.
///
/// Made by :func:`ksurv.evaluate`, :meth:`Problem.evaluate` or :meth:`Plan.evaluate`; the
/// class has no public constructor. An evaluation is a value: it pickles, copies and compares
/// with ``==`` (equal problems, the same paths and figures).
///
/// Examples
/// --------
/// >>> import numpy as np, ksurv
/// >>> occupancy = np.zeros((5, 8), dtype=bool)
/// >>> occupancy[1:4, 4] = True
/// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
/// >>> plan = problem.plan()
/// >>> ev = plan.evaluate(k=2)
/// >>> ev
/// <ksurv.Evaluation n = 2, k = 2, survivability = 0.174825 (subset-transform)>
#[pyclass(frozen, module = "ksurv")]
pub struct Evaluation {
    /// The problem of the paths (its node labels name [`Evaluation::node_paths`]).
    pub(crate) problem: Py<Problem>,
    pub(crate) paths: Vec<Vec<u32>>,
    pub(crate) report: Report,
}

#[pymethods]
impl Evaluation {
    /// float: Survive_k, the probability that at least ``k`` robots arrive (an estimate for
    /// Monte Carlo).
    #[getter]
    fn survivability(&self) -> f64 {
        self.report.survivability
    }

    /// list of float: ``distribution[j]`` is the probability that exactly ``j`` robots
    /// arrive, ``j = 0..n``.
    #[getter]
    fn distribution(&self) -> Vec<f64> {
        self.report.distribution.clone()
    }

    /// list of float: Pr(P_i), each path's probability of not being blocked alone (exact for
    /// every method).
    #[getter]
    fn survival(&self) -> Vec<f64> {
        self.report.paths.iter().map(|p| p.survival).collect()
    }

    /// tuple of float or None: Monte Carlo only, the 95% Wilson interval ``(low, high)`` of
    /// Survive_k; ``None`` for exact figures.
    #[getter]
    fn confidence_interval(&self) -> Option<(f64, f64)> {
        self.report.confidence_interval.map(|[a, b]| (a, b))
    }

    /// bool: Are the figures exact? ``False`` for Monte Carlo, and for the exact method's
    /// Monte Carlo fallback on problems too large for it.
    #[getter]
    fn exact(&self) -> bool {
        self.report.exact
    }

    /// str: The evaluator: ``"subset-transform"``, ``"window-sweep"``, ``"lattice"``,
    /// ``"inclusion-exclusion"`` or ``"monte-carlo"``.
    #[getter]
    fn evaluator(&self) -> String {
        self.report.evaluator.to_string()
    }

    /// int: The survivability parameter of ``survivability``.
    #[getter]
    fn k(&self) -> usize {
        self.report.k
    }

    /// int: Number of robots.
    #[getter]
    fn n(&self) -> usize {
        self.report.n
    }

    /// list of numpy.ndarray: The paths evaluated, as :attr:`Plan.paths` gives them.
    #[getter]
    fn paths<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyAny>> {
        paths_arrays(py, &self.problem.get().inner, &self.paths)
    }

    /// list of list of int: The paths evaluated, as vertex ids.
    #[getter]
    fn vertices(&self) -> Vec<Vec<u32>> {
        self.paths.clone()
    }

    /// list of list: The paths evaluated as node labels (:attr:`Plan.node_paths`).
    #[getter]
    fn node_paths<'py>(&self, py: Python<'py>) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
        crate::networks::node_paths(py, &self.problem.get().labels, &self.paths)
    }

    /// Problem: The problem of the paths.
    #[getter]
    fn problem(&self, py: Python<'_>) -> Py<Problem> {
        self.problem.clone_ref(py)
    }

    /// The evaluation as ``ksurv eval`` writes it.
    ///
    /// Returns
    /// -------
    /// str
    ///     Pretty-printed JSON with a trailing newline, the bytes ``ksurv eval`` prints.
    ///
    /// Raises
    /// ------
    /// None
    ///     It does not fail.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> import json
    /// >>> json.loads(plan.evaluate().to_json())["evaluator"]
    /// 'subset-transform'
    #[pyo3(text_signature = "($self)")]
    fn to_json(&self) -> String {
        self.report.to_json()
    }

    /// Pickles as its problem, paths and report.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::pickle::reduce_result(
            py,
            "evaluation",
            &self.problem,
            &self.paths,
            self.report.to_json(),
        )
    }

    /// The evaluation as ``ksurv eval`` writes it, as Python dicts and lists.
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
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> d = plan.evaluate(method="monte-carlo", samples=1000).to_dict()
    /// >>> d["evaluator"], len(d["confidence_interval"])
    /// ('monte-carlo', 2)
    #[pyo3(text_signature = "($self)")]
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::plan::json_value(py, &self.report.to_json())
    }

    /// Evaluations of equal problems are equal when their paths and figures are (a pickled
    /// evaluation equals its original).
    fn __eq__(&self, py: Python<'_>, other: &Evaluation) -> PyResult<bool> {
        Ok(self.paths == other.paths
            && crate::plan::without_timings(&self.report)
                == crate::plan::without_timings(&other.report)
            && self.problem.get().same(py, other.problem.get())?)
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        let ci = match r.confidence_interval {
            Some([a, b]) => format!(", 95% CI [{a:.6}, {b:.6}]"),
            None => String::new(),
        };
        format!(
            "<ksurv.Evaluation n = {}, k = {}, survivability = {:.6}{ci} ({})>",
            r.n, r.k, r.survivability, r.evaluator
        )
    }
}
