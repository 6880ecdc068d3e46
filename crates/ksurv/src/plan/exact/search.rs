//! The depth-first branch and bound of [`super`]: search state, child generation, the per-path
//! Dijkstra bound and the certified bound of the unexplored part when a limit stops the search.

use super::bound::{exact_sets, Dual, Joint};
use super::units::{Units, CHARGE_SCALE};
use crate::eval::exact::ExactEvaluator;
use crate::graph::{Graph, VertexId};
use crate::progress::{Progress, Stage, Update};
use crate::traps::{ForbidScratch, TrapModel};
use crate::Result;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::Arc;
use std::time::{Duration, Instant};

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

#[derive(Debug, Clone, Copy)]
struct Child {
    vertex: VertexId,
    /// The child's lower bound on `−ln Pr` of the extended path's completion.
    lb: f64,
    /// The child's bound on `Survive_k` of its completions.
    bound: f64,
}

#[derive(Debug)]
struct Frame {
    /// The path the children extend.
    path: usize,
    children: Vec<Child>,
    next: usize,
    /// How the node was entered: `(path, previous lb)`, to undo on leaving.
    entered: Option<(usize, f64)>,
    /// The node's own bound, counted as open when its expansion was interrupted.
    bound: f64,
    interrupted: bool,
}

/// Added to [`Search::cover`] for vertices on the path.
const ON_PATH: u32 = 1 << 31;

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

/// Result of the per-path bound of the rest of a path.
enum Rest {
    /// No chordless extension reaches the goal.
    Dead,
    /// A lower bound of the charge of the rest (exact Dijkstra value, or `≥` the cap).
    Lb(f64),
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

    fn complete(&self, i: usize) -> bool {
        self.paths[i].last() == Some(&self.goals[i])
    }

    /// Adds `v` to path `i`.
    fn push(&mut self, i: usize, v: VertexId) {
        let bit = 1u32 << i;
        for &u in self.units.incidence.row(v as usize) {
            let h = &mut self.hits[i][u as usize];
            *h += 1;
            if *h == 1 {
                let old = self.sig[u as usize];
                self.sig[u as usize] = old | bit;
                self.joint.change(self.units, u as usize, old, old | bit);
                if !self.goal_unit[i][u as usize] {
                    self.units
                        .apply_charges(u as usize, &mut self.vcharge[i], true);
                }
            }
        }
        for &x in self.graph.neighbors(v) {
            self.cover[i][x as usize] += 1;
        }
        self.cover[i][v as usize] += ON_PATH;
        self.paths[i].push(v);
    }

    /// Removes the last vertex of path `i` (exact reverse of [`Search::push`]).
    fn pop(&mut self, i: usize) {
        let bit = 1u32 << i;
        let v = self.paths[i].pop().expect("non-empty path");
        self.cover[i][v as usize] -= ON_PATH;
        for &x in self.graph.neighbors(v) {
            self.cover[i][x as usize] -= 1;
        }
        for &u in self.units.incidence.row(v as usize).iter().rev() {
            let h = &mut self.hits[i][u as usize];
            *h -= 1;
            if *h == 0 {
                let new = self.sig[u as usize];
                let old = new & !bit;
                self.sig[u as usize] = old;
                self.joint.undo(self.units, u as usize, old, new);
                if !self.goal_unit[i][u as usize] {
                    self.units
                        .apply_charges(u as usize, &mut self.vcharge[i], false);
                }
            }
        }
    }

    /// The path the current node extends: the incomplete path with the fewest vertices (lowest
    /// index on ties), so that the paths grow together.
    fn choose(&self) -> Option<usize> {
        (0..self.n)
            .filter(|&i| !self.complete(i))
            .min_by_key(|&i| (self.paths[i].len(), i))
    }

    /// Is appending `v` to path `i` compatible with the canonical order of its class?
    fn canonical(&self, i: usize, v: VertexId) -> bool {
        let t = self.paths[i].len();
        let me = &self.paths[i];
        if let Some(a) = self.class_prev[i] {
            let other = &self.paths[a];
            if other.len() > t && other[..t] == me[..] && other[t] > v {
                return false;
            }
        }
        if let Some(b) = self.class_next[i] {
            let other = &self.paths[b];
            if other.len() > t && other[..t] == me[..] && v > other[t] {
                return false;
            }
        }
        true
    }

    /// `Σ w_u` over the units at path `i`'s goal that it has not met yet.
    fn goal_part(&self, i: usize) -> f64 {
        let g = self.goals[i] as usize;
        self.units
            .incidence
            .row(g)
            .iter()
            .filter(|&&u| self.hits[i][u as usize] == 0)
            .map(|&u| self.units.w[u as usize])
            .sum()
    }

    /// The cheapest charge of a chordless extension of path `i` to its goal, stopping early once
    /// every open label is at least `cap`.
    fn rest(&mut self, i: usize, cap: f64) -> Rest {
        let tip = *self.paths[i].last().expect("non-empty");
        let goal = self.goals[i];
        if tip == goal {
            return Rest::Lb(0.0);
        }
        let cap = if cap.is_finite() {
            (cap * CHARGE_SCALE)
                .ceil()
                .clamp(0.0, u64::MAX as f64 / 2.0) as u64
        } else {
            u64::MAX
        };
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 1;
        }
        let epoch = self.epoch;
        let (cover, vcharge) = (&self.cover[i], &self.vcharge[i]);
        self.heap.clear();
        self.stamp[tip as usize] = epoch;
        self.dist[tip as usize] = 0;
        self.heap.push(Reverse((0, tip)));
        while let Some(Reverse((d, x))) = self.heap.pop() {
            if d > self.dist[x as usize] {
                continue;
            }
            if x == goal || d >= cap {
                return Rest::Lb(d as f64 / CHARGE_SCALE);
            }
            let need = if x == tip { 1 } else { 0 };
            for &y in self.graph.neighbors(x) {
                let yi = y as usize;
                if cover[yi] != need {
                    continue;
                }
                let nd = d.saturating_add(vcharge[yi]);
                if self.stamp[yi] != epoch || nd < self.dist[yi] {
                    self.stamp[yi] = epoch;
                    self.dist[yi] = nd;
                    self.heap.push(Reverse((nd, y)));
                }
            }
        }
        Rest::Dead
    }

    /// `f[T]` (all-survive) then survivor-set probabilities in `self.f`, and `ĥ` of every path.
    fn refresh(&mut self) {
        self.joint
            .all_survive(self.units, &self.sig, self.n, &mut self.f, &mut self.tmp);
        for i in 0..self.n {
            let single = self.f[1 << i];
            self.hhat[i] = (-self.lb[i]).exp().min(single);
        }
        exact_sets(&mut self.f, self.n);
    }

    fn single_log(&self, i: usize) -> f64 {
        // Only valid between all_survive and exact_sets; see `evaluate_child`.
        -self.f[1 << i].ln()
    }

    /// Evaluates the current state as child of a node that extended path `i`: returns
    /// `None` when it is pruned (dead, or bound ≤ best), else the child record. Goal states are
    /// evaluated exactly here.
    fn evaluate_child(&mut self, i: usize, parent_lb: f64) -> Option<Child> {
        let v = *self.paths[i].last().expect("non-empty");
        // Preliminary bound with the parent's bound and the exact prefix + goal traps.
        self.joint
            .all_survive(self.units, &self.sig, self.n, &mut self.f, &mut self.tmp);
        let base = self.single_log(i) + self.goal_part(i);
        self.lb[i] = parent_lb.max(base);
        for j in 0..self.n {
            self.hhat[j] = (-self.lb[j]).exp().min(self.f[1 << j]);
        }
        exact_sets(&mut self.f, self.n);
        if (0..self.n).all(|j| self.complete(j)) {
            // A goal state: the prefixes are the paths, and Σ_{|y| ≥ k} Pr(Y = y) is its value.
            let value: f64 = (0..self.f.len())
                .filter(|&y| (y as u32).count_ones() as usize >= self.k)
                .map(|y| self.f[y])
                .sum();
            if value > self.best {
                let value = self.evaluate_current();
                if value > self.best {
                    self.best = value;
                    self.best_paths = Some(self.paths.clone());
                }
            }
            return None;
        }
        let pre = self.dual.bound(&self.f, &self.hhat, &mut self.tmp);
        if pre <= self.best {
            return None;
        }
        let cap = if self.best > 0.0 {
            self.dual
                .cap(&self.f, &self.hhat, i, self.best, &mut self.tmp)
                - base
        } else {
            f64::INFINITY
        };
        let rest = match self.rest(i, cap) {
            Rest::Dead => return None,
            Rest::Lb(d) => d,
        };
        self.lb[i] = self.lb[i].max(base + rest);
        self.hhat[i] = self.hhat[i].min((-self.lb[i]).exp());
        let bound = self.dual.bound(&self.f, &self.hhat, &mut self.tmp).min(pre);
        if bound <= self.best {
            return None;
        }
        Some(Child {
            vertex: v,
            lb: self.lb[i],
            bound,
        })
    }

    fn evaluate_current(&mut self) -> f64 {
        for i in 0..self.n {
            let f = Arc::new(
                self.model
                    .forbid(self.graph, &self.paths[i], &mut self.scratch),
            );
            self.evaluator.set_path(i, f);
        }
        self.evaluator.survive_k(self.k)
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

    /// Expands the current node: generates, bounds and sorts its children.
    fn expand(&mut self, entered: Option<(usize, f64)>, own_bound: f64) -> Frame {
        let i = self.choose().expect("expand is called on non-goal states");
        let tip = *self.paths[i].last().expect("non-empty");
        let parent_lb = self.lb[i];
        let mut frame = Frame {
            path: i,
            children: Vec::new(),
            next: 0,
            entered,
            bound: own_bound,
            interrupted: false,
        };
        let neighbors: Vec<VertexId> = self.graph.neighbors(tip).to_vec();
        for v in neighbors {
            if self.cover[i][v as usize] != 1 || !self.canonical(i, v) {
                continue;
            }
            if self.out_of_budget() {
                frame.interrupted = true;
                break;
            }
            self.nodes += 1;
            self.push(i, v);
            if let Some(c) = self.evaluate_child(i, parent_lb) {
                frame.children.push(c);
            }
            self.pop(i);
            self.lb[i] = parent_lb;
        }
        frame.children.sort_by(|a, b| {
            b.bound
                .total_cmp(&a.bound)
                .then(a.lb.total_cmp(&b.lb))
                .then(a.vertex.cmp(&b.vertex))
        });
        frame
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

    fn refresh_root(&mut self) {
        self.joint
            .all_survive(self.units, &self.sig, self.n, &mut self.f, &mut self.tmp);
        for i in 0..self.n {
            let base = self.single_log(i) + self.goal_part(i);
            self.lb[i] = match self.rest(i, f64::INFINITY) {
                Rest::Lb(d) => base + d,
                Rest::Dead => f64::INFINITY,
            };
        }
        self.root_lb = self.lb.clone();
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
