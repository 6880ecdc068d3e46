//! Monte Carlo estimation: sample trap realisations, count survivors.
//!
//! Only traps that meet some path can change the outcome, so only those are sampled (for the
//! uniform models, by geometric skipping between traps in effect). Samples are drawn in fixed
//! chunks, each from its own ChaCha8 stream of the seed, so the estimate depends only on the seed
//! and the sample count, never on the thread count.

use crate::traps::{Forbid, TrapModel};
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

const CHUNK: u64 = 1 << 14;

/// Most distinct paths Monte Carlo samples (its blocked sets are 64-bit masks); any number of
/// robots may share them.
pub const MAX_DISTINCT_PATHS: usize = 64;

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
    /// Independent traps, each `(p, mask)`; `uniform` enables geometric skipping.
    Fixed {
        traps: Vec<(f64, u64)>,
        uniform: Option<f64>,
    },
    /// Variable traps, each a list of `(cumulative p, mask)`.
    Variable { traps: Vec<Vec<(f64, u64)>> },
    /// Variable discs: per centre the per-path `jmin`; any centre can block.
    VariableDisc { p: f64, q: f64, jmin: Vec<Vec<u32>> },
}

/// Estimates the survivor distribution with `samples` realisations from `seed`.
pub fn estimate(
    model: &TrapModel,
    fs: &[Arc<Forbid>],
    samples: u64,
    seed: u64,
) -> Result<Estimate> {
    let n = fs.len();
    if samples == 0 {
        return Err(Error::input("<flags>", "--samples", "must be at least 1"));
    }
    // Robots on identical paths are sampled as one path with a weight.
    let mut distinct: Vec<Arc<Forbid>> = Vec::new();
    let mut weight: Vec<usize> = Vec::new();
    for f in fs {
        match distinct.iter().position(|d| **d == **f) {
            Some(i) => weight[i] += 1,
            None if distinct.len() == MAX_DISTINCT_PATHS => {
                return Err(Error::Limit(format!(
                    "monte-carlo supports at most {MAX_DISTINCT_PATHS} distinct paths, got more among n = {n}"
                )))
            }
            None => {
                distinct.push(f.clone());
                weight.push(1);
            }
        }
    }
    let sampler = build(model, &distinct);
    let chunks = samples.div_ceil(CHUNK);
    let partial: Vec<Vec<u64>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(c);
            let count = CHUNK.min(samples - c * CHUNK);
            let mut counts = vec![0u64; n + 1];
            for _ in 0..count {
                let mut blocked = sample(&sampler, &mut rng);
                let mut lost = 0;
                while blocked != 0 {
                    lost += weight[blocked.trailing_zeros() as usize];
                    blocked &= blocked - 1;
                }
                counts[n - lost] += 1;
            }
            counts
        })
        .collect();
    let mut counts = vec![0u64; n + 1];
    for p in partial {
        counts.iter_mut().zip(p).for_each(|(a, b)| *a += b);
    }
    Ok(Estimate { counts, samples })
}

fn build(model: &TrapModel, fs: &[Arc<Forbid>]) -> Sampler {
    match model {
        TrapModel::Fixed(f) => {
            let mut sig: std::collections::BTreeMap<u32, u64> = Default::default();
            for (i, fb) in fs.iter().enumerate() {
                let Forbid::Fixed(ids) = &**fb else {
                    unreachable!()
                };
                for &t in ids {
                    *sig.entry(t).or_default() |= 1u64 << i;
                }
            }
            let uniform = f.uniform_p();
            Sampler::Fixed {
                traps: sig.into_iter().map(|(t, m)| (f.p[t as usize], m)).collect(),
                uniform,
            }
        }
        TrapModel::Variable(v) => {
            let mut mask: std::collections::BTreeMap<u32, u64> = Default::default();
            for (i, fb) in fs.iter().enumerate() {
                let Forbid::Variable(ids) = &**fb else {
                    unreachable!()
                };
                for &s in ids {
                    *mask.entry(s).or_default() |= 1u64 << i;
                }
            }
            let mut traps: std::collections::BTreeMap<u32, Vec<(f64, u64)>> = Default::default();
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
            Sampler::Variable { traps }
        }
        TrapModel::VariableDisc(vd) => {
            let per_path: Vec<&Vec<u32>> = fs
                .iter()
                .map(|f| match &**f {
                    Forbid::VariableDisc(j) => j,
                    _ => unreachable!(),
                })
                .collect();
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

fn sample<R: Rng>(s: &Sampler, rng: &mut R) -> u64 {
    let mut blocked = 0u64;
    match s {
        Sampler::Fixed {
            traps,
            uniform: Some(p),
        } => {
            let mut i = skip(*p, rng);
            while i < traps.len() as u64 {
                blocked |= traps[i as usize].1;
                i = i.saturating_add(1).saturating_add(skip(*p, rng));
            }
        }
        Sampler::Fixed {
            traps,
            uniform: None,
        } => {
            for &(p, m) in traps {
                if rng.random::<f64>() < p {
                    blocked |= m;
                }
            }
        }
        Sampler::Variable { traps } => {
            for outs in traps {
                let u: f64 = rng.random();
                if let Some(&(_, m)) = outs.iter().find(|o| u < o.0) {
                    blocked |= m;
                }
            }
        }
        Sampler::VariableDisc { p, q, jmin } => {
            let mut c = skip(*p, rng);
            while c < jmin.len() as u64 {
                let radius = if *q >= 1.0 {
                    0.0
                } else {
                    ((1.0 - rng.random::<f64>()).ln() / (1.0 - q).ln()).floor()
                };
                for (i, &j) in jmin[c as usize].iter().enumerate() {
                    if (j as f64) <= radius {
                        blocked |= 1u64 << i;
                    }
                }
                c = c.saturating_add(1).saturating_add(skip(*p, rng));
            }
        }
    }
    blocked
}
