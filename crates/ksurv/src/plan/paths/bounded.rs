//! The bounded Dijkstra by edge length ([`BoundedSearch`]): a reusable search whose tree
//! ([`LocalTree`]) serves every subpath that starts at its source, for the shortening moves of
//! the local search; breadth-first on graphs of one edge length.

use super::{Heap, Item};
use crate::graph::{Graph, VertexId};

/// A bounded shortest-path tree by edge length: the settled `(vertex, dist, parent)`, sorted by
/// vertex (the source's parent is `u32::MAX`).
#[derive(Debug)]
pub(crate) struct LocalTree {
    /// The distance bound it was grown to.
    pub(crate) limit: f64,
    pub(super) nodes: Vec<(VertexId, f64, VertexId)>,
}

impl LocalTree {
    /// Number of settled vertices (the tree's memory is proportional to it).
    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// `(dist, parent)` of `v`, or `None` when `v` was not settled.
    pub(crate) fn get(&self, v: VertexId) -> Option<(f64, VertexId)> {
        self.nodes
            .binary_search_by_key(&v, |n| n.0)
            .ok()
            .map(|i| (self.nodes[i].1, self.nodes[i].2))
    }

    /// The tree path from `source` (the tree's source) to the settled vertex `t`.
    pub(crate) fn path(&self, source: VertexId, t: VertexId) -> Vec<VertexId> {
        let mut p = vec![t];
        let mut v = t;
        while v != source {
            v = self.get(v).expect("in tree").1;
            p.push(v);
        }
        p.reverse();
        p
    }
}

/// How far a [`BoundedSearch`] reaches.
#[derive(Debug, Clone, Copy)]
pub(super) enum Bound {
    /// Distances up to the limit, plus `1e-9`.
    AtMost(f64),
    /// Distances strictly below the bound.
    Below(f64),
}

impl Bound {
    fn admits(self, d: f64) -> bool {
        match self {
            Bound::AtMost(l) => d <= l + 1e-9,
            Bound::Below(b) => d < b,
        }
    }
}

/// A reusable bounded Dijkstra by edge length: its per-vertex arrays are allocated once and
/// reset over the vertices each search reached.
///
/// Unlike [`dijkstra`], a vertex's parent is the first vertex to reach it at its final distance
/// (relaxation is strict); vertices leave the queue nearest first, then smallest id.
#[derive(Debug)]
pub(crate) struct BoundedSearch {
    dist: Vec<f64>,
    parent: Vec<VertexId>,
    heap: Heap<Item>,
    /// The breadth-first search's current and next levels (graphs of one edge length).
    level: Vec<VertexId>,
    next: Vec<VertexId>,
}

impl Default for BoundedSearch {
    fn default() -> Self {
        BoundedSearch {
            dist: Vec::new(),
            parent: Vec::new(),
            heap: Heap::new(),
            level: Vec::new(),
            next: Vec::new(),
        }
    }
}

impl BoundedSearch {
    /// The tree from `source` of the vertices within `limit` (plus `1e-9`) by edge length;
    /// stops once `target` (if any) is settled.
    ///
    /// Complexity: `O((|V'| + |E'|) log |V'|)` over the vertices `V'` reached; `O(|V'| + |E'|)`
    /// on a graph whose edges all have one length ([`Graph::uniform_length`]), searched breadth
    /// first ([`BoundedSearch::breadth_first`]) to the same tree.
    pub(crate) fn tree(
        &mut self,
        g: &Graph,
        source: VertexId,
        limit: f64,
        target: Option<VertexId>,
    ) -> LocalTree {
        self.grow(g, source, Bound::AtMost(limit), target, g.uniform_length())
    }

    /// The tree from `source` of the vertices *strictly* nearer than `bound` by edge length
    /// (and the source itself), with the parents [`BoundedSearch::tree`] gives them: a vertex's
    /// parent is settled before it, at a distance no greater, so the bound never changes the
    /// part of the tree below it. Local search asks for the vertices a strictly shorter subpath
    /// can reach; on a cluster of zero-length edges with `bound` 0 that is the source alone,
    /// where an inclusive bound would settle the whole cluster.
    pub(crate) fn tree_below(&mut self, g: &Graph, source: VertexId, bound: f64) -> LocalTree {
        let mut t = self.grow(g, source, Bound::Below(bound), None, g.uniform_length());
        t.limit = bound;
        t
    }

    /// [`BoundedSearch::tree`], breadth first when every edge has length `uniform`, with the
    /// heap otherwise.
    pub(super) fn grow(
        &mut self,
        g: &Graph,
        source: VertexId,
        bound: Bound,
        target: Option<VertexId>,
        uniform: Option<f64>,
    ) -> LocalTree {
        let limit = match bound {
            Bound::AtMost(l) | Bound::Below(l) => l,
        };
        let n = g.num_vertices();
        if self.dist.len() < n {
            self.dist.resize(n, f64::INFINITY);
            self.parent.resize(n, u32::MAX);
        }
        let mut settled = Vec::new();
        let mut visited = vec![source];
        self.dist[source as usize] = 0.0;
        self.parent[source as usize] = u32::MAX;
        match uniform {
            Some(len) => {
                self.breadth_first(g, source, len, bound, target, &mut settled, &mut visited)
            }
            None => self.by_heap(g, source, bound, target, &mut settled, &mut visited),
        }
        for &u in &visited {
            self.dist[u as usize] = f64::INFINITY;
        }
        settled.sort_unstable_by_key(|n| n.0);
        LocalTree {
            limit,
            nodes: settled,
        }
    }

    /// [`BoundedSearch::tree`]'s search with the heap, on any graph (`source` is queued at 0).
    fn by_heap(
        &mut self,
        g: &Graph,
        source: VertexId,
        bound: Bound,
        target: Option<VertexId>,
        settled: &mut Vec<(VertexId, f64, VertexId)>,
        visited: &mut Vec<VertexId>,
    ) {
        let heap = &mut self.heap;
        heap.clear();
        heap.push(Item::new(0.0, source));
        while let Some(item) = heap.pop() {
            let (d, u) = (item.dist(), item.vertex());
            if d > self.dist[u as usize] {
                continue;
            }
            settled.push((u, d, self.parent[u as usize]));
            if Some(u) == target {
                break;
            }
            for (w, len) in g.edges_of(u) {
                let nd = d + len;
                if bound.admits(nd) && nd < self.dist[w as usize] {
                    if self.dist[w as usize].is_infinite() {
                        visited.push(w);
                    }
                    self.dist[w as usize] = nd;
                    self.parent[w as usize] = u;
                    heap.push(Item::new(nd, w));
                }
            }
        }
    }

    /// [`BoundedSearch::tree`] on a graph whose edges all have length `len`, level by level.
    /// The heap settles a level in id order (nearest first, then smallest id; every vertex of a
    /// level has the same distance, the same sum of `len`s), so a vertex's parent there, the
    /// first settled vertex to reach it, is its smallest-id neighbour on the level before; and
    /// when the search stops at `target`, the settled vertices of its level are those of a
    /// smaller id. Both are taken here without ordering the levels.
    #[allow(clippy::too_many_arguments)]
    fn breadth_first(
        &mut self,
        g: &Graph,
        source: VertexId,
        len: f64,
        bound: Bound,
        target: Option<VertexId>,
        settled: &mut Vec<(VertexId, f64, VertexId)>,
        visited: &mut Vec<VertexId>,
    ) {
        let (mut level, mut next) = (
            std::mem::take(&mut self.level),
            std::mem::take(&mut self.next),
        );
        level.clear();
        level.push(source);
        let mut d = 0.0;
        while !level.is_empty() {
            if let Some(t) = target.filter(|&t| self.dist[t as usize] == d) {
                settled.extend(
                    level
                        .iter()
                        .filter(|&&u| u <= t)
                        .map(|&u| (u, d, self.parent[u as usize])),
                );
                break;
            }
            let nd = d + len;
            next.clear();
            for &u in &level {
                settled.push((u, d, self.parent[u as usize]));
                if bound.admits(nd) {
                    for &w in g.neighbors(u) {
                        let dw = self.dist[w as usize];
                        if dw.is_infinite() {
                            visited.push(w);
                            self.dist[w as usize] = nd;
                            self.parent[w as usize] = u;
                            next.push(w);
                        } else if dw == nd && u < self.parent[w as usize] {
                            self.parent[w as usize] = u;
                        }
                    }
                }
            }
            std::mem::swap(&mut level, &mut next);
            d = nd;
        }
        (self.level, self.next) = (level, next);
    }
}
