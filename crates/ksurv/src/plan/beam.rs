//! Union beam: a best-first search for the safest route that keeps each partial
//! route's exact trap union, not a sum of vertex risks.
//!
//! The safest route is a minimum-union problem (a route's survival is `∏_{c ∈ F(P)} (1 − p_c)`).
//! Dijkstra on per-arc risks ([`safest_routes`](super::safest::safest_routes),
//! [`safen`](super::safest::safen)) counts a disc twice where a route leaves it and comes back,
//! so between two ways around an obstacle it may keep the worse. Here each label is a partial
//! route with the set of traps it meets (a bitset), labels are expanded in order of their exact
//! union weight (which never falls along a route), a label whose trap set holds another's at the
//! same vertex is dropped (it can only do worse), and each vertex is expanded from at most
//! `width` labels. With no width limit this is exact (label-setting on a monotone objective with
//! exact dominance); with a small width it is a beam. On the paper's environment at width 4,
//! followed by [`safen`](super::safest::safen) and [`slide_steps`](super::slide::slide_steps),
//! it finds seed 4's safest route (489 trap cells against 490 for the route without it).
//!
//! The same search with no width limit, as an A* search with an admissible estimate, gives
//! [`union_lower_bound`]: stopped early, it still proves a lower bound on every route's union,
//! which the complete method ([`crate::plan::exact`]) uses as a per-path bound.

use super::safest::ArcTraps;
use crate::graph::{Graph, VertexId};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Labels expanded per vertex by the planner's beam. On seeds 1..10 of the paper's environment
/// (k = 2..5) width 4 gave the default plans the highest mean `Survive_k` of widths 2, 3, 4 and
/// 6 (6 no higher); the beam takes about 2 ms there (a mean of 2.1 ms over those seeds).
pub const BEAM_WIDTH: usize = 4;

/// Most `width · arcs · ⌈traps / 64⌉` words of bitsets [`union_beam`] may hold (32 MiB): each
/// vertex is expanded at most `width` times and each expansion makes at most one label per arc,
/// so this bounds its memory. The beam runs where that stays small, as on the paper's
/// environment (about 1.4 million words at width 4), and returns `None` on bigger maps (from a side
/// of about 65 cells on a 4-neighbour grid with a trap at every cell).
pub const MAX_BEAM_WORDS: usize = 1 << 22;

/// A partial route.
struct Label {
    v: VertexId,
    /// The label this one extends (`u32::MAX` at the start).
    parent: u32,
    /// Its exact union weight under `base`.
    w: f64,
    /// The weight of the goal's traps it has not met (0 unless the search estimates them).
    h: f64,
    /// The highest breadth-first level from the start among its vertices (0 unless the search
    /// estimates).
    top: u32,
}

/// The route from `s` to `t` of least exact union weight under `base` that a best-first search
/// on exact unions finds, expanding each vertex from at most `width` labels (see the module doc;
/// `usize::MAX` makes it exact).
///
/// Arguments: the graph, the trap table, trap weights `base` (non-negative, indexed like
/// `table.weight`), the ends, the width, and when to stop (checked every 256 expansions).
/// Returns the route (simple: a loop never lowers a union, and dominance drops it) and its union
/// weight; `None` when `t` is unreachable (or every way to it was cut by the width), the
/// deadline passes, or the bitsets could exceed [`MAX_BEAM_WORDS`] at a finite width.
///
/// Complexity: `O(L · (words + deg · (t + labels_at · words)))` for `L ≤ width · V` expanded
/// labels, `words = ⌈traps / 64⌉`, `t` an arc's new traps and `labels_at` the labels kept at a
/// vertex; memory `O(L · deg · words)`.
///
/// ```
/// use ksurv::graph::Graph;
/// use ksurv::plan::beam::union_beam;
/// use ksurv::plan::safest::ArcTraps;
/// use ksurv::traps::{FixedTraps, TrapModel};
/// // A 3 × 2 grid: 0 1 2 on top, 3 4 5 below; one trap holds vertex 1.
/// let edges = [(0, 1, 1.0), (1, 2, 1.0), (3, 4, 1.0), (4, 5, 1.0), (0, 3, 1.0), (1, 4, 1.0), (2, 5, 1.0)];
/// let coords = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0, 1.0]];
/// let g = Graph::from_edges(coords, &edges);
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![1], 0.5)], 6).unwrap());
/// let t = ArcTraps::new(&g, &model).unwrap();
/// let (route, w) = union_beam(&g, &t, &t.weight, 0, 2, 4, None).unwrap();
/// assert_eq!((route, w), (vec![0, 3, 4, 5, 2], 0.0));
/// ```
pub fn union_beam(
    g: &Graph,
    table: &ArcTraps,
    base: &[f64],
    s: VertexId,
    t: VertexId,
    width: usize,
    deadline: Option<Instant>,
) -> Option<(Vec<VertexId>, f64)> {
    let words = base.len().div_ceil(64);
    if width != usize::MAX
        && width.saturating_mul(g.num_arcs()).saturating_mul(words) > MAX_BEAM_WORDS
    {
        return None;
    }
    match best_first(g, table, base, (s, t), width, false, deadline, usize::MAX) {
        Outcome::Found(route, w) => Some((route, w)),
        Outcome::Stopped(_) | Outcome::Unreachable => None,
    }
}

/// A proven lower bound on the least union weight under `base` of any route from `s` to `t`
/// (the exact least weight when the search finishes): the union beam with no width limit, as
/// an A* search whose estimate of what a partial route must still meet is admissible:
///
/// * the weight of the goal's traps it has not met (every route meets them);
/// * plus, over a chain of breadth-first levels from `s` above the route's highest level, each
///   level's least trap weight of a vertex, where the chain's levels share no trap with each
///   other, with the levels the route has reached, or with the goal (the rest of the route
///   visits every level up to the goal's, and meets new traps at each of those; see `Levels`).
///
/// It stops at `deadline` or once it holds `max_labels` labels. At every moment some open label
/// bounds every route from below, so the least open priority does; the estimate is not
/// consistent, so that may fall, and the highest one seen is returned. `f64::INFINITY` when `t`
/// is unreachable. It serves the complete method's per-path bound ([`crate::plan::exact`]).
/// On the paper's environment (seeds 1..3) it proves 345 / 304 / 363 of the best routes' trap
/// cells (512 on seed 1) in 1 s, against 254 / 252 / 261 with the goal's traps alone.
///
/// Complexity: a breadth-first search and `O(Σ_v |traps at v|)` for the levels, then as
/// [`union_beam`] with `L ≤ max_labels` labels; memory `O(max_labels · ⌈traps / 64⌉)` words.
///
/// ```
/// use ksurv::graph::Graph;
/// use ksurv::plan::beam::union_lower_bound;
/// use ksurv::plan::safest::ArcTraps;
/// use ksurv::traps::{FixedTraps, TrapModel};
/// // A path 0 - 1 - 2 whose middle vertex holds a trap of weight −ln(1 − 0.5).
/// let g = Graph::from_edges(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], &[(0, 1, 1.0), (1, 2, 1.0)]);
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![1], 0.5)], 3).unwrap());
/// let t = ArcTraps::new(&g, &model).unwrap();
/// assert!((union_lower_bound(&g, &t, &t.weight, 0, 2, None, 100) - 2f64.ln()).abs() < 1e-12);
/// ```
pub fn union_lower_bound(
    g: &Graph,
    table: &ArcTraps,
    base: &[f64],
    s: VertexId,
    t: VertexId,
    deadline: Option<Instant>,
    max_labels: usize,
) -> f64 {
    match best_first(
        g,
        table,
        base,
        (s, t),
        usize::MAX,
        true,
        deadline,
        max_labels,
    ) {
        Outcome::Found(_, w) => w,
        Outcome::Stopped(lb) => lb,
        Outcome::Unreachable => f64::INFINITY,
    }
}

/// How [`best_first`] ended.
enum Outcome {
    /// The route it found to the goal, and its union weight.
    Found(Vec<VertexId>, f64),
    /// Stopped by the deadline or the label budget: the highest least open priority it saw (a
    /// lower bound on every route's weight when the estimate is admissible and the width
    /// unlimited).
    Stopped(f64),
    /// The goal is unreachable.
    Unreachable,
}

/// The best-first search on exact unions behind [`union_beam`] (`goal_estimate` off: ordered by
/// union weight) and [`union_lower_bound`] (on: plus its estimate), from `ends.0` to `ends.1`.
#[allow(clippy::too_many_arguments)]
fn best_first(
    g: &Graph,
    table: &ArcTraps,
    base: &[f64],
    (s, t): (VertexId, VertexId),
    width: usize,
    goal_estimate: bool,
    deadline: Option<Instant>,
    max_labels: usize,
) -> Outcome {
    let words = base.len().div_ceil(64);
    let mut at_goal = vec![false; if goal_estimate { base.len() } else { 0 }];
    for &c in table.at.row(t as usize).iter().filter(|_| goal_estimate) {
        at_goal[c as usize] = true;
    }
    let mut labels: Vec<Label> = Vec::new();
    // Label `i`'s traps: `bits[i · words..(i + 1) · words]`.
    let mut bits: Vec<u64> = Vec::new();
    // The labels expanded at each vertex (for dominance; at most `width`).
    let mut at: Vec<Vec<u32>> = vec![Vec::new(); g.num_vertices()];
    let (mut w0, mut h0) = (0.0, 0.0);
    bits.resize(words, 0);
    for &c in table.at.row(s as usize) {
        let (i, m) = (c as usize / 64, 1u64 << (c % 64));
        if bits[i] & m == 0 {
            bits[i] |= m;
            w0 += base[c as usize];
        }
    }
    for &c in table.at.row(t as usize).iter().filter(|_| goal_estimate) {
        if bits[c as usize / 64] & (1u64 << (c % 64)) == 0 {
            h0 += base[c as usize];
        }
    }
    let levels = if goal_estimate {
        Levels::new(g, table, base, s, t, &at_goal)
    } else {
        Levels::default()
    };
    let ahead = |top: u32| levels.ahead.get(top as usize).copied().unwrap_or(0.0);
    labels.push(Label {
        v: s,
        parent: u32::MAX,
        w: w0,
        h: h0,
        top: 0,
    });
    // Ordered by priority `w + h + ahead(top)` (non-negative, so its bits order like it), then
    // steps, then id.
    let mut heap: BinaryHeap<Reverse<(u64, u32, u32)>> = BinaryHeap::new();
    heap.push(Reverse(((w0 + h0 + ahead(0)).to_bits(), 0, 0)));
    let mut scratch = vec![0u64; words];
    let mut pops = 0u32;
    // The highest least open priority so far: each is a lower bound (the estimate is
    // admissible, not consistent, so the least open priority may fall as the search goes on).
    let mut bound = 0u64;
    while let Some(Reverse((key, steps, id))) = heap.pop() {
        pops = pops.wrapping_add(1);
        bound = bound.max(key);
        if labels.len() >= max_labels
            || pops.is_multiple_of(256) && deadline.is_some_and(|d| Instant::now() >= d)
        {
            return Outcome::Stopped(f64::from_bits(bound));
        }
        let v = labels[id as usize].v;
        if at[v as usize].len() >= width || dominated(&labels, &bits, words, &at[v as usize], id) {
            continue;
        }
        at[v as usize].push(id);
        if v == t {
            let mut route = Vec::new();
            let mut x = id;
            while x != u32::MAX {
                route.push(labels[x as usize].v);
                x = labels[x as usize].parent;
            }
            route.reverse();
            return Outcome::Found(route, labels[id as usize].w);
        }
        let from = id as usize * words;
        for a in g.arc_range(v) {
            let u = g.arc_target(a);
            if at[u as usize].len() >= width {
                continue;
            }
            scratch.copy_from_slice(&bits[from..from + words]);
            let (mut w, mut h) = (labels[id as usize].w, labels[id as usize].h);
            for &c in table.new.row(a) {
                let (i, m) = (c as usize / 64, 1u64 << (c % 64));
                if scratch[i] & m == 0 {
                    scratch[i] |= m;
                    w += base[c as usize];
                    if goal_estimate && at_goal[c as usize] {
                        h = (h - base[c as usize]).max(0.0);
                    }
                }
            }
            let top = match levels.level.get(u as usize) {
                Some(&l) => labels[id as usize].top.max(l),
                None => 0,
            };
            let nid = labels.len() as u32;
            labels.push(Label {
                v: u,
                parent: id,
                w,
                h,
                top,
            });
            bits.extend_from_slice(&scratch);
            if dominated(&labels, &bits, words, &at[u as usize], nid) {
                labels.pop();
                bits.truncate(nid as usize * words);
                continue;
            }
            heap.push(Reverse(((w + h + ahead(top)).to_bits(), steps + 1, nid)));
        }
    }
    Outcome::Unreachable
}

/// The breadth-first levels from the start, for [`union_lower_bound`]'s estimate of the traps a
/// route must still meet. Every route from a vertex at level `l` to the goal (level `D`) visits
/// every level in `(l, D]`. If a route's vertices all lie at levels up to `top`, and levels
/// `d_1 < d_2 < …` above `top` have trap sets disjoint from those of all lower levels (below
/// `top`, below `d_1`, …) and from the goal's, then the rest of the route meets, at each `d_j`,
/// a vertex's traps that nothing before met: at least the least trap weight `m_d` of a vertex
/// at that level. `ahead[top]` is the sum over the greedy such chain (each `d_j` the first level
/// that qualifies), an admissible estimate.
#[derive(Default)]
struct Levels {
    /// Each vertex's level (`u32::MAX` when unreachable).
    level: Vec<u32>,
    /// `ahead[l]`: the estimate for routes whose vertices lie at levels up to `l`.
    ahead: Vec<f64>,
}

impl Levels {
    /// `at_goal[c]`: does the goal hold trap `c`?
    fn new(
        g: &Graph,
        table: &ArcTraps,
        base: &[f64],
        s: VertexId,
        t: VertexId,
        at_goal: &[bool],
    ) -> Levels {
        let n = g.num_vertices();
        let mut level = vec![u32::MAX; n];
        let mut queue = std::collections::VecDeque::from([s]);
        level[s as usize] = 0;
        while let Some(v) = queue.pop_front() {
            for &u in g.neighbors(v) {
                if level[u as usize] == u32::MAX {
                    level[u as usize] = level[v as usize] + 1;
                    queue.push_back(u);
                }
            }
        }
        let Some(goal) = Some(level[t as usize]).filter(|&d| d != u32::MAX) else {
            return Levels::default();
        };
        let top = goal as usize;
        // Each trap's lowest level; each level's lowest trap level,
        // whether it shares a trap with the goal, and the least trap weight of its vertices.
        let mut low = vec![u32::MAX; base.len()];
        for v in (0..n).filter(|&v| level[v] != u32::MAX) {
            for &c in table.at.row(v) {
                low[c as usize] = low[c as usize].min(level[v]);
            }
        }
        let (mut lo, mut goalish, mut least) = (
            vec![u32::MAX; top + 1],
            vec![false; top + 1],
            vec![f64::INFINITY; top + 1],
        );
        for v in (0..n).filter(|&v| (level[v] as usize) <= top) {
            let d = level[v] as usize;
            let row = table.at.row(v);
            for &c in row {
                lo[d] = lo[d].min(low[c as usize]);
                goalish[d] |= at_goal[c as usize];
            }
            least[d] = least[d].min(row.iter().map(|&c| base[c as usize]).sum());
        }
        // ahead[l] = least[d] + ahead[d] for the first d > l with lo[d] > l, not the goal's
        // (looked for among the next 4 096 levels, so that a deep graph costs O(levels), not
        // O(levels²); without one, 0 is still a lower bound).
        let mut ahead = vec![0.0; top + 1];
        for l in (0..=top).rev() {
            let within = l + 1..=top.min(l + 4096);
            if let Some(d) = within
                .into_iter()
                .find(|&d| lo[d] as usize > l && !goalish[d])
            {
                ahead[l] = least[d] + ahead[d];
            }
        }
        Levels { level, ahead }
    }
}

/// Is label `id` dominated by one of the labels `others` (expanded at its vertex): one that
/// meets a subset of its traps? (A subset weighs no more, so heavier labels are not compared.)
fn dominated(labels: &[Label], bits: &[u64], words: usize, others: &[u32], id: u32) -> bool {
    let w = labels[id as usize].w;
    let mine = &bits[id as usize * words..(id as usize + 1) * words];
    others.iter().any(|&o| {
        let theirs = &bits[o as usize * words..(o as usize + 1) * words];
        labels[o as usize].w <= w + 1e-9 * (1.0 + w)
            && theirs.iter().zip(mine).all(|(x, y)| x & !y == 0)
    })
}

#[cfg(test)]
mod tests {
    use super::{union_beam, union_lower_bound};
    use crate::graph::{Graph, VertexId};
    use crate::plan::safest::ArcTraps;
    use crate::plan::test_grids::{self, union};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeSet;

    /// A small random grid (4 or 8 neighbours, obstacles) with disc traps of random weights.
    fn instance(seed: u64) -> (Graph, ArcTraps, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        test_grids::grid(&mut rng, seed, 2..6, 2..5, 0.15, 0.5..2.0)
    }

    /// 300 seeded instances with their goal (the last vertex) and the least union weight of a
    /// route from vertex 0 to it (`None` when unreachable).
    #[allow(clippy::type_complexity)]
    fn instances() -> impl Iterator<Item = (u64, Graph, ArcTraps, Vec<f64>, VertexId, Option<f64>)>
    {
        (0..300u64).map(|seed| {
            let (g, table, base) = instance(seed);
            let t = g.num_vertices() as VertexId - 1;
            let least = least_union(&g, &table, &base, &mut vec![0], t);
            (seed, g, table, base, t, least)
        })
    }

    /// The least union weight over every simple path from `v` to `t` (depth-first enumeration).
    fn least_union(
        g: &Graph,
        table: &ArcTraps,
        base: &[f64],
        path: &mut Vec<VertexId>,
        t: VertexId,
    ) -> Option<f64> {
        let v = *path.last().expect("a start");
        if v == t {
            return Some(union(table, base, path));
        }
        let mut best: Option<f64> = None;
        for &u in g.neighbors(v) {
            if path.contains(&u) {
                continue;
            }
            path.push(u);
            if let Some(w) = least_union(g, table, base, path, t) {
                best = Some(best.map_or(w, |b: f64| b.min(w)));
            }
            path.pop();
        }
        best
    }

    /// With no width limit the beam is exact: its union weight is the least over all simple
    /// paths (enumerated), and at every width its route is a simple path from `s` to `t` whose
    /// reported weight is its union weight, never below that least.
    #[test]
    fn unlimited_beam_is_the_least_union_of_all_simple_paths() {
        let mut checked = 0;
        for (seed, g, table, base, t, least) in instances() {
            for width in [1, 2, 4, usize::MAX] {
                let found = union_beam(&g, &table, &base, 0, t, width, None);
                let ctx = format!("seed {seed}, width {width}: {found:?}, least {least:?}");
                match (&found, least) {
                    (None, None) => {}
                    (Some((route, w)), Some(least)) => {
                        assert_eq!(route.first(), Some(&0), "{ctx}");
                        assert_eq!(route.last(), Some(&t), "{ctx}");
                        assert!(
                            route.windows(2).all(|p| g.arc(p[0], p[1]).is_some()),
                            "{ctx}"
                        );
                        let distinct: BTreeSet<VertexId> = route.iter().copied().collect();
                        assert_eq!(distinct.len(), route.len(), "{ctx}");
                        assert!((union(&table, &base, route) - w).abs() < 1e-9, "{ctx}");
                        assert!(*w >= least - 1e-9, "{ctx}");
                        if width == usize::MAX {
                            assert!((w - least).abs() < 1e-9, "{ctx}");
                            checked += 1;
                        }
                    }
                    _ => panic!("{ctx}"),
                }
            }
        }
        assert!(checked > 200, "too few reachable instances: {checked}");
    }

    /// The lower bound never exceeds the least union over all simple paths, equals it when the
    /// search finishes, and is then infinite exactly when the goal is unreachable.
    #[test]
    fn union_lower_bound_is_below_every_path_and_exact_when_finished() {
        let (mut finished, mut cut) = (0, 0);
        for (seed, g, table, base, t, least) in instances() {
            for max_labels in [2, 8, 32, usize::MAX] {
                let lb = union_lower_bound(&g, &table, &base, 0, t, None, max_labels);
                let ctx = format!("seed {seed}, labels {max_labels}: {lb} against {least:?}");
                match least {
                    None if max_labels == usize::MAX => assert_eq!(lb, f64::INFINITY, "{ctx}"),
                    None => {}
                    Some(least) => {
                        assert!(lb <= least + 1e-9, "{ctx}");
                        if max_labels == usize::MAX {
                            assert!((lb - least).abs() < 1e-9, "{ctx}");
                            finished += 1;
                        } else if lb < least - 1e-9 {
                            cut += 1;
                        }
                    }
                }
            }
        }
        assert!(
            finished > 200 && cut > 100,
            "finished {finished}, cut short {cut}"
        );
    }
}
