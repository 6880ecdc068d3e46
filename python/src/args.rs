//! Reading Python arguments: integers, vertices and numpy arrays, with ksurv's error messages
//! (`ValueError("FILE: FIELD: what is wrong")`) instead of PyO3's `TypeError`/`OverflowError`,
//! and the options that several calls share (`k`, seeds, `time_limit`), read in one place.

use crate::value_error;
use ksurv::VertexRef;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt};

/// The source named in errors about `plan` and `evaluate` options, as the library's
/// [`ksurv::PlanOptions::validate`] names it.
pub const OPTIONS: &str = "<options>";

/// A short `repr` of a value for error messages.
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    let r = obj
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into());
    ksurv::error::excerpt(&r)
}

/// Is `obj` a Python or numpy integer (not a bool)?
fn is_int(obj: &Bound<'_, PyAny>) -> bool {
    if obj.is_instance_of::<PyBool>() {
        return false;
    }
    if obj.is_instance_of::<PyInt>() {
        return true;
    }
    // numpy integer scalars and the like: integral (`__index__`), neither float nor bool, and
    // not an array (numpy arrays have `__index__` too; `np.array([0, 10])` is a pair).
    let array = obj
        .getattr("ndim")
        .and_then(|d| d.extract::<usize>())
        .is_ok_and(|d| d > 0);
    !array
        && !obj.is_instance_of::<PyFloat>()
        && obj.hasattr("__index__").unwrap_or(false)
        && !obj
            .get_type()
            .name()
            .map(|n| n.to_string().starts_with("bool"))
            .unwrap_or(true)
}

/// A non-negative integer, or a `ValueError` naming `file` and `field`.
pub fn uint(obj: &Bound<'_, PyAny>, file: &str, field: &str) -> PyResult<u64> {
    if is_int(obj) {
        if let Ok(v) = obj.extract::<u64>() {
            return Ok(v);
        }
    }
    Err(value_error(
        file,
        field,
        format!("{} is not a non-negative integer", repr(obj)),
    ))
}

/// [`uint`] as a `usize`.
pub fn usize_arg(obj: &Bound<'_, PyAny>, file: &str, field: &str) -> PyResult<usize> {
    let v = uint(obj, file, field)?;
    usize::try_from(v).map_err(|_| value_error(file, field, format!("{v} is too large")))
}

/// An optional [`usize_arg`].
pub fn opt_usize(
    obj: Option<&Bound<'_, PyAny>>,
    file: &str,
    field: &str,
) -> PyResult<Option<usize>> {
    match obj {
        Some(o) if !o.is_none() => usize_arg(o, file, field).map(Some),
        _ => Ok(None),
    }
}

/// Was an optional argument given (not left out, not `None`)?
pub fn given(obj: Option<&Bound<'_, PyAny>>) -> bool {
    obj.is_some_and(|x| !x.is_none())
}

/// An optional non-negative integer option of `plan`, `evaluate`, `sample`, `defend` or the
/// pictures (named `<options>: FIELD`), or `default` when left out.
pub fn uint_or(obj: Option<&Bound<'_, PyAny>>, field: &str, default: u64) -> PyResult<u64> {
    match obj {
        Some(o) if !o.is_none() => uint(o, OPTIONS, field),
        _ => Ok(default),
    }
}

/// An optional non-negative integer option (`<options>: FIELD`), `None` when left out.
pub fn opt_uint(obj: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<Option<u64>> {
    match obj {
        Some(o) if !o.is_none() => uint(o, OPTIONS, field).map(Some),
        _ => Ok(None),
    }
}

/// An optional [`usize`] option (`<options>: FIELD`), or `default` when left out.
pub fn usize_or(obj: Option<&Bound<'_, PyAny>>, field: &str, default: usize) -> PyResult<usize> {
    Ok(opt_usize(obj, OPTIONS, field)?.unwrap_or(default))
}

/// A seed option (`seed`, `traps_seed`): a non-negative integer, 1 when left out.
pub fn seed(obj: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<u64> {
    uint_or(obj, field, 1)
}

/// A `k` option: the given `k` (its type checked here; its range by [`check_k`], where the
/// call checks it), or `default` when left out.
pub fn k_or(obj: Option<&Bound<'_, PyAny>>, default: usize) -> PyResult<usize> {
    usize_or(obj, "k", default)
}

/// `k` within `1..=n`, as an option of `from_file`, `plan`, `evaluate` or `defend`.
pub fn check_k(k: usize, n: usize) -> PyResult<()> {
    if k < 1 || k > n {
        return Err(value_error(
            OPTIONS,
            "k",
            format!("k = {k} is outside 1..{n}"),
        ));
    }
    Ok(())
}

/// A time limit option in seconds (`time_limit`, `attacker_time_limit`), checked as the
/// library checks one ([`ksurv::plan::time_limit`]).
pub fn time_limit(obj: Option<&Bound<'_, PyAny>>, field: &str) -> PyResult<Option<f64>> {
    let Some(t) = opt_float(obj, OPTIONS, field)? else {
        return Ok(None);
    };
    ksurv::plan::time_limit(t, OPTIONS, field).map_err(crate::py_err)?;
    Ok(Some(t))
}

/// A string option naming one of a library enum's values (`generate="penalty"`), parsed by
/// its `FromStr`, or a `ValueError` with the library's words (`<options>: FIELD: ...`).
pub fn name<T: std::str::FromStr>(s: &str, field: &str) -> PyResult<T>
where
    T::Err: std::fmt::Display,
{
    s.parse::<T>().map_err(|e| value_error(OPTIONS, field, e))
}

/// A string argument that must be one of `choices`: its index, or `FILE: FIELD: unknown WHAT
/// `x` (expected one of: ...)`.
pub fn choice(s: &str, file: &str, field: &str, what: &str, choices: &[&str]) -> PyResult<usize> {
    choices.iter().position(|c| *c == s).ok_or_else(|| {
        value_error(
            file,
            field,
            format!(
                "unknown {what} `{}` (expected one of: {})",
                ksurv::error::excerpt(s),
                choices.join(", ")
            ),
        )
    })
}

/// A finite or infinite float (ints accepted), or a `ValueError`.
pub fn float(obj: &Bound<'_, PyAny>, file: &str, field: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() {
        return Err(value_error(
            file,
            field,
            format!("{} is not a number", repr(obj)),
        ));
    }
    obj.extract::<f64>()
        .map_err(|_| value_error(file, field, format!("{} is not a number", repr(obj))))
}

/// An optional [`float`].
pub fn opt_float(obj: Option<&Bound<'_, PyAny>>, file: &str, field: &str) -> PyResult<Option<f64>> {
    match obj {
        Some(o) if !o.is_none() => float(o, file, field).map(Some),
        _ => Ok(None),
    }
}

/// A vertex named in Python: an integer id, or a pair `(x, y)`: a cell when both are integers
/// and `cells` (grid maps), else a point in the map's coordinates (its nearest vertex).
pub fn vertex_ref(
    obj: &Bound<'_, PyAny>,
    cells: bool,
    file: &str,
    field: &str,
) -> PyResult<VertexRef> {
    if is_int(obj) {
        let id = uint(obj, file, field)?;
        return u32::try_from(id)
            .map(VertexRef::Id)
            .map_err(|_| value_error(file, field, format!("vertex id {id} is out of range")));
    }
    let bad = || {
        value_error(
            file,
            field,
            format!("{} is neither a vertex id nor a pair (x, y)", repr(obj)),
        )
    };
    if obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(bad());
    }
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) => it.collect::<PyResult<_>>().map_err(|_| bad())?,
        Err(_) => return Err(bad()),
    };
    let [x, y] = items.as_slice() else {
        return Err(bad());
    };
    if cells && is_int(x) && is_int(y) {
        let (cx, cy) = (uint(x, file, field)?, uint(y, file, field)?);
        return Ok(VertexRef::Cell(cx as usize, cy as usize));
    }
    let (fx, fy) = (float(x, file, field)?, float(y, file, field)?);
    Ok(VertexRef::World(fx, fy))
}

/// `numpy.asarray(obj)`.
pub fn asarray<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    obj.py().import("numpy")?.call_method1("asarray", (obj,))
}

/// The shape and dtype kind (`b`, `i`, `u`, `f`, ...) of a numpy array.
pub fn shape_kind(arr: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, char)> {
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    Ok((shape, kind.chars().next().unwrap_or('?')))
}

/// The description of an array for error messages: `an int64 array of shape (3, 4)`.
pub fn describe(arr: &Bound<'_, PyAny>) -> String {
    let dtype = arr
        .getattr("dtype")
        .and_then(|d| d.str())
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into());
    let shape = arr
        .getattr("shape")
        .and_then(|s| s.extract::<Vec<usize>>())
        .map(|s| {
            let parts: Vec<String> = s.iter().map(|d| d.to_string()).collect();
            if parts.len() == 1 {
                format!("({},)", parts[0])
            } else {
                format!("({})", parts.join(", "))
            }
        })
        .unwrap_or_else(|_| "?".into());
    format!("a {dtype} array of shape {shape}")
}
