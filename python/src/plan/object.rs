//! `ksurv.Plan`: one path per robot with the report `ksurv plan` writes, its figures, JSON and
//! pictures.

use super::without_timings;
use crate::args;
use crate::evaluate::paths::paths_arrays;
use crate::problem::Problem;
use crate::py_err;
use ksurv::report::Report;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// One path per robot, its survivor distribution and the planner's report.
///
/// Made by :meth:`Problem.plan`; the class has no public constructor. A plan is a value: it
/// pickles and copies, and compares with ``==`` (equal problems, the same paths and figures,
/// the phases' timings aside).
///
/// Examples
/// --------
/// >>> import numpy as np, ksurv
/// >>> occupancy = np.zeros((5, 8), dtype=bool)
/// >>> occupancy[1:4, 4] = True
/// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
/// >>> plan = problem.plan()
/// >>> plan
/// <ksurv.Plan n = 2, k = 1, survivability = 0.506299>
/// >>> [round(x, 4) for x in plan.distribution]
/// [0.4937, 0.3315, 0.1748]
#[pyclass(frozen, module = "ksurv")]
pub struct Plan {
    /// The problem planned (its node labels name [`Plan::node_paths`]; it pickles with the
    /// plan).
    pub(crate) problem: Py<Problem>,
    pub(crate) paths: Vec<Vec<u32>>,
    pub(crate) report: Report,
}

impl Plan {
    fn inner(&self) -> &ksurv::Problem {
        &self.problem.get().inner
    }

    /// The plan's SVG, drawn on the interruptible worker thread ([`crate::interrupt`]).
    fn draw(&self, py: Python<'_>, traps_seed: u64) -> PyResult<String> {
        let problem = self.problem.get().inner.clone();
        let (paths, report) = (self.paths.clone(), self.report.clone());
        crate::interrupt::run(py, move |_| svg(&problem, &paths, &report, traps_seed))
    }
}

/// The SVG of a problem and its paths, as `ksurv plan --svg` draws it.
pub fn svg(
    problem: &ksurv::Problem,
    paths: &[Vec<u32>],
    report: &Report,
    traps_seed: u64,
) -> String {
    let opts = ksurv_render::RenderOptions {
        traps_seed: Some(traps_seed),
        survivability: Some(report.survivability),
        k: Some(report.k),
        ..Default::default()
    };
    ksurv_render::render_svg(problem, Some(paths), &opts)
}

/// Writes `bytes` to `path`; an I/O error as `OSError` with the CLI's message.
fn write(path: &std::path::Path, bytes: &[u8]) -> PyResult<()> {
    std::fs::write(path, bytes).map_err(|e| py_err(ksurv::Error::io(path.display(), e)))
}

fn traps_seed(obj: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    args::seed(obj, "traps_seed")
}

#[pymethods]
impl Plan {
    /// float: Survive_k of the paths: the probability that at least ``k`` robots arrive.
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

    /// list of numpy.ndarray: Each robot's path as an ``(L, 2)`` array: cells ``(x, y)``
    /// (int64) on grid maps, map coordinates (float64; ``[lon, lat]`` on OSM maps) otherwise.
    #[getter]
    fn paths<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyAny>> {
        paths_arrays(py, self.inner(), &self.paths)
    }

    /// list of list of int: Each robot's path as vertex ids.
    #[getter]
    fn vertices(&self) -> Vec<Vec<u32>> {
        self.paths.clone()
    }

    /// list of list: Each robot's path as node labels of the graph the problem came from
    /// (:meth:`Problem.from_networkx`, :meth:`Problem.from_rustworkx`); vertex ids for other
    /// problems.
    #[getter]
    fn node_paths<'py>(&self, py: Python<'py>) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
        crate::networks::node_paths(py, &self.problem.get().labels, &self.paths)
    }

    /// Problem: The problem the plan was made for (for a defence's plan, the defended
    /// problem).
    #[getter]
    fn problem(&self, py: Python<'_>) -> Py<Problem> {
        self.problem.clone_ref(py)
    }

    /// list of list of (float, float): Each path in map notation, as the JSON's ``coords``
    /// (cells, world metres on ROS maps, or ``[lon, lat]``).
    #[getter]
    fn coords(&self) -> Vec<Vec<[f64; 2]>> {
        self.report.paths.iter().map(|p| p.coords.clone()).collect()
    }

    /// list of float: Pr(P_i), the probability that each robot's path alone is not blocked.
    #[getter]
    fn survival(&self) -> Vec<f64> {
        self.report.paths.iter().map(|p| p.survival).collect()
    }

    /// list of float: Each path's length (the sum of its edge lengths).
    #[getter]
    fn lengths(&self) -> Vec<f64> {
        self.report.paths.iter().map(|p| p.length).collect()
    }

    /// bool: ``True`` only when the complete search (``method="exact"``) proved the plan
    /// optimal.
    #[getter]
    fn optimal(&self) -> bool {
        self.report.optimal
    }

    /// float or None: The complete search's proven upper bound on the optimum; ``None`` for
    /// the heuristic.
    #[getter]
    fn upper_bound(&self) -> Option<f64> {
        self.report.upper_bound
    }

    /// int: The survivability parameter the plan was made for.
    #[getter]
    fn k(&self) -> usize {
        self.report.k
    }

    /// int: Number of robots.
    #[getter]
    fn n(&self) -> usize {
        self.report.n
    }

    /// bool: Are the figures exact? ``False`` for a Monte Carlo estimate (the exact
    /// evaluator's fallback on problems too large for it).
    #[getter]
    fn exact(&self) -> bool {
        self.report.exact
    }

    /// str: The evaluator of the figures: ``"subset-transform"``, ``"window-sweep"``,
    /// ``"lattice"`` or ``"monte-carlo"``.
    #[getter]
    fn evaluator(&self) -> String {
        self.report.evaluator.to_string()
    }

    /// list of dict: The planner's phases, each ``{"name", "ms", "survivability"}`` (``ms``:
    /// wall clock).
    #[getter]
    fn phases<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let phases = self.report.phases.as_deref().unwrap_or_default();
        phases
            .iter()
            .map(|ph| {
                let d = PyDict::new(py);
                d.set_item("name", &ph.name)?;
                d.set_item("ms", ph.ms)?;
                d.set_item("survivability", ph.survivability)?;
                Ok(d)
            })
            .collect()
    }

    /// bool: Did ``time_limit`` cut the plan short?
    #[getter]
    fn stopped_early(&self) -> bool {
        self.report
            .method
            .as_ref()
            .is_some_and(|m| m.stopped_early())
    }

    /// The plan as ``ksurv plan`` writes it.
    ///
    /// Returns
    /// -------
    /// str
    ///     Pretty-printed JSON with a trailing newline; only the phases' ``ms`` differ
    ///     between two runs of the same plan.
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
    /// >>> json.loads(plan.to_json())["survivability"] == plan.survivability
    /// True
    #[pyo3(text_signature = "($self)")]
    fn to_json(&self) -> String {
        self.report.to_json()
    }

    /// Pickles as its problem, paths and report.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::pickle::reduce_result(
            py,
            "plan",
            &self.problem,
            &self.paths,
            self.report.to_json(),
        )
    }

    /// The plan as ``ksurv plan`` writes it, as Python dicts and lists.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``json.loads(self.to_json())``: ``k``, ``n``, ``survivability``, ``distribution``,
    ///     ``paths`` (each with ``vertices``, ``coords``, ``length``, ``survival``),
    ///     ``method``, ``phases``, ``optimal``, ``exact`` and ``evaluator``.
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
    /// >>> d = plan.to_dict()
    /// >>> d["k"], d["n"], d["method"]["name"]
    /// (1, 2, 'heuristic')
    #[pyo3(text_signature = "($self)")]
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        super::json_value(py, &self.report.to_json())
    }

    /// Plans of equal problems are equal when their paths and figures are (the phases'
    /// timings aside): ``p.plan() == p.plan()``, and a pickled plan equals its original.
    fn __eq__(&self, py: Python<'_>, other: &Plan) -> PyResult<bool> {
        Ok(self.paths == other.paths
            && without_timings(&self.report) == without_timings(&other.report)
            && self.problem.get().same(py, other.problem.get())?)
    }

    /// The plan's picture as SVG text, as ``ksurv plan --svg`` draws it.
    ///
    /// Parameters
    /// ----------
    /// traps_seed : int, default 1
    ///     The seed of the trap realisation drawn (the one :meth:`Problem.sample` gives for
    ///     that seed).
    ///
    /// Returns
    /// -------
    /// str
    ///     The SVG document.
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     ``traps_seed`` is not a non-negative integer.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> plan.svg().startswith("<svg")
    /// True
    #[pyo3(signature = (traps_seed=None), text_signature = "($self, traps_seed=1)")]
    fn svg(&self, py: Python<'_>, traps_seed: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
        let seed = self::traps_seed(traps_seed)?;
        self.draw(py, seed)
    }

    /// Writes the plan's picture as SVG, as ``ksurv plan --svg PATH`` (the same bytes).
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike
    ///     The file to write.
    /// traps_seed : int, default 1
    ///     The seed of the trap realisation drawn.
    ///
    /// Returns
    /// -------
    /// None
    ///
    /// Raises
    /// ------
    /// OSError
    ///     The file cannot be written.
    /// ValueError
    ///     ``traps_seed`` is not a non-negative integer.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> import os, tempfile
    /// >>> path = os.path.join(tempfile.mkdtemp(), "plan.svg")
    /// >>> plan.render_svg(path)
    /// >>> open(path).read() == plan.svg()
    /// True
    #[pyo3(signature = (path, traps_seed=None), text_signature = "($self, path, traps_seed=1)")]
    fn render_svg(
        &self,
        py: Python<'_>,
        path: PathBuf,
        traps_seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let seed = self::traps_seed(traps_seed)?;
        let text = self.draw(py, seed)?;
        py.detach(|| write(&path, text.as_bytes()))
    }

    /// The plan's picture as PNG, as ``ksurv plan --png PATH`` draws it.
    ///
    /// Parameters
    /// ----------
    /// path : str or os.PathLike, optional
    ///     The file to write (the bytes of ``ksurv plan --png PATH``); without it the PNG is
    ///     returned.
    /// traps_seed : int, default 1
    ///     The seed of the trap realisation drawn.
    ///
    /// Returns
    /// -------
    /// bytes or None
    ///     The PNG when no ``path`` is given, else ``None``.
    ///
    /// Raises
    /// ------
    /// OSError
    ///     The file cannot be written.
    /// ValueError
    ///     ``traps_seed`` is not a non-negative integer, or the picture cannot be rasterised.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> plan.render_png()[1:4]
    /// b'PNG'
    #[pyo3(signature = (path=None, traps_seed=None), text_signature = "($self, path=None, traps_seed=1)")]
    fn render_png<'py>(
        &self,
        py: Python<'py>,
        path: Option<PathBuf>,
        traps_seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Option<Bound<'py, pyo3::types::PyBytes>>> {
        let seed = self::traps_seed(traps_seed)?;
        let problem = self.problem.get().inner.clone();
        let (paths, report) = (self.paths.clone(), self.report.clone());
        let png = crate::interrupt::run(py, move |_| {
            ksurv_render::svg_to_png(&svg(&problem, &paths, &report, seed))
                .map_err(|e| e.to_string())
        })?
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("rendering PNG: {e}")))?;
        match path {
            Some(path) => py.detach(|| write(&path, &png)).map(|()| None),
            None => Ok(Some(pyo3::types::PyBytes::new(py, &png))),
        }
    }

    /// The picture Jupyter shows for a plan: ``self.svg()`` (the realisation of
    /// ``traps_seed=1``).
    ///
    /// Returns
    /// -------
    /// str
    ///     The SVG document.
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
    /// >>> plan._repr_svg_() == plan.svg()
    /// True
    #[pyo3(text_signature = "($self)")]
    fn _repr_svg_(&self, py: Python<'_>) -> PyResult<String> {
        self.draw(py, 1)
    }

    /// Evaluates the plan's paths again, for example by Monte Carlo or for another ``k``.
    ///
    /// Parameters
    /// ----------
    /// k : int, optional
    ///     Overrides the plan's ``k``.
    /// method : str, default "exact"
    ///     ``"exact"``, ``"inclusion-exclusion"`` or ``"monte-carlo"``; see
    ///     :func:`ksurv.evaluate`.
    /// samples : int, optional
    ///     ``method="monte-carlo"``: number of samples (default 100000).
    /// seed : int, optional
    ///     ``method="monte-carlo"``: the seed of the samples (default 1).
    /// return_samples : bool, default False
    ///     ``method="monte-carlo"``: also return each sample's survivor count, as
    ///     :func:`ksurv.evaluate` does.
    ///
    /// Returns
    /// -------
    /// Evaluation or (Evaluation, numpy.ndarray)
    ///     The survivor distribution of the plan's paths (and with ``return_samples=True``
    ///     the per-sample survivor counts).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     A bad option (``<options>: NAME: ...``).
    /// KeyboardInterrupt
    ///     Ctrl-C during the evaluation.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> plan = problem.plan()
    /// >>> mc = plan.evaluate(method="monte-carlo", samples=10_000, seed=2)
    /// >>> mc.evaluator, mc.exact, mc.survivability
    /// ('monte-carlo', False, 0.502)
    /// >>> round(plan.evaluate(k=2).survivability, 4)
    /// 0.1748
    #[pyo3(
        signature = (k=None, method="exact", samples=None, seed=None, *, return_samples=false),
        text_signature = "($self, k=None, method='exact', samples=None, seed=None, *, return_samples=False)"
    )]
    fn evaluate(
        &self,
        py: Python<'_>,
        k: Option<&Bound<'_, PyAny>>,
        method: &str,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        return_samples: bool,
    ) -> PyResult<Py<PyAny>> {
        let k = args::k_or(k, self.report.k)?;
        let options = crate::evaluate::Options::parse(method, samples, seed, return_samples)?;
        let paths = self.paths.clone();
        crate::evaluate::run(py, self.problem.bind(py), paths, k, options)
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        format!(
            "<ksurv.Plan n = {}, k = {}, survivability = {:.6}{}>",
            r.n,
            r.k,
            r.survivability,
            if r.optimal { " (optimal)" } else { "" }
        )
    }
}
