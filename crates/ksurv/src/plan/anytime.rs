//! The anytime part of the heuristic planner: with a time limit, the planner does
//! not stop at its first plan but restarts around the best plan until the limit.
//!
//! Each restart round draws a fresh candidate pool from a portfolio of generators (random
//! spanning trees, the penalty method at two factors), each round with its own random stream
//! and twice the candidates and local maxima of the round before (up to 16 times the options'),
//! adds it to the first pool (which holds the safest-route candidates), together with the routes
//! of the best plan safened ([`super::safest::safen`], a move that may lengthen the route), and
//! runs selection and local search again, seeded with the best plan so far, then [`polish`]
//! against the round's pool. (Restarts from a
//! fresh selection instead, or every other round, did slightly worse over the paper's
//! environments.) The local search starts from that plan and only accepts improvements, and its
//! escapes are perturbations around it, so the value never falls, and a longer limit gives more
//! rounds.
//!
//! [`polish`] is the default plan's last step, with or without a limit: its routes safened,
//! moved with all their robots, gathered on the safest route found, and offered to a
//! replacement.

mod polish;

pub(super) use polish::polish;

use super::beam::{union_beam, BEAM_WIDTH};
use super::generate::{generate_with, Generator};
use super::heuristic::HeuristicOptions;
use super::improve::Candidate;
use super::paths::PathFinder;
use super::safest::{safen, ArcTraps, SAFEN_LIGHT, SAFEN_WINDOWS};
use super::slide::slide_steps;
use super::team::{Team, TeamRun};
use crate::graph::VertexId;
use crate::progress::Deadline;
use crate::traps::{Forbid, ForbidScratch};
use crate::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// The generators of the restart rounds, in turn.
const PORTFOLIO: [Generator; 4] = [
    Generator::RandomTree,
    Generator::Penalty { factor: 1.5 },
    Generator::Penalty { factor: 3.0 },
    Generator::RandomTree,
];

/// What the restarts found: the best plan (at least `first`'s value) and the work done.
pub(super) struct Restarts {
    /// Best paths of all rounds (those of `first` when no round improved).
    pub paths: Vec<Vec<VertexId>>,
    /// Their `Survive_k`.
    pub value: f64,
    /// Evaluations of all rounds.
    pub evaluations: u64,
    /// Did a progress callback stop a round?
    pub stopped_early: bool,
}

/// Restart rounds for the robots `pair_of` of `team` until `deadline`, starting from `first`.
///
/// Errors only as [`Team::run`] does.
pub(super) fn restarts(
    team: &Team<'_>,
    pair_of: &[usize],
    first: &TeamRun,
    deadline: Instant,
) -> Result<Restarts> {
    let problem = team.problem;
    let g = &problem.map.graph;
    let mut best = Restarts {
        paths: first.paths.clone(),
        value: first.value,
        evaluations: 0,
        stopped_early: false,
    };
    let mut pairs: Vec<usize> = pair_of.to_vec();
    pairs.sort_unstable();
    pairs.dedup();
    let mut finders: Vec<Option<PathFinder<'_>>> =
        (0..team.candidates.len()).map(|_| None).collect();
    let mut scratch = ForbidScratch::default();
    for round in 1u64.. {
        if Instant::now() >= deadline {
            break;
        }
        let generate = PORTFOLIO[(round as usize - 1) % PORTFOLIO.len()];
        let mut pool: Vec<Vec<Candidate>> = team.candidates.to_vec();
        for &pi in &pairs {
            let r = problem.robots[pair_of.iter().position(|&p| p == pi).expect("a robot")];
            let finder = finders[pi].get_or_insert_with(|| PathFinder::new(g));
            let mut rng = ChaCha8Rng::seed_from_u64(team.opts.seed);
            rng.set_stream((round << 40) + pi as u64);
            let paths = generate_with(
                finder,
                r.start,
                r.goal,
                team.opts.candidates << round.min(4),
                generate,
                &mut rng,
                &Deadline::at(Some(deadline)),
            );
            for p in paths {
                if Instant::now() >= deadline {
                    break;
                }
                if !pool[pi].iter().any(|c| c.path == p) {
                    let forbid = Arc::new(problem.traps.forbid(g, &p, &mut scratch));
                    pool[pi].push(Candidate { path: p, forbid });
                }
            }
        }
        // Lengthening moves: each route of the best plan safened.
        if let Some(table) = team.safest {
            add_safened(team, table, pair_of, &best.paths, &mut pool, Some(deadline));
            // A kick for the routes of several robots: safened under randomly perturbed
            // weights, then for themselves; all of the route's robots move when it pays.
            let mut rng = ChaCha8Rng::seed_from_u64(team.opts.seed ^ 0x5AFE);
            rng.set_stream(round + 1);
            let (paths, value, evaluations) = kick_shared(
                team,
                table,
                pair_of,
                &best.paths,
                best.value,
                &mut rng,
                KICK,
                2,
                Some(deadline),
            )?;
            best.evaluations += evaluations;
            if value > best.value {
                (best.paths, best.value) = (paths, value);
            }
        }
        if Instant::now() >= deadline {
            break;
        }
        let opts = HeuristicOptions {
            seed: team.opts.seed ^ round.wrapping_mul(0x9E37_79B9_7F4A_7C15),
            local_maxima: team.opts.local_maxima.max(1) << round.min(4),
            ..*team.opts
        };
        let restart = Team {
            opts: &opts,
            candidates: &pool,
            matrices: None,
            ..*team
        };
        let mut run = restart.run(pair_of, Some(&best.paths))?;
        best.evaluations += run.evaluations;
        // The round's plan polished against the round's pool (its gathering starts differ).
        if !run.stopped_early {
            if let Some(better) = polish(&restart, pair_of, &run)? {
                best.evaluations += better.evaluations;
                run.paths = better.paths;
                run.value = better.value;
            }
        }
        if run.value > best.value {
            best.paths = run.paths;
            best.value = run.value;
        }
        if run.stopped_early && Instant::now() < deadline {
            // Stopped by the progress callback.
            best.stopped_early = true;
            break;
        }
    }
    Ok(best)
}

/// The distinct routes of several robots in `paths` (robot `i` of pair `pair_of[i]`), with
/// their pair and their number of robots, in the order of their first robot.
///
/// Complexity: `O(n · L)` for `n` robots on routes of `L` vertices (hashed, so that 10 000
/// robots cost what their routes do, not `n²` comparisons).
fn shared_routes(pair_of: &[usize], paths: &[Vec<VertexId>]) -> Vec<(usize, Vec<VertexId>, usize)> {
    let mut count: HashMap<&[VertexId], usize> = HashMap::new();
    for p in paths {
        *count.entry(p.as_slice()).or_default() += 1;
    }
    let mut shared = Vec::new();
    for (i, p) in paths.iter().enumerate() {
        // The first robot of a route takes its count out, so each route comes once.
        if let Some(c) = count.remove(p.as_slice()).filter(|&c| c > 1) {
            shared.push((pair_of[i], p.clone(), c));
        }
    }
    shared
}

/// The plan `paths` with every robot of pair `pi` on `route` moved to `to`, and its
/// `Survive_k`.
///
/// Errors only as the evaluation does.
fn move_route(
    team: &Team<'_>,
    pair_of: &[usize],
    paths: &[Vec<VertexId>],
    pi: usize,
    route: &[VertexId],
    to: &[VertexId],
) -> Result<(Vec<Vec<VertexId>>, f64)> {
    let mut moved = paths.to_vec();
    for (p, &pj) in moved.iter_mut().zip(pair_of) {
        if pj == pi && p.as_slice() == route {
            *p = to.to_vec();
        }
    }
    let problem = team.problem;
    let v = crate::eval::evaluate(
        &problem.traps,
        &problem.map.graph,
        &moved,
        team.k,
        crate::eval::Method::Exact,
    )?
    .survive_k(team.k);
    Ok((moved, v))
}

/// How far [`kick_shared`] perturbs each trap weight by default: a factor drawn from `1 ± KICK`.
const KICK: f64 = 0.5;

/// Each route of at least `least` (≥ 2) robots in `paths` (value `value`) safened under trap
/// weights perturbed by random factors in `1 ± scale`, then safened for itself and slid
/// ([`slide_steps`]); every robot of the route moves to the result when that raises
/// `Survive_k`. Returns the plan, its value and the evaluations.
///
/// Errors only as the evaluation does.
#[allow(clippy::too_many_arguments)]
fn kick_shared(
    team: &Team<'_>,
    table: &ArcTraps,
    pair_of: &[usize],
    paths: &[Vec<VertexId>],
    value: f64,
    rng: &mut ChaCha8Rng,
    scale: f64,
    least: usize,
    deadline: Option<Instant>,
) -> Result<(Vec<Vec<VertexId>>, f64, u64)> {
    use rand::Rng;
    let problem = team.problem;
    let g = &problem.map.graph;
    let (mut paths, mut value) = (paths.to_vec(), value);
    let mut evaluations = 0;
    for (pi, route, robots) in shared_routes(pair_of, &paths) {
        if robots < least {
            continue;
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let noisy: Vec<f64> = table
            .weight
            .iter()
            .map(|&w| w * rng.random_range(1.0 - scale..1.0 + scale))
            .collect();
        let kicked = safen(g, table, &noisy, route.clone(), &SAFEN_WINDOWS, deadline);
        let p = slide_steps(
            g,
            table,
            &table.weight,
            safen(g, table, &table.weight, kicked, &SAFEN_WINDOWS, deadline),
            deadline,
        );
        if p == route {
            continue;
        }
        let (moved, v) = move_route(team, pair_of, &paths, pi, &route, &p)?;
        evaluations += 1;
        if v > value {
            (paths, value) = (moved, v);
        }
    }
    Ok((paths, value, evaluations))
}

/// Adds to `pool` each distinct route of `paths` (robot `i` of pair `pair_of[i]`) safened
/// ([`safened_routes`]).
fn add_safened(
    team: &Team<'_>,
    table: &ArcTraps,
    pair_of: &[usize],
    paths: &[Vec<VertexId>],
    pool: &mut [Vec<Candidate>],
    deadline: Option<Instant>,
) {
    let problem = team.problem;
    let mut scratch = ForbidScratch::default();
    let mut cache = HashMap::new();
    for (pi, _, p) in safened_routes(team, table, pair_of, paths, &mut cache, deadline) {
        if !pool[pi].iter().any(|c| c.path == p) {
            let forbid = Arc::new(problem.traps.forbid(&problem.map.graph, &p, &mut scratch));
            pool[pi].push(Candidate { path: p, forbid });
        }
    }
}

/// Each distinct route of `paths` (robot `i` of pair `pair_of[i]`) safened
/// ([`super::safest::safen`], a move that may lengthen the route): a route of several robots
/// alone, a route of one away from the plan's other routes (their traps' weights times
/// [`super::safest::APART`]). Returns `(pair, route, safened route)`, in the order of the
/// routes; stops at `deadline`. Routes of several robots are safened with the windows
/// [`SAFEN_WINDOWS`], routes of one with the lighter [`SAFEN_LIGHT`]. `alone` keeps the routes
/// safened for themselves (by whether shared, and route), from one call to the next: a route
/// found there is not safened again, nor is one that safening returned (it would mostly return
/// itself).
fn safened_routes(
    team: &Team<'_>,
    table: &ArcTraps,
    pair_of: &[usize],
    paths: &[Vec<VertexId>],
    alone: &mut HashMap<(bool, Vec<VertexId>), Vec<VertexId>>,
    deadline: Option<Instant>,
) -> Vec<(usize, Vec<VertexId>, Vec<VertexId>)> {
    let g = &team.problem.map.graph;
    let mut routes: Vec<(usize, &Vec<VertexId>)> = pair_of.iter().copied().zip(paths).collect();
    routes.sort();
    routes.dedup();
    let mut out = Vec::new();
    for &(pi, route) in &routes {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        // A route of several robots is safened for itself; a route of one robot both for
        // itself and away from the others.
        let shared = paths.iter().filter(|p| *p == route).count() > 1;
        let safer = safened_alone(g, table, alone, shared, route, deadline);
        out.push((pi, route.clone(), safer));
        if !shared && routes.len() > 1 {
            let mut apart = table.weight.clone();
            for &(_, other) in routes.iter().filter(|o| o.1 != route) {
                for &v in other {
                    for &c in table.at.row(v as usize) {
                        apart[c as usize] = table.weight[c as usize] * super::safest::APART;
                    }
                }
            }
            let p = slide_steps(
                g,
                table,
                &apart,
                safen(g, table, &apart, route.clone(), &SAFEN_LIGHT, deadline),
                deadline,
            );
            out.push((pi, route.clone(), p));
        }
    }
    out
}

/// `route` safened for itself, with [`SAFEN_WINDOWS`] for a route of several robots (`shared`)
/// and [`SAFEN_LIGHT`] for a route of one, through the cache `alone` (by whether shared, and
/// route): a route found there is not safened again, nor is one that safening returned.
fn safened_alone(
    g: &crate::graph::Graph,
    table: &ArcTraps,
    alone: &mut HashMap<(bool, Vec<VertexId>), Vec<VertexId>>,
    shared: bool,
    route: &[VertexId],
    deadline: Option<Instant>,
) -> Vec<VertexId> {
    if let Some(p) = alone.get(&(shared, route.to_vec())) {
        return p.clone();
    }
    let windows: &[usize] = if shared { &SAFEN_WINDOWS } else { &SAFEN_LIGHT };
    let p = slide_steps(
        g,
        table,
        &table.weight,
        safen(g, table, &table.weight, route.to_vec(), windows, deadline),
        deadline,
    );
    alone.insert((shared, route.to_vec()), p.clone());
    alone.insert((shared, p.clone()), p.clone());
    p
}
