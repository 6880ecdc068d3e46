//! Path generation (paper section V.B.1): `w` candidate s–g paths, duplicates removed.
//!
//! * [`Generator::RandomTree`]: the s–g path of a uniform random spanning tree. By Wilson's
//!   algorithm rooted at `g`, the tree path from `s` is exactly the loop-erased random walk from
//!   `s` to `g`, so only that walk is run.
//! * [`Generator::Penalty`]: the iterative penalty method: after each shortest path, its edges'
//!   lengths are multiplied by the penalty factor.
//! * [`Generator::KShortest`]: Yen's `k` shortest loopless paths, the familiar baseline.

use super::paths::PathFinder;
use crate::graph::{Graph, VertexId};
use crate::progress::Deadline;
use rand::Rng;
use std::collections::HashSet;

/// On graphs big enough for A* ([`super::paths::ASTAR_MIN_VERTICES`]), the penalty method
/// stops once its searches have settled this many times `|V|` vertices in all (with at least
/// one path). Its first searches follow the goal closely, but every path raises the weights
/// around the start and the goal, which all paths cross, so later searches spread over the
/// whole map (and the weights grow as `2^rounds`, until lengths no longer register and paths
/// repeat): past the budget, each further candidate would cost a full search.
pub const BIG_GRAPH_WORK: f64 = 2.0;

/// A candidate generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Generator {
    /// Uniform random spanning trees (Wilson).
    RandomTree,
    /// Iterative penalty with the given factor.
    Penalty {
        /// Edge-length multiplier after each path (> 1).
        factor: f64,
    },
    /// Yen's k shortest loopless paths.
    KShortest,
}

impl Generator {
    /// The name used in outputs and CLI flags.
    pub fn name(&self) -> &'static str {
        match self {
            Generator::RandomTree => "random-tree",
            Generator::Penalty { .. } => "penalty",
            Generator::KShortest => "k-shortest",
        }
    }
}

/// Generates up to `w` distinct s–g paths (fewer when the graph has fewer, or when the method
/// stops finding new ones). The result is never empty when `g` is reachable from `s`.
///
/// ```
/// use ksurv::plan::generate::{generate, Generator};
/// use rand::SeedableRng;
/// let map = ksurv::maps::grid::from_rows(&["....".into(), "....".into()], 4, "x", "grid").unwrap();
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let ps = generate(&map.graph, 0, 7, 5, Generator::Penalty { factor: 2.0 }, &mut rng);
/// assert!(ps.len() >= 2 && ps.iter().all(|p| p[0] == 0 && *p.last().unwrap() == 7));
/// ```
pub fn generate<R: Rng>(
    g: &Graph,
    s: VertexId,
    t: VertexId,
    w: usize,
    gen: Generator,
    rng: &mut R,
) -> Vec<Vec<VertexId>> {
    generate_until(g, s, t, w, gen, rng, None)
}

/// [`generate`], stopping at `deadline` with the paths found so far (at least one).
pub fn generate_until<R: Rng>(
    g: &Graph,
    s: VertexId,
    t: VertexId,
    w: usize,
    gen: Generator,
    rng: &mut R,
    deadline: Option<std::time::Instant>,
) -> Vec<Vec<VertexId>> {
    generate_with(
        &mut PathFinder::new(g),
        s,
        t,
        w,
        gen,
        rng,
        &Deadline::at(deadline),
    )
}

/// [`generate_until`] with a caller's [`PathFinder`] on the graph, which keeps the goal's
/// distances for the caller's later searches to the same goal, stopping at `stop` (its instant,
/// or a cancel from its progress sink) with the paths found so far (at least one).
pub fn generate_with<R: Rng>(
    finder: &mut PathFinder<'_>,
    s: VertexId,
    t: VertexId,
    w: usize,
    gen: Generator,
    rng: &mut R,
    stop: &Deadline<'_>,
) -> Vec<Vec<VertexId>> {
    let g = finder.graph();
    let deadline = stop.instant();
    let expired = || stop.reached();
    let w = w.max(1);
    if s == t {
        return vec![vec![s]];
    }
    match gen {
        Generator::Penalty { factor } => penalty(finder, s, t, w, factor, stop),
        Generator::RandomTree => {
            // Stop after many duplicates in a row (tiny graphs have few s-g tree paths).
            let mut out = Distinct::default();
            while out.paths.len() < w && out.misses < 20 * w && (out.paths.is_empty() || !expired())
            {
                match loop_erased_walk_until(g, s, t, rng, deadline) {
                    Some(p) => out.offer(p),
                    None => {
                        // Out of time before any walk arrived: the shortest path, so that the
                        // plan still has a candidate.
                        if out.paths.is_empty() {
                            if let Ok(Some(p)) = finder.find(g.arc_lengths(), s, t, None) {
                                out.offer(p);
                            }
                        }
                        break;
                    }
                }
            }
            out.paths
        }
        Generator::KShortest => yen_until(finder, s, t, w, stop),
    }
}

fn penalty(
    finder: &mut PathFinder<'_>,
    s: VertexId,
    t: VertexId,
    w: usize,
    factor: f64,
    stop: &Deadline<'_>,
) -> Vec<Vec<VertexId>> {
    let g = finder.graph();
    let deadline = stop.instant();
    let mut weights = g.arc_lengths().to_vec();
    let mut out = Distinct::default();
    let budget = BIG_GRAPH_WORK * g.num_vertices() as f64;
    while out.paths.len() < w
        && out.misses < 3 * w + 10
        && finder.settled().is_none_or(|s| s as f64 <= budget)
    {
        // The first path is always found: when the deadline stops its search (on a big map),
        // the first shortest path a breadth-first search finds instead.
        if !out.paths.is_empty() && stop.reached() {
            break;
        }
        let p = match finder.find(&weights, s, t, deadline) {
            Ok(Some(p)) => p,
            Err(_) if out.paths.is_empty() => {
                let p = super::paths::first_found_path(g, s, t);
                if p.first() != Some(&s) {
                    break; // unreachable
                }
                p
            }
            _ => break,
        };
        for e in p.windows(2) {
            for (a, b) in [(e[0], e[1]), (e[1], e[0])] {
                if let Some(arc) = g.arc(a, b) {
                    weights[arc] *= factor;
                }
            }
        }
        out.offer(p);
    }
    out.paths
}

/// Generated paths without duplicates, counting the duplicates offered in a row.
#[derive(Default)]
struct Distinct {
    seen: HashSet<Vec<VertexId>>,
    paths: Vec<Vec<VertexId>>,
    misses: usize,
}

impl Distinct {
    fn offer(&mut self, p: Vec<VertexId>) {
        if self.seen.insert(p.clone()) {
            self.paths.push(p);
            self.misses = 0;
        } else {
            self.misses += 1;
        }
    }
}

/// A loop-erased random walk from `s` until it hits `t` (uniform over neighbours).
///
/// Complexity: the walk's hitting time; the graph must connect `s` and `t`.
pub fn loop_erased_walk<R: Rng>(g: &Graph, s: VertexId, t: VertexId, rng: &mut R) -> Vec<VertexId> {
    loop_erased_walk_until(g, s, t, rng, None).expect("no deadline")
}

/// [`loop_erased_walk`], giving up (`None`) at `deadline`: on a big map one walk can take
/// millions of steps. The clock is read every 65 536 steps, so the walk, and the random numbers
/// it draws, are the same as without a deadline until then.
pub fn loop_erased_walk_until<R: Rng>(
    g: &Graph,
    s: VertexId,
    t: VertexId,
    rng: &mut R,
    deadline: Option<std::time::Instant>,
) -> Option<Vec<VertexId>> {
    // Wilson's "next" pointers: the last exit from each visited vertex.
    let mut next: Vec<VertexId> = vec![VertexId::MAX; g.num_vertices()];
    let mut u = s;
    let mut steps = 0u64;
    while u != t {
        let nb = g.neighbors(u);
        let v = nb[rng.random_range(0..nb.len())];
        next[u as usize] = v;
        u = v;
        steps += 1;
        if steps.is_multiple_of(65_536) && deadline.is_some_and(|d| std::time::Instant::now() >= d)
        {
            return None;
        }
    }
    let mut path = vec![s];
    let mut u = s;
    while u != t {
        u = next[u as usize];
        path.push(u);
    }
    Some(path)
}

/// Yen's algorithm: the `w` shortest loopless s–t paths, in order of length.
///
/// Complexity: `O(w · L · Dijkstra)` for paths of `L` vertices.
pub fn yen(g: &Graph, s: VertexId, t: VertexId, w: usize) -> Vec<Vec<VertexId>> {
    yen_until(&mut PathFinder::new(g), s, t, w, &Deadline::never())
}

fn yen_until(
    finder: &mut PathFinder<'_>,
    s: VertexId,
    t: VertexId,
    w: usize,
    stop: &Deadline<'_>,
) -> Vec<Vec<VertexId>> {
    let deadline = stop.instant();
    let expired = || stop.reached();
    let g = finder.graph();
    let base = g.arc_lengths();
    let Ok(Some(first)) = finder.find(base, s, t, None) else {
        return Vec::new();
    };
    let mut out: Vec<Vec<VertexId>> = vec![first];
    let mut pool: Vec<(f64, Vec<VertexId>)> = Vec::new();
    let mut in_pool: HashSet<Vec<VertexId>> = HashSet::new();
    let mut weights = base.to_vec();
    while out.len() < w && !expired() {
        let last = out.last().expect("non-empty").clone();
        for i in 0..last.len() - 1 {
            let spur = last[i];
            let root = &last[..=i];
            weights.copy_from_slice(base);
            for p in &out {
                if p.len() > i && &p[..=i] == root {
                    for (a, b) in [(p[i], p[i + 1]), (p[i + 1], p[i])] {
                        if let Some(arc) = g.arc(a, b) {
                            weights[arc] = f64::INFINITY;
                        }
                    }
                }
            }
            for &r in &root[..i] {
                for arc in g.arc_range(r) {
                    weights[arc] = f64::INFINITY;
                    if let Some(back) = g.arc(g.arc_target(arc), r) {
                        weights[back] = f64::INFINITY;
                    }
                }
            }
            let tail = match finder.find(&weights, spur, t, deadline) {
                Ok(Some(tail)) => tail,
                Ok(None) => continue,
                Err(_) => break,
            };
            let mut cand = root[..i].to_vec();
            cand.extend(tail);
            if !in_pool.contains(&cand) && !out.contains(&cand) {
                let len = g.walk_length(&cand).unwrap_or(f64::INFINITY);
                in_pool.insert(cand.clone());
                pool.push((len, cand));
            }
        }
        if pool.is_empty() {
            break;
        }
        // Shortest first; ties by vertex sequence, for determinism.
        let best = (0..pool.len())
            .min_by(|&a, &b| {
                pool[a]
                    .0
                    .total_cmp(&pool[b].0)
                    .then_with(|| pool[a].1.cmp(&pool[b].1))
            })
            .expect("non-empty");
        let (_, p) = pool.swap_remove(best);
        out.push(p);
    }
    out
}
