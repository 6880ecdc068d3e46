//! Computing k-survivability (paper section III): the survivor distribution of a list of paths.
//!
//! Five methods sit behind [`evaluate`]:
//! * [`exact`]: signatures + zeta/Möbius transform (fixed traps) or a DP over blocked masks
//!   (variable traps); incremental, for the planner. Up to [`MAX_EXACT_PATHS`] paths.
//! * [`lattice`]: exact under lists of models and soft hazards, over the lattice of how many
//!   robots of each distinct path are alive.
//! * [`inclusion_exclusion`]: the paper's formula, literally, for fidelity and cross-checks.
//! * [`window`]: exact along a sweep of the paths, for many distinct paths whose traps each
//!   reach few of them.
//! * [`monte_carlo`]: seeded sampling of trap realisations, with a Wilson interval.
//!
//! [`Method::Exact`] uses the lattice for composite models (lists of models, soft hazards), else
//! the cheaper of the subset transform and the window sweep, and falls back to Monte Carlo
//! (flagged `exact = false`, with its interval) when none fits the limits.

mod classes;
pub mod exact;
pub mod inclusion_exclusion;
pub mod lattice;
pub mod monte_carlo;
pub mod report;
mod subsets;
pub mod window;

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

/// Up to this many distinct paths, exact evaluation always uses the subset transform.
pub const SUBSET_ALWAYS: usize = 16;

/// Most work (estimated elementary operations) exact evaluation may take before falling back to
/// Monte Carlo: about ten seconds on one core.
pub const MAX_EXACT_WORK: f64 = 2e10;

/// Most table entries (8 bytes each) the window sweep may hold: 2^27, 1 GiB.
pub const MAX_WINDOW_ENTRIES: f64 = (1u64 << 27) as f64;

/// Samples of the Monte Carlo fallback (seed [`FALLBACK_SEED`]).
pub const FALLBACK_SAMPLES: u64 = 1_000_000;

/// Seed of the Monte Carlo fallback.
pub const FALLBACK_SEED: u64 = 1;

/// Which evaluator produced an [`Evaluation`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Evaluator {
    /// Signatures and the zeta/Möbius (subset) transform, or the DP over blocked sets for
    /// variable traps: `O(m · 2^m)` for `m` distinct paths.
    SubsetTransform,
    /// The window sweep of [`window`].
    WindowSweep,
    /// The lattice of robots alive per distinct path ([`lattice`]), for lists of models and
    /// soft hazards.
    Lattice,
    /// The paper's inclusion–exclusion formula.
    InclusionExclusion,
    /// Monte Carlo sampling (not exact).
    MonteCarlo,
}

impl Evaluator {
    /// The name used in outputs.
    ///
    /// ```
    /// assert_eq!(ksurv::eval::Evaluator::WindowSweep.name(), "window-sweep");
    /// ```
    pub fn name(&self) -> &'static str {
        match self {
            Evaluator::SubsetTransform => "subset-transform",
            Evaluator::WindowSweep => "window-sweep",
            Evaluator::Lattice => "lattice",
            Evaluator::InclusionExclusion => "inclusion-exclusion",
            Evaluator::MonteCarlo => "monte-carlo",
        }
    }

    /// Is the figure exact?
    pub fn is_exact(&self) -> bool {
        *self != Evaluator::MonteCarlo
    }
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
    /// The evaluator that produced the figures ([`Evaluator::is_exact`] says whether they are
    /// exact).
    pub evaluator: Evaluator,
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

/// Forbidden sets of many paths (one computed per distinct path, shared by identical ones).
pub fn forbids(model: &TrapModel, graph: &Graph, paths: &[Vec<VertexId>]) -> Vec<Arc<Forbid>> {
    let mut scratch = ForbidScratch::default();
    let mut seen: std::collections::HashMap<&[VertexId], Arc<Forbid>> = Default::default();
    paths
        .iter()
        .map(|p| {
            seen.entry(p.as_slice())
                .or_insert_with(|| Arc::new(model.forbid(graph, p, &mut scratch)))
                .clone()
        })
        .collect()
}

/// Evaluates paths under a model. `k` is used by Monte Carlo for its interval.
///
/// ```
/// use ksurv::eval::{evaluate, Method};
/// use ksurv::traps::{FixedTraps, TrapModel};
/// let g = ksurv::graph::Graph::from_edges(vec![[0.0, 0.0], [1.0, 0.0]], &[(0, 1, 1.0)]);
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![1], 0.25)], 2).unwrap());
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
    evaluate_with_forbids(model, graph, paths, forbids(model, graph, paths), k, method)
}

/// [`evaluate`] with the paths' forbidden sets already computed (`fs[i]` must be
/// `model.forbid(graph, &paths[i])`; a planner keeps its candidates' sets, which on big maps
/// take longer to compute again than to evaluate).
pub fn evaluate_with_forbids(
    model: &TrapModel,
    graph: &Graph,
    paths: &[Vec<VertexId>],
    fs: Vec<Arc<Forbid>>,
    k: usize,
    method: Method,
) -> Result<Evaluation> {
    // Robots on one path share its forbidden set (`forbids`): compute its survival once. The
    // sets live in `fs` throughout, so their addresses identify them.
    let mut memo: std::collections::HashMap<*const Forbid, f64> = Default::default();
    let survival = fs
        .iter()
        .map(|f| {
            *memo
                .entry(Arc::as_ptr(f))
                .or_insert_with(|| model.survival(f))
        })
        .collect();
    let (distribution, confidence_interval, evaluator) = match method {
        Method::Exact => {
            let (d, ci, e, _) = exact_auto(model, graph, paths, &fs, k, None)?;
            (d, ci, e)
        }
        Method::InclusionExclusion => (
            inclusion_exclusion::distribution(model, &fs)?,
            None,
            Evaluator::InclusionExclusion,
        ),
        Method::MonteCarlo { samples, seed } => {
            let est = monte_carlo::estimate(model, &fs, samples, seed)?;
            let ci = est.wilson(k);
            (est.distribution(), Some(ci), Evaluator::MonteCarlo)
        }
    };
    Ok(Evaluation {
        distribution,
        survival,
        confidence_interval,
        evaluator,
    })
}

/// Estimated elementary operations a second of one core does, the calibration of
/// [`MAX_EXACT_WORK`]: under a deadline an exact evaluator runs only when its work fits half of
/// the time left at this rate.
pub const WORK_PER_SECOND: f64 = MAX_EXACT_WORK / 10.0;

/// The figures of [`Method::Exact`], with the samples the Monte Carlo fallback drew when it was
/// used (`Some`), stopping at `deadline`.
pub(crate) type AutoEvaluation = (Vec<f64>, Option<[f64; 2]>, Evaluator, Option<u64>);

/// The exact method that fits (in the time left before `deadline`, if any), or the Monte Carlo
/// fallback, which stops drawing at `deadline`.
pub(crate) fn exact_auto(
    model: &TrapModel,
    graph: &Graph,
    paths: &[Vec<VertexId>],
    fs: &[Arc<Forbid>],
    k: usize,
    deadline: Option<std::time::Instant>,
) -> Result<AutoEvaluation> {
    let fallback = || -> Result<AutoEvaluation> {
        let est =
            monte_carlo::estimate_until(model, fs, FALLBACK_SAMPLES, FALLBACK_SEED, deadline)?;
        let ci = est.wilson(k);
        Ok((
            est.distribution(),
            Some(ci),
            Evaluator::MonteCarlo,
            Some(est.samples),
        ))
    };
    let fits = |work: f64| {
        deadline.is_none_or(|d| {
            let left = d.saturating_duration_since(std::time::Instant::now());
            work <= left.as_secs_f64() / 2.0 * WORK_PER_SECOND
        })
    };
    // Robots on identical paths become one weighted class.
    let mut distinct: Vec<Arc<Forbid>> = Vec::new();
    let mut weights: Vec<usize> = Vec::new();
    let mut first: Vec<usize> = Vec::new();
    let mut index: std::collections::HashMap<&Forbid, usize> = Default::default();
    for (i, f) in fs.iter().enumerate() {
        match index.get(&**f) {
            Some(&c) => weights[c] += 1,
            None => {
                index.insert(f, distinct.len());
                distinct.push(f.clone());
                weights.push(1);
                first.push(i);
            }
        }
    }
    let m = distinct.len();
    let n = fs.len();
    let subset = |distinct: Vec<Arc<Forbid>>, weights: Vec<usize>| -> Result<Vec<f64>> {
        let mut ev = exact::ExactEvaluator::with_weights(model, weights)?;
        for (i, f) in distinct.into_iter().enumerate() {
            ev.set_path(i, f);
        }
        Ok(ev.distribution())
    };
    if model.composite().is_some() {
        // The lattice of robots per path, within its limits; past them, Monte Carlo.
        let sets: Vec<&crate::traps::CompositeForbid> = distinct
            .iter()
            .filter_map(|f| match &**f {
                Forbid::Composite(c) => Some(&**c),
                _ => None,
            })
            .collect();
        let size = lattice::lattice_size(&sets, &weights);
        if n <= MAX_EXACT_PATHS && size.is_some_and(|l| fits(l as f64 * m as f64)) {
            return Ok((subset(distinct, weights)?, None, Evaluator::Lattice, None));
        }
        return fallback();
    }
    if m <= SUBSET_ALWAYS && fits(m as f64 * 2f64.powi(m as i32) * 4.0) {
        return Ok((
            subset(distinct, weights)?,
            None,
            Evaluator::SubsetTransform,
            None,
        ));
    }
    let subset_work = if m <= MAX_EXACT_PATHS {
        m as f64 * 2f64.powi(m as i32) * 4.0
    } else {
        f64::INFINITY
    };
    let classes: Vec<&Forbid> = distinct.iter().map(|f| &**f).collect();
    let centroids: Vec<[f64; 2]> = first
        .iter()
        .map(|&i| {
            let p = &paths[i];
            let s = p.iter().fold([0.0, 0.0], |a, &v| {
                let c = graph.coord(v);
                [a[0] + c[0], a[1] + c[1]]
            });
            let l = p.len().max(1) as f64;
            [s[0] / l, s[1] / l]
        })
        .collect();
    let sweep = window::plan_sweep(model, &classes, &weights, Some(&centroids)).filter(|s| {
        s.width < 40 && 2f64.powi(s.width as i32) * (n + 1) as f64 <= MAX_WINDOW_ENTRIES
    });
    let window_work = sweep.as_ref().map_or(f64::INFINITY, |s| s.cost);
    let work = subset_work.min(window_work);
    if work <= MAX_EXACT_WORK && fits(work) {
        if subset_work <= window_work {
            return Ok((
                subset(distinct, weights)?,
                None,
                Evaluator::SubsetTransform,
                None,
            ));
        }
        let sweep = sweep.expect("finite work has a sweep");
        let d = window::distribution(model, &classes, &weights, &sweep)
            .expect("a planned sweep evaluates");
        return Ok((d, None, Evaluator::WindowSweep, None));
    }
    fallback()
}
