//! The exact search against exhaustive enumeration.
//!
//! The reference enumerates every simple start–goal path of each robot on tiny maps, keeps one
//! path per distinct forbidden set and drops the dominated ones (whose blocking events include
//! another path's: `Survive_k` is monotone, so they never beat it), then evaluates every
//! multiset of paths (every tuple, across robots with different start/goal pairs) exactly. It
//! shares nothing with the search but the evaluator.

use ksurv::eval::exact::ExactEvaluator;
use ksurv::graph::{Graph, VertexId};
use ksurv::plan::exact::{solve, ExactOptions, ExactOutcome};
use ksurv::problem::Problem;
use ksurv::traps::{Forbid, ForbidScratch};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;

fn simple_paths(g: &Graph, s: VertexId, t: VertexId) -> Vec<Vec<VertexId>> {
    fn go(
        g: &Graph,
        t: VertexId,
        path: &mut Vec<VertexId>,
        on: &mut [bool],
        out: &mut Vec<Vec<VertexId>>,
    ) {
        let x = *path.last().unwrap();
        if x == t {
            out.push(path.clone());
            return;
        }
        for &y in g.neighbors(x) {
            if !on[y as usize] {
                on[y as usize] = true;
                path.push(y);
                go(g, t, path, on, out);
                path.pop();
                on[y as usize] = false;
            }
        }
    }
    let mut on = vec![false; g.num_vertices()];
    on[s as usize] = true;
    let mut out = Vec::new();
    go(g, t, &mut vec![s], &mut on, &mut out);
    out
}

/// `a`'s blocking events are a subset of `b`'s (so `a` is at least as safe).
fn at_least_as_safe(a: &Forbid, b: &Forbid) -> bool {
    match (a, b) {
        (Forbid::Fixed(x), Forbid::Fixed(y)) | (Forbid::Variable(x), Forbid::Variable(y)) => {
            let ys: HashSet<_> = y.iter().collect();
            x.iter().all(|e| ys.contains(e))
        }
        (Forbid::VariableDisc(x), Forbid::VariableDisc(y)) => x.iter().zip(y).all(|(a, b)| a >= b),
        _ => unreachable!(),
    }
}

/// Per robot: non-dominated candidate paths with their forbidden sets.
fn candidates(problem: &Problem, i: usize) -> Vec<(Vec<VertexId>, Arc<Forbid>)> {
    let r = problem.robots[i];
    let mut scratch = ForbidScratch::default();
    let mut seen = HashSet::new();
    let mut all = Vec::new();
    for p in simple_paths(&problem.map.graph, r.start, r.goal) {
        let f = problem.traps.forbid(&problem.map.graph, &p, &mut scratch);
        if seen.insert(f.clone()) {
            all.push((p, Arc::new(f)));
        }
    }
    let keep: Vec<bool> = (0..all.len())
        .map(|a| !(0..all.len()).any(|b| b != a && at_least_as_safe(&all[b].1, &all[a].1)))
        .collect();
    all.into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(x, _)| x)
        .collect()
}

/// The optimum by enumeration: every multiset of candidates within a (start, goal) class.
fn brute_force(problem: &Problem, k: usize) -> f64 {
    let n = problem.n();
    let cands: Vec<_> = (0..n).map(|i| candidates(problem, i)).collect();
    let mut ev = ExactEvaluator::new(&problem.traps, n).unwrap();
    let mut best = 0.0f64;
    let mut choice = vec![0usize; n];
    fn go(
        i: usize,
        problem: &Problem,
        cands: &[Vec<(Vec<VertexId>, Arc<Forbid>)>],
        ev: &mut ExactEvaluator,
        choice: &mut [usize],
        k: usize,
        best: &mut f64,
    ) {
        if i == cands.len() {
            *best = best.max(ev.survive_k(k));
            return;
        }
        let prev = (0..i)
            .rev()
            .find(|&j| problem.robots[j] == problem.robots[i]);
        let from = prev.map_or(0, |j| choice[j]);
        for c in from..cands[i].len() {
            choice[i] = c;
            ev.set_path(i, cands[i][c].1.clone());
            go(i + 1, problem, cands, ev, choice, k, best);
        }
    }
    go(0, problem, &cands, &mut ev, &mut choice, k, &mut best);
    best
}

fn problem(json: Value) -> Problem {
    Problem::from_json(&json, Path::new("."), "<test>").unwrap_or_else(|e| panic!("{e}\n{json}"))
}

fn grid_json(rows: &[&str], nb: u8, traps: Value, robots: Value, k: usize) -> Value {
    json!({"map": {"grid": rows, "neighborhood": nb}, "traps": traps, "robots": robots, "k": k})
}

/// Disc-shaped fixed traps with random probabilities (a non-uniform disc model).
fn nonuniform_discs(rows: &[&str], radius: f64, rng: &mut ChaCha8Rng, pmax: f64) -> Value {
    let (h, w) = (rows.len() as i64, rows[0].len() as i64);
    let free = |x: i64, y: i64| rows[y as usize].as_bytes()[x as usize] == b'.';
    let mut traps = Vec::new();
    for cy in 0..h {
        for cx in 0..w {
            if !free(cx, cy) {
                continue;
            }
            let mut vs = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    if free(x, y)
                        && (((x - cx).pow(2) + (y - cy).pow(2)) as f64).sqrt() <= radius + 1e-9
                    {
                        vs.push(json!([x, y]));
                    }
                }
            }
            traps.push(json!({"vertices": vs, "p": rng.random_range(0.0..pmax)}));
        }
    }
    json!({"model": "fixed", "traps": traps})
}

fn check_optimal(
    label: &str,
    problem: &Problem,
    k: usize,
    incumbent: Option<&[Vec<VertexId>]>,
) -> ExactOutcome {
    let want = brute_force(problem, k);
    let out = solve(problem, k, &ExactOptions::default(), incumbent)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    assert!(out.optimal, "{label} k={k}: not optimal: {out:?}");
    assert!(
        (out.survivability - want).abs() <= 1e-9,
        "{label} k={k}: got {} want {want}; {out:?}",
        out.survivability
    );
    assert_eq!(out.upper_bound, out.survivability, "{label} k={k}");
    check_plan(label, problem, k, &out);
    out
}

/// The returned plan is valid and its value is its exact evaluation.
fn check_plan(label: &str, problem: &Problem, k: usize, out: &ExactOutcome) {
    assert_eq!(out.paths.len(), problem.n(), "{label}");
    for (i, p) in out.paths.iter().enumerate() {
        problem
            .check_path(i, p)
            .unwrap_or_else(|m| panic!("{label}: path {i}: {m}"));
    }
    let e = ksurv::eval::evaluate(
        &problem.traps,
        &problem.map.graph,
        &out.paths,
        k,
        ksurv::eval::Method::Exact,
    )
    .unwrap();
    assert!(
        (e.survive_k(k) - out.survivability).abs() <= 1e-12,
        "{label}: reported {} evaluated {}",
        out.survivability,
        e.survive_k(k)
    );
    assert!(out.upper_bound >= out.survivability, "{label}");
}

fn same_pair(n: usize, s: [u32; 2], g: [u32; 2]) -> Value {
    json!({"count": n, "start": s, "goal": g})
}

#[test]
fn tiny_grids_disc_all_n_k() {
    /// (label, rows, neighbourhood, radius, p, start, goal)
    type Case = (
        &'static str,
        &'static [&'static str],
        u8,
        f64,
        f64,
        [u32; 2],
        [u32; 2],
    );
    let cases: [Case; 8] = [
        (
            "3x3 r1",
            &["...", "...", "..."],
            4,
            1.0,
            0.2,
            [0, 0],
            [2, 2],
        ),
        (
            "3x4 obstacle r1",
            &["....", ".@..", "...."],
            4,
            1.0,
            0.3,
            [0, 0],
            [3, 2],
        ),
        (
            "3x4 r2",
            &["....", "....", "...."],
            4,
            2.0,
            0.1,
            [0, 0],
            [3, 2],
        ),
        (
            "4x3 two obstacles r1",
            &["...", ".@.", "...", "@.."],
            4,
            1.0,
            0.25,
            [0, 0],
            [2, 3],
        ),
        (
            "3x3 8-nb r1",
            &["...", ".@.", "..."],
            8,
            1.0,
            0.2,
            [0, 0],
            [2, 2],
        ),
        (
            "4x4 r1",
            &["....", "....", "....", "...."],
            4,
            1.0,
            0.15,
            [0, 0],
            [3, 3],
        ),
        (
            "4x4 obstacles r2",
            &["....", ".@..", "...@", "...."],
            4,
            2.0,
            0.1,
            [0, 0],
            [3, 3],
        ),
        (
            "4x4 mid-side r1.5",
            &["....", "....", "..@.", "...."],
            4,
            1.5,
            0.2,
            [0, 1],
            [3, 2],
        ),
    ];
    for (label, rows, nb, r, p, s, g) in cases {
        for n in 1..=3 {
            for k in 1..=n {
                let pr = problem(grid_json(
                    rows,
                    nb,
                    json!({"model": "disc", "radius": r, "p": p}),
                    same_pair(n, s, g),
                    k,
                ));
                check_optimal(&format!("{label} n={n}"), &pr, k, None);
            }
        }
    }
}

#[test]
fn tiny_grids_nonuniform_discs() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let cases: Vec<(&str, Vec<&str>, f64)> = vec![
        ("3x3", vec!["...", "...", "..."], 1.0),
        ("3x4 obstacle", vec!["....", "..@.", "...."], 1.0),
    ];
    for (label, rows, r) in cases {
        for n in 2..=3 {
            for k in 1..=n {
                let traps = nonuniform_discs(&rows, r, &mut rng, 0.6);
                let g = [rows[0].len() as u32 - 1, rows.len() as u32 - 1];
                let pr = problem(grid_json(
                    &rows,
                    4,
                    traps.clone(),
                    same_pair(n, [0, 0], g),
                    k,
                ));
                check_optimal(&format!("{label} n={n} traps={traps}"), &pr, k, None);
            }
        }
    }
}

/// A ladder-like explicit graph with several routes and non-uniform traps, and robots with
/// different start/goal pairs.
#[test]
fn explicit_graphs_mixed_pairs() {
    let graph = json!({
        "vertices": [[0, 0], [1, 1], [1, 0], [1, -1], [2, 1], [2, 0], [2, -1], [3, 0]],
        "edges": [[0, 1], [0, 2], [0, 3], [1, 4], [2, 5], [3, 6], [4, 7], [5, 7], [6, 7], [1, 2], [5, 6]]
    });
    let traps = json!({"model": "fixed", "traps": [
        {"vertices": [1, 4], "p": 0.3}, {"vertices": [2], "p": 0.2}, {"vertices": [5, 6], "p": 0.4},
        {"vertices": [3], "p": 0.1}, {"vertices": [6], "p": 0.25}, {"vertices": [0], "p": 0.05},
        {"vertices": [2, 5], "p": 0.15}, {"vertices": [7, 4], "p": 0.1}
    ]});
    let robot_sets = [
        json!([{"start": 0, "goal": 7}, {"start": 0, "goal": 7}]),
        json!([{"start": 0, "goal": 7}, {"start": 1, "goal": 6}]),
        json!([{"start": 0, "goal": 7}, {"start": 0, "goal": 7}, {"start": 3, "goal": 4}]),
        json!([{"start": 2, "goal": 7}, {"start": 0, "goal": 7}, {"start": 0, "goal": 7}]),
        json!([{"start": 5, "goal": 5}, {"start": 0, "goal": 7}]),
    ];
    for robots in robot_sets {
        let n = robots.as_array().unwrap().len();
        for k in 1..=n {
            let pr =
                problem(json!({"map": {"graph": graph}, "traps": traps, "robots": robots, "k": k}));
            check_optimal(&format!("explicit robots={robots}"), &pr, k, None);
        }
    }
}

/// Two disjoint routes whose vertex ids are not in the same order along them (route a = 0-1-5-3
/// is lexicographically first, yet its third vertex is larger than route b = 0-2-4-3's): the
/// canonical order of identical robots must compare paths lexicographically, not elementwise.
/// Certain traps (`p = 1`, infinite weight) and harmless ones (`p = 0`): routes through a certain
/// trap never survive, yet they still count for `k < n` when nothing better exists.
#[test]
fn certain_and_harmless_traps() {
    let graph = json!({
        "vertices": [[0, 0], [1, 1], [1, 0], [1, -1], [2, 0]],
        "edges": [[0, 1], [1, 4], [0, 2], [2, 4], [0, 3], [3, 4]]
    });
    for traps in [
        json!({"model": "fixed", "traps": [{"vertices": [1], "p": 1.0}, {"vertices": [2], "p": 0.0}, {"vertices": [3], "p": 0.4}]}),
        json!({"model": "fixed", "traps": [{"vertices": [1], "p": 1.0}, {"vertices": [2, 3], "p": 1.0}]}),
        json!({"model": "fixed", "traps": [{"vertices": [0], "p": 1.0}]}),
    ] {
        for n in 1..=3 {
            for k in 1..=n {
                let pr = problem(
                    json!({"map": {"graph": graph}, "traps": traps, "robots": {"count": n, "start": 0, "goal": 4}, "k": k}),
                );
                check_optimal(&format!("certain traps {traps} n={n}"), &pr, k, None);
            }
        }
    }
}

#[test]
fn canonical_order_is_lexicographic() {
    let graph = json!({
        "vertices": [[0, 0], [1, 1], [1, -1], [3, 0], [2, -1], [2, 1]],
        "edges": [[0, 1], [1, 5], [5, 3], [0, 2], [2, 4], [4, 3]]
    });
    let traps = json!({"model": "fixed", "traps": [{"vertices": [1, 5], "p": 0.5}, {"vertices": [2, 4], "p": 0.4}]});
    for n in 2..=3 {
        for k in 1..=n {
            let pr = problem(
                json!({"map": {"graph": graph}, "traps": traps, "robots": {"count": n, "start": 0, "goal": 3}, "k": k}),
            );
            let out = check_optimal(&format!("two routes n={n}"), &pr, k, None);
            if k == 1 {
                assert!(
                    out.paths.contains(&vec![0, 1, 5, 3]) && out.paths.contains(&vec![0, 2, 4, 3]),
                    "{out:?}"
                );
            }
        }
    }
}

/// Exclusive shapes that are not nested make survival events negatively correlated: with one of
/// two shapes always in effect, one robot on each of routes 0-1-3 and 0-2-3 always has exactly
/// one survivor (value 1), which a bound assuming positive correlation (Harris) would cut to 0.75,
/// below the 0.9 of the pairs using the third route 0-4-3.
#[test]
fn exclusive_shapes_are_negatively_correlated() {
    let graph = json!({"vertices": [[0, 0], [1, 1], [1, -1], [2, 0], [1, 0]], "edges": [[0, 1], [1, 3], [0, 2], [2, 3], [0, 4], [4, 3]]});
    let traps = json!({"model": "variable", "traps": [
        {"shapes": [{"vertices": [1], "p": 0.5}, {"vertices": [2], "p": 0.5}]},
        {"shapes": [{"vertices": [4], "p": 0.2}]}
    ]});
    let pr = problem(
        json!({"map": {"graph": graph}, "traps": traps, "robots": {"count": 2, "start": 0, "goal": 3}, "k": 1}),
    );
    let out = check_optimal("exclusive shapes", &pr, 1, None);
    assert!((out.survivability - 1.0).abs() < 1e-12, "{out:?}");
}

#[test]
fn variable_models() {
    // Explicit variable traps on a 3x3 grid.
    let rows = ["...", "...", "..."];
    let traps = json!({"model": "variable", "traps": [
        {"shapes": [{"vertices": [[1, 1]], "p": 0.3}, {"vertices": [[1, 1], [1, 0], [0, 1]], "p": 0.2}]},
        {"shapes": [{"vertices": [[2, 1]], "p": 0.4}, {"vertices": [[1, 2], [2, 1]], "p": 0.1}]},
        {"shapes": [{"vertices": [[0, 2], [1, 2]], "p": 0.5}]},
        {"shapes": [{"vertices": [[2, 0]], "p": 0.35}, {"vertices": [[1, 0]], "p": 0.3}]}
    ]});
    for n in 2..=3 {
        for k in 1..=n {
            let pr = problem(grid_json(
                &rows,
                4,
                traps.clone(),
                same_pair(n, [0, 0], [2, 2]),
                k,
            ));
            check_optimal(&format!("variable 3x3 n={n}"), &pr, k, None);
        }
    }
    // The implicit variable-disc model.
    for (rows, mean, p) in [
        (vec!["...", "...", "..."], 1.0, 0.15),
        (vec!["....", ".@..", "...."], 0.5, 0.3),
    ] {
        for n in 2..=3 {
            for k in 1..=n {
                let g = [rows[0].len() as u32 - 1, rows.len() as u32 - 1];
                let t = json!({"model": "variable-disc", "mean_radius": mean, "p": p});
                let pr = problem(grid_json(&rows, 4, t, same_pair(n, [0, 0], g), k));
                check_optimal(&format!("variable-disc {rows:?} n={n}"), &pr, k, None);
            }
        }
    }
}

#[test]
fn incumbent_seeds_and_is_kept_when_optimal() {
    let rows = ["....", ".@..", "...."];
    for k in 1..=2 {
        let pr = problem(grid_json(
            &rows,
            4,
            json!({"model": "disc", "radius": 1, "p": 0.3}),
            same_pair(2, [0, 0], [3, 2]),
            k,
        ));
        let free = check_optimal("no incumbent", &pr, k, None);
        // The optimum itself as incumbent: proven with fewer nodes.
        let seeded = check_optimal("optimal incumbent", &pr, k, Some(&free.paths));
        assert!(
            seeded.nodes <= free.nodes,
            "k={k}: {} > {}",
            seeded.nodes,
            free.nodes
        );
        // A poor incumbent (a winding path twice) is improved on.
        let poor: Vec<Vec<VertexId>> = vec![vec![0, 4, 7, 8, 9, 5, 2, 3, 6, 10]; 2];
        pr.check_path(0, &poor[0]).unwrap();
        let out = check_optimal("poor incumbent", &pr, k, Some(&poor));
        assert!(out.paths != poor);
    }
}

#[test]
fn bad_requests_are_errors() {
    let rows = ["...", "...", "..."];
    let pr = problem(grid_json(
        &rows,
        4,
        json!({"model": "disc", "radius": 1, "p": 0.2}),
        same_pair(2, [0, 0], [2, 2]),
        1,
    ));
    assert!(solve(&pr, 0, &ExactOptions::default(), None).is_err());
    assert!(solve(&pr, 3, &ExactOptions::default(), None).is_err());
    let wrong_count = vec![vec![0, 1, 2, 5, 8]];
    assert!(solve(&pr, 1, &ExactOptions::default(), Some(&wrong_count)).is_err());
    let not_adjacent = vec![vec![0, 2, 5, 8], vec![0, 1, 2, 5, 8]];
    let e = solve(&pr, 1, &ExactOptions::default(), Some(&not_adjacent)).unwrap_err();
    assert!(e.to_string().contains("paths[0]"), "{e}");
    // variable-disc on a map too large to expand is refused with a Limit error naming the models.
    let big: Vec<String> = (0..80).map(|_| ".".repeat(80)).collect();
    let big: Vec<&str> = big.iter().map(String::as_str).collect();
    let t = json!({"model": "variable-disc", "mean_radius": 1.0, "p": 0.01});
    let pr = problem(grid_json(&big, 4, t, same_pair(2, [0, 0], [79, 79]), 1));
    match solve(&pr, 1, &ExactOptions::default(), None) {
        Err(ksurv::Error::Limit(m)) => assert!(m.contains("fixed") && m.contains("disc"), "{m}"),
        other => panic!("expected a limit error, got {other:?}"),
    }
}

/// Seeded random tiny instances: under small node limits the bound is never below the optimum
/// and the plan never above it; without limits the search is optimal.
#[test]
fn random_instances_limits_are_honest() {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    for case in 0..40 {
        let (w, h) = (rng.random_range(3..=4usize), rng.random_range(3..=4usize));
        let mut rows: Vec<String>;
        loop {
            rows = (0..h)
                .map(|_| {
                    (0..w)
                        .map(|_| if rng.random_bool(0.15) { '@' } else { '.' })
                        .collect()
                })
                .collect();
            let free: Vec<(usize, usize)> = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .filter(|&(x, y)| rows[y].as_bytes()[x] == b'.')
                .collect();
            if free.len() >= 4 {
                break;
            }
        }
        let rows_ref: Vec<&str> = rows.iter().map(String::as_str).collect();
        let free: Vec<[u32; 2]> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| rows[y].as_bytes()[x] == b'.')
            .map(|(x, y)| [x as u32, y as u32])
            .collect();
        let n = rng.random_range(2..=3usize);
        let k = rng.random_range(1..=n);
        let traps = match rng.random_range(0..4) {
            0 => {
                json!({"model": "disc", "radius": rng.random_range(0..=2), "p": rng.random_range(0.05..0.5)})
            }
            1 => nonuniform_discs(&rows_ref, 1.0, &mut rng, 0.5),
            2 => {
                json!({"model": "variable-disc", "mean_radius": rng.random_range(0.3..1.5), "p": rng.random_range(0.05..0.4)})
            }
            _ => {
                let ts: Vec<Value> = (0..rng.random_range(2..6))
                    .map(|_| {
                        let shapes: Vec<Value> = (0..rng.random_range(1..3))
                            .map(|_| {
                                let vs: Vec<Value> = (0..rng.random_range(1..4))
                                    .map(|_| json!(free[rng.random_range(0..free.len())]))
                                    .collect();
                                json!({"vertices": vs, "p": rng.random_range(0.0..0.45)})
                            })
                            .collect();
                        json!({"shapes": shapes})
                    })
                    .collect();
                json!({"model": "variable", "traps": ts})
            }
        };
        let robots: Vec<Value> = (0..n)
            .map(|i| {
                if i > 0 && rng.random_bool(0.6) {
                    json!({"start": free[0], "goal": free[free.len() - 1]})
                } else {
                    json!({"start": free[rng.random_range(0..free.len())], "goal": free[rng.random_range(0..free.len())]})
                }
            })
            .collect();
        let json = grid_json(&rows_ref, 4, traps, json!(robots), k);
        let Ok(pr) = Problem::from_json(&json, Path::new("."), "<random>") else {
            continue;
        };
        let label = format!("case {case}: {json}");
        let want = brute_force(&pr, k);
        for limit in [1u64, 2, 3, 5, 10, 30, 100] {
            let opts = ExactOptions {
                node_limit: Some(limit),
                ..Default::default()
            };
            let out = solve(&pr, k, &opts, None).unwrap_or_else(|e| panic!("{label}: {e}"));
            check_plan(&label, &pr, k, &out);
            assert!(
                out.upper_bound >= want - 1e-9,
                "{label} limit {limit}: bound {} < optimum {want}",
                out.upper_bound
            );
            assert!(
                out.survivability <= want + 1e-9,
                "{label} limit {limit}: {} > optimum {want}",
                out.survivability
            );
            assert!(
                out.nodes <= limit.max(1),
                "{label}: {} nodes over the limit {limit}",
                out.nodes
            );
            if out.optimal {
                assert!(
                    (out.survivability - want).abs() <= 1e-9,
                    "{label} limit {limit}: claimed optimal {} vs {want}",
                    out.survivability
                );
            }
        }
        let out = solve(&pr, k, &ExactOptions::default(), None).unwrap();
        assert!(
            out.optimal && (out.survivability - want).abs() <= 1e-9,
            "{label}: {} vs {want}",
            out.survivability
        );
    }
}

#[test]
fn time_limit_zero_still_returns_a_valid_plan() {
    let rows = ["....", "....", "....", "...."];
    let pr = problem(grid_json(
        &rows,
        4,
        json!({"model": "disc", "radius": 1, "p": 0.2}),
        same_pair(3, [0, 0], [3, 3]),
        2,
    ));
    let opts = ExactOptions {
        time_limit: Some(std::time::Duration::ZERO),
        ..Default::default()
    };
    let out = solve(&pr, 2, &opts, None).unwrap();
    check_plan("time 0", &pr, 2, &out);
    assert!(!out.optimal);
    assert!(out.upper_bound >= brute_force(&pr, 2) - 1e-9);
}
