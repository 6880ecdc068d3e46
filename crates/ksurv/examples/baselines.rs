//! The baseline check on the paper's environment (n = 5): the default plan against
//! two baselines, the first n of Yen's k shortest paths and the penalty method's first n paths,
//! both without improvement. Prints the ratios per seed and k.
//!
//! `cargo run --release -p ksurv --example baselines -- [SEEDS]`

use ksurv::eval::{evaluate, Method};
use ksurv::plan::generate::{generate, Generator};
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use rand::SeedableRng;

fn main() -> Result<(), ksurv::Error> {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    println!("seed k  default   yen-first-n penalty-first-n  ratio-to-best-baseline");
    let mut worst = f64::INFINITY;
    for seed in 1..=seeds {
        for k in 1..=4 {
            let problem = ksurv::paper::environment(seed, 5, k);
            let (g, r) = (&problem.map.graph, problem.robots[0]);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let value = |mut p: Vec<Vec<u32>>| -> Result<f64, ksurv::Error> {
                while p.len() < 5 {
                    p.push(p[p.len() - 1].clone());
                }
                Ok(evaluate(&problem.traps, g, &p[..5], k, Method::Exact)?.survive_k(k))
            };
            let yen = value(generate(
                g,
                r.start,
                r.goal,
                5,
                Generator::KShortest,
                &mut rng,
            ))?;
            let pen = value(generate(
                g,
                r.start,
                r.goal,
                5,
                Generator::Penalty { factor: 2.0 },
                &mut rng,
            ))?;
            let ours = plan(
                &problem,
                k,
                &HeuristicOptions {
                    seed,
                    ..Default::default()
                },
            )?
            .evaluation
            .survive_k(k);
            let ratio = ours / yen.max(pen);
            worst = worst.min(ratio);
            println!("{seed:4} {k}  {ours:.5}   {yen:.5}     {pen:.5}          {ratio:.3}");
        }
    }
    println!("worst ratio {worst:.3}");
    Ok(())
}
