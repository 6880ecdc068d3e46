//! Fast exact scoring of the planner's local moves under a uniform fixed trap model.
//!
//! The planner's moves change one route class (one distinct route and every robot on it) or
//! move robots between routes. Re-running the whole evaluation for each of the thousands of
//! moves it scores would cost `2^n` per move; this module scores a move from what the move
//! leaves unchanged.
//!
//! # Method
//! Let the `m` classes carry multiplicities `μ_c`, and let `f(S) = Pr(every class of S
//! survives) = (1 − p)^{N(S)}`, where `N(S)` counts the traps whose signature (the set of
//! classes they block) meets `S`. With `g(T) = [Σ_{c ∈ T} μ_c ≥ k]` and `ĝ` its Möbius
//! transform over subsets, `Survive_k = Σ_T h(T) g(T) = Σ_S f(S) ĝ(S)`, `h` being the
//! distribution of the surviving set (paper section III, rearranged).
//!
//! * **A change of class `c`'s forbidden set** (traps added, traps removed) leaves `f(S)`
//!   unchanged for `S ∌ c`, and multiplies it by `(1 − p)^{Δ(S)}` for `S ∋ c`, where `Δ(S)` is
//!   the number of added traps whose signature misses `S`, minus the same for removed traps.
//!   A move is scored in `O(|delta| + d · 2^{m−1})` for `d` distinct signatures in the delta
//!   (or a zeta transform over `m − 1` bits when `d` is large), with no exponential.
//! * **A change of multiplicities** (robots moved between routes) leaves `h` unchanged:
//!   `Survive_k = Σ_T h(T) [Σ_{c∈T} μ'_c ≥ k]`, `O(2^m)`.
//!
//! [`ClassScorer::new`] costs `O(Σ|F| + m · 2^m)`; the planner rebuilds it after each move it
//! commits.

use crate::eval::exact::{mobius_supersets, zeta_subsets};

/// Exact `Survive_k` of route classes and of local changes to them (uniform fixed traps).
///
/// ```
/// use ksurv::plan::score::ClassScorer;
/// // Two classes of one robot each, traps {0} and {0, 1}: class 0 meets trap 0, class 1 both.
/// let s = ClassScorer::new(0.5, 2, &[&[0], &[0, 1]], &[1, 1], 1);
/// assert!((s.value() - 0.5).abs() < 1e-15); // trap 0 kills both
/// // Class 1 drops trap 1: it then dies exactly when class 0 does.
/// assert!((s.score_delta(1, &[], &[1]) - 0.5).abs() < 1e-15);
/// // Class 1 drops trap 0 instead: both die only when both traps fire.
/// assert!((s.score_delta(1, &[], &[0]) - 0.75).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct ClassScorer {
    m: usize,
    q: f64,
    k: usize,
    mult: Vec<usize>,
    /// Signature (class mask) of every trap.
    sig: Vec<u32>,
    /// `f(S) · ĝ(S)`.
    fg: Vec<f64>,
    /// Distribution of the surviving class set.
    h: Vec<f64>,
    /// `Σ_{S ∌ c} f(S) ĝ(S)` for each class `c`.
    base: Vec<f64>,
    value: f64,
    /// `Σ_S f(S) ĝ(S)`, unclamped (equal to `value` up to rounding).
    value_raw: f64,
    /// `pow[POW_HALF + x] = (1 − p)^x` for `|x| ≤ POW_HALF`.
    pow: std::sync::Arc<Vec<f64>>,
}

/// Half-width of the power table: deltas of more traps than this use `powi`.
const POW_HALF: i32 = 2048;

type Scratch = (Vec<i32>, Vec<(u32, i32)>);

type PowCache = Option<(u64, std::sync::Arc<Vec<f64>>)>;

thread_local! {
    /// The last power table built on this thread: the planner rebuilds its scorer after every
    /// move it commits, always with the same `q`.
    static POW: std::cell::RefCell<PowCache> = const { std::cell::RefCell::new(None) };
}

/// `(1 − p)^x` for `x` in `−POW_HALF..=POW_HALF`, shared between scorers of the same `q`.
fn pow_table(q: f64) -> std::sync::Arc<Vec<f64>> {
    POW.with(|cache| {
        let mut cache = cache.borrow_mut();
        match &*cache {
            Some((bits, t)) if *bits == q.to_bits() => t.clone(),
            _ => {
                let t = std::sync::Arc::new((-POW_HALF..=POW_HALF).map(|x| q.powi(x)).collect());
                *cache = Some((q.to_bits(), std::sync::Arc::clone(&t)));
                t
            }
        }
    })
}

thread_local! {
    /// Per-thread buffers of [`ClassScorer::score_delta`], so that scoring allocates nothing.
    static SCRATCH: std::cell::RefCell<Scratch> = const {
        std::cell::RefCell::new((Vec::new(), Vec::new()))
    };
}

impl ClassScorer {
    /// Builds the scorer of `m = forbids.len()` classes: class `c` meets the sorted trap ids
    /// `forbids[c]` and carries `mult[c]` robots; traps fire independently with probability `p`
    /// (`0 ≤ p < 1`); `num_traps` bounds the ids.
    ///
    /// Complexity: `O(Σ|forbids| + num_traps + m · 2^m)`.
    pub fn new(
        p: f64,
        num_traps: usize,
        forbids: &[&[u32]],
        mult: &[usize],
        k: usize,
    ) -> ClassScorer {
        let m = forbids.len();
        assert!(
            m <= 24 && mult.len() == m,
            "at most 24 classes, one multiplicity each"
        );
        let size = 1usize << m;
        let mut sig = vec![0u32; num_traps];
        for (c, f) in forbids.iter().enumerate() {
            for &t in *f {
                sig[t as usize] |= 1 << c;
            }
        }
        let mut counts = vec![0i64; size];
        for &s in &sig {
            if s != 0 {
                counts[s as usize] += 1;
            }
        }
        // N(S) = total − #{traps whose signature misses S} = total − ζcounts(¬S).
        zeta_subsets(&mut counts, m);
        let total = counts[size - 1];
        let q = 1.0 - p;
        let mut f: Vec<f64> = (0..size)
            .map(|s| q.powi((total - counts[(size - 1) & !s]) as i32))
            .collect();
        let popw = weighted_popcounts(mult);
        let mut g: Vec<f64> = popw.iter().map(|&w| f64::from(u8::from(w >= k))).collect();
        mobius_subsets(&mut g, m);
        let fg: Vec<f64> = f.iter().zip(&g).map(|(a, b)| a * b).collect();
        let mut base = vec![0.0; m];
        for (s, &x) in fg.iter().enumerate() {
            for (c, b) in base.iter_mut().enumerate() {
                if s >> c & 1 == 0 {
                    *b += x;
                }
            }
        }
        mobius_supersets(&mut f, m);
        let h = f;
        let value = sum_if(&h, &popw, k);
        let pow = pow_table(q);
        let value_raw = fg.iter().sum();
        ClassScorer {
            value_raw,
            pow,
            m,
            q,
            k,
            mult: mult.to_vec(),
            sig,
            fg,
            h,
            base,
            value,
        }
    }

    /// `Survive_k` of the classes as built.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// `Survive_k` after class `c` gains the traps `added` (none of them in its forbidden set)
    /// and loses `removed` (all of them in it), the other classes unchanged.
    ///
    /// Complexity: `O(|added| + |removed| + min(d, m) · 2^{m−1})`, `d` distinct signatures.
    pub fn score_delta(&self, c: usize, added: &[u32], removed: &[u32]) -> f64 {
        if added.is_empty() && removed.is_empty() {
            return self.value;
        }
        SCRATCH.with(|scratch| {
            let (cnt, delta) = &mut *scratch.borrow_mut();
            self.score_delta_in(c, added, removed, cnt, delta)
        })
    }

    fn score_delta_in(
        &self,
        c: usize,
        added: &[u32],
        removed: &[u32],
        cnt: &mut Vec<i32>,
        delta: &mut Vec<(u32, i32)>,
    ) -> f64 {
        let m1 = self.m - 1;
        let low = (1u32 << c) - 1;
        // Signatures without bit c, compressed to m − 1 bits.
        let squeeze = |s: u32| (s & low) | ((s >> 1) & !low);
        // Per-signature counts, gathered in `cnt` (indexed by squeezed signature) and read back
        // through the touched list `delta`: linear in the delta's length.
        let half = 1usize << m1;
        delta.clear();
        cnt.clear();
        cnt.resize(half, 0);
        for (list, d) in [(added, 1), (removed, -1)] {
            for &t in list {
                let s = squeeze(self.sig[t as usize] & !(1 << c));
                if cnt[s as usize] == 0 {
                    delta.push((s, 0));
                }
                cnt[s as usize] += d;
            }
        }
        // A signature whose count returned to zero may be listed twice: the first entry takes
        // the total and clears it, so the second reads zero.
        for e in delta.iter_mut() {
            e.1 = std::mem::take(&mut cnt[e.0 as usize]);
        }
        delta.retain(|e| e.1 != 0);
        // Traps met by no other class shift Δ(S) by the same amount for every S.
        let private: i32 = delta.iter().filter(|e| e.0 == 0).map(|e| e.1).sum();
        delta.retain(|e| e.0 != 0);
        if delta.is_empty() {
            // Σ_{S∋c} f(S) ĝ(S) = value − base[c].
            let q = if private.abs() <= POW_HALF {
                self.pow[(private + POW_HALF) as usize]
            } else {
                self.q.powi(private)
            };
            let shifted = (self.value_raw - self.base[c]) * q;
            return (self.base[c] + shifted).clamp(0.0, 1.0);
        }
        let table = removed.len() as i32 <= POW_HALF && added.len() as i32 <= POW_HALF;
        let pow = |d: i32| {
            if table {
                self.pow[(d + POW_HALF) as usize]
            } else {
                self.q.powi(d)
            }
        };
        let bit = 1usize << c;
        let expand = |r: usize| (r & low as usize) | ((r & !(low as usize)) << 1) | bit;
        let mut sum = self.base[c];
        // cnt[r] = Δ(S) for S = expand(r): one vectorisable pass per signature, or a zeta
        // transform when there are many.
        cnt.clear();
        cnt.resize(half, 0);
        if private != 0 {
            cnt.iter_mut().for_each(|c| *c = private);
        }
        if delta.len() <= m1.max(1) {
            for &(s, x) in delta.iter() {
                let s = s as usize;
                cnt.iter_mut()
                    .enumerate()
                    .for_each(|(r, c)| *c += if s & r == 0 { x } else { 0 });
            }
        } else {
            cnt.iter_mut().for_each(|c| *c = 0);
            for &(s, x) in delta.iter() {
                cnt[(half - 1) & !(s as usize)] += x;
            }
            // cnt[r] = Σ_{σ ∩ r = ∅} a[σ] = Σ_{¬σ ⊇ r} a[σ]: a superset sum over ¬σ.
            zeta_supersets(cnt, m1);
            if private != 0 {
                cnt.iter_mut().for_each(|c| *c += private);
            }
        }
        for (r, &d) in cnt.iter().enumerate() {
            sum += self.fg[expand(r)] * pow(d);
        }
        sum.clamp(0.0, 1.0)
    }

    /// `Survive_k` with the multiplicities `mult` instead (same classes, same routes).
    ///
    /// Complexity: `O(2^m)`.
    pub fn score_mult(&self, mult: &[usize]) -> f64 {
        sum_if(&self.h, &weighted_popcounts(mult), self.k)
    }

    /// The multiplicities the scorer was built with.
    pub fn mult(&self) -> &[usize] {
        &self.mult
    }
}

/// `Σ_{c ∈ T} mult[c]` for every class mask `T`.
fn weighted_popcounts(mult: &[usize]) -> Vec<usize> {
    let mut w = vec![0usize; 1 << mult.len()];
    for t in 1..w.len() {
        let low = t.trailing_zeros() as usize;
        w[t] = w[t & (t - 1)] + mult[low];
    }
    w
}

/// `Σ_T h[T] · [w[T] ≥ k]`, clamped to `[0, 1]`.
fn sum_if(h: &[f64], w: &[usize], k: usize) -> f64 {
    h.iter()
        .zip(w)
        .filter(|(_, &w)| w >= k)
        .map(|(x, _)| x.max(0.0))
        .sum::<f64>()
        .min(1.0)
}

/// In place: `a[S] ← Σ_{T ⊇ S} a[T]` over `m` bits.
fn zeta_supersets(a: &mut [i32], m: usize) {
    for i in 0..m {
        let bit = 1 << i;
        for s in 0..a.len() {
            if s & bit == 0 {
                a[s] += a[s | bit];
            }
        }
    }
}

/// In place: `a[S] ← Σ_{T ⊆ S} (−1)^{|S∖T|} a[T]`.
fn mobius_subsets(a: &mut [f64], m: usize) {
    for i in 0..m {
        let bit = 1 << i;
        for s in 0..a.len() {
            if s & bit != 0 {
                a[s] -= a[s ^ bit];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::exact::ExactEvaluator;
    use crate::traps::{FixedTraps, Forbid, TrapModel};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;

    /// The reference: the general evaluator, rebuilt from scratch.
    fn reference(p: f64, nt: usize, forbids: &[Vec<u32>], mult: &[usize], k: usize) -> f64 {
        let model = TrapModel::Fixed(
            FixedTraps::new((0..nt).map(|t| (vec![t as u32], p)).collect(), nt).unwrap(),
        );
        let mut ev = ExactEvaluator::with_weights(&model, mult.to_vec()).unwrap();
        for (c, f) in forbids.iter().enumerate() {
            ev.set_path(c, Arc::new(Forbid::Fixed(f.clone())));
        }
        ev.survive_k(k)
    }

    fn random_set(rng: &mut ChaCha8Rng, nt: usize) -> Vec<u32> {
        let mut v: Vec<u32> = (0..nt as u32).filter(|_| rng.random_bool(0.3)).collect();
        v.sort_unstable();
        v
    }

    #[test]
    fn deltas_and_multiplicities_match_the_evaluator() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..300 {
            let m = rng.random_range(1..=6);
            let nt = rng.random_range(1..=14);
            let p = [0.1, 0.37, 0.9][case % 3];
            let forbids: Vec<Vec<u32>> = (0..m).map(|_| random_set(&mut rng, nt)).collect();
            let mult: Vec<usize> = (0..m).map(|_| rng.random_range(0..=3)).collect();
            let total: usize = mult.iter().sum();
            let k = rng.random_range(1..=total.max(1) + 1);
            let refs: Vec<&[u32]> = forbids.iter().map(Vec::as_slice).collect();
            let s = ClassScorer::new(p, nt, &refs, &mult, k);
            let want = reference(p, nt, &forbids, &mult, k);
            assert!(
                (s.value() - want).abs() < 1e-12,
                "case {case}: value {} vs {want}; {forbids:?} {mult:?} k={k}",
                s.value()
            );
            let c = rng.random_range(0..m);
            let new = random_set(&mut rng, nt);
            let added: Vec<u32> = new
                .iter()
                .copied()
                .filter(|t| !forbids[c].contains(t))
                .collect();
            let removed: Vec<u32> = forbids[c]
                .iter()
                .copied()
                .filter(|t| !new.contains(t))
                .collect();
            let mut moved = forbids.clone();
            moved[c] = new;
            let want = reference(p, nt, &moved, &mult, k);
            let got = s.score_delta(c, &added, &removed);
            assert!(
                (got - want).abs() < 1e-12,
                "case {case}: delta {got} vs {want}; {forbids:?} -> {moved:?} {mult:?} k={k}"
            );
            let mult2: Vec<usize> = (0..m).map(|_| rng.random_range(0..=3)).collect();
            let want = reference(p, nt, &forbids, &mult2, k);
            let got = s.score_mult(&mult2);
            assert!(
                (got - want).abs() < 1e-12,
                "case {case}: mult {got} vs {want}; {forbids:?} {mult2:?} k={k}"
            );
        }
    }

    #[test]
    fn many_distinct_signatures_use_the_transform() {
        // 5 classes, a delta touching traps of every signature: the zeta branch.
        let m = 5;
        let nt = 1 << m;
        let forbids: Vec<Vec<u32>> = (0..m)
            .map(|c| (0..nt as u32).filter(|t| t >> c & 1 == 1).collect())
            .collect();
        let refs: Vec<&[u32]> = forbids.iter().map(Vec::as_slice).collect();
        let mult = vec![1, 2, 1, 1, 3];
        let s = ClassScorer::new(0.2, nt, &refs, &mult, 3);
        let c = 2;
        let added: Vec<u32> = (0..nt as u32).filter(|t| t >> c & 1 == 0).collect();
        let mut moved = forbids.clone();
        moved[c] = (0..nt as u32).collect();
        let want = reference(0.2, nt, &moved, &mult, 3);
        assert!((s.score_delta(c, &added, &[]) - want).abs() < 1e-12);
    }
}
