//! The quality-versus-time curve for BENCHMARKS.md: on the paper's environment (seeds
//! 1..=S, n = 5), the mean `Survive_k` of the default plan and of plans under growing
//! `--time-limit`s, as a Markdown table and a log–log figure (`anytime.svg`, `anytime.png`).
//!
//! Run: `cargo run --release -p ksurv-render --example anytime -- [--seeds 5]
//! [--limits 0.1,0.25,0.5,1,2,4] [--ks 1,2,4] [--out docs]`. Times are in-process wall clock of
//! `ksurv::plan::heuristic::plan`; a time-limited plan depends on the machine's speed and load.

use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv_render::loglog::{loglog_svg, Curve, LogLog};
use std::time::{Duration, Instant};

fn arg(args: &[String], name: &str, default: &str) -> String {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .cloned()
        .unwrap_or_else(|| default.to_string())
}

fn list(args: &[String], name: &str, default: &str) -> Vec<f64> {
    arg(args, name, default)
        .split(',')
        .map(|s| s.parse().expect("a number"))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = arg(&args, "--seeds", "5").parse().expect("a number");
    let limits = list(&args, "--limits", "0.1,0.25,0.5,1,2,4");
    let ks: Vec<usize> = list(&args, "--ks", "1,2,4")
        .into_iter()
        .map(|k| k as usize)
        .collect();
    let out = std::path::PathBuf::from(arg(&args, "--out", "docs"));
    print!("| k | default (mean ms) |");
    limits.iter().for_each(|t| print!(" {t} s |"));
    println!();
    println!("|---|---|{}", "---|".repeat(limits.len()));
    let (mut curves, mut defaults) = (Vec::new(), Vec::new());
    for &k in &ks {
        let (mut base, mut base_ms) = (0.0, 0.0);
        let mut means = vec![0.0; limits.len()];
        for seed in 1..=seeds {
            let problem = ksurv::paper::environment(seed, 5, k);
            let opts = HeuristicOptions {
                seed,
                ..Default::default()
            };
            let t = Instant::now();
            base += plan(&problem, k, &opts)
                .expect("plans")
                .evaluation
                .survive_k(k);
            base_ms += t.elapsed().as_secs_f64() * 1e3;
            for (i, &limit) in limits.iter().enumerate() {
                let timed = HeuristicOptions {
                    time_limit: Some(Duration::from_secs_f64(limit)),
                    ..opts
                };
                means[i] += plan(&problem, k, &timed)
                    .expect("plans")
                    .evaluation
                    .survive_k(k);
            }
        }
        let s = seeds as f64;
        print!("| {k} | {:.4} ({:.0}) |", base / s, base_ms / s);
        means.iter().for_each(|m| print!(" {:.4} |", m / s));
        println!();
        curves.push(Curve {
            name: format!("k = {k}"),
            points: limits
                .iter()
                .zip(&means)
                .map(|(&t, &m)| (t, m / s))
                .collect(),
        });
        defaults.push(Curve {
            name: format!("k = {k}, no limit (its mean time)"),
            points: vec![(base_ms / s / 1e3, base / s)],
        });
    }
    curves.extend(defaults);
    let chart = LogLog {
        title: format!("mean Survive_k over seeds 1..{seeds} against --time-limit"),
        x_label: "seconds".into(),
        y_label: "mean Survive_k".into(),
        curves,
    };
    let svg = loglog_svg(&chart).expect("chart");
    std::fs::create_dir_all(&out).expect("output folder");
    std::fs::write(out.join("anytime.svg"), &svg).expect("write svg");
    ksurv_render::write_png(&svg, &out.join("anytime.png")).expect("write png");
}
