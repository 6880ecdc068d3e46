//! Path replacement: swap a path (joint mode: a group of robots on one route) for the pair's
//! candidate, or another current route, that gives the highest `Survive_k`, with the scoring of
//! the candidates (fast class scorer, evaluator batch or one by one).

use super::{ids_of, improves, sorted_difference, Improver, Mode};
use crate::traps::Forbid;
use std::sync::Arc;

/// A cached replacement delta, with the two forbidden sets it was computed from.
pub(super) struct CachedDelta {
    _from: Arc<Forbid>,
    _to: Arc<Forbid>,
    added: Vec<u32>,
    removed: Vec<u32>,
}

impl Improver<'_> {
    /// One best-improvement replacement step. In joint mode the current routes are candidates
    /// too. Returns `true` if a move was made.
    pub(super) fn replace_step(&mut self, mode: Mode) -> bool {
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
    /// slot of `unit` ([`score_replacements`]).
    ///
    /// [`score_replacements`]: crate::eval::exact::ExactEvaluator::score_replacements
    pub(super) fn score_candidates(
        &mut self,
        unit: &[usize],
        pair: usize,
        idx: &[usize],
    ) -> Vec<f64> {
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
}
