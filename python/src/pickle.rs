//! Pickling: `Problem`, `Plan` and `Evaluation` are values that travel to other processes
//! (`multiprocessing`, `concurrent.futures.ProcessPoolExecutor`, joblib).
//!
//! A `Problem` keeps its *recipe*: the constructor it came from (`from_file`, `grid`, `graph`)
//! with deep copies of its arguments, and pickles as that call (a problem file by its absolute path,
//! which the other process must be able to read). A `Plan` or `Evaluation` pickles as its
//! problem, its paths and its report's JSON, and is rebuilt from them by [`_restore`] with the
//! same figures, bit for bit.

use crate::evaluate::Evaluation;
use crate::plan::Plan;
use crate::problem::Problem;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// A recipe: `(constructor name, args, kwargs)`, the arguments deep-copied.
pub fn recipe<'py>(
    py: Python<'py>,
    name: &str,
    args: Vec<Bound<'py, PyAny>>,
    kwargs: &[(&str, Option<&Bound<'py, PyAny>>)],
) -> PyResult<Py<PyAny>> {
    // Deep copies, so that changing the caller's array or dict later changes no pickle.
    let deepcopy = py.import("copy")?.getattr("deepcopy")?;
    let copy = |x: &Bound<'py, PyAny>| deepcopy.call1((x,));
    let args: Vec<Bound<'py, PyAny>> = args.iter().map(copy).collect::<PyResult<_>>()?;
    let kw = PyDict::new(py);
    // An argument left out is `None` here; one given as Python's `None` is kept (as `weight=None`
    // of `from_networkx`, which differs from its default).
    for (key, value) in kwargs {
        if let Some(v) = value {
            kw.set_item(key, copy(v)?)?;
        }
    }
    Ok((name, PyTuple::new(py, args)?, kw)
        .into_pyobject(py)?
        .into_any()
        .unbind())
}

/// `Problem.__reduce__`: `functools.partial(Problem.NAME, **kwargs)` called with `args`.
pub fn reduce_problem<'py>(py: Python<'py>, problem: &Problem) -> PyResult<Bound<'py, PyAny>> {
    let Some(recipe) = &problem.recipe else {
        return Err(PyTypeError::new_err(
            "cannot pickle this ksurv.Problem: it has no recipe",
        ));
    };
    let (name, args, kwargs): (String, Bound<'py, PyTuple>, Bound<'py, PyDict>) =
        recipe.bind(py).extract()?;
    let ctor = py.get_type::<Problem>().getattr(name.as_str())?;
    let partial = py
        .import("functools")?
        .getattr("partial")?
        .call((ctor,), Some(&kwargs))?;
    Ok((partial, args).into_pyobject(py)?.into_any())
}

/// The problem of a plan or evaluation, as a `Problem` object again.
fn problem_object<'py>(
    py: Python<'py>,
    inner: &std::sync::Arc<ksurv::Problem>,
    recipe: &Option<Py<PyAny>>,
    labels: &Option<Py<PyList>>,
) -> PyResult<Bound<'py, Problem>> {
    Bound::new(
        py,
        Problem {
            inner: inner.clone(),
            recipe: recipe.as_ref().map(|r| r.clone_ref(py)),
            labels: labels.as_ref().map(|l| l.clone_ref(py)),
        },
    )
}

/// `Plan.__reduce__` / `Evaluation.__reduce__`: `ksurv._restore(kind, problem, paths, json)`.
pub fn reduce_result<'py>(
    py: Python<'py>,
    kind: &str,
    inner: &std::sync::Arc<ksurv::Problem>,
    recipe: &Option<Py<PyAny>>,
    labels: &Option<Py<PyList>>,
    paths: &[Vec<u32>],
    report: &ksurv::report::Report,
) -> PyResult<Bound<'py, PyAny>> {
    let restore = py.import("ksurv")?.getattr("_restore")?;
    let problem = problem_object(py, inner, recipe, labels)?;
    let args = (kind, problem, paths.to_vec(), report.to_json());
    Ok((restore, args).into_pyobject(py)?.into_any())
}

/// Rebuilds a pickled `Plan` or `Evaluation` (`kind` `"plan"` or `"evaluation"`).
#[pyfunction]
pub fn _restore(
    py: Python<'_>,
    kind: &str,
    problem: &Bound<'_, Problem>,
    paths: Vec<Vec<u32>>,
    report: &str,
) -> PyResult<Py<PyAny>> {
    let report: ksurv::report::Report = serde_json::from_str(report)
        .map_err(|e| PyValueError::new_err(format!("<pickle>: report: {e}")))?;
    let p = problem.get();
    let (inner, recipe) = (p.inner.clone(), p.recipe.as_ref().map(|r| r.clone_ref(py)));
    let labels = p.labels.as_ref().map(|l| l.clone_ref(py));
    match kind {
        "plan" => Ok(Py::new(
            py,
            Plan {
                problem: inner,
                recipe,
                labels,
                paths,
                report,
            },
        )?
        .into_any()),
        "evaluation" => Ok(Py::new(
            py,
            Evaluation {
                problem: inner,
                recipe,
                labels,
                paths,
                report,
            },
        )?
        .into_any()),
        other => Err(PyValueError::new_err(format!(
            "<pickle>: kind: `{}` is neither plan nor evaluation",
            ksurv::error::excerpt(other)
        ))),
    }
}
