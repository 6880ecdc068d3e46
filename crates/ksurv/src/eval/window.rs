//! Exact evaluation whose cost follows how the paths interact, not `2^n`.
//!
//! Two paths interact only through a trap that can block both. On real plans a trap's
//! signature (the set of paths it blocks) spans few paths, so once the distinct paths are put in
//! a good order, every signature falls inside a narrow *window* of consecutive paths.
//!
//! # Method
//! The paths (classes of identical paths, with multiplicities `μ`) are swept in order. A class
//! enters the window at its position and leaves it (is *finalised*) once every signature that
//! contains it has been applied; a signature is applied when its last class enters. The state
//! is, for every set `T` of classes in the window and every count `c`,
//! `G[c][T] = Pr(every class of T survives the traps applied so far, and exactly c robots of
//! the finalised classes survive)` — a superset-domain table, in which all traps applied at one
//! step act by one pointwise product:
//!
//! * fixed traps: `G[·][T] *= exp(−Σ_{σ ∩ T ≠ ∅} w_σ)`, from one zeta transform of the step's
//!   signature weights `w_σ = −Σ ln(1 − p)`;
//! * variable traps (exclusive shapes): `G[·][T] *= 1 − Σ_{shapes meeting T} p`;
//! * finalising class `j` of `μ` robots: `G'[c][T] = G[c][T] − G[c][T∪j] + G[c−μ][T∪j]`.
//!
//! At the end `G[c][∅]` is the survivor distribution. With window width `w` and `n` robots the
//! cost is `O(m · 2^w · (w + n))` for `m` classes, and memory `O(2^w · n)`.
//!
//! The order is the best (narrowest, then cheapest) of a few candidates: the given order, the
//! paths sorted along each axis and along the principal direction of their centroids, and a
//! reverse Cuthill–McKee order of the interaction graph.
//!
//! Variable-disc traps reach every path (their radius is unbounded), so their window is always
//! every path: this method does not apply to them.

use crate::traps::{Bound, Forbid, TrapModel};
use std::collections::HashMap;

/// What the sweep applies: traps grouped by signature.
#[derive(Debug, Clone, PartialEq)]
enum Group {
    /// Independent fixed traps with this signature: total `−Σ ln(1 − p)`, and whether one of
    /// them is certain (`p = 1`).
    Fixed { w: f64, certain: bool },
    /// A variable trap: its shapes' class sets (as indices into the group's members) and
    /// probabilities; `count` identical traps.
    Variable {
        shapes: Vec<(Vec<u32>, f64)>,
        count: u32,
    },
}

/// Traps met by the classes, grouped: `(sorted member classes, group)`.
type Groups = Vec<(Vec<u32>, Group)>;

/// A shape's classes and probability.
type Shape = (Vec<u32>, f64);

/// The classes' traps, grouped; `None` for variable-disc models and for sets that are not the
/// model's ([`TrapModel::bind`]).
fn groups(model: &TrapModel, classes: &[&Forbid]) -> Option<Groups> {
    match model.bind(classes.iter().copied()).ok()? {
        Bound::Fixed(f, classes) => {
            let mut pairs: Vec<(u32, u32)> = Vec::new();
            for (c, ids) in classes.iter().enumerate() {
                pairs.extend(ids.iter().map(|&t| (t, c as u32)));
            }
            pairs.sort_unstable();
            let mut by_sig: HashMap<Vec<u32>, (f64, bool)> = HashMap::new();
            let mut order: Vec<Vec<u32>> = Vec::new();
            let mut i = 0;
            while i < pairs.len() {
                let t = pairs[i].0;
                let mut sig = Vec::new();
                while i < pairs.len() && pairs[i].0 == t {
                    sig.push(pairs[i].1);
                    i += 1;
                }
                let p = f.p[t as usize];
                let e = by_sig.entry(sig.clone()).or_insert_with(|| {
                    order.push(sig);
                    (0.0, false)
                });
                if p >= 1.0 {
                    e.1 = true;
                } else {
                    e.0 -= f.log_q[t as usize];
                }
            }
            Some(
                order
                    .into_iter()
                    .map(|sig| {
                        let (w, certain) = by_sig[&sig];
                        (sig, Group::Fixed { w, certain })
                    })
                    .collect(),
            )
        }
        Bound::Variable(v, classes) => {
            let mut pairs: Vec<(u32, u32)> = Vec::new();
            for (c, ids) in classes.iter().enumerate() {
                pairs.extend(ids.iter().map(|&s| (s, c as u32)));
            }
            pairs.sort_unstable();
            // Per trap: its shapes met, each with its classes.
            let mut traps: Vec<(u32, Vec<Shape>)> = Vec::new();
            let mut i = 0;
            while i < pairs.len() {
                let s = pairs[i].0;
                let mut cls = Vec::new();
                while i < pairs.len() && pairs[i].0 == s {
                    cls.push(pairs[i].1);
                    i += 1;
                }
                let t = v.shape_trap[s as usize];
                let p = v.shape_p[s as usize];
                match traps.last_mut() {
                    Some(last) if last.0 == t => last.1.push((cls, p)),
                    _ => traps.push((t, vec![(cls, p)])),
                }
            }
            let mut by_key: HashMap<Vec<(Vec<u32>, u64)>, usize> = HashMap::new();
            let mut out: Groups = Vec::new();
            for (_, shapes) in traps {
                let key: Vec<(Vec<u32>, u64)> = shapes
                    .iter()
                    .map(|(c, p)| (c.clone(), p.to_bits()))
                    .collect();
                if let Some(&g) = by_key.get(&key) {
                    if let Group::Variable { count, .. } = &mut out[g].1 {
                        *count += 1;
                    }
                    continue;
                }
                let mut members: Vec<u32> = shapes.iter().flat_map(|s| s.0.clone()).collect();
                members.sort_unstable();
                members.dedup();
                let local = shapes
                    .iter()
                    .map(|(cls, p)| {
                        let idx = cls
                            .iter()
                            .map(|c| members.binary_search(c).expect("member") as u32)
                            .collect();
                        (idx, *p)
                    })
                    .collect();
                by_key.insert(key, out.len());
                out.push((
                    members,
                    Group::Variable {
                        shapes: local,
                        count: 1,
                    },
                ));
            }
            Some(out)
        }
        Bound::VariableDisc(..) | Bound::Composite(..) => None,
    }
}

/// An order of the classes and what sweeping them in it costs.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Class at each position.
    pub order: Vec<usize>,
    /// Most classes in the window at once.
    pub width: usize,
    /// Estimated work: `Σ_steps 2^width · (width + robots finalised)`.
    pub cost: f64,
    /// The traps grouped by signature, as [`plan_sweep`] found them (so that [`distribution`]
    /// does not group them again).
    groups: Option<Groups>,
}

fn sweep_of(order: Vec<usize>, members: &[Vec<u32>], weights: &[usize]) -> Sweep {
    let m = order.len();
    let mut pos = vec![0usize; m];
    for (i, &c) in order.iter().enumerate() {
        pos[c] = i;
    }
    let mut end: Vec<usize> = pos.clone();
    for g in members {
        let hi = g.iter().map(|&c| pos[c as usize]).max().unwrap_or(0);
        for &c in g {
            end[c as usize] = end[c as usize].max(hi);
        }
    }
    let mut diff = vec![0i64; m + 1];
    for c in 0..m {
        diff[pos[c]] += 1;
        diff[end[c] + 1] -= 1;
    }
    let mut leave = vec![0usize; m];
    for c in 0..m {
        leave[end[c]] += weights[c];
    }
    let (mut active, mut width, mut done, mut cost) = (0i64, 0usize, 0usize, 0.0f64);
    for i in 0..m {
        active += diff[i];
        width = width.max(active as usize);
        cost += 2f64.powi(active as i32) * (active as f64 + done as f64 + 1.0);
        done += leave[i];
    }
    Sweep {
        order,
        width,
        cost,
        groups: None,
    }
}

/// Reverse Cuthill–McKee order of the interaction graph (classes sharing a signature).
fn rcm(m: usize, members: &[Vec<u32>]) -> Vec<usize> {
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); m];
    for g in members {
        // A star from the first member keeps huge signatures from costing |g|² edges; paths in
        // one signature all end up near each other either way.
        if g.len() > 64 {
            for &c in &g[1..] {
                adj[g[0] as usize].push(c);
                adj[c as usize].push(g[0]);
            }
            continue;
        }
        for &a in g {
            for &b in g {
                if a != b {
                    adj[a as usize].push(b);
                }
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    let mut seen = vec![false; m];
    let mut order = Vec::with_capacity(m);
    while order.len() < m {
        // Start each component at a vertex of least degree.
        let start = (0..m)
            .filter(|&c| !seen[c])
            .min_by_key(|&c| (adj[c].len(), c))
            .expect("unseen class");
        seen[start] = true;
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(u) = queue.pop_front() {
            order.push(u);
            let mut next: Vec<usize> = adj[u]
                .iter()
                .map(|&v| v as usize)
                .filter(|&v| !seen[v])
                .collect();
            next.sort_by_key(|&v| (adj[v].len(), v));
            for v in next {
                seen[v] = true;
                queue.push_back(v);
            }
        }
    }
    order.reverse();
    order
}

/// The best sweep among the candidate orders.
fn best_sweep(members: &[Vec<u32>], weights: &[usize], centroids: Option<&[[f64; 2]]>) -> Sweep {
    let m = weights.len();
    let mut orders: Vec<Vec<usize>> = vec![(0..m).collect(), rcm(m, members)];
    if let Some(cs) = centroids {
        let mean = cs
            .iter()
            .fold([0.0, 0.0], |a, c| [a[0] + c[0], a[1] + c[1]]);
        let mean = [mean[0] / m as f64, mean[1] / m as f64];
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for c in cs {
            let (dx, dy) = (c[0] - mean[0], c[1] - mean[1]);
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
        }
        // Principal direction of the centroids, and the one across it.
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        for dir in [
            [1.0, 0.0],
            [0.0, 1.0],
            [angle.cos(), angle.sin()],
            [-angle.sin(), angle.cos()],
        ] {
            let mut o: Vec<usize> = (0..m).collect();
            let key = |c: usize| cs[c][0] * dir[0] + cs[c][1] * dir[1];
            o.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
            orders.push(o);
        }
    }
    orders
        .into_iter()
        .map(|o| sweep_of(o, members, weights))
        .min_by(|a, b| {
            (a.width, a.cost)
                .partial_cmp(&(b.width, b.cost))
                .expect("finite costs")
        })
        .expect("at least one order")
}

/// Plans the sweep of `classes` (distinct forbidden sets with `weights` robots each):
/// `None` when the model has no windowed form (variable-disc) or a set is not the model's.
///
/// `centroids`, one per class, lets the sweep try orders along the map.
pub fn plan_sweep(
    model: &TrapModel,
    classes: &[&Forbid],
    weights: &[usize],
    centroids: Option<&[[f64; 2]]>,
) -> Option<Sweep> {
    let g = groups(model, classes)?;
    let members: Vec<Vec<u32>> = g.iter().map(|(m, _)| m.clone()).collect();
    let mut sweep = best_sweep(&members, weights, centroids);
    sweep.groups = Some(g);
    Some(sweep)
}

/// The exact survivor distribution of `classes` (distinct forbidden sets, `weights[c]` robots on
/// class `c`), swept in `sweep.order`: `d[j] = Pr(exactly j robots survive)`, `j = 0..=Σ
/// weights`. `None` for variable-disc models. `sweep` must come from [`plan_sweep`] on the same
/// model, classes and weights (it carries their grouped traps).
///
/// Complexity: `O(m · 2^w · (w + n))` time and `O(2^w · n)` memory for window width `w`.
///
/// ```
/// use ksurv::eval::window::{distribution, plan_sweep};
/// use ksurv::traps::{FixedTraps, Forbid, TrapModel};
/// // Three paths in a row; trap 0 blocks paths 0 and 1, trap 1 paths 1 and 2 (p = 0.5 each).
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![0], 0.5), (vec![1], 0.5)], 2).unwrap());
/// let fs = [Forbid::Fixed(vec![0]), Forbid::Fixed(vec![0, 1]), Forbid::Fixed(vec![1])];
/// let classes: Vec<&Forbid> = fs.iter().collect();
/// let sweep = plan_sweep(&model, &classes, &[1, 1, 1], None).unwrap();
/// assert_eq!(sweep.width, 2);
/// let d = distribution(&model, &classes, &[1, 1, 1], &sweep).unwrap();
/// for (x, want) in d.iter().zip([0.25, 0.5, 0.0, 0.25]) {
///     assert!((x - want).abs() < 1e-15);
/// }
/// ```
pub fn distribution(
    model: &TrapModel,
    classes: &[&Forbid],
    weights: &[usize],
    sweep: &Sweep,
) -> Option<Vec<f64>> {
    let own;
    let groups = match &sweep.groups {
        Some(g) => g,
        None => {
            own = groups(model, classes)?;
            &own
        }
    };
    let m = classes.len();
    let n: usize = weights.iter().sum();
    let w = sweep.width;
    let size = 1usize << w;
    let full = size - 1;
    let mut pos = vec![0usize; m];
    for (i, &c) in sweep.order.iter().enumerate() {
        pos[c] = i;
    }
    // Groups by the step that applies them; classes by the step that finalises them.
    let mut at_step: Vec<Vec<usize>> = vec![Vec::new(); m];
    let mut end: Vec<usize> = pos.clone();
    for (gi, (mem, _)) in groups.iter().enumerate() {
        let hi = mem.iter().map(|&c| pos[c as usize]).max().unwrap_or(0);
        at_step[hi].push(gi);
        for &c in mem {
            end[c as usize] = end[c as usize].max(hi);
        }
    }
    let mut leaving: Vec<Vec<usize>> = vec![Vec::new(); m];
    for c in 0..m {
        leaving[end[c]].push(c);
    }
    // Two tables: each step reads one and writes the other (rows in parallel).
    let mut g = vec![0.0f64; (n + 1) * size];
    let mut next = vec![0.0f64; (n + 1) * size];
    g[0] = 1.0;
    let mut slot = vec![usize::MAX; m];
    let mut free: Vec<usize> = (0..w).rev().collect();
    let mut done = 0usize; // robots finalised: rows 0..=done are live
    let mut factor = vec![1.0f64; size];
    let mut wsum = vec![0.0f64; size];
    let mut certain = vec![0u32; size];
    for (i, &c) in sweep.order.iter().enumerate() {
        let b = free.pop().expect("the sweep's width bounds the window");
        slot[c] = b;
        let has_factor = !at_step[i].is_empty();
        if has_factor {
            factor.iter_mut().for_each(|x| *x = 1.0);
            wsum.iter_mut().for_each(|x| *x = 0.0);
            certain.iter_mut().for_each(|x| *x = 0);
            let (mut total, mut total_certain, mut any_fixed) = (0.0, 0u32, false);
            for &gi in &at_step[i] {
                let (mem, grp) = &groups[gi];
                let mask_of =
                    |cs: &[u32]| cs.iter().fold(0usize, |a, &c| a | 1 << slot[c as usize]);
                match grp {
                    Group::Fixed { w, certain: cert } => {
                        let s = mask_of(mem);
                        any_fixed = true;
                        wsum[s] += w;
                        total += w;
                        if *cert {
                            certain[s] += 1;
                            total_certain += 1;
                        }
                    }
                    Group::Variable { shapes, count } => {
                        let masks: Vec<(usize, f64)> = shapes
                            .iter()
                            .map(|(idx, p)| {
                                let cs: Vec<u32> = idx.iter().map(|&j| mem[j as usize]).collect();
                                (mask_of(&cs), *p)
                            })
                            .collect();
                        for (t, x) in factor.iter_mut().enumerate() {
                            let hit: f64 = masks
                                .iter()
                                .filter(|(s, _)| s & t != 0)
                                .map(|(_, p)| p)
                                .sum();
                            *x *= (1.0 - hit).max(0.0).powi(*count as i32);
                        }
                    }
                }
            }
            if any_fixed {
                super::exact::zeta_subsets(&mut wsum, w);
                super::exact::zeta_subsets(&mut certain, w);
                for t in 0..size {
                    let miss = full & !t;
                    let l = (total - wsum[miss]).max(0.0);
                    factor[t] *= if total_certain - certain[miss] > 0 {
                        0.0
                    } else {
                        (-l).exp()
                    };
                }
            }
        }
        // One fused pass: the class enters slot b, the step's traps act, and the first class
        // to leave is finalised.
        let first = leaving[i].first().map(|&j| (1usize << slot[j], weights[j]));
        let step = Step {
            size,
            enter: 1 << b,
            factor: has_factor.then_some(&factor[..]),
            leave: first,
        };
        let rows = done + first.map_or(0, |f| f.1) + 1;
        let old = &g[..];
        if rows * size >= 1 << 15 {
            use rayon::prelude::*;
            next.par_chunks_mut(size)
                .take(rows)
                .enumerate()
                .for_each(|(r, out)| step.row(r, out, old));
        } else {
            next.chunks_mut(size)
                .take(rows)
                .enumerate()
                .for_each(|(r, out)| step.row(r, out, old));
        }
        std::mem::swap(&mut g, &mut next);
        if let Some((_, mu)) = first {
            done += mu;
        }
        for &j in leaving[i].iter().skip(1) {
            let bj = 1usize << slot[j];
            let mu = weights[j];
            // Rows above `done` are zero; row r reads row r − μ, never written in this pass
            // (only masks without bit j are written, only masks with it are read).
            for r in (0..=done + mu).rev() {
                for t in 0..size {
                    if t & bj != 0 {
                        continue;
                    }
                    let with = g[r * size + (t | bj)];
                    let shifted = if r >= mu {
                        g[(r - mu) * size + (t | bj)]
                    } else {
                        0.0
                    };
                    g[r * size + t] += shifted - with;
                }
            }
            done += mu;
        }
        for &j in &leaving[i] {
            free.push(slot[j]);
        }
    }
    Some(g.chunks(size).map(|row| row[0].clamp(0.0, 1.0)).collect())
}

/// One step of the sweep, row by row: a class enters the slot `enter`, the step's traps
/// multiply by `factor`, and the class in slot `leave.0` (of `leave.1` robots) is finalised.
struct Step<'a> {
    size: usize,
    enter: usize,
    factor: Option<&'a [f64]>,
    leave: Option<(usize, usize)>,
}

impl Step<'_> {
    /// Row `r` of the new table from the old one (rows past the live ones are zero).
    fn row(&self, r: usize, out: &mut [f64], old: &[f64]) {
        let size = self.size;
        let keep = !self.enter;
        let cur = &old[r * size..(r + 1) * size];
        let f = |t: usize| self.factor.map_or(1.0, |f| f[t]);
        match self.leave {
            None => {
                for (t, o) in out.iter_mut().enumerate() {
                    *o = cur[t & keep] * f(t);
                }
            }
            Some((bit, mu)) => {
                let prev = (r >= mu).then(|| &old[(r - mu) * size..(r - mu + 1) * size]);
                for (t, o) in out.iter_mut().enumerate() {
                    *o = if t & bit != 0 {
                        0.0
                    } else {
                        let tb = t | bit;
                        let shifted = prev.map_or(0.0, |p| p[tb & keep] * f(tb));
                        cur[t & keep] * f(t) - cur[tb & keep] * f(tb) + shifted
                    };
                }
            }
        }
    }
}
