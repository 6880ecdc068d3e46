//! Pickling: `Problem`, `Plan` and `Evaluation` are values that travel to other processes
//! (`multiprocessing`, `concurrent.futures.ProcessPoolExecutor`, joblib).
//!
//! A `Problem` keeps its *recipe*: the constructor it came from (`from_file`, `grid`, `graph`,
//! `from_networkx`, `from_rustworkx`) with deep copies of its arguments, and pickles as that
//! call (a problem file by its absolute path, which the other process must be able to read); a
//! defended problem pickles as its undefended problem, the sites and the hazard
//! (`Problem._defended`). A `Plan`, `Evaluation` or `Defence` pickles as its problem, its paths
//! and its report's JSON, and is rebuilt from them by [`_restore`] with the same figures, bit for
//! bit.

use crate::defend::Defence;
use crate::evaluate::Evaluation;
use crate::plan::Plan;
use crate::problem::Problem;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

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

/// `Plan.__reduce__`, `Evaluation.__reduce__`, `Defence.__reduce__`: `ksurv._restore(kind,
/// problem, paths, json)`.
pub fn reduce_result<'py>(
    py: Python<'py>,
    kind: &str,
    problem: &Py<Problem>,
    paths: &[Vec<u32>],
    json: String,
) -> PyResult<Bound<'py, PyAny>> {
    let restore = py.import("ksurv")?.getattr("_restore")?;
    let args = (kind, problem.clone_ref(py), paths.to_vec(), json);
    Ok((restore, args).into_pyobject(py)?.into_any())
}

/// Rebuilds a pickled `Plan`, `Evaluation` or `Defence` (`kind` `"plan"`, `"evaluation"` or
/// `"defence"`; for a defence, `problem` is the defended problem and `report` the defence's
/// JSON).
#[pyfunction]
pub fn _restore(
    py: Python<'_>,
    kind: &str,
    problem: &Bound<'_, Problem>,
    paths: Vec<Vec<u32>>,
    report: &str,
) -> PyResult<Py<PyAny>> {
    let bad = |e: serde_json::Error| PyValueError::new_err(format!("<pickle>: report: {e}"));
    let problem = problem.clone().unbind();
    match kind {
        "plan" => Ok(Py::new(
            py,
            Plan {
                problem,
                paths,
                report: serde_json::from_str(report).map_err(bad)?,
            },
        )?
        .into_any()),
        "evaluation" => Ok(Py::new(
            py,
            Evaluation {
                problem,
                paths,
                report: serde_json::from_str(report).map_err(bad)?,
            },
        )?
        .into_any()),
        "defence" => {
            let report = serde_json::from_str(report).map_err(bad)?;
            Ok(Py::new(py, Defence::new(py, problem, paths, report)?)?.into_any())
        }
        other => Err(PyValueError::new_err(format!(
            "<pickle>: kind: `{}` is neither plan, evaluation nor defence",
            ksurv::error::excerpt(other)
        ))),
    }
}
