//! The arrays and dicts of `Problem.grid` and `Problem.graph`, read and checked: occupancy
//! grids, explicit graphs, lethality profiles and risk maps.

use crate::args::{self, asarray, describe, shape_kind};
use crate::{py_err, value_error};
use ksurv::maps::explicit::GraphSpec;
use pyo3::prelude::*;

/// The soft-hazard arguments of `grid` and `graph` (lethality profiles and risk maps).
pub(crate) struct Hazards<'a, 'py> {
    /// A profile dict, e.g. `{"profile": "linear", "radius": 4}`.
    pub lethality: Option<&'a Bound<'py, PyAny>>,
    /// A float array of presence probabilities per cell (`[y, x]`, the grid's shape).
    pub risk: Option<&'a Bound<'py, PyAny>>,
}

/// A lethality profile from a dict, checked as a problem file's (`traps.lethality.radius`).
pub(crate) fn profile(
    obj: &Bound<'_, PyAny>,
    label: &str,
) -> PyResult<ksurv::traps::hazard::Profile> {
    profile_at(obj, label, "traps.lethality")
}

/// A lethality profile from a dict, its errors named `label: field...`.
pub(crate) fn profile_at(
    obj: &Bound<'_, PyAny>,
    label: &str,
    field: &str,
) -> PyResult<ksurv::traps::hazard::Profile> {
    let text: String = obj
        .py()
        .import("json")?
        .call_method1("dumps", (obj,))
        .map_err(|_| {
            value_error(
                label,
                field,
                format!(
                    "must be a dict such as {{\"profile\": \"linear\", \"radius\": 4}}, got {}",
                    args::repr(obj)
                ),
            )
        })?
        .extract()?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| value_error(label, field, e.to_string()))?;
    ksurv::problem::parse_profile(&value, label, field).map_err(py_err)
}

/// A risk map's values (row-major) and width, from a 2-D float array.
pub(crate) fn risk_values(risk: &Bound<'_, PyAny>, label: &str) -> PyResult<(Vec<f64>, usize)> {
    let arr = asarray(risk)?;
    let (shape, kind) = shape_kind(&arr)?;
    if shape.len() != 2 || kind != 'f' {
        return Err(value_error(
            label,
            "traps.risk",
            format!(
                "must be a 2-D numpy float array of presence probabilities (indexed [y, x]), got {}",
                describe(&arr)
            ),
        ));
    }
    let bytes: Vec<u8> = arr
        .py()
        .import("numpy")?
        .call_method1("ascontiguousarray", (&arr, "<f8"))?
        .call_method0("tobytes")?
        .extract()?;
    let values = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    Ok((values, shape[1]))
}

/// A grid's rows in MovingAI characters from a 2-D array indexed `[y, x]`: without a
/// threshold, bools (`True` = blocked) or integers (non-zero = blocked); with one, bools,
/// integers or floats, blocked where the value is greater than the threshold.
pub(crate) fn occupancy_rows(
    occupancy: &Bound<'_, PyAny>,
    label: &str,
    threshold: Option<f64>,
) -> PyResult<Vec<String>> {
    let mut arr = asarray(occupancy)?;
    let (shape, kind) = shape_kind(&arr)?;
    if let Some(t) = threshold.filter(|t| t.is_nan()) {
        return Err(value_error(
            label,
            "threshold",
            format!("{t} is not a number to compare the cells with"),
        ));
    }
    let float_ok = threshold.is_some();
    if shape.len() != 2 || !(matches!(kind, 'b' | 'u' | 'i') || (float_ok && kind == 'f')) {
        let hint = if shape.len() == 2 && kind == 'f' {
            "; for floats give threshold= (cells above it are blocked)"
        } else {
            ""
        };
        let what = if float_ok {
            "must be a 2-D numpy array of bools, integers or floats (blocked where greater \
             than threshold, indexed [y, x])"
        } else {
            "must be a 2-D numpy array of bools or integers (True or non-zero = blocked, \
             indexed [y, x])"
        };
        return Err(value_error(
            label,
            "occupancy",
            format!("{what}, got {}{hint}", describe(&arr)),
        ));
    }
    match threshold {
        Some(t) => {
            if kind == 'f' {
                // NaN is neither above nor below: refused rather than read as free.
                let np = arr.py().import("numpy")?;
                let nan = np.call_method1("argwhere", (np.call_method1("isnan", (&arr,))?,))?;
                if nan.len()? > 0 {
                    let yx: Vec<usize> = nan.get_item(0)?.call_method0("tolist")?.extract()?;
                    let (y, x) = (yx[0], yx[1]);
                    return Err(value_error(
                        label,
                        "occupancy",
                        format!("cell [{x}, {y}] is NaN; with a threshold every cell is a number"),
                    ));
                }
            }
            arr = arr.call_method1("__gt__", (t,))?;
        }
        // Integers (uint8 images, 0/1 masks): non-zero is blocked.
        None if kind != 'b' => arr = arr.call_method1("__ne__", (0,))?,
        None => {}
    }
    if shape[0] == 0 || shape[1] == 0 {
        return Err(value_error(label, "occupancy", "the grid is empty"));
    }
    let cells = shape[0].saturating_mul(shape[1]);
    if cells > ksurv::maps::MAX_CELLS {
        return Err(value_error(
            label,
            "occupancy",
            format!(
                "{}x{} cells exceed the limit of {}",
                shape[1],
                shape[0],
                ksurv::maps::MAX_CELLS
            ),
        ));
    }
    // C order, one byte a cell: the rows are a copy of the array's bytes.
    let bytes: Vec<u8> = arr
        .py()
        .import("numpy")?
        .call_method1("ascontiguousarray", (&arr, "uint8"))?
        .call_method0("tobytes")?
        .extract()?;
    Ok(bytes
        .chunks(shape[1])
        .map(|row| {
            row.iter()
                .map(|&b| if b != 0 { '@' } else { '.' })
                .collect()
        })
        .collect())
}

fn bad_edges(label: &str, got: &str) -> PyErr {
    value_error(
        label,
        "map.graph.edges",
        format!("must be an (M, 2) array of vertex ids, or (M, 3) with lengths, got {got}"),
    )
}

/// An explicit graph's vertices `(N, 2)` and edges `(M, 2)` or `(M, 3)` (with lengths).
pub(crate) fn graph_spec(
    vertices: &Bound<'_, PyAny>,
    edges: &Bound<'_, PyAny>,
    label: &str,
) -> PyResult<GraphSpec> {
    let np = vertices.py().import("numpy")?;
    let v = asarray(vertices)?;
    let (shape, kind) = shape_kind(&v)?;
    if !(shape.len() == 2 && shape[1] == 2 && matches!(kind, 'i' | 'u' | 'f')) {
        return Err(value_error(
            label,
            "map.graph.vertices",
            format!(
                "must be an (N, 2) array of coordinates, got {}",
                describe(&v)
            ),
        ));
    }
    let coords: Vec<[f64; 2]> = np
        .call_method1("asarray", (&v, "float64"))?
        .call_method0("tolist")?
        .extract()?;
    // One array when the rows have one length; else row by row (`(u, v)` mixed with
    // `(u, v, length)`).
    let rows: Vec<Vec<f64>> = match np.call_method1("asarray", (edges, "float64")) {
        Ok(e) => {
            let (shape, _) = shape_kind(&e)?;
            let empty = shape.first() == Some(&0);
            if !(empty || (shape.len() == 2 && matches!(shape[1], 2 | 3))) {
                return Err(bad_edges(label, &describe(&asarray(edges)?)));
            }
            if empty {
                Vec::new()
            } else {
                e.call_method0("tolist")?.extract()?
            }
        }
        Err(_) => {
            let items: Vec<Bound<'_, PyAny>> = edges
                .try_iter()
                .and_then(|it| it.collect::<PyResult<_>>())
                .map_err(|_| bad_edges(label, &args::repr(edges)))?;
            items
                .iter()
                .enumerate()
                .map(|(i, item)| {
                    let row: Vec<f64> = item.extract().map_err(|_| {
                        value_error(
                            label,
                            &format!("map.graph.edges[{i}]"),
                            format!("{} is not (u, v) or (u, v, length)", args::repr(item)),
                        )
                    })?;
                    if !matches!(row.len(), 2 | 3) {
                        return Err(value_error(
                            label,
                            &format!("map.graph.edges[{i}]"),
                            format!("{} is not (u, v) or (u, v, length)", args::repr(item)),
                        ));
                    }
                    Ok(row)
                })
                .collect::<PyResult<_>>()?
        }
    };
    let mut out = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let id = |x: f64| {
            if x >= 0.0 && x.fract() == 0.0 && x <= u32::MAX as f64 {
                Ok(x as u64)
            } else {
                Err(value_error(
                    label,
                    &format!("map.graph.edges[{i}]"),
                    format!("vertex {x} is not a non-negative integer id"),
                ))
            }
        };
        out.push((id(r[0])?, id(r[1])?, r.get(2).copied()));
    }
    Ok(GraphSpec {
        vertices: coords,
        edges: out,
    })
}
