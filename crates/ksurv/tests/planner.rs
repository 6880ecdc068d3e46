//! The heuristic planner against the truth: exhaustive optima on tiny graphs, path validity,
//! baselines on the paper's environment, and determinism across thread counts.

mod common;
use common::optimum;
use ksurv::eval::{evaluate, Method};
use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::plan::improve::Mode;
use ksurv::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

fn random_instance(seed: u64) -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (rows, w, h) = common::tiny_grid(&mut rng);
    let n = rng.random_range(2..=3usize);
    let k = rng.random_range(1..=n);
    let traps = if rng.random_bool(0.5) {
        serde_json::json!({"model": "disc", "radius": rng.random_range(0..=1) as f64, "p": rng.random_range(0.05..0.4)})
    } else {
        let traps: Vec<_> = (0..rng.random_range(2..6))
            .map(|_| {
                let vs: Vec<_> = (0..rng.random_range(1..3))
                    .map(|_| serde_json::json!([rng.random_range(0..w), rng.random_range(0..h)]))
                    .collect();
                serde_json::json!({"vertices": vs, "p": rng.random_range(0.05..0.5)})
            })
            .collect();
        serde_json::json!({"model": "fixed", "traps": traps})
    };
    serde_json::json!({"map": {"grid": rows}, "traps": traps, "robots": {"count": n, "start": [0, 0], "goal": [w - 1, h - 1]}, "k": k})
}

#[test]
fn default_plan_is_near_optimal_on_tiny_graphs() {
    let mut ratios = Vec::new();
    for seed in 0..40u64 {
        let json = random_instance(seed);
        let Ok(problem) = Problem::from_json(&json, Path::new("."), "tiny") else {
            continue;
        };
        let k = problem.k;
        let best = optimum(&problem, k, problem.n());
        let out = plan(
            &problem,
            k,
            &HeuristicOptions {
                candidates: 30,
                ..Default::default()
            },
        )
        .unwrap();
        let got = out.evaluation.survive_k(k);
        assert!(got <= best + 1e-12, "plan beats the optimum?! {json}");
        let ratio = if best > 0.0 { got / best } else { 1.0 };
        assert!(
            ratio >= 0.95,
            "ratio {ratio:.4} (got {got}, optimum {best}) on {json}"
        );
        for (i, p) in out.paths.iter().enumerate() {
            problem
                .check_path(i, p)
                .unwrap_or_else(|m| panic!("invalid path {i}: {m} on {json}"));
        }
        ratios.push(ratio);
    }
    let mean = common::report_ratios(&ratios);
    assert!(ratios.len() >= 30);
    assert!(mean >= 0.995, "mean ratio {mean}");
}

#[test]
fn robots_with_different_pairs_get_their_own_valid_paths() {
    let json = serde_json::json!({
        "map": {"grid": ["........", "..@@@...", "........", "...@....", "........"], "neighborhood": 8},
        "traps": {"model": "disc", "radius": 1.0, "p": 0.1},
        "robots": [{"start": [0, 0], "goal": [7, 4]}, {"start": [7, 0], "goal": [0, 4]}, {"start": [0, 0], "goal": [7, 4]}, {"start": [3, 2], "goal": [3, 2]}],
        "k": 2
    });
    let problem = Problem::from_json(&json, Path::new("."), "pairs").unwrap();
    for mode in [Mode::Joint, Mode::Paper] {
        for generate in [
            Generator::Penalty { factor: 2.0 },
            Generator::RandomTree,
            Generator::KShortest,
        ] {
            let out = plan(
                &problem,
                2,
                &HeuristicOptions {
                    generate,
                    improve: mode,
                    candidates: 15,
                    ..Default::default()
                },
            )
            .unwrap();
            for (i, p) in out.paths.iter().enumerate() {
                problem
                    .check_path(i, p)
                    .unwrap_or_else(|m| panic!("{mode:?} {generate:?} robot {i}: {m}"));
            }
            assert_eq!(out.paths[3], vec![problem.robots[3].start]);
        }
    }
}

#[test]
fn same_seed_same_plan_whatever_the_thread_count() {
    let problem = ksurv::paper::environment(3, 4, 2);
    let opts = HeuristicOptions {
        candidates: 20,
        select: ksurv::plan::select::Selector::RemoteClique,
        ..Default::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| plan(&problem, 2, &opts).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.paths, b.paths);
    assert_eq!(a.evaluation.distribution, b.evaluation.distribution);
    let phases = |o: &ksurv::plan::heuristic::PlanOutcome| {
        o.phases
            .iter()
            .map(|p| p.survivability.map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(phases(&a), phases(&b));
}

#[test]
fn default_beats_both_baselines_on_the_paper_environment() {
    for k in 1..=4 {
        let problem = ksurv::paper::environment(1, 5, k);
        let (yen, pen) = common::baselines(&problem, k);
        let ours = plan(&problem, k, &HeuristicOptions::default())
            .unwrap()
            .evaluation
            .survive_k(k);
        println!("k = {k}: ours {ours:.5}, yen first-n {yen:.5}, penalty first-n {pen:.5}");
        assert!(
            ours >= yen.max(pen) - 1e-12,
            "k = {k}: ours {ours} < baseline {}",
            yen.max(pen)
        );
    }
}

/// At `k = n`: the default plan is at least as good as all `n` robots on the safest of
/// the safest-route candidates, each safened (every robot must arrive, so one shared route is
/// what the plan should find), on two seeds of the paper's environment.
#[test]
fn at_k_equal_n_the_default_is_at_least_the_safest_safened_candidate() {
    use ksurv::plan::safest::{safen, safest_routes, ArcTraps, SAFEN_WINDOWS};
    for seed in 1..=2u64 {
        let problem = ksurv::paper::environment(seed, 5, 5);
        let g = &problem.map.graph;
        let out = plan(
            &problem,
            5,
            &HeuristicOptions {
                seed,
                ..Default::default()
            },
        )
        .unwrap();
        let value = out.evaluation.survive_k(5);
        let table = ArcTraps::new(g, &problem.traps).unwrap();
        let r = &problem.robots[0];
        let lambdas = [0.25, 1.0, 4.0, 32.0, 1000.0];
        let mut best: f64 = 0.0;
        for route in safest_routes(g, &table, r.start, r.goal, &lambdas, 4, 3.0, None) {
            let route = safen(g, &table, &table.weight, route, &SAFEN_WINDOWS, None);
            let team = vec![route; 5];
            best = best.max(
                evaluate(&problem.traps, g, &team, 5, Method::Exact)
                    .unwrap()
                    .survive_k(5),
            );
        }
        assert!(
            value >= best * (1.0 - 1e-12),
            "seed {seed}: default {value} below five robots on one safened route {best}"
        );
    }
}
