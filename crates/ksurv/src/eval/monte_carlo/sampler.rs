//! What one Monte Carlo sample draws from: the traps that meet some path, each with the distinct
//! paths it blocks ([`Masks`], bitsets or lists of path ids), built once per estimate
//! ([`build`]), and one sample's draw ([`sample`]), with geometric skipping between the traps in
//! effect of the uniform models.

use crate::traps::{Bound, Forbid};
use rand::Rng;

/// Up to this many distinct paths, the paths a trap meets are stored as a bitset (fast to
/// apply); past it, as a list of path ids (memory in proportion to the forbidden sets).
const DENSE_PATHS: usize = 4096;

/// The distinct paths each trap (or shape) met blocks, one entry per trap: bitsets stored flat
/// for few paths, lists of path ids for many.
#[derive(Debug, Clone)]
pub(super) enum Masks {
    Dense {
        words: usize,
        data: Vec<u64>,
    },
    Sparse(Vec<Vec<u32>>),
    /// Lists of path ids stored flat: mask `i` is `ids[start[i]..start[i + 1]]`.
    Flat {
        start: Vec<usize>,
        ids: Vec<u32>,
    },
}

/// Most bytes the bitsets of [`Masks::Dense`] may take when lists of path ids would take less.
const DENSE_BYTES: usize = 64 << 20;

impl Masks {
    fn new(paths: usize) -> Masks {
        if paths <= DENSE_PATHS {
            Masks::Dense {
                words: paths.div_ceil(64).max(1),
                data: Vec::new(),
            }
        } else {
            Masks::Sparse(Vec::new())
        }
    }
    /// Appends an empty mask and returns its index (bitsets and lists; flat masks are built
    /// whole).
    fn push(&mut self) -> usize {
        match self {
            Masks::Dense { words, data } => {
                data.extend(std::iter::repeat_n(0, *words));
                data.len() / *words - 1
            }
            Masks::Sparse(lists) => {
                lists.push(Vec::new());
                lists.len() - 1
            }
            // Invariant: flat masks are built whole by `fixed_masks`, never grown.
            Masks::Flat { .. } => unreachable!(),
        }
    }
    fn set(&mut self, i: usize, bit: usize) {
        match self {
            Masks::Dense { words, data } => data[i * *words + bit / 64] |= 1u64 << (bit % 64),
            Masks::Sparse(lists) => lists[i].push(bit as u32),
            Masks::Flat { .. } => unreachable!(),
        }
    }
    /// Marks the paths of mask `i` in the blocked set `acc`.
    fn or_into(&self, i: usize, acc: &mut [u64]) {
        match self {
            Masks::Dense { words, data } => acc
                .iter_mut()
                .zip(&data[i * *words..(i + 1) * *words])
                .for_each(|(a, b)| *a |= b),
            Masks::Sparse(lists) => {
                for &p in &lists[i] {
                    acc[p as usize / 64] |= 1u64 << (p % 64);
                }
            }
            Masks::Flat { start, ids } => {
                for &p in &ids[start[i]..start[i + 1]] {
                    acc[p as usize / 64] |= 1u64 << (p % 64);
                }
            }
        }
    }
}

/// The masks of the traps `fs` meet (mask `slot[t]` for trap `t`, numbered in order of first
/// meeting): bitsets when they are few or small, flat lists of path ids otherwise (the memory
/// of the forbidden sets, where bitsets of thousands of paths for millions of traps would take
/// gigabytes). Both block the same paths.
fn fixed_masks(fs: &[&[u32]], slot: &[u32], hit: usize) -> Masks {
    let entries: usize = fs.iter().map(|f| f.len()).sum();
    let words = fs.len().div_ceil(64).max(1);
    let dense = hit.saturating_mul(words).saturating_mul(8);
    if fs.len() <= DENSE_PATHS && (dense <= DENSE_BYTES || dense <= 4 * (entries * 4 + hit * 8)) {
        let mut masks = Masks::new(fs.len());
        for _ in 0..hit {
            masks.push();
        }
        for (i, ids) in fs.iter().enumerate() {
            for &t in *ids {
                masks.set(slot[t as usize] as usize, i);
            }
        }
        return masks;
    }
    let mut start = vec![0usize; hit + 1];
    for ids in fs {
        for &t in *ids {
            start[slot[t as usize] as usize + 1] += 1;
        }
    }
    for i in 0..hit {
        start[i + 1] += start[i];
    }
    let mut next = start.clone();
    let mut flat = vec![0u32; entries];
    for (i, ids) in fs.iter().enumerate() {
        for &t in *ids {
            let m = slot[t as usize] as usize;
            flat[next[m]] = i as u32;
            next[m] += 1;
        }
    }
    Masks::Flat { start, ids: flat }
}

/// What one sample needs: each relevant trap's outcomes as (cumulative probability, mask).
pub(super) enum Sampler {
    /// Independent traps, each `(p, mask index)`; `uniform` enables geometric skipping.
    Fixed {
        traps: Vec<(f64, usize)>,
        masks: Masks,
        uniform: Option<f64>,
    },
    /// Variable traps, each a list of `(cumulative p, mask index)`.
    Variable {
        traps: Vec<Vec<(f64, usize)>>,
        masks: Masks,
    },
    /// Variable discs: per centre the per-path `jmin`; any centre can block.
    VariableDisc { p: f64, q: f64, jmin: Vec<Vec<u32>> },
    /// A composite model: each part's sampler, and each hazard met as its presence `p` and the
    /// survival `1 − ℓ` of every distinct path within its reach.
    Composite {
        parts: Vec<Sampler>,
        hazards: Vec<(f64, Vec<(usize, f64)>)>,
        /// The presence every hazard met shares, if they share one (a hazard field): present
        /// hazards are then found by geometric skips.
        uniform: Option<f64>,
    },
}

pub(super) fn build(bound: &Bound<'_>) -> Sampler {
    match bound {
        Bound::Fixed(f, fs) => {
            // Each trap met gets a mask, numbered in order of first meeting; the traps are
            // sampled in id order.
            let mut slot = vec![u32::MAX; f.p.len()];
            let mut hit = 0usize;
            for ids in fs.iter() {
                for &t in *ids {
                    if slot[t as usize] == u32::MAX {
                        slot[t as usize] = hit as u32;
                        hit += 1;
                    }
                }
            }
            let masks = fixed_masks(fs, &slot, hit);
            let uniform = f.uniform_p();
            Sampler::Fixed {
                traps: (0..f.p.len())
                    .filter(|&t| slot[t] != u32::MAX)
                    .map(|t| (f.p[t], slot[t] as usize))
                    .collect(),
                masks,
                uniform,
            }
        }
        Bound::Variable(v, fs) => {
            let mut masks = Masks::new(fs.len());
            let mut mask: std::collections::BTreeMap<u32, usize> = Default::default();
            for (i, ids) in fs.iter().enumerate() {
                for &s in *ids {
                    let m = *mask.entry(s).or_insert_with(|| masks.push());
                    masks.set(m, i);
                }
            }
            let mut traps: std::collections::BTreeMap<u32, Vec<(f64, usize)>> = Default::default();
            for (&s, &m) in &mask {
                let t = v.shape_trap[s as usize];
                traps.entry(t).or_default().push((v.shape_p[s as usize], m));
            }
            let traps = traps
                .into_values()
                .map(|outs| {
                    let mut acc = 0.0;
                    outs.into_iter()
                        .map(|(p, m)| {
                            acc += p;
                            (acc, m)
                        })
                        .collect()
                })
                .collect();
            Sampler::Variable { traps, masks }
        }
        Bound::VariableDisc(vd, per_path) => {
            let centres = per_path.iter().map(|j| j.len()).max().unwrap_or(0);
            let jmin = (0..centres)
                .map(|c| {
                    per_path
                        .iter()
                        .map(|j| j.get(c).copied().unwrap_or(u32::MAX))
                        .collect()
                })
                .collect();
            Sampler::VariableDisc {
                p: vd.p,
                q: vd.q(),
                jmin,
            }
        }
        Bound::Composite(c, fs) => {
            let parts = c
                .parts
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let sets: Vec<&Forbid> = fs.iter().map(|f| &f.parts[k]).collect();
                    build(
                        &m.bind(sets)
                            .expect("the composite's check covers its parts"),
                    )
                })
                .collect();
            let mut met: std::collections::BTreeMap<u32, Vec<(usize, f64)>> = Default::default();
            for (i, f) in fs.iter().enumerate() {
                for &(h, l) in &f.exposure {
                    met.entry(h).or_default().push((i, 1.0 - f64::from_bits(l)));
                }
            }
            let hazards: Vec<(f64, Vec<(usize, f64)>)> = met
                .into_iter()
                .map(|(h, list)| (c.field.hazards[h as usize].p, list))
                .collect();
            let uniform = hazards
                .first()
                .map(|h| h.0)
                .filter(|&p| hazards.iter().all(|h| h.0 == p));
            Sampler::Composite {
                parts,
                hazards,
                uniform,
            }
        }
    }
}

/// Number of failures before the next success of a Bernoulli(p) sequence.
fn skip<R: Rng>(p: f64, rng: &mut R) -> u64 {
    if p >= 1.0 {
        return 0;
    }
    if p <= 0.0 {
        return u64::MAX;
    }
    let u: f64 = 1.0 - rng.random::<f64>();
    let s = (u.ln() / (-p).ln_1p()).floor();
    if s >= u64::MAX as f64 {
        u64::MAX
    } else {
        s as u64
    }
}

pub(super) fn sample<R: Rng>(s: &Sampler, rng: &mut R, blocked: &mut [u64], surv: &mut [f64]) {
    match s {
        Sampler::Composite {
            parts,
            hazards,
            uniform,
        } => {
            for part in parts {
                sample(part, rng, blocked, surv);
            }
            let mut hit = |list: &[(usize, f64)]| {
                for &(i, s) in list {
                    surv[i] *= s;
                }
            };
            match uniform {
                Some(p) => {
                    let mut h = skip(*p, rng);
                    while h < hazards.len() as u64 {
                        hit(&hazards[h as usize].1);
                        h = h.saturating_add(1).saturating_add(skip(*p, rng));
                    }
                }
                None => {
                    for (p, list) in hazards {
                        if rng.random::<f64>() < *p {
                            hit(list);
                        }
                    }
                }
            }
        }
        Sampler::Fixed {
            traps,
            masks,
            uniform: Some(p),
        } => {
            let mut i = skip(*p, rng);
            while i < traps.len() as u64 {
                masks.or_into(traps[i as usize].1, blocked);
                i = i.saturating_add(1).saturating_add(skip(*p, rng));
            }
        }
        Sampler::Fixed {
            traps,
            masks,
            uniform: None,
        } => {
            for &(p, m) in traps {
                if rng.random::<f64>() < p {
                    masks.or_into(m, blocked);
                }
            }
        }
        Sampler::Variable { traps, masks } => {
            for outs in traps {
                let u: f64 = rng.random();
                if let Some(&(_, m)) = outs.iter().find(|o| u < o.0) {
                    masks.or_into(m, blocked);
                }
            }
        }
        Sampler::VariableDisc { p, q, jmin } => {
            let mut c = skip(*p, rng);
            while c < jmin.len() as u64 {
                let radius = if *q >= 1.0 {
                    0.0
                } else {
                    // ln(1 − q) by ln_1p: past a mean radius of about 2^53, 1 − q rounds to 1
                    // and its plain logarithm is 0. Radii past the farthest vertex (the
                    // largest `jmin`) all block alike, so no cap is needed.
                    ((1.0 - rng.random::<f64>()).ln() / (-q).ln_1p()).floor()
                };
                for (i, &j) in jmin[c as usize].iter().enumerate() {
                    if (j as f64) <= radius {
                        blocked[i / 64] |= 1u64 << (i % 64);
                    }
                }
                c = c.saturating_add(1).saturating_add(skip(*p, rng));
            }
        }
    }
}
