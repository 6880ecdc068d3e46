//! `ksurv.evaluate` and `ksurv.Evaluation`: the survivor distribution of given paths, as
//! `ksurv eval` computes it.

use crate::args::{self, asarray, describe, shape_kind, OPTIONS};
use crate::{py_err_at, value_error};
use ksurv::eval::Method;
use ksurv::maps::MapKind;
use ksurv::report::Report;
use ksurv::VertexRef;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::sync::Arc;

/// The source named in errors about the paths given to `evaluate` (the CLI names the paths
/// file there).
const PATHS: &str = "<paths>";

/// The paths as numpy arrays: `(L, 2)` int64 cells on grid maps, float64 map coordinates
/// otherwise.
pub fn paths_arrays<'py>(
    py: Python<'py>,
    problem: &ksurv::Problem,
    paths: &[Vec<u32>],
) -> Vec<Bound<'py, PyAny>> {
    let map = &problem.map;
    paths
        .iter()
        .map(|p| match map.grid() {
            Some(g) => {
                let flat: Vec<i64> = p
                    .iter()
                    .flat_map(|&v| {
                        let (x, y) = g.cell(v);
                        [x as i64, y as i64]
                    })
                    .collect();
                let a = Array2::from_shape_vec((p.len(), 2), flat).expect("L x 2");
                PyArray2::from_owned_array(py, a).into_any()
            }
            None => {
                let flat: Vec<f64> = p.iter().flat_map(|&v| map.vertex_notation(v)).collect();
                let a = Array2::from_shape_vec((p.len(), 2), flat).expect("L x 2");
                PyArray2::from_owned_array(py, a).into_any()
            }
        })
        .collect()
}

/// One path given in Python as vertex ids (a 1-D integer sequence) or as an `(L, 2)` array of
/// coordinates: cells `(x, y)` when integers on grid maps, `[lon, lat]` on OSM maps, points
/// (their nearest vertex) otherwise. Errors name `file` and `field[j]`.
pub fn one_path(
    problem: &ksurv::Problem,
    obj: &Bound<'_, PyAny>,
    file: &str,
    field: &str,
) -> PyResult<Vec<u32>> {
    let bad = |what: String| {
        value_error(
            file,
            field,
            format!("must be a list of vertex ids or an (L, 2) array of coordinates, got {what}"),
        )
    };
    let arr = asarray(obj).map_err(|_| bad(args::repr(obj)))?;
    let (shape, kind) = shape_kind(&arr)?;
    let map = &problem.map;
    let refs: Vec<VertexRef> = match (shape.as_slice(), kind) {
        ([0], _) => Vec::new(),
        ([_], 'i' | 'u') => {
            // uint64 ids past i64::MAX stay exact as u64; signed ones as i64.
            let ids: Vec<i128> = if kind == 'u' {
                let v: Vec<u64> = arr.call_method0("tolist")?.extract()?;
                v.into_iter().map(i128::from).collect()
            } else {
                let v: Vec<i64> = arr.call_method0("tolist")?.extract()?;
                v.into_iter().map(i128::from).collect()
            };
            ids.iter()
                .enumerate()
                .map(|(j, &id)| {
                    u32::try_from(id).map(VertexRef::Id).map_err(|_| {
                        value_error(
                            file,
                            &format!("{field}[{j}]"),
                            format!("vertex {id} is not a non-negative integer id"),
                        )
                    })
                })
                .collect::<PyResult<_>>()?
        }
        ([_, 2], 'i' | 'u') if map.grid().is_some() => cells(&arr, kind, file, field)?,
        ([_, 2], 'f') if cell_frame(map) => cells(&arr, kind, file, field)?,
        ([_, 2], 'i' | 'u' | 'f') => {
            let points: Vec<[f64; 2]> = arr
                .call_method1("astype", ("float64",))?
                .call_method0("tolist")?
                .extract()?;
            let geo = matches!(map.kind, MapKind::Geo(_));
            points
                .iter()
                .map(|&[x, y]| {
                    if geo {
                        VertexRef::LonLat(x, y)
                    } else {
                        VertexRef::World(x, y)
                    }
                })
                .collect()
        }
        _ => return Err(bad(describe(&arr))),
    };
    refs.into_iter()
        .enumerate()
        .map(|(j, v)| {
            map.vertex(v)
                .map_err(|m| value_error(file, &format!("{field}[{j}]"), m))
        })
        .collect()
}

/// Is the map a grid named by cells (MovingAI, inline), where a float coordinate must be an
/// integral cell? (ROS grids are named in world metres: floats are points there.)
fn cell_frame(map: &ksurv::maps::Map) -> bool {
    map.grid()
        .is_some_and(|g| matches!(g.frame, ksurv::maps::grid::GridFrame::Cells))
}

/// An (L, 2) array of cells: integers, or floats that are integral (a float cell such as 3.5
/// is refused, not snapped to a neighbour).
fn cells(arr: &Bound<'_, PyAny>, kind: char, file: &str, field: &str) -> PyResult<Vec<VertexRef>> {
    {
        let values: Vec<[f64; 2]> = arr
            .call_method1("astype", ("float64",))?
            .call_method0("tolist")?
            .extract()?;
        if kind == 'f' {
            if let Some((j, c)) = values
                .iter()
                .enumerate()
                .find(|(_, c)| c.iter().any(|x| x.fract() != 0.0 || !x.is_finite()))
            {
                return Err(value_error(
                    file,
                    &format!("{field}[{j}]"),
                    format!(
                        "[{}, {}] is not a cell: grid paths are integer cells (x, y)",
                        c[0], c[1]
                    ),
                ));
            }
        }
        let cells: Vec<[i128; 2]> = if kind == 'u' {
            let v: Vec<[u64; 2]> = arr.call_method0("tolist")?.extract()?;
            v.into_iter().map(|[x, y]| [x.into(), y.into()]).collect()
        } else if kind == 'i' {
            let v: Vec<[i64; 2]> = arr.call_method0("tolist")?.extract()?;
            v.into_iter().map(|[x, y]| [x.into(), y.into()]).collect()
        } else {
            values
                .iter()
                .map(|&[x, y]| [x as i128, y as i128])
                .collect()
        };
        cells
            .iter()
            .enumerate()
            .map(
                |(j, &[x, y])| match (usize::try_from(x), usize::try_from(y)) {
                    (Ok(x), Ok(y)) => Ok(VertexRef::Cell(x, y)),
                    _ => Err(value_error(
                        file,
                        &format!("{field}[{j}]"),
                        format!("cell [{x}, {y}] is outside the grid"),
                    )),
                },
            )
            .collect::<PyResult<_>>()
    }
}

fn method_of(
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<Method> {
    let given = |x: Option<&Bound<'_, PyAny>>| x.is_some_and(|x| !x.is_none());
    if method != "monte-carlo" {
        // As `ksurv eval`: Monte Carlo's settings with another method are refused, not
        // dropped (the default method's fallback has fixed settings).
        for (name, x) in [("samples", samples), ("seed", seed)] {
            if given(x) {
                return Err(value_error(
                    OPTIONS,
                    name,
                    "applies to method=\"monte-carlo\" only",
                ));
            }
        }
    }
    let samples = match samples {
        Some(s) if !s.is_none() => args::uint(s, OPTIONS, "samples")?,
        _ => 100_000,
    };
    let seed = match seed {
        Some(s) if !s.is_none() => args::uint(s, OPTIONS, "seed")?,
        _ => 1,
    };
    match method {
        "exact" => Ok(Method::Exact),
        "inclusion-exclusion" => Ok(Method::InclusionExclusion),
        "monte-carlo" => Ok(Method::MonteCarlo { samples, seed }),
        m => Err(value_error(
            OPTIONS,
            "method",
            format!(
                "unknown method `{}` (expected one of: exact, inclusion-exclusion, monte-carlo)",
                ksurv::error::excerpt(m)
            ),
        )),
    }
}

/// Most samples `return_samples=True` keeps: one count a sample, 100 MB as uint8.
pub const MAX_RETURNED_SAMPLES: u64 = 100_000_000;

/// Each sample's survivor count, in the narrowest unsigned type that holds `n`.
pub enum Counts {
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
}

/// An evaluation for Python: the `Evaluation`, or `(Evaluation, counts)` with the per-sample
/// survivor counts as a numpy array.
pub fn wrap(py: Python<'_>, ev: Evaluation, counts: Option<Counts>) -> PyResult<Py<PyAny>> {
    let ev = Py::new(py, ev)?.into_any();
    let array = match counts {
        None => return Ok(ev),
        Some(Counts::U8(v)) => PyArray1::from_vec(py, v).into_any(),
        Some(Counts::U16(v)) => PyArray1::from_vec(py, v).into_any(),
        Some(Counts::U32(v)) => PyArray1::from_vec(py, v).into_any(),
    };
    Ok((ev, array).into_pyobject(py)?.into_any().unbind())
}

/// `return_samples=True` applies to Monte Carlo, up to [`MAX_RETURNED_SAMPLES`].
fn check_return_samples(method: &Method, return_samples: bool) -> PyResult<()> {
    match method {
        _ if !return_samples => Ok(()),
        Method::MonteCarlo { samples, .. } if *samples > MAX_RETURNED_SAMPLES => Err(value_error(
            OPTIONS,
            "samples",
            format!(
                "{samples} is over the limit of {MAX_RETURNED_SAMPLES} with return_samples=True \
                 (one count is kept per sample)"
            ),
        )),
        Method::MonteCarlo { .. } => Ok(()),
        _ => Err(value_error(
            OPTIONS,
            "return_samples",
            "applies to method=\"monte-carlo\" only",
        )),
    }
}

/// Evaluates Python paths (see [`one_path`]).
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    problem: &Arc<ksurv::Problem>,
    paths: &Bound<'_, PyAny>,
    k: Option<&Bound<'_, PyAny>>,
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    return_samples: bool,
) -> PyResult<(Evaluation, Option<Counts>)> {
    let k = match args::opt_usize(k, OPTIONS, "k")? {
        Some(k) => k,
        None => problem.k,
    };
    let method_checked = method_of(method, samples, seed)?;
    check_return_samples(&method_checked, return_samples)?;
    let ids = paths_of(problem, paths)?;
    evaluate_ids(py, problem, ids, k, method_checked, return_samples)
}

/// Paths given in Python as a list of paths (each as [`one_path`] reads it), or the paths of a
/// `Plan` or `Evaluation`.
pub fn paths_of(problem: &ksurv::Problem, paths: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<u32>>> {
    if let Ok(plan) = paths.cast::<crate::plan::Plan>() {
        return Ok(plan.get().paths.clone());
    }
    if let Ok(ev) = paths.cast::<Evaluation>() {
        return Ok(ev.get().paths.clone());
    }
    if paths.is_instance_of::<pyo3::types::PyString>() {
        return Err(value_error(
            PATHS,
            "paths",
            "must be a list of paths, one per robot",
        ));
    }
    let list: Vec<Bound<'_, PyAny>> = paths
        .try_iter()
        .and_then(|it| it.collect::<PyResult<_>>())
        .map_err(|_| value_error(PATHS, "paths", "must be a list of paths, one per robot"))?;
    list.iter()
        .enumerate()
        .map(|(i, p)| one_path(problem, p, PATHS, &format!("paths[{i}]")))
        .collect()
}

/// One path per robot, each from its start to its goal along edges, or a `ValueError`.
pub fn check_paths(problem: &ksurv::Problem, paths: &[Vec<u32>]) -> PyResult<()> {
    if paths.len() != problem.n() {
        return Err(value_error(
            PATHS,
            "paths",
            format!(
                "has {} paths, the problem has {} robots",
                paths.len(),
                problem.n()
            ),
        ));
    }
    for (i, p) in paths.iter().enumerate() {
        problem
            .check_path(i, p)
            .map_err(|e| value_error(PATHS, &format!("paths[{i}]"), e))?;
    }
    Ok(())
}

/// Evaluates paths of vertex ids.
#[allow(clippy::too_many_arguments)]
pub fn run_ids(
    py: Python<'_>,
    problem: &Arc<ksurv::Problem>,
    paths: Vec<Vec<u32>>,
    k: usize,
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    return_samples: bool,
) -> PyResult<(Evaluation, Option<Counts>)> {
    let method = method_of(method, samples, seed)?;
    check_return_samples(&method, return_samples)?;
    evaluate_ids(py, problem, paths, k, method, return_samples)
}

/// Evaluates on a worker thread without the GIL, as plans run ([`crate::interrupt`]): Ctrl-C
/// raises `KeyboardInterrupt` within about 50 ms, and a Monte Carlo estimate stops at its next
/// chunk of samples.
fn evaluate_ids(
    py: Python<'_>,
    problem: &Arc<ksurv::Problem>,
    paths: Vec<Vec<u32>>,
    k: usize,
    method: Method,
    return_samples: bool,
) -> PyResult<(Evaluation, Option<Counts>)> {
    crate::problem::check_k(k, problem.n())?;
    check_paths(problem, &paths)?;
    let shared = problem.clone();
    let (result, paths) = crate::interrupt::run(py, move |cancel| {
        let out = compute(&shared, &paths, k, method, return_samples, cancel.flag());
        (out, paths)
    })?;
    let (report, counts) = result.map_err(|e| py_err_at(e, PATHS, "paths"))?;
    let ev = Evaluation {
        problem: problem.clone(),
        recipe: None,
        labels: None,
        paths,
        report,
    };
    Ok((ev, counts))
}

/// The report of `ksurv eval`, and the per-sample counts when asked for (Monte Carlo).
fn compute(
    p: &ksurv::Problem,
    paths: &[Vec<u32>],
    k: usize,
    method: Method,
    keep: bool,
    cancel: &std::sync::atomic::AtomicBool,
) -> ksurv::Result<(Report, Option<Counts>)> {
    let (ev, counts) = match method {
        Method::MonteCarlo { samples, seed } => {
            monte_carlo(p, paths, k, samples, seed, keep, cancel)?
        }
        _ => {
            if method == Method::InclusionExclusion {
                // Refused before anything is computed per path, as `ksurv eval` does.
                ksurv::eval::inclusion_exclusion::check(paths.len())?;
            }
            let ev = ksurv::eval::evaluate(&p.traps, &p.map.graph, paths, k, method)?;
            (ev, None)
        }
    };
    Ok((Report::new(p, k, paths, &ev), counts))
}

/// `ksurv::eval::evaluate` with `Method::MonteCarlo`, step by step (the same calls, so the same
/// figures), with a cancel flag and, when `keep`, each sample's survivor count.
fn monte_carlo(
    p: &ksurv::Problem,
    paths: &[Vec<u32>],
    k: usize,
    samples: u64,
    seed: u64,
    keep: bool,
    cancel: &std::sync::atomic::AtomicBool,
) -> ksurv::Result<(ksurv::eval::Evaluation, Option<Counts>)> {
    use ksurv::eval::monte_carlo::estimate_with;
    let (model, cancel) = (&p.traps, Some(cancel));
    let fs = ksurv::eval::forbids(model, &p.map.graph, paths);
    // One survival per distinct path, as `evaluate` computes them.
    let mut memo: std::collections::HashMap<*const ksurv::traps::Forbid, f64> = Default::default();
    let survival = fs
        .iter()
        .map(|f| {
            *memo
                .entry(Arc::as_ptr(f))
                .or_insert_with(|| model.survival(f))
        })
        .collect();
    let n = paths.len();
    let len = usize::try_from(samples).unwrap_or(0);
    let (est, counts) = if !keep {
        let est = estimate_with::<u8>(model, &fs, samples, seed, cancel, None)?;
        (est, None)
    } else if n <= u8::MAX as usize {
        let mut v = vec![0u8; len];
        let est = estimate_with(model, &fs, samples, seed, cancel, Some(&mut v))?;
        (est, Some(Counts::U8(v)))
    } else if n <= u16::MAX as usize {
        let mut v = vec![0u16; len];
        let est = estimate_with(model, &fs, samples, seed, cancel, Some(&mut v))?;
        (est, Some(Counts::U16(v)))
    } else {
        let mut v = vec![0u32; len];
        let est = estimate_with(model, &fs, samples, seed, cancel, Some(&mut v))?;
        (est, Some(Counts::U32(v)))
    };
    let ev = ksurv::eval::Evaluation {
        distribution: est.distribution(),
        survival,
        confidence_interval: Some(est.wilson(k)),
        evaluator: ksurv::eval::Evaluator::MonteCarlo,
    };
    Ok((ev, counts))
}

/// The survivor distribution of one path per robot, as ``ksurv eval`` computes it.
///
/// Parameters
/// ----------
/// problem : Problem
///     The problem the paths are on.
/// paths : sequence of array_like
///     One path per robot, from its start to its goal through adjacent vertices: what
///     :attr:`Plan.paths` gives (``(L, 2)`` cells ``(x, y)`` on grids, coordinates
///     otherwise) or lists of vertex ids (:attr:`Plan.vertices`).
/// k : int, optional
///     Overrides the problem's ``k``.
/// method : str, default "exact"
///     ``"exact"`` (the fastest exact evaluator that fits; past their limits a Monte Carlo
///     estimate flagged ``exact=False``), ``"inclusion-exclusion"`` (the paper's formula, for
///     few robots: at most 2^24 terms) or ``"monte-carlo"`` (``samples`` seeded samples, with a
///     95% interval).
/// samples : int, optional
///     ``method="monte-carlo"`` only: number of samples (default 100000, at most 10^9, or
///     10^8 with ``return_samples``).
/// seed : int, optional
///     ``method="monte-carlo"`` only: the seed (default 1); a seed and sample count give the
///     same figures on any machine and thread count.
/// return_samples : bool, default False
///     ``method="monte-carlo"`` only: also return each sample's survivor count, the samples
///     the estimate counts (so their histogram is ``distribution`` times ``samples``, and
///     the first ``m`` of them are the samples of ``samples=m``).
///
/// Returns
/// -------
/// Evaluation or (Evaluation, numpy.ndarray)
///     The survivor distribution and figures, as ``ksurv eval`` writes them; with
///     ``return_samples=True`` also a 1-D array of ``samples`` survivor counts (uint8 for up
///     to 255 robots, uint16 up to 65535, else uint32).
///
/// Raises
/// ------
/// ValueError
///     Bad paths (``<paths>: paths[i]: what is wrong``: the wrong count, a path that does not
///     start at its robot's start, end at its goal or move along edges), bad options
///     (``<options>: NAME: ...``; ``samples`` or ``seed`` with another method), or a request
///     beyond a limit.
/// TypeError
///     ``problem`` is not a :class:`Problem`, or ``method`` is not a string.
/// KeyboardInterrupt
///     Ctrl-C: the evaluation runs on a worker thread without the GIL, and a Monte Carlo
///     estimate stops within a chunk of samples.
///
/// Examples
/// --------
/// >>> import numpy as np, ksurv
/// >>> occupancy = np.zeros((5, 8), dtype=bool)
/// >>> occupancy[1:4, 4] = True
/// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
/// >>> plan = problem.plan()
/// >>> ev = ksurv.evaluate(problem, plan.paths)
/// >>> ev.survivability == plan.survivability, ev.evaluator
/// (True, 'subset-transform')
/// >>> mc = ksurv.evaluate(problem, plan.paths, method="monte-carlo", samples=10_000, seed=2)
/// >>> [round(x, 3) for x in mc.confidence_interval]
/// [0.492, 0.512]
/// >>> mc, survivors = ksurv.evaluate(problem, plan.paths, method="monte-carlo", samples=10_000,
/// ...                                seed=2, return_samples=True)
/// >>> survivors.dtype, survivors.shape
/// (dtype('uint8'), (10000,))
/// >>> (np.bincount(survivors, minlength=3) / 10_000).tolist() == mc.distribution
/// True
#[pyfunction]
#[pyo3(
    signature = (problem, paths, k=None, method="exact", samples=None, seed=None, *, return_samples=false),
    text_signature = "(problem, paths, k=None, method='exact', samples=None, seed=None, *, return_samples=False)"
)]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    problem: &Bound<'_, crate::problem::Problem>,
    paths: &Bound<'_, PyAny>,
    k: Option<&Bound<'_, PyAny>>,
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    return_samples: bool,
) -> PyResult<Py<PyAny>> {
    let p = problem.get();
    let (mut ev, counts) = run(
        py,
        &p.inner,
        paths,
        k,
        method,
        samples,
        seed,
        return_samples,
    )?;
    ev.recipe = p.recipe.as_ref().map(|r| r.clone_ref(py));
    ev.labels = p.labels.as_ref().map(|l| l.clone_ref(py));
    wrap(py, ev, counts)
}

/// The survivor distribution of given paths, as ``ksurv eval`` reports it.
///
/// Made by :func:`ksurv.evaluate`, :meth:`Problem.evaluate` or :meth:`Plan.evaluate`; the
/// class has no public constructor. An evaluation is a value: it pickles, copies and compares
/// with ``==``.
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
    pub(crate) problem: Arc<ksurv::Problem>,
    /// The problem's recipe, for pickling ([`crate::pickle`]).
    pub(crate) recipe: Option<Py<PyAny>>,
    /// The problem's node labels ([`crate::networks`]).
    pub(crate) labels: Option<Py<pyo3::types::PyList>>,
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
        paths_arrays(py, &self.problem, &self.paths)
    }

    /// list of list of int: The paths evaluated, as vertex ids.
    #[getter]
    fn vertices(&self) -> Vec<Vec<u32>> {
        self.paths.clone()
    }

    /// list of list: The paths evaluated as node labels (:attr:`Plan.node_paths`).
    #[getter]
    fn node_paths<'py>(&self, py: Python<'py>) -> PyResult<Vec<Vec<Bound<'py, PyAny>>>> {
        crate::networks::node_paths(py, &self.labels, &self.paths)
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
            &self.recipe,
            &self.labels,
            &self.paths,
            &self.report,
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
        crate::plan::to_dict(py, &self.report)
    }

    /// Evaluations of the same ``Problem`` object are equal when their paths and figures are.
    fn __eq__(&self, other: &Evaluation) -> bool {
        Arc::ptr_eq(&self.problem, &other.problem)
            && self.paths == other.paths
            && crate::plan::without_timings(&self.report)
                == crate::plan::without_timings(&other.report)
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
