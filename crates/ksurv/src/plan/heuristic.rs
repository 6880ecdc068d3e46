//! The heuristic pipeline of the paper's Algorithm 1: generation, selection, replacement, and
//! improvement (shortening with escapes), for robots with any mix of starts and goals.
//!
//! Candidates are generated per distinct (start, goal) pair, and a robot only ever gets a path
//! of its own pair. Every random choice comes from ChaCha8 streams of the seed, so the same seed
//! gives the same plan, bit for bit.

use super::generate::{generate_with, Generator};
use super::improve::{Candidate, Improver, Mode, DEFAULT_WINDOW};
use super::paths::PathFinder;
use super::select::{select, Selector};
use crate::eval::{evaluate, Evaluation, Method};
use crate::graph::VertexId;
use crate::problem::{Problem, Robot};
use crate::progress::{Progress, Silent, Stage, Update};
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

/// Per-vertex charge: each trap's `−ln(1 − p)` spread evenly over its vertices (the complete
/// algorithm's lower-bound charge, paper V.A); `None` for the implicit variable-disc model.
fn vertex_charge(problem: &Problem) -> Option<Vec<f64>> {
    let nv = problem.map.graph.num_vertices();
    let mut c = vec![0.0; nv];
    let mut spread = |vs: &[u32], p: f64| {
        if vs.is_empty() {
            return;
        }
        let w = (-(-p.min(1.0 - 1e-12)).ln_1p()) / vs.len() as f64;
        vs.iter().for_each(|&v| c[v as usize] += w);
    };
    match &problem.traps {
        TrapModel::Fixed(f) => return Some(f.vertex_charge(nv)),
        TrapModel::Variable(v) => {
            (0..v.shape_p.len()).for_each(|s| spread(v.members.row(s), v.shape_p[s]))
        }
        TrapModel::VariableDisc(_) => return None,
    }
    Some(c)
}

/// ksurv's addition to the candidates (joint mode): shortest paths under `length + λ·charge`
/// for a few trade-offs λ, so that safe routes of equal length are available to replacement.
fn add_risk_aware(
    problem: &Problem,
    pairs: &[Robot],
    finders: &[PathFinder<'_>],
    deadline: Option<Instant>,
    candidates: &mut [Vec<Candidate>],
    scratch: &mut ForbidScratch,
) {
    let Some(charge) = vertex_charge(problem) else {
        return;
    };
    let g = &problem.map.graph;
    let mean_len = if g.num_arcs() == 0 {
        1.0
    } else {
        g.arc_lengths().iter().sum::<f64>() / g.num_arcs() as f64
    };
    for (pi, r) in pairs.iter().enumerate() {
        // The generation's finder knows the goal's distances already.
        let mut finder = finders[pi].sibling();
        for lambda in [0.5, 2.0, 8.0, 32.0] {
            let w: Vec<f64> = (0..g.num_arcs())
                .map(|a| {
                    g.arc_lengths()[a]
                        + lambda * mean_len * charge[g.arc_target(a) as usize]
                            / (1.0 + charge[g.arc_target(a) as usize])
                })
                .collect();
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return;
            }
            if let Ok(Some(p)) = finder.find(&w, r.start, r.goal, deadline) {
                if !candidates[pi].iter().any(|c| c.path == p) {
                    let forbid = Arc::new(problem.traps.forbid(g, &p, scratch));
                    candidates[pi].push(Candidate { path: p, forbid });
                }
            }
        }
    }
}

/// Trade-offs `λ` of the safest-route candidates ([`super::safest::safest_routes`]).
const SAFEST_LAMBDAS: [f64; 8] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 32.0, 1000.0];
/// Diverse routes of the trap-space penalty, and its factor.
const SAFEST_DIVERSE: usize = 4;
const SAFEST_FACTOR: f64 = 3.0;

/// ksurv's safest-route candidates (joint mode, [`super::safest`]) on maps of at most
/// [`ASTAR_MIN_VERTICES`](super::paths::ASTAR_MIN_VERTICES) vertices whose arc risks are cheap
/// enough to compute ([`super::safest::MAX_RISK_WORK`]).
fn add_safest(
    problem: &Problem,
    pairs: &[Robot],
    deadline: Option<Instant>,
    candidates: &mut [Vec<Candidate>],
    scratch: &mut ForbidScratch,
) {
    let g = &problem.map.graph;
    // Its searches are plain Dijkstras, many per route: on big maps they would cost seconds.
    if g.num_vertices() > super::paths::ASTAR_MIN_VERTICES
        || super::safest::risk_work(g, &problem.traps)
            .is_none_or(|w| w > super::safest::MAX_RISK_WORK)
    {
        return;
    }
    let Some(table) = super::safest::ArcTraps::new(g, &problem.traps) else {
        return;
    };
    for (pi, r) in pairs.iter().enumerate() {
        let routes = super::safest::safest_routes(
            g,
            &table,
            r.start,
            r.goal,
            &SAFEST_LAMBDAS,
            SAFEST_DIVERSE,
            SAFEST_FACTOR,
            deadline,
        );
        for p in routes {
            if !candidates[pi].iter().any(|c| c.path == p) {
                let forbid = Arc::new(problem.traps.forbid(g, &p, scratch));
                candidates[pi].push(Candidate { path: p, forbid });
            }
        }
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
}

/// Runs the generation phase of [`plan`] (same seeding, same candidates).
///
/// Errors when `n` exceeds the exact evaluator's limit or a goal is unreachable.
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
    for (pi, r) in pairs.iter().enumerate() {
        // A cancelled generation still gives every pair one candidate.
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
            deadline,
        );
        finders.push(finder);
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
        let update = Update {
            stage: Stage::Generation,
            fraction: Some((pi + 1) as f64 / pairs.len() as f64),
            best: None,
            bound: None,
            robots: n,
        };
        cancelled |= !progress.update(&update);
    }
    if opts.improve == Mode::Joint {
        add_risk_aware(
            problem,
            &pairs,
            &finders,
            deadline,
            &mut candidates,
            &mut scratch,
        );
    }
    if opts.improve == Mode::Joint {
        add_safest(problem, &pairs, deadline, &mut candidates, &mut scratch);
    }
    if n > max && pairs.len() > max {
        return Err(Error::Limit(format!(
            "the planner supports at most {max} distinct (start, goal) pairs, got {} among n = {n} robots",
            pairs.len()
        )));
    }
    let stopped_early = cancelled || deadline.is_some_and(|d| Instant::now() >= d);
    Ok(Prepared {
        pairs,
        pair_of,
        candidates,
        ms: ms(t0),
        deadline,
        stopped_early,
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
        if size >= k && !stopped {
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
    let sel_ms = run.sel_ms + ladder_ms + matrices.map_or(0.0, |(_, t)| t);
    let evaluation = evaluate(&problem.traps, g, &run.paths, k, Method::Exact)?;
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

/// What one team's selection and local search share.
pub(super) struct Team<'a> {
    pub(super) problem: &'a Problem,
    pub(super) k: usize,
    pub(super) opts: &'a HeuristicOptions,
    pub(super) candidates: &'a [Vec<Candidate>],
    pub(super) matrices: Option<&'a [Vec<f64>]>,
    pub(super) deadline: Option<Instant>,
    pub(super) progress: &'a dyn Progress,
}

/// One team's plan and its phases.
pub(super) struct TeamRun {
    pub(super) paths: Vec<Vec<VertexId>>,
    /// `Survive_k` of `paths`.
    pub(super) value: f64,
    pub(super) sel_ms: f64,
    pub(super) sel_value: f64,
    pub(super) rep_ms: f64,
    pub(super) rep_value: f64,
    pub(super) imp_ms: f64,
    pub(super) evaluations: u64,
    pub(super) stopped_early: bool,
}

impl Team<'_> {
    /// Selection, replacement and improvement for the robots `pair_of` (each robot's pair).
    /// `seed`, a plan for the first robots of the team, extended to the whole team (each extra
    /// robot on its pair's most used route, or its pair's first candidate), replaces the
    /// selection when it scores higher.
    pub(super) fn run(&self, pair_of: &[usize], seed: Option<&[Vec<VertexId>]>) -> Result<TeamRun> {
        let (problem, opts, k) = (self.problem, self.opts, self.k);
        let g = &problem.map.graph;
        let n = pair_of.len();
        let t1 = Instant::now();
        // Every pair needs a route of its own.
        let pairs = {
            let mut p = pair_of.to_vec();
            p.sort_unstable();
            p.dedup();
            p.len()
        };
        let max_routes = opts.max_routes.max(pairs);
        let weighted = n > max_routes;
        let routes = route_shares(pair_of, self.candidates.len(), max_routes);
        // Each pair's chosen routes, in selection order.
        let mut chosen_by_pair: Vec<Vec<Vec<VertexId>>> = vec![Vec::new(); self.candidates.len()];
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        rng.set_stream(1 << 32);
        for (pi, cands) in self.candidates.iter().enumerate() {
            let robots = pair_of.iter().filter(|&&p| p == pi).count();
            if robots == 0 {
                continue;
            }
            let take = if weighted { routes[pi] } else { robots };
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
                take,
                &mut rng,
                self.matrices.map(|m| m[pi].as_slice()),
            );
            chosen_by_pair[pi] = chosen.into_iter().map(|c| paths[c].clone()).collect();
        }
        let slots: Vec<(usize, usize, Vec<VertexId>)> = if weighted {
            // A pair's robots dealt round robin over its chosen routes.
            chosen_by_pair
                .into_iter()
                .enumerate()
                .flat_map(|(pi, chosen)| {
                    let robots = pair_of.iter().filter(|&&p| p == pi).count();
                    let take = chosen.len();
                    chosen.into_iter().enumerate().map(move |(i, path)| {
                        (pi, robots / take + usize::from(i < robots % take), path)
                    })
                })
                .collect()
        } else {
            // One slot per robot, in robot order: a pair's j-th robot takes its j-th route.
            let mut next = vec![0usize; self.candidates.len()];
            pair_of
                .iter()
                .map(|&pi| {
                    next[pi] += 1;
                    (pi, 1, chosen_by_pair[pi][next[pi] - 1].clone())
                })
                .collect()
        };
        let mut improver = Improver::weighted(
            g,
            &problem.traps,
            k,
            slots,
            pair_of,
            self.candidates.to_vec(),
            opts.window,
        )?;
        let seed_slots = seed
            .map(|seed| seed_slots(&extend(seed, pair_of, self.candidates), pair_of, weighted))
            .filter(|s| !weighted || s.len() <= max_routes);
        if let Some(mut seed_slots) = seed_slots {
            // Free slots, for split moves.
            while weighted && seed_slots.len() < max_routes {
                let (pi, _, p) = seed_slots[0].clone();
                seed_slots.push((pi, 0, p));
            }
            let seeded = Improver::weighted(
                g,
                &problem.traps,
                k,
                seed_slots,
                pair_of,
                self.candidates.to_vec(),
                opts.window,
            )?;
            if seeded.value() > improver.value() {
                improver = seeded;
            }
        }
        let sel_ms = ms(t1);
        let sel_value = improver.value();
        improver.set_deadline(self.deadline);
        let update = Update {
            stage: Stage::Selection,
            fraction: Some(1.0),
            best: Some(sel_value),
            bound: None,
            robots: n,
        };
        let cancelled = !self.progress.update(&update);
        if cancelled {
            improver.set_deadline(Some(Instant::now()));
        }

        // Replacement.
        let t2 = Instant::now();
        improver.set_progress(self.progress, Stage::Replacement);
        improver.replacement(opts.improve);
        let rep_value = improver.value();
        let rep_ms = ms(t2);

        // Improvement: shortening and escapes, T local maxima.
        let t3 = Instant::now();
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        rng.set_stream(2 << 32);
        improver.set_progress(self.progress, Stage::Improvement);
        let (paths, value) = improver.improve(opts.improve, opts.local_maxima, &mut rng);
        Ok(TeamRun {
            paths,
            value,
            sel_ms,
            sel_value,
            rep_ms,
            rep_value,
            imp_ms: ms(t3),
            evaluations: improver.evaluations,
            stopped_early: cancelled || improver.stopped_early(),
        })
    }
}

impl Team<'_> {
    /// Replacement alone (no selection, no shortening) from the plan `paths` of the robots
    /// `pair_of`, with `pool` as each pair's candidates: the plan's value and paths after it.
    pub(super) fn replace_only(
        &self,
        pair_of: &[usize],
        paths: &[Vec<VertexId>],
        pool: Vec<Vec<Candidate>>,
    ) -> Result<(Vec<Vec<VertexId>>, f64, u64)> {
        let problem = self.problem;
        let pairs = {
            let mut p = pair_of.to_vec();
            p.sort_unstable();
            p.dedup();
            p.len()
        };
        let weighted = pair_of.len() > self.opts.max_routes.max(pairs);
        let mut slots = seed_slots(paths, pair_of, weighted);
        // Free slots, for split moves.
        while weighted && slots.len() < self.opts.max_routes.max(pairs) {
            let (pi, _, p) = slots[0].clone();
            slots.push((pi, 0, p));
        }
        let mut improver = Improver::weighted(
            &problem.map.graph,
            &problem.traps,
            self.k,
            slots,
            pair_of,
            pool,
            self.opts.window,
        )?;
        improver.set_deadline(self.deadline);
        improver.replacement(self.opts.improve);
        Ok((improver.paths(), improver.value(), improver.evaluations))
    }
}

/// Routes per pair for `max` routes in all: at least one per pair with robots, the rest in
/// proportion to the robots (largest remainders first, ties to the earlier pair), never more
/// than a pair's robots.
fn route_shares(pair_of: &[usize], pairs: usize, max: usize) -> Vec<usize> {
    let mut robots = vec![0usize; pairs];
    pair_of.iter().for_each(|&p| robots[p] += 1);
    let mut share: Vec<usize> = robots.iter().map(|&r| r.min(1)).collect();
    let mut left = max.saturating_sub(share.iter().sum());
    while left > 0 {
        // The pair with the most robots per route that can still take one.
        let best = (0..pairs)
            .filter(|&p| share[p] < robots[p])
            .max_by(|&a, &b| {
                (robots[a] * share[b])
                    .cmp(&(robots[b] * share[a]))
                    .then(b.cmp(&a))
            });
        let Some(p) = best else { break };
        share[p] += 1;
        left -= 1;
    }
    share
}

/// `seed` (paths of the first robots) extended to every robot of `pair_of`: an extra robot
/// takes its pair's most used route in the seed, or its pair's first candidate.
fn extend(
    seed: &[Vec<VertexId>],
    pair_of: &[usize],
    candidates: &[Vec<Candidate>],
) -> Vec<Vec<VertexId>> {
    let mut out: Vec<Vec<VertexId>> = seed.to_vec();
    for &pi in &pair_of[seed.len()..] {
        let mut counts: Vec<(&Vec<VertexId>, usize)> = Vec::new();
        for (p, &q) in seed.iter().zip(pair_of) {
            if q != pi {
                continue;
            }
            match counts.iter_mut().find(|c| c.0 == p) {
                Some(c) => c.1 += 1,
                None => counts.push((p, 1)),
            }
        }
        let route = counts
            .iter()
            .rev()
            .max_by_key(|c| c.1)
            .map_or_else(|| candidates[pi][0].path.clone(), |c| c.0.clone());
        out.push(route);
    }
    out
}

/// Slots of a plan given per robot: one per robot, or (weighted) one per distinct route of each
/// pair with its number of robots.
fn seed_slots(
    paths: &[Vec<VertexId>],
    pair_of: &[usize],
    weighted: bool,
) -> Vec<(usize, usize, Vec<VertexId>)> {
    if !weighted {
        return paths
            .iter()
            .zip(pair_of)
            .map(|(p, &pi)| (pi, 1, p.clone()))
            .collect();
    }
    let mut slots: Vec<(usize, usize, Vec<VertexId>)> = Vec::new();
    for (p, &pi) in paths.iter().zip(pair_of) {
        match slots.iter_mut().find(|s| s.0 == pi && &s.2 == p) {
            Some(s) => s.1 += 1,
            None => slots.push((pi, 1, p.clone())),
        }
    }
    slots
}
