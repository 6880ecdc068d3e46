//! The heuristic pipeline of the paper's Algorithm 1: generation, selection, replacement, and
//! improvement (shortening with escapes), for robots with any mix of starts and goals.
//!
//! Candidates are generated per distinct (start, goal) pair, and a robot only ever gets a path
//! of its own pair. Every random choice comes from ChaCha8 streams of the seed, so the same seed
//! gives the same plan, bit for bit.
//!
//! This module holds the options, the preparation (generation of each pair's candidate pool,
//! with the additions of `pool`) and the planner's entry points; one team's selection and
//! local search are in `team`, and the polish and the restarts of a time limit in `anytime`; the gathering moves in `gather`.

use super::generate::{generate_with, Generator};
use super::improve::{Candidate, Mode, DEFAULT_WINDOW};
use super::paths::PathFinder;
use super::pool::{add_risk_aware, add_safest};
use super::safest::{planner_table, ArcTraps};
use super::select::Selector;
use super::team::Team;
use crate::eval::{evaluate_with_forbids, Evaluation, Method};
use crate::graph::VertexId;
use crate::problem::{Problem, Robot};
use crate::progress::{Deadline, Progress, Silent, Stage, Update};
use crate::report::Phase;
use crate::traps::ForbidScratch;
use crate::{Error, Result};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::Instant;

/// Options of the heuristic planner (the flags of `ksurv plan`).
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
    /// Stop generating and improving after this long and return the best plan so far
    /// (`--time-limit`). A plan cut short depends on the machine's speed.
    pub time_limit: Option<std::time::Duration>,
    /// Most distinct routes the plan may use (`--max-routes`). Up to this many robots, each
    /// robot has a slot of its own (the paper's setting); past it, robots share weighted routes
    /// and local search also moves robots between routes, so that the cost of a move does not
    /// grow with `n`. At most [`MAX_EXACT_PATHS`](crate::eval::MAX_EXACT_PATHS); raised to the
    /// number of distinct (start, goal) pairs when there are more, as each needs a route.
    pub max_routes: usize,
}

/// Default of [`HeuristicOptions::max_routes`].
pub const DEFAULT_MAX_ROUTES: usize = 12;

/// Trap-list entries a second of one core sweeps (a deliberately low estimate), for the time
/// the risk-aware candidates' charge takes under a deadline.
const RISK_WORK_PER_SECOND: f64 = 5e7;

/// The team sizes whose plans seed larger teams: `5 · 2^j`.
const LADDER_BASE: usize = 5;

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
            time_limit: None,
            max_routes: DEFAULT_MAX_ROUTES,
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
    /// Did `time_limit` cut the plan short?
    pub stopped_early: bool,
}

pub(super) fn ms(t: Instant) -> f64 {
    (t.elapsed().as_secs_f64() * 1e6).round() / 1e3
}

/// Plans paths for `problem` maximising `Survive_k` with the paper's heuristic (Algorithm 1).
///
/// Returns the paths, their exact evaluation and the phases. Errors with `improve: Paper` past
/// 24 robots, or past 24 distinct (start, goal) pairs.
///
/// ```
/// use ksurv::plan::heuristic::{plan, HeuristicOptions};
/// let problem = ksurv::paper::environment(1, 3, 1);
/// let out = plan(&problem, 1, &HeuristicOptions { candidates: 10, ..Default::default() }).unwrap();
/// assert_eq!(out.paths.len(), 3);
/// assert!(out.evaluation.survive_k(1) > 0.2);
/// ```
pub fn plan(problem: &Problem, k: usize, opts: &HeuristicOptions) -> Result<PlanOutcome> {
    plan_with_progress(problem, k, opts, &Silent)
}

/// [`plan`], reporting to `progress`; a `false` answer stops the plan early, like the time
/// limit: the best plan so far is returned with `stopped_early`.
pub fn plan_with_progress(
    problem: &Problem,
    k: usize,
    opts: &HeuristicOptions,
    progress: &dyn Progress,
) -> Result<PlanOutcome> {
    let prepared = prepare_with_progress(problem, opts, progress)?;
    plan_prepared_with_progress(problem, k, opts, prepared, None, progress)
}

/// The generation phase on its own: every robot pair's candidates with their forbidden sets,
/// and how long they took.
///
/// It depends only on the problem's map, traps and robots, `opts.generate`, `opts.candidates`,
/// `opts.seed` and whether `opts.improve` is [`Mode::Joint`] (which adds risk-aware
/// candidates), never on `k` or the selection, so one [`Prepared`] can serve many plans.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Distinct (start, goal) pairs, in order of first robot.
    pub pairs: Vec<Robot>,
    /// Each robot's pair index.
    pub pair_of: Vec<usize>,
    /// Each pair's candidates.
    pub candidates: Vec<Vec<Candidate>>,
    /// Wall-clock milliseconds of the generation (reported as the `generation` phase).
    pub ms: f64,
    /// When the whole plan must stop (`opts.time_limit` from the start of generation).
    pub deadline: Option<Instant>,
    /// Did the deadline cut generation short?
    pub stopped_early: bool,
    /// The safest-route table ([`super::safest::planner_table`], joint mode only), built once
    /// here for the candidates and kept for the plan's polish and anytime rounds.
    pub safest: Option<Arc<ArcTraps>>,
}

/// Runs the generation phase of [`plan`] (same seeding, same candidates).
///
/// Errors when `max_routes` is outside `1..=`[`MAX_EXACT_PATHS`](crate::eval::MAX_EXACT_PATHS),
/// when the paper's local search is asked for more robots than that, or when a goal is
/// unreachable.
///
/// ```
/// use ksurv::plan::heuristic::{plan, plan_prepared, prepare, HeuristicOptions};
/// let problem = ksurv::paper::environment(1, 3, 1);
/// let opts = HeuristicOptions { candidates: 10, ..Default::default() };
/// let prepared = prepare(&problem, &opts).unwrap();
/// let a = plan_prepared(&problem, 1, &opts, prepared.clone(), None).unwrap();
/// assert_eq!(a.paths, plan(&problem, 1, &opts).unwrap().paths);
/// ```
pub fn prepare(problem: &Problem, opts: &HeuristicOptions) -> Result<Prepared> {
    prepare_with_progress(problem, opts, &Silent)
}

/// [`prepare`], reporting to `progress` after each (start, goal) pair's candidates.
pub fn prepare_with_progress(
    problem: &Problem,
    opts: &HeuristicOptions,
    progress: &dyn Progress,
) -> Result<Prepared> {
    let n = problem.n();
    let max = crate::eval::MAX_EXACT_PATHS;
    if opts.max_routes == 0 || opts.max_routes > max {
        return Err(Error::input(
            &problem.file,
            "max_routes",
            format!("{} is outside 1..={max}", opts.max_routes),
        ));
    }
    if opts.improve == Mode::Paper && n > max {
        return Err(Error::Limit(format!(
            "the paper's local search moves one robot at a time and supports at most {max} robots, got {n}; use the joint local search"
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
    let deadline = opts.time_limit.map(|d| t0 + d);
    let mut scratch = ForbidScratch::default();
    let mut candidates: Vec<Vec<Candidate>> = Vec::with_capacity(pairs.len());
    let mut cancelled = false;
    let mut finders: Vec<PathFinder<'_>> = Vec::with_capacity(pairs.len());
    let update = |done: usize| Update {
        stage: Stage::Generation,
        fraction: Some(done as f64 / pairs.len() as f64),
        best: None,
        bound: None,
        robots: n,
    };
    for (pi, r) in pairs.iter().enumerate() {
        // The time limit and the sink's cancel are checked between paths and between forbidden
        // sets (a variable-disc set on a big map takes milliseconds); a generation cut short
        // still gives every pair one candidate.
        let stop = Deadline::with_sink(deadline, progress, update(pi));
        if cancelled {
            stop.cancel();
        }
        let want = if cancelled { 1 } else { opts.candidates };
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        rng.set_stream(1 + pi as u64);
        let mut finder = PathFinder::new(g);
        let paths = generate_with(
            &mut finder,
            r.start,
            r.goal,
            want,
            opts.generate,
            &mut rng,
            &stop,
        );
        finders.push(finder);
        if paths.is_empty() {
            return Err(Error::input(
                &problem.file,
                "robots",
                format!("goal {} is unreachable from start {}", r.goal, r.start),
            ));
        }
        // A further set only when the last one's time still fits before the deadline (a set
        // is not interrupted).
        let mut list = Vec::with_capacity(paths.len());
        let mut last = std::time::Duration::ZERO;
        for p in paths {
            let late = deadline.is_some_and(|d| Instant::now() + last >= d);
            if !list.is_empty() && (late || stop.reached()) {
                break;
            }
            let t = Instant::now();
            let forbid = Arc::new(problem.traps.forbid(g, &p, &mut scratch));
            last = t.elapsed();
            list.push(Candidate { path: p, forbid });
        }
        candidates.push(list);
        cancelled |= stop.cancelled() || !progress.update(&update(pi + 1));
    }
    let expired = || cancelled || deadline.is_some_and(|d| Instant::now() >= d);
    // The risk-aware candidates' trap charge sweeps every trap list, which on a big map with
    // wide discs takes minutes: under a deadline, only when its estimate fits half the time left.
    let charge_fits = || {
        deadline.is_none_or(|d| {
            let left = d.saturating_duration_since(Instant::now()).as_secs_f64();
            super::safest::risk_work(g, &problem.traps)
                .is_none_or(|w| w <= left / 2.0 * RISK_WORK_PER_SECOND)
        })
    };
    if opts.improve == Mode::Joint && !expired() && charge_fits() {
        add_risk_aware(
            problem,
            &pairs,
            &finders,
            deadline,
            &mut candidates,
            &mut scratch,
        );
    }
    let safest = (opts.improve == Mode::Joint && !expired())
        .then(|| planner_table(g, &problem.traps).map(Arc::new))
        .flatten();
    if let Some(table) = &safest {
        add_safest(
            problem,
            table,
            &pairs,
            deadline,
            &mut candidates,
            &mut scratch,
        );
    }
    if n > max && pairs.len() > max {
        return Err(Error::Limit(format!(
            "the planner supports at most {max} distinct (start, goal) pairs, got {} among n = {n} robots",
            pairs.len()
        )));
    }
    let stopped_early = expired();
    Ok(Prepared {
        pairs,
        pair_of,
        candidates,
        ms: ms(t0),
        deadline,
        stopped_early,
        safest,
    })
}

/// Selection, replacement and improvement of [`plan`] on candidates from [`prepare`] (called
/// with the same problem and options; `opts.generate` and `opts.candidates` are not used here).
///
/// `matrices`, when given, holds each pair's precomputed
/// [`distance_matrix`](super::select::distance_matrix) of its candidates (in `prepared` order)
/// for the remote-* selections, together with the milliseconds it took, which are added to the
/// reported selection time so the phase timings stay those of a full run (it is ignored when it
/// does not match the candidates or the selection does not use it). The `generation` phase
/// reports `prepared.ms`.
pub fn plan_prepared(
    problem: &Problem,
    k: usize,
    opts: &HeuristicOptions,
    prepared: Prepared,
    matrices: Option<(&[Vec<f64>], f64)>,
) -> Result<PlanOutcome> {
    plan_prepared_with_progress(problem, k, opts, prepared, matrices, &Silent)
}

/// [`plan_prepared`], reporting to `progress` (see [`plan_with_progress`]).
pub fn plan_prepared_with_progress(
    problem: &Problem,
    k: usize,
    opts: &HeuristicOptions,
    prepared: Prepared,
    matrices: Option<(&[Vec<f64>], f64)>,
    progress: &dyn Progress,
) -> Result<PlanOutcome> {
    let n = problem.n();
    let g = &problem.map.graph;
    let Prepared {
        pair_of,
        candidates,
        ms: gen_ms,
        deadline,
        stopped_early: gen_stopped,
        safest,
        ..
    } = prepared;
    if pair_of.len() != n || pair_of.iter().any(|&p| p >= candidates.len()) {
        return Err(Error::input(
            &problem.file,
            "robots",
            "the prepared candidates do not match the problem's robots",
        ));
    }
    let remote = matches!(
        opts.select,
        Selector::RemoteClique | Selector::RemoteEdge | Selector::RemotePseudoforest
    );
    let matrices = matrices.filter(|(m, _)| {
        remote
            && m.len() == candidates.len()
            && m.iter()
                .zip(&candidates)
                .all(|(d, c)| d.len() == c.len() * c.len())
    });
    let team = Team {
        problem,
        k,
        opts,
        candidates: &candidates,
        matrices: matrices.map(|(m, _)| m),
        safest: safest.as_deref(),
        deadline,
        progress,
    };

    // The ladder: plans for the first 5, 10, 20, … robots (those of at least k robots), each
    // seeding the next, so that a larger team's plan is never worse than a smaller one's.
    let t1 = Instant::now();
    let mut seed: Option<Vec<Vec<VertexId>>> = None;
    let mut evaluations = 0;
    let mut stopped = false;
    let mut size = LADDER_BASE;
    while size < n && opts.improve == Mode::Joint {
        if size >= k && !stopped && deadline.is_none_or(|d| Instant::now() < d) {
            let run = team.run(&pair_of[..size], seed.as_deref())?;
            evaluations += run.evaluations;
            stopped |= run.stopped_early;
            seed = Some(run.paths);
        }
        size *= 2;
    }
    let ladder_ms = ms(t1);
    let mut run = team.run(&pair_of, seed.as_deref())?;
    // The routes safened once more, after local search moved them.
    if opts.improve == Mode::Joint && !run.stopped_early {
        let t = Instant::now();
        if let Some(better) = super::anytime::polish(&team, &pair_of, &run)? {
            evaluations += better.evaluations;
            run.paths = better.paths;
            run.value = better.value;
        }
        run.imp_ms += ms(t);
    }
    // Anytime: with a time limit, restarts around the best plan until the limit.
    if opts.improve == Mode::Joint && !stopped && !run.stopped_early {
        if let Some(deadline) = deadline {
            let t = Instant::now();
            let more = super::anytime::restarts(&team, &pair_of, &run, deadline)?;
            evaluations += more.evaluations;
            stopped |= more.stopped_early;
            if more.value > run.value {
                run.paths = more.paths;
                run.value = more.value;
            }
            run.imp_ms += ms(t);
        }
    }
    if k == n && opts.improve == Mode::Joint {
        let t = Instant::now();
        evaluations += super::gather::gather(
            problem,
            k,
            &pair_of,
            &candidates,
            &mut run.paths,
            &mut run.value,
        )?;
        run.imp_ms += ms(t);
    } else if k < n && opts.improve == Mode::Joint && super::gather::pairs_apply(problem) {
        let t = Instant::now();
        let out = super::gather::pair_up(
            problem,
            k,
            &pair_of,
            &candidates,
            &mut run.paths,
            &mut run.value,
            deadline,
        )?;
        evaluations += out.0;
        stopped |= out.1;
        run.imp_ms += ms(t);
    }
    let sel_ms = run.sel_ms + ladder_ms + matrices.map_or(0.0, |(_, t)| t);
    // The final paths' sets: their candidates' where they are candidates, else computed (once
    // per distinct path).
    let mut known: std::collections::HashMap<&[VertexId], Arc<crate::traps::Forbid>> =
        Default::default();
    for (path, &pi) in run.paths.iter().zip(&pair_of) {
        if !known.contains_key(path.as_slice()) {
            let f = candidates[pi]
                .iter()
                .find(|c| c.path == *path)
                .map(|c| c.forbid.clone())
                .unwrap_or_else(|| {
                    Arc::new(problem.traps.forbid(g, path, &mut Default::default()))
                });
            known.insert(path.as_slice(), f);
        }
    }
    let fs = run
        .paths
        .iter()
        .map(|p| known[p.as_slice()].clone())
        .collect();
    let evaluation = evaluate_with_forbids(&problem.traps, g, &run.paths, fs, k, Method::Exact)?;
    let phases = vec![
        Phase {
            name: "generation".into(),
            ms: gen_ms,
            survivability: None,
        },
        Phase {
            name: "selection".into(),
            ms: sel_ms,
            survivability: Some(run.sel_value),
        },
        Phase {
            name: "replacement".into(),
            ms: run.rep_ms,
            survivability: Some(run.rep_value),
        },
        Phase {
            name: "improvement".into(),
            ms: run.imp_ms,
            survivability: Some(evaluation.survive_k(k)),
        },
    ];
    Ok(PlanOutcome {
        paths: run.paths,
        evaluation,
        phases,
        evaluations: evaluations + run.evaluations,
        stopped_early: gen_stopped || stopped || run.stopped_early,
    })
}
