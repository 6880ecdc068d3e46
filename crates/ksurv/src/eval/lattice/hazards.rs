//! The soft hazards' factors of the lattice evaluation (SPEC section 6): each path's hazards as
//! if it were alone, kept with its set, then a correction for the hazards several paths reach.

use super::{scale, Factors, Table};
use crate::traps::{Composite, CompositeForbid};

/// The factors of the soft hazards: `1 − p + p ∏ (1 − ℓ_a)^{u_a}` over the axes within reach.
///
/// Every hazard is first counted as if each axis it reaches were alone: those sums depend on
/// one path only and are kept with its set ([`CompositeForbid::with_solo`]). A hazard that
/// reaches several axes then adds its correction `ln φ(u) − Σ_a ln φ(u_a)`, which is 0 where
/// at most one of them is present. The exposures are sorted by hazard, so the shared hazards
/// are found by merging them.
pub(super) fn hazard_factors(model: &Composite, reps: &[&CompositeForbid], fac: &mut Factors) {
    let ax = fac.ax;
    for (a, f) in reps.iter().enumerate() {
        if f.exposure.is_empty() {
            continue;
        }
        let (_, t) = fac.table(1 << a);
        f.with_solo(&model.field, ax.steps[a], |logs, zeros| {
            for j in 1..=ax.steps[a] {
                t.log[j] += logs[j - 1];
                t.zeros[j] += zeros[j - 1];
            }
        });
    }
    if reps.len() < 2 {
        return;
    }
    // Every shared hazard as (mask, p, where its ℓ per axis starts in `ls`).
    let mut pos = vec![0usize; reps.len()];
    let mut shared: Vec<(u32, u64, usize)> = Vec::new();
    let mut ls: Vec<u64> = Vec::new();
    loop {
        // The smallest hazard id not yet merged, and every axis it reaches.
        let next = reps
            .iter()
            .zip(&pos)
            .filter_map(|(f, &i)| f.exposure.get(i).map(|e| e.0))
            .min();
        let Some(h) = next else { break };
        let (start, mut mask) = (ls.len(), 0u32);
        for (a, f) in reps.iter().enumerate() {
            if let Some(&(hh, l)) = f.exposure.get(pos[a]) {
                if hh == h {
                    ls.push(l);
                    mask |= 1 << a;
                    pos[a] += 1;
                }
            }
        }
        if mask.count_ones() < 2 {
            ls.truncate(start);
            continue;
        }
        let p = model.field.hazards[h as usize].p;
        shared.push((mask, p.to_bits(), start));
    }
    // Equal hazards (same reach, p and lethalities, common on regular grids) are applied
    // once, raised to their count.
    let key = |&(m, p, st): &(u32, u64, usize)| (m, p, &ls[st..st + m.count_ones() as usize]);
    shared.sort_unstable_by(|x, y| key(x).cmp(&key(y)));
    let mut powers: Vec<f64> = Vec::new();
    let mut offset: Vec<usize> = Vec::new();
    let mut i = 0;
    while i < shared.len() {
        let mut count = 1;
        while i + count < shared.len() && key(&shared[i + count]) == key(&shared[i]) {
            count += 1;
        }
        let (mask, p, start) = shared[i];
        i += count;
        let p = f64::from_bits(p);
        let c = count as i32;
        // (1 − ℓ)^j for each axis of the reach and each step, axis after axis.
        powers.clear();
        offset.clear();
        let axes_of = (0..32).filter(|&a| mask >> a & 1 == 1);
        for (k, a) in axes_of.enumerate() {
            offset.push(powers.len());
            let s = 1.0 - f64::from_bits(ls[start + k]);
            let mut sj = 1.0;
            for _ in 0..=ax.steps[a] {
                powers.push(sj);
                sj *= s;
            }
        }
        let (sub, t) = fac.table(mask);
        let r = sub.axes.len();
        for j in 0..sub.global.len() {
            if sub.support[j].count_ones() < 2 {
                continue;
            }
            let digits = &sub.digits[j * r..(j + 1) * r];
            let mut prod = 1.0;
            for k in 0..r {
                let d = digits[k] as usize;
                if d > 0 {
                    let x = powers[offset[k] + d];
                    prod *= x;
                    // Take out the solo factor of this axis.
                    remove(t, j, 1.0 - p + p * x, c);
                }
            }
            add_n(t, j, 1.0 - p + p * prod, c);
        }
    }
}

/// Adds `count` factors of value `phi` at sub-lattice point `j`.
fn add_n(t: &mut Table, j: usize, phi: f64, count: i32) {
    if phi <= 0.0 {
        t.zeros[j] += count;
    } else {
        scale(t, j, phi.min(1.0).powi(count));
    }
}

/// Takes `count` factors of value `phi` out of sub-lattice point `j` (the inverse of
/// [`add_n`]).
fn remove(t: &mut Table, j: usize, phi: f64, count: i32) {
    if phi <= 0.0 {
        t.zeros[j] -= count;
    } else {
        scale(t, j, phi.min(1.0).powi(-count));
    }
}
