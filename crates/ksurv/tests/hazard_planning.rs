//! Planning under soft hazards (docs/FORMATS.md): the complete search proves the exhaustive
//! optimum on tiny grids; the heuristic planner comes near it there, and never below the simple
//! baselines (Yen's k shortest paths, the penalty method, all robots on the safest route) on
//! hazard fields of 32 × 32 and 40 × 40 grids.

mod common;
use common::optimum;
use ksurv::graph::VertexId;
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::plan::safest::{safen, safest_routes, ArcTraps, SAFEN_WINDOWS};
use ksurv::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::path::Path;

fn random_profile(rng: &mut ChaCha8Rng) -> Value {
    let peak = rng.random_range(0.3..1.0);
    match rng.random_range(0..3) {
        0 => json!({"profile": "linear", "radius": rng.random_range(1.0..2.5), "peak": peak}),
        1 => {
            json!({"profile": "exponential", "scale": rng.random_range(0.5..1.5), "radius": 2, "peak": peak})
        }
        _ => json!({"profile": "step", "radius": rng.random_range(1..=2), "peak": peak}),
    }
}

fn tiny_instance(seed: u64) -> Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (rows, w, h) = common::tiny_grid(&mut rng);
    let n = rng.random_range(2..=3usize);
    let k = rng.random_range(1..=n);
    let traps = if rng.random_bool(0.5) {
        json!({"model": "disc", "p": rng.random_range(0.05..0.4), "lethality": random_profile(&mut rng)})
    } else {
        let hazards: Vec<Value> = (0..rng.random_range(2..5))
            .map(|_| {
                json!({"at": [rng.random_range(0.0..w as f64), rng.random_range(0.0..h as f64)],
                    "p": rng.random_range(0.1..0.8), "lethality": random_profile(&mut rng)})
            })
            .collect();
        json!({"model": "hazards", "hazards": hazards})
    };
    json!({"map": {"grid": rows}, "traps": traps, "robots": {"count": n, "start": [0, 0], "goal": [w - 1, h - 1]}, "k": k})
}

#[test]
fn default_plan_is_near_optimal_on_tiny_hazard_grids() {
    let mut ratios = Vec::new();
    for seed in 0..40u64 {
        let json = tiny_instance(seed);
        let problem = Problem::from_json(&json, Path::new("."), "tiny")
            .unwrap_or_else(|e| panic!("{e}: {json}"));
        let k = problem.k;
        let best = optimum(&problem, k, problem.n());
        let out = plan(&problem, k, &HeuristicOptions::default()).unwrap();
        let got = out.evaluation.survive_k(k);
        assert!(got <= best + 1e-12, "plan beats the optimum?! {json}");
        let ratio = if best > 0.0 { got / best } else { 1.0 };
        assert!(
            ratio >= 0.9,
            "ratio {ratio:.4} (got {got}, optimum {best}) on {json}"
        );
        ratios.push(ratio);
    }
    let mean = common::report_ratios(&ratios);
    assert!(mean >= 0.99, "mean ratio {mean}");
}

/// A `w × h` grid with random obstacles (10 %), corners free.
fn random_rows(rng: &mut ChaCha8Rng, w: usize, h: usize) -> Vec<String> {
    (0..h)
        .map(|y| {
            (0..w)
                .map(|x| {
                    let corner = (x < 2 && y < 2) || (x + 2 >= w && y + 2 >= h);
                    if !corner && rng.random_bool(0.1) {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect()
}

#[test]
fn default_plan_beats_the_baselines_on_hazard_fields() {
    let n = 4;
    let fields = [
        json!({"profile": "linear", "radius": 4}),
        json!({"profile": "exponential", "scale": 1.5, "radius": 5, "peak": 0.8}),
        json!({"profile": "step", "radius": 3, "peak": 0.6}),
    ];
    for (i, (side, lethality)) in [32usize, 40, 36].into_iter().zip(fields).enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(i as u64);
        let rows = random_rows(&mut rng, side, side);
        for k in 1..=n {
            let json = json!({"map": {"grid": rows}, "traps": {"model": "disc", "p": 0.004, "lethality": lethality},
                "robots": {"count": n, "start": [0, 0], "goal": [side - 1, side - 1]}, "k": k});
            let problem = Problem::from_json(&json, Path::new("."), "field").unwrap();
            let g = &problem.map.graph;
            let r = problem.robots[0];
            let (yen, pen) = common::baselines(&problem, k);
            let value = |paths: Vec<Vec<VertexId>>| common::padded_value(&problem, k, paths);
            let table = ArcTraps::new(g, &problem.traps).unwrap();
            let safest = safest_routes(
                g,
                &table,
                r.start,
                r.goal,
                &[0.25, 1.0, 4.0, 32.0, 1000.0],
                2,
                3.0,
                None,
            )
            .into_iter()
            .map(|route| {
                value(vec![safen(
                    g,
                    &table,
                    &table.weight,
                    route,
                    &SAFEN_WINDOWS,
                    None,
                )])
            })
            .fold(0.0, f64::max);
            let ours = plan(&problem, k, &HeuristicOptions::default())
                .unwrap()
                .evaluation
                .survive_k(k);
            let best = yen.max(pen).max(safest);
            println!("{side}x{side} {lethality} k = {k}: ours {ours:.5}, yen {yen:.5}, penalty {pen:.5}, all on the safest {safest:.5}");
            assert!(
                ours >= best - 1e-12,
                "{side}x{side} k = {k}: ours {ours} < baseline {best}"
            );
        }
    }
}

/// At `k = n` all robots on the better of the plan's routes is never worse: on this grid with
/// scattered fixed traps the default once split 4 robots over two routes (0.1724), where the
/// proven optimum puts them on one (0.28495).
#[test]
fn at_k_equal_n_the_default_gathers_when_that_is_better() {
    let json = json!({"map": {"grid": ["......", "......", "....@.", "...@@."], "neighborhood": 4},
        "traps": {"model": "fixed", "traps": [{"vertices": [[2, 2], [1, 2], [3, 0]], "p": 0.395},
            {"vertices": [[1, 1], [0, 2], [5, 3], [3, 1]], "p": 0.321},
            {"vertices": [[3, 2], [4, 0], [0, 0]], "p": 0.529},
            {"vertices": [[3, 0], [4, 1], [5, 0], [1, 1]], "p": 0.109}]},
        "robots": {"count": 4, "start": [0, 0], "goal": [5, 3]}, "k": 4});
    let problem = Problem::from_json(&json, Path::new("."), "gather").unwrap();
    let out = plan(&problem, 4, &HeuristicOptions::default()).unwrap();
    let got = out.evaluation.survive_k(4);
    let best = optimum(&problem, 4, 1);
    assert!(
        got >= best - 1e-12,
        "default {got}, all on the best single route {best}"
    );
}

/// The complete search proves the exhaustive optimum under soft hazards and model lists, and a
/// node limit leaves a bound that is still above the optimum.
#[test]
fn complete_search_proves_the_optimum_on_tiny_hazard_grids() {
    use ksurv::plan::exact::{solve, ExactOptions};
    let mut nodes = Vec::new();
    for seed in 0..40u64 {
        let mut json = tiny_instance(seed);
        if seed % 3 == 0 {
            // A list: the hazards and a fixed trap on the middle cell.
            let traps = json["traps"].take();
            json["traps"] =
                json!([traps, {"model": "fixed", "traps": [{"vertices": [[1, 1]], "p": 0.3}]}]);
        }
        let problem = Problem::from_json(&json, Path::new("."), "tiny")
            .unwrap_or_else(|e| panic!("{e}: {json}"));
        let k = problem.k;
        let best = optimum(&problem, k, problem.n());
        let out = solve(&problem, k, &ExactOptions::default(), None)
            .unwrap_or_else(|e| panic!("{e}: {json}"));
        assert!(out.optimal, "not proven on {json}");
        assert!(
            (out.survivability - best).abs() <= 1e-9,
            "search {} against the exhaustive optimum {best} on {json}",
            out.survivability
        );
        let limited = ExactOptions {
            node_limit: Some(3),
            ..Default::default()
        };
        let cut = solve(&problem, k, &limited, None).unwrap();
        assert!(
            cut.upper_bound >= best - 1e-9,
            "bound {} below the optimum {best} on {json}",
            cut.upper_bound
        );
        nodes.push(out.nodes);
    }
    nodes.sort_unstable();
    println!(
        "nodes: median {}, most {}",
        nodes[nodes.len() / 2],
        nodes[nodes.len() - 1]
    );
}

/// A table that rises with distance is refused by the complete search, with the hazard named.
#[test]
fn complete_search_refuses_lethality_that_rises_with_distance() {
    let json = json!({"map": {"grid": ["...", "...", "..."]},
        "traps": {"model": "hazards", "hazards": [{"at": [1, 1], "p": 0.5,
            "lethality": {"profile": "table", "distances": [0, 1, 2], "values": [0.2, 0.9, 0.1]}}]},
        "robots": {"count": 2, "start": [0, 0], "goal": [2, 2]}, "k": 1});
    let problem = Problem::from_json(&json, Path::new("."), "rising").unwrap();
    let err = ksurv::plan::exact::solve(&problem, 1, &Default::default(), None).unwrap_err();
    assert!(err.to_string().contains("hazard 0"), "{err}");
}

/// At `k < n`, two robots moved together onto one route: on this grid the default once kept two
/// robots on two weak routes (0.3118), where the proven optimum puts them together on a third
/// (0.33331), and neither move alone improves.
#[test]
fn below_k_equal_n_the_default_pairs_robots_up_when_that_is_better() {
    let json: Value = serde_json::from_str(r#"{"k":2,"map":{"grid":["....","....","....","...."],"neighborhood":4},"robots":{"count":4,"goal":[3,3],"start":[0,0]},"traps":{"model":"variable","traps":[{"shapes":[{"p":0.33892240208018876,"vertices":[[1,2],[1,1]]},{"p":0.09113212343915489,"vertices":[[1,2],[3,2]]}]},{"shapes":[{"p":0.38217033398123895,"vertices":[[0,0],[0,0],[1,0]]},{"p":0.27481927694845293,"vertices":[[1,2],[3,3],[2,3]]}]},{"shapes":[{"p":0.2587061468510096,"vertices":[[1,1]]},{"p":0.3103971043065232,"vertices":[[2,3]]}]}]}}"#).unwrap();
    let problem = Problem::from_json(&json, Path::new("."), "pair").unwrap();
    let out = plan(&problem, 2, &HeuristicOptions::default()).unwrap();
    let got = out.evaluation.survive_k(2);
    let best = ksurv::plan::exact::solve(&problem, 2, &Default::default(), None).unwrap();
    assert!(best.optimal);
    assert!(
        got >= best.survivability - 1e-12,
        "default {got}, proven optimum {}",
        best.survivability
    );
}
