//! The complete algorithm (paper section V.A), generalised to any `n`, `k` and trap model, with
//! limits and a certified bound.
//!
//! (Module documentation with the derivations: see below; written with the measurements.)

mod bound;
mod search;
mod units;

pub use units::MAX_VARIABLE_DISC_MEMBERSHIPS;

use crate::eval::exact::ExactEvaluator;
use crate::graph::{Graph, VertexId};
use crate::problem::Problem;
use crate::{Error, Result};
use search::{Search, Settings, Strategy};
use std::time::{Duration, Instant};

/// Most robots the exact search accepts (its tables have `2^n` entries per node).
pub const MAX_SEARCH_PATHS: usize = 12;

/// Limits and reporting of [`solve`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExactOptions {
    /// Stop after this much wall-clock time (checked every 32 nodes).
    pub time_limit: Option<Duration>,
    /// Stop after this many search nodes (the root counts as one and is always evaluated).
    pub node_limit: Option<u64>,
    /// Keep one updating progress line on stderr, when stderr is a terminal.
    pub progress: bool,
}

/// The result of [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct ExactOutcome {
    /// The best plan found, one path per robot, in robot order.
    pub paths: Vec<Vec<VertexId>>,
    /// Its `Survive_k` (exact evaluation).
    pub survivability: f64,
    /// A proven upper bound of the optimum; `== survivability` when `optimal`.
    pub upper_bound: f64,
    /// `true` only when the search finished: `paths` is optimal.
    pub optimal: bool,
    /// Search nodes generated (states whose bound was computed).
    pub nodes: u64,
    /// Wall-clock time of the search.
    pub elapsed: Duration,
}

impl ExactOutcome {
    /// The certified gap `upper_bound − survivability` (0 when optimal).
    pub fn gap(&self) -> f64 {
        (self.upper_bound - self.survivability).max(0.0)
    }
}

/// Finds `n` paths maximising `Survive_k`, or, under a limit, the best plan found with a proven
/// upper bound of the optimum.
///
/// `incumbent` (a plan, e.g. from the heuristic planner) seeds the search so that pruning starts
/// strong; it must have one valid path per robot. Without an incumbent, if no complete plan is
/// reached before a limit stops the search, the plan returned is each robot's shortest path
/// (by edge length).
///
/// Errors: `k` outside `1..=n`, `n` over [`MAX_SEARCH_PATHS`], an invalid incumbent
/// ([`Error::Input`]); a `variable-disc` model too large to expand ([`Error::Limit`]).
///
/// ```
/// use ksurv::plan::exact::{solve, ExactOptions};
/// use ksurv::problem::{Problem, Robot, TrapSpec};
/// // s = 0, goal = 3, two routes 0-1-3 and 0-2-3, each through one trap with p = 0.5.
/// let json = serde_json::json!({
///     "map": {"graph": {"vertices": [[0, 0], [1, 1], [1, -1], [2, 0]], "edges": [[0, 1], [1, 3], [0, 2], [2, 3]]}},
///     "traps": {"model": "fixed", "traps": [{"vertices": [1], "p": 0.5}, {"vertices": [2], "p": 0.5}]},
///     "robots": {"count": 2, "start": 0, "goal": 3},
///     "k": 1
/// });
/// let problem = Problem::from_json(&json, std::path::Path::new("."), "doc").unwrap();
/// let out = solve(&problem, 1, &ExactOptions::default(), None).unwrap();
/// assert!(out.optimal);
/// assert!((out.survivability - 0.75).abs() < 1e-12); // one robot on each route
/// assert_eq!(out.upper_bound, out.survivability);
/// ```
pub fn solve(
    problem: &Problem,
    k: usize,
    opts: &ExactOptions,
    incumbent: Option<&[Vec<VertexId>]>,
) -> Result<ExactOutcome> {
    solve_with(problem, k, opts, incumbent, Strategy::Shortest)
}

pub(crate) fn solve_with(
    problem: &Problem,
    k: usize,
    opts: &ExactOptions,
    incumbent: Option<&[Vec<VertexId>]>,
    strategy: Strategy,
) -> Result<ExactOutcome> {
    let started = Instant::now();
    let n = problem.n();
    if k < 1 || k > n {
        return Err(Error::input(
            &problem.file,
            "k",
            format!("k = {k} is outside 1..{n} (n = {n})"),
        ));
    }
    if n > MAX_SEARCH_PATHS {
        return Err(Error::Limit(format!(
            "the exact search supports at most {MAX_SEARCH_PATHS} robots, got n = {n}; use the heuristic planner"
        )));
    }
    let graph = &problem.map.graph;
    let model = &problem.traps;
    let incumbent = match incumbent {
        None => None,
        Some(paths) => {
            if paths.len() != n {
                return Err(Error::input(
                    "<incumbent>",
                    "paths",
                    format!("has {} paths, the problem has {n} robots", paths.len()),
                ));
            }
            for (i, p) in paths.iter().enumerate() {
                problem
                    .check_path(i, p)
                    .map_err(|m| Error::input("<incumbent>", format!("paths[{i}]"), m))?;
            }
            let value = evaluate(problem, paths, k)?;
            Some((paths.to_vec(), value))
        }
    };
    let units = units::Units::new(model, graph)?;
    let robots: Vec<(VertexId, VertexId)> =
        problem.robots.iter().map(|r| (r.start, r.goal)).collect();
    let settings = Settings {
        time_limit: opts.time_limit,
        node_limit: opts.node_limit,
        progress: opts.progress,
        strategy,
    };
    let found = Search::new(model, graph, &units, &robots, k, incumbent, settings)?.run();
    let (paths, survivability) = match found.paths {
        Some(p) => (p, found.value),
        None => {
            let p: Vec<Vec<VertexId>> = robots
                .iter()
                .map(|&(s, g)| shortest_path(graph, s, g))
                .collect();
            let v = evaluate(problem, &p, k)?;
            (p, v)
        }
    };
    let (upper_bound, optimal) = match found.open_bound {
        None => (survivability, true),
        Some(open) => (open.max(survivability).min(1.0), false),
    };
    Ok(ExactOutcome {
        paths,
        survivability,
        upper_bound,
        optimal,
        nodes: found.nodes,
        elapsed: started.elapsed(),
    })
}

fn evaluate(problem: &Problem, paths: &[Vec<VertexId>], k: usize) -> Result<f64> {
    let fs = crate::eval::forbids(&problem.traps, &problem.map.graph, paths);
    let mut ev = ExactEvaluator::new(&problem.traps, paths.len())?;
    for (i, f) in fs.into_iter().enumerate() {
        ev.set_path(i, f);
    }
    Ok(ev.survive_k(k))
}

/// A shortest path by edge length (Dijkstra; ties to the smaller vertex id).
fn shortest_path(graph: &Graph, s: VertexId, g: VertexId) -> Vec<VertexId> {
    use std::cmp::Reverse;
    let nv = graph.num_vertices();
    let mut dist = vec![f64::INFINITY; nv];
    let mut prev = vec![u32::MAX; nv];
    let mut heap = std::collections::BinaryHeap::new();
    dist[s as usize] = 0.0;
    heap.push(Reverse((OrdF64(0.0), s)));
    while let Some(Reverse((OrdF64(d), x))) = heap.pop() {
        if d > dist[x as usize] {
            continue;
        }
        if x == g {
            break;
        }
        for (y, w) in graph.edges_of(x) {
            let nd = d + w;
            if nd < dist[y as usize] {
                dist[y as usize] = nd;
                prev[y as usize] = x;
                heap.push(Reverse((OrdF64(nd), y)));
            }
        }
    }
    let mut path = vec![g];
    let mut x = g;
    while x != s && prev[x as usize] != u32::MAX {
        x = prev[x as usize];
        path.push(x);
    }
    path.reverse();
    path
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct OrdF64(f64);
impl Eq for OrdF64 {}
impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}
