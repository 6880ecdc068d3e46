//! The joint part of the search's bound: the survivor-set distribution of the prefixes'
//! forbidden sets, kept incrementally, and the family of dual bounds
//! `U_v = Σ_i v_i·ĥ_i + E[g_v(Y)]` derived in [`super`]'s module doc.

use super::units::Units;
use crate::eval::exact::{mobius_supersets, zeta_subsets};

/// `Pr(all paths of T survive)` for every set `T` of prefixes, kept up to date as units change
/// signature (the set of paths that meet them).
#[derive(Debug, Clone)]
pub(crate) enum Joint {
    /// Fixed traps: total weight per signature (restored exactly on undo from a log) and the
    /// number of certain (`p = 1`) traps per signature.
    Fixed { w: Vec<f64>, certain: Vec<i64>, log: Vec<(u32, f64)> },
    /// Variable traps: the groups met by some path, as a stack (changes are undone in reverse),
    /// and the number of met units per group.
    Variable { touched: Vec<u32>, count: Vec<u32>, hit: Vec<f64> },
}

impl Joint {
    pub fn new(units: &Units, n: usize) -> Joint {
        let size = 1usize << n;
        match &units.group_range {
            None => Joint::Fixed { w: vec![0.0; size], certain: vec![0; size], log: Vec::new() },
            Some(r) => Joint::Variable { touched: Vec::new(), count: vec![0; r.len() - 1], hit: vec![0.0; size] },
        }
    }

    /// Unit `u`'s signature changes from `old` to `new`.
    pub fn change(&mut self, units: &Units, u: usize, old: u32, new: u32) {
        match self {
            Joint::Fixed { w, certain, log } => {
                let wu = units.w[u];
                if wu == 0.0 {
                } else if wu.is_infinite() {
                    certain[old as usize] -= 1;
                    certain[new as usize] += 1;
                } else {
                    log.push((old, w[old as usize]));
                    log.push((new, w[new as usize]));
                    w[old as usize] -= wu;
                    w[new as usize] += wu;
                }
            }
            Joint::Variable { touched, count, .. } => {
                if old == 0 {
                    let g = units.group_of[u];
                    count[g as usize] += 1;
                    if count[g as usize] == 1 {
                        touched.push(g);
                    }
                }
            }
        }
    }

    /// Undoes [`Joint::change`]`(u, old, new)`; undos must come in reverse order of changes.
    pub fn undo(&mut self, units: &Units, u: usize, old: u32, new: u32) {
        match self {
            Joint::Fixed { w, certain, log } => {
                let wu = units.w[u];
                if wu == 0.0 {
                } else if wu.is_infinite() {
                    certain[old as usize] += 1;
                    certain[new as usize] -= 1;
                } else {
                    for _ in 0..2 {
                        let (i, x) = log.pop().expect("undo log");
                        w[i as usize] = x;
                    }
                }
            }
            Joint::Variable { touched, count, .. } => {
                if old == 0 {
                    let g = units.group_of[u];
                    count[g as usize] -= 1;
                    if count[g as usize] == 0 {
                        let top = touched.pop();
                        debug_assert_eq!(top, Some(g));
                    }
                }
            }
        }
    }

    /// Writes `f[T] = Pr(every prefix in T survives)` for all `T ⊆ [n]`.
    pub fn all_survive(&mut self, units: &Units, sig: &[u32], n: usize, f: &mut [f64], tmp: &mut Vec<f64>) {
        let size = 1usize << n;
        let full = size - 1;
        match self {
            Joint::Fixed { w, certain, .. } => {
                tmp.clear();
                tmp.extend_from_slice(&w[..size]);
                tmp[0] = 0.0;
                let total: f64 = tmp.iter().sum();
                zeta_subsets(tmp, n);
                let mut c: Vec<i64> = certain[..size].to_vec();
                c[0] = 0;
                let ctotal: i64 = c.iter().sum();
                zeta_subsets(&mut c, n);
                for (t, ft) in f.iter_mut().enumerate().take(size) {
                    let comp = full & !t;
                    *ft = if ctotal - c[comp] > 0 { 0.0 } else { (-(total - tmp[comp]).max(0.0)).exp() };
                }
                f[0] = 1.0;
            }
            Joint::Variable { touched, hit, .. } => {
                let range = units.group_range.as_ref().expect("variable units");
                f[..size].iter_mut().for_each(|x| *x = 0.0);
                for &g in touched.iter() {
                    hit[..size].iter_mut().for_each(|x| *x = 0.0);
                    for u in range[g as usize]..range[g as usize + 1] {
                        let s = sig[u as usize] as usize;
                        let p = units.p[u as usize];
                        if s == 0 || p == 0.0 {
                            continue;
                        }
                        for (t, h) in hit.iter_mut().enumerate().take(size) {
                            if t & s != 0 {
                                *h += p;
                            }
                        }
                    }
                    for t in 1..size {
                        f[t] += (-hit[t].min(1.0)).ln_1p();
                    }
                }
                for x in f[..size].iter_mut() {
                    *x = x.exp();
                }
                f[0] = 1.0;
            }
        }
    }
}

/// Turns `f[T] = Pr(all of T survive)` into `f[y] = Pr(survivors are exactly y)` in place.
pub(crate) fn exact_sets(f: &mut [f64], n: usize) {
    mobius_supersets(f, n);
    for x in f.iter_mut() {
        *x = x.max(0.0);
    }
}

/// The family of dual vectors `v` and their tables `g_v(y)` (see the module doc of [`super`]).
#[derive(Debug, Clone)]
pub(crate) struct Dual {
    n: usize,
    size: usize,
    /// `family × n`.
    v: Vec<f64>,
    /// `family × 2^n`.
    g: Vec<f64>,
}

impl Dual {
    /// `{0, 1/k, 1}^n` for `n ≤ 5`; for larger `n` the constant vectors and, for each `i`, the
    /// vectors that differ from a constant one only at `i`.
    pub fn new(n: usize, k: usize) -> Dual {
        let levels: Vec<f64> = if k == 1 { vec![0.0, 1.0] } else { vec![0.0, 1.0 / k as f64, 1.0] };
        let mut family: Vec<Vec<f64>> = Vec::new();
        if n <= 5 {
            let m = levels.len();
            for code in 0..m.pow(n as u32) {
                let mut c = code;
                family.push(
                    (0..n)
                        .map(|_| {
                            let x = levels[c % m];
                            c /= m;
                            x
                        })
                        .collect(),
                );
            }
        } else {
            for &a in &levels {
                family.push(vec![a; n]);
                for i in 0..n {
                    for &b in &levels {
                        if b != a {
                            let mut v = vec![a; n];
                            v[i] = b;
                            family.push(v);
                        }
                    }
                }
            }
        }
        let size = 1usize << n;
        let mut g = Vec::with_capacity(family.len() * size);
        for v in &family {
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
            for y in 0..size {
                if (y as u32).count_ones() < k as u32 {
                    g.push(0.0);
                    continue;
                }
                let sk: f64 = order.iter().filter(|&&i| y >> i & 1 == 1).take(k).map(|&i| v[i]).sum();
                g.push((1.0 - sk).max(0.0));
            }
        }
        Dual { n, size, v: family.concat(), g }
    }

    fn count(&self) -> usize {
        self.v.len() / self.n
    }

    /// `E[g_v(Y)]` and `Σ_{j ≠ skip} v_j ĥ_j` of family member `m`.
    fn parts(&self, m: usize, p_sets: &[f64], hhat: &[f64], skip: usize) -> (f64, f64, f64) {
        let v = &self.v[m * self.n..(m + 1) * self.n];
        let g = &self.g[m * self.size..(m + 1) * self.size];
        let e: f64 = p_sets.iter().zip(g).map(|(p, g)| p * g).sum();
        let lin: f64 = (0..self.n).filter(|&j| j != skip).map(|j| v[j] * hhat[j]).sum();
        (e, lin, if skip < self.n { v[skip] } else { 0.0 })
    }

    /// `min_v U_v`: an upper bound of `Survive_k` of every completion.
    pub fn bound(&self, p_sets: &[f64], hhat: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        for m in 0..self.count() {
            let (e, lin, _) = self.parts(m, p_sets, hhat, usize::MAX);
            best = best.min(e + lin);
        }
        best.min(1.0)
    }

    /// The smallest `L` such that `ĥ_i ≤ e^{−L}` makes the bound `≤ best` (other inputs fixed);
    /// `−∞` when it already is, `+∞` when no `L` suffices.
    pub fn cap(&self, p_sets: &[f64], hhat: &[f64], i: usize, best: f64) -> f64 {
        let mut cap = f64::INFINITY;
        for m in 0..self.count() {
            let (e, lin, vi) = self.parts(m, p_sets, hhat, i);
            let slack = best - e - lin;
            if vi == 0.0 {
                if slack >= 0.0 {
                    return f64::NEG_INFINITY;
                }
            } else if slack > 0.0 {
                cap = cap.min((vi / slack).ln());
            }
        }
        cap
    }
}
