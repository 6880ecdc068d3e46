//! The complete algorithm (paper section V.A), generalised to any `n`, `k`, start/goal pairs and
//! trap model, with limits and a certified bound: "is this plan optimal?" gets a proof, or a
//! proven gap `upper_bound − survivability`.
//!
//! # Search space
//!
//! As in the paper, a state is a tuple of simple paths, path `i` starting at `s_i`; a path that
//! has reached its goal `g_i` stays; goal states are those where every path has. Three
//! reductions keep the optimum while shrinking the tree:
//!
//! * **Chordless paths.** `Survive_k` is monotone: removing vertices from a path can only shrink
//!   its forbidden set, and a smaller forbidden set can only make the event "at least `k`
//!   survive" larger. A path with a *chord* (an edge between two non-consecutive vertices) can be
//!   shortcut along it to a path with a subset of its vertices, so some optimal plan uses only
//!   chordless (induced) paths. A path may therefore only grow by a vertex adjacent to its tip
//!   and to no other vertex of the path.
//! * **Canonical order.** Robots with the same `(start, goal)` are interchangeable, so their
//!   paths are kept in lexicographic order of vertex sequences (robot `a` before robot `b` of
//!   the same pair needs `P_a ≤ P_b`), checked at the first difference as the paths grow.
//!   Distinct start/goal pairs are independent and need no order.
//! * **One path per step.** A node extends one path by one vertex: the incomplete path with the
//!   fewest vertices (lowest index on ties), so the paths grow together. Every goal state of the
//!   paper's simultaneous extension is reached exactly once. Growing path 0 to its goal first,
//!   then path 1, …, was measured and is much worse (n = 2, k = 1, 7×7 grid, r = 1, p = 0.1:
//!   628 062 nodes against 118 784).
//!
//! # Bounds
//!
//! For a node, let `A_i = Forbid(Q_i)` be the traps the prefix `Q_i` of path `i` already meets,
//! and `B_i ⊇ A_i` those of any completion `P_i`. Write `w_t = −ln(1 − p_t)`, so
//! `Pr(P_i) = exp(−Σ_{t∈B_i} w_t)` for fixed traps.
//!
//! **Per path.** `ĥ_i = exp(−L_i) ≥ Pr(P_i)` for every completion, with
//! `L_i = −ln Pr(A_i) + Σ_{t ∋ g_i, t ∉ A_i} w_t + D_i`:
//!
//! * traps containing the goal are met by every completion and are counted exactly;
//! * `D_i` is the paper's `LB'`: a Dijkstra search from the tip to `g_i` in which entering vertex
//!   `v` costs `Σ α_{t,v}` over the traps `t ∋ v` that are neither met nor at the goal. Any
//!   charges with `Σ_{v ∈ P ∩ F_t} α_{t,v} ≤ w_t` for every completion `P` give a lower bound of
//!   the new traps' weight, since summing over the rest of the path charges each new trap at
//!   most its weight. The paper's `α = w/|F_t ∩ V|` (uniform `p`: `1/|F_t ∩ V|` in units of
//!   `−ln(1 − p)`) is one choice. Because paths are chordless, `P ∩ F_t` induces a *linear
//!   forest* of `G` (disjoint paths with no edge between them), and every such set is charged at
//!   most `w_t` when `α_{t,v} = w_t / M_v`, with `M_v` the size of the largest linear forest of
//!   `G[F_t]` through `v`. Each `α_v` is then raised greedily by its least slack, and the result
//!   checked against every maximal forest (for traps of at most 16 vertices, within an
//!   enumeration budget; the others get
//!   `w_t / (|F_t| − c)` with `c` vertex-disjoint cycles of `G[F_t]`, since each cycle keeps one
//!   vertex out of any forest). On a 4-connected grid a radius-1 disc gets `w/2` at its centre and
//!   `w/4` on its arms: `1.5 w` per vertex instead of the paper's `w`;
//! * the search only uses vertices a chordless completion can use: not on the path, first step
//!   adjacent to no path vertex but the tip, later steps adjacent to none. A tip with no such
//!   route is a dead end and is pruned;
//! * a child's completions are some of its parent's, so `L_i` is the maximum of the parent's and
//!   the child's own value. Charges are fixed-point integers rounded down (exact, reversible
//!   sums, never above the real charge).
//!
//! **Union bound.** Every completion is a whole path from `s_i` to `g_i`, and `−ln Pr(P) ≥
//! Σ_{t ∈ F(P)} w_t` (for variable traps, summed over the shapes met, as below), so `L_i` is also
//! at least the least union weight `W_i` of any such path. Before the search,
//! [`union_lower_bound`](super::beam::union_lower_bound) bounds `W_i` from below: a best-first
//! search on exact trap sets (bitsets, subset dominance, no width limit), an A* search whose
//! admissible estimate counts the goal's traps not yet met and, on a chain of breadth-first
//! levels ahead of the partial path whose trap sets are disjoint, each level's least vertex
//! trap weight; stopped early, its least open priority is below every path's union weight. The
//! root's `L_i` (hence every node's) is raised to it, shrunk by `1e-9` against rounding. It
//! takes [`UNION_BOUND_SHARE`] of the time limit, all robots together (one search per distinct
//! pair; without a time limit it stops at an 8 MiB budget of bitsets, so the result does not
//! depend on the machine's speed), and is left out (0) for the variable-disc model, for trap
//! lists too large to sweep, and where the budget holds fewer labels than the map has
//! vertices.
//!
//! **Variable traps.** A shape `j` of a variable trap that a path meets in addition, when it
//! already meets shapes of total probability `s` of that trap, lowers its survival by the factor
//! `(1 − s − p_j)/(1 − s) ≤ 1 − p_j`, and `1 − Σ p_j ≤ Π (1 − p_j)`: every newly met shape adds at
//! least `w_j = −ln(1 − p_j)` to `−ln Pr`. So shapes are charged exactly like fixed traps. The
//! `variable-disc` model is expanded into its nested discs first (refused past
//! [`MAX_VARIABLE_DISC_MEMBERSHIPS`]).
//!
//! **Soft hazards and lists of models.** The parts of a list are independent, so their units
//! sit side by side. A soft hazard (docs/FORMATS.md) is a group of nested rings, one per distinct
//! lethality `ℓ_j` among the vertices it reaches, weighted `c_j − c_{j+1}` with
//! `c_j = −ln(1 − p ℓ_j)`: the rings a path meets weigh exactly its `−ln Pr` for that hazard,
//! so the per-path bounds hold as for fixed traps. Both reductions above need lethality that
//! does not rise with distance (a path's closest approach only shrinks as it grows, and removing
//! vertices only raises it); other profiles are refused. The joint part applies each hazard's
//! factor `1 − p + p Π_{i∈T} (1 − ℓ_i)`, with `ℓ_i` read from prefix `i`'s innermost ring.
//! Present hazards kill robots through independent uniform draws, so death events are still
//! monotone in independent ordered variables and the Harris bound below applies.
//!
//! **Joint.** The paper's `h = ĥ(P_1) + ĥ(P_2) − Pr({P_1, P_2})` is **not** an upper bound: the
//! subtracted joint survival of the prefixes is at least that of any completions, so it
//! over-corrects. In the example below, `(⟨s⟩, ⟨s⟩)` gets `h = 0.5 + 0.5 − 1 = 0`, while the
//! optimum is `0.75`. Instead, let `Y_i` be the indicator that prefix `i` survives and `Z_i ≤ Y_i`
//! the indicator that the completion survives, with `E[Z_i] ≤ ĥ_i`. For any `v ∈ [0, ∞)^n`,
//!
//! `1[Σ Z ≥ k] ≤ Σ_i v_i Z_i + g_v(Y)`, with `g_v(y) = max(0, 1 − s_k(v, y))` when `|y| ≥ k` and
//! `0` otherwise, where `s_k(v, y)` is the sum of the `k` smallest `v_i` over `i ∈ y`.
//!
//! (If at least `k` completions survive, they are among the survivors `y` of the prefixes, and
//! `Σ v_i Z_i ≥ s_k(v, Z) ≥ s_k(v, y)`.) Taking expectations,
//! `Survive_k ≤ U_v = Σ_i v_i ĥ_i + Σ_y Pr(Y = y) g_v(y)`, where `Pr(Y = y)`, the survivor-set
//! distribution of the prefixes, is exact (kept incrementally per trap signature). `v = 0` gives
//! `Survive_k` of the prefixes; `v = 1/k` gives Markov's `Σ ĥ_i / k`; `v ∈ {0, 1}` gives
//! `Σ_{i∈I} ĥ_i + Survive_k(prefixes outside I)`. The bound is weak LP duality for a
//! transportation relaxation. The search takes the minimum over `v ∈ {0, 1/k, 1}^n` (`n ≤ 5`;
//! beyond, the constant vectors and those differing from one at a single index).
//!
//! **Harris (k = 1).** Under fixed traps, and variable traps whose shapes are nested (the
//! variable-disc model), "blocked" events are monotone in independent ordered variables and
//! positively correlated, so `Pr(all blocked) ≥ Π_{i∈I} Pr(Z_i = 0) · Pr(prefixes outside I all
//! blocked)`. Hence `Survive_1 ≤ 1 − Π_{i∈I} (1 − ĥ_i) · Pr_A(no prefix outside I survives)` for
//! every `I`, which dominates the `v ∈ {0, 1}` family and replaces it. Exclusive, non-nested shapes
//! can be negatively correlated, so explicit variable traps use the Harris bound only when every
//! trap's shapes form a chain.
//!
//! # Order, incumbent, limits
//!
//! The search is best-first on the bound with depth-first dives. It expands the best open node,
//! queues all its children but the best one, and dives into that one, so complete plans come
//! early. A child's order is by bound, then by `L_i`, which extends towards the goal first. Open
//! nodes are stored as (parent, vertex) records (about 40 bytes each with the queue). Past
//! 2 000 000 of them, each further queued subtree is explored depth-first without storing its
//! nodes. A node is pruned when its bound is at most the best value found. The incumbent given
//! to [`solve`] seeds that value.
//!
//! When `time_limit` or `node_limit` stops the search, `upper_bound` is the maximum of the best
//! value and the bound of every unexplored node. That is the top of the queue, or of the
//! depth-first stack and queue together, plus any node whose expansion the limit interrupted.
//! Every unexplored completion lies below one of them, so the bound is proven. `optimal` is true
//! only when no open node remains, and then `upper_bound` is set to `survivability`. Goal states
//! are evaluated with [`ExactEvaluator`].
//!
//! `nodes` counts generated states (each has its bound computed); the root is always evaluated;
//! the time limit is checked every 32 nodes.
//!
//! # Reach
//!
//! Measured (before the union bound) with `cargo run --release -p ksurv --example exact_gap --
//! scan` (square open 4-connected grids, corner to corner, disc traps with `p = 0.1`, on a
//! shared 2-core machine):
//! n = 2, k = 1 proves 9×9 within 10 s for radius 1 (1.4 M nodes) and for radius 2 (3.8 M nodes),
//! and 10×10 for radius 1 in 22 s (7.5 M nodes). n = 3 proves 6×6 for k = 1 and k = 2, and 8×8
//! for k = 3. On the paper's 50×50 environment (n = 5, seed 1), 60 s certifies only loose
//! gaps: upper bounds 0.76 / 0.62 / 0.41 / 0.31 at k = 1..4 against plans of 0.35 / 0.22 /
//! 0.13 / 0.13 (0.87 / 0.86 / 0.84 / 0.69 before the union bound). The per-path bound is the
//! weak part there: before the union bound, for n = 1 it certified 0.50 after 10 s against a
//! best path of 0.083, i.e. it credited a path with under a third of the trap weight (`−ln`) it
//! needs; the union bound proves about two thirds of the best route's weight (348 of its 512
//! trap cells) in 5 s.
//!
//! ```
//! use ksurv::plan::exact::{solve, ExactOptions};
//! use ksurv::problem::Problem;
//! // Two routes 0-1-3 and 0-2-3, each through its own trap with p = 0.5 (the paper's h
//! // would prune the root with h = 0).
//! let json = serde_json::json!({
//!     "map": {"graph": {"vertices": [[0, 0], [1, 1], [1, -1], [2, 0]], "edges": [[0, 1], [1, 3], [0, 2], [2, 3]]}},
//!     "traps": {"model": "fixed", "traps": [{"vertices": [1], "p": 0.5}, {"vertices": [2], "p": 0.5}]},
//!     "robots": {"count": 2, "start": 0, "goal": 3},
//!     "k": 1
//! });
//! let problem = Problem::from_json(&json, std::path::Path::new("."), "doc").unwrap();
//! let limited = solve(&problem, 1, &ExactOptions { node_limit: Some(1), ..Default::default() }, None).unwrap();
//! assert!(!limited.optimal && limited.upper_bound >= 0.75);
//! let out = solve(&problem, 1, &ExactOptions::default(), None).unwrap();
//! assert!(out.optimal && (out.survivability - 0.75).abs() < 1e-12);
//! ```

mod bound;
mod search;
mod units;

pub use units::MAX_VARIABLE_DISC_MEMBERSHIPS;

use crate::eval::exact::ExactEvaluator;
use crate::graph::VertexId;
use crate::problem::Problem;
use crate::{Error, Result};
use search::{Search, Settings};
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

/// The requests [`solve`] refuses, checked without searching: `k` outside `1..=n`, or more than
/// [`MAX_SEARCH_PATHS`] robots. Callers that plan an incumbent first can refuse before that.
///
/// ```
/// let problem = ksurv::paper::environment(1, 13, 1);
/// assert!(ksurv::plan::exact::check(&problem, 1).is_err());
/// ```
pub fn check(problem: &Problem, k: usize) -> Result<()> {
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
    Ok(())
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
    solve_with_progress(problem, k, opts, incumbent, &crate::progress::Silent)
}

/// [`solve`], reporting the best value and the open bound to `progress` (at most every
/// 250 ms); a `false` answer stops the search as a limit does, with a certified gap.
pub fn solve_with_progress(
    problem: &Problem,
    k: usize,
    opts: &ExactOptions,
    incumbent: Option<&[Vec<VertexId>]>,
    progress: &dyn crate::progress::Progress,
) -> Result<ExactOutcome> {
    let started = Instant::now();
    let n = problem.n();
    check(problem, k)?;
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
    // A sink that already asks to stop (an interrupt during the incumbent's plan) skips the
    // union bound, which reports no progress, and gets the search's first bound at once.
    let go_on = progress.update(&crate::progress::Update {
        stage: crate::progress::Stage::Search,
        fraction: None,
        best: incumbent.as_ref().map(|i| i.1),
        bound: None,
        robots: n,
    });
    let union_deadline = if go_on {
        opts.time_limit
            .map(|t| started + t.mul_f64(UNION_BOUND_SHARE))
    } else {
        Some(Instant::now())
    };
    let union_lb = union_bounds(problem, &robots, union_deadline);
    let settings = Settings {
        time_limit: if go_on {
            opts.time_limit.map(|t| t.saturating_sub(started.elapsed()))
        } else {
            Some(Duration::ZERO)
        },
        node_limit: opts.node_limit,
        arena_max: search::ARENA_MAX,
    };
    let found = Search::new(
        model, graph, &units, &robots, k, incumbent, settings, progress,
    )?
    .with_union_bounds(union_lb)
    .run();
    let (paths, survivability) = match found.paths {
        Some(p) => (p, found.value),
        None => {
            let p: Vec<Vec<VertexId>> = robots
                .iter()
                .map(|&(s, g)| super::paths::first_found_path(graph, s, g))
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

/// The share of the time limit that the per-path union bounds (see the module doc) may take, all
/// robots together.
pub const UNION_BOUND_SHARE: f64 = 0.1;

/// Most words of bitsets the union bound of one robot may hold: 128 MiB with a time limit, 8 MiB
/// without one (where the bound must not depend on the machine's speed, so only this budget
/// stops it).
const UNION_BOUND_WORDS: [usize; 2] = [1 << 24, 1 << 20];

/// Each robot's proven lower bound on the trap weight `−ln Pr` of any path from its start to its
/// goal ([`union_lower_bound`](super::beam::union_lower_bound), one search per distinct pair,
/// stopped at `deadline` or at its memory budget), shrunk by a relative `1e-9` against rounding;
/// `0` where the trap model has no trap lists (the variable-disc model), they are too large to
/// sweep, or the budget holds fewer labels than the map has vertices. Every completion of a
/// path meets at least that weight, so the search's per-path bound takes the larger of its own
/// and this one (see the module doc).
fn union_bounds(
    problem: &Problem,
    robots: &[(VertexId, VertexId)],
    deadline: Option<Instant>,
) -> Vec<f64> {
    use super::safest::{risk_work, ArcTraps, MAX_RISK_WORK};
    let g = &problem.map.graph;
    // The table's traps: fixed traps, or variable traps' shapes.
    let traps = match &problem.traps {
        crate::traps::TrapModel::Fixed(f) => f.p.len(),
        crate::traps::TrapModel::Variable(v) => v.shape_p.len(),
        crate::traps::TrapModel::VariableDisc(_) | crate::traps::TrapModel::Composite(_) => {
            return vec![0.0; robots.len()]
        }
    };
    let words = traps.div_ceil(64).max(1);
    let budget = UNION_BOUND_WORDS[usize::from(deadline.is_none())] / words;
    // A budget of fewer labels than vertices proves next to nothing (a big map): no table.
    let table = risk_work(g, &problem.traps)
        .filter(|&w| w <= MAX_RISK_WORK && budget >= g.num_vertices())
        .and_then(|_| ArcTraps::new(g, &problem.traps));
    let Some(table) = table else {
        return vec![0.0; robots.len()];
    };
    let mut found: Vec<((VertexId, VertexId), f64)> = Vec::new();
    robots
        .iter()
        .map(|&pair| {
            if let Some(&(_, lb)) = found.iter().find(|f| f.0 == pair) {
                return lb;
            }
            let lb = super::beam::union_lower_bound(
                g,
                &table,
                &table.weight,
                pair.0,
                pair.1,
                deadline,
                budget,
            ) * (1.0 - 1e-9);
            found.push((pair, lb));
            lb
        })
        .collect()
}

fn evaluate(problem: &Problem, paths: &[Vec<VertexId>], k: usize) -> Result<f64> {
    let fs = crate::eval::forbids(&problem.traps, &problem.map.graph, paths);
    let mut ev = ExactEvaluator::new(&problem.traps, paths.len())?;
    for (i, f) in fs.into_iter().enumerate() {
        ev.set_path(i, f);
    }
    Ok(ev.survive_k(k))
}
