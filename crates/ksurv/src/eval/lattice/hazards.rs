//! The soft hazards' factors of the lattice evaluation (docs/FORMATS.md): each path's hazards as
//! if it were alone, kept with its set, then a correction for the hazards several paths reach.

use super::{scale, with_scratch, Factors};
use crate::traps::{Composite, CompositeForbid};

/// The factors of the soft hazards: `1 − p + p ∏ (1 − ℓ_a)^{u_a}` over the axes within reach.
///
/// Every hazard is first counted as if each axis it reaches were alone: those sums depend on
/// one path only and are kept with its set ([`CompositeForbid::with_solo`]). A hazard that
/// reaches several axes then adds its correction `ln φ(u) − Σ_a ln φ(u_a)`, which is 0 where
/// at most one of them is present.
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
    // Every shared hazard as (mask, p, where its ℓ per axis starts in `ls`), found with a
    // scratch mask per hazard in `O(Σ |exposure|)`.
    let mut shared: Vec<(u32, u64, usize)> = Vec::new();
    let mut ls: Vec<u64> = Vec::new();
    with_scratch(model.field.len(), |masks, slots| {
        for (a, f) in reps.iter().enumerate() {
            for &(h, _) in &f.exposure {
                masks[h as usize] |= 1 << a;
            }
        }
        for (a, f) in reps.iter().enumerate() {
            for &(h, l) in &f.exposure {
                let mask = masks[h as usize];
                let r = mask.count_ones() as usize;
                if r < 2 {
                    continue;
                }
                if mask.trailing_zeros() as usize == a {
                    slots[h as usize] = shared.len() as u32;
                    let p = model.field.hazards[h as usize].p;
                    shared.push((mask, p.to_bits(), ls.len()));
                    ls.resize(ls.len() + r, 0);
                }
                let start = shared[slots[h as usize] as usize].2;
                ls[start + (mask & ((1 << a) - 1)).count_ones() as usize] = l;
            }
        }
        for f in reps {
            for &(h, _) in &f.exposure {
                masks[h as usize] = 0;
            }
        }
    });
    // By reach set, so that each set's table is looked up once; equal hazards next to each
    // other (same reach, p and lethalities, common on regular grids) are applied once, raised
    // to their count.
    shared.sort_unstable_by_key(|x| (x.0, x.2));
    let key = |&(m, p, st): &(u32, u64, usize)| (m, p, &ls[st..st + m.count_ones() as usize]);
    let mut powers: Vec<f64> = Vec::new();
    let mut offset: Vec<usize> = Vec::new();
    let mut i = 0;
    while i < shared.len() {
        let mask = shared[i].0;
        let (sub, t) = fac.table(mask);
        let r = sub.axes.len();
        while i < shared.len() && shared[i].0 == mask {
            let mut count = 1;
            while i + count < shared.len() && key(&shared[i + count]) == key(&shared[i]) {
                count += 1;
            }
            let (_, p, start) = shared[i];
            i += count;
            let p = f64::from_bits(p);
            // (1 − ℓ)^j for each axis of the reach and each step, axis after axis.
            powers.clear();
            offset.clear();
            for (k, &a) in sub.axes.iter().enumerate() {
                offset.push(powers.len());
                let s = 1.0 - f64::from_bits(ls[start + k]);
                let mut sj = 1.0;
                for _ in 0..=ax.steps[a] {
                    powers.push(sj);
                    sj *= s;
                }
            }
            for j in 0..sub.global.len() {
                if sub.support[j].count_ones() < 2 {
                    continue;
                }
                let digits = &sub.digits[j * r..(j + 1) * r];
                // The joint factor over the solo factors of the axes present (taken out).
                let (mut prod, mut solo, mut zeros) = (1.0, 1.0, 0i32);
                for k in 0..r {
                    let d = digits[k] as usize;
                    if d > 0 {
                        let x = powers[offset[k] + d];
                        prod *= x;
                        let phi = 1.0 - p + p * x;
                        if phi <= 0.0 {
                            zeros -= 1;
                        } else {
                            solo *= phi.min(1.0);
                        }
                    }
                }
                let joint = 1.0 - p + p * prod;
                if joint <= 0.0 {
                    zeros += 1;
                }
                let ratio = if joint <= 0.0 { 1.0 } else { joint.min(1.0) } / solo;
                t.zeros[j] += zeros * count as i32;
                if ratio != 1.0 {
                    scale(
                        t,
                        j,
                        if count == 1 {
                            ratio
                        } else {
                            ratio.powi(count as i32)
                        },
                    );
                }
            }
        }
    }
}
