//! Shortest paths on `G` with per-arc weights: Dijkstra (deterministic tie-breaking by vertex id)
//! and a one-source search whose tree serves every subpath that starts at the source.

use crate::graph::{Graph, VertexId};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

#[derive(Copy, Clone, PartialEq)]
struct Item(f64, VertexId);
impl Eq for Item {}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// A shortest-path tree from one source.
#[derive(Debug, Clone)]
pub struct Tree {
    /// Source vertex.
    pub source: VertexId,
    /// Distance of each vertex (`INFINITY` when unreached).
    pub dist: Vec<f64>,
    /// Parent of each vertex in the tree (`u32::MAX` for the source and unreached vertices).
    pub parent: Vec<VertexId>,
}

impl Tree {
    /// The tree path from the source to `t` (source first), or `None` if unreached.
    pub fn path_to(&self, t: VertexId) -> Option<Vec<VertexId>> {
        if !self.dist[t as usize].is_finite() {
            return None;
        }
        let mut p = vec![t];
        let mut v = t;
        while v != self.source {
            v = self.parent[v as usize];
            p.push(v);
        }
        p.reverse();
        Some(p)
    }
}

/// Dijkstra from `source` with arc weights `w` (indexed like [`Graph::arc_lengths`]); stops
/// early once `target` (if any) is settled.
///
/// Complexity: `O((|V| + |E|) log |V|)`.
///
/// ```
/// use ksurv::graph::Graph;
/// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0), (0, 2, 5.0)]);
/// let t = ksurv::plan::paths::dijkstra(&g, g.arc_lengths(), 0, Some(2));
/// assert_eq!(t.path_to(2), Some(vec![0, 1, 2]));
/// ```
pub fn dijkstra(g: &Graph, w: &[f64], source: VertexId, target: Option<VertexId>) -> Tree {
    let n = g.num_vertices();
    let mut dist = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    dist[source as usize] = 0.0;
    heap.push(Item(0.0, source));
    while let Some(Item(d, u)) = heap.pop() {
        if done[u as usize] {
            continue;
        }
        done[u as usize] = true;
        if Some(u) == target {
            break;
        }
        for a in g.arc_range(u) {
            let v = g.arc_target(a);
            let nd = d + w[a];
            let dv = &mut dist[v as usize];
            if nd < *dv || (nd == *dv && !done[v as usize] && u < parent[v as usize]) {
                *dv = nd;
                parent[v as usize] = u;
                heap.push(Item(nd, v));
            }
        }
    }
    Tree {
        source,
        dist,
        parent,
    }
}

/// The shortest path from `s` to `t` under arc weights `w`, or `None` if unreachable.
pub fn shortest_path(g: &Graph, w: &[f64], s: VertexId, t: VertexId) -> Option<Vec<VertexId>> {
    dijkstra(g, w, s, Some(t)).path_to(t)
}
