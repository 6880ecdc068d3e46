//! Criterion benchmarks of the exact search (`ksurv::plan::exact::solve`) on small instances it
//! proves optimal, with and without a heuristic incumbent, plus a fixed amount of work (a node
//! limit) on the paper's environment. Kept to well under a minute in total; the long one-off
//! measurements (largest provable grid, 60 s certified gaps) live in `examples/exact_gap.rs`.
//!
//! `cargo bench -p ksurv --bench exact`

use criterion::{criterion_group, criterion_main, Criterion};
use ksurv::graph::VertexId;
use ksurv::maps::grid::{self, GridFrame};
use ksurv::plan::exact::{solve, ExactOptions};
use ksurv::problem::{Problem, Robot, TrapSpec};
use ksurv::traps::TrapModel;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::hint::black_box;
use std::time::Duration;

/// An open `side × side` grid, corner to corner, uniform disc traps.
fn square(side: usize, radius: f64, p: f64, n: usize, k: usize) -> Problem {
    let map = grid::build(side, side, &vec![true; side * side], 4, GridFrame::Cells).unwrap();
    let robot = Robot {
        start: 0,
        goal: (side * side - 1) as VertexId,
    };
    Problem::new(
        map,
        TrapSpec::Disc { radius, p },
        vec![robot; n],
        k,
        "<bench>",
    )
    .unwrap()
}

/// Iterative penalty paths (a stand-in for the heuristic planner): each a shortest path under
/// vertex costs; after each, every vertex sharing a trap with it has its cost doubled.
fn penalty_paths(problem: &Problem) -> Vec<Vec<VertexId>> {
    let g = &problem.map.graph;
    let TrapModel::Fixed(f) = &problem.traps else {
        panic!("fixed traps only")
    };
    let mut cost = vec![1.0f64; g.num_vertices()];
    let mut out = Vec::new();
    for r in &problem.robots {
        let mut dist = vec![f64::INFINITY; g.num_vertices()];
        let mut prev = vec![u32::MAX; g.num_vertices()];
        let mut heap = BinaryHeap::new();
        dist[r.start as usize] = 0.0;
        heap.push(Reverse((0u64, r.start)));
        while let Some(Reverse((d, x))) = heap.pop() {
            let d = f64::from_bits(d);
            if d > dist[x as usize] {
                continue;
            }
            for &y in g.neighbors(x) {
                let nd = d + cost[y as usize];
                if nd < dist[y as usize] {
                    dist[y as usize] = nd;
                    prev[y as usize] = x;
                    heap.push(Reverse((nd.to_bits(), y)));
                }
            }
        }
        let mut path = vec![r.goal];
        while *path.last().unwrap() != r.start {
            path.push(prev[*path.last().unwrap() as usize]);
        }
        path.reverse();
        let mut seen = vec![false; f.p.len()];
        let (mut row, mut members) = (Vec::new(), Vec::new());
        for &v in &path {
            for &t in f.traps_at(v, &mut row) {
                if !std::mem::replace(&mut seen[t as usize], true) {
                    for &u in f.members_of(t as usize, &mut members) {
                        cost[u as usize] *= 2.0;
                    }
                }
            }
        }
        out.push(path);
    }
    out
}

fn proofs(c: &mut Criterion) {
    let opts = ExactOptions::default();
    for (name, problem) in [
        ("n2_k1_6x6_r1", square(6, 1.0, 0.1, 2, 1)),
        ("n2_k1_6x6_r2", square(6, 2.0, 0.1, 2, 1)),
        ("n3_k2_4x4_r1", square(4, 1.0, 0.1, 3, 2)),
    ] {
        let k = problem.k;
        let inc = penalty_paths(&problem);
        assert!(solve(&problem, k, &opts, None).unwrap().optimal);
        c.bench_function(&format!("exact/{name}/no_incumbent"), |b| {
            b.iter(|| solve(black_box(&problem), k, &opts, None).unwrap())
        });
        c.bench_function(&format!("exact/{name}/penalty_incumbent"), |b| {
            b.iter(|| solve(black_box(&problem), k, &opts, Some(&inc)).unwrap())
        });
    }
}

fn paper_fixed_work(c: &mut Criterion) {
    let problem = ksurv::paper::environment(1, 5, 1);
    let inc = penalty_paths(&problem);
    let opts = ExactOptions {
        node_limit: Some(2_000),
        ..Default::default()
    };
    c.bench_function("exact/paper_n5_k1/2000_nodes", |b| {
        b.iter(|| solve(black_box(&problem), 1, &opts, Some(&inc)).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = proofs, paper_fixed_work
}
criterion_main!(benches);
