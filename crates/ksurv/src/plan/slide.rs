//! Step slides: an exact local move on a route's trap union that shifts a whole
//! stretch of the route sideways by one step.
//!
//! On a grid, the safe routes of the paper's environment are long staircases, and the safest
//! one is often the same staircase moved over by one cell, where one more cell of a disc falls
//! on an obstacle. No window of [`safen`](super::safest::safen) finds it (its bound counts a
//! disc twice where a staircase leaves it and comes back), nor does a corner flip
//! ([`flip_corners`](super::safest::flip_corners) only moves straight runs), and moving the
//! staircase part of the way costs more at its ends than it saves. The slide takes one step `d`
//! of the route out at one place and puts it in at another, so that the stretch in between is
//! translated by `d` (or by `−d`), at the same number of steps.

use super::safest::{arc_toward, offset, same_step, shift_traps, ArcTraps};
use crate::graph::{Graph, VertexId};
use std::time::Instant;

/// The longest stretch (in vertices) a slide translates, so that a sweep costs
/// `O(route · MAX_SLIDE)` moves on a long route of a big map, not `O(route²)`.
pub const MAX_SLIDE: usize = 64;

/// Most sweeps of [`slide_steps`] over the route (each both ways).
const SWEEPS: usize = 8;

/// A trial slide stops growing its stretch once the stretch has raised the union weight by
/// more than this many of the heaviest trap's weight: past that, a longer stretch seldom wins
/// it back. (On the paper's environments, seeds 1..10 and k = 1..5, a cut at 4 kept the default
/// plans' quality of no cut and took a third of the slides' time: 2.2 ms against 3.3 ms a
/// plan; at 2 the plans got worse.)
const CUT: f64 = 4.0;

/// Exact local search by step slides: for each vertex `v_i` of the route and each step `d` the
/// route takes later (at `v_j → v_{j+1}`, `j − i` at most [`MAX_SLIDE`]), the route that takes
/// `d` right after `v_i` and not at `v_j` (its stretch `v_{i+1}..=v_j` replaced by
/// `v_i + d..=v_{j−1} + d`), and the same on the reversed route (the step taken later). The
/// slide that lowers the exact union weight under `base` most at each `i` is taken, while a
/// sweep improves (at most 8 sweeps). The new vertices must be off the rest of the route, so a
/// simple route stays simple. A trial stops growing its stretch past `CUT` (so the search is
/// a heuristic, not every slide). The moves need vertices at the same coordinate offsets, as on
/// grid maps; a route with more than [`MAX_DIRECTIONS`] distinct steps (a road map's) is
/// returned as it is.
///
/// Arguments: the graph, the trap table, the weights `base` of the union (the table's own, or
/// raised ones), a simple route, and when to stop (checked at each vertex of a sweep). Returns
/// the route, whose union weight under `base` is never higher.
///
/// Complexity: per sweep, `O(|route| · MAX_SLIDE · s · (deg + t))`, `s` the distinct steps of the
/// route (4 on a 4-neighbour grid), `deg` the degree and `t` the new traps of an arc (for a
/// disc of radius `R` on a grid, about `2R + 1`): a slide's union is kept as the stretch grows,
/// each vertex moved by its arc's new traps.
///
/// ```
/// use ksurv::graph::Graph;
/// use ksurv::plan::safest::ArcTraps;
/// use ksurv::plan::slide::slide_steps;
/// use ksurv::traps::{FixedTraps, TrapModel};
/// // A 3 × 2 grid: 0 1 2 on top, 3 4 5 below; one trap holds vertex 1.
/// let edges = [(0, 1, 1.0), (1, 2, 1.0), (3, 4, 1.0), (4, 5, 1.0), (0, 3, 1.0), (1, 4, 1.0), (2, 5, 1.0)];
/// let coords = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0, 1.0]];
/// let g = Graph::from_edges(coords, &edges);
/// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![1], 0.5)], 6).unwrap());
/// let t = ArcTraps::new(&g, &model).unwrap();
/// // 0 → 1 → 2 → 5 meets the trap; the slide takes the down step first: 0 → 3 → 4 → 5.
/// assert_eq!(slide_steps(&g, &t, &t.weight, vec![0, 1, 2, 5], None), vec![0, 3, 4, 5]);
/// ```
pub fn slide_steps(
    g: &Graph,
    table: &ArcTraps,
    base: &[f64],
    mut route: Vec<VertexId>,
    deadline: Option<Instant>,
) -> Vec<VertexId> {
    if route.len() < 3 {
        return route;
    }
    let heaviest = base.iter().fold(0.0f64, |a, &b| a.max(b));
    let mut s = Slides::new(g, table, base, CUT * heaviest);
    shift_traps(table, &mut s.count, &route, true);
    for _ in 0..SWEEPS {
        let mut improved = false;
        for _ in 0..2 {
            route.reverse();
            improved |= s.sweep(&mut route, deadline);
        }
        if !improved {
            break;
        }
    }
    route
}

/// Most distinct steps a route may take for [`slide_steps`] to search it: 8, those of an
/// 8-neighbour grid. A route of a road map takes a different step at almost every vertex, and
/// there are no slides to find.
pub const MAX_DIRECTIONS: usize = 8;

/// The state of [`slide_steps`].
struct Slides<'a> {
    g: &'a Graph,
    table: &'a ArcTraps,
    base: &'a [f64],
    /// Route vertices at each trap.
    count: Vec<u32>,
    /// Each route vertex's position (`u32::MAX` off the route).
    pos: Vec<u32>,
    /// The distinct steps (coordinate offsets) of the route.
    dirs: Vec<[f64; 2]>,
    /// `steps[t]`: the index in `dirs` of the step `route[t] → route[t + 1]`.
    steps: Vec<u8>,
    /// `back[t]`: the arc `route[t + 1] → route[t]`.
    back: Vec<u32>,
    /// `moves[t · |dirs| + d]`: `route[t]` moved by step `d`, the arc there and the arc back
    /// (`NONE` when there is no such neighbour).
    moves: Vec<Move>,
    /// The traps whose count a slide's trial raised (`true`) or lowered, to undo it.
    log: Vec<(u32, bool)>,
    /// A trial stops once its stretch has raised the union weight by more than this.
    cut: f64,
}

/// One entry of [`Slides::moves`].
#[derive(Clone, Copy)]
struct Move {
    to: VertexId,
    arc: u32,
    back: u32,
    /// Is `to` linked to the next vertex's moved copy (the step translated)? Not always on an
    /// 8-neighbour grid, which forbids cutting an obstacle's corner.
    linked: bool,
}

const NONE: u32 = u32::MAX;

impl<'a> Slides<'a> {
    /// No route yet (`count` all zero).
    fn new(g: &'a Graph, table: &'a ArcTraps, base: &'a [f64], cut: f64) -> Self {
        Slides {
            g,
            table,
            base,
            count: vec![0; table.weight.len()],
            pos: vec![u32::MAX; g.num_vertices()],
            dirs: Vec::new(),
            steps: Vec::new(),
            back: Vec::new(),
            moves: Vec::new(),
            log: Vec::new(),
            cut,
        }
    }

    /// Traps of arc `arc`'s new traps joining (`add`) or leaving the count; returns the fall
    /// of the union weight.
    fn apply(&mut self, arc: u32, add: bool) -> f64 {
        let mut fall = 0.0;
        for &c in self.table.new.row(arc as usize) {
            let n = &mut self.count[c as usize];
            if add {
                if *n == 0 {
                    fall -= self.base[c as usize];
                }
                *n += 1;
            } else {
                *n -= 1;
                if *n == 0 {
                    fall += self.base[c as usize];
                }
            }
            self.log.push((c, add));
        }
        fall
    }

    /// One sweep over `route` (each `i`, the best slide of a later step to it); `true` when a
    /// slide was taken. `false` at once when the route has more than [`MAX_DIRECTIONS`]
    /// distinct steps.
    fn sweep(&mut self, route: &mut Vec<VertexId>, deadline: Option<Instant>) -> bool {
        if !self.index(route) {
            return false;
        }
        let mut improved = false;
        let mut seen: Vec<u8> = Vec::new();
        for i in 0..route.len().saturating_sub(2) {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return improved;
            }
            let last = (i + MAX_SLIDE).min(route.len() - 2);
            seen.clear();
            for &d in &self.steps[i + 1..=last] {
                if d != self.steps[i] && !seen.contains(&d) {
                    seen.push(d);
                }
            }
            // The best slide at `i`: (gain, j, step).
            let mut best: Option<(f64, usize, u8)> = None;
            for &d in &seen {
                if let Some((j, gain)) = self.best_slide(i, last, d) {
                    if best.is_none_or(|b| gain > b.0) {
                        best = Some((gain, j, d));
                    }
                }
                self.undo();
            }
            if let Some((_, j, d)) = best {
                let nd = self.dirs.len();
                let moved: Vec<VertexId> =
                    (i..j).map(|t| self.moves[t * nd + d as usize].to).collect();
                route[i + 1..=j]
                    .iter()
                    .for_each(|&v| self.pos[v as usize] = u32::MAX);
                shift_traps(self.table, &mut self.count, &route[i + 1..=j], false);
                shift_traps(self.table, &mut self.count, &moved, true);
                route.splice(i + 1..=j, moved);
                // The steps `i..=j` turned (step `d` moved to `i`), vertices `i + 1..=j` moved.
                self.reindex(route, i, j + 1);
                improved = true;
            }
        }
        improved
    }

    /// The best slide of step `d` (taken at some `v_j → v_{j+1}`, `j ≤ last`) to right after
    /// `route[i]`: its `j` and the fall of the union weight, when positive. Leaves the trial's
    /// changes of `count` in the log.
    fn best_slide(&mut self, i: usize, last: usize, d: u8) -> Option<(usize, f64)> {
        let nd = self.dirs.len();
        let first = self.moves[i * nd + d as usize];
        if first.arc == NONE {
            return None;
        }
        // The farthest route position a moved vertex lands on: the slide is valid once the
        // stretch it replaces reaches it; one at or before `i` would close a loop.
        let mut reach = i + 1;
        let lands = |p: u32, reach: &mut usize| -> bool {
            if p != u32::MAX {
                *reach = (*reach).max(p as usize);
            }
            p == u32::MAX || p as usize > i
        };
        if !lands(self.pos[first.to as usize], &mut reach) {
            return None;
        }
        // `v_i + d` joins; `v_i` stays.
        let mut fall = self.apply(first.arc, true);
        let mut best: Option<(usize, f64)> = None;
        for j in i + 1..=last {
            // The moved `v_{j−1} + d` must link to `v_j + d` (which is `v_{j+1}` when the
            // step at `j` is `d`).
            if !self.moves[(j - 1) * nd + d as usize].linked {
                break;
            }
            if self.steps[j] == d && reach <= j {
                // `v_j` leaves (`v_{j+1} = v_j + d` stays): the traps at `v_j` only it meets.
                let gain = fall
                    + self
                        .table
                        .new
                        .row(self.back[j] as usize)
                        .iter()
                        .filter(|&&c| self.count[c as usize] == 1)
                        .map(|&c| self.base[c as usize])
                        .sum::<f64>();
                if gain > 1e-12 * (1.0 + gain.abs()) && best.is_none_or(|b| gain > b.1) {
                    best = Some((j, gain));
                }
            }
            if j == last {
                break;
            }
            // `v_j` moves to `v_j + d`.
            let m = self.moves[j * nd + d as usize];
            if m.arc == NONE || !lands(self.pos[m.to as usize], &mut reach) {
                break;
            }
            fall += self.apply(m.arc, true);
            fall += self.apply(m.back, false);
            if fall < -self.cut {
                break;
            }
        }
        best
    }

    /// Undoes the count changes of the log.
    fn undo(&mut self) {
        for &(c, add) in self.log.iter().rev() {
            if add {
                self.count[c as usize] -= 1;
            } else {
                self.count[c as usize] += 1;
            }
        }
        self.log.clear();
    }

    /// Positions, steps and moved vertices of `route`; `false` when it has more than
    /// [`MAX_DIRECTIONS`] distinct steps.
    fn index(&mut self, route: &[VertexId]) -> bool {
        let g = self.g;
        self.dirs.clear();
        for w in route.windows(2) {
            let d = offset(g, w[0], w[1]);
            if !self.dirs.iter().any(|&e| same_step(e, d)) {
                if self.dirs.len() == MAX_DIRECTIONS {
                    return false;
                }
                self.dirs.push(d);
            }
        }
        let (n, nd) = (route.len(), self.dirs.len());
        self.steps.resize(n - 1, 0);
        self.back.resize(n - 1, 0);
        let none = Move {
            to: 0,
            arc: NONE,
            back: NONE,
            linked: false,
        };
        self.moves.resize(n * nd, none);
        self.reindex(route, 0, n - 1);
        true
    }

    /// [`Slides::index`] of the vertices `route[from..=to]`, the only ones a slide changed
    /// (it keeps the route's length and its set of steps).
    fn reindex(&mut self, route: &[VertexId], from: usize, to: usize) {
        let g = self.g;
        let nd = self.dirs.len();
        for t in from..=to {
            let v = route[t];
            self.pos[v as usize] = t as u32;
            if let Some(&next) = route.get(t + 1) {
                // A slide keeps the route's set of steps (to 1e-9, as `arc_toward` finds
                // them): the nearest known step is this one.
                let d = offset(g, v, next);
                let far = |e: &[f64; 2]| (e[0] - d[0]).abs().max((e[1] - d[1]).abs());
                let at = (0..nd)
                    .min_by(|&a, &b| far(&self.dirs[a]).total_cmp(&far(&self.dirs[b])))
                    .unwrap_or(0);
                self.steps[t] = at as u8;
                self.back[t] = g.arc(next, v).expect("an arc back") as u32;
            }
            for di in 0..nd {
                self.moves[t * nd + di] = match arc_toward(g, v, self.dirs[di]) {
                    Some((arc, to)) => Move {
                        to,
                        arc: arc as u32,
                        back: g.arc(to, v).expect("an arc back") as u32,
                        linked: false,
                    },
                    None => Move {
                        to: v,
                        arc: NONE,
                        back: NONE,
                        linked: false,
                    },
                };
            }
        }
        // Links of the moved steps `t → t + 1`, which depend on both ends.
        for t in from.saturating_sub(1)..to.min(route.len() - 1) {
            for di in 0..nd {
                let (a, b) = (self.moves[t * nd + di], self.moves[(t + 1) * nd + di]);
                self.moves[t * nd + di].linked =
                    a.arc != NONE && b.arc != NONE && g.arc(a.to, b.to).is_some();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{slide_steps, Slides, MAX_SLIDE};
    use crate::graph::{Graph, VertexId};
    use crate::plan::paths::dijkstra;
    use crate::plan::safest::{shift_traps, ArcTraps};
    use crate::plan::test_grids::{self, union};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeSet;

    /// A random grid (4 or 8 neighbours, a tenth of its cells obstacles) with disc traps of
    /// random weights, and a winding route from its first free cell to its last (a shortest path
    /// under random arc lengths).
    fn instance(seed: u64) -> (Graph, ArcTraps, Vec<f64>, Vec<VertexId>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (g, table, base) = test_grids::grid(&mut rng, seed, 4..14, 3..12, 0.1, 0.5..2.5);
        let lengths: Vec<f64> = (0..g.num_arcs())
            .map(|_| rng.random_range(1.0..4.0))
            .collect();
        let t = g.num_vertices() as VertexId - 1;
        let route = dijkstra(&g, &lengths, 0, Some(t))
            .path_to(t)
            .unwrap_or_else(|| vec![0]);
        (g, table, base, route)
    }

    /// `route[i]`'s neighbour at offset `d`, by coordinates.
    fn shifted(g: &Graph, v: VertexId, d: [f64; 2]) -> Option<VertexId> {
        let a = g.coord(v);
        g.neighbors(v).iter().copied().find(|&u| {
            let b = g.coord(u);
            (b[0] - a[0] - d[0]).abs() < 1e-9 && (b[1] - a[1] - d[1]).abs() < 1e-9
        })
    }

    /// Every slide's route built out and summed afresh: for each start `i` and step `d`, the
    /// incremental search (without the cut) finds the largest fall of the union weight over all
    /// valid slides, and leaves the counts as they were.
    #[test]
    fn best_slides_match_slides_built_out() {
        let mut checked = 0;
        for seed in 0..400u64 {
            let (g, table, base, route) = instance(seed);
            if route.len() < 3 {
                continue;
            }
            let mut s = Slides::new(&g, &table, &base, f64::INFINITY);
            shift_traps(&table, &mut s.count, &route, true);
            assert!(s.index(&route));
            let before = s.count.clone();
            let whole = union(&table, &base, &route);
            for i in 0..route.len() - 2 {
                let last = (i + MAX_SLIDE).min(route.len() - 2);
                for (di, &d) in s.dirs.clone().iter().enumerate() {
                    if di as u8 == s.steps[i] {
                        continue;
                    }
                    let found = s.best_slide(i, last, di as u8);
                    s.undo();
                    assert_eq!(s.count, before, "seed {seed}: counts not restored");
                    // The reference: each j whose step is d, the slide built and checked.
                    let mut best: Option<(usize, f64)> = None;
                    for j in i + 1..=last {
                        if s.steps[j] != di as u8 {
                            continue;
                        }
                        let moved: Option<Vec<VertexId>> =
                            (i..j).map(|t| shifted(&g, route[t], d)).collect();
                        let Some(moved) = moved else { continue };
                        let mut cand = route[..=i].to_vec();
                        cand.extend_from_slice(&moved);
                        cand.extend_from_slice(&route[j + 1..]);
                        let distinct: BTreeSet<VertexId> = cand.iter().copied().collect();
                        let linked = cand.windows(2).all(|w| g.arc(w[0], w[1]).is_some());
                        if distinct.len() != cand.len() || !linked {
                            continue;
                        }
                        let gain = whole - union(&table, &base, &cand);
                        if gain > 1e-9 && best.is_none_or(|b| gain > b.1 + 1e-9) {
                            best = Some((j, gain));
                        }
                    }
                    match (found, best) {
                        (None, None) => {}
                        (Some((_, a)), Some((_, b))) => assert!(
                            (a - b).abs() < 1e-9,
                            "seed {seed}, i {i}, step {d:?}: fall {a} against {b} built out; route {route:?}"
                        ),
                        (a, b) => panic!(
                            "seed {seed}, i {i}, step {d:?}: {a:?} against {b:?} built out; route {route:?}"
                        ),
                    }
                    checked += usize::from(best.is_some());
                }
            }
        }
        assert!(checked > 50, "too few slides to check: {checked}");
    }

    /// The search returns a simple route with the same ends, linked by arcs, whose union weight
    /// is never higher.
    /// The same grid in a ROS map's world metres (resolution 0.05, origin −10, y up), where a
    /// step's offset differs in its last bits from cell to cell: the slides are the same as in
    /// cells (this once stopped on a step it took for new).
    #[test]
    fn world_metre_coordinates_slide_as_cells_do() {
        for seed in 0..200u64 {
            let (g, table, base, route) = instance(seed);
            let h = g.coords().iter().map(|c| c[1]).fold(0.0, f64::max) + 1.0;
            let world: Vec<[f64; 2]> = g
                .coords()
                .iter()
                .map(|c| [-10.0 + 0.05 * (c[0] + 0.5), -10.0 + 0.05 * (h - c[1] - 0.5)])
                .collect();
            let edges: Vec<(VertexId, VertexId, f64)> = g.edges().collect();
            let gw = Graph::from_edges(world, &edges);
            let cells = slide_steps(&g, &table, &base, route.clone(), None);
            let metres = slide_steps(&gw, &table, &base, route.clone(), None);
            assert_eq!(cells, metres, "seed {seed}: route {route:?}");
        }
    }

    #[test]
    fn slides_keep_a_simple_route_and_never_raise_the_union() {
        let mut lowered = 0;
        for seed in 0..400u64 {
            let (g, table, base, route) = instance(seed);
            let out = slide_steps(&g, &table, &base, route.clone(), None);
            let ctx = format!("seed {seed}: {route:?} -> {out:?}");
            assert_eq!(out.first(), route.first(), "{ctx}");
            assert_eq!(out.last(), route.last(), "{ctx}");
            assert!(out.windows(2).all(|w| g.arc(w[0], w[1]).is_some()), "{ctx}");
            let distinct: BTreeSet<VertexId> = out.iter().copied().collect();
            assert_eq!(distinct.len(), out.len(), "{ctx}");
            let (a, b) = (union(&table, &base, &route), union(&table, &base, &out));
            assert!(b <= a + 1e-9, "{ctx}: {a} -> {b}");
            lowered += usize::from(b < a - 1e-9);
        }
        assert!(
            lowered > 10,
            "slides lowered the union of only {lowered} routes"
        );
    }
}
