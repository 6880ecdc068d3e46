//! The planner past the per-robot regime: weighted routes against exhaustive optima on
//! tiny graphs, the ladder's guarantee that more robots never plan worse, and large teams.

mod common;
use common::optimum;
use ksurv::eval::{evaluate, Method};
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::plan::improve::Mode;
use ksurv::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

fn tiny_instance(seed: u64) -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (rows, w, h) = common::tiny_grid(&mut rng);
    let n = rng.random_range(3..=5usize);
    let k = rng.random_range(1..=n);
    let traps = serde_json::json!({"model": "disc", "radius": rng.random_range(0..=1) as f64, "p": rng.random_range(0.05..0.4)});
    serde_json::json!({"map": {"grid": rows}, "traps": traps, "robots": {"count": n, "start": [0, 0], "goal": [w - 1, h - 1]}, "k": k})
}

#[test]
fn weighted_routes_are_near_optimal_on_tiny_graphs() {
    let mut ratios = Vec::new();
    for seed in 0..30u64 {
        let json = tiny_instance(seed);
        let Ok(problem) = Problem::from_json(&json, Path::new("."), "tiny") else {
            continue;
        };
        let k = problem.k;
        let routes = 2;
        let best = optimum(&problem, k, routes);
        let opts = HeuristicOptions {
            candidates: 30,
            max_routes: routes,
            ..Default::default()
        };
        let out = plan(&problem, k, &opts).unwrap();
        let got = out.evaluation.survive_k(k);
        let mut used = out.paths.clone();
        used.sort();
        used.dedup();
        assert!(
            used.len() <= routes,
            "{} routes used, max {routes}: {json}",
            used.len()
        );
        assert!(got <= best + 1e-12, "plan beats the optimum?! {json}");
        for (i, p) in out.paths.iter().enumerate() {
            problem
                .check_path(i, p)
                .unwrap_or_else(|m| panic!("invalid path {i}: {m} on {json}"));
        }
        let ratio = if best > 0.0 { got / best } else { 1.0 };
        assert!(
            ratio >= 0.95,
            "ratio {ratio:.4} (got {got}, optimum {best}) on {json}"
        );
        ratios.push(ratio);
    }
    let mean = common::report_ratios(&ratios);
    assert!(ratios.len() >= 20);
    assert!(mean >= 0.99, "mean ratio {mean}");
}

#[test]
fn more_robots_never_plan_worse() {
    for k in [1, 5] {
        let mut last = 0.0;
        for n in [5, 10, 20, 40] {
            let problem = ksurv::paper::environment(1, n, k);
            let opts = HeuristicOptions {
                candidates: 30,
                ..Default::default()
            };
            let v = plan(&problem, k, &opts).unwrap().evaluation.survive_k(k);
            println!("k = {k}, n = {n}: {v:.5}");
            assert!(v >= last - 1e-12, "k = {k}: n = {n} gives {v} < {last}");
            last = v;
        }
    }
}

#[test]
fn a_large_team_plans_valid_paths_and_reports_their_figure() {
    let n = 300;
    let problem = ksurv::paper::environment(2, n, 150);
    let out = plan(
        &problem,
        150,
        &HeuristicOptions {
            candidates: 30,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(out.paths.len(), n);
    for (i, p) in out.paths.iter().enumerate() {
        problem.check_path(i, p).unwrap();
    }
    let again = evaluate(
        &problem.traps,
        &problem.map.graph,
        &out.paths,
        150,
        Method::Exact,
    )
    .unwrap();
    assert_eq!(again.distribution, out.evaluation.distribution);
    assert_eq!(out.evaluation.distribution.len(), n + 1);
    let mut used = out.paths.clone();
    used.sort();
    used.dedup();
    assert!(used.len() <= HeuristicOptions::default().max_routes);
}

#[test]
fn the_paper_local_search_refuses_large_teams_and_max_routes_is_checked() {
    let problem = ksurv::paper::environment(1, 30, 1);
    let paper = HeuristicOptions {
        improve: Mode::Paper,
        ..Default::default()
    };
    assert!(matches!(
        plan(&problem, 1, &paper),
        Err(ksurv::Error::Limit(_))
    ));
    for max_routes in [0, 25] {
        let opts = HeuristicOptions {
            max_routes,
            ..Default::default()
        };
        assert!(plan(&problem, 1, &opts).is_err(), "max_routes {max_routes}");
    }
}

#[test]
fn large_teams_with_several_pairs_plan_valid_paths() {
    // 3 (start, goal) pairs, 40 robots, at most 4 routes: each pair gets a route of its own and
    // the fourth goes to the largest pair; robots only ever take a path of their own pair.
    let json = serde_json::json!({
        "map": {"grid": ["..........", "..@@@.....", "..........", "....@@@...", "..........", ".........."]},
        "traps": {"model": "disc", "radius": 1.0, "p": 0.05},
        "robots": (0..40).map(|i| match i % 4 {
            0 | 1 => serde_json::json!({"start": [0, 0], "goal": [9, 5]}),
            2 => serde_json::json!({"start": [9, 0], "goal": [0, 5]}),
            _ => serde_json::json!({"start": [0, 5], "goal": [9, 0]}),
        }).collect::<Vec<_>>(),
        "k": 12
    });
    let problem = Problem::from_json(&json, Path::new("."), "pairs").unwrap();
    for max_routes in [2, 4, 8] {
        let opts = HeuristicOptions {
            candidates: 20,
            max_routes,
            ..Default::default()
        };
        let out = plan(&problem, 12, &opts).unwrap();
        assert_eq!(out.paths.len(), 40);
        for (i, p) in out.paths.iter().enumerate() {
            problem
                .check_path(i, p)
                .unwrap_or_else(|m| panic!("max_routes {max_routes}, robot {i}: {m}"));
        }
        let mut used = out.paths.clone();
        used.sort();
        used.dedup();
        assert!(used.len() <= max_routes.max(3), "{} routes", used.len());
        let again = evaluate(
            &problem.traps,
            &problem.map.graph,
            &out.paths,
            12,
            Method::Exact,
        )
        .unwrap();
        assert_eq!(again.distribution, out.evaluation.distribution);
    }
}
