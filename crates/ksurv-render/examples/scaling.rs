//! The scaling study of BENCHMARKS.md: planning time against the number of robots
//! (paper environment, seed 1) and against the map's side (the paper environment scaled, 5
//! robots), as Markdown tables and log–log figures.
//!
//! Run: `cargo run --release -p ksurv-render --example scaling -- [--reps R] [--out DIR]
//! [--sides 50,100,200,500,1000] [--robots 5,10,20,50,100]`. Times are in-process wall clock
//! (the median of R runs, default 3) of `ksurv::plan::heuristic::plan` with default options;
//! map building (grid, trap model) is timed apart.

use ksurv::plan::heuristic::{plan, HeuristicOptions};
use ksurv_render::loglog::{loglog_svg, Curve, LogLog};
use std::time::Instant;

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn list(args: &[String], name: &str, default: &str) -> Vec<usize> {
    arg(args, name, default.to_string())
        .split(',')
        .map(|s| s.parse().expect("a number"))
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds of `reps` plans, the plan's `Survive_k`, and its number of distinct routes.
fn time_plan(problem: &ksurv::problem::Problem, k: usize, reps: usize) -> (f64, f64, usize) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let out = plan(problem, k, &HeuristicOptions::default()).expect("plans");
        times.push(t.elapsed().as_secs_f64());
        last = Some(out);
    }
    let out = last.expect("one run");
    let mut routes = out.paths.clone();
    routes.sort();
    routes.dedup();
    (median(times), out.evaluation.survive_k(k), routes.len())
}

fn write(dir: &std::path::Path, name: &str, chart: &LogLog) {
    let svg = loglog_svg(chart).expect("chart");
    std::fs::write(dir.join(format!("{name}.svg")), &svg).expect("write svg");
    ksurv_render::write_png(&svg, &dir.join(format!("{name}.png"))).expect("write png");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = arg(&args, "--reps", 3);
    let out: String = arg(&args, "--out", "docs".to_string());
    let dir = std::path::Path::new(&out);
    std::fs::create_dir_all(dir).expect("output folder");

    println!("## Robots (paper environment, seed 1, default options, median of {reps})\n");
    println!("| n | k | plan s | Survive_k | routes |\n|---|---|---|---|---|");
    let mut curves: Vec<Curve> = Vec::new();
    for (label, kf) in [("k = 1", 0usize), ("k = n/2", 1)] {
        let mut pts = Vec::new();
        for &n in &list(&args, "--robots", "5,10,20,50,100") {
            let k = if kf == 0 { 1 } else { (n / 2).max(1) };
            let problem = ksurv::paper::environment(1, n, k);
            let (s, v, r) = time_plan(&problem, k, reps);
            println!("| {n} | {k} | {s:.3} | {v:.4} | {r} |");
            pts.push((n as f64, s));
        }
        curves.push(Curve {
            name: label.into(),
            points: pts,
        });
    }
    write(
        dir,
        "scaling-robots",
        &LogLog {
            title: "plan time against robots (paper environment)".into(),
            x_label: "robots n".into(),
            y_label: "seconds".into(),
            curves,
        },
    );

    println!("\n## Map side (scaled paper environment, 5 robots, k = 1, median of {reps})\n");
    println!("| side | free cells | build s | plan s | Survive_1 |\n|---|---|---|---|---|");
    let (mut build, mut planned) = (Vec::new(), Vec::new());
    for &side in &list(&args, "--sides", "50,100,200,500,1000") {
        let t = Instant::now();
        let problem = ksurv::paper::scaled(1, side, 5, 1);
        let b = t.elapsed().as_secs_f64();
        let (s, v, _) = time_plan(&problem, 1, reps);
        println!(
            "| {side} | {} | {b:.3} | {s:.3} | {v:.4} |",
            problem.map.graph.num_vertices()
        );
        build.push((side as f64, b));
        planned.push((side as f64, s));
    }
    write(
        dir,
        "scaling-map",
        &LogLog {
            title: "time against map side (5 robots, k = 1)".into(),
            x_label: "map side (cells)".into(),
            y_label: "seconds".into(),
            curves: vec![
                Curve {
                    name: "plan".into(),
                    points: planned,
                },
                Curve {
                    name: "build map and traps".into(),
                    points: build,
                },
            ],
        },
    );
}
