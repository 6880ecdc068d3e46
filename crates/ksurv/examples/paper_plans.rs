//! Plans on the paper's environment (docs/FORMATS.md) with every method row and prints
//! `Survive_k` and milliseconds, e.g. to compare `--improve joint` and `paper`.
//!
//! `cargo run --release -p ksurv --example paper_plans -- [SEEDS] [MODE]` (MODE: joint|paper|both).

use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::plan::improve::Mode;
use ksurv::plan::select::Selector;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3);
    let which = args.get(2).cloned().unwrap_or_else(|| "both".into());
    let modes: Vec<Mode> = match which.as_str() {
        "joint" => vec![Mode::Joint],
        "paper" => vec![Mode::Paper],
        _ => vec![Mode::Paper, Mode::Joint],
    };
    let gens = [Generator::RandomTree, Generator::Penalty { factor: 2.0 }];
    let sels = [
        Selector::Random,
        Selector::FirstN,
        Selector::RemoteClique,
        Selector::RemoteEdge,
        Selector::RemotePseudoforest,
        Selector::Survivability,
    ];
    for k in 1..=4 {
        for &gen in &gens {
            for &sel in &sels {
                if sel == Selector::FirstN && gen == Generator::RandomTree {
                    continue;
                }
                for &mode in &modes {
                    let (mut sum, mut ms, mut sel_v) = (0.0, 0.0, 0.0);
                    for seed in 1..=seeds {
                        let problem = ksurv::paper::environment(seed, 5, k);
                        let t = Instant::now();
                        let opts = HeuristicOptions {
                            generate: gen,
                            select: sel,
                            improve: mode,
                            seed,
                            ..Default::default()
                        };
                        let out = plan(&problem, k, &opts).expect("plan");
                        ms += t.elapsed().as_secs_f64() * 1e3;
                        sum += out.evaluation.survive_k(k);
                        sel_v += out.phases[1].survivability.unwrap_or(0.0);
                    }
                    let s = seeds as f64;
                    println!(
                        "k={k} {:12} {:20} {:5}: selection {:.4} final {:.4}  {:8.1} ms/plan",
                        gen.name(),
                        sel.name(),
                        format!("{mode:?}"),
                        sel_v / s,
                        sum / s,
                        ms / s
                    );
                }
            }
        }
    }
}
