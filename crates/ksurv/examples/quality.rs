//! The quality table: on the paper's environment (seeds 1..=S, n = 5, k = 1..=4 unless
//! told otherwise), the
//! default plan against configurations with a 10× or larger budget, `--time-limit 1`, and n
//! robots on the best single route found by the default and the 10× configurations, and by the
//! time-limited plan. Prints a Markdown table and a summary.
//!
//! `cargo run --release -p ksurv --example quality -- [SEEDS] [TIME_LIMIT_S] [K_MIN] [K_MAX]`
//! (defaults 10, 1, 1, 4; `-- 10 1 5 5` gives the k = n rows).
//!
//! With `QUALITY_DEFAULT_ONLY=1` set, it prints only `seed k default ms time-limited` per line
//! (no big configurations), for quick comparisons of planner changes.

use ksurv::eval::{evaluate, Method};
use ksurv::graph::VertexId;
use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use std::time::{Duration, Instant};

fn main() -> Result<(), ksurv::Error> {
    let mut args = std::env::args().skip(1);
    let seeds: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let limit: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let k_min: usize = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
        .clamp(1, 5);
    let k_max: usize = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4)
        .clamp(k_min, 5);
    let big = |generate| HeuristicOptions {
        generate,
        candidates: 400,
        local_maxima: 20,
        ..Default::default()
    };
    let configs: Vec<(&str, HeuristicOptions)> = vec![
        ("random-tree 400/20", big(Generator::RandomTree)),
        ("penalty 400/20", big(Generator::Penalty { factor: 2.0 })),
        (
            "penalty 1.5 400/20",
            big(Generator::Penalty { factor: 1.5 }),
        ),
        ("k-shortest 400/20", big(Generator::KShortest)),
        (
            "default, 30 local maxima",
            HeuristicOptions {
                local_maxima: 30,
                ..Default::default()
            },
        ),
    ];
    println!("| seed | k | default | ms | time-limit {limit} s | best 10× config | which | best single route × 5 (10×) | (time-limit) | default / best other |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let (mut worst, mut sum, mut cells) = (f64::INFINITY, 0.0, 0);
    let (mut tl_wins, mut tl_losses, mut single_ok, mut single_ok_all) = (0, 0, 0, 0);
    let (mut big_wins, mut tl_wins_there, mut single_cells) = (0, 0, 0);
    // Cells where a 10× configuration is above the default and the time limit is not.
    let mut misses: Vec<String> = Vec::new();
    for seed in 1..=seeds {
        for k in k_min..=k_max {
            let problem = ksurv::paper::environment(seed, 5, k);
            let g = &problem.map.graph;
            let base = HeuristicOptions {
                seed,
                ..Default::default()
            };
            let t = Instant::now();
            let default = plan(&problem, k, &base)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let d = default.evaluation.survive_k(k);
            let timed = plan(
                &problem,
                k,
                &HeuristicOptions {
                    time_limit: Some(Duration::from_secs_f64(limit)),
                    ..base
                },
            )?;
            let tl = timed.evaluation.survive_k(k);
            if std::env::var_os("QUALITY_DEFAULT_ONLY").is_some() {
                println!("{seed} {k} {d} {ms:.1} {tl}");
                continue;
            }
            // Routes of the default and the 10× configurations, and of the time-limited plan.
            let mut routes: Vec<Vec<VertexId>> = default.paths.clone();
            let (mut best, mut which) = (0.0, "");
            for (name, opts) in &configs {
                let out = plan(&problem, k, &HeuristicOptions { seed, ..*opts })?;
                let v = out.evaluation.survive_k(k);
                if v > best {
                    (best, which) = (v, name);
                }
                routes.extend(out.paths);
            }
            let single_of = |routes: &[Vec<VertexId>]| -> Result<f64, ksurv::Error> {
                let mut single: f64 = 0.0;
                for r in routes {
                    let team = vec![r.clone(); 5];
                    single = single
                        .max(evaluate(&problem.traps, g, &team, k, Method::Exact)?.survive_k(k));
                }
                Ok(single)
            };
            routes.sort();
            routes.dedup();
            let single = single_of(&routes)?;
            let single_tl = single_of(&timed.paths)?;
            let best_other = best.max(tl);
            let ratio = d / best_other;
            worst = worst.min(ratio);
            sum += ratio;
            cells += 1;
            if tl > d * (1.0 + 1e-9) {
                tl_wins += 1;
            }
            if tl < d * (1.0 - 1e-9) {
                tl_losses += 1;
            }
            if best > d * (1.0 + 1e-9) {
                big_wins += 1;
                if tl > d * (1.0 + 1e-9) {
                    tl_wins_there += 1;
                } else {
                    misses.push(format!(
                        "seed {seed} k {k}: {which} {best:.6} against {d:.6}"
                    ));
                }
            }
            if k >= 4 {
                single_cells += 1;
                single_ok += usize::from(d >= single * (1.0 - 1e-12));
                single_ok_all += usize::from(d >= single.max(single_tl) * (1.0 - 1e-12));
            }
            println!(
                "| {seed} | {k} | {d:.4} | {ms:.0} | {tl:.4} | {best:.4} | {which} | {single:.4} | {single_tl:.4} | {ratio:.4} |"
            );
        }
    }
    println!();
    println!(
        "default / best other: mean {:.4}, worst {worst:.4}; time-limit {limit} s above the default in {tl_wins} of {cells}, below in {tl_losses}, above it in {tl_wins_there} of the {big_wins} cells where a 10x configuration is; k >= n - 1 at least the best single route of the 10x configurations in {single_ok} of {single_cells}, of those and the time-limited plan in {single_ok_all} of {single_cells}",
        sum / cells as f64,
    );
    for m in &misses {
        println!("* time limit not above the default where a 10x configuration is: {m}");
    }
    Ok(())
}
