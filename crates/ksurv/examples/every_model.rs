//! Plan quality off the disc model: on tiny grids with scattered `fixed` or `variable` traps,
//! the default plan against the optimum that the complete search proves, at k ≥ n − 1 and at k
//! in the middle. Prints each instance's ratio, then the mean and the worst per group.
//!
//! `cargo run --release -p ksurv --example every_model -- [SEEDS]` (default 29).

use ksurv::plan::exact::ExactOptions;
use ksurv::plan::heuristic::HeuristicOptions;
use ksurv::problem::Problem;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use std::path::Path;

fn instance(seed: u64, k_of: impl Fn(usize) -> usize) -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (rng.random_range(4..=6usize), rng.random_range(3..=4usize));
    let mut rows: Vec<Vec<char>> = vec![vec!['.'; w]; h];
    for _ in 0..rng.random_range(0..=3) {
        let (x, y) = (rng.random_range(0..w), rng.random_range(0..h));
        if (x, y) != (0, 0) && (x, y) != (w - 1, h - 1) {
            rows[y][x] = '@';
        }
    }
    let rows: Vec<String> = rows.into_iter().map(|r| r.into_iter().collect()).collect();
    let n = rng.random_range(3..=4usize);
    let cell = |rng: &mut ChaCha8Rng| json!([rng.random_range(0..w), rng.random_range(0..h)]);
    let traps = if rng.random_bool(0.5) {
        let ts: Vec<_> = (0..rng.random_range(3..6))
            .map(|_| {
                let vs: Vec<_> = (0..rng.random_range(1..5))
                    .map(|_| cell(&mut rng))
                    .collect();
                json!({"vertices": vs, "p": rng.random_range(0.05..0.6)})
            })
            .collect();
        json!({"model": "fixed", "traps": ts})
    } else {
        let ts: Vec<_> = (0..rng.random_range(2..5))
            .map(|_| {
                let shapes: Vec<_> = (0..rng.random_range(1..3))
                    .map(|_| {
                        let vs: Vec<_> = (0..rng.random_range(1..4))
                            .map(|_| cell(&mut rng))
                            .collect();
                        json!({"vertices": vs, "p": rng.random_range(0.05..0.45)})
                    })
                    .collect();
                json!({"shapes": shapes})
            })
            .collect();
        json!({"model": "variable", "traps": ts})
    };
    json!({"map": {"grid": rows, "neighborhood": 4}, "traps": traps,
           "robots": {"count": n, "start": [0, 0], "goal": [w - 1, h - 1]}, "k": k_of(n)})
}

/// A group's name and its `k` for `n` robots.
type Group = (&'static str, fn(usize) -> usize);

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map_or(29, |s| s.parse().expect("SEEDS"));
    let groups: [Group; 3] = [
        ("k = n", |n| n),
        ("k = n - 1", |n| n - 1),
        ("k in the middle", |n| n / 2),
    ];
    for (name, k_of) in groups {
        let mut ratios = Vec::new();
        for seed in 0..seeds {
            let json = instance(seed, k_of);
            let Ok(problem) = Problem::from_json(&json, Path::new("."), "tiny") else {
                continue; // the obstacles cut the goal off
            };
            let best = problem
                .solve(&ExactOptions {
                    time_limit: Some(std::time::Duration::from_secs(20)),
                    ..Default::default()
                })
                .unwrap();
            if !best.optimal {
                println!("{name} seed {seed}: optimum not proven, skipped");
                continue;
            }
            let got = problem
                .plan(&HeuristicOptions::default())
                .unwrap()
                .evaluation
                .survive_k(problem.k);
            let ratio = if best.survivability > 0.0 {
                got / best.survivability
            } else {
                1.0
            };
            if ratio < 0.999 {
                println!(
                    "{name} seed {seed}: {got:.5} against {:.5} ({ratio:.4}) {json}",
                    best.survivability
                );
            }
            ratios.push(ratio);
        }
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        let worst = ratios.iter().copied().fold(1.0, f64::min);
        println!(
            "{name}: {} instances, mean {mean:.4}, worst {worst:.4}",
            ratios.len()
        );
    }
}
