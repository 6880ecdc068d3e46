//! Computing k-survivability (paper section III): the survivor distribution of a list of paths.
//!
//! Three methods sit behind [`evaluate`]:
//! * [`exact`]: signatures + zeta/Möbius transform (fixed traps) or a DP over blocked masks
//!   (variable traps); incremental, for the planner. Up to [`MAX_EXACT_PATHS`] paths.
//! * [`inclusion_exclusion`]: the paper's formula, literally, for fidelity and cross-checks.
//! * [`monte_carlo`]: seeded sampling of trap realisations, with a Wilson interval.

pub mod exact;
pub mod inclusion_exclusion;
pub mod monte_carlo;

use crate::graph::{Graph, VertexId};
use crate::traps::{Forbid, ForbidScratch, TrapModel};
use crate::Result;
use std::sync::Arc;

/// Largest `n` that exact evaluation accepts (its tables have `2^n` entries).
pub const MAX_EXACT_PATHS: usize = 24;

/// How to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Exact, fast (default).
    Exact,
    /// The paper's inclusion–exclusion formula.
    InclusionExclusion,
    /// Monte Carlo sampling.
    MonteCarlo {
        /// Number of sampled realisations.
        samples: u64,
        /// RNG seed.
        seed: u64,
    },
}

/// The result of an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// `d[j] = Pr(exactly j paths are not blocked)`, `j = 0..=n` (estimated for Monte Carlo).
    pub distribution: Vec<f64>,
    /// `Pr(P_i)` of each path alone (exact for every method).
    pub survival: Vec<f64>,
    /// For Monte Carlo: the 95% Wilson interval of `Survive_k`.
    pub confidence_interval: Option<[f64; 2]>,
}

impl Evaluation {
    /// `Survive_k = Σ_{j ≥ k} d[j]`.
    pub fn survive_k(&self, k: usize) -> f64 {
        survive_k(&self.distribution, k)
    }
}

/// `Σ_{j ≥ k} d[j]`, summed from the top.
///
/// ```
/// assert_eq!(ksurv::eval::survive_k(&[0.5, 0.25, 0.25], 1), 0.5);
/// ```
pub fn survive_k(distribution: &[f64], k: usize) -> f64 {
    distribution.iter().skip(k).rev().sum::<f64>().min(1.0)
}

/// Forbidden sets of many paths (each computed once).
pub fn forbids(model: &TrapModel, graph: &Graph, paths: &[Vec<VertexId>]) -> Vec<Arc<Forbid>> {
    let mut scratch = ForbidScratch::default();
    paths
        .iter()
        .map(|p| Arc::new(model.forbid(graph, p, &mut scratch)))
        .collect()
}

/// Evaluates paths under a model. `k` is used by Monte Carlo for its interval.
///
/// ```
/// use ksurv::eval::{evaluate, Method};
/// use ksurv::traps::{FixedTraps, TrapModel};
/// let g = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0], [1.0, 0.0]], &[(0, 1, 1.0)]);
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![1], 0.25)], 2));
/// let e = evaluate(&model, &g, &[vec![0, 1], vec![0, 1]], 1, Method::Exact).unwrap();
/// assert_eq!(e.distribution, vec![0.25, 0.0, 0.75]);
/// ```
pub fn evaluate(
    model: &TrapModel,
    graph: &Graph,
    paths: &[Vec<VertexId>],
    k: usize,
    method: Method,
) -> Result<Evaluation> {
    let fs = forbids(model, graph, paths);
    let survival = fs.iter().map(|f| model.survival(f)).collect();
    let (distribution, confidence_interval) = match method {
        Method::Exact => {
            // Robots on identical paths become one weighted slot, so many robots on few distinct
            // paths stay within the exact limit.
            let mut distinct: Vec<Arc<Forbid>> = Vec::new();
            let mut weights: Vec<usize> = Vec::new();
            for f in fs {
                match distinct.iter().position(|d| **d == *f) {
                    Some(i) => weights[i] += 1,
                    None if distinct.len() == MAX_EXACT_PATHS => {
                        return Err(crate::Error::Limit(format!(
                            "exact evaluation supports at most {MAX_EXACT_PATHS} distinct paths, got more among n = {}; use --method monte-carlo",
                            paths.len()
                        )))
                    }
                    None => {
                        distinct.push(f);
                        weights.push(1);
                    }
                }
            }
            let mut ev = exact::ExactEvaluator::with_weights(model, weights)?;
            for (i, f) in distinct.into_iter().enumerate() {
                ev.set_path(i, f);
            }
            (ev.distribution(), None)
        }
        Method::InclusionExclusion => (inclusion_exclusion::distribution(model, &fs)?, None),
        Method::MonteCarlo { samples, seed } => {
            let est = monte_carlo::estimate(model, &fs, samples, seed)?;
            let ci = est.wilson(k);
            (est.distribution(), Some(ci))
        }
    };
    Ok(Evaluation {
        distribution,
        survival,
        confidence_interval,
    })
}
