//! Goal-directed search for big maps: [`AStar`] with an admissible, consistent estimate
//! ([`Heuristic`]), and the size past which the planners use it ([`ASTAR_MIN_VERTICES`]).

use super::{Heap, Stamps};
use crate::graph::{Graph, VertexId};
use std::cmp::Ordering;

/// Graphs of at most this many vertices are searched with plain
/// [`dijkstra`](super::dijkstra): its tie-breaking (among equally short paths, each vertex's
/// parent is the smallest id) is what the plans on small maps were made with, and goal direction
/// saves little there. Larger graphs use [`AStar`], whose paths are as short but may break ties
/// differently.
pub const ASTAR_MIN_VERTICES: usize = 1 << 16;

/// How many vertices [`AStar::search`] settles between looks at the clock.
const CLOCK_EVERY: u32 = 4096;

/// A search stopped at its deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Expired;

/// An admissible and consistent A* estimate: the largest of `ρ_N · N(xy(v) − xy(t))` over the
/// norms `N` ∈ {Euclidean, Manhattan, octile}, where `ρ_N = min_a w_a / N(arc a)` over the arcs
/// whose ends differ. By the triangle inequality of each norm, `h(u) ≤ w(u, v) + h(v)` for every
/// arc, and so for every weight vector that is at least `w` arc by arc (the penalty method only
/// raises weights). Manhattan is tight on 4-connected grids, octile on 8-connected grids,
/// Euclidean on road maps. The ratios are shrunk by a relative `1e-9` against rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heuristic {
    ratio: [f64; 3],
}

fn norms(a: [f64; 2], b: [f64; 2]) -> [f64; 3] {
    let (dx, dy) = ((a[0] - b[0]).abs(), (a[1] - b[1]).abs());
    let (hi, lo) = (dx.max(dy), dx.min(dy));
    [
        dx.hypot(dy),
        dx + dy,
        hi + (std::f64::consts::SQRT_2 - 1.0) * lo,
    ]
}

impl Heuristic {
    /// The ratios of weights `w` (indexed like [`Graph::arc_lengths`]).
    ///
    /// Complexity: `O(|E|)`.
    pub fn new(g: &Graph, w: &[f64]) -> Heuristic {
        let mut ratio = [f64::INFINITY; 3];
        for u in 0..g.num_vertices() as VertexId {
            let xy = g.coord(u);
            for a in g.arc_range(u) {
                let n = norms(xy, g.coord(g.arc_target(a)));
                for i in 0..3 {
                    if n[i] > 0.0 {
                        let r = w[a] / n[i];
                        // A NaN ratio disables the norm below.
                        if r.is_nan() || r < ratio[i] {
                            ratio[i] = r;
                        }
                    }
                }
            }
        }
        for r in &mut ratio {
            *r = if r.is_finite() && *r > 0.0 {
                *r * (1.0 - 1e-9)
            } else {
                0.0
            };
        }
        Heuristic { ratio }
    }

    /// The lower bound on the distance from `a` to `b`.
    pub fn estimate(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let n = norms(a, b);
        (0..3).map(|i| self.ratio[i] * n[i]).fold(0.0, f64::max)
    }
}

#[derive(Copy, Clone, PartialEq)]
struct Open {
    f: f64,
    g: f64,
    v: VertexId,
}
impl Eq for Open {}
impl Ord for Open {
    /// Smallest `f` first, then largest `g` (deepest first among ties), then smallest id.
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then_with(|| self.g.total_cmp(&o.g))
            .then_with(|| o.v.cmp(&self.v))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// A reusable A* search: its per-vertex arrays are allocated once and reset in `O(1)` per search
/// (by epoch stamps), so that many searches on a big graph do not each clear `|V|` entries.
#[derive(Debug, Clone, Default)]
pub struct AStar {
    marks: Stamps,
    /// Vertices settled by all searches so far.
    pub settled: u64,
}

impl AStar {
    /// The shortest `s`–`t` path under weights `w` with the estimate `h` of the distance to `t`
    /// (admissible: at most the distance; consistent, or vertices are settled again), or
    /// `Ok(None)` when `t` is unreachable, or `Err(Expired)` when `deadline` passed first (the
    /// clock is read every few thousand settled vertices).
    ///
    /// Complexity: `O((|V'| + |E'|) log |V'|)` for the vertices `V'` whose estimate through them
    /// is below the distance; `O(|V|)` the first time only.
    ///
    /// ```
    /// use ksurv::plan::paths::{AStar, Heuristic};
    /// let map = ksurv::maps::grid::from_rows(&["...".into(), ".@.".into(), "...".into()], 4, "x", "grid").unwrap();
    /// let g = &map.graph;
    /// let h = Heuristic::new(g, g.arc_lengths());
    /// let goal = g.coord(7);
    /// let est = |v| h.estimate(g.coord(v), goal);
    /// let p = AStar::default().search(g, g.arc_lengths(), est, 0, 7, None).unwrap().unwrap();
    /// assert_eq!(p.len(), 5);
    /// ```
    pub fn search(
        &mut self,
        g: &Graph,
        w: &[f64],
        h: impl Fn(VertexId) -> f64,
        s: VertexId,
        t: VertexId,
        deadline: Option<std::time::Instant>,
    ) -> Result<Option<Vec<VertexId>>, Expired> {
        let (open, closed) = self.marks.begin(g.num_vertices(), s);
        let mut heap = Heap::new();
        heap.push(Open {
            f: h(s),
            g: 0.0,
            v: s,
        });
        let mut settled = 0u32;
        while let Some(Open { g: d, v: u, .. }) = heap.pop() {
            if self.marks.stamp[u as usize] == closed || d > self.marks.dist[u as usize] {
                continue;
            }
            self.marks.stamp[u as usize] = closed;
            if u == t {
                return Ok(Some(self.marks.path(s, t)));
            }
            settled += 1;
            self.settled += 1;
            if settled.is_multiple_of(CLOCK_EVERY)
                && deadline.is_some_and(|x| std::time::Instant::now() >= x)
            {
                return Err(Expired);
            }
            for a in g.arc_range(u) {
                let v = g.arc_target(a);
                let nd = d + w[a];
                let vi = v as usize;
                let dv = if self.marks.stamp[vi] >= open {
                    self.marks.dist[vi]
                } else {
                    f64::INFINITY
                };
                if nd < dv {
                    // A settled vertex is reopened only if rounding made the estimate
                    // inconsistent by an ulp.
                    self.marks.dist[vi] = nd;
                    self.marks.parent[vi] = u;
                    self.marks.stamp[vi] = open;
                    heap.push(Open {
                        f: nd + h(v),
                        g: nd,
                        v,
                    });
                } else if nd == dv && self.marks.stamp[vi] == open && u < self.marks.parent[vi] {
                    self.marks.parent[vi] = u;
                }
            }
        }
        Ok(None)
    }
}
