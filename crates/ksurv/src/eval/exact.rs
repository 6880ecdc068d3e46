//! Exact survivor distribution, incrementally updatable (paper section III, made fast).
//!
//! # Method
//! Every trap is summarised by its *signature*: the set of paths it blocks (a bitmask). Traps
//! with equal signatures are interchangeable.
//!
//! * **Fixed traps.** With `w(σ) = −Σ_{sig(t)=σ} ln(1 − p_t)`, the probability that every path of
//!   `T` survives is `f(T) = exp(−Σ_{σ ∩ T ≠ ∅} w(σ)) = exp(−(W − ζw(¬T)))`, where `ζ` is the
//!   subset-sum (zeta) transform and `W` the total. Möbius inversion over supersets turns `f`
//!   into `Pr(survivors = T)`, and summing by popcount gives the distribution.
//!   `O(n·2^n + S)` for `S` traps met. Traps with `p = 1` are counted apart (exactly, as integers).
//! * **Variable traps** (explicit and variable-disc): a dynamic program over blocked masks,
//!   applying each trap's outcome distribution, `O(S · 2^n · shapes)`; it is exact and uses only
//!   additions of non-negative numbers.
//!
//! Paths with equal forbidden sets are collapsed into one class with a multiplicity first, so
//! `n` robots on one route cost as much as one.
//!
//! # Incrementality
//! [`ExactEvaluator::set_path`] replaces one path's forbidden set and updates the signature of
//! only the traps that set touches; for uniform fixed models the per-signature weights are
//! integer counts, so the result never depends on the order of updates.

use super::classes::{Blocked, Classes};
pub use super::subsets::{mobius_supersets, zeta_subsets};
use super::MAX_EXACT_PATHS;
use crate::traps::{Composite, FixedTraps, Forbid, TrapModel, VariableDisc, VariableTraps};
use crate::{Error, Result};
use std::collections::HashMap;
use std::sync::Arc;

/// An exact evaluator over `n` path slots, each holding one path's forbidden set.
///
/// ```
/// use ksurv::eval::exact::ExactEvaluator;
/// use ksurv::traps::{FixedTraps, Forbid, TrapModel};
/// use std::sync::Arc;
/// // Two traps, p = 0.5 each; path 0 meets trap 0, path 1 meets both.
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![0], 0.5), (vec![1], 0.5)], 2).unwrap());
/// let mut ev = ExactEvaluator::new(&model, 2).unwrap();
/// ev.set_path(0, Arc::new(Forbid::Fixed(vec![0])));
/// ev.set_path(1, Arc::new(Forbid::Fixed(vec![0, 1])));
/// let d = ev.distribution();
/// assert!((d[2] - 0.25).abs() < 1e-15 && (d[1] - 0.25).abs() < 1e-15 && (d[0] - 0.5).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct ExactEvaluator<'m> {
    model: &'m TrapModel,
    /// The model's variant, with the state the evaluator keeps for it.
    kind: Kind<'m>,
    n: usize,
    forbids: Vec<Arc<Forbid>>,
    hashes: Vec<u64>,
    /// Slots whose signatures were changed by [`ExactEvaluator::apply_delta`] without a matching
    /// forbidden set: never merged with other slots.
    dirty: u32,
    /// Number of robots on each slot's path (1 unless built with [`ExactEvaluator::with_weights`]).
    weights: Vec<usize>,
}

/// The trap model by variant; fixed models carry their traps' signatures.
#[derive(Debug, Clone)]
enum Kind<'m> {
    Fixed(&'m FixedTraps, FixedState),
    Variable(&'m VariableTraps),
    VariableDisc(&'m VariableDisc),
    Composite(&'m Composite),
}

#[derive(Debug, Clone)]
struct FixedState {
    /// Signature (mask of path slots) of every trap.
    sig: Vec<u32>,
    /// For uniform finite p: number of traps with each signature.
    counts: Option<Vec<i64>>,
    /// `−ln(1 − p)` for uniform models.
    unit: f64,
}

impl FixedState {
    /// Sets (`set`) or clears `bit` in the signatures of traps `ids`, keeping the per-signature
    /// counts in step.
    fn move_traps(&mut self, ids: &[u32], bit: u32, set: bool) {
        let moved = |s: u32| if set { s | bit } else { s & !bit };
        match &mut self.counts {
            None => ids
                .iter()
                .for_each(|&t| self.sig[t as usize] = moved(self.sig[t as usize])),
            Some(counts) => {
                // Neighbouring traps mostly share a signature: move the counts once per run of
                // equal signatures, not once per trap.
                let mut run = (0u32, 0i64);
                for &t in ids {
                    let s = self.sig[t as usize];
                    self.sig[t as usize] = moved(s);
                    if s == run.0 {
                        run.1 += 1;
                    } else {
                        counts[run.0 as usize] -= run.1;
                        counts[moved(run.0) as usize] += run.1;
                        run = (s, 1);
                    }
                }
                counts[run.0 as usize] -= run.1;
                counts[moved(run.0) as usize] += run.1;
            }
        }
    }
}

impl<'m> ExactEvaluator<'m> {
    /// An evaluator for `n` paths, all initially empty (meeting no trap).
    ///
    /// Errors when `n` exceeds [`MAX_EXACT_PATHS`].
    pub fn new(model: &'m TrapModel, n: usize) -> Result<Self> {
        Self::with_weights(model, vec![1; n])
    }

    /// An evaluator whose slot `i` stands for `weights[i]` robots on the same path, so that many
    /// robots on few distinct paths are evaluated exactly: the limit applies to the number of
    /// slots (distinct paths), and the distribution has `Σ weights + 1` entries.
    ///
    /// ```
    /// use ksurv::eval::exact::ExactEvaluator;
    /// use ksurv::traps::{FixedTraps, Forbid, TrapModel};
    /// use std::sync::Arc;
    /// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![0], 0.5)], 1).unwrap());
    /// let mut ev = ExactEvaluator::with_weights(&model, vec![10_000]).unwrap();
    /// ev.set_path(0, Arc::new(Forbid::Fixed(vec![0])));
    /// let d = ev.distribution();
    /// assert_eq!((d.len(), d[0], d[10_000]), (10_001, 0.5, 0.5));
    /// ```
    pub fn with_weights(model: &'m TrapModel, weights: Vec<usize>) -> Result<Self> {
        let n = weights.len();
        if n > MAX_EXACT_PATHS {
            return Err(Error::Limit(format!(
                "exact evaluation supports at most {MAX_EXACT_PATHS} paths, got n = {n}; use the monte-carlo method"
            )));
        }
        let empty = Arc::new(model.empty_forbid());
        let kind = match model {
            TrapModel::Fixed(f) => {
                let uniform = f.uniform_p().filter(|&p| p < 1.0);
                Kind::Fixed(
                    f,
                    FixedState {
                        sig: vec![0; f.p.len()],
                        counts: uniform.map(|_| vec![0; 1usize << n]),
                        unit: uniform.map_or(0.0, |p| -(-p).ln_1p()),
                    },
                )
            }
            TrapModel::Variable(v) => Kind::Variable(v),
            TrapModel::VariableDisc(vd) => Kind::VariableDisc(vd),
            TrapModel::Composite(c) => {
                let robots: usize = weights.iter().sum();
                if robots > MAX_EXACT_PATHS {
                    return Err(Error::Limit(format!(
                        "exact evaluation under a composite model supports at most \
                         {MAX_EXACT_PATHS} robots, got {robots}"
                    )));
                }
                Kind::Composite(c)
            }
        };
        let h = hash_forbid(&empty);
        Ok(ExactEvaluator {
            model,
            kind,
            n,
            forbids: vec![empty; n],
            hashes: vec![h; n],
            dirty: 0,
            weights,
        })
    }

    /// Number of robots: the sum of the slots' weights.
    pub fn robots(&self) -> usize {
        self.weights.iter().sum()
    }

    /// Sets the number of robots on slot `i`'s path (0 leaves the slot unused: its path then
    /// counts for no robot). The distribution's length follows the new total.
    pub fn set_weight(&mut self, i: usize, weight: usize) {
        self.weights[i] = weight;
    }

    /// The number of robots on each slot's path.
    pub fn weights(&self) -> &[usize] {
        &self.weights
    }

    /// Number of path slots.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The forbidden set in slot `i`.
    pub fn forbid(&self, i: usize) -> &Arc<Forbid> {
        &self.forbids[i]
    }

    /// Puts a path (its forbidden set) in slot `i`, replacing the previous one.
    ///
    /// Complexity: `O(|old| + |new|)` for fixed models, `O(|new|)` otherwise.
    ///
    /// # Panics
    ///
    /// Like an index, when `i` is not below [`ExactEvaluator::n`] or `forbid` is not a set of
    /// the evaluator's model ([`TrapModel::check`]; sets from [`TrapModel::forbid`] always are).
    pub fn set_path(&mut self, i: usize, forbid: Arc<Forbid>) {
        // The one check of the pairing: every slot holds a set of the model's kind, with ids
        // the model has, so that the distributions read them without checking.
        assert!(
            i < self.n && self.model.check(&forbid).is_ok(),
            "set_path: slot {i} of {} or a forbidden set of another model",
            self.n
        );
        let bit = 1u32 << i;
        if let Kind::Fixed(_, st) = &mut self.kind {
            st.move_traps(self.forbids[i].ids(), bit, false);
            st.move_traps(forbid.ids(), bit, true);
        }
        self.hashes[i] = hash_forbid(&forbid);
        self.forbids[i] = forbid;
        self.dirty &= !bit;
    }

    /// The signatures of a uniform fixed model, whose per-signature counts the delta protocol
    /// moves; `None` for other models ([`ExactEvaluator::supports_delta`]).
    fn counted(&mut self) -> Option<&mut FixedState> {
        match &mut self.kind {
            Kind::Fixed(_, st) if st.counts.is_some() => Some(st),
            _ => None,
        }
    }

    /// Uniform fixed models only: adds and removes traps from slot `i`'s signatures without
    /// building a forbidden set, for scoring a local move. Undo with the arguments swapped,
    /// then [`ExactEvaluator::clear_dirty`]. `added` must be disjoint from the slot's traps and
    /// `removed` contained in them.
    ///
    /// Complexity: `O(|added| + |removed|)`.
    pub(crate) fn apply_delta(&mut self, i: usize, added: &[u32], removed: &[u32]) {
        let bit = 1u32 << i;
        // The planner asks `supports_delta` before it moves traps.
        let st = self
            .counted()
            .expect("apply_delta needs a uniform fixed trap model");
        st.move_traps(removed, bit, false);
        st.move_traps(added, bit, true);
        self.dirty |= bit;
    }

    /// Uniform fixed models: `Survive_k` with each candidate forbidden set (sorted trap ids) put
    /// in every slot of `unit`, without changing the evaluator. The unit's own traps are lifted
    /// out once; each candidate then costs `O(|candidate| + 2^n)` plus one distribution.
    pub(crate) fn score_replacements(
        &mut self,
        unit: &[usize],
        candidates: &[&[u32]],
        k: usize,
    ) -> Vec<f64> {
        let current: Vec<Vec<u32>> = unit
            .iter()
            .map(|&s| self.forbids[s].ids().to_vec())
            .collect();
        for (&s, cur) in unit.iter().zip(&current) {
            self.apply_delta(s, &[], cur);
        }
        let mask: u32 = unit.iter().map(|&s| 1u32 << s).fold(0, |a, b| a | b);
        let mut hist: Vec<i64> = vec![0; 1 << self.n];
        let mut touched: Vec<u32> = Vec::new();
        let mut out = Vec::with_capacity(candidates.len());
        // `apply_delta` above has checked that the model is counted.
        let moved = |ev: &mut Self, hist: &[i64], touched: &[u32], sign: i64| {
            if let Some(FixedState {
                counts: Some(counts),
                ..
            }) = ev.counted()
            {
                for &s in touched {
                    let h = sign * hist[s as usize];
                    counts[s as usize] -= h;
                    counts[(s | mask) as usize] += h;
                }
            }
        };
        for cand in candidates {
            if let Some(st) = self.counted() {
                for &t in *cand {
                    let s = st.sig[t as usize];
                    if hist[s as usize] == 0 {
                        touched.push(s);
                    }
                    hist[s as usize] += 1;
                }
            }
            moved(self, &hist, &touched, 1);
            out.push(super::survive_k(&self.distribution(), k));
            moved(self, &hist, &touched, -1);
            for &s in &touched {
                hist[s as usize] = 0;
            }
            touched.clear();
        }
        for (&s, cur) in unit.iter().zip(&current) {
            self.apply_delta(s, cur, &[]);
            self.clear_dirty(s);
        }
        out
    }

    /// Marks slot `i` clean again after a delta was undone.
    pub(crate) fn clear_dirty(&mut self, i: usize) {
        self.dirty &= !(1u32 << i);
    }

    /// Does this evaluator support the planner's moves of traps between signatures? (Uniform
    /// fixed models with `p < 1`, whose per-signature weights are integer counts.)
    pub fn supports_delta(&self) -> bool {
        matches!(&self.kind, Kind::Fixed(_, st) if st.counts.is_some())
    }

    /// `Pr(P_i)`, the survival of the path in slot `i` alone.
    pub fn survival(&self, i: usize) -> f64 {
        self.model.survival(&self.forbids[i])
    }

    /// The survivor distribution `d[j] = Pr(exactly j paths are not blocked)`, `j = 0..=n`.
    pub fn distribution(&self) -> Vec<f64> {
        let classes = self.classes();
        let mut d = match &self.kind {
            Kind::Fixed(model, st) => self.fixed_distribution(model, st, &classes),
            Kind::Variable(v) => self.variable_distribution(v, &classes),
            Kind::VariableDisc(vd) => self.variable_disc_distribution(vd, &classes),
            Kind::Composite(c) => self.composite_distribution(c, &classes),
        };
        for x in &mut d {
            *x = x.clamp(0.0, 1.0);
        }
        d
    }

    /// `Survive_k` of the current paths.
    pub fn survive_k(&self, k: usize) -> f64 {
        super::survive_k(&self.distribution(), k)
    }

    /// Groups slots with equal forbidden sets: `class[i]` and the multiplicity of each class.
    fn classes(&self) -> Classes {
        let mut class = vec![usize::MAX; self.n];
        let mut mult = Vec::new();
        for i in 0..self.n {
            if class[i] != usize::MAX {
                continue;
            }
            class[i] = mult.len();
            let mut m = self.weights[i];
            let clean = |j: usize| self.dirty >> j & 1 == 0;
            for (j, c) in class.iter_mut().enumerate().skip(i + 1) {
                if clean(i)
                    && clean(j)
                    && *c == usize::MAX
                    && self.hashes[j] == self.hashes[i]
                    && (Arc::ptr_eq(&self.forbids[j], &self.forbids[i])
                        || self.forbids[j] == self.forbids[i])
                {
                    *c = mult.len();
                    m += self.weights[j];
                }
            }
            mult.push(m);
        }
        let collapsed = mult.len() < self.n;
        let weighted = collapsed || self.weights.iter().any(|&w| w != 1);
        Classes {
            class,
            mult,
            collapsed,
            weighted,
        }
    }

    fn fixed_distribution(&self, model: &FixedTraps, st: &FixedState, cl: &Classes) -> Vec<f64> {
        let m = cl.mult.len();
        let size = 1usize << m;
        let mut w = vec![0.0f64; size];
        // Traps with p = 1, counted by signature; allocated only when there is one.
        let mut certain: Vec<i64> = Vec::new();
        match &st.counts {
            Some(counts) => {
                for (s, &c) in counts.iter().enumerate().skip(1) {
                    if c != 0 {
                        w[cl.compress(s as u32)] += c as f64 * st.unit;
                    }
                }
            }
            None => {
                // Visit each met trap once: from the slot of its lowest signature bit.
                for i in 0..self.n {
                    for &t in self.forbids[i].ids() {
                        let s = st.sig[t as usize];
                        if s.trailing_zeros() as usize == i {
                            let p = model.p[t as usize];
                            if p >= 1.0 {
                                certain.resize(size, 0);
                                certain[cl.compress(s)] += 1;
                            } else {
                                w[cl.compress(s)] -= model.log_q[t as usize];
                            }
                        }
                    }
                }
            }
        }
        let full = size - 1;
        zeta_subsets(&mut w, m);
        let total = w[full];
        // f(T) = Pr(all of T survive) = exp(−(W − ζw(¬T))). As ¬T = full − T, reversing the
        // array re-indexes it by the complement, so f is computed in place.
        w.reverse();
        for x in &mut w {
            *x = (-(total - *x).max(0.0)).exp();
        }
        if !certain.is_empty() {
            zeta_subsets(&mut certain, m);
            let total_c = certain[full];
            certain.reverse();
            for (x, &c) in w.iter_mut().zip(&certain) {
                if total_c - c > 0 {
                    *x = 0.0;
                }
            }
        }
        mobius_supersets(&mut w, m);
        cl.by_popcount(&w, self.robots())
    }

    fn variable_distribution(&self, v: &VariableTraps, cl: &Classes) -> Vec<f64> {
        let mut dp = Blocked::new(cl.mult.len());
        let mut outcomes: Vec<(u32, f64)> = Vec::new();
        // Mask of classes meeting each shape that any path meets.
        let mut entries: Vec<(u32, u32)> = Vec::new();
        for (c, &i) in cl.representatives().iter().enumerate() {
            let shapes = self.forbids[i].ids();
            entries.extend(shapes.iter().map(|&s| (s, 1u32 << c)));
        }
        entries.sort_unstable();
        let mut shape_masks: Vec<(u32, u32)> = Vec::new();
        for (s, b) in entries {
            match shape_masks.last_mut() {
                Some(last) if last.0 == s => last.1 |= b,
                _ => shape_masks.push((s, b)),
            }
        }
        // Group by trap; identical traps are applied together, in a deterministic order.
        let mut groups: HashMap<Vec<(u32, u64)>, usize> = HashMap::new();
        let mut order: Vec<Vec<(u32, u64)>> = Vec::new();
        let mut i = 0;
        while i < shape_masks.len() {
            let t = v.shape_trap[shape_masks[i].0 as usize];
            outcomes.clear();
            while i < shape_masks.len() && v.shape_trap[shape_masks[i].0 as usize] == t {
                let (s, mask) = shape_masks[i];
                add_outcome(&mut outcomes, mask, v.shape_p[s as usize]);
                i += 1;
            }
            outcomes.sort_by_key(|o| o.0);
            let key: Vec<(u32, u64)> = outcomes.iter().map(|&(mk, p)| (mk, p.to_bits())).collect();
            let e = groups.entry(key.clone()).or_insert(0);
            if *e == 0 {
                order.push(key);
            }
            *e += 1;
        }
        for key in &order {
            let outs: Vec<(u32, f64)> =
                key.iter().map(|&(mk, p)| (mk, f64::from_bits(p))).collect();
            dp.apply(&outs, groups[key]);
        }
        dp.survivors(cl, self.robots())
    }

    fn variable_disc_distribution(&self, vd: &VariableDisc, cl: &Classes) -> Vec<f64> {
        let m = cl.mult.len();
        let mut dp = Blocked::new(m);
        let mut outcomes: Vec<(u32, f64)> = Vec::new();
        let jmins: Vec<&[u32]> = cl
            .representatives()
            .iter()
            .map(|&i| self.forbids[i].ids())
            .collect();
        let centres = jmins.iter().map(|j| j.len()).max().unwrap_or(0);
        let mut order: Vec<(u32, u32)> = Vec::with_capacity(m);
        for c in 0..centres {
            order.clear();
            order.extend(
                jmins
                    .iter()
                    .enumerate()
                    .filter_map(|(k, j)| Some((*j.get(c)?, 1u32 << k))),
            );
            if order.is_empty() {
                continue;
            }
            order.sort_unstable();
            outcomes.clear();
            let mut mask = 0u32;
            let mut idx = 0;
            while idx < order.len() {
                let j = order[idx].0;
                while idx < order.len() && order[idx].0 == j {
                    mask |= order[idx].1;
                    idx += 1;
                }
                let upper = if idx < order.len() {
                    vd.tail(order[idx].0)
                } else {
                    0.0
                };
                outcomes.push((mask, vd.p * (vd.tail(j) - upper)));
            }
            dp.apply(&outcomes, 1);
        }
        dp.survivors(cl, self.robots())
    }
}

impl ExactEvaluator<'_> {
    /// The lattice transform of [`super::lattice`] over the classes. At most
    /// [`MAX_EXACT_PATHS`] robots (checked when built), so the lattice fits.
    fn composite_distribution(&self, c: &Composite, cl: &Classes) -> Vec<f64> {
        let reps: Vec<&crate::traps::CompositeForbid> = cl
            .representatives()
            .iter()
            .map(|&i| match &*self.forbids[i] {
                Forbid::Composite(f) => &**f,
                _ => unreachable!("set_path checks the model of every set"),
            })
            .collect();
        // More robots than the limit only through `set_weight`: no figure, rather than a wrong one.
        super::lattice::distribution(c, &reps, &cl.mult)
            .unwrap_or_else(|_| vec![f64::NAN; self.robots() + 1])
    }
}

fn add_outcome(outcomes: &mut Vec<(u32, f64)>, mask: u32, p: f64) {
    match outcomes.iter_mut().find(|o| o.0 == mask) {
        Some(o) => o.1 += p,
        None => outcomes.push((mask, p)),
    }
}

/// A cheap fingerprint of a forbidden set: its model, length, and the sums of its ids and of
/// their squares, mixed. It only pre-filters the equality test of the path classes (a collision
/// costs one comparison), and its sums vectorise: hashing had cost more than the signature
/// updates of `set_path`.
fn hash_forbid(f: &Forbid) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let (tag, ids) = match f {
        Forbid::Fixed(v) => (1u64, v),
        Forbid::Variable(v) => (2, v),
        Forbid::VariableDisc(v) => (3, v),
        Forbid::Composite(c) => {
            let parts = c.parts.iter().fold(0u64, |h, f| {
                (h.rotate_left(7) ^ hash_forbid(f)).wrapping_mul(K)
            });
            let ids = c
                .exposure
                .iter()
                .fold(parts, |h, &(id, l)| h.wrapping_add(id as u64 ^ l));
            return (ids ^ c.exposure.len() as u64).wrapping_mul(K);
        }
    };
    let sum = ids.iter().fold(0u64, |a, &x| a.wrapping_add(x as u64));
    let squares = ids
        .iter()
        .fold(0u64, |a, &x| a.wrapping_add(x as u64 * x as u64));
    let mut h = (tag << 32 | ids.len() as u64).wrapping_mul(K);
    for x in [sum, squares] {
        h = (h.rotate_left(5) ^ x).wrapping_mul(K);
    }
    h
}
