//! The `ksurv` Python module: ksurv's library API for Python, with numpy arrays in and out.
//!
//! * [`problem`]: `ksurv.Problem` (`from_file`, `grid`, `graph`).
//! * [`plan`]: `Problem.plan` and `ksurv.Plan` (figures, paths, JSON, pictures).
//! * [`evaluate`]: `ksurv.evaluate`, `Problem.evaluate` and `ksurv.Evaluation`.
//! * [`inputs`]: the arrays and dicts of `Problem.grid` and `Problem.graph`.
//! * [`interrupt`]: Ctrl-C during a plan.
//! * [`pickle`]: `Problem`, `Plan` and `Evaluation` as values (pickling, copies).
//!
//! Errors: a [`ksurv::Error`] becomes `ValueError` with the message the CLI prints after
//! `error: `; a file that does not exist becomes `FileNotFoundError` (other I/O failures
//! `OSError`), with the same message. Planning, evaluating, loading and rasterising release the
//! GIL.
#![forbid(unsafe_code)]

mod args;
mod evaluate;
mod inputs;
mod interrupt;
mod pickle;
mod plan;
mod problem;

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;

/// A library error as the Python exception this module raises; see the module docs.
pub(crate) fn py_err(e: ksurv::Error) -> PyErr {
    let message = e.to_string();
    match e {
        // The message alone (as `OSError(message)`): OSError's `errno` and `filename` would
        // replace it with Python's own `[Errno 2] ...` text.
        ksurv::Error::Io { source, .. } => match source.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
            _ => PyOSError::new_err(message),
        },
        _ => PyValueError::new_err(message),
    }
}

/// A library error, with a [`ksurv::Error::Limit`] named by `file` and `field` as the CLI
/// names it (`ksurv plan`: the problem file and `robots`).
pub(crate) fn py_err_at(e: ksurv::Error, file: &str, field: &str) -> PyErr {
    match e {
        ksurv::Error::Limit(m) => py_err(ksurv::Error::input(file, field, m)),
        e => py_err(e),
    }
}

/// A `ValueError` with ksurv's `FILE: FIELD: message` form.
pub(crate) fn value_error(file: &str, field: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(ksurv::Error::input(file, field, message).to_string())
}

/// Plan paths for expendable robots through random traps, maximising k-survivability.
#[pymodule]
#[pyo3(name = "ksurv")]
fn ksurv_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<problem::Problem>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<evaluate::Evaluation>()?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(pickle::_restore, m)?)?;
    Ok(())
}
