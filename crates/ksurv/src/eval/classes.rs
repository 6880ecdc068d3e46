//! Path classes of the exact evaluator: slots with equal forbidden sets merged into one class
//! with a multiplicity, survivor counts by class mask, and the blocked-set dynamic program of
//! the variable models.

/// The evaluator's slots grouped by equal forbidden set.
pub(super) struct Classes {
    /// The class of each slot.
    pub(super) class: Vec<usize>,
    /// The number of robots in each class.
    pub(super) mult: Vec<usize>,
    /// Some slots were merged: slot masks must be compressed to class masks.
    pub(super) collapsed: bool,
    /// Survivor counts need the multiplicities (merged slots or weighted slots).
    pub(super) weighted: bool,
}

impl Classes {
    /// Maps a slot mask to a class mask.
    pub(super) fn compress(&self, s: u32) -> usize {
        if !self.collapsed {
            return s as usize;
        }
        let mut out = 0usize;
        let mut s = s;
        while s != 0 {
            let i = s.trailing_zeros() as usize;
            out |= 1 << self.class[i];
            s &= s - 1;
        }
        out
    }

    pub(super) fn representatives(&self) -> Vec<usize> {
        let mut reps = vec![usize::MAX; self.mult.len()];
        for (i, &c) in self.class.iter().enumerate() {
            if reps[c] == usize::MAX {
                reps[c] = i;
            }
        }
        reps
    }

    /// `d[j] = Σ_{T : Σ_{c∈T} mult(c) = j} h[T]`.
    pub(super) fn by_popcount(&self, h: &[f64], n: usize) -> Vec<f64> {
        let mut d = vec![0.0; n + 1];
        if !self.weighted {
            for (t, &x) in h.iter().enumerate() {
                d[t.count_ones() as usize] += x;
            }
            return d;
        }
        // Weighted popcounts by a DP over masks: w[t] = w[t minus its lowest bit] + mult[low].
        let mut w = vec![0usize; h.len()];
        for t in 1..h.len() {
            w[t] = w[t & (t - 1)] + self.mult[t.trailing_zeros() as usize];
        }
        for (&j, &x) in w.iter().zip(h) {
            d[j] += x;
        }
        d
    }
}

/// The blocked-set distribution of the variable models' dynamic program: `state[b]` is the
/// probability that exactly the classes of mask `b` are blocked.
pub(super) struct Blocked {
    state: Vec<f64>,
    next: Vec<f64>,
}

impl Blocked {
    /// Nothing blocked yet, over `m` classes.
    pub(super) fn new(m: usize) -> Blocked {
        let mut state = vec![0.0f64; 1 << m];
        state[0] = 1.0;
        Blocked {
            next: vec![0.0f64; state.len()],
            state,
        }
    }

    /// Applies `times` independent traps, each blocking the classes of `mask` with
    /// probability `p` for each `(mask, p)` of `outcomes`, and nothing otherwise.
    pub(super) fn apply(&mut self, outcomes: &[(u32, f64)], times: usize) {
        let none = (1.0 - outcomes.iter().map(|o| o.1).sum::<f64>()).max(0.0);
        for _ in 0..times {
            self.next.iter_mut().for_each(|x| *x = 0.0);
            for b in 0..self.state.len() {
                let v = self.state[b];
                if v == 0.0 {
                    continue;
                }
                self.next[b] += v * none;
                for &(mask, p) in outcomes {
                    self.next[b | mask as usize] += v * p;
                }
            }
            std::mem::swap(&mut self.state, &mut self.next);
        }
    }

    /// The survivor distribution of `robots` robots in classes `cl`.
    pub(super) fn survivors(self, cl: &Classes, robots: usize) -> Vec<f64> {
        // state[b] = Pr(blocked classes = b); survivors = complement.
        let full = self.state.len() - 1;
        let mut surv = vec![0.0; self.state.len()];
        for (b, &x) in self.state.iter().enumerate() {
            surv[full & !b] += x;
        }
        cl.by_popcount(&surv, robots)
    }
}
