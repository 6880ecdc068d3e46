//! The `ksurv` Python module: ksurv's library API for Python, with numpy arrays in and out.
//!
//! * [`problem`]: `ksurv.Problem`, its constructors (`from_file`, `grid`, `graph`,
//!   `from_networkx`, `from_rustworkx`) and accessors.
//! * [`plan`]: `Problem.plan` and `ksurv.Plan` (figures, paths, JSON, pictures).
//! * [`evaluate`]: `ksurv.evaluate`, `Problem.evaluate` and `ksurv.Evaluation`.
//! * [`sample`]: `Problem.sample`, one realisation of the traps.
//! * [`defend`]: `Problem.defend` and `ksurv.Defence`, the reverse problem.
//! * [`args`]: the Python arguments and the options several calls share.
//! * [`inputs`]: the arrays and dicts of `Problem.grid` and `Problem.graph`.
//! * [`networks`]: the graphs of networkx and rustworkx.
//! * [`interrupt`]: the worker thread of long calls, and Ctrl-C during them.
//! * [`pickle`]: `Problem`, `Plan`, `Evaluation` and `Defence` as values (pickling, copies).
//!
//! The classes' methods are spread over these modules (PyO3's `multiple-pymethods`), each next
//! to what it calls.
//!
//! Errors: a [`ksurv::Error`] becomes `ValueError` with the message the CLI prints after
//! `error: `; a file that does not exist becomes `FileNotFoundError` (other I/O failures
//! `OSError`), with the same message. Planning, evaluating, loading and rasterising release the
//! GIL.
#![forbid(unsafe_code)]

mod args;
mod defend;
mod evaluate;
mod inputs;
mod interrupt;
mod networks;
mod pickle;
mod plan;
mod problem;
mod sample;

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

/// ksurv: plan paths for expendable robots through random traps, maximising k-survivability.
///
/// ``n`` robots cross a map on which traps (or soft hazards) appear at random; a robot whose
/// path meets a trap is lost. :meth:`Problem.plan` chooses one path per robot maximising
/// Survive_k, the probability that at least ``k`` robots arrive, and computes it exactly;
/// :func:`evaluate` computes the survivor distribution of any paths.
///
/// Build a :class:`Problem` with :meth:`Problem.grid` (a numpy occupancy grid),
/// :meth:`Problem.graph` (an explicit graph), :meth:`Problem.from_networkx` or
/// :meth:`Problem.from_rustworkx` (a graph of those libraries), or :meth:`Problem.from_file` (a
/// problem file of the ``ksurv`` command line). Results are :class:`Plan` and
/// :class:`Evaluation` objects; :meth:`Problem.sample` draws one realisation of the traps, and
/// :meth:`Problem.defend` solves the reverse problem (where to place hazards against the team),
/// giving a :class:`Defence`.
///
/// Errors: bad input raises ``ValueError`` with the message ``ksurv`` (the command line) prints
/// after ``error:``, of the form ``SOURCE: FIELD: what is wrong``. Problems built in code are
/// ``<code>`` (or their ``label``); options of ``plan``, ``evaluate`` and ``defend`` are ``<options>``,
/// named by their Python argument; paths given to ``evaluate`` are ``<paths>``. A problem or map
/// file that does not exist raises ``FileNotFoundError`` (other unreadable files ``OSError``),
/// with that message as the exception's only argument. A string option that is not a string
/// raises ``TypeError``.
///
/// Planning, defending, evaluating, sampling, loading and rendering release the GIL, so threads
/// run them in parallel; Ctrl-C (``KeyboardInterrupt``) interrupts a plan, a defence, an
/// evaluation, a sample or a load at once. ``Problem``, ``Plan``, ``Evaluation`` and ``Defence``
/// are values: they pickle and copy (so they travel to ``multiprocessing`` workers), come back
/// with the same figures, and compare equal to their originals.
///
/// Examples
/// --------
/// >>> import numpy as np, ksurv
/// >>> occupancy = np.zeros((5, 8), dtype=bool)     # True = blocked, indexed [y, x]
/// >>> occupancy[1:4, 4] = True
/// >>> problem = ksurv.Problem.grid(occupancy, start=(0, 2), goal=(7, 2), robots=2, k=1, radius=1, p=0.05)
/// >>> plan = problem.plan(seed=1)
/// >>> round(plan.survivability, 4)
/// 0.5063
/// >>> plan.paths[0][:3].tolist()
/// [[0, 2], [0, 1], [0, 0]]
#[pymodule]
#[pyo3(name = "ksurv")]
fn ksurv_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    interrupt::init();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<problem::Problem>()?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<evaluate::Evaluation>()?;
    m.add_class::<defend::Defence>()?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(pickle::_restore, m)?)?;
    Ok(())
}
