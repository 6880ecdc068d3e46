//! Exact survivor distribution under a composite model: lists of models and soft hazards
//! (docs/FORMATS.md).
//!
//! # Method
//! Robots on one path (a *class* of `w` robots) are exchangeable, so `Pr(all robots of a set
//! survive)` depends only on how many of each class the set holds: a point `u` of the lattice
//! `∏_c [0, w_c]`. A class that meets no soft hazard (every lethality it sees is 1) lives or dies
//! as one, and its axis is `[0, 1]`.
//!
//! * Every independent factor (a fixed trap, a variable trap, a variable-disc centre, a hazard)
//!   multiplies `F(u) = Pr(all of u survive)` by a value that depends only on the classes within
//!   its reach `R`: `1 − p` if any of them is in `u` (fixed), `1 − Σ p_j` over the shapes they
//!   meet (variable), `1 − p + p ∏_{c∈R} (1 − ℓ_c)^{u_c}` (hazard).
//! * `ln F(u) = Σ_factors g_f(u|R_f)`. Factors with equal reach are summed into one table over
//!   `R`'s sub-lattice; each table is turned into its finite differences (the Möbius transform
//!   of a product of chains) and added in; one prefix-sum pass (the zeta transform) then gives
//!   `ln F` everywhere. Factors of value 0 are counted apart, as integers.
//! * Inclusion–exclusion over exchangeable robots: a given set of `t_c` robots per class
//!   survives, and no other, with probability `E(t) = Σ_{u ≥ t} ∏_c (−1)^{u_c−t_c}
//!   C(w_c − t_c, u_c − t_c) F(u)`, one axis at a time, and
//!   `d[j] = Σ_{|t| = j} ∏_c C(w_c, t_c) E(t)`.
//!
//! Cost: `O(Σ_f |sub-lattice(R_f)| + L · Σ_c w_c)` for a lattice of `L = ∏_c (w_c + 1) ≤ 2^n`
//! points, at most [`MAX_LATTICE`].

mod hazards;

use crate::traps::{Composite, CompositeForbid, Forbid, TrapModel};
use crate::{Error, Result};
use hazards::hazard_factors;
use std::collections::BTreeMap;

/// Most lattice points (`∏_c (w_c + 1)`) an exact evaluation may hold: 2^24 (128 MiB).
pub const MAX_LATTICE: usize = 1 << 24;

/// The lattice's axes: for each class with robots, its number of steps and robots per step.
struct Axes {
    /// Steps of each axis (`w` for a soft class, 1 for one that lives or dies as one).
    steps: Vec<usize>,
    /// Robots per step.
    per_step: Vec<usize>,
    /// Index of the class of each axis.
    class: Vec<usize>,
    /// `∏ (steps + 1)` of the axes before each.
    stride: Vec<usize>,
    size: usize,
}

/// The lattice size the classes need, or `None` past [`MAX_LATTICE`].
pub fn lattice_size(classes: &[&CompositeForbid], weights: &[usize]) -> Option<usize> {
    axes(classes, weights).map(|a| a.size)
}

fn axes(classes: &[&CompositeForbid], weights: &[usize]) -> Option<Axes> {
    let mut a = Axes {
        steps: Vec::new(),
        per_step: Vec::new(),
        class: Vec::new(),
        stride: Vec::new(),
        size: 1,
    };
    for (c, (f, &w)) in classes.iter().zip(weights).enumerate() {
        if w == 0 {
            continue;
        }
        let soft = f.exposure.iter().any(|&(_, l)| f64::from_bits(l) < 1.0);
        let steps = if soft { w } else { 1 };
        a.stride.push(a.size);
        a.size = a
            .size
            .checked_mul(steps + 1)
            .filter(|&s| s <= MAX_LATTICE)?;
        a.steps.push(steps);
        a.per_step.push(if soft { 1 } else { w });
        a.class.push(c);
    }
    Some(a)
}

/// One table over the sub-lattice of a reach set: `∏ φ` of its positive factors (as a product
/// `prod`, folded into `log` whenever it leaves `[1e-200, 1e200]`, so that there is one
/// logarithm per point rather than one per factor) and the count of zero factors.
struct Table {
    prod: Vec<f64>,
    log: Vec<f64>,
    zeros: Vec<i32>,
}

impl Table {
    /// `Σ ln φ` at every point: the folded logs plus the log of what is left in `prod`.
    fn into_logs(mut self) -> (Vec<f64>, Vec<i32>) {
        for (l, &p) in self.log.iter_mut().zip(&self.prod) {
            if p != 1.0 {
                *l += p.ln();
            }
        }
        (self.log, self.zeros)
    }
}

/// The sub-lattice of the axes in `mask`: for each of its points, the global index and the
/// digits.
struct Sub {
    axes: Vec<usize>,
    /// Global lattice index of each sub-lattice point.
    global: Vec<usize>,
    /// Digits of each point, `axes.len()` per point.
    digits: Vec<u32>,
    /// Which axes are non-zero at each point (bit `i` = `axes[i]`).
    support: Vec<u32>,
}

fn sub_lattice(ax: &Axes, mask: u32) -> Sub {
    let axes: Vec<usize> = (0..ax.steps.len())
        .filter(|&i| mask >> i & 1 == 1)
        .collect();
    let size: usize = axes.iter().map(|&i| ax.steps[i] + 1).product();
    let mut sub = Sub {
        global: Vec::with_capacity(size),
        digits: Vec::with_capacity(size * axes.len()),
        support: Vec::with_capacity(size),
        axes,
    };
    let mut digit = vec![0u32; sub.axes.len()];
    for _ in 0..size {
        let (mut g, mut s) = (0usize, 0u32);
        for (k, &i) in sub.axes.iter().enumerate() {
            g += digit[k] as usize * ax.stride[i];
            s |= u32::from(digit[k] > 0) << k;
        }
        sub.global.push(g);
        sub.digits.extend_from_slice(&digit);
        sub.support.push(s);
        // Next point, first axis fastest (as the global index).
        for (k, &i) in sub.axes.iter().enumerate() {
            digit[k] += 1;
            if digit[k] as usize <= ax.steps[i] {
                break;
            }
            digit[k] = 0;
        }
    }
    sub
}

/// Adds one factor value `phi` at sub-lattice point `j`.
fn add(t: &mut Table, j: usize, phi: f64) {
    if phi <= 0.0 {
        t.zeros[j] += 1;
    } else {
        scale(t, j, phi.min(1.0));
    }
}

/// Multiplies the product at point `j` by `x > 0`, folding it into the log when it leaves
/// `[1e-200, 1e200]`.
fn scale(t: &mut Table, j: usize, x: f64) {
    let p = &mut t.prod[j];
    *p *= x;
    if !(1e-200..=1e200).contains(p) {
        t.log[j] += p.ln();
        *p = 1.0;
    }
}

/// The factors of every part and hazard, summed into one table per reach set (a mask over
/// axes).
struct Factors<'a> {
    ax: &'a Axes,
    subs: BTreeMap<u32, (Sub, Table)>,
}

impl Factors<'_> {
    fn table(&mut self, mask: u32) -> &mut (Sub, Table) {
        let ax = self.ax;
        self.subs.entry(mask).or_insert_with(|| {
            let sub = sub_lattice(ax, mask);
            let n = sub.global.len();
            (
                sub,
                Table {
                    prod: vec![1.0; n],
                    log: vec![0.0; n],
                    zeros: vec![0; n],
                },
            )
        })
    }

    /// A factor that depends only on which classes of its reach are present: `phi(S)` for the
    /// support `S` (a mask over the reach's own axes, in order).
    fn support_factor(&mut self, mask: u32, phi: impl Fn(u32) -> f64) {
        if mask == 0 {
            return;
        }
        let (sub, t) = self.table(mask);
        let r = sub.axes.len();
        let values: Vec<f64> = (0..1u32 << r).map(&phi).collect();
        for j in 0..sub.global.len() {
            let s = sub.support[j];
            if s != 0 {
                add(t, j, values[s as usize]);
            }
        }
    }
}

/// The survivor distribution of `classes` (forbidden sets of `model`), class `c` holding
/// `weights[c]` robots. `d` has `Σ weights + 1` entries.
///
/// Errors when the lattice would exceed [`MAX_LATTICE`] points.
pub fn distribution(
    model: &Composite,
    classes: &[&CompositeForbid],
    weights: &[usize],
) -> Result<Vec<f64>> {
    let robots: usize = weights.iter().sum();
    let ax = axes(classes, weights).ok_or_else(|| {
        Error::Limit(format!(
            "exact evaluation under soft hazards holds at most {MAX_LATTICE} lattice points \
             (the product of robots + 1 over the distinct paths that soft hazards reach)"
        ))
    })?;
    let m = ax.steps.len();
    let mut fac = Factors {
        ax: &ax,
        subs: BTreeMap::new(),
    };
    let reps: Vec<&CompositeForbid> = ax.class.iter().map(|&c| classes[c]).collect();
    for (part, model) in model.parts.iter().enumerate() {
        part_factors(model, part, &reps, &mut fac);
    }
    hazard_factors(model, &reps, &mut fac);
    // ln F and the zero counts over the whole lattice.
    let mut log = vec![0.0f64; ax.size];
    let mut zeros: Vec<i32> = Vec::new();
    for (sub, t) in fac.subs.into_values() {
        let (mut t_log, mut t_zeros) = t.into_logs();
        differences(&ax, &sub, &mut t_log);
        for (j, &g) in sub.global.iter().enumerate() {
            log[g] += t_log[j];
        }
        if t_zeros.iter().any(|&z| z != 0) {
            differences(&ax, &sub, &mut t_zeros);
            zeros.resize(ax.size, 0);
            for (j, &g) in sub.global.iter().enumerate() {
                zeros[g] += t_zeros[j];
            }
        }
    }
    prefix_sums(&ax, &mut log);
    if !zeros.is_empty() {
        prefix_sums(&ax, &mut zeros);
    }
    let mut f: Vec<f64> = log.iter().map(|&l| l.min(0.0).exp()).collect();
    for (x, &z) in f.iter_mut().zip(&zeros) {
        if z > 0 {
            *x = 0.0;
        }
    }
    for a in 0..m {
        exclude(&ax, a, &mut f);
    }
    // d[j] = Σ_{|t| = j} ∏ C(w, t) E(t).
    let mut d = vec![0.0; robots + 1];
    let mut digit = vec![0usize; m];
    for &e in &f {
        let (mut j, mut mult) = (0usize, 1.0f64);
        for a in 0..m {
            j += digit[a] * ax.per_step[a];
            mult *= binomial(ax.steps[a], digit[a]);
        }
        d[j] += mult * e;
        for a in 0..m {
            digit[a] += 1;
            if digit[a] <= ax.steps[a] {
                break;
            }
            digit[a] = 0;
        }
    }
    // Robots of classes left out (none) and every class absent: d[0] gets what is left.
    for x in &mut d {
        *x = x.clamp(0.0, 1.0);
    }
    Ok(d)
}

/// The factors of one classic part (`part` of each set of `reps`).
fn part_factors(model: &TrapModel, part: usize, reps: &[&CompositeForbid], fac: &mut Factors) {
    let sets: Vec<&Forbid> = reps.iter().map(|f| &f.parts[part]).collect();
    match model {
        TrapModel::Fixed(f) => {
            // Each class's traps as if it met them alone (kept with its set), then a
            // correction for the traps several classes meet: counted once, not once a class.
            for (a, r) in reps.iter().enumerate() {
                let (lq, z) = r.fixed_solo(part, f);
                if lq == 0.0 && z == 0 {
                    continue;
                }
                let (sub, t) = fac.table(1 << a);
                for j in 1..sub.global.len() {
                    t.log[j] += lq;
                    t.zeros[j] += z;
                }
            }
            let mut by_mask: BTreeMap<u32, (f64, i32)> = BTreeMap::new();
            let lists: Vec<&[u32]> = sets.iter().map(|s| s.ids()).collect();
            merge_shared(&lists, f.p.len(), |t, mask| {
                let e = by_mask.entry(mask).or_insert((0.0, 0));
                if f.p[t as usize] >= 1.0 {
                    e.1 += 1;
                } else {
                    e.0 += f.log_q[t as usize];
                }
            });
            for (mask, (lq, z)) in by_mask {
                let (sub, t) = fac.table(mask);
                for j in 0..sub.global.len() {
                    let present = sub.support[j].count_ones() as i32;
                    if present >= 2 {
                        t.log[j] += lq * f64::from(1 - present);
                        t.zeros[j] += z * (1 - present);
                    }
                }
            }
        }
        TrapModel::Variable(v) => {
            // (trap, shape, axis) of every shape met.
            let mut met: Vec<(u32, u32, u32)> = Vec::new();
            for (a, s) in sets.iter().enumerate() {
                met.extend(
                    s.ids()
                        .iter()
                        .map(|&sh| (v.shape_trap[sh as usize], sh, a as u32)),
                );
            }
            met.sort_unstable();
            let mut i = 0;
            while i < met.len() {
                let t = met[i].0;
                let mut shapes: Vec<(u32, u32)> = Vec::new(); // (shape, mask of axes)
                while i < met.len() && met[i].0 == t {
                    let (_, sh, a) = met[i];
                    match shapes.last_mut() {
                        Some(last) if last.0 == sh => last.1 |= 1 << a,
                        _ => shapes.push((sh, 1 << a)),
                    }
                    i += 1;
                }
                let mask = shapes.iter().fold(0, |m, s| m | s.1);
                let local: Vec<(f64, u32)> = shapes
                    .iter()
                    .map(|&(sh, sm)| (v.shape_p[sh as usize], compress(sm, mask)))
                    .collect();
                fac.support_factor(mask, |s| {
                    1.0 - local
                        .iter()
                        .filter(|x| x.1 & s != 0)
                        .map(|x| x.0)
                        .sum::<f64>()
                });
            }
        }
        TrapModel::VariableDisc(vd) => {
            let centres = sets.iter().map(|s| s.ids().len()).max().unwrap_or(0);
            let mask: u32 = sets
                .iter()
                .enumerate()
                .filter(|(_, s)| !s.ids().is_empty())
                .fold(0, |m, (a, _)| m | 1 << a);
            let members: Vec<usize> = (0..sets.len()).filter(|&a| mask >> a & 1 == 1).collect();
            for c in 0..centres {
                let jmin: Vec<u32> = members.iter().map(|&a| sets[a].ids()[c]).collect();
                if vd.p * vd.tail(*jmin.iter().min().unwrap_or(&u32::MAX)) == 0.0 {
                    continue;
                }
                fac.support_factor(mask, |s| {
                    let j = (0..jmin.len())
                        .filter(|&k| s >> k & 1 == 1)
                        .map(|k| jmin[k])
                        .min()
                        .unwrap_or(u32::MAX);
                    1.0 - vd.p * vd.tail(j)
                });
            }
        }
        // A composite's parts are never composite (`TrapSpec::build` flattens lists).
        TrapModel::Composite(_) => {}
    }
}

/// Runs `f` with this thread's scratch arrays of at least `universe` entries: masks (all 0 on
/// entry, and `f` must leave them so) and slots (any values).
fn with_scratch<T>(universe: usize, f: impl FnOnce(&mut [u32], &mut [u32]) -> T) -> T {
    thread_local! {
        static SCRATCH: std::cell::RefCell<(Vec<u32>, Vec<u32>)> =
            const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
    }
    SCRATCH.with(|s| {
        let (masks, slots) = &mut *s.borrow_mut();
        if masks.len() < universe {
            masks.resize(universe, 0);
            slots.resize(universe, 0);
        }
        f(masks, slots)
    })
}

/// Calls `f(id, mask)` for every id that at least two of the `lists` hold (ids below
/// `universe`), `mask` the lists that hold it, each id once, in `O(Σ |list|)`.
fn merge_shared(lists: &[&[u32]], universe: usize, mut f: impl FnMut(u32, u32)) {
    with_scratch(universe, |masks, _| {
        for (a, l) in lists.iter().enumerate() {
            for &id in *l {
                masks[id as usize] |= 1 << a;
            }
        }
        for l in lists {
            for &id in *l {
                let mask = std::mem::take(&mut masks[id as usize]);
                if mask.count_ones() >= 2 {
                    f(id, mask);
                }
            }
        }
    });
}

/// Keeps the bits of `m` that lie in `mask`, packed in order.
fn compress(m: u32, mask: u32) -> u32 {
    let (mut out, mut k) = (0u32, 0);
    for b in 0..32 {
        if mask >> b & 1 == 1 {
            out |= (m >> b & 1) << k;
            k += 1;
        }
    }
    out
}

/// Finite differences along every axis of a sub-lattice table (its Möbius transform).
fn differences<T>(ax: &Axes, sub: &Sub, t: &mut [T])
where
    T: Copy + std::ops::SubAssign,
{
    let mut stride = 1usize;
    for &a in &sub.axes {
        let len = ax.steps[a] + 1;
        let block = stride * len;
        for base in (0..t.len()).step_by(block) {
            for off in 0..stride {
                for j in (1..len).rev() {
                    let prev = t[base + off + (j - 1) * stride];
                    t[base + off + j * stride] -= prev;
                }
            }
        }
        stride = block;
    }
}

/// Prefix sums along every axis of the lattice (the zeta transform).
fn prefix_sums<T>(ax: &Axes, t: &mut [T])
where
    T: Copy + std::ops::AddAssign,
{
    for a in 0..ax.steps.len() {
        let (stride, len) = (ax.stride[a], ax.steps[a] + 1);
        let block = stride * len;
        for base in (0..t.len()).step_by(block) {
            for off in 0..stride {
                for j in 1..len {
                    let prev = t[base + off + (j - 1) * stride];
                    t[base + off + j * stride] += prev;
                }
            }
        }
    }
}

/// `E(t) = Σ_{u ≥ t} (−1)^{u−t} C(W − t, u − t) F(u)` along axis `a` of `W` steps.
fn exclude(ax: &Axes, a: usize, f: &mut [f64]) {
    let (stride, w) = (ax.stride[a], ax.steps[a]);
    let block = stride * (w + 1);
    let mut line = vec![0.0; w + 1];
    for base in (0..f.len()).step_by(block) {
        for off in 0..stride {
            for (u, x) in line.iter_mut().enumerate() {
                *x = f[base + off + u * stride];
            }
            for t in 0..=w {
                let mut e = 0.0;
                for u in t..=w {
                    let c = binomial(w - t, u - t);
                    e += if (u - t) % 2 == 0 { c } else { -c } * line[u];
                }
                f[base + off + t * stride] = e;
            }
        }
    }
}

/// `C(n, k)` as a float (exact for the sizes here).
fn binomial(n: usize, k: usize) -> f64 {
    let k = k.min(n - k);
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}
