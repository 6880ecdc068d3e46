//! Monte Carlo estimation: sample trap realisations, count survivors.
//!
//! Only traps that meet some path can change the outcome, so only those are sampled (for the
//! uniform models, by geometric skipping between traps in effect). Samples are drawn in fixed
//! chunks, each from its own ChaCha8 stream of the seed, so the estimate depends only on the seed
//! and the sample count, never on the thread count.

mod sampler;
#[cfg(test)]
mod tests;

use sampler::{build, sample, Sampler};

use crate::traps::{Forbid, TrapModel};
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
