//! The branch and bound of [`super`]: the search state, and the search loop (best-first with
//! depth-first dives, depth-first under the memory cap, limits and progress) with the certified
//! bound of the unexplored part when a limit stops the search. The node bookkeeping (pushes and
//! pops, child generation, the per-path Dijkstra bound) is in `node`.

use super::bound::{Dual, Joint};
use super::units::Units;
use crate::eval::exact::ExactEvaluator;
use crate::graph::{Graph, VertexId};
use crate::progress::{Progress, Stage, Update};
use crate::traps::{ForbidScratch, TrapModel};
use crate::Result;
use node::Frame;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

mod node;

/// Search settings (from [`super::ExactOptions`]).
#[derive(Debug, Clone)]
pub(crate) struct Settings {
    pub time_limit: Option<Duration>,
    pub node_limit: Option<u64>,
    /// Most best-first nodes to store ([`ARENA_MAX`]).
    pub arena_max: usize,
}

/// What the search returns.
#[derive(Debug, Clone)]
pub(crate) struct Found {
    /// Best plan (`None` when neither an incumbent nor a goal state was available).
    pub paths: Option<Vec<Vec<VertexId>>>,
    /// Its value.
    pub value: f64,
    /// `None` when the search finished; else the largest bound of an unexplored node.
    pub open_bound: Option<f64>,
    pub nodes: u64,
}

/// Most nodes the best-first search stores (about 40 bytes each with the queue) before it
/// explores each further queued subtree depth-first.
pub(crate) const ARENA_MAX: usize = 2_000_000;

/// A node of the best-first search tree: its parent, the path it extended and how.
#[derive(Debug, Clone, Copy)]
struct Node {
    parent: u32,
    vertex: VertexId,
    path: u8,
    depth: u32,
    lb: f64,
}

/// A queued node: highest bound first, deeper first on ties.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Open {
    bound: f64,
    depth: u32,
    node: u32,
}

impl Eq for Open {}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.bound
            .total_cmp(&other.bound)
            .then(self.depth.cmp(&other.depth))
            .then(other.node.cmp(&self.node))
    }
}

pub(crate) struct Search<'a> {
    model: &'a TrapModel,
    graph: &'a Graph,
    units: &'a Units<'a>,
    n: usize,
    k: usize,
    goals: Vec<VertexId>,
    /// Previous / next robot with the same `(start, goal)`, for the canonical order.
    class_prev: Vec<Option<usize>>,
    class_next: Vec<Option<usize>>,
    paths: Vec<Vec<VertexId>>,
    /// Per path and vertex: the number of path vertices adjacent to it, plus [`ON_PATH`] when it
    /// is on the path (so one comparison tells whether a chordless extension may use it).
    cover: Vec<Vec<u32>>,
    hits: Vec<Vec<u32>>,
    goal_unit: Vec<Vec<bool>>,
    /// Per path and vertex: the fixed-point charge `Σ charge_u` over the units at the vertex that
    /// the path has not met and that are not at its goal.
    vcharge: Vec<Vec<u64>>,
    sig: Vec<u32>,
    joint: Joint,
    dual: Dual,
    /// Per path: lower bound on `−ln Pr` of its completion.
    lb: Vec<f64>,
    root_lb: Vec<f64>,
    /// Per path: a lower bound on `−ln Pr` of any path between its ends (the exact union
    /// bound), which every node's per-path bound is raised to.
    union_lb: Vec<f64>,
    // Scratch.
    f: Vec<f64>,
    tmp: Vec<f64>,
    hhat: Vec<f64>,
    dist: Vec<u64>,
    stamp: Vec<u32>,
    epoch: u32,
    heap: BinaryHeap<Reverse<(u64, VertexId)>>,
    // Results.
    best: f64,
    best_paths: Option<Vec<Vec<VertexId>>>,
    evaluator: ExactEvaluator<'a>,
    scratch: ForbidScratch,
    nodes: u64,
    settings: Settings,
    started: Instant,
    stopped: bool,
    next_time_check: u64,
    last_progress: Instant,
    sink: &'a dyn Progress,
}

impl<'a> Search<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &'a TrapModel,
        graph: &'a Graph,
        units: &'a Units<'a>,
        robots: &[(VertexId, VertexId)],
        k: usize,
        incumbent: Option<(Vec<Vec<VertexId>>, f64)>,
        settings: Settings,
        sink: &'a dyn Progress,
    ) -> Result<Search<'a>> {
        let n = robots.len();
        let nv = graph.num_vertices();
        let nu = units.len();
        let mut class_prev = vec![None; n];
        let mut class_next = vec![None; n];
        for i in 0..n {
            if let Some(j) = (0..i).rev().find(|&j| robots[j] == robots[i]) {
                class_prev[i] = Some(j);
                class_next[j] = Some(i);
            }
        }
        let goal_unit: Vec<Vec<bool>> = robots
            .iter()
            .map(|&(_, g)| {
                let mut m = vec![false; nu];
                for &u in units.incidence.row(g as usize) {
                    m[u as usize] = true;
                }
                m
            })
            .collect();
        let (best, best_paths) = match incumbent {
            Some((p, v)) => (v, Some(p)),
            None => (0.0, None),
        };
        let now = Instant::now();
        Ok(Search {
            model,
            graph,
            units,
            n,
            k,
            goals: robots.iter().map(|r| r.1).collect(),
            class_prev,
            class_next,
            paths: robots.iter().map(|_| Vec::new()).collect(),
            cover: vec![vec![0; nv]; n],
            hits: vec![vec![0; nu]; n],
            vcharge: goal_unit
                .iter()
                .map(|goal| {
                    let mut vc = vec![0u64; nv];
                    for u in (0..nu).filter(|&u| !goal[u]) {
                        units.apply_charges(u, &mut vc, false);
                    }
                    vc
                })
                .collect(),
            goal_unit,
            sig: vec![0; nu],
            joint: Joint::new(units, n),
            dual: Dual::new(n, k, units.monotone),
            lb: vec![0.0; n],
            root_lb: vec![0.0; n],
            union_lb: vec![0.0; n],
            f: vec![0.0; 1 << n],
            tmp: Vec::new(),
            hhat: vec![0.0; n],
            dist: vec![0; nv],
            stamp: vec![0; nv],
            epoch: 0,
            heap: BinaryHeap::new(),
            best,
            best_paths,
            evaluator: ExactEvaluator::new(model, n)?,
            scratch: ForbidScratch::default(),
            nodes: 0,
            settings,
            started: now,
            stopped: false,
            next_time_check: 0,
            last_progress: now,
            sink,
        })
        .map(|mut s| {
            for (i, &(start, _)) in robots.iter().enumerate() {
                s.push(i, start);
            }
            s
        })
    }

    fn out_of_budget(&mut self) -> bool {
        if self.stopped {
            return true;
        }
        if let Some(limit) = self.settings.node_limit {
            if self.nodes >= limit {
                self.stopped = true;
            }
        }
        if self.nodes >= self.next_time_check {
            self.next_time_check = self.nodes + 32;
            if let Some(t) = self.settings.time_limit {
                if self.started.elapsed() >= t {
                    self.stopped = true;
                }
            }
        }
        self.stopped
    }

    fn open_bound(&self, stack: &[Frame]) -> f64 {
        let mut open = f64::NEG_INFINITY;
        for fr in stack {
            if fr.interrupted {
                open = open.max(fr.bound);
            }
            for c in &fr.children[fr.next.min(fr.children.len())..] {
                if c.bound > self.best {
                    open = open.max(c.bound);
                }
            }
        }
        open
    }

    /// Reports to the sink (at most every 250 ms, and at the end); a `false` answer stops the
    /// search as a limit does.
    fn report_progress(&mut self, open: impl FnOnce(&Self) -> f64, done: bool) {
        let now = Instant::now();
        if !done && now.duration_since(self.last_progress) < Duration::from_millis(250) {
            return;
        }
        self.last_progress = now;
        let open = open(self).max(self.best);
        let update = Update {
            stage: Stage::Search,
            fraction: None,
            best: Some(self.best),
            bound: Some(open),
            robots: self.n,
        };
        if !self.sink.update(&update) {
            self.stopped = true;
        }
    }

    /// Per path, a lower bound on `−ln Pr` of any path between its ends, which every node's
    /// per-path bound is raised to (zeros leave the search as it is).
    pub fn with_union_bounds(mut self, union_lb: Vec<f64>) -> Self {
        debug_assert_eq!(union_lb.len(), self.n);
        self.union_lb = union_lb;
        self
    }

    /// Runs the branch and bound from the root.
    pub fn run(mut self) -> Found {
        self.nodes = 1;
        self.refresh_root();
        self.refresh();
        let root_bound = self.dual.bound(&self.f, &self.hhat, &mut self.tmp);
        if (0..self.n).all(|i| self.complete(i)) {
            let value = self.evaluate_current();
            if value > self.best || self.best_paths.is_none() {
                self.best = value;
                self.best_paths = Some(self.paths.clone());
            }
            return self.found(None);
        }
        if root_bound <= self.best {
            return self.found(None);
        }
        let open = self.best_first(root_bound);
        let (best, shown) = (self.best, open.unwrap_or(self.best));
        self.report_progress(|_| shown.max(best), true);
        self.found(open)
    }

    /// Best-first search with depth-first dives from the root; returns the bound of the
    /// unexplored part when a limit stopped it.
    fn best_first(&mut self, root_bound: f64) -> Option<f64> {
        let mut arena = vec![Node {
            parent: u32::MAX,
            vertex: 0,
            path: 0,
            depth: 0,
            lb: 0.0,
        }];
        let mut heap = BinaryHeap::new();
        heap.push(Open {
            bound: root_bound,
            depth: 0,
            node: 0,
        });
        let mut cur = 0u32;
        while let Some(&top) = heap.peek() {
            if top.bound <= self.best {
                return None;
            }
            self.report_progress(|_| top.bound, false);
            if self.out_of_budget() {
                return Some(top.bound);
            }
            heap.pop();
            self.goto(&arena, &mut cur, top.node);
            if arena.len() >= self.settings.arena_max {
                // Memory cap: explore this subtree depth-first, without storing its nodes.
                if let Some(open) = self.dfs(top.bound) {
                    return Some(heap.peek().map_or(open, |t| t.bound.max(open)));
                }
                continue;
            }
            // Dive: expand, queue the other children, go on with the best one.
            let (mut node, mut bound) = (top.node, top.bound);
            loop {
                let frame = self.expand(None, bound);
                if frame.interrupted {
                    heap.push(Open {
                        bound,
                        depth: arena[node as usize].depth,
                        node,
                    });
                    break;
                }
                let i = frame.path;
                let depth = arena[node as usize].depth + 1;
                let mut live = frame.children.into_iter().filter(|c| c.bound > self.best);
                let Some(first) = live.next() else { break };
                for c in live {
                    let id = arena.len() as u32;
                    arena.push(Node {
                        parent: node,
                        vertex: c.vertex,
                        path: i as u8,
                        depth,
                        lb: c.lb,
                    });
                    heap.push(Open {
                        bound: c.bound,
                        depth,
                        node: id,
                    });
                }
                let id = arena.len() as u32;
                arena.push(Node {
                    parent: node,
                    vertex: first.vertex,
                    path: i as u8,
                    depth,
                    lb: first.lb,
                });
                self.push(i, first.vertex);
                self.lb[i] = first.lb;
                cur = id;
                (node, bound) = (id, first.bound);
                if arena.len() >= self.settings.arena_max
                    || self.out_of_budget()
                    || bound <= self.best
                {
                    if bound > self.best {
                        heap.push(Open { bound, depth, node });
                    }
                    break;
                }
            }
        }
        None
    }

    /// Moves the search state from arena node `cur` to `target`.
    fn goto(&mut self, arena: &[Node], cur: &mut u32, target: u32) {
        let (mut a, mut b) = (*cur, target);
        let mut down = Vec::new();
        while arena[a as usize].depth > arena[b as usize].depth {
            self.pop(arena[a as usize].path as usize);
            a = arena[a as usize].parent;
        }
        while arena[b as usize].depth > arena[a as usize].depth {
            down.push(b);
            b = arena[b as usize].parent;
        }
        while a != b {
            self.pop(arena[a as usize].path as usize);
            a = arena[a as usize].parent;
            down.push(b);
            b = arena[b as usize].parent;
        }
        for &x in down.iter().rev() {
            let nd = &arena[x as usize];
            self.push(nd.path as usize, nd.vertex);
        }
        *cur = target;
        // Each path's bound is that of the deepest node on the way that extended it.
        let mut set = vec![false; self.n];
        let mut x = target;
        while x != 0 {
            let nd = &arena[x as usize];
            if !set[nd.path as usize] {
                set[nd.path as usize] = true;
                self.lb[nd.path as usize] = nd.lb;
            }
            x = nd.parent;
        }
        for ((lb, &root), &done) in self.lb.iter_mut().zip(&self.root_lb).zip(&set) {
            if !done {
                *lb = root;
            }
        }
    }

    /// Depth-first branch and bound of the subtree of the current node (whose bound is
    /// `own_bound`); returns the bound of its unexplored part when a limit stopped it. Leaves
    /// the state as it found it when it finishes.
    fn dfs(&mut self, own_bound: f64) -> Option<f64> {
        let root = self.expand(None, own_bound);
        let mut stack = vec![root];
        loop {
            let top = stack.last_mut()?;
            if top.interrupted {
                break;
            }
            if top.next >= top.children.len() {
                let fr = stack.pop().expect("frame");
                if let Some((i, old)) = fr.entered {
                    self.pop(i);
                    self.lb[i] = old;
                }
                continue;
            }
            let c = top.children[top.next];
            let i = top.path;
            if c.bound <= self.best {
                top.next += 1;
                continue;
            }
            if self.out_of_budget() {
                break;
            }
            top.next += 1;
            let old = self.lb[i];
            self.push(i, c.vertex);
            self.lb[i] = c.lb;
            let frame = self.expand(Some((i, old)), c.bound);
            stack.push(frame);
            self.report_progress(|s| s.open_bound(&stack), false);
        }
        Some(self.open_bound(&stack))
    }

    fn found(self, open: Option<f64>) -> Found {
        Found {
            paths: self.best_paths,
            value: self.best,
            open_bound: open,
            nodes: self.nodes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Problem;
    use crate::progress::Silent;

    fn solve(p: &Problem, k: usize, arena_max: usize, node_limit: Option<u64>) -> Found {
        let units = Units::new(&p.traps, &p.map.graph).unwrap();
        let robots: Vec<_> = p.robots.iter().map(|r| (r.start, r.goal)).collect();
        let settings = Settings {
            time_limit: None,
            node_limit,
            arena_max,
        };
        Search::new(
            &p.traps,
            &p.map.graph,
            &units,
            &robots,
            k,
            None,
            settings,
            &Silent,
        )
        .unwrap()
        .run()
    }

    /// With a tiny arena the search explores queued subtrees depth-first: same optimum, and an
    /// honest bound under node limits.
    #[test]
    fn depth_first_fallback_agrees() {
        let json = serde_json::json!({
            "map": {"grid": ["....", ".@..", "....", "...."]},
            "traps": {"model": "disc", "radius": 1, "p": 0.2},
            "robots": {"count": 3, "start": [0, 0], "goal": [3, 3]},
            "k": 1
        });
        let p = Problem::from_json(&json, std::path::Path::new("."), "t").unwrap();
        for k in 1..=3 {
            let full = solve(&p, k, ARENA_MAX, None);
            assert!(full.open_bound.is_none());
            for arena in [1, 3, 20] {
                let small = solve(&p, k, arena, None);
                assert!(small.open_bound.is_none());
                assert!(
                    (small.value - full.value).abs() < 1e-12,
                    "k={k} arena={arena}: {} vs {}",
                    small.value,
                    full.value
                );
                for limit in [5, 50, 500] {
                    let cut = solve(&p, k, arena, Some(limit));
                    if let Some(open) = cut.open_bound {
                        assert!(
                            open.max(cut.value) >= full.value - 1e-12,
                            "k={k} arena={arena} limit={limit}"
                        );
                    }
                    assert!(cut.value <= full.value + 1e-12);
                }
            }
        }
    }
}
