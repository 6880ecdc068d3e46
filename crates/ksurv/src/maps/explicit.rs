//! Explicit graphs given inline in a problem file: `{"vertices": [[x, y], ...], "edges": [[u, v], [u, v, w], ...]}`.
//!
//! Vertices get ids in list order; edges are undirected, with length `w` or, when absent, the
//! Euclidean distance of their endpoints.

use super::{Map, MapKind, MAX_VERTICES};
use crate::graph::{Graph, VertexId};
use crate::{Error, Result};

/// The parsed (not yet validated) content of a `"graph"` map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GraphSpec {
    /// Vertex coordinates.
    pub vertices: Vec<[f64; 2]>,
    /// Edges `(u, v, optional length)`.
    pub edges: Vec<(u64, u64, Option<f64>)>,
}

/// Validates `spec` and builds its map. `file` names the problem file for errors.
///
/// ```
/// use ksurv::maps::explicit::{build, GraphSpec};
/// let spec = GraphSpec { vertices: vec![[0.0, 0.0], [3.0, 4.0]], edges: vec![(0, 1, None)] };
/// let map = build(&spec, "p.json").unwrap();
/// assert_eq!(map.graph.edge_length(0, 1), Some(5.0));
/// ```
pub fn build(spec: &GraphSpec, file: &str) -> Result<Map> {
    let n = spec.vertices.len();
    if n == 0 {
        return Err(Error::input(
            file,
            "map.graph.vertices",
            "the graph has no vertices",
        ));
    }
    if n > MAX_VERTICES {
        return Err(Error::input(
            file,
            "map.graph.vertices",
            format!("{n} vertices exceed the limit of {MAX_VERTICES} (maps::MAX_VERTICES)"),
        ));
    }
    for (i, c) in spec.vertices.iter().enumerate() {
        if !c[0].is_finite() || !c[1].is_finite() {
            return Err(Error::input(
                file,
                format!("map.graph.vertices[{i}]"),
                "coordinates must be finite numbers",
            ));
        }
    }
    let mut edges = Vec::with_capacity(spec.edges.len());
    let mut total = 0.0f64;
    for (i, &(u, v, w)) in spec.edges.iter().enumerate() {
        let field = format!("map.graph.edges[{i}]");
        for x in [u, v] {
            if x as usize >= n {
                return Err(Error::input(
                    file,
                    &field,
                    format!("vertex id {x} is out of range (the graph has {n} vertices)"),
                ));
            }
        }
        let (a, b) = (spec.vertices[u as usize], spec.vertices[v as usize]);
        let len = match w {
            Some(w) if !(w.is_finite() && w >= 0.0) => {
                return Err(Error::input(
                    file,
                    &field,
                    format!("length {w} must be a finite non-negative number"),
                ))
            }
            Some(w) => w,
            None => (a[0] - b[0]).hypot(a[1] - b[1]),
        };
        // Every path length is at most the sum of all lengths: while that is finite, no
        // shortest-path distance overflows to infinity (and reads as "unreachable").
        total += len;
        if !total.is_finite() {
            return Err(Error::input(
                file,
                &field,
                format!("length {len} makes the sum of the edge lengths overflow to infinity; the lengths must add up to a finite number (below 1.8e308)"),
            ));
        }
        edges.push((u as VertexId, v as VertexId, len));
    }
    Ok(Map {
        graph: Graph::from_edges(spec.vertices.clone(), &edges),
        kind: MapKind::Explicit,
    })
}
