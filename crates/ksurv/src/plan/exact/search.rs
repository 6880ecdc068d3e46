//! The depth-first branch and bound of [`super`]: search state, child generation, the per-path
//! Dijkstra bound and the certified bound of the unexplored part when a limit stops the search.

use super::bound::{exact_sets, Dual, Joint};
use super::units::Units;
use crate::eval::exact::ExactEvaluator;
use crate::graph::{Graph, VertexId};
use crate::traps::{ForbidScratch, TrapModel};
use crate::Result;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::io::{IsTerminal, Write};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Which incomplete path a node extends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Strategy {
    /// The incomplete path with the fewest vertices (lowest index on ties): paths grow together.
    Shortest,
    /// The incomplete path with the lowest index: path 0 is completed first, then path 1, ...
    Sequential,
}

/// Search settings (from [`super::ExactOptions`]).
#[derive(Debug, Clone)]
pub(crate) struct Settings {
    pub time_limit: Option<Duration>,
    pub node_limit: Option<u64>,
    pub progress: bool,
    pub strategy: Strategy,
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

#[derive(Debug, Clone, Copy, PartialEq)]
struct HeapItem(f64, VertexId);

impl Eq for HeapItem {}

impl PartialOrd for HeapItem {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for HeapItem {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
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
    units: &'a Units,
    n: usize,
    k: usize,
    goals: Vec<VertexId>,
    /// Previous / next robot with the same `(start, goal)`, for the canonical order.
    class_prev: Vec<Option<usize>>,
    class_next: Vec<Option<usize>>,
    paths: Vec<Vec<VertexId>>,
    on: Vec<Vec<bool>>,
    cover: Vec<Vec<u32>>,
    hits: Vec<Vec<u32>>,
    goal_unit: Vec<Vec<bool>>,
    sig: Vec<u32>,
    joint: Joint,
    dual: Dual,
    /// Per path: lower bound on `−ln Pr` of its completion.
    lb: Vec<f64>,
    // Scratch.
    f: Vec<f64>,
    tmp: Vec<f64>,
    hhat: Vec<f64>,
    dist: Vec<f64>,
    charge_of: Vec<f64>,
    stamp: Vec<u32>,
    epoch: u32,
    heap: BinaryHeap<HeapItem>,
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
    progress: bool,
}

impl<'a> Search<'a> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &'a TrapModel,
        graph: &'a Graph,
        units: &'a Units,
        robots: &[(VertexId, VertexId)],
        k: usize,
        incumbent: Option<(Vec<Vec<VertexId>>, f64)>,
        settings: Settings,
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
        let goal_unit = robots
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
        let progress = settings.progress && std::io::stderr().is_terminal();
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
            on: vec![vec![false; nv]; n],
            cover: vec![vec![0; nv]; n],
            hits: vec![vec![0; nu]; n],
            goal_unit,
            sig: vec![0; nu],
            joint: Joint::new(units, n),
            dual: Dual::new(n, k, units.monotone),
            lb: vec![0.0; n],
            f: vec![0.0; 1 << n],
            tmp: Vec::new(),
            hhat: vec![0.0; n],
            dist: vec![0.0; nv],
            charge_of: vec![0.0; nv],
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
            progress,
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
            }
        }
        for &x in self.graph.neighbors(v) {
            self.cover[i][x as usize] += 1;
        }
        self.on[i][v as usize] = true;
        self.paths[i].push(v);
    }

    /// Removes the last vertex of path `i` (exact reverse of [`Search::push`]).
    fn pop(&mut self, i: usize) {
        let bit = 1u32 << i;
        let v = self.paths[i].pop().expect("non-empty path");
        self.on[i][v as usize] = false;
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
            }
        }
    }

    /// The path the current node extends.
    fn choose(&self) -> Option<usize> {
        let open = (0..self.n).filter(|&i| !self.complete(i));
        match self.settings.strategy {
            Strategy::Sequential => open.min(),
            Strategy::Shortest => open.min_by_key(|&i| (self.paths[i].len(), i)),
        }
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

    fn charge(&self, i: usize, v: VertexId) -> f64 {
        let (hits, goal) = (&self.hits[i], &self.goal_unit[i]);
        self.units
            .incidence
            .row(v as usize)
            .iter()
            .filter(|&&u| hits[u as usize] == 0 && !goal[u as usize])
            .map(|&u| self.units.charge[u as usize])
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
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.epoch = 1;
        }
        let epoch = self.epoch;
        self.heap.clear();
        self.stamp[tip as usize] = epoch;
        self.dist[tip as usize] = 0.0;
        self.heap.push(HeapItem(0.0, tip));
        while let Some(HeapItem(d, x)) = self.heap.pop() {
            if d > self.dist[x as usize] {
                continue;
            }
            if x == goal || d >= cap {
                return Rest::Lb(d);
            }
            let need = if x == tip { 1 } else { 0 };
            for &y in self.graph.neighbors(x) {
                let yi = y as usize;
                if self.on[i][yi] || self.cover[i][yi] != need {
                    continue;
                }
                let fresh = self.stamp[yi] != epoch;
                if fresh {
                    self.stamp[yi] = epoch;
                    self.charge_of[yi] = self.charge(i, y);
                    self.dist[yi] = f64::INFINITY;
                }
                let nd = d + self.charge_of[yi];
                if fresh || nd < self.dist[yi] {
                    self.dist[yi] = nd;
                    self.heap.push(HeapItem(nd, y));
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
            if self.on[i][v as usize] || self.cover[i][v as usize] != 1 || !self.canonical(i, v) {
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

    fn report_progress(&mut self, stack: &[Frame], done: bool) {
        if !self.progress {
            return;
        }
        let now = Instant::now();
        if !done && now.duration_since(self.last_progress) < Duration::from_millis(250) {
            return;
        }
        self.last_progress = now;
        let open = self.open_bound(stack).max(self.best);
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r\x1b[Kexact: {} nodes, {:.1} s, best {:.6}, bound {:.6}, gap {:.2e}",
            self.nodes,
            now.duration_since(self.started).as_secs_f64(),
            self.best,
            open,
            (open - self.best).max(0.0)
        );
        if done {
            let _ = writeln!(err);
        }
        let _ = err.flush();
    }

    /// Runs the branch and bound from the root.
    pub fn run(mut self) -> Found {
        // Root.
        self.nodes = 1;
        self.refresh_root();
        let root_bound = {
            self.refresh();
            self.dual.bound(&self.f, &self.hhat, &mut self.tmp)
        };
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
        let root = self.expand(None, root_bound);
        let mut stack = vec![root];
        loop {
            self.report_progress(&stack, false);
            let Some(top) = stack.last_mut() else { break };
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
        }
        let open = if stack.is_empty() {
            None
        } else {
            Some(self.open_bound(&stack))
        };
        self.report_progress(&stack, true);
        self.found(open)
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
