//! The local search on a route's exact trap union: [`safen`] replaces windows of the route by
//! detours that meet fewer new traps, and [`flip_corners`] tries the other side of each corner;
//! plus the step geometry the slides share (`offset`, `same_step`, `arc_toward`).

use super::*;

/// Most passes of [`safen`] over the route's windows. On the paper's environments (seeds 1–10,
/// k = 1–4, with the corner flips) a second pass raised the default plans' mean `Survive_k` by
/// 0.1 % at k = 1 and 4 and less at k = 2 and 3, for about 18 % more instructions; a second pass
/// brings about 2 % of the union weight that safening removes, the first the rest.
pub const SAFEN_PASSES: usize = 1;

/// The longest detour [`safen`] looks for, as a multiple of the window's length: its search
/// stays inside the ellipse of the vertices whose straight-line distances to the window's ends
/// sum to at most that, so that on a big map it costs what the window's surroundings cost, not
/// the whole map. (On maps whose arc lengths are at least the straight-line distances, as on
/// grids and road maps, every such detour lies in the ellipse.)
pub const DETOUR: f64 = 1.5;

/// The windows of [`safen`], as fractions of the route (`d` for `1/d`): a half, a quarter and an
/// eighth.
pub const SAFEN_WINDOWS: [usize; 3] = [2, 4, 8];

/// Lighter windows (a half and a quarter) for the default plan's polish of routes of one robot,
/// which it safens twice (alone and away from the others) in each round.
pub const SAFEN_LIGHT: [usize; 2] = [2, 4];

/// Local search on a route's exact union (see the module doc): for windows of a half, a quarter
/// and an eighth of the route (at least 4 arcs), stepping by half a window, the window is
/// replaced by the shortest detour under `length + 1000 · scale · risk` (`scale`: the route's
/// length over its union weight, so that risk dominates and length breaks ties), where risk counts the
/// trap weights `base` (the table's own weights, or raised ones) of only the traps that the rest
/// of the route does not meet; the detour is kept (loops removed) when the route's exact union
/// weight under `base` falls. Repeats while a pass improves, at most [`SAFEN_PASSES`] passes.
///
/// The window's arc weights are summed lazily and kept as it slides (`Outside`): only the arcs
/// its search reaches are summed, and a step invalidates only the arcs that enter the traps
/// whose count of outside vertices falls to or rises from zero.
///
/// Complexity: per window, one Dijkstra inside the detour ellipse (each arc it reaches summed
/// over its new traps at most once until invalidated), plus `O(Σ_c |arcs_of(c)|)` over the
/// traps that the window's step uncovers or covers (over all traps met outside the window at the
/// first window of each size, and after each improvement that cuts a loop).
pub fn safen(
    g: &Graph,
    table: &ArcTraps,
    base: &[f64],
    mut route: Vec<VertexId>,
    windows: &[usize],
    deadline: Option<Instant>,
) -> Vec<VertexId> {
    let len = g.arc_lengths();
    let mut mark = vec![false; table.weight.len()];
    let mut best = union_weight(table, base, &route, &mut mark);
    let length = path_sum(g, &route, len);
    if best <= 0.0 || length <= 0.0 {
        return route;
    }
    let factor = 1000.0 * length / best;
    // The window's arc weights: the traps met outside it cost nothing more.
    let mut out = Outside::new(table, len, base.iter().map(|&b| factor * b).collect());
    let mut search = Dijkstra::default();
    for _pass in 0..SAFEN_PASSES {
        let mut improved = false;
        for &div in windows {
            let span = (route.len() / div).max(5);
            let mut a = 0;
            // The window `out` describes: `None` after a change of route.
            let mut at: Option<(usize, usize)> = None;
            while a + span < route.len() + span / 2 {
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    return route;
                }
                let b = (a + span).min(route.len() - 1);
                if b <= a + 1 {
                    break;
                }
                match at {
                    Some((a0, b0)) if a0 <= a && a < b0 && b0 <= b => {
                        // Outside was `..=a0` and `b0..`; now `..=a` and `b..`.
                        route[a0 + 1..=a].iter().for_each(|&v| out.moved(v, true));
                        route[b0..b].iter().for_each(|&v| out.moved(v, false));
                    }
                    _ => {
                        out.reset();
                        route[..=a].iter().for_each(|&v| out.moved(v, true));
                        route[b..].iter().for_each(|&v| out.moved(v, true));
                    }
                }
                at = Some((a, b));
                // Detours of at most DETOUR times the window's length: the vertices whose
                // distances to the window's ends sum to no more (as the crow flies).
                let (ea, eb) = (g.coord(route[a]), g.coord(route[b]));
                let reach = DETOUR * path_sum(g, &route[a..=b], len);
                let within = |v: VertexId| {
                    let c = g.coord(v);
                    let (xa, ya, xb, yb) = (c[0] - ea[0], c[1] - ea[1], c[0] - eb[0], c[1] - eb[1]);
                    (xa * xa + ya * ya).sqrt() + (xb * xb + yb * yb).sqrt() <= reach
                };
                if let Some(detour) =
                    search.path_within_by(g, |arc| out.weight(arc), route[a], route[b], within)
                {
                    if detour[..] != route[a..=b] {
                        let mut cand = route[..a].to_vec();
                        cand.extend_from_slice(&detour);
                        cand.extend_from_slice(&route[b + 1..]);
                        let whole = cand.len();
                        let cand = loop_free(cand);
                        // Without a loop cut, only the window's own traps change.
                        let u = if cand.len() == whole {
                            let inside = |vs: &[VertexId], mark: &mut [bool]| {
                                let mut x = 0.0;
                                each_trap(table, vs, mark, |c| {
                                    if out.count[c as usize] == 0 {
                                        x += base[c as usize];
                                    }
                                });
                                x
                            };
                            let fresh = inside(&detour[1..detour.len() - 1], &mut mark);
                            best + (fresh - inside(&route[a + 1..b], &mut mark))
                        } else {
                            union_weight(table, base, &cand, &mut mark)
                        };
                        // The union of a kept route is summed afresh.
                        let kept = (u < best * (1.0 - 1e-12))
                            .then(|| union_weight(table, base, &cand, &mut mark))
                            .filter(|&u| u < best * (1.0 - 1e-12));
                        if let Some(u) = kept {
                            // Without a loop cut, the outside is the same vertices.
                            at = (cand.len() == whole).then_some((a, a + detour.len() - 1));
                            (best, route, improved) = (u, cand, true);
                        }
                    }
                }
                a += span.div_ceil(2);
            }
        }
        if !improved {
            break;
        }
    }
    flip_corners(g, table, base, route)
}

/// Exact local search on a route's corners (the end of [`safen`]): wherever the route runs
/// `p` steps one way and then `q` steps another (`p`, `q` up to the straight runs around a
/// turn), the other two sides of that parallelogram are tried, the same number of steps, and
/// the one that lowers the route's exact union weight under `base` most is taken, until no
/// corner improves. The window search of [`safen`] misses these: its bound counts a trap twice
/// where a path leaves it and comes back, so between two routes of equal bound it may keep the
/// one whose exact union is larger. The moves need the sides' vertices at the same coordinate
/// offsets, as on grid maps; elsewhere there are none.
///
/// Complexity: per sweep, `O(Σ_corners p·q·(p+q)·t)` with `t` the traps at a vertex.
pub fn flip_corners(
    g: &Graph,
    table: &ArcTraps,
    base: &[f64],
    mut route: Vec<VertexId>,
) -> Vec<VertexId> {
    const SWEEPS: usize = 8;
    let step = |u: VertexId, v: VertexId| offset(g, u, v);
    let toward = |u: VertexId, d: [f64; 2]| arc_toward(g, u, d).map(|(_, v)| v);
    let mut count = vec![0u32; table.weight.len()];
    let mut on = vec![0u32; g.num_vertices()];
    route.iter().for_each(|&v| on[v as usize] += 1);
    shift_traps(table, &mut count, &route, true);
    let mut alt: Vec<VertexId> = Vec::new();
    for _ in 0..SWEEPS {
        let mut improved = false;
        let mut t = 1;
        while t + 1 < route.len() {
            let (a, b) = (step(route[t - 1], route[t]), step(route[t], route[t + 1]));
            if a == b {
                t += 1;
                continue;
            }
            let run_in = (1..=t)
                .take_while(|&i| step(route[t - i], route[t - i + 1]) == a)
                .count();
            let run_out = (t + 1..route.len())
                .take_while(|&i| step(route[i - 1], route[i]) == b)
                .count();
            // The best flip at this corner: (gain, start, end, interior).
            let mut best: Option<(f64, usize, usize, Vec<VertexId>)> = None;
            for p in 1..=run_in {
                // The fall of the union from taking out the sides `route[s + 1..e]`, kept as
                // `q` grows (each `q` takes out one more vertex, in the route's order, so the
                // sum is term for term that of taking the side out at once).
                let mut fall = 0.0;
                take_out(table, base, &mut count, &route[t - p + 1..=t], &mut fall);
                for q in 1..=run_out {
                    let (s, e) = (t - p, t + q);
                    if q > 1 {
                        take_out(table, base, &mut count, &route[e - 1..e], &mut fall);
                    }
                    // The new sides only add traps, so the fall bounds the gain: below the
                    // best so far (or the threshold), the flip cannot be taken.
                    if fall <= best.as_ref().map_or(1e-12, |x| x.0) {
                        continue;
                    }
                    alt.clear();
                    let mut u = route[s];
                    let ok =
                        (0..q)
                            .map(|_| b)
                            .chain((0..p).map(|_| a))
                            .all(|d| match toward(u, d) {
                                Some(v) => {
                                    alt.push(v);
                                    u = v;
                                    true
                                }
                                None => false,
                            });
                    // The far corner ends at `route[e]`; the new vertices must be off the route.
                    if !ok || alt.pop() != Some(route[e]) || alt.iter().any(|&v| on[v as usize] > 0)
                    {
                        continue;
                    }
                    let gain = flip_gain(table, base, &mut count, fall, &alt);
                    if gain > 1e-12 * (1.0 + gain.abs()) && best.as_ref().is_none_or(|x| gain > x.0)
                    {
                        best = Some((gain, s, e, alt.clone()));
                    }
                }
                shift_traps(table, &mut count, &route[t - p + 1..t + run_out], true);
            }
            if let Some((_, s, e, interior)) = best {
                route[s + 1..e].iter().for_each(|&v| on[v as usize] -= 1);
                interior.iter().for_each(|&v| on[v as usize] += 1);
                shift_traps(table, &mut count, &route[s + 1..e], false);
                shift_traps(table, &mut count, &interior, true);
                route.splice(s + 1..e, interior);
                improved = true;
            }
            t += 1;
        }
        if !improved {
            break;
        }
    }
    route
}

/// Takes the route vertices `old` out of `count` (traps met per trap), adding to `fall` the
/// weight under `base` of each trap no vertex meets any more.
fn take_out(table: &ArcTraps, base: &[f64], count: &mut [u32], old: &[VertexId], fall: &mut f64) {
    for &v in old {
        for &c in table.at.row(v as usize) {
            count[c as usize] -= 1;
            if count[c as usize] == 0 {
                *fall += base[c as usize];
            }
        }
    }
}

/// The fall of the union weight under `base` when the vertices `new` join a route whose
/// `count` already lacks the vertices they replace (whose removal made the union fall by
/// `fall`); `count` is as before on return.
fn flip_gain(
    table: &ArcTraps,
    base: &[f64],
    count: &mut [u32],
    fall: f64,
    new: &[VertexId],
) -> f64 {
    let mut gain = fall;
    for &v in new {
        for &c in table.at.row(v as usize) {
            if count[c as usize] == 0 {
                gain -= base[c as usize];
            }
            count[c as usize] += 1;
        }
    }
    shift_traps(table, count, new, false);
    gain
}

/// The coordinate offset of the step `u → v`.
pub(in crate::plan) fn offset(g: &Graph, u: VertexId, v: VertexId) -> [f64; 2] {
    let (a, b) = (g.coord(u), g.coord(v));
    [b[0] - a[0], b[1] - a[1]]
}

/// Are two steps the same offset, to 1e-9 in each coordinate? Offsets of world-metre maps
/// (ROS) differ in their last bits from cell to cell.
pub(in crate::plan) fn same_step(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
}

/// The arc from `u` to its neighbour at coordinate offset `d` (to 1e-9, [`same_step`]), and that
/// neighbour: the first in `u`'s (sorted) neighbour list.
pub(in crate::plan) fn arc_toward(
    g: &Graph,
    u: VertexId,
    d: [f64; 2],
) -> Option<(usize, VertexId)> {
    g.arc_range(u).find_map(|arc| {
        let v = g.arc_target(arc);
        same_step(offset(g, u, v), d).then_some((arc, v))
    })
}

/// Adds the vertices `vs` to `count` (traps met per trap), or takes them out.
pub(in crate::plan) fn shift_traps(
    table: &ArcTraps,
    count: &mut [u32],
    vs: &[VertexId],
    add: bool,
) {
    for &v in vs {
        for &c in table.at.row(v as usize) {
            if add {
                count[c as usize] += 1;
            } else {
                count[c as usize] -= 1;
            }
        }
    }
}

/// The arc weights of a [`safen`] window: `len + Σ charge_c` over each arc's new traps `c` that
/// no vertex outside the window meets, kept as vertices join and leave the outside. Weights are
/// summed only when the window's search asks for them: an arc none of whose traps changed
/// since the last [`Outside::reset`] has its full weight (summed once), the others are summed
/// from their rows and kept until a trap of theirs changes again. So the weights are those of a
/// fresh sum, bit for bit, whatever the order of the moves (exact ties stay ties), and arcs the
/// search never reaches are never summed.
pub(super) struct Outside<'t> {
    table: &'t ArcTraps,
    len: &'t [f64],
    /// `factor · base_c` of each trap.
    charge: Vec<f64>,
    /// Outside vertices at each trap.
    count: Vec<u32>,
    /// Each arc's weights, in one place for the search's scattered reads.
    arcs: Vec<ArcWeight>,
    /// Never 0 (the mark of nothing).
    epoch: u32,
}

/// One arc's entry in [`Outside`].
#[derive(Clone, Copy)]
struct ArcWeight {
    /// The weight with no vertex outside (NaN until summed).
    full: f64,
    /// The weight for the current outside, where `kept` is the epoch.
    w: f64,
    /// The epoch in which a trap of the arc last changed.
    changed: u32,
    kept: u32,
}

impl<'t> Outside<'t> {
    pub(super) fn new(table: &'t ArcTraps, len: &'t [f64], charge: Vec<f64>) -> Outside<'t> {
        let unknown = ArcWeight {
            full: f64::NAN,
            w: 0.0,
            changed: 0,
            kept: 0,
        };
        Outside {
            table,
            len,
            charge,
            count: vec![0; table.weight.len()],
            arcs: vec![unknown; len.len()],
            epoch: 1,
        }
    }

    /// `len + Σ charge_c` over the arc's new traps that no outside vertex meets.
    fn sum(&self, arc: usize) -> f64 {
        let mut x = self.len[arc];
        for &c in self.table.new.row(arc) {
            if self.count[c as usize] == 0 {
                x += self.charge[c as usize];
            }
        }
        x
    }

    /// The weight of `arc` for the current outside.
    pub(super) fn weight(&mut self, arc: usize) -> f64 {
        let e = self.arcs[arc];
        if e.changed != self.epoch {
            // No trap of the arc met outside (all were 0 at the reset, none changed since).
            if e.full.is_nan() {
                let full = self.sum(arc);
                self.arcs[arc].full = full;
                return full;
            }
            e.full
        } else if e.kept != self.epoch {
            let w = self.sum(arc);
            let slot = &mut self.arcs[arc];
            (slot.w, slot.kept) = (w, self.epoch);
            w
        } else {
            e.w
        }
    }

    /// No vertex outside: every trap counted.
    pub(super) fn reset(&mut self) {
        self.count.iter_mut().for_each(|c| *c = 0);
        if self.epoch == u32::MAX {
            self.arcs
                .iter_mut()
                .for_each(|a| (a.changed, a.kept) = (0, 0));
            self.epoch = 1;
        } else {
            self.epoch += 1;
        }
    }

    /// `v` joins (`add`) or leaves the outside.
    pub(super) fn moved(&mut self, v: VertexId, add: bool) {
        for &c in self.table.at.row(v as usize) {
            let n = &mut self.count[c as usize];
            let flips = if add {
                *n += 1;
                *n == 1
            } else {
                *n -= 1;
                *n == 0
            };
            if flips {
                for &arc in self.table.arcs_of.row(c as usize) {
                    let slot = &mut self.arcs[arc as usize];
                    (slot.changed, slot.kept) = (self.epoch, 0);
                }
            }
        }
    }
}
