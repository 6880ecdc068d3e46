//! The baseline placements a defence is compared with, each judged by the same attacker:
//! random sites (seeded), sites spread along the undefended shortest route, and the sites the
//! undefended plan's robots use most.

use crate::graph::VertexId;
use crate::plan::paths::shortest_path;
use crate::problem::Problem;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// The baselines' placements, as indices into the candidate sites.
#[derive(Debug, Clone)]
pub(super) struct Placements {
    /// Random placements, one per draw.
    pub random: Vec<Vec<usize>>,
    /// Spread along robot 0's shortest route.
    pub shortest: Vec<usize>,
    /// On the undefended plan's most used vertices.
    pub routes: Vec<usize>,
}

/// The baselines of `budget` sites among `sites` (`budget ≤ |sites|`), against the undefended
/// plan `plan`. `seed` seeds the random draws.
///
/// Complexity: `O(B · |sites| + V + E)`.
pub(super) fn placements(
    problem: &Problem,
    sites: &[VertexId],
    budget: usize,
    plan: &[Vec<VertexId>],
    seed: u64,
    draws: usize,
) -> Placements {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6465_6665_6e63_6521);
    let random = (0..draws)
        .map(|_| {
            let mut p = rand::seq::index::sample(&mut rng, sites.len(), budget).into_vec();
            p.sort_unstable();
            p
        })
        .collect();
    Placements {
        random,
        shortest: along_shortest(problem, sites, budget),
        routes: most_used(problem, sites, budget, plan),
    }
}

/// `budget` sites spread along robot 0's shortest route: for `j = 0..B`, the unused site
/// nearest (Euclidean) to the route's vertex at arc length `(j + ½)/B` of the whole.
fn along_shortest(problem: &Problem, sites: &[VertexId], budget: usize) -> Vec<usize> {
    let g = &problem.map.graph;
    let r = problem.robots[0];
    let route = shortest_path(g, g.arc_lengths(), r.start, r.goal).unwrap_or_else(|| vec![r.start]);
    let mut at = vec![0.0];
    for w in route.windows(2) {
        let l = g.edge_length(w[0], w[1]).unwrap_or(0.0);
        at.push(at.last().copied().unwrap_or(0.0) + l);
    }
    let total = at.last().copied().unwrap_or(0.0);
    let mut used = vec![false; sites.len()];
    let mut out = Vec::with_capacity(budget);
    for j in 0..budget {
        let target = total * (j as f64 + 0.5) / budget as f64;
        let i = at.partition_point(|&a| a < target).min(route.len() - 1);
        let xy = g.coord(route[i]);
        let best = (0..sites.len())
            .filter(|&s| !used[s])
            .min_by(|&a, &b| dist2(g.coord(sites[a]), xy).total_cmp(&dist2(g.coord(sites[b]), xy)));
        if let Some(s) = best {
            used[s] = true;
            out.push(s);
        }
    }
    out.sort_unstable();
    out
}

/// `budget` sites on the vertices the plan's robots use most: greedily the site of the most
/// robots, ties to the one nearest (in hops) to the plan, then farthest from the sites chosen.
fn most_used(
    problem: &Problem,
    sites: &[VertexId],
    budget: usize,
    plan: &[Vec<VertexId>],
) -> Vec<usize> {
    let g = &problem.map.graph;
    let nv = g.num_vertices();
    let mut count = vec![0usize; nv];
    let mut mark = vec![usize::MAX; nv];
    for (i, p) in plan.iter().enumerate() {
        for &v in p {
            if mark[v as usize] != i {
                mark[v as usize] = i;
                count[v as usize] += 1;
            }
        }
    }
    // Hops to the plan (multi-source breadth-first search).
    let mut hops = vec![usize::MAX; nv];
    let mut queue: VecDeque<VertexId> = VecDeque::new();
    for p in plan {
        for &v in p {
            if hops[v as usize] == usize::MAX {
                hops[v as usize] = 0;
                queue.push_back(v);
            }
        }
    }
    while let Some(v) = queue.pop_front() {
        for &w in g.neighbors(v) {
            if hops[w as usize] == usize::MAX {
                hops[w as usize] = hops[v as usize] + 1;
                queue.push_back(w);
            }
        }
    }
    let mut near = vec![f64::INFINITY; sites.len()];
    let mut used = vec![false; sites.len()];
    let mut out = Vec::with_capacity(budget);
    for _ in 0..budget {
        let key = |s: usize| {
            let v = sites[s] as usize;
            (count[v], std::cmp::Reverse(hops[v]))
        };
        let best = (0..sites.len()).filter(|&s| !used[s]).max_by(|&a, &b| {
            key(a)
                .cmp(&key(b))
                .then(near[a].total_cmp(&near[b]))
                .then(b.cmp(&a))
        });
        let Some(s) = best else { break };
        used[s] = true;
        out.push(s);
        let c = g.coord(sites[s]);
        for (t, d) in near.iter_mut().enumerate() {
            *d = d.min(dist2(g.coord(sites[t]), c));
        }
    }
    out.sort_unstable();
    out
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}
