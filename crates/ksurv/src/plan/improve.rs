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
//!
//! This module holds the state ([`Improver`]), the scoring of a change and the local-search
//! loops; the moves are in its submodules:
//!
//! * `shorten`: subpath shortening (the cached local trees and the forbidden-set deltas);
//! * `replace`: path replacement and the scoring of candidates;
//! * `weighted`: transfers and splits of weighted slots' robots;
//! * `escape`: the random escape move.

mod escape;
mod replace;
mod shorten;
mod weighted;

use super::paths::{BoundedSearch, LocalTree};
use super::score::ClassScorer;
use crate::eval::exact::ExactEvaluator;
use crate::graph::{Graph, VertexId};
use crate::progress::{Progress, Stage, Ticker, Update};
use crate::traps::{Forbid, ForbidScratch, TrapModel};
use crate::Result;
use rand::Rng;
use replace::CachedDelta;
use shorten::SubMove;
use std::collections::HashMap;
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
    /// Fixed models in delta mode: number of path vertices inside each trap (empty until
    /// [`Improver::slot_hits`] first counts them).
    hits: Vec<u32>,
}

#[derive(Debug, Clone)]
enum Change {
    Delta { added: Vec<u32>, removed: Vec<u32> },
    Full(Arc<Forbid>),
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
    /// Vertices settled in `trees`, and the most they ever held.
    tree_vertices: usize,
    tree_vertices_peak: usize,
    moves: HashMap<Vec<VertexId>, Arc<Vec<SubMove>>>,
    window: usize,
    scratch: ForbidScratch,
    /// The bounded Dijkstra that grows `trees`.
    search: BoundedSearch,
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

/// Most vertices (16 bytes each) the cached shortening trees hold before the cache is emptied:
/// 2^23, 128 MiB. A tree depends only on its source and bound, so a tree computed again is the
/// same tree, and emptying the cache changes no plan.
pub const MAX_TREE_VERTICES: usize = 1 << 23;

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
            // A candidate's or an earlier slot's set when the route is theirs (the same set:
            // a variable-disc set on a big map takes a while).
            let known = candidates
                .get(pair)
                .and_then(|cs| cs.iter().find(|c| c.path == p))
                .map(|c| c.forbid.clone())
                .or_else(|| {
                    (out.iter().position(|s: &Slot| s.path == p)).map(|j| ev.forbid(j).clone())
                });
            let f = known.unwrap_or_else(|| Arc::new(model.forbid(g, &p, &mut scratch)));
            ev.set_path(i, f);
            // Hits are counted when a shortening move first needs them (`slot_hits`): on a big
            // map they cost as much as a forbidden set, and a plan at its deadline needs none.
            out.push(Slot {
                pair,
                weight,
                path: p,
                hits: Vec::new(),
            });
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
            tree_vertices: 0,
            tree_vertices_peak: 0,
            moves: HashMap::new(),
            window: window.max(2),
            scratch,
            search: BoundedSearch::default(),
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

    /// The most vertices the cached shortest-path trees of shortening held at once (the bulk
    /// of the local search's memory; at most [`MAX_TREE_VERTICES`] plus one tree).
    pub fn tree_vertices_peak(&self) -> usize {
        self.tree_vertices_peak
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

    /// Slot `s`'s per-trap hit counts (delta mode), counted from its route on first use.
    fn slot_hits(&mut self, s: usize) -> &mut Vec<u32> {
        if self.slots[s].hits.is_empty() && !self.stamp.is_empty() {
            self.slots[s].hits = vec![0; self.stamp.len()];
            add_hits(self.model, &mut self.slots[s], 1);
        }
        &mut self.slots[s].hits
    }

    fn set_slot_path(&mut self, s: usize, path: Vec<VertexId>, forbid: Arc<Forbid>) {
        add_hits(self.model, &mut self.slots[s], -1);
        self.slots[s].path = path;
        add_hits(self.model, &mut self.slots[s], 1);
        self.ev.set_path(s, forbid);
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

#[cfg(test)]
mod tests {
    use super::sorted_difference;
    use proptest::prelude::*;

    proptest! {
        /// The merge against set differences from the definition.
        #[test]
        fn sorted_difference_is_the_set_differences(
            a in proptest::collection::btree_set(0u32..200, 0..80),
            b in proptest::collection::btree_set(0u32..200, 0..80),
        ) {
            let (va, vb): (Vec<u32>, Vec<u32>) = (a.iter().copied().collect(), b.iter().copied().collect());
            let (only_a, only_b) = sorted_difference(&va, &vb);
            let want_a: Vec<u32> = a.difference(&b).copied().collect();
            let want_b: Vec<u32> = b.difference(&a).copied().collect();
            prop_assert_eq!(&only_a, &want_a, "a = {:?}, b = {:?}", va, vb);
            prop_assert_eq!(&only_b, &want_b, "a = {:?}, b = {:?}", va, vb);
        }
    }
}
