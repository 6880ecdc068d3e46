//! Shortest paths on `G`, for every planner: Dijkstra with per-arc weights (deterministic
//! tie-breaking by vertex id), a bounded Dijkstra by edge length whose tree serves every subpath
//! that starts at its source (`BoundedSearch`), and a goal-directed A* for big maps.

mod astar;
mod bounded;
#[cfg(test)]
mod tests;

pub use astar::{AStar, Expired, Heuristic, ASTAR_MIN_VERTICES};
#[cfg(test)]
use bounded::Bound;
pub(crate) use bounded::{BoundedSearch, LocalTree};

use crate::graph::{Graph, VertexId};

/// A queued vertex with its distance: the one ordering of the Dijkstra searches, nearest first,
/// then smallest id. Distances are sums of non-negative weights, whose bit patterns order as the
/// numbers do, so the item is one integer, `!(bits(d) · 2³² + v)`, and a max-heap of these pops
/// the nearest (a comparison is one 128-bit compare, not two float ones).
#[derive(Debug, Copy, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Item(u128);

impl Item {
    fn new(d: f64, v: VertexId) -> Item {
        debug_assert!(d >= 0.0, "a negative distance {d}");
        // `+ 0.0` turns a negative zero into zero.
        Item(!((((d + 0.0).to_bits() as u128) << 32) | v as u128))
    }

    fn dist(self) -> f64 {
        f64::from_bits(((!self.0) >> 32) as u64)
    }

    fn vertex(self) -> VertexId {
        !self.0 as u32
    }
}

/// A 4-ary max-heap ordered by `Ord`, like `std::collections::BinaryHeap` (the searches' items
/// order themselves in reverse, so it pops the nearest first). Its paths are half as deep as a
/// binary heap's and its sift-down compares siblings that share a cache line; the searches pop
/// the same items in the same order as with the standard heap, as their order is total.
#[derive(Debug, Clone)]
struct Heap<T> {
    items: Vec<T>,
}

impl<T: Ord + Copy> Heap<T> {
    fn new() -> Self {
        Heap { items: Vec::new() }
    }

    fn clear(&mut self) {
        self.items.clear();
    }

    fn push(&mut self, x: T) {
        let mut i = self.items.len();
        self.items.push(x);
        while i > 0 {
            let up = (i - 1) / 4;
            if self.items[up] >= x {
                break;
            }
            self.items[i] = self.items[up];
            i = up;
        }
        self.items[i] = x;
    }

    fn pop(&mut self) -> Option<T> {
        let last = self.items.pop()?;
        let items = &mut self.items[..];
        let n = items.len();
        if n == 0 {
            return Some(last);
        }
        let top = items[0];
        let mut i = 0;
        loop {
            let first = 4 * i + 1;
            // The largest child (the first of equals), four at a time where all four exist.
            let (best, item) = if let Some(kids) = items.get(first..first + 4) {
                let (mut best, mut item) = (0, kids[0]);
                for (c, &x) in kids.iter().enumerate().skip(1) {
                    if x > item {
                        (best, item) = (c, x);
                    }
                }
                (first + best, item)
            } else if first < n {
                let mut best = first;
                for c in first + 1..n {
                    if items[c] > items[best] {
                        best = c;
                    }
                }
                (best, items[best])
            } else {
                break;
            };
            if item <= last {
                break;
            }
            items[i] = item;
            i = best;
        }
        items[i] = last;
        Some(top)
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
    dijkstra_until(g, w, source, target, None).expect("no deadline")
}

/// [`dijkstra`], giving up at `deadline` (the clock is read every 65 536 settled vertices, so
/// the tree is [`dijkstra`]'s whenever it finishes).
fn dijkstra_until(
    g: &Graph,
    w: &[f64],
    source: VertexId,
    target: Option<VertexId>,
    deadline: Option<std::time::Instant>,
) -> Result<Tree, Expired> {
    let n = g.num_vertices();
    let mut settled = 0u64;
    let mut dist = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut done = vec![false; n];
    let mut heap = Heap::new();
    dist[source as usize] = 0.0;
    heap.push(Item::new(0.0, source));
    while let Some(item) = heap.pop() {
        let (d, u) = (item.dist(), item.vertex());
        if done[u as usize] {
            continue;
        }
        done[u as usize] = true;
        if Some(u) == target {
            break;
        }
        settled += 1;
        if settled.is_multiple_of(65_536)
            && deadline.is_some_and(|x| std::time::Instant::now() >= x)
        {
            return Err(Expired);
        }
        for a in g.arc_range(u) {
            let v = g.arc_target(a);
            let nd = d + w[a];
            let dv = &mut dist[v as usize];
            if nd < *dv {
                *dv = nd;
                parent[v as usize] = u;
                heap.push(Item::new(nd, v));
            } else if nd == *dv && !done[v as usize] && u < parent[v as usize] {
                // A tie: the smaller parent, and no second item (`(nd, v)` is in the heap).
                parent[v as usize] = u;
            }
        }
    }
    Ok(Tree {
        source,
        dist,
        parent,
    })
}

/// A reusable [`dijkstra`] to one target: its per-vertex arrays are allocated once and reset
/// by epoch stamps, so that the many short searches of the safest-route local search
/// ([`super::safest::safen`]) do not each allocate and clear `|V|` entries. It finds the path
/// [`dijkstra`] finds (the same order of settling and the same ties).
#[derive(Debug, Clone, Default)]
pub struct Dijkstra {
    marks: Stamps,
    heap: Vec<Item>,
}

/// Per-vertex distances and parents of the reusable searches ([`Dijkstra`], [`AStar`]), reset in
/// `O(1)` per search by epoch stamps.
#[derive(Debug, Clone, Default)]
struct Stamps {
    dist: Vec<f64>,
    parent: Vec<VertexId>,
    /// `2·epoch` when reached, `2·epoch + 1` when settled.
    stamp: Vec<u32>,
    epoch: u32,
}

impl Stamps {
    /// A new search from `s` on `n` vertices: `(open, closed)`, the stamps of this search's
    /// reached and settled vertices (the arrays are allocated the first time only).
    fn begin(&mut self, n: usize, s: VertexId) -> (u32, u32) {
        if self.stamp.len() != n || self.epoch >= u32::MAX / 2 - 1 {
            self.dist = vec![f64::INFINITY; n];
            self.parent = vec![u32::MAX; n];
            self.stamp = vec![0; n];
            self.epoch = 0;
        }
        self.epoch += 1;
        let (open, closed) = (2 * self.epoch, 2 * self.epoch + 1);
        self.dist[s as usize] = 0.0;
        self.parent[s as usize] = u32::MAX;
        self.stamp[s as usize] = open;
        (open, closed)
    }

    /// The tree path from `s` to the reached vertex `t`, source first.
    fn path(&self, s: VertexId, t: VertexId) -> Vec<VertexId> {
        let mut p = vec![t];
        let mut v = t;
        while v != s {
            v = self.parent[v as usize];
            p.push(v);
        }
        p.reverse();
        p
    }
}

impl Dijkstra {
    /// The shortest `s`–`t` path under weights `w` (indexed like [`Graph::arc_lengths`]),
    /// source first, or `None` when `t` is unreachable.
    ///
    /// Complexity: `O((|V'| + |E'|) log |V'|)` for the vertices `V'` nearer than `t`; `O(|V|)`
    /// the first time only.
    ///
    /// ```
    /// use ksurv::graph::Graph;
    /// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0), (0, 2, 5.0)]);
    /// let mut d = ksurv::plan::paths::Dijkstra::default();
    /// assert_eq!(d.path(&g, g.arc_lengths(), 0, 2), Some(vec![0, 1, 2]));
    /// ```
    pub fn path(
        &mut self,
        g: &Graph,
        w: &[f64],
        s: VertexId,
        t: VertexId,
    ) -> Option<Vec<VertexId>> {
        self.path_within(g, w, s, t, |_| true)
    }

    /// [`Dijkstra::path`] through the vertices that `within` admits only (`s` is always
    /// admitted): the search reaches no other vertex, so it costs what the admitted region
    /// costs.
    ///
    /// ```
    /// use ksurv::graph::Graph;
    /// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0), (0, 2, 5.0)]);
    /// let mut d = ksurv::plan::paths::Dijkstra::default();
    /// assert_eq!(d.path_within(&g, g.arc_lengths(), 0, 2, |v| v != 1), Some(vec![0, 2]));
    /// ```
    pub fn path_within(
        &mut self,
        g: &Graph,
        w: &[f64],
        s: VertexId,
        t: VertexId,
        within: impl Fn(VertexId) -> bool,
    ) -> Option<Vec<VertexId>> {
        self.path_within_by(g, |a| w[a], s, t, within)
    }

    /// [`Dijkstra::path_within`] with the arc weights given by `w(arc)`, asked only for the arcs
    /// into vertices `within` (so that a caller can compute them lazily).
    ///
    /// ```
    /// use ksurv::graph::Graph;
    /// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0), (0, 2, 5.0)]);
    /// let mut d = ksurv::plan::paths::Dijkstra::default();
    /// let mut asked = 0;
    /// let w = |a: usize| {
    ///     asked += 1;
    ///     g.arc_lengths()[a]
    /// };
    /// assert_eq!(d.path_within_by(&g, w, 0, 2, |_| true), Some(vec![0, 1, 2]));
    /// assert!(asked > 0);
    /// ```
    pub fn path_within_by(
        &mut self,
        g: &Graph,
        mut w: impl FnMut(usize) -> f64,
        s: VertexId,
        t: VertexId,
        within: impl Fn(VertexId) -> bool,
    ) -> Option<Vec<VertexId>> {
        let (open, closed) = self.marks.begin(g.num_vertices(), s);
        let m = &mut self.marks;
        let mut heap = Heap {
            items: std::mem::take(&mut self.heap),
        };
        heap.clear();
        heap.push(Item::new(0.0, s));
        let mut found = false;
        while let Some(item) = heap.pop() {
            let (d, u) = (item.dist(), item.vertex());
            if m.stamp[u as usize] == closed {
                continue;
            }
            m.stamp[u as usize] = closed;
            if u == t {
                found = true;
                break;
            }
            for a in g.arc_range(u) {
                let v = g.arc_target(a) as usize;
                if !within(v as VertexId) {
                    continue;
                }
                let nd = d + w(a);
                let reached = m.stamp[v] >= open;
                let dv = if reached { m.dist[v] } else { f64::INFINITY };
                if nd < dv {
                    m.dist[v] = nd;
                    m.parent[v] = u;
                    m.stamp[v] = open;
                    heap.push(Item::new(nd, v as VertexId));
                } else if nd == dv && m.stamp[v] == open && u < m.parent[v] {
                    // A tie: the smaller parent, and no second item (`(nd, v)` is in the heap).
                    m.parent[v] = u;
                }
            }
        }
        self.heap = heap.items;
        found.then(|| self.marks.path(s, t))
    }
}

/// A shortest path by edge length from `s` to `t` with [`BoundedSearch`]'s tie-breaking, or just
/// `[t]` when `t` is unreachable.
pub(crate) fn first_found_path(g: &Graph, s: VertexId, t: VertexId) -> Vec<VertexId> {
    let tree = BoundedSearch::default().tree(g, s, f64::INFINITY, Some(t));
    if tree.get(t).is_some() {
        tree.path(s, t)
    } else {
        vec![t]
    }
}

/// The shortest path from `s` to `t` under arc weights `w`, or `None` if unreachable: Dijkstra
/// on small graphs, A* on big ones ([`PathFinder`]).
pub fn shortest_path(g: &Graph, w: &[f64], s: VertexId, t: VertexId) -> Option<Vec<VertexId>> {
    PathFinder::new(g).find(w, s, t, None).expect("no deadline")
}

/// Shortest paths to a few goals under many weight vectors: [`dijkstra`] on small graphs (see
/// [`ASTAR_MIN_VERTICES`]), [`AStar`] on big ones.
///
/// The A* estimate is `ρ_w · d(v, t)`, with `d` the distances to the goal under the arc lengths
/// (one Dijkstra per goal, kept) and `ρ_w = min_a w_a / len_a`: every arc costs at least `ρ_w`
/// times its length, so the estimate is admissible and consistent (up to rounding). It is exact for the lengths (`ρ = 1`), and close under the penalty
/// method's raised weights and the risk-aware weights. The graph's lengths must be symmetric (as
/// they are for every map), so that distances to `t` are distances from `t`.
#[derive(Debug, Clone)]
pub struct PathFinder<'g> {
    g: &'g Graph,
    /// The last goal and its length distances.
    goal: Option<(VertexId, std::sync::Arc<Vec<f64>>)>,
    search: AStar,
}

impl<'g> PathFinder<'g> {
    /// A finder on `g`.
    pub fn new(g: &'g Graph) -> PathFinder<'g> {
        PathFinder {
            g,
            goal: None,
            search: AStar::default(),
        }
    }

    /// The shortest `s`–`t` path under `w`; see [`AStar::search`] (A*, and on a new goal the
    /// Dijkstra from it, look at the deadline).
    pub fn find(
        &mut self,
        w: &[f64],
        s: VertexId,
        t: VertexId,
        deadline: Option<std::time::Instant>,
    ) -> Result<Option<Vec<VertexId>>, Expired> {
        let g = self.g;
        if g.num_vertices() <= ASTAR_MIN_VERTICES {
            return Ok(dijkstra(g, w, s, Some(t)).path_to(t));
        }
        if self.goal.as_ref().is_none_or(|(goal, _)| *goal != t) {
            let tree = dijkstra_until(g, g.arc_lengths(), t, None, deadline)?;
            self.goal = Some((t, std::sync::Arc::new(tree.dist)));
        }
        let to_goal = &self.goal.as_ref().expect("just set").1;
        let mut rho = f64::INFINITY;
        for (&w, &len) in w.iter().zip(g.arc_lengths()) {
            if len > 0.0 && ((w / len).is_nan() || w / len < rho) {
                rho = w / len;
            }
        }
        // Not shrunk against rounding: on the plateaus of equally short paths (open grids) the
        // estimate must stay exact, so that deepest-first tie-breaking walks straight to the
        // goal; a path can then be longer than the shortest by rounding, never by more.
        let rho = if rho.is_finite() && rho > 0.0 {
            rho
        } else {
            0.0
        };
        let est = |v: VertexId| {
            let d = to_goal[v as usize];
            if d.is_finite() {
                rho * d
            } else {
                0.0
            }
        };
        self.search.search(g, w, est, s, t, deadline)
    }

    /// The graph searched.
    pub fn graph(&self) -> &'g Graph {
        self.g
    }

    /// A finder on the same graph that starts with this one's goal distances (so that another
    /// weight vector's searches to the same goal skip the Dijkstra from the goal).
    pub fn sibling(&self) -> PathFinder<'g> {
        PathFinder {
            g: self.g,
            goal: self.goal.clone(),
            search: AStar::default(),
        }
    }

    /// The work so far: vertices settled by A*, or `None` on small graphs (plain Dijkstra).
    pub fn settled(&self) -> Option<u64> {
        (self.g.num_vertices() > ASTAR_MIN_VERTICES).then_some(self.search.settled)
    }
}
