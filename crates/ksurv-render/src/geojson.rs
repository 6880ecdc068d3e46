//! A plan on an OpenStreetMap map as GeoJSON (RFC 7946), so that it opens in any GIS tool.
//!
//! One `Feature` per path: a `LineString` of `[lon, lat]` positions with the properties
//! `robot`, `survival` (`Pr(P)` of that path alone) and `length_m` (the sum of its edges'
//! great-circle lengths). The collection also carries `k`, `n` and `survivability` as foreign
//! members.

use crate::RenderError;
use ksurv::maps::MapKind;
use ksurv::problem::Problem;
use ksurv::report::Report;
use serde_json::{json, Value};

/// The plan `report` of `problem` as a GeoJSON `FeatureCollection` (pretty JSON, trailing
/// newline).
///
/// Positions are taken from the report's `coords` (which hold `[lon, lat]` on geographic maps)
/// or, when those are missing, from the vertex ids. A one-vertex path repeats its position, since
/// a LineString needs two.
///
/// Fails when the map is not geographic, or when the report names vertices the map lacks or has
/// non-finite numbers.
///
/// ```
/// use ksurv::maps::{GeoInfo, Map, MapKind};
/// use ksurv::problem::{Problem, Robot, TrapSpec};
/// let geo = GeoInfo { lon0: 7.42, lat0: 43.73 };
/// let graph = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0], [100.0, 0.0]], &[(0, 1, 100.0)]);
/// let map = Map { graph, kind: MapKind::Geo(geo) };
/// let p = Problem::new(map, TrapSpec::Disc { radius: 10.0, p: 0.01 }, vec![Robot { start: 0, goal: 1 }], 1, "x").unwrap();
/// let paths = vec![vec![0, 1]];
/// let eval = ksurv::eval::evaluate(&p.traps, &p.map.graph, &paths, 1, ksurv::eval::Method::Exact).unwrap();
/// let report = ksurv::report::Report::new(&p, 1, &paths, &eval);
/// let text = ksurv_render::plan_geojson(&p, &report).unwrap();
/// let v: serde_json::Value = serde_json::from_str(&text).unwrap();
/// assert_eq!(v["features"][0]["properties"]["length_m"], 100.0);
/// ```
pub fn plan_geojson(problem: &Problem, report: &Report) -> Result<String, RenderError> {
    if !matches!(problem.map.kind, MapKind::Geo(_)) {
        let kind = if problem.map.grid().is_some() {
            "a grid"
        } else {
            "an explicit graph"
        };
        return Err(RenderError::NotGeographic(kind));
    }
    let nv = problem.map.graph.num_vertices();
    let finite = |x: f64, what: &str| {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(RenderError::Mismatch(format!(
                "{what} is not a finite number"
            )))
        }
    };
    let mut features = Vec::with_capacity(report.paths.len());
    for (i, p) in report.paths.iter().enumerate() {
        let mut coords: Vec<[f64; 2]> =
            if !p.coords.is_empty() && p.coords.len() == p.vertices.len() {
                p.coords.clone()
            } else {
                p.vertices
                    .iter()
                    .map(|&v| {
                        if (v as usize) < nv {
                            Ok(problem.map.vertex_notation(v))
                        } else {
                            Err(RenderError::Mismatch(format!(
                                "path {i} names vertex {v}; the map has {nv} vertices"
                            )))
                        }
                    })
                    .collect::<Result<_, _>>()?
            };
        if coords.is_empty() {
            return Err(RenderError::Mismatch(format!("path {i} is empty")));
        }
        for c in &coords {
            finite(c[0], &format!("a longitude of path {i}"))?;
            finite(c[1], &format!("a latitude of path {i}"))?;
        }
        if coords.len() == 1 {
            coords.push(coords[0]);
        }
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": coords},
            "properties": {
                "robot": p.robot,
                "survival": finite(p.survival, &format!("the survival of path {i}"))?,
                "length_m": finite(p.length, &format!("the length of path {i}"))?,
            }
        }));
    }
    let doc = json!({
        "type": "FeatureCollection",
        "k": report.k,
        "n": report.n,
        "survivability": if report.survivability.is_finite() { json!(report.survivability) } else { Value::Null },
        "features": features,
    });
    let mut s =
        serde_json::to_string_pretty(&doc).map_err(|e| RenderError::Mismatch(e.to_string()))?;
    s.push('\n');
    Ok(s)
}
