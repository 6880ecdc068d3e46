//! Paths between Python and vertex ids: numpy arrays of cells or coordinates out
//! ([`paths_arrays`]), and in, as ids, cells, points or a plan's paths ([`paths_of`]), checked
//! against the problem's robots ([`check_paths`]).

use crate::args::{self, asarray, describe, shape_kind};
use crate::value_error;
use ksurv::maps::MapKind;
use ksurv::VertexRef;
use numpy::ndarray::Array2;
use numpy::PyArray2;
use pyo3::prelude::*;

/// The source named in errors about the paths given to `evaluate` (the CLI names the paths
/// file there).
pub const PATHS: &str = "<paths>";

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

/// Paths given in Python as a list of paths (each as [`one_path`] reads it), or the paths of a
/// `Plan` or `Evaluation`.
pub fn paths_of(problem: &ksurv::Problem, paths: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<u32>>> {
    if let Ok(plan) = paths.cast::<crate::plan::Plan>() {
        return Ok(plan.get().paths.clone());
    }
    if let Ok(ev) = paths.cast::<super::Evaluation>() {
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
