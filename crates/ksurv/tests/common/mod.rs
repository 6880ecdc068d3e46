//! The exhaustive reference of the planner tests: every simple path of a tiny graph, and the
//! best multiset of them.
#![allow(dead_code)] // each test file uses its own part

use ksurv::eval::{evaluate, Method};
use ksurv::graph::{Graph, VertexId};
use ksurv::problem::Problem;

/// Every simple s–t path (depth-first), for tiny graphs only.
pub fn simple_paths(g: &Graph, s: VertexId, t: VertexId) -> Vec<Vec<VertexId>> {
    fn dfs(g: &Graph, t: VertexId, path: &mut Vec<VertexId>, out: &mut Vec<Vec<VertexId>>) {
        let u = *path.last().unwrap();
        if u == t {
            out.push(path.clone());
            return;
        }
        for &v in g.neighbors(u) {
            if !path.contains(&v) {
                path.push(v);
                dfs(g, t, path, out);
                path.pop();
            }
        }
    }
    let mut out = Vec::new();
    dfs(g, t, &mut vec![s], &mut out);
    out
}

/// The best Survive_k over every multiset of n simple paths with at most `routes` distinct
/// paths: for each set of at most `routes` paths, every way of dealing the n robots over them.
pub fn optimum(problem: &Problem, k: usize, routes: usize) -> f64 {
    let r = problem.robots[0];
    let all = simple_paths(&problem.map.graph, r.start, r.goal);
    let n = problem.n();
    let mut best = 0.0f64;
    let mut idx = vec![0usize; n];
    loop {
        let mut distinct = idx.clone();
        distinct.dedup();
        if distinct.len() <= routes {
            let paths: Vec<Vec<VertexId>> = idx.iter().map(|&i| all[i].clone()).collect();
            let v = evaluate(&problem.traps, &problem.map.graph, &paths, k, Method::Exact)
                .unwrap()
                .survive_k(k);
            best = best.max(v);
        }
        // Next non-decreasing index tuple (multisets).
        let mut i = n;
        loop {
            if i == 0 {
                return best;
            }
            i -= 1;
            if idx[i] + 1 < all.len() {
                idx[i] += 1;
                for j in i + 1..n {
                    idx[j] = idx[i];
                }
                break;
            }
        }
    }
}

/// Prints the mean and worst of the plan/optimum ratios and returns the mean.
pub fn report_ratios(ratios: &[f64]) -> f64 {
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    let worst = ratios.iter().cloned().fold(1.0, f64::min);
    println!(
        "{} instances: mean ratio {mean:.5}, worst {worst:.5}",
        ratios.len()
    );
    mean
}

/// The simple baselines on a problem whose robots share one (start, goal): `Survive_k` of the
/// first `n` paths of Yen's k shortest paths and of the penalty method (factor 2, seed 1), the
/// last path repeated when fewer are found.
pub fn baselines(problem: &Problem, k: usize) -> (f64, f64) {
    use ksurv::plan::generate::{generate, Generator};
    use rand::SeedableRng;
    let (g, n, r) = (&problem.map.graph, problem.n(), problem.robots[0]);
    let value = |paths: Vec<Vec<VertexId>>| padded_value(problem, k, paths);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let yen = value(generate(
        g,
        r.start,
        r.goal,
        n,
        Generator::KShortest,
        &mut rng,
    ));
    let pen = value(generate(
        g,
        r.start,
        r.goal,
        n,
        Generator::Penalty { factor: 2.0 },
        &mut rng,
    ));
    (yen, pen)
}

/// The 95% Wilson score interval of `x` successes in `n` trials, written out independently of
/// the library.
pub fn wilson(x: f64, n: f64) -> [f64; 2] {
    let z = 1.959_963_984_540_054;
    let ph = x / n;
    let centre = (ph + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (ph * (1.0 - ph) / n + z * z / (4.0 * n * n)).sqrt();
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// `Survive_k` of the first `n` of `paths`, the last one repeated when there are fewer.
pub fn padded_value(problem: &Problem, k: usize, mut paths: Vec<Vec<VertexId>>) -> f64 {
    let n = problem.n();
    while paths.len() < n {
        paths.push(paths[paths.len() - 1].clone());
    }
    evaluate(
        &problem.traps,
        &problem.map.graph,
        &paths[..n],
        k,
        Method::Exact,
    )
    .unwrap()
    .survive_k(k)
}

/// A random grid of 3–4 × 3–4 cells with up to two obstacles, none on the corners `(0, 0)` and
/// `(w − 1, h − 1)` where the tests put starts and goals: its rows, width and height.
pub fn tiny_grid(rng: &mut impl rand::Rng) -> (Vec<String>, usize, usize) {
    let (w, h) = (rng.random_range(3..=4usize), rng.random_range(3..=4usize));
    let mut rows: Vec<Vec<char>> = vec![vec!['.'; w]; h];
    for _ in 0..rng.random_range(0..=2) {
        let (x, y) = (rng.random_range(0..w), rng.random_range(0..h));
        if (x, y) != (0, 0) && (x, y) != (w - 1, h - 1) {
            rows[y][x] = '@';
        }
    }
    let rows = rows.into_iter().map(|r| r.into_iter().collect()).collect();
    (rows, w, h)
}
