//! Zero-length edges (valid in explicit graphs) must not make the local search's state grow with
//! the square of the route: shortening caches one shortest-path tree per route vertex, and a
//! tree bounded inclusively at the zero length of a zero-length stretch would hold the whole
//! stretch. These tests measure the cached trees' size, not time.

use ksurv::plan::improve::{Candidate, Improver, Mode, DEFAULT_WINDOW};
use ksurv::problem::Problem;
use ksurv::traps::ForbidScratch;
use rand::SeedableRng;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;

/// A path graph `0 - 1 - … - n` at integer x, every edge of length `len(i)`, two robots from 0
/// to n under disc traps.
fn chain(n: u32, len: impl Fn(u32) -> f64) -> Problem {
    let vertices: Vec<Value> = (0..=n).map(|i| json!([i, 0])).collect();
    let edges: Vec<Value> = (0..n).map(|i| json!([i, i + 1, len(i)])).collect();
    let v = json!({
        "k": 1,
        "map": {"graph": {"vertices": vertices, "edges": edges}},
        "robots": {"count": 2, "start": 0, "goal": n},
        "traps": {"model": "disc", "radius": 1, "p": 0.1},
    });
    Problem::from_json(&v, Path::new("."), "chain.json").unwrap()
}

/// The most vertices the shortening trees held during a local search of the chain's one route.
fn tree_peak(problem: &Problem) -> usize {
    let g = &problem.map.graph;
    let route: Vec<u32> = (0..g.num_vertices() as u32).collect();
    let forbid = Arc::new(
        problem
            .traps
            .forbid(g, &route, &mut ForbidScratch::default()),
    );
    let cands = vec![vec![Candidate {
        path: route.clone(),
        forbid,
    }]];
    let mut imp = Improver::new(
        g,
        &problem.traps,
        1,
        vec![route.clone(), route],
        &[0, 0],
        cands,
        DEFAULT_WINDOW,
    )
    .unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    imp.improve(Mode::Joint, 3, &mut rng);
    imp.tree_vertices_peak()
}

#[test]
fn zero_length_chains_keep_the_search_state_linear() {
    for n in [500u32, 2000] {
        // Each route vertex's tree reaches the next `window` vertices at most (both ways).
        let linear = (2 * DEFAULT_WINDOW + 2) * (n as usize + 1);
        for (what, problem) in [
            ("zero-length", chain(n, |_| 0.0)),
            ("unit", chain(n, |_| 1.0)),
            ("alternating", chain(n, |i| (i % 2) as f64)),
        ] {
            let peak = tree_peak(&problem);
            assert!(
                peak <= linear,
                "{what} chain of {n} edges: the trees held {peak} vertices, more than {linear}"
            );
        }
    }
}

#[test]
fn zero_length_chains_plan_their_only_route() {
    let n = 3000;
    let problem = chain(n, |_| 0.0);
    let opts = ksurv::PlanOptions {
        candidates: 5,
        ..Default::default()
    };
    let out = ksurv::plan::plan_report(
        &problem,
        1,
        ksurv::plan::Planner::Heuristic,
        &opts,
        &ksurv::progress::Silent,
    )
    .unwrap();
    let route: Vec<u32> = (0..=n).collect();
    assert_eq!(out.paths, vec![route.clone(), route]);
    assert_eq!(out.report.paths[0].length, 0.0);
}
