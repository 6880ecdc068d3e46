//! Monte Carlo estimation: sample trap realisations, count survivors.
//!
//! Only traps that meet some path can change the outcome, so only those are sampled (for the
//! uniform models, by geometric skipping between traps in effect). Samples are drawn in fixed
//! chunks, each from its own ChaCha8 stream of the seed, so the estimate depends only on the seed
//! and the sample count, never on the thread count.

use crate::traps::{Bound, Forbid, TrapModel};
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

const CHUNK: u64 = 1 << 14;

/// Most distinct paths Monte Carlo samples (each sample clears a bitset of this many bits); any
/// number of robots may share them. 2^20, the most robots a problem may have.
pub const MAX_DISTINCT_PATHS: usize = 1 << 20;

/// Up to this many distinct paths, the paths a trap meets are stored as a bitset (fast to
/// apply); past it, as a list of path ids (memory in proportion to the forbidden sets).
const DENSE_PATHS: usize = 4096;

/// The distinct paths each trap (or shape) met blocks, one entry per trap: bitsets stored flat
/// for few paths, lists of path ids for many.
#[derive(Debug, Clone)]
enum Masks {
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

/// Survivor counts over the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// `counts[j]` = number of samples with exactly `j` survivors.
    pub counts: Vec<u64>,
    /// Number of samples.
    pub samples: u64,
}

impl Estimate {
    /// Estimated distribution.
    pub fn distribution(&self) -> Vec<f64> {
        self.counts
            .iter()
            .map(|&c| c as f64 / self.samples as f64)
            .collect()
    }

    /// 95% Wilson score interval for `Survive_k`.
    ///
    /// ```
    /// let e = ksurv::eval::monte_carlo::Estimate { counts: vec![50, 50], samples: 100 };
    /// let [lo, hi] = e.wilson(1);
    /// assert!(lo < 0.5 && hi > 0.5 && (lo - 0.4038).abs() < 1e-3);
    /// ```
    pub fn wilson(&self, k: usize) -> [f64; 2] {
        let x: u64 = self.counts.iter().skip(k).sum();
        wilson(x, self.samples)
    }
}

/// 95% Wilson score interval for `x` successes out of `n`.
pub fn wilson(x: u64, n: u64) -> [f64; 2] {
    let z = 1.959_963_984_540_054_f64;
    let (nf, ph) = (n as f64, x as f64 / n as f64);
    let denom = 1.0 + z * z / nf;
    let centre = (ph + z * z / (2.0 * nf)) / denom;
    let half = z / denom * (ph * (1.0 - ph) / nf + z * z / (4.0 * nf * nf)).sqrt();
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// What one sample needs: each relevant trap's outcomes as (cumulative probability, mask).
enum Sampler {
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

/// Most samples one estimate draws (about a minute per path on one core at the most).
pub const MAX_SAMPLES: u64 = 1_000_000_000;

/// Chunks sampled between two looks at the deadline, per thread (memory holds one counts
/// vector per rayon split, never one per chunk).
const CHUNKS_PER_THREAD: u64 = 4;

/// Estimates the survivor distribution with `samples` realisations from `seed`.
///
/// Errors: `samples` outside `1..=`[`MAX_SAMPLES`], more than [`MAX_DISTINCT_PATHS`] distinct
/// paths.
pub fn estimate(
    model: &TrapModel,
    fs: &[Arc<Forbid>],
    samples: u64,
    seed: u64,
) -> Result<Estimate> {
    estimate_until(model, fs, samples, seed, None)
}

/// [`estimate`], stopping once `deadline` has passed: the estimate then holds the samples
/// drawn so far ([`Estimate::samples`], at least one chunk of them), which are exactly the first
/// samples of the full run, so `estimate` with that sample count gives the same figures.
pub fn estimate_until(
    model: &TrapModel,
    fs: &[Arc<Forbid>],
    samples: u64,
    seed: u64,
    deadline: Option<std::time::Instant>,
) -> Result<Estimate> {
    run::<u8>(model, fs, samples, seed, deadline, None, None)
}

/// The error of an estimate given up because its cancel flag was set ([`estimate_with`]).
pub const CANCELLED: &str = "the Monte Carlo estimate was cancelled";

/// [`estimate`], with two controls for callers such as the Python module:
///
/// * `survivors`: each sample's survivor count, written to `survivors[s]` for sample `s` (its
///   length must be `samples`). They are the samples the estimate counts, so their histogram
///   is [`Estimate::counts`]; `S` must hold `n` (`u8` for up to 255 robots).
/// * `cancel`: once set (by another thread), the estimate stops at the start of its next chunk
///   and returns [`Error::Limit`] with the message [`CANCELLED`].
///
/// Neither changes the figures: the estimate equals [`estimate`]'s with the same arguments.
///
/// ```
/// use ksurv::eval::monte_carlo::{estimate, estimate_with};
/// use ksurv::traps::{FixedTraps, TrapModel};
/// let g = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0], [1.0, 0.0]], &[(0, 1, 1.0)]);
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![1], 0.25)], 2).unwrap());
/// let fs = ksurv::eval::forbids(&model, &g, &[vec![0, 1], vec![0, 1]]);
/// let mut each = vec![0u8; 1000];
/// let e = estimate_with(&model, &fs, 1000, 7, None, Some(&mut each)).unwrap();
/// assert_eq!(e, estimate(&model, &fs, 1000, 7).unwrap());
/// assert_eq!(each.iter().filter(|&&s| s == 0).count() as u64, e.counts[0]);
/// ```
pub fn estimate_with<S: TryFrom<usize> + Copy + Send>(
    model: &TrapModel,
    fs: &[Arc<Forbid>],
    samples: u64,
    seed: u64,
    cancel: Option<&AtomicBool>,
    survivors: Option<&mut [S]>,
) -> Result<Estimate> {
    run(model, fs, samples, seed, None, cancel, survivors)
}

/// [`estimate_until`] and [`estimate_with`]: the one sampling loop.
fn run<S: TryFrom<usize> + Copy + Send>(
    model: &TrapModel,
    fs: &[Arc<Forbid>],
    samples: u64,
    seed: u64,
    deadline: Option<std::time::Instant>,
    cancel: Option<&AtomicBool>,
    mut survivors: Option<&mut [S]>,
) -> Result<Estimate> {
    let n = fs.len();
    if samples == 0 {
        return Err(Error::input("<options>", "samples", "must be at least 1"));
    }
    if samples > MAX_SAMPLES {
        return Err(Error::input(
            "<options>",
            "samples",
            format!("{samples} is over the limit of {MAX_SAMPLES}"),
        ));
    }
    // Robots on identical paths are sampled as one path with a weight.
    let mut distinct: Vec<Arc<Forbid>> = Vec::new();
    let mut weight: Vec<usize> = Vec::new();
    let mut index: std::collections::HashMap<&Forbid, usize> = Default::default();
    for f in fs {
        match index.get(&**f).copied() {
            Some(i) => weight[i] += 1,
            None if distinct.len() == MAX_DISTINCT_PATHS => {
                return Err(Error::Limit(format!(
                    "monte-carlo supports at most {MAX_DISTINCT_PATHS} distinct paths, got more among n = {n}"
                )))
            }
            None => {
                index.insert(f, distinct.len());
                distinct.push(f.clone());
                weight.push(1);
            }
        }
    }
    if let Some(out) = &survivors {
        if out.len() as u64 != samples {
            return Err(Error::Limit(format!(
                "{} survivor counts for {samples} samples",
                out.len()
            )));
        }
        if S::try_from(n).is_err() {
            return Err(Error::Limit(format!(
                "the survivor counts' type cannot hold n = {n}"
            )));
        }
    }
    let cancelled = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let sampler = build(&model.bind(distinct.iter().map(|f| &**f))?);
    let words = distinct.len().div_ceil(64).max(1);
    let chunks = samples.div_ceil(CHUNK);
    let soft = matches!(&sampler, Sampler::Composite { hazards, .. } if !hazards.is_empty());
    let chunk = |c: u64, counts: &mut Vec<u64>, blocked: &mut Vec<u64>, out: Option<&mut [S]>| {
        if cancelled() {
            return;
        }
        let mut out = out;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(c);
        let mut surv = vec![1.0f64; if soft { distinct.len() } else { 0 }];
        for s in 0..CHUNK.min(samples - c * CHUNK) {
            blocked.iter_mut().for_each(|w| *w = 0);
            sample(&sampler, &mut rng, blocked, &mut surv);
            let mut lost = 0;
            for (wi, &word) in blocked.iter().enumerate() {
                let mut x = word;
                while x != 0 {
                    lost += weight[wi * 64 + x.trailing_zeros() as usize];
                    x &= x - 1;
                }
            }
            // Soft hazards: each robot of a path not blocked dies apart, with `1 − surv`.
            for (i, s) in surv.iter_mut().enumerate() {
                if *s < 1.0 && blocked[i / 64] >> (i % 64) & 1 == 0 {
                    lost += (0..weight[i]).filter(|_| rng.random::<f64>() >= *s).count();
                }
                *s = 1.0;
            }
            counts[n - lost] += 1;
            if let Some(out) = out.as_deref_mut() {
                // `S` holds `n` (checked above), so every count up to it.
                out[s as usize] = S::try_from(n - lost).unwrap_or_else(|_| unreachable!());
            }
        }
    };
    let add = |mut a: Vec<u64>, b: Vec<u64>| {
        a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        a
    };
    let mut counts = vec![0u64; n + 1];
    let per_batch = CHUNKS_PER_THREAD * rayon::current_num_threads().max(1) as u64;
    let mut done = 0;
    while done < chunks {
        // Under a deadline the first batch is one chunk, so that a limit shorter than a batch
        // stops after it.
        let batch_len = if done == 0 && deadline.is_some() {
            1
        } else {
            per_batch
        };
        let end = chunks.min(done + batch_len);
        let init = || (vec![0u64; n + 1], vec![0u64; words]);
        let step = |(mut counts, mut blocked): (Vec<u64>, Vec<u64>), (c, out)| {
            chunk(c, &mut counts, &mut blocked, out);
            (counts, blocked)
        };
        // Each chunk's counts are integers added up, so the split between threads (and the
        // survivors' slices) changes nothing.
        let batch = match survivors.as_deref_mut() {
            Some(all) => {
                let (lo, hi) = (done * CHUNK, samples.min(end * CHUNK));
                all[lo as usize..hi as usize]
                    .par_chunks_mut(CHUNK as usize)
                    .enumerate()
                    .map(|(i, out)| (done + i as u64, Some(out)))
                    .fold(init, step)
                    .map(|(counts, _)| counts)
                    .reduce(|| vec![0u64; n + 1], add)
            }
            None => (done..end)
                .into_par_iter()
                .map(|c| (c, None))
                .fold(init, step)
                .map(|(counts, _)| counts)
                .reduce(|| vec![0u64; n + 1], add),
        };
        counts = add(counts, batch);
        done = end;
        if cancelled() {
            return Err(Error::Limit(CANCELLED.into()));
        }
        if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            break;
        }
    }
    let samples = samples.min(done * CHUNK);
    Ok(Estimate { counts, samples })
}

fn build(bound: &Bound<'_>) -> Sampler {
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

fn sample<R: Rng>(s: &Sampler, rng: &mut R, blocked: &mut [u64], surv: &mut [f64]) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::MapSource;
    use crate::traps::hazard::{Profile, Shape};
    use crate::{Problem, VertexRef};

    /// Problems of each sampler: fixed discs (the paper's), variable discs, a hazard field.
    fn problems() -> Vec<(Problem, Vec<Vec<u32>>)> {
        let paper = crate::paper::environment(1, 5, 2);
        let rows: Vec<String> = (0..6)
            .map(|y| {
                (0..9)
                    .map(|x| {
                        if x == 4 && (1..5).contains(&y) {
                            '@'
                        } else {
                            '.'
                        }
                    })
                    .collect()
            })
            .collect();
        let grid = |b: crate::ProblemBuilder| {
            b.source(MapSource::Grid {
                rows: rows.clone(),
                neighborhood: 4,
            })
            .robots(3, VertexRef::Cell(0, 2), VertexRef::Cell(8, 2))
            .k(1)
            .build()
            .unwrap()
        };
        let variable = grid(Problem::builder().variable_disc_traps(1.5, 0.05));
        let lethality = Profile {
            shape: Shape::Linear { radius: 2.0 },
            peak: 0.6,
        };
        let field = grid(Problem::builder().hazard_field(0.05, lethality));
        [paper, variable, field]
            .into_iter()
            .map(|p| {
                let paths = p.plan(&Default::default()).unwrap().paths;
                (p, paths)
            })
            .collect()
    }

    #[test]
    fn estimate_with_gives_the_figures_of_estimate_and_each_sample() {
        // Sample counts past a chunk and not a multiple of it, to cover the last, short chunk.
        for (p, paths) in problems() {
            let fs = crate::eval::forbids(&p.traps, &p.map.graph, &paths);
            for samples in [1, 1000, 3 * CHUNK + 17] {
                let plain = estimate(&p.traps, &fs, samples, 9).unwrap();
                let flag = AtomicBool::new(false);
                let quiet =
                    estimate_with::<u8>(&p.traps, &fs, samples, 9, Some(&flag), None).unwrap();
                assert_eq!(quiet, plain);
                let mut each = vec![u16::MAX; samples as usize];
                let e = estimate_with(&p.traps, &fs, samples, 9, None, Some(&mut each)).unwrap();
                assert_eq!(e, plain);
                let mut histogram = vec![0u64; paths.len() + 1];
                each.iter().for_each(|&s| histogram[s as usize] += 1);
                assert_eq!(histogram, plain.counts);
                // The first samples of a longer run are the samples of a shorter one.
                if samples > 1000 {
                    let mut short = vec![0u8; 1000];
                    estimate_with(&p.traps, &fs, 1000, 9, None, Some(&mut short)).unwrap();
                    let long: Vec<u8> = each[..1000].iter().map(|&s| s as u8).collect();
                    assert_eq!(short, long);
                }
            }
        }
    }

    #[test]
    fn estimate_with_is_cancelled_by_its_flag() {
        let (p, paths) = problems().swap_remove(0);
        let fs = crate::eval::forbids(&p.traps, &p.map.graph, &paths);
        let flag = AtomicBool::new(true);
        let e = estimate_with::<u8>(&p.traps, &fs, 10 * CHUNK, 1, Some(&flag), None).unwrap_err();
        assert_eq!(e.to_string(), CANCELLED);
        // Set from another thread during a long estimate: it stops within a chunk or two.
        let flag = AtomicBool::new(false);
        let started = std::time::Instant::now();
        let e = std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(std::time::Duration::from_millis(100));
                flag.store(true, Ordering::Relaxed);
            });
            estimate_with::<u8>(&p.traps, &fs, MAX_SAMPLES, 1, Some(&flag), None)
        });
        assert_eq!(e.unwrap_err().to_string(), CANCELLED);
        assert!(started.elapsed() < std::time::Duration::from_secs(5));
    }

    #[test]
    fn estimate_with_checks_the_survivors_slice() {
        let (p, paths) = problems().swap_remove(0);
        let fs = crate::eval::forbids(&p.traps, &p.map.graph, &paths);
        let mut short = vec![0u8; 9];
        let e = estimate_with(&p.traps, &fs, 10, 1, None, Some(&mut short)).unwrap_err();
        assert_eq!(e.to_string(), "9 survivor counts for 10 samples");
        let many: Vec<Arc<Forbid>> = (0..300).map(|i| fs[i % fs.len()].clone()).collect();
        let mut small = vec![0u8; 10];
        let e = estimate_with(&p.traps, &many, 10, 1, None, Some(&mut small)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the survivor counts' type cannot hold n = 300"
        );
        let mut wide = vec![0u16; 10];
        let e = estimate_with(&p.traps, &many, 10, 1, None, Some(&mut wide)).unwrap();
        assert_eq!(e, estimate(&p.traps, &many, 10, 1).unwrap());
    }
}
