//! The joint part of the search's bound: the survivor-set distribution of the prefixes'
//! forbidden sets, kept incrementally, and the family of dual bounds
//! `U_v = Σ_i v_i·ĥ_i + E[g_v(Y)]` derived in [`super`]'s module doc.

use super::units::Units;
use crate::eval::exact::{mobius_supersets, zeta_subsets};

/// `Pr(all paths of T survive)` for every set `T` of prefixes, kept up to date as units change
/// signature (the set of paths that meet them).
#[derive(Debug, Clone)]
pub(crate) struct Joint {
    /// Fixed units: total weight per signature (restored exactly on undo from a log) and the
    /// number of certain (`p = 1`) traps per signature.
    w: Vec<f64>,
    certain: Vec<i64>,
    log: Vec<(u32, f64)>,
    /// Grouped units (variable traps' shapes, soft hazards' rings): the groups met by some
    /// path, as a stack (changes are undone in reverse), and the number of met units per group.
    touched: Vec<u32>,
    count: Vec<u32>,
    hit: Vec<f64>,
    /// Per robot: the lethality of a hazard at its closest approach (scratch).
    lethal: Vec<f64>,
    /// Are there fixed units, grouped units?
    fixed: bool,
    grouped: bool,
}

impl Joint {
    pub fn new(units: &Units<'_>, n: usize) -> Joint {
        let size = 1usize << n;
        let groups = units.group_range.as_ref().map_or(0, |r| r.len() - 1);
        Joint {
            w: vec![0.0; size],
            certain: vec![0; size],
            log: Vec::new(),
            touched: Vec::new(),
            count: vec![0; groups],
            hit: vec![0.0; size],
            lethal: vec![0.0; n],
            fixed: units.fixed > 0,
            grouped: groups > 0,
        }
    }

    /// Unit `u`'s signature changes from `old` to `new`.
    pub fn change(&mut self, units: &Units<'_>, u: usize, old: u32, new: u32) {
        if u < units.fixed {
            let wu = units.w[u];
            if wu == 0.0 {
            } else if wu.is_infinite() {
                self.certain[old as usize] -= 1;
                self.certain[new as usize] += 1;
            } else {
                self.log.push((old, self.w[old as usize]));
                self.log.push((new, self.w[new as usize]));
                self.w[old as usize] -= wu;
                self.w[new as usize] += wu;
            }
        } else if old == 0 {
            let g = units.group_of[u] as usize;
            self.count[g] += 1;
            if self.count[g] == 1 {
                self.touched.push(g as u32);
            }
        }
    }

    /// Undoes [`Joint::change`]`(u, old, new)`; undos must come in reverse order of changes.
    pub fn undo(&mut self, units: &Units<'_>, u: usize, old: u32, new: u32) {
        if u < units.fixed {
            let wu = units.w[u];
            if wu == 0.0 {
            } else if wu.is_infinite() {
                self.certain[old as usize] += 1;
                self.certain[new as usize] -= 1;
            } else {
                for _ in 0..2 {
                    let (i, x) = self.log.pop().expect("undo log");
                    self.w[i as usize] = x;
                }
            }
        } else if old == 0 {
            let g = units.group_of[u] as usize;
            self.count[g] -= 1;
            if self.count[g] == 0 {
                let top = self.touched.pop();
                debug_assert_eq!(top, Some(g as u32));
            }
        }
    }

    /// Writes `f[T] = Pr(every prefix in T survives)` for all `T ⊆ [n]`.
    pub fn all_survive(
        &mut self,
        units: &Units<'_>,
        sig: &[u32],
        n: usize,
        f: &mut [f64],
        tmp: &mut Vec<f64>,
    ) {
        let size = 1usize << n;
        let full = size - 1;
        // `f` holds logs until the end.
        f[..size].iter_mut().for_each(|x| *x = 0.0);
        if self.grouped {
            let range = units.group_range.as_ref().expect("grouped units");
            for &g in self.touched.iter() {
                let units_of = range[g as usize]..range[g as usize + 1];
                match units.hazard.get(g as usize).copied().flatten() {
                    Some(p) => hazard_log(
                        units,
                        units_of,
                        p,
                        sig,
                        n,
                        f,
                        &mut self.hit,
                        &mut self.lethal,
                    ),
                    None => {
                        let hit = &mut self.hit;
                        hit[..size].iter_mut().for_each(|x| *x = 0.0);
                        for u in units_of {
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
                }
            }
        }
        if self.fixed {
            tmp.clear();
            tmp.extend_from_slice(&self.w[..size]);
            tmp[0] = 0.0;
            let total: f64 = tmp.iter().sum();
            zeta_subsets(tmp, n);
            let mut c: Vec<i64> = self.certain[..size].to_vec();
            c[0] = 0;
            let ctotal: i64 = c.iter().sum();
            zeta_subsets(&mut c, n);
            for (t, ft) in f.iter_mut().enumerate().take(size) {
                let comp = full & !t;
                *ft += if ctotal - c[comp] > 0 {
                    f64::NEG_INFINITY
                } else {
                    -(total - tmp[comp]).max(0.0)
                };
            }
        }
        for x in f[..size].iter_mut() {
            *x = x.exp();
        }
        f[0] = 1.0;
    }
}

/// Adds `ln(1 − p + p Π_{i∈T} (1 − ℓ_i))` to `f[T]` for one soft hazard whose rings (innermost
/// first) are `rings`: robot `i`'s `ℓ_i` is that of the innermost ring its prefix meets.
#[allow(clippy::too_many_arguments)]
fn hazard_log(
    units: &Units<'_>,
    rings: std::ops::Range<u32>,
    p: f64,
    sig: &[u32],
    n: usize,
    f: &mut [f64],
    prod: &mut [f64],
    lethal: &mut [f64],
) {
    let mut seen = 0u32;
    lethal[..n].iter_mut().for_each(|l| *l = 0.0);
    for u in rings {
        let mut new = sig[u as usize] & !seen;
        seen |= new;
        while new != 0 {
            lethal[new.trailing_zeros() as usize] = units.lethal[u as usize];
            new &= new - 1;
        }
    }
    if seen == 0 {
        return;
    }
    prod[0] = 1.0;
    for t in 1..1usize << n {
        let low = t.trailing_zeros() as usize;
        prod[t] = prod[t & (t - 1)] * (1.0 - lethal[low]);
        if t as u32 & seen != 0 {
            f[t] += (-(p * (1.0 - prod[t]))).ln_1p();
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

/// The bounds of [`super`]'s module doc: the family of dual vectors `v` with their tables
/// `g_v(y)`, and for `k = 1` under monotone models the Harris bound.
#[derive(Debug, Clone)]
pub(crate) struct Dual {
    n: usize,
    size: usize,
    /// `k = 1` and a model whose survival events are monotone in independent ordered variables.
    harris: bool,
    /// `family × n`.
    v: Vec<f64>,
    /// `family × 2^n`.
    g: Vec<f64>,
}

impl Dual {
    /// `{0, 1/k, 1}^n` for `n ≤ 5`; for larger `n` the constant vectors and, for each `i`, the
    /// vectors that differ from a constant one only at `i`.
    pub fn new(n: usize, k: usize, monotone: bool) -> Dual {
        let levels: Vec<f64> = if k == 1 {
            vec![0.0, 1.0]
        } else {
            vec![0.0, 1.0 / k as f64, 1.0]
        };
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
                let sk: f64 = order
                    .iter()
                    .filter(|&&i| y >> i & 1 == 1)
                    .take(k)
                    .map(|&i| v[i])
                    .sum();
                g.push((1.0 - sk).max(0.0));
            }
        }
        let harris = k == 1 && monotone;
        if harris {
            // Dominated by the Harris bound (module doc).
            family.clear();
            g.clear();
        }
        Dual {
            n,
            size,
            harris,
            v: family.concat(),
            g,
        }
    }

    /// `Pr_A(all paths of I blocked) = Σ_{y ⊆ I} Pr(Y = y)` for every `I`, in `z`.
    fn blocked(&self, p_sets: &[f64], z: &mut Vec<f64>) {
        z.clear();
        z.extend_from_slice(&p_sets[..self.size]);
        zeta_subsets(z, self.n);
    }

    /// `min_I 1 − Π_{i∈I}(1 − ĥ_i) · Pr_A(all of I blocked)`.
    fn harris_bound(&self, z: &[f64], hhat: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        for (set, &zi) in z.iter().enumerate() {
            let prod: f64 = (0..self.n)
                .filter(|&i| set >> i & 1 == 1)
                .map(|i| 1.0 - hhat[i])
                .product();
            best = best.min(1.0 - prod * zi.min(1.0));
        }
        best.max(0.0)
    }

    fn count(&self) -> usize {
        self.v.len() / self.n
    }

    /// `E[g_v(Y)]` and `Σ_{j ≠ skip} v_j ĥ_j` of family member `m`.
    fn parts(&self, m: usize, p_sets: &[f64], hhat: &[f64], skip: usize) -> (f64, f64, f64) {
        let v = &self.v[m * self.n..(m + 1) * self.n];
        let g = &self.g[m * self.size..(m + 1) * self.size];
        let e: f64 = p_sets.iter().zip(g).map(|(p, g)| p * g).sum();
        let lin: f64 = (0..self.n)
            .filter(|&j| j != skip)
            .map(|j| v[j] * hhat[j])
            .sum();
        (e, lin, if skip < self.n { v[skip] } else { 0.0 })
    }

    /// `min_v U_v` (and the Harris bound): an upper bound of `Survive_k` of every completion.
    pub fn bound(&self, p_sets: &[f64], hhat: &[f64], z: &mut Vec<f64>) -> f64 {
        let mut best = f64::INFINITY;
        if self.harris {
            self.blocked(p_sets, z);
            best = self.harris_bound(z, hhat);
        }
        for m in 0..self.count() {
            let (e, lin, _) = self.parts(m, p_sets, hhat, usize::MAX);
            best = best.min(e + lin);
        }
        best.min(1.0)
    }

    /// The smallest `L` such that `ĥ_i ≤ e^{−L}` makes the bound `≤ best` (other inputs fixed);
    /// `−∞` when it already is, `+∞` when no `L` suffices.
    pub fn cap(&self, p_sets: &[f64], hhat: &[f64], i: usize, best: f64, z: &mut Vec<f64>) -> f64 {
        let mut cap = f64::INFINITY;
        if self.harris {
            self.blocked(p_sets, z);
            for (set, &zi) in z.iter().enumerate() {
                let rest: f64 = (0..self.n)
                    .filter(|&j| j != i && set >> j & 1 == 1)
                    .map(|j| 1.0 - hhat[j])
                    .product::<f64>()
                    * zi.min(1.0);
                if set >> i & 1 == 0 {
                    if 1.0 - rest <= best {
                        return f64::NEG_INFINITY;
                    }
                } else if rest > 0.0 {
                    let h = 1.0 - (1.0 - best) / rest;
                    if h > 0.0 {
                        cap = cap.min(-h.ln());
                    }
                }
            }
        }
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
