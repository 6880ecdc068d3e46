//! The search state at one node of [`super::Search`]: pushing and popping path vertices (with
//! the trap, cover and charge bookkeeping), the canonical order of equal robots, and the bounds:
//! the per-path Dijkstra bound of a path's rest, the evaluation of a child and the expansion of
//! a node into its bounded, sorted children.

use super::Search;
use crate::graph::VertexId;
use crate::plan::exact::bound::exact_sets;
use crate::plan::exact::units::CHARGE_SCALE;
use std::cmp::Reverse;
use std::sync::Arc;

#[derive(Debug, Clone, Copy)]
pub(super) struct Child {
    pub(super) vertex: VertexId,
    /// The child's lower bound on `−ln Pr` of the extended path's completion.
    pub(super) lb: f64,
    /// The child's bound on `Survive_k` of its completions.
    pub(super) bound: f64,
}

#[derive(Debug)]
pub(super) struct Frame {
    /// The path the children extend.
    pub(super) path: usize,
    pub(super) children: Vec<Child>,
    pub(super) next: usize,
    /// How the node was entered: `(path, previous lb)`, to undo on leaving.
    pub(super) entered: Option<(usize, f64)>,
    /// The node's own bound, counted as open when its expansion was interrupted.
    pub(super) bound: f64,
    pub(super) interrupted: bool,
}

/// Added to [`Search::cover`] for vertices on the path.
const ON_PATH: u32 = 1 << 31;

/// Result of the per-path bound of the rest of a path.
enum Rest {
    /// No chordless extension reaches the goal.
    Dead,
    /// A lower bound of the charge of the rest (exact Dijkstra value, or `≥` the cap).
    Lb(f64),
}

impl Search<'_> {
    pub(super) fn complete(&self, i: usize) -> bool {
        self.paths[i].last() == Some(&self.goals[i])
    }

    /// Adds `v` to path `i`.
    pub(super) fn push(&mut self, i: usize, v: VertexId) {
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
    pub(super) fn pop(&mut self, i: usize) {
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
    pub(super) fn refresh(&mut self) {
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

    pub(super) fn evaluate_current(&mut self) -> f64 {
        for i in 0..self.n {
            let f = Arc::new(
                self.model
                    .forbid(self.graph, &self.paths[i], &mut self.scratch),
            );
            self.evaluator.set_path(i, f);
        }
        self.evaluator.survive_k(self.k)
    }

    /// Expands the current node: generates, bounds and sorts its children.
    pub(super) fn expand(&mut self, entered: Option<(usize, f64)>, own_bound: f64) -> Frame {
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

    pub(super) fn refresh_root(&mut self) {
        self.joint
            .all_survive(self.units, &self.sig, self.n, &mut self.f, &mut self.tmp);
        for i in 0..self.n {
            let base = self.single_log(i) + self.goal_part(i);
            self.lb[i] = match self.rest(i, f64::INFINITY) {
                Rest::Lb(d) => (base + d).max(self.union_lb[i]),
                Rest::Dead => f64::INFINITY,
            };
        }
        // Children take the larger of their parent's bound and their own, so the union bound
        // reaches every node.
        self.root_lb = self.lb.clone();
    }
}
