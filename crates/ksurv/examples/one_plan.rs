//! One plan on the paper's environment, for profiling:
//! `cargo run --release -p ksurv --example one_plan -- SEED K GEN SELECT MODE REPEAT`.

use ksurv::plan::generate::Generator;
use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv::plan::improve::Mode;
use ksurv::plan::select::Selector;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let arg = |i: usize, d: &str| a.get(i).cloned().unwrap_or_else(|| d.to_string());
    let seed: u64 = arg(1, "1").parse().expect("seed");
    let k: usize = arg(2, "1").parse().expect("k");
    let generate = if arg(3, "penalty") == "random-tree" {
        Generator::RandomTree
    } else {
        Generator::Penalty { factor: 2.0 }
    };
    let select = match arg(4, "first-n").as_str() {
        "random" => Selector::Random,
        "remote-clique" => Selector::RemoteClique,
        "remote-edge" => Selector::RemoteEdge,
        "remote-pseudoforest" => Selector::RemotePseudoforest,
        "survivability" => Selector::Survivability,
        _ => Selector::FirstN,
    };
    let improve = if arg(5, "joint") == "paper" {
        Mode::Paper
    } else {
        Mode::Joint
    };
    let repeat: usize = arg(6, "1").parse().expect("repeat");
    let problem = ksurv::paper::environment(seed, 5, k);
    for _ in 0..repeat {
        let out = plan(
            &problem,
            k,
            &HeuristicOptions {
                generate,
                select,
                improve,
                seed,
                ..Default::default()
            },
        )
        .expect("plan");
        let phases: Vec<String> = out
            .phases
            .iter()
            .map(|p| format!("{} {:.1} ms {:?}", p.name, p.ms, p.survivability))
            .collect();
        println!(
            "Survive_{k} = {:.6}; evaluations {}; {}",
            out.evaluation.survive_k(k),
            out.evaluations,
            phases.join("; ")
        );
    }
}
