//! Path improvement (paper section V.B.3): local search on `Survive_k`.
//!
//! * **Path replacement**: swap one path for the candidate that gives the highest `Survive_k`;
//!   repeat until nothing improves.
//! * **Path shortening**: the best improvement from replacing a subpath `P[a..=b]` by a shortest
//!   path of `G` between its ends (only strictly shorter ones); repeat. Moves that leave every
//!   forbidden set unchanged but shorten a path are taken when nothing raises `Survive_k`.
//! * **Escape**: at a local maximum, reroute a random subpath of a random path through a random
//!   nearby vertex, then shorten again; stop after `T` local maxima and return the best.
//!
//! [`Mode::Joint`] (ksurv's default) also moves every robot on a shared route *as one unit*: the
//! same shortening or replacement applied to the whole group, which the paper's Fig. 5c needs and
//! one-path moves cannot reach. It alternates shortening and replacement (with the current
//! routes as extra candidates, so robots can merge onto one route) until neither improves.
//!
//! # Incrementality
//! Each path keeps a per-trap hit count, so a subpath move's change of forbidden set (traps
//! gained and lost) costs `O(|changed vertices| · |disc|)` and is cached until that path changes.
//! Scoring a move applies that delta to the evaluator's signatures and reverts it: the other
//! paths are never recomputed. Shortest paths are one bounded Dijkstra tree per source vertex,
//! cached for the whole run and shared by every subpath starting there.

use super::paths::dijkstra;
use super::score::ClassScorer;
use crate::eval::exact::ExactEvaluator;
use crate::graph::{Graph, VertexId};
use crate::progress::{Progress, Stage, Ticker, Update};
use crate::traps::{Forbid, ForbidScratch, TrapModel};
use crate::Result;
use rand::Rng;
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;

/// Which local search to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The paper's procedure: one path at a time.
    Paper,
    /// ksurv's default: joint moves of coinciding paths, alternating shortening and replacement.
    Joint,
}

/// Default window of subpath lengths (in path vertices) considered by shortening.
pub const DEFAULT_WINDOW: usize = 24;

/// A candidate path with its forbidden set.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Vertices.
    pub path: Vec<VertexId>,
    /// `Forbid(path)`.
    pub forbid: Arc<Forbid>,
}

#[derive(Debug, Clone)]
struct Slot {
    pair: usize,
    /// Robots on this slot's route (weighted mode; 0 = a free slot, its path unused).
    weight: usize,
    path: Vec<VertexId>,
    /// Fixed models: number of path vertices inside each trap.
    hits: Vec<u32>,
}

#[derive(Debug, Clone)]
struct SubMove {
    a: usize,
    b: usize,
    /// New subpath from `P[a]` to `P[b]`, both included.
    sub: Vec<VertexId>,
    gain: f64,
    change: Change,
}

#[derive(Debug, Clone)]
enum Change {
    Delta { added: Vec<u32>, removed: Vec<u32> },
    Full(Arc<Forbid>),
}

/// A bounded shortest-path tree: sorted `(vertex, dist, parent)`.
#[derive(Debug)]
struct LocalTree {
    limit: f64,
    nodes: Vec<(VertexId, f64, VertexId)>,
}

impl LocalTree {
    fn get(&self, v: VertexId) -> Option<(f64, VertexId)> {
        self.nodes
            .binary_search_by_key(&v, |n| n.0)
            .ok()
            .map(|i| (self.nodes[i].1, self.nodes[i].2))
    }
    fn path(&self, source: VertexId, t: VertexId) -> Vec<VertexId> {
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

/// The local-search state: the n current paths and everything cached about them.
pub struct Improver<'a> {
    g: &'a Graph,
    model: &'a TrapModel,
    k: usize,
    ev: ExactEvaluator<'a>,
    slots: Vec<Slot>,
    candidates: Vec<Vec<Candidate>>,
    trees: HashMap<VertexId, Arc<LocalTree>>,
    moves: HashMap<Vec<VertexId>, Arc<Vec<SubMove>>>,
    window: usize,
    scratch: ForbidScratch,
    dist_buf: Vec<f64>,
    parent_buf: Vec<VertexId>,
    heap: BinaryHeap<(std::cmp::Reverse<u64>, std::cmp::Reverse<VertexId>)>,
    touched: Vec<(u32, u32)>,
    stamp: Vec<u32>,
    epoch: u32,
    value: f64,
    /// Number of `Survive_k` evaluations so far.
    pub evaluations: u64,
    deadline: Option<std::time::Instant>,
    stopped: bool,
    /// Each robot's pair, in robot order (robots are dealt to their pair's slots by weight).
    robot_pair: Vec<usize>,
    /// Slots stand for several robots: transfer and split moves are on.
    weighted: bool,
    /// Fast exact scorer of whole-class moves (uniform fixed models), rebuilt on each commit.
    scorer: Option<ClassScorer>,
    /// Class of each slot in `scorer` (`usize::MAX` for free slots), and slots per class.
    class_of: Vec<usize>,
    class_slots: Vec<usize>,
    /// Where reports go (and who may stop the search), with the stage being reported.
    progress: Option<(&'a dyn Progress, Stage)>,
    ticker: Ticker,
    /// Replacement deltas `(added, removed)` from a current forbidden set to a candidate's,
    /// keyed by the two sets' addresses (the entries hold both, so the addresses stay theirs).
    deltas: HashMap<(usize, usize), Arc<CachedDelta>>,
}

/// A cached replacement delta, with the two forbidden sets it was computed from.
struct CachedDelta {
    _from: Arc<Forbid>,
    _to: Arc<Forbid>,
    added: Vec<u32>,
    removed: Vec<u32>,
}

/// Largest number of route classes for which the fast scorer is built (its tables have
/// `2^classes` entries).
const MAX_SCORER_CLASSES: usize = 20;

fn improves(new: f64, cur: f64) -> bool {
    new > cur && new - cur > 1e-12 * cur
}

impl<'a> Improver<'a> {
    /// Starts from `paths` (slot `i` belongs to pair `pair_of[i]`, one robot per slot), with
    /// each pair's candidates.
    pub fn new(
        g: &'a Graph,
        model: &'a TrapModel,
        k: usize,
        paths: Vec<Vec<VertexId>>,
        pair_of: &[usize],
        candidates: Vec<Vec<Candidate>>,
        window: usize,
    ) -> Result<Self> {
        let slots = paths
            .into_iter()
            .zip(pair_of)
            .map(|(p, &pair)| (pair, 1, p))
            .collect();
        Self::weighted(g, model, k, slots, pair_of, candidates, window)
    }

    /// Starts from weighted slots `(pair, robots, path)`: each slot's route carries that many
    /// robots of its pair, and `robot_pair` lists every robot's pair in robot order (the
    /// weights of a pair's slots must add up to its robots). With any weight other than 1 the
    /// local search also moves robots between routes (transfers) and onto new routes (splits).
    #[allow(clippy::too_many_arguments)]
    pub fn weighted(
        g: &'a Graph,
        model: &'a TrapModel,
        k: usize,
        slots: Vec<(usize, usize, Vec<VertexId>)>,
        robot_pair: &[usize],
        candidates: Vec<Vec<Candidate>>,
        window: usize,
    ) -> Result<Self> {
        let weighted = slots.iter().any(|s| s.1 != 1);
        let weights: Vec<usize> = slots.iter().map(|s| s.1).collect();
        let mut ev = ExactEvaluator::with_weights(model, weights)?;
        let num_traps = match model {
            TrapModel::Fixed(f) if ev.supports_delta() => f.p.len(),
            _ => 0,
        };
        let mut scratch = ForbidScratch::default();
        let mut out = Vec::with_capacity(slots.len());
        for (i, (pair, weight, p)) in slots.into_iter().enumerate() {
            let f = Arc::new(model.forbid(g, &p, &mut scratch));
            ev.set_path(i, f);
            let mut slot = Slot {
                pair,
                weight,
                path: p,
                hits: vec![0; num_traps],
            };
            add_hits(model, &mut slot, 1);
            out.push(slot);
        }
        let value = ev.survive_k(k);
        let mut imp = Improver {
            g,
            model,
            k,
            ev,
            slots: out,
            candidates,
            trees: HashMap::new(),
            moves: HashMap::new(),
            window: window.max(2),
            scratch,
            dist_buf: Vec::new(),
            parent_buf: Vec::new(),
            heap: BinaryHeap::new(),
            touched: Vec::new(),
            stamp: vec![0; num_traps],
            epoch: 0,
            value,
            evaluations: 1,
            deadline: None,
            stopped: false,
            robot_pair: robot_pair.to_vec(),
            weighted,
            scorer: None,
            class_of: Vec::new(),
            class_slots: Vec::new(),
            progress: None,
            ticker: Ticker::new(std::time::Duration::from_millis(100)),
            deltas: HashMap::new(),
        };
        if weighted {
            imp.merge_equal_routes();
        }
        imp.rebuild_scorer();
        Ok(imp)
    }

    /// Stops every further move at `deadline` (the best state so far is kept).
    pub fn set_deadline(&mut self, deadline: Option<std::time::Instant>) {
        self.deadline = deadline;
    }

    /// Did the deadline stop the search?
    pub fn stopped_early(&self) -> bool {
        self.stopped
    }

    /// Reports to `progress` (at most every 100 ms) as `stage`; a `false` answer stops the
    /// search as the deadline does.
    pub fn set_progress(&mut self, progress: &'a dyn Progress, stage: Stage) {
        self.progress = Some((progress, stage));
    }

    fn expired(&mut self) -> bool {
        if !self.stopped
            && self
                .deadline
                .is_some_and(|d| std::time::Instant::now() >= d)
        {
            self.stopped = true;
        }
        if let Some((p, stage)) = self.progress {
            if !self.stopped && self.ticker.due() {
                let update = Update {
                    stage,
                    fraction: None,
                    best: Some(self.value),
                    bound: None,
                    robots: self.robot_pair.len(),
                };
                if !p.update(&update) {
                    self.stopped = true;
                }
            }
        }
        self.stopped
    }

    /// Current `Survive_k`.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// Current paths, one per robot in robot order: each pair's robots are dealt to its slots
    /// in slot order, as many to a slot as its weight.
    pub fn paths(&self) -> Vec<Vec<VertexId>> {
        let mut next: Vec<(usize, usize)> = vec![(0, 0); self.candidates.len()]; // (slot, used)
        self.robot_pair
            .iter()
            .map(|&pair| {
                let (mut s, mut used) = next[pair];
                while self.slots[s].pair != pair || used >= self.slots[s].weight {
                    s += 1;
                    used = 0;
                }
                next[pair] = (s, used + 1);
                self.slots[s].path.clone()
            })
            .collect()
    }

    /// Rebuilds the fast scorer from the current slots (uniform fixed models only).
    fn rebuild_scorer(&mut self) {
        self.scorer = None;
        if !self.delta_mode() {
            return;
        }
        let TrapModel::Fixed(f) = self.model else {
            return;
        };
        let Some(p) = f.uniform_p() else { return };
        let n = self.slots.len();
        self.class_of = vec![usize::MAX; n];
        self.class_slots.clear();
        let mut reps: Vec<usize> = Vec::new();
        let mut mult: Vec<usize> = Vec::new();
        for s in 0..n {
            if self.slots[s].weight == 0 {
                continue;
            }
            let fs = self.ev.forbid(s);
            match reps
                .iter()
                .position(|&r| Arc::ptr_eq(self.ev.forbid(r), fs) || **self.ev.forbid(r) == **fs)
            {
                Some(c) => {
                    self.class_of[s] = c;
                    self.class_slots[c] += 1;
                    mult[c] += self.slots[s].weight;
                }
                None => {
                    self.class_of[s] = reps.len();
                    reps.push(s);
                    self.class_slots.push(1);
                    mult.push(self.slots[s].weight);
                }
            }
        }
        if reps.len() > MAX_SCORER_CLASSES || reps.is_empty() {
            return;
        }
        let lists: Vec<&[u32]> = reps.iter().map(|&r| ids_of(self.ev.forbid(r))).collect();
        self.scorer = Some(ClassScorer::new(p, f.p.len(), &lists, &mult, self.k));
    }

    /// The scorer's class of `unit` when the unit is exactly that class's slots.
    fn whole_class(&self, unit: &[usize]) -> Option<usize> {
        self.scorer.as_ref()?;
        let c = *self.class_of.get(unit[0])?;
        (c != usize::MAX
            && self.class_slots[c] == unit.len()
            && unit.iter().all(|&s| self.class_of[s] == c))
        .then_some(c)
    }

    /// After a committed move: the exact value, and the scorer of the new state.
    fn committed(&mut self) {
        if self.weighted {
            self.merge_equal_routes();
        }
        self.value = self.eval();
        self.rebuild_scorer();
    }

    /// Weighted mode: slots of one pair on the same route become one (the others are freed, and
    /// take the route so that they add no class to the evaluation).
    fn merge_equal_routes(&mut self) {
        let n = self.slots.len();
        for a in 0..n {
            if self.slots[a].weight == 0 {
                continue;
            }
            for b in a + 1..n {
                if self.slots[b].weight > 0
                    && self.slots[b].pair == self.slots[a].pair
                    && self.slots[b].path == self.slots[a].path
                {
                    let w = self.slots[a].weight + self.slots[b].weight;
                    self.set_weight(a, w);
                    self.set_weight(b, 0);
                }
            }
        }
        // Free slots share a route in use, so that their classes collapse.
        let Some(used) = (0..n).find(|&s| self.slots[s].weight > 0) else {
            return;
        };
        for s in 0..n {
            if self.slots[s].weight == 0 && self.slots[s].path != self.slots[used].path {
                let (path, forbid) = (self.slots[used].path.clone(), self.ev.forbid(used).clone());
                self.slots[s].pair = self.slots[used].pair;
                self.set_slot_path(s, path, forbid);
            }
        }
    }

    fn set_weight(&mut self, s: usize, w: usize) {
        self.slots[s].weight = w;
        self.ev.set_weight(s, w);
    }

    fn delta_mode(&self) -> bool {
        self.ev.supports_delta()
    }

    /// Units of moves: one representative slot per distinct path, and in joint mode also each
    /// group of slots sharing a path.
    fn units(&self, mode: Mode) -> Vec<Vec<usize>> {
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for i in 0..self.slots.len() {
            if self.slots[i].weight == 0 {
                continue;
            }
            match groups
                .iter_mut()
                .find(|g| self.slots[g[0]].path == self.slots[i].path)
            {
                Some(g) => g.push(i),
                None => groups.push(vec![i]),
            }
        }
        let mut units: Vec<Vec<usize>> = groups.iter().map(|g| vec![g[0]]).collect();
        if mode == Mode::Joint {
            units.extend(groups.into_iter().filter(|g| g.len() > 1));
        }
        units
    }

    fn eval(&mut self) -> f64 {
        self.evaluations += 1;
        self.ev.survive_k(self.k)
    }

    /// Scores putting `forbid` in every slot of `unit`; restores the slots. With a uniform fixed
    /// model only the symmetric difference with the unit's current set is applied.
    fn score_replace(&mut self, unit: &[usize], forbid: &Arc<Forbid>) -> f64 {
        if self.delta_mode() {
            if let (Forbid::Fixed(cur), Forbid::Fixed(new)) =
                (&**self.ev.forbid(unit[0]), &**forbid)
            {
                let (added, removed) = sorted_difference(new, cur);
                return self.score_change(unit, &Change::Delta { added, removed });
            }
        }
        let old: Vec<Arc<Forbid>> = unit.iter().map(|&s| self.ev.forbid(s).clone()).collect();
        for &s in unit {
            self.ev.set_path(s, forbid.clone());
        }
        let v = self.eval();
        for (&s, f) in unit.iter().zip(old) {
            self.ev.set_path(s, f);
        }
        v
    }

    /// Scores a change of forbidden set applied to every slot of `unit`; restores the slots.
    fn score_change(&mut self, unit: &[usize], change: &Change) -> f64 {
        match change {
            Change::Delta { added, removed } => {
                if added.is_empty() && removed.is_empty() {
                    return self.value;
                }
                if let Some(c) = self.whole_class(unit) {
                    self.evaluations += 1;
                    let scorer = self.scorer.as_ref().expect("whole_class has a scorer");
                    return scorer.score_delta(c, added, removed);
                }
                for &s in unit {
                    self.ev.apply_delta(s, added, removed);
                }
                let v = self.eval();
                for &s in unit {
                    self.ev.apply_delta(s, removed, added);
                    self.ev.clear_dirty(s);
                }
                v
            }
            Change::Full(f) => {
                let f = f.clone();
                self.score_replace(unit, &f)
            }
        }
    }

    fn set_slot_path(&mut self, s: usize, path: Vec<VertexId>, forbid: Arc<Forbid>) {
        add_hits(self.model, &mut self.slots[s], -1);
        self.slots[s].path = path;
        add_hits(self.model, &mut self.slots[s], 1);
        self.ev.set_path(s, forbid);
    }

    fn commit_sub(&mut self, unit: &[usize], m: &SubMove) {
        let old = self.slots[unit[0]].path.clone();
        let mut path = old[..m.a].to_vec();
        path.extend_from_slice(&m.sub);
        path.extend_from_slice(&old[m.b + 1..]);
        let forbid = match &m.change {
            Change::Full(f) => f.clone(),
            Change::Delta { added, removed } => {
                // Invariant: deltas are made only in delta mode, on a uniform fixed model.
                let Forbid::Fixed(cur) = &**self.ev.forbid(unit[0]) else {
                    unreachable!()
                };
                let mut ids: Vec<u32> = cur
                    .iter()
                    .copied()
                    .filter(|t| removed.binary_search(t).is_err())
                    .collect();
                ids.extend_from_slice(added);
                ids.sort_unstable();
                Arc::new(Forbid::Fixed(ids))
            }
        };
        for &s in unit {
            self.set_slot_path(s, path.clone(), forbid.clone());
        }
    }

    /// Bounded Dijkstra tree from `v` covering distances up to `limit` (cached; regrown when a
    /// larger limit is asked for).
    fn tree(&mut self, v: VertexId, limit: f64) -> Arc<LocalTree> {
        if let Some(t) = self.trees.get(&v) {
            if t.limit >= limit {
                return t.clone();
            }
        }
        let limit = self
            .trees
            .get(&v)
            .map_or(limit, |t| limit.max(t.limit * 2.0));
        let g = self.g;
        let n = g.num_vertices();
        if self.dist_buf.len() < n {
            self.dist_buf.resize(n, f64::INFINITY);
            self.parent_buf.resize(n, u32::MAX);
        }
        let mut heap = std::mem::take(&mut self.heap);
        heap.clear();
        let mut settled = Vec::new();
        let mut visited = vec![v];
        self.dist_buf[v as usize] = 0.0;
        self.parent_buf[v as usize] = u32::MAX;
        heap.push((std::cmp::Reverse(0u64), std::cmp::Reverse(v)));
        while let Some((std::cmp::Reverse(db), std::cmp::Reverse(u))) = heap.pop() {
            let d = f64::from_bits(db);
            if d > self.dist_buf[u as usize] {
                continue;
            }
            settled.push((u, d, self.parent_buf[u as usize]));
            for (w, len) in g.edges_of(u) {
                let nd = d + len;
                if nd <= limit + 1e-9 && nd < self.dist_buf[w as usize] {
                    if self.dist_buf[w as usize].is_infinite() {
                        visited.push(w);
                    }
                    self.dist_buf[w as usize] = nd;
                    self.parent_buf[w as usize] = u;
                    heap.push((std::cmp::Reverse(nd.to_bits()), std::cmp::Reverse(w)));
                }
            }
        }
        for &u in &visited {
            self.dist_buf[u as usize] = f64::INFINITY;
        }
        self.heap = heap;
        settled.sort_unstable_by_key(|n| n.0);
        let t = Arc::new(LocalTree {
            limit,
            nodes: settled,
        });
        self.trees.insert(v, t.clone());
        t
    }

    /// All strictly shortening subpath moves of the path in slot `s` (cached per path).
    fn sub_moves(&mut self, s: usize) -> Arc<Vec<SubMove>> {
        if let Some(m) = self.moves.get(&self.slots[s].path) {
            return m.clone();
        }
        let path = self.slots[s].path.clone();
        let l = path.len();
        let mut prefix = vec![0.0; l];
        for i in 1..l {
            prefix[i] = prefix[i - 1] + self.g.edge_length(path[i - 1], path[i]).unwrap_or(0.0);
        }
        let mut out = Vec::new();
        for a in 0..l.saturating_sub(2) {
            let hi = (a + self.window).min(l - 1);
            let limit = prefix[hi] - prefix[a];
            let tree = self.tree(path[a], limit);
            for b in a + 2..=hi {
                let sublen = prefix[b] - prefix[a];
                let Some((d, _)) = tree.get(path[b]) else {
                    continue;
                };
                if d < sublen - 1e-9 {
                    let sub = tree.path(path[a], path[b]);
                    let change = self.change_of(s, &path, a, b, &sub);
                    out.push(SubMove {
                        a,
                        b,
                        sub,
                        gain: sublen - d,
                        change,
                    });
                }
            }
        }
        let out = Arc::new(out);
        if self.moves.len() > 4096 {
            self.moves.clear();
        }
        self.moves.insert(path, out.clone());
        out
    }

    fn change_of(
        &mut self,
        s: usize,
        path: &[VertexId],
        a: usize,
        b: usize,
        sub: &[VertexId],
    ) -> Change {
        if !self.delta_mode() {
            let mut p = path[..a].to_vec();
            p.extend_from_slice(sub);
            p.extend_from_slice(&path[b + 1..]);
            return Change::Full(Arc::new(self.model.forbid(self.g, &p, &mut self.scratch)));
        }
        // Invariant: delta mode (checked above) means a uniform fixed model.
        let TrapModel::Fixed(f) = self.model else {
            unreachable!()
        };
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.iter_mut().for_each(|x| *x = 0);
            self.epoch = 1;
        }
        self.touched.clear();
        let hits = &mut self.slots[s].hits;
        let mut buf = Vec::new();
        for (verts, up) in [
            (&path[a + 1..b], false),
            (&sub[1..(sub.len() - 1).max(1)], true),
        ] {
            for &v in verts {
                for &t in f.traps_at(v, &mut buf) {
                    if self.stamp[t as usize] != self.epoch {
                        self.stamp[t as usize] = self.epoch;
                        self.touched.push((t, hits[t as usize]));
                    }
                    if up {
                        hits[t as usize] += 1
                    } else {
                        hits[t as usize] -= 1
                    }
                }
            }
        }
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for &(t, orig) in &self.touched {
            let now = hits[t as usize];
            if orig > 0 && now == 0 {
                removed.push(t);
            } else if orig == 0 && now > 0 {
                added.push(t);
            }
            hits[t as usize] = orig;
        }
        added.sort_unstable();
        removed.sort_unstable();
        Change::Delta { added, removed }
    }

    /// One best-improvement shortening step over `units`. Returns `true` if a move was made.
    fn shorten_step(&mut self, mode: Mode) -> bool {
        if self.expired() {
            return false;
        }
        let units = self.units(mode);
        // Best by value; among moves that do not raise it, by length gained. Never worse.
        let mut best: Option<(f64, f64, usize, usize)> = None; // (value, gain, unit, move)
        let mut unit_moves = Vec::with_capacity(units.len());
        for (ui, unit) in units.iter().enumerate() {
            if ui > 0 && self.expired() {
                break;
            }
            let moves = self.sub_moves(unit[0]);
            for (mi, m) in moves.iter().enumerate() {
                if mi % 16 == 15 && self.expired() {
                    break;
                }
                let v = self.score_change(unit, &m.change);
                // Equal within rounding counts as equal: shorter then wins.
                if improves(self.value, v) {
                    continue;
                }
                let gain = m.gain * unit.len() as f64;
                let better = match best {
                    None => true,
                    Some((bv, bg, _, _)) => {
                        improves(v, bv) || (!improves(bv, v) && gain > bg + 1e-9)
                    }
                };
                if better {
                    best = Some((v, gain, ui, mi));
                }
            }
            unit_moves.push(moves);
        }
        let Some((_, _, ui, mi)) = best else {
            return false;
        };
        let m = unit_moves[ui][mi].clone();
        self.commit_sub(&units[ui], &m);
        self.committed();
        true
    }

    /// One best-improvement replacement step. In joint mode the current routes are candidates
    /// too. Returns `true` if a move was made.
    fn replace_step(&mut self, mode: Mode) -> bool {
        if self.expired() {
            return false;
        }
        let units = self.units(mode);
        let mut best: Option<(f64, usize, usize, Option<usize>)> = None; // value, unit, cand, from-slot
        for (ui, unit) in units.iter().enumerate() {
            if ui > 0 && self.expired() {
                break;
            }
            let pair = self.slots[unit[0]].pair;
            let cur = self.slots[unit[0]].path.clone();
            let idx: Vec<usize> = (0..self.candidates[pair].len())
                .filter(|&ci| self.candidates[pair][ci].path != cur)
                .collect();
            let values: Vec<f64> = if let Some(c) = self.whole_class(unit) {
                let cur = self.ev.forbid(unit[0]).clone();
                if self.deltas.len() > 1 << 14 {
                    self.deltas.clear();
                }
                self.evaluations += idx.len() as u64;
                let deadline = self.deadline;
                let mut values = Vec::with_capacity(idx.len());
                for &ci in &idx {
                    if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                        break;
                    }
                    let to = &self.candidates[pair][ci].forbid;
                    let key = (Arc::as_ptr(&cur) as usize, Arc::as_ptr(to) as usize);
                    let d = self
                        .deltas
                        .entry(key)
                        .or_insert_with(|| {
                            let (added, removed) = sorted_difference(ids_of(to), ids_of(&cur));
                            Arc::new(CachedDelta {
                                _from: cur.clone(),
                                _to: to.clone(),
                                added,
                                removed,
                            })
                        })
                        .clone();
                    let scorer = self.scorer.as_ref().expect("whole_class has a scorer");
                    values.push(scorer.score_delta(c, &d.added, &d.removed));
                }
                values
            } else if self.delta_mode() {
                self.score_candidates(unit, pair, &idx)
            } else {
                idx.iter()
                    .map(|&ci| {
                        let f = self.candidates[pair][ci].forbid.clone();
                        self.score_replace(unit, &f)
                    })
                    .collect()
            };
            for (&ci, &v) in idx.iter().zip(&values) {
                if improves(v, best.map_or(self.value, |b| b.0)) {
                    best = Some((v, ui, ci, None));
                }
            }
            if mode == Mode::Joint {
                for other in 0..self.slots.len() {
                    if self.slots[other].pair != pair
                        || self.slots[other].path == self.slots[unit[0]].path
                    {
                        continue;
                    }
                    let f = self.ev.forbid(other).clone();
                    let v = self.score_replace(unit, &f);
                    if improves(v, best.map_or(self.value, |b| b.0)) {
                        best = Some((v, ui, 0, Some(other)));
                    }
                }
            }
        }
        let Some((_, ui, ci, from)) = best else {
            return false;
        };
        let unit = &units[ui];
        let (path, forbid) = match from {
            Some(o) => (self.slots[o].path.clone(), self.ev.forbid(o).clone()),
            None => {
                let c = &self.candidates[self.slots[unit[0]].pair][ci];
                (c.path.clone(), c.forbid.clone())
            }
        };
        for &s in unit {
            self.set_slot_path(s, path.clone(), forbid.clone());
        }
        self.committed();
        true
    }

    /// Uniform fixed models: `Survive_k` with each of `pair`'s candidates `idx` put in every
    /// slot of `unit` ([`ExactEvaluator::score_replacements`]).
    fn score_candidates(&mut self, unit: &[usize], pair: usize, idx: &[usize]) -> Vec<f64> {
        let cands: Vec<Arc<Forbid>> = idx
            .iter()
            .map(|&ci| self.candidates[pair][ci].forbid.clone())
            .collect();
        let lists: Vec<&[u32]> = cands.iter().map(|f| ids_of(f)).collect();
        self.evaluations += lists.len() as u64;
        self.ev.score_replacements(unit, &lists, self.k)
    }

    /// Path replacement until no replacement improves.
    pub fn replacement(&mut self, mode: Mode) {
        while self.replace_step(mode) {}
    }

    /// Local search to a local maximum: shortening (paper), or shortening and replacement
    /// alternated (joint).
    pub fn local_search(&mut self, mode: Mode) {
        loop {
            while self.shorten_step(mode) {}
            if mode == Mode::Paper {
                break;
            }
            let mut moved = self.replace_step(mode);
            if self.weighted {
                moved |= self.transfer_step();
                moved |= self.split_step();
            }
            if !moved {
                break;
            }
        }
    }

    /// Weighted mode: the best move of `j` robots from one route to another route of their pair
    /// (`j` in [`amounts`]); a route whose robots all leave frees its slot. Returns `true` if a
    /// move was made.
    fn transfer_step(&mut self) -> bool {
        if self.expired() {
            return false;
        }
        let n = self.slots.len();
        let mut best: Option<(f64, usize, usize, usize)> = None;
        for a in 0..n {
            let wa = self.slots[a].weight;
            if a > 0 && self.expired() {
                break;
            }
            for b in 0..n {
                if a == b
                    || wa == 0
                    || self.slots[b].weight == 0
                    || self.slots[b].pair != self.slots[a].pair
                    || self.slots[b].path == self.slots[a].path
                {
                    continue;
                }
                let wb = self.slots[b].weight;
                // The amounts that bring either route to exactly k robots matter most: below
                // them Survive_k often does not move at all.
                let to_k = [self.k.checked_sub(wb), wa.checked_sub(self.k)];
                for j in amounts(wa, true, &to_k) {
                    let v = self.score_transfer(a, b, j);
                    if improves(v, best.map_or(self.value, |x| x.0)) {
                        best = Some((v, a, b, j));
                    }
                }
            }
        }
        let Some((_, a, b, j)) = best else {
            return false;
        };
        let (wa, wb) = (self.slots[a].weight, self.slots[b].weight);
        self.set_weight(a, wa - j);
        self.set_weight(b, wb + j);
        self.committed();
        true
    }

    /// `Survive_k` after moving `j` robots from slot `a` to slot `b`; restores the weights.
    fn score_transfer(&mut self, a: usize, b: usize, j: usize) -> f64 {
        self.evaluations += 1;
        if let Some(sc) = &self.scorer {
            let (ca, cb) = (self.class_of[a], self.class_of[b]);
            if ca != usize::MAX && cb != usize::MAX {
                let mut mult = sc.mult().to_vec();
                mult[ca] -= j;
                mult[cb] += j;
                return sc.score_mult(&mult);
            }
        }
        let (wa, wb) = (self.slots[a].weight, self.slots[b].weight);
        self.ev.set_weight(a, wa - j);
        self.ev.set_weight(b, wb + j);
        let v = self.ev.survive_k(self.k);
        self.ev.set_weight(a, wa);
        self.ev.set_weight(b, wb);
        v
    }

    /// Weighted mode, with a free slot: the best move of `j` robots from one route onto a
    /// candidate route of their pair that no slot uses. Returns `true` if a move was made.
    fn split_step(&mut self) -> bool {
        if self.expired() {
            return false;
        }
        let n = self.slots.len();
        let Some(free) = (0..n).find(|&s| self.slots[s].weight == 0) else {
            return false;
        };
        let mut best: Option<(f64, usize, usize, usize)> = None; // value, from, j, candidate
        for a in 0..n {
            let wa = self.slots[a].weight;
            if wa < 2 || (a > 0 && self.expired()) {
                continue;
            }
            let pair = self.slots[a].pair;
            let idx: Vec<usize> = (0..self.candidates[pair].len())
                .filter(|&ci| {
                    let p = &self.candidates[pair][ci].path;
                    !self
                        .slots
                        .iter()
                        .any(|s| s.weight > 0 && s.pair == pair && &s.path == p)
                })
                .collect();
            if idx.is_empty() {
                continue;
            }
            let to_k = [Some(self.k), wa.checked_sub(self.k)];
            for j in amounts(wa, false, &to_k) {
                if self.expired() {
                    break;
                }
                self.ev.set_weight(a, wa - j);
                self.ev.set_weight(free, j);
                let values: Vec<f64> = if self.delta_mode() {
                    self.score_candidates(&[free], pair, &idx)
                } else {
                    let old = self.ev.forbid(free).clone();
                    let vs = idx
                        .iter()
                        .map(|&ci| {
                            self.ev
                                .set_path(free, self.candidates[pair][ci].forbid.clone());
                            self.eval()
                        })
                        .collect();
                    self.ev.set_path(free, old);
                    vs
                };
                self.ev.set_weight(a, wa);
                self.ev.set_weight(free, 0);
                for (&ci, &v) in idx.iter().zip(&values) {
                    if improves(v, best.map_or(self.value, |x| x.0)) {
                        best = Some((v, a, j, ci));
                    }
                }
            }
        }
        let Some((_, a, j, ci)) = best else {
            return false;
        };
        let pair = self.slots[a].pair;
        let c = self.candidates[pair][ci].clone();
        self.slots[free].pair = pair;
        self.set_slot_path(free, c.path, c.forbid);
        let wa = self.slots[a].weight;
        self.set_weight(a, wa - j);
        self.set_weight(free, j);
        self.committed();
        true
    }

    /// The escape move: reroute a random subpath of a random path (joint: of a random group)
    /// through a random vertex near its middle.
    pub fn escape<R: Rng>(&mut self, mode: Mode, rng: &mut R) {
        let units = self.units(mode);
        let pick: Vec<&Vec<usize>> = match mode {
            Mode::Paper => units.iter().collect(),
            Mode::Joint => {
                let groups: Vec<&Vec<usize>> = units.iter().filter(|u| u.len() > 1).collect();
                let singles: Vec<&Vec<usize>> = units
                    .iter()
                    .filter(|u| {
                        u.len() == 1 && !units.iter().any(|g| g.len() > 1 && g.contains(&u[0]))
                    })
                    .collect();
                groups.into_iter().chain(singles).collect()
            }
        };
        let unit = pick[rng.random_range(0..pick.len())].clone();
        let path = self.slots[unit[0]].path.clone();
        let l = path.len();
        if l < 2 {
            return;
        }
        let a = rng.random_range(0..l - 1);
        let b = rng.random_range(a + 1..l);
        let mid = path[(a + b) / 2];
        let hops = ((b - a) / 2).max(2);
        let near = nearby(self.g, mid, hops);
        let x = near[rng.random_range(0..near.len())];
        let w = self.g.arc_lengths();
        let (Some(p1), Some(p2)) = (
            // Local detours: Dijkstra stopping at the target (what `shortest_path` runs on small
            // graphs; on big ones its A* would first settle the whole graph from the target).
            dijkstra(self.g, w, path[a], Some(x)).path_to(x),
            dijkstra(self.g, w, x, Some(path[b])).path_to(path[b]),
        ) else {
            return;
        };
        let mut new_path = path[..a].to_vec();
        new_path.extend_from_slice(&p1);
        new_path.extend_from_slice(&p2[1..]);
        new_path.extend_from_slice(&path[b + 1..]);
        let forbid = Arc::new(self.model.forbid(self.g, &new_path, &mut self.scratch));
        for &s in &unit {
            self.set_slot_path(s, new_path.clone(), forbid.clone());
        }
        self.committed();
    }

    /// Algorithm 1's loop: shorten to a local maximum, record it, escape; after `t` local maxima
    /// return the best recorded paths and their value.
    pub fn improve<R: Rng>(
        &mut self,
        mode: Mode,
        t: usize,
        rng: &mut R,
    ) -> (Vec<Vec<VertexId>>, f64) {
        let mut best: Option<(f64, Vec<Vec<VertexId>>)> = None;
        for i in 0..t.max(1) {
            self.local_search(mode);
            if best.as_ref().is_none_or(|b| improves(self.value, b.0)) {
                best = Some((self.value, self.paths()));
            }
            if i + 1 < t.max(1) {
                if self.expired() {
                    break;
                }
                self.escape(mode, rng);
            }
        }
        let (v, p) = best.expect("at least one local maximum");
        (p, v)
    }
}

/// Numbers of robots a transfer or split moves off a route of `w` robots: 1, 2, 4, …, half of
/// them, the `extra` amounts, and (`all`) every one of them; always at least 1 and below `w`
/// unless `all`.
fn amounts(w: usize, all: bool, extra: &[Option<usize>]) -> Vec<usize> {
    let mut v: Vec<usize> = std::iter::successors(Some(1usize), |&j| Some(j * 2))
        .take_while(|&j| j < w)
        .chain([w / 2])
        .chain(all.then_some(w))
        .chain(extra.iter().flatten().copied())
        .filter(|&j| j >= 1 && (j < w || (all && j == w)))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

fn ids_of(f: &Forbid) -> &[u32] {
    match f {
        Forbid::Fixed(v) => v,
        _ => &[],
    }
}

/// `(a \\ b, b \\ a)` of two sorted lists.
fn sorted_difference(a: &[u32], b: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let (mut only_a, mut only_b) = (Vec::new(), Vec::new());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                only_a.push(a[i]);
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                only_b.push(b[j]);
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                i += 1;
                j += 1;
            }
        }
    }
    only_a.extend_from_slice(&a[i..]);
    only_b.extend_from_slice(&b[j..]);
    (only_a, only_b)
}

/// Vertices within `hops` edges of `v` (BFS), in BFS order.
fn nearby(g: &Graph, v: VertexId, hops: usize) -> Vec<VertexId> {
    let mut seen: HashMap<VertexId, usize> = HashMap::new();
    seen.insert(v, 0);
    let mut out = vec![v];
    let mut i = 0;
    while i < out.len() {
        let u = out[i];
        let d = seen[&u];
        if d < hops {
            for &w in g.neighbors(u) {
                if let std::collections::hash_map::Entry::Vacant(e) = seen.entry(w) {
                    e.insert(d + 1);
                    out.push(w);
                }
            }
        }
        i += 1;
    }
    out
}

fn add_hits(model: &TrapModel, slot: &mut Slot, sign: i32) {
    if slot.hits.is_empty() {
        return;
    }
    let TrapModel::Fixed(f) = model else { return };
    let mut buf = Vec::new();
    for &v in &slot.path {
        for &t in f.traps_at(v, &mut buf) {
            if sign > 0 {
                slot.hits[t as usize] += 1
            } else {
                slot.hits[t as usize] -= 1
            }
        }
    }
}
