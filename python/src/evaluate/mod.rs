//! `ksurv.evaluate`, `Problem.evaluate` and `Plan.evaluate`: the survivor distribution of given
//! paths, as `ksurv eval` computes it, on the interruptible worker thread. Paths are read in
//! [`paths`]; the result, `ksurv.Evaluation`, is in [`object`].

mod object;
pub mod paths;

pub use object::Evaluation;

use crate::args::{self, OPTIONS};
use crate::problem::Problem;
use crate::{py_err_at, value_error};
use ksurv::eval::Method;
use ksurv::report::Report;
use numpy::PyArray1;
use paths::{check_paths, paths_of, PATHS};
use pyo3::prelude::*;
use std::sync::Arc;

/// The checked options of an evaluation (`method`, `samples`, `seed`, `return_samples`), as
/// `ksurv.evaluate`, `Problem.evaluate` and `Plan.evaluate` take them.
pub struct Options {
    method: Method,
    return_samples: bool,
}

impl Options {
    /// Checks the options, in the order their errors are reported.
    pub fn parse(
        method: &str,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        return_samples: bool,
    ) -> PyResult<Options> {
        let method = method_of(method, samples, seed)?;
        check_return_samples(&method, return_samples)?;
        Ok(Options {
            method,
            return_samples,
        })
    }
}

fn method_of(
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<Method> {
    let given = args::given;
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
    let samples = args::uint_or(samples, "samples", 100_000)?;
    let seed = args::seed(seed, "seed")?;
    let methods = ["exact", "inclusion-exclusion", "monte-carlo"];
    Ok(
        match args::choice(method, OPTIONS, "method", "method", &methods)? {
            0 => Method::Exact,
            1 => Method::InclusionExclusion,
            _ => Method::MonteCarlo { samples, seed },
        },
    )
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
fn wrap(py: Python<'_>, ev: Evaluation, counts: Option<Counts>) -> PyResult<Py<PyAny>> {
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

/// Evaluates paths of vertex ids on a worker thread without the GIL, as plans run
/// ([`crate::interrupt`]): Ctrl-C raises `KeyboardInterrupt` within about 50 ms, and a Monte
/// Carlo estimate stops at its next chunk of samples. Returns what Python gets ([`wrap`]).
pub fn run(
    py: Python<'_>,
    problem: &Bound<'_, Problem>,
    paths: Vec<Vec<u32>>,
    k: usize,
    options: Options,
) -> PyResult<Py<PyAny>> {
    let shared = problem.get().inner.clone();
    args::check_k(k, shared.n())?;
    check_paths(&shared, &paths)?;
    let Options {
        method,
        return_samples,
    } = options;
    let (result, paths) = crate::interrupt::run(py, move |cancel| {
        let out = compute(&shared, &paths, k, method, return_samples, cancel.flag());
        (out, paths)
    })?;
    let (report, counts) = result.map_err(|e| py_err_at(e, PATHS, "paths"))?;
    let ev = Evaluation {
        problem: problem.clone().unbind(),
        paths,
        report,
    };
    wrap(py, ev, counts)
}

/// `ksurv.evaluate` and `Problem.evaluate`: paths given in Python ([`paths_of`]), `k` and the
/// options checked in the order of their errors.
#[allow(clippy::too_many_arguments)]
fn evaluate_python(
    py: Python<'_>,
    problem: &Bound<'_, Problem>,
    paths: &Bound<'_, PyAny>,
    k: Option<&Bound<'_, PyAny>>,
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    return_samples: bool,
) -> PyResult<Py<PyAny>> {
    let inner = &problem.get().inner;
    let k = args::k_or(k, inner.k)?;
    let options = Options::parse(method, samples, seed, return_samples)?;
    let ids = paths_of(inner, paths)?;
    run(py, problem, ids, k, options)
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
    problem: &Bound<'_, Problem>,
    paths: &Bound<'_, PyAny>,
    k: Option<&Bound<'_, PyAny>>,
    method: &str,
    samples: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    return_samples: bool,
) -> PyResult<Py<PyAny>> {
    evaluate_python(py, problem, paths, k, method, samples, seed, return_samples)
}

#[pymethods]
impl Problem {
    /// The survivor distribution of one path per robot: ``ksurv.evaluate(self, paths, ...)``.
    ///
    /// Parameters
    /// ----------
    /// paths : sequence of array_like
    ///     One path per robot, as :attr:`Plan.paths` or :attr:`Plan.vertices` give them.
    /// k : int, optional
    ///     Overrides the problem's ``k``.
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
    ///     The survivor distribution and figures (and with ``return_samples=True`` the
    ///     per-sample survivor counts).
    ///
    /// Raises
    /// ------
    /// ValueError
    ///     Bad paths (``<paths>: paths[i]: ...``) or options (``<options>: NAME: ...``).
    /// KeyboardInterrupt
    ///     Ctrl-C during the evaluation.
    ///
    /// Examples
    /// --------
    /// >>> import numpy as np, ksurv
    /// >>> occupancy = np.zeros((5, 8), dtype=bool)
    /// >>> occupancy[1:4, 4] = True
    /// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, radius=1, p=0.05)
    /// >>> paths = [[(0, 2), (0, 1), (0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (5, 0), (6, 0),
    /// ...           (7, 0), (7, 1), (7, 2)]] * 2
    /// >>> ev = problem.evaluate(paths)
    /// >>> round(ev.survivability, 4), ev.evaluator
    /// (0.3406, 'subset-transform')
    #[pyo3(
        signature = (paths, k=None, method="exact", samples=None, seed=None, *, return_samples=false),
        text_signature = "($self, paths, k=None, method='exact', samples=None, seed=None, *, return_samples=False)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        slf: &Bound<'_, Problem>,
        py: Python<'_>,
        paths: &Bound<'_, PyAny>,
        k: Option<&Bound<'_, PyAny>>,
        method: &str,
        samples: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        return_samples: bool,
    ) -> PyResult<Py<PyAny>> {
        evaluate_python(py, slf, paths, k, method, samples, seed, return_samples)
    }
}
