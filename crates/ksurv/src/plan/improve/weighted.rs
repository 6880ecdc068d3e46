//! Weighted slots (a slot's route carries several robots of its pair): merging equal routes,
//! transfers of robots between routes and splits onto new candidate routes.

use super::{improves, Improver};

impl Improver<'_> {
    /// Weighted mode: slots of one pair on the same route become one (the others are freed, and
    /// take the route so that they add no class to the evaluation).
    pub(super) fn merge_equal_routes(&mut self) {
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

    pub(super) fn set_weight(&mut self, s: usize, w: usize) {
        self.slots[s].weight = w;
        self.ev.set_weight(s, w);
    }

    /// Weighted mode: the best move of `j` robots from one route to another route of their pair
    /// (`j` in [`amounts`]); a route whose robots all leave frees its slot. Returns `true` if a
    /// move was made.
    pub(super) fn transfer_step(&mut self) -> bool {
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
    pub(super) fn score_transfer(&mut self, a: usize, b: usize, j: usize) -> f64 {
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
    pub(super) fn split_step(&mut self) -> bool {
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
