//! The heuristic pipeline of the paper's Algorithm 1: generation, selection, replacement, and
//! improvement (shortening with escapes), for robots with any mix of starts and goals.
//!
//! Candidates are generated per distinct (start, goal) pair, and a robot only ever gets a path
//! of its own pair. Every random choice comes from ChaCha8 streams of the seed, so the same seed
//! gives the same plan, bit for bit.

use super::generate::{generate, Generator};
use super::improve::{Candidate, Improver, Mode, DEFAULT_WINDOW};
use super::select::{select, Selector};
use crate::eval::{evaluate, Evaluation, Method};
use crate::graph::VertexId;
use crate::problem::{Problem, Robot};
use crate::report::Phase;
use crate::traps::{disc::build_disc, Forbid, ForbidScratch, TrapModel};
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::Instant;

/// Options of the heuristic planner (SPEC section 4 flags).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeuristicOptions {
    /// Candidate generator (`--generate`, `--penalty-factor`).
    pub generate: Generator,
    /// Initial selection (`--select`).
    pub select: Selector,
    /// Number of candidates `w` (`--candidates`).
    pub candidates: usize,
    /// Number of local maxima `T` (`--local-maxima`).
    pub local_maxima: usize,
    /// Local search (`--improve`).
    pub improve: Mode,
    /// Seed (`--seed`).
    pub seed: u64,
    /// Longest subpath (in vertices) that shortening replaces.
    pub window: usize,
}

impl Default for HeuristicOptions {
    fn default() -> Self {
        HeuristicOptions {
            generate: Generator::Penalty { factor: 2.0 },
            select: Selector::FirstN,
            candidates: 100,
            local_maxima: 3,
            improve: Mode::Joint,
            seed: 1,
            window: DEFAULT_WINDOW,
        }
    }
}

/// A finished plan.
#[derive(Debug, Clone)]
pub struct PlanOutcome {
    /// One path per robot.
    pub paths: Vec<Vec<VertexId>>,
    /// Exact evaluation of the paths.
    pub evaluation: Evaluation,
    /// Phases with timings and `Survive_k`.
    pub phases: Vec<Phase>,
    /// Number of `Survive_k` evaluations during local search.
    pub evaluations: u64,
}

fn ms(t: Instant) -> f64 {
    (t.elapsed().as_secs_f64() * 1e6).round() / 1e3
}

/// Forbidden sets as trap-id lists for survivability selection (variable-disc uses a fixed disc
/// of its mean radius).
fn selection_forbids(
    problem: &Problem,
    paths: &[Vec<VertexId>],
    forbids: &[Arc<Forbid>],
) -> (Vec<Vec<u32>>, usize) {
    match &problem.traps {
        TrapModel::Fixed(f) => (forbids.iter().map(|f| ids(f).to_vec()).collect(), f.p.len()),
        TrapModel::Variable(v) => (
            forbids.iter().map(|f| ids(f).to_vec()).collect(),
            v.shape_p.len(),
        ),
        TrapModel::VariableDisc(vd) => {
            let model = TrapModel::Fixed(build_disc(&problem.map, vd.mean_radius, vd.p));
            let mut scratch = ForbidScratch::default();
            let fs = paths
                .iter()
                .map(|p| ids(&model.forbid(&problem.map.graph, p, &mut scratch)).to_vec())
                .collect();
            (fs, problem.map.graph.num_vertices())
        }
    }
}

fn ids(f: &Forbid) -> &[u32] {
    match f {
        Forbid::Fixed(v) | Forbid::Variable(v) => v,
        Forbid::VariableDisc(_) => &[],
    }
}

/// Plans paths for `problem` maximising `Survive_k` with the paper's heuristic (Algorithm 1).
///
/// Returns the paths, their exact evaluation and the phases. Errors when `n` exceeds the exact
/// evaluator's limit.
///
/// ```
/// use ksurv::plan::heuristic::{plan, HeuristicOptions};
/// let problem = ksurv::paper::environment(1, 3, 1);
/// let out = plan(&problem, 1, &HeuristicOptions { candidates: 10, ..Default::default() }).unwrap();
/// assert_eq!(out.paths.len(), 3);
/// assert!(out.evaluation.survive_k(1) > 0.5);
/// ```
pub fn plan(problem: &Problem, k: usize, opts: &HeuristicOptions) -> Result<PlanOutcome> {
    let n = problem.n();
    if n > crate::eval::MAX_EXACT_PATHS {
        return Err(Error::Limit(format!(
            "the planner evaluates exactly and supports at most {} robots, got {n}",
            crate::eval::MAX_EXACT_PATHS
        )));
    }
    let g = &problem.map.graph;
    let mut pairs: Vec<Robot> = Vec::new();
    let pair_of: Vec<usize> = problem
        .robots
        .iter()
        .map(|r| match pairs.iter().position(|p| p == r) {
            Some(i) => i,
            None => {
                pairs.push(*r);
                pairs.len() - 1
            }
        })
        .collect();

    // Generation.
    let t0 = Instant::now();
    let mut scratch = ForbidScratch::default();
    let mut candidates: Vec<Vec<Candidate>> = Vec::with_capacity(pairs.len());
    for (pi, r) in pairs.iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        rng.set_stream(1 + pi as u64);
        let paths = generate(g, r.start, r.goal, opts.candidates, opts.generate, &mut rng);
        if paths.is_empty() {
            return Err(Error::input(
                &problem.file,
                "robots",
                format!("goal {} is unreachable from start {}", r.goal, r.start),
            ));
        }
        candidates.push(
            paths
                .into_iter()
                .map(|p| {
                    let forbid = Arc::new(problem.traps.forbid(g, &p, &mut scratch));
                    Candidate { path: p, forbid }
                })
                .collect(),
        );
    }
    let gen_ms = ms(t0);

    // Selection.
    let t1 = Instant::now();
    let mut initial: Vec<Vec<VertexId>> = vec![Vec::new(); n];
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    rng.set_stream(1 << 32);
    for (pi, cands) in candidates.iter().enumerate() {
        let slots: Vec<usize> = (0..n).filter(|&i| pair_of[i] == pi).collect();
        let paths: Vec<Vec<VertexId>> = cands.iter().map(|c| c.path.clone()).collect();
        let fs: Vec<Arc<Forbid>> = cands.iter().map(|c| c.forbid.clone()).collect();
        let (sel_ids, num) = if opts.select == Selector::Survivability {
            selection_forbids(problem, &paths, &fs)
        } else {
            (Vec::new(), 0)
        };
        let refs: Vec<&[u32]> = sel_ids.iter().map(Vec::as_slice).collect();
        let chosen = select(
            opts.select,
            g,
            &paths,
            &refs,
            num,
            slots.len(),
            &mut rng,
            None,
        );
        for (slot, c) in slots.into_iter().zip(chosen) {
            initial[slot] = paths[c].clone();
        }
    }
    let sel_ms = ms(t1);

    let mut improver = Improver::new(
        g,
        &problem.traps,
        k,
        initial,
        &pair_of,
        candidates,
        opts.window,
    )?;
    let sel_value = improver.value();

    // Replacement.
    let t2 = Instant::now();
    improver.replacement(opts.improve);
    let rep_value = improver.value();
    let rep_ms = ms(t2);

    // Improvement: shortening and escapes, T local maxima.
    let t3 = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    rng.set_stream(2 << 32);
    let (paths, _) = improver.improve(opts.improve, opts.local_maxima, &mut rng);
    let imp_ms = ms(t3);

    let evaluation = evaluate(&problem.traps, g, &paths, k, Method::Exact)?;
    let phases = vec![
        Phase {
            name: "generation".into(),
            ms: gen_ms,
            survivability: None,
        },
        Phase {
            name: "selection".into(),
            ms: sel_ms,
            survivability: Some(sel_value),
        },
        Phase {
            name: "replacement".into(),
            ms: rep_ms,
            survivability: Some(rep_value),
        },
        Phase {
            name: "improvement".into(),
            ms: imp_ms,
            survivability: Some(evaluation.survive_k(k)),
        },
    ];
    Ok(PlanOutcome {
        paths,
        evaluation,
        phases,
        evaluations: improver.evaluations,
    })
}
