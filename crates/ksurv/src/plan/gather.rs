//! Moves that change several routes at once, which local search (one route at a time) cannot
//! make: at `k = n`, all robots of a (start, goal) pair on one route ([`gather`]); at `k < n`,
//! two robots onto one route together ([`pair_up`]).

use super::improve::Candidate;
use crate::eval::{evaluate, Method};
use crate::graph::VertexId;
use crate::problem::Problem;
use crate::traps::TrapModel;
use crate::Result;
use std::time::Instant;

/// Candidates of a pair, beside the plan's own routes, that [`gather`] tries: those whose
/// path alone survives best.
pub(super) const GATHER_CANDIDATES: usize = 3;

/// At `k = n` every robot must arrive, and all robots of a (start, goal) pair on the best of
/// their routes is never worse than spreading them (under any model: each extra route only
/// adds what can kill). For each pair, all its robots are put in turn on each of its routes and
/// on the [`GATHER_CANDIDATES`] candidates that survive best alone, the others kept, and the
/// best team is kept when it is strictly better. Local search moves one route at a time, and a
/// team split over routes may need all of them moved at once. Returns the number of
/// evaluations.
pub(super) fn gather(
    problem: &Problem,
    k: usize,
    pair_of: &[usize],
    candidates: &[Vec<Candidate>],
    paths: &mut [Vec<VertexId>],
    value: &mut f64,
) -> Result<u64> {
    let g = &problem.map.graph;
    let mut evaluations = 0;
    let pairs = pair_of.iter().copied().max().map_or(0, |m| m + 1);
    for pair in 0..pairs {
        let members: Vec<usize> = (0..paths.len()).filter(|&i| pair_of[i] == pair).collect();
        let routes = trial_routes(problem, &members, &candidates[pair], paths);
        let mut best: Option<(f64, Vec<VertexId>)> = None;
        for route in routes {
            let mut team = paths.to_vec();
            for &i in &members {
                team[i] = route.clone();
            }
            let v = evaluate(&problem.traps, g, &team, k, Method::Exact)?.survive_k(k);
            evaluations += 1;
            if v > *value && best.as_ref().is_none_or(|b| v > b.0) {
                best = Some((v, route));
            }
        }
        if let Some((v, route)) = best {
            for &i in &members {
                paths[i] = route.clone();
            }
            *value = v;
        }
    }
    Ok(evaluations)
}

/// The routes [`gather`] and [`pair_up`] try for the robots `members`: their own and the
/// [`GATHER_CANDIDATES`] candidates that survive best alone, sorted and distinct.
fn trial_routes(
    problem: &Problem,
    members: &[usize],
    candidates: &[Candidate],
    paths: &[Vec<VertexId>],
) -> Vec<Vec<VertexId>> {
    let mut routes: Vec<Vec<VertexId>> = members.iter().map(|&i| paths[i].clone()).collect();
    let mut safest: Vec<(f64, &Candidate)> = candidates
        .iter()
        .map(|c| (problem.traps.survival(&c.forbid), c))
        .collect();
    safest.sort_by(|a, b| b.0.total_cmp(&a.0));
    routes.extend(
        safest
            .iter()
            .take(GATHER_CANDIDATES)
            .map(|(_, c)| c.path.clone()),
    );
    routes.sort();
    routes.dedup();
    routes
}

/// Most robots for which [`pair_up`] runs: each pass costs `C(n, 2)` times the trial routes in
/// evaluations.
pub(super) const PAIR_UP_MAX_ROBOTS: usize = 8;

/// Does [`pair_up`] run on this problem? Not on the disc models (`disc`, `variable-disc`), whose
/// plans stay as they were, nor past [`PAIR_UP_MAX_ROBOTS`].
pub(super) fn pairs_apply(problem: &Problem) -> bool {
    let disc = match &problem.traps {
        TrapModel::Fixed(f) => f.disc.is_some(),
        TrapModel::VariableDisc(_) => true,
        _ => false,
    };
    !disc && problem.n() <= PAIR_UP_MAX_ROBOTS
}

/// At `k < n`: for every two robots of one pair, both put on one of the trial routes
/// ([`trial_routes`]: theirs, and the candidates that survive best alone), the others kept;
/// the best strictly better team is taken, and passes repeat while one improves (at most `n`).
/// A plan with two robots on two weak routes may need both moved at once onto a third that
/// neither move alone improves (on a 4 × 4 grid with variable traps at n = 4, k = 2: 0.3118 to
/// the proven 0.3333). Stops at `deadline`. Returns the evaluations and whether the deadline
/// stopped it.
pub(super) fn pair_up(
    problem: &Problem,
    k: usize,
    pair_of: &[usize],
    candidates: &[Vec<Candidate>],
    paths: &mut [Vec<VertexId>],
    value: &mut f64,
    deadline: Option<Instant>,
) -> Result<(u64, bool)> {
    let g = &problem.map.graph;
    let mut evaluations = 0;
    for _ in 0..paths.len() {
        let mut best: Option<(f64, usize, usize, Vec<VertexId>)> = None;
        for a in 0..paths.len() {
            for b in a + 1..paths.len() {
                if pair_of[a] != pair_of[b] {
                    continue;
                }
                let routes = trial_routes(problem, &[a, b], &candidates[pair_of[a]], paths);
                for route in routes {
                    if paths[a] == route && paths[b] == route {
                        continue;
                    }
                    if deadline.is_some_and(|d| Instant::now() >= d) {
                        if let Some((v, a, b, route)) = best {
                            (paths[a], paths[b], *value) = (route.clone(), route, v);
                        }
                        return Ok((evaluations, true));
                    }
                    let mut team = paths.to_vec();
                    team[a] = route.clone();
                    team[b] = route.clone();
                    let v = evaluate(&problem.traps, g, &team, k, Method::Exact)?.survive_k(k);
                    evaluations += 1;
                    if v > *value && best.as_ref().is_none_or(|x| v > x.0) {
                        best = Some((v, a, b, route));
                    }
                }
            }
        }
        match best {
            Some((v, a, b, route)) => (paths[a], paths[b], *value) = (route.clone(), route, v),
            None => break,
        }
    }
    Ok((evaluations, false))
}
