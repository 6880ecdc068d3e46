//! Evaluation benchmarks on the paper's environment (50 × 50 grid, disc traps r = 5, p = 0.004).
//!
//! * `reevaluate/n5`: the planner's inner step: one path changes (`set_path` with a precomputed
//!   forbidden set) and the distribution is recomputed. Target ≤ 10 µs.
//! * `files_to_answer/n20_k10`: `Problem::from_file` + `read_paths` + exact evaluation of 20
//!   paths, from files written once to a temporary directory. Target ≤ 200 ms.
//! * `exact_vs_ie/{exact,inclusion_exclusion}/n6_k3`: exact `Survive_3` against the paper's
//!   inclusion–exclusion formula, both from the same precomputed forbidden sets. Target: exact
//!   ≥ 1000× faster. `forbids/n6` (the step both share) and `exact_end_to_end/n6_k3` (vertex
//!   lists to `Survive_3`) are timed beside them.
//!
//! Paths are diverse s–g routes from iterated Dijkstra with an edge penalty (every edge a route
//! uses has its weight doubled before the next route is computed).
//!
//! Run: `cargo bench --bench eval -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion};
use ksurv::eval::{evaluate, exact::ExactEvaluator, forbids, inclusion_exclusion, Method};
use ksurv::graph::{Graph, VertexId};
use ksurv::problem::Problem;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::hint::black_box;
use std::sync::Arc;

const SEED: u64 = 1;

/// Shortest path under `weight(u, v) = length · penalty[{u, v}]`.
fn dijkstra(
    g: &Graph,
    s: VertexId,
    t: VertexId,
    penalty: &HashMap<(VertexId, VertexId), f64>,
) -> Vec<VertexId> {
    let n = g.num_vertices();
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![VertexId::MAX; n];
    let mut heap = BinaryHeap::new();
    dist[s as usize] = 0.0;
    // Distances are non-negative, so their bit patterns order like the numbers.
    heap.push(Reverse((0u64, s)));
    while let Some(Reverse((d, u))) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[u as usize] {
            continue;
        }
        if u == t {
            break;
        }
        for (v, len) in g.edges_of(u) {
            let w = len * penalty.get(&(u.min(v), u.max(v))).copied().unwrap_or(1.0);
            let nd = d + w;
            if nd < dist[v as usize] {
                dist[v as usize] = nd;
                prev[v as usize] = u;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    assert!(dist[t as usize].is_finite(), "goal unreachable");
    let mut path = vec![t];
    while *path.last().unwrap() != s {
        path.push(prev[*path.last().unwrap() as usize]);
    }
    path.reverse();
    path
}

/// `n` diverse routes from `s` to `t`: Dijkstra, then double the weight of every edge used.
fn penalty_paths(g: &Graph, s: VertexId, t: VertexId, n: usize) -> Vec<Vec<VertexId>> {
    let mut penalty = HashMap::new();
    (0..n)
        .map(|_| {
            let p = dijkstra(g, s, t, &penalty);
            for w in p.windows(2) {
                *penalty
                    .entry((w[0].min(w[1]), w[0].max(w[1])))
                    .or_insert(1.0) *= 2.0;
            }
            p
        })
        .collect()
}

fn reevaluate(c: &mut Criterion) {
    let problem = ksurv::paper::environment(SEED, 5, 1);
    let r = problem.robots[0];
    // Six routes: five in the evaluator, and slot 2 alternates between route 2 and route 5.
    let paths = penalty_paths(&problem.map.graph, r.start, r.goal, 6);
    let fs = forbids(&problem.traps, &problem.map.graph, &paths);
    let mut ev = ExactEvaluator::new(&problem.traps, 5).unwrap();
    for (i, f) in fs.iter().take(5).enumerate() {
        ev.set_path(i, Arc::clone(f));
    }
    let traps_met: usize = fs.iter().map(|f| f.len()).sum();
    eprintln!(
        "reevaluate: 6 routes meeting {traps_met} traps in all, Survive_1 = {:.6}",
        ev.survive_k(1)
    );
    let alternatives = [Arc::clone(&fs[5]), Arc::clone(&fs[2])];
    let mut flip = 0;
    c.bench_function("reevaluate/n5", |b| {
        b.iter(|| {
            ev.set_path(2, Arc::clone(&alternatives[flip]));
            flip ^= 1;
            black_box(ev.distribution())
        })
    });
}

fn files_to_answer(c: &mut Criterion) {
    let (n, k) = (20, 10);
    let rows = ksurv::paper::rows(SEED);
    let env = ksurv::paper::environment(SEED, n, k);
    let r = env.robots[0];
    let paths = penalty_paths(&env.map.graph, r.start, r.goal, n);
    let dir = std::env::temp_dir().join(format!("ksurv-bench-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let problem_file = dir.join("problem.json");
    let paths_file = dir.join("paths.json");
    let problem = serde_json::json!({
        "map": {"grid": rows},
        "traps": {"model": "disc", "radius": ksurv::paper::RADIUS, "p": ksurv::paper::P},
        "robots": {"count": n, "start": [0, 0], "goal": [49, 49]},
        "k": k
    });
    std::fs::write(&problem_file, problem.to_string()).unwrap();
    std::fs::write(
        &paths_file,
        serde_json::json!({ "paths": paths }).to_string(),
    )
    .unwrap();
    let answer = |pf: &std::path::Path, qf: &std::path::Path| {
        let problem = Problem::from_file(pf).unwrap();
        let paths = problem.read_paths(qf).unwrap();
        evaluate(
            &problem.traps,
            &problem.map.graph,
            &paths,
            problem.k,
            Method::Exact,
        )
        .unwrap()
        .survive_k(problem.k)
    };
    eprintln!(
        "files_to_answer: Survive_{k} of {n} routes = {:.6}",
        answer(&problem_file, &paths_file)
    );
    let mut group = c.benchmark_group("files_to_answer");
    group.sample_size(20);
    group.bench_function("n20_k10", |b| {
        b.iter(|| black_box(answer(&problem_file, &paths_file)))
    });
    group.finish();
    std::fs::remove_dir_all(&dir).ok();
}

fn exact_vs_ie(c: &mut Criterion) {
    let (n, k) = (6, 3);
    let problem = ksurv::paper::environment(SEED, n, k);
    let r = problem.robots[0];
    let paths = penalty_paths(&problem.map.graph, r.start, r.goal, n);
    let graph = &problem.map.graph;
    let fs = forbids(&problem.traps, graph, &paths);
    let exact = evaluate(&problem.traps, graph, &paths, k, Method::Exact)
        .unwrap()
        .survive_k(k);
    let ie = inclusion_exclusion::survive_k(&problem.traps, &fs, k).unwrap();
    eprintln!("exact_vs_ie: Survive_3 exact {exact:.12}, inclusion-exclusion {ie:.12}");
    assert!((exact - ie).abs() < 1e-9);
    let mut group = c.benchmark_group("exact_vs_ie");
    group.sample_size(10);
    // The two methods proper, from the same precomputed forbidden sets (as the planner has them).
    group.bench_function("exact/n6_k3", |b| {
        b.iter(|| {
            let mut ev = ExactEvaluator::new(&problem.traps, n).unwrap();
            for (i, f) in fs.iter().enumerate() {
                ev.set_path(i, Arc::clone(f));
            }
            black_box(ev.survive_k(k))
        })
    });
    group.bench_function("inclusion_exclusion/n6_k3", |b| {
        b.iter(|| black_box(inclusion_exclusion::survive_k(&problem.traps, &fs, k).unwrap()))
    });
    // The shared first step, and exact evaluation end to end (vertex lists to Survive_3).
    group.bench_function("forbids/n6", |b| {
        b.iter(|| black_box(forbids(&problem.traps, graph, &paths)))
    });
    group.bench_function("exact_end_to_end/n6_k3", |b| {
        b.iter(|| {
            black_box(
                evaluate(&problem.traps, graph, &paths, k, Method::Exact)
                    .unwrap()
                    .survive_k(k),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, reevaluate, files_to_answer, exact_vs_ie);
criterion_main!(benches);
