//! ksurv's additions to the heuristic's candidate pool, and the pool's forbidden sets for
//! survivability selection: risk-aware shortest paths (length plus a trap charge) and the
//! safest-route candidates of [`super::safest`].

use super::improve::Candidate;
use super::paths::PathFinder;
use crate::graph::VertexId;
use crate::problem::{Problem, Robot};
use crate::traps::{disc::build_disc, Forbid, ForbidScratch, TrapModel};
use std::sync::Arc;
use std::time::Instant;

/// Forbidden sets as trap-id lists for survivability selection (variable-disc uses a fixed disc
/// of its mean radius).
pub(super) fn selection_forbids(
    problem: &Problem,
    paths: &[Vec<VertexId>],
    forbids: &[Arc<Forbid>],
) -> (Vec<Vec<u32>>, usize) {
    match &problem.traps {
        TrapModel::Fixed(f) => (forbids.iter().map(|f| ids(f).to_vec()).collect(), f.p.len()),
        TrapModel::Variable(v) => (
            forbids.iter().map(|f| ids(f).to_vec()).collect(),
            v.shape_p.len(),
        ),
        TrapModel::VariableDisc(vd) => {
            let model = TrapModel::Fixed(build_disc(&problem.map, vd.mean_radius, vd.p));
            let mut scratch = ForbidScratch::default();
            let fs = paths
                .iter()
                .map(|p| ids(&model.forbid(&problem.map.graph, p, &mut scratch)).to_vec())
                .collect();
            (fs, problem.map.graph.num_vertices())
        }
        // Hazard ids within reach, after the ids of each fixed or variable part.
        TrapModel::Composite(c) => {
            let sizes: Vec<usize> = c
                .parts
                .iter()
                .map(|m| match m {
                    TrapModel::Fixed(f) => f.p.len(),
                    TrapModel::Variable(v) => v.shape_p.len(),
                    _ => 0,
                })
                .collect();
            let total = sizes.iter().sum::<usize>() + c.field.len();
            let fs = forbids
                .iter()
                .map(|f| {
                    let Forbid::Composite(f) = &**f else {
                        return Vec::new();
                    };
                    let mut out = Vec::new();
                    let mut offset = 0u32;
                    for (part, &size) in f.parts.iter().zip(&sizes) {
                        out.extend(ids(part).iter().map(|&t| t + offset));
                        offset += size as u32;
                    }
                    out.extend(f.exposure.iter().map(|&(h, _)| h + offset));
                    out
                })
                .collect();
            (fs, total)
        }
    }
}

fn ids(f: &Forbid) -> &[u32] {
    match f {
        Forbid::Fixed(v) | Forbid::Variable(v) => v,
        Forbid::VariableDisc(_) | Forbid::Composite(_) => &[],
    }
}

/// ksurv's addition to the candidates (joint mode): shortest paths under `length + λ·charge`
/// for a few trade-offs λ, so that safe routes of equal length are available to replacement.
pub(super) fn add_risk_aware(
    problem: &Problem,
    pairs: &[Robot],
    finders: &[PathFinder<'_>],
    deadline: Option<Instant>,
    candidates: &mut [Vec<Candidate>],
    scratch: &mut ForbidScratch,
) {
    // Each trap's `−ln(1 − p)` spread evenly over its vertices (the complete algorithm's
    // lower-bound charge, paper V.A); none for the implicit variable-disc model.
    let Some(charge) = problem.traps.risk_charge(&problem.map.graph) else {
        return;
    };
    let g = &problem.map.graph;
    let mean_len = if g.num_arcs() == 0 {
        1.0
    } else {
        g.arc_lengths().iter().sum::<f64>() / g.num_arcs() as f64
    };
    for (pi, r) in pairs.iter().enumerate() {
        // The generation's finder knows the goal's distances already.
        let mut finder = finders[pi].sibling();
        for lambda in [0.5, 2.0, 8.0, 32.0] {
            let w: Vec<f64> = (0..g.num_arcs())
                .map(|a| {
                    g.arc_lengths()[a]
                        + lambda * mean_len * charge[g.arc_target(a) as usize]
                            / (1.0 + charge[g.arc_target(a) as usize])
                })
                .collect();
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return;
            }
            if let Ok(Some(p)) = finder.find(&w, r.start, r.goal, deadline) {
                // A forbidden set can take a while on a big map: none past the deadline.
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    return;
                }
                if !candidates[pi].iter().any(|c| c.path == p) {
                    let forbid = Arc::new(problem.traps.forbid(g, &p, scratch));
                    candidates[pi].push(Candidate { path: p, forbid });
                }
            }
        }
    }
}

/// Trade-offs `λ` of the safest-route candidates ([`super::safest::safest_routes`]).
const SAFEST_LAMBDAS: [f64; 8] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 32.0, 1000.0];
/// Diverse routes of the trap-space penalty, and its factor. Eight (safened with the lighter
/// windows) instead of four (with every window) raised the default plans' mean `Survive_1` on
/// the paper's environments (seeds 1–10) from 0.3448 to 0.3479, and moved k = 2..4 by 0.1 % or
/// less.
const SAFEST_DIVERSE: usize = 8;
const SAFEST_FACTOR: f64 = 3.0;

/// ksurv's safest-route candidates (joint mode, [`super::safest`]) from the planner's table
/// ([`super::safest::planner_table`]).
pub(super) fn add_safest(
    problem: &Problem,
    table: &super::safest::ArcTraps,
    pairs: &[Robot],
    deadline: Option<Instant>,
    candidates: &mut [Vec<Candidate>],
    scratch: &mut ForbidScratch,
) {
    let g = &problem.map.graph;
    for (pi, r) in pairs.iter().enumerate() {
        let routes = super::safest::safest_routes(
            g,
            table,
            r.start,
            r.goal,
            &SAFEST_LAMBDAS,
            SAFEST_DIVERSE,
            SAFEST_FACTOR,
            deadline,
        );
        for p in routes {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                return;
            }
            if !candidates[pi].iter().any(|c| c.path == p) {
                let forbid = Arc::new(problem.traps.forbid(g, &p, scratch));
                candidates[pi].push(Candidate { path: p, forbid });
            }
        }
    }
}
