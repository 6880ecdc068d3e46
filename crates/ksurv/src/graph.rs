//! The free space `G = (V, E)` as a compact adjacency structure (CSR).
//!
//! Vertex ids are dense (`0..|V|`) and stable for a given map. Each vertex has planar coordinates
//! in the map's own units; each undirected edge has a positive length. Neighbour lists are sorted
//! by id, so adjacency queries are a binary search and iteration order is deterministic.

/// A vertex id, dense in `0..|V|`.
pub type VertexId = u32;

/// An undirected weighted graph with vertex coordinates, stored as CSR.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    coords: Vec<[f64; 2]>,
    offsets: Vec<u32>,
    targets: Vec<VertexId>,
    lengths: Vec<f64>,
    /// The one length of every edge, when they all have the same (as on a 4-neighbour grid).
    uniform: Option<f64>,
}

impl Graph {
    /// Builds a graph from coordinates and undirected edges `(u, v, length)`.
    ///
    /// Self-loops are dropped; parallel edges keep the shortest length. Every endpoint must be a
    /// valid vertex id (callers validate input first).
    ///
    /// Complexity: `O(|V| + |E| log Δ)` for the largest degree `Δ`; besides the input, 12 bytes
    /// per arc (two per edge) and 8 per vertex.
    ///
    /// ```
    /// use ksurv::graph::Graph;
    /// let g = Graph::from_edges(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], &[(0, 1, 1.0), (1, 2, 1.0)]);
    /// assert_eq!(g.num_vertices(), 3);
    /// assert_eq!(g.num_edges(), 2);
    /// assert_eq!(g.edge_length(2, 1), Some(1.0));
    /// assert_eq!(g.edge_length(0, 2), None);
    /// ```
    pub fn from_edges(coords: Vec<[f64; 2]>, edges: &[(VertexId, VertexId, f64)]) -> Graph {
        // Counting sort into CSR, then each neighbour list sorted and deduplicated in place:
        // 12 bytes per arc besides the input (no intermediate list of arcs).
        let n = coords.len();
        let mut offsets = vec![0u32; n + 1];
        for &(u, v, _) in edges {
            if u != v {
                offsets[u as usize + 1] += 1;
                offsets[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let arcs = offsets[n] as usize;
        let mut targets: Vec<VertexId> = vec![0; arcs];
        let mut lengths = vec![0.0; arcs];
        let mut fill = offsets[..n].to_vec();
        for &(u, v, w) in edges {
            if u != v {
                for (a, b) in [(u, v), (v, u)] {
                    let at = fill[a as usize] as usize;
                    targets[at] = b;
                    lengths[at] = w;
                    fill[a as usize] += 1;
                }
            }
        }
        drop(fill);
        // Sorted by (neighbour, length): a parallel edge keeps its shortest length.
        let mut list: Vec<(VertexId, f64)> = Vec::new();
        let mut write = 0usize;
        for u in 0..n {
            let (a, b) = (offsets[u] as usize, offsets[u + 1] as usize);
            list.clear();
            list.extend(
                targets[a..b]
                    .iter()
                    .copied()
                    .zip(lengths[a..b].iter().copied()),
            );
            list.sort_unstable_by(|x, y| x.0.cmp(&y.0).then(x.1.total_cmp(&y.1)));
            list.dedup_by(|later, earlier| later.0 == earlier.0);
            offsets[u] = write as u32;
            for &(t, w) in &list {
                targets[write] = t;
                lengths[write] = w;
                write += 1;
            }
        }
        offsets[n] = write as u32;
        targets.truncate(write);
        lengths.truncate(write);
        targets.shrink_to_fit();
        lengths.shrink_to_fit();
        let uniform = lengths
            .first()
            .copied()
            .filter(|&l| lengths.iter().all(|&w| w == l));
        Graph {
            coords,
            offsets,
            targets,
            lengths,
            uniform,
        }
    }

    /// The length of every edge, when all edges have the same length (as on a 4-neighbour
    /// grid); `None` otherwise or without edges.
    ///
    /// ```
    /// use ksurv::graph::Graph;
    /// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0)]);
    /// assert_eq!(g.uniform_length(), Some(1.0));
    /// let h = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 2.0)]);
    /// assert_eq!(h.uniform_length(), None);
    /// ```
    pub fn uniform_length(&self) -> Option<f64> {
        self.uniform
    }

    /// Number of vertices `|V|`.
    pub fn num_vertices(&self) -> usize {
        self.coords.len()
    }

    /// Number of undirected edges `|E|`.
    pub fn num_edges(&self) -> usize {
        self.targets.len() / 2
    }

    /// Coordinates of `v` in map units.
    pub fn coord(&self, v: VertexId) -> [f64; 2] {
        self.coords[v as usize]
    }

    /// All coordinates, indexed by vertex id.
    pub fn coords(&self) -> &[[f64; 2]] {
        &self.coords
    }

    /// Neighbours of `v`, sorted by id.
    pub fn neighbors(&self, v: VertexId) -> &[VertexId] {
        let (a, b) = self.range(v);
        &self.targets[a..b]
    }

    /// Lengths of the edges to [`Graph::neighbors`], in the same order.
    pub fn neighbor_lengths(&self, v: VertexId) -> &[f64] {
        let (a, b) = self.range(v);
        &self.lengths[a..b]
    }

    /// Iterates `(neighbour, length)` pairs of `v`.
    pub fn edges_of(&self, v: VertexId) -> impl Iterator<Item = (VertexId, f64)> + '_ {
        let (a, b) = self.range(v);
        self.targets[a..b]
            .iter()
            .copied()
            .zip(self.lengths[a..b].iter().copied())
    }

    /// The length of edge `{u, v}`, or `None` when they are not adjacent.
    pub fn edge_length(&self, u: VertexId, v: VertexId) -> Option<f64> {
        if u as usize >= self.num_vertices() || v as usize >= self.num_vertices() {
            return None;
        }
        let (a, _) = self.range(u);
        self.neighbors(u)
            .binary_search(&v)
            .ok()
            .map(|i| self.lengths[a + i])
    }

    /// Every undirected edge once, as `(u, v, length)` with `u < v`.
    pub fn edges(&self) -> impl Iterator<Item = (VertexId, VertexId, f64)> + '_ {
        (0..self.num_vertices() as VertexId).flat_map(move |u| {
            self.edges_of(u)
                .filter(move |&(v, _)| u < v)
                .map(move |(v, w)| (u, v, w))
        })
    }

    /// Length of a walk given as a vertex sequence (sum of its edge lengths); `None` when two
    /// consecutive vertices are not adjacent.
    pub fn walk_length(&self, walk: &[VertexId]) -> Option<f64> {
        walk.windows(2).try_fold(0.0, |acc, w| {
            if w[0] == w[1] {
                Some(acc)
            } else {
                self.edge_length(w[0], w[1]).map(|l| acc + l)
            }
        })
    }

    /// Connected-component label of every vertex (labels are dense, in order of first vertex).
    ///
    /// Complexity: `O(|V| + |E|)`.
    pub fn components(&self) -> Vec<u32> {
        let n = self.num_vertices();
        let mut label = vec![u32::MAX; n];
        let mut next = 0;
        let mut stack = Vec::new();
        for s in 0..n {
            if label[s] != u32::MAX {
                continue;
            }
            label[s] = next;
            stack.push(s as VertexId);
            while let Some(u) = stack.pop() {
                for &v in self.neighbors(u) {
                    if label[v as usize] == u32::MAX {
                        label[v as usize] = next;
                        stack.push(v);
                    }
                }
            }
            next += 1;
        }
        label
    }

    /// The arc indices of `v`'s edges: `targets`/`lengths` positions, for per-arc weights.
    pub fn arc_range(&self, v: VertexId) -> std::ops::Range<usize> {
        let (a, b) = self.range(v);
        a..b
    }

    /// Target vertex of arc `a`.
    pub fn arc_target(&self, a: usize) -> VertexId {
        self.targets[a]
    }

    /// Number of arcs (twice the number of edges).
    pub fn num_arcs(&self) -> usize {
        self.targets.len()
    }

    /// The arc index of `u → v`, if they are adjacent.
    pub fn arc(&self, u: VertexId, v: VertexId) -> Option<usize> {
        let (a, _) = self.range(u);
        self.neighbors(u).binary_search(&v).ok().map(|i| a + i)
    }

    /// Arc lengths, indexed by arc.
    pub fn arc_lengths(&self) -> &[f64] {
        &self.lengths
    }

    fn range(&self, v: VertexId) -> (usize, usize) {
        (
            self.offsets[v as usize] as usize,
            self.offsets[v as usize + 1] as usize,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_edges_sorts_neighbours_drops_loops_and_keeps_the_shortest_parallel_edge() {
        let coords = vec![[0.0; 2]; 4];
        let g = Graph::from_edges(
            coords,
            &[
                (2, 0, 5.0),
                (0, 1, 1.0),
                (1, 1, 9.0),
                (0, 2, 3.0),
                (3, 0, 2.0),
                (2, 0, 4.0),
            ],
        );
        assert_eq!(g.num_edges(), 3);
        assert_eq!(g.neighbors(0), &[1, 2, 3]);
        assert_eq!(g.neighbor_lengths(0), &[1.0, 3.0, 2.0]);
        assert_eq!(g.neighbors(1), &[0]);
        assert_eq!(g.neighbors(2), &[0]);
        assert_eq!(g.edge_length(2, 0), Some(3.0));
        assert_eq!(g.num_arcs(), 6);
        let empty = Graph::from_edges(vec![[0.0; 2]; 2], &[]);
        assert_eq!((empty.num_edges(), empty.neighbors(1).len()), (0, 0));
    }
}
