//! The anytime part of the heuristic planner (issue I): with a time limit, the planner does
//! not stop at its first plan but restarts around the best plan until the limit.
//!
//! Each restart round draws a fresh candidate pool from a portfolio of generators (random
//! spanning trees, the penalty method at two factors), each round with its own random stream
//! and twice the candidates and local maxima of the round before (up to 16 times the options'),
//! adds it to the first pool (which holds the safest-route candidates), together with the routes
//! of the best plan safened ([`super::safest::safen`], a move that may lengthen the route), and
//! runs selection and local search again, seeded with the best plan so far. Without a time
//! limit, [`polish`] is the default plan's one such step: its routes safened and offered to a
//! replacement. (Restarts from a fresh selection
//! instead, or every other round, did slightly worse over the paper's environments.) The local search
//! starts from that plan and only accepts improvements, and its escapes are perturbations
//! around it, so the value never falls, and a longer limit gives more rounds.

use super::generate::{generate_with, Generator};
use super::heuristic::HeuristicOptions;
use super::improve::Candidate;
use super::paths::PathFinder;
use super::safest::ArcTraps;
use super::team::{Team, TeamRun};
use crate::graph::VertexId;
use crate::traps::ForbidScratch;
use crate::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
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
                Some(deadline),
            );
            for p in paths {
                if !pool[pi].iter().any(|c| c.path == p) {
                    let forbid = Arc::new(problem.traps.forbid(g, &p, &mut scratch));
                    pool[pi].push(Candidate { path: p, forbid });
                }
            }
        }
        // Lengthening moves: each route of the best plan safened.
        if let Some(table) = team.safest {
            add_safened(team, table, pair_of, &best.paths, &mut pool, Some(deadline));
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
        let run = restart.run(pair_of, Some(&best.paths))?;
        best.evaluations += run.evaluations;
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

/// Adds to `pool` each distinct route of `paths` (robot `i` of pair `pair_of[i]`) safened
/// ([`super::safest::safen`], a move that may lengthen the route): a route of several robots
/// alone, a route of one away from the plan's other routes (their traps' weights times
/// [`super::safest::APART`]).
fn add_safened(
    team: &Team<'_>,
    table: &ArcTraps,
    pair_of: &[usize],
    paths: &[Vec<VertexId>],
    pool: &mut [Vec<Candidate>],
    deadline: Option<Instant>,
) {
    let problem = team.problem;
    let g = &problem.map.graph;
    let mut scratch = ForbidScratch::default();
    let mut routes: Vec<(usize, &Vec<VertexId>)> = pair_of.iter().copied().zip(paths).collect();
    routes.sort();
    routes.dedup();
    for &(pi, route) in &routes {
        let mut apart = table.weight.clone();
        for &(_, other) in routes.iter().filter(|o| o.1 != route) {
            for &v in other {
                for &c in table.at.row(v as usize) {
                    apart[c as usize] = table.weight[c as usize] * super::safest::APART;
                }
            }
        }
        // A route of several robots is safened for itself, a route of one robot away from the
        // others (both ways did no better on the paper's environments).
        let shared = pair_of
            .iter()
            .zip(paths)
            .filter(|(_, p)| *p == route)
            .count()
            > 1;
        let bases: Vec<&Vec<f64>> = if shared || routes.len() == 1 {
            vec![&table.weight]
        } else {
            vec![&apart]
        };
        for base in bases {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return;
            }
            let p = super::safest::safen(g, table, base, route.clone(), deadline);
            if !pool[pi].iter().any(|c| c.path == p) {
                let forbid = Arc::new(problem.traps.forbid(g, &p, &mut scratch));
                pool[pi].push(Candidate { path: p, forbid });
            }
        }
    }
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

/// The default plan's last step: the routes of `first` safened once more, after local search
/// moved them (alone for a route of several robots, away from the other routes for a route of
/// one), offered to a replacement whose only candidates are those routes and `first`'s own.
/// `None` when the map has no safest-route table or nothing improved.
///
/// Errors only as [`Team::replace_only`] does.
pub(super) fn polish(
    team: &Team<'_>,
    pair_of: &[usize],
    first: &TeamRun,
) -> Result<Option<Polished>> {
    let Some(table) = team.safest else {
        return Ok(None);
    };
    let g = &team.problem.map.graph;
    let mut pool: Vec<Vec<Candidate>> = vec![Vec::new(); team.candidates.len()];
    let mut scratch = ForbidScratch::default();
    for (&pi, p) in pair_of.iter().zip(&first.paths) {
        if !pool[pi].iter().any(|c| &c.path == p) {
            let forbid = Arc::new(team.problem.traps.forbid(g, p, &mut scratch));
            pool[pi].push(Candidate {
                path: p.clone(),
                forbid,
            });
        }
    }
    let before: Vec<usize> = pool.iter().map(Vec::len).collect();
    add_safened(team, table, pair_of, &first.paths, &mut pool, team.deadline);
    if pool.iter().zip(&before).all(|(p, &b)| p.len() == b) {
        return Ok(None);
    }
    let (paths, value, evaluations) = team.replace_only(pair_of, &first.paths, pool)?;
    Ok((value > first.value).then_some(Polished {
        paths,
        value,
        evaluations,
    }))
}
