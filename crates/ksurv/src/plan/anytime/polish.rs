//! The default plan's last step, with or without a time limit ([`polish`]): its routes
//! safened, moved with all their robots, gathered on the safest route found, and offered to a
//! replacement.

use super::*;

/// A polished plan ([`polish`]).
pub(in crate::plan) struct Polished {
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
pub(in crate::plan) fn polish(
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
