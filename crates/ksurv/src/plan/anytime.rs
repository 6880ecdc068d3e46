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

/// A polished plan ([`polish`]).
pub(super) struct Polished {
    /// One path per robot.
    pub paths: Vec<Vec<VertexId>>,
    /// Their `Survive_k`.
    pub value: f64,
    /// Evaluations of the replacement.
    pub evaluations: u64,
}

/// Starts of the search for one safe route that [`polish`] gathers robots on: the safest
/// candidates, then candidates apart from the starts before them.
const GATHER_STARTS: usize = 7;
const GATHER_SAFEST: usize = 3;

/// The starts when the union beam ([`union_beam`]) ran: its route and the two safest
/// candidates. Over seeds 1..10 of the paper's environment at k = 1..5 these gave every plan of
/// the seven starts with the beam (and raised six of the 50 plans above the seven starts
/// without it), at about the seven starts' cost.
const GATHER_BEAM_STARTS: usize = 2;

/// Most share of its traps that a start of [`gather_route`] may have in common with an earlier
/// start (the starts should lie in different corridors: safening converges within one).
const GATHER_OVERLAP: f64 = 0.5;

/// The safest route [`polish`] finds for pair `pi`: the union beam's route ([`union_beam`] at
/// width [`BEAM_WIDTH`], between the candidates' ends) and the [`GATHER_BEAM_STARTS`] safest
/// candidates of the pool; or where the beam does not run (a big map), up to [`GATHER_STARTS`]
/// candidates, the smallest union weight first: the [`GATHER_SAFEST`] safest, then those
/// sharing at most [`GATHER_OVERLAP`] of their traps with every earlier start. Each start is
/// safened alone with every window (cached in `alone` as in [`safened_routes`]); returns the
/// safest of the results, `None` for an empty pool.
fn gather_route(
    team: &Team<'_>,
    table: &ArcTraps,
    pi: usize,
    alone: &mut HashMap<(bool, Vec<VertexId>), Vec<VertexId>>,
) -> Option<Vec<VertexId>> {
    let g = &team.problem.map.graph;
    let route = &team.candidates[pi].first()?.path;
    let (s, t) = (*route.first()?, *route.last()?);
    let beamed = union_beam(g, table, &table.weight, s, t, BEAM_WIDTH, team.deadline).map(|b| b.0);
    let ids = |c: &Candidate| match &*c.forbid {
        Forbid::Fixed(v) | Forbid::Variable(v) => v.clone(),
        Forbid::VariableDisc(_) | Forbid::Composite(_) => Vec::new(),
    };
    let mut order: Vec<(f64, &Candidate)> = team.candidates[pi]
        .iter()
        .map(|c| (table.union(&table.weight, &c.path), c))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    let most = if beamed.is_some() {
        GATHER_BEAM_STARTS
    } else {
        GATHER_STARTS
    };
    let mut starts: Vec<(Vec<u32>, &Vec<VertexId>)> = Vec::new();
    for (_, c) in order {
        if starts.len() == most {
            break;
        }
        let traps = ids(c);
        let apart = starts.len() < GATHER_SAFEST
            || starts.iter().all(|(other, _)| {
                let common = sorted_common(&traps, other) as f64;
                common <= GATHER_OVERLAP * traps.len().min(other.len()) as f64
            });
        if apart {
            starts.push((traps, &c.path));
        }
    }
    let mut best: Option<(f64, Vec<VertexId>)> = None;
    for start in starts.iter().map(|s| s.1).chain(&beamed) {
        if team.deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let p = safened_alone(g, table, alone, true, start, team.deadline);
        let u = table.union(&table.weight, &p);
        if best.as_ref().is_none_or(|b| u < b.0) {
            best = Some((u, p));
        }
    }
    best.map(|b| b.1)
}

/// The number of values two sorted lists share.
fn sorted_common(a: &[u32], b: &[u32]) -> usize {
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                n += 1;
                i += 1;
                j += 1;
            }
        }
    }
    n
}

/// Kicks ([`kick_shared`]) at the end of [`polish`] when `k ≥ n − 1`, where the plan is in
/// effect one shared route and its safety is the whole objective (one kick otherwise, or
/// [`CARRIED_KICKS`]). Eight: over seeds 1..10 of the paper's environment at k = 4 and 5, the
/// eighth found seed 7's safest route (0.1249, one disc cell fewer than 0.1244), and twelve
/// found nothing more; each kick costs about 2 ms.
const GATHERED_KICKS: usize = 8;

/// The perturbation scales of those kicks, in turn. Over seeds 1..10 of the paper's environment
/// at k = 4 and 5 these found routes at least as safe as six kicks of scale [`KICK`] on every
/// seed, and safer on seeds 2 and 7; twelve kicks of scale [`KICK`] found nothing more than six.
const GATHERED_SCALES: [f64; 3] = [KICK, 0.8, 0.95];

/// The least `k` at which a plan whose route carries at least `k` robots (below `k = n − 1`)
/// also gets [`CARRIED_KICKS`] kicks, of that route only after the first: its safety is most
/// of `Survive_k` there too. (Over seeds 1..10 of the paper's environment at k = 3, this found
/// the k = 4 plan's safer route on seeds 2 and 7, +1.2 % and +0.8 %; from k = 2 the same kicks
/// cost about 22 ms a plan.)
const CARRIED_MIN_K: usize = 3;

/// Kicks at the end of [`polish`] for a plan carried by one route ([`CARRIED_MIN_K`]), at the
/// scales [`GATHERED_SCALES`] in turn: six found the k = 3 routes of seeds 2 and 7.
const CARRIED_KICKS: usize = 6;

/// Most rounds of [`polish`].
const POLISH_ROUNDS: usize = 2;

/// The default plan's last step: the routes of `first` safened once more, after local search
/// moved them (alone for a route of several robots, away from the other routes for a route of
/// one). First each route moves with all its robots to its safened route, where that raises
/// `Survive_k` (a move that replacing one robot at a time cannot make, when a safer route
/// helps only with all its robots on it); then a replacement whose only candidates are those
/// routes and the plan's own. Repeats while a round improves, at most [`POLISH_ROUNDS`]
/// rounds. `None` when the map has no safest-route table or nothing improved.
///
/// Errors only as [`Team::replace_only`] and the evaluation do.
pub(super) fn polish(
    team: &Team<'_>,
    pair_of: &[usize],
    first: &TeamRun,
) -> Result<Option<Polished>> {
    let Some(table) = team.safest else {
        return Ok(None);
    };
    let problem = team.problem;
    let g = &problem.map.graph;
    let (mut paths, mut value) = (first.paths.clone(), first.value);
    let mut evaluations = 0;
    let mut cache = HashMap::new();
    let mut gathered: HashMap<usize, Option<Vec<VertexId>>> = HashMap::new();
    let one_route = team.k + 1 >= pair_of.len();
    for _round in 0..POLISH_ROUNDS {
        let start = value;
        let mut moves = safened_routes(team, table, pair_of, &paths, &mut cache, team.deadline);
        // A route of several robots may also move to the safest route found.
        for (pi, route, _) in shared_routes(pair_of, &paths) {
            let gather = match gathered.get(&pi) {
                Some(r) => r.clone(),
                None => {
                    let r = gather_route(team, table, pi, &mut cache);
                    gathered.insert(pi, r.clone());
                    r
                }
            };
            if let Some(r) = gather {
                moves.push((pi, route, r));
            }
        }
        if moves.iter().all(|(_, r, s)| r == s) {
            break;
        }
        for (pi, route, safer) in moves.iter().filter(|(_, r, s)| r != s) {
            if team.deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            let (moved, v) = move_route(team, pair_of, &paths, *pi, route, safer)?;
            evaluations += 1;
            if v > value {
                (paths, value) = (moved, v);
            }
        }
        let mut pool: Vec<Vec<Candidate>> = vec![Vec::new(); team.candidates.len()];
        let mut scratch = ForbidScratch::default();
        let offered = pair_of
            .iter()
            .zip(&paths)
            .chain(moves.iter().map(|(pi, _, s)| (pi, s)));
        for (&pi, p) in offered {
            if !pool[pi].iter().any(|c| &c.path == p) {
                let forbid = Arc::new(problem.traps.forbid(g, p, &mut scratch));
                pool[pi].push(Candidate {
                    path: p.clone(),
                    forbid,
                });
            }
        }
        let (replaced, v, more) = team.replace_only(pair_of, &paths, pool)?;
        evaluations += more;
        if v > value {
            (paths, value) = (replaced, v);
        }
        if value <= start {
            break;
        }
    }
    // Kicks of the routes of several robots (the restart rounds kick again, each its own).
    let mut rng = ChaCha8Rng::seed_from_u64(team.opts.seed ^ 0x5AFE);
    let carried = !one_route
        && team.k >= CARRIED_MIN_K
        && shared_routes(pair_of, &paths).iter().any(|s| s.2 >= team.k);
    let kicks = if one_route {
        GATHERED_KICKS
    } else if carried {
        CARRIED_KICKS
    } else {
        1
    };
    for i in 0..kicks {
        // The first scale is KICK, so a single kick is the restart rounds' kick.
        let scale = GATHERED_SCALES[i % GATHERED_SCALES.len()];
        // After the first kick, a plan carried by one route kicks only that route.
        let least = if carried && i > 0 { team.k } else { 2 };
        let (kicked, v, more) = kick_shared(
            team,
            table,
            pair_of,
            &paths,
            value,
            &mut rng,
            scale,
            least,
            team.deadline,
        )?;
        evaluations += more;
        if v > value {
            (paths, value) = (kicked, v);
        }
    }
    Ok((value > first.value).then_some(Polished {
        paths,
        value,
        evaluations,
    }))
}
