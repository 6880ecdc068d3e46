//! One-off measurements of the exact search (`ksurv::plan::exact`), run in release:
//!
//! ```text
//! cargo run --release -p ksurv --example exact_gap -- scan  [--radius R] [--p P] [--n N] [--k K] [--seconds S] [--obstacles M]
//! cargo run --release -p ksurv --example exact_gap -- paper [--seconds S] [--seed SEED] [--ks 1,2,3,4]
//! ```
//!
//! * `scan`: square 4-connected grids of growing side, corner to corner, uniform disc traps; for
//!   each side, the search without and with a heuristic incumbent under a time limit; stops at
//!   the first side proven by neither.
//! * `paper`: the paper's environment (`ksurv::paper::environment(seed, 5, k)`) for each `k`,
//!   seeded with penalty-method paths, under a time limit: the certified gap.
//!
//! The incumbent is a stand-in for the heuristic planner: the iterative penalty method (each
//! path a shortest path under vertex costs; after each path, the cost of every vertex that shares
//! a trap with it is doubled), `n` paths.

use ksurv::graph::VertexId;
use ksurv::maps::grid::{self, GridFrame};
use ksurv::plan::exact::{solve, ExactOptions, ExactOutcome};
use ksurv::problem::{Problem, Robot, TrapSpec};
use ksurv::traps::TrapModel;
use rand::{Rng, SeedableRng};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Duration;

/// `n` penalty-method paths per robot pair (see the module doc).
fn penalty_paths(problem: &Problem) -> Vec<Vec<VertexId>> {
    let g = &problem.map.graph;
    let TrapModel::Fixed(f) = &problem.traps else {
        panic!("fixed traps only")
    };
    let nv = g.num_vertices();
    let mut cost = vec![1.0f64; nv];
    let mut out = Vec::new();
    for r in &problem.robots {
        let path = dijkstra(g, &cost, r.start, r.goal);
        let mut seen = vec![false; f.p.len()];
        let (mut row, mut members) = (Vec::new(), Vec::new());
        for &v in &path {
            for &t in f.traps_at(v, &mut row) {
                if !seen[t as usize] {
                    seen[t as usize] = true;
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

fn dijkstra(g: &ksurv::graph::Graph, cost: &[f64], s: VertexId, t: VertexId) -> Vec<VertexId> {
    let nv = g.num_vertices();
    let mut dist = vec![f64::INFINITY; nv];
    let mut prev = vec![u32::MAX; nv];
    let mut heap = BinaryHeap::new();
    dist[s as usize] = 0.0;
    heap.push(Reverse((0u64, s)));
    while let Some(Reverse((d, x))) = heap.pop() {
        let d = f64::from_bits(d);
        if d > dist[x as usize] {
            continue;
        }
        if x == t {
            break;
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
    let mut p = vec![t];
    while *p.last().unwrap() != s {
        p.push(prev[*p.last().unwrap() as usize]);
    }
    p.reverse();
    p
}

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn square(side: usize, obstacles: usize, radius: f64, p: f64, n: usize, k: usize) -> Problem {
    let mut free = vec![true; side * side];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(side as u64);
    // Up to `obstacles` blocked cells, each kept only if the corners stay connected (a bounded
    // number of attempts, so small grids that cannot take them all still terminate).
    let mut placed = 0;
    for _ in 0..100 * obstacles {
        if placed == obstacles {
            break;
        }
        let c = rng.random_range(0..side * side);
        if c == 0 || c == side * side - 1 || !free[c] {
            continue;
        }
        free[c] = false;
        let map = grid::build(side, side, &free, 4, GridFrame::Cells).unwrap();
        let info = map.grid().unwrap();
        let comp = map.graph.components();
        if comp[info.vertex_of_cell[0] as usize]
            == comp[info.vertex_of_cell[side * side - 1] as usize]
        {
            placed += 1;
        } else {
            free[c] = true;
        }
    }
    let map = grid::build(side, side, &free, 4, GridFrame::Cells).unwrap();
    let info = map.grid().unwrap();
    let robot = Robot {
        start: info.vertex_of_cell[0],
        goal: info.vertex_of_cell[side * side - 1],
    };
    Problem::new(
        map,
        TrapSpec::Disc { radius, p },
        vec![robot; n],
        k,
        "<scan>",
    )
    .unwrap()
}

fn cell(o: &ExactOutcome) -> String {
    format!(
        "{:>10} nodes {:>8.3} s {}",
        o.nodes,
        o.elapsed.as_secs_f64(),
        if o.optimal {
            "optimal".to_string()
        } else {
            format!("gap {:.4}", o.gap())
        }
    )
}

fn scan(args: &[String]) {
    let radius: f64 = arg(args, "--radius", 1.0);
    let p: f64 = arg(args, "--p", 0.1);
    let n: usize = arg(args, "--n", 2);
    let k: usize = arg(args, "--k", 1);
    let secs: f64 = arg(args, "--seconds", 10.0);
    let obstacles: usize = arg(args, "--obstacles", 0);
    let max_side: usize = arg(args, "--max-side", 40);
    println!("# scan: n={n} k={k} disc r={radius} p={p}, {obstacles} obstacle cells, limit {secs} s per run");
    println!(
        "{:>5} {:>5} | {:<40} | {:<40} | value",
        "side", "|V|", "no incumbent", "penalty incumbent"
    );
    for side in 3..=max_side {
        let pr = square(side, obstacles, radius, p, n, k);
        let opts = ExactOptions {
            time_limit: Some(Duration::from_secs_f64(secs)),
            ..Default::default()
        };
        let a = solve(&pr, k, &opts, None).unwrap();
        let inc = penalty_paths(&pr);
        let b = solve(&pr, k, &opts, Some(&inc)).unwrap();
        println!(
            "{side:>5} {:>5} | {:<40} | {:<40} | {:.6} (incumbent {:.6}, bound {:.6})",
            pr.map.graph.num_vertices(),
            cell(&a),
            cell(&b),
            b.survivability.max(a.survivability),
            ksurv::eval::evaluate(
                &pr.traps,
                &pr.map.graph,
                &inc,
                k,
                ksurv::eval::Method::Exact
            )
            .unwrap()
            .survive_k(k),
            a.upper_bound.min(b.upper_bound),
        );
        if !a.optimal && !b.optimal {
            break;
        }
    }
}

fn paper(args: &[String]) {
    let secs: f64 = arg(args, "--seconds", 60.0);
    let seed: u64 = arg(args, "--seed", 1);
    let ks: String = arg(args, "--ks", "1,2,3,4".to_string());
    let n: usize = arg(args, "--n", 5);
    println!(
        "# paper environment seed {seed}, n = {n}, limit {secs} s, incumbent: penalty-method paths"
    );
    for k in ks.split(',').map(|s| s.parse::<usize>().unwrap()) {
        let pr = ksurv::paper::environment(seed, n, k);
        let inc = penalty_paths(&pr);
        let opts = ExactOptions {
            time_limit: Some(Duration::from_secs_f64(secs)),
            ..Default::default()
        };
        // One line of progress on stderr every 250 ms.
        let sink = |u: &ksurv::progress::Update| {
            eprint!(
                "\r\x1b[K{}: best {:.6}, bound {:.6}",
                u.stage.name(),
                u.best.unwrap_or(0.0),
                u.bound.unwrap_or(1.0)
            );
            true
        };
        let o = ksurv::plan::exact::solve_with_progress(&pr, k, &opts, Some(&inc), &sink).unwrap();
        eprintln!();
        let inc_v = ksurv::eval::evaluate(
            &pr.traps,
            &pr.map.graph,
            &inc,
            k,
            ksurv::eval::Method::Exact,
        )
        .unwrap()
        .survive_k(k);
        println!(
            "k={k}: incumbent {inc_v:.6}  best {:.6}  upper_bound {:.6}  gap {:.6}  optimal {}  nodes {}  {:.1} s",
            o.survivability,
            o.upper_bound,
            o.gap(),
            o.optimal,
            o.nodes,
            o.elapsed.as_secs_f64()
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("scan") => scan(&args),
        Some("paper") => paper(&args),
        _ => eprintln!("usage: exact_gap scan|paper [options]; see the source's module doc"),
    }
}
