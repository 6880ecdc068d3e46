//! Shortest paths on `G`, for every planner: Dijkstra with per-arc weights (deterministic
//! tie-breaking by vertex id), a bounded Dijkstra by edge length whose tree serves every subpath
//! that starts at its source (`BoundedSearch`), and a goal-directed A* for big maps.

use crate::graph::{Graph, VertexId};
use std::cmp::Ordering;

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

/// A bounded shortest-path tree by edge length: the settled `(vertex, dist, parent)`, sorted by
/// vertex (the source's parent is `u32::MAX`).
#[derive(Debug)]
pub(crate) struct LocalTree {
    /// The distance bound it was grown to.
    pub(crate) limit: f64,
    nodes: Vec<(VertexId, f64, VertexId)>,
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
enum Bound {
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
    fn grow(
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

/// Graphs of at most this many vertices are searched with plain [`dijkstra`]: its tie-breaking
/// (among equally short paths, each vertex's parent is the smallest id) is what the plans on
/// small maps were made with, and goal direction saves little there. Larger graphs use
/// [`AStar`], whose paths are as short but may break ties differently.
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

#[cfg(test)]
mod tests {
    /// On grids (one edge length), the breadth-first trees are the heap's: the same settled
    /// vertices, distances and parents, bit for bit, with and without a target and a bound.
    #[test]
    fn breadth_first_trees_are_the_heaps() {
        use super::{BoundedSearch, Graph, VertexId};
        use rand::{Rng, SeedableRng};
        let mut checked = 0;
        for seed in 0..60u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let (w, h) = (rng.random_range(2..16), rng.random_range(2..16));
            let rows: Vec<String> = (0..h)
                .map(|_| {
                    (0..w)
                        .map(|_| if rng.random_bool(0.2) { '@' } else { '.' })
                        .collect()
                })
                .collect();
            let Ok(map) = crate::maps::grid::from_rows(&rows, 4, "x", "grid") else {
                continue;
            };
            let g: &Graph = &map.graph;
            if g.num_vertices() < 2 || g.uniform_length().is_none() {
                continue;
            }
            let n = g.num_vertices() as VertexId;
            let (mut bfs, mut heap) = (BoundedSearch::default(), BoundedSearch::default());
            for _ in 0..20 {
                let s = rng.random_range(0..n);
                let limit = if rng.random_bool(0.3) {
                    f64::INFINITY
                } else {
                    rng.random_range(0..20) as f64
                };
                let target = rng.random_bool(0.5).then(|| rng.random_range(0..n));
                let a = bfs.tree(g, s, limit, target);
                let b = heap.grow(g, s, super::Bound::AtMost(limit), target, None);
                assert_eq!(
                    a.nodes, b.nodes,
                    "seed {seed}, grid {rows:?}, source {s}, limit {limit}, target {target:?}"
                );
                checked += 1;
            }
        }
        assert!(checked > 500, "{checked}");
    }

    /// `tree_below(b)` is the part of the inclusive tree strictly nearer than `b` (the source
    /// always in it), with the same distances and parents, on graphs with zero-length edges,
    /// coincident vertices and one edge length or many; checked against the unbounded tree.
    #[test]
    fn trees_below_a_bound_are_the_near_part_of_the_full_tree() {
        use super::{BoundedSearch, Graph, VertexId};
        use rand::{Rng, SeedableRng};
        for seed in 0..300u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(2..40u32);
            let lengths: &[f64] = match seed % 3 {
                0 => &[0.0],
                1 => &[0.0, 1.0],
                _ => &[0.0, 0.5, 1.0, 2.5],
            };
            let mut edges = Vec::new();
            for v in 1..n {
                let u = rng.random_range(0..v);
                edges.push((u, v, lengths[rng.random_range(0..lengths.len())]));
            }
            for _ in 0..rng.random_range(0..2 * n) {
                let (u, v) = (rng.random_range(0..n), rng.random_range(0..n));
                if u != v {
                    edges.push((u, v, lengths[rng.random_range(0..lengths.len())]));
                }
            }
            let coords = (0..n).map(|i| [(i % 3) as f64, 0.0]).collect();
            let g = Graph::from_edges(coords, &edges);
            let mut search = BoundedSearch::default();
            for _ in 0..10 {
                let s = rng.random_range(0..n) as VertexId;
                let bound = [0.0, 1e-9, 0.5, 1.0, 2.0, 3.5, 7.0][rng.random_range(0..7)];
                let full = search.tree(&g, s, f64::INFINITY, None);
                let below = search.tree_below(&g, s, bound);
                let want: Vec<_> = full
                    .nodes
                    .iter()
                    .filter(|x| x.0 == s || x.1 < bound)
                    .copied()
                    .collect();
                assert_eq!(
                    below.nodes, want,
                    "seed {seed}, edges {edges:?}, source {s}, bound {bound}"
                );
            }
        }
    }

    use super::Heap;
    use rand::{Rng, SeedableRng};

    /// The reusable search finds what a fresh [`super::dijkstra`] finds, on random weights with
    /// many ties, search after search on the same buffers.
    #[test]
    fn reusable_dijkstra_finds_the_fresh_searchs_paths() {
        let map = crate::maps::grid::from_rows(
            &[
                "......".into(),
                ".@@...".into(),
                "...@..".into(),
                "......".into(),
            ],
            8,
            "x",
            "grid",
        )
        .unwrap();
        let g = &map.graph;
        let mut d = super::Dijkstra::default();
        for seed in 0..100u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let w: Vec<f64> = (0..g.num_arcs())
                .map(|_| rng.random_range(1..4u32) as f64)
                .collect();
            let n = g.num_vertices() as u32;
            let (s, t) = (rng.random_range(0..n), rng.random_range(0..n));
            let fresh = super::dijkstra(g, &w, s, Some(t)).path_to(t);
            assert_eq!(
                d.path(g, &w, s, t),
                fresh,
                "seed {seed}: {s} -> {t}, weights {w:?}"
            );
        }
    }

    /// The 4-ary heap pops exactly what the standard binary heap pops, duplicates included,
    /// with pushes and pops interleaved.
    #[test]
    fn heap_pops_like_the_standard_heap() {
        for seed in 0..50u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let (mut ours, mut std) = (Heap::new(), std::collections::BinaryHeap::new());
            for _ in 0..2000 {
                if rng.random_bool(0.6) {
                    let x = (rng.random_range(0..50u32), rng.random_range(0..5u32));
                    ours.push(x);
                    std.push(x);
                } else {
                    assert_eq!(ours.pop(), std.pop(), "seed {seed}");
                }
            }
            while let Some(x) = std.pop() {
                assert_eq!(ours.pop(), Some(x), "seed {seed}");
            }
            assert_eq!(ours.pop(), None);
        }
    }
}
