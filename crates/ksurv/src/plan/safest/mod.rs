//! Safest-route search: candidates that stay away from traps, not near the shortest
//! route.
//!
//! A route's survival is `∏_{c ∈ F(P)} (1 − p_c)`, so the safest route minimises the weighted
//! union `Σ_{c ∈ F(P)} w_c` with `w_c = −ln(1 − p_c)`: a minimum-union problem, NP-hard in
//! general. Walking from `u` to `v` adds at most the traps at `v` that are not at `u` (the arc's
//! *new traps*, [`ArcTraps`]), so their weight summed along a path bounds its union from above,
//! exactly when the path meets each trap in one stretch, as it does a disc it crosses. Shortest
//! paths under `length + λ · risk` (a Lagrangian mix) give the candidates of
//! [`safest_routes`]:
//!
//! * a range of trade-offs `λ`, from near-shortest to nearly the safest route;
//! * for diversity (the survivor of `k = 1` wants routes that share no traps), a penalty in trap
//!   space: after each route, the weights of the traps it meets are raised, and the next route
//!   avoids them where it can;
//! * then [`safen`], a local search on the exact union: each window of the route is replaced by
//!   the detour that meets the fewest traps the rest of the route does not meet already, when
//!   the route's exact survival rises. Detours may be longer (up to [`DETOUR`] times the
//!   window): this is the move that leaves or avoids a cluster of discs. It ends with
//!   [`flip_corners`], an exact search over the other sides of the route's corners, which the
//!   window search's bound can miss.
//!
//! The candidates are evaluated exactly by the local search that uses them, so the bound only
//! guides the search.

mod safen;
#[cfg(test)]
mod tests;

#[cfg(test)]
use safen::Outside;
pub(super) use safen::{arc_toward, offset, same_step, shift_traps};
pub use safen::{flip_corners, safen, DETOUR, SAFEN_LIGHT, SAFEN_PASSES, SAFEN_WINDOWS};

use super::paths::{dijkstra, Dijkstra};
use super::rings::TrapLists;
use super::slide::slide_steps;
use crate::graph::{Graph, VertexId};
use crate::traps::{Csr, TrapModel};
use std::time::Instant;

/// Largest `Σ_v deg(v) · |traps at v|` for which [`ArcTraps`] is built (the work of building
/// it; its size is far smaller, the traps an arc adds). Past it (maps of millions of cells with
/// large discs) the safest-route candidates are left out.
pub const MAX_RISK_WORK: f64 = 1.5e8;

/// The factor on the weights of traps that other routes of a plan meet, when a route is
/// safened away from them.
pub const APART: f64 = 3.0;

/// Each arc's new traps: for the arc `u → v`, the traps at `v` that are not at `u`
/// (indexed like [`Graph::arc_lengths`]), with each trap's weight `w_c = −ln(1 − p_c)` (`p`
/// capped just below 1). A variable trap's shapes count as traps of their own.
#[derive(Debug, Clone)]
pub struct ArcTraps {
    /// Row `a`: the new traps of arc `a`.
    pub new: Csr,
    /// Row `v`: the traps at vertex `v`.
    pub at: Csr,
    /// Row `c`: the arcs that have trap `c` among their new traps.
    pub arcs_of: Csr,
    /// `w_c` of each trap.
    pub weight: Vec<f64>,
}

impl ArcTraps {
    /// Builds the table; `None` for the implicit variable-disc model. Soft hazards are listed
    /// as nested rings ([`super::rings`]).
    ///
    /// Complexity: `O(Σ_v deg(v) · |traps at v|)`.
    ///
    /// ```
    /// use ksurv::traps::{FixedTraps, TrapModel};
    /// use ksurv::graph::Graph;
    /// use ksurv::plan::safest::ArcTraps;
    /// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0)]);
    /// // Trap 0 holds vertices 0 and 1, trap 1 holds vertex 2.
    /// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![0, 1], 0.5), (vec![2], 0.5)], 3).unwrap());
    /// let t = ArcTraps::new(&g, &model).unwrap();
    /// assert!(t.new.row(g.arc(0, 1).unwrap()).is_empty()); // trap 0 is met already
    /// assert_eq!(t.new.row(g.arc(1, 2).unwrap()), &[1]);
    /// assert_eq!(t.new.row(g.arc(2, 1).unwrap()), &[0]);
    /// ```
    pub fn new(g: &Graph, model: &TrapModel) -> Option<ArcTraps> {
        let lists = TrapLists::new(model)?;
        let (mut buf, mut row) = (Vec::new(), Vec::new());
        let mut at = Csr::default();
        for v in 0..g.num_vertices() as VertexId {
            lists.row(g, v, &mut buf, &mut row);
            at.push_row(&row);
        }
        let weight = lists.weight;
        let mut new = Csr::default();
        // Traps at `u` are stamped `u + 1`.
        let mut stamp = vec![0u32; weight.len()];
        let mut row = Vec::new();
        for u in 0..g.num_vertices() as VertexId {
            for &c in at.row(u as usize) {
                stamp[c as usize] = u + 1;
            }
            for a in g.arc_range(u) {
                row.clear();
                let v = g.arc_target(a);
                row.extend(
                    at.row(v as usize)
                        .iter()
                        .filter(|&&c| stamp[c as usize] != u + 1),
                );
                new.push_row(&row);
            }
        }
        let arcs_of = new.transpose(weight.len());
        Some(ArcTraps {
            new,
            at,
            arcs_of,
            weight,
        })
    }

    /// The exact union weight `Σ_{c ∈ F(P)} base_c` of the walk `path`.
    ///
    /// ```
    /// use ksurv::traps::{FixedTraps, TrapModel};
    /// use ksurv::graph::Graph;
    /// use ksurv::plan::safest::ArcTraps;
    /// let g = Graph::from_edges(vec![[0.0, 0.0]; 3], &[(0, 1, 1.0), (1, 2, 1.0)]);
    /// let model = TrapModel::Fixed(FixedTraps::new(vec![(vec![0, 1], 0.5), (vec![2], 0.5)], 3).unwrap());
    /// let t = ArcTraps::new(&g, &model).unwrap();
    /// assert_eq!(t.union(&[1.0, 2.0], &[0, 1]), 1.0);
    /// assert_eq!(t.union(&[1.0, 2.0], &[0, 1, 2]), 3.0);
    /// ```
    pub fn union(&self, base: &[f64], path: &[VertexId]) -> f64 {
        union_weight(self, base, path, &mut vec![false; self.weight.len()])
    }

    /// Each arc's risk under trap weights `weight`: the summed weight of its new traps.
    pub fn risk(&self, g: &Graph, weight: &[f64]) -> Vec<f64> {
        (0..g.num_arcs())
            .map(|a| self.new.row(a).iter().map(|&c| weight[c as usize]).sum())
            .collect()
    }
}

/// The table for the planner: built on maps of at most
/// [`ASTAR_MIN_VERTICES`](super::paths::ASTAR_MIN_VERTICES) vertices whose trap lists are cheap
/// enough to sweep ([`MAX_RISK_WORK`]); `None` elsewhere (the safest-route search runs plain
/// Dijkstras, many per route, which would cost seconds on big maps) and for the variable-disc
/// model.
pub fn planner_table(g: &Graph, model: &TrapModel) -> Option<ArcTraps> {
    if g.num_vertices() > super::paths::ASTAR_MIN_VERTICES
        || risk_work(g, model).is_none_or(|w| w > MAX_RISK_WORK)
    {
        return None;
    }
    ArcTraps::new(g, model)
}

/// The estimated work of [`ArcTraps::new`]: `Σ_v deg(v) · |traps at v|`, from a sample of
/// vertices; `None` when the model has no trap lists.
pub fn risk_work(g: &Graph, model: &TrapModel) -> Option<f64> {
    let nv = g.num_vertices();
    if nv == 0 {
        return Some(0.0);
    }
    let sample = nv.min(256);
    let step = nv / sample;
    let lists = TrapLists::new(model)?;
    let (mut buf, mut row) = (Vec::new(), Vec::new());
    let mut total = 0.0;
    for i in 0..sample {
        let v = (i * step) as VertexId;
        lists.row(g, v, &mut buf, &mut row);
        total += (row.len() * g.neighbors(v).len()) as f64;
    }
    Some(total / sample as f64 * nv as f64)
}

/// Calls `f` once for each distinct trap that the vertices `vs` meet, with `mark` as scratch
/// (all `false` on entry and exit).
fn each_trap(t: &ArcTraps, vs: &[VertexId], mark: &mut [bool], mut f: impl FnMut(u32)) {
    for &v in vs {
        for &c in t.at.row(v as usize) {
            if !std::mem::replace(&mut mark[c as usize], true) {
                f(c);
            }
        }
    }
    for &v in vs {
        for &c in t.at.row(v as usize) {
            mark[c as usize] = false;
        }
    }
}

/// The exact union weight `Σ_{c ∈ F(P)} w_c` of a walk (`mark` as in [`each_trap`]).
fn union_weight(t: &ArcTraps, weight: &[f64], path: &[VertexId], mark: &mut [bool]) -> f64 {
    let mut total = 0.0;
    each_trap(t, path, mark, |c| total += weight[c as usize]);
    total
}

/// Removes the loops of a walk (a later visit to a vertex cuts out what lay between), which
/// never meets more traps.
fn loop_free(walk: Vec<VertexId>) -> Vec<VertexId> {
    let mut out: Vec<VertexId> = Vec::with_capacity(walk.len());
    let mut pos = std::collections::HashMap::new();
    for v in walk {
        if let Some(&i) = pos.get(&v) {
            for u in out.drain(i + 1..) {
                pos.remove(&u);
            }
        } else {
            pos.insert(v, out.len());
            out.push(v);
        }
    }
    out
}

fn path_sum(g: &Graph, p: &[VertexId], w: &[f64]) -> f64 {
    p.windows(2)
        .filter_map(|e| g.arc(e[0], e[1]))
        .map(|a| w[a])
        .sum()
}

/// Safest-route candidates from `s` to `t` (see the module doc): shortest paths under
/// `length + λ · scale · risk` for each `λ` of `lambdas` (`scale` turns risk into length: the
/// shortest route's length over its risk), then `diverse` routes of the trap-space penalty at
/// the largest `λ` (after each route, the weights of the traps on it are multiplied by
/// `factor`), each also safened under the raised weights, then [`safen`] on the safest of the
/// `λ` routes. Duplicates and the shortest route are left out; the result is in the order
/// found. Stops at `deadline` with the routes found so far.
///
/// Complexity: `|lambdas| + diverse` Dijkstras and arc-risk sums (`O(Σ_a |new(a)|)` each), plus
/// `diverse + 1` runs of [`safen`].
#[allow(clippy::too_many_arguments)]
pub fn safest_routes(
    g: &Graph,
    table: &ArcTraps,
    s: VertexId,
    t: VertexId,
    lambdas: &[f64],
    diverse: usize,
    factor: f64,
    deadline: Option<Instant>,
) -> Vec<Vec<VertexId>> {
    let expired = || deadline.is_some_and(|d| Instant::now() >= d);
    let mut weight = table.weight.clone();
    let mut risk = table.risk(g, &weight);
    let len = g.arc_lengths();
    let Some(shortest) = dijkstra(g, len, s, Some(t)).path_to(t) else {
        return Vec::new();
    };
    let (r0, l0) = (path_sum(g, &shortest, &risk), path_sum(g, &shortest, len));
    if r0 <= 0.0 || l0 <= 0.0 {
        // The shortest route meets no trap beyond the start's: nothing is safer.
        return Vec::new();
    }
    let scale = l0 / r0;
    let mixed = |risk: &[f64], lambda: f64| -> Vec<f64> {
        len.iter()
            .zip(risk)
            .map(|(&l, &r)| l + lambda * scale * r)
            .collect()
    };
    let mut out: Vec<Vec<VertexId>> = Vec::new();
    let offer = |p: Vec<VertexId>, out: &mut Vec<Vec<VertexId>>| {
        if p != shortest && !out.contains(&p) {
            out.push(p);
        }
    };
    for &lambda in lambdas {
        if expired() {
            return out;
        }
        if let Some(p) = dijkstra(g, &mixed(&risk, lambda), s, Some(t)).path_to(t) {
            offer(p, &mut out);
        }
    }
    let mut mark = vec![false; table.weight.len()];
    // The safest so far, to be safened below.
    let safest = out
        .iter()
        .map(|p| (union_weight(table, &table.weight, p, &mut mark), p))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| p.clone());
    let top = lambdas.last().copied().unwrap_or(1.0);
    let mut last = out.last().cloned();
    for _ in 0..diverse {
        let Some(p) = last.take() else { break };
        if expired() {
            break;
        }
        each_trap(table, &p, &mut mark, |c| weight[c as usize] *= factor);
        risk = table.risk(g, &weight);
        if let Some(q) = dijkstra(g, &mixed(&risk, top), s, Some(t)).path_to(t) {
            offer(q.clone(), &mut out);
            if !expired() {
                offer(
                    safen(g, table, &weight, q.clone(), &SAFEN_LIGHT, deadline),
                    &mut out,
                );
            }
            last = Some(q);
        }
    }
    if let Some(p) = safest {
        if !expired() {
            offer(
                slide_steps(
                    g,
                    table,
                    &table.weight,
                    safen(g, table, &table.weight, p, &SAFEN_WINDOWS, deadline),
                    deadline,
                ),
                &mut out,
            );
        }
    }
    out
}
